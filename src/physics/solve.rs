//! One pose, end to end: kinematics -> masses -> wheel loads -> stability -> tires -> margins.

use glam::{DVec2, DVec3};

use super::kinematics::{self, BoomState};
use super::mass::{self, PointMass};
use super::mobility;
use super::model::{Machine, Pose, PoseVar, WheelId};
use super::num::Sig;
use super::stability::{self, Edge, Stability};
use super::statics::{self, Reactions, StaticsError, Support};
use super::terra::{self, TerraError, TireState};
use super::warning::{PoseWarning, Warning};

/// One wheel's result.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelResult {
    pub id: WheelId,
    pub normal_load_n: f64,
    pub in_contact: bool,
    /// Spring compression on the solved plane (m); negative is the lift-off height.
    pub compression_m: f64,
    pub tire: TireState,
    /// Mohr-Coulomb shear capacity of the contact patch (N).
    pub shear_capacity_n: f64,
}

/// Everything the model says about one pose.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseResult {
    pub pose: Pose,
    pub boom: BoomState,
    pub mass_kg: f64,
    pub cog_in_truck: DVec3,
    /// Where the line of gravity through the centre of gravity meets the ground plane.
    pub weight_point_in_truck: DVec2,
    pub weight_n: f64,
    pub normal_weight_n: f64,
    /// In-plane gravity components in the truck frame (N): x forwards, y to the left.
    pub grade_force_n: f64,
    pub side_force_n: f64,
    pub wheels: [WheelResult; 4],
    pub stability: Stability,
    pub rollover: bool,
    pub total_rolling_resistance_n: f64,
    pub longitudinal_margin: Option<f64>,
    pub lateral_margin: Option<f64>,
    pub warnings: Vec<PoseWarning>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    #[error("pose: {var} = {} is outside its limits [{}, {}]", Sig(*value), Sig(*min), Sig(*max))]
    PoseOutsideLimits {
        var: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
    #[error(transparent)]
    Statics(#[from] StaticsError),
    #[error("{} wheel: {source}", wheel.name())]
    Tire {
        wheel: WheelId,
        #[source]
        source: TerraError,
    },
    /// A finite input gave a number outside f64's range (an input of absurd size).
    #[error("the {} is not a finite number (an input is too large for the model to evaluate)", quantity.describe())]
    NotFinite { quantity: PoseQuantity },
}

/// A pose quantity that can turn out non-finite, for [`SolveError::NotFinite`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoseQuantity {
    /// Total mass, centre of gravity and weight (from the parts, links and payload).
    CentreOfGravity,
    /// Stability margin and moment ratio (weight point against the contact points).
    Stability,
    /// Wheel normal reactions (weight point, contact points, stiffnesses).
    WheelLoads,
}

impl PoseQuantity {
    pub fn describe(self) -> &'static str {
        match self {
            PoseQuantity::CentreOfGravity => "centre of gravity (or total mass)",
            PoseQuantity::Stability => "stability margin",
            PoseQuantity::WheelLoads => "set of wheel loads",
        }
    }
}

fn finite_or(ok: bool, quantity: PoseQuantity) -> Result<(), SolveError> {
    if ok {
        Ok(())
    } else {
        Err(SolveError::NotFinite { quantity })
    }
}

/// The four supports of `machine` for the statics solve.
pub fn supports(machine: &Machine) -> [Support; 4] {
    WheelId::ALL.map(|w| Support {
        at: machine.wheels[w.index()].contact_in_truck,
        stiffness_n_per_m: machine.support_stiffness_n_per_m(w),
    })
}

pub fn contact_points(machine: &Machine) -> [DVec2; 4] {
    WheelId::ALL.map(|w| machine.wheels[w.index()].contact_in_truck)
}

/// Checks the pose against the boom's limits.
pub fn check_pose(machine: &Machine, pose: &Pose) -> Result<(), SolveError> {
    if let Some(v) = machine.boom.limits.violation(pose) {
        let [lo, hi] = machine.boom.limits.get(v);
        let conv = |x: f64| if v.is_angle() { x.to_degrees() } else { x };
        return Err(SolveError::PoseOutsideLimits {
            var: v.field_name(),
            value: conv(pose.get(v)),
            min: conv(lo),
            max: conv(hi),
        });
    }
    Ok(())
}

/// The posed masses and their weight: the part of a solve that the sweep shares.
pub fn posed_masses(machine: &Machine, pose: &Pose) -> (BoomState, Vec<PointMass>) {
    let boom = kinematics::forward(&machine.boom, pose);
    let masses = mass::point_masses(machine, &boom);
    (boom, masses)
}

/// Loads at the moment of tipping when there is no equilibrium: the whole normal weight on the
/// tipping edge's two wheels, split by where the weight point projects onto that edge.
#[inline]
pub fn tipping_reactions(
    contacts: &[DVec2; 4],
    edge: Edge,
    normal_n: f64,
    point: DVec2,
) -> Reactions {
    let (i, j) = (edge.from.index(), edge.to.index());
    let (a, b) = (contacts[i], contacts[j]);
    let t = ((point - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
    let mut load_n = [0.0; 4];
    load_n[i] = (1.0 - t) * normal_n;
    load_n[j] = t * normal_n;
    let mut in_contact = [false; 4];
    in_contact[i] = true;
    in_contact[j] = true;
    Reactions {
        load_n,
        in_contact,
        compression_m: [0.0; 4],
        plane: DVec3::ZERO,
    }
}

/// Solves one pose.
pub fn solve_pose(machine: &Machine, pose: &Pose) -> Result<PoseResult, SolveError> {
    check_pose(machine, pose)?;
    let (boom, masses) = posed_masses(machine, pose);
    let load = mass::weight_load(&masses, &machine.ground);
    finite_or(
        [
            load.mass_kg,
            load.weight_n,
            load.normal_n,
            load.along_x_n,
            load.along_y_n,
        ]
        .iter()
        .all(|v| v.is_finite())
            && load.cog_in_truck.is_finite()
            && load.point_in_truck.is_finite(),
        PoseQuantity::CentreOfGravity,
    )?;
    let g_dir = mass::gravity_dir_in_truck(&machine.ground);
    let contacts = contact_points(machine);
    let stab = stability::assess(&contacts, load.point_in_truck, &masses, g_dir);
    finite_or(
        stab.margin_m.is_finite() && stab.moment_ratio.is_none_or(f64::is_finite),
        PoseQuantity::Stability,
    )?;
    let mut warnings = Vec::new();
    let reactions =
        match statics::solve_exact(&supports(machine), load.normal_n, load.point_in_truck) {
            Ok(r) if !stab.rollover => r,
            Ok(_) | Err(StaticsError::NoEquilibrium) => {
                warnings.push(PoseWarning {
                    wheel: None,
                    warning: Warning::Rollover {
                        overhang_m: -stab.margin_m,
                        edge: stab.tipping_edge,
                    },
                });
                tipping_reactions(
                    &contacts,
                    stab.tipping_edge,
                    load.normal_n,
                    load.point_in_truck,
                )
            }
            Err(e) => return Err(e.into()),
        };
    finite_or(
        reactions.load_n.iter().all(|v| v.is_finite())
            && reactions.compression_m.iter().all(|v| v.is_finite()),
        PoseQuantity::WheelLoads,
    )?;
    let shear = mobility::ShearStrength::of(&machine.soil);
    let mut wheels = Vec::with_capacity(4);
    for w in WheelId::ALL {
        let i = w.index();
        let tire = machine.tire_of(w);
        let state = terra::solve_tire(
            tire,
            &machine.soil,
            reactions.load_n[i].max(0.0),
            &machine.options,
            machine.ground_clearance_m,
        )
        .map_err(|source| SolveError::Tire { wheel: w, source })?;
        if !reactions.in_contact[i] && !stab.rollover {
            warnings.push(PoseWarning {
                wheel: Some(w),
                warning: Warning::LiftedOff {
                    clearance_m: -reactions.compression_m[i],
                },
            });
        }
        warnings.extend(state.warnings.iter().map(|warning| PoseWarning {
            wheel: Some(w),
            warning: warning.clone(),
        }));
        let cap = shear.capacity_n(state.contact_area_m2, reactions.load_n[i].max(0.0));
        wheels.push(WheelResult {
            id: w,
            normal_load_n: reactions.load_n[i].max(0.0),
            in_contact: reactions.in_contact[i],
            compression_m: reactions.compression_m[i],
            tire: state,
            shear_capacity_n: cap,
        });
    }
    let wheels: [WheelResult; 4] = wheels.try_into().expect("four wheels");
    let total_rx: f64 = wheels.iter().map(|w| w.tire.rolling_resistance_n).sum();
    let driven_capacity: f64 = wheels
        .iter()
        .filter(|w| machine.wheels[w.id.index()].driven)
        .map(|w| w.shear_capacity_n)
        .sum();
    let all_capacity: f64 = wheels.iter().map(|w| w.shear_capacity_n).sum();
    let longitudinal_margin = mobility::margin(driven_capacity, total_rx + load.along_x_n.abs());
    let lateral_margin = mobility::margin(all_capacity, load.along_y_n.abs());
    if let Some(m) = longitudinal_margin.filter(|&m| m < 1.0) {
        warnings.push(PoseWarning {
            wheel: None,
            warning: Warning::LongitudinalMobilityLost { margin: m },
        });
    }
    if let Some(m) = lateral_margin.filter(|&m| m < 1.0) {
        warnings.push(PoseWarning {
            wheel: None,
            warning: Warning::LateralMobilityLost { margin: m },
        });
    }
    Ok(PoseResult {
        pose: *pose,
        boom,
        mass_kg: load.mass_kg,
        cog_in_truck: load.cog_in_truck,
        weight_point_in_truck: load.point_in_truck,
        weight_n: load.weight_n,
        normal_weight_n: load.normal_n,
        grade_force_n: load.along_x_n,
        side_force_n: load.along_y_n,
        rollover: stab.rollover,
        stability: stab,
        wheels,
        total_rolling_resistance_n: total_rx,
        longitudinal_margin,
        lateral_margin,
        warnings,
    })
}

/// The pose variables, for callers that sweep them by name.
pub fn pose_var_by_name(name: &str) -> Option<PoseVar> {
    let n = name.trim_end_matches("_deg").trim_end_matches("_m");
    PoseVar::ALL
        .into_iter()
        .find(|v| v.field_name().starts_with(n) && (n.len() >= 3))
}
