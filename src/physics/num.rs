//! Numbers in messages: a sane precision, never a 300-digit expansion.

use std::fmt;

/// Displays an `f64` with up to 6 significant digits, in exponent form outside 1e-4..1e6
/// (`1e300` prints `1e300`, not 301 digits; `0.30000000000000004` prints `0.3`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sig(pub f64);

impl fmt::Display for Sig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if !x.is_finite() || x == 0.0 {
            return write!(f, "{x}");
        }
        let a = x.abs();
        if (1e-4..1e6).contains(&a) {
            // Round to 6 significant digits, then let Display drop the trailing zeros.
            let digits = (5 - a.log10().floor() as i32).max(0) as usize;
            let rounded: f64 = format!("{x:.digits$}").parse().unwrap_or(x);
            write!(f, "{rounded}")
        } else {
            let s = format!("{x:.5e}");
            // `1.50000e300` -> `1.5e300`
            let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
            let mantissa = if mantissa.contains('.') {
                mantissa.trim_end_matches('0').trim_end_matches('.')
            } else {
                mantissa
            };
            write!(f, "{mantissa}e{exp}")
        }
    }
}

/// Displays an `f64` with a fixed number of decimals (`Fixed(x, 3)` is `{x:.3}`) while it is
/// of ordinary size, and as [`Sig`] beyond 1e9 in magnitude, where fixed decimals would spell
/// out hundreds of digits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fixed(pub f64, pub usize);

impl fmt::Display for Fixed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Fixed(x, decimals) = *self;
        if x.abs() < 1e9 {
            write!(f, "{x:.decimals$}")
        } else {
            Sig(x).fmt(f)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Fixed, Sig};

    #[test]
    fn fixed_decimals_for_ordinary_sizes_only() {
        assert_eq!(Fixed(0.12345, 3).to_string(), "0.123");
        assert_eq!(Fixed(-2.0, 1).to_string(), "-2.0");
        assert_eq!(Fixed(1.444e299, 3).to_string(), "1.444e299");
        assert_eq!(Fixed(f64::NAN, 3).to_string(), "NaN");
    }

    #[test]
    fn sane_precision_in_both_forms() {
        let cases = [
            (1e300, "1e300"),
            (-1.5e300, "-1.5e300"),
            (0.1 + 0.2, "0.3"),
            (1.9, "1.9"),
            (49.84028058607223, "49.8403"),
            (123456.7, "123457"),
            (3.1e-12, "3.1e-12"),
            (1e20, "1e20"),
            (0.0, "0"),
            (-15.0, "-15"),
            (f64::NAN, "NaN"),
        ];
        for (x, want) in cases {
            assert_eq!(Sig(x).to_string(), want, "{x:e}");
        }
        assert!(Sig(f64::MAX).to_string().len() < 16);
    }
}
