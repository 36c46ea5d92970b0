//! The poses a study covers (`--over fig4`; `--over pose-grid`: the sweep's whole grid) and the
//! pose-grid maps.

use super::report::Summary;
use crate::physics::{Machine, Pose, PoseVar};
use crate::sweep::grid::{axis_values, GridSpec, PoseCap, PoseGrid};
use crate::sweep::report::MapData;

/// Default of `--max-poses` for `uncertainty --over pose-grid`: the most poses one sample
/// evaluates (each pose is then solved once on the nominal soil and once per sample).
pub const DEFAULT_MAX_POSES: u64 = 2_000_000;

/// Default angle step of `--over pose-grid` (deg): the sweep's whole five-dimensional grid at
/// this step is 1,088 poses on the paper preset (docs/uncertainty.md; the sweep's own 1 deg
/// grid is 1.07e8 poses per sample).
pub const DEFAULT_STEP_DEG: f64 = 15.0;
/// Default extension step of `--over pose-grid` (m).
pub const DEFAULT_EXT_STEP_M: f64 = 0.5;

/// Why a study's poses could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// The grid's own error (it names `--max-poses`, `--step-deg` and `--ext-step-m`).
    #[error(transparent)]
    Grid(#[from] crate::sweep::grid::GridError),
}

/// The poses of a study, and for a pose grid its theta1 and theta3 values (degrees), the axes
/// of its maps.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyPoses {
    /// The poses, in study order.
    pub poses: Vec<Pose>,
    /// For a pose grid, its theta1 and theta3 values, deg; `None` otherwise.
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

/// The sweep's whole grid ([`PoseGrid`]: every joint range by `spec.step_deg`, the extension
/// by `spec.ext_step_m`, both ends included, as `boomsim sweep` makes it), in the sweep's pose
/// order (theta1 fastest, then the other variables, slowest first). Refused, before any pose
/// is made, above `max_poses` poses (the flag `--max-poses`) or with a bad step.
pub fn grid_poses(
    machine: &Machine,
    spec: GridSpec,
    max_poses: u64,
) -> Result<StudyPoses, StudyError> {
    let cap = PoseCap {
        max_poses,
        flag: "--max-poses",
        step_flags: "--step-deg, --ext-step-m",
    };
    let g = PoseGrid::new_capped(machine, spec, cap)?;
    let poses = (0..g.n_poses()).map(|i| g.pose_of_index(i)).collect();
    let t1 = g.theta1.values.iter().map(|v| v.to_degrees()).collect();
    let t3 = match g.outer_axis(PoseVar::Theta3) {
        Some((_, a)) => a.values.iter().map(|v| v.to_degrees()).collect(),
        None => vec![machine.boom.limits.theta3_rad[0].to_degrees()],
    };
    Ok(StudyPoses {
        poses,
        grid_deg: Some((t1, t3)),
    })
}

/// The map files of a pose-grid study, one per event.
pub const MAP_FILES: [&str; 4] = [
    "p_immobilised_theta1_theta3.png",
    "p_longitudinal_mobility_lost_theta1_theta3.png",
    "p_lateral_mobility_lost_theta1_theta3.png",
    "p_rollover_theta1_theta3.png",
];

/// The probability maps of a pose-grid study over theta1 x theta3: each cell the largest
/// probability over the poses of the cell (the other variables, theta2, theta4 and ext, of the
/// grid: the worst case over them), empty where no pose of the cell solved a sample.
pub fn maps(s: &Summary, theta1_deg: &[f64], theta3_deg: &[f64]) -> Vec<MapData> {
    let titles = [
        "P(immobilised)",
        "P(loss of longitudinal mobility)",
        "P(loss of lateral mobility)",
        "P(rollover)",
    ];
    let (n1, n3) = (theta1_deg.len(), theta3_deg.len());
    let nearest = |axis: &[f64], v: f64| {
        let mut best = 0;
        for (i, a) in axis.iter().enumerate() {
            if (a - v).abs() < (axis[best] - v).abs() {
                best = i;
            }
        }
        best
    };
    let mut cells = vec![[None::<f64>; 4]; n1 * n3];
    for p in &s.poses {
        if p.samples == 0 || n1 == 0 || n3 == 0 {
            continue;
        }
        let c =
            nearest(theta1_deg, p.pose.theta1_deg) + n1 * nearest(theta3_deg, p.pose.theta3_deg);
        let pr = [
            &p.immobilised,
            &p.longitudinal_mobility_lost,
            &p.lateral_mobility_lost,
            &p.rollover,
        ];
        for e in 0..4 {
            let v = pr[e].probability;
            cells[c][e] = Some(cells[c][e].map_or(v, |x: f64| x.max(v)));
        }
    }
    (0..4)
        .map(|e| MapData {
            file: MAP_FILES[e],
            title: format!(
                "{}: {} over theta1 x theta3 (largest over theta2, theta4, ext), {} soil samples",
                s.scenario, titles[e], s.samples
            ),
            x_label: "theta1 (deg)".into(),
            y_label: "theta3 (deg)".into(),
            unit: "probability",
            xs: theta1_deg.to_vec(),
            ys: theta3_deg.to_vec(),
            cells: cells.iter().map(|c| c[e]).collect(),
        })
        .collect()
}
