//! Route kinematics (MODEL.md section 8): where the truck is, and which way it points, at each
//! distance along a route of world waypoints, and where its wheels touch the ground.
//!
//! The truck frame origin (the ground point under the rear axle centre) follows the route and
//! the heading is the route's tangent there (rear-axle path following), so in a curve the front
//! axle runs outside the rear axle's path: on an arc of radius `R` a point `L` ahead of the rear
//! axle centre runs at radius `sqrt(R^2 + L^2)` (off-tracking `sqrt(R^2 + L^2) - R`).
//!
//! A polyline's tangent jumps at its interior waypoints. [`Route::new`] rounds each corner with
//! a circular arc of the given corner radius, tangent to both segments, so that the heading is
//! continuous along the route; a corner whose arc does not fit on its segments is refused. With
//! a corner radius of 0 the route is the polyline itself and the heading jumps at each corner
//! (the pose at a corner's own distance takes the outgoing heading).
//!
//! Headings are radians counterclockwise from world x (east), unwrapped along the route: they
//! stay continuous through +-pi, so a route that circles twice ends near 4 pi. Curvature is
//! signed, positive in a left turn. Time is counted from the start of the route by the route's
//! [`SpeedProfile`] (one travel speed unless [`Route::with_speeds`] says otherwise); the
//! scenario's start time is the caller's offset.
//!
//! [`Route::motion_at`] gives the truck's motion along the route at a distance (MODEL.md 11.1):
//! speed and acceleration from the profile, the path's curvature from the geometry (constant on
//! each line and arc, so its rate is 0 and at a joint the value just after is given), and the
//! vertical curvature from the terrain as the rate of the fitted pitch per metre.

use glam::{DVec2, DVec3};

use super::speed::{SpeedError, SpeedLimits, SpeedProfile, SpeedSection};
use super::{RouteSpec, Surface};
use crate::physics::dynamics::wrench::RouteMotion;
use crate::physics::num::Sig;

/// The half-width of the differences that give the vertical curvature from the fitted pitch
/// (m): a quarter of a tire's diameter. The fitted pitch already averages the ground over the
/// wheelbase; finer differences only add a bilinear grid's kinks.
pub const VERTICAL_CURVATURE_STEP_M: f64 = 0.25;

/// Shortest segment a route accepts (m): below it the segment's direction is rounding noise.
pub(crate) const MIN_SEGMENT_M: f64 = 1e-6;

/// Errors of route construction and evaluation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RouteError {
    /// Fewer than 2 waypoints.
    #[error("route: {count} waypoint(s) given; a route needs at least 2")]
    TooFewWaypoints {
        /// Waypoints given.
        count: usize,
    },
    /// A waypoint that is NaN or infinite.
    #[error(
        "route waypoint {index}: the coordinates are not finite numbers; give x and y in metres"
    )]
    NotFinite {
        /// The waypoint's index, from 0.
        index: usize,
    },
    /// Two consecutive waypoints (nearly) coincide.
    #[error("route waypoints {index} and {}: the segment between them is {} m long, below {} m; remove the repeated waypoint", index + 1, Sig(*length_m), Sig(MIN_SEGMENT_M))]
    ZeroLengthSegment {
        /// The first waypoint's index, from 0.
        index: usize,
        /// The segment's length, m.
        length_m: f64,
    },
    /// The route reverses at a waypoint.
    #[error("route waypoint {index}: the route turns straight back on itself; a truck driving forward cannot, so add a waypoint to make a turn")]
    Reversal {
        /// The waypoint's index, from 0.
        index: usize,
    },
    /// A corner radius too large for the segments at that corner.
    #[error("route waypoint {index}: a corner of radius {} m turning {:.1} deg needs {} m of the segment from waypoint {} to {}, which is {} m long (shared with the corner at its other end); lower the corner radius or move the waypoints apart", Sig(*radius_m), turn_deg, Sig(*needed_m), segment.0, segment.1, Sig(*available_m))]
    CornerTooTight {
        /// The corner waypoint's index, from 0.
        index: usize,
        /// The corner radius, m.
        radius_m: f64,
        /// How far the route turns there, deg.
        turn_deg: f64,
        /// The waypoints of the segment too short, by index.
        segment: (usize, usize),
        /// Length of the segment the corner needs, m.
        needed_m: f64,
        /// Length of the segment available to it, m.
        available_m: f64,
    },
    /// A corner radius below 0 or not finite.
    #[error("route corner radius {} m: give a finite radius of 0 m (sharp corners) or more", Sig(*radius_m))]
    BadCornerRadius {
        /// The radius given, m.
        radius_m: f64,
    },
    /// A travel speed that is not above 0 and finite.
    #[error("route travel speed {} m/s: give a finite speed above 0", Sig(*speed_m_per_s))]
    BadSpeed {
        /// The speed given, m/s.
        speed_m_per_s: f64,
    },
    /// A distance outside the route.
    #[error("route distance {} m is outside the route (0 to {} m)", Sig(*distance_m), Sig(*length_m))]
    DistanceOutside {
        /// The distance asked for, m.
        distance_m: f64,
        /// The route's length, m.
        length_m: f64,
    },
    /// A time outside the drive.
    #[error("route time {} s is outside the drive (0 to {} s)", Sig(*time_s), Sig(*duration_s))]
    TimeOutside {
        /// The time asked for, s.
        time_s: f64,
        /// The drive's duration, s.
        duration_s: f64,
    },
    /// The speed profile refused its sections or limits.
    #[error(transparent)]
    Speed(#[from] SpeedError),
    /// A wheel's ground point is outside the terrain's extent.
    #[error("wheel {wheel}: its ground point ({}, {}) m is outside the terrain; extend the terrain or keep the route farther from its edge", Sig(point_in_world.x), Sig(point_in_world.y))]
    OffSurface {
        /// The wheel's index (0 to 3, in `WheelId::ALL` order).
        wheel: usize,
        /// The ground point, world x and y, m.
        point_in_world: DVec2,
    },
    /// The terrain gives a non-finite elevation under a wheel.
    #[error("wheel {wheel}: the terrain elevation at ({}, {}) m is not a finite number", Sig(point_in_world.x), Sig(point_in_world.y))]
    ElevationNotFinite {
        /// The wheel's index (0 to 3).
        wheel: usize,
        /// The ground point, world x and y, m.
        point_in_world: DVec2,
    },
}

/// Where the truck is at one distance along the route.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoutePose {
    /// The truck frame origin: the ground point under the rear axle centre (world XY, m).
    pub origin_in_world: DVec2,
    /// The truck's x axis, counterclockwise from world x (rad, unwrapped along the route).
    pub heading_rad: f64,
    /// Signed path curvature (1/m): positive in a left turn, 0 on a straight.
    pub curvature_per_m: f64,
}

impl RoutePose {
    /// The truck's forward unit vector in the world.
    pub fn forward_in_world(&self) -> DVec2 {
        DVec2::from_angle(self.heading_rad)
    }

    /// World XY of a point given in the truck frame (x forward, y left).
    pub fn point_in_world(&self, point_in_truck: DVec2) -> DVec2 {
        self.origin_in_world + self.forward_in_world().rotate(point_in_truck)
    }
}

/// One piece of a route: a straight or a circular arc.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Piece {
    Line {
        start_in_world: DVec2,
        direction: DVec2,
        heading_rad: f64,
    },
    Arc {
        centre_in_world: DVec2,
        radius_m: f64,
        start_heading_rad: f64,
        /// +1 for a left (counterclockwise) turn, -1 for a right one.
        turn: f64,
    },
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Span {
    start_m: f64,
    length_m: f64,
    piece: Piece,
}

impl Span {
    fn pose_at(&self, along_m: f64) -> RoutePose {
        match self.piece {
            Piece::Line {
                start_in_world,
                direction,
                heading_rad,
            } => RoutePose {
                origin_in_world: start_in_world + direction * along_m,
                heading_rad,
                curvature_per_m: 0.0,
            },
            Piece::Arc {
                centre_in_world,
                radius_m,
                start_heading_rad,
                turn,
            } => {
                let heading_rad = start_heading_rad + turn * along_m / radius_m;
                // The centre lies on the left (turn +1) or right of the heading.
                let spoke = DVec2::from_angle(heading_rad - turn * std::f64::consts::FRAC_PI_2);
                RoutePose {
                    origin_in_world: centre_in_world + radius_m * spoke,
                    heading_rad,
                    curvature_per_m: turn / radius_m,
                }
            }
        }
    }
}

/// A validated route: waypoints with rounded corners, and its speed profile.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    spans: Vec<Span>,
    length_m: f64,
    speed_m_per_s: f64,
    corner_radius_m: f64,
    profile: SpeedProfile,
}

impl Route {
    /// Builds a route through world waypoints (x east, y north, m), each interior corner
    /// rounded by an arc of `corner_radius_m` (0: sharp corners, the heading jumps there),
    /// driven at `speed_m_per_s`. The route starts at the first waypoint and ends at the last;
    /// a rounded route passes inside its interior waypoints, not through them.
    pub fn new(
        waypoints_m: &[DVec2],
        corner_radius_m: f64,
        speed_m_per_s: f64,
    ) -> Result<Route, RouteError> {
        if !(corner_radius_m.is_finite() && corner_radius_m >= 0.0) {
            return Err(RouteError::BadCornerRadius {
                radius_m: corner_radius_m,
            });
        }
        if !(speed_m_per_s.is_finite() && speed_m_per_s > 0.0) {
            return Err(RouteError::BadSpeed { speed_m_per_s });
        }
        if waypoints_m.len() < 2 {
            return Err(RouteError::TooFewWaypoints {
                count: waypoints_m.len(),
            });
        }
        if let Some(index) = waypoints_m.iter().position(|w| !w.is_finite()) {
            return Err(RouteError::NotFinite { index });
        }
        let segments: Vec<(DVec2, f64)> = waypoints_m
            .windows(2)
            .enumerate()
            .map(|(index, pair)| {
                let delta = pair[1] - pair[0];
                let length_m = delta.length();
                if !(length_m >= MIN_SEGMENT_M) {
                    return Err(RouteError::ZeroLengthSegment { index, length_m });
                }
                Ok((delta / length_m, length_m))
            })
            .collect::<Result<_, _>>()?;
        // Signed turning angle at each waypoint (0 at the two ends).
        let mut turn_rad = vec![0.0; waypoints_m.len()];
        for index in 1..waypoints_m.len() - 1 {
            let (a, b) = (segments[index - 1].0, segments[index].0);
            let (cross, dot) = (a.perp_dot(b), a.dot(b));
            if dot < 0.0 && cross.abs() <= 1e-12 {
                return Err(RouteError::Reversal { index });
            }
            turn_rad[index] = cross.atan2(dot);
        }
        let tangent_m: Vec<f64> = turn_rad
            .iter()
            .map(|t| corner_radius_m * (0.5 * t.abs()).tan())
            .collect();
        for (index, &(_, length_m)) in segments.iter().enumerate() {
            let needed_m = tangent_m[index] + tangent_m[index + 1];
            if needed_m > length_m * (1.0 + 1e-12) {
                let corner = if tangent_m[index] >= tangent_m[index + 1] {
                    index
                } else {
                    index + 1
                };
                return Err(RouteError::CornerTooTight {
                    index: corner,
                    radius_m: corner_radius_m,
                    turn_deg: turn_rad[corner].abs().to_degrees(),
                    segment: (index, index + 1),
                    needed_m,
                    available_m: length_m,
                });
            }
        }
        let mut spans = Vec::new();
        let mut start_m = 0.0;
        let mut heading_rad = segments[0].0.y.atan2(segments[0].0.x);
        let mut push = |spans: &mut Vec<Span>, length_m: f64, piece: Piece| {
            if length_m > 0.0 {
                spans.push(Span {
                    start_m,
                    length_m,
                    piece,
                });
                start_m += length_m;
            }
        };
        for (index, &(direction, length_m)) in segments.iter().enumerate() {
            let (t_in, t_out) = (tangent_m[index], tangent_m[index + 1]);
            let line = Piece::Line {
                start_in_world: waypoints_m[index] + direction * t_in,
                direction,
                heading_rad,
            };
            // Corners that just fit leave a rounding residue of either sign here: no line.
            push(&mut spans, length_m - t_in - t_out, line);
            let turn = turn_rad[index + 1];
            if turn != 0.0 && corner_radius_m > 0.0 {
                let sign = turn.signum();
                let arc_start = waypoints_m[index + 1] - direction * t_out;
                let arc = Piece::Arc {
                    centre_in_world: arc_start + sign * corner_radius_m * direction.perp(),
                    radius_m: corner_radius_m,
                    start_heading_rad: heading_rad,
                    turn: sign,
                };
                push(&mut spans, corner_radius_m * turn.abs(), arc);
            }
            heading_rad += turn;
        }
        Ok(Route {
            spans,
            length_m: start_m,
            speed_m_per_s,
            corner_radius_m,
            profile: SpeedProfile::constant(start_m, speed_m_per_s)?,
        })
    }

    /// The same route driven by speed sections (the first from 0, the travel speed given to
    /// [`Route::new`] is replaced by them): stepped without `limits` (the static mode), from
    /// rest to rest within `limits` with them (the quasi-static mode). See [`SpeedProfile`].
    pub fn with_speeds(
        self,
        sections: &[SpeedSection],
        limits: Option<SpeedLimits>,
    ) -> Result<Route, RouteError> {
        let profile = match limits {
            None => SpeedProfile::stepped(self.length_m, sections)?,
            Some(l) => SpeedProfile::ramped(self.length_m, sections, l)?,
        };
        Ok(Route {
            speed_m_per_s: sections[0].speed_m_per_s,
            profile,
            ..self
        })
    }

    /// A scenario's route: its waypoints, corner radius and speed sections; `ramped` (the
    /// quasi-static mode) starts and ends it at rest within the spec's limits.
    pub fn from_spec(spec: &RouteSpec, ramped: bool) -> Result<Route, RouteError> {
        let route = Route::new(
            &spec.waypoints_m,
            spec.corner_radius_m.unwrap_or(0.0),
            spec.speed_m_per_s,
        )?;
        if spec.speeds.is_empty() && !ramped {
            return Ok(route);
        }
        route.with_speeds(&spec.sections(), ramped.then_some(spec.limits))
    }

    /// The speed profile: speed, acceleration and time over route distance.
    pub fn profile(&self) -> &SpeedProfile {
        &self.profile
    }

    /// Arc length of the route (m), along the rounded path.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// The travel speed, m/s (> 0): the first section's (the profile has the rest).
    pub fn speed_m_per_s(&self) -> f64 {
        self.speed_m_per_s
    }

    /// The corner radius, m (0: sharp corners).
    pub fn corner_radius_m(&self) -> f64 {
        self.corner_radius_m
    }

    /// Time to drive the whole route by its speed profile (s); one speed: length / speed.
    pub fn duration_s(&self) -> f64 {
        self.profile.duration_s()
    }

    /// The truck's pose at `distance_m` from the start, 0 to [`Route::length_m`].
    pub fn pose_at(&self, distance_m: f64) -> Result<RoutePose, RouteError> {
        if !(distance_m >= 0.0 && distance_m <= self.length_m) {
            return Err(RouteError::DistanceOutside {
                distance_m,
                length_m: self.length_m,
            });
        }
        let index = self
            .spans
            .partition_point(|s| s.start_m <= distance_m)
            .saturating_sub(1);
        let span = &self.spans[index];
        Ok(span.pose_at((distance_m - span.start_m).min(span.length_m)))
    }

    /// Time since the start of the drive at which the truck is at `distance_m` (s).
    pub fn time_at_s(&self, distance_m: f64) -> Result<f64, RouteError> {
        if !(distance_m >= 0.0 && distance_m <= self.length_m) {
            return Err(RouteError::DistanceOutside {
                distance_m,
                length_m: self.length_m,
            });
        }
        Ok(self.profile.time_at_s(distance_m)?)
    }

    /// Distance along the route at `time_s` since the start of the drive (m).
    pub fn distance_at_m(&self, time_s: f64) -> Result<f64, RouteError> {
        let duration_s = self.duration_s();
        if !(time_s >= 0.0 && time_s <= duration_s) {
            return Err(RouteError::TimeOutside { time_s, duration_s });
        }
        Ok(self.profile.distance_at_clamped_m(time_s))
    }

    /// Distance along the route at `time_s` since the start of the drive, for any time: 0
    /// before the start (and for NaN), the route's end after it (a render's clock).
    pub fn distance_at_clamped_m(&self, time_s: f64) -> f64 {
        self.profile.distance_at_clamped_m(time_s)
    }

    /// The truck's motion along the route at `distance_m` (MODEL.md 11.1): speed and
    /// acceleration from the speed profile; the path curvature of the line or arc there (the
    /// one just after a joint) and its rate 0 (lines and arcs have constant curvature; the jump
    /// at a joint is not a rate); the vertical curvature `kappa_v = dTheta/ds` and its rate
    /// `d^2 Theta / ds^2` from `pitch_at_rad`, the fitted pitch (nose up) at a route distance,
    /// by central differences over [`VERTICAL_CURVATURE_STEP_M`] (one-sided within that of the
    /// route's ends, where the rate is taken as 0). `kappa_v > 0` in a sag.
    pub fn motion_at<E: From<RouteError>>(
        &self,
        distance_m: f64,
        mut pitch_at_rad: impl FnMut(f64) -> Result<f64, E>,
    ) -> Result<RouteMotion, E> {
        let pose = self.pose_at(distance_m)?;
        let speed_m_s = self
            .profile
            .speed_m_per_s(distance_m)
            .map_err(RouteError::from)?;
        let accel_m_s2 = self
            .profile
            .accel_m_per_s2(distance_m)
            .map_err(RouteError::from)?;
        let h = VERTICAL_CURVATURE_STEP_M;
        let (s1, s2) = (
            (distance_m - h).max(0.0),
            (distance_m + h).min(self.length_m),
        );
        let (h1, h2) = (distance_m - s1, s2 - distance_m);
        let pitch = pitch_at_rad(distance_m)?;
        let (p1, p2) = (
            if h1 > 0.0 { pitch_at_rad(s1)? } else { pitch },
            if h2 > 0.0 { pitch_at_rad(s2)? } else { pitch },
        );
        // Three-point differences on the (possibly uneven) stencil: exact for a quadratic.
        let vertical_curvature_1_m = if h1 > 0.0 && h2 > 0.0 {
            (h1 * h1 * p2 - h2 * h2 * p1 + (h2 * h2 - h1 * h1) * pitch) / (h1 * h2 * (h1 + h2))
        } else if h1 + h2 > 0.0 {
            (p2 - p1) / (h1 + h2)
        } else {
            0.0
        };
        let vertical_curvature_rate_1_m2 = if h1 > 0.0 && h2 > 0.0 {
            2.0 * (h1 * p2 - (h1 + h2) * pitch + h2 * p1) / (h1 * h2 * (h1 + h2))
        } else {
            0.0
        };
        Ok(RouteMotion {
            speed_m_s,
            accel_m_s2,
            curvature_1_m: pose.curvature_per_m,
            curvature_rate_1_m2: 0.0,
            vertical_curvature_1_m,
            vertical_curvature_rate_1_m2,
        })
    }
}

/// The four wheels' ground points in the world: each truck-frame contact point (x forward,
/// y left) placed by the pose's heading, at the surface's elevation there.
pub fn wheel_ground_points(
    route_pose: RoutePose,
    contact_in_truck: &[DVec2; 4],
    surface: &dyn Surface,
) -> Result<[DVec3; 4], RouteError> {
    let extent = surface.extent();
    let mut points = [DVec3::ZERO; 4];
    for (wheel, (point, contact)) in points.iter_mut().zip(contact_in_truck).enumerate() {
        let point_in_world = route_pose.point_in_world(*contact);
        if let Some((min, max)) = extent {
            let inside = point_in_world.cmpge(min).all() && point_in_world.cmple(max).all();
            if !inside {
                return Err(RouteError::OffSurface {
                    wheel,
                    point_in_world,
                });
            }
        }
        let z_m = surface.elevation_m(point_in_world);
        if !z_m.is_finite() {
            return Err(RouteError::ElevationNotFinite {
                wheel,
                point_in_world,
            });
        }
        *point = point_in_world.extend(z_m);
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn quarter_turn_length_is_straights_plus_arc() {
        // 10 m east, 10 m north, corner radius 4: each straight loses tan(45 deg) R = R.
        let w = [DVec2::ZERO, DVec2::new(10.0, 0.0), DVec2::new(10.0, 10.0)];
        let r = 4.0;
        let route = Route::new(&w, r, 1.0).unwrap();
        let want = 2.0 * (10.0 - r) + r * std::f64::consts::FRAC_PI_2;
        assert!(close(route.length_m(), want, 1e-12), "{}", route.length_m());
        let end = route.pose_at(route.length_m()).unwrap();
        assert!(end.origin_in_world.distance(w[2]) < 1e-12, "{end:?}");
        assert!(close(end.heading_rad, std::f64::consts::FRAC_PI_2, 1e-12));
    }

    #[test]
    fn right_turn_has_negative_curvature_and_heading_falls() {
        let w = [DVec2::ZERO, DVec2::new(10.0, 0.0), DVec2::new(10.0, -10.0)];
        let route = Route::new(&w, 3.0, 1.0).unwrap();
        let mid = route
            .pose_at(7.0 + 0.25 * std::f64::consts::PI * 3.0)
            .unwrap();
        assert!(close(mid.curvature_per_m, -1.0 / 3.0, 1e-15));
        assert!(close(mid.heading_rad, -std::f64::consts::FRAC_PI_4, 1e-12));
    }

    #[test]
    fn headings_unwrap_through_pi() {
        // West, then a left turn to south: the heading goes from pi to 3 pi / 2, not -pi / 2.
        let w = [
            DVec2::ZERO,
            DVec2::new(-10.0, 0.0),
            DVec2::new(-10.0, -10.0),
        ];
        let route = Route::new(&w, 2.0, 1.0).unwrap();
        let end = route.pose_at(route.length_m()).unwrap();
        assert!(close(end.heading_rad, 1.5 * std::f64::consts::PI, 1e-12));
    }

    #[test]
    fn sharp_corner_takes_the_outgoing_heading_at_its_distance() {
        let w = [DVec2::ZERO, DVec2::new(5.0, 0.0), DVec2::new(5.0, 5.0)];
        let route = Route::new(&w, 0.0, 1.0).unwrap();
        assert_eq!(route.length_m(), 10.0);
        let before = route.pose_at(5.0 - 1e-9).unwrap();
        let at = route.pose_at(5.0).unwrap();
        assert_eq!(before.heading_rad, 0.0);
        assert!(close(at.heading_rad, std::f64::consts::FRAC_PI_2, 1e-15));
    }

    #[test]
    fn collinear_waypoint_adds_no_arc() {
        let w = [DVec2::ZERO, DVec2::new(3.0, 0.0), DVec2::new(7.0, 0.0)];
        let route = Route::new(&w, 5.0, 1.0).unwrap();
        assert_eq!(route.length_m(), 7.0);
        assert_eq!(route.pose_at(5.0).unwrap().curvature_per_m, 0.0);
    }

    #[test]
    fn bad_input_is_refused_naming_the_waypoint() {
        let p = |x: f64, y: f64| DVec2::new(x, y);
        assert_eq!(
            Route::new(&[p(0.0, 0.0)], 0.0, 1.0),
            Err(RouteError::TooFewWaypoints { count: 1 })
        );
        assert_eq!(
            Route::new(&[p(0.0, 0.0), p(1.0, 0.0), p(f64::NAN, 0.0)], 0.0, 1.0),
            Err(RouteError::NotFinite { index: 2 })
        );
        assert!(matches!(
            Route::new(&[p(0.0, 0.0), p(1.0, 0.0), p(1.0, 0.0)], 0.0, 1.0),
            Err(RouteError::ZeroLengthSegment { index: 1, .. })
        ));
        assert_eq!(
            Route::new(&[p(0.0, 0.0), p(2.0, 0.0), p(1.0, 0.0)], 0.0, 1.0),
            Err(RouteError::Reversal { index: 1 })
        );
        // A right-angle corner of radius 2 needs 2 m of each segment; the first one has 1.5 m.
        let e = Route::new(&[p(0.0, 0.0), p(1.5, 0.0), p(1.5, 9.0)], 2.0, 1.0).unwrap_err();
        assert!(
            matches!(
                e,
                RouteError::CornerTooTight {
                    index: 1,
                    segment: (0, 1),
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(e.to_string().contains("waypoint 1"), "{e}");
        assert!(matches!(
            Route::new(&[p(0.0, 0.0), p(1.0, 0.0)], -1.0, 1.0),
            Err(RouteError::BadCornerRadius { .. })
        ));
        assert!(matches!(
            Route::new(&[p(0.0, 0.0), p(1.0, 0.0)], 0.0, 0.0),
            Err(RouteError::BadSpeed { .. })
        ));
    }

    #[test]
    fn evaluation_outside_the_route_is_an_error_not_a_clamp() {
        let route = Route::new(&[DVec2::ZERO, DVec2::X], 0.0, 2.0).unwrap();
        assert!(route.pose_at(-1e-12).is_err());
        assert!(route.pose_at(1.0 + 1e-12).is_err());
        assert!(route.pose_at(f64::NAN).is_err());
        assert!(route.distance_at_m(0.5 + 1e-12).is_err());
        assert!(route.time_at_s(f64::INFINITY).is_err());
    }

    #[test]
    fn route_motion_has_the_arcs_curvature_and_the_pitchs_rates() {
        // East 10 m, a left quarter turn of radius 4, north 10 m; ramped 2 m/s.
        let w = [DVec2::ZERO, DVec2::new(10.0, 0.0), DVec2::new(10.0, 10.0)];
        let route = Route::new(&w, 4.0, 2.0)
            .unwrap()
            .with_speeds(
                &[SpeedSection {
                    from_m: 0.0,
                    speed_m_per_s: 2.0,
                }],
                Some(SpeedLimits {
                    accel_m_per_s2: 1.0,
                    brake_m_per_s2: 1.0,
                }),
            )
            .unwrap();
        // A pitch quadratic in s: Theta = 0.01 s + 0.002 s^2 (central differences are exact).
        let pitch = |s: f64| Ok::<f64, RouteError>(0.01 * s + 0.002 * s * s);
        let s = 6.0 + 1.0; // 1 m into the arc
        let m = route.motion_at(s, pitch).unwrap();
        assert_eq!(m.curvature_1_m, 0.25);
        assert_eq!(m.curvature_rate_1_m2, 0.0);
        assert_eq!((m.speed_m_s, m.accel_m_s2), (2.0, 0.0));
        assert!(close(m.vertical_curvature_1_m, 0.01 + 0.004 * s, 1e-12));
        assert!(close(m.vertical_curvature_rate_1_m2, 0.004, 1e-9));
        // At the arc's start the value just after the joint; at the start, from rest.
        assert_eq!(route.motion_at(6.0, pitch).unwrap().curvature_1_m, 0.25);
        let start = route.motion_at(0.0, pitch).unwrap();
        assert_eq!((start.speed_m_s, start.accel_m_s2), (0.0, 1.0));
        assert!(close(
            start.vertical_curvature_1_m,
            0.01 + 0.002 * 0.25,
            1e-12
        ));
        assert_eq!(start.vertical_curvature_rate_1_m2, 0.0);
        // Near the end the differences are one-sided towards the inside, still exact here.
        let near = route.length_m() - 0.1;
        let m = route.motion_at(near, pitch).unwrap();
        assert!(close(m.vertical_curvature_rate_1_m2, 0.004, 1e-8));
        assert!(close(m.vertical_curvature_1_m, 0.01 + 0.004 * near, 1e-12));
        assert!(route.motion_at(route.length_m() + 1e-9, pitch).is_err());
    }

    struct Bounded;
    impl Surface for Bounded {
        fn elevation_m(&self, at: DVec2) -> f64 {
            0.1 * at.x
        }
        fn extent(&self) -> Option<(DVec2, DVec2)> {
            Some((DVec2::splat(-5.0), DVec2::splat(5.0)))
        }
    }

    #[test]
    fn wheel_off_the_terrain_is_named() {
        let pose = RoutePose {
            origin_in_world: DVec2::new(1.0, 0.0),
            heading_rad: 0.0,
            curvature_per_m: 0.0,
        };
        let inside = [DVec2::ZERO, DVec2::Y, DVec2::X, DVec2::NEG_Y];
        let points = wheel_ground_points(pose, &inside, &Bounded).unwrap();
        assert!(close(points[2].z, 0.2, 1e-15));
        let mut outside = inside;
        outside[3] = DVec2::new(4.5, 0.0);
        assert!(matches!(
            wheel_ground_points(pose, &outside, &Bounded),
            Err(RouteError::OffSurface { wheel: 3, .. })
        ));
    }
}
