//! Numbers as text, the crate's one formatter: every message, subtitle and count prints its
//! numbers through here, so that no text carries a 300-digit expansion or `inf`, and two
//! places never print the same number two ways.
//!
//! - `sig_text`: rounded to a number of significant digits, in exponent form outside a
//!   range; [`Sig`] (6 digits, for physics messages) and `Precise` (9 digits, for ranges a
//!   user typed) are its two settings.
//! - `shortest_text`: the shortest text that reads back to the same `f64` (nothing is
//!   rounded), in exponent form outside a range (`Shortest`: scenario messages).
//! - [`Fixed`]: a fixed number of decimals for ordinary sizes; `trim_decimals`: at most so
//!   many decimals, without trailing zeros (subtitles, axis notes).
//! - [`Count`]: a count (of poses, of frames) that may be too large for any integer.

use std::fmt;

/// Below this magnitude every form switches to exponent notation (`3.1e-12`).
const EXP_BELOW: f64 = 1e-4;

/// `x` rounded to `digits` significant digits (at least 1), printed without trailing zeros;
/// in exponent form when its magnitude is below 1e-4 or at least `exp_at` (`1.5e300`, not 301
/// digits). Zero and non-finite values print as Rust prints them (`0`, `-0`, `NaN`, `inf`).
pub(crate) fn sig_text(x: f64, digits: usize, exp_at: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let decimals = digits.max(1) - 1;
    let exp = format!("{x:.decimals$e}");
    let a = x.abs();
    if (EXP_BELOW..exp_at).contains(&a) {
        // The rounded decimal read back, then printed shortest: `0.30000000000000004` -> `0.3`.
        let rounded: f64 = exp.parse().unwrap_or(x);
        format!("{rounded}")
    } else {
        // `1.50000e300` -> `1.5e300`
        let (mantissa, e) = exp.split_once('e').unwrap_or((&exp, "0"));
        let mantissa = if mantissa.contains('.') {
            mantissa.trim_end_matches('0').trim_end_matches('.')
        } else {
            mantissa
        };
        format!("{mantissa}e{e}")
    }
}

/// `x` in the shortest text that reads back to the same `f64` (nothing rounded); in exponent
/// form when its magnitude is below 1e-4 or at least `exp_at`. Zero and non-finite values
/// print as Rust prints them.
pub(crate) fn shortest_text(x: f64, exp_at: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (EXP_BELOW..exp_at).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Displays an `f64` with up to 6 significant digits, in exponent form outside 1e-4..1e6
/// (`1e300` prints `1e300`, not 301 digits; `0.30000000000000004` prints `0.3`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sig(pub f64);

impl fmt::Display for Sig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&sig_text(self.0, 6, 1e6))
    }
}

/// Displays an `f64` with up to 9 significant digits, in exponent form outside 1e-4..1e9
/// (`10000000`, not `10000000.000000002`): the numbers of a range a user typed, echoed back.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Precise(pub f64);

impl fmt::Display for Precise {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&sig_text(self.0, 9, 1e9))
    }
}

/// Displays an `f64` in its shortest round-trip text, in exponent form outside 1e-4..1e7: a
/// value as the user wrote it, for messages about an input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Shortest(pub f64);

impl fmt::Display for Shortest {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&shortest_text(self.0, 1e7))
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

/// `x` with at most `decimals` decimals and no trailing zeros (`-0` prints `0`), as [`Fixed`]
/// beyond 1e9 in magnitude.
pub(crate) fn trim_decimals(x: f64, decimals: usize) -> String {
    let s = Fixed(x, decimals).to_string();
    let s = if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// A count (of poses, frames) that may be too large for any integer: printed exactly below
/// 9e15 (where every whole `f64` is exact), in scientific notation above, and as "more than
/// 1.8e308" past `f64`'s range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Count(pub f64);

impl fmt::Display for Count {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_infinite() {
            // A count past f64's range (a step of 1e-300 over a joint range).
            write!(f, "more than {:.1e}", f64::MAX)
        } else if self.0 < 9.0e15 {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:.3e}", self.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_decimals_for_ordinary_sizes_only() {
        assert_eq!(Fixed(0.12345, 3).to_string(), "0.123");
        assert_eq!(Fixed(-2.0, 1).to_string(), "-2.0");
        assert_eq!(Fixed(1.444e299, 3).to_string(), "1.444e299");
        assert_eq!(Fixed(f64::NAN, 3).to_string(), "NaN");
    }

    #[test]
    fn sig_has_a_sane_precision_in_both_forms() {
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

    #[test]
    fn precise_keeps_nine_digits_and_shortest_keeps_all() {
        assert_eq!(Precise(10000000.000000002).to_string(), "10000000");
        assert_eq!(Precise(-15.0).to_string(), "-15");
        assert_eq!(Precise(0.039).to_string(), "0.039");
        assert_eq!(Precise(1e300).to_string(), "1e300");
        assert_eq!(Precise(1.0001e296).to_string(), "1.0001e296");
        assert_eq!(Precise(0.0).to_string(), "0");
        assert_eq!(Shortest(0.1 + 0.2).to_string(), "0.30000000000000004");
        assert_eq!(Shortest(2.5e7).to_string(), "2.5e7");
        assert_eq!(Shortest(9999999.0).to_string(), "9999999");
        assert_eq!(Shortest(1e-5).to_string(), "1e-5");
        assert_eq!(Shortest(f64::INFINITY).to_string(), "inf");
    }

    #[test]
    fn trimmed_decimals_drop_zeros_and_the_minus_of_zero() {
        assert_eq!(trim_decimals(3.68300, 3), "3.683");
        assert_eq!(trim_decimals(15.0, 2), "15");
        assert_eq!(trim_decimals(-0.0001, 2), "0");
        assert_eq!(trim_decimals(0.125, 4), "0.125");
        assert_eq!(trim_decimals(1e300, 3), "1e300");
    }

    #[test]
    fn counts_print_whole_then_in_exponent_form_and_never_as_inf() {
        assert_eq!(Count(424320.0).to_string(), "424320");
        assert_eq!(Count(4.377e31).to_string(), "4.377e31");
        assert_eq!(Count(f64::INFINITY).to_string(), "more than 1.8e308");
    }
}
