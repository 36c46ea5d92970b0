//! Real ground under the truck (MODEL.md section 8), as pure functions over plain structs.
//!
//! The world frame is x east, y north, z up (metres). The truck frame is x forward, y left,
//! z up, with its origin on the ground under the rear axle centre. Nothing here reads files:
//! `scenario` loads grids and maps and hands them over validated.
//!
//! - [`grid`]: a height grid (rows, columns, cell size, origin; bilinear between nodes).
//! - [`features`]: analytic features summed onto the grid (plane, ditch, bump, crown, roughness).
//! - [`soil_map`]: a soil per place (polygons or a label grid); outside it, the scenario's soil.
//! - [`attitude`]: the least-squares plane through the four ground points, its pitch and roll,
//!   and each ground point's warp offset `e_i`.
//! - [`route`]: route kinematics (rear-axle path following, heading, wheel ground points).
//! - [`ruts`]: the rut field (deepest sinkage so far, sparse tiles) and the multi-pass rule.

use glam::DVec2;

pub mod attitude;
pub mod features;
pub mod grid;
pub mod route;
pub mod ruts;
pub mod soil_map;

/// Ground elevation `z = H(x, y)` in the world frame.
pub trait Surface: Sync {
    /// Elevation (m) at a world point. Callers ask only inside [`Surface::extent`].
    fn elevation_m(&self, at_in_world: DVec2) -> f64;
    /// The world rectangle `(min, max)` where the surface is defined; `None`: everywhere.
    fn extent(&self) -> Option<(DVec2, DVec2)> {
        None
    }
}
