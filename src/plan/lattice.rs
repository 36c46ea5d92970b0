//! The pose lattice of a plan and the moves between its poses.
//!
//! The lattice steps the free pose variables named by `--lattice` (`theta1=15,theta3=10`:
//! steps in degrees for the angles, metres for the extension) over the boom's limits, both
//! ends included, the travel pose's value added to each axis (so that holding the travel pose
//! is always a candidate); the other variables stay at the travel pose. A move goes from a
//! lattice pose to one within a box of index offsets around it, linearly in every variable,
//! over as many stages as the slowest joint's rate needs (`|delta| <= rate * n * stage_dt`),
//! at least one.

use crate::physics::num::Sig;
use crate::physics::solve::pose_var_by_name;
use crate::physics::{Machine, Pose, PoseVar};
use crate::scenario::plan::BoomRates;
use crate::sweep::grid::axis_values;

/// Most poses a lattice may hold (back-pointers are per stage and pose).
pub(crate) const MAX_POSES: usize = 1 << 20;
/// Most stages one move between neighbouring lattice poses may take.
pub(crate) const MAX_MOVE_STAGES: usize = 256;
/// Most index offsets of the move box (back-pointers are u16).
pub(crate) const MAX_DELTAS: usize = 4096;
/// Most (pose, move) pairs precomputed.
pub(crate) const MAX_PAIRS: usize = 4_000_000;

/// Why a lattice or its moves could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LatticeError {
    /// A `--lattice` text that does not parse.
    #[error("--lattice `{text}`: write VAR=STEP pairs separated by commas (e.g. theta1=15,theta3=10; steps in deg for theta1..theta4, m for ext)")]
    Syntax {
        /// The text given.
        text: String,
    },
    /// A name that is not a pose variable.
    #[error("--lattice: `{name}` is not a pose variable (theta1, theta2, theta3, theta4, ext)")]
    UnknownVar {
        /// The name given.
        name: String,
    },
    /// A variable given twice.
    #[error("--lattice: {var} is given twice")]
    Repeated {
        /// The variable's name.
        var: &'static str,
    },
    /// A step outside its range.
    #[error("--lattice: the {var} step {} {unit} is outside (0, {max}] {unit}", Sig(*step))]
    BadStep {
        /// The variable's name.
        var: &'static str,
        /// The step given, in `unit`.
        step: f64,
        /// The largest step allowed, in `unit`.
        max: f64,
        /// `deg` or `m`.
        unit: &'static str,
    },
    /// A variable whose limits are equal (it cannot move).
    #[error("--lattice: {var} cannot move (its limits in boom.limits are equal); leave it out")]
    Fixed {
        /// The variable's name.
        var: &'static str,
    },
    /// A lattice of too many poses.
    #[error("--lattice: the lattice would hold {} poses, above the limit of {MAX_POSES}; use larger steps", crate::units::num::Count(*poses))]
    TooLarge {
        /// The poses it would hold.
        poses: f64,
    },
    /// One lattice step takes too many stages at the joint's rate.
    #[error("one lattice step of {var} ({} {unit}) takes {stages} stages at {} {unit}/s (limit {MAX_MOVE_STAGES}): raise boom.rates, use a finer {var} step or a longer --stage-m", Sig(*step), Sig(*rate))]
    TooSlow {
        /// The variable's name.
        var: &'static str,
        /// The lattice step, in `unit`.
        step: f64,
        /// The joint's rate, `unit`/s.
        rate: f64,
        /// `deg` or `m`.
        unit: &'static str,
        /// The stages one step takes.
        stages: usize,
    },
    /// The rates allow too many move offsets per stage, or too many moves in all.
    #[error("the rates reach {deltas} lattice offsets in one stage (limit {MAX_DELTAS}), or {pairs} moves in all (limit {MAX_PAIRS}): use a coarser lattice or a shorter --stage-m")]
    TooManyMoves {
        /// Offsets reachable in one stage.
        deltas: usize,
        /// Moves in all (destinations times offsets).
        pairs: usize,
    },
}

/// One free variable of the lattice (values in rad or m).
#[derive(Debug, Clone, PartialEq)]
pub struct LatticeAxis {
    /// The pose variable.
    pub var: PoseVar,
    /// The step as given, in SI (rad or m).
    pub step: f64,
    /// Increasing, both limits and the travel pose's value included.
    pub values: Vec<f64>,
}

/// The lattice: a product of axes, the other variables at `base`.
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice {
    /// The pose the lattice starts from: the variables not on an axis keep its values.
    pub base: Pose,
    /// The free variables, in nesting order (the last varies fastest).
    pub axes: Vec<LatticeAxis>,
    /// Poses in the lattice (the product of the axes' lengths).
    pub n_poses: usize,
}

fn unit(v: PoseVar) -> &'static str {
    if v.is_angle() {
        "deg"
    } else {
        "m"
    }
}

fn user(v: PoseVar, x: f64) -> f64 {
    if v.is_angle() {
        x.to_degrees()
    } else {
        x
    }
}

impl Lattice {
    /// Parses `text` (`theta1=15,theta3=10`) against the machine's limits around `base`.
    pub fn parse(text: &str, machine: &Machine, base: &Pose) -> Result<Lattice, LatticeError> {
        let syntax = || LatticeError::Syntax {
            text: text.to_string(),
        };
        let mut axes: Vec<LatticeAxis> = Vec::new();
        for item in text.split(',').map(str::trim) {
            let (name, step) = item.split_once('=').ok_or_else(syntax)?;
            let name = name.trim();
            let var = pose_var_by_name(name)
                .filter(|_| !name.is_empty())
                .ok_or_else(|| LatticeError::UnknownVar {
                    name: name.to_string(),
                })?;
            let step: f64 = step.trim().parse().map_err(|_| syntax())?;
            if axes.iter().any(|a| a.var == var) {
                return Err(LatticeError::Repeated {
                    var: var.field_name(),
                });
            }
            let max = if var.is_angle() { 360.0 } else { 10.0 };
            if !(step.is_finite() && step > 0.0 && step <= max) {
                return Err(LatticeError::BadStep {
                    var: var.field_name(),
                    step,
                    max,
                    unit: unit(var),
                });
            }
            let step_si = if var.is_angle() {
                step.to_radians()
            } else {
                step
            };
            let [lo, hi] = machine.boom.limits.get(var);
            if !(hi > lo) {
                return Err(LatticeError::Fixed {
                    var: var.field_name(),
                });
            }
            if (hi - lo) / step_si > MAX_POSES as f64 {
                return Err(LatticeError::TooLarge {
                    poses: (hi - lo) / step_si,
                });
            }
            let mut values = axis_values(lo, hi, step_si);
            let b = base.get(var);
            if !values
                .iter()
                .any(|v| (v - b).abs() <= 1e-12 * (1.0 + b.abs()))
            {
                let at = values.partition_point(|v| *v < b);
                values.insert(at, b);
            }
            axes.push(LatticeAxis {
                var,
                step: step_si,
                values,
            });
        }
        let poses: f64 = axes.iter().map(|a| a.values.len() as f64).product();
        if poses > MAX_POSES as f64 {
            return Err(LatticeError::TooLarge { poses });
        }
        Ok(Lattice {
            base: *base,
            axes,
            n_poses: poses as usize,
        })
    }

    /// Axis indices of pose `index` (the last axis fastest).
    pub fn indices(&self, mut index: usize, out: &mut [usize]) {
        for (k, a) in self.axes.iter().enumerate().rev() {
            let n = a.values.len();
            out[k] = index % n;
            index /= n;
        }
    }

    pub(crate) fn index_of(&self, idx: &[usize]) -> usize {
        self.axes
            .iter()
            .zip(idx)
            .fold(0, |acc, (a, &i)| acc * a.values.len() + i)
    }

    /// The lattice pose at a flat index (0 to `n_poses - 1`).
    pub fn pose(&self, index: usize) -> Pose {
        let mut idx = vec![0; self.axes.len()];
        self.indices(index, &mut idx);
        let mut p = self.base;
        for (a, &i) in self.axes.iter().zip(&idx) {
            p.set(a.var, a.values[i]);
        }
        p
    }

    /// The lattice pose equal to the base pose (the travel pose): always there.
    pub(crate) fn base_index(&self) -> usize {
        let idx: Vec<usize> = self
            .axes
            .iter()
            .map(|a| {
                let b = self.base.get(a.var);
                a.values
                    .iter()
                    .position(|v| (v - b).abs() <= 1e-12 * (1.0 + b.abs()))
                    .unwrap_or(0)
            })
            .collect();
        self.index_of(&idx)
    }

    /// The lattice as text (`theta1=15,theta3=10`).
    pub fn describe(&self) -> String {
        self.axes
            .iter()
            .map(|a| {
                format!(
                    "{}={}",
                    a.var
                        .field_name()
                        .trim_end_matches("_deg")
                        .trim_end_matches("_m"),
                    Sig(user(a.var, a.step))
                )
            })
            .collect::<Vec<_>>()
            .join(",")
    }
}

/// The moves of a lattice under rate limits: a box of index offsets, and per (destination,
/// offset) the source pose and the move's stage count.
#[derive(Debug, Clone, PartialEq)]
pub struct Moves {
    /// Index offsets per axis; offset 0 is the hold (all zero).
    pub deltas: Vec<Vec<i32>>,
    /// `pairs[to * deltas.len() + d]`: `(from, stages)`, stages 0 where the source is off the
    /// lattice.
    pub pairs: Vec<(u32, u16)>,
    /// Stages the slowest allowed move takes.
    pub max_stages: usize,
}

impl Moves {
    /// The moves with `stage_dt_s` between stages.
    pub fn new(
        lattice: &Lattice,
        rates: &BoomRates,
        stage_dt_s: f64,
    ) -> Result<Moves, LatticeError> {
        let mut reach = Vec::new();
        for a in &lattice.axes {
            let rate = rates.get(a.var);
            let min_step = a
                .values
                .windows(2)
                .map(|w| w[1] - w[0])
                .fold(f64::INFINITY, f64::min);
            let max_step = a.values.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
            let stages = (max_step / (rate * stage_dt_s) - 1e-9).ceil().max(1.0);
            if stages > MAX_MOVE_STAGES as f64 {
                return Err(LatticeError::TooSlow {
                    var: a.var.field_name(),
                    step: user(a.var, max_step),
                    rate: user(a.var, rate),
                    unit: unit(a.var),
                    stages: stages.min(1e9) as usize,
                });
            }
            // In lattice steps as given: the travel value's extra point may make one step
            // much shorter, which must not widen the box everywhere.
            let r = ((rate * stage_dt_s / a.step.max(min_step)) + 1e-9)
                .floor()
                .max(1.0);
            reach.push(r.min((a.values.len() - 1) as f64) as i32);
        }
        let n_deltas: usize = reach.iter().map(|r| (2 * r + 1) as usize).product();
        let pairs_n = n_deltas.saturating_mul(lattice.n_poses);
        if n_deltas > MAX_DELTAS || pairs_n > MAX_PAIRS {
            return Err(LatticeError::TooManyMoves {
                deltas: n_deltas,
                pairs: pairs_n,
            });
        }
        // The hold first, then the box in index order.
        let mut deltas = vec![vec![0; reach.len()]];
        for k in 0..n_deltas {
            let mut rest = k;
            let mut d = vec![0; reach.len()];
            for (j, r) in reach.iter().enumerate().rev() {
                let w = (2 * r + 1) as usize;
                d[j] = (rest % w) as i32 - r;
                rest /= w;
            }
            if d.iter().any(|&x| x != 0) {
                deltas.push(d);
            }
        }
        let nd = deltas.len();
        let mut pairs = vec![(0u32, 0u16); lattice.n_poses * nd];
        let mut max_stages = 1;
        let mut idx = vec![0; reach.len()];
        let mut from = vec![0; reach.len()];
        for to in 0..lattice.n_poses {
            lattice.indices(to, &mut idx);
            'd: for (d, delta) in deltas.iter().enumerate() {
                let mut stages = 1.0f64;
                for (j, a) in lattice.axes.iter().enumerate() {
                    let f = idx[j] as i64 - delta[j] as i64;
                    if f < 0 || f >= a.values.len() as i64 {
                        continue 'd;
                    }
                    from[j] = f as usize;
                    let change = (a.values[idx[j]] - a.values[f as usize]).abs();
                    let need = (change / (rates.get(a.var) * stage_dt_s) - 1e-9).ceil();
                    stages = stages.max(need);
                }
                let s = stages as usize;
                max_stages = max_stages.max(s);
                pairs[to * nd + d] = (lattice.index_of(&from) as u32, s as u16);
            }
        }
        Ok(Moves {
            deltas,
            pairs,
            max_stages,
        })
    }

    pub(crate) fn n_deltas(&self) -> usize {
        self.deltas.len()
    }

    /// `(from, stages)` of the move into `to` by offset `d`; `None` off the lattice.
    #[inline]
    pub(crate) fn arrival(&self, to: usize, d: usize) -> Option<(usize, usize)> {
        let (f, s) = self.pairs[to * self.deltas.len() + d];
        (s > 0).then_some((f as usize, s as usize))
    }
}

/// `a + u (b - a)` in every variable.
pub fn lerp_pose(a: &Pose, b: &Pose, u: f64) -> Pose {
    let mut p = *a;
    for v in PoseVar::ALL {
        p.set(v, a.get(v) + u * (b.get(v) - a.get(v)));
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::fixture::reference_like_machine;

    fn base() -> Pose {
        Pose {
            theta1_rad: 0.0,
            theta2_rad: 15f64.to_radians(),
            theta3_rad: 7f64.to_radians(),
            theta4_rad: 0.0,
            ext_m: 1.0,
        }
    }

    #[test]
    fn the_travel_value_joins_each_axis_and_indices_round_trip() {
        let m = reference_like_machine();
        let l = Lattice::parse("theta1=90, theta3=20", &m, &base()).unwrap();
        let t3: Vec<f64> = l.axes[1].values.iter().map(|v| v.to_degrees()).collect();
        assert!(t3.iter().any(|v| (v - 7.0).abs() < 1e-9), "{t3:?}");
        assert!(t3.windows(2).all(|w| w[1] > w[0]));
        let b = l.base_index();
        assert_eq!(l.pose(b), base());
        let mut idx = vec![0; 2];
        for i in 0..l.n_poses {
            l.indices(i, &mut idx);
            assert_eq!(l.index_of(&idx), i);
        }
    }

    #[test]
    fn bad_lattices_say_what_is_wrong() {
        let m = reference_like_machine();
        let e = |t: &str| Lattice::parse(t, &m, &base()).unwrap_err().to_string();
        assert!(e("theta1").contains("VAR=STEP"));
        assert!(e("phi=3").contains("`phi` is not a pose variable"));
        assert!(e("theta1=0").contains("outside (0, 360]"));
        assert!(e("theta1=5,theta1=6").contains("given twice"));
        assert!(e("theta2=5").contains("cannot move"));
    }

    #[test]
    fn moves_respect_the_rates_and_hold_is_offset_zero() {
        let m = reference_like_machine();
        let l = Lattice::parse("theta1=10,ext=0.5", &m, &base()).unwrap();
        let rates = BoomRates {
            theta1_rad_per_s: 10f64.to_radians(),
            theta2_rad_per_s: 1.0,
            theta3_rad_per_s: 1.0,
            theta4_rad_per_s: 1.0,
            ext_m_per_s: 0.25,
        };
        let mv = Moves::new(&l, &rates, 0.5).unwrap();
        assert!(mv.deltas[0].iter().all(|&d| d == 0));
        for to in 0..l.n_poses {
            assert_eq!(mv.arrival(to, 0), Some((to, 1)));
            for d in 0..mv.n_deltas() {
                let Some((from, n)) = mv.arrival(to, d) else {
                    continue;
                };
                let (a, b) = (l.pose(from), l.pose(to));
                let dt = n as f64 * 0.5;
                assert!((a.theta1_rad - b.theta1_rad).abs() <= rates.theta1_rad_per_s * dt + 1e-12);
                assert!((a.ext_m - b.ext_m).abs() <= rates.ext_m_per_s * dt + 1e-12);
                // One stage fewer would break a rate.
                if n > 1 {
                    let dt = (n - 1) as f64 * 0.5;
                    assert!(
                        (a.theta1_rad - b.theta1_rad).abs() > rates.theta1_rad_per_s * dt
                            || (a.ext_m - b.ext_m).abs() > rates.ext_m_per_s * dt
                    );
                }
            }
        }
    }
}
