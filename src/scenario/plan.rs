//! The planner's inputs from a scenario file: `[boom.rates]` (how fast each joint may move)
//! and `[plan]` (the defaults of `boomsim plan`). Every number is checked against the range
//! table ([`super::ranges::RANGES`]) when the scenario loads; [`settings`] turns the checked
//! spec into SI values once.

use serde::{Deserialize, Serialize};

use super::Scenario;

/// `[boom.rates]`: the most each joint may move per second. A rate left out takes the
/// default of `DEFAULT_RATES`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RatesSpec {
    /// Turntable slew rate (deg/s), 0.001 to 360.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta1_deg_per_s: Option<f64>,
    /// Riser rate (deg/s), 0.001 to 360.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta2_deg_per_s: Option<f64>,
    /// Boom elevation rate (deg/s), 0.001 to 360.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta3_deg_per_s: Option<f64>,
    /// Bucket articulation rate (deg/s), 0.001 to 360.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta4_deg_per_s: Option<f64>,
    /// Telescope rate (m/s), 1e-4 to 5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ext_m_per_s: Option<f64>,
    /// Turntable acceleration limit of the quasi-static motion profile (deg/s^2), 1e-3 to 3600.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta1_accel_deg_per_s2: Option<f64>,
    /// Turntable stopping (braking) limit of the motion profile (deg/s^2), 1e-3 to 3600.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta1_stop_deg_per_s2: Option<f64>,
    /// Riser acceleration limit of the quasi-static motion profile (deg/s^2), 1e-3 to 3600.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta2_accel_deg_per_s2: Option<f64>,
    /// Riser stopping (braking) limit of the motion profile (deg/s^2), 1e-3 to 3600.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta2_stop_deg_per_s2: Option<f64>,
    /// Boom elevation acceleration limit of the quasi-static motion profile (deg/s^2), 1e-3 to 3600.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta3_accel_deg_per_s2: Option<f64>,
    /// Boom elevation stopping (braking) limit of the motion profile (deg/s^2), 1e-3 to 3600.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta3_stop_deg_per_s2: Option<f64>,
    /// Bucket articulation acceleration limit of the quasi-static motion profile (deg/s^2), 1e-3 to 3600.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta4_accel_deg_per_s2: Option<f64>,
    /// Bucket articulation stopping (braking) limit of the motion profile (deg/s^2), 1e-3 to 3600.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta4_stop_deg_per_s2: Option<f64>,
    /// Telescope acceleration limit of the motion profile (m/s^2), 1e-4 to 50.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ext_accel_m_per_s2: Option<f64>,
    /// Telescope stopping limit of the motion profile (m/s^2), 1e-4 to 50.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ext_stop_m_per_s2: Option<f64>,
}

/// `[plan]`: defaults of `boomsim plan` (its flags override them).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanSpec {
    /// Distance between stages (m), 0.05 to 100.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stage_m: Option<f64>,
    /// Least stability margin at every stage and move (m), 0 to 5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_margin_m: Option<f64>,
    /// The pose lattice, as `--lattice` takes it (`theta1=15,theta3=10`: steps in deg or m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lattice: Option<String>,
}

/// Joint rates in SI: rad/s for the angles, m/s for the extension.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoomRates {
    /// Turntable rotation rate, rad/s.
    pub theta1_rad_per_s: f64,
    /// Riser rate, rad/s.
    pub theta2_rad_per_s: f64,
    /// Boom articulation rate, rad/s.
    pub theta3_rad_per_s: f64,
    /// Bucket articulation rate, rad/s.
    pub theta4_rad_per_s: f64,
    /// Extension rate, m/s.
    pub ext_m_per_s: f64,
}

impl BoomRates {
    /// The rate of one pose variable (rad/s or m/s).
    pub fn get(&self, v: crate::physics::PoseVar) -> f64 {
        use crate::physics::PoseVar as V;
        match v {
            V::Theta1 => self.theta1_rad_per_s,
            V::Theta2 => self.theta2_rad_per_s,
            V::Theta3 => self.theta3_rad_per_s,
            V::Theta4 => self.theta4_rad_per_s,
            V::Ext => self.ext_m_per_s,
        }
    }
}

/// Rates of an AT200A-class aerial device when `[boom.rates]` leaves them out (assumptions:
/// about one turn a minute of the turntable, the boom from stowed to full elevation in about
/// 20 s, the telescope's full stroke in about 25 s).
pub(crate) const DEFAULT_RATES: BoomRates = BoomRates {
    theta1_rad_per_s: 6.0 * std::f64::consts::PI / 180.0,
    theta2_rad_per_s: 4.5 * std::f64::consts::PI / 180.0,
    theta3_rad_per_s: 4.5 * std::f64::consts::PI / 180.0,
    theta4_rad_per_s: 6.0 * std::f64::consts::PI / 180.0,
    ext_m_per_s: 0.15,
};

/// Stage spacing when neither `[plan]` nor `--stage-m` gives one (m).
pub(crate) const DEFAULT_STAGE_M: f64 = 0.5;
/// Least stability margin when neither `[plan]` nor `--min-margin-m` gives one (m).
pub(crate) const DEFAULT_MIN_MARGIN_M: f64 = 0.3;
/// The lattice when neither `[plan]` nor `--lattice` gives one.
pub(crate) const DEFAULT_LATTICE: &str = "theta1=15,theta3=10";

/// The scenario's planning inputs, validated (their ranges were checked on load).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanSettings {
    /// The joint rates.
    pub rates: BoomRates,
    /// Whether `[boom.rates]` gave every rate (else `DEFAULT_RATES` filled the gaps).
    pub rates_from_file: bool,
    /// Route length per stage, m.
    pub stage_m: f64,
    /// Least stability margin, m.
    pub min_margin_m: f64,
    /// The lattice (`theta1=15,theta3=10`).
    pub lattice: String,
}

/// The rates of `[boom.rates]` in SI, `DEFAULT_RATES` where a rate is left out.
pub(crate) fn rates_of(r: &RatesSpec) -> BoomRates {
    let deg = |x: Option<f64>, d: f64| x.map_or(d, f64::to_radians);
    let d = DEFAULT_RATES;
    BoomRates {
        theta1_rad_per_s: deg(r.theta1_deg_per_s, d.theta1_rad_per_s),
        theta2_rad_per_s: deg(r.theta2_deg_per_s, d.theta2_rad_per_s),
        theta3_rad_per_s: deg(r.theta3_deg_per_s, d.theta3_rad_per_s),
        theta4_rad_per_s: deg(r.theta4_deg_per_s, d.theta4_rad_per_s),
        ext_m_per_s: r.ext_m_per_s.unwrap_or(d.ext_m_per_s),
    }
}

/// The planning inputs of a loaded scenario.
pub fn settings(sc: &Scenario) -> PlanSettings {
    let r = sc.spec.boom.rates.clone().unwrap_or_default();
    let rates = rates_of(&r);
    let rates_from_file = [
        r.theta1_deg_per_s,
        r.theta2_deg_per_s,
        r.theta3_deg_per_s,
        r.theta4_deg_per_s,
        r.ext_m_per_s,
    ]
    .iter()
    .all(Option::is_some);
    let p = sc.spec.plan.clone().unwrap_or_default();
    PlanSettings {
        rates,
        rates_from_file,
        stage_m: p.stage_m.unwrap_or(DEFAULT_STAGE_M),
        min_margin_m: p.min_margin_m.unwrap_or(DEFAULT_MIN_MARGIN_M),
        lattice: p.lattice.unwrap_or_else(|| DEFAULT_LATTICE.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_and_plan_defaults_come_from_the_file_or_the_constants() {
        let sc = crate::scenario::load(
            "paper-fig4",
            &[
                "boom.rates.theta1_deg_per_s=12".into(),
                "plan.stage_m=1.5".into(),
            ],
        )
        .unwrap();
        let s = settings(&sc);
        assert!((s.rates.theta1_rad_per_s - 12f64.to_radians()).abs() < 1e-15);
        assert_eq!(s.rates.ext_m_per_s, DEFAULT_RATES.ext_m_per_s);
        assert!(!s.rates_from_file);
        assert_eq!(s.stage_m, 1.5);
        assert_eq!(s.min_margin_m, DEFAULT_MIN_MARGIN_M);
    }

    #[test]
    fn a_rate_out_of_range_names_the_field_and_the_range() {
        let e = crate::scenario::load("paper-fig4", &["boom.rates.ext_m_per_s=0".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("boom.rates.ext_m_per_s"), "{e}");
        assert!(e.contains("0.0001"), "{e}");
        let e = crate::scenario::load("paper-fig4", &["plan.stage_m=1000".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("plan.stage_m"), "{e}");
    }
}
