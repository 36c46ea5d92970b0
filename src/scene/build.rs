//! [`SceneBuilder`]: turns the machine and one pose's [`PoseResult`] into a [`Scene`].
//!
//! The truck's parts are the scenario's boxes and cylinders; the boom links are posed by the
//! solver's own `truck_from_link`; the wheels stand at the wheel positions with the tire
//! diameter and section widths, flattened by the computed deflection and sunk by the computed
//! sinkage. The body is lowered and tilted onto the plane through its wheels' drop (display
//! only; the statics are the solver's). The whole scene is then tilted by the ground slope, and
//! the camera (`super::camera::CameraRig`, auto-framed on the machine over the animation's
//! sampled frames, [`SceneBuilder::framed_on`]) is placed in the world by default, so that
//! gravity points down the screen and the truck is seen leaning on the sloping ground.
//!
//! Call [`SceneBuilder::advance`] for every frame in order (also for frames that are not drawn)
//! so that the ruts record the whole load history, then [`SceneBuilder::scene`].
//!
//! At a margin below the threshold or a rollover the tipping edge of the support polygon is
//! drawn thick (amber or red, visible through the truck). At a rollover the scene also holds a
//! translucent ghost of the truck and boom rotated about the tipping edge, outwards, by
//! `atan2(d, h)` (`d` the weight point's distance outside the edge, `h` the height of the
//! centre of gravity): how far the truck already is past its balance point. It is an
//! illustration of where the truck is going, not a dynamic simulation (docs/rendering.md).
//! `event_banner` turns the events of a frame into the text panel's warning strip.
//!
//! A frame of a time-domain simulation (MODEL.md 11.2; [`SceneBuilder::advance_simulated`],
//! [`SceneBuilder::scene_simulated`]) is drawn where the simulation puts the machine instead:
//! the chassis and every boom link at their simulated places in the ground frame (the slope
//! tilts it as above), a wheel on the ground standing in the soil at its simulated sinkage, a
//! lifted wheel hanging from the body, turned with it; the centre of gravity is the simulated
//! one, its weight line down to the ground, the support polygon that of the wheels' contact
//! points. The truck really tips, so there is no ghost. On a terrain
//! ([`SceneBuilder::advance_simulated_on_route`], [`SceneBuilder::scene_simulated_on_route`])
//! the same, in the terrain's world on its scene with the simulated wheels' ruts, each wheel on
//! the terrain under it, seen by the chase camera after the simulated chassis.

use std::sync::Arc;

use glam::{Affine3A, DAffine3, DMat3, DVec3, Mat3, Mat4, Quat, Vec3};

use super::camera::{CameraRig, FramePoint, Framing};
use super::colormap::{quantity, wheel_value, ColorScale};
use super::mesh::{Layer, Material, Mesh, ShapedTire};
use super::soil::{ground_mesh, soil_srgb, Imprint, Patch, Rect};
use super::terrain::TerrainScene;
use super::truck::{PartLook, ShapeContext};
use super::Camera;
use super::{Banner, ColorBar, KeyPart, Label, Lighting, Overlay, PanelLine, Scene};
use crate::events::{Event, EventKind};
use crate::mesh_io::TriangleMesh;
use crate::physics::dynamics::time_domain::{MotionSample, WheelSample};
use crate::physics::dynamics::DynamicsMode;
use crate::physics::stability::support_polygon;
use crate::physics::terrain::drive::DriveStep;
use crate::physics::terrain::ruts::{Footprint, RutField};
use crate::physics::{Machine, PoseResult, ShapeKind, Solid, WheelId, WheelResult};
use crate::scenario::settings::{CameraSettings, PanelLineKind, PanelMode};

/// How a [`SceneBuilder`] draws: fixed for a whole video.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSettings {
    /// The quantity that colours the tires and soil, and its fixed range.
    pub color: ColorScale,
    /// The validated camera (preset, free placement, path).
    pub camera: CameraSettings,
    /// Forward creep (m/s), >= 0: the truck moves along x and the patches keep a rut.
    pub creep_speed_m_per_s: f64,
    /// Length of the animation (s), for sizing the rut patches.
    pub duration_s: f64,
    /// A stability margin below this (m) draws the support polygon amber.
    pub margin_threshold_m: f64,
    /// How the truck, the ground and the overlays are drawn ([`super::Look`]).
    pub look: super::Look,
}

/// Gap between the two tires of a dual pair (m).
const DUAL_GAP_M: f32 = 0.03;
/// Load-arrow length for a wheel carrying the whole normal weight (m).
const ARROW_FULL_LOAD_M: f32 = 3.2;
const ARROW_SRGB: [u8; 3] = [255, 128, 0];
const POLYGON_OK_SRGB: [u8; 3] = [40, 200, 90];
const POLYGON_LOW_SRGB: [u8; 3] = [255, 190, 0];
const POLYGON_ROLLOVER_SRGB: [u8; 3] = [235, 20, 20];
const COG_SRGB: [u8; 3] = [20, 20, 20];
const COG_POINT_SRGB: [u8; 3] = [250, 250, 250];
const LIFTED_SRGB: [u8; 3] = [255, 0, 200];
/// The horizon line: a darker grey-blue than the haze it crosses.
const HORIZON_SRGB: [u8; 3] = [112, 122, 138];
/// The banner of a rollover event (sRGB).
pub const BANNER_ROLLOVER_SRGB: [u8; 3] = [205, 18, 18];
/// The banner of every other hazard event (sRGB).
pub const BANNER_HAZARD_SRGB: [u8; 3] = [250, 165, 0];
/// The banner of hazard events that are all hypothetical (after a rollover: what the static
/// model says had the truck not tipped), grey so that it does not read as a real alarm.
pub(crate) const BANNER_HYPOTHETICAL_SRGB: [u8; 3] = [110, 110, 110];
/// The tipping ghost: a blue unlike anything else in the picture.
const GHOST_SRGB: [u8; 3] = [40, 95, 235];
const GHOST_TEXT_SRGB: [u8; 3] = [150, 190, 255];
/// Width of the tipping edge's line when the margin is low or negative (m).
const EDGE_ALARM_WIDTH_M: f32 = 0.24;
/// The order of the labels, most important first ([`Overlay::labels`]; the layout drops the
/// least important that would cover a key part or a label before it): the tipping ghost's
/// label (it says the ghost is an illustration), then `LIFTED` (front left to rear right),
/// then the wheel loads, heaviest first.
type LabelRank = (u8, i64);
const LABEL_RANK_GHOST: u8 = 0;
const LABEL_RANK_LIFTED: u8 = 1;
const LABEL_RANK_LOAD: u8 = 2;
/// The tipping ghost's label: what it is and what it is not.
pub(crate) const GHOST_LABEL: &str = "tipping illustration (not simulated)";
/// Text colours: the same hues, lighter, readable on the dark panel.
const ALARM_TEXT_SRGB: [u8; 3] = [255, 105, 105];
const LIFTED_TEXT_SRGB: [u8; 3] = [255, 120, 235];

/// Builds scenes for one machine over one animation.
#[derive(Debug, Clone)]
pub struct SceneBuilder {
    machine: Machine,
    settings: SceneSettings,
    patches: Vec<Patch>,
    framing: Framing,
    /// Rotation of the ground slope: world_from_ground.
    world_from_ground: Mat3,
    travel_m: f32,
    /// A route render's terrain, ruts and chase camera.
    route: Option<RouteScene>,
    /// The scene camera of a render without a route, auto-framed on `framing`.
    rig: CameraRig,
    /// Draws the solids alone (for [`SceneBuilder::framed_on`]'s probe).
    solids_only: bool,
    /// User meshes drawn instead of the boxes, per part and per link, in the owner's frame
    /// ([`SceneBuilder::with_user_meshes`]).
    part_meshes: Vec<Option<Arc<TriangleMesh>>>,
    link_meshes: Vec<Option<Arc<TriangleMesh>>>,
    /// A time-domain render's last imprint of each wheel on the ground (its rut stays when
    /// the wheel lifts; [`SceneBuilder::advance_simulated`]).
    sim_prints: [Option<Imprint>; 4],
    /// The wheel the close-up inset shows when `render.inset` is auto: the deepest in contact
    /// over the framing's samples ([`SceneBuilder::framed_on`]); `None`: each frame's deepest.
    inset_pick: Option<WheelId>,
}

/// The world-placed half of a route render's scene.
#[derive(Debug, Clone)]
struct RouteScene {
    terrain: TerrainScene,
    /// The chase camera's smoothed target (world, m) and heading (rad), and the clock of the
    /// last step.
    chase: Option<(Vec3, f32, f64)>,
    /// Each wheel's ground point at the last step (world XY, m).
    last_points: Option<[glam::DVec2; 4]>,
}

/// The longest stretch between two steps that one wheel's paint sweeps over (m).
const MAX_SWEEP_M: f64 = 3.0;

/// One wheel's paint for [`RouteScene::paint_wheels`]: its contact patch's length and the rut's width
/// (m: the wider of the contact's and the drawn tire's), its sinkage (m) and its colour-by value.
type WheelPaint = (f64, f64, f64, f64);

impl RouteScene {
    /// Paints each wheel in contact (`paint[i]` some) at its ground point `points[i]` (world
    /// XY, m), swept from the last call's point (at most [`MAX_SWEEP_M`]; else, and at the
    /// first call, the patch alone turned to `heading_rad`), and keeps the points for the next.
    fn paint_wheels(
        &mut self,
        points: [glam::DVec2; 4],
        heading_rad: f64,
        paint: [Option<WheelPaint>; 4],
    ) {
        for (i, (p, now)) in paint.into_iter().zip(points).enumerate() {
            let Some((contact_length_m, contact_width_m, sinkage_m, value)) = p else {
                continue;
            };
            if !(contact_length_m > 0.0 && contact_width_m > 0.0) {
                continue;
            }
            let before = self.last_points.map_or(now, |p| p[i]);
            let moved = now - before;
            let sweep_m = moved.length();
            let (centre, heading, extra_m) = if sweep_m > 1e-6 && sweep_m <= MAX_SWEEP_M {
                (0.5 * (now + before), moved.to_angle(), sweep_m)
            } else {
                (now, heading_rad, 0.0)
            };
            let length_m = contact_length_m + extra_m;
            if let Ok(fp) = Footprint::new(centre, heading, length_m, contact_width_m) {
                self.terrain.paint(&fp, sinkage_m, value);
            }
        }
        self.last_points = Some(points);
    }
}

/// Each wheel's paint for [`RouteScene::paint_wheels`] from its record in `result`: the
/// contact's length, the rut's width (the wider of the contact's and `rut_widths_m`, the drawn
/// tire's), the sinkage `sinkage_m(i)` gives (`None`: the wheel is off the ground) and the
/// colour-by value.
fn wheel_paints(
    color_by: crate::scenario::settings::ColorBy,
    rut_widths_m: [f64; 4],
    result: &PoseResult,
    sinkage_m: impl Fn(usize) -> Option<f64>,
) -> [Option<WheelPaint>; 4] {
    std::array::from_fn(|i| {
        let w = &result.wheels[i];
        sinkage_m(i).map(|s| {
            let t = &w.tire;
            (
                t.contact_length_m,
                rut_widths_m[i].max(t.contact_width_m),
                s,
                wheel_value(color_by, w),
            )
        })
    })
}

/// The auto-framing keeps one point of the machine per cell this size (m).
const FRAMING_CELL_M: f32 = 0.02;

/// How fast the chase camera follows (s): exponential smoothing of its target and heading.
pub(crate) const CHASE_TAU_S: f64 = 0.8;

/// Where a route step puts the scene's ground frame (the truck frame before the body's drop):
/// `translate(position) * rot_z(heading) * attitude(pitch, roll)`, the attitude as the physics
/// has it ([`world_from_ground`]).
pub(crate) fn world_from_step(step: &DriveStep<'_>) -> Affine3A {
    let rot = DMat3::from_rotation_z(step.heading_rad) * world_from_ground(&step.result.ground);
    Affine3A::from_mat3_translation(rot.as_mat3(), step.position_in_world.as_vec3())
}

/// What places a frame in the world (a route frame).
struct Placement<'s> {
    world_from_ground: Affine3A,
    /// Each wheel's ground point above the fitted plane, `e_i` (m).
    offsets_m: [f32; 4],
    /// Wheel turn (rad): route distance over the rolling radius, per wheel.
    turned_rad: [f32; 4],
    ruts: &'s RutField,
    camera: Camera,
}

fn v3(d: DVec3) -> Vec3 {
    d.as_vec3()
}

fn lin(c: [u8; 3]) -> [f32; 3] {
    super::colormap::srgb_to_linear(c)
}

/// The frame at `origin_m` turned by `rotation` (a simulated body's place).
fn placed(origin_m: DVec3, rotation: glam::DQuat) -> Affine3A {
    Affine3A::from_rotation_translation(rotation.as_quat(), origin_m.as_vec3())
}

fn affine(d: &DAffine3) -> Affine3A {
    Affine3A::from_mat3_translation(d.matrix3.as_mat3(), d.translation.as_vec3())
}

/// The warning strip for the hazard events among `events` (those of one frame): their messages,
/// red if one is a rollover, amber otherwise, grey when all are hypothetical (after a rollover;
/// their messages say so); `None` when none is a hazard.
pub(crate) fn event_banner(events: &[Event]) -> Option<Banner> {
    // The static model's event beside the dynamic one (quasi-static mode) only where the
    // dynamic model does not say the same thing at this frame.
    let echoed = |e: &Event| {
        e.is_beside()
            && events
                .iter()
                .any(|d| d.model != e.model && d.kind == e.kind && d.wheel == e.wheel)
    };
    let hazards: Vec<&Event> = events
        .iter()
        .filter(|e| e.kind.is_hazard() && !echoed(e))
        .collect();
    if hazards.is_empty() {
        return None;
    }
    if hazards.iter().all(|e| e.hypothetical) {
        let text = hazards
            .iter()
            .map(|e| e.message.as_str())
            .collect::<Vec<_>>()
            .join("   |   ");
        return Some(Banner {
            text,
            rgb: BANNER_HYPOTHETICAL_SRGB,
            text_rgb: [255, 255, 255],
        });
    }
    let hazards: Vec<&Event> = hazards.into_iter().filter(|e| !e.hypothetical).collect();
    let rollover = hazards.iter().any(|e| e.kind == EventKind::Rollover);
    let text = hazards
        .iter()
        .map(|e| e.message.as_str())
        .collect::<Vec<_>>()
        .join("   |   ");
    Some(if rollover {
        Banner {
            text,
            rgb: BANNER_ROLLOVER_SRGB,
            text_rgb: [255, 255, 255],
        }
    } else {
        Banner {
            text,
            rgb: BANNER_HAZARD_SRGB,
            text_rgb: [0, 0, 0],
        }
    })
}

/// The panel's name of the stability margin: of the static model (the study's), or the dynamic
/// one's in the quasi-static mode.
fn margin_name(r: &PoseResult) -> &'static str {
    match r.dynamics {
        DynamicsMode::Static => "stability margin",
        DynamicsMode::QuasiStatic => "dynamic margin",
        DynamicsMode::TimeDomain => "simulated margin",
    }
}

/// The static model's margin after the dynamic one (quasi-static mode; nothing in the static).
fn static_margin_text(r: &PoseResult) -> String {
    match r.dynamics {
        DynamicsMode::Static => String::new(),
        DynamicsMode::QuasiStatic | DynamicsMode::TimeDomain => {
            format!("   static {:+.3} m", r.static_stability.margin_m)
        }
    }
}

/// The hash of the framing's 2 cm cells (`SceneBuilder::framed_on`): a multiply-rotate over
/// 8-byte words (as rustc's FxHash), where the standard SipHash was most of the framing's
/// cost, which the render job pays once before the first frame (docs/rendering.md, "Speed").
type CellHash = std::hash::BuildHasherDefault<CellHasher>;

#[derive(Default)]
struct CellHasher(u64);

impl CellHasher {
    fn add(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

impl std::hash::Hasher for CellHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for c in bytes.chunks(8) {
            let mut w = [0u8; 8];
            w[..c.len()].copy_from_slice(c);
            self.add(u64::from_le_bytes(w));
        }
    }

    fn write_u64(&mut self, v: u64) {
        self.add(v);
    }

    fn write_i64(&mut self, v: i64) {
        self.add(v as u64);
    }

    fn write_usize(&mut self, v: usize) {
        self.add(v as u64);
    }
}

/// The world from the ground (and truck) frame on a slope: pitch by the inclination about y,
/// then roll by the side tilt about the pitched x axis, the physics' convention
/// (`physics::mass::gravity_dir_in_truck`, MODEL.md section 2).
fn world_from_ground(g: &crate::physics::model::Ground) -> DMat3 {
    DMat3::from_rotation_y(-g.inclination_rad) * DMat3::from_rotation_x(-g.side_tilt_rad)
}

/// A margin ratio for the panel: two decimals, "-" where it does not apply, "> 100" above 100
/// (a ratio far above 1 says "no danger"; a level truck's lateral margin is the inverse of a
/// vanishing side force, and its digits say nothing more).
fn ratio_text(ratio: Option<f64>) -> String {
    match ratio {
        None => "-".to_string(),
        Some(v) if v > 100.0 => "> 100".to_string(),
        Some(v) => format!("{v:.2}"),
    }
}

/// The tipping illustration of a rollover pose.
struct Tipping {
    /// Rotation about the tipping edge (on the ground, in the frame before the slope tilt).
    ghost_from_world: Affine3A,
    /// Horizontal unit vector away from the support polygon, across the edge.
    outward: Vec3,
    angle_rad: f64,
    edge: String,
}

impl SceneBuilder {
    /// A builder for `machine` with `settings`: its meshes' shapes and the camera, framed on
    /// the boxes over the whole of `boom.limits` until [`Self::framed_on`] frames it on an
    /// animation.
    pub fn new(machine: &Machine, settings: SceneSettings) -> Self {
        let contacts: Vec<Vec3> = WheelId::ALL
            .iter()
            .map(|&w| {
                machine.wheels[w.index()]
                    .contact_in_truck
                    .extend(0.0)
                    .as_vec3()
            })
            .collect();
        let centre = contacts.iter().copied().sum::<Vec3>() / 4.0;
        let mut radius = 0.0f32;
        for p in &machine.parts {
            for c in [p.box_min, p.box_max] {
                radius = radius.max((v3(c) - centre).length());
            }
        }
        // The boom's farthest corners at full extension, level and fully raised.
        let limits = machine.boom.limits;
        for theta3 in [
            0.0f64.clamp(limits.theta3_rad[0], limits.theta3_rad[1]),
            limits.theta3_rad[1],
        ] {
            let pose = crate::physics::Pose {
                theta1_rad: 0.0f64.clamp(limits.theta1_rad[0], limits.theta1_rad[1]),
                theta2_rad: limits.theta2_rad[0],
                theta3_rad: theta3,
                theta4_rad: limits.theta4_rad[0],
                ext_m: limits.ext_m[1],
            };
            let posed = crate::physics::kinematics::forward(&machine.boom, &pose);
            let mount = v3(machine.boom.mount_in_truck);
            for (link, t) in machine.boom.links.iter().zip(&posed.truck_from_link) {
                for c in [link.solid.box_min, link.solid.box_max] {
                    let p = v3(t.transform_point3(c));
                    // The boom swings about the mount: its reach counts in every direction.
                    let reach = (p - mount).truncate().length();
                    radius = radius
                        .max(0.75 * ((mount - centre).truncate().length() + reach))
                        .max((p.z - centre.z).abs());
                }
            }
        }
        let world_from_ground = world_from_ground(&machine.ground).as_mat3();
        let travel_total =
            (settings.creep_speed_m_per_s.max(0.0) * settings.duration_s.max(0.0)) as f32;
        let detail = match settings.look.ground.inset {
            super::inset::InsetChoice::Off => Vec::new(),
            super::inset::InsetChoice::Wheel(w) => vec![w],
            // Which wheel the run's close-up shows is known once framed (`framed_on`).
            super::inset::InsetChoice::Auto => WheelId::ALL.to_vec(),
        };
        let patches = build_patches(machine, &settings, &detail);
        let framing = Framing {
            centre,
            radius_m: radius.max(1.0),
            points: reach_points(machine, travel_total).into(),
            aspect: 16.0 / 9.0,
        };
        let rig = CameraRig::new(&settings.camera, &framing, world_from_ground);
        Self {
            machine: machine.clone(),
            settings,
            patches,
            framing,
            world_from_ground,
            travel_m: 0.0,
            route: None,
            rig,
            solids_only: false,
            part_meshes: Vec::new(),
            link_meshes: Vec::new(),
            sim_prints: [None; 4],
            inset_pick: None,
        }
    }

    /// Auto-frames the camera on the machine as drawn at `samples` (time, that frame's result:
    /// the animation's poses, e.g. at [`super::camera::sample_frames`]) in a frame `aspect`
    /// wide per unit of height: every solid vertex of those frames projects inside the frame
    /// ([`super::camera::fit`]). Call it after `SceneBuilder::with_user_meshes`. Without it
    /// (or with no samples) the camera frames the boxes over the whole of `boom.limits` at 16:9.
    pub fn framed_on(self, samples: &[(f64, PoseResult)], aspect: f32) -> Self {
        let samples: Vec<(f64, &PoseResult, Option<&MotionSample>)> =
            samples.iter().map(|(t, r)| (*t, r, None)).collect();
        self.framed_on_samples(&samples, aspect)
    }

    /// [`Self::framed_on`] for a time-domain render: the machine as drawn where the simulation
    /// puts it at each `(time, that instant's result, the instant)`
    /// ([`Self::scene_simulated`]).
    pub fn framed_on_simulated(
        self,
        samples: &[(f64, PoseResult, MotionSample)],
        aspect: f32,
    ) -> Self {
        let samples: Vec<(f64, &PoseResult, Option<&MotionSample>)> =
            samples.iter().map(|(t, r, s)| (*t, r, Some(s))).collect();
        self.framed_on_samples(&samples, aspect)
    }

    fn framed_on_samples(
        mut self,
        samples: &[(f64, &PoseResult, Option<&MotionSample>)],
        aspect: f32,
    ) -> Self {
        let mut points = Vec::new();
        if !samples.is_empty() {
            let mut probe = self.clone();
            probe.route = None;
            probe.solids_only = true;
            let ground_from_world = self.world_from_ground.transpose();
            // One point per 2 cm cell (and creep): a part that stands still over the frames
            // (the truck's body) is fitted once, not once a frame.
            let mut seen: std::collections::HashSet<[i64; 4], CellHash> = Default::default();
            for &(t_s, result, sim) in samples {
                probe.travel_m = (self.settings.creep_speed_m_per_s.max(0.0) * t_s.max(0.0)) as f32;
                let scene = probe.compose(t_s, result, None, sim);
                for p in scene.solid_points() {
                    let at_m = ground_from_world * p;
                    let cell = [at_m.x, at_m.y, at_m.z, probe.travel_m]
                        .map(|v| (v / FRAMING_CELL_M).round() as i64);
                    if seen.insert(cell) {
                        points.push(FramePoint {
                            at_m,
                            travel_m: probe.travel_m,
                        });
                    }
                }
            }
        }
        if !points.is_empty() {
            self.framing.points = points.into();
        }
        if !samples.is_empty() {
            self.inset_pick = super::inset::deepest(samples.iter().map(|s| s.1));
            if self.settings.look.ground.inset == super::inset::InsetChoice::Auto {
                let detail: Vec<WheelId> = self.inset_pick.into_iter().collect();
                self.patches = build_patches(&self.machine, &self.settings, &detail);
            }
        }
        if aspect.is_finite() && aspect > 0.0 {
            self.framing.aspect = aspect;
        }
        self.rig = CameraRig::new(&self.settings.camera, &self.framing, self.world_from_ground);
        self
    }

    /// The points the camera frames ([`SceneBuilder::framed_on`]).
    pub fn framing(&self) -> &Framing {
        &self.framing
    }

    /// A builder for a route render: the scene is placed in the world on `terrain` (see
    /// [`SceneBuilder::advance_on_route`] and [`SceneBuilder::scene_on_route`]).
    pub fn with_terrain(mut self, terrain: TerrainScene) -> Self {
        self.route = Some(RouteScene {
            terrain,
            chase: None,
            last_points: None,
        });
        self
    }

    /// The route render's terrain, if any.
    pub fn terrain(&self) -> Option<&TerrainScene> {
        self.route.as_ref().map(|r| &r.terrain)
    }

    /// A route frame's step, in order from frame 0 (drawn or not): paints the wheels'
    /// footprints, swept from the last step's (at most `MAX_SWEEP_M`), with their colour-by
    /// value, and moves the chase camera.
    pub fn advance_on_route(&mut self, step: &DriveStep<'_>) {
        let color_by = self.settings.color.color_by;
        let rut_widths = self.rut_widths_m();
        let framing = self.framing.clone();
        let Some(route) = self.route.as_mut() else {
            return;
        };
        let points = step.wheels.map(|g| g.ground_point_in_world.truncate());
        let paint = wheel_paints(color_by, rut_widths, &step.result, |i| {
            let w = &step.result.wheels[i];
            w.in_contact.then_some(w.tire.sinkage_m)
        });
        route.paint_wheels(points, step.heading_rad, paint);
        let target = chase_target(&framing, step);
        let heading = step.heading_rad as f32;
        route.chase = Some(match route.chase {
            None => (target, heading, step.time_s),
            Some((t0, h0, time0)) => {
                let dt = (step.time_s - time0).max(0.0);
                let a = (1.0 - (-dt / CHASE_TAU_S).exp()) as f32;
                (t0 + (target - t0) * a, h0 + (heading - h0) * a, step.time_s)
            }
        });
    }

    /// The scene of a route frame: the truck placed in the world by `step`, on the terrain
    /// with `ruts` cut into it, seen by the chase camera ([`SceneBuilder::advance_on_route`]
    /// must have had this step). A builder without terrain draws the step's result alone.
    pub fn scene_on_route(&self, step: &DriveStep<'_>, ruts: &RutField) -> Scene {
        let Some(route) = self.route.as_ref() else {
            return self.scene(step.time_s, &step.result);
        };
        let sim = None;
        let (target, heading, _) = route.chase.unwrap_or((
            chase_target(&self.framing, step),
            step.heading_rad as f32,
            step.time_s,
        ));
        let camera = self.chase_camera(target, heading);
        let turned_rad = std::array::from_fn(|i| {
            let id = WheelId::ALL[i];
            let r = self.machine.tire_of(id).radius_m();
            let w = &step.result.wheels[id.index()];
            // The rolling radius: the centre's height over the contact flat.
            let rolling = (r - w.tire.deflection_m).max(0.2 * r);
            (step.route_distance_m / rolling) as f32
        });
        let place = Placement {
            world_from_ground: world_from_step(step),
            offsets_m: step.wheels.map(|w| w.ground_offset_m as f32),
            turned_rad,
            ruts,
            camera,
        };
        self.compose(step.time_s, &step.result, Some(place), sim)
    }

    /// The drawn contact point of each wheel in the world (the tire's lowest point: the ground
    /// point sunk by the sinkage) at a route step, in [`WheelId::ALL`] order; `None` for a
    /// lifted wheel.
    pub fn wheel_contacts_on_route(&self, step: &DriveStep<'_>) -> [Option<Vec3>; 4] {
        let wfg = world_from_step(step);
        std::array::from_fn(|i| {
            let w = &step.result.wheels[i];
            if !w.in_contact {
                return None;
            }
            let c = self.machine.wheels[w.id.index()].contact_in_truck.as_vec2();
            let e = step.wheels[w.id.index()].ground_offset_m as f32;
            Some(wfg.transform_point3(Vec3::new(c.x, c.y, e - w.tire.sinkage_m as f32)))
        })
    }

    /// [`Self::advance_on_route`] for a time-domain frame on a terrain (a builder
    /// [`Self::with_terrain`]; `result` is the instant `sample`'s record): paints each wheel on
    /// the ground at its simulated contact point, swept from the last frame's, at its simulated
    /// sinkage, and moves the chase camera after the simulated chassis.
    pub fn advance_simulated_on_route(&mut self, result: &PoseResult, sample: &MotionSample) {
        let color_by = self.settings.color.color_by;
        let rut_widths = self.rut_widths_m();
        let target = simulated_chase_target(&self.framing, sample);
        let Some(route) = self.route.as_mut() else {
            return;
        };
        let points = sample.wheels.map(|w| w.contact_point_m.truncate());
        let paint = wheel_paints(color_by, rut_widths, result, |i| {
            let s = &sample.wheels[i];
            s.in_contact.then_some(s.sinkage_m)
        });
        route.paint_wheels(points, sample.yaw_rad, paint);
        let yaw = sample.yaw_rad as f32;
        route.chase = Some(match route.chase {
            None => (target, yaw, sample.time_s),
            Some((t0, h0, time0)) => {
                let dt = (sample.time_s - time0).max(0.0);
                let a = (1.0 - (-dt / CHASE_TAU_S).exp()) as f32;
                // The simulated yaw is within +-pi: turn the short way from the last heading.
                let turn = (yaw - h0 + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU)
                    - std::f32::consts::PI;
                (t0 + (target - t0) * a, h0 + turn * a, sample.time_s)
            }
        });
    }

    /// The scene of a time-domain frame on a terrain: the machine where the simulation's
    /// instant `sample` puts it in the terrain's world (`result` its record, for the colours,
    /// loads and panel), each wheel on the ground at `ground_z_m` (the terrain's height under
    /// its contact point, [`WheelId::ALL`] order), the terrain with the simulated wheels'
    /// `ruts` cut into it, seen by the chase camera ([`Self::advance_simulated_on_route`] must
    /// have had this instant). A builder without terrain draws it on the plane
    /// ([`Self::scene_simulated`]).
    pub fn scene_simulated_on_route(
        &self,
        result: &PoseResult,
        sample: &MotionSample,
        ruts: &RutField,
        ground_z_m: [f32; 4],
    ) -> Scene {
        let Some(route) = self.route.as_ref() else {
            return self.scene_simulated(sample.time_s, result, sample);
        };
        let (target, heading, _) = route.chase.unwrap_or((
            simulated_chase_target(&self.framing, sample),
            sample.yaw_rad as f32,
            sample.time_s,
        ));
        let travelled_m = sample.route_distance_m.unwrap_or(0.0);
        let turned_rad = std::array::from_fn(|i| {
            let id = WheelId::ALL[i];
            let r = self.machine.tire_of(id).radius_m();
            let w = &result.wheels[id.index()];
            let rolling = (r - w.tire.deflection_m).max(0.2 * r);
            (travelled_m / rolling) as f32
        });
        let place = Placement {
            world_from_ground: Affine3A::IDENTITY,
            offsets_m: ground_z_m,
            turned_rad,
            ruts,
            camera: self.chase_camera(target, heading),
        };
        self.compose(sample.time_s, result, Some(place), Some(sample))
    }

    /// The chase camera of a route frame looking at `target` from behind `heading`.
    fn chase_camera(&self, target: Vec3, heading: f32) -> Camera {
        let fov = (self.settings.camera.fov_deg() as f32).to_radians();
        let dist = self.framing.radius_m / (0.5 * fov).sin() * 0.66;
        let back = Vec3::new(-1.0, -0.7, 0.75).normalize();
        let offset = Quat::from_rotation_z(heading) * back * dist;
        Camera {
            eye: target + offset,
            target,
            up: Vec3::Z,
            fov_y_rad: fov,
            near_m: 0.1,
            far_m: 1500.0,
        }
    }

    /// The settings it was made with.
    pub fn settings(&self) -> &SceneSettings {
        &self.settings
    }

    /// The same builder drawing no ground or soil patches (the machine and the overlays
    /// only): for laying frames out without drawing them ([`crate::output::job::layout_scenario`]).
    pub(crate) fn without_ground(mut self) -> Self {
        self.solids_only = true;
        self
    }

    fn creeping(&self) -> bool {
        self.settings.creep_speed_m_per_s > 0.0
    }

    /// Presses this frame's imprints into the soil (and moves the truck to its creep position).
    pub fn advance(&mut self, t_s: f64, result: &PoseResult) {
        self.travel_m = (self.settings.creep_speed_m_per_s.max(0.0) * t_s.max(0.0)) as f32;
        if !self.creeping() {
            self.patches.iter_mut().for_each(Patch::clear);
        }
        let imprints: Vec<Imprint> = result
            .wheels
            .iter()
            .filter(|w| w.in_contact && w.tire.sinkage_m > 0.0)
            .map(|w| self.imprint(w, w.tire.sinkage_m as f32 * self.exaggeration()))
            .collect();
        for p in &mut self.patches {
            for imp in &imprints {
                p.press(imp);
            }
        }
    }

    /// [`Self::advance`] for a time-domain render's frame (`result` is the instant `sample`'s
    /// record): each wheel on the ground presses the soil at its simulated contact point to its
    /// simulated sinkage; a lifted wheel leaves its last imprint at the rut's depth.
    pub fn advance_simulated(&mut self, t_s: f64, result: &PoseResult, sample: &MotionSample) {
        self.travel_m = (self.settings.creep_speed_m_per_s.max(0.0) * t_s.max(0.0)) as f32;
        if !self.creeping() {
            self.patches.iter_mut().for_each(Patch::clear);
        }
        let mut imprints: Vec<Imprint> = Vec::new();
        for (w, s) in result.wheels.iter().zip(&sample.wheels) {
            let i = w.id.index();
            if s.in_contact && s.sinkage_m > 0.0 {
                let mut imp = self.imprint(w, s.sinkage_m as f32 * self.exaggeration());
                imp.centre_x_m = s.contact_point_m.x as f32;
                imp.centre_y_m = s.contact_point_m.y as f32;
                self.sim_prints[i] = Some(imp);
                imprints.push(imp);
            } else if let Some(mut imp) = self.sim_prints[i].filter(|_| s.rut_depth_m > 0.0) {
                imp.sinkage_m = s.rut_depth_m as f32 * self.exaggeration();
                imprints.push(imp);
            }
        }
        for p in &mut self.patches {
            for imp in &imprints {
                p.press(imp);
            }
        }
    }

    /// Each wheel's drawn tire width (m, both tires of a pair): a rut is at least this wide,
    /// so that the tire drawn in it does not cut the soil beside it (the contact's width, eq.
    /// 4, is that of the tire's flattened crown only).
    fn rut_widths_m(&self) -> [f64; 4] {
        WheelId::ALL.map(|w| outer_width_m(self.machine.tire_of(w)) as f64)
    }

    /// `render.sinkage_exaggeration`: the drawn depth of ruts and tires per computed metre.
    fn exaggeration(&self) -> f32 {
        self.settings.look.ground.sinkage_exaggeration.max(1.0)
    }

    /// The imprint of wheel `w` pressed `sinkage_m` deep (as drawn): the rut the drawn tire
    /// sits in. Its floor is the contact's length (eq. 5) and the wider of the contact's width
    /// (eq. 4) and the drawn tire's; it reaches the ground ahead and behind where the tire's
    /// round, flattened by its deflection, cuts the ground plane.
    fn imprint(&self, w: &WheelResult, sinkage_m: f32) -> Imprint {
        let wheel = &self.machine.wheels[w.id.index()];
        let tire = self.machine.tire_of(w.id);
        let c = wheel.contact_in_truck.as_vec2();
        let length_m = w.tire.contact_length_m as f32;
        let d = tire.diameter_m as f32;
        let h = (sinkage_m + w.tire.deflection_m as f32).clamp(0.0, 0.5 * d);
        let half_chord_m = (h * (d - h)).sqrt();
        Imprint {
            centre_x_m: c.x + self.travel_m,
            centre_y_m: c.y,
            length_m,
            width_m: (w.tire.contact_width_m as f32).max(outer_width_m(tire)),
            ramp_x_m: (half_chord_m - 0.5 * length_m).max(0.0),
            sinkage_m,
            halo_half_width_m: 0.5 * outer_width_m(tire) + 0.35,
            value_si: wheel_value(self.settings.color.color_by, w) as f32,
        }
    }

    /// Draws the parts and links (by index) with these shapes where `Some`, instead of the
    /// shape their names choose: `Scenario::video.part_looks` / `link_looks` (the `look` keys).
    pub(crate) fn with_looks(
        mut self,
        parts: Vec<Option<PartLook>>,
        links: Vec<Option<PartLook>>,
    ) -> Self {
        self.settings.look.truck = self.settings.look.truck.clone().with_looks(parts, links);
        self
    }

    /// Draws these meshes (in the part's or link's frame, by index; `None`: its box) instead
    /// of the boxes: `Scenario::video.part_meshes` / `link_meshes`. The framing and the
    /// tipping ghost keep the boxes.
    pub(crate) fn with_user_meshes(
        mut self,
        parts: Vec<Option<Arc<TriangleMesh>>>,
        links: Vec<Option<Arc<TriangleMesh>>>,
    ) -> Self {
        self.part_meshes = parts;
        self.link_meshes = links;
        self
    }

    /// The scene at `t_s` (s from the start) of one pose's solver results, on the plane of
    /// `[ground]` (the creep moves the truck along x).
    pub fn scene(&self, t_s: f64, result: &PoseResult) -> Scene {
        self.compose(t_s, result, None, None)
    }

    /// The scene of a time-domain render's frame at `t_s`: the machine where the simulation's
    /// instant `sample` puts it, `result` its record
    /// ([`crate::physics::dynamics::time_domain::pose_result`]) for the colours, loads and
    /// panel, on the plane of `[ground]` ([`Self::advance_simulated`] must have had it).
    pub fn scene_simulated(&self, t_s: f64, result: &PoseResult, sample: &MotionSample) -> Scene {
        self.compose(t_s, result, None, Some(sample))
    }

    /// The truck frame in the scene's ground frame (before the slope's tilt) at a simulation's
    /// instant: its chassis' place.
    pub fn simulated_ground_from_truck(sample: &MotionSample) -> Affine3A {
        placed(sample.chassis_origin_m, sample.chassis_rotation)
    }

    fn compose(
        &self,
        t_s: f64,
        result: &PoseResult,
        place: Option<Placement<'_>>,
        sim: Option<&MotionSample>,
    ) -> Scene {
        let mut ground = Mesh::new(Layer::Ground);
        let mut solid = Mesh::new(Layer::Solid);
        let mut overlay = Mesh::new(Layer::Overlay);
        let mut labels = Vec::new();
        let scale = self.settings.color;
        if place.is_none() && !self.solids_only {
            // The patches and the ground around them in the one colour of the soil, so that
            // they meet without a seam.
            let soil = lin(soil_srgb(&self.machine.soil.name));
            let stain = |v: f32| scale.linear(v as f64);
            for p in &self.patches {
                p.mesh(soil, &stain, &mut ground);
            }
            let holes: Vec<Rect> = self.patches.iter().map(|p| p.rect).collect();
            ground_mesh(&holes, 150.0, self.framing.centre, soil, &mut ground);
        }
        let offsets = place.as_ref().map_or([0.0; 4], |p| p.offsets_m);
        let world_from_truck = match sim {
            Some(s) => Self::simulated_ground_from_truck(s),
            None => self.world_from_truck(result, &offsets),
        };
        let look = &self.settings.look.truck;
        // The solid layer's vertex ranges of the key parts (labels keep off them).
        let mut key_ranges: Vec<(&'static str, std::ops::Range<usize>)> = Vec::new();
        for (i, part) in self.machine.parts.iter().enumerate() {
            let first = solid.vertices.len();
            let shape = look.part_shape(i, part);
            match self.part_meshes.get(i).and_then(Option::as_ref) {
                Some(m) => append_placed(&mut solid, m, world_from_truck),
                None => add_solid(&mut solid, world_from_truck, part, shape),
            }
            if shape == PartLook::Cab {
                key_ranges.push(("cab", first..solid.vertices.len()));
            }
        }
        // A fly section is drawn narrower than the base section it slides out of.
        let mut base_half_yz = None;
        for (i, (link, truck_from_link)) in self
            .machine
            .boom
            .links
            .iter()
            .zip(&result.boom.truck_from_link)
            .enumerate()
        {
            let at = match sim.and_then(|s| s.link_poses.get(i)) {
                Some(&(origin, rotation)) => placed(origin, rotation),
                None => world_from_truck * affine(truck_from_link),
            };
            let shape = look.link_shape(i, &link.solid);
            let first = solid.vertices.len();
            match self.link_meshes.get(i).and_then(Option::as_ref) {
                Some(m) => append_placed(&mut solid, m, at),
                None if shape == PartLook::Box => add_solid(&mut solid, at, &link.solid, shape),
                None => super::truck::add_shape(
                    &mut solid,
                    shape,
                    at,
                    &link.solid,
                    ShapeContext {
                        base_half_yz_m: base_half_yz.filter(|_| shape == PartLook::BoomFly),
                    },
                ),
            }
            if shape == PartLook::Bucket {
                key_ranges.push(("bucket", first..solid.vertices.len()));
            }
            if shape == PartLook::BoomBase {
                let half = 0.5 * (link.solid.box_max - link.solid.box_min).as_vec3();
                base_half_yz = Some(glam::Vec2::new(half.y, half.z));
            }
        }
        for w in &result.wheels {
            let i = w.id.index();
            self.add_wheel(
                &mut solid,
                &mut overlay,
                &mut labels,
                world_from_truck,
                w,
                result,
                (offsets[i], place.as_ref().map(|p| p.turned_rad[i])),
                sim.map(|s| (&s.wheels[i], s)),
            );
        }
        self.add_cog_and_polygon(&mut overlay, world_from_truck, result, sim, &offsets);
        // A simulated truck tips for real: no illustration of where it would go.
        let tipping = self.tipping(result).filter(|_| sim.is_none());
        let ghost = tipping.as_ref().map(|tip| {
            let cog = world_from_truck.transform_point3(v3(result.cog_in_truck));
            // Which way it falls, from the centre of gravity.
            overlay.add_arrow(cog, cog + tip.outward * 1.4, 0.07, lin(GHOST_SRGB));
            labels.push((
                (LABEL_RANK_GHOST, 0),
                Label {
                    at_world: tip.ghost_from_world.transform_point3(cog) + tip.outward * 1.4,
                    text: GHOST_LABEL.into(),
                    rgb: GHOST_TEXT_SRGB,
                },
            ));
            let mut ghost = ghost_mesh(&solid, tip.ghost_from_world);
            // Outlines, almost opaque: a small angle still shows as a second contour.
            let ghost_from_truck = tip.ghost_from_world * world_from_truck;
            for part in &self.machine.parts {
                add_box_edges(&mut ghost, ghost_from_truck, part);
            }
            for (link, truck_from_link) in self
                .machine
                .boom
                .links
                .iter()
                .zip(&result.boom.truck_from_link)
            {
                add_box_edges(
                    &mut ghost,
                    ghost_from_truck * affine(truck_from_link),
                    &link.solid,
                );
            }
            ghost
        });
        // Most important first ([`Overlay::labels`]): the layout drops from the end.
        labels.sort_by_key(|(rank, _)| *rank);
        let mut labels: Vec<Label> = labels.into_iter().map(|(_, l)| l).collect();
        let mut meshes = vec![ground, solid, overlay];
        meshes.extend(ghost);
        if let Some(place) = place {
            let root = place.world_from_ground;
            for m in &mut meshes {
                for v in &mut m.vertices {
                    v.position = root.transform_point3(Vec3::from(v.position)).to_array();
                    v.normal = root.transform_vector3(Vec3::from(v.normal)).to_array();
                }
            }
            for l in &mut labels {
                l.at_world = root.transform_point3(l.at_world);
            }
            let mut statics = Vec::new();
            if let Some(route) = &self.route {
                let near = place.camera.target.truncate().as_dvec2();
                let visible = route.terrain.visible(&place.camera);
                statics = route.terrain.statics(&visible);
                meshes.push(route.terrain.rut_mesh(
                    place.ruts,
                    &scale,
                    near,
                    &visible,
                    self.exaggeration(),
                ));
                // The ground beyond the terrain, out to the haze: no band of sky below the
                // horizon where the terrain ends.
                meshes.push(
                    route
                        .terrain
                        .far_ground(place.camera.target, &self.machine.soil.name),
                );
            }
            let shadow_centre = match sim {
                // The simulated truck is placed in the world by its own chassis.
                Some(_) => world_from_truck.transform_point3(self.framing.centre),
                None => root.transform_point3(self.framing.centre),
            };
            let truck_points = truck_points(&meshes);
            let key_parts = key_parts(&meshes[1], &key_ranges);
            let world_from_truck_drawn = root * world_from_truck;
            let contact = |i: usize| match sim {
                Some(s) => {
                    let p = s.wheels[i].contact_point_m;
                    Vec3::new(p.x as f32, p.y as f32, offsets[i])
                }
                None => {
                    let c = self.machine.wheels[i].contact_in_truck.as_vec2();
                    root.transform_point3(Vec3::new(c.x, c.y, offsets[i]))
                }
            };
            let (inset, inclinometer) =
                self.inset_and_gauge(result, world_from_truck_drawn, &contact);
            meshes.push(horizon_ring(&place.camera));
            return Scene {
                meshes,
                statics,
                camera: place.camera,
                lighting: self.lighting(),
                shadow_bounds: (shadow_centre, self.framing.radius_m * 1.1),
                overlay: Overlay {
                    panel: self.panel(t_s, result, tipping.as_ref(), sim),
                    banner: None,
                    labels,
                    color_bar: Some(self.color_bar()),
                    captions: Vec::new(),
                    truck_points,
                    key_parts,
                    inset,
                    inclinometer,
                },
            };
        }
        let root = self.world_from_ground;
        for m in &mut meshes {
            for v in &mut m.vertices {
                v.position = (root * Vec3::from(v.position)).to_array();
                v.normal = (root * Vec3::from(v.normal)).to_array();
            }
        }
        for l in &mut labels {
            l.at_world = root * l.at_world;
        }
        let camera = self.rig.camera(t_s, self.travel_m);
        let shadow_centre = root * (self.framing.centre + Vec3::X * self.travel_m);
        let truck_points = truck_points(&meshes);
        let key_parts = key_parts(&meshes[1], &key_ranges);
        let root_affine = Affine3A::from_mat3(root);
        let contact = |i: usize| match sim {
            Some(s) => {
                let p = s.wheels[i].contact_point_m;
                root * Vec3::new(p.x as f32, p.y as f32, 0.0)
            }
            None => {
                let c = self.machine.wheels[i].contact_in_truck.as_vec2();
                root * Vec3::new(c.x + self.travel_m, c.y, offsets[i])
            }
        };
        let (inset, inclinometer) =
            self.inset_and_gauge(result, root_affine * world_from_truck, &contact);
        if !self.solids_only {
            meshes.push(horizon_ring(&camera));
        }
        Scene {
            meshes,
            statics: Vec::new(),
            camera,
            lighting: self.lighting(),
            shadow_bounds: (shadow_centre, self.framing.radius_m * 1.1),
            overlay: Overlay {
                panel: self.panel(t_s, result, tipping.as_ref(), sim),
                banner: None,
                labels,
                color_bar: Some(self.color_bar()),
                captions: Vec::new(),
                truck_points,
                key_parts,
                inset,
                inclinometer,
            },
        }
    }

    /// The frame's light: the default sun and sky, the ground grid of the look (by default
    /// 1 m on a sloped ground, where it shows the slope; none on level ground and routes).
    fn lighting(&self) -> Lighting {
        let sloped = self.route.is_none() && (self.world_from_ground * Vec3::Z).z < 0.9999;
        let grid = match self.settings.look.ground.grid_m {
            Some(g) => g.max(0.0),
            None if sloped => 1.0,
            None => 0.0,
        };
        Lighting {
            ground_grid_m: grid,
            ..Lighting::default()
        }
    }

    /// The wheel close-up inset (the wheel `render.inset` picks, its contact `contact(i)` in
    /// the world) and the inclinometer of the truck drawn at `world_from_truck`.
    fn inset_and_gauge(
        &self,
        result: &PoseResult,
        world_from_truck: Affine3A,
        contact: &dyn Fn(usize) -> Vec3,
    ) -> (
        Option<super::inset::Inset>,
        Option<super::inset::Inclinometer>,
    ) {
        use super::inset;
        let gauge = Some(inset::Inclinometer::of(world_from_truck));
        if self.solids_only {
            return (None, gauge);
        }
        let Some(wheel) =
            inset::pick_wheel(self.settings.look.ground.inset, self.inset_pick, result)
        else {
            return (None, gauge);
        };
        let i = wheel.index();
        let flat = |v: Vec3| Vec3::new(v.x, v.y, 0.0).normalize_or(Vec3::X);
        let forward = flat(world_from_truck.transform_vector3(Vec3::X));
        let side = if self.machine.wheels[i].contact_in_truck.y >= 0.0 {
            1.0
        } else {
            -1.0
        };
        let outward = flat(world_from_truck.transform_vector3(Vec3::Y * side));
        let r = self.machine.tire_of(wheel).radius_m() as f32;
        let inset = inset::Inset {
            camera: inset::camera(contact(i), outward, forward, r),
            wheel,
            lines: inset::lines(wheel, result, self.exaggeration()),
            hold: false,
        };
        (Some(inset), gauge)
    }

    /// At a rollover: the rotation about the tipping edge (the line through its two wheels'
    /// contact points on the ground), outwards, by `atan2(d, h)`.
    fn tipping(&self, result: &PoseResult) -> Option<Tipping> {
        // A time-domain record's rollover is the simulation's, which follows the truck over.
        if !result.rollover || result.dynamics == DynamicsMode::TimeDomain {
            return None;
        }
        let edge = result.stability.tipping_edge;
        let contact = |id: WheelId| self.machine.wheels[id.index()].contact_in_truck;
        let (a, b) = (contact(edge.from), contact(edge.to));
        let centre = WheelId::ALL
            .iter()
            .map(|&w| contact(w))
            .sum::<glam::DVec2>()
            / 4.0;
        let along = (b - a).normalize_or_zero();
        let mut outward = along.perp();
        if outward.dot(0.5 * (a + b) - centre) < 0.0 {
            outward = -outward;
        }
        let d = (-result.stability.margin_m).max(0.0);
        let h = result.cog_in_truck.z.max(1e-3);
        let angle_rad = d.atan2(h);
        // Rotating +z towards `outward`: about z x outward.
        let axis = DVec3::Z.cross(outward.extend(0.0)).as_vec3();
        if axis.length_squared() < 1e-12 {
            return None;
        }
        let pivot = Vec3::new(a.x as f32 + self.travel_m, a.y as f32, 0.0);
        let ghost_from_world = Affine3A::from_translation(pivot)
            * Affine3A::from_axis_angle(axis.normalize(), angle_rad as f32)
            * Affine3A::from_translation(-pivot);
        Some(Tipping {
            ghost_from_world,
            outward: outward.extend(0.0).as_vec3(),
            angle_rad,
            edge: edge.describe(),
        })
    }

    /// Ground frame from truck frame: creep translation, then the body lowered and tilted onto
    /// the plane through the drops (sinkage + deflection) of the wheels in contact.
    /// On a route, `offsets_m` (`e_i`) raise each wheel's ground point off the plane.
    fn world_from_truck(&self, result: &PoseResult, offsets_m: &[f32; 4]) -> Affine3A {
        let pts: Vec<(f32, f32, f32)> = result
            .wheels
            .iter()
            .filter(|w| w.in_contact)
            .map(|w| {
                let c = self.machine.wheels[w.id.index()].contact_in_truck.as_vec2();
                let drop = (w.tire.sinkage_m + w.tire.deflection_m) as f32;
                (c.x, c.y, drop - offsets_m[w.id.index()])
            })
            .collect();
        let (a, b, c) = fit_plane(&pts);
        let tilt = Quat::from_rotation_y(b.atan()) * Quat::from_rotation_x(-c.atan());
        Affine3A::from_rotation_translation(tilt, Vec3::new(self.travel_m, 0.0, -a))
    }

    #[allow(clippy::too_many_arguments)]
    fn add_wheel(
        &self,
        solid: &mut Mesh,
        overlay: &mut Mesh,
        labels: &mut Vec<(LabelRank, Label)>,
        world_from_truck: Affine3A,
        w: &WheelResult,
        result: &PoseResult,
        (offset_m, turned_rad): (f32, Option<f32>),
        sim: Option<(&WheelSample, &MotionSample)>,
    ) {
        let wheel = &self.machine.wheels[w.id.index()];
        let tire = self.machine.tire_of(w.id);
        let r = tire.radius_m() as f32;
        let c = wheel.contact_in_truck.as_vec2();
        let hanging = || world_from_truck.transform_point3(Vec3::new(c.x, c.y, r));
        let (ground_contact, centre, deflection, turn) = match sim {
            None => {
                let ground_contact = Vec3::new(c.x + self.travel_m, c.y, offset_m);
                let (centre, deflection) = if w.in_contact {
                    let drop =
                        w.tire.sinkage_m as f32 * self.exaggeration() + w.tire.deflection_m as f32;
                    (
                        ground_contact + Vec3::Z * (r - drop),
                        w.tire.deflection_m as f32,
                    )
                } else {
                    // A lifted wheel hangs from the body, round.
                    (hanging(), 0.0)
                };
                (ground_contact, centre, deflection, None)
            }
            // The simulation's wheel: on the ground at its contact point, in the soil to its
            // sinkage, flattened by the tire's deflection at its load and heading with the
            // truck; lifted, hanging from the body and turned with it.
            Some((ws, s)) => {
                let p = ws.contact_point_m;
                // On the plane at 0; on a terrain (a placed frame) the ground's height there.
                let ground_contact = Vec3::new(p.x as f32, p.y as f32, offset_m);
                if ws.in_contact {
                    let deflection = w.tire.deflection_m as f32;
                    let drop = ws.sinkage_m as f32 * self.exaggeration() + deflection;
                    let heading = Quat::from_rotation_z(s.yaw_rad as f32);
                    (
                        ground_contact,
                        ground_contact + Vec3::Z * (r - drop),
                        deflection,
                        Some(heading),
                    )
                } else {
                    let turn = s.chassis_rotation.as_quat();
                    (ground_contact, hanging(), 0.0, Some(turn))
                }
            }
        };
        let first_vertex = solid.vertices.len();
        let value = wheel_value(self.settings.color.color_by, w);
        let tint = self.settings.color.linear(value);
        let rubber = [0.04, 0.04, 0.045];
        let tread = [0, 1, 2].map(|k| rubber[k] * 0.4 + tint[k] * 0.6);
        let sw = tire.single_section_width_m as f32;
        let offsets: Vec<f32> = if tire.dual {
            vec![-(0.5 * sw + 0.5 * DUAL_GAP_M), 0.5 * sw + 0.5 * DUAL_GAP_M]
        } else {
            vec![0.0]
        };
        let shaped = self.settings.look.truck.shaped();
        let outward = if c.y >= 0.0 { 1.0 } else { -1.0 };
        for dy in offsets {
            if shaped {
                solid.add_shaped_tire(
                    centre + Vec3::Y * dy,
                    &ShapedTire {
                        radius_m: r,
                        width_m: sw,
                        rim_radius_m: r - tire.section_height_m as f32,
                        deflection_m: deflection,
                        tread_rgb: tread,
                        // Grooves a dark shade of the same tint: the hue reads over the whole tread.
                        groove_rgb: tread.map(|c| 0.12 * c),
                        side_rgb: [0, 1, 2].map(|k| rubber[k] * 0.75 + tint[k] * 0.25),
                        // A creeping truck's wheels turn by its travel too.
                        turned_rad: turned_rad
                            .unwrap_or(self.travel_m / (r - deflection).max(0.2 * r)),
                        blocks: 12,
                        // The inner tire of a pair hides its hub against the outer one.
                        outboard: (dy * outward >= 0.0).then_some(outward),
                    },
                );
            } else {
                solid.add_tire_turned(
                    centre + Vec3::Y * dy,
                    r,
                    sw,
                    deflection,
                    tread,
                    40,
                    turned_rad,
                );
            }
        }
        if let Some(q) = turn {
            for v in &mut solid.vertices[first_vertex..] {
                v.position = (centre + q * (Vec3::from(v.position) - centre)).to_array();
                v.normal = (q * Vec3::from(v.normal)).to_array();
            }
        }
        if shaped {
            // The mudguard rides with the body, over the wheel's unloaded place.
            super::truck::add_fender(
                solid,
                world_from_truck,
                Vec3::new(c.x, c.y, r),
                r + 0.07,
                outer_width_m(tire) + 0.06,
            );
        }
        let side = Vec3::Y * outward * (0.5 * outer_width_m(tire) + 0.18);
        if w.in_contact && w.normal_load_n > 0.0 {
            let len =
                ARROW_FULL_LOAD_M * (w.normal_load_n / result.normal_weight_n.max(1.0)) as f32;
            let tail = ground_contact + side;
            let head = tail + Vec3::Z * len.max(0.05);
            overlay.add_arrow(tail, head, 0.06, lin(ARROW_SRGB));
            // Heavier loads first: the rank is the load's negated newtons.
            labels.push((
                (LABEL_RANK_LOAD, -(w.normal_load_n.round() as i64)),
                Label {
                    at_world: head + Vec3::Z * 0.12,
                    text: format!("{:.1} kN", w.normal_load_n / 1e3),
                    rgb: [255, 255, 255],
                },
            ));
        } else {
            overlay.add_ring(
                ground_contact + Vec3::Z * 0.02,
                0.55 * r.max(0.2),
                0.06,
                lin(LIFTED_SRGB),
            );
            labels.push((
                (LABEL_RANK_LIFTED, w.id.index() as i64),
                Label {
                    at_world: centre + Vec3::Z * (r + 0.25),
                    text: "LIFTED".into(),
                    rgb: LIFTED_TEXT_SRGB,
                },
            ));
        }
    }

    fn add_cog_and_polygon(
        &self,
        overlay: &mut Mesh,
        world_from_truck: Affine3A,
        result: &PoseResult,
        sim: Option<&MotionSample>,
        offsets_m: &[f32; 4],
    ) {
        let shift = Vec3::X * self.travel_m;
        // A simulated frame on a terrain: the overlay lies on the ground under each wheel (its
        // mean under the weight line); 0 on the plane.
        let ground_z = |id: WheelId| {
            if sim.is_some() {
                offsets_m[id.index()]
            } else {
                0.0
            }
        };
        let mean_z = if sim.is_some() {
            offsets_m.iter().sum::<f32>() / 4.0
        } else {
            0.0
        };
        let (cog, ground_point, contacts) = match sim {
            None => (
                world_from_truck.transform_point3(v3(result.cog_in_truck)),
                result.weight_point_in_truck.as_vec2().extend(0.03) + shift,
                crate::physics::solve::contact_points(&self.machine),
            ),
            Some(s) => {
                // The simulated centre of mass, its line of gravity (tilted by the slope in
                // this frame) down to the ground, and the wheels' contact points.
                let cog = v3(s.centre_of_mass_m);
                let down = self.world_from_ground.transpose() * Vec3::NEG_Z;
                let along = if down.z < 0.0 {
                    (mean_z - cog.z) / down.z
                } else {
                    0.0
                };
                let on_ground = cog + down * along;
                (
                    cog,
                    on_ground.truncate().extend(mean_z + 0.03),
                    s.wheels.map(|w| w.contact_point_m.truncate()),
                )
            }
        };
        overlay.add_marker(cog, 0.16, lin(COG_SRGB), Material::Unlit);
        overlay.add_marker(cog, 0.09, [1.0, 0.85, 0.0], Material::Unlit);
        overlay.add_bar(cog, ground_point, 0.025, lin(COG_SRGB), Material::Unlit);
        overlay.add_ring(ground_point, 0.14, 0.05, lin(COG_POINT_SRGB));
        overlay.add_marker(ground_point, 0.06, lin(COG_SRGB), Material::Unlit);
        let hull: Vec<(WheelId, Vec3)> = support_polygon(&contacts)
            .into_iter()
            .map(|(id, p)| (id, p.as_vec2().extend(ground_z(id) + 0.025) + shift))
            .collect();
        let rgb = if result.rollover {
            POLYGON_ROLLOVER_SRGB
        } else if result.stability.margin_m < self.settings.margin_threshold_m {
            POLYGON_LOW_SRGB
        } else {
            POLYGON_OK_SRGB
        };
        let pts: Vec<Vec3> = hull.iter().map(|h| h.1).collect();
        let material = if result.rollover {
            Material::Alarm
        } else {
            Material::Unlit
        };
        overlay.add_ribbon(&pts, 0.07, true, lin(rgb), material);
        let edge = result.stability.tipping_edge;
        let find = |id: WheelId| hull.iter().find(|h| h.0 == id).map(|h| h.1);
        if let (Some(a), Some(b)) = (find(edge.from), find(edge.to)) {
            if rgb == POLYGON_OK_SRGB {
                overlay.add_ribbon(&[a, b], 0.16, false, lin(rgb), Material::Unlit);
            } else {
                // Low margin or rollover: the edge the truck tips over, seen through the truck.
                let lift = Vec3::Z * 0.01;
                overlay.add_ribbon(
                    &[a + lift, b + lift],
                    EDGE_ALARM_WIDTH_M,
                    false,
                    lin(rgb),
                    Material::Alarm,
                );
            }
        }
        if result.rollover {
            // A rollover fills the polygon: it must read at a glance, through the truck.
            let fill = [0, 1, 2].map(|k| lin(rgb)[k] * 0.8);
            for k in 1..pts.len().saturating_sub(1) {
                let n = Vec3::Z;
                let i = overlay.push_vertex(pts[0], n, fill, Material::Alarm);
                overlay.push_vertex(pts[k], n, fill, Material::Alarm);
                overlay.push_vertex(pts[k + 1], n, fill, Material::Alarm);
                overlay.indices.extend_from_slice(&[i, i + 1, i + 2]);
            }
        }
    }

    fn panel(
        &self,
        t_s: f64,
        r: &PoseResult,
        tipping: Option<&Tipping>,
        sim: Option<&MotionSample>,
    ) -> Vec<PanelLine> {
        match self.settings.look.overlay.panel {
            PanelMode::None => Vec::new(),
            PanelMode::Compact => self.compact_panel(t_s, r, tipping, sim),
            PanelMode::Full => {
                let mut out = self.full_panel(t_s, r, tipping);
                if let Some(s) = sim {
                    out.insert(1.min(out.len()), attitude_line(s));
                }
                out
            }
        }
    }

    /// The margin line's colour: red at a rollover, amber under the threshold, else white.
    fn margin_rgb(&self, r: &PoseResult) -> [u8; 3] {
        if r.rollover {
            ALARM_TEXT_SRGB
        } else if r.stability.margin_m < self.settings.margin_threshold_m {
            POLYGON_LOW_SRGB
        } else {
            [255, 255, 255]
        }
    }

    /// At most two lines: the time with the stability margin, then the alarm line at a
    /// rollover, else the lifted wheels when there are any. The lines of `render.panel_lines`
    /// follow, in [`PanelLineKind::ALL`]'s order.
    fn compact_panel(
        &self,
        t_s: f64,
        r: &PoseResult,
        tipping: Option<&Tipping>,
        sim: Option<&MotionSample>,
    ) -> Vec<PanelLine> {
        let line = |text: String, rgb: [u8; 3], bold: bool| PanelLine { text, rgb, bold };
        let mut out = vec![line(
            format!(
                "t = {t_s:.2} s   {} {:+.3} m ({}){}",
                margin_name(r),
                r.stability.margin_m,
                r.stability.tipping_edge.describe(),
                static_margin_text(r)
            ),
            self.margin_rgb(r),
            true,
        )];
        let lifted: Vec<&str> = r
            .wheels
            .iter()
            .filter(|w| !w.in_contact)
            .map(|w| w.id.name())
            .collect();
        let lifted_line = (!lifted.is_empty()).then(|| {
            line(
                format!("lifted: {}", lifted.join(", ")),
                LIFTED_TEXT_SRGB,
                false,
            )
        });
        let alarm = self.rollover_line(r);
        let alarm_shown = alarm.is_some();
        out.extend(alarm.or_else(|| lifted_line.clone()));
        let extra = self.settings.look.overlay.panel_lines;
        for kind in PanelLineKind::ALL.into_iter().filter(|&k| extra.has(k)) {
            match kind {
                PanelLineKind::Resistance => {
                    let deepest = r
                        .wheels
                        .iter()
                        .filter(|w| w.in_contact)
                        .max_by(|a, b| a.tire.sinkage_m.total_cmp(&b.tire.sinkage_m));
                    out.push(line(
                        match deepest {
                            Some(w) => format!(
                                "total R_x {:.2} kN   deepest sinkage {:.0} mm ({})",
                                r.total_rolling_resistance_n / 1e3,
                                w.tire.sinkage_m * 1e3,
                                w.id.name()
                            ),
                            None => {
                                format!("total R_x {:.2} kN", r.total_rolling_resistance_n / 1e3)
                            }
                        },
                        [225, 228, 232],
                        false,
                    ));
                }
                PanelLineKind::Lifted if alarm_shown => out.extend(lifted_line.clone()),
                PanelLineKind::Lifted => {}
                PanelLineKind::Attitude => out.extend(sim.map(attitude_line)),
                PanelLineKind::Ghost => out.extend(tipping.map(ghost_line)),
            }
        }
        out
    }

    /// The rollover line, when it applies.
    fn rollover_line(&self, r: &PoseResult) -> Option<PanelLine> {
        r.rollover.then(|| PanelLine {
            text: match r.dynamics {
                DynamicsMode::Static => "ROLLOVER: no static equilibrium",
                DynamicsMode::QuasiStatic => "ROLLOVER (dynamic model): tip onset",
                DynamicsMode::TimeDomain => "ROLLOVER: the truck is going over",
            }
            .into(),
            rgb: ALARM_TEXT_SRGB,
            bold: true,
        })
    }

    /// The rollover line and the ghost's explanation, when they apply.
    fn alarm_lines(&self, r: &PoseResult, tipping: Option<&Tipping>) -> Vec<PanelLine> {
        self.rollover_line(r)
            .into_iter()
            .chain(tipping.map(ghost_line))
            .collect()
    }

    fn full_panel(&self, t_s: f64, r: &PoseResult, tipping: Option<&Tipping>) -> Vec<PanelLine> {
        let line = |text: String, rgb: [u8; 3], bold: bool| PanelLine { text, rgb, bold };
        let p = &r.pose;
        let mut out = vec![
            line(
                format!(
                    "t = {t_s:6.2} s   θ1 {:6.1}°  θ2 {:5.1}°  θ3 {:5.1}°  θ4 {:5.1}°  ext {:4.2} m",
                    p.theta1_rad.to_degrees(),
                    p.theta2_rad.to_degrees(),
                    p.theta3_rad.to_degrees(),
                    p.theta4_rad.to_degrees(),
                    p.ext_m
                ),
                [255, 255, 255],
                true,
            ),
            line(
                "wheel\tload kN\tR_x kN\tf\tz0 mm\tmode".into(),
                [200, 200, 200],
                false,
            ),
        ];
        for w in &r.wheels {
            let t = &w.tire;
            let state = if w.in_contact {
                t.mode_used.name()
            } else {
                "lifted"
            };
            out.push(line(
                format!(
                    "{}\t{:.2}\t{:.3}\t{:.3}\t{:.1}\t{state}",
                    w.id.name(),
                    w.normal_load_n / 1e3,
                    t.rolling_resistance_n / 1e3,
                    t.rolling_resistance_coefficient,
                    t.sinkage_m * 1e3
                ),
                if w.in_contact {
                    [255, 255, 255]
                } else {
                    LIFTED_TEXT_SRGB
                },
                false,
            ));
        }
        let opt = ratio_text;
        out.push(line(
            format!(
                "{} {:+.3} m ({}){}   moment ratio {}",
                margin_name(r),
                r.stability.margin_m,
                r.stability.tipping_edge.describe(),
                static_margin_text(r),
                opt(r.stability.moment_ratio)
            ),
            self.margin_rgb(r),
            false,
        ));
        out.push(line(
            format!(
                "mobility margins: longitudinal {}   lateral {}   total R_x {:.2} kN",
                opt(r.longitudinal_margin),
                opt(r.lateral_margin),
                r.total_rolling_resistance_n / 1e3
            ),
            [255, 255, 255],
            false,
        ));
        out.extend(self.alarm_lines(r, tipping));
        out
    }

    fn color_bar(&self) -> ColorBar {
        let s = self.settings.color;
        let (label, unit, to_unit) = quantity(s.color_by);
        ColorBar {
            title: format!("{label} ({unit})"),
            min: s.min_si * to_unit,
            max: s.max_si * to_unit,
            samples: (0..64)
                .map(|k| super::colormap::srgb(s.map, k as f64 / 63.0))
                .collect(),
        }
    }
}

/// The ghost's line of the panel: what it shows and that it is not simulated.
fn ghost_line(tip: &Tipping) -> PanelLine {
    PanelLine {
        text: format!(
            "blue ghost = illustration: tipping about the {} edge, {:.1}° past balance (not a dynamic simulation)",
            tip.edge,
            tip.angle_rad.to_degrees()
        ),
        rgb: GHOST_TEXT_SRGB,
        bold: false,
    }
}

/// A time-domain frame's simulated attitude and weight line.
fn attitude_line(s: &MotionSample) -> PanelLine {
    let weight = if s.weight_line_margin_m < 0.0 {
        format!(
            "weight line {:.2} m outside the wheels",
            -s.weight_line_margin_m
        )
    } else {
        format!(
            "weight line {:.2} m inside the wheels",
            s.weight_line_margin_m
        )
    };
    PanelLine {
        text: format!(
            "simulated: roll {:+.1}°  pitch {:+.1}°   {weight}",
            s.roll_rad.to_degrees(),
            s.pitch_rad.to_degrees()
        ),
        rgb: if s.weight_line_margin_m < 0.0 {
            ALARM_TEXT_SRGB
        } else {
            [225, 228, 232]
        },
        bold: false,
    }
}

/// A flat-tinted copy of `solid` moved by `ghost_from_world`, shaded once on the CPU (the sun
/// of [`Lighting::default`]) so that its faces still read through the translucency.
fn ghost_mesh(solid: &Mesh, ghost_from_world: Affine3A) -> Mesh {
    let mut ghost = Mesh::new(Layer::Ghost);
    ghost.vertices.reserve(solid.vertices.len());
    let tint = lin(GHOST_SRGB);
    let sun = Lighting::default().sun_dir;
    for v in &solid.vertices {
        let n = ghost_from_world
            .transform_vector3(Vec3::from(v.normal))
            .normalize_or_zero();
        let shade = 0.55 + 0.45 * n.dot(sun).abs();
        ghost.push_vertex(
            ghost_from_world.transform_point3(Vec3::from(v.position)),
            n,
            tint.map(|c| c * shade),
            Material::Unlit,
        );
    }
    ghost.indices.extend_from_slice(&solid.indices);
    ghost
}

/// The twelve edges of a solid's box as thin bars (drawn almost opaque in the ghost layer).
fn add_box_edges(mesh: &mut Mesh, world_from_local: Affine3A, s: &Solid) {
    let (a, b) = (v3(s.box_min), v3(s.box_max));
    let corner = |i: usize| {
        world_from_local.transform_point3(Vec3::new(
            if i & 1 == 0 { a.x } else { b.x },
            if i & 2 == 0 { a.y } else { b.y },
            if i & 4 == 0 { a.z } else { b.z },
        ))
    };
    let rgb = lin(GHOST_SRGB);
    for i in 0..8usize {
        for bit in [1usize, 2, 4] {
            if i & bit == 0 {
                mesh.add_bar(corner(i), corner(i | bit), 0.03, rgb, Material::Alarm);
            }
        }
    }
}

/// The machine's box corners over the whole of `boom.limits` (the turntable in 16 steps, each
/// articulation at its ends and at zero, the telescope out) and its wheels, at the start and,
/// creeping, at the end of the travel: what the camera frames before
/// [`SceneBuilder::framed_on`].
fn reach_points(machine: &Machine, travel_total_m: f32) -> Vec<FramePoint> {
    let mut pts: Vec<Vec3> = Vec::new();
    let corners = |pts: &mut Vec<Vec3>, t: &DAffine3, s: &Solid| {
        for i in 0..8usize {
            let c = DVec3::new(
                if i & 1 == 0 { s.box_min.x } else { s.box_max.x },
                if i & 2 == 0 { s.box_min.y } else { s.box_max.y },
                if i & 4 == 0 { s.box_min.z } else { s.box_max.z },
            );
            pts.push(v3(t.transform_point3(c)));
        }
    };
    for p in &machine.parts {
        corners(&mut pts, &DAffine3::IDENTITY, p);
    }
    for w in &machine.wheels {
        let tire = machine.tire_of(w.id);
        let (r, hw) = (tire.radius_m() as f32, 0.5 * outer_width_m(tire));
        let c = w.contact_in_truck.as_vec2();
        for (dx, dy, z) in [
            (-r, -hw, 0.0),
            (r, hw, 2.0 * r),
            (-r, hw, 2.0 * r),
            (r, -hw, 0.0),
        ] {
            pts.push(Vec3::new(c.x + dx, c.y + dy, z));
        }
    }
    let l = machine.boom.limits;
    let ends = |r: [f64; 2]| [r[0], 0.0f64.clamp(r[0], r[1]), r[1]];
    for k in 0..16 {
        let theta1 = l.theta1_rad[0] + (l.theta1_rad[1] - l.theta1_rad[0]) * k as f64 / 15.0;
        for theta2 in ends(l.theta2_rad) {
            for theta3 in ends(l.theta3_rad) {
                for theta4 in ends(l.theta4_rad) {
                    let pose = crate::physics::Pose {
                        theta1_rad: theta1,
                        theta2_rad: theta2,
                        theta3_rad: theta3,
                        theta4_rad: theta4,
                        ext_m: l.ext_m[1],
                    };
                    let posed = crate::physics::kinematics::forward(&machine.boom, &pose);
                    for (link, t) in machine.boom.links.iter().zip(&posed.truck_from_link) {
                        corners(&mut pts, t, &link.solid);
                    }
                }
            }
        }
    }
    let mut out: Vec<FramePoint> = pts
        .iter()
        .map(|&at_m| FramePoint {
            at_m,
            travel_m: 0.0,
        })
        .collect();
    if travel_total_m > 0.0 {
        out.extend(pts.iter().map(|&p| FramePoint {
            at_m: p + Vec3::X * travel_total_m,
            travel_m: travel_total_m,
        }));
    }
    out
}

/// What the chase camera looks at: the truck's framing centre, a little up, placed by the step.
fn chase_target(framing: &Framing, step: &DriveStep<'_>) -> Vec3 {
    let up = Vec3::Z * 0.25 * framing.radius_m;
    world_from_step(step).transform_point3(framing.centre) + up
}

/// [`chase_target`] of a simulated instant: the framing centre carried by the chassis.
fn simulated_chase_target(framing: &Framing, sample: &MotionSample) -> Vec3 {
    let up = Vec3::Z * 0.25 * framing.radius_m;
    SceneBuilder::simulated_ground_from_truck(sample).transform_point3(framing.centre) + up
}

/// Width of the position's outer tire edges (m): a dual pair is two tires and a gap.
pub fn outer_width_m(tire: &crate::physics::Tire) -> f32 {
    let sw = tire.single_section_width_m as f32;
    if tire.dual {
        2.0 * sw + DUAL_GAP_M
    } else {
        sw
    }
}

/// A part or link as `shape` ([`super::truck`]); [`PartLook::Box`] is the mass model's box
/// (or cylinder).
fn add_solid(mesh: &mut Mesh, world_from_local: Affine3A, s: &Solid, shape: PartLook) {
    let (min, max) = (v3(s.box_min), v3(s.box_max));
    match (shape, s.shape) {
        (PartLook::Box, ShapeKind::Box) => {
            mesh.add_box(world_from_local, min, max, s.color_rgb, Material::Lit)
        }
        (PartLook::Box, ShapeKind::Cylinder) => {
            mesh.add_cylinder_in_box(world_from_local, min, max, s.color_rgb, Material::Lit, 24)
        }
        _ => super::truck::add_shape(mesh, shape, world_from_local, s, ShapeContext::default()),
    }
}

/// At most this many of the solids' vertices bound the truck on screen.
const TRUCK_POINTS: usize = 768;

/// A sample of the solid meshes' vertices (every k-th, at most [`TRUCK_POINTS`]) and their
/// six extreme vertices along x, y and z: their projection bounds the truck and the boom.
fn truck_points(meshes: &[Mesh]) -> Vec<Vec3> {
    let v: Vec<Vec3> = super::solid_points(meshes).collect();
    if v.is_empty() {
        return v;
    }
    let step = v.len().div_ceil(TRUCK_POINTS).max(1);
    let mut out: Vec<Vec3> = v.iter().step_by(step).copied().collect();
    for axis in 0..3 {
        let key = |p: &&Vec3| p[axis];
        let lo = v.iter().min_by(|a, b| key(a).total_cmp(&key(b)));
        let hi = v.iter().max_by(|a, b| key(a).total_cmp(&key(b)));
        out.extend(lo.into_iter().chain(hi).copied());
    }
    out
}

/// The key parts' vertices of `solid` (after placement), each once.
fn key_parts(solid: &Mesh, ranges: &[(&'static str, std::ops::Range<usize>)]) -> Vec<KeyPart> {
    ranges
        .iter()
        .filter_map(|(name, r)| {
            let mut at: Vec<[u32; 3]> = solid
                .vertices
                .get(r.clone())?
                .iter()
                .map(|v| v.position.map(f32::to_bits))
                .collect();
            at.sort_unstable();
            at.dedup();
            (!at.is_empty()).then(|| KeyPart {
                name,
                points_world: at
                    .iter()
                    .map(|p| Vec3::from(p.map(f32::from_bits)))
                    .collect(),
            })
        })
        .collect()
}

/// The true horizon as a thin ring around the eye at its height, far off: its projection is the
/// level line a tilted ground is read against. Ground layer, unlit: hidden where the ground
/// (uphill) or the truck is nearer, drawn over the far haze elsewhere.
fn horizon_ring(camera: &Camera) -> Mesh {
    let mut m = Mesh::new(Layer::Ground);
    let r = (0.8 * camera.far_m).min(1200.0);
    // About a sixth of a degree thick: two pixels at 720p and the default field of view.
    let half = r * 0.0015;
    let rgb = lin(HORIZON_SRGB);
    let n = 96;
    for k in 0..n {
        let a0 = k as f32 / n as f32 * std::f32::consts::TAU;
        let a1 = (k + 1) as f32 / n as f32 * std::f32::consts::TAU;
        let p = |a: f32, dz: f32| camera.eye + Vec3::new(a.cos() * r, a.sin() * r, dz);
        m.quad(
            [p(a0, -half), p(a1, -half), p(a1, half), p(a0, half)],
            Vec3::Z,
            rgb,
            super::mesh::Material::Unlit,
        );
    }
    m
}

/// The soil patches ([`patch_rects`]), those holding a wheel of `detail` (the close-up's)
/// with the close-up's grid: finer along the track and across it beside each of its tires
/// ([`Patch::banded`]); the rest with the grid the main view needs (finer would only cost:
/// the default iso camera's pixel is about 2.5 cm of ground there).
fn build_patches(machine: &Machine, settings: &SceneSettings, detail: &[WheelId]) -> Vec<Patch> {
    let creeping = settings.creep_speed_m_per_s > 0.0;
    let travel_total =
        (settings.creep_speed_m_per_s.max(0.0) * settings.duration_s.max(0.0)) as f32;
    patch_rects(machine, creeping, travel_total)
        .into_iter()
        .map(|(rect, focus)| {
            let inside = |w: WheelId| {
                let c = machine.wheels[w.index()].contact_in_truck.as_vec2();
                (c.x > rect.x0 - 1e-3 && c.x < rect.x1 + travel_total + 1e-3)
                    && (c.y > rect.y0 && c.y < rect.y1)
            };
            let bands: Vec<(f32, f32)> = detail
                .iter()
                .filter(|&&w| inside(w))
                .flat_map(|&w| {
                    let c = machine.wheels[w.index()].contact_in_truck.as_vec2();
                    super::soil::relief_bands(c.y, outer_width_m(machine.tire_of(w)))
                })
                .collect();
            let p = if bands.is_empty() {
                Patch::new(rect, focus)
            } else {
                Patch::banded(rect, focus, &bands)
            };
            if settings.look.ground.rim {
                p
            } else {
                p.without_rim()
            }
        })
        .collect()
}

/// The soil patches and the focus of each (where its grid is fine): per wheel when standing,
/// per side along the whole track when creeping. Each reaches well past the rut's rim (1 m
/// beyond the tire ahead and behind, 0.9 m beside it) so that the ground around stays flat.
fn patch_rects(machine: &Machine, creeping: bool, travel_m: f32) -> Vec<(Rect, Rect)> {
    let rect_of = |ids: &[WheelId], extra_x: f32| {
        let empty = Rect {
            x0: f32::INFINITY,
            y0: f32::INFINITY,
            x1: f32::NEG_INFINITY,
            y1: f32::NEG_INFINITY,
        };
        let (mut r, mut f) = (empty, empty);
        for &id in ids {
            let c = machine.wheels[id.index()].contact_in_truck.as_vec2();
            let tire = machine.tire_of(id);
            let d = tire.diameter_m as f32;
            let hw = 0.5 * outer_width_m(tire);
            r.x0 = r.x0.min(c.x - 0.5 * d - 1.0);
            r.x1 = r.x1.max(c.x + 0.5 * d + 1.0 + extra_x);
            r.y0 = r.y0.min(c.y - hw - 0.9);
            r.y1 = r.y1.max(c.y + hw + 0.9);
            // The contact, its rim and the near part of the stain.
            f.x0 = f.x0.min(c.x - 0.25 * d - 0.35);
            f.x1 = f.x1.max(c.x + 0.25 * d + 0.35 + extra_x);
            f.y0 = f.y0.min(c.y - hw - 0.3);
            f.y1 = f.y1.max(c.y + hw + 0.3);
        }
        (r, f)
    };
    let mut rects: Vec<(Rect, Rect)> = if creeping {
        vec![
            rect_of(&[WheelId::FrontLeft, WheelId::RearLeft], travel_m),
            rect_of(&[WheelId::FrontRight, WheelId::RearRight], travel_m),
        ]
    } else {
        WheelId::ALL.iter().map(|&w| rect_of(&[w], 0.0)).collect()
    };
    // Neighbours that overlap share the overlap: each ends at its middle, across the axis
    // along which their centres lie farther apart.
    for a in 0..rects.len() {
        for b in a + 1..rects.len() {
            let (ra, rb) = (rects[a].0, rects[b].0);
            if !(ra.x0 < rb.x1 && rb.x0 < ra.x1 && ra.y0 < rb.y1 && rb.y0 < ra.y1) {
                continue;
            }
            let dx = 0.5 * ((rb.x0 + rb.x1) - (ra.x0 + ra.x1));
            let dy = 0.5 * ((rb.y0 + rb.y1) - (ra.y0 + ra.y1));
            // `lo` is the one at the smaller coordinate along that axis.
            let along_x = dx.abs() >= dy.abs();
            let (lo, hi) = if (along_x && dx < 0.0) || (!along_x && dy < 0.0) {
                (b, a)
            } else {
                (a, b)
            };
            if along_x {
                let m = 0.5 * (rects[hi].0.x0 + rects[lo].0.x1);
                rects[lo].0.x1 = m;
                rects[hi].0.x0 = m;
            } else {
                let m = 0.5 * (rects[hi].0.y0 + rects[lo].0.y1);
                rects[lo].0.y1 = m;
                rects[hi].0.y0 = m;
            }
        }
    }
    for (r, f) in &mut rects {
        f.x0 = f.x0.clamp(r.x0, r.x1);
        f.x1 = f.x1.clamp(r.x0, r.x1);
        f.y0 = f.y0.clamp(r.y0, r.y1);
        f.y1 = f.y1.clamp(r.y0, r.y1);
    }
    rects
}

/// Least-squares plane z = a + b x + c y through the points; fewer than three give a level
/// plane at their mean.
fn fit_plane(pts: &[(f32, f32, f32)]) -> (f32, f32, f32) {
    let n = pts.len() as f64;
    if pts.is_empty() {
        return (0.0, 0.0, 0.0);
    }
    let mean = |f: &dyn Fn(&(f32, f32, f32)) -> f64| pts.iter().map(f).sum::<f64>() / n;
    let (mx, my, mz) = (
        mean(&|p| p.0 as f64),
        mean(&|p| p.1 as f64),
        mean(&|p| p.2 as f64),
    );
    if pts.len() < 3 {
        return (mz as f32, 0.0, 0.0);
    }
    let (mut sxx, mut sxy, mut syy, mut sxz, mut syz) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for p in pts {
        let (x, y, z) = (p.0 as f64 - mx, p.1 as f64 - my, p.2 as f64 - mz);
        sxx += x * x;
        sxy += x * y;
        syy += y * y;
        sxz += x * z;
        syz += y * z;
    }
    let det = sxx * syy - sxy * sxy;
    if det.abs() < 1e-12 {
        return (mz as f32, 0.0, 0.0);
    }
    let b = (sxz * syy - syz * sxy) / det;
    let c = (syz * sxx - sxz * sxy) / det;
    ((mz - b * mx - c * my) as f32, b as f32, c as f32)
}

/// Appends a user mesh `src` (read by [`crate::mesh_io`], in its owner's frame) to `dst`,
/// placed by `world_from_local` (normals turned with it; a mirroring transform flips the
/// winding so that faces stay outward), lit.
fn append_placed(dst: &mut Mesh, src: &TriangleMesh, world_from_local: Affine3A) {
    let m = Mat4::from(world_from_local);
    let normal_m = m.inverse().transpose();
    let mirrored = m.determinant() < 0.0;
    let base = dst.vertices.len() as u32;
    for v in &src.vertices {
        dst.push_vertex(
            m.transform_point3(Vec3::from(v.position)),
            normal_m
                .transform_vector3(Vec3::from(v.normal))
                .normalize_or(Vec3::Z),
            v.rgb,
            Material::Lit,
        );
    }
    for t in src.indices.chunks_exact(3) {
        let t = if mirrored {
            [t[0], t[2], t[1]]
        } else {
            [t[0], t[1], t[2]]
        };
        dst.indices.extend(t.map(|i| base + i));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scene settings of a scenario's `[render]` (colour range 0 to 4 kN, no creep).
    fn scenario_settings(sc: &crate::scenario::Scenario) -> SceneSettings {
        let spec = &sc.render;
        SceneSettings {
            color: ColorScale::new(spec.color_by(), spec.colormap(), 0.0, 4000.0),
            camera: *spec.camera(),
            creep_speed_m_per_s: 0.0,
            duration_s: 1.0,
            margin_threshold_m: 0.15,
            look: super::super::Look::from_render(spec),
        }
    }

    /// A simulated frame is drawn from the simulation alone: moving every body, wheel contact
    /// and the centre of mass of the instant by the same offset moves every solid vertex by it
    /// (nothing comes from the static placement or the forward kinematics), and a simulated
    /// rollover has no tipping ghost.
    #[test]
    fn a_simulated_frame_is_drawn_where_the_simulation_puts_the_machine() {
        use crate::physics::dynamics::time_domain;
        let sc = crate::scenario::load(
            "side-slope-rollover",
            &["dynamics.mode=time-domain".to_string()],
        )
        .unwrap();
        let settings = time_domain::TimeDomainSettings {
            settle_s: 0.02,
            ..sc.time_domain
        };
        let state_at = |t: f64| sc.animation.state_at(t);
        let sim =
            time_domain::simulate(&sc.machine, &state_at, 0.0, &settings, &mut |_| {}).unwrap();
        let a = sim.samples[0].clone();
        let mut r = time_domain::pose_result(&sc.machine, &sim, &a).unwrap();
        r.rollover = true;
        r.stability.rollover = true;
        r.stability.margin_m = -0.5;
        let shift = DVec3::new(10.0, -3.0, 0.0);
        let mut b = a.clone();
        b.chassis_origin_m += shift;
        b.centre_of_mass_m += shift;
        for (o, _) in &mut b.link_poses {
            *o += shift;
        }
        for w in &mut b.wheels {
            w.contact_point_m += shift;
        }
        let builder = SceneBuilder::new(&sc.machine, scenario_settings(&sc));
        let solid = |s: &MotionSample| -> Vec<Vec3> {
            let scene = builder.scene_simulated(0.0, &r, s);
            assert!(scene.meshes.iter().all(|m| m.layer != Layer::Ghost));
            scene
                .meshes
                .iter()
                .filter(|m| m.layer == Layer::Solid)
                .flat_map(|m| m.vertices.iter().map(|v| Vec3::from(v.position)))
                .collect()
        };
        let (pa, pb) = (solid(&a), solid(&b));
        assert!(pa.len() > 1000 && pa.len() == pb.len());
        let moved = world_from_ground(&sc.machine.ground).as_mat3() * shift.as_vec3();
        for (p, q) in pa.iter().zip(&pb) {
            assert!((*q - *p - moved).length() < 2e-3, "{p} -> {q}");
        }
        // The links alone moved up by 1 m: their vertices follow, the rest stays.
        let mut c = a.clone();
        for (o, _) in &mut c.link_poses {
            o.z += 1.0;
        }
        let up = world_from_ground(&sc.machine.ground).as_mat3() * Vec3::Z;
        let pc = solid(&c);
        let mut links_moved = 0;
        for (p, q) in pa.iter().zip(&pc) {
            let d = *q - *p;
            if d.length() > 1e-3 {
                assert!((d - up).length() < 2e-3, "{p} -> {q}");
                links_moved += 1;
            }
        }
        assert!(
            links_moved > 100 && links_moved < pa.len() / 2,
            "{links_moved}"
        );
        // The same record drawn the static way would have its ghost.
        let mut stat = r.clone();
        stat.dynamics = DynamicsMode::Static;
        let ghosted = builder.scene(0.0, &stat);
        assert!(ghosted.meshes.iter().any(|m| m.layer == Layer::Ghost));
    }

    #[test]
    fn placed_meshes_move_and_keep_their_faces_outward() {
        use crate::mesh_io::MeshVertex;
        let src = TriangleMesh {
            vertices: [Vec3::ZERO, Vec3::X, Vec3::Y]
                .map(|p| MeshVertex {
                    position: p.to_array(),
                    normal: [0.0, 0.0, 1.0],
                    rgb: [1.0; 3],
                })
                .to_vec(),
            indices: vec![0, 1, 2],
        };
        let mut dst = Mesh::new(Layer::Solid);
        append_placed(&mut dst, &src, Affine3A::from_translation(Vec3::Z));
        append_placed(
            &mut dst,
            &src,
            Affine3A::from_scale(Vec3::new(1.0, 1.0, -1.0)),
        );
        assert_eq!(dst.vertices[0].position, [0.0, 0.0, 1.0]);
        assert_eq!(dst.vertices[0].color, [1.0, 1.0, 1.0, Material::Lit.code()]);
        assert_eq!(&dst.indices[..3], &[0, 1, 2]);
        // Mirrored in z: the normal points down and the winding is flipped to match.
        assert_eq!(dst.vertices[3].normal, [0.0, 0.0, -1.0]);
        assert_eq!(&dst.indices[3..], &[3, 5, 4]);
    }

    fn event(kind: EventKind, message: &str) -> Event {
        Event {
            frame: 3,
            time_s: 0.1,
            kind,
            model: crate::physics::dynamics::DynamicsMode::Static,
            wheel: None,
            stability_margin_m: -0.01,
            message: message.into(),
            hypothetical: false,
        }
    }

    /// The scene tilts the ground as the physics does: world "down" seen from the truck frame is
    /// MODEL.md section 2's g = (-sin Theta, sin Phi cos Theta, -cos Phi cos Theta).
    #[test]
    fn the_scene_slope_is_the_physics_slope() {
        for (phi_deg, theta_deg) in [
            (0.0, 0.0),
            (10.0, 0.0),
            (0.0, 15.0),
            (-8.0, 12.0),
            (20.0, -25.0),
        ] {
            let ground = crate::physics::model::Ground {
                side_tilt_rad: f64::to_radians(phi_deg),
                inclination_rad: f64::to_radians(theta_deg),
            };
            let (phi, theta) = (ground.side_tilt_rad, ground.inclination_rad);
            let model = DVec3::new(
                -theta.sin(),
                phi.sin() * theta.cos(),
                -phi.cos() * theta.cos(),
            );
            let scene = world_from_ground(&ground).transpose() * DVec3::NEG_Z;
            let physics = crate::physics::mass::gravity_dir_in_truck(&ground);
            assert!(
                (scene - model).length() < 1e-12,
                "{phi_deg} {theta_deg}: {scene}"
            );
            assert!(
                (physics - model).length() < 1e-12,
                "{phi_deg} {theta_deg}: {physics}"
            );
        }
    }

    /// The rut each wheel presses holds the tire drawn in it: as wide as the drawn tire (or
    /// pair; the contact's width, eq. 4, is the flattened crown's, narrower), as long as the
    /// contact, and reaching the ground ahead and behind where the drawn tire's round cuts it.
    #[test]
    fn the_rut_holds_the_drawn_tire() {
        let sc = crate::scenario::load("paper-fig4", &[]).unwrap();
        let res = crate::physics::solve_pose(&sc.machine, &sc.animation.pose_at(0.0)).unwrap();
        let b = SceneBuilder::new(&sc.machine, scenario_settings(&sc));
        for w in &res.wheels {
            let tire = sc.machine.tire_of(w.id);
            let s = w.tire.sinkage_m as f32;
            let imp = b.imprint(w, s);
            assert!(imp.width_m >= outer_width_m(tire), "{:?}", w.id);
            assert!(imp.width_m > w.tire.contact_width_m as f32, "{:?}", w.id);
            assert_eq!(imp.length_m, w.tire.contact_length_m as f32);
            // The drawn tire's bottom, at -s over the contact's flat, is on the ground at the
            // rut's end: centre at r - s - delta above the ground.
            let r = tire.radius_m() as f32;
            let zc = r - s - w.tire.deflection_m as f32;
            let x_end = 0.5 * imp.length_m + imp.ramp_x_m;
            assert!((zc * zc + x_end * x_end - r * r).abs() < 1e-4, "{:?}", w.id);
        }
    }

    /// Only the close-up's wheel gets the close-up's grid: `render.inset` naming a wheel gives
    /// its patch the fine grid and the others the main view's; `off` gives none; `auto` gives
    /// every patch the fine grid until framed, then only the run's deepest wheel's.
    #[test]
    fn only_the_close_ups_wheel_gets_the_fine_grid() {
        use super::super::inset::InsetChoice;
        let sc = crate::scenario::load("paper-fig4", &[]).unwrap();
        let settings = |inset| {
            let mut s = scenario_settings(&sc);
            s.look.ground.inset = inset;
            s
        };
        let counts = |b: &SceneBuilder| -> Vec<usize> {
            b.patches.iter().map(|p| p.vertex_count()).collect()
        };
        let patch_of = |b: &SceneBuilder, w: WheelId| {
            let c = sc.machine.wheels[w.index()].contact_in_truck.as_vec2();
            b.patches
                .iter()
                .position(|p| {
                    c.x > p.rect.x0 && c.x < p.rect.x1 && c.y > p.rect.y0 && c.y < p.rect.y1
                })
                .unwrap()
        };
        let off = counts(&SceneBuilder::new(&sc.machine, settings(InsetChoice::Off)));
        let one = SceneBuilder::new(&sc.machine, settings(InsetChoice::Wheel(WheelId::RearLeft)));
        let k = patch_of(&one, WheelId::RearLeft);
        for (i, (&n, &n0)) in counts(&one).iter().zip(&off).enumerate() {
            if i == k {
                assert!(n >= 2 * n0, "the close-up's patch: {n} against {n0}");
            } else {
                assert_eq!(n, n0, "patch {i}");
            }
        }
        let auto = SceneBuilder::new(&sc.machine, settings(InsetChoice::Auto));
        assert!(counts(&auto).iter().zip(&off).all(|(n, n0)| *n >= 2 * n0));
        let samples: Vec<(f64, PoseResult)> = [0.0, 2.0, 4.0]
            .iter()
            .map(|&t| {
                (
                    t,
                    crate::physics::solve_pose(&sc.machine, &sc.animation.pose_at(t)).unwrap(),
                )
            })
            .collect();
        let pick = super::super::inset::deepest(samples.iter().map(|s| &s.1)).unwrap();
        let framed = auto.framed_on(&samples, 16.0 / 9.0);
        let k = patch_of(&framed, pick);
        for (i, (&n, &n0)) in counts(&framed).iter().zip(&off).enumerate() {
            assert_eq!(n > n0, i == k, "patch {i}: {n} against {n0}");
        }
    }

    #[test]
    fn the_panel_caps_huge_ratios_and_keeps_the_rest() {
        assert_eq!(ratio_text(None), "-");
        assert_eq!(ratio_text(Some(1.214)), "1.21");
        assert_eq!(ratio_text(Some(100.0)), "100.00");
        assert_eq!(ratio_text(Some(5.4e16)), "> 100");
    }

    #[test]
    fn hypothetical_hazards_get_a_grey_banner_that_says_so() {
        let mut lift = event(
            EventKind::LiftOff,
            "hypothetical, had the truck not tipped: rear_right wheel lifts off",
        );
        lift.hypothetical = true;
        let b = event_banner(std::slice::from_ref(&lift)).unwrap();
        assert_eq!(b.rgb, BANNER_HYPOTHETICAL_SRGB);
        assert!(b.text.starts_with("hypothetical"), "{}", b.text);
    }

    #[test]
    fn banner_is_red_for_a_rollover_amber_for_other_hazards_and_absent_otherwise() {
        let lift = event(EventKind::LiftOff, "rear_right wheel lifts off");
        let roll = event(EventKind::Rollover, "ROLLOVER over the left side edge");
        let back = event(EventKind::TouchDown, "rear_right wheel back on the ground");
        let b = event_banner(std::slice::from_ref(&lift)).unwrap();
        assert_eq!(b.rgb, BANNER_HAZARD_SRGB);
        assert_eq!(b.text, "rear_right wheel lifts off");
        let b = event_banner(&[lift, roll, back.clone()]).unwrap();
        assert_eq!(b.rgb, BANNER_ROLLOVER_SRGB);
        assert!(b.text.contains("ROLLOVER") && b.text.contains("lifts off"));
        assert!(!b.text.contains("back on the ground"));
        assert!(event_banner(&[back]).is_none());
        assert!(event_banner(&[]).is_none());
    }

    /// Quasi-static mode: the static model's hazard shows beside the dynamic ones unless the
    /// dynamic model says the same at this frame.
    #[test]
    fn the_banner_leaves_out_the_static_models_echo_of_a_dynamic_event() {
        let mut dynamic = event(
            EventKind::LiftOff,
            "dynamic model: rear_right wheel lifts off",
        );
        dynamic.model = crate::physics::dynamics::DynamicsMode::QuasiStatic;
        dynamic.wheel = Some("rear_right");
        let mut echo = event(
            EventKind::LiftOff,
            "static model: rear_right wheel lifts off",
        );
        echo.wheel = Some("rear_right");
        let low = event(
            EventKind::MarginLow,
            "static model: stability margin 0.100 m below 0.150 m (left side edge)",
        );
        let b = event_banner(&[dynamic.clone(), echo.clone()]).unwrap();
        assert_eq!(b.text, "dynamic model: rear_right wheel lifts off");
        let b = event_banner(&[dynamic, echo.clone(), low]).unwrap();
        assert!(
            b.text.ends_with(
                "|   static model: stability margin 0.100 m below 0.150 m (left side edge)"
            ),
            "{}",
            b.text
        );
        // Alone, the static model's event is shown.
        let b = event_banner(&[echo]).unwrap();
        assert_eq!(b.text, "static model: rear_right wheel lifts off");
    }

    #[test]
    fn plane_fit_recovers_a_known_plane() {
        let plane = |x: f32, y: f32| 0.1 + 0.02 * x - 0.03 * y;
        let pts: Vec<_> = [(0.0, 1.0), (0.0, -1.0), (4.0, 1.0), (4.0, -1.0)]
            .iter()
            .map(|&(x, y)| (x, y, plane(x, y)))
            .collect();
        let (a, b, c) = fit_plane(&pts);
        assert!((a - 0.1).abs() < 1e-5 && (b - 0.02).abs() < 1e-5 && (c + 0.03).abs() < 1e-5);
    }
}
