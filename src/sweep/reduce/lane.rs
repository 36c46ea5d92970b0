//! What one pass over a clean theta1 lane gives, and the helpers of that pass (the vector
//! versions are in [`crate::sweep::simd`]).

use super::hist::TWO_52;

/// R_x in whole mN (half up), for the exact integer sum; exact below 2^52 mN.
// max/min, not clamp: a NaN must land inside the range, not pass through.
#[allow(clippy::manual_clamp)]
#[inline(always)]
pub(crate) fn milli(rx_n: f64) -> u64 {
    let u = (rx_n * 1e3 + 0.5).max(0.0).min(TWO_52 - 1.0);
    (u.floor() + TWO_52).to_bits() - TWO_52.to_bits()
}

/// Lanes for whole-array minima: independent accumulators the compiler can keep in registers.
const LANES: usize = 8;

/// The least (or, with `better` = greater-than, the largest) value of `xs` in LANES
/// independent accumulators; NaN is never taken, and `none` is the result for no value.
#[inline(always)]
fn lanes_best(xs: &[f64], none: f64, better: impl Fn(f64, f64) -> bool) -> f64 {
    let pick = |x: f64, l: f64| if better(x, l) { x } else { l };
    let mut l = [none; LANES];
    let chunks = xs.chunks_exact(LANES);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..LANES {
            l[k] = pick(c[k], l[k]);
        }
    }
    for &x in rest {
        l[0] = pick(x, l[0]);
    }
    l.iter().fold(none, |a, &b| pick(b, a))
}

#[inline(always)]
pub(crate) fn lanes_min(xs: &[f64]) -> f64 {
    lanes_best(xs, f64::INFINITY, |x, l| x < l)
}

#[inline(always)]
pub(crate) fn lanes_max(xs: &[f64]) -> f64 {
    lanes_best(xs, f64::NEG_INFINITY, |x, l| x > l)
}

/// What one pass over a clean lane gives: minima of margin, R_x, the four loads, the
/// longitudinal and lateral margins; maxima of the first six; the R_x sum in mN; the slip,
/// skid and stable-and-mobile counts.
pub(crate) struct LaneStats {
    pub(crate) min: [f64; 8],
    pub(crate) max: [f64; 6],
    pub(crate) milli: u64,
    pub(crate) slip: u64,
    pub(crate) skid: u64,
    pub(crate) fine: u64,
}
