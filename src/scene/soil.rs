//! Deformable soil: heightfield patches under and around the wheels, pressed down by each
//! wheel's computed sinkage over its computed contact width and length, and stained with the
//! colour of the wheel's colour-by value, with a display-only rim bulge around each rut
//! (`Patch::press`). With a forward creep the patches keep the deepest imprint each point has
//! seen (a permanent rut that records the load history); standing still, they show the current
//! imprint only. Also the flat ground around the patches and the soil's colour by name
//! (`soil_srgb`); its texture is drawn by the shader (`shaders/scene.wgsl`).

use glam::Vec3;

use super::mesh::{Material, Mesh};
use crate::scenario::settings::RenderSettings;

/// How the ground and the soil patches are drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundLook {
    /// Strength of the ground's procedural soil texture, 0 (flat colour) to 1.
    pub texture: f32,
    /// Whether the soil patches show the display-only rim bulge (`Patch::press`).
    pub rim: bool,
    /// How many times deeper than computed the ruts and the tires' sinkage are drawn
    /// (`render.sinkage_exaggeration`, >= 1).
    pub sinkage_exaggeration: f32,
    /// Spacing of the ground grid's lines (m, `render.ground_grid_m`); 0: none; `None`: 1 m
    /// on a sloped ground (where it shows the slope), none on level ground and on routes
    /// (issue 15 took the metre grid off the level ground: the soil's texture reads better).
    pub grid_m: Option<f32>,
    /// The wheel close-up inset (`render.inset`).
    pub inset: super::inset::InsetChoice,
}

impl Default for GroundLook {
    fn default() -> Self {
        Self {
            texture: 1.0,
            rim: true,
            sinkage_exaggeration: 1.0,
            grid_m: None,
            inset: super::inset::InsetChoice::Auto,
        }
    }
}

impl GroundLook {
    /// The ground look of `[render]`.
    pub fn from_render(render: &RenderSettings) -> Self {
        use super::inset::InsetChoice;
        use crate::physics::WheelId;
        use crate::scenario::settings::InsetMode;
        Self {
            sinkage_exaggeration: (render.sinkage_exaggeration() as f32).max(1.0),
            grid_m: render.ground_grid_m().map(|g| g as f32),
            inset: match render.inset() {
                InsetMode::Auto => InsetChoice::Auto,
                InsetMode::Off => InsetChoice::Off,
                InsetMode::FrontLeft => InsetChoice::Wheel(WheelId::FrontLeft),
                InsetMode::FrontRight => InsetChoice::Wheel(WheelId::FrontRight),
                InsetMode::RearLeft => InsetChoice::Wheel(WheelId::RearLeft),
                InsetMode::RearRight => InsetChoice::Wheel(WheelId::RearRight),
            },
            ..Self::default()
        }
    }
}

/// The ground colour (sRGB) of a soil by its name (`[soil]`'s preset or own name), from words
/// in it: snow, clay (before loam: "clayey loam" reads as clay), loam, sand, peat, gravel;
/// anything else (the reference "medium-mineral" soil) a mid brown. Sand, clay, peat and
/// gravel take the route renders' palette entries of the same name
/// ([`super::terrain::SOIL_PALETTE_SRGB`]), so that a soil looks alike in both.
pub(crate) fn soil_srgb(name: &str) -> [u8; 3] {
    let n = name.to_ascii_lowercase();
    let palette = &super::terrain::SOIL_PALETTE_SRGB;
    if n.contains("snow") {
        [222, 226, 232]
    } else if n.contains("clay") {
        palette[2]
    } else if n.contains("loam") {
        [146, 116, 84]
    } else if n.contains("sand") {
        palette[1]
    } else if n.contains("peat") {
        palette[6]
    } else if n.contains("gravel") {
        palette[7]
    } else {
        [150, 126, 98]
    }
}

/// One imprint: where a wheel presses the soil, how deep, and what it encodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Imprint {
    /// Contact centre on the undisturbed ground (world x, y).
    pub centre_x_m: f32,
    pub centre_y_m: f32,
    /// The rut's floor, at the full sinkage: the contact's length along the track and, across
    /// it, the wider of the contact and the tire drawn in it (the drawn tire never cuts the
    /// soil beside the rut).
    pub length_m: f32,
    pub width_m: f32,
    /// How far ahead and behind the floor the rut reaches the ground: where the drawn tire's
    /// round cuts it (at least the side walls' width, `0.03 + s/2`).
    pub ramp_x_m: f32,
    pub sinkage_m: f32,
    /// Half-width of the stained halo across the track (the tire's outer half-width + margin).
    pub halo_half_width_m: f32,
    /// Colour-by value (SI).
    pub value_si: f32,
}

/// An axis-aligned rectangle of the ground plane (world x, y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rect {
    pub x0: f32,
    pub y0: f32,
    pub x1: f32,
    pub y1: f32,
}

impl Rect {
    fn contains(&self, x: f32, y: f32) -> bool {
        x > self.x0 && x < self.x1 && y > self.y0 && y < self.y1
    }
}

/// A heightfield over one rectangle: depth below the ground plane, the display-only rim rise
/// and the stain at each vertex of a grid that is fine over a focus rectangle (where the
/// wheels press) and coarser towards the patch's edges.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Patch {
    pub rect: Rect,
    xs: Vec<f32>,
    ys: Vec<f32>,
    depth_m: Vec<f32>,
    rise_m: Vec<f32>,
    stain: Vec<f32>,
    value_si: Vec<f32>,
    rim: bool,
}

/// Grid spacing across and along the track inside the focus (m): what the main view needs
/// (at the default iso camera a pixel is about 2.5 cm of ground beside a wheel).
const FINE_Y_M: f32 = 0.04;
const FINE_X_M: f32 = 0.07;
/// The close-up's grid (`Patch::banded`, the wheel the inset shows): along the track, and
/// across it inside a relief band beside each tire's side, [`RELIEF_INSIDE_M`] inside it to
/// [`RELIEF_REACH_M`] out of it, where the rut's side wall (`0.03 + s/2` wide) and its rim
/// (`0.015 + s`) stand: fine enough that each takes several vertices for a drawn sinkage up
/// to 0.1 m (at the main view's 4 cm an 8 cm rut's rim is one vertex across and does not
/// read). Only there: this grid over every patch made the paper preset's default render
/// 25-35 % slower on lavapipe (35k ground triangles; 13k now with one wheel's patch fine).
const CLOSE_UP_X_M: f32 = 0.03;
const RELIEF_Y_M: f32 = 0.015;
const RELIEF_INSIDE_M: f32 = 0.02;
const RELIEF_REACH_M: f32 = 0.22;
/// The coarsest spacing, towards the patch's edges (m), and the growth of one step to the next.
const COARSE_M: f32 = 0.16;
const GROWTH: f32 = 1.35;
/// At most this many vertices along one patch; longer tracks get a coarser grid.
const MAX_NX: usize = 2400;
/// Fore-aft reach of the stain beyond the contact patch (m).
const HALO_LENGTH_M: f32 = 0.55;
/// Width of the stain's edge ramp (m), centred on the stain's reach (half strength there;
/// before 2026-12-22 evening the ramp ended at the reach, 4 cm inside it at half strength).
const STAIN_EDGE_M: f32 = 0.08;
/// The rim bulge holds this share of the rut's volume (the rest: compaction), at most
/// [`RIM_MAX_OF_SINKAGE`] of the sinkage high.
const RIM_VOLUME_SHARE: f32 = 0.5;
const RIM_MAX_OF_SINKAGE: f32 = 0.6;
/// The rim's ring: from this share of the rut's wall out (it rises from the wall's top) to
/// `RIM_WIDTH_M + RIM_WIDTH_OF_SINKAGE s` beyond the wall, a lip at the rut's edge as soil
/// pushed aside forms (before 2026-12-22 evening a swell 0.06 + 1.5 s wide, 2 cm high for
/// an 8 cm rut, that no light picked out).
const RIM_START_OF_EDGE: f32 = 0.9;
const RIM_WIDTH_M: f32 = 0.015;
const RIM_WIDTH_OF_SINKAGE: f32 = 1.0;
/// Cavity shading of the patch: brightness changes by `-CAVITY_M` times the drawn surface's
/// Laplacian (1/m), at most [`CAVITY_DARK`] darker in a hollow (the rut's floor meeting its
/// wall, the crease outside the rim) and [`CAVITY_LIGHT`] lighter on a crest (the rim's top,
/// the wall's lip): the relief reads in the shade, where the sun's light does not pick it out.
const CAVITY_M: f32 = 0.003;
const CAVITY_DARK: f32 = 0.35;
const CAVITY_LIGHT: f32 = 0.2;

/// Grid lines over `[a0, a1]`: `fine` apart over `[f0, f1]`, growing by [`GROWTH`] per step
/// up to [`COARSE_M`] outside it; the ends and the focus ends are lines.
fn graded(a0: f32, a1: f32, f0: f32, f1: f32, fine: f32) -> Vec<f32> {
    let (f0, f1) = (f0.clamp(a0, a1), f1.clamp(a0, a1));
    let n = ((f1 - f0) / fine).ceil().max(1.0) as usize;
    let mut inner: Vec<f32> = (0..=n)
        .map(|i| f0 + (f1 - f0) * i as f32 / n as f32)
        .collect();
    let outward = |from: f32, to: f32| {
        let mut out = Vec::new();
        let (mut at, mut step) = (from, fine);
        let dir = (to - from).signum();
        loop {
            step = (step * GROWTH).min(COARSE_M.max(fine));
            let next = at + dir * step;
            // The last step takes the rest when less than one and a half steps remain.
            if (to - next) * dir < 0.5 * step {
                out.push(to);
                break;
            }
            out.push(next);
            at = next;
        }
        out
    };
    let mut xs: Vec<f32> = if f0 > a0 {
        outward(f0, a0).into_iter().rev().collect()
    } else {
        Vec::new()
    };
    xs.append(&mut inner);
    if f1 < a1 {
        xs.extend(outward(f1, a1));
    }
    xs.dedup();
    xs
}

/// `lines` with every interval that overlaps one of `bands` split to at most `fine` long.
fn refined(lines: Vec<f32>, bands: &[(f32, f32)], fine: f32) -> Vec<f32> {
    let mut out = Vec::with_capacity(lines.len());
    for w in lines.windows(2) {
        let (a, b) = (w[0], w[1]);
        out.push(a);
        if bands.iter().any(|&(b0, b1)| a < b1 && b > b0) && b - a > fine {
            let n = ((b - a) / fine).ceil() as usize;
            out.extend((1..n).map(|k| a + (b - a) * k as f32 / n as f32));
        }
    }
    out.extend(lines.last());
    out
}

/// The two relief bands across the track (y ranges, m) of a tire (or pair) centred at
/// `centre_y_m` and `outer_width_m` wide: where its rut's side walls and rim stand.
pub(crate) fn relief_bands(centre_y_m: f32, outer_width_m: f32) -> [(f32, f32); 2] {
    let hw = 0.5 * outer_width_m;
    [
        (
            centre_y_m - hw - RELIEF_REACH_M,
            centre_y_m - hw + RELIEF_INSIDE_M,
        ),
        (
            centre_y_m + hw - RELIEF_INSIDE_M,
            centre_y_m + hw + RELIEF_REACH_M,
        ),
    ]
}

impl Patch {
    /// A patch over `rect`, fine over `focus` (where the wheels press), with the rim bulge.
    pub fn new(rect: Rect, focus: Rect) -> Self {
        Self::banded(rect, focus, &[])
    }

    /// [`Patch::new`] with the close-up's grid: finer along the track over the focus, and
    /// across it inside `bands_y` (y ranges: [`relief_bands`]).
    pub(crate) fn banded(rect: Rect, focus: Rect, bands_y: &[(f32, f32)]) -> Self {
        let fine_x = if bands_y.is_empty() {
            FINE_X_M
        } else {
            CLOSE_UP_X_M
        };
        let mut xs = graded(rect.x0, rect.x1, focus.x0, focus.x1, fine_x);
        if xs.len() > MAX_NX {
            let n = MAX_NX - 1;
            xs = (0..=n)
                .map(|i| rect.x0 + (rect.x1 - rect.x0) * i as f32 / n as f32)
                .collect();
        }
        let ys = refined(
            graded(rect.y0, rect.y1, focus.y0, focus.y1, FINE_Y_M),
            bands_y,
            RELIEF_Y_M,
        );
        let n = xs.len() * ys.len();
        Self {
            rect,
            xs,
            ys,
            depth_m: vec![0.0; n],
            rise_m: vec![0.0; n],
            stain: vec![0.0; n],
            value_si: vec![0.0; n],
            rim: true,
        }
    }

    /// The same patch without the rim bulge (the rut alone).
    pub(crate) fn without_rim(mut self) -> Self {
        self.rim = false;
        self
    }

    /// How many vertices the patch's grid has.
    #[cfg(test)]
    pub(crate) fn vertex_count(&self) -> usize {
        self.xs.len() * self.ys.len()
    }

    fn nx(&self) -> usize {
        self.xs.len()
    }

    pub fn clear(&mut self) {
        self.depth_m.fill(0.0);
        self.rise_m.fill(0.0);
        self.stain.fill(0.0);
    }

    #[cfg(test)]
    fn nearest(&self, x: f32, y: f32) -> Option<usize> {
        if !self.rect.contains(x, y) {
            return None;
        }
        let near = |v: &[f32], a: f32| {
            let i = v.partition_point(|&p| p < a).min(v.len() - 1);
            if i > 0 && (a - v[i - 1]).abs() < (v[i] - a).abs() {
                i - 1
            } else {
                i
            }
        };
        Some(near(&self.ys, y) * self.nx() + near(&self.xs, x))
    }

    /// Depth (m, positive down) at the grid vertex nearest `(x, y)`, 0 outside.
    #[cfg(test)]
    pub(crate) fn depth_at(&self, x: f32, y: f32) -> f32 {
        self.nearest(x, y).map_or(0.0, |k| self.depth_m[k])
    }

    /// Drawn height above the undisturbed ground (m: the rim's rise minus the rut's depth) at
    /// the grid vertex nearest `(x, y)`, 0 outside.
    #[cfg(test)]
    pub(crate) fn height_at(&self, x: f32, y: f32) -> f32 {
        self.nearest(x, y)
            .map_or(0.0, |k| self.rise_m[k] - self.depth_m[k])
    }

    /// Presses `imp` into the patch, keeping the deeper of old and new at every vertex.
    ///
    /// The rut: the floor `L x W` at the sinkage `s`, its walls rising to the ground over
    /// `0.03 + s/2` beside it and over `ramp_x_m` (at least that) ahead and behind.
    /// Display only, from the computed sinkage: a rim bulge around the rut, a ring from the
    /// wall's top out to [`RIM_WIDTH_M`]` + `[`RIM_WIDTH_OF_SINKAGE]` s` beyond it, holding
    /// [`RIM_VOLUME_SHARE`] of the rut's volume `L W s` (capped at [`RIM_MAX_OF_SINKAGE`] of
    /// `s`), like soil pushed aside.
    /// A rut pressed later over a rim flattens it; a rim never fills an older rut.
    pub(crate) fn press(&mut self, imp: &Imprint) {
        let edge = 0.03 + 0.5 * imp.sinkage_m;
        // Distances ahead and behind count shorter by this: the rut reaches the ground
        // `ramp_x_m` beyond its floor there, `edge` beside it.
        let x_scale = edge / imp.ramp_x_m.max(edge);
        let rim_w = RIM_WIDTH_M + RIM_WIDTH_OF_SINKAGE * imp.sinkage_m;
        let rim_reach = edge + rim_w;
        let hl = (0.5 * imp.length_m + HALO_LENGTH_M + 0.5 * STAIN_EDGE_M)
            .max(0.5 * imp.length_m + rim_reach / x_scale);
        let hw = (imp.halo_half_width_m + 0.5 * STAIN_EDGE_M).max(0.5 * imp.width_m + rim_reach);
        if imp.centre_x_m + hl < self.rect.x0
            || imp.centre_x_m - hl > self.rect.x1
            || imp.centre_y_m + hw < self.rect.y0
            || imp.centre_y_m - hw > self.rect.y1
        {
            return;
        }
        let (l, w, s) = (imp.length_m, imp.width_m, imp.sinkage_m);
        // The ring from `st` to `rim_reach` out of the floor; its profile (4u(1-u))^3 over u
        // in 0..1 (its curvature goes to 0 at both ends, so that the cavity shading has no
        // step there) averages 16/35; its length, the floor's outline offset to the ring's
        // middle.
        let st = RIM_START_OF_EDGE * edge;
        let ring_w = rim_reach - st;
        let perimeter = 2.0 * (l + w) + std::f32::consts::TAU * (st + 0.5 * ring_w);
        let rim_h = if self.rim && s > 0.0 {
            (RIM_VOLUME_SHARE * l * w * s / (perimeter * ring_w * 16.0 / 35.0))
                .min(RIM_MAX_OF_SINKAGE * s)
        } else {
            0.0
        };
        let nx = self.nx();
        for j in 0..self.ys.len() {
            let dy = (self.ys[j] - imp.centre_y_m).abs();
            if dy > hw {
                continue;
            }
            for i in 0..nx {
                let dx = (self.xs[i] - imp.centre_x_m).abs();
                if dx > hl {
                    continue;
                }
                let k = j * nx + i;
                let ex = (dx - 0.5 * l).max(0.0) * x_scale;
                let ey = (dy - 0.5 * w).max(0.0);
                let r = (ex * ex + ey * ey).sqrt();
                let depth = s * smoother(1.0 - r / edge);
                if depth > self.depth_m[k] {
                    self.depth_m[k] = depth;
                }
                if s > 0.0 {
                    let u = (r - st) / ring_w;
                    let ring = if (0.0..1.0).contains(&u) {
                        let b = 4.0 * u * (1.0 - u);
                        b * b * b
                    } else {
                        0.0
                    };
                    let flatten = 1.0 - smooth(depth / (0.5 * s));
                    let keep = 1.0 - smooth(self.depth_m[k] / (0.5 * s));
                    self.rise_m[k] = (self.rise_m[k] * flatten).max(rim_h * ring * keep);
                }
                let (sx, sy) = (0.5 * imp.length_m + HALO_LENGTH_M, imp.halo_half_width_m);
                if dx <= sx + 0.5 * STAIN_EDGE_M && dy <= sy + 0.5 * STAIN_EDGE_M {
                    // A patch with a crisp edge (a soft 8 cm ramp, at half strength on the
                    // stain's reach), not a glow: it reads as the ground the wheel works, its
                    // colour the colour-by value.
                    let stain = smooth((sx - dx) / STAIN_EDGE_M + 0.5)
                        .min(smooth((sy - dy) / STAIN_EDGE_M + 0.5));
                    if stain >= self.stain[k] {
                        self.stain[k] = stain;
                        self.value_si[k] = imp.value_si;
                    }
                }
            }
        }
    }

    /// The patch as a ground mesh (lit, textured less where stained); `stain_rgb` maps a value
    /// to its linear colour. Normals come from the height field (smooth shading).
    pub fn mesh(&self, soil_rgb: [f32; 3], stain_rgb: &dyn Fn(f32) -> [f32; 3], mesh: &mut Mesh) {
        let base = mesh.vertices.len() as u32;
        let (nx, ny) = (self.nx(), self.ys.len());
        let at = |i: usize, j: usize| self.rise_m[j * nx + i] - self.depth_m[j * nx + i];
        for j in 0..ny {
            for i in 0..nx {
                let k = j * nx + i;
                let (il, ir) = (i.saturating_sub(1), (i + 1).min(nx - 1));
                let (jl, jr) = (j.saturating_sub(1), (j + 1).min(ny - 1));
                let dzdx = (at(ir, j) - at(il, j)) / (self.xs[ir] - self.xs[il]);
                let dzdy = (at(i, jr) - at(i, jl)) / (self.ys[jr] - self.ys[jl]);
                let n = Vec3::new(-dzdx, -dzdy, 1.0).normalize();
                let s = self.stain[k];
                // The stain tints the soil (70 %) rather than painting over it, so that the
                // rut's shading still reads through it.
                let c = if s > 0.0 {
                    let v = stain_rgb(self.value_si[k]);
                    [0, 1, 2].map(|q| soil_rgb[q] * (1.0 - 0.7 * s) + v[q] * 0.7 * s)
                } else {
                    soil_rgb
                };
                // Compacted soil reads darker the deeper it is pressed (by the drawn depth's
                // share of the deepest, so that a rut of a few centimetres still reads), and
                // the rim pushed up lighter.
                let depth = self.depth_m[k];
                let rise = self.rise_m[k];
                let d2x = if i > 0 && i + 1 < nx {
                    2.0 * ((at(ir, j) - at(i, j)) / (self.xs[ir] - self.xs[i])
                        - (at(i, j) - at(il, j)) / (self.xs[i] - self.xs[il]))
                        / (self.xs[ir] - self.xs[il])
                } else {
                    0.0
                };
                let d2y = if j > 0 && j + 1 < ny {
                    2.0 * ((at(i, jr) - at(i, j)) / (self.ys[jr] - self.ys[j])
                        - (at(i, j) - at(i, jl)) / (self.ys[j] - self.ys[jl]))
                        / (self.ys[jr] - self.ys[jl])
                } else {
                    0.0
                };
                let cavity = (-(d2x + d2y) * CAVITY_M).clamp(-CAVITY_DARK, CAVITY_LIGHT);
                let dark = 1.0 - (6.0 * depth).min(0.45) + (4.0 * rise).min(0.12) + cavity;
                let v = mesh.push_vertex(
                    Vec3::new(self.xs[i], self.ys[j], at(i, j)),
                    n,
                    c.map(|v| v * dark),
                    Material::Ground,
                );
                // Material 2 + 0.4 s: the shader textures stained soil less.
                mesh.vertices[v as usize].color[3] = Material::Ground.code() + 0.4 * s;
            }
        }
        let nx = nx as u32;
        for j in 0..ny as u32 - 1 {
            for i in 0..nx - 1 {
                let a = base + j * nx + i;
                mesh.indices
                    .extend_from_slice(&[a, a + 1, a + nx + 1, a, a + nx + 1, a + nx]);
            }
        }
    }
}

/// The rut's wall: 0 to 1 over `t` in 0..1 with zero slope and curvature at both ends
/// (smootherstep), so that the cavity shading has no step at the wall's foot or top.
fn smoother(t: f32) -> f32 {
    let t = t.clamp(0.0, 1.0);
    t * t * t * (t * (6.0 * t - 15.0) + 10.0)
}

fn smooth(t: f32) -> f32 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The flat ground out to `extent_m` around the origin, with holes where the patches are.
pub(crate) fn ground_mesh(
    holes: &[Rect],
    extent_m: f32,
    centre: Vec3,
    rgb: [f32; 3],
    mesh: &mut Mesh,
) {
    let mut xs = vec![centre.x - extent_m, centre.x + extent_m];
    let mut ys = vec![centre.y - extent_m, centre.y + extent_m];
    for r in holes {
        xs.extend([r.x0, r.x1]);
        ys.extend([r.y0, r.y1]);
    }
    for v in [&mut xs, &mut ys] {
        v.sort_by(f32::total_cmp);
        v.dedup();
    }
    for w in xs.windows(2) {
        for h in ys.windows(2) {
            let (cx, cy) = (0.5 * (w[0] + w[1]), 0.5 * (h[0] + h[1]));
            if holes.iter().any(|r| r.contains(cx, cy)) {
                continue;
            }
            mesh.quad(
                [
                    Vec3::new(w[0], h[0], 0.0),
                    Vec3::new(w[1], h[0], 0.0),
                    Vec3::new(w[1], h[1], 0.0),
                    Vec3::new(w[0], h[1], 0.0),
                ],
                Vec3::Z,
                rgb,
                Material::Ground,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::mesh::Layer;

    fn imprint(x: f32, sinkage: f32) -> Imprint {
        Imprint {
            centre_x_m: x,
            centre_y_m: 0.0,
            length_m: 0.3,
            width_m: 0.2,
            ramp_x_m: 0.0,
            sinkage_m: sinkage,
            halo_half_width_m: 0.2,
            value_si: 1.0,
        }
    }

    fn patch() -> Patch {
        let r = Rect {
            x0: -1.0,
            y0: -0.4,
            x1: 3.0,
            y1: 0.4,
        };
        Patch::new(r, r)
    }

    #[test]
    fn imprint_depth_is_the_sinkage_inside_the_contact_and_zero_far_away() {
        let mut p = patch();
        p.press(&imprint(0.0, 0.08));
        assert!((p.depth_at(0.0, 0.0) - 0.08).abs() < 1e-6);
        assert!((p.depth_at(0.1, 0.05) - 0.08).abs() < 1e-6);
        assert_eq!(p.depth_at(0.6, 0.0), 0.0);
        assert_eq!(p.depth_at(0.0, 0.35), 0.0);
    }

    #[test]
    fn rut_keeps_the_deepest_imprint_along_the_track() {
        let mut p = patch();
        // The wheel creeps forward with a load that first grows, then shrinks.
        for (k, z) in [0.05, 0.09, 0.06].iter().enumerate() {
            p.press(&imprint(k as f32 * 1.0, *z));
        }
        assert!((p.depth_at(0.0, 0.0) - 0.05).abs() < 1e-6);
        assert!((p.depth_at(1.0, 0.0) - 0.09).abs() < 1e-6);
        assert!((p.depth_at(2.0, 0.0) - 0.06).abs() < 1e-6);
        // A later, shallower pass does not fill the rut back in.
        p.press(&imprint(1.0, 0.02));
        assert!((p.depth_at(1.0, 0.0) - 0.09).abs() < 1e-6);
    }

    fn luminance(c: [f32; 4]) -> f32 {
        0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
    }

    /// The vertex of `m` nearest `(x, y)` in plan.
    fn vertex_near(m: &Mesh, x: f32, y: f32) -> crate::scene::Vertex {
        *m.vertices
            .iter()
            .min_by(|a, b| {
                let d = |v: &crate::scene::Vertex| {
                    (v.position[0] - x).powi(2) + (v.position[1] - y).powi(2)
                };
                d(a).total_cmp(&d(b))
            })
            .unwrap()
    }

    #[test]
    fn a_rut_is_lower_and_darker_and_its_rim_higher_than_the_undisturbed_soil() {
        let soil = [0.3, 0.25, 0.2];
        let s = 0.08;
        let mut p = patch();
        p.press(&imprint(0.0, s));
        let mut m = Mesh::new(Layer::Ground);
        // The stain in the soil's own colour: only the pressing changes the colour.
        p.mesh(soil, &|_| soil, &mut m);
        let rut = vertex_near(&m, 0.0, 0.0);
        let far = vertex_near(&m, 2.5, 0.3);
        assert!(
            (rut.position[2] + s).abs() < 1e-4,
            "rut z {}",
            rut.position[2]
        );
        assert_eq!(far.position[2], 0.0);
        assert!(
            luminance(rut.color) < 0.9 * luminance(far.color),
            "rut {:?} vs undisturbed {:?}",
            rut.color,
            far.color
        );
        // The rim: above the undisturbed ground, outside the contact (0.3 m x 0.2 m).
        let top = m
            .vertices
            .iter()
            .max_by(|a, b| a.position[2].total_cmp(&b.position[2]))
            .unwrap();
        assert!(top.position[2] > 0.005, "rim height {}", top.position[2]);
        assert!(top.position[2] <= RIM_MAX_OF_SINKAGE * s + 1e-6);
        assert!(
            top.position[0].abs() > 0.15 || top.position[1].abs() > 0.1,
            "the rim is outside the contact: {:?}",
            top.position
        );
        // Ahead of the contact, just past the rut's edge, the ground is raised.
        assert!(p.height_at(0.15 + 0.03 + 0.04 + 0.06, 0.0) > 0.0);
        // Without the rim the patch never rises above the ground.
        let mut flat = patch().without_rim();
        flat.press(&imprint(0.0, s));
        let mut m = Mesh::new(Layer::Ground);
        flat.mesh(soil, &|_| soil, &mut m);
        assert!(m.vertices.iter().all(|v| v.position[2] <= 0.0));
    }

    #[test]
    fn a_later_rut_flattens_a_rim_and_a_rim_never_fills_an_older_rut() {
        let s = 0.06;
        let mut p = patch();
        p.press(&imprint(0.0, s));
        let rim_x = (0..50)
            .map(|i| i as f32 * 0.01)
            .max_by(|a, b| p.height_at(*a, 0.0).total_cmp(&p.height_at(*b, 0.0)))
            .unwrap();
        assert!(p.height_at(rim_x, 0.0) > 0.0);
        // The wheel moves on by 0.3 m: its contact covers the old front rim.
        p.press(&imprint(0.3, s));
        assert!(p.height_at(rim_x, 0.0) < 0.0, "{}", p.height_at(rim_x, 0.0));
        // A shallower imprint behind the first: its rim does not fill the first rut.
        let mut q = patch();
        q.press(&imprint(0.0, s));
        q.press(&imprint(-0.4, 0.5 * s));
        assert!(
            (q.height_at(0.0, 0.0) + s).abs() < 1e-6,
            "{}",
            q.height_at(0.0, 0.0)
        );
    }

    /// The rut's side wall and its rim are drawn with several vertices each across the track
    /// (a rounded wall and lip that light and shade pick out; at the 4 cm grid of before, an
    /// 8 cm rut's rim was one vertex and a wall of one vertex reads as a step), and the rim
    /// stands at least a quarter of the sinkage high.
    #[test]
    fn the_ruts_wall_and_rim_take_several_vertices_across_the_track() {
        let r = Rect {
            x0: -1.0,
            y0: -0.7,
            x1: 1.0,
            y1: 0.7,
        };
        let focus = Rect {
            x0: -0.6,
            y0: -0.45,
            x1: 0.6,
            y1: 0.45,
        };
        let mut p = Patch::banded(r, focus, &relief_bands(0.0, 0.25));
        let s = 0.08;
        let imp = Imprint {
            width_m: 0.25,
            ramp_x_m: 0.15,
            halo_half_width_m: 0.5,
            ..imprint(0.0, s)
        };
        p.press(&imp);
        let across: Vec<(f32, f32)> =
            p.ys.iter()
                .filter(|&&y| y > 0.0)
                .map(|&y| (y, p.height_at(0.0, y)))
                .collect();
        let wall = across
            .iter()
            .filter(|(_, h)| *h > -s + 2e-3 && *h < -2e-3)
            .count();
        let rim: Vec<f32> = across.iter().map(|a| a.1).filter(|&h| h > 2e-3).collect();
        let top = rim.iter().fold(0.0f32, |a, &b| a.max(b));
        assert!(wall >= 3, "wall: {across:?}");
        assert!(rim.len() >= 5, "rim: {across:?}");
        assert!(
            top >= 0.25 * s && top <= RIM_MAX_OF_SINKAGE * s + 1e-6,
            "{top}"
        );
        // Ahead of the floor the rut reaches the ground over `ramp_x_m`, not the side wall's
        // `0.03 + s/2`.
        let ahead = 0.5 * imp.length_m + 0.6 * imp.ramp_x_m;
        assert!(
            p.height_at(ahead, 0.0) < -0.1 * s,
            "{}",
            p.height_at(ahead, 0.0)
        );
    }

    #[test]
    fn the_grid_is_fine_over_the_focus_and_coarser_outside() {
        let xs = graded(-2.0, 3.0, -0.5, 0.5, 0.05);
        assert_eq!(xs[0], -2.0);
        assert_eq!(*xs.last().unwrap(), 3.0);
        assert!(xs.windows(2).all(|w| w[1] > w[0]));
        for w in xs.windows(2) {
            let mid = 0.5 * (w[0] + w[1]);
            let step = w[1] - w[0];
            if (-0.5..=0.5).contains(&mid) {
                assert!(step <= 0.05 + 1e-5, "fine step {step} at {mid}");
            } else {
                assert!(step <= 1.5 * COARSE_M + 1e-5, "coarse step {step} at {mid}");
            }
        }
        // Far fewer lines than a fine grid over the whole span.
        assert!(
            xs.len() < 5.0f32.div_euclid(0.05) as usize / 2,
            "{}",
            xs.len()
        );
    }

    #[test]
    fn soils_have_their_own_colours_sand_lighter_than_clay() {
        let lum = |c: [u8; 3]| 0.2126 * c[0] as f32 + 0.7152 * c[1] as f32 + 0.0722 * c[2] as f32;
        assert!(lum(soil_srgb("dry-sand")) > lum(soil_srgb("heavy-clay-25")) + 30.0);
        assert_eq!(soil_srgb("clayey-soil-38"), soil_srgb("lean-clay-22"));
        assert_ne!(soil_srgb("sandy-loam-15"), soil_srgb("dry-sand"));
        assert_ne!(soil_srgb("medium-mineral"), soil_srgb("dry-sand"));
        // The route renders' palette names the same colours.
        assert_eq!(
            soil_srgb("Dry Sand"),
            super::super::terrain::SOIL_PALETTE_SRGB[1]
        );
    }

    #[test]
    fn ground_leaves_holes_for_the_patches() {
        let hole = Rect {
            x0: 0.0,
            y0: 0.0,
            x1: 1.0,
            y1: 1.0,
        };
        let mut m = Mesh::new(Layer::Solid);
        ground_mesh(&[hole], 10.0, Vec3::ZERO, [0.5; 3], &mut m);
        let area: f32 = m
            .indices
            .chunks(3)
            .map(|t| {
                let [a, b, c] = [0, 1, 2].map(|k| Vec3::from(m.vertices[t[k] as usize].position));
                0.5 * (b - a).cross(c - a).length()
            })
            .sum();
        assert!((area - (400.0 - 1.0)).abs() < 1e-2, "area {area}");
    }
}
