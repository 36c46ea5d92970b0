//! Interference: poses whose boom would intersect the truck's parts (cab, body, frame...), the
//! ground, or itself, on the geometry the renderer draws (each `Solid`'s box, or the cylinder
//! filling it, posed by [`physics::kinematics::forward`](crate::physics::kinematics::forward)).
//!
//! Pairs checked: every boom link against every truck part and against the ground (the
//! half-space z <= 0), and every pair of links at least three joints apart in the chain (e.g.
//! the bucket against the turntable or the riser). Not checked: links one or two joints apart
//! (neighbours share a joint; links two apart meet across a short middle link, e.g. the lower
//! boom's heel pinned to the riser sits on the turntable in the drawn boxes of the paper
//! preset), the turntable (the first link) against the part it stands on (any part whose box
//! contains the turntable mount, within 2 cm), and parts against each other. The exact test is parry3d's `intersection_test` (touching counts as
//! intersecting); cylinders are parry cylinders of radius min(half width, half depth) turned
//! onto the box's z axis.
//!
//! Bulk test over theta1 (`Interference::link_theta1_masks`), valid when the first link turns
//! about the truck's upward vertical through the mount (the reference layout; otherwise every pose is
//! tested directly): turning about the vertical keeps each point's height and distance from the
//! axis and adds theta1 to its bearing. Each link is covered by a few bounding spheres; a sphere
//! can meet a part's box only at heights, radii and bearings inside the box's own (expanded by
//! the sphere radius, and by asin(r / rho) in bearing), so the theta1 values where it can meet
//! the box form at most a few intervals, found in closed form. Only grid values inside them get
//! the exact test. The ground and link-link pairs do not depend on theta1 at all, so they are
//! tested once per outer pose. This is exact (not an approximation): the sphere stage only ever
//! skips pairs that cannot touch; a test checks it against the per-pose test.

use glam::{DAffine3, DQuat, DVec2, DVec3, Quat};
use parry3d::math::Pose;
use parry3d::query::intersection_test;
use parry3d::shape::{Cuboid, Cylinder, HalfSpace, Shape};

use crate::physics::kinematics::BoomState;
use crate::physics::{Joint, Machine, PoseVar, ShapeKind, Solid};

/// Bits per theta1 mask word.
pub(crate) const WORD: usize = 64;

/// Spheres are grown by this much (m) so that f32 rounding in the exact test can never turn a
/// skipped pair into a hit.
const SPHERE_SLACK_M: f64 = 1e-4;

/// A solid as parry sees it.
struct Collider {
    shape: Box<dyn Shape>,
    /// The shape's frame in its owner's frame (box centre, cylinder axis turned onto z).
    owner_from_shape: DAffine3,
    /// Bounding spheres in the owner's frame: centre, radius.
    spheres: Vec<(DVec3, f64)>,
}

fn collider(s: &Solid) -> Collider {
    let half = 0.5 * (s.box_max - s.box_min);
    let centre = 0.5 * (s.box_max + s.box_min);
    let (shape, turn): (Box<dyn Shape>, DQuat) = match s.shape {
        ShapeKind::Box => (Box::new(Cuboid::new(half.as_vec3())), DQuat::IDENTITY),
        ShapeKind::Cylinder => (
            Box::new(Cylinder::new(half.z as f32, half.x.min(half.y) as f32)),
            // parry's cylinder axis is y; ours is the box's z.
            DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2),
        ),
    };
    // Cover long boxes with several spheres along the longest side.
    let mut dims = [(half.x, 0), (half.y, 1), (half.z, 2)];
    dims.sort_by(|a, b| b.0.total_cmp(&a.0));
    let pieces = ((dims[0].0 / dims[1].0.max(1e-3)).ceil() as usize).clamp(1, 16);
    let mut spheres = Vec::with_capacity(pieces);
    for p in 0..pieces {
        let mut c = centre;
        let mut h = half;
        let axis = dims[0].1;
        let len = 2.0 * half[axis] / pieces as f64;
        c[axis] = s.box_min[axis] + (p as f64 + 0.5) * len;
        h[axis] = 0.5 * len;
        spheres.push((c, h.length() + SPHERE_SLACK_M));
    }
    Collider {
        shape,
        owner_from_shape: DAffine3::from_rotation_translation(turn, centre),
        spheres,
    }
}

fn to_pose(a: &DAffine3) -> Pose {
    let (_, rot, t) = a.to_scale_rotation_translation();
    let q: Quat = rot.normalize().as_quat();
    Pose::from_parts(t.as_vec3(), q)
}

/// A truck part as an obstacle: the exact collider and, for the bulk test, its box seen from
/// the turntable axis.
struct Obstacle {
    collider: Collider,
    box_min: DVec3,
    box_max: DVec3,
    /// Distance range from the axis to the box footprint.
    rho_min: f64,
    rho_max: f64,
    /// Bearing interval of the footprint seen from the axis (`None`: the axis passes through it).
    bearing: Option<(f64, f64)>,
}

/// Who collided with whom, for reports.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairName {
    /// One body (a truck part, a boom link or `ground`).
    pub a: String,
    /// The other.
    pub b: String,
}

/// The interference model of one machine.
pub struct Interference {
    links: Vec<Collider>,
    link_names: Vec<String>,
    obstacles: Vec<Obstacle>,
    obstacle_names: Vec<String>,
    ground: HalfSpace,
    /// `(link, obstacle)` pairs not checked.
    excluded: Vec<(usize, usize)>,
    /// Link pairs at least three joints apart.
    link_pairs: Vec<(usize, usize)>,
    /// Turntable axis position when the bulk theta1 test applies.
    axis_xy: Option<DVec2>,
}

fn wrap_pi(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let mut x = a % t;
    if x > std::f64::consts::PI {
        x -= t;
    } else if x <= -std::f64::consts::PI {
        x += t;
    }
    x
}

impl Interference {
    /// The interference checker of a machine: its parts, links and ground, with the pairs that
    /// touch at the neutral pose left out.
    pub fn new(machine: &Machine) -> Interference {
        let boom = &machine.boom;
        let axis_xy = match boom.links.first().map(|l| (&l.joint, l.origin_in_parent)) {
            Some((
                Joint::Revolute {
                    axis,
                    var: PoseVar::Theta1,
                    ..
                },
                origin,
            )) if axis.normalize().z > 1.0 - 1e-12 => {
                Some((boom.mount_in_truck + origin).truncate())
            }
            _ => None,
        };
        let pivot = axis_xy.unwrap_or(DVec2::ZERO);
        let obstacles = machine
            .parts
            .iter()
            .map(|p| {
                let corners = [
                    DVec2::new(p.box_min.x, p.box_min.y),
                    DVec2::new(p.box_max.x, p.box_min.y),
                    DVec2::new(p.box_max.x, p.box_max.y),
                    DVec2::new(p.box_min.x, p.box_max.y),
                ];
                let clamp = pivot.clamp(p.box_min.truncate(), p.box_max.truncate());
                let rho_min = (clamp - pivot).length();
                let rho_max = corners
                    .iter()
                    .map(|c| (*c - pivot).length())
                    .fold(0.0, f64::max);
                let bearing = (rho_min > 0.0).then(|| {
                    let centre = 0.5 * (p.box_min + p.box_max).truncate() - pivot;
                    let phi_c = centre.y.atan2(centre.x);
                    let (mut lo, mut hi) = (0.0f64, 0.0f64);
                    for c in corners {
                        let d = c - pivot;
                        let delta = wrap_pi(d.y.atan2(d.x) - phi_c);
                        lo = lo.min(delta);
                        hi = hi.max(delta);
                    }
                    (phi_c + lo, phi_c + hi)
                });
                Obstacle {
                    collider: collider(p),
                    box_min: p.box_min,
                    box_max: p.box_max,
                    rho_min,
                    rho_max,
                    bearing,
                }
            })
            .collect();
        let mount = boom.mount_in_truck;
        let excluded = machine
            .parts
            .iter()
            .enumerate()
            .filter(|(_, p)| {
                let slack = DVec3::splat(0.02);
                mount.cmpge(p.box_min - slack).all() && mount.cmple(p.box_max + slack).all()
            })
            .map(|(i, _)| (0, i))
            .collect();
        let n = boom.links.len();
        let link_pairs = (0..n)
            .flat_map(|a| (a + 3..n).map(move |b| (a, b)))
            .collect();
        Interference {
            links: boom.links.iter().map(|l| collider(&l.solid)).collect(),
            link_names: boom.links.iter().map(|l| l.solid.name.clone()).collect(),
            obstacles,
            obstacle_names: machine.parts.iter().map(|p| p.name.clone()).collect(),
            ground: HalfSpace::new(glam::Vec3::Z),
            excluded,
            link_pairs,
            axis_xy,
        }
    }

    /// The turntable axis (through this point, along +z) when the bulk theta1 test applies.
    pub(crate) fn axis_xy(&self) -> Option<DVec2> {
        self.axis_xy
    }

    /// Whether the bulk theta1 test applies (else [`Self::link_theta1_masks`] tests every pose).
    pub(crate) fn has_bulk_theta1(&self) -> bool {
        self.axis_xy.is_some()
    }

    fn n_obstacles(&self) -> usize {
        self.obstacles.len() + 1
    }

    /// Number of pairs (ids `0..n_pairs`): link x (parts, ground), then link pairs.
    pub(crate) fn n_pairs(&self) -> usize {
        self.links.len() * self.n_obstacles() + self.link_pairs.len()
    }

    pub(crate) fn pair_name(&self, id: usize) -> PairName {
        let per = self.n_obstacles();
        if id < self.links.len() * per {
            let (l, o) = (id / per, id % per);
            let b = if o < self.obstacles.len() {
                self.obstacle_names[o].clone()
            } else {
                "ground".into()
            };
            PairName {
                a: self.link_names[l].clone(),
                b,
            }
        } else {
            let (a, b) = self.link_pairs[id - self.links.len() * per];
            PairName {
                a: self.link_names[a].clone(),
                b: self.link_names[b].clone(),
            }
        }
    }

    /// Names of the pairs that are never checked, for the docs and the summary.
    pub(crate) fn excluded_pairs(&self) -> Vec<PairName> {
        let mut out: Vec<PairName> = self
            .excluded
            .iter()
            .map(|&(l, o)| PairName {
                a: self.link_names[l].clone(),
                b: self.obstacle_names[o].clone(),
            })
            .collect();
        for a in 0..self.links.len() {
            for b in a + 1..(a + 3).min(self.links.len()) {
                out.push(PairName {
                    a: self.link_names[a].clone(),
                    b: self.link_names[b].clone(),
                });
            }
        }
        out
    }

    fn link_vs_obstacle(&self, link: usize, truck_from_link: &DAffine3, o: usize) -> bool {
        let c = &self.links[link];
        let pose = to_pose(&(*truck_from_link * c.owner_from_shape));
        let (shape, at): (&dyn Shape, Pose) = if o < self.obstacles.len() {
            let ob = &self.obstacles[o].collider;
            (ob.shape.as_ref(), to_pose(&ob.owner_from_shape))
        } else {
            (&self.ground, Pose::IDENTITY)
        };
        // Pairs parry cannot test are counted as interfering: never pass an unchecked pose.
        intersection_test(&pose, c.shape.as_ref(), &at, shape)
            .map(|r| r.intersecting)
            .unwrap_or(true)
    }

    fn link_vs_link(&self, a: usize, fa: &DAffine3, b: usize, fb: &DAffine3) -> bool {
        let (ca, cb) = (&self.links[a], &self.links[b]);
        let near = ca.spheres.iter().any(|(pa, ra)| {
            let pa = fa.transform_point3(*pa);
            cb.spheres
                .iter()
                .any(|(pb, rb)| (fb.transform_point3(*pb) - pa).length() <= ra + rb)
        });
        if !near {
            return false;
        }
        let pa = to_pose(&(*fa * ca.owner_from_shape));
        let pb = to_pose(&(*fb * cb.owner_from_shape));
        intersection_test(&pa, ca.shape.as_ref(), &pb, cb.shape.as_ref())
            .map(|r| r.intersecting)
            .unwrap_or(true)
    }

    fn sphere_near_box(c: DVec3, r: f64, lo: DVec3, hi: DVec3) -> bool {
        (c.clamp(lo, hi) - c).length() <= r
    }

    fn sphere_near_obstacle(&self, c: DVec3, r: f64, o: usize) -> bool {
        if o < self.obstacles.len() {
            let ob = &self.obstacles[o];
            Self::sphere_near_box(c, r, ob.box_min, ob.box_max)
        } else {
            c.z - r <= 0.0
        }
    }

    fn is_excluded(&self, link: usize, o: usize) -> bool {
        o < self.obstacles.len() && self.excluded.contains(&(link, o))
    }

    /// The pairs that interfere at one posed boom (ids as `Self::pair_name`).
    pub fn pose_hits(&self, boom: &BoomState) -> Vec<usize> {
        let per = self.n_obstacles();
        let mut hits = Vec::new();
        for (k, f) in boom.truck_from_link.iter().enumerate() {
            for o in 0..per {
                if self.is_excluded(k, o) {
                    continue;
                }
                let near = self.links[k]
                    .spheres
                    .iter()
                    .any(|(c, r)| self.sphere_near_obstacle(f.transform_point3(*c), *r, o));
                if near && self.link_vs_obstacle(k, f, o) {
                    hits.push(k * per + o);
                }
            }
        }
        for (i, &(a, b)) in self.link_pairs.iter().enumerate() {
            let (fa, fb) = (&boom.truck_from_link[a], &boom.truck_from_link[b]);
            if self.link_vs_link(a, fa, b, fb) {
                hits.push(self.links.len() * per + i);
            }
        }
        hits
    }

    /// Links whose pose (and so whose interference) changes with each outer variable: link `k`
    /// depends on the variables of joints `0..=k`.
    pub(crate) fn link_vars(machine: &Machine) -> Vec<Vec<PoseVar>> {
        let mut acc: Vec<PoseVar> = Vec::new();
        machine
            .boom
            .links
            .iter()
            .map(|l| {
                if let Joint::Revolute { var, .. } | Joint::Prismatic { var, .. } = l.joint {
                    if !acc.contains(&var) {
                        acc.push(var);
                    }
                }
                acc.clone()
            })
            .collect()
    }

    /// Marks in `mask` the theta1 grid indices in `[a, b] + 2 pi k` (radians).
    fn mark_bearings(theta1: &[f64], a: f64, b: f64, mask: &mut [u64]) {
        let n = theta1.len();
        let (lo, hi) = (theta1[0], theta1[n - 1]);
        let step = if n > 1 { theta1[1] - theta1[0] } else { 1.0 };
        let tau = std::f64::consts::TAU;
        let k0 = ((lo - b) / tau).floor() as i64;
        let k1 = ((hi - a) / tau).ceil() as i64;
        for k in k0..=k1 {
            let (x, y) = (a + k as f64 * tau, b + k as f64 * tau);
            if y < lo || x > hi {
                continue;
            }
            let j0 = (((x - lo) / step).ceil().max(0.0)) as usize;
            let j1 = (((y - lo) / step).floor().max(0.0) as usize).min(n - 1);
            for j in j0..=j1 {
                mask[j / WORD] |= 1 << (j % WORD);
            }
            // The last value may sit off the uniform spacing (a short last step).
            if x <= hi && hi <= y {
                mask[(n - 1) / WORD] |= 1 << ((n - 1) % WORD);
            }
        }
    }

    /// Interference of link `k` over every theta1 grid value, one mask per pair id (only pairs
    /// involving link `k`; link pairs are charged to their second link). `boom` is posed at
    /// theta1 = `theta1[j_ref]`. Returns `(pair id, mask)` for the pairs with any hit.
    pub(crate) fn link_theta1_masks(
        &self,
        k: usize,
        boom: &BoomState,
        theta1: &[f64],
        j_ref: usize,
        out: &mut Vec<(usize, Vec<u64>)>,
    ) {
        let words = theta1.len().div_ceil(WORD);
        let per = self.n_obstacles();
        let full = || {
            let mut m = vec![u64::MAX; words];
            let tail = theta1.len() % WORD;
            if tail != 0 {
                m[words - 1] = (1u64 << tail) - 1;
            }
            m
        };
        let f_ref = &boom.truck_from_link[k];
        let Some(pivot) = self.axis_xy else {
            unreachable!("bulk theta1 masks need a vertical turntable axis")
        };
        let turn = |j: usize| {
            let d = theta1[j] - theta1[j_ref];
            let p = pivot.extend(0.0);
            DAffine3::from_translation(p)
                * DAffine3::from_rotation_z(d)
                * DAffine3::from_translation(-p)
                * *f_ref
        };
        let spheres: Vec<(DVec3, f64)> = self.links[k]
            .spheres
            .iter()
            .map(|(c, r)| (f_ref.transform_point3(*c), *r))
            .collect();
        for o in 0..per {
            if self.is_excluded(k, o) {
                continue;
            }
            if o == self.obstacles.len() {
                // Turning about the vertical keeps heights: one test serves every theta1.
                let near = spheres.iter().any(|(c, r)| c.z - r <= 0.0);
                if near && self.link_vs_obstacle(k, f_ref, o) {
                    out.push((k * per + o, full()));
                }
                continue;
            }
            let ob = &self.obstacles[o];
            let mut cand = vec![0u64; words];
            for &(c, r) in &spheres {
                if c.z + r < ob.box_min.z || c.z - r > ob.box_max.z {
                    continue;
                }
                let d = c.truncate() - pivot;
                let rho = d.length();
                if rho + r < ob.rho_min || rho - r > ob.rho_max {
                    continue;
                }
                match ob.bearing {
                    Some((b0, b1)) if rho > r => {
                        let widen = (r / rho).asin() + 1e-9;
                        let psi = d.y.atan2(d.x) - theta1[j_ref];
                        Self::mark_bearings(theta1, b0 - widen - psi, b1 + widen - psi, &mut cand);
                    }
                    _ => cand = full(),
                }
            }
            if cand.iter().all(|&w| w == 0) {
                continue;
            }
            let mut hit = vec![0u64; words];
            for (w, &bits) in cand.iter().enumerate() {
                let mut b = bits;
                while b != 0 {
                    let j = w * WORD + b.trailing_zeros() as usize;
                    b &= b - 1;
                    let f = turn(j);
                    let near = self.links[k]
                        .spheres
                        .iter()
                        .any(|(c, r)| self.sphere_near_obstacle(f.transform_point3(*c), *r, o));
                    if near && self.link_vs_obstacle(k, &f, o) {
                        hit[w] |= 1 << (j % WORD);
                    }
                }
            }
            if hit.iter().any(|&w| w != 0) {
                out.push((k * per + o, hit));
            }
        }
        // Links turn together: their relative pose, so their interference, is theta1-free.
        for (i, &(a, b)) in self.link_pairs.iter().enumerate() {
            if b == k && self.link_vs_link(a, &boom.truck_from_link[a], b, &boom.truck_from_link[b])
            {
                out.push((self.links.len() * per + i, full()));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::kinematics::forward;
    use crate::sweep::fixture::{pose_deg, reference_like_machine};

    #[test]
    fn boom_low_over_the_cab_hits_it_and_raised_clears() {
        let m = reference_like_machine();
        let i = Interference::new(&m);
        // Boom forward, at the lowest elevation: it lies across the cab roof.
        let low = forward(&m.boom, &pose_deg(0.0, 15.0, -13.5, 0.0, 0.0));
        let hits = i.pose_hits(&low);
        let names: Vec<PairName> = hits.iter().map(|&h| i.pair_name(h)).collect();
        assert!(
            names.iter().any(|p| p.a == "lower boom" && p.b == "cab"),
            "{names:?}"
        );
        // Raised to 60 degrees, pointing to the side: nothing touches.
        let clear = forward(&m.boom, &pose_deg(90.0, 15.0, 60.0, 40.0, 1.0));
        assert!(i.pose_hits(&clear).is_empty(), "{:?}", i.pose_hits(&clear));
        // The turntable standing on its pedestal is not interference.
        assert!(i
            .excluded_pairs()
            .iter()
            .any(|p| p.a == "turntable" && p.b == "pedestal"));
    }
}
