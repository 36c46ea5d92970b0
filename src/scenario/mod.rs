//! Scenario files: TOML in, validated physics inputs out.
//!
//! A scenario describes one study: the truck, the boom chain, the tires, the soil, the ground,
//! a pose and an animation, and how to render it. [`load`] reads a file (or an embedded preset
//! by name), applies `--set key.path=value` overrides, deserialises with unknown fields refused,
//! validates every value, and builds the [`Machine`] once. Every error names the file, the line,
//! the field and the allowed range.

pub mod blame;
pub mod build;
pub mod locate;
pub mod overrides;
pub mod soils;
pub mod spec;

use std::path::Path;

use crate::physics::{Machine, Pose, PoseVar};
use build::{Check, FieldIssue};
use spec::{AnimationSpec, ScenarioSpec};

/// Presets shipped in `assets/scenarios/`, embedded in the binary.
pub const PRESETS: &[(&str, &str)] = &[
    (
        "paper-fig4",
        include_str!("../../assets/scenarios/paper-fig4.toml"),
    ),
    (
        "side-slope-rollover",
        include_str!("../../assets/scenarios/side-slope-rollover.toml"),
    ),
    (
        "liftoff",
        include_str!("../../assets/scenarios/liftoff.toml"),
    ),
    (
        "soft-soil-traction",
        include_str!("../../assets/scenarios/soft-soil-traction.toml"),
    ),
    (
        "safe-morphing",
        include_str!("../../assets/scenarios/safe-morphing.toml"),
    ),
];

/// A loaded, validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    pub name: String,
    /// The file path, or `preset:NAME`.
    pub origin: String,
    /// The spec as resolved, overrides applied.
    pub spec: ScenarioSpec,
    pub machine: Machine,
    /// The `[pose]` section.
    pub pose: Pose,
    pub animation: Animation,
}

impl Scenario {
    /// The resolved scenario as TOML, for run records.
    pub fn resolved_toml(&self) -> String {
        toml::to_string(&self.spec).unwrap_or_default()
    }

    /// The same machine with another ground (for slope sweeps and checks).
    pub fn machine_on(&self, ground: crate::physics::Ground) -> Machine {
        let mut m = self.machine.clone();
        m.ground = ground;
        m
    }
}

/// Pose keyframes over time, linear in between.
#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    /// `(time_s, pose)`, strictly increasing in time, the first at 0.
    pub keyframes: Vec<(f64, Pose)>,
    pub creep_speed_m_per_s: f64,
}

impl Animation {
    pub fn duration_s(&self) -> f64 {
        self.keyframes.last().map(|k| k.0).unwrap_or(0.0)
    }

    /// The pose at `t_s`, held at the ends.
    pub fn pose_at(&self, t_s: f64) -> Pose {
        let k = &self.keyframes;
        if t_s <= k[0].0 || k.len() == 1 {
            return k[0].1;
        }
        let i = k.partition_point(|f| f.0 <= t_s);
        if i >= k.len() {
            return k[k.len() - 1].1;
        }
        let (t0, p0) = k[i - 1];
        let (t1, p1) = k[i];
        let u = (t_s - t0) / (t1 - t0);
        let mut p = p0;
        for v in PoseVar::ALL {
            p.set(v, p0.get(v) + u * (p1.get(v) - p0.get(v)));
        }
        p
    }
}

/// Why a scenario could not be loaded. Each says where and how to fix it.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("`{given}` is neither a file nor a preset; presets: {presets}")]
    NotFound { given: String, presets: String },
    #[error("{file}: cannot read: {error}")]
    Io { file: String, error: std::io::Error },
    #[error("{file}: {message}")]
    Syntax { file: String, message: String },
    #[error(transparent)]
    Override(#[from] overrides::OverrideError),
    #[error("{}", format_invalid(file, issues))]
    Invalid { file: String, issues: Vec<Located> },
}

/// A field issue with where it was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Located {
    pub field: String,
    pub message: String,
    /// 1-based line in the file, when the field is written there.
    pub line: Option<usize>,
    /// The `--set` argument that gave the value, when it came from the command line.
    pub set_by: Option<String>,
}

fn format_invalid(file: &str, issues: &[Located]) -> String {
    let mut s = format!("{file}: {} invalid field(s):", issues.len());
    for i in issues {
        let place = match (&i.set_by, i.line) {
            (Some(arg), _) => format!("--set {arg}"),
            (None, Some(l)) => format!("{file}:{l}"),
            (None, None) => file.to_string(),
        };
        s.push_str(&format!("\n  {place}: field `{}` {}", i.field, i.message));
    }
    s
}

/// The text of a source: a file, or an embedded preset by name.
pub fn read_source(source: &str) -> Result<(String, String), ScenarioError> {
    let path = Path::new(source);
    if path.exists() {
        let text = std::fs::read_to_string(path).map_err(|error| ScenarioError::Io {
            file: source.to_string(),
            error,
        })?;
        return Ok((source.to_string(), text));
    }
    let name = source.trim_end_matches(".toml");
    let name = name.rsplit('/').next().unwrap_or(name);
    if let Some((n, text)) = PRESETS.iter().find(|(n, _)| *n == name) {
        return Ok((format!("preset:{n}"), text.to_string()));
    }
    Err(ScenarioError::NotFound {
        given: source.to_string(),
        presets: PRESETS.iter().map(|p| p.0).collect::<Vec<_>>().join(", "),
    })
}

/// Loads a scenario from a file path or preset name, with `--set` overrides.
pub fn load(source: &str, overrides_args: &[String]) -> Result<Scenario, ScenarioError> {
    let (origin, text) = read_source(source)?;
    from_text(&origin, &text, overrides_args)
}

/// Parses, overrides, deserialises and validates scenario text; `origin` names it in errors.
pub fn from_text(
    origin: &str,
    text: &str,
    overrides_args: &[String],
) -> Result<Scenario, ScenarioError> {
    let mut table: toml::Table =
        text.parse()
            .map_err(|e: toml::de::Error| ScenarioError::Syntax {
                file: origin.to_string(),
                message: e.to_string().trim_end().to_string(),
            })?;
    let set_paths = overrides::apply_all(&mut table, overrides_args)?;
    let locate = |field: &str| -> Located {
        let set_by = overrides_args
            .iter()
            .zip(&set_paths)
            .rev()
            .find(|(_, p)| {
                field == p.as_str()
                    || field.starts_with(&format!("{p}."))
                    || field.starts_with(&format!("{p}["))
            })
            .map(|(a, _)| a.clone());
        Located {
            field: field.to_string(),
            message: String::new(),
            line: locate::line_of(text, &locate::parse_path(field)),
            set_by,
        }
    };
    let spec: ScenarioSpec =
        serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
            let mut path = e.path().to_string();
            let inner = e.into_inner().to_string();
            let inner = inner.trim_end().to_string();
            // Unknown fields: point at the unknown key itself.
            if let Some(rest) = inner.strip_prefix("unknown field `") {
                if let Some(name) = rest.split('`').next() {
                    path = if path == "." {
                        name.to_string()
                    } else {
                        format!("{path}.{name}")
                    };
                }
            }
            let mut l = locate(if path == "." { "" } else { &path });
            l.message = inner;
            ScenarioError::Invalid {
                file: origin.to_string(),
                issues: vec![l],
            }
        })?;
    build_scenario(origin, spec, &locate)
}

fn build_scenario(
    origin: &str,
    spec: ScenarioSpec,
    locate: &dyn Fn(&str) -> Located,
) -> Result<Scenario, ScenarioError> {
    let mut c = Check::default();
    if spec.name.is_empty()
        || !spec
            .name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || ch == '-' || ch == '_')
    {
        c.issues.push(FieldIssue {
            path: "name".into(),
            message: format!(
                "must be non-empty letters, digits, `-` or `_` (got {:?})",
                spec.name
            ),
        });
    }
    let machine = build::machine(&mut c, &spec);
    if c.issues.is_empty() {
        build::check_deflection_capacity(&mut c, &spec, &machine);
    }
    let pose = build::pose(&mut c, "pose", &spec.pose, &spec.boom.limits);
    let animation = animation(&mut c, &spec, &pose, &machine);
    render_checks(&mut c, &spec);
    if !c.issues.is_empty() {
        let issues = c
            .issues
            .into_iter()
            .map(|i| {
                let mut l = locate(&i.path);
                l.message = i.message;
                l
            })
            .collect();
        return Err(ScenarioError::Invalid {
            file: origin.to_string(),
            issues,
        });
    }
    Ok(Scenario {
        name: spec.name.clone(),
        origin: origin.to_string(),
        spec,
        machine,
        pose,
        animation,
    })
}

/// The default animation when none is given: the turntable from its lower to its upper limit
/// over 12 s, the rest of the pose as in `[pose]`.
fn default_animation(pose: &Pose, machine: &Machine) -> Animation {
    let [lo, hi] = machine.boom.limits.theta1_rad;
    let mut a = *pose;
    a.theta1_rad = lo;
    let mut b = *pose;
    b.theta1_rad = hi;
    let keyframes = if hi > lo {
        vec![(0.0, a), (12.0, b)]
    } else {
        vec![(0.0, a)]
    };
    Animation {
        keyframes,
        creep_speed_m_per_s: 0.0,
    }
}

fn animation(c: &mut Check, spec: &ScenarioSpec, base: &Pose, machine: &Machine) -> Animation {
    let Some(AnimationSpec {
        keyframes,
        creep_speed_m_per_s,
    }) = &spec.animation
    else {
        return default_animation(base, machine);
    };
    if !(creep_speed_m_per_s.is_finite() && (0.0..=5.0).contains(creep_speed_m_per_s)) {
        c.issues.push(FieldIssue {
            path: "animation.creep_speed_m_per_s".into(),
            message: format!("must be in [0, 5] m/s, a creep (got {creep_speed_m_per_s})"),
        });
    }
    if keyframes.is_empty() {
        c.issues.push(FieldIssue {
            path: "animation.keyframes".into(),
            message: "needs at least one keyframe".into(),
        });
        return default_animation(base, machine);
    }
    let mut out = Vec::with_capacity(keyframes.len());
    let mut last_pose = spec.pose.clone();
    for (i, k) in keyframes.iter().enumerate() {
        let p = format!("animation.keyframes[{i}]");
        if i == 0 && k.time_s != 0.0 {
            c.issues.push(FieldIssue {
                path: format!("{p}.time_s"),
                message: format!("the first keyframe must be at 0 s (got {})", k.time_s),
            });
        }
        if !k.time_s.is_finite() || (i > 0 && k.time_s <= keyframes[i - 1].time_s) {
            c.issues.push(FieldIssue {
                path: format!("{p}.time_s"),
                message: format!("must be finite and strictly increasing (got {})", k.time_s),
            });
        }
        // A missing variable holds its previous keyframe's value.
        let mut ps = last_pose.clone();
        if let Some(v) = k.theta1_deg {
            ps.theta1_deg = v;
        }
        if let Some(v) = k.theta2_deg {
            ps.theta2_deg = v;
        }
        if let Some(v) = k.theta3_deg {
            ps.theta3_deg = v;
        }
        if let Some(v) = k.theta4_deg {
            ps.theta4_deg = v;
        }
        if let Some(v) = k.ext_m {
            ps.ext_m = v;
        }
        let pose = build::pose(c, &p, &ps, &spec.boom.limits);
        out.push((k.time_s, pose));
        last_pose = ps;
    }
    Animation {
        keyframes: out,
        creep_speed_m_per_s: *creep_speed_m_per_s,
    }
}

fn render_checks(c: &mut Check, spec: &ScenarioSpec) {
    let r = &spec.render;
    let mut fail = |path: &str, message: String| {
        c.issues.push(FieldIssue {
            path: path.into(),
            message,
        })
    };
    if !(16..=7680).contains(&r.width_px) {
        fail(
            "render.width_px",
            format!("must be in [16, 7680] (got {})", r.width_px),
        );
    }
    if !(16..=4320).contains(&r.height_px) {
        fail(
            "render.height_px",
            format!("must be in [16, 4320] (got {})", r.height_px),
        );
    }
    if r.msaa != 1 && r.msaa != 4 {
        fail("render.msaa", format!("must be 1 or 4 (got {})", r.msaa));
    }
    if !(r.fps.is_finite() && r.fps >= 1.0 && r.fps <= 120.0) {
        fail("render.fps", format!("must be in [1, 120] (got {})", r.fps));
    }
    if !(r.camera.fov_deg.is_finite() && (5.0..=120.0).contains(&r.camera.fov_deg)) {
        fail(
            "render.camera.fov_deg",
            format!("must be in [5, 120] (got {})", r.camera.fov_deg),
        );
    }
    if let (Some(e), Some(t)) = (r.camera.eye_m, r.camera.target_m) {
        if e.iter().chain(t.iter()).any(|x| !x.is_finite()) || e == t {
            fail(
                "render.camera.eye_m",
                "eye and target must be finite and distinct".into(),
            );
        }
    }
    if let Some([lo, hi]) = r.color_range {
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            fail(
                "render.color_range",
                format!("must be [min, max] with max > min (got [{lo}, {hi}])"),
            );
        }
    }
    let t = spec.safety.margin_threshold_m;
    if !(t.is_finite() && t >= 0.0) {
        fail(
            "safety.margin_threshold_m",
            format!("must be >= 0 (got {t})"),
        );
    }
}
