//! The ground under the truck at a route distance, as the drive finds it (MODEL.md section 8):
//! the route pose, the four wheels' ground points, the attitude fitted to them with each
//! point's warp offset, and each wheel's soil from the soil map (else the machine's soil).
//!
//! The plan stands on virgin soil: it ignores ruts (the rear duals in the front tires' ruts,
//! a second pass). The verification drive of `boomsim drive` on the planned scenario includes
//! them.

use crate::physics::solve::{Footing, GroundPoints};
use crate::physics::terrain::attitude;
use crate::physics::terrain::drive::DriveError;
use crate::physics::terrain::route::{wheel_ground_points, Route};
use crate::physics::terrain::soil_map::SoilMap;
use crate::physics::terrain::Surface;
use crate::physics::{Machine, Soil};

/// What the planner drives over.
#[derive(Clone, Copy)]
pub struct RouteGround<'a> {
    /// The machine.
    pub machine: &'a Machine,
    /// The ground's elevation.
    pub surface: &'a dyn Surface,
    /// Soils by place; `None`: the machine's soil everywhere.
    pub soil_map: Option<&'a SoilMap>,
    /// The path driven, with its speed.
    pub route: &'a Route,
}

impl std::fmt::Debug for RouteGround<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RouteGround")
            .field("route_length_m", &self.route.length_m())
            .finish_non_exhaustive()
    }
}

impl<'a> RouteGround<'a> {
    /// The footing at `distance_m` along the route (virgin soil).
    pub fn footing_at(&self, distance_m: f64) -> Result<Footing<'a>, DriveError> {
        let at = |source| DriveError::Route { distance_m, source };
        let route_pose = self.route.pose_at(distance_m).map_err(at)?;
        let contacts = self.machine.wheels.each_ref().map(|w| w.contact_in_truck);
        let points = wheel_ground_points(route_pose, &contacts, self.surface).map_err(at)?;
        let soil: [&'a Soil; 4] = points.map(|p| {
            self.soil_map
                .and_then(|m| m.soil_at(p.truncate()))
                .unwrap_or(&self.machine.soil)
        });
        let fitted = attitude::fit(&points, route_pose.heading_rad)
            .map_err(|source| DriveError::Attitude { distance_m, source })?;
        Ok(Footing {
            ground: fitted.ground,
            offset_m: fitted.offset_m,
            soil,
            points: Some(GroundPoints {
                heading_rad: route_pose.heading_rad,
                points_in_world: points,
            }),
        })
    }
}
