//! Per sample, per pose: the soil-dependent outcome (immobilised, loss of longitudinal or
//! lateral mobility, rollover, total rolling resistance).
//!
//! Without coupled sinkage the wheel loads are the hard-surface statics and do not depend on
//! the soil: they are solved once per pose with `physics::solve_pose` ([`Study::new`]), and so
//! is rollover, which is then the same in every sample. Each sample then needs only the tire
//! response at those loads on its soil ([`super::curve`]), and the mobility margins from
//! `physics::mobility` exactly as `solve_pose` forms them. With `model.sinkage_in_statics` the
//! loads depend on the soil: every pose of every sample is solved with `solve_pose` on the
//! sampled soil (slow, exact), and rollover becomes soil-dependent.

use super::curve::{LoadBasis, Response};
use super::scatter::Scatter;
use crate::physics::mobility::{margin, ShearStrength};
use crate::physics::{solve_pose, Machine, Pose, SolveError, WheelId};

/// Outcome bits of one pose in one sample.
pub const IMMOBILISED: u8 = 1;
pub const LONGITUDINAL: u8 = 2;
pub const LATERAL: u8 = 4;
pub const ROLLOVER: u8 = 8;
/// The model refused the pose on this sample's soil (e.g. no root of eq. 10).
pub const FAILED: u8 = 16;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    #[error("pose {index} of the study: {source}")]
    Pose {
        index: usize,
        #[source]
        source: SolveError,
    },
}

/// The soil-independent part of one pose (hard-surface statics).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Nominal {
    loads_n: [f64; 4],
    rollover: bool,
    grade_abs_n: f64,
    side_abs_n: f64,
}

/// Where wheel w of pose p finds its response: tire index and load index, or unloaded.
type Slot = Option<(usize, usize)>;

/// A study: a machine, its soil's scatter and a list of poses, prepared for sampling.
pub struct Study<'a> {
    pub machine: &'a Machine,
    pub scatter: &'a Scatter,
    pub poses: Vec<Pose>,
    nominal: Vec<Nominal>,
    slots: Vec<[Slot; 4]>,
    /// Per tire of the machine, the positive loads it sees and their basis.
    bases: Vec<LoadBasis>,
}

/// What a study samples: per sample, the outcome at each of its points (poses or route stages).
pub trait Sampler: Sync {
    fn scatter(&self) -> &Scatter;
    fn machine(&self) -> &Machine;
    /// The boom pose of each point.
    fn poses(&self) -> &[Pose];
    fn sample(&self, sample: u64) -> SampleOutcome;
}

impl Sampler for Study<'_> {
    fn scatter(&self) -> &Scatter {
        self.scatter
    }
    fn machine(&self) -> &Machine {
        self.machine
    }
    fn poses(&self) -> &[Pose] {
        &self.poses
    }
    fn sample(&self, sample: u64) -> SampleOutcome {
        Study::sample(self, sample)
    }
}

/// One sample's outcome at every pose.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SampleOutcome {
    pub flags: Vec<u8>,
    /// Total rolling resistance (N); NaN where the pose failed.
    pub rx_n: Vec<f64>,
    /// Tires whose responses came from the series (the rest were solved load by load).
    pub series_tires: u32,
}

impl<'a> Study<'a> {
    /// Solves the poses on the nominal soil (loads, rollover, grade and side force).
    pub fn new(
        machine: &'a Machine,
        scatter: &'a Scatter,
        poses: Vec<Pose>,
    ) -> Result<Study<'a>, EvalError> {
        let mut nominal = Vec::with_capacity(poses.len());
        let mut slots = Vec::with_capacity(poses.len());
        let mut loads: Vec<Vec<f64>> = vec![Vec::new(); machine.tires.len()];
        for (index, pose) in poses.iter().enumerate() {
            let r = if machine.options.sinkage_in_statics {
                None
            } else {
                Some(
                    solve_pose(machine, pose)
                        .map_err(|source| EvalError::Pose { index, source })?,
                )
            };
            let Some(r) = r else {
                nominal.push(Nominal {
                    loads_n: [0.0; 4],
                    rollover: false,
                    grade_abs_n: 0.0,
                    side_abs_n: 0.0,
                });
                slots.push([None; 4]);
                continue;
            };
            let loads_n = r.wheels.each_ref().map(|w| w.normal_load_n);
            let mut s = [None; 4];
            for w in WheelId::ALL {
                let i = w.index();
                if loads_n[i] > 0.0 {
                    let t = machine.wheels[i].tire;
                    s[i] = Some((t, loads[t].len()));
                    loads[t].push(loads_n[i]);
                }
            }
            nominal.push(Nominal {
                loads_n,
                rollover: r.rollover,
                grade_abs_n: r.grade_force_n.abs(),
                side_abs_n: r.side_force_n.abs(),
            });
            slots.push(s);
        }
        Ok(Study {
            machine,
            scatter,
            poses,
            nominal,
            slots,
            bases: loads.into_iter().map(LoadBasis::new).collect(),
        })
    }

    /// Sample j's outcome at every pose.
    pub fn sample(&self, sample: u64) -> SampleOutcome {
        let soil = self.scatter.soil(&self.machine.soil, sample);
        if self.machine.options.sinkage_in_statics {
            return self.sample_coupled(soil);
        }
        let m = self.machine;
        let mut series_tires = 0;
        let mut resp: Vec<Result<Vec<Response>, ()>> = Vec::with_capacity(self.bases.len());
        for (t, b) in self.bases.iter().enumerate() {
            let mut out = Vec::new();
            match b.responses(
                &m.tires[t],
                &soil,
                &m.options,
                m.ground_clearance_m,
                &mut out,
            ) {
                Ok(used) => {
                    series_tires += used as u32;
                    resp.push(Ok(out));
                }
                // A load the model refuses on this soil: solve pose by pose below.
                Err(_) => resp.push(Err(())),
            }
        }
        let shear = ShearStrength::of(&soil);
        let n = self.poses.len();
        let mut flags = vec![0u8; n];
        let mut rx_n = vec![f64::NAN; n];
        for p in 0..n {
            let nom = &self.nominal[p];
            let mut r = [Response::default(); 4];
            let mut ok = true;
            for i in 0..4 {
                if let Some((t, k)) = self.slots[p][i] {
                    match &resp[t] {
                        Ok(v) => r[i] = v[k],
                        Err(()) => {
                            match crate::physics::terra::solve_tire(
                                &m.tires[t],
                                &soil,
                                nom.loads_n[i],
                                &m.options,
                                m.ground_clearance_m,
                            ) {
                                Ok(s) => {
                                    r[i] = Response {
                                        rolling_resistance_n: s.rolling_resistance_n,
                                        contact_area_m2: s.contact_area_m2,
                                        sinkage_m: s.sinkage_m,
                                    }
                                }
                                Err(_) => ok = false,
                            }
                        }
                    }
                }
            }
            if !ok {
                flags[p] = FAILED;
                continue;
            }
            let mut f = 0u8;
            let mut total = 0.0;
            let (mut driven_cap, mut all_cap) = (0.0, 0.0);
            for w in WheelId::ALL {
                let i = w.index();
                let tire = m.tire_of(w);
                if self.slots[p][i].is_some()
                    && r[i].sinkage_m > tire.radius_m().min(m.ground_clearance_m)
                {
                    f |= IMMOBILISED;
                }
                total += r[i].rolling_resistance_n;
                let cap = shear.capacity_n(r[i].contact_area_m2, nom.loads_n[i]);
                if m.wheels[i].driven {
                    driven_cap += cap;
                }
                all_cap += cap;
            }
            if margin(driven_cap, total + nom.grade_abs_n).is_some_and(|x| x < 1.0) {
                f |= LONGITUDINAL;
            }
            if margin(all_cap, nom.side_abs_n).is_some_and(|x| x < 1.0) {
                f |= LATERAL;
            }
            if nom.rollover {
                f |= ROLLOVER;
            }
            flags[p] = f;
            rx_n[p] = total;
        }
        SampleOutcome {
            flags,
            rx_n,
            series_tires,
        }
    }

    fn sample_coupled(&self, soil: crate::physics::Soil) -> SampleOutcome {
        let mut m = self.machine.clone();
        m.soil = soil;
        let (flags, rx_n) = self
            .poses
            .iter()
            .map(|pose| match solve_pose(&m, pose) {
                Ok(r) => (outcome_of(&r), r.total_rolling_resistance_n),
                Err(_) => (FAILED, f64::NAN),
            })
            .unzip();
        SampleOutcome {
            flags,
            rx_n,
            series_tires: 0,
        }
    }
}

/// The outcome bits of a direct solve (the reference the fast path must equal).
pub fn outcome_of(r: &crate::physics::PoseResult) -> u8 {
    let mut f = 0;
    if r.wheels.iter().any(|w| w.tire.immobilised) {
        f |= IMMOBILISED;
    }
    if r.longitudinal_margin.is_some_and(|x| x < 1.0) {
        f |= LONGITUDINAL;
    }
    if r.lateral_margin.is_some_and(|x| x < 1.0) {
        f |= LATERAL;
    }
    if r.rollover {
        f |= ROLLOVER;
    }
    f
}
