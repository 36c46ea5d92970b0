//! Probabilities with 95% Wilson score intervals, percentiles, and the sample count a requested
//! interval width needs.

use serde::{Deserialize, Serialize};

/// The two-sided 95% standard normal quantile, Phi^-1(0.975).
pub(crate) const Z95: f64 = 1.959_963_984_540_054;

/// A probability estimated from `count` of `samples`, with its 95% Wilson score interval
/// (Wilson 1927; Brown, Cai and DasGupta, "Interval estimation for a binomial proportion",
/// 2001, recommend it over the normal interval, which collapses at 0 and 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Probability {
    pub count: u64,
    pub samples: u64,
    pub probability: f64,
    pub wilson_lo: f64,
    pub wilson_hi: f64,
    /// The binomial standard error sqrt(p (1 - p) / n) at the estimate.
    pub standard_error: f64,
}

/// The estimate and its 95% Wilson interval; `samples` must be positive.
pub(crate) fn wilson(count: u64, samples: u64) -> Probability {
    let n = samples.max(1) as f64;
    let p = count as f64 / n;
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = Z95 / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    Probability {
        count,
        samples,
        probability: p,
        // Exactly 0 with no event and 1 with every sample an event: `centre - half` is 0
        // there in exact arithmetic, about 1e-19 in f64.
        wilson_lo: if count == 0 {
            0.0
        } else {
            (centre - half).max(0.0)
        },
        wilson_hi: if count >= samples {
            1.0
        } else {
            (centre + half).min(1.0)
        },
        standard_error: (p * (1.0 - p) / n).sqrt(),
    }
}

/// Samples needed for a 95% interval of half-width `half_width` at probability `p` (the
/// normal approximation, which the Wilson interval approaches): `Z95^2 p (1 - p) / w^2`,
/// rounded up, at least 1.
pub(crate) fn samples_for_half_width(p: f64, half_width: f64) -> u64 {
    ((Z95 * Z95 * p * (1.0 - p) / (half_width * half_width)).ceil() as u64).max(1)
}

/// Nearest-rank percentile `q` (0 to 100) of sorted values.
pub(crate) fn percentile_sorted(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = ((q / 100.0) * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_a_hand_value() {
        // 5 of 100: centre (0.05 + z^2/200) / (1 + z^2/100) = 0.066646, half-width
        // z / (1 + z^2/100) sqrt(0.05 * 0.95 / 100 + z^2 / 40000) = 0.045104, so
        // [0.02154, 0.11175] (the interval printed by Newcombe 1998, Table I: 0.0215, 0.1118).
        let w = wilson(5, 100);
        assert!((w.wilson_lo - 0.021543).abs() < 2e-6, "{}", w.wilson_lo);
        assert!((w.wilson_hi - 0.111750).abs() < 2e-6, "{}", w.wilson_hi);
        assert_eq!(w.probability, 0.05);
    }

    #[test]
    fn wilson_does_not_collapse_at_zero_and_one() {
        let z = wilson(0, 50);
        assert_eq!(z.wilson_lo, 0.0);
        // z^2 / (n + z^2) for zero successes.
        assert!((z.wilson_hi - Z95 * Z95 / (50.0 + Z95 * Z95)).abs() < 1e-12);
        let one = wilson(50, 50);
        assert_eq!(one.wilson_hi, 1.0);
        assert!(one.wilson_lo < 1.0 && one.wilson_lo > 0.9);
    }

    #[test]
    fn wilson_bounds_are_exact_at_no_event_and_at_every_sample() {
        for n in [1, 7, 20, 50, 386, 1000, 12345, 1_000_000_000] {
            let none = wilson(0, n);
            assert_eq!(none.wilson_lo.to_bits(), 0f64.to_bits(), "0 of {n}");
            assert!(none.wilson_hi > 0.0 && none.wilson_hi < 1.0, "0 of {n}");
            let all = wilson(n, n);
            assert_eq!(all.wilson_hi, 1.0, "{n} of {n}");
            assert!(all.wilson_lo > 0.0 && all.wilson_lo < 1.0, "{n} of {n}");
            // One event off either end: strictly inside.
            if n > 1 {
                let w = wilson(1, n);
                assert!(w.wilson_lo > 0.0 && w.wilson_hi < 1.0, "1 of {n}");
            }
        }
    }

    #[test]
    fn sample_count_for_a_width() {
        // p = 1/2, +-0.01: 1.96^2 * 0.25 / 1e-4 = 9604.
        assert_eq!(samples_for_half_width(0.5, 0.01), 9604);
        assert_eq!(samples_for_half_width(0.0, 0.01), 1);
    }

    #[test]
    fn percentiles_by_nearest_rank() {
        let v: Vec<f64> = (1..=10).map(f64::from).collect();
        assert_eq!(percentile_sorted(&v, 50.0), 5.0);
        assert_eq!(percentile_sorted(&v, 95.0), 10.0);
        assert_eq!(percentile_sorted(&v, 5.0), 1.0);
        assert_eq!(percentile_sorted(&v, 0.0), 1.0);
    }
}
