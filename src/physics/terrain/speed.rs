//! The truck's speed along a route (MODEL.md 11.1 "Truck motion"): a speed profile over route
//! distance `s`, with its time mapping both ways.
//!
//! A route is driven at one speed, or at a speed per section: section `k` holds speed `v_k`
//! from `s_k` to `s_(k+1)` (the last one to the route's end `L`), `s_0 = 0`. Two profiles:
//!
//! - **Stepped** ([`SpeedProfile::stepped`], the static mode, the study's model): each section
//!   is driven at its own speed, the speed jumping at the section boundaries (no inertia, so no
//!   acceleration to limit): `t(s) = t_k + (s - s_k) / v_k`. With one section this is
//!   `t = s / v`, bit for bit the constant speed routes have always had.
//! - **Ramped** ([`SpeedProfile::ramped`], the quasi-static mode): the truck starts from rest at
//!   `s = 0`, accelerates at the limit `a`, holds each section's speed, brakes at the limit `b`
//!   ahead of a slower section so that it arrives at that section's speed (and accelerates again
//!   after it), and brakes to rest at `L`. It is the fastest profile under those limits: with
//!   `u = v^2`, `u(s) = min(v_k^2, u_f, u_b)` inside section `k`, where the forward pass
//!   `u_f = u_in,k + 2 a (s - s_k)` starts from the speed the truck enters the section with and
//!   the backward pass `u_b = u_out,k + 2 b (s_(k+1) - s)` from the speed it must leave with.
//!   `u` is piecewise linear in `s`, so the acceleration `dv/dt = (1/2) du/ds` is piecewise
//!   constant (`a`, `0` or `-b`) and every quantity has a closed form on each piece:
//!
//! ```text
//! v(s)   = sqrt(v0^2 + 2 alpha (s - s0))
//! dv/ds  = alpha / v                       (unbounded at rest: None)
//! t(s)   = t0 + 2 (s - s0) / (v0 + v(s))   (= t0 + (s - s0) / v0 when alpha = 0)
//! s(t)   = s0 + v0 tau + alpha tau^2 / 2,  tau = t - t0
//! ```
//!
//! The ramped speed is continuous; the stepped one jumps at a section boundary, and where the
//! speed or the acceleration jumps the value reported at that distance is the one just after
//! (as MODEL.md 11.1 says for the pose's `q''`). At the route's end a ramped truck stands:
//! speed 0, acceleration 0. Pure: no I/O.

use crate::physics::num::Sig;

/// Most speed sections a route takes (the scenario's `[[route.speeds]]` plus its first speed):
/// far above any route's, and the profile stays small.
pub const MAX_SECTIONS: usize = 1000;

/// Default acceleration limit of the ramped profile, m/s^2. Assumption (no source): a loaded
/// class 4-5 utility truck pulling away gently, 0 to 30 km/h in about 8 s; heavy trucks manage
/// 0.4-0.6 m/s^2 at full throttle, cars 2-3 m/s^2.
pub const DEFAULT_ACCEL_M_PER_S2: f64 = 1.0;

/// Default braking limit of the ramped profile, m/s^2: the deceleration AASHTO takes as
/// comfortable for most drivers in its stopping sight distance (AASHTO, *A Policy on Geometric
/// Design of Highways and Streets*, 7th ed. 2018, section 3.2.2: 3.4 m/s^2, 11.2 ft/s^2).
pub const DEFAULT_BRAKE_M_PER_S2: f64 = 3.4;

/// Why a speed profile could not be built or evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpeedError {
    /// No section: a profile needs a speed from the route's start.
    #[error("a speed profile needs at least one speed (from the route's start)")]
    NoSections,
    /// More sections than [`MAX_SECTIONS`].
    #[error("{count} speed sections: at most {} are taken", MAX_SECTIONS)]
    TooManySections {
        /// Sections given.
        count: usize,
    },
    /// The route's length is not a positive finite number.
    #[error("route length {} m: a speed profile needs a finite length above 0 m", Sig(*length_m))]
    BadLength {
        /// The length given, m.
        length_m: f64,
    },
    /// A section speed that is not a positive finite number.
    #[error("speed section {index}: {} m/s; give a finite speed above 0 m/s", Sig(*speed_m_per_s))]
    BadSpeed {
        /// The section's index, from 0 (0: the route's first speed).
        index: usize,
        /// The speed given, m/s.
        speed_m_per_s: f64,
    },
    /// The first section does not start at the route's start.
    #[error("speed section 0 starts at {} m: the first speed holds from the route's start, 0 m", Sig(*from_m))]
    FirstNotAtStart {
        /// Where it starts, m.
        from_m: f64,
    },
    /// A section start that is not after the one before, or not before the route's end.
    #[error("speed section {index} starts at {} m: give a start after the previous section's ({} m) and before the route's end ({} m, along the rounded route)", Sig(*from_m), Sig(*previous_m), Sig(*length_m))]
    BadStart {
        /// The section's index, from 0.
        index: usize,
        /// Where it starts, m.
        from_m: f64,
        /// Where the section before it starts, m.
        previous_m: f64,
        /// The route's length, m.
        length_m: f64,
    },
    /// An acceleration or braking limit that is not a positive finite number.
    #[error("route {what} limit {} m/s^2: give a finite limit above 0 m/s^2", Sig(*value_m_per_s2))]
    BadLimit {
        /// `acceleration` or `braking`.
        what: &'static str,
        /// The limit given, m/s^2.
        value_m_per_s2: f64,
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
}

/// One speed section: speed `speed_m_per_s` from route distance `from_m` to the next section's
/// start (or the route's end).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedSection {
    /// Where the section starts, m along the (rounded) route; the first one at 0.
    pub from_m: f64,
    /// The section's speed, m/s (> 0).
    pub speed_m_per_s: f64,
}

/// The ramped profile's limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedLimits {
    /// Largest speeding-up rate, m/s^2 (> 0).
    pub accel_m_per_s2: f64,
    /// Largest braking rate, m/s^2 (> 0, a deceleration).
    pub brake_m_per_s2: f64,
}

/// One piece of constant acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    /// Route distance where it starts, m.
    start_m: f64,
    /// Time since the route's start where it starts, s.
    start_s: f64,
    /// Speed at its start, m/s.
    speed_m_per_s: f64,
    /// Its constant acceleration `dv/dt`, m/s^2.
    accel_m_per_s2: f64,
}

/// A speed over route distance and the time mapping both ways; see the module docs.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedProfile {
    pieces: Vec<Piece>,
    length_m: f64,
    duration_s: f64,
    ramped: bool,
}

fn check_sections(length_m: f64, sections: &[SpeedSection]) -> Result<(), SpeedError> {
    if !(length_m.is_finite() && length_m > 0.0) {
        return Err(SpeedError::BadLength { length_m });
    }
    if sections.is_empty() {
        return Err(SpeedError::NoSections);
    }
    if sections.len() > MAX_SECTIONS {
        return Err(SpeedError::TooManySections {
            count: sections.len(),
        });
    }
    if sections[0].from_m != 0.0 {
        return Err(SpeedError::FirstNotAtStart {
            from_m: sections[0].from_m,
        });
    }
    for (index, s) in sections.iter().enumerate() {
        if !(s.speed_m_per_s.is_finite() && s.speed_m_per_s > 0.0) {
            return Err(SpeedError::BadSpeed {
                index,
                speed_m_per_s: s.speed_m_per_s,
            });
        }
        if index > 0 {
            let previous_m = sections[index - 1].from_m;
            if !(s.from_m > previous_m && s.from_m < length_m) {
                return Err(SpeedError::BadStart {
                    index,
                    from_m: s.from_m,
                    previous_m,
                    length_m,
                });
            }
        }
    }
    Ok(())
}

impl SpeedProfile {
    /// One speed over the whole route: `t = s / v` (the static mode's route of one speed).
    pub fn constant(length_m: f64, speed_m_per_s: f64) -> Result<SpeedProfile, SpeedError> {
        Self::stepped(
            length_m,
            &[SpeedSection {
                from_m: 0.0,
                speed_m_per_s,
            }],
        )
    }

    /// Each section at its own speed, jumping at the boundaries (the static mode).
    pub fn stepped(length_m: f64, sections: &[SpeedSection]) -> Result<SpeedProfile, SpeedError> {
        check_sections(length_m, sections)?;
        let mut pieces = Vec::with_capacity(sections.len());
        let mut start_s = 0.0;
        for (k, s) in sections.iter().enumerate() {
            pieces.push(Piece {
                start_m: s.from_m,
                start_s,
                speed_m_per_s: s.speed_m_per_s,
                accel_m_per_s2: 0.0,
            });
            let end_m = sections.get(k + 1).map_or(length_m, |n| n.from_m);
            start_s += (end_m - s.from_m) / s.speed_m_per_s;
        }
        Ok(SpeedProfile {
            pieces,
            length_m,
            duration_s: start_s,
            ramped: false,
        })
    }

    /// From rest at 0 to rest at the route's end, each section's speed held where the limits
    /// allow (the quasi-static mode); see the module docs.
    pub fn ramped(
        length_m: f64,
        sections: &[SpeedSection],
        limits: SpeedLimits,
    ) -> Result<SpeedProfile, SpeedError> {
        check_sections(length_m, sections)?;
        for (what, value_m_per_s2) in [
            ("acceleration", limits.accel_m_per_s2),
            ("braking", limits.brake_m_per_s2),
        ] {
            if !(value_m_per_s2.is_finite() && value_m_per_s2 > 0.0) {
                return Err(SpeedError::BadLimit {
                    what,
                    value_m_per_s2,
                });
            }
        }
        let (a, b) = (limits.accel_m_per_s2, limits.brake_m_per_s2);
        let n = sections.len();
        let start = |k: usize| sections[k].from_m;
        let end = |k: usize| sections.get(k + 1).map_or(length_m, |s| s.from_m);
        let cap = |k: usize| sections[k].speed_m_per_s * sections[k].speed_m_per_s;
        // Forward pass: the squared speed each section is entered with.
        let mut u_in = vec![0.0; n];
        for k in 1..n {
            let leaving = (u_in[k - 1] + 2.0 * a * (end(k - 1) - start(k - 1))).min(cap(k - 1));
            u_in[k] = leaving.min(cap(k));
        }
        // Backward pass: the squared speed each section must be left with.
        let mut u_out = vec![0.0; n];
        for k in (0..n - 1).rev() {
            let entering = (u_out[k + 1] + 2.0 * b * (end(k + 1) - start(k + 1))).min(cap(k + 1));
            u_out[k] = entering.min(cap(k));
        }
        // Each section: accelerate, cruise, brake (each part possibly empty).
        let mut parts: Vec<(f64, f64, f64)> = Vec::new(); // (start_m, v0^2, accel)
        for k in 0..n {
            let (s0, s1, c) = (start(k), end(k), cap(k));
            let f = |s: f64| u_in[k] + 2.0 * a * (s - s0);
            let g = |s: f64| u_out[k] + 2.0 * b * (s1 - s);
            let u = |s: f64| c.min(f(s)).min(g(s));
            let reach_m = s0 + (c - u_in[k]) / (2.0 * a);
            let leave_m = s1 - (c - u_out[k]) / (2.0 * b);
            let mut push = |from_m: f64, accel: f64| {
                if from_m >= s0 && from_m < s1 {
                    parts.push((from_m, u(from_m).max(0.0), accel));
                }
            };
            if reach_m <= leave_m {
                push(s0, a);
                push(reach_m, 0.0);
                push(leave_m, -b);
            } else {
                let peak_m = ((u_out[k] + 2.0 * b * s1 - u_in[k] + 2.0 * a * s0) / (2.0 * (a + b)))
                    .clamp(s0, s1);
                push(s0, a);
                push(peak_m, -b);
            }
        }
        // Drop the empty parts (a later start at the same distance wins) and time the rest.
        let mut kept: Vec<(f64, f64, f64)> = Vec::with_capacity(parts.len());
        for p in parts {
            match kept.last_mut() {
                Some(last) if last.0 >= p.0 => *last = p,
                _ => kept.push(p),
            }
        }
        let mut pieces = Vec::with_capacity(kept.len());
        let mut start_s = 0.0;
        for (i, &(start_m, u0, accel)) in kept.iter().enumerate() {
            let v0 = u0.sqrt();
            pieces.push(Piece {
                start_m,
                start_s,
                speed_m_per_s: v0,
                accel_m_per_s2: accel,
            });
            let end_m = kept.get(i + 1).map_or(length_m, |p| p.0);
            start_s += piece_time_s(v0, accel, end_m - start_m);
        }
        Ok(SpeedProfile {
            pieces,
            length_m,
            duration_s: start_s,
            ramped: true,
        })
    }

    /// The route's length, m.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// Time from the route's start to its end, s.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// Whether the truck starts and ends at rest (the quasi-static mode's profile).
    pub fn is_ramped(&self) -> bool {
        self.ramped
    }

    fn piece_at(&self, distance_m: f64) -> Result<&Piece, SpeedError> {
        if !(distance_m >= 0.0 && distance_m <= self.length_m) {
            return Err(SpeedError::DistanceOutside {
                distance_m,
                length_m: self.length_m,
            });
        }
        let i = self
            .pieces
            .partition_point(|p| p.start_m <= distance_m)
            .saturating_sub(1);
        Ok(&self.pieces[i])
    }

    /// The speed at `distance_m`, m/s (the value just after a jump; 0 at a ramped route's ends).
    pub fn speed_m_per_s(&self, distance_m: f64) -> Result<f64, SpeedError> {
        let p = self.piece_at(distance_m)?;
        Ok(piece_speed(p, distance_m))
    }

    /// The acceleration `dv/dt` at `distance_m`, m/s^2 (`a`, 0 or `-b`; the value just after a
    /// jump; 0 at a ramped route's end, where the truck stands).
    pub fn accel_m_per_s2(&self, distance_m: f64) -> Result<f64, SpeedError> {
        let p = self.piece_at(distance_m)?;
        Ok(if self.ramped && distance_m >= self.length_m {
            0.0
        } else {
            p.accel_m_per_s2
        })
    }

    /// `dv/ds = (dv/dt) / v` at `distance_m`, 1/s; `None` at rest, where it is unbounded while
    /// the acceleration is not.
    pub fn dv_ds_per_s(&self, distance_m: f64) -> Result<Option<f64>, SpeedError> {
        let v = self.speed_m_per_s(distance_m)?;
        let accel = self.accel_m_per_s2(distance_m)?;
        Ok((v > 0.0).then(|| accel / v))
    }

    /// Time since the route's start at which the truck is at `distance_m`, s.
    pub fn time_at_s(&self, distance_m: f64) -> Result<f64, SpeedError> {
        let p = self.piece_at(distance_m)?;
        if p.accel_m_per_s2 == 0.0 {
            return Ok(p.start_s + (distance_m - p.start_m) / p.speed_m_per_s);
        }
        let v = piece_speed(p, distance_m);
        let ds = distance_m - p.start_m;
        Ok(if ds > 0.0 {
            p.start_s + 2.0 * ds / (p.speed_m_per_s + v)
        } else {
            p.start_s
        })
    }

    /// Distance along the route at `time_s` since its start, m.
    pub fn distance_at_m(&self, time_s: f64) -> Result<f64, SpeedError> {
        if !(time_s >= 0.0 && time_s <= self.duration_s) {
            return Err(SpeedError::TimeOutside {
                time_s,
                duration_s: self.duration_s,
            });
        }
        Ok(self.distance_at_clamped_m(time_s))
    }

    /// [`SpeedProfile::distance_at_m`] for any time: 0 before the start (and for NaN), the
    /// route's end after it.
    pub fn distance_at_clamped_m(&self, time_s: f64) -> f64 {
        if !(time_s > 0.0) {
            return 0.0;
        }
        let i = self
            .pieces
            .partition_point(|p| p.start_s <= time_s)
            .saturating_sub(1);
        let p = &self.pieces[i];
        let end_m = self.pieces.get(i + 1).map_or(self.length_m, |n| n.start_m);
        let s = if p.accel_m_per_s2 == 0.0 {
            p.start_m + p.speed_m_per_s * (time_s - p.start_s)
        } else {
            let end_s = self
                .pieces
                .get(i + 1)
                .map_or(self.duration_s, |n| n.start_s);
            let tau = time_s.min(end_s) - p.start_s;
            (p.start_m + p.speed_m_per_s * tau + 0.5 * p.accel_m_per_s2 * tau * tau).min(end_m)
        };
        s.min(self.length_m)
    }
}

/// The speed on a piece at `distance_m` (the squared speed kept from rounding below 0).
fn piece_speed(p: &Piece, distance_m: f64) -> f64 {
    if p.accel_m_per_s2 == 0.0 {
        return p.speed_m_per_s;
    }
    let u = p.speed_m_per_s * p.speed_m_per_s + 2.0 * p.accel_m_per_s2 * (distance_m - p.start_m);
    u.max(0.0).sqrt()
}

/// Time to drive `ds` on a piece from speed `v0` at constant acceleration `accel`.
fn piece_time_s(v0: f64, accel: f64, ds: f64) -> f64 {
    if accel == 0.0 {
        return ds / v0;
    }
    let v1 = (v0 * v0 + 2.0 * accel * ds).max(0.0).sqrt();
    if ds > 0.0 {
        2.0 * ds / (v0 + v1)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sec(from_m: f64, speed_m_per_s: f64) -> SpeedSection {
        SpeedSection {
            from_m,
            speed_m_per_s,
        }
    }

    const LIMITS: SpeedLimits = SpeedLimits {
        accel_m_per_s2: 1.0,
        brake_m_per_s2: 2.0,
    };

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + b.abs())
    }

    #[test]
    fn a_constant_speed_is_exactly_s_over_v() {
        let (length_m, v) = (77.94, 1.7);
        let p = SpeedProfile::constant(length_m, v).unwrap();
        assert_eq!(p.duration_s(), length_m / v);
        for k in 0..=200 {
            let s = length_m * k as f64 / 200.0;
            assert_eq!(p.time_at_s(s).unwrap(), s / v, "{s}");
            assert_eq!(p.speed_m_per_s(s).unwrap(), v);
            assert_eq!(p.accel_m_per_s2(s).unwrap(), 0.0);
            let t = p.duration_s() * k as f64 / 200.0;
            assert_eq!(p.distance_at_m(t).unwrap(), (t * v).min(length_m), "{t}");
        }
        assert_eq!(p.distance_at_clamped_m(1e9), length_m);
        assert_eq!(p.distance_at_clamped_m(-1.0), 0.0);
        assert_eq!(p.distance_at_clamped_m(f64::NAN), 0.0);
    }

    #[test]
    fn stepped_sections_add_their_times() {
        let p = SpeedProfile::stepped(10.0, &[sec(0.0, 1.0), sec(4.0, 2.0)]).unwrap();
        assert_eq!(p.duration_s(), 4.0 + 3.0);
        assert_eq!(p.time_at_s(6.0).unwrap(), 4.0 + 1.0);
        // The jump: the value just after.
        assert_eq!(p.speed_m_per_s(4.0).unwrap(), 2.0);
        assert_eq!(p.speed_m_per_s(4.0 - 1e-12).unwrap(), 1.0);
        assert_eq!(p.distance_at_m(5.0).unwrap(), 6.0);
    }

    #[test]
    fn one_section_ramps_up_cruises_and_brakes_in_closed_form() {
        // a = 1, b = 2, v = 3: 4.5 m to reach 3 m/s in 3 s, 2.25 m to stop in 1.5 s.
        let p = SpeedProfile::ramped(20.0, &[sec(0.0, 3.0)], LIMITS).unwrap();
        let cruise_m = 20.0 - 4.5 - 2.25;
        assert!(close(p.duration_s(), 3.0 + cruise_m / 3.0 + 1.5, 1e-14));
        assert_eq!(p.speed_m_per_s(0.0).unwrap(), 0.0);
        assert_eq!(p.accel_m_per_s2(0.0).unwrap(), 1.0);
        assert!(close(p.speed_m_per_s(2.0).unwrap(), 2.0, 1e-15));
        assert!(close(p.time_at_s(2.0).unwrap(), 2.0, 1e-15)); // s = t^2 / 2
        assert_eq!(p.accel_m_per_s2(10.0).unwrap(), 0.0);
        assert!(close(p.time_at_s(10.0).unwrap(), 3.0 + 5.5 / 3.0, 1e-14));
        assert_eq!(p.accel_m_per_s2(19.0).unwrap(), -2.0);
        // 1 m before the end: v^2 = 2 b 1.
        assert!(close(p.speed_m_per_s(19.0).unwrap(), 2.0, 1e-14));
        assert!(close(p.dv_ds_per_s(19.0).unwrap().unwrap(), -1.0, 1e-14));
        assert_eq!(p.dv_ds_per_s(0.0).unwrap(), None);
        // At the end it stands.
        assert_eq!(p.speed_m_per_s(20.0).unwrap(), 0.0);
        assert_eq!(p.accel_m_per_s2(20.0).unwrap(), 0.0);
        assert!(close(p.distance_at_m(p.duration_s()).unwrap(), 20.0, 1e-15));
        assert_eq!(p.distance_at_clamped_m(p.duration_s() + 5.0), 20.0);
    }

    #[test]
    fn a_short_route_never_reaches_its_speed() {
        // a = 1, b = 2, 3 m: peak where 2 a s = 2 b (3 - s), s = 2, v^2 = 4.
        let p = SpeedProfile::ramped(3.0, &[sec(0.0, 5.0)], LIMITS).unwrap();
        assert!(close(p.speed_m_per_s(2.0).unwrap(), 2.0, 1e-14));
        assert_eq!(p.accel_m_per_s2(2.0).unwrap(), -2.0);
        assert_eq!(p.accel_m_per_s2(2.0 - 1e-9).unwrap(), 1.0);
        assert!(close(p.duration_s(), 2.0 + 1.0, 1e-14));
    }

    #[test]
    fn the_truck_brakes_ahead_of_a_slower_section_and_speeds_up_after_it() {
        // 4 m/s, then 2 m/s from 30 m, then 4 m/s again from 40 m, to 80 m.
        let secs = [sec(0.0, 4.0), sec(30.0, 2.0), sec(40.0, 4.0)];
        let p = SpeedProfile::ramped(80.0, &secs, LIMITS).unwrap();
        // Braking from 4 to 2 m/s at 2 m/s^2 takes (16 - 4) / 4 = 3 m: it starts at 27 m.
        assert_eq!(p.accel_m_per_s2(26.9).unwrap(), 0.0);
        assert_eq!(p.accel_m_per_s2(27.1).unwrap(), -2.0);
        assert!(close(p.speed_m_per_s(30.0).unwrap(), 2.0, 1e-14));
        assert!(close(
            p.speed_m_per_s(28.5).unwrap(),
            (16.0 - 6.0f64).sqrt(),
            1e-14
        ));
        // Held at 2 m/s through the slow section, then up at 1 m/s^2: 6 m to 4 m/s.
        assert_eq!(p.speed_m_per_s(39.9).unwrap(), 2.0);
        assert_eq!(p.accel_m_per_s2(40.0).unwrap(), 1.0);
        assert!(close(p.speed_m_per_s(43.0).unwrap(), 10f64.sqrt(), 1e-14));
        assert_eq!(p.accel_m_per_s2(46.1).unwrap(), 0.0);
        // Times: 4 s up (8 m), 19 m at 4 m/s, 1 s braking, 5 s at 2, 2 s up, ...
        assert!(close(
            p.time_at_s(30.0).unwrap(),
            4.0 + 19.0 / 4.0 + 1.0,
            1e-14
        ));
        assert!(close(
            p.time_at_s(40.0).unwrap(),
            4.0 + 19.0 / 4.0 + 1.0 + 5.0,
            1e-14
        ));
    }

    /// Every profile: t(s) increasing, s(t(s)) = s, v continuous (ramped), closed forms hold.
    fn check_profile(p: &SpeedProfile) {
        let n = 4000;
        let mut last_t = -1.0;
        let mut last_v = p.speed_m_per_s(0.0).unwrap();
        for k in 0..=n {
            let s = p.length_m() * k as f64 / n as f64;
            let t = p.time_at_s(s).unwrap();
            assert!(t > last_t, "t({s}) = {t} after {last_t}");
            last_t = t;
            let back = p.distance_at_m(t.min(p.duration_s())).unwrap();
            assert!(close(back, s, 1e-12), "s(t({s})) = {back}");
            let v = p.speed_m_per_s(s).unwrap();
            assert!(v.is_finite() && v >= 0.0);
            if p.is_ramped() {
                // Continuity: v^2 moves by at most 2 max(a, b) ds per step.
                let ds = p.length_m() / n as f64;
                assert!((v * v - last_v * last_v).abs() <= 2.0 * 2.0 * ds * (1.0 + 1e-9));
                // The time derivative of s(t) is v: a centred difference.
                if k > 0 && k < n {
                    let h = 1e-6;
                    let t0 = p.time_at_s(s).unwrap();
                    let (a, b) = (
                        p.distance_at_clamped_m(t0 - h),
                        p.distance_at_clamped_m(t0 + h),
                    );
                    assert!(close((b - a) / (2.0 * h), v, 1e-5), "v({s})");
                }
            }
            last_v = v;
        }
        assert!(close(last_t, p.duration_s(), 1e-12));
    }

    #[test]
    fn profiles_are_monotone_invertible_and_continuous() {
        let secs = [
            sec(0.0, 3.0),
            sec(5.0, 1.0),
            sec(5.5, 6.0),
            sec(30.0, 0.5),
            sec(31.0, 2.5),
        ];
        check_profile(&SpeedProfile::ramped(40.0, &secs, LIMITS).unwrap());
        check_profile(&SpeedProfile::ramped(0.7, &secs[..1], LIMITS).unwrap());
        check_profile(&SpeedProfile::stepped(40.0, &secs).unwrap());
        check_profile(&SpeedProfile::constant(12.3, 0.4).unwrap());
    }

    #[test]
    fn bad_profiles_are_refused() {
        assert_eq!(
            SpeedProfile::stepped(10.0, &[]),
            Err(SpeedError::NoSections)
        );
        assert!(matches!(
            SpeedProfile::constant(0.0, 1.0),
            Err(SpeedError::BadLength { .. })
        ));
        assert!(matches!(
            SpeedProfile::constant(10.0, f64::NAN),
            Err(SpeedError::BadSpeed { index: 0, .. })
        ));
        assert!(matches!(
            SpeedProfile::stepped(10.0, &[sec(1.0, 1.0)]),
            Err(SpeedError::FirstNotAtStart { .. })
        ));
        for bad in [0.0, -1.0, 10.0, 11.0, f64::NAN] {
            let e = SpeedProfile::stepped(10.0, &[sec(0.0, 1.0), sec(bad, 1.0)]).unwrap_err();
            assert!(
                matches!(e, SpeedError::BadStart { index: 1, .. }),
                "{bad}: {e}"
            );
        }
        let e = SpeedProfile::stepped(10.0, &[sec(0.0, 1.0), sec(5.0, 1.0), sec(4.0, 2.0)])
            .unwrap_err();
        assert!(matches!(e, SpeedError::BadStart { index: 2, .. }), "{e}");
        assert!(e.to_string().contains("section 2"), "{e}");
        let bad_limits = SpeedLimits {
            accel_m_per_s2: 0.0,
            ..LIMITS
        };
        assert!(matches!(
            SpeedProfile::ramped(10.0, &[sec(0.0, 1.0)], bad_limits),
            Err(SpeedError::BadLimit {
                what: "acceleration",
                ..
            })
        ));
        let p = SpeedProfile::ramped(10.0, &[sec(0.0, 1.0)], LIMITS).unwrap();
        assert!(p.speed_m_per_s(-1e-12).is_err());
        assert!(p.time_at_s(10.0 + 1e-12).is_err());
        assert!(p
            .distance_at_m(p.duration_s() * (1.0 + 1e-12) + 1e-12)
            .is_err());
        assert!(p.distance_at_m(f64::NAN).is_err());
    }
}
