//! The wheel close-up inset (picture in picture) and the inclinometer: what they show, read
//! from the frame's solver results and drawn pose (nothing recomputed).
//!
//! The inset is a second view of the same scene, from beside one wheel and a little above
//! it, looking at its contact: the tire in its rut, the rim bulge, the load arrow. The wheel
//! is the one `render.inset` names, or (`auto`, the default) the deepest wheel in contact
//! over the run (the frame's deepest where the run is not known in advance: routes). Its
//! sinkage and load, from the frame's `PoseResult`, are written beside it. The renderer draws
//! it into the frame's lower left ([`rect_px`]) on frames at least [`MIN_FRAME_HEIGHT_PX`]
//! high; smaller frames get none (it would be too small to read).
//!
//! The inclinometer ([`Inclinometer`]) shows the truck's drawn roll and pitch in the world
//! (the body's lean on the slope, as a cab inclinometer does), as a gauge over the inset.

use glam::{Affine3A, Vec3};

use super::Camera;
use crate::physics::{PoseResult, WheelId};

/// Frames lower than this get no inset and no inclinometer (px).
pub const MIN_FRAME_HEIGHT_PX: u32 = 360;
/// The inset's width as a share of the frame's width.
pub const WIDTH_SHARE: f32 = 0.25;
/// The inset's aspect (width / height).
pub const ASPECT: f32 = 4.0 / 3.0;

/// Which wheel the inset shows (`render.inset`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InsetChoice {
    /// No inset.
    Off,
    /// The deepest wheel in contact (default).
    #[default]
    Auto,
    /// This wheel.
    Wheel(WheelId),
}

/// The inset of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Inset {
    /// The close-up view.
    pub camera: Camera,
    /// The wheel shown.
    pub wheel: WheelId,
    /// The lines written in the inset's strip (wheel, sinkage, load).
    pub lines: Vec<String>,
    /// Show the picture drawn for the previous frame again instead of drawing it anew (its
    /// words are this frame's): a video job's choice ([`InsetHold`]); a renderer that has
    /// drawn no inset yet draws it.
    pub hold: bool,
}

/// How far the inset's camera may have moved since its picture was drawn for that picture to
/// be shown again (m): a standing truck's wheel settles by millimetres a frame, a driving
/// one's moves centimetres, and is drawn every frame.
pub const HOLD_MAX_MOVE_M: f32 = 0.02;

/// A video's inset pictures, frame by frame in order: every other frame of a wheel whose
/// close-up camera has stayed within [`HOLD_MAX_MOVE_M`] shows the picture of the frame
/// before (`Inset::hold`), so that the close-up costs half a draw a frame on a standing truck;
/// a moving one is drawn every frame. The words beside it are every frame's own.
#[derive(Debug, Clone, Default)]
pub struct InsetHold {
    /// The wheel and camera of the last picture drawn, and whether the last frame held it.
    last: Option<(WheelId, Camera, bool)>,
}

impl InsetHold {
    /// Sets `inset.hold` for the next frame of the video.
    pub fn apply(&mut self, inset: Option<&mut Inset>) {
        let Some(inset) = inset else {
            self.last = None;
            return;
        };
        let near = |a: Vec3, b: Vec3| a.distance(b) <= HOLD_MAX_MOVE_M;
        inset.hold = match &self.last {
            Some((w, c, held)) => {
                !held
                    && *w == inset.wheel
                    && near(c.eye, inset.camera.eye)
                    && near(c.target, inset.camera.target)
                    && c.fov_y_rad == inset.camera.fov_y_rad
            }
            None => false,
        };
        match &mut self.last {
            Some(last) if inset.hold => last.2 = true,
            _ => self.last = Some((inset.wheel, inset.camera, false)),
        }
    }
}

/// The truck's lean as drawn (deg): roll about its forward axis (positive: the left side
/// lower) and pitch (positive: nose up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inclinometer {
    /// Roll about the truck's forward axis (deg, positive: the left side lower).
    pub roll_deg: f32,
    /// Pitch (deg, positive: nose up).
    pub pitch_deg: f32,
}

impl Inclinometer {
    /// From the drawn truck frame in the world.
    pub fn of(world_from_truck: Affine3A) -> Self {
        let fwd = world_from_truck
            .transform_vector3(Vec3::X)
            .normalize_or(Vec3::X);
        let left = world_from_truck
            .transform_vector3(Vec3::Y)
            .normalize_or(Vec3::Y);
        Self {
            // The left side lower: the left axis points down.
            roll_deg: (-left.z).clamp(-1.0, 1.0).asin().to_degrees(),
            pitch_deg: fwd.z.clamp(-1.0, 1.0).asin().to_degrees(),
        }
    }
}

/// The inset's rectangle `[x, y, w, h]` (px) on a `w` x `h` frame: the lower left, above the
/// bottom's captions; `None` on frames lower than [`MIN_FRAME_HEIGHT_PX`].
pub fn rect_px(w: u32, h: u32) -> Option<[u32; 4]> {
    if h < MIN_FRAME_HEIGHT_PX || w < 2 * MIN_FRAME_HEIGHT_PX / 3 {
        return None;
    }
    let iw = (WIDTH_SHARE * w as f32).round() as u32;
    let ih = ((iw as f32 / ASPECT).round() as u32).min(h / 2);
    let margin = (h / 60).max(4);
    // Bottom at 80 % of the height: the captions' strip stays below.
    let y = (h * 4 / 5).saturating_sub(ih);
    Some([margin, y, iw, ih])
}

/// The wheel `choice` shows at a frame: the named one, or the deepest in contact (`run_pick`,
/// chosen over the whole run, first where known); `None` when off or nothing touches.
pub fn pick_wheel(
    choice: InsetChoice,
    run_pick: Option<WheelId>,
    result: &PoseResult,
) -> Option<WheelId> {
    match choice {
        InsetChoice::Off => None,
        InsetChoice::Wheel(w) => Some(w),
        InsetChoice::Auto => run_pick.or_else(|| deepest([result])),
    }
}

/// The deepest wheel in contact over these results.
pub fn deepest<'a>(results: impl IntoIterator<Item = &'a PoseResult>) -> Option<WheelId> {
    let mut best: Option<(f64, WheelId)> = None;
    for r in results {
        for w in r.wheels.iter().filter(|w| w.in_contact) {
            let s = w.tire.sinkage_m;
            if s.is_finite() && best.is_none_or(|(b, _)| s > b) {
                best = Some((s, w.id));
            }
        }
    }
    best.map(|(_, w)| w)
}

/// The close-up camera of a wheel whose contact is at `contact` (world), `outward` the
/// horizontal unit vector away from the truck on its side, `forward` the truck's, `radius_m`
/// the tire's: from outside and ahead of it, low (about 17 degrees above the ground), looking
/// at the contact's outer edge, so that the rut's rim stands against the tire.
pub fn camera(contact: Vec3, outward: Vec3, forward: Vec3, radius_m: f32) -> Camera {
    let r = radius_m.max(0.2);
    // The contact's outer edge, where the rut and its rim show beside and ahead of the tire.
    let target = contact + outward * (0.35 * r) + Vec3::Z * (0.25 * r);
    let dir = (outward * 1.0 + forward * 0.6 + Vec3::Z * 0.35).normalize();
    Camera {
        eye: target + dir * (5.5 * r),
        target,
        up: Vec3::Z,
        fov_y_rad: 32f32.to_radians(),
        near_m: 0.05,
        far_m: 400.0,
    }
}

/// The words beside the wheel: its name, the sinkage (and how much deeper it is drawn) and
/// the normal load, or that it is lifted.
pub fn lines(wheel: WheelId, result: &PoseResult, exaggeration: f32) -> Vec<String> {
    let Some(w) = result.wheels.iter().find(|w| w.id == wheel) else {
        return Vec::new();
    };
    let name = wheel.name().replace('_', " ");
    if !w.in_contact {
        return vec![format!("{name}: lifted")];
    }
    let mut sink = format!("sinkage {:.0} mm", w.tire.sinkage_m * 1e3);
    if exaggeration > 1.0 {
        sink.push_str(&format!(" (drawn x{})", trim(exaggeration)));
    }
    vec![
        format!("{name} wheel"),
        format!("{sink}   load {:.1} kN", w.normal_load_n / 1e3),
    ]
}

fn trim(v: f32) -> String {
    let s = format!("{v:.1}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inset_sits_in_the_lower_left_inside_the_frame_and_not_on_small_frames() {
        let [x, y, w, h] = rect_px(1280, 720).unwrap();
        assert_eq!(w, 320);
        assert_eq!(h, 240);
        assert!(x < 20 && y + h <= 720 * 4 / 5 && y > 720 / 4);
        assert!(rect_px(320, 180).is_none());
    }

    /// A still wheel's picture is held every other frame, never twice running; a wheel that
    /// moves more than the hold's reach, another wheel, or no inset draws it anew.
    #[test]
    fn the_inset_is_held_every_other_frame_of_a_still_wheel_only() {
        let cam = |x: f32| camera(Vec3::new(x, 0.0, 0.0), Vec3::Y, Vec3::X, 0.4);
        let inset = |x: f32, wheel| Inset {
            camera: cam(x),
            wheel,
            lines: Vec::new(),
            hold: false,
        };
        let mut h = InsetHold::default();
        let mut held = Vec::new();
        for k in 0..6 {
            let mut i = inset(0.001 * k as f32, WheelId::RearLeft);
            h.apply(Some(&mut i));
            held.push(i.hold);
        }
        assert_eq!(held, [false, true, false, true, false, true]);
        // Driving: 5 cm a frame.
        let mut h = InsetHold::default();
        for k in 0..4 {
            let mut i = inset(0.05 * k as f32, WheelId::RearLeft);
            h.apply(Some(&mut i));
            assert!(!i.hold, "frame {k}");
        }
        // Another wheel, or a frame without inset between.
        let mut h = InsetHold::default();
        let mut a = inset(0.0, WheelId::RearLeft);
        h.apply(Some(&mut a));
        let mut b = inset(0.0, WheelId::FrontRight);
        h.apply(Some(&mut b));
        assert!(!b.hold);
        h.apply(None);
        let mut c = inset(0.0, WheelId::FrontRight);
        h.apply(Some(&mut c));
        assert!(!c.hold);
    }

    #[test]
    fn the_inclinometer_reads_a_left_down_roll_as_positive() {
        let left_down = Affine3A::from_rotation_x(-10f32.to_radians());
        let i = Inclinometer::of(left_down);
        assert!((i.roll_deg - 10.0).abs() < 1e-3, "{i:?}");
        assert!(i.pitch_deg.abs() < 1e-3);
        let nose_up = Affine3A::from_rotation_y(-5f32.to_radians());
        assert!((Inclinometer::of(nose_up).pitch_deg - 5.0).abs() < 1e-3);
    }
}
