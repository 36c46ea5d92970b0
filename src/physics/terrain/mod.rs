//! Real ground under the truck (MODEL.md section 8), as pure functions over plain structs.
//!
//! The world frame is x east, y north, z up (metres). The truck frame is x forward, y left,
//! z up, with its origin on the ground under the rear axle centre. Nothing here reads files:
//! `scenario` loads grids and maps and hands them over validated.
//!
//! - [`Terrain`]: a height grid and/or analytic features summed onto it; a [`Surface`].
//! - [`RouteSpec`]: the validated route input (waypoints, speed, start time) that [`route`]
//!   drives.
//! - [`grid`]: a height grid (rows, columns, cell size, origin; bilinear between nodes).
//! - [`features`]: analytic features summed onto the grid (plane, ditch, bump, crown, roughness).
//! - [`soil_map`]: a soil per place (polygons or a label grid); outside it, the scenario's soil.
//! - [`attitude`]: the least-squares plane through the four ground points, its pitch and roll,
//!   and each ground point's warp offset `e_i`.
//! - [`route`]: route kinematics (rear-axle path following, heading, wheel ground points).
//! - [`ruts`]: the rut field (deepest sinkage so far, sparse tiles) and the multi-pass rule.
//! - [`speed`]: the speed profile over route distance (one speed or sections; stepped in the
//!   static mode, from rest to rest within acceleration and braking limits in the quasi-static
//!   one) and its time mapping.
//! - [`drive`]: the drive loop (route pose, footing, statics, multi-pass, stamping) step by step.

use glam::DVec2;

pub mod attitude;
pub mod drive;
pub mod features;
pub mod grid;
pub mod route;
pub mod ruts;
pub mod soil_map;
pub mod speed;

/// Ground elevation `z = H(x, y)` in the world frame.
pub trait Surface: Sync {
    /// Elevation (m) at a world point. Callers ask only inside [`Surface::extent`].
    fn elevation_m(&self, at_in_world: DVec2) -> f64;
    /// The gradient `(dH/dx, dH/dy)` (m/m) at a world point. The default is a central
    /// difference over 1 mm; surfaces that know theirs say so.
    fn gradient(&self, at_in_world: DVec2) -> DVec2 {
        let h = 1e-3;
        let dx = DVec2::new(h, 0.0);
        let dy = DVec2::new(0.0, h);
        DVec2::new(
            self.elevation_m(at_in_world + dx) - self.elevation_m(at_in_world - dx),
            self.elevation_m(at_in_world + dy) - self.elevation_m(at_in_world - dy),
        ) / (2.0 * h)
    }
    /// The world rectangle `(min, max)` where the surface is defined; `None`: everywhere.
    fn extent(&self) -> Option<(DVec2, DVec2)> {
        None
    }
}

/// The ground: an optional height grid with analytic features added to it. Without a grid it
/// is defined everywhere (the features on the plane `z = 0`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Terrain {
    /// The height grid, if any; `None`: the features on the plane `z = 0`, defined everywhere.
    pub grid: Option<grid::HeightGrid>,
    /// Summed onto the grid (or onto `z = 0`), in order.
    pub features: Vec<features::Feature>,
}

impl Surface for Terrain {
    fn elevation_m(&self, at_in_world: DVec2) -> f64 {
        let base = self
            .grid
            .as_ref()
            .map_or(0.0, |g| g.elevation_m(at_in_world));
        base + self
            .features
            .iter()
            .map(|f| f.elevation_m(at_in_world))
            .sum::<f64>()
    }

    fn gradient(&self, at_in_world: DVec2) -> DVec2 {
        let base = self
            .grid
            .as_ref()
            .map_or(DVec2::ZERO, |g| g.gradient(at_in_world));
        base + self
            .features
            .iter()
            .map(|f| f.gradient(at_in_world))
            .sum::<DVec2>()
    }

    fn extent(&self) -> Option<(DVec2, DVec2)> {
        self.grid.as_ref().and_then(|g| g.extent())
    }
}

/// Why a route could not be built. Each says how to fix it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RouteSpecError {
    /// Fewer than 2 waypoints.
    #[error("a route needs at least 2 waypoints (got {got})")]
    TooFewWaypoints {
        /// Waypoints given.
        got: usize,
    },
    /// A waypoint that is NaN or infinite.
    #[error("waypoint {index} is not finite ([{x}, {y}])")]
    NotFinite {
        /// The waypoint's index, from 0.
        index: usize,
        /// Its x, m.
        x: f64,
        /// Its y, m.
        y: f64,
    },
    /// A waypoint equal to the one before it.
    #[error("waypoint {index} repeats waypoint {}: consecutive waypoints must differ (remove one)", index - 1)]
    Repeated {
        /// The repeating waypoint's index, from 0.
        index: usize,
    },
    /// A travel speed that is not positive and finite.
    #[error("the travel speed must be a positive finite number of m/s (got {speed_m_per_s})")]
    BadSpeed {
        /// The speed given, m/s.
        speed_m_per_s: f64,
    },
    /// A start time below 0 or not finite.
    #[error("the start time must be a finite number of seconds >= 0 (got {start_time_s})")]
    BadStart {
        /// The start time given, s.
        start_time_s: f64,
    },
    /// A corner radius that is not positive and finite.
    #[error("the corner radius must be a positive finite number of metres (got {radius_m}); leave it out for sharp corners")]
    BadCornerRadius {
        /// The radius given, m.
        radius_m: f64,
    },
}

/// A route as the scenario gives it: world waypoints driven in order at a constant speed from
/// a start time. The truck frame origin (the ground point under the rear axle centre) follows
/// the polyline; [`route`] turns it into poses.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteSpec {
    /// At least two, finite, consecutive ones distinct (m, world x east, y north).
    pub waypoints_m: Vec<DVec2>,
    /// Travel speed along the route (m/s), > 0.
    pub speed_m_per_s: f64,
    /// When the truck leaves the first waypoint (s, on the `[animation]` clock), >= 0.
    pub start_time_s: f64,
    /// Corners rounded with this radius (m); `None`: sharp corners.
    pub corner_radius_m: Option<f64>,
    /// Later speed sections (`[[route.speeds]]`): each changes the speed from its `from_m` on
    /// (m along the rounded route, increasing, above 0); empty: one speed.
    pub speeds: Vec<speed::SpeedSection>,
    /// The acceleration and braking limits of the quasi-static mode's profile.
    pub limits: speed::SpeedLimits,
}

impl RouteSpec {
    /// A route, validated.
    pub fn new(
        waypoints_m: Vec<DVec2>,
        speed_m_per_s: f64,
        start_time_s: f64,
        corner_radius_m: Option<f64>,
    ) -> Result<Self, RouteSpecError> {
        if waypoints_m.len() < 2 {
            return Err(RouteSpecError::TooFewWaypoints {
                got: waypoints_m.len(),
            });
        }
        for (index, w) in waypoints_m.iter().enumerate() {
            if !w.is_finite() {
                return Err(RouteSpecError::NotFinite {
                    index,
                    x: w.x,
                    y: w.y,
                });
            }
            if index > 0 && *w == waypoints_m[index - 1] {
                return Err(RouteSpecError::Repeated { index });
            }
        }
        if !(speed_m_per_s.is_finite() && speed_m_per_s > 0.0) {
            return Err(RouteSpecError::BadSpeed { speed_m_per_s });
        }
        if !(start_time_s.is_finite() && start_time_s >= 0.0) {
            return Err(RouteSpecError::BadStart { start_time_s });
        }
        if let Some(radius_m) = corner_radius_m {
            if !(radius_m.is_finite() && radius_m > 0.0) {
                return Err(RouteSpecError::BadCornerRadius { radius_m });
            }
        }
        Ok(Self {
            waypoints_m,
            speed_m_per_s,
            start_time_s,
            corner_radius_m,
            speeds: Vec::new(),
            limits: speed::SpeedLimits {
                accel_m_per_s2: speed::DEFAULT_ACCEL_M_PER_S2,
                brake_m_per_s2: speed::DEFAULT_BRAKE_M_PER_S2,
            },
        })
    }

    /// Every speed section, the first (`speed_m_per_s`) from 0.
    pub fn sections(&self) -> Vec<speed::SpeedSection> {
        let first = speed::SpeedSection {
            from_m: 0.0,
            speed_m_per_s: self.speed_m_per_s,
        };
        std::iter::once(first)
            .chain(self.speeds.iter().copied())
            .collect()
    }

    /// Length of the polyline through the waypoints (m), corners not rounded.
    pub fn length_m(&self) -> f64 {
        self.waypoints_m
            .windows(2)
            .map(|w| (w[1] - w[0]).length())
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::features::Feature;
    use super::grid::HeightGrid;
    use super::*;

    #[test]
    fn a_terrain_sums_its_grid_and_features() {
        let g = HeightGrid::new(3, 3, 1.0, DVec2::ZERO, vec![1.0; 9]).unwrap();
        let plane = Feature::Plane {
            origin_m: DVec2::ZERO,
            elevation_m: 0.5,
            heading_rad: 0.0,
            grade: 0.1,
            cross_slope: 0.0,
        };
        let t = Terrain {
            grid: Some(g),
            features: vec![plane.clone(), plane],
        };
        let p = DVec2::new(1.5, 0.5);
        // 1 (grid) + 2 x (0.5 + 0.1 x 1.5).
        assert!((t.elevation_m(p) - 2.3).abs() < 1e-12);
        assert!((t.gradient(p) - DVec2::new(0.2, 0.0)).length() < 1e-12);
        assert_eq!(t.extent(), Some((DVec2::ZERO, DVec2::new(2.0, 2.0))));
        assert_eq!(Terrain::default().extent(), None);
        assert_eq!(Terrain::default().elevation_m(p), 0.0);
    }

    #[test]
    fn the_default_gradient_is_a_central_difference() {
        struct Bowl;
        impl Surface for Bowl {
            fn elevation_m(&self, p: DVec2) -> f64 {
                0.5 * p.length_squared()
            }
        }
        // Exact for a quadratic.
        let d = Bowl.gradient(DVec2::new(2.0, -3.0));
        assert!((d - DVec2::new(2.0, -3.0)).length() < 1e-9, "{d}");
    }

    #[test]
    fn routes_are_validated() {
        let w = |v: &[[f64; 2]]| v.iter().map(|p| DVec2::from(*p)).collect::<Vec<_>>();
        let ok = RouteSpec::new(w(&[[0.0, 0.0], [3.0, 4.0], [3.0, 10.0]]), 1.5, 2.0, None).unwrap();
        assert_eq!(ok.length_m(), 11.0);
        assert_eq!(
            RouteSpec::new(w(&[[0.0, 0.0]]), 1.0, 0.0, None),
            Err(RouteSpecError::TooFewWaypoints { got: 1 })
        );
        assert_eq!(
            RouteSpec::new(w(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]]), 1.0, 0.0, None),
            Err(RouteSpecError::Repeated { index: 2 })
        );
        assert!(matches!(
            RouteSpec::new(w(&[[0.0, 0.0], [f64::NAN, 0.0]]), 1.0, 0.0, None),
            Err(RouteSpecError::NotFinite { index: 1, .. })
        ));
        let two = w(&[[0.0, 0.0], [1.0, 0.0]]);
        assert!(matches!(
            RouteSpec::new(two.clone(), 0.0, 0.0, None),
            Err(RouteSpecError::BadSpeed { .. })
        ));
        assert!(matches!(
            RouteSpec::new(two.clone(), 1.0, -1.0, None),
            Err(RouteSpecError::BadStart { .. })
        ));
        assert!(matches!(
            RouteSpec::new(two, 1.0, 0.0, Some(0.0)),
            Err(RouteSpecError::BadCornerRadius { .. })
        ));
    }
}
