//! The advisor: the pose that best meets a goal (least rolling resistance, most load on the
//! driven wheels, or the largest stability margin) subject to a minimum stability margin, the
//! joint limits, no interference and, optionally, where the bucket must be.
//!
//! Search: every pose of the grid through the fast kernel (the same evaluation as the sweep),
//! keeping the best feasible pose; then a local pattern search around it on the direct model
//! (`solve_pose` and the per-pose interference test), with steps halving from the grid step to
//! 1/16 of it, accepting only feasible improvements; the answer is finally re-solved with
//! `physics::solve_pose`, and what is printed comes from that solve.

use std::time::Instant;

use glam::DVec3;
use indicatif::ProgressBar;
use rayon::prelude::*;
use serde::Serialize;

use super::grid::{GridError, GridSpec, PoseGrid};
use super::interference::Interference;
use super::kernel::{bucket_of, Kernel, KernelError, Status};
use crate::physics::kinematics::forward;
use crate::physics::{solve_pose, Machine, Pose, PoseResult, PoseVar, SolveError};

/// What to optimise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Goal {
    /// Least total rolling resistance.
    MinResistance,
    /// Most normal load on the driven wheels.
    MaxTraction,
    /// Largest stability margin.
    MaxStability,
}

impl Goal {
    /// What the objective measures, with its unit and which way is better.
    pub fn describe(self) -> &'static str {
        match self {
            Goal::MinResistance => "total rolling resistance (N), lower is better",
            Goal::MaxTraction => "load on the driven wheels (N), higher is better",
            Goal::MaxStability => "stability margin (m), higher is better",
        }
    }

    /// The objective as a number to maximise.
    fn score(self, rx_n: f64, driven_load_n: f64, margin_m: f64) -> f64 {
        match self {
            Goal::MinResistance => -rx_n,
            Goal::MaxTraction => driven_load_n,
            Goal::MaxStability => margin_m,
        }
    }

    /// The objective in its own sign (what is printed).
    pub fn value(self, score: f64) -> f64 {
        match self {
            Goal::MinResistance => -score,
            _ => score,
        }
    }
}

/// Where the bucket must be.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BucketTarget {
    /// The bucket centre wanted, truck frame x, y, z, m.
    pub at_in_truck_m: [f64; 3],
    /// How far from it the bucket may be, m (> 0).
    pub tolerance_m: f64,
}

/// What the advised pose must meet.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Constraints {
    /// Least stability margin (m).
    pub min_margin_m: f64,
    /// Least bucket height above the ground plane (m).
    pub bucket_height_min_m: Option<f64>,
    /// Where the bucket must be, if anywhere.
    pub bucket_at: Option<BucketTarget>,
}

impl Constraints {
    fn bucket_ok(&self, b: DVec3) -> bool {
        self.bucket_height_min_m.is_none_or(|h| b.z >= h)
            && self
                .bucket_at
                .is_none_or(|t| (b - DVec3::from(t.at_in_truck_m)).length() <= t.tolerance_m)
    }
}

/// Why advice could not be given.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AdviseError {
    /// The grid could not be built.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// The sweep kernel could not be built.
    #[error(transparent)]
    Kernel(#[from] KernelError),
    /// The chosen pose could not be solved directly.
    #[error("solving the chosen pose: {0}")]
    Solve(#[from] SolveError),
    /// `--min-margin-m` outside [-10, 10] m or not finite; the value given.
    #[error("--min-margin-m must be a finite length in [-10, 10] m, got {0}")]
    BadMargin(f64),
    /// `--bucket-height-min-m` not finite; the value given.
    #[error("--bucket-height-min-m must be finite, got {0}")]
    BadHeight(f64),
    /// `--bucket-tol-m` not above 0 or not finite; the value given.
    #[error("--bucket-tol-m must be a finite length > 0, got {0}")]
    BadTolerance(f64),
    /// No grid pose meets the constraints.
    #[error("no pose on the grid meets the constraints (margin >= {min_margin_m} m{extra}); relax them or refine the grid")]
    Infeasible {
        /// The least margin asked for, m.
        min_margin_m: f64,
        /// The other constraints, as text (empty without).
        extra: String,
    },
}

/// One pose as the advisor reports it, from `solve_pose`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseReport {
    /// Turntable rotation, deg.
    pub theta1_deg: f64,
    /// Riser angle from horizontal, deg.
    pub theta2_deg: f64,
    /// Boom articulation angle, deg.
    pub theta3_deg: f64,
    /// Bucket articulation angle, deg.
    pub theta4_deg: f64,
    /// Extension, m.
    pub ext_m: f64,
    /// Normal load of each wheel, N, in `WheelId::ALL` order.
    pub wheel_loads_n: [f64; 4],
    /// Whether each wheel touches the ground.
    pub in_contact: [bool; 4],
    /// Sum of the wheels' rolling resistance, N.
    pub total_rolling_resistance_n: f64,
    /// Normal load on the driven wheels, N.
    pub driven_load_n: f64,
    /// Stability margin, m.
    pub stability_margin_m: f64,
    /// Whether the pose rolls over.
    pub rollover: bool,
    /// Longitudinal mobility margin; `None`: unbounded (no demand).
    pub longitudinal_margin: Option<f64>,
    /// Lateral mobility margin; `None`: unbounded (no side force).
    pub lateral_margin: Option<f64>,
    /// Bucket centre in the truck frame, m.
    pub bucket_in_truck_m: [f64; 3],
    /// Whether boom, truck or ground interfere.
    pub interfering: bool,
    /// The goal's objective at this pose, in its own unit and sign (N or m).
    pub objective: f64,
    /// Whether this pose meets the constraints.
    pub feasible: bool,
}

/// What `advise` found: the current pose and the advised one, both solved directly.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Advice {
    /// The goal.
    pub goal: Goal,
    /// What the objective measures, with its unit.
    pub objective: &'static str,
    /// The constraints applied.
    pub constraints: Constraints,
    /// The current pose (the scenario's).
    pub current: PoseReport,
    /// The best pose found that meets the constraints.
    pub advised: PoseReport,
    /// advised - current objective (positive is better for max goals, negative for min).
    pub gain: f64,
    /// Relative gain, |gain| / |current objective|, signed so that > 0 is an improvement.
    pub relative_improvement: Option<f64>,
    /// Grid poses searched.
    pub poses_searched: u64,
    /// Grid poses that meet the constraints.
    pub poses_feasible: u64,
    /// Direct solves of the local refinement around the best grid pose (the first one included).
    pub refinement_evaluations: usize,
    /// Wall time, s.
    pub elapsed_s: f64,
}

/// How to advise.
#[derive(Debug, Clone, Copy)]
pub struct AdviseOptions {
    /// What to optimise.
    pub goal: Goal,
    /// What the pose must meet.
    pub constraints: Constraints,
    /// The grid searched (its angle and extension steps).
    pub grid: GridSpec,
    /// Whether to draw a progress bar.
    pub progress: bool,
}

/// A point as `--bucket-at` takes it: `x, y, z` (metres).
pub fn point_text(p: [f64; 3]) -> String {
    p.map(|c| c.to_string()).join(", ")
}

fn driven_load(machine: &Machine, loads: [f64; 4]) -> f64 {
    (0..4)
        .filter(|&i| machine.wheels[i].driven)
        .map(|i| loads[i])
        .sum()
}

/// The direct model at one pose: (score, report), the score `None` where infeasible.
fn evaluate(
    machine: &Machine,
    interference: &Interference,
    goal: Goal,
    c: &Constraints,
    pose: &Pose,
) -> Result<(Option<f64>, PoseReport), SolveError> {
    let r: PoseResult = solve_pose(machine, pose)?;
    let boom = forward(&machine.boom, pose);
    let interfering = !interference.pose_hits(&boom).is_empty();
    let bucket = bucket_of(&boom);
    let loads = std::array::from_fn(|i| r.wheels[i].normal_load_n);
    let driven = driven_load(machine, loads);
    let margin = r.stability.margin_m;
    let score = goal.score(r.total_rolling_resistance_n, driven, margin);
    let feasible = !interfering && !r.rollover && margin >= c.min_margin_m && c.bucket_ok(bucket);
    let report = PoseReport {
        theta1_deg: pose.theta1_rad.to_degrees(),
        theta2_deg: pose.theta2_rad.to_degrees(),
        theta3_deg: pose.theta3_rad.to_degrees(),
        theta4_deg: pose.theta4_rad.to_degrees(),
        ext_m: pose.ext_m,
        wheel_loads_n: loads,
        in_contact: std::array::from_fn(|i| r.wheels[i].in_contact),
        total_rolling_resistance_n: r.total_rolling_resistance_n,
        driven_load_n: driven,
        stability_margin_m: margin,
        rollover: r.rollover,
        longitudinal_margin: r.longitudinal_margin,
        lateral_margin: r.lateral_margin,
        bucket_in_truck_m: bucket.to_array(),
        interfering,
        objective: goal.value(score),
        feasible,
    };
    Ok((feasible.then_some(score), report))
}

fn validate(c: &Constraints) -> Result<(), AdviseError> {
    if !(c.min_margin_m.is_finite() && c.min_margin_m.abs() <= 10.0) {
        return Err(AdviseError::BadMargin(c.min_margin_m));
    }
    if let Some(h) = c.bucket_height_min_m.filter(|h| !h.is_finite()) {
        return Err(AdviseError::BadHeight(h));
    }
    if let Some(t) = c.bucket_at {
        if !(t.tolerance_m.is_finite() && t.tolerance_m > 0.0)
            || t.at_in_truck_m.iter().any(|x| !x.is_finite())
        {
            return Err(AdviseError::BadTolerance(t.tolerance_m));
        }
    }
    Ok(())
}

/// Best feasible grid pose: (score, flat index), ties to the smaller index.
fn grid_search(
    kernel: &Kernel,
    machine: &Machine,
    opts: &AdviseOptions,
    pb: &ProgressBar,
) -> (Option<(f64, u64)>, u64) {
    let grid = kernel.grid;
    let n = grid.n_outer();
    let chunks = (rayon::current_num_threads() as u64 * 16).clamp(1, n.max(1));
    let driven: Vec<usize> = (0..4).filter(|&i| machine.wheels[i].driven).collect();
    let c = opts.constraints;
    let results: Vec<(Option<(f64, u64)>, u64)> = (0..chunks)
        .into_par_iter()
        .map(|k| {
            let (a, b) = (n * k / chunks, n * (k + 1) / chunks);
            let mut scratch = kernel.scratch();
            let mut best: Option<(f64, u64)> = None;
            let mut feasible = 0u64;
            for o in a..b {
                let buf = kernel.outer(o, &mut scratch);
                for j in 0..grid.n_theta1() {
                    if buf.status[j] != Status::Ok
                        || buf.rollover[j]
                        || buf.margin_m[j] < c.min_margin_m
                    {
                        continue;
                    }
                    if (c.bucket_height_min_m.is_some() || c.bucket_at.is_some())
                        && !c.bucket_ok(kernel.bucket_at(buf, j))
                    {
                        continue;
                    }
                    feasible += 1;
                    let dl: f64 = driven.iter().map(|&i| buf.load_n[i][j]).sum();
                    let s = opts.goal.score(buf.rx_n[j], dl, buf.margin_m[j]);
                    let idx = o * grid.n_theta1() as u64 + j as u64;
                    if best.is_none_or(|(bs, _)| s > bs) {
                        best = Some((s, idx));
                    }
                }
                pb.inc(1);
            }
            (best, feasible)
        })
        .collect();
    let mut best: Option<(f64, u64)> = None;
    let mut feasible = 0;
    for (b, f) in results {
        feasible += f;
        if let Some((s, i)) = b {
            if best.is_none_or(|(bs, bi)| s > bs || (s == bs && i < bi)) {
                best = Some((s, i));
            }
        }
    }
    (best, feasible)
}

/// The pose of the grid, refined off it, that best meets `opts.goal` under its constraints, with
/// the `current` pose for comparison.
pub fn advise(
    machine: &Machine,
    current: &Pose,
    opts: AdviseOptions,
) -> Result<Advice, AdviseError> {
    let t0 = Instant::now();
    validate(&opts.constraints)?;
    let grid = PoseGrid::new(machine, opts.grid)?;
    let kernel = Kernel::new(machine, &grid)?;
    let pb = if opts.progress {
        ProgressBar::with_draw_target(
            Some(grid.n_outer()),
            indicatif::ProgressDrawTarget::stderr(),
        )
    } else {
        ProgressBar::hidden()
    };
    let (best, feasible) = grid_search(&kernel, machine, &opts, &pb);
    pb.finish_and_clear();
    let interference = &kernel.interference;
    let c = opts.constraints;
    let (_, current_report) = evaluate(machine, interference, opts.goal, &c, current)?;
    let Some((_, index)) = best else {
        let mut extra = String::new();
        if let Some(h) = c.bucket_height_min_m {
            extra += &format!(", bucket height >= {h} m");
        }
        if let Some(t) = c.bucket_at {
            extra += &format!(
                ", bucket within {} m of ({}) m in the truck frame",
                t.tolerance_m,
                point_text(t.at_in_truck_m)
            );
        }
        return Err(AdviseError::Infeasible {
            min_margin_m: c.min_margin_m,
            extra,
        });
    };
    // Local pattern search on the direct model.
    let mut pose = grid.pose_of_index(index);
    let (mut score, _) = evaluate(machine, interference, opts.goal, &c, &pose)?;
    let limits = machine.boom.limits;
    let vars: Vec<PoseVar> = PoseVar::ALL
        .into_iter()
        .filter(|&v| {
            let [lo, hi] = limits.get(v);
            hi > lo
        })
        .collect();
    let mut evaluations = 1;
    for level in 0..5 {
        let f = 0.5f64.powi(level);
        let mut improved = true;
        while improved {
            improved = false;
            for &v in &vars {
                let step = f * if v.is_angle() {
                    opts.grid.step_deg.to_radians()
                } else {
                    opts.grid.ext_step_m
                };
                for dir in [-1.0, 1.0] {
                    let [lo, hi] = limits.get(v);
                    let mut trial = pose;
                    trial.set(v, (pose.get(v) + dir * step).clamp(lo, hi));
                    if trial == pose {
                        continue;
                    }
                    evaluations += 1;
                    // A pose the model refuses is simply not taken.
                    let Ok((s, _)) = evaluate(machine, interference, opts.goal, &c, &trial) else {
                        continue;
                    };
                    if let (Some(s), Some(b)) = (s, score) {
                        if s > b {
                            pose = trial;
                            score = Some(s);
                            improved = true;
                        }
                    }
                }
            }
        }
    }
    let (_, advised) = evaluate(machine, interference, opts.goal, &c, &pose)?;
    let gain = advised.objective - current_report.objective;
    let better = match opts.goal {
        Goal::MinResistance => -gain,
        _ => gain,
    };
    let relative_improvement =
        (current_report.objective != 0.0).then(|| better / current_report.objective.abs());
    Ok(Advice {
        goal: opts.goal,
        objective: opts.goal.describe(),
        constraints: c,
        current: current_report,
        advised,
        gain,
        relative_improvement,
        poses_searched: grid.n_poses(),
        poses_feasible: feasible,
        refinement_evaluations: evaluations,
        elapsed_s: t0.elapsed().as_secs_f64(),
    })
}
