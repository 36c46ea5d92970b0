//! Solver results as flat, serialisable records with the documented keys (SI units in the key
//! names). `solve --json`, `tire --json`, per-frame data and sweeps all speak this vocabulary.

use serde::Serialize;

pub mod drive;
pub mod finite;
pub(crate) mod tree;

pub use finite::{ensure_finite, NonFiniteError};

use crate::physics::terra::TireState;
use crate::physics::{Pose, PoseResult, PoseWarning, Warning, WheelResult};

/// One physics warning as written to JSON: a stable `code` to filter on (docs/json.md lists
/// them), the wheel it concerns (`null` for the whole pose, and for `tire`), and the message
/// as the table prints it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WarningRecord {
    pub code: &'static str,
    pub wheel: Option<&'static str>,
    pub message: String,
}

impl From<&PoseWarning> for WarningRecord {
    fn from(w: &PoseWarning) -> Self {
        Self {
            code: w.code(),
            wheel: w.wheel.map(|id| id.name()),
            message: w.to_string(),
        }
    }
}

impl From<&Warning> for WarningRecord {
    fn from(w: &Warning) -> Self {
        Self {
            code: w.code(),
            wheel: None,
            message: w.to_string(),
        }
    }
}

/// One wheel (or one tire at one load, for `boomsim tire`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelRecord {
    pub name: String,
    pub normal_load_n: f64,
    pub in_contact: bool,
    pub mode_predicted: &'static str,
    pub mode_used: &'static str,
    pub critical_pressure_pa: f64,
    pub deflection_m: f64,
    pub contact_width_m: f64,
    pub contact_length_m: f64,
    pub contact_area_m2: f64,
    pub ground_pressure_pa: f64,
    pub sinkage_m: f64,
    pub compaction_resistance_n: f64,
    pub flexing_resistance_n: f64,
    pub bulldozing_resistance_n: f64,
    pub rolling_resistance_n: f64,
    pub rolling_resistance_coefficient: f64,
    pub immobilised: bool,
}

impl WheelRecord {
    pub fn from_tire(name: &str, in_contact: bool, t: &TireState) -> Self {
        Self {
            name: name.to_string(),
            normal_load_n: t.normal_load_n,
            in_contact,
            mode_predicted: t.mode_predicted.name(),
            mode_used: t.mode_used.name(),
            critical_pressure_pa: t.critical_pressure_pa,
            deflection_m: t.deflection_m,
            contact_width_m: t.contact_width_m,
            contact_length_m: t.contact_length_m,
            contact_area_m2: t.contact_area_m2,
            ground_pressure_pa: t.ground_pressure_pa,
            sinkage_m: t.sinkage_m,
            compaction_resistance_n: t.compaction_resistance_n,
            flexing_resistance_n: t.flexing_resistance_n,
            bulldozing_resistance_n: t.bulldozing_resistance_n,
            rolling_resistance_n: t.rolling_resistance_n,
            rolling_resistance_coefficient: t.rolling_resistance_coefficient,
            immobilised: t.immobilised,
        }
    }

    pub(crate) fn from_wheel(w: &WheelResult) -> Self {
        Self::from_tire(w.id.name(), w.in_contact, &w.tire)
    }
}

/// One row of `tire --json`: the wheel record and the tire's warnings at that load.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TireRecord {
    #[serde(flatten)]
    pub wheel: WheelRecord,
    pub warnings: Vec<WarningRecord>,
}

impl TireRecord {
    pub fn from_tire(name: &str, t: &TireState) -> Self {
        Self {
            wheel: WheelRecord::from_tire(name, true, t),
            warnings: t.warnings.iter().map(WarningRecord::from).collect(),
        }
    }
}

/// A pose in user units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseRecord {
    pub theta1_deg: f64,
    pub theta2_deg: f64,
    pub theta3_deg: f64,
    pub theta4_deg: f64,
    pub ext_m: f64,
}

impl From<&Pose> for PoseRecord {
    fn from(p: &Pose) -> Self {
        Self {
            theta1_deg: p.theta1_rad.to_degrees(),
            theta2_deg: p.theta2_rad.to_degrees(),
            theta3_deg: p.theta3_rad.to_degrees(),
            theta4_deg: p.theta4_rad.to_degrees(),
            ext_m: p.ext_m,
        }
    }
}

/// Everything `solve --json` prints (keys, units and nulls: docs/json.md).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolveRecord {
    pub pose: PoseRecord,
    pub wheels: Vec<WheelRecord>,
    pub total_rolling_resistance_n: f64,
    pub rollover: bool,
    pub stability_margin_m: f64,
    /// Stabilising over overturning moment about the tipping edge; null when nothing overturns
    /// (docs/json.md lists every nullable key).
    pub stability_moment_ratio: Option<f64>,
    pub tipping_edge: String,
    /// Driven wheels' shear capacity over resistance plus grade; null when there is no demand
    /// (or one too small against the capacity for the ratio to be represented): unbounded.
    pub longitudinal_margin: Option<f64>,
    /// All wheels' shear capacity over the side force; null when there is no side force (or one
    /// too small for the ratio to be represented): unbounded.
    pub lateral_margin: Option<f64>,
    pub mass_kg: f64,
    pub weight_n: f64,
    pub normal_weight_n: f64,
    pub cog_m: [f64; 3],
    pub weight_point_m: [f64; 2],
    /// `[{code, wheel, message}]` (docs/json.md lists the codes).
    pub warnings: Vec<WarningRecord>,
}

impl From<&PoseResult> for SolveRecord {
    fn from(r: &PoseResult) -> Self {
        Self {
            pose: PoseRecord::from(&r.pose),
            wheels: r.wheels.iter().map(WheelRecord::from_wheel).collect(),
            total_rolling_resistance_n: r.total_rolling_resistance_n,
            rollover: r.rollover,
            stability_margin_m: r.stability.margin_m,
            stability_moment_ratio: r.stability.moment_ratio,
            tipping_edge: r.stability.tipping_edge.describe(),
            longitudinal_margin: r.longitudinal_margin,
            lateral_margin: r.lateral_margin,
            mass_kg: r.mass_kg,
            weight_n: r.weight_n,
            normal_weight_n: r.normal_weight_n,
            cog_m: r.cog_in_truck.to_array(),
            weight_point_m: r.weight_point_in_truck.to_array(),
            warnings: r.warnings.iter().map(WarningRecord::from).collect(),
        }
    }
}
