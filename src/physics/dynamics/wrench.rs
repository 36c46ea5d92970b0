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

use crate::physics::mass::{self, PointMass};
use crate::physics::model::Ground;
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
        TruckMotion {
            accel_m_s2: DVec3::new(dv, v * v * k, v * v * kv),
            omega_rad_s: DVec3::new(0.0, -v * kv, v * k),
            omega_dot_rad_s2: DVec3::new(
                0.0,
                -(dv * kv + v * v * route.vertical_curvature_rate_1_m2),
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
