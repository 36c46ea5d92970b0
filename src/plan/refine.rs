//! Local refinement of a DP plan off the lattice (issue 13: "the chosen poses refined
//! locally").
//!
//! The DP's plan is a pose at every stage, linear in between (a half-stage point is the mean
//! of its two stage poses, as inside the DP's moves). The refinement moves each stage pose
//! continuously, one lattice variable at a time (coordinate search: a scan of the feasible
//! interval, then golden-section search around the best sample), within the joint limits and
//! within the rate limits to both neighbours' poses (`|x_k - x_k+1| <= rate x segment / speed`
//! for the segment's own length). Each candidate is evaluated by the same fast model as the
//! DP, at its stage point and the two half-stage points beside it; a candidate is taken only
//! when all three points meet the constraints and the goal strictly improves:
//!
//! - `min-energy` / `weighted`: the stage point's cost (the half points carry no energy);
//! - `max-margin`: first raise the bottleneck (at stages whose local least score is the
//!   route's least, the local least score), then, with the new bottleneck as the floor, the
//!   energy.
//!
//! Stages of one parity depend only on the other parity's poses, so each sweep updates the
//! even stages, then the odd ones, in parallel; every accepted change improves the whole
//! plan's objective (or keeps it and improves the energy), so the refined plan is never worse
//! than the DP's in the fast model. The caller re-solves it directly
//! ([`super::verify::verify`]) and keeps the DP plan if the direct check finds a constraint
//! broken.

use rayon::prelude::*;
use serde::Serialize;

use super::dp::Cost;
use super::fast::posed;
use super::lattice::lerp_pose;
use super::problem::Model;
use super::{cost_of, Goal};
use crate::physics::{Pose, PoseVar};
use crate::scenario::plan::BoomRates;
use crate::sweep::interference::Interference;

/// Uniform samples of a variable's feasible interval before the golden-section search.
pub(crate) const SCAN_SAMPLES: usize = 9;
/// Golden-section iterations around the best sample.
pub(crate) const GOLDEN_ITERATIONS: usize = 14;

/// A plan's value in the fast model, as the refinement sees it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Value {
    /// Work against rolling resistance and grade over the stages (J).
    pub energy_j: f64,
    /// The goal's objective: the summed cost (J) or the bottleneck score.
    pub objective: f64,
    /// The least score over the plan's points.
    pub bottleneck: f64,
}

/// What the refinement did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Refinement {
    /// Sweeps run (both phases of max-margin together; a phase stops when a sweep changes
    /// nothing).
    pub sweeps: usize,
    /// Candidates evaluated (each: a stage point and two half-stage points).
    pub candidates: usize,
    /// Stages whose pose the refinement changed.
    pub stages_moved: usize,
    /// The DP plan's objective value and constraint state.
    pub dp: Value,
    /// The refined plan's.
    pub refined: Value,
    /// The improvement in the goal's objective: J saved (min-energy, weighted) or the score
    /// raised (max-margin), never negative.
    pub gain: f64,
    /// The largest share of a joint's rate that any segment of the refined plan uses.
    pub max_rate_use: f64,
    /// False where the direct check found a constraint broken on the refined plan and the
    /// DP plan was kept.
    pub accepted: bool,
    /// Why the refinement was not kept or did nothing, if so.
    pub note: Option<String>,
    /// Time spent, s.
    pub time_s: f64,
}

/// One free variable: its limits and rate.
#[derive(Debug, Clone, Copy)]
struct Var {
    var: PoseVar,
    lo: f64,
    hi: f64,
    rate: f64,
}

/// The refinement's evaluation of stage poses.
pub(crate) struct Refiner<'a> {
    model: &'a Model<'a>,
    interference: &'a Interference,
    goal: Goal,
    weight_margin_n: f64,
    vars: Vec<Var>,
    /// Time between stage `k` and `k + 1` (s).
    seg_dt_s: Vec<f64>,
}

fn strictly_less(a: f64, b: f64) -> bool {
    a < b - 1e-12 * (1.0 + b.abs())
}

impl<'a> Refiner<'a> {
    pub fn new(
        model: &'a Model<'a>,
        interference: &'a Interference,
        goal: Goal,
        weight_margin_n: f64,
        rates: &BoomRates,
        speed_m_per_s: f64,
    ) -> Refiner<'a> {
        let limits = &model.fast.machine.boom.limits;
        let vars = model
            .lattice
            .axes
            .iter()
            .map(|a| {
                let [lo, hi] = limits.get(a.var);
                Var {
                    var: a.var,
                    lo,
                    hi,
                    rate: rates.get(a.var),
                }
            })
            .collect();
        let seg_dt_s = model
            .stages
            .distance_m
            .windows(2)
            .map(|w| (w[1] - w[0]) / speed_m_per_s)
            .collect();
        Refiner {
            model,
            interference,
            goal,
            weight_margin_n,
            vars,
            seg_dt_s,
        }
    }

    fn stage_point(&self, k: usize, x: &Pose) -> Cost {
        let p = posed(self.model.fast.machine, self.interference, x);
        self.model.stage_cost(k, &p)
    }

    fn half_point(&self, k: usize, a: &Pose, b: &Pose) -> Cost {
        let p = posed(
            self.model.fast.machine,
            self.interference,
            &lerp_pose(a, b, 0.5),
        );
        self.model.half_cost(k, &p)
    }

    fn cost(&self, c: &Cost) -> f64 {
        match self.goal {
            Goal::MaxMargin => c.energy_j,
            g => cost_of(g, self.weight_margin_n)(c),
        }
    }

    /// `(cost of the stage point, least score of the three points)` of pose `x` at stage `k`
    /// between the neighbours in `poses`; `None` where a point breaks a constraint or the
    /// score floor.
    fn local(&self, poses: &[Pose], k: usize, x: &Pose, floor: f64) -> Option<(f64, f64)> {
        let ok = |c: &Cost| c.flags == 0 && c.score >= floor;
        let s = self.stage_point(k, x);
        if !ok(&s) {
            return None;
        }
        let mut least = s.score;
        if k > 0 {
            let h = self.half_point(k - 1, &poses[k - 1], x);
            if !ok(&h) {
                return None;
            }
            least = least.min(h.score);
        }
        if k + 1 < poses.len() {
            let h = self.half_point(k, x, &poses[k + 1]);
            if !ok(&h) {
                return None;
            }
            least = least.min(h.score);
        }
        Some((self.cost(&s), least))
    }

    /// The plan's value (`None` where a point breaks a constraint).
    pub fn value(&self, poses: &[Pose]) -> Option<Value> {
        let (v, ok) = self.evaluate(poses);
        ok.then_some(v)
    }

    /// The plan's value over all its points, and whether every point meets the constraints.
    pub(crate) fn evaluate(&self, poses: &[Pose]) -> (Value, bool) {
        let n = poses.len();
        let mut energy = 0.0;
        let mut cost = 0.0;
        let mut least = f64::INFINITY;
        let mut ok = true;
        for k in 0..n {
            let s = self.stage_point(k, &poses[k]);
            ok &= s.flags == 0;
            energy += s.energy_j;
            cost += self.cost(&s);
            least = least.min(s.score);
            if k + 1 < n {
                let h = self.half_point(k, &poses[k], &poses[k + 1]);
                ok &= h.flags == 0;
                least = least.min(h.score);
            }
        }
        let v = Value {
            energy_j: energy,
            objective: if self.goal == Goal::MaxMargin {
                least
            } else {
                cost
            },
            bottleneck: least,
        };
        (v, ok)
    }

    /// The largest share of a rate any segment uses.
    pub fn max_rate_use(&self, poses: &[Pose]) -> f64 {
        let mut m: f64 = 0.0;
        for (k, w) in poses.windows(2).enumerate() {
            for v in &self.vars {
                let d = (w[1].get(v.var) - w[0].get(v.var)).abs();
                m = m.max(d / (v.rate * self.seg_dt_s[k]));
            }
        }
        m
    }

    /// The interval stage `k`'s variable `j` may take between its neighbours.
    fn interval(&self, poses: &[Pose], k: usize, j: usize) -> Option<(f64, f64)> {
        let v = self.vars[j];
        let (mut lo, mut hi) = (v.lo, v.hi);
        if k > 0 {
            let r = v.rate * self.seg_dt_s[k - 1];
            let x = poses[k - 1].get(v.var);
            lo = lo.max(x - r);
            hi = hi.min(x + r);
        }
        if k + 1 < poses.len() {
            let r = v.rate * self.seg_dt_s[k];
            let x = poses[k + 1].get(v.var);
            lo = lo.max(x - r);
            hi = hi.min(x + r);
        }
        (lo <= hi).then_some((lo, hi))
    }

    /// One coordinate search at stage `k` over every variable: the improved pose, if any, and
    /// the candidates evaluated. `objective` maps a local `(cost, least score)` to a value to
    /// lower.
    fn improve(
        &self,
        poses: &[Pose],
        k: usize,
        floor: f64,
        objective: &(dyn Fn((f64, f64)) -> f64 + Sync),
    ) -> (Option<Pose>, usize) {
        let mut x = poses[k];
        let Some(mut best) = self.local(poses, k, &x, floor).map(objective) else {
            return (None, 1);
        };
        let mut evals = 1;
        let mut moved = false;
        for j in 0..self.vars.len() {
            let Some((lo, hi)) = self.interval(poses, k, j) else {
                continue;
            };
            if !(hi > lo) {
                continue;
            }
            let var = self.vars[j].var;
            let mut at = |t: f64| {
                evals += 1;
                let mut c = x;
                c.set(var, t);
                self.local(poses, k, &c, floor).map(objective)
            };
            let step = (hi - lo) / (SCAN_SAMPLES - 1) as f64;
            let mut best_t = None;
            let mut best_here = best;
            for i in 0..SCAN_SAMPLES {
                let t = if i + 1 == SCAN_SAMPLES {
                    hi
                } else {
                    lo + step * i as f64
                };
                if let Some(f) = at(t) {
                    if strictly_less(f, best_here) {
                        best_here = f;
                        best_t = Some(t);
                    }
                }
            }
            // Golden section around the best sample (or the current value).
            let centre = best_t.unwrap_or(x.get(var)).clamp(lo, hi);
            let (mut a, mut b) = ((centre - step).max(lo), (centre + step).min(hi));
            const G: f64 = 0.618_033_988_749_894_8;
            let inf = f64::INFINITY;
            let mut c = b - G * (b - a);
            let mut d = a + G * (b - a);
            let mut fc = at(c).unwrap_or(inf);
            let mut fd = at(d).unwrap_or(inf);
            for _ in 0..GOLDEN_ITERATIONS {
                for (t, f) in [(c, fc), (d, fd)] {
                    if strictly_less(f, best_here) {
                        best_here = f;
                        best_t = Some(t);
                    }
                }
                if fc <= fd {
                    b = d;
                    d = c;
                    fd = fc;
                    c = b - G * (b - a);
                    fc = at(c).unwrap_or(inf);
                } else {
                    a = c;
                    c = d;
                    fc = fd;
                    d = a + G * (b - a);
                    fd = at(d).unwrap_or(inf);
                }
            }
            for (t, f) in [(c, fc), (d, fd)] {
                if strictly_less(f, best_here) {
                    best_here = f;
                    best_t = Some(t);
                }
            }
            if let Some(t) = best_t {
                x.set(var, t);
                best = best_here;
                moved = true;
            }
        }
        (moved.then_some(x), evals)
    }

    /// One red-black sweep: the even stages, then the odd ones, each in parallel; only the
    /// stages `select` picks. Returns the candidates evaluated and the stages changed.
    fn sweep(
        &self,
        poses: &mut [Pose],
        floor: f64,
        select: &(dyn Fn(usize) -> bool + Sync),
        objective: &(dyn Fn((f64, f64)) -> f64 + Sync),
    ) -> (usize, usize) {
        let mut evals = 0;
        let mut changed = 0;
        for parity in 0..2 {
            let snapshot: &[Pose] = poses;
            let found: Vec<(usize, Option<Pose>, usize)> = (0..poses.len())
                .into_par_iter()
                .filter(|k| k % 2 == parity && select(*k))
                .map(|k| {
                    let (p, e) = self.improve(snapshot, k, floor, objective);
                    (k, p, e)
                })
                .collect();
            for (k, p, e) in found {
                evals += e;
                if let Some(p) = p {
                    poses[k] = p;
                    changed += 1;
                }
            }
        }
        (evals, changed)
    }

    /// The local least score at every stage (its stage point and the half points beside it).
    fn local_least(&self, poses: &[Pose]) -> Vec<f64> {
        (0..poses.len())
            .into_par_iter()
            .map(|k| {
                self.local(poses, k, &poses[k], f64::NEG_INFINITY)
                    .map_or(f64::NEG_INFINITY, |v| v.1)
            })
            .collect()
    }

    /// Refines `poses` in place over at most `sweeps` sweeps per phase (a phase ends early
    /// when a sweep changes nothing); `tick` once per sweep. Returns the values before and
    /// after, the candidates evaluated and the sweeps run; `None` (and the poses untouched)
    /// where the DP plan itself does not pass in this evaluation.
    pub fn refine(
        &self,
        poses: &mut [Pose],
        sweeps: usize,
        tick: &(dyn Fn() + Sync),
    ) -> Option<(Value, Value, usize, usize)> {
        let before = self.value(poses)?;
        let (mut evals, mut run) = (0, 0);
        let all = |_: usize| true;
        let minimise_cost = |v: (f64, f64)| v.0;
        if self.goal == Goal::MaxMargin {
            let raise = |v: (f64, f64)| -v.1;
            for _ in 0..sweeps {
                let least = self.local_least(poses);
                let b = least.iter().copied().fold(f64::INFINITY, f64::min);
                let at_bottleneck = |k: usize| !strictly_less(b, least[k]);
                let (e, changed) = self.sweep(poses, f64::NEG_INFINITY, &at_bottleneck, &raise);
                evals += e;
                run += 1;
                tick();
                if changed == 0 {
                    break;
                }
            }
        }
        let floor = if self.goal == Goal::MaxMargin {
            self.value(poses)?.bottleneck
        } else {
            f64::NEG_INFINITY
        };
        for _ in 0..sweeps {
            let (e, changed) = self.sweep(poses, floor, &all, &minimise_cost);
            evals += e;
            run += 1;
            tick();
            if changed == 0 {
                break;
            }
        }
        let after = self.value(poses)?;
        Some((before, after, evals, run))
    }

    /// The gain of `after` over `before` in the goal's objective.
    pub fn gain(&self, before: &Value, after: &Value) -> f64 {
        match self.goal {
            Goal::MaxMargin => after.objective - before.objective,
            _ => before.objective - after.objective,
        }
    }
}
