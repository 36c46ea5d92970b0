//! The poses a study covers (`--over fig4`, `--over pose-grid`) and the pose-grid maps.

use super::report::Summary;
use crate::physics::{Machine, Pose};
use crate::sweep::grid::{axis_len, axis_values};
use crate::sweep::report::MapData;

/// Most poses a study evaluates per sample (the pose grid in theta1 x theta3 at 0.1 deg).
pub const MAX_POSES: f64 = 2e6;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    #[error("--step-deg {0} must be in (0, 90]")]
    BadStep(f64),
    #[error("the pose grid would have {poses:.3e} poses (theta1 x theta3 at --step-deg {step_deg}), more than {MAX_POSES:e}: take a coarser --step-deg")]
    TooManyPoses { poses: f64, step_deg: f64 },
}

/// The poses of a study, and for a pose grid its axes (degrees; pose index
/// `i1 + theta1.len() * i3`).
#[derive(Debug, Clone, PartialEq)]
pub struct StudyPoses {
    pub poses: Vec<Pose>,
    pub grid_deg: Option<(Vec<f64>, Vec<f64>)>,
}

/// The Fig. 4 sweep: theta1 over its joint limits by 1 deg (386 poses for the paper preset,
/// as `figure loads`' default `--sweep theta1=-15:370:1`), the rest at `base`.
pub fn fig4_poses(machine: &Machine, base: &Pose) -> StudyPoses {
    let [lo, hi] = machine.boom.limits.theta1_rad;
    let poses = axis_values(lo, hi, 1f64.to_radians())
        .into_iter()
        .map(|t| Pose {
            theta1_rad: t,
            ..*base
        })
        .collect();
    StudyPoses {
        poses,
        grid_deg: None,
    }
}

/// The sweep's grid in theta1 and theta3 (each joint range by `step_deg`, both ends included,
/// as `boomsim sweep` makes it), theta2, theta4 and ext at `base`.
pub fn grid_poses(machine: &Machine, base: &Pose, step_deg: f64) -> Result<StudyPoses, StudyError> {
    if !(step_deg > 0.0 && step_deg <= 90.0) {
        return Err(StudyError::BadStep(step_deg));
    }
    let step = step_deg.to_radians();
    let l = &machine.boom.limits;
    let n = axis_len(l.theta1_rad[0], l.theta1_rad[1], step)
        * axis_len(l.theta3_rad[0], l.theta3_rad[1], step);
    if !(n <= MAX_POSES) {
        return Err(StudyError::TooManyPoses { poses: n, step_deg });
    }
    let t1 = axis_values(l.theta1_rad[0], l.theta1_rad[1], step);
    let t3 = axis_values(l.theta3_rad[0], l.theta3_rad[1], step);
    let mut poses = Vec::with_capacity(t1.len() * t3.len());
    for &b in &t3 {
        for &a in &t1 {
            poses.push(Pose {
                theta1_rad: a,
                theta3_rad: b,
                ..*base
            });
        }
    }
    let deg = |v: Vec<f64>| v.into_iter().map(f64::to_degrees).collect();
    Ok(StudyPoses {
        poses,
        grid_deg: Some((deg(t1), deg(t3))),
    })
}

/// The map files of a pose-grid study, one per event.
pub const MAP_FILES: [&str; 4] = [
    "p_immobilised_theta1_theta3.png",
    "p_longitudinal_mobility_lost_theta1_theta3.png",
    "p_lateral_mobility_lost_theta1_theta3.png",
    "p_rollover_theta1_theta3.png",
];

/// The probability maps of a pose-grid study (cells without a solved sample empty).
pub fn maps(s: &Summary, theta1_deg: &[f64], theta3_deg: &[f64]) -> Vec<MapData> {
    let titles = [
        "P(immobilised)",
        "P(loss of longitudinal mobility)",
        "P(loss of lateral mobility)",
        "P(rollover)",
    ];
    (0..4)
        .map(|e| MapData {
            file: MAP_FILES[e],
            title: format!(
                "{}: {} over theta1 x theta3, {} soil samples",
                s.scenario, titles[e], s.samples
            ),
            x_label: "theta1 (deg)".into(),
            y_label: "theta3 (deg)".into(),
            unit: "probability",
            xs: theta1_deg.to_vec(),
            ys: theta3_deg.to_vec(),
            cells: s
                .poses
                .iter()
                .map(|p| {
                    let pr = [
                        &p.immobilised,
                        &p.longitudinal_mobility_lost,
                        &p.lateral_mobility_lost,
                        &p.rollover,
                    ][e];
                    (p.samples > 0).then_some(pr.probability)
                })
                .collect(),
        })
        .collect()
}
