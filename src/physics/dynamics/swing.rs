//! The largest safe swing rate of a pose (shared/MODEL.md 11.1, "The largest safe swing rate"):
//! the largest turntable rate `omega` such that the stability margin stays at least the
//! required margin in every phase of a swing through the pose, the truck at rest and the other
//! joints still: accelerating from rest at the acceleration limit `a`, cruising at `omega`,
//! braking at the stopping limit `b`, in either direction.
//!
//! With one revolute joint moving, every link's acceleration relative to the truck is
//! `alpha u x r + w² u x (u x r)` and its couple `-(I u alpha + w² u x I u)`: the applied
//! wrench is affine in `w²` and in the angular acceleration `alpha` (the sign of `w` does not
//! enter). So is `N d_e` for each edge `e` of the support polygon, `N` the normal force and
//! `d_e` the zero-moment point's signed distance inside the edge, because `N p = (M_y, -M_x)`.
//! The margin is at least `m >= 0` exactly when every `h_e = N (d_e - m)` is 0 or more (the
//! margin is the smallest `d_e` inside the polygon and negative outside it). Three wrenches give
//! each `h_e`'s coefficients: at rest, cruising at 1 rad/s, and accelerating at 1 rad/s² from
//! rest:
//!
//! ```text
//! h_e(w², alpha) = h_e(rest) + (h_e(cruise) - h_e(rest)) w² + (h_e(accel) - h_e(rest)) alpha
//! ```
//!
//! The phases of a swing in direction `s = ±1` (theta1 increasing or decreasing) hold `alpha`
//! fixed while `w²` runs from 0 to `omega²`:
//!
//! ```text
//! phase        alpha    w² from 0 (the rest end)      to omega² (the rate end)
//! accelerate   s a      start of the acceleration      end of the acceleration
//! cruise       0        (at rest)                      cruise
//! brake        -s b     end of the braking             start of the braking
//! ```
//!
//! Each `h_e` is affine along a phase, so checking the ends is exact. The rest ends do not
//! depend on `omega`: if one fails, the largest safe rate is 0 ([`SwingPhase::Rest`],
//! [`SwingPhase::AccelerationStart`] or [`SwingPhase::BrakingEnd`] says which). Otherwise each
//! rate end with a negative `w²` coefficient `c` bounds `omega² <= h_e(0, alpha) / -c`, and the
//! largest safe rate is the square root of the smallest bound; with none ("no rate brings the
//! margin below the required one", for instance a boom whose centrifugal loads push the
//! zero-moment point inwards) it is unbounded (`None`). The result is not capped at the
//! turntable's rate limit; the limit comes back beside it.
//!
//! Units: SI inside (rad, rad/s, rad/s², m, N). Pure: no I/O.

use glam::DVec2;

use super::profile::{JointLimits, PoseState};
use super::rates::moving_items;
use super::wrench::{applied_wrench, gravity_in_truck_m_s2, TruckMotion, WrenchError};
use crate::physics::model::{Ground, Machine, Pose};
use crate::physics::num::Sig;
use crate::physics::solve::contact_points;
use crate::physics::stability::{nearest_edge, support_polygon, Edge};

/// A `w²` coefficient this small against the edge's moments (relative to `N` times the
/// footprint's size) is rounding, not a bound: it would bind only at rates beyond about 1e5
/// rad/s.
const W2_ROUNDING: f64 = 1e-12;

/// Why the largest safe swing rate could not be computed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SwingError {
    /// A turntable limit that is not a positive finite number; fix the scenario's limit.
    #[error("the turntable's {what} is {} rad/s^{power}; it must be a positive finite number", Sig(*value))]
    BadLimit {
        /// `rate limit`, `acceleration limit` or `stopping limit`.
        what: &'static str,
        /// The value given, rad/s (rate) or rad/s² (acceleration, stop).
        value: f64,
        /// 1 for the rate, 2 for the accelerations.
        power: u8,
    },
    /// A required margin below 0 m or not finite (`safety.margin_threshold_m` takes 0 to 5 m).
    #[error("the required stability margin is {} m; it must be a finite number of 0 m or more", Sig(*margin_m))]
    BadMargin {
        /// The margin given, m.
        margin_m: f64,
    },
    /// The wrench of one of the three probing states could not be formed (a non-finite input,
    /// or a swing that lifts the truck).
    #[error(transparent)]
    Wrench(#[from] WrenchError),
}

/// Where in a swing through the pose the margin binds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SwingPhase {
    /// At rest: the pose fails the required margin standing still (the largest safe rate is 0).
    Rest,
    /// Just after starting from rest at the acceleration limit (rate 0; the largest safe rate
    /// is 0).
    AccelerationStart,
    /// At the end of the acceleration, at the rate.
    AccelerationEnd,
    /// Cruising at the rate.
    Cruise,
    /// At the start of the braking, at the rate.
    BrakingStart,
    /// Just before stopping at the stopping limit (rate 0; the largest safe rate is 0).
    BrakingEnd,
}

impl SwingPhase {
    /// The name records use: `rest`, `acceleration_start`, `acceleration_end`, `cruise`,
    /// `braking_start`, `braking_end`.
    pub fn name(self) -> &'static str {
        match self {
            SwingPhase::Rest => "rest",
            SwingPhase::AccelerationStart => "acceleration_start",
            SwingPhase::AccelerationEnd => "acceleration_end",
            SwingPhase::Cruise => "cruise",
            SwingPhase::BrakingStart => "braking_start",
            SwingPhase::BrakingEnd => "braking_end",
        }
    }

    /// Whether the phase end is at rest (rate 0), so that it does not depend on the rate.
    pub fn at_rest(self) -> bool {
        matches!(
            self,
            SwingPhase::Rest | SwingPhase::AccelerationStart | SwingPhase::BrakingEnd
        )
    }
}

/// The direction of a swing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SwingDirection {
    /// theta1 increasing: counter-clockwise seen from above.
    Increasing,
    /// theta1 decreasing: clockwise seen from above.
    Decreasing,
}

impl SwingDirection {
    /// The name records use: `increasing` or `decreasing` (theta1).
    pub fn name(self) -> &'static str {
        match self {
            SwingDirection::Increasing => "increasing",
            SwingDirection::Decreasing => "decreasing",
        }
    }

    fn sign(self) -> f64 {
        match self {
            SwingDirection::Increasing => 1.0,
            SwingDirection::Decreasing => -1.0,
        }
    }
}

/// The phase end, direction and edge where the margin reaches the required margin first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingBinding {
    /// The phase end.
    pub phase: SwingPhase,
    /// The swing's direction; `None` at rest and cruising (where it does not matter).
    pub direction: Option<SwingDirection>,
    /// The support polygon's edge the zero-moment point reaches.
    pub edge: Edge,
    /// The angular acceleration there, rad/s² (signed: theta1's).
    pub accel_rad_s2: f64,
}

/// The largest safe swing rate of one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingLimit {
    /// The largest turntable rate that keeps the required margin through the swing, rad/s
    /// (0 when the pose fails at a rest end of a phase); `None`: unbounded, no rate brings the
    /// margin below the required one. Not capped at [`SwingLimit::rate_limit_rad_s`].
    pub max_rate_rad_s: Option<f64>,
    /// Where it binds; `None` exactly when the rate is unbounded.
    pub binding: Option<SwingBinding>,
    /// The turntable's rate limit (`[boom.rates]`), rad/s, for consumers that show both.
    pub rate_limit_rad_s: f64,
    /// The margin standing still (section 2's), m.
    pub rest_margin_m: f64,
}

impl SwingLimit {
    /// The largest safe rate in deg/s (`max_safe_swing_rate_deg_s`); `None`: unbounded.
    pub fn max_rate_deg_s(&self) -> Option<f64> {
        self.max_rate_rad_s.map(f64::to_degrees)
    }

    /// Whether the pose already fails the required margin standing still.
    pub fn unsafe_at_rest(&self) -> bool {
        self.binding.is_some_and(|b| b.phase == SwingPhase::Rest)
    }

    /// Whether the largest safe rate is below the turntable's rate limit (a swing at the
    /// machine's full rate would break the margin).
    pub fn below_rate_limit(&self) -> bool {
        self.max_rate_rad_s
            .is_some_and(|w| w < self.rate_limit_rad_s)
    }
}

/// `N d_e` and `N` as affine functions of `(w², alpha)`: `c0 + cw w² + ca alpha`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Affine {
    pub(crate) c0: f64,
    pub(crate) cw: f64,
    pub(crate) ca: f64,
}

impl Affine {
    fn from_samples(rest: f64, cruise: f64, accel: f64) -> Affine {
        Affine {
            c0: rest,
            cw: cruise - rest,
            ca: accel - rest,
        }
    }

    pub(crate) fn at(&self, w2: f64, alpha: f64) -> f64 {
        self.c0 + self.cw * w2 + self.ca * alpha
    }
}

/// One edge of the support polygon and its `N d_e` coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct EdgeAffine {
    pub(crate) edge: Edge,
    /// `N d_e`, N m.
    pub(crate) moment: Affine,
}

/// The swing's wrench model of a pose: each edge's `N d_e` and `N`, affine in `(w², alpha)`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SwingModel {
    pub(crate) edges: Vec<EdgeAffine>,
    /// `N`, N.
    pub(crate) normal: Affine,
    /// The zero-moment point at rest, m.
    pub(crate) rest_zmp_m: DVec2,
    /// The footprint's size (the largest contact point distance from the origin), m.
    pub(crate) size_m: f64,
}

/// The state of a turntable swinging at `w` rad/s with `alpha` rad/s², the rest still.
pub(crate) fn swing_state(pose: &Pose, w_rad_s: f64, alpha_rad_s2: f64) -> PoseState {
    PoseState {
        q: *pose,
        q_dot: [w_rad_s, 0.0, 0.0, 0.0, 0.0],
        q_ddot: [alpha_rad_s2, 0.0, 0.0, 0.0, 0.0],
    }
}

/// `(N p, N)` of the wrench at one swing state (`N p = (M_y, -M_x)`).
fn weighted_zmp(
    machine: &Machine,
    pose: &Pose,
    gravity: glam::DVec3,
    w_rad_s: f64,
    alpha_rad_s2: f64,
) -> Result<(DVec2, f64), WrenchError> {
    let items = moving_items(machine, &swing_state(pose, w_rad_s, alpha_rad_s2));
    let w = applied_wrench(&items, &TruckMotion::AT_REST, gravity)?;
    Ok((DVec2::new(w.moment_nm.y, -w.moment_nm.x), w.normal_force_n))
}

/// The affine model of `pose` from three wrenches (rest, 1 rad/s, 1 rad/s²).
pub(crate) fn swing_model(
    machine: &Machine,
    pose: &Pose,
    ground: &Ground,
) -> Result<SwingModel, WrenchError> {
    let g = gravity_in_truck_m_s2(ground);
    let rest = weighted_zmp(machine, pose, g, 0.0, 0.0)?;
    let cruise = weighted_zmp(machine, pose, g, 1.0, 0.0)?;
    let accel = weighted_zmp(machine, pose, g, 0.0, 1.0)?;
    let contacts = contact_points(machine);
    let hull = support_polygon(&contacts);
    let n = hull.len();
    // N d_e = ((b - a) x (N p - N a)) / |b - a|.
    let nd = |(np, nn): (DVec2, f64), a: DVec2, b: DVec2| {
        (b - a).perp_dot(np - nn * a) / (b - a).length()
    };
    let edges = (0..n)
        .map(|i| {
            let (from, a) = hull[i];
            let (to, b) = hull[(i + 1) % n];
            EdgeAffine {
                edge: Edge { from, to },
                moment: Affine::from_samples(nd(rest, a, b), nd(cruise, a, b), nd(accel, a, b)),
            }
        })
        .collect();
    let size_m = contacts.iter().map(|c| c.length()).fold(0.0, f64::max);
    Ok(SwingModel {
        edges,
        normal: Affine::from_samples(rest.1, cruise.1, accel.1),
        rest_zmp_m: rest.0 / rest.1,
        size_m,
    })
}

/// One phase end: its phase, direction and angular acceleration.
#[derive(Clone, Copy)]
struct PhaseEnd {
    phase: SwingPhase,
    direction: Option<SwingDirection>,
    alpha: f64,
}

/// The phase ends of a swing in either direction but standing still (section 2's margin is
/// checked first), in the order ties are reported: the rest ends, then the rate ends; the
/// increasing direction before the decreasing one.
fn phase_ends(accel: f64, stop: f64) -> Vec<PhaseEnd> {
    use SwingDirection::*;
    use SwingPhase::*;
    let mut out = Vec::with_capacity(9);
    let both = |phase, magnitude: f64, along: f64| {
        [Increasing, Decreasing].map(|d| PhaseEnd {
            phase,
            direction: Some(d),
            alpha: along * d.sign() * magnitude,
        })
    };
    out.extend(both(AccelerationStart, accel, 1.0));
    out.extend(both(BrakingEnd, stop, -1.0));
    out.extend(both(AccelerationEnd, accel, 1.0));
    out.push(PhaseEnd {
        phase: Cruise,
        direction: None,
        alpha: 0.0,
    });
    out.extend(both(BrakingStart, stop, -1.0));
    out
}

fn check_limit(what: &'static str, value: f64, power: u8) -> Result<(), SwingError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SwingError::BadLimit { what, value, power })
    }
}

/// The largest turntable rate that keeps `required_margin_m` (m, 0 or more: the scenario's
/// `safety.margin_threshold_m`) through a swing of `pose` on `ground` (the machine's, or the
/// fitted plane of a terrain), the truck at rest, accelerating and stopping at `limits`'
/// acceleration and stopping limits (theta1's, rad/s²); see the module doc. The pose is not
/// checked against the joint limits here (the solve does that).
pub fn max_safe_swing_rate(
    machine: &Machine,
    pose: &Pose,
    ground: &Ground,
    limits: &JointLimits,
    required_margin_m: f64,
) -> Result<SwingLimit, SwingError> {
    check_limit("rate limit", limits.rate_max_per_s, 1)?;
    check_limit("acceleration limit", limits.accel_max_per_s2, 2)?;
    check_limit("stopping limit", limits.stop_max_per_s2, 2)?;
    if !(required_margin_m.is_finite() && required_margin_m >= 0.0) {
        return Err(SwingError::BadMargin {
            margin_m: required_margin_m,
        });
    }
    let model = swing_model(machine, pose, ground)?;
    Ok(limit_of(&model, machine, limits, required_margin_m))
}

/// The closed form on a built model.
fn limit_of(model: &SwingModel, machine: &Machine, limits: &JointLimits, m: f64) -> SwingLimit {
    let hull = support_polygon(&contact_points(machine));
    let (rest_edge, rest_margin_m) = nearest_edge(&hull, model.rest_zmp_m);
    let rate_limit_rad_s = limits.rate_max_per_s;
    let result = |rate: Option<f64>, binding: Option<SwingBinding>| SwingLimit {
        max_rate_rad_s: rate,
        binding,
        rate_limit_rad_s,
        rest_margin_m,
    };
    if rest_margin_m < m {
        let binding = SwingBinding {
            phase: SwingPhase::Rest,
            direction: None,
            edge: rest_edge,
            accel_rad_s2: 0.0,
        };
        return result(Some(0.0), Some(binding));
    }
    // h_e = N (d_e - m), affine in (w², alpha).
    let h = |e: &EdgeAffine| Affine {
        c0: e.moment.c0 - m * model.normal.c0,
        cw: e.moment.cw - m * model.normal.cw,
        ca: e.moment.ca - m * model.normal.ca,
    };
    let tol =
        W2_ROUNDING * model.normal.c0.abs() * (1.0 + model.size_m + model.rest_zmp_m.length());
    let ends = phase_ends(limits.accel_max_per_s2, limits.stop_max_per_s2);
    let binding = |end: &PhaseEnd, e: &EdgeAffine| SwingBinding {
        phase: end.phase,
        direction: end.direction,
        edge: e.edge,
        accel_rad_s2: end.alpha,
    };
    // The rest ends first: the first that fails, at its most violated edge, makes the rate 0.
    for end in ends.iter().filter(|e| e.phase.at_rest()) {
        let worst = model
            .edges
            .iter()
            .map(|e| (h(e).at(0.0, end.alpha), e))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((v, e)) = worst {
            if v < 0.0 {
                return result(Some(0.0), Some(binding(end, e)));
            }
        }
    }
    // Then each rate end bounds w² by h_e(0, alpha) / -c_w where the rate pushes towards e.
    let mut best: Option<(f64, SwingBinding)> = None;
    for end in ends.iter().filter(|e| !e.phase.at_rest()) {
        for e in &model.edges {
            let he = h(e);
            if he.cw >= -tol {
                continue;
            }
            let w2 = (he.at(0.0, end.alpha) / -he.cw).max(0.0);
            if best.is_none_or(|(b, _)| w2 < b) {
                best = Some((w2, binding(end, e)));
            }
        }
    }
    match best {
        Some((w2, b)) => result(Some(w2.sqrt()), Some(b)),
        None => result(None, None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::model::{Joint, Link, PoseVar, ShapeKind, Solid, WheelId};
    use crate::units::G_M_PER_S2;
    use glam::DVec3;

    const G: f64 = G_M_PER_S2;

    fn point_solid(name: &str, mass_kg: f64, com: DVec3) -> Solid {
        Solid {
            name: name.into(),
            mass_kg,
            com,
            box_min: com,
            box_max: com,
            shape: ShapeKind::Box,
            color_rgb: [0.5; 3],
        }
    }

    const L: f64 = 4.0;
    const W: f64 = 1.0;
    const M_TRUCK: f64 = 4000.0;
    const CG_X: f64 = 2.0;
    const MOUNT_X: f64 = 1.0;
    const M_BOOM: f64 = 600.0;
    const R: f64 = 0.8;
    const H: f64 = 2.5;

    /// A rectangle of wheels (x 0 and L, y ±W) without unsprung mass, a truck of one point
    /// mass on the centre line at height 1 m, and a turntable at (MOUNT_X, 0, 0) carrying one
    /// point mass at radius R, height H.
    fn simple_machine() -> Machine {
        let sc = crate::scenario::load("paper-fig4", &[]).unwrap();
        let mut m = sc.machine_on(Ground::default());
        for (w, xy) in m
            .wheels
            .iter_mut()
            .zip([(L, W), (L, -W), (0.0, W), (0.0, -W)])
        {
            w.contact_in_truck = DVec2::new(xy.0, xy.1);
            w.unsprung_mass_kg = 0.0;
        }
        assert_eq!(m.wheels[0].id, WheelId::FrontLeft);
        assert_eq!(m.wheels[3].id, WheelId::RearRight);
        m.parts = vec![point_solid("truck", M_TRUCK, DVec3::new(CG_X, 0.0, 1.0))];
        m.boom.mount_in_truck = DVec3::new(MOUNT_X, 0.0, 0.0);
        m.boom.payload_kg = 0.0;
        m.boom.links = vec![Link {
            joint: Joint::Revolute {
                axis: DVec3::Z,
                var: PoseVar::Theta1,
                offset_rad: 0.0,
            },
            origin_in_parent: DVec3::ZERO,
            solid: point_solid("mass", M_BOOM, DVec3::new(R, 0.0, H)),
            carries_payload: false,
        }];
        m
    }

    fn pose(theta1_deg: f64) -> Pose {
        Pose {
            theta1_rad: theta1_deg.to_radians(),
            theta2_rad: 0.0,
            theta3_rad: 0.0,
            theta4_rad: 0.0,
            ext_m: 0.0,
        }
    }

    fn limits(accel: f64, stop: f64) -> JointLimits {
        JointLimits {
            rate_max_per_s: 0.1,
            accel_max_per_s2: accel,
            stop_max_per_s2: stop,
        }
    }

    fn preset() -> (Machine, Pose, Ground, JointLimits) {
        let ground = Ground {
            side_tilt_rad: 4f64.to_radians(),
            inclination_rad: -2f64.to_radians(),
        };
        let sc = crate::scenario::load("paper-fig4", &[]).unwrap();
        let machine = sc.machine_on(ground);
        let mut pose = sc.pose;
        pose.theta1_rad = 70f64.to_radians();
        pose.theta3_rad = 30f64.to_radians();
        pose.theta4_rad = 12f64.to_radians();
        pose.ext_m = 3.0;
        let l = crate::scenario::dynamics::profile_limits(&sc);
        (machine, pose, ground, l.theta1)
    }

    /// The margin of the zero-moment point at one swing state, by the wrench itself.
    fn margin_at(
        machine: &Machine,
        pose: &Pose,
        ground: &Ground,
        w: f64,
        alpha: f64,
    ) -> (Edge, f64) {
        let items = moving_items(machine, &swing_state(pose, w, alpha));
        let wr =
            applied_wrench(&items, &TruckMotion::AT_REST, gravity_in_truck_m_s2(ground)).unwrap();
        nearest_edge(
            &support_polygon(&contact_points(machine)),
            wr.zero_moment_point_m,
        )
    }

    #[test]
    fn one_point_mass_gives_the_hand_computed_rate() {
        let machine = simple_machine();
        let (a, b, m_req) = (0.05, 0.2, 0.1);
        let theta = 60f64.to_radians();
        let n = (M_TRUCK + M_BOOM) * G;
        let ur = DVec2::new(theta.cos(), theta.sin());
        // The weight point, and the zmp's shift per unit of inertial force at height H:
        // p = p0 + H f / N with f = M_BOOM R (w² u_r - alpha u_t),
        // u_t = (-sin, cos).
        let mass_at = DVec2::new(MOUNT_X, 0.0) + R * ur;
        let p0 = (M_TRUCK * DVec2::new(CG_X, 0.0) + M_BOOM * mass_at) / (M_TRUCK + M_BOOM);
        let k = H * M_BOOM * R / n;
        // Left edge (y = W, inward normal -y): d = W - p_y; u_r.n = -sin, u_t.n = -cos.
        // d(w², alpha) = W - p0_y - k (w² sin - alpha cos): worst alpha = -b (braking
        // theta1-increasing), w² = (W - p0_y - m - k b cos) / (k sin).
        let left = (W - p0.y - m_req - k * b * theta.cos()) / (k * theta.sin());
        // Front edge (x = L, normal -x): d = L - p_x - k (w² cos + alpha sin): worst alpha = +b
        // (braking theta1-decreasing).
        let front = (L - p0.x - m_req - k * b * theta.sin()) / (k * theta.cos());
        assert!(left < front, "{left} {front}");
        let got = max_safe_swing_rate(
            &machine,
            &pose(60.0),
            &Ground::default(),
            &limits(a, b),
            m_req,
        )
        .unwrap();
        let w = got.max_rate_rad_s.unwrap();
        assert!(
            (w - left.sqrt()).abs() <= 1e-9 * left.sqrt(),
            "{w} vs {}",
            left.sqrt()
        );
        let bind = got.binding.unwrap();
        assert_eq!(bind.phase, SwingPhase::BrakingStart);
        assert_eq!(bind.direction, Some(SwingDirection::Increasing));
        assert_eq!(bind.edge.describe(), "left side");
        assert_eq!(bind.accel_rad_s2, -b);
        assert_eq!(got.rate_limit_rad_s, 0.1);
        assert!((got.rest_margin_m - (W - p0.y)).abs() < 1e-12);
        assert!(!got.unsafe_at_rest());
        // The margin at that state is the required one.
        let (edge, margin) = margin_at(&machine, &pose(60.0), &Ground::default(), w, -b);
        assert_eq!(edge.describe(), "left side");
        assert!((margin - m_req).abs() < 1e-9, "{margin}");
    }

    #[test]
    fn over_the_side_every_phase_at_the_rate_binds_alike_and_the_first_is_reported() {
        // theta1 = 90 deg: the tangential force is along the side edge, so acceleration does not
        // move the zmp towards it: w² = (W - p0_y - m) / k, the acceleration's end first.
        let machine = simple_machine();
        let m_req = 0.2;
        let n = (M_TRUCK + M_BOOM) * G;
        let k = H * M_BOOM * R / n;
        let p0_y = M_BOOM * R / (M_TRUCK + M_BOOM);
        let want = ((W - p0_y - m_req) / k).sqrt();
        let got = max_safe_swing_rate(
            &machine,
            &pose(90.0),
            &Ground::default(),
            &limits(0.05, 0.1),
            m_req,
        )
        .unwrap();
        let w = got.max_rate_rad_s.unwrap();
        assert!((w - want).abs() <= 1e-9 * want, "{w} vs {want}");
        assert_eq!(got.binding.unwrap().edge.describe(), "left side");
        assert_eq!(got.binding.unwrap().phase, SwingPhase::AccelerationEnd);
    }

    #[test]
    fn a_pose_failing_at_rest_or_at_a_rest_end_has_rate_zero_and_says_which() {
        let machine = simple_machine();
        let g = Ground::default();
        // At rest: the required margin is more than the rest margin.
        let rest = max_safe_swing_rate(&machine, &pose(90.0), &g, &limits(0.05, 0.1), 0.9).unwrap();
        assert_eq!(rest.max_rate_rad_s, Some(0.0));
        assert!(rest.unsafe_at_rest());
        assert!(rest.rest_margin_m < 0.9);
        assert_eq!(rest.binding.unwrap().edge.describe(), "left side");
        // Boom forward, a hard start: the tangential inertial force -M R alpha u_t (u_t = +y)
        // alone pushes the zmp right, over the side the boom lags towards:
        // d_right = W + p_y = W - k alpha.
        let n = (M_TRUCK + M_BOOM) * G;
        let k = H * M_BOOM * R / n;
        let m_req = 0.1;
        let fail_alpha = (W - m_req) / k * 1.01;
        let start = max_safe_swing_rate(
            &machine,
            &pose(0.0),
            &g,
            &limits(fail_alpha, 1e3 * fail_alpha),
            m_req,
        )
        .unwrap();
        assert_eq!(start.max_rate_rad_s, Some(0.0));
        let b = start.binding.unwrap();
        assert_eq!(b.phase, SwingPhase::AccelerationStart);
        assert_eq!(b.direction, Some(SwingDirection::Increasing));
        assert_eq!(b.edge.describe(), "right side");
        assert!(!start.unsafe_at_rest());
        // The same stop: the end of the braking. Stopping a theta1-increasing swing (alpha = -b)
        // the boom runs on to the left; both directions fail alike and the increasing one is
        // reported first.
        let stop = max_safe_swing_rate(&machine, &pose(0.0), &g, &limits(1e-3, fail_alpha), m_req)
            .unwrap();
        let b = stop.binding.unwrap();
        assert_eq!(stop.max_rate_rad_s, Some(0.0));
        assert_eq!(b.edge.describe(), "left side");
        assert_eq!(
            (b.phase, b.direction),
            (SwingPhase::BrakingEnd, Some(SwingDirection::Increasing))
        );
    }

    #[test]
    fn a_mass_on_the_axis_is_unbounded() {
        // The only moving mass on the turntable's axis: no rate moves the zmp.
        let mut machine = simple_machine();
        if let Some(l) = machine.boom.links.first_mut() {
            l.solid = point_solid("mass", M_BOOM, DVec3::new(0.0, 0.0, H));
        }
        let got = max_safe_swing_rate(
            &machine,
            &pose(30.0),
            &Ground::default(),
            &limits(0.05, 0.1),
            0.1,
        )
        .unwrap();
        assert_eq!((got.max_rate_rad_s, got.binding), (None, None));
        assert_eq!(got.max_rate_deg_s(), None);
        assert!(!got.below_rate_limit());
    }

    #[test]
    fn both_directions_are_checked_a_mirrored_pose_binds_mirrored() {
        let machine = simple_machine();
        let g = Ground::default();
        let l = limits(0.05, 0.2);
        for theta in [25.0, 60.0, 135.0] {
            let plus = max_safe_swing_rate(&machine, &pose(theta), &g, &l, 0.1).unwrap();
            let minus = max_safe_swing_rate(&machine, &pose(-theta), &g, &l, 0.1).unwrap();
            let (wp, wm) = (plus.max_rate_rad_s.unwrap(), minus.max_rate_rad_s.unwrap());
            assert!((wp - wm).abs() <= 1e-9 * wp, "{theta}: {wp} {wm}");
            let (bp, bm) = (plus.binding.unwrap(), minus.binding.unwrap());
            assert_eq!(bp.phase, bm.phase, "{theta}");
            let flip = |d: Option<SwingDirection>| {
                d.map(|d| match d {
                    SwingDirection::Increasing => SwingDirection::Decreasing,
                    SwingDirection::Decreasing => SwingDirection::Increasing,
                })
            };
            assert_eq!(bp.direction, flip(bm.direction), "{theta}");
            let mirror = |s: String| {
                s.replace("left", "L")
                    .replace("right", "left")
                    .replace('L', "right")
            };
            assert_eq!(bp.edge.describe(), mirror(bm.edge.describe()), "{theta}");
            assert_eq!(bp.accel_rad_s2, -bm.accel_rad_s2, "{theta}");
        }
    }

    #[test]
    fn the_edge_distances_are_affine_in_the_rate_squared_and_the_acceleration() {
        // The preset's boxes carry couples; a fourth state is predicted by the three.
        let (machine, pose, ground, _) = preset();
        let model = swing_model(&machine, &pose, &ground).unwrap();
        let hull = support_polygon(&contact_points(&machine));
        for (w, alpha) in [(0.37, -0.61), (0.12, 0.02), (1.9, 0.0), (0.0, -2.5)] {
            let items = moving_items(&machine, &swing_state(&pose, w, alpha));
            let wr = applied_wrench(
                &items,
                &TruckMotion::AT_REST,
                gravity_in_truck_m_s2(&ground),
            )
            .unwrap();
            let n = model.normal.at(w * w, alpha);
            assert!(
                (n - wr.normal_force_n).abs() <= 1e-9 * n,
                "{n} {}",
                wr.normal_force_n
            );
            for (i, e) in model.edges.iter().enumerate() {
                let (a, b) = (hull[i].1, hull[(i + 1) % hull.len()].1);
                let direct = crate::physics::stability::signed_distance_to_edge(
                    wr.zero_moment_point_m,
                    a,
                    b,
                );
                let predicted = e.moment.at(w * w, alpha) / n;
                assert!(
                    (direct - predicted).abs() < 1e-9,
                    "{w} {alpha} {:?}: {direct} vs {predicted}",
                    e.edge
                );
            }
        }
        // The swing's direction does not enter: -w gives the same wrench.
        let at = |w: f64| {
            let items = moving_items(&machine, &swing_state(&pose, w, 0.3));
            applied_wrench(
                &items,
                &TruckMotion::AT_REST,
                gravity_in_truck_m_s2(&ground),
            )
            .unwrap()
        };
        let (p, q) = (at(0.4), at(-0.4));
        assert!((p.zero_moment_point_m - q.zero_moment_point_m).length() < 1e-12);
    }

    #[test]
    fn at_the_returned_rate_the_binding_phase_has_exactly_the_required_margin() {
        let (machine, pose, ground, l) = preset();
        for (theta1_deg, m_req) in [(70.0, 0.3), (110.0, 0.2), (200.0, 0.35), (-10.0, 0.1)] {
            let mut p = pose;
            p.theta1_rad = f64::to_radians(theta1_deg);
            let got = max_safe_swing_rate(&machine, &p, &ground, &l, m_req).unwrap();
            let w = got.max_rate_rad_s.unwrap();
            let b = got.binding.unwrap();
            assert!(w > 0.0 && !b.phase.at_rest(), "{theta1_deg}: {got:?}");
            let (edge, margin) = margin_at(&machine, &p, &ground, w, b.accel_rad_s2);
            assert!(
                (margin - m_req).abs() < 1e-9,
                "{theta1_deg}: {margin} vs {m_req}"
            );
            assert_eq!(edge, b.edge, "{theta1_deg}");
            // Every phase end at that rate keeps at least the margin; a little faster, the
            // binding one does not.
            for alpha in [
                0.0,
                l.accel_max_per_s2,
                -l.accel_max_per_s2,
                l.stop_max_per_s2,
                -l.stop_max_per_s2,
            ] {
                let (_, m) = margin_at(&machine, &p, &ground, w, alpha);
                assert!(m >= m_req - 1e-9, "{theta1_deg} {alpha}: {m}");
            }
            let (_, over) = margin_at(&machine, &p, &ground, w * 1.001, b.accel_rad_s2);
            assert!(over < m_req, "{theta1_deg}: {over}");
            assert_eq!(got.rate_limit_rad_s, l.rate_max_per_s);
        }
    }

    #[test]
    fn bad_limits_and_margins_are_refused_naming_them() {
        let (machine, pose, ground, l) = preset();
        let e = max_safe_swing_rate(
            &machine,
            &pose,
            &ground,
            &JointLimits {
                stop_max_per_s2: 0.0,
                ..l
            },
            0.1,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("stopping limit") && e.contains("positive"),
            "{e}"
        );
        let e = max_safe_swing_rate(
            &machine,
            &pose,
            &ground,
            &JointLimits {
                accel_max_per_s2: f64::NAN,
                ..l
            },
            0.1,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("acceleration limit"), "{e}");
        let e = max_safe_swing_rate(&machine, &pose, &ground, &l, -0.1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("-0.1 m") && e.contains("0 m or more"), "{e}");
        let mut bad = pose;
        bad.ext_m = f64::NAN;
        assert!(matches!(
            max_safe_swing_rate(&machine, &bad, &ground, &l, 0.1),
            Err(SwingError::Wrench(WrenchError::NonFinite { .. }))
        ));
    }
}
