//! Training-video inputs of a scenario: `[[captions]]` (timed lower-thirds), the
//! `[render.title_card]` and `[render.end_card]` (extra frames before and after the run), and
//! the user meshes (`mesh = "file.glb"` with `mesh_transform`) that parts and links may draw
//! instead of their box. The mass model always keeps the box: a mesh changes only the picture.
//!
//! `video` validates the spec once, when the scenario is loaded: caption times inside the
//! animation and at least one frame apart, text of one visible line of at most
//! `MAX_CAPTION_CHARS` characters (no control, format, separator, private-use or
//! noncharacter code points: `text_issue`), no two captions at one position at once; card
//! durations and texts; each mesh file read and parsed ([`crate::mesh_io::gltf`]), relative to
//! the scenario file, and placed within [`MESH_REACH_M`] of the box it replaces. Every error
//! names the field.

use std::path::Path;
use std::sync::Arc;

use glam::{DMat4, DQuat, DVec3, EulerRot, Mat4, Quat, Vec3};
use serde::{Deserialize, Serialize};

use super::build::Check;
use super::ranges::num;
use super::spec::{PartSpec, ScenarioSpec};
use crate::mesh_io::TriangleMesh;
use crate::units::num::Sig;

/// Longest caption (characters): two seconds of reading at 720p across a lower third.
pub(crate) const MAX_CAPTION_CHARS: usize = 120;

/// Longest card title (characters).
pub(crate) const MAX_TITLE_CHARS: usize = 80;

/// Longest card subtitle (characters).
pub(crate) const MAX_SUBTITLE_CHARS: usize = 160;

/// Most user captions in one scenario.
pub(crate) const MAX_CAPTIONS: usize = 500;

/// How far a user mesh, placed by its `mesh_transform`, may reach beyond the box of the part or
/// link it is drawn for, on every axis (m): room for a model larger than the mass model's box
/// or with its origin elsewhere, while the auto-framed camera still shows the truck (a mesh
/// reaching 3e38 m frames only sky).
pub const MESH_REACH_M: f64 = 10.0;

/// Where a caption is drawn.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, Serialize, Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum CaptionPosition {
    /// Lower third, left-aligned.
    LowerLeft,
    /// Lower third, centred (default).
    #[default]
    LowerCentre,
    /// Lower third, right-aligned.
    LowerRight,
    /// A strip at the top of the frame.
    Top,
}

/// `[[captions]]`: a text shown from `start_s` to `end_s` on the animation clock.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaptionSpec {
    /// Shown from (s), 0 to the run's end, before `end_s`.
    pub start_s: f64,
    /// Hidden at (s), after `start_s`, at most the run's end.
    pub end_s: f64,
    /// One line, 1 to 120 characters.
    pub text: String,
    /// `lower_left`, `lower_centre` (default), `lower_right` or `top`.
    #[serde(default)]
    pub position: CaptionPosition,
}

/// `[render.title_card]` / `[render.end_card]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CardSpec {
    /// Whether the card is drawn (default true once the table is written).
    #[serde(default = "yes")]
    pub enable: bool,
    /// How long the card is shown (s), 0.5 to 30; default 3.
    #[serde(default = "default_card_s")]
    pub duration_s: f64,
    /// Default: the scenario's name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub title: Option<String>,
    /// Default: the date and the key resolved parameters.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub subtitle: Option<String>,
}

fn yes() -> bool {
    true
}

fn default_card_s() -> f64 {
    3.0
}

/// `mesh_transform`: from the file's axes (already turned to the truck's, see
/// [`crate::mesh_io::gltf`]) into the part's or link's frame: scaled, then rotated about x,
/// y and z (in that order), then moved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshTransformSpec {
    /// Moved by (m), each within 30 m.
    #[serde(default)]
    pub translation_m: [f64; 3],
    /// Rotated about x, then y, then z (deg), each -360 to 360.
    #[serde(default)]
    pub rotation_deg: [f64; 3],
    /// Uniform scale, 1e-4 to 1e4 (0.001 for a model in millimetres).
    #[serde(default = "unit_scale")]
    pub scale: f64,
}

fn unit_scale() -> f64 {
    1.0
}

impl Default for MeshTransformSpec {
    fn default() -> Self {
        Self {
            translation_m: [0.0; 3],
            rotation_deg: [0.0; 3],
            scale: 1.0,
        }
    }
}

impl MeshTransformSpec {
    /// The transform as a matrix (f32, for the scene).
    pub fn matrix(&self) -> Mat4 {
        let r = self.rotation_deg.map(|d| (d as f32).to_radians());
        Mat4::from_scale_rotation_translation(
            Vec3::splat(self.scale as f32),
            Quat::from_euler(EulerRot::ZYX, r[2], r[1], r[0]),
            Vec3::from_array(self.translation_m.map(|v| v as f32)),
        )
    }

    /// The same transform in f64, for the extent check (a far point overflows no f32 there).
    fn matrix_f64(&self) -> DMat4 {
        let r = self.rotation_deg.map(f64::to_radians);
        DMat4::from_scale_rotation_translation(
            DVec3::splat(self.scale),
            DQuat::from_euler(EulerRot::ZYX, r[2], r[1], r[0]),
            DVec3::from_array(self.translation_m),
        )
    }
}

/// A validated caption.
#[derive(Debug, Clone, PartialEq)]
pub struct Caption {
    /// When it appears, s on the animation clock.
    pub start_s: f64,
    /// When it goes, s (after `start_s`).
    pub end_s: f64,
    /// The text.
    pub text: String,
    /// Where on the frame.
    pub position: CaptionPosition,
}

/// A validated card, its text resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct Card {
    /// How long the card shows, s.
    pub duration_s: f64,
    /// The title line.
    pub title: String,
    /// Lines under the title.
    pub subtitle: Vec<String>,
}

/// A user mesh, read, in its owner's frame (the part's: the truck frame; the link's: its own).
#[derive(Debug, Clone, PartialEq)]
pub struct UserMesh {
    /// The file as written in the scenario.
    pub file: String,
    /// The mesh, shared, placed by its `mesh_transform`.
    pub mesh: Arc<TriangleMesh>,
}

/// Per part (or link), by index: its user mesh, or `None` for its box.
pub(crate) type MeshSlots = Vec<Option<Arc<TriangleMesh>>>;

/// The validated training-video inputs of a scenario.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VideoSettings {
    /// User captions, sorted by start time.
    pub captions: Vec<Caption>,
    /// The card before the animation, if any.
    pub title_card: Option<Card>,
    /// The card after it, if any.
    pub end_card: Option<Card>,
    /// Per `truck.parts[i]`: its mesh, if it names one.
    pub part_meshes: Vec<Option<UserMesh>>,
    /// Per `boom.links[i]`: its mesh, if it names one.
    pub link_meshes: Vec<Option<UserMesh>>,
    /// `render.event_captions`: captions from the run's events too.
    pub event_captions: bool,
    /// Per `truck.parts[i]` and `boom.links[i]`: its `look`, if it names one
    /// (`SceneBuilder::with_looks`).
    pub part_looks: Vec<Option<super::spec::PartLook>>,
    /// Per `boom.links[i]`: its `look`, if it names one.
    pub link_looks: Vec<Option<super::spec::PartLook>>,
}

impl VideoSettings {
    /// Seconds of card frames before the run.
    pub fn lead_in_s(&self) -> f64 {
        self.title_card.as_ref().map_or(0.0, |c| c.duration_s)
    }

    /// Seconds of card frames after the run.
    pub fn lead_out_s(&self) -> f64 {
        self.end_card.as_ref().map_or(0.0, |c| c.duration_s)
    }

    /// The meshes for the scene builder (`SceneBuilder::with_user_meshes`): parts, links.
    pub(crate) fn scene_meshes(&self) -> (MeshSlots, MeshSlots) {
        let of = |v: &[Option<UserMesh>]| {
            v.iter()
                .map(|m| m.as_ref().map(|m| m.mesh.clone()))
                .collect()
        };
        (of(&self.part_meshes), of(&self.link_meshes))
    }
}

/// Validates captions, cards and meshes. `duration_s` is the animation's length, `base_dir`
/// where mesh files are looked for, `date` the date the cards show by default.
pub(crate) fn video(
    c: &mut Check,
    spec: &ScenarioSpec,
    duration_s: f64,
    base_dir: &Path,
    date: &str,
) -> VideoSettings {
    let captions = captions(c, &spec.captions, duration_s, spec.render.fps);
    let title_card = card(
        c,
        "render.title_card",
        spec.render.title_card.as_ref(),
        || (spec.name.clone(), default_subtitle(spec, duration_s, date)),
    );
    let end_card = card(c, "render.end_card", spec.render.end_card.as_ref(), || {
        (
            format!("{}: end", spec.name),
            default_subtitle(spec, duration_s, date),
        )
    });
    let part_meshes = spec
        .truck
        .parts
        .iter()
        .enumerate()
        .map(|(i, p)| {
            user_mesh(
                c,
                &format!("truck.parts[{i}]"),
                part_mesh_of(p),
                (p.min_m, p.max_m),
                base_dir,
            )
        })
        .collect();
    let link_meshes = spec
        .boom
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| {
            user_mesh(
                c,
                &format!("boom.links[{i}]"),
                (l.mesh.as_deref(), l.mesh_transform.as_ref()),
                (l.min_m, l.max_m),
                base_dir,
            )
        })
        .collect();
    VideoSettings {
        captions,
        title_card,
        end_card,
        part_meshes,
        link_meshes,
        event_captions: spec.render.event_captions,
        part_looks: spec.truck.parts.iter().map(|p| p.look).collect(),
        link_looks: spec.boom.links.iter().map(|l| l.look).collect(),
    }
}

fn part_mesh_of(p: &PartSpec) -> (Option<&str>, Option<&MeshTransformSpec>) {
    (p.mesh.as_deref(), p.mesh_transform.as_ref())
}

/// Unicode's format characters (general category Cf, Unicode 15.1), inclusive ranges: zero
/// width spaces and joiners, bidirectional marks, embeddings, overrides and isolates, the soft
/// hyphen, the byte order mark, interlinear annotation marks, the tag characters and a few
/// script-specific marks. None is drawn as a glyph; some reorder or hide the text around them.
const FORMAT_CHARS: [(u32, u32); 21] = [
    (0x00AD, 0x00AD),
    (0x0600, 0x0605),
    (0x061C, 0x061C),
    (0x06DD, 0x06DD),
    (0x070F, 0x070F),
    (0x0890, 0x0891),
    (0x08E2, 0x08E2),
    (0x180E, 0x180E),
    (0x200B, 0x200F),
    (0x202A, 0x202E),
    (0x2060, 0x2064),
    (0x2066, 0x206F),
    (0xFEFF, 0xFEFF),
    (0xFFF9, 0xFFFB),
    (0x110BD, 0x110BD),
    (0x110CD, 0x110CD),
    (0x13430, 0x1343F),
    (0x1BCA0, 0x1BCA3),
    (0x1D173, 0x1D17A),
    (0xE0001, 0xE0001),
    (0xE0020, 0xE007F),
];

/// Code points that draw nothing though they are not format characters (the rest of Unicode's
/// default-ignorable set, and the braille blank): a text of only these and spaces shows an
/// empty strip.
const BLANK_CHARS: [(u32, u32); 10] = [
    (0x034F, 0x034F),
    (0x115F, 0x1160),
    (0x17B4, 0x17B5),
    (0x180B, 0x180F),
    (0x2800, 0x2800),
    (0x3164, 0x3164),
    (0xFE00, 0xFE0F),
    (0xFFA0, 0xFFA0),
    (0xFFF0, 0xFFF8),
    (0xE0100, 0xE01EF),
];

fn in_table(table: &[(u32, u32)], ch: char) -> bool {
    let u = u32::from(ch);
    table.iter().any(|&(a, b)| (a..=b).contains(&u))
}

/// Why `ch` may not stand in a caption or card, or `None`.
fn refused_char(ch: char) -> Option<&'static str> {
    let u = u32::from(ch);
    if ch.is_control() {
        Some("a control character: the text must be one line, without newlines or tabs")
    } else if u == 0x2028 || u == 0x2029 {
        Some("a line or paragraph separator: the text must be one line")
    } else if (0xFDD0..=0xFDEF).contains(&u) || u & 0xFFFE == 0xFFFE {
        Some("a noncharacter")
    } else if in_table(&FORMAT_CHARS, ch) {
        Some(
            "an invisible format character (zero-width space or joiner, bidirectional control, \
             soft hyphen, tag, ...)",
        )
    } else if (0xE000..=0xF8FF).contains(&u) || u >= 0xF0000 {
        Some("a private-use character, which the caption font has no glyph for")
    } else {
        None
    }
}

/// A single line of visible text, 1 to `max` characters; `None` when it is fine. Refused: an
/// empty text, a control, line or paragraph separator, format, private-use or noncharacter code
/// point (naming the first, with its position), a text of only spaces and blank characters.
pub(crate) fn text_issue(text: &str, max: usize) -> Option<String> {
    let n = text.chars().count();
    if text.trim().is_empty() {
        return Some("must not be empty".into());
    }
    if n > max {
        return Some(format!("has {n} characters, more than the {max} allowed"));
    }
    if let Some((i, ch, why)) = text
        .chars()
        .enumerate()
        .find_map(|(i, ch)| refused_char(ch).map(|why| (i, ch, why)))
    {
        return Some(format!(
            "character {} is U+{:04X}, {why}",
            i + 1,
            u32::from(ch)
        ));
    }
    if text
        .chars()
        .all(|ch| ch.is_whitespace() || in_table(&BLANK_CHARS, ch))
    {
        return Some("shows nothing: it has only spaces and blank characters".into());
    }
    None
}

/// The user's captions, validated; `fps` is `render.fps` (a caption must be shown on a frame).
fn captions(c: &mut Check, specs: &[CaptionSpec], duration_s: f64, fps: f64) -> Vec<Caption> {
    if specs.len() > MAX_CAPTIONS {
        c.fail(
            "captions",
            format!(
                "has {} captions, more than the {MAX_CAPTIONS} allowed",
                specs.len()
            ),
        );
        return Vec::new();
    }
    let mut out = Vec::new();
    for (i, s) in specs.iter().enumerate() {
        let p = format!("captions[{i}]");
        let mut ok = true;
        if !(s.start_s.is_finite() && s.end_s.is_finite()) {
            // The range table has said so, naming the field.
            continue;
        }
        if !(s.start_s >= 0.0 && s.start_s < duration_s) {
            c.fail(
                format!("{p}.start_s"),
                format!(
                    "must be from 0 to before the run's end, {} s (got {})",
                    num(duration_s),
                    num(s.start_s)
                ),
            );
            ok = false;
        }
        if !(s.end_s > s.start_s && s.end_s <= duration_s) {
            c.fail(
                format!("{p}.end_s"),
                format!(
                    "must be after start_s ({}) and at most the run's end, {} s (got {})",
                    num(s.start_s),
                    num(duration_s),
                    num(s.end_s)
                ),
            );
            ok = false;
        }
        // Frames are drawn at multiples of 1/fps: a shorter caption may fall between two.
        // (An fps outside its range is the range table's to say.)
        let frame_s = 1.0 / fps;
        if ok && (1.0..=120.0).contains(&fps) && s.end_s - s.start_s < frame_s {
            c.fail(
                format!("{p}.end_s"),
                format!(
                    "shows the caption from {} s to {} s, {} s: shorter than one frame \
                     ({} s at render.fps = {}), so no frame may show it",
                    num(s.start_s),
                    num(s.end_s),
                    Sig(s.end_s - s.start_s),
                    Sig(frame_s),
                    num(fps)
                ),
            );
            ok = false;
        }
        if let Some(m) = text_issue(&s.text, MAX_CAPTION_CHARS) {
            c.fail(format!("{p}.text"), m);
            ok = false;
        }
        if ok {
            out.push((i, s));
        }
    }
    // Two captions at one position at once would be drawn over each other.
    for (a, (i, x)) in out.iter().enumerate() {
        for (j, y) in out.iter().skip(a + 1) {
            if x.position == y.position && x.start_s < y.end_s && y.start_s < x.end_s {
                c.fail(
                    format!("captions[{j}].start_s"),
                    format!(
                        "overlaps captions[{i}] at the same position ({}) from {} s to {} s; \
                         move one in time or to another position",
                        position_name(x.position),
                        num(x.start_s.max(y.start_s)),
                        num(x.end_s.min(y.end_s))
                    ),
                );
            }
        }
    }
    let mut captions: Vec<Caption> = out
        .into_iter()
        .map(|(_, s)| Caption {
            start_s: s.start_s,
            end_s: s.end_s,
            text: s.text.trim().to_string(),
            position: s.position,
        })
        .collect();
    captions.sort_by(|a, b| a.start_s.total_cmp(&b.start_s));
    captions
}

/// The name of a position as the scenario file spells it.
pub(crate) fn position_name(p: CaptionPosition) -> &'static str {
    match p {
        CaptionPosition::LowerLeft => "lower_left",
        CaptionPosition::LowerCentre => "lower_centre",
        CaptionPosition::LowerRight => "lower_right",
        CaptionPosition::Top => "top",
    }
}

fn card(
    c: &mut Check,
    path: &str,
    spec: Option<&CardSpec>,
    defaults: impl FnOnce() -> (String, Vec<String>),
) -> Option<Card> {
    let s = spec.filter(|s| s.enable)?;
    let mut ok = true;
    // The range table already bounds duration_s; a NaN passes no comparison.
    if !(s.duration_s >= 0.5 && s.duration_s <= 30.0) {
        ok = false;
    }
    for (field, text, max) in [
        ("title", &s.title, MAX_TITLE_CHARS),
        ("subtitle", &s.subtitle, MAX_SUBTITLE_CHARS),
    ] {
        if let Some(t) = text {
            if let Some(m) = text_issue(t, max) {
                c.fail(format!("{path}.{field}"), m);
                ok = false;
            }
        }
    }
    if !ok {
        return None;
    }
    let (title, subtitle) = defaults();
    Some(Card {
        duration_s: s.duration_s,
        title: s.title.as_deref().map_or(title, |t| t.trim().to_string()),
        subtitle: s
            .subtitle
            .as_deref()
            .map_or(subtitle, |t| vec![t.trim().to_string()]),
    })
}

/// The default subtitle lines: the date, then the key resolved parameters (soil, ground,
/// payload, animation length).
pub(crate) fn default_subtitle(spec: &ScenarioSpec, duration_s: f64, date: &str) -> Vec<String> {
    let soil = spec.soil.preset.as_deref().unwrap_or("custom soil");
    vec![
        date.to_string(),
        format!(
            "soil {soil} | side tilt {:.1} deg, inclination {:.1} deg",
            spec.ground.side_tilt_deg, spec.ground.inclination_deg
        ),
        format!(
            "payload {:.0} kg | rated platform load {:.0} kg | {:.1} s",
            spec.boom.payload_kg, spec.boom.rated_platform_load_kg, duration_s
        ),
    ]
}

/// Today's date (UTC) as `YYYY-MM-DD`.
pub(crate) fn today_utc() -> String {
    let days = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs() / 86_400) as i64;
    date_of_days(days)
}

/// The civil date of a day count since 1970-01-01 (Howard Hinnant's algorithm).
fn date_of_days(days: i64) -> String {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

fn user_mesh(
    c: &mut Check,
    owner: &str,
    (file, transform): (Option<&str>, Option<&MeshTransformSpec>),
    part_box: ([f64; 3], [f64; 3]),
    base_dir: &Path,
) -> Option<UserMesh> {
    let Some(file) = file else {
        if transform.is_some() {
            c.fail(
                format!("{owner}.mesh_transform"),
                "has no effect without `mesh`; name a .glb/.gltf file or remove it",
            );
        }
        return None;
    };
    let field = format!("{owner}.mesh");
    let lower = file.to_ascii_lowercase();
    if !(lower.ends_with(".glb") || lower.ends_with(".gltf")) {
        c.fail(
            field,
            format!("must name a glTF 2.0 file ending in .glb or .gltf (got {file:?})"),
        );
        return None;
    }
    let path = base_dir.join(file);
    let mut mesh = match crate::mesh_io::gltf::load(&path) {
        Ok(m) => m,
        Err(e) => {
            c.fail(field, e.to_string());
            return None;
        }
    };
    let t = transform.cloned().unwrap_or_default();
    if let Some(m) = extent_issue(&mesh, &t, part_box) {
        c.fail(field, format!("{file}: {m}"));
        return None;
    }
    let m = t.matrix();
    let normal_m = m.inverse().transpose();
    for v in &mut mesh.vertices {
        v.position = m.transform_point3(Vec3::from(v.position)).to_array();
        v.normal = normal_m
            .transform_vector3(Vec3::from(v.normal))
            .normalize_or(Vec3::Z)
            .to_array();
    }
    Some(UserMesh {
        file: file.to_string(),
        mesh: Arc::new(mesh),
    })
}

/// Whether `mesh`, placed by `t`, reaches more than [`MESH_REACH_M`] beyond `part_box` on some
/// axis; `None` when it does not, or when the box or the transform is not finite (the range
/// table says so, naming the field).
fn extent_issue(
    mesh: &TriangleMesh,
    t: &MeshTransformSpec,
    (box_min, box_max): ([f64; 3], [f64; 3]),
) -> Option<String> {
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if !(finite(&box_min)
        && finite(&box_max)
        && finite(&t.translation_m)
        && finite(&t.rotation_deg)
        && t.scale.is_finite())
    {
        return None;
    }
    let m = t.matrix_f64();
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for v in &mesh.vertices {
        let p = m.transform_point3(Vec3::from(v.position).as_dvec3());
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let (bmin, bmax) = (DVec3::from(box_min), DVec3::from(box_max));
    let outside = (0..3).any(|k| lo[k] < bmin[k] - MESH_REACH_M || hi[k] > bmax[k] + MESH_REACH_M);
    if !outside {
        return None;
    }
    let span = |a: DVec3, b: DVec3, n: &dyn Fn(f64) -> String| {
        ["x", "y", "z"]
            .iter()
            .enumerate()
            .map(|(k, axis)| format!("{axis} {} to {}", n(a[k]), n(b[k])))
            .collect::<Vec<_>>()
            .join(", ")
    };
    Some(format!(
        "placed in its owner's frame (after mesh_transform), the mesh spans {} m, more \
         than {} m beyond the box it is drawn for ({} m); check the file's units and \
         mesh_transform.scale",
        span(lo, hi, &|x| Sig(x).to_string()),
        num(MESH_REACH_M),
        span(bmin, bmax, &num),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_dates() {
        assert_eq!(date_of_days(0), "1970-01-01");
        assert_eq!(date_of_days(11_016), "2000-02-29");
        assert_eq!(date_of_days(20_803), "2026-12-16");
    }

    #[test]
    fn text_rules() {
        assert!(text_issue("ok", 10).is_none());
        assert!(text_issue("  ", 10).is_some());
        assert!(text_issue("two\nlines", 20).is_some());
        assert!(text_issue(&"x".repeat(11), 10).is_some());
        // Visible non-ASCII text passes: accents, CJK, a no-break space between words.
        assert!(text_issue("Grue \u{e0} fl\u{e8}che\u{a0}1", 40).is_none());
        assert!(text_issue("\u{8d77}\u{91cd}\u{673a}", 10).is_none());
        for (text, says) in [
            ("a\u{2028}b", "U+2028, a line or paragraph separator"),
            ("a\u{2029}b", "U+2029"),
            ("abc\u{202e}d", "character 4 is U+202E, an invisible format"),
            ("\u{200b}", "U+200B"),
            ("soft\u{ad}hyphen", "U+00AD"),
            ("tag\u{e0041}", "U+E0041"),
            ("x\u{feff}", "U+FEFF"),
            ("non\u{fdd0}", "U+FDD0, a noncharacter"),
            ("non\u{fffe}", "U+FFFE, a noncharacter"),
            ("non\u{10ffff}", "U+10FFFF, a noncharacter"),
            ("pua\u{e000}", "U+E000, a private-use"),
            ("\u{3164}\u{2800} \u{fe0f}", "shows nothing"),
        ] {
            let got = text_issue(text, 40);
            assert!(
                got.as_deref().is_some_and(|m| m.contains(says)),
                "{text:?}: {got:?}"
            );
        }
    }

    #[test]
    fn format_table_is_sorted_and_disjoint() {
        for t in [&FORMAT_CHARS[..], &BLANK_CHARS[..]] {
            for w in t.windows(2) {
                assert!(w[0].0 <= w[0].1 && w[0].1 < w[1].0, "{w:?}");
            }
        }
    }

    #[test]
    fn transform_scales_rotates_then_moves() {
        let t = MeshTransformSpec {
            translation_m: [1.0, 0.0, 0.0],
            rotation_deg: [0.0, 0.0, 90.0],
            scale: 2.0,
        };
        let p = t.matrix().transform_point3(Vec3::X);
        assert!((p - Vec3::new(1.0, 2.0, 0.0)).length() < 1e-5, "{p}");
    }
}
