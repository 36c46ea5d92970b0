//! The physical model of `shared/MODEL.md`, as pure functions over plain structs.
//!
//! SI units inside (N, Pa, m, rad, kg), f64 throughout. Nothing here reads files, prints, or
//! knows that anything will be drawn. The pieces, in the order the data flows:
//!
//! - [`model`]: the validated inputs (truck, boom chain, tires, soil, ground, pose).
//! - [`kinematics`]: boom forward kinematics, link frames and centres of mass in the truck frame.
//! - [`mass`]: the total mass, centre of gravity and the effective weight point on a slope.
//! - [`statics`]: wheel normal reactions of the compliant rigid frame, one-sided contact.
//! - [`stability`]: support polygon, stability margin, moment ratio, rollover.
//! - [`terra`]: tire-soil contact (mode, elastic and rigid solves) and motion resistance.
//! - [`mobility`]: longitudinal, lateral and rollover margins.
//! - [`solve`]: one pose, end to end.
//! - [`warning`]: the caveats a successful solve carries, as typed values with stable codes.

pub mod dynamics;
pub mod kinematics;
pub mod mass;
pub mod mobility;
pub mod model;
pub mod num;
pub mod reference;
pub(crate) mod roots;
pub mod solve;
pub mod stability;
pub mod statics;
pub mod terra;
pub mod terrain;
pub mod warning;

pub use model::*;
pub use solve::{solve_pose, solve_state, PoseResult, SolveError, WheelResult};
pub use warning::{PoseWarning, Warning};
