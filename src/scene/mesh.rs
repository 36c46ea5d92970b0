//! CPU triangle meshes and the few primitives the scene is made of (boxes, cylinders, tires,
//! arrows, spheres, flat strips), in f32 for the GPU.

use bytemuck::{Pod, Zeroable};
use glam::{Affine3A, Vec2, Vec3};

/// How a vertex is shaded (stored in the colour's alpha, read by `shaders/scene.wgsl`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Material {
    /// Sun, sky and shadow.
    Lit,
    /// Flat colour, for overlays that must read the same everywhere.
    Unlit,
    /// Lit, with the shader's soil texture and horizon haze (the ground).
    Ground,
    /// Flat colour, drawn almost opaque even where solids hide it (a rollover's polygon).
    Alarm,
}

impl Material {
    pub(crate) fn code(self) -> f32 {
        match self {
            Material::Lit => 1.0,
            Material::Unlit => 0.0,
            Material::Ground => 2.0,
            Material::Alarm => 3.0,
        }
    }
}

/// One vertex as the GPU reads it (see `VertexIn` in `shaders/common.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// Position in the world (m).
    pub position: [f32; 3],
    /// Unit normal, outwards.
    pub normal: [f32; 3],
    /// Linear RGB albedo and the material code.
    pub color: [f32; 4],
}

/// Whether a mesh is part of the world or an overlay drawn on top of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layer {
    /// Casts shadows, hides what is behind it.
    Solid,
    /// The ground and the soil: receives shadows, casts none (it would only shadow itself,
    /// and it covers the whole shadow map).
    Ground,
    /// Drawn normally, and faintly again where solids hide it; casts no shadow.
    Overlay,
    /// Translucent (flat colour, blended, no depth write), drawn after everything else
    /// except the x-ray pass; casts no shadow. The tipping illustration.
    Ghost,
}

/// A tire's drawn shape ([`Mesh::add_shaped_tire`]): one tire of a position (a dual pair is two).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ShapedTire {
    /// Outer radius (m).
    pub radius_m: f32,
    /// Section width of this one tire (m).
    pub width_m: f32,
    /// Where the sidewall meets the rim (m): the radius less the section height.
    pub rim_radius_m: f32,
    /// The contact flat's depth (m): the computed deflection.
    pub deflection_m: f32,
    /// The tread blocks' colour (tinted by the colour quantity) and the grooves'.
    pub tread_rgb: [f32; 3],
    pub groove_rgb: [f32; 3],
    /// The sidewalls' colour.
    pub side_rgb: [f32; 3],
    /// Turned about the axle (rad), the top towards +x: distance over rolling radius.
    pub turned_rad: f32,
    /// Tread blocks on each half of the tread, round the tire.
    pub blocks: u32,
    /// The side (+1: world +y, -1: -y) whose rim shows a hub, lug nuts and hand holes;
    /// `None` (the inner tire of a dual pair): plain rim discs.
    pub outboard: Option<f32>,
}

/// An indexed triangle list.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// The vertices.
    pub vertices: Vec<Vertex>,
    /// Three indices into `vertices` per triangle.
    pub indices: Vec<u32>,
    /// How the mesh is drawn.
    pub layer: Layer,
}

impl Mesh {
    /// An empty mesh of `layer`.
    pub fn new(layer: Layer) -> Self {
        Self {
            vertices: Vec::new(),
            indices: Vec::new(),
            layer,
        }
    }

    /// Triangles in the mesh.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    fn base(&self) -> u32 {
        self.vertices.len() as u32
    }

    pub(crate) fn push_vertex(
        &mut self,
        p: Vec3,
        n: Vec3,
        rgb: [f32; 3],
        material: Material,
    ) -> u32 {
        let i = self.base();
        self.vertices.push(Vertex {
            position: p.to_array(),
            normal: n.to_array(),
            color: [rgb[0], rgb[1], rgb[2], material.code()],
        });
        i
    }

    /// A flat quad `a b c d` (counter-clockwise seen from the side `n` points to).
    pub(crate) fn quad(&mut self, corners: [Vec3; 4], n: Vec3, rgb: [f32; 3], material: Material) {
        let i = self.base();
        for c in corners {
            self.push_vertex(c, n, rgb, material);
        }
        self.indices
            .extend_from_slice(&[i, i + 1, i + 2, i, i + 2, i + 3]);
    }

    /// An axis-aligned box in a local frame, placed by `world_from_local`.
    pub(crate) fn add_box(
        &mut self,
        world_from_local: Affine3A,
        min: Vec3,
        max: Vec3,
        rgb: [f32; 3],
        material: Material,
    ) {
        // Each face: its outward normal and its corners counter-clockwise seen from outside,
        // each corner choosing `max` (true) or `min` (false) per axis.
        const T: bool = true;
        const F: bool = false;
        const FACES: [(Vec3, [[bool; 3]; 4]); 6] = [
            (Vec3::X, [[T, F, F], [T, T, F], [T, T, T], [T, F, T]]),
            (Vec3::NEG_X, [[F, T, F], [F, F, F], [F, F, T], [F, T, T]]),
            (Vec3::Y, [[T, T, F], [F, T, F], [F, T, T], [T, T, T]]),
            (Vec3::NEG_Y, [[F, F, F], [T, F, F], [T, F, T], [F, F, T]]),
            (Vec3::Z, [[F, F, T], [T, F, T], [T, T, T], [F, T, T]]),
            (Vec3::NEG_Z, [[F, T, F], [T, T, F], [T, F, F], [F, F, F]]),
        ];
        let pick = |hi: bool, a: f32, b: f32| if hi { b } else { a };
        for (normal, corners) in FACES {
            let c = corners.map(|[x, y, z]| {
                world_from_local.transform_point3(Vec3::new(
                    pick(x, min.x, max.x),
                    pick(y, min.y, max.y),
                    pick(z, min.z, max.z),
                ))
            });
            let n = world_from_local
                .transform_vector3(normal)
                .normalize_or_zero();
            self.quad(c, n, rgb, material);
        }
    }

    /// A cylinder filling the box `min..max` of a local frame, axis along local z (the
    /// convention of [`crate::physics::ShapeKind::Cylinder`]); elliptical if the box is.
    pub(crate) fn add_cylinder_in_box(
        &mut self,
        world_from_local: Affine3A,
        min: Vec3,
        max: Vec3,
        rgb: [f32; 3],
        material: Material,
        segments: u32,
    ) {
        let centre = 0.5 * (min + max);
        let half = 0.5 * (max - min);
        let profile = |phi: f32| {
            let (s, c) = phi.sin_cos();
            (
                Vec3::new(centre.x + half.x * c, centre.y + half.y * s, 0.0),
                Vec3::new(c / half.x.max(1e-6), s / half.y.max(1e-6), 0.0).normalize_or_zero(),
            )
        };
        self.add_prism(
            world_from_local,
            min.z,
            max.z,
            segments,
            profile,
            rgb,
            material,
        );
    }

    /// Extrudes a closed profile in the local x-y plane from `z0` to `z1`, with flat caps.
    #[allow(clippy::too_many_arguments)]
    fn add_prism(
        &mut self,
        world_from_local: Affine3A,
        z0: f32,
        z1: f32,
        segments: u32,
        profile: impl Fn(f32) -> (Vec3, Vec3),
        rgb: [f32; 3],
        material: Material,
    ) {
        let tau = std::f32::consts::TAU;
        let p = |v: Vec3| world_from_local.transform_point3(v);
        let nv = |v: Vec3| world_from_local.transform_vector3(v).normalize_or_zero();
        let ring: Vec<(Vec3, Vec3)> = (0..segments)
            .map(|k| profile(tau * k as f32 / segments as f32))
            .collect();
        let side = self.base();
        for &(q, n) in &ring {
            self.push_vertex(p(q + Vec3::Z * z0), nv(n), rgb, material);
            self.push_vertex(p(q + Vec3::Z * z1), nv(n), rgb, material);
        }
        for k in 0..segments {
            let a = side + 2 * k;
            let b = side + 2 * ((k + 1) % segments);
            self.indices
                .extend_from_slice(&[a, b, b + 1, a, b + 1, a + 1]);
        }
        for (z, n) in [(z0, Vec3::NEG_Z), (z1, Vec3::Z)] {
            let centre: Vec3 = ring.iter().map(|r| r.0).sum::<Vec3>() / segments as f32;
            let c = self.push_vertex(p(centre + Vec3::Z * z), nv(n), rgb, material);
            let first = self.base();
            for &(q, _) in &ring {
                self.push_vertex(p(q + Vec3::Z * z), nv(n), rgb, material);
            }
            for k in 0..segments {
                let (a, b) = (first + k, first + (k + 1) % segments);
                if n.z > 0.0 {
                    self.indices.extend_from_slice(&[c, a, b]);
                } else {
                    self.indices.extend_from_slice(&[c, b, a]);
                }
            }
        }
    }

    /// A tire: a cylinder of radius `radius_m` and width `width_m` whose axis is the world's
    /// y through `centre`, flattened at the bottom to `radius_m - deflection_m` (the elastic
    /// contact flat), with a grey rim disc on both sides.
    pub fn add_tire(
        &mut self,
        centre: Vec3,
        radius_m: f32,
        width_m: f32,
        deflection_m: f32,
        tread_rgb: [f32; 3],
        segments: u32,
    ) {
        self.add_tire_turned(
            centre,
            radius_m,
            width_m,
            deflection_m,
            tread_rgb,
            segments,
            None,
        );
    }

    /// [`Mesh::add_tire`]; with `turned_rad`, five dark spokes on each rim disc, turned by that
    /// angle about the axle (positive: the top moves towards +x, rolling forward), so that the
    /// wheel is seen to roll.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn add_tire_turned(
        &mut self,
        centre: Vec3,
        radius_m: f32,
        width_m: f32,
        deflection_m: f32,
        tread_rgb: [f32; 3],
        segments: u32,
        turned_rad: Option<f32>,
    ) {
        let flat = (radius_m - deflection_m.max(0.0)).max(0.2 * radius_m);
        // Local frame: x forward, y = -(world z) so the profile lies in world x-z, z = world y.
        let world_from_local = Affine3A::from_cols(
            Vec3::X.into(),
            Vec3::NEG_Z.into(),
            Vec3::Y.into(),
            centre.into(),
        );
        let profile = move |phi: f32| {
            let (s, c) = phi.sin_cos();
            let mut q = Vec3::new(radius_m * c, radius_m * s, 0.0);
            let mut n = Vec3::new(c, s, 0.0);
            // Local +y is world down: clip the bottom to the flat.
            if q.y > flat {
                q.y = flat;
                n = Vec3::Y;
            }
            (q, n)
        };
        let hw = 0.5 * width_m;
        self.add_prism(
            world_from_local,
            -hw,
            hw,
            segments,
            profile,
            tread_rgb,
            Material::Lit,
        );
        let rim = [0.62, 0.63, 0.66];
        for side in [-1.0f32, 1.0] {
            let off = Vec3::Y * side * (hw + 0.004);
            let local = Affine3A::from_cols(
                Vec3::X.into(),
                Vec3::NEG_Z.into(),
                Vec3::Y.into(),
                (centre + off).into(),
            );
            let r = 0.55 * radius_m;
            let disc = move |phi: f32| {
                let (s, c) = phi.sin_cos();
                (Vec3::new(r * c, r * s, 0.0), Vec3::new(c, s, 0.0))
            };
            self.add_prism(local, -0.003, 0.003, 20, disc, rim, Material::Lit);
            if let Some(angle) = turned_rad {
                let hub = centre + Vec3::Y * side * (hw + 0.012);
                for k in 0..5 {
                    let a = angle + std::f32::consts::TAU * k as f32 / 5.0;
                    let dir = Vec3::new(a.sin(), 0.0, a.cos());
                    self.add_bar(
                        hub + dir * 0.08 * radius_m,
                        hub + dir * (r - 0.02),
                        0.035,
                        [0.03, 0.03, 0.035],
                        Material::Lit,
                    );
                }
                // The tread: a pale block on the tire's side, turning with it.
                let dir = Vec3::new(angle.sin(), 0.0, angle.cos());
                let at = centre + Vec3::Y * side * (hw + 0.006) + dir * (0.85 * radius_m);
                self.add_marker(at, 0.06, [0.85, 0.85, 0.8], Material::Lit);
            }
        }
    }

    /// A shaped tire ([`ShapedTire`]) about an axle along the world's y through `centre`:
    /// rounded sidewalls from the rim's bead out to the shoulders, a tread of staggered blocks
    /// (`tread_rgb`) and grooves (`groove_rgb`), turned by `turned_rad` (the top towards +x),
    /// flattened at the bottom to `radius_m - deflection_m` as [`Mesh::add_tire`]; on each side
    /// a rim with a hub, lug nuts and hand holes, turning with it.
    pub(crate) fn add_shaped_tire(&mut self, centre: Vec3, t: &ShapedTire) {
        let tau = std::f32::consts::TAU;
        let (r, w) = (t.radius_m, t.width_m);
        let rim_r = t.rim_radius_m.clamp(0.3 * r, 0.92 * r);
        let sh = r - rim_r;
        let groove = (0.12 * sh).min(0.02);
        let flat = (r - t.deflection_m.max(0.0)).max(0.2 * r);
        let segments = 2 * t.blocks.max(4);
        let dir = |a: f32| Vec3::new(a.sin(), 0.0, a.cos());
        let tangent = |a: f32| Vec3::new(a.cos(), 0.0, -a.sin());
        // A profile point (radius, axial) at angle `a`, clipped to the contact flat.
        let place = |rho: f32, y: f32, a: f32, n: Vec3| {
            let mut p = centre + dir(a) * rho + Vec3::Y * y;
            let mut n = n;
            if p.z < centre.z - flat {
                p.z = centre.z - flat;
                n = Vec3::NEG_Z;
            }
            (p, n)
        };
        let side = t.side_rgb;
        for k in 0..segments {
            let a0 = t.turned_rad + tau * k as f32 / segments as f32;
            let a1 = t.turned_rad + tau * (k + 1) as f32 / segments as f32;
            let left_block = k % 2 == 0;
            let radius_of = |block: bool| if block { r } else { r - groove };
            let colour_of = |block: bool| if block { t.tread_rgb } else { t.groove_rgb };
            let (rl, rr) = (radius_of(left_block), radius_of(!left_block));
            // (radius, axial, colour of the strip from this point to the next)
            let profile = [
                (rim_r, -0.42 * w, side),
                (rim_r + 0.4 * sh, -0.5 * w, side),
                (r - 0.25 * sh, -0.47 * w, colour_of(left_block)),
                (rl, -0.36 * w, colour_of(left_block)),
                (rl, 0.0, t.groove_rgb),
                (rr, 0.0, colour_of(!left_block)),
                (rr, 0.36 * w, colour_of(!left_block)),
                (r - 0.25 * sh, 0.47 * w, side),
                (rim_r + 0.4 * sh, 0.5 * w, side),
                (rim_r, 0.42 * w, side),
            ];
            let inside = Vec2::new(0.5 * (rim_r + r), 0.0);
            for pair in profile.windows(2) {
                let (p, q) = (pair[0], pair[1]);
                let (pa, pb) = (Vec2::new(p.0, p.1), Vec2::new(q.0, q.1));
                let d = pb - pa;
                let mut n2 = Vec2::new(d.y, -d.x).normalize_or_zero();
                let towards = 0.5 * (pa + pb) - inside;
                if n2.dot(towards).abs() < 1e-6 {
                    // The step between the two halves of the tread faces the lower half.
                    n2 = Vec2::new(0.0, (p.0 - q.0).signum());
                } else if n2.dot(towards) < 0.0 {
                    n2 = -n2;
                }
                let normal = |a: f32| dir(a) * n2.x + Vec3::Y * n2.y;
                let corners = [(pa, a0), (pa, a1), (pb, a1), (pb, a0)]
                    .map(|(v, a)| place(v.x, v.y, a, normal(a)));
                let i = self.base();
                for (pos, n) in corners {
                    self.push_vertex(pos, n, p.2, Material::Lit);
                }
                self.indices
                    .extend_from_slice(&[i, i + 1, i + 2, i, i + 2, i + 3]);
            }
            // The blocks' leading and trailing faces at the angle a1, where each half steps.
            for (y0, y1, block_here) in [(-0.36 * w, 0.0, left_block), (0.0, 0.36 * w, !left_block)]
            {
                let (r_here, r_next) = (radius_of(block_here), radius_of(!block_here));
                let n = if block_here {
                    tangent(a1)
                } else {
                    -tangent(a1)
                };
                let corners = [
                    place(r_here, y0, a1, n),
                    place(r_here, y1, a1, n),
                    place(r_next, y1, a1, n),
                    place(r_next, y0, a1, n),
                ];
                let i = self.base();
                for (pos, nn) in corners {
                    self.push_vertex(pos, nn, t.groove_rgb, Material::Lit);
                }
                self.indices
                    .extend_from_slice(&[i, i + 1, i + 2, i, i + 2, i + 3]);
            }
        }
        self.add_rims(centre, t, rim_r);
    }

    /// The rim's discs on both sides; on the outboard side (`t.outboard`) with a hub, lug nuts
    /// and hand holes, turning with the tire (the inboard side is seen only from afar).
    fn add_rims(&mut self, centre: Vec3, t: &ShapedTire, rim_r: f32) {
        let face = 0.41 * t.width_m;
        let rim_rgb = [0.62, 0.63, 0.66];
        let hub_rgb = [0.35, 0.36, 0.38];
        let dark = [0.03, 0.03, 0.035];
        // Local z is world y (the axle).
        let local = Affine3A::from_cols(
            Vec3::X.into(),
            Vec3::NEG_Z.into(),
            Vec3::Y.into(),
            centre.into(),
        );
        let disc = |r: f32, z0: f32, z1: f32| (Vec3::new(-r, -r, z0), Vec3::new(r, r, z1));
        let (a, b) = disc(rim_r, -face, face);
        // One prism for both discs: its caps are the rim faces, inside the tire's beads.
        self.add_cylinder_in_box(local, a, b, rim_rgb, Material::Lit, 16);
        let Some(side) = t.outboard else {
            return;
        };
        let (h0, h1) = if side > 0.0 {
            (face, face + 0.035)
        } else {
            (-face - 0.035, -face)
        };
        let (a, b) = disc(0.42 * rim_r, h0, h1);
        self.add_cylinder_in_box(local, a, b, hub_rgb, Material::Lit, 10);
        let lug_face = centre + Vec3::Y * side * (face + 0.035);
        let tau = std::f32::consts::TAU;
        for k in 0..5 {
            let a = t.turned_rad + tau * k as f32 / 5.0;
            let d = Vec3::new(a.sin(), 0.0, a.cos());
            let at = lug_face + d * 0.28 * rim_r;
            let e = Vec3::splat(0.016);
            let out = Vec3::Y * side * 0.016;
            self.add_box(
                Affine3A::IDENTITY,
                (at - e).min(at + e + out),
                (at - e).max(at + e + out),
                [0.8, 0.8, 0.78],
                Material::Lit,
            );
        }
        let n = Vec3::Y * side;
        for k in 0..5 {
            let a = t.turned_rad + tau * (k as f32 + 0.5) / 5.0;
            let (d, across) = (
                Vec3::new(a.sin(), 0.0, a.cos()),
                Vec3::new(a.cos(), 0.0, -a.sin()),
            );
            let at = centre + n * (face + 0.002) + d * 0.7 * rim_r;
            let (u, v) = (d * 0.12 * rim_r, across * 0.09 * rim_r);
            self.quad(
                [at - u - v, at + u - v, at + u + v, at - u + v],
                n,
                dark,
                Material::Lit,
            );
        }
    }

    /// A straight bar of square section `thickness_m` from `a` to `b`.
    pub(crate) fn add_bar(
        &mut self,
        a: Vec3,
        b: Vec3,
        thickness_m: f32,
        rgb: [f32; 3],
        material: Material,
    ) {
        let d = b - a;
        let len = d.length();
        if len < 1e-6 {
            return;
        }
        let x = d / len;
        let helper = if x.z.abs() < 0.9 { Vec3::Z } else { Vec3::X };
        let y = helper.cross(x).normalize();
        let z = x.cross(y);
        let world_from_local = Affine3A::from_cols(x.into(), y.into(), z.into(), a.into());
        let h = 0.5 * thickness_m;
        self.add_box(
            world_from_local,
            Vec3::new(0.0, -h, -h),
            Vec3::new(len, h, h),
            rgb,
            material,
        );
    }

    /// An arrow from `tail` to `head` with a pyramid tip.
    pub(crate) fn add_arrow(&mut self, tail: Vec3, head: Vec3, thickness_m: f32, rgb: [f32; 3]) {
        let d = head - tail;
        let len = d.length();
        if len < 1e-4 {
            return;
        }
        let dir = d / len;
        let tip_len = (4.0 * thickness_m).min(0.5 * len);
        let neck = head - dir * tip_len;
        self.add_bar(tail, neck, thickness_m, rgb, Material::Unlit);
        let helper = if dir.z.abs() < 0.9 { Vec3::Z } else { Vec3::X };
        let u = helper.cross(dir).normalize() * 1.5 * thickness_m;
        let v = dir.cross(u);
        let base = [neck + u + v, neck - u + v, neck - u - v, neck + u - v];
        for k in 0..4 {
            let (a, b) = (base[k], base[(k + 1) % 4]);
            let n = (a - head).cross(b - head).normalize_or_zero();
            let i = self.push_vertex(head, n, rgb, Material::Unlit);
            self.push_vertex(a, n, rgb, Material::Unlit);
            self.push_vertex(b, n, rgb, Material::Unlit);
            self.indices.extend_from_slice(&[i, i + 1, i + 2]);
        }
        self.quad(base, -dir, rgb, Material::Unlit);
    }

    /// An octahedron: a cheap marker that reads from every side.
    pub(crate) fn add_marker(
        &mut self,
        at: Vec3,
        radius_m: f32,
        rgb: [f32; 3],
        material: Material,
    ) {
        let axes = [Vec3::X, Vec3::Y, Vec3::NEG_X, Vec3::NEG_Y];
        for pole in [Vec3::Z, Vec3::NEG_Z] {
            for k in 0..4 {
                let (a, b) = (axes[k], axes[(k + 1) % 4]);
                let (a, b) = if pole.z > 0.0 { (a, b) } else { (b, a) };
                let n = (a + b + pole).normalize();
                let i = self.push_vertex(at + pole * radius_m, n, rgb, material);
                self.push_vertex(at + a * radius_m, n, rgb, material);
                self.push_vertex(at + b * radius_m, n, rgb, material);
                self.indices.extend_from_slice(&[i, i + 1, i + 2]);
            }
        }
    }

    /// A flat ribbon on the plane `z` along the polyline `points` (closed if `closed`).
    pub(crate) fn add_ribbon(
        &mut self,
        points: &[Vec3],
        width_m: f32,
        closed: bool,
        rgb: [f32; 3],
        material: Material,
    ) {
        let n = points.len();
        let segments = if closed { n } else { n.saturating_sub(1) };
        for k in 0..segments {
            let (a, b) = (points[k], points[(k + 1) % n]);
            let d = (b - a).normalize_or_zero();
            let side = Vec3::new(-d.y, d.x, 0.0) * (0.5 * width_m);
            let (a, b) = (a - d * 0.5 * width_m, b + d * 0.5 * width_m);
            self.quad(
                [a - side, b - side, b + side, a + side],
                Vec3::Z,
                rgb,
                material,
            );
        }
    }

    /// A flat ring on the ground around `centre`.
    pub(crate) fn add_ring(&mut self, centre: Vec3, radius_m: f32, width_m: f32, rgb: [f32; 3]) {
        let pts: Vec<Vec3> = (0..24)
            .map(|k| {
                let a = std::f32::consts::TAU * k as f32 / 24.0;
                centre + Vec3::new(a.cos(), a.sin(), 0.0) * radius_m
            })
            .collect();
        self.add_ribbon(&pts, width_m, true, rgb, Material::Unlit);
    }

    /// Appends another mesh (same layer assumed by the caller).
    pub fn append(&mut self, other: &Mesh) {
        let base = self.base();
        self.vertices.extend_from_slice(&other.vertices);
        self.indices.extend(other.indices.iter().map(|i| i + base));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_has_twelve_triangles_with_outward_normals() {
        let mut m = Mesh::new(Layer::Solid);
        m.add_box(
            Affine3A::IDENTITY,
            Vec3::ZERO,
            Vec3::ONE,
            [1.0; 3],
            Material::Lit,
        );
        assert_eq!(m.triangle_count(), 12);
        for tri in m.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| Vec3::from(m.vertices[tri[k] as usize].position));
            let winding = (b - a).cross(c - a).normalize();
            let n = Vec3::from(m.vertices[tri[0] as usize].normal);
            assert!(winding.dot(n) > 0.99, "winding {winding} vs normal {n}");
            let centre = (a + b + c) / 3.0 - Vec3::splat(0.5);
            assert!(centre.dot(n) > 0.0, "normal points inwards");
        }
    }

    fn shaped(deflection_m: f32, outboard: Option<f32>) -> Mesh {
        let mut m = Mesh::new(Layer::Solid);
        m.add_shaped_tire(
            Vec3::new(0.0, 0.0, 0.4),
            &ShapedTire {
                radius_m: 0.4,
                width_m: 0.23,
                rim_radius_m: 0.25,
                deflection_m,
                tread_rgb: [0.6, 0.5, 0.1],
                groove_rgb: [0.01; 3],
                side_rgb: [0.05; 3],
                turned_rad: 0.3,
                blocks: 16,
                outboard,
            },
        );
        m
    }

    #[test]
    fn shaped_tire_is_flattened_round_and_within_its_section() {
        let m = shaped(0.05, Some(1.0));
        let z: Vec<f32> = m.vertices.iter().map(|v| v.position[2]).collect();
        let lowest = z.iter().copied().fold(f32::INFINITY, f32::min);
        let highest = z.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        assert!((lowest - 0.05).abs() < 1e-5, "lowest {lowest}");
        // The top of the tread: the radius, at the nearest segment's angle (32 round it).
        let nearest = (0.5 * std::f32::consts::TAU / 32.0).cos();
        assert!(
            highest <= 0.8 + 1e-5 && highest >= 0.4 + 0.4 * nearest,
            "highest {highest}"
        );
        for v in &m.vertices {
            let p = Vec3::from(v.position);
            let n = Vec3::from(v.normal);
            assert!(p.is_finite() && (n.length() - 1.0).abs() < 1e-4, "{v:?}");
            // The tread within its width; the hub and lug nuts outboard, a few cm proud.
            assert!(p.y.abs() <= 0.5 * 0.23 + 1e-5 || p.y > 0.0 && p.y < 0.5 * 0.23 + 0.07);
        }
        assert!(
            m.triangle_count() < 1200,
            "{} triangles",
            m.triangle_count()
        );
    }

    #[test]
    fn shaped_tire_has_blocks_and_grooves_and_a_hub_only_outboard() {
        let m = shaped(0.0, None);
        let tread = m.vertices.iter().filter(|v| v.color[0] == 0.6).count();
        let groove = m.vertices.iter().filter(|v| v.color[0] == 0.01).count();
        assert!(
            tread > 100 && groove > 100,
            "tread {tread}, groove {groove}"
        );
        let outboard = shaped(0.0, Some(-1.0));
        let most_out = |m: &Mesh| m.vertices.iter().map(|v| v.position[1]).fold(0.0, f32::min);
        assert!(most_out(&outboard) < most_out(&m) - 0.02, "no hub on -y");
    }

    #[test]
    fn shaped_tire_turns_its_tread_and_repeats_after_one_block_pitch() {
        let at = |turned_rad: f32| {
            let mut m = Mesh::new(Layer::Solid);
            let t = ShapedTire {
                radius_m: 0.4,
                width_m: 0.23,
                rim_radius_m: 0.25,
                deflection_m: 0.0,
                tread_rgb: [0.6, 0.5, 0.1],
                groove_rgb: [0.01; 3],
                side_rgb: [0.05; 3],
                turned_rad,
                blocks: 16,
                outboard: None,
            };
            m.add_shaped_tire(Vec3::ZERO, &t);
            // The tread blocks' top corners, sorted.
            let mut top: Vec<[i64; 3]> = m
                .vertices
                .iter()
                .filter(|v| v.color[0] == 0.6 && Vec3::from(v.position).length() > 0.399)
                .map(|v| v.position.map(|c| (c * 1e4).round() as i64))
                .collect();
            top.sort();
            top
        };
        let pitch = std::f32::consts::TAU / 16.0;
        assert_eq!(at(0.0), at(pitch), "one block pitch on: the same tread");
        // (Half a pitch swaps the staggered halves onto the same corners: a quarter.)
        assert_ne!(
            at(0.0),
            at(0.25 * pitch),
            "a quarter pitch: the blocks moved"
        );
    }

    #[test]
    fn tire_is_flattened_to_its_deflection() {
        let mut m = Mesh::new(Layer::Solid);
        let centre = Vec3::new(0.0, 0.0, 0.4);
        m.add_tire(centre, 0.4, 0.2, 0.05, [0.1; 3], 48);
        let lowest = m
            .vertices
            .iter()
            .map(|v| v.position[2])
            .fold(f32::INFINITY, f32::min);
        // Rim discs sit well above the flat; the tread bottom is at the flat.
        assert!((lowest - (0.4 - 0.35)).abs() < 1e-5, "lowest {lowest}");
    }
}
