//! The plan as text: `plan.json` and the planned scenario (the scenario with the plan's
//! keyframes in `[animation]`, so that `boomsim drive` and `boomsim render` replay it). The
//! caller writes them (`output::write_atomic`).

use std::path::{Path, PathBuf};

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

/// The files `boomsim plan` writes into `dir`: `plan.json` and the planned scenario.
pub fn output_paths(sc: &Scenario, dir: &Path) -> [PathBuf; 2] {
    [
        dir.join("plan.json"),
        dir.join(format!("{}.toml", planned_name(sc))),
    ]
}

/// The files a scenario was read from: its own file (not for a preset) and its `[terrain]`
/// and `[soil_map]` grids.
fn input_paths(sc: &Scenario) -> Vec<PathBuf> {
    let mut v = Vec::new();
    if !sc.origin.starts_with("preset:") {
        v.push(PathBuf::from(&sc.origin));
    }
    let base = crate::scenario::terrain::base_dir(&sc.origin);
    let files = [
        sc.spec.terrain.as_ref().and_then(|t| t.file.as_ref()),
        sc.spec.soil_map.as_ref().and_then(|m| m.file.as_ref()),
    ];
    v.extend(files.into_iter().flatten().map(|f| base.join(f)));
    v
}

/// A path made absolute with its links resolved, also for a file not yet there (its folder
/// resolved, its name kept); `None` where neither resolves.
fn resolved(p: &Path) -> Option<PathBuf> {
    if let Ok(c) = p.canonicalize() {
        return Some(c);
    }
    let name = p.file_name()?;
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    dir.canonicalize().ok().map(|d| d.join(name))
}

/// Before the plan: every output path can be written (`output::preflight`: not a folder, its
/// folder can be made and takes a file), and none is a file the scenario was read from (a plan
/// of `NAME-plan.toml` into its own folder would replace its input). Paths are compared
/// canonicalised, so `./a/../a/x.toml` and a link to it are the same file.
pub fn check_outputs(sc: &Scenario, outputs: &[PathBuf]) -> Result<(), PlanError> {
    crate::output::preflight(outputs).map_err(|e| PlanError::Output(e.to_string()))?;
    let inputs: Vec<(PathBuf, PathBuf)> = input_paths(sc)
        .into_iter()
        .filter_map(|p| resolved(&p).map(|r| (p, r)))
        .collect();
    for out in outputs {
        let Some(r) = resolved(out) else { continue };
        if let Some((input, _)) = inputs.iter().find(|(_, i)| *i == r) {
            return Err(PlanError::OverwritesInput {
                output: out.clone(),
                input: input.clone(),
            });
        }
    }
    Ok(())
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
