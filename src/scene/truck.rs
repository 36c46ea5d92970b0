//! The truck's and the boom's drawn shapes: procedural cab, body, wheels, turntable, boom
//! sections and bucket built over the mass model's boxes, from the same scenario numbers. The
//! mass model is unchanged; these shapes are drawn only.
//!
//! Each shape is made of the box's own numbers (its corners and its colour) and stays inside
//! the box, but for a few details stated by [`margin_m`] (mirrors, bumpers, the crew figure's
//! head over the bucket's rim). Which shape a part or link gets: its `look` key, else its name
//! (`look_by_name`), else a plain box. `render.truck = "boxes"` draws every part as its box.

use glam::{Affine3A, Vec2, Vec3};

use super::mesh::{Material, Mesh};
use crate::physics::{ShapeKind, Solid};
use crate::scenario::settings::{RenderSettings, TruckDrawing};
pub use crate::scenario::spec::PartLook;

/// How the truck and the boom are drawn.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TruckLook {
    /// `render.truck`.
    pub drawing: TruckDrawing,
    /// Per part and per link, by index: the `look` key, where the scenario names one.
    part_looks: Vec<Option<PartLook>>,
    link_looks: Vec<Option<PartLook>>,
}

impl TruckLook {
    /// The truck look of `[render]`.
    pub fn from_render(render: &RenderSettings) -> Self {
        Self::new(render.truck())
    }

    /// Drawn as `drawing`, every shape chosen by its part's or link's name.
    pub fn new(drawing: TruckDrawing) -> Self {
        Self {
            drawing,
            ..Self::default()
        }
    }

    /// The same look with the scenario's explicit `look` keys (by part and link index).
    pub(crate) fn with_looks(
        self,
        parts: Vec<Option<PartLook>>,
        links: Vec<Option<PartLook>>,
    ) -> Self {
        Self {
            part_looks: parts,
            link_looks: links,
            ..self
        }
    }

    /// The shape part `i` is drawn with.
    pub(crate) fn part_shape(&self, i: usize, solid: &Solid) -> PartLook {
        self.shape(self.part_looks.get(i).copied().flatten(), solid)
    }

    /// The shape link `i` is drawn with.
    pub(crate) fn link_shape(&self, i: usize, solid: &Solid) -> PartLook {
        self.shape(self.link_looks.get(i).copied().flatten(), solid)
    }

    fn shape(&self, explicit: Option<PartLook>, solid: &Solid) -> PartLook {
        match self.drawing {
            TruckDrawing::Boxes => PartLook::Box,
            TruckDrawing::Shaped => explicit.unwrap_or_else(|| look_by_name(&solid.name)),
        }
    }

    /// Whether the shapes (and the shaped tires) are drawn.
    pub fn shaped(&self) -> bool {
        self.drawing == TruckDrawing::Shaped
    }
}

/// The shape a part or link of this name gets without a `look` key: the names of the presets
/// (`frame`, `engine_and_hood`, `cab`, `utility_body`, `pedestal`, `turntable`, `riser`,
/// `lower_boom`, `upper_boom`, `bucket`) and a few plain synonyms; any other name is a box.
pub(crate) fn look_by_name(name: &str) -> PartLook {
    match name {
        "frame" | "chassis" => PartLook::Frame,
        "engine_and_hood" | "hood" => PartLook::Hood,
        "cab" => PartLook::Cab,
        "utility_body" | "body" | "service_body" => PartLook::UtilityBody,
        "pedestal" => PartLook::Pedestal,
        "turntable" => PartLook::Turntable,
        "riser" => PartLook::Riser,
        "lower_boom" | "boom_base" => PartLook::BoomBase,
        "upper_boom" | "boom_fly" | "fly" => PartLook::BoomFly,
        "bucket" | "platform" => PartLook::Bucket,
        _ => PartLook::Box,
    }
}

/// How far (m) a shape may reach outside its box, in any direction: mirrors (cab), bumpers
/// (hood, body), the crew figure's head and hard hat above the bucket's box; 0 for the rest.
pub fn margin_m(look: PartLook) -> f32 {
    match look {
        PartLook::Cab | PartLook::Hood => 0.15,
        PartLook::UtilityBody => 0.15,
        PartLook::Bucket => 0.8,
        _ => 0.0,
    }
}

/// Dark glass: visibly darker than any paint (linear RGB, lit).
pub const GLASS_RGB: [f32; 3] = [0.018, 0.024, 0.03];
const TRIM_RGB: [f32; 3] = [0.05, 0.05, 0.055];
const CHROME_RGB: [f32; 3] = [0.55, 0.56, 0.58];
const HEADLIGHT_RGB: [f32; 3] = [1.0, 0.97, 0.85];
const TAIL_LIGHT_RGB: [f32; 3] = [0.85, 0.04, 0.03];
const STEEL_RGB: [f32; 3] = [0.22, 0.23, 0.25];
const VEST_RGB: [f32; 3] = [0.70, 0.95, 0.08];
const SKIN_RGB: [f32; 3] = [0.72, 0.50, 0.36];
const HARD_HAT_RGB: [f32; 3] = [0.95, 0.95, 0.92];
const TROUSERS_RGB: [f32; 3] = [0.08, 0.10, 0.20];

/// What a shape needs to know beyond its own box.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct ShapeContext {
    /// For a fly section: the half extents (y, z) of the base section it slides out of, so
    /// that it is drawn visibly narrower (at most [`FLY_FRACTION`] of them).
    pub base_half_yz_m: Option<Vec2>,
}

/// A fly section's drawn cross-section at most this fraction of its base section's.
pub(crate) const FLY_FRACTION: f32 = 0.75;

/// Draws `solid` with shape `look`, placed by `world_from_local` (the part's or link's frame).
pub(crate) fn add_shape(
    mesh: &mut Mesh,
    look: PartLook,
    world_from_local: Affine3A,
    solid: &Solid,
    ctx: ShapeContext,
) {
    let b = Bounds {
        min: solid.box_min.as_vec3(),
        max: solid.box_max.as_vec3(),
    };
    let mut p = Painter {
        mesh,
        at: world_from_local,
    };
    let paint = solid.color_rgb;
    match look {
        PartLook::Cab => cab(&mut p, b, paint),
        PartLook::Hood => hood(&mut p, b, paint),
        PartLook::UtilityBody => utility_body(&mut p, b, paint),
        PartLook::Frame => frame(&mut p, b, paint),
        PartLook::Pedestal => pedestal(&mut p, b, paint),
        PartLook::Turntable => turntable(&mut p, b, paint),
        PartLook::Riser => riser(&mut p, b, paint),
        PartLook::BoomBase => boom_base(&mut p, b, paint),
        PartLook::BoomFly => boom_fly(&mut p, b, paint, ctx.base_half_yz_m),
        PartLook::Bucket => bucket(&mut p, b, paint),
        PartLook::Box => match solid.shape {
            ShapeKind::Box => p.cuboid(b.min, b.max, paint),
            ShapeKind::Cylinder => p.cylinder(b.min, b.max, Axis::Z, paint, 24),
        },
    }
}

/// A mudguard over a wheel: an arc of radius `radius_m` (the tire's, plus clearance) about the
/// axle through `axle_in_truck` (along the truck's y), `width_m` wide, placed by
/// `world_from_truck`; it rides with the body.
pub(crate) fn add_fender(
    mesh: &mut Mesh,
    world_from_truck: Affine3A,
    axle_in_truck: Vec3,
    radius_m: f32,
    width_m: f32,
) {
    let steps = 10;
    let (a0, a1) = (-1.25f32, 1.25f32);
    let hw = 0.5 * width_m;
    let lip = 0.05;
    for k in 0..steps {
        let (t0, t1) = (k as f32 / steps as f32, (k + 1) as f32 / steps as f32);
        let (p0, p1) = (a0 + (a1 - a0) * t0, a0 + (a1 - a0) * t1);
        let dir = |a: f32| Vec3::new(a.sin(), 0.0, a.cos());
        let at = |a: f32, y: f32, r: f32| {
            world_from_truck.transform_point3(axle_in_truck + dir(a) * r + Vec3::Y * y)
        };
        let n = |a: f32| {
            world_from_truck
                .transform_vector3(dir(a))
                .normalize_or_zero()
        };
        // The arc's top surface, then its two lips hanging over the tire's sides.
        let i = mesh.push_vertex(at(p0, -hw, radius_m), n(p0), TRIM_RGB, Material::Lit);
        mesh.push_vertex(at(p1, -hw, radius_m), n(p1), TRIM_RGB, Material::Lit);
        mesh.push_vertex(at(p1, hw, radius_m), n(p1), TRIM_RGB, Material::Lit);
        mesh.push_vertex(at(p0, hw, radius_m), n(p0), TRIM_RGB, Material::Lit);
        mesh.indices
            .extend_from_slice(&[i, i + 1, i + 2, i, i + 2, i + 3]);
        for side in [-1.0f32, 1.0] {
            let y = side * hw;
            let ny = world_from_truck.transform_vector3(Vec3::Y * side);
            mesh.quad(
                [
                    at(p0, y, radius_m - lip),
                    at(p1, y, radius_m - lip),
                    at(p1, y, radius_m),
                    at(p0, y, radius_m),
                ],
                ny,
                TRIM_RGB,
                Material::Lit,
            );
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Bounds {
    min: Vec3,
    max: Vec3,
}

impl Bounds {
    fn size(&self) -> Vec3 {
        self.max - self.min
    }
    fn centre(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }
}

#[derive(Debug, Clone, Copy)]
enum Axis {
    Y,
    Z,
}

/// Draws in one local frame.
struct Painter<'m> {
    mesh: &'m mut Mesh,
    at: Affine3A,
}

impl Painter<'_> {
    fn cuboid(&mut self, min: Vec3, max: Vec3, rgb: [f32; 3]) {
        self.mesh.add_box(self.at, min, max, rgb, Material::Lit);
    }

    fn glow(&mut self, min: Vec3, max: Vec3, rgb: [f32; 3]) {
        self.mesh.add_box(self.at, min, max, rgb, Material::Unlit);
    }

    /// A cylinder (elliptical if the box is) filling `min..max`, its axis along `axis`.
    fn cylinder(&mut self, min: Vec3, max: Vec3, axis: Axis, rgb: [f32; 3], segments: u32) {
        // The cylinder's own frame has its axis along z: (u, v, w) = which local axes.
        let (frame, pick): (Affine3A, fn(Vec3) -> Vec3) = match axis {
            Axis::Z => (Affine3A::IDENTITY, |v| v),
            Axis::Y => (
                Affine3A::from_cols(
                    Vec3::Z.into(),
                    Vec3::X.into(),
                    Vec3::Y.into(),
                    Vec3::ZERO.into(),
                ),
                |v| Vec3::new(v.z, v.x, v.y),
            ),
        };
        self.mesh.add_cylinder_in_box(
            self.at * frame,
            pick(min),
            pick(max),
            rgb,
            Material::Lit,
            segments,
        );
    }

    /// A flat quad in the local frame, `n` its local normal.
    fn quad(&mut self, corners: [Vec3; 4], n: Vec3, rgb: [f32; 3]) {
        let c = corners.map(|p| self.at.transform_point3(p));
        let n = self.at.transform_vector3(n).normalize_or_zero();
        self.mesh.quad(c, n, rgb, Material::Lit);
    }

    /// A flat strip `width_m` wide from `a` to `b` on a face whose normal is `n` (a seam).
    fn strip(&mut self, a: Vec3, b: Vec3, width_m: f32, n: Vec3, rgb: [f32; 3]) {
        let side = n.cross(b - a).normalize_or_zero() * (0.5 * width_m);
        self.quad([a - side, b - side, b + side, a + side], n, rgb);
    }

    fn bar(&mut self, a: Vec3, b: Vec3, thickness_m: f32, rgb: [f32; 3]) {
        let (a, b) = (self.at.transform_point3(a), self.at.transform_point3(b));
        self.mesh.add_bar(a, b, thickness_m, rgb, Material::Lit);
    }

    /// A convex polygon in the local x-z plane (`profile`, in order) extruded from `y0` to
    /// `y1`, with flat caps.
    fn prism_y(&mut self, profile: &[Vec2], y0: f32, y1: f32, rgb: [f32; 3]) {
        let n = profile.len();
        let centroid = profile.iter().copied().sum::<Vec2>() / n as f32;
        let p3 = |q: Vec2, y: f32| Vec3::new(q.x, y, q.y);
        for k in 0..n {
            let (a, b) = (profile[k], profile[(k + 1) % n]);
            let d = b - a;
            let mut out = Vec2::new(d.y, -d.x).normalize_or_zero();
            if out.dot(0.5 * (a + b) - centroid) < 0.0 {
                out = -out;
            }
            self.quad(
                [p3(a, y0), p3(b, y0), p3(b, y1), p3(a, y1)],
                Vec3::new(out.x, 0.0, out.y),
                rgb,
            );
        }
        for (y, ny) in [(y0, -1.0f32), (y1, 1.0)] {
            let normal = self.at.transform_vector3(Vec3::Y * ny).normalize_or_zero();
            let first = self.mesh.vertices.len() as u32;
            for &q in profile {
                let v = self.at.transform_point3(p3(q, y));
                self.mesh.push_vertex(v, normal, rgb, Material::Lit);
            }
            for k in 1..n as u32 - 1 {
                self.mesh
                    .indices
                    .extend_from_slice(&[first, first + k, first + k + 1]);
            }
        }
    }
}

fn shade(rgb: [f32; 3], f: f32) -> [f32; 3] {
    rgb.map(|c| (c * f).clamp(0.0, 1.0))
}

/// Proud of a face by this much (m), so that a detail never fights the face for depth.
const PROUD_M: f32 = 0.006;

fn cab(p: &mut Painter<'_>, b: Bounds, paint: [f32; 3]) {
    let (lo, hi, s) = (b.min, b.max, b.size());
    let belt = lo.z + 0.5 * s.z;
    p.cuboid(lo, Vec3::new(hi.x, hi.y, belt), paint);
    // The greenhouse, a little narrower, its windshield raked back.
    let inset = 0.03 * s.y;
    let rake = 0.28 * s.x;
    let (gy0, gy1) = (lo.y + inset, hi.y - inset);
    let profile = [
        Vec2::new(lo.x, belt),
        Vec2::new(hi.x, belt),
        Vec2::new(hi.x - rake, hi.z),
        Vec2::new(lo.x, hi.z),
    ];
    p.prism_y(&profile, gy0, gy1, paint);
    let gh = hi.z - belt;
    // The windshield on the raked face.
    let slope = Vec2::new(-rake, gh).normalize();
    let out = Vec2::new(slope.y, -slope.x);
    let on_slope = |t: f32, y: f32| {
        let q = Vec2::new(hi.x, belt) + Vec2::new(-rake, gh) * t + out * PROUD_M;
        Vec3::new(q.x, y, q.y)
    };
    let (wy0, wy1) = (gy0 + 0.07, gy1 - 0.07);
    p.quad(
        [
            on_slope(0.1, wy0),
            on_slope(0.1, wy1),
            on_slope(0.9, wy1),
            on_slope(0.9, wy0),
        ],
        Vec3::new(out.x, 0.0, out.y),
        GLASS_RGB,
    );
    // Side windows: a door window and a rear quarter window each side, split by a pillar.
    let (z0, z1) = (belt + 0.06 * gh, hi.z - 0.1 * gh);
    let front_at = |z: f32| hi.x - rake * (z - belt) / gh - 0.07;
    let rear = lo.x + 0.1 * s.x;
    let split = lo.x + 0.42 * s.x;
    for (y, ny) in [(gy1 + PROUD_M, 1.0f32), (gy0 - PROUD_M, -1.0)] {
        for (xa0, xa1, xb0, xb1) in [
            (rear, split - 0.04, rear, split - 0.04),
            (split + 0.04, front_at(z0), split + 0.04, front_at(z1)),
        ] {
            p.quad(
                [
                    Vec3::new(xa0, y, z0),
                    Vec3::new(xa1, y, z0),
                    Vec3::new(xb1, y, z1),
                    Vec3::new(xb0, y, z1),
                ],
                Vec3::Y * ny,
                GLASS_RGB,
            );
        }
        // The door's seams on the lower half.
        let yl = if ny > 0.0 {
            hi.y + PROUD_M
        } else {
            lo.y - PROUD_M
        };
        for x in [split - 0.05, hi.x - 0.12 * s.x] {
            p.strip(
                Vec3::new(x, yl, lo.z + 0.06 * s.z),
                Vec3::new(x, yl, belt),
                0.014,
                Vec3::Y * ny,
                TRIM_RGB,
            );
        }
        // The handle, and a mirror on an arm ahead of the door window.
        let xh = split + 0.08;
        p.bar(
            Vec3::new(xh, yl, belt - 0.08),
            Vec3::new(xh + 0.14, yl, belt - 0.08),
            0.025,
            TRIM_RGB,
        );
        let xm = hi.x - 0.12 * s.x;
        let arm_out = ny * 0.12;
        let ye = if ny > 0.0 { hi.y } else { lo.y };
        p.bar(
            Vec3::new(xm, ye, belt + 0.05),
            Vec3::new(xm, ye + arm_out, belt + 0.05),
            0.025,
            TRIM_RGB,
        );
        let (ya, yb) = (ye + 0.7 * arm_out, ye + 1.1 * arm_out);
        p.cuboid(
            Vec3::new(xm - 0.03, ya.min(yb), belt + 0.02),
            Vec3::new(xm + 0.01, ya.max(yb), belt + 0.3f32.min(0.5 * gh)),
            TRIM_RGB,
        );
    }
    // The rear window.
    p.quad(
        [
            Vec3::new(lo.x - PROUD_M, gy0 + 0.22 * s.y, belt + 0.15 * gh),
            Vec3::new(lo.x - PROUD_M, gy1 - 0.22 * s.y, belt + 0.15 * gh),
            Vec3::new(lo.x - PROUD_M, gy1 - 0.22 * s.y, hi.z - 0.15 * gh),
            Vec3::new(lo.x - PROUD_M, gy0 + 0.22 * s.y, hi.z - 0.15 * gh),
        ],
        Vec3::NEG_X,
        GLASS_RGB,
    );
}

fn hood(p: &mut Painter<'_>, b: Bounds, paint: [f32; 3]) {
    let (lo, hi, s) = (b.min, b.max, b.size());
    let nose = hi.z - 0.12 * s.z;
    let profile = [
        Vec2::new(lo.x, lo.z),
        Vec2::new(hi.x, lo.z),
        Vec2::new(hi.x, nose),
        Vec2::new(hi.x - 0.15 * s.x, hi.z),
        Vec2::new(lo.x, hi.z),
    ];
    p.prism_y(&profile, lo.y, hi.y, paint);
    let c = b.centre();
    // Grille: dark, with chrome bars across it.
    let (gz0, gz1) = (lo.z + 0.25 * s.z, nose - 0.08 * s.z);
    let gw = 0.32 * s.y;
    p.cuboid(
        Vec3::new(hi.x - 0.01, c.y - gw, gz0),
        Vec3::new(hi.x + 0.012, c.y + gw, gz1),
        TRIM_RGB,
    );
    for k in 0..4 {
        let z = gz0 + (gz1 - gz0) * (k as f32 + 0.5) / 4.0;
        p.cuboid(
            Vec3::new(hi.x + 0.012, c.y - gw, z - 0.012),
            Vec3::new(hi.x + 0.022, c.y + gw, z + 0.012),
            CHROME_RGB,
        );
    }
    // Headlights either side of the grille.
    for side in [-1.0f32, 1.0] {
        let (ya, yb) = (c.y + side * (gw + 0.03), c.y + side * 0.46 * s.y);
        p.glow(
            Vec3::new(hi.x - 0.01, ya.min(yb), lo.z + 0.52 * s.z),
            Vec3::new(hi.x + 0.018, ya.max(yb), lo.z + 0.7 * s.z),
            HEADLIGHT_RGB,
        );
    }
    // The front bumper, proud of the nose and a little below it.
    p.cuboid(
        Vec3::new(hi.x - 0.04, lo.y - 0.02, lo.z - 0.08),
        Vec3::new(hi.x + 0.1, hi.y + 0.02, lo.z + 0.16 * s.z),
        CHROME_RGB,
    );
}

fn utility_body(p: &mut Painter<'_>, b: Bounds, paint: [f32; 3]) {
    let (lo, hi, s) = (b.min, b.max, b.size());
    p.cuboid(lo, hi, paint);
    // Compartment doors on both sides: seams around each, a handle on each.
    let n = ((s.x / 0.9).round() as usize).clamp(1, 8);
    let door = s.x / n as f32;
    let (z0, z1) = (lo.z + 0.1 * s.z, hi.z - 0.1 * s.z);
    for (y, ny) in [(hi.y + PROUD_M, 1.0f32), (lo.y - PROUD_M, -1.0)] {
        for k in 0..n {
            let x0 = lo.x + door * k as f32 + 0.03;
            let x1 = x0 + door - 0.06;
            let corners = [
                Vec3::new(x0, y, z0),
                Vec3::new(x1, y, z0),
                Vec3::new(x1, y, z1),
                Vec3::new(x0, y, z1),
            ];
            for e in 0..4 {
                p.strip(
                    corners[e],
                    corners[(e + 1) % 4],
                    0.02,
                    Vec3::Y * ny,
                    TRIM_RGB,
                );
            }
            let xh = 0.5 * (x0 + x1);
            let zh = z0 + 0.62 * (z1 - z0);
            let yh = y + ny * 0.008;
            p.bar(
                Vec3::new(xh - 0.07, yh, zh),
                Vec3::new(xh + 0.07, yh, zh),
                0.03,
                CHROME_RGB,
            );
        }
    }
    // A rail along both top edges.
    for y in [lo.y + 0.02, hi.y - 0.02] {
        p.bar(
            Vec3::new(lo.x, y, hi.z),
            Vec3::new(hi.x, y, hi.z),
            0.03,
            CHROME_RGB,
        );
    }
    // Tail lights at the rear corners, the rear bumper below them.
    for (ya, yb) in [(lo.y + 0.05, lo.y + 0.22), (hi.y - 0.22, hi.y - 0.05)] {
        p.glow(
            Vec3::new(lo.x - 0.015, ya, lo.z + 0.08),
            Vec3::new(lo.x + 0.005, yb, lo.z + 0.08 + (0.25 * s.z).min(0.3)),
            TAIL_LIGHT_RGB,
        );
    }
    p.cuboid(
        Vec3::new(lo.x - 0.12, lo.y + 0.1, lo.z - 0.12),
        Vec3::new(lo.x + 0.05, hi.y - 0.1, lo.z + 0.02),
        TRIM_RGB,
    );
}

fn frame(p: &mut Painter<'_>, b: Bounds, paint: [f32; 3]) {
    let (lo, hi, s) = (b.min, b.max, b.size());
    let rail = (0.15 * s.y).min(0.1);
    p.cuboid(lo, Vec3::new(hi.x, lo.y + rail, hi.z), paint);
    p.cuboid(Vec3::new(lo.x, hi.y - rail, lo.z), hi, paint);
    let n = ((s.x / 1.2).round() as usize).max(2);
    let (cz0, cz1) = (lo.z + 0.2 * s.z, hi.z - 0.2 * s.z);
    for k in 0..=n {
        let x = lo.x + 0.04 + (s.x - 0.08) * k as f32 / n as f32;
        p.cuboid(
            Vec3::new(x - 0.04, lo.y + rail, cz0),
            Vec3::new(x + 0.04, hi.y - rail, cz1),
            shade(paint, 0.8),
        );
    }
}

fn pedestal(p: &mut Painter<'_>, b: Bounds, paint: [f32; 3]) {
    let (lo, hi, s) = (b.min, b.max, b.size());
    let c = b.centre();
    let plate = 0.2 * s.z;
    p.cuboid(lo, Vec3::new(hi.x, hi.y, lo.z + plate), shade(paint, 0.85));
    let col = 0.3 * s;
    p.cuboid(
        Vec3::new(c.x - col.x, c.y - col.y, lo.z + plate),
        Vec3::new(c.x + col.x, c.y + col.y, hi.z - plate),
        paint,
    );
    let top = 0.42 * s;
    p.cuboid(
        Vec3::new(c.x - top.x, c.y - top.y, hi.z - plate),
        Vec3::new(c.x + top.x, c.y + top.y, hi.z),
        shade(paint, 0.85),
    );
}

fn turntable(p: &mut Painter<'_>, b: Bounds, paint: [f32; 3]) {
    let (lo, hi, s) = (b.min, b.max, b.size());
    let c = b.centre();
    let ring = lo.z + 0.3 * s.z;
    p.cylinder(lo, Vec3::new(hi.x, hi.y, ring), Axis::Z, STEEL_RGB, 32);
    let h = 0.45 * s;
    p.cylinder(
        Vec3::new(c.x - h.x, c.y - h.y, ring),
        Vec3::new(c.x + h.x, c.y + h.y, hi.z),
        Axis::Z,
        paint,
        32,
    );
}

fn riser(p: &mut Painter<'_>, b: Bounds, paint: [f32; 3]) {
    let (lo, hi, s) = (b.min, b.max, b.size());
    let plate = 0.25 * s.y;
    // Two side plates, a web between them.
    p.cuboid(lo, Vec3::new(hi.x, lo.y + plate, hi.z), paint);
    p.cuboid(Vec3::new(lo.x, hi.y - plate, lo.z), hi, paint);
    p.cuboid(
        Vec3::new(lo.x, lo.y + plate, lo.z),
        Vec3::new(hi.x, hi.y - plate, lo.z + 0.3 * s.z),
        shade(paint, 0.8),
    );
    let r = (0.3 * s.z).min(0.3 * s.x);
    let zc = b.centre().z;
    for x in [hi.x - r, lo.x + r] {
        p.cylinder(
            Vec3::new(x - r, lo.y, zc - r),
            Vec3::new(x + r, hi.y, zc + r),
            Axis::Y,
            STEEL_RGB,
            16,
        );
    }
}

fn boom_base(p: &mut Painter<'_>, b: Bounds, paint: [f32; 3]) {
    let (lo, hi, s) = (b.min, b.max, b.size());
    let c = b.centre();
    let collar = (0.1 * s.x).min(0.3);
    let tube = 0.9 * s * 0.5;
    p.cuboid(
        Vec3::new(lo.x, c.y - tube.y, c.z - tube.z),
        Vec3::new(hi.x - collar, c.y + tube.y, c.z + tube.z),
        paint,
    );
    p.cuboid(
        Vec3::new(hi.x - collar, lo.y, lo.z),
        Vec3::new(hi.x - PROUD_M, hi.y, hi.z),
        shade(paint, 0.55),
    );
    // The collar's mouth, dark, where the fly section goes in.
    let mouth = 0.4 * s;
    p.quad(
        [
            Vec3::new(hi.x, c.y - mouth.y, c.z - mouth.z),
            Vec3::new(hi.x, c.y + mouth.y, c.z - mouth.z),
            Vec3::new(hi.x, c.y + mouth.y, c.z + mouth.z),
            Vec3::new(hi.x, c.y - mouth.y, c.z + mouth.z),
        ],
        Vec3::X,
        TRIM_RGB,
    );
    // The heel pin, across the tube at the link's origin where the box holds it.
    let r = (0.35 * s.z.min(s.y)).min(0.45 * s.x);
    let x = if lo.x + r < hi.x - r {
        0.0f32.clamp(lo.x + r, hi.x - r)
    } else {
        b.centre().x
    };
    p.cylinder(
        Vec3::new(x - r, lo.y, c.z - r),
        Vec3::new(x + r, hi.y, c.z + r),
        Axis::Y,
        STEEL_RGB,
        16,
    );
}

fn boom_fly(p: &mut Painter<'_>, b: Bounds, paint: [f32; 3], base_half_yz: Option<Vec2>) {
    let (lo, hi, s) = (b.min, b.max, b.size());
    let c = b.centre();
    let mut half = Vec2::new(0.5 * s.y, 0.5 * s.z);
    if let Some(base) = base_half_yz {
        half = half.min(FLY_FRACTION * base);
    }
    let tip = (0.06 * s.x).min(0.2);
    p.cuboid(
        Vec3::new(lo.x, c.y - half.x, c.z - half.y),
        Vec3::new(hi.x - tip, c.y + half.x, c.z + half.y),
        paint,
    );
    // The tip casting, darker, carrying the bucket's pivot.
    p.cuboid(
        Vec3::new(hi.x - tip, c.y - half.x, c.z - half.y),
        Vec3::new(hi.x, c.y + half.x, c.z + half.y),
        STEEL_RGB,
    );
}

fn bucket(p: &mut Painter<'_>, b: Bounds, paint: [f32; 3]) {
    let (lo, hi, s) = (b.min, b.max, b.size());
    let c = b.centre();
    // The platform's tub: the lower part of the box.
    let rim = lo.z + 0.5 * s.z;
    p.cuboid(lo, Vec3::new(hi.x, hi.y, rim), paint);
    p.cuboid(
        Vec3::new(lo.x - 0.0, lo.y, rim - 0.04),
        Vec3::new(hi.x, hi.y, rim),
        shade(paint, 0.6),
    );
    // The railing: corner posts, a top rail and a mid rail round the platform.
    let t = 0.035;
    let (x0, x1, y0, y1) = (lo.x + t, hi.x - t, lo.y + t, hi.y - t);
    let corners = [
        Vec2::new(x0, y0),
        Vec2::new(x1, y0),
        Vec2::new(x1, y1),
        Vec2::new(x0, y1),
    ];
    let (mid, top) = (rim + 0.45 * (hi.z - rim), hi.z - t);
    let rail = shade(paint, 0.75);
    for k in 0..4 {
        let (a, bq) = (corners[k], corners[(k + 1) % 4]);
        p.bar(a.extend(rim), a.extend(top), t, rail);
        for z in [mid, top] {
            p.bar(a.extend(z), bq.extend(z), t, rail);
        }
    }
    // A crew figure standing on the floor, its upper body above the tub.
    let feet = lo.z + 0.05;
    let height = 1.75f32.min(s.z + 0.7);
    let u = height / 1.75;
    let (fx, fy) = (lo.x + 0.55 * s.x, c.y);
    let hip = feet + 0.85 * u;
    let shoulder = hip + 0.55 * u;
    for side in [-1.0f32, 1.0] {
        p.cuboid(
            Vec3::new(fx - 0.07, fy + side * 0.02, feet),
            Vec3::new(fx + 0.07, fy + side * 0.15, hip),
            TROUSERS_RGB,
        );
    }
    p.cuboid(
        Vec3::new(fx - 0.12, fy - 0.2, hip),
        Vec3::new(fx + 0.12, fy + 0.2, shoulder),
        VEST_RGB,
    );
    // Arms: hands on the top rail in front.
    for side in [-1.0f32, 1.0] {
        p.bar(
            Vec3::new(fx, fy + side * 0.22, shoulder - 0.06),
            Vec3::new(x1, fy + side * 0.25, top),
            0.08,
            VEST_RGB,
        );
    }
    let neck = shoulder + 0.03;
    let head = 0.22 * u;
    p.cylinder(
        Vec3::new(fx - 0.1, fy - 0.1, neck),
        Vec3::new(fx + 0.1, fy + 0.1, neck + head),
        Axis::Z,
        SKIN_RGB,
        12,
    );
    p.cylinder(
        Vec3::new(fx - 0.16, fy - 0.16, neck + head - 0.06),
        Vec3::new(fx + 0.16, fy + 0.16, neck + head - 0.04),
        Axis::Z,
        HARD_HAT_RGB,
        16,
    );
    p.cylinder(
        Vec3::new(fx - 0.12, fy - 0.12, neck + head - 0.06),
        Vec3::new(fx + 0.12, fy + 0.12, neck + head + 0.03),
        Axis::Z,
        HARD_HAT_RGB,
        16,
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::Solid;
    use glam::DVec3;

    const ALL: [PartLook; 11] = [
        PartLook::Cab,
        PartLook::Hood,
        PartLook::UtilityBody,
        PartLook::Frame,
        PartLook::Pedestal,
        PartLook::Turntable,
        PartLook::Riser,
        PartLook::BoomBase,
        PartLook::BoomFly,
        PartLook::Bucket,
        PartLook::Box,
    ];

    fn solid(min: [f64; 3], max: [f64; 3]) -> Solid {
        Solid {
            name: "x".into(),
            mass_kg: 1.0,
            com: 0.5 * (DVec3::from(min) + DVec3::from(max)),
            box_min: DVec3::from(min),
            box_max: DVec3::from(max),
            shape: ShapeKind::Box,
            color_rgb: [0.9, 0.9, 0.88],
        }
    }

    /// The boxes of the presets and of the test truck, and a few odd ones (thin, tall, off
    /// the origin).
    fn boxes() -> Vec<Solid> {
        [
            ([-1.55, -0.43, 0.62], [5.15, 0.43, 0.90]),
            ([3.95, -0.90, 0.85], [5.30, 0.90, 1.70]),
            ([2.20, -1.00, 0.95], [3.95, 1.00, 2.45]),
            ([-1.55, -1.19, 0.90], [2.10, 1.19, 1.95]),
            ([-1.00, -0.40, 1.95], [-0.20, 0.40, 2.25]),
            ([-0.45, -0.45, 0.0], [0.45, 0.45, 0.35]),
            ([-0.15, -0.14, -0.12], [0.60, 0.14, 0.12]),
            ([-0.30, -0.16, -0.18], [4.20, 0.16, 0.18]),
            ([0.0, -0.12, -0.14], [4.00, 0.12, 0.14]),
            ([0.0, -0.31, -1.10], [0.76, 0.31, 0.0]),
            ([0.0, -0.05, 0.0], [0.3, 0.05, 0.2]),
            ([10.0, 3.0, 1.0], [11.0, 5.0, 4.0]),
        ]
        .iter()
        .map(|&(a, b)| solid(a, b))
        .collect()
    }

    fn drawn(look: PartLook, s: &Solid, at: Affine3A) -> Mesh {
        let mut m = Mesh::new(super::super::mesh::Layer::Solid);
        let ctx = ShapeContext {
            base_half_yz_m: Some(Vec2::new(0.16, 0.18)),
        };
        add_shape(&mut m, look, at, s, ctx);
        m
    }

    #[test]
    fn every_shape_stays_within_its_box_and_margin() {
        for look in ALL {
            for s in boxes() {
                let m = drawn(look, &s, Affine3A::IDENTITY);
                assert!(!m.vertices.is_empty(), "{look:?} draws nothing");
                let margin = Vec3::splat(margin_m(look) + 1e-4);
                let (lo, hi) = (s.box_min.as_vec3() - margin, s.box_max.as_vec3() + margin);
                for v in &m.vertices {
                    let p = Vec3::from(v.position);
                    assert!(
                        p.cmpge(lo).all() && p.cmple(hi).all(),
                        "{look:?}: {p} outside {lo}..{hi}"
                    );
                }
            }
        }
    }

    #[test]
    fn shapes_have_unit_normals_no_nan_and_bounded_triangles() {
        let at = Affine3A::from_rotation_z(0.7) * Affine3A::from_translation(Vec3::ONE);
        for look in ALL {
            for s in boxes() {
                let m = drawn(look, &s, at);
                assert!(
                    m.triangle_count() <= 1500,
                    "{look:?}: {} triangles",
                    m.triangle_count()
                );
                assert!(m.indices.iter().all(|&i| (i as usize) < m.vertices.len()));
                for v in &m.vertices {
                    let n = Vec3::from(v.normal);
                    assert!(
                        v.position.iter().chain(&v.color).all(|c| c.is_finite()),
                        "{look:?}: {v:?}"
                    );
                    assert!((n.length() - 1.0).abs() < 1e-4, "{look:?}: normal {n}");
                }
            }
        }
    }

    #[test]
    fn the_fly_section_is_drawn_narrower_than_its_base() {
        // Same cross-section as the base: still drawn at FLY_FRACTION of it.
        let s = solid([0.0, -0.16, -0.18], [4.0, 0.16, 0.18]);
        let m = drawn(PartLook::BoomFly, &s, Affine3A::IDENTITY);
        let max_y = m
            .vertices
            .iter()
            .map(|v| v.position[1])
            .fold(f32::MIN, f32::max);
        assert!(
            max_y <= FLY_FRACTION * 0.16 + 1e-5,
            "fly half width {max_y}"
        );
    }

    #[test]
    fn windows_are_darker_than_the_paint() {
        let luminance = |c: [f32; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        let s = solid([2.2, -1.0, 0.95], [3.95, 1.0, 2.45]);
        let m = drawn(PartLook::Cab, &s, Affine3A::IDENTITY);
        let glass = m
            .vertices
            .iter()
            .filter(|v| v.color[..3] == GLASS_RGB)
            .count();
        assert!(glass >= 4 * 6, "windshield, four side and a rear window");
        assert!(luminance(GLASS_RGB) < 0.1 * luminance(s.color_rgb));
    }

    #[test]
    fn names_and_the_boxes_option_choose_the_shape() {
        let s = |name: &str| Solid {
            name: name.into(),
            ..solid([0.0; 3], [1.0; 3])
        };
        let look = TruckLook::default();
        assert_eq!(look.part_shape(0, &s("cab")), PartLook::Cab);
        assert_eq!(look.part_shape(0, &s("engine_and_hood")), PartLook::Hood);
        assert_eq!(look.link_shape(0, &s("upper_boom")), PartLook::BoomFly);
        assert_eq!(look.link_shape(0, &s("crane")), PartLook::Box);
        let named = TruckLook::default().with_looks(vec![None, Some(PartLook::Cab)], vec![]);
        assert_eq!(named.part_shape(1, &s("crane")), PartLook::Cab);
        assert_eq!(named.part_shape(0, &s("crane")), PartLook::Box);
        let boxes = TruckLook {
            drawing: TruckDrawing::Boxes,
            ..named
        };
        assert_eq!(boxes.part_shape(1, &s("cab")), PartLook::Box);
        assert!(!boxes.shaped());
    }
}
