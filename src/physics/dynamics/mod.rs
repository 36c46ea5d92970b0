//! Dynamics, first level (shared/MODEL.md section 11.1): the boom and the truck in motion,
//! quasi-statically. The pose trajectory comes from a motion profile with bounded acceleration
//! per joint ([`profile`]); every mass point's inertial force and every link's couple make an
//! applied wrench and its zero-moment point ([`wrench`]), which section 2's statics takes in
//! place of the weight point; the links' velocities and accelerations relative to the truck come
//! from the pose trajectory by exact differentiation of the forward kinematics ([`rates`]).
//! Pure: no rendering, no I/O.

pub mod profile;
pub mod rates;
pub mod swing;
pub mod wrench;
