//! The counter-based generator: every random number is a pure function of
//! `(seed, sample, stream)`, so sample j is the same whichever thread, shard or machine draws it.
//!
//! SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators", 2014;
//! Vigna's reference `splitmix64.c`) is already counter-based: its k-th output from state `s`
//! is `mix(s + (k + 1) GAMMA)`. A sample's key is the seed's j-th output, and its k-th number
//! the key's k-th output. No crate is used: `rand`'s counter generators (`rand_philox`) are
//! not in this build's dependencies, and the few lines below are checked against the published
//! test vector.

/// SplitMix64's increment (the golden ratio in 64 bits).
pub(crate) const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's output function.
#[inline]
pub(crate) fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The k-th output (from 0) of SplitMix64 started at state `state`.
#[inline]
pub(crate) fn splitmix_at(state: u64, k: u64) -> u64 {
    mix(state.wrapping_add(k.wrapping_add(1).wrapping_mul(GAMMA)))
}

/// Random bits number `k` of sample `j` under `seed`.
#[inline]
pub(crate) fn bits(seed: u64, sample: u64, k: u64) -> u64 {
    splitmix_at(splitmix_at(seed, sample), k)
}

/// A uniform number in the open interval (0, 1): the top 52 bits, centred in their cell, so
/// neither 0 nor 1 occurs (the inverse normal CDF of either is infinite). 52, not 53: the
/// centre of the last of 2^53 cells, 1 - 2^-54, rounds to 1.
#[inline]
pub(crate) fn uniform_open(seed: u64, sample: u64, k: u64) -> f64 {
    from_bits52(bits(seed, sample, k) >> 12)
}

#[inline]
fn from_bits52(b: u64) -> f64 {
    (b as f64 + 0.5) * (1.0 / (1u64 << 52) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_the_published_vector() {
        // Vigna's splitmix64.c from state 1234567 (also Rosetta Code's "Splitmix64" task).
        let want = [
            6457827717110365317u64,
            3203168211198807973,
            9817491932198370423,
            4593380528125082431,
            16408922859458223821,
        ];
        for (k, w) in want.iter().enumerate() {
            assert_eq!(splitmix_at(1234567, k as u64), *w);
        }
    }

    #[test]
    fn uniforms_are_open_and_depend_on_every_input() {
        let u = uniform_open(7, 3, 2);
        assert!(u > 0.0 && u < 1.0);
        assert_eq!(u, uniform_open(7, 3, 2));
        assert_ne!(u, uniform_open(8, 3, 2));
        assert_ne!(u, uniform_open(7, 4, 2));
        assert_ne!(u, uniform_open(7, 3, 1));
        // The extremes of the 53-bit grid stay inside (0, 1).
        let (lo, hi) = (from_bits52(0), from_bits52((1 << 52) - 1));
        assert!(lo > 0.0 && hi < 1.0, "{lo} {hi}");
        // Mean of many draws near 1/2 (a failing generator would miss by far more).
        let m: f64 = (0..20_000).map(|j| uniform_open(1, j, 0)).sum::<f64>() / 20_000.0;
        assert!((m - 0.5).abs() < 0.01, "{m}");
    }
}
