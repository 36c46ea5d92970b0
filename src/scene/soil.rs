//! Deformable soil: heightfield patches under and around the wheels, pressed down by each
//! wheel's computed sinkage over its computed contact width and length, and stained with the
//! colour of the wheel's colour-by value. With a forward creep the patches keep the deepest
//! imprint each point has seen (a permanent rut that records the load history); standing
//! still, they show the current imprint only. Also the flat ground around the patches.

use glam::Vec3;

use super::mesh::{Material, Mesh};
use crate::scenario::settings::RenderSettings;

/// How the ground and the soil patches are drawn.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GroundLook {}

impl GroundLook {
    /// The ground look of `[render]`.
    pub fn from_render(_render: &RenderSettings) -> Self {
        Self {}
    }
}

/// One imprint: where a wheel presses the soil, how deep, and what it encodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Imprint {
    /// Contact centre on the undisturbed ground (world x, y).
    pub centre_x_m: f32,
    pub centre_y_m: f32,
    pub length_m: f32,
    pub width_m: f32,
    pub sinkage_m: f32,
    /// Half-width of the stained halo across the track (the tire's outer half-width + margin).
    pub halo_half_width_m: f32,
    /// Colour-by value (SI).
    pub value_si: f32,
}

/// An axis-aligned rectangle of the ground plane (world x, y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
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

/// A heightfield over one rectangle: depth below the ground plane and stain at each vertex.
#[derive(Debug, Clone, PartialEq)]
pub struct Patch {
    pub rect: Rect,
    nx: usize,
    ny: usize,
    depth_m: Vec<f32>,
    stain: Vec<f32>,
    value_si: Vec<f32>,
}

/// Grid spacing across and along the track (m).
const SPACING_Y_M: f32 = 0.035;
const SPACING_X_M: f32 = 0.06;
/// At most this many vertices along one patch; longer tracks get a coarser grid.
const MAX_NX: usize = 2400;
/// Fore-aft reach of the stain beyond the contact patch (m).
const HALO_LENGTH_M: f32 = 0.55;

impl Patch {
    pub fn new(rect: Rect) -> Self {
        let len = rect.x1 - rect.x0;
        let nx = ((len / SPACING_X_M).ceil() as usize).clamp(2, MAX_NX) + 1;
        let ny = (((rect.y1 - rect.y0) / SPACING_Y_M).ceil() as usize).max(2) + 1;
        Self {
            rect,
            nx,
            ny,
            depth_m: vec![0.0; nx * ny],
            stain: vec![0.0; nx * ny],
            value_si: vec![0.0; nx * ny],
        }
    }

    fn x(&self, i: usize) -> f32 {
        self.rect.x0 + (self.rect.x1 - self.rect.x0) * i as f32 / (self.nx - 1) as f32
    }

    fn y(&self, j: usize) -> f32 {
        self.rect.y0 + (self.rect.y1 - self.rect.y0) * j as f32 / (self.ny - 1) as f32
    }

    pub fn clear(&mut self) {
        self.depth_m.fill(0.0);
        self.stain.fill(0.0);
    }

    /// Depth (m, positive down) at the grid vertex nearest `(x, y)`, 0 outside.
    pub fn depth_at(&self, x: f32, y: f32) -> f32 {
        if !self.rect.contains(x, y) {
            return 0.0;
        }
        let fi = (x - self.rect.x0) / (self.rect.x1 - self.rect.x0) * (self.nx - 1) as f32;
        let fj = (y - self.rect.y0) / (self.rect.y1 - self.rect.y0) * (self.ny - 1) as f32;
        self.depth_m[fj.round() as usize * self.nx + fi.round() as usize]
    }

    /// Presses `imp` into the patch, keeping the deeper of old and new at every vertex.
    pub fn press(&mut self, imp: &Imprint) {
        let hl = 0.5 * imp.length_m + HALO_LENGTH_M;
        let hw = imp.halo_half_width_m;
        if imp.centre_x_m + hl < self.rect.x0
            || imp.centre_x_m - hl > self.rect.x1
            || imp.centre_y_m + hw < self.rect.y0
            || imp.centre_y_m - hw > self.rect.y1
        {
            return;
        }
        let edge = 0.03 + 0.5 * imp.sinkage_m;
        for j in 0..self.ny {
            let dy = (self.y(j) - imp.centre_y_m).abs();
            if dy > hw {
                continue;
            }
            for i in 0..self.nx {
                let dx = (self.x(i) - imp.centre_x_m).abs();
                if dx > hl {
                    continue;
                }
                let k = j * self.nx + i;
                let ex = (dx - 0.5 * imp.length_m).max(0.0);
                let ey = (dy - 0.5 * imp.width_m).max(0.0);
                let r = (ex * ex + ey * ey).sqrt();
                let depth = imp.sinkage_m * smooth(1.0 - r / edge);
                let stain = smooth((hl - dx) / HALO_LENGTH_M).min(smooth((hw - dy) / 0.12));
                if depth > self.depth_m[k] {
                    self.depth_m[k] = depth;
                }
                if stain >= self.stain[k] {
                    self.stain[k] = stain;
                    self.value_si[k] = imp.value_si;
                }
            }
        }
    }

    /// The patch as a lit mesh; `stain_rgb` maps a value to its linear colour.
    pub fn mesh(&self, soil_rgb: [f32; 3], stain_rgb: &dyn Fn(f32) -> [f32; 3], mesh: &mut Mesh) {
        let base = mesh.vertices.len() as u32;
        let at = |i: usize, j: usize| self.depth_m[j * self.nx + i];
        for j in 0..self.ny {
            for i in 0..self.nx {
                let k = j * self.nx + i;
                let (il, ir) = (i.saturating_sub(1), (i + 1).min(self.nx - 1));
                let (jl, jr) = (j.saturating_sub(1), (j + 1).min(self.ny - 1));
                let dzdx = -(at(ir, j) - at(il, j)) / (self.x(ir) - self.x(il));
                let dzdy = -(at(i, jr) - at(i, jl)) / (self.y(jr) - self.y(jl));
                let n = Vec3::new(-dzdx, -dzdy, 1.0).normalize();
                let s = self.stain[k];
                let c = if s > 0.0 {
                    let v = stain_rgb(self.value_si[k]);
                    [0, 1, 2].map(|q| soil_rgb[q] * (1.0 - 0.95 * s) + v[q] * 0.95 * s)
                } else {
                    soil_rgb
                };
                // Compacted soil reads darker the deeper it is pressed.
                let dark = 1.0 - (2.5 * self.depth_m[k]).min(0.35);
                mesh.push_vertex(
                    Vec3::new(self.x(i), self.y(j), -self.depth_m[k]),
                    n,
                    c.map(|v| v * dark),
                    Material::Lit,
                );
            }
        }
        let nx = self.nx as u32;
        for j in 0..self.ny as u32 - 1 {
            for i in 0..nx - 1 {
                let a = base + j * nx + i;
                mesh.indices
                    .extend_from_slice(&[a, a + 1, a + nx + 1, a, a + nx + 1, a + nx]);
            }
        }
    }
}

fn smooth(t: f32) -> f32 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The flat ground out to `extent_m` around the origin, with holes where the patches are.
pub fn ground_mesh(holes: &[Rect], extent_m: f32, centre: Vec3, rgb: [f32; 3], mesh: &mut Mesh) {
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
            sinkage_m: sinkage,
            halo_half_width_m: 0.2,
            value_si: 1.0,
        }
    }

    fn patch() -> Patch {
        Patch::new(Rect {
            x0: -1.0,
            y0: -0.4,
            x1: 3.0,
            y1: 0.4,
        })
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
