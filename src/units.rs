//! Unit conversions used at the input/output boundary, and [`num`], the one way numbers are
//! printed in text. Inside, everything is SI and radians.

pub mod num;

/// Standard gravity, m/s^2.
pub(crate) const G_M_PER_S2: f64 = 9.80665;

/// kN (and kPa, kN/m^k) to N (Pa, N/m^k).
pub(crate) const N_PER_KN: f64 = 1000.0;
