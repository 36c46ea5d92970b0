//! The study's report from its merged state: per pose, the probability of each event with its
//! 95% Wilson interval and the percentiles of total rolling resistance; the worst poses; and
//! the convergence report (standard error against samples, samples for a requested width).

use serde::Serialize;

use super::eval::{FAILED, IMMOBILISED, LATERAL, LONGITUDINAL, ROLLOVER};
use super::state::{EventCounts, StudyState};
use super::stats::{percentile_sorted, samples_for_half_width, wilson, Probability};
use crate::physics::Pose;
use crate::report::PoseRecord;

/// Percentiles of the total rolling resistance at one pose (nearest rank), `None` where the
/// per-sample rows were not kept (a study over more than
/// `MAX_PER_SAMPLE` pose-samples).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RxStats {
    /// Mean, N.
    pub mean_n: Option<f64>,
    /// 5th percentile, N.
    pub p5_n: Option<f64>,
    /// Median, N.
    pub p50_n: Option<f64>,
    /// 95th percentile, N.
    pub p95_n: Option<f64>,
}

/// One pose's result (one CSV row: `pose_theta1_deg`, `immobilised_probability`, ...).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseUncertainty {
    /// The pose's index in the study, from 0.
    pub pose_index: usize,
    /// The pose, user units.
    pub pose: PoseRecord,
    /// The stage's route distance (m) for `--over route`, else `null`.
    pub route_distance_m: Option<f64>,
    /// Samples where the model solved the pose (the probabilities' denominator).
    pub samples: u64,
    /// Samples the model refused at this pose.
    pub failed: u64,
    /// Probability that a wheel sinks past its limit.
    pub immobilised: Probability,
    /// Probability that the longitudinal mobility margin is below 1.
    pub longitudinal_mobility_lost: Probability,
    /// Probability that the lateral mobility margin is below 1.
    pub lateral_mobility_lost: Probability,
    /// Probability of rollover.
    pub rollover: Probability,
    /// Total rolling resistance over the samples, N.
    pub total_rolling_resistance_n: RxStats,
}

/// The events, in report order, with their outcome bit.
pub(crate) const EVENTS: [(&str, u8); 4] = [
    ("immobilised", IMMOBILISED),
    ("longitudinal_mobility_lost", LONGITUDINAL),
    ("lateral_mobility_lost", LATERAL),
    ("rollover", ROLLOVER),
];

fn count_of(c: &EventCounts, bit: u8) -> u64 {
    match bit {
        IMMOBILISED => c.immobilised,
        LONGITUDINAL => c.longitudinal_mobility_lost,
        LATERAL => c.lateral_mobility_lost,
        _ => c.rollover,
    }
}

/// One row of the convergence table: at the first `samples` samples, the largest standard
/// error and Wilson half-width over the poses, per event, and of the mean R_x.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConvergenceRow {
    /// Samples counted (the first `samples` of the study).
    pub samples: u64,
    /// Largest standard error of the immobilisation probability over the poses.
    pub immobilised_max_standard_error: f64,
    /// Largest standard error of the longitudinal-mobility-loss probability.
    pub longitudinal_mobility_lost_max_standard_error: f64,
    /// Largest standard error of the lateral-mobility-loss probability.
    pub lateral_mobility_lost_max_standard_error: f64,
    /// Largest standard error of the rollover probability.
    pub rollover_max_standard_error: f64,
    /// Largest 95% Wilson half-width over poses and events.
    pub max_wilson_half_width: f64,
    /// Largest standard error of the mean total R_x over the poses (N).
    pub rx_mean_max_standard_error_n: f64,
}

/// Samples needed for a 95% half-width of `half_width_requested` on every pose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SamplesNeeded {
    /// The 95% half-width asked for (`--target-half-width`), a probability.
    pub half_width_requested: f64,
    /// At the estimated probabilities (the pose and event nearest 1/2 decides).
    pub at_estimates: u64,
    /// Whatever the probabilities (p = 1/2).
    pub worst_case: u64,
}

/// The worst pose of one event.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorstPose {
    /// The event's key (`immobilised`, `rollover`, ...).
    pub event: &'static str,
    /// The pose's index, from 0.
    pub pose_index: usize,
    /// The pose, user units.
    pub pose: PoseRecord,
    /// The event's probability there.
    pub probability: Probability,
}

/// `summary.json` of an uncertainty study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The scenario's name.
    pub scenario: String,
    /// What the poses are (`fig4`, `pose-grid`, `route`).
    pub over: &'static str,
    /// Samples drawn.
    pub samples: u64,
    /// The random seed.
    pub seed: u64,
    /// Poses studied.
    pub poses_total: usize,
    /// Pose-samples the model refused.
    pub failed_total: u64,
    /// Rollover varies with the soil only with `model.sinkage_in_statics`.
    pub rollover_soil_dependent: bool,
    /// The pose with the highest probability of each event.
    pub worst: Vec<WorstPose>,
    /// Standard errors at growing sample counts.
    pub convergence: Vec<ConvergenceRow>,
    /// Samples needed for the requested half-width.
    pub samples_needed: SamplesNeeded,
    /// Tire responses per sample and tire from the Chebyshev series, and solved load by load.
    pub tire_series: u64,
    /// Tire responses solved load by load (samples x tires), where the series does not apply.
    pub tire_exact: u64,
    /// Every pose's result, in pose order.
    pub poses: Vec<PoseUncertainty>,
}

fn pose_of(p: &[f64; 5]) -> Pose {
    Pose {
        theta1_rad: p[0],
        theta2_rad: p[1],
        theta3_rad: p[2],
        theta4_rad: p[3],
        ext_m: p[4],
    }
}

/// The report of a whole (merged or unsharded) state.
pub fn summarise(s: &StudyState, half_width: f64) -> Summary {
    let n_poses = s.poses.len();
    let rows = s.rows();
    let mut poses = Vec::with_capacity(n_poses);
    for p in 0..n_poses {
        let c = &s.counts[p];
        let n = s.covered() - c.failed;
        let rx = match &rows {
            Some((flags, rx)) => {
                let mut v: Vec<f64> = (0..s.covered() as usize)
                    .map(|j| j * n_poses + p)
                    .filter(|&k| flags[k] & FAILED == 0)
                    .map(|k| rx[k])
                    .collect();
                v.sort_by(f64::total_cmp);
                let mean = (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
                RxStats {
                    mean_n: mean,
                    p5_n: (!v.is_empty()).then(|| percentile_sorted(&v, 5.0)),
                    p50_n: (!v.is_empty()).then(|| percentile_sorted(&v, 50.0)),
                    p95_n: (!v.is_empty()).then(|| percentile_sorted(&v, 95.0)),
                }
            }
            None => RxStats {
                mean_n: (n > 0).then(|| s.rx_sum_micro_n[p] as f64 * 1e-6 / n as f64),
                p5_n: None,
                p50_n: None,
                p95_n: None,
            },
        };
        poses.push(PoseUncertainty {
            pose_index: p,
            pose: PoseRecord::from(&pose_of(&s.poses[p])),
            route_distance_m: s.route_m.as_ref().map(|r| r[p]),
            samples: n,
            failed: c.failed,
            immobilised: wilson(c.immobilised, n),
            longitudinal_mobility_lost: wilson(c.longitudinal_mobility_lost, n),
            lateral_mobility_lost: wilson(c.lateral_mobility_lost, n),
            rollover: wilson(c.rollover, n),
            total_rolling_resistance_n: rx,
        });
    }
    let worst = EVENTS
        .iter()
        .filter_map(|&(event, bit)| {
            let (i, c) = s
                .counts
                .iter()
                .enumerate()
                // Ties: the first pose.
                .max_by(|a, b| {
                    count_of(a.1, bit)
                        .cmp(&count_of(b.1, bit))
                        .then(b.0.cmp(&a.0))
                })?;
            Some(WorstPose {
                event,
                pose_index: i,
                pose: PoseRecord::from(&pose_of(&s.poses[i])),
                probability: wilson(count_of(c, bit), s.covered() - c.failed),
            })
        })
        .collect();
    let mut p_near_half = 0.0f64;
    for row in &poses {
        for pr in [
            &row.immobilised,
            &row.longitudinal_mobility_lost,
            &row.lateral_mobility_lost,
            &row.rollover,
        ] {
            if (pr.probability - 0.5).abs() < (p_near_half - 0.5).abs() {
                p_near_half = pr.probability;
            }
        }
    }
    Summary {
        scenario: s.scenario.clone(),
        over: s.over.name(),
        samples: s.samples,
        seed: s.seed,
        poses_total: n_poses,
        failed_total: s.counts.iter().map(|c| c.failed).sum(),
        rollover_soil_dependent: s.coupled_sinkage,
        worst,
        convergence: rows
            .as_ref()
            .map(|(f, rx)| convergence(f, rx, n_poses, s.covered()))
            .unwrap_or_default(),
        samples_needed: SamplesNeeded {
            half_width_requested: half_width,
            at_estimates: samples_for_half_width(p_near_half, half_width),
            worst_case: samples_for_half_width(0.5, half_width),
        },
        tire_series: s.tire_series,
        tire_exact: s.tire_exact,
        poses,
    }
}

/// The convergence table at the first n, n/2, n/4, ... samples (down to 10).
fn convergence(flags: &[u8], rx: &[f64], n_poses: usize, n: u64) -> Vec<ConvergenceRow> {
    let mut sizes = Vec::new();
    let mut k = n;
    while k >= 10 {
        sizes.push(k);
        k /= 2;
    }
    sizes.reverse();
    sizes
        .into_iter()
        .map(|m| {
            let mut se = [0.0f64; 4];
            let mut half = 0.0f64;
            let mut rx_se = 0.0f64;
            for p in 0..n_poses {
                let mut cnt = [0u64; 4];
                let (mut ok, mut s1, mut s2) = (0u64, 0.0, 0.0);
                for j in 0..m as usize {
                    let f = flags[j * n_poses + p];
                    if f & FAILED != 0 {
                        continue;
                    }
                    ok += 1;
                    let x = rx[j * n_poses + p];
                    s1 += x;
                    s2 += x * x;
                    for (e, &(_, bit)) in EVENTS.iter().enumerate() {
                        cnt[e] += (f & bit != 0) as u64;
                    }
                }
                if ok == 0 {
                    continue;
                }
                for e in 0..4 {
                    let w = wilson(cnt[e], ok);
                    se[e] = se[e].max(w.standard_error);
                    half = half.max((w.wilson_hi - w.wilson_lo) / 2.0);
                }
                if ok > 1 {
                    let mean = s1 / ok as f64;
                    let var = ((s2 - ok as f64 * mean * mean) / (ok - 1) as f64).max(0.0);
                    rx_se = rx_se.max((var / ok as f64).sqrt());
                }
            }
            ConvergenceRow {
                samples: m,
                immobilised_max_standard_error: se[0],
                longitudinal_mobility_lost_max_standard_error: se[1],
                lateral_mobility_lost_max_standard_error: se[2],
                rollover_max_standard_error: se[3],
                max_wilson_half_width: half,
                rx_mean_max_standard_error_n: rx_se,
            }
        })
        .collect()
}
