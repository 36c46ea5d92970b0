//! The inertial wrench and the zero-moment point (shared/MODEL.md 11.1), by d'Alembert.
//!
//! Every mass point carries, besides its weight `m g`, the inertial force `-m a` with `a` its
//! acceleration in an inertial frame; every rigid box (a boom link, the turntable, a truck part)
//! also carries the couple `-(I alpha + omega x I omega)` about its centre of mass. Summed about
//! the truck-frame origin they make the applied wrench `F = Σ m (g - a)`,
//! `M = Σ r x m (g - a) + Σ couples`, which the ground must carry. Its zero-moment point is the
//! point `p` of the support plane `z = 0` where the in-plane components of `M - p x F` vanish:
//! `p = (-M_y / F_z, M_x / F_z)`, with the normal force `N = -F_z` acting there. With every rate
//! and acceleration zero, `F` is the weight and `p` is section 2's weight point.
//!
//! The truck frame is the one of section 2 and of the route: origin the ground point under the
//! rear axle centre, x forward, y left, z along the support-plane normal, the support plane at
//! `z = 0`. Every vector here is in truck-frame components, SI units. The truck frame itself
//! moves ([`TruckMotion`]); the rates and accelerations of the pose come from the caller (the
//! motion profile and the boom's Jacobian), never from here. Pure: no I/O.

use glam::{DMat3, DVec2, DVec3};

use crate::physics::kinematics::BoomState;
use crate::physics::mass::{self, PointMass};
use crate::physics::model::{Ground, Machine, Solid};
use crate::physics::num::Sig;
use crate::units::G_M_PER_S2;

/// Why the wrench could not be formed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum WrenchError {
    /// An input (mass, position, rate, acceleration, gravity) is NaN or infinite, or the sums
    /// overflowed; fix the value that feeds it (the scenario field or the motion profile).
    #[error("the inertial wrench cannot be formed: {what} is not a finite number")]
    NonFinite {
        /// Which quantity: `mass`, `position`, `relative velocity`, `gravity`...
        what: &'static str,
    },
    /// A mass below zero; masses come from the scenario and are 0 or more.
    #[error("the inertial wrench cannot be formed: a mass of {} kg (masses are 0 kg or more)", Sig(*mass_kg))]
    NegativeMass {
        /// The mass found, kg.
        mass_kg: f64,
    },
    /// The applied force does not press the truck onto the ground (`F_z >= 0`): the inertial
    /// loads lift it, so there is no support and no zero-moment point. The motion is beyond the
    /// quasi-static level (MODEL.md 11.2); slow it down.
    #[error("no support: the applied force presses the truck onto the ground with {} N (it must press with more than 0 N; the motion lifts the truck)", Sig(*normal_force_n))]
    NoSupport {
        /// The normal force `N = -F_z`, N (0 or less).
        normal_force_n: f64,
    },
    /// The edge given for the moment ratio has no direction (zero or non-finite).
    #[error("the tipping edge has no direction (its direction vector has length {} m)", Sig(*length_m))]
    DegenerateEdge {
        /// The length of the direction vector given.
        length_m: f64,
    },
}

/// How the truck frame moves, in its own components.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TruckMotion {
    /// Acceleration of the truck-frame origin `a0`, m/s^2.
    pub accel_m_s2: DVec3,
    /// Angular velocity of the truck frame `Omega`, rad/s.
    pub omega_rad_s: DVec3,
    /// Angular acceleration of the truck frame `Omega'`, rad/s^2.
    pub omega_dot_rad_s2: DVec3,
}

/// The truck's motion along a route at one instant: speed, its rate, and the path's curvatures.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RouteMotion {
    /// Speed along the path `v`, m/s (positive forwards).
    pub speed_m_s: f64,
    /// Rate of change of the speed `dv/dt = v dv/ds`, m/s^2 (positive: speeding up).
    pub accel_m_s2: f64,
    /// Path curvature in the support plane `kappa`, 1/m; positive for a left turn.
    pub curvature_1_m: f64,
    /// `d kappa / ds`, 1/m^2 (entering or leaving a corner's transition).
    pub curvature_rate_1_m2: f64,
    /// Vertical curvature of the path `kappa_v`, 1/m; positive in a sag (the ground curves up
    /// ahead), negative over a crest.
    pub vertical_curvature_1_m: f64,
    /// `d kappa_v / ds`, 1/m^2.
    pub vertical_curvature_rate_1_m2: f64,
}

impl TruckMotion {
    /// Standing still: no truck acceleration or rotation.
    pub const AT_REST: TruckMotion = TruckMotion {
        accel_m_s2: DVec3::ZERO,
        omega_rad_s: DVec3::ZERO,
        omega_dot_rad_s2: DVec3::ZERO,
    };

    /// The frame of a truck following a route (MODEL.md 11.1): the origin moves along the path
    /// with x its tangent, so `a0 = (v', v^2 kappa, v^2 kappa_v)` and
    /// `Omega = (0, -v kappa_v, v kappa)`: the yaw rate `v kappa` about z and the pitch rate of
    /// following the terrain (nose up in a sag; a positive rotation about +y lowers the nose,
    /// hence the sign). `Omega'` is its time derivative, `d/dt (v k) = v' k + v^2 dk/ds`.
    pub fn along_route(route: &RouteMotion) -> TruckMotion {
        let v = route.speed_m_s;
        let dv = route.accel_m_s2;
        let (k, kv) = (route.curvature_1_m, route.vertical_curvature_1_m);
        // `+ 0.0` turns a negated zero into 0 (records print `0`, not `-0`, on the level).
        TruckMotion {
            accel_m_s2: DVec3::new(dv, v * v * k, v * v * kv),
            omega_rad_s: DVec3::new(0.0, -v * kv + 0.0, v * k),
            omega_dot_rad_s2: DVec3::new(
                0.0,
                -(dv * kv + v * v * route.vertical_curvature_rate_1_m2) + 0.0,
                dv * k + v * v * route.curvature_rate_1_m2,
            ),
        }
    }

    /// Absolute acceleration of a point at `at_m` moving relative to the truck with `vel_rel_m_s`
    /// and `accel_rel_m_s2`: `a0 + Omega' x r + Omega x (Omega x r) + 2 Omega x v_rel + a_rel`.
    pub fn point_accel_m_s2(
        &self,
        at_m: DVec3,
        vel_rel_m_s: DVec3,
        accel_rel_m_s2: DVec3,
    ) -> DVec3 {
        let w = self.omega_rad_s;
        self.accel_m_s2
            + self.omega_dot_rad_s2.cross(at_m)
            + w.cross(w.cross(at_m))
            + 2.0 * w.cross(vel_rel_m_s)
            + accel_rel_m_s2
    }

    /// Absolute angular velocity and acceleration of a body turning relative to the truck at
    /// `omega_rel_rad_s` with `alpha_rel_rad_s2` (the rate of `omega_rel` seen in the truck
    /// frame): `omega = Omega + omega_rel`, `alpha = Omega' + alpha_rel + Omega x omega_rel`.
    pub fn body_rates(&self, omega_rel_rad_s: DVec3, alpha_rel_rad_s2: DVec3) -> (DVec3, DVec3) {
        (
            self.omega_rad_s + omega_rel_rad_s,
            self.omega_dot_rad_s2 + alpha_rel_rad_s2 + self.omega_rad_s.cross(omega_rel_rad_s),
        )
    }
}

/// Gravity's acceleration in the truck frame on the ground the statics uses, m/s^2:
/// `9.80665 (-sin Theta, sin Phi cos Theta, -cos Phi cos Theta)` (MODEL.md 2).
pub fn gravity_in_truck_m_s2(ground: &Ground) -> DVec3 {
    mass::gravity_dir_in_truck(ground) * G_M_PER_S2
}

/// Inertia of a solid box of `mass_kg` with edges `[dx, dy, dz]` (m) about its centre, in the
/// box's own axes: `m / 12 diag(dy^2 + dz^2, dx^2 + dz^2, dx^2 + dy^2)`, kg m^2.
pub fn box_inertia_kg_m2(mass_kg: f64, edges_m: [f64; 3]) -> DMat3 {
    let [x2, y2, z2] = edges_m.map(|e| e * e);
    DMat3::from_diagonal(DVec3::new(y2 + z2, x2 + z2, x2 + y2) * (mass_kg / 12.0))
}

/// An inertia tensor given in a body's axes, turned into the truck frame: `R I R^T` with
/// `R = truck_from_body`.
pub fn inertia_in_truck_kg_m2(truck_from_body: DMat3, inertia_in_body_kg_m2: DMat3) -> DMat3 {
    truck_from_body * inertia_in_body_kg_m2 * truck_from_body.transpose()
}

/// The inertial couple of a rigid body, `-(I alpha + omega x I omega)`, N m (all in truck-frame
/// components, `I` about the centre of mass).
pub fn inertial_couple_nm(inertia_kg_m2: DMat3, omega_rad_s: DVec3, alpha_rad_s2: DVec3) -> DVec3 {
    -(inertia_kg_m2 * alpha_rad_s2 + omega_rad_s.cross(inertia_kg_m2 * omega_rad_s))
}

/// A point mass (the payload, an unsprung mass) and its motion relative to the truck.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingPoint {
    /// Mass, kg (0 or more).
    pub mass_kg: f64,
    /// Position in the truck frame, m.
    pub at_m: DVec3,
    /// Velocity relative to the truck frame, m/s.
    pub vel_rel_m_s: DVec3,
    /// Acceleration relative to the truck frame, m/s^2.
    pub accel_rel_m_s2: DVec3,
}

impl MovingPoint {
    /// A point mass fixed to the truck.
    pub fn fixed(mass_kg: f64, at_m: DVec3) -> MovingPoint {
        MovingPoint {
            mass_kg,
            at_m,
            vel_rel_m_s: DVec3::ZERO,
            accel_rel_m_s2: DVec3::ZERO,
        }
    }
}

/// A solid box (a boom link, the turntable, a truck part) and its motion relative to the truck.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingBox {
    /// Its mass and the motion of its centre of mass.
    pub centre: MovingPoint,
    /// The box's axes in the truck frame (a rotation).
    pub truck_from_box: DMat3,
    /// Edge lengths along the box's own x, y, z, m.
    pub edges_m: [f64; 3],
    /// Angular velocity relative to the truck, rad/s (truck-frame components).
    pub omega_rel_rad_s: DVec3,
    /// Rate of `omega_rel` seen in the truck frame, rad/s^2 (truck-frame components).
    pub alpha_rel_rad_s2: DVec3,
}

impl MovingBox {
    /// A box fixed to the truck (a truck part): it turns only with the truck.
    pub fn fixed(mass_kg: f64, centre_m: DVec3, truck_from_box: DMat3, edges_m: [f64; 3]) -> Self {
        MovingBox {
            centre: MovingPoint::fixed(mass_kg, centre_m),
            truck_from_box,
            edges_m,
            omega_rel_rad_s: DVec3::ZERO,
            alpha_rel_rad_s2: DVec3::ZERO,
        }
    }
}

/// One mass of the machine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MassItem {
    /// A point mass: force only.
    Point(MovingPoint),
    /// A rigid box: force at its centre of mass and its couple.
    Box(MovingBox),
}

impl MassItem {
    fn centre(&self) -> &MovingPoint {
        match self {
            MassItem::Point(p) => p,
            MassItem::Box(b) => &b.centre,
        }
    }
}

/// The point masses the statics weighs today ([`mass::point_masses`]), fixed to the truck: the
/// items whose wrench at rest is section 2's weight.
#[allow(dead_code)] // the statics takes it when issue 21 wires the wrench in; tests use it now
pub(crate) fn fixed_points(masses: &[PointMass]) -> Vec<MassItem> {
    masses
        .iter()
        .map(|p| MassItem::Point(MovingPoint::fixed(p.mass_kg, p.at_in_truck)))
        .collect()
}

/// Every mass of the machine at this pose, in the order `physics::mass::point_masses` lists
/// them: truck parts and boom links (the turntable included) as boxes of their solids' edges
/// (`box_max - box_min`, turned by the link's frame; a cylinder part weighs as its box), the
/// unsprung masses and the payload as points. All are still relative to the truck: the caller
/// sets the boom links' `vel_rel`, `accel_rel`, `omega_rel` and `alpha_rel` from the pose
/// trajectory (the links follow the parts, then the four unsprung masses, in `boom.links` order).
pub fn machine_items(machine: &Machine, boom: &BoomState) -> Vec<MassItem> {
    // The masses and their places are the statics' own list; this adds each body's box.
    let edges = |s: &Solid| (s.box_max - s.box_min).to_array();
    let n_parts = machine.parts.len();
    let first_link = n_parts + 4;
    mass::point_masses(machine, boom)
        .into_iter()
        .enumerate()
        .map(|(i, p)| {
            let link = i
                .checked_sub(first_link)
                .filter(|&k| k < boom.com_in_truck.len());
            match (i < n_parts, link) {
                (true, _) => MassItem::Box(MovingBox::fixed(
                    p.mass_kg,
                    p.at_in_truck,
                    DMat3::IDENTITY,
                    edges(&machine.parts[i]),
                )),
                (false, Some(k)) => MassItem::Box(MovingBox::fixed(
                    p.mass_kg,
                    p.at_in_truck,
                    boom.truck_from_link[k].matrix3,
                    edges(&machine.boom.links[k].solid),
                )),
                (false, None) => MassItem::Point(MovingPoint::fixed(p.mass_kg, p.at_in_truck)),
            }
        })
        .collect()
}

/// What one item puts on the truck: the force `m (g - a)` at its centre, its inertial force
/// `-m a`, and its couple (zero for a point).
struct ItemLoad {
    at_m: DVec3,
    force_n: DVec3,
    inertial_force_n: DVec3,
    couple_nm: DVec3,
}

fn finite(v: DVec3, what: &'static str) -> Result<(), WrenchError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(WrenchError::NonFinite { what })
    }
}

fn check_item(item: &MassItem) -> Result<(), WrenchError> {
    let c = item.centre();
    if !c.mass_kg.is_finite() {
        return Err(WrenchError::NonFinite { what: "mass" });
    }
    if c.mass_kg < 0.0 {
        return Err(WrenchError::NegativeMass { mass_kg: c.mass_kg });
    }
    finite(c.at_m, "position")?;
    finite(c.vel_rel_m_s, "relative velocity")?;
    finite(c.accel_rel_m_s2, "relative acceleration")?;
    if let MassItem::Box(b) = item {
        if !b.truck_from_box.is_finite() {
            return Err(WrenchError::NonFinite {
                what: "box rotation",
            });
        }
        if !b.edges_m.iter().all(|e| e.is_finite()) {
            return Err(WrenchError::NonFinite { what: "box edges" });
        }
        finite(b.omega_rel_rad_s, "relative angular velocity")?;
        finite(b.alpha_rel_rad_s2, "relative angular acceleration")?;
    }
    Ok(())
}

fn check_motion(motion: &TruckMotion, gravity_m_s2: DVec3) -> Result<(), WrenchError> {
    finite(motion.accel_m_s2, "truck acceleration")?;
    finite(motion.omega_rad_s, "truck angular velocity")?;
    finite(motion.omega_dot_rad_s2, "truck angular acceleration")?;
    finite(gravity_m_s2, "gravity")
}

fn item_load(item: &MassItem, motion: &TruckMotion, gravity_m_s2: DVec3) -> ItemLoad {
    let c = item.centre();
    let a = motion.point_accel_m_s2(c.at_m, c.vel_rel_m_s, c.accel_rel_m_s2);
    let couple_nm = match item {
        MassItem::Point(_) => DVec3::ZERO,
        MassItem::Box(b) => {
            let inertia =
                inertia_in_truck_kg_m2(b.truck_from_box, box_inertia_kg_m2(c.mass_kg, b.edges_m));
            let (omega, alpha) = motion.body_rates(b.omega_rel_rad_s, b.alpha_rel_rad_s2);
            inertial_couple_nm(inertia, omega, alpha)
        }
    };
    ItemLoad {
        at_m: c.at_m,
        force_n: c.mass_kg * (gravity_m_s2 - a),
        inertial_force_n: -c.mass_kg * a,
        couple_nm,
    }
}

/// The wrench the ground carries, about the truck-frame origin (truck-frame components).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    /// Total mass, kg.
    pub mass_kg: f64,
    /// `F = Σ m (g - a)`, N.
    pub force_n: DVec3,
    /// `M = Σ r x m (g - a) + Σ couples`, N m, about the origin.
    pub moment_nm: DVec3,
    /// The record `inertial_force_n`: `Σ -m a`, N.
    pub inertial_force_n: DVec3,
    /// The record `inertial_moment_nm`: `Σ r x (-m a) + Σ couples`, N m, about the origin.
    pub inertial_moment_nm: DVec3,
    /// The record `zero_moment_point_m`: `(-M_y / F_z, M_x / F_z)` on the support plane
    /// `z = 0`, m. Section 2 takes [`Wrench::normal_force_n`] here in place of the weight point.
    pub zero_moment_point_m: DVec2,
    /// `N = -F_z`, N (> 0): what the wheel normal reactions sum to.
    pub normal_force_n: f64,
}

/// The applied wrench of `items` on a truck moving as `motion` under gravity `gravity_m_s2`
/// (truck frame, e.g. [`gravity_in_truck_m_s2`]), and its zero-moment point.
///
/// Refused when an input is not finite, a mass is negative, or `F_z >= 0` (nothing presses the
/// truck onto the ground).
pub fn applied_wrench(
    items: &[MassItem],
    motion: &TruckMotion,
    gravity_m_s2: DVec3,
) -> Result<Wrench, WrenchError> {
    check_motion(motion, gravity_m_s2)?;
    let (mut mass_kg, mut inertial_force_n, mut inertial_moment_nm) =
        (0.0, DVec3::ZERO, DVec3::ZERO);
    let mut weight_moment_nm = DVec3::ZERO;
    for item in items {
        check_item(item)?;
        let load = item_load(item, motion, gravity_m_s2);
        let m = item.centre().mass_kg;
        mass_kg += m;
        inertial_force_n += load.inertial_force_n;
        inertial_moment_nm += load.at_m.cross(load.inertial_force_n) + load.couple_nm;
        weight_moment_nm += load.at_m.cross(m * gravity_m_s2);
    }
    let force_n = mass_kg * gravity_m_s2 + inertial_force_n;
    let moment_nm = weight_moment_nm + inertial_moment_nm;
    finite(force_n, "the applied force")?;
    finite(moment_nm, "the applied moment")?;
    let normal_force_n = -force_n.z;
    if normal_force_n <= 0.0 {
        return Err(WrenchError::NoSupport { normal_force_n });
    }
    let zero_moment_point_m = DVec2::new(-moment_nm.y / force_n.z, moment_nm.x / force_n.z);
    if !zero_moment_point_m.is_finite() {
        return Err(WrenchError::NonFinite {
            what: "the zero-moment point",
        });
    }
    Ok(Wrench {
        mass_kg,
        force_n,
        moment_nm,
        inertial_force_n,
        inertial_moment_nm,
        zero_moment_point_m,
        normal_force_n,
    })
}

/// A tipping edge: a line of the support plane through `point_m` along `dir`, the support
/// polygon (counter-clockwise seen from above) to its left.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeLine {
    /// A point of the edge (a wheel's contact point), m.
    pub point_m: DVec2,
    /// Its direction (normalised here); the inside of the polygon lies to its left.
    pub dir: DVec2,
}

/// The moments about a tipping edge, split by sign.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EdgeMoments {
    /// Sum of the terms that press the truck onto the edge's inside, N m (0 or more).
    pub stabilising_nm: f64,
    /// Sum of the terms that tip it over the edge, N m (0 or more).
    pub overturning_nm: f64,
}

impl EdgeMoments {
    /// Stabilising over overturning moment; `None` when nothing overturns.
    pub fn ratio(&self) -> Option<f64> {
        (self.overturning_nm > 0.0).then(|| self.stabilising_nm / self.overturning_nm)
    }
}

/// The moment ratio's terms about `edge` (MODEL.md 11.1): each mass point's `m (g - a)` is one
/// term, each couple's component along the edge another. A term is `-e . (r - a) x f` for a
/// force `f` at `r` and `-e . C` for a couple `C`, with `e` the edge's unit direction and `a`
/// its point: positive when it turns the truck about the edge towards the inside (stabilising).
/// At rest a mass's term is its normal weight times its ground point's distance inside the
/// edge, as in section 2. `stabilising - overturning` is `N` times the zero-moment point's
/// signed distance inside the edge.
pub fn edge_moments(
    items: &[MassItem],
    motion: &TruckMotion,
    gravity_m_s2: DVec3,
    edge: &EdgeLine,
) -> Result<EdgeMoments, WrenchError> {
    check_motion(motion, gravity_m_s2)?;
    let len = edge.dir.length();
    if !(len.is_finite() && len > 0.0 && edge.point_m.is_finite()) {
        return Err(WrenchError::DegenerateEdge { length_m: len });
    }
    let e = (edge.dir / len).extend(0.0);
    let a = edge.point_m.extend(0.0);
    let mut out = EdgeMoments::default();
    let mut add = |term: f64| {
        if term >= 0.0 {
            out.stabilising_nm += term;
        } else {
            out.overturning_nm -= term;
        }
    };
    for item in items {
        check_item(item)?;
        let load = item_load(item, motion, gravity_m_s2);
        add(-e.dot((load.at_m - a).cross(load.force_n)));
        if let MassItem::Box(_) = item {
            add(-e.dot(load.couple_nm));
        }
    }
    if !(out.stabilising_nm.is_finite() && out.overturning_nm.is_finite()) {
        return Err(WrenchError::NonFinite {
            what: "the moments about the edge",
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::stability;
    use crate::physics::statics::{self, Support};

    const G: f64 = G_M_PER_S2;

    fn near(a: DVec3, b: DVec3, tol: f64) -> bool {
        (a - b).length() <= tol * (1.0 + b.length())
    }

    fn flat() -> DVec3 {
        DVec3::new(0.0, 0.0, -G)
    }

    /// The reference footprint: wheels at x 0 and 4 m, y +-1 m, in [`WheelId::ALL`] order.
    fn rect() -> [DVec2; 4] {
        [
            DVec2::new(4.0, 1.0),
            DVec2::new(4.0, -1.0),
            DVec2::new(0.0, 1.0),
            DVec2::new(0.0, -1.0),
        ]
    }

    fn some_masses() -> Vec<PointMass> {
        [
            (3000.0, DVec3::new(2.2, 0.1, 0.9)),
            (150.0, DVec3::new(0.0, 0.9, 0.45)),
            (420.0, DVec3::new(1.1, -0.3, 2.1)),
            (120.0, DVec3::new(5.5, -2.5, 6.0)),
        ]
        .map(|(mass_kg, at_in_truck)| PointMass {
            mass_kg,
            at_in_truck,
        })
        .to_vec()
    }

    #[test]
    fn box_inertia_is_the_solid_box_formula_and_turns_with_the_box() {
        let i = box_inertia_kg_m2(12.0, [1.0, 2.0, 3.0]);
        // m/12 (dy^2 + dz^2, dx^2 + dz^2, dx^2 + dy^2) = (4 + 9, 1 + 9, 1 + 4).
        assert_eq!(i, DMat3::from_diagonal(DVec3::new(13.0, 10.0, 5.0)));
        // A quarter turn about z swaps the x and y moments and keeps z.
        let r = DMat3::from_rotation_z(std::f64::consts::FRAC_PI_2);
        let t = inertia_in_truck_kg_m2(r, i);
        let want = DMat3::from_diagonal(DVec3::new(10.0, 13.0, 5.0));
        assert!(t.abs_diff_eq(want, 1e-12), "{t}");
    }

    #[test]
    fn at_rest_the_force_is_the_weight_and_the_zmp_is_the_weight_point() {
        let ground = Ground {
            side_tilt_rad: 7f64.to_radians(),
            inclination_rad: -4f64.to_radians(),
        };
        let g = gravity_in_truck_m_s2(&ground);
        let mut masses = some_masses();
        let mut items = fixed_points(&masses);
        // Boxes at rest have no couple: they weigh as points at their centres.
        let boxed = MovingBox::fixed(
            900.0,
            DVec3::new(3.0, 0.4, 3.5),
            DMat3::from_rotation_y(-0.6) * DMat3::from_rotation_z(0.7),
            [5.0, 0.5, 0.6],
        );
        items.push(MassItem::Box(boxed));
        masses.push(PointMass {
            mass_kg: 900.0,
            at_in_truck: boxed.centre.at_m,
        });
        let w = applied_wrench(&items, &TruckMotion::AT_REST, g).unwrap();
        let load = mass::weight_load(&masses, &ground);
        let total: f64 = masses.iter().map(|m| m.mass_kg).sum();
        assert!(near(w.force_n, g * total, 1e-14), "{}", w.force_n);
        assert_eq!(w.inertial_force_n, DVec3::ZERO);
        assert_eq!(w.inertial_moment_nm, DVec3::ZERO);
        assert!(
            (w.zero_moment_point_m - load.point_in_truck).length() < 1e-12,
            "{} vs {}",
            w.zero_moment_point_m,
            load.point_in_truck
        );
        assert!((w.normal_force_n - load.normal_n).abs() < 1e-9 * load.normal_n);
        assert_eq!(w.mass_kg, total);
    }

    #[test]
    fn a_turntable_at_constant_rate_throws_each_mass_outwards_by_m_omega2_r_at_its_height() {
        let w_rad_s = 0.35;
        let axis = DVec3::new(1.2, 0.0, 0.0);
        let (m, rho, theta, h) = (250.0, 4.0, 0.8f64, 3.1);
        let radial = DVec3::new(theta.cos(), theta.sin(), 0.0);
        let at = axis + rho * radial + DVec3::Z * h;
        let spin = DVec3::Z * w_rad_s;
        // On the turntable: v_rel = w z x rho, a_rel = -w^2 rho (uniform circular motion).
        let point = MovingPoint {
            mass_kg: m,
            at_m: at,
            vel_rel_m_s: spin.cross(rho * radial),
            accel_rel_m_s2: -w_rad_s * w_rad_s * rho * radial,
        };
        // The link as a box turned with the turntable: z stays a principal axis, so no couple.
        let link = MassItem::Box(MovingBox {
            centre: point,
            truck_from_box: DMat3::from_rotation_z(theta),
            edges_m: [5.0, 0.4, 0.5],
            omega_rel_rad_s: spin,
            alpha_rel_rad_s2: DVec3::ZERO,
        });
        let f = m * w_rad_s * w_rad_s * rho * radial;
        // r x f with f horizontal: (-h f_y, h f_x, x f_y - y f_x).
        let moment = DVec3::new(-h * f.y, h * f.x, at.x * f.y - at.y * f.x);
        for item in [MassItem::Point(point), link] {
            let w = applied_wrench(&[item], &TruckMotion::AT_REST, flat()).unwrap();
            assert!(near(w.inertial_force_n, f, 1e-12), "{}", w.inertial_force_n);
            assert!(
                near(w.inertial_moment_nm, moment, 1e-12),
                "{}",
                w.inertial_moment_nm
            );
            // Tipping outwards: the zmp moves out by h f / (m g).
            let p = DVec2::new(at.x, at.y) + DVec2::new(f.x, f.y) * (h / (m * G));
            assert!((w.zero_moment_point_m - p).length() < 1e-12);
        }
        // The same circle seen as the truck yawing about a turntable at its origin.
        let yaw = TruckMotion {
            omega_rad_s: spin,
            ..TruckMotion::AT_REST
        };
        let fixed = MovingPoint::fixed(m, rho * radial + DVec3::Z * h);
        let w = applied_wrench(&[MassItem::Point(fixed)], &yaw, flat()).unwrap();
        assert!(near(w.inertial_force_n, f, 1e-12), "{}", w.inertial_force_n);
    }

    #[test]
    fn a_truck_circling_at_constant_speed_carries_m_v2_over_r_outwards_at_its_cg() {
        let (v, radius) = (5.0, 12.5);
        let masses = [
            (2000.0, DVec3::new(1.5, 0.3, 1.0)),
            (2000.0, DVec3::new(-1.5, -0.3, 2.0)),
        ];
        let total = 4000.0;
        for turn in [1.0, -1.0] {
            let motion = TruckMotion::along_route(&RouteMotion {
                speed_m_s: v,
                curvature_1_m: turn / radius,
                ..RouteMotion::default()
            });
            let items = masses.map(|(m, at)| MassItem::Point(MovingPoint::fixed(m, at)));
            let w = applied_wrench(&items, &motion, flat()).unwrap();
            // By hand: every point circles the turn's centre (0, +-R) at rate v / R, its
            // inertial force m (v/R)^2 (r - centre) outwards; the cg is on the path.
            let centre = DVec3::new(0.0, turn * radius, 0.0);
            let rate2 = (v / radius).powi(2);
            let each = masses.map(|(m, at)| {
                let out = at - centre;
                m * rate2 * DVec3::new(out.x, out.y, 0.0)
            });
            let lateral = DVec3::new(0.0, -turn * total * v * v / radius, 0.0);
            assert!(
                near(w.inertial_force_n, lateral, 1e-12),
                "{}",
                w.inertial_force_n
            );
            let moment: DVec3 = masses
                .iter()
                .zip(each)
                .map(|((_, at), f)| at.cross(f))
                .sum();
            assert!(
                near(w.inertial_moment_nm, moment, 1e-12),
                "{}",
                w.inertial_moment_nm
            );
            // A left turn pushes the zmp right, a right turn left.
            assert!(
                turn * w.zero_moment_point_m.y < 0.0,
                "{}",
                w.zero_moment_point_m
            );
        }
        // One mass at height h on the path: m v^2/R at the cg, zmp h v^2/(R g) to the right.
        let h = 1.7;
        let motion = TruckMotion::along_route(&RouteMotion {
            speed_m_s: v,
            curvature_1_m: 1.0 / radius,
            ..RouteMotion::default()
        });
        let one = MassItem::Point(MovingPoint::fixed(100.0, DVec3::Z * h));
        let w = applied_wrench(&[one], &motion, flat()).unwrap();
        assert!(near(
            w.inertial_force_n,
            DVec3::new(0.0, -100.0 * v * v / radius, 0.0),
            1e-12
        ));
        assert!((w.zero_moment_point_m.y + h * v * v / (radius * G)).abs() < 1e-12);
    }

    #[test]
    fn a_box_spun_about_a_non_principal_axis_carries_the_gyroscopic_couple() {
        let (m, [dx, dy, dz]) = (300.0, [6.0, 0.4, 0.5]);
        let (ixx, izz) = (
            m / 12.0 * (dy * dy + dz * dz),
            m / 12.0 * (dx * dx + dy * dy),
        );
        // Elevated 30 deg (its x axis tilted up), on the swing axis so only the couple acts.
        let beta = -30f64.to_radians();
        let (c, s) = (beta.cos(), beta.sin());
        let ixz = c * s * (izz - ixx);
        let izz_t = s * s * ixx + c * c * izz;
        let spun = |omega: f64, alpha: f64| {
            MassItem::Box(MovingBox {
                centre: MovingPoint::fixed(m, DVec3::new(0.0, 0.0, 3.0)),
                truck_from_box: DMat3::from_rotation_y(beta),
                edges_m: [dx, dy, dz],
                omega_rel_rad_s: DVec3::Z * omega,
                alpha_rel_rad_s2: DVec3::Z * alpha,
            })
        };
        // Constant rate w about z: I w = w (I_xz, 0, I_zz), -w x I w = (0, -w^2 I_xz, 0).
        let w_rad_s = 0.4;
        let w = applied_wrench(&[spun(w_rad_s, 0.0)], &TruckMotion::AT_REST, flat()).unwrap();
        let want = DVec3::new(0.0, -w_rad_s * w_rad_s * ixz, 0.0);
        assert!(
            near(w.inertial_moment_nm, want, 1e-12),
            "{}",
            w.inertial_moment_nm
        );
        assert!(
            want.y > 0.0,
            "the spin flattens the raised box (lowers its +x end)"
        );
        assert_eq!(w.inertial_force_n, DVec3::ZERO);
        // Stopping from rest at -a: -I alpha = a (I_xz, 0, I_zz).
        let a = 0.25;
        let w = applied_wrench(&[spun(0.0, -a)], &TruckMotion::AT_REST, flat()).unwrap();
        let want = DVec3::new(a * ixz, 0.0, a * izz_t);
        assert!(
            near(w.inertial_moment_nm, want, 1e-12),
            "{}",
            w.inertial_moment_nm
        );
    }

    #[test]
    fn a_point_moving_out_on_a_yawing_truck_feels_the_coriolis_force() {
        let (m, x, h, u, yaw) = (80.0, 2.5, 1.0, 0.6, 0.3);
        let motion = TruckMotion {
            omega_rad_s: DVec3::Z * yaw,
            ..TruckMotion::AT_REST
        };
        let moving = |u: f64| {
            MassItem::Point(MovingPoint {
                vel_rel_m_s: DVec3::X * u,
                ..MovingPoint::fixed(m, DVec3::new(x, 0.0, h))
            })
        };
        let w = applied_wrench(&[moving(u)], &motion, flat()).unwrap();
        // Centrifugal m w^2 x along +x, Coriolis -2 m w z x u x = -2 m w u along y (right).
        let want = DVec3::new(m * yaw * yaw * x, -2.0 * m * yaw * u, 0.0);
        assert!(
            near(w.inertial_force_n, want, 1e-12),
            "{}",
            w.inertial_force_n
        );
        let still = applied_wrench(&[moving(0.0)], &motion, flat()).unwrap();
        let coriolis = w.inertial_force_n - still.inertial_force_n;
        assert!(near(
            coriolis,
            DVec3::new(0.0, -2.0 * m * yaw * u, 0.0),
            1e-12
        ));
    }

    #[test]
    fn the_normal_force_is_the_normal_gravity_plus_inertia_and_the_reactions_sum_to_it() {
        let ground = Ground {
            side_tilt_rad: 5f64.to_radians(),
            inclination_rad: 3f64.to_radians(),
        };
        let (v, kv) = (8.0, 0.02);
        let motion = TruckMotion::along_route(&RouteMotion {
            speed_m_s: v,
            vertical_curvature_1_m: kv,
            ..RouteMotion::default()
        });
        let masses = some_masses();
        let mut items = fixed_points(&masses);
        let lift = 0.7;
        if let MassItem::Point(p) = &mut items[2] {
            p.accel_rel_m_s2 = DVec3::Z * lift;
        }
        let w = applied_wrench(&items, &motion, gravity_in_truck_m_s2(&ground)).unwrap();
        // By hand: each point circles the sag's centre (0, 0, 1/kv) at rate v kv, so its
        // vertical acceleration is (v kv)^2 (1/kv - z); one point also lifts at `lift`.
        let rate2 = (v * kv).powi(2);
        let normal_g = G * ground.side_tilt_rad.cos() * ground.inclination_rad.cos();
        let want: f64 = masses
            .iter()
            .map(|p| p.mass_kg * (normal_g + rate2 * (1.0 / kv - p.at_in_truck.z)))
            .sum::<f64>()
            + masses[2].mass_kg * lift;
        assert!(
            (w.normal_force_n - want).abs() < 1e-12 * want,
            "{} vs {want}",
            w.normal_force_n
        );
        let supports = rect().map(|at| Support {
            at,
            stiffness_n_per_m: 2.0e5,
        });
        let r = statics::solve_exact(&supports, w.normal_force_n, w.zero_moment_point_m).unwrap();
        let sum: f64 = r.load_n.iter().sum();
        assert!((sum - want).abs() < 1e-9 * want, "{sum} vs {want}");
    }

    #[test]
    fn a_horizontal_acceleration_moves_the_zmp_by_h_a_over_g() {
        let (x, y, h) = (1.8, -0.2, 2.4);
        for (ax, ay) in [(1.5, 0.0), (-2.0, 0.0), (0.0, 0.8)] {
            let motion = TruckMotion {
                accel_m_s2: DVec3::new(ax, ay, 0.0),
                ..TruckMotion::AT_REST
            };
            let one = MassItem::Point(MovingPoint::fixed(500.0, DVec3::new(x, y, h)));
            let w = applied_wrench(&[one], &motion, flat()).unwrap();
            let p = DVec2::new(x - h * ax / G, y - h * ay / G);
            assert!(
                (w.zero_moment_point_m - p).length() < 1e-12,
                "{}",
                w.zero_moment_point_m
            );
            assert!((w.normal_force_n - 500.0 * G).abs() < 1e-9);
        }
    }

    #[test]
    fn the_route_frame_turns_with_the_path_and_its_rates_are_the_time_derivatives() {
        let route = |t: f64| {
            // Speed v0 + a t; curvatures affine in distance s = v0 t + a t^2 / 2.
            let (v0, a, k0, dk, kv0, dkv) = (5.0, 1.0, 0.08, 0.01, -0.02, 0.003);
            let s = v0 * t + 0.5 * a * t * t;
            RouteMotion {
                speed_m_s: v0 + a * t,
                accel_m_s2: a,
                curvature_1_m: k0 + dk * s,
                curvature_rate_1_m2: dk,
                vertical_curvature_1_m: kv0 + dkv * s,
                vertical_curvature_rate_1_m2: dkv,
            }
        };
        let m = TruckMotion::along_route(&route(0.0));
        // a0 = (v', v^2 k, v^2 kv), Omega = (0, -v kv, v k) at v 5, k 0.08, kv -0.02.
        assert!(near(m.accel_m_s2, DVec3::new(1.0, 2.0, -0.5), 1e-14));
        assert!(near(m.omega_rad_s, DVec3::new(0.0, 0.1, 0.4), 1e-14));
        // The origin's acceleration is d(v x)/dt = v' x + Omega x v x.
        assert!(near(
            m.accel_m_s2,
            DVec3::X + m.omega_rad_s.cross(DVec3::X * 5.0),
            1e-14
        ));
        let dt = 1e-5;
        let (ahead, behind) = (
            TruckMotion::along_route(&route(dt)),
            TruckMotion::along_route(&route(-dt)),
        );
        let rate = (ahead.omega_rad_s - behind.omega_rad_s) / (2.0 * dt);
        assert!(
            near(m.omega_dot_rad_s2, rate, 1e-8),
            "{} vs {rate}",
            m.omega_dot_rad_s2
        );
    }

    #[test]
    fn a_body_turning_on_a_turning_truck_adds_the_transport_term() {
        let truck = TruckMotion {
            omega_rad_s: DVec3::new(0.0, 0.0, 0.5),
            omega_dot_rad_s2: DVec3::new(0.0, 0.1, 0.0),
            ..TruckMotion::AT_REST
        };
        let (w, a) = truck.body_rates(DVec3::new(0.0, -0.4, 0.0), DVec3::new(0.0, 0.0, 0.2));
        assert!(near(w, DVec3::new(0.0, -0.4, 0.5), 1e-15));
        // alpha = Omega' + alpha_rel + Omega x omega_rel; z x (-0.4 y) = 0.4 x, times 0.5.
        assert!(near(a, DVec3::new(0.2, 0.1, 0.2), 1e-15), "{a}");
    }

    #[test]
    fn at_rest_the_edge_moments_give_section_2s_moment_ratio() {
        let masses = some_masses();
        let items = fixed_points(&masses);
        let ground = Ground {
            // Right side lower, so the heavy mass out on the right overturns.
            side_tilt_rad: -6f64.to_radians(),
            inclination_rad: 2f64.to_radians(),
        };
        let g = gravity_in_truck_m_s2(&ground);
        let load = mass::weight_load(&masses, &ground);
        let contacts = rect();
        let s = stability::assess(&contacts, load.point_in_truck, &masses, g / G);
        let edge = EdgeLine {
            point_m: contacts[s.tipping_edge.from.index()],
            dir: contacts[s.tipping_edge.to.index()] - contacts[s.tipping_edge.from.index()],
        };
        assert_eq!(s.tipping_edge.describe(), "right side");
        let e = edge_moments(&items, &TruckMotion::AT_REST, g, &edge).unwrap();
        let (ours, theirs) = (e.ratio().unwrap(), s.moment_ratio.unwrap());
        assert!((ours - theirs).abs() < 1e-12 * theirs, "{ours} vs {theirs}");
    }

    #[test]
    fn in_motion_the_edge_moments_net_to_the_normal_force_at_the_zmp() {
        let motion = TruckMotion::along_route(&RouteMotion {
            speed_m_s: 4.0,
            accel_m_s2: -1.2,
            curvature_1_m: 0.06,
            curvature_rate_1_m2: 0.004,
            vertical_curvature_1_m: -0.01,
            vertical_curvature_rate_1_m2: 0.0,
        });
        let mut items = fixed_points(&some_masses());
        items.push(MassItem::Box(MovingBox {
            centre: MovingPoint {
                vel_rel_m_s: DVec3::new(-0.3, 0.5, 0.1),
                accel_rel_m_s2: DVec3::new(0.2, -0.4, 0.3),
                ..MovingPoint::fixed(700.0, DVec3::new(3.5, -1.0, 3.8))
            },
            truck_from_box: DMat3::from_rotation_z(-0.9) * DMat3::from_rotation_y(-0.5),
            edges_m: [6.0, 0.45, 0.5],
            omega_rel_rad_s: DVec3::new(0.0, 0.1, -0.3),
            alpha_rel_rad_s2: DVec3::new(0.05, 0.0, 0.6),
        }));
        let g = flat();
        let w = applied_wrench(&items, &motion, g).unwrap();
        let c = rect();
        // The hull in counter-clockwise order: rear right, front right, front left, rear left.
        let ccw = [c[3], c[1], c[0], c[2]];
        for i in 0..4 {
            let (a, b) = (ccw[i], ccw[(i + 1) % 4]);
            let edge = EdgeLine {
                point_m: a,
                dir: b - a,
            };
            let e = edge_moments(&items, &motion, g, &edge).unwrap();
            let d = stability::signed_distance_to_edge(w.zero_moment_point_m, a, b);
            let net = e.stabilising_nm - e.overturning_nm;
            assert!(
                (net - w.normal_force_n * d).abs() < 1e-9 * w.normal_force_n,
                "edge {i}: {net} vs {}",
                w.normal_force_n * d
            );
        }
    }

    #[test]
    fn a_couple_is_its_own_term_of_the_moment_ratio() {
        // A box 1 m inside the right side (the edge along +x at y = -1), rolling faster and
        // faster towards the left: its couple -I_xx A about x counts apart from its weight.
        let (m, edges) = (100.0, [2.0, 1.0, 1.0]);
        let ixx = m / 12.0 * 2.0;
        let right = EdgeLine {
            point_m: DVec2::new(0.0, -1.0),
            dir: DVec2::new(4.0, 0.0),
        };
        for roll in [3.0, -3.0] {
            let item = MassItem::Box(MovingBox {
                alpha_rel_rad_s2: DVec3::X * roll,
                ..MovingBox::fixed(m, DVec3::new(2.0, 0.0, 0.5), DMat3::IDENTITY, edges)
            });
            let e = edge_moments(&[item], &TruckMotion::AT_REST, flat(), &right).unwrap();
            // Weight m g at 1 m inside; the couple -I_xx roll about the edge's +x.
            let (stab, over) = if roll > 0.0 {
                (m * G + ixx * roll, 0.0)
            } else {
                (m * G, ixx * -roll)
            };
            assert!((e.stabilising_nm - stab).abs() < 1e-12 * stab, "{e:?}");
            assert!((e.overturning_nm - over).abs() < 1e-12 * stab, "{e:?}");
            assert_eq!(e.ratio().is_none(), roll > 0.0);
        }
    }

    #[test]
    fn the_reference_machine_at_rest_weighs_as_section_2_says() {
        let sc = crate::scenario::load("paper-fig4", &[]).unwrap();
        let ground = Ground {
            side_tilt_rad: -4f64.to_radians(),
            inclination_rad: 3f64.to_radians(),
        };
        let machine = sc.machine_on(ground);
        let mut pose = sc.pose;
        for (theta1_deg, ext_m) in [(-15.0, 0.0), (90.0, 3.683), (200.0, 1.5)] {
            pose.theta1_rad = f64::to_radians(theta1_deg);
            pose.ext_m = ext_m;
            let (boom, masses) = crate::physics::solve::posed_masses(&machine, &pose);
            let items = machine_items(&machine, &boom);
            assert_eq!(items.len(), masses.len());
            for (i, p) in items.iter().zip(&masses) {
                assert_eq!(
                    (i.centre().mass_kg, i.centre().at_m),
                    (p.mass_kg, p.at_in_truck)
                );
            }
            let w = applied_wrench(
                &items,
                &TruckMotion::AT_REST,
                gravity_in_truck_m_s2(&ground),
            )
            .unwrap();
            let load = mass::weight_load(&masses, &ground);
            assert!((w.zero_moment_point_m - load.point_in_truck).length() < 1e-12);
            assert!((w.normal_force_n - load.normal_n).abs() < 1e-12 * load.normal_n);
            // Yawing, the boxes add couples: the moment is no longer the points' alone.
            let yaw = TruckMotion {
                omega_rad_s: DVec3::Z * 0.3,
                omega_dot_rad_s2: DVec3::Z * 0.2,
                ..TruckMotion::AT_REST
            };
            let boxes = applied_wrench(&items, &yaw, DVec3::new(0.0, 0.0, -G)).unwrap();
            let points =
                applied_wrench(&fixed_points(&masses), &yaw, DVec3::new(0.0, 0.0, -G)).unwrap();
            assert_eq!(boxes.force_n, points.force_n);
            assert!(
                (boxes.moment_nm.z - points.moment_nm.z).abs() > 1.0,
                "{theta1_deg}"
            );
        }
    }

    #[test]
    fn lifting_the_truck_or_feeding_it_nan_is_refused() {
        let one = [MassItem::Point(MovingPoint::fixed(10.0, DVec3::Z))];
        let falling = TruckMotion {
            accel_m_s2: DVec3::new(0.0, 0.0, -G),
            ..TruckMotion::AT_REST
        };
        // Free fall: nothing presses on the ground (N = 0 exactly).
        assert_eq!(
            applied_wrench(&one, &falling, flat()),
            Err(WrenchError::NoSupport {
                normal_force_n: 0.0
            })
        );
        let mut bad = one;
        if let MassItem::Point(p) = &mut bad[0] {
            p.accel_rel_m_s2.x = f64::NAN;
        }
        assert_eq!(
            applied_wrench(&bad, &TruckMotion::AT_REST, flat()),
            Err(WrenchError::NonFinite {
                what: "relative acceleration"
            })
        );
        let spin_inf = TruckMotion {
            omega_rad_s: DVec3::new(0.0, f64::INFINITY, 0.0),
            ..TruckMotion::AT_REST
        };
        assert!(matches!(
            applied_wrench(&one, &spin_inf, flat()),
            Err(WrenchError::NonFinite { .. })
        ));
        let neg = [MassItem::Point(MovingPoint::fixed(-1.0, DVec3::Z))];
        assert!(matches!(
            applied_wrench(&neg, &TruckMotion::AT_REST, flat()),
            Err(WrenchError::NegativeMass { .. })
        ));
        // Overflow in the sums is refused, not passed on as infinity.
        let huge = [MassItem::Point(MovingPoint::fixed(1e10, DVec3::X * 1e300))];
        assert!(matches!(
            applied_wrench(&huge, &TruckMotion::AT_REST, flat()),
            Err(WrenchError::NonFinite { .. })
        ));
        let nowhere = EdgeLine {
            point_m: DVec2::ZERO,
            dir: DVec2::ZERO,
        };
        assert!(matches!(
            edge_moments(&one, &TruckMotion::AT_REST, flat(), &nowhere),
            Err(WrenchError::DegenerateEdge { .. })
        ));
        let msg = WrenchError::NoSupport {
            normal_force_n: -1234.5,
        }
        .to_string();
        assert!(msg.contains("-1234"), "{msg}");
    }
}
