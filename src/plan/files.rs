//! The plan as text: `plan.json` and the planned scenario (the scenario with the plan's
//! keyframes in `[animation]`, so that `boomsim drive` and `boomsim render` replay it). The
//! caller writes them (`output::write_atomic`).

use super::{Plan, PlanError};
use crate::physics::PoseVar;
use crate::scenario::spec::{AnimationSpec, KeyframeSpec};
use crate::scenario::Scenario;

/// `plan.json`.
pub fn plan_json(plan: &Plan) -> Result<String, PlanError> {
    serde_json::to_string_pretty(plan).map_err(|e| PlanError::Json(e.to_string()))
}

/// The planned scenario's name: `<name>-plan`.
pub fn planned_name(sc: &Scenario) -> String {
    format!("{}-plan", sc.name)
}

/// The scenario with the plan's keyframes, as TOML. File paths in `[terrain]` and
/// `[soil_map]` are made absolute (the file is written elsewhere than the original).
pub fn planned_scenario_toml(sc: &Scenario, plan: &Plan) -> Result<String, PlanError> {
    let mut spec = sc.spec.clone();
    spec.name = planned_name(sc);
    spec.description = format!(
        "{} -- boom plan ({}, lattice {}, {} stages of {} m) from `boomsim plan`",
        sc.spec.description,
        plan.options.goal.name(),
        plan.lattice,
        plan.stages,
        plan.options.stage_m
    );
    let base = crate::scenario::terrain::base_dir(&sc.origin);
    let abs = |f: &mut Option<String>| {
        if let Some(p) = f.as_mut() {
            let path = base.join(&*p);
            let path = path.canonicalize().unwrap_or(path);
            *p = path.to_string_lossy().into_owned();
        }
    };
    if let Some(t) = spec.terrain.as_mut() {
        abs(&mut t.file);
    }
    if let Some(m) = spec.soil_map.as_mut() {
        abs(&mut m.file);
    }
    let lim = &sc.spec.boom.limits;
    let limit = |v: PoseVar| match v {
        PoseVar::Theta1 => lim.theta1_deg,
        PoseVar::Theta2 => lim.theta2_deg,
        PoseVar::Theta3 => lim.theta3_deg,
        PoseVar::Theta4 => lim.theta4_deg,
        PoseVar::Ext => lim.ext_m,
    };
    // Degrees and back may land one ulp past a limit written in degrees: keep to the limit.
    let user = |p: &crate::physics::Pose, v: PoseVar| {
        let [lo, hi] = limit(v);
        p.get_user(v).clamp(lo, hi)
    };
    spec.animation = Some(AnimationSpec {
        keyframes: plan
            .keyframes
            .iter()
            .map(|(t, p)| KeyframeSpec {
                time_s: *t,
                theta1_deg: Some(user(p, PoseVar::Theta1)),
                theta2_deg: Some(user(p, PoseVar::Theta2)),
                theta3_deg: Some(user(p, PoseVar::Theta3)),
                theta4_deg: Some(user(p, PoseVar::Theta4)),
                ext_m: Some(user(p, PoseVar::Ext)),
            })
            .collect(),
        creep_speed_m_per_s: 0.0,
    });
    toml::to_string(&spec).map_err(|e| PlanError::Toml(e.to_string()))
}
