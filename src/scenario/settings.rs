//! Validated render and safety settings: what the scene, the renderer and the outputs take.
//!
//! [`super::load`] builds them once from the file's `[render]` and `[safety]` tables, after
//! the range table ([`super::ranges::RANGES`]) and the checks below have passed, so a value of
//! these types is always in range: a frame size of 16 to 7680 by 16 to 4320 px, MSAA 1 or 4,
//! 1 to 120 fps, a finite increasing colour range, a camera with a field of view of 5 to 120
//! degrees whose eye is not its target. Their fields are private; the only ways to make one are
//! the loader and the always-valid constructors ([`CameraSettings::preset`],
//! [`Default`]). Every CLI override (`--width`, `--fps`, ...) is a `--set` through the loader.

use serde::{Deserialize, Serialize};

use super::build::{Check, FieldIssue};
use super::ranges::num;
use super::spec::{CameraSpec, RenderSpec, SafetySpec};

/// The camera presets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CameraPreset {
    #[default]
    Iso,
    Side,
    Rear,
    Top,
    Follow,
}

/// What colours soil and tires.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColorBy {
    #[default]
    RollingResistanceN,
    RollingResistanceCoefficient,
    SinkageM,
    GroundPressurePa,
}

/// How much of the per-wheel text panel a frame shows (`render.panel`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PanelMode {
    /// The time, the pose, a row per wheel and the margins.
    Full,
    /// Two short lines: time and stability margin; total rolling resistance and the deepest
    /// sinkage (with lifted wheels and alarms on lines of their own).
    #[default]
    Compact,
    /// No panel (the event banner still shows).
    None,
}

impl PanelMode {
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// The colour maps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Colormap {
    #[default]
    Viridis,
    Magma,
    Inferno,
    Plasma,
    Cividis,
}

/// A validated camera: a preset, optionally placed freely (eye and/or target in the truck
/// frame at time 0, m), and a vertical field of view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraSettings {
    preset: CameraPreset,
    eye_m: Option<[f64; 3]>,
    target_m: Option<[f64; 3]>,
    fov_deg: f64,
}

impl CameraSettings {
    /// A preset with the default field of view (40 degrees), placed by the preset alone.
    pub fn preset(preset: CameraPreset) -> Self {
        Self {
            preset,
            eye_m: None,
            target_m: None,
            fov_deg: 40.0,
        }
    }

    /// The same camera (field of view, free placement) with another preset.
    pub fn with_preset(self, preset: CameraPreset) -> Self {
        Self { preset, ..self }
    }

    pub fn camera_preset(&self) -> CameraPreset {
        self.preset
    }

    /// Free eye position (truck frame, m), overriding the preset's.
    pub fn eye_m(&self) -> Option<[f64; 3]> {
        self.eye_m
    }

    /// Free target (truck frame, m), overriding the preset's.
    pub fn target_m(&self) -> Option<[f64; 3]> {
        self.target_m
    }

    /// Vertical field of view (deg), 5 to 120.
    pub fn fov_deg(&self) -> f64 {
        self.fov_deg
    }
}

impl Default for CameraSettings {
    fn default() -> Self {
        Self::preset(CameraPreset::default())
    }
}

/// Validated `[render]` settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderSettings {
    width_px: u32,
    height_px: u32,
    msaa: u32,
    fps: f64,
    camera: CameraSettings,
    color_by: ColorBy,
    colormap: Colormap,
    color_range: Option<[f64; 2]>,
    panel: PanelMode,
}

impl RenderSettings {
    /// Frame width (px), 16 to 7680.
    pub fn width_px(&self) -> u32 {
        self.width_px
    }

    /// Frame height (px), 16 to 4320.
    pub fn height_px(&self) -> u32 {
        self.height_px
    }

    /// Multisample count: 1 or 4.
    pub fn msaa(&self) -> u32 {
        self.msaa
    }

    /// Frames per second, 1 to 120.
    pub fn fps(&self) -> f64 {
        self.fps
    }

    pub fn camera(&self) -> &CameraSettings {
        &self.camera
    }

    pub fn color_by(&self) -> ColorBy {
        self.color_by
    }

    pub fn colormap(&self) -> Colormap {
        self.colormap
    }

    /// The fixed colour range `[min, max]` in the unit of [`Self::color_by`] (finite,
    /// max > min); `None`: the whole run's range.
    pub fn color_range(&self) -> Option<[f64; 2]> {
        self.color_range
    }

    /// How much of the text panel a frame shows (`render.panel`, default compact).
    pub fn panel(&self) -> PanelMode {
        self.panel
    }
}

impl Default for RenderSettings {
    /// The defaults of an empty `[render]` table (1280 x 720, MSAA 4, 30 fps, iso camera,
    /// rolling resistance on viridis over the run's range).
    fn default() -> Self {
        from_spec(&RenderSpec::default())
    }
}

/// Validated `[safety]` settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafetySettings {
    margin_threshold_m: f64,
}

impl SafetySettings {
    /// A stability margin below this (m) is an event, 0 to 5.
    pub fn margin_threshold_m(&self) -> f64 {
        self.margin_threshold_m
    }
}

impl Default for SafetySettings {
    fn default() -> Self {
        safety(&SafetySpec::default())
    }
}

fn camera_from(spec: &CameraSpec) -> CameraSettings {
    CameraSettings {
        preset: spec.preset,
        eye_m: spec.eye_m,
        target_m: spec.target_m,
        fov_deg: spec.fov_deg,
    }
}

fn from_spec(r: &RenderSpec) -> RenderSettings {
    RenderSettings {
        width_px: r.width_px,
        height_px: r.height_px,
        msaa: r.msaa,
        fps: r.fps,
        camera: camera_from(&r.camera),
        color_by: r.color_by,
        colormap: r.colormap,
        color_range: r.color_range,
        panel: r.panel,
    }
}

/// What the range table cannot say (a discrete msaa, a camera that looks somewhere, a colour
/// range that is a range), then the settings. The range table's checks of `[render]` (sizes,
/// fps, field of view, finite coordinates) are made by the caller before; the result is used
/// only when neither found an issue.
pub(crate) fn render(c: &mut Check, spec: &RenderSpec) -> RenderSettings {
    let r = spec;
    let mut fail = |path: &str, message: String| {
        c.issues.push(FieldIssue {
            path: path.into(),
            message,
        })
    };
    if r.msaa != 1 && r.msaa != 4 {
        fail("render.msaa", format!("must be 1 or 4 (got {})", r.msaa));
    }
    if let (Some(e), Some(t)) = (r.camera.eye_m, r.camera.target_m) {
        if e == t {
            fail(
                "render.camera.eye_m",
                "eye and target must be distinct".into(),
            );
        }
    }
    if let Some([lo, hi]) = r.color_range {
        // Non-finite ends are the range table's (refused outside -1e9 to 1e9).
        if !(hi > lo) {
            fail(
                "render.color_range",
                format!(
                    "must be [min, max] with max > min (got [{}, {}])",
                    num(lo),
                    num(hi)
                ),
            );
        }
    }
    from_spec(spec)
}

/// The `[safety]` settings (their range is the range table's).
pub(crate) fn safety(spec: &SafetySpec) -> SafetySettings {
    SafetySettings {
        margin_threshold_m: spec.margin_threshold_m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(sets: &[&str]) -> Result<crate::scenario::Scenario, String> {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        crate::scenario::load("paper-fig4", &sets).map_err(|e| e.to_string())
    }

    #[test]
    fn the_loader_builds_the_settings_from_the_file_and_the_overrides() {
        let sc = load(&[
            "render.width_px=320",
            "render.height_px=200",
            "render.msaa=1",
            "render.fps=12.5",
            "render.color_by=\"sinkage_m\"",
            "render.colormap=\"magma\"",
            "render.color_range=[0.0, 80.0]",
            "render.camera.preset=\"top\"",
            "render.camera.fov_deg=55",
            "render.camera.eye_m=[9.0, -4.0, 6.0]",
            "safety.margin_threshold_m=0.4",
        ])
        .unwrap();
        let r = sc.render;
        assert_eq!((r.width_px(), r.height_px(), r.msaa()), (320, 200, 1));
        assert_eq!(r.fps(), 12.5);
        assert_eq!(r.color_by(), ColorBy::SinkageM);
        assert_eq!(r.colormap(), Colormap::Magma);
        assert_eq!(r.color_range(), Some([0.0, 80.0]));
        let c = r.camera();
        assert_eq!(c.camera_preset(), CameraPreset::Top);
        assert_eq!(c.fov_deg(), 55.0);
        assert_eq!(c.eye_m(), Some([9.0, -4.0, 6.0]));
        assert_eq!(c.target_m(), None);
        assert_eq!(sc.safety.margin_threshold_m(), 0.4);
        // with_preset keeps the rest of the camera.
        let side = c.with_preset(CameraPreset::Side);
        assert_eq!(side.camera_preset(), CameraPreset::Side);
        assert_eq!(
            (side.fov_deg(), side.eye_m()),
            (55.0, Some([9.0, -4.0, 6.0]))
        );
    }

    #[test]
    fn the_defaults_are_those_of_an_empty_render_table() {
        // paper-fig4 writes the defaults out; the CameraSettings default is its camera.
        let sc = load(&[]).unwrap();
        assert_eq!(sc.render, RenderSettings::default());
        assert_eq!(*sc.render.camera(), CameraSettings::default());
        assert_eq!(sc.safety, SafetySettings::default());
        let d = RenderSettings::default();
        assert_eq!(
            (d.width_px(), d.height_px(), d.msaa(), d.fps()),
            (1280, 720, 4, 30.0)
        );
    }

    #[test]
    fn settings_out_of_range_are_refused_at_load_naming_the_field() {
        for (set, field) in [
            ("render.fps=0", "render.fps"),
            ("render.fps=nan", "render.fps"),
            ("render.width_px=8", "render.width_px"),
            ("render.msaa=2", "render.msaa"),
            ("render.color_range=[5.0, 5.0]", "render.color_range"),
            ("render.color_range=[0.0, inf]", "render.color_range"),
            ("render.camera.fov_deg=1", "render.camera.fov_deg"),
            ("safety.margin_threshold_m=-1", "safety.margin_threshold_m"),
        ] {
            let e = load(&[set]).unwrap_err();
            assert!(e.contains(&format!("field `{field}")), "{set}: {e}");
            assert!(e.contains(&format!("--set {set}")), "{set}: {e}");
        }
        let e = load(&[
            "render.camera.eye_m=[1.0, 2.0, 3.0]",
            "render.camera.target_m=[1.0, 2.0, 3.0]",
        ])
        .unwrap_err();
        assert!(
            e.contains("render.camera.eye_m") && e.contains("distinct"),
            "{e}"
        );
    }
}
