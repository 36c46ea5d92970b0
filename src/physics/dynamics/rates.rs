//! Link rates (shared/MODEL.md 11.1, "Boom motion"): the velocity and acceleration of every
//! link's centre of mass and the link's angular velocity and acceleration, all relative to the
//! truck and in truck-frame components, from the pose, its rates and its accelerations.
//!
//! Exact, by propagating the rigid-body formulas down the serial chain of
//! [`kinematics::forward`] (the same frames, so the rates
//! belong to the positions the statics weighs). For link `i` with parent frame `P` (the mount
//! for the first link), joint axis `u = R_P axis` in the truck frame, rate `q'` and acceleration
//! `q''` of its variable, and `d` the vector from `P`'s origin to link `i`'s origin:
//!
//! ```text
//! revolute:   omega_i = omega_P + u q'          alpha_i = alpha_P + u q'' + omega_P x u q'
//! prismatic:  omega_i = omega_P                 alpha_i = alpha_P
//! origin:     v_i = v_P + omega_P x d  (+ u q' prismatic)
//!             a_i = a_P + alpha_P x d + omega_P x (omega_P x d)
//!                   (+ 2 omega_P x u q' + u q'' prismatic)
//! centre:     r = c_i - o_i,  v_c = v_i + omega_i x r,  a_c = a_i + alpha_i x r + omega_i x (omega_i x r)
//! ```
//!
//! `alpha` is the time derivative of `omega` seen in the truck frame, as
//! [`TruckMotion::body_rates`](super::wrench::TruckMotion::body_rates) expects. This is
//! `a_rel = J q'' + J' q'` without forming `J`. Pure: no I/O.

use glam::DVec3;

use super::profile::PoseState;
use super::wrench::{machine_items, MassItem};
use crate::physics::kinematics::{self, BoomState};
use crate::physics::model::{Boom, Joint, Machine};

/// The motion of one link (or of the payload point) relative to the truck, truck frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinkRates {
    /// Velocity of the centre of mass relative to the truck, m/s.
    pub vel_rel_m_s: DVec3,
    /// Acceleration of the centre of mass relative to the truck, m/s^2.
    pub accel_rel_m_s2: DVec3,
    /// Angular velocity relative to the truck, rad/s.
    pub omega_rel_rad_s: DVec3,
    /// Rate of `omega_rel` seen in the truck frame, rad/s^2.
    pub alpha_rel_rad_s2: DVec3,
}

/// The posed boom and the rates of each of its links.
#[derive(Debug, Clone, PartialEq)]
pub struct BoomRates {
    /// The posed boom at `state.q` ([`kinematics::forward`]).
    pub state: BoomState,
    /// One per link, in `BoomState`'s (chain) order.
    pub links: Vec<LinkRates>,
    /// The payload point's motion (that of the link carrying it), if a link carries it.
    pub payload: Option<LinkRates>,
}

/// The motion of a link's frame origin and of the frame itself, relative to the truck.
#[derive(Clone, Copy)]
struct FrameRates {
    vel: DVec3,
    accel: DVec3,
    omega: DVec3,
    alpha: DVec3,
}

const AT_REST: FrameRates = FrameRates {
    vel: DVec3::ZERO,
    accel: DVec3::ZERO,
    omega: DVec3::ZERO,
    alpha: DVec3::ZERO,
};

/// Every link's rates for the pose trajectory's state at one instant (see the module doc).
pub fn link_rates(boom: &Boom, state: &PoseState) -> BoomRates {
    let posed = kinematics::forward(boom, &state.q);
    let mut links = Vec::with_capacity(boom.links.len());
    let mut payload = None;
    let mut parent_origin = boom.mount_in_truck;
    let mut parent_rot = glam::DMat3::IDENTITY;
    let mut parent = AT_REST;
    for ((link, frame), &com) in boom
        .links
        .iter()
        .zip(&posed.truck_from_link)
        .zip(&posed.com_in_truck)
    {
        let origin = frame.translation;
        let d = origin - parent_origin;
        let w = parent.omega;
        let mut this = FrameRates {
            vel: parent.vel + w.cross(d),
            accel: parent.accel + parent.alpha.cross(d) + w.cross(w.cross(d)),
            omega: w,
            alpha: parent.alpha,
        };
        match link.joint {
            Joint::Revolute { axis, var, .. } => {
                let u = parent_rot * axis;
                let (qd, qdd) = (state.rate(var), state.acceleration(var));
                this.omega += u * qd;
                this.alpha += u * qdd + w.cross(u * qd);
            }
            Joint::Prismatic { axis, var } => {
                let u = parent_rot * axis;
                let (qd, qdd) = (state.rate(var), state.acceleration(var));
                this.vel += u * qd;
                this.accel += 2.0 * w.cross(u * qd) + u * qdd;
            }
            Joint::Fixed => {}
        }
        let r = com - origin;
        let rates = LinkRates {
            vel_rel_m_s: this.vel + this.omega.cross(r),
            accel_rel_m_s2: this.accel
                + this.alpha.cross(r)
                + this.omega.cross(this.omega.cross(r)),
            omega_rel_rad_s: this.omega,
            alpha_rel_rad_s2: this.alpha,
        };
        if link.carries_payload {
            payload = Some(rates);
        }
        links.push(rates);
        parent = this;
        parent_origin = origin;
        parent_rot = frame.matrix3;
    }
    BoomRates {
        state: posed,
        links,
        payload,
    }
}

/// Every mass of the machine at `state.q`, as [`machine_items`] lists them (truck parts, the
/// four unsprung masses, the boom links, the payload), with the boom links' and the payload's
/// motion relative to the truck filled from [`link_rates`]. Truck parts and unsprung masses stay
/// fixed to the truck.
pub fn moving_items(machine: &Machine, state: &PoseState) -> Vec<MassItem> {
    let rates = link_rates(&machine.boom, state);
    let mut items = machine_items(machine, &rates.state);
    let first_link = machine.parts.len() + 4;
    let n_links = rates.links.len();
    for (item, r) in items[first_link..first_link + n_links]
        .iter_mut()
        .zip(&rates.links)
    {
        if let MassItem::Box(b) = item {
            b.centre.vel_rel_m_s = r.vel_rel_m_s;
            b.centre.accel_rel_m_s2 = r.accel_rel_m_s2;
            b.omega_rel_rad_s = r.omega_rel_rad_s;
            b.alpha_rel_rad_s2 = r.alpha_rel_rad_s2;
        }
    }
    if let (Some(r), Some(MassItem::Point(p))) =
        (rates.payload, items.get_mut(first_link + n_links))
    {
        p.vel_rel_m_s = r.vel_rel_m_s;
        p.accel_rel_m_s2 = r.accel_rel_m_s2;
    }
    items
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::dynamics::wrench::{applied_wrench, TruckMotion};
    use crate::physics::model::{Ground, Pose, PoseVar};
    use glam::DMat3;

    fn machine() -> (Machine, Pose) {
        let sc = crate::scenario::load("paper-fig4", &[]).unwrap();
        let machine = sc.machine_on(Ground {
            side_tilt_rad: 0.0,
            inclination_rad: 0.0,
        });
        let mut pose = sc.pose;
        pose.theta1_rad = 40f64.to_radians();
        pose.theta3_rad = 25f64.to_radians();
        pose.theta4_rad = 10f64.to_radians();
        pose.ext_m = 1.2;
        (machine, pose)
    }

    /// A state with only the given rates and accelerations (in `PoseVar::ALL` order).
    fn state(q: Pose, q_dot: [f64; 5], q_ddot: [f64; 5]) -> PoseState {
        PoseState { q, q_dot, q_ddot }
    }

    /// The pose on q(t) = q0 + q' t + q'' t^2 / 2.
    fn pose_at(s: &PoseState, t: f64) -> Pose {
        let mut p = s.q;
        for (i, &var) in PoseVar::ALL.iter().enumerate() {
            p.set(
                var,
                s.q.get(var) + s.q_dot[i] * t + 0.5 * s.q_ddot[i] * t * t,
            );
        }
        p
    }

    /// The angular velocity in the skew part of R' R^T.
    fn skew_vector(m: DMat3) -> DVec3 {
        0.5 * DVec3::new(
            m.y_axis.z - m.z_axis.y,
            m.z_axis.x - m.x_axis.z,
            m.x_axis.y - m.y_axis.x,
        )
    }

    fn moving_state(q: Pose) -> PoseState {
        state(
            q,
            [0.11, -0.07, 0.09, -0.13, 0.25],
            [0.05, 0.04, -0.06, 0.08, -0.15],
        )
    }

    #[test]
    fn at_rest_every_rate_is_zero() {
        let (machine, pose) = machine();
        let r = link_rates(&machine.boom, &state(pose, [0.0; 5], [0.0; 5]));
        assert_eq!(r.links.len(), machine.boom.links.len());
        assert_eq!(r.state, kinematics::forward(&machine.boom, &pose));
        for l in r.links.iter().chain(r.payload.iter()) {
            assert_eq!(*l, LinkRates::default());
        }
        // And the items are machine_items' exactly.
        let items = moving_items(&machine, &state(pose, [0.0; 5], [0.0; 5]));
        assert_eq!(items, machine_items(&machine, &r.state));
    }

    #[test]
    fn velocities_and_accelerations_are_the_derivatives_of_the_forward_kinematics() {
        let (machine, pose) = machine();
        let s = moving_state(pose);
        let r = link_rates(&machine.boom, &s);
        let at = |t: f64| kinematics::forward(&machine.boom, &pose_at(&s, t));
        // Central first differences at h = 1e-5: truncation h^2 x''' / 6 ~ 1e-11 m/s, rounding
        // eps |x| / h ~ 1e-10 m/s. Second differences at h = 1e-3 (at 1e-5 the rounding,
        // eps |x| / h^2, would be 1e-5): truncation h^2 x'''' / 12 ~ 1e-8, rounding ~ 1e-8.
        // Measured on this pose: 6e-11 m/s, 8e-9 m/s^2, 4e-12 rad/s; a dropped Coriolis term
        // of the chain shows as 3e-4 m/s^2.
        let h = 1e-5;
        let (ahead, here, behind) = (at(h), at(0.0), at(-h));
        let h2 = 1e-3;
        let (far_ahead, far_behind) = (at(h2), at(-h2));
        for (i, l) in r.links.iter().enumerate() {
            let v = (ahead.com_in_truck[i] - behind.com_in_truck[i]) / (2.0 * h);
            assert!(
                (l.vel_rel_m_s - v).length() < 1e-9,
                "link {i}: {} vs {v}",
                l.vel_rel_m_s
            );
            let a = (far_ahead.com_in_truck[i] - 2.0 * here.com_in_truck[i]
                + far_behind.com_in_truck[i])
                / (h2 * h2);
            assert!(
                (l.accel_rel_m_s2 - a).length() < 1e-7,
                "link {i}: {} vs {a}",
                l.accel_rel_m_s2
            );
            let rdot = (ahead.truck_from_link[i].matrix3 - behind.truck_from_link[i].matrix3)
                * (1.0 / (2.0 * h));
            let w = skew_vector(rdot * here.truck_from_link[i].matrix3.transpose());
            assert!(
                (l.omega_rel_rad_s - w).length() < 1e-10,
                "link {i}: {} vs {w}",
                l.omega_rel_rad_s
            );
            // alpha is the rate of omega seen in the truck frame: difference the exact omegas.
            let (wa, wb) = (
                link_rates(
                    &machine.boom,
                    &PoseState {
                        q: pose_at(&s, h),
                        q_dot: rate_at(&s, h),
                        ..s
                    },
                ),
                link_rates(
                    &machine.boom,
                    &PoseState {
                        q: pose_at(&s, -h),
                        q_dot: rate_at(&s, -h),
                        ..s
                    },
                ),
            );
            let alpha = (wa.links[i].omega_rel_rad_s - wb.links[i].omega_rel_rad_s) / (2.0 * h);
            assert!(
                (l.alpha_rel_rad_s2 - alpha).length() < 1e-9,
                "link {i}: {} vs {alpha}",
                l.alpha_rel_rad_s2
            );
        }
        // The motion reaches the end of the chain and the payload follows its link.
        assert!(r.links.iter().all(|l| l.omega_rel_rad_s.length() > 1e-3));
        assert!(r.links.last().unwrap().accel_rel_m_s2.length() > 1e-2);
        let carrier = machine.boom.links.iter().position(|l| l.carries_payload);
        assert_eq!(r.payload, carrier.map(|i| r.links[i]));
        assert!(r.payload.is_some());
    }

    /// The rates on q(t): q' + q'' t.
    fn rate_at(s: &PoseState, t: f64) -> [f64; 5] {
        std::array::from_fn(|i| s.q_dot[i] + s.q_ddot[i] * t)
    }

    /// The turntable's axis in the truck frame, through its joint origin.
    fn turntable_axis(machine: &Machine, posed: &BoomState) -> (DVec3, DVec3) {
        let Joint::Revolute { axis, var, .. } = machine.boom.links[0].joint else {
            panic!("the reference turntable is revolute");
        };
        assert_eq!(var, PoseVar::Theta1);
        (posed.truck_from_link[0].translation, axis)
    }

    #[test]
    fn a_turntable_at_constant_rate_pulls_every_centre_towards_its_axis() {
        let (machine, pose) = machine();
        let w = 0.2;
        let r = link_rates(
            &machine.boom,
            &state(pose, [w, 0.0, 0.0, 0.0, 0.0], [0.0; 5]),
        );
        let (o, u) = turntable_axis(&machine, &r.state);
        assert_eq!(u, DVec3::Z);
        for (i, l) in r.links.iter().enumerate() {
            // By hand: the radial vector from the axis, its length rho.
            let c = r.state.com_in_truck[i];
            let radial = DVec3::new(c.x - o.x, c.y - o.y, 0.0);
            let rho = radial.length();
            let want = -radial * (w * w);
            assert!(
                (l.accel_rel_m_s2 - want).length() < 1e-12,
                "link {i}: {} vs {want}",
                l.accel_rel_m_s2
            );
            assert!((l.accel_rel_m_s2.length() - w * w * rho).abs() < 1e-12);
            assert!((l.vel_rel_m_s.length() - w * rho).abs() < 1e-12);
            assert_eq!(l.omega_rel_rad_s, DVec3::Z * w);
            assert_eq!(l.alpha_rel_rad_s2, DVec3::ZERO);
        }
        assert!(r.links.iter().any(|l| l.accel_rel_m_s2.length() > 0.1));
    }

    #[test]
    fn extending_the_telescope_moves_the_links_beyond_it_along_its_axis() {
        let (machine, pose) = machine();
        let rate = 0.3;
        let r = link_rates(
            &machine.boom,
            &state(pose, [0.0, 0.0, 0.0, 0.0, rate], [0.0; 5]),
        );
        let tele = machine
            .boom
            .links
            .iter()
            .position(|l| matches!(l.joint, Joint::Prismatic { .. }))
            .expect("the reference boom telescopes");
        let Joint::Prismatic { axis, .. } = machine.boom.links[tele].joint else {
            unreachable!()
        };
        // The telescope's axis in the truck frame: its frame turns as its parent's does.
        let u = r.state.truck_from_link[tele].matrix3 * axis;
        for (i, l) in r.links.iter().enumerate() {
            let want = if i < tele { DVec3::ZERO } else { u * rate };
            assert!(
                (l.vel_rel_m_s - want).length() < 1e-14,
                "link {i}: {}",
                l.vel_rel_m_s
            );
            assert_eq!(l.omega_rel_rad_s, DVec3::ZERO);
            assert!(l.accel_rel_m_s2.length() < 1e-14);
        }
        assert!((r.links[tele].vel_rel_m_s.length() - rate).abs() < 1e-14);
    }

    #[test]
    fn a_turning_turntable_weighs_the_centrifugal_force_of_the_boom() {
        let (machine, pose) = machine();
        let w = 0.15;
        let s = state(pose, [w, 0.0, 0.0, 0.0, 0.0], [0.0; 5]);
        let items = moving_items(&machine, &s);
        let g = DVec3::new(0.0, 0.0, -crate::units::G_M_PER_S2);
        let wrench = applied_wrench(&items, &TruckMotion::AT_REST, g).unwrap();
        // By hand: sum m omega^2 rho, outwards from the axis, over the links and the payload.
        let posed = kinematics::forward(&machine.boom, &pose);
        let (o, _) = turntable_axis(&machine, &posed);
        let outward = |c: DVec3| DVec3::new(c.x - o.x, c.y - o.y, 0.0);
        let mut want: DVec3 = machine
            .boom
            .links
            .iter()
            .zip(&posed.com_in_truck)
            .map(|(l, &c)| l.solid.mass_kg * w * w * outward(c))
            .sum();
        if let Some(p) = posed.payload_in_truck {
            want += machine.boom.payload_kg * w * w * outward(p);
        }
        assert!(want.length() > 10.0, "{want}");
        assert!(
            (wrench.inertial_force_n - want).length() < 1e-9 * want.length(),
            "{} vs {want}",
            wrench.inertial_force_n
        );
        // The vertical load is the weight's: the normal force does not change.
        let still =
            applied_wrench(&machine_items(&machine, &posed), &TruckMotion::AT_REST, g).unwrap();
        assert!((wrench.normal_force_n - still.normal_force_n).abs() < 1e-9 * still.normal_force_n);
    }
}
