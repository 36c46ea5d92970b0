//! Stability-standard check over the whole pose space.
//!
//! Vehicle-mounted aerial devices are stability-tested (ANSI/SAIA A92.2) with 1.5 times the rated
//! platform load in every boom position on firm level ground, and with 1 1/3 times it on a
//! 5 degree slope in the most unfavourable position. "Firm" ground makes this a question of the
//! support polygon alone: the check passes when, for every pose on the grid (and, for the slope
//! case, every downhill direction), the effective weight point stays inside the polygon
//! (stability margin >= 0).
//!
//! The slope case tries `directions` downhill directions evenly around the truck; the worst pose
//! over all of them is reported with its direction.
//!
//! The grid is the sweep's ([`PoseGrid`]): the same `--step-deg` gives the same poses in both.
//! Its size is known, and refused above `--max-poses` ([`DEFAULT_MAX_POSES`]), before
//! anything is allocated.
//!
//! [`report`] runs the whole check as `boomsim check` does (both cases, the worst poses
//! rendered, `check.json`).

pub mod report;

use rayon::prelude::*;
use serde::Serialize;

use crate::physics::mass::{self, ground_point_of};
use crate::physics::stability::{nearest_edge, support_polygon};
use crate::physics::{kinematics, solve, Ground, Machine, Pose};
use crate::sweep::grid::{GridError, GridSpec, PoseCap, PoseGrid};

/// One load case of the standard.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    /// The case's name, as the report prints it (`level firm ground, 1.5 x rated load, every
    /// position`, ...).
    pub name: String,
    /// Multiple of the rated platform load in the bucket.
    pub load_factor: f64,
    /// Slope magnitude (deg); 0 for level ground.
    pub slope_deg: f64,
}

impl Case {
    /// The standard's cases: the rated-load case on level ground and the slope case.
    pub fn standard() -> [Case; 2] {
        [
            Case {
                name: "level firm ground, 1.5 x rated load, every position".into(),
                load_factor: 1.5,
                slope_deg: 0.0,
            },
            Case {
                name: "5 deg slope, 1 1/3 x rated load, most unfavourable position".into(),
                load_factor: 4.0 / 3.0,
                slope_deg: 5.0,
            },
        ]
    }
}

/// The largest grid [`run_case`] walks by default (poses; the slope case evaluates each pose
/// once per downhill direction). About a minute on two cores; `check --max-poses` raises it.
pub const DEFAULT_MAX_POSES: u64 = 20_000_000;

/// The check's pose grid: the sweep's grid ([`PoseGrid`], same spacing rule for the same steps:
/// every variable from its lower limit in whole steps, the upper limit included), refused
/// before anything is allocated when it would hold more than `max_poses` poses.
pub fn pose_grid(machine: &Machine, spec: GridSpec, max_poses: u64) -> Result<PoseGrid, GridError> {
    pose_grid_capped(
        machine,
        spec,
        PoseCap {
            max_poses,
            flag: "--max-poses",
            step_flags: "--step-deg, --ext-step-m",
        },
    )
}

/// [`pose_grid`] with the caller's flag names in the refusal (`review` has its own).
pub(crate) fn pose_grid_capped(
    machine: &Machine,
    spec: GridSpec,
    cap: PoseCap,
) -> Result<PoseGrid, GridError> {
    PoseGrid::new_capped(machine, spec, cap)
}

/// Ground for a slope of `slope_deg` falling towards `downhill_rad` (0 = towards the front,
/// pi/2 = towards the left), as the side tilt and inclination of [`Ground`].
pub(crate) fn slope_ground(slope_deg: f64, downhill_rad: f64) -> Ground {
    let s = slope_deg.to_radians().sin();
    // Gravity in the truck frame is (-sin th, cos th sin phi, -cos th cos phi).
    let inclination_rad = -(s * downhill_rad.cos()).asin();
    let side_tilt_rad = (s * downhill_rad.sin() / inclination_rad.cos()).asin();
    Ground {
        side_tilt_rad,
        inclination_rad,
    }
}

/// The result of one case over a grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// Whether every pose kept a stability margin of at least 0.
    pub passed: bool,
    /// Poses evaluated (times directions for the slope case).
    pub poses_checked: u64,
    /// The smallest stability margin found, m.
    pub worst_margin_m: f64,
    /// Its pose.
    pub worst_pose: Pose,
    /// Its tipping edge, named.
    pub worst_edge: String,
    /// Downhill direction of the worst slope (deg from the truck's front, towards the left).
    pub worst_downhill_deg: Option<f64>,
    /// Its ground (side tilt and inclination).
    pub worst_ground: Ground,
}

/// `a` is a worse margin than `b`: smaller, or not a number (so that a broken evaluation is
/// reported as the worst pose, and refused when written, instead of passing unseen).
fn worse(a: f64, b: f64) -> bool {
    (a.is_nan() && !b.is_nan()) || a < b
}

/// The worst pose of a part of the grid, and how many evaluations that part took.
#[derive(Debug, Clone, Copy)]
struct Worst {
    margin_m: f64,
    pose: Pose,
    /// Index of the ground (downhill direction) the worst margin was found on.
    ground: usize,
    evaluations: u64,
}

impl Worst {
    /// Keeps the evaluation `(margin_m, pose, ground)` if it is worse than the worst so far.
    fn add(&mut self, margin_m: f64, pose: Pose, ground: usize) {
        self.evaluations += 1;
        if worse(margin_m, self.margin_m) {
            (self.margin_m, self.pose, self.ground) = (margin_m, pose, ground);
        }
    }

    /// The worse of two parts (the first of equal margins), with both parts' evaluations.
    fn merge(self, later: Worst) -> Worst {
        let worst = if worse(later.margin_m, self.margin_m) {
            later
        } else {
            self
        };
        Worst {
            evaluations: self.evaluations + later.evaluations,
            ..worst
        }
    }
}

/// Runs one case over the grid.
pub fn run_case(machine: &Machine, case: &Case, grid: &PoseGrid, directions: usize) -> CaseResult {
    let mut m = machine.clone();
    m.boom.payload_kg = case.load_factor * machine.boom.rated_platform_load_kg;
    let grounds: Vec<(Option<f64>, Ground)> = if case.slope_deg == 0.0 {
        vec![(None, Ground::default())]
    } else {
        (0..directions)
            .map(|k| {
                let psi = std::f64::consts::TAU * k as f64 / directions as f64;
                (Some(psi.to_degrees()), slope_ground(case.slope_deg, psi))
            })
            .collect()
    };
    let g_dirs: Vec<_> = grounds
        .iter()
        .map(|(_, g)| mass::gravity_dir_in_truck(g))
        .collect();
    let hull = support_polygon(&solve::contact_points(&m));
    let first = grid.pose(0, 0);
    let none = Worst {
        margin_m: f64::INFINITY,
        pose: first,
        ground: 0,
        evaluations: 0,
    };
    // Parallel over the outer tuples, theta1 inside; the reduction keeps the earliest of equal
    // margins, so the worst pose does not depend on the thread count.
    // The grid is bounded (PoseGrid's limit), so its outer count fits a usize.
    let n_outer = grid.n_outer() as usize;
    let Worst {
        margin_m: margin,
        pose,
        ground: gi,
        evaluations: n,
    } = (0..n_outer)
        .into_par_iter()
        .map(|o| {
            let mut best = none;
            for j1 in 0..grid.n_theta1() {
                let pose = grid.pose(o as u64, j1);
                let boom = kinematics::forward(&m.boom, &pose);
                let masses = mass::point_masses(&m, &boom);
                let (_, cog) = mass::centre_of_gravity(&masses);
                for (gi, g) in g_dirs.iter().enumerate() {
                    let (_, margin) = nearest_edge(&hull, ground_point_of(cog, *g));
                    best.add(margin, pose, gi);
                }
            }
            best
        })
        .reduce(|| none, Worst::merge);
    let boom = kinematics::forward(&m.boom, &pose);
    let masses = mass::point_masses(&m, &boom);
    let (_, cog) = mass::centre_of_gravity(&masses);
    let (edge, _) = nearest_edge(&hull, ground_point_of(cog, g_dirs[gi]));
    CaseResult {
        case: case.clone(),
        passed: margin >= 0.0,
        poses_checked: n,
        worst_margin_m: margin,
        worst_pose: pose,
        worst_edge: edge.describe(),
        worst_downhill_deg: grounds[gi].0,
        worst_ground: grounds[gi].1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grid_over_the_limit_is_refused_with_the_count_the_limit_and_the_flag() {
        let s = crate::scenario::load("paper-fig4", &[]).unwrap();
        let spec = GridSpec {
            step_deg: 5.0,
            ext_step_m: 0.25,
        };
        let n = pose_grid(&s.machine, spec, u64::MAX).unwrap().n_poses();
        assert!(pose_grid(&s.machine, spec, n).is_ok());
        let e = pose_grid(&s.machine, spec, n - 1).unwrap_err().to_string();
        assert!(e.contains(&format!("{n}")), "{e}");
        assert!(
            e.contains(&format!("{}", n - 1)) && e.contains("--max-poses"),
            "{e}"
        );
    }

    #[test]
    fn slope_ground_has_the_requested_magnitude_and_direction() {
        for k in 0..12 {
            let psi = std::f64::consts::TAU * k as f64 / 12.0;
            let g = mass::gravity_dir_in_truck(&slope_ground(5.0, psi));
            let inplane = glam::DVec2::new(g.x, g.y);
            assert!((inplane.length() - 5f64.to_radians().sin()).abs() < 1e-12);
            if inplane.length() > 0.0 {
                let dir = inplane.normalize();
                assert!(
                    (dir - glam::DVec2::new(psi.cos(), psi.sin())).length() < 1e-9,
                    "{k}"
                );
            }
        }
    }
}
