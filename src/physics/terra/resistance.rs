//! Motion resistance (MODEL.md section 5): compaction (eq. 12), flexing (eq. 13, radian form)
//! and, optionally, Bekker's bulldozing.

use crate::physics::model::Soil;

/// Soil compaction resistance R_c, eq. 12 (N).
pub fn compaction_n(soil: &Soil, width_m: f64, divisor_m: f64, sinkage_m: f64) -> f64 {
    let n = soil.n;
    width_m * soil.modulus(divisor_m) * sinkage_m.powf(n + 1.0) / (n + 1.0)
}

/// Tire flexing resistance R_f, eq. 13 written with the contact angle in radians:
/// `b D^2 p_gr eps (2 alpha - sin 2 alpha) / (16 alpha (D - 2 delta))` (N).
pub(crate) fn flexing_n(
    width_m: f64,
    diameter_m: f64,
    ground_pressure_pa: f64,
    deflection_m: f64,
    section_height_m: f64,
    k_e: f64,
) -> f64 {
    if deflection_m <= 0.0 {
        return 0.0;
    }
    let d = diameter_m;
    if deflection_m < SMALL_DEFLECTION_RATIO * d {
        return width_m
            * d
            * d
            * ground_pressure_pa
            * flexing_factors_small(deflection_m, d, section_height_m, k_e)
            / (d - 2.0 * deflection_m);
    }
    let eps = 1.0 - (-k_e * deflection_m / section_height_m).exp();
    let alpha = ((d - 2.0 * deflection_m) / d).acos();
    width_m * d * d * ground_pressure_pa * eps * (2.0 * alpha - (2.0 * alpha).sin())
        / (16.0 * alpha * (d - 2.0 * deflection_m))
}

/// Below this deflection-to-diameter ratio eq. 13 is evaluated in its series form: there the
/// contact angle is below 5e-3 rad, `acos` of a number next to 1 has lost most of its digits,
/// `2 alpha - sin 2 alpha` cancels, and at a vanishing deflection the quotient reads 0/0. The
/// two forms agree to about 1e-11 at the switch (see the tests).
pub(crate) const SMALL_DEFLECTION_RATIO: f64 = 6e-6;

/// `eps (2 alpha - sin 2 alpha) / (16 alpha)` of eq. 13 for a small deflection, without
/// cancellation: `alpha = 2 asin(sqrt(delta / D))` (the same angle as
/// `acos((D - 2 delta) / D)`), `x - sin x = x^3/6 (1 - x^2/20 + x^4/840 - ...)` with
/// `x = 2 alpha` (truncation error below 1e-16 relative for x < 1e-2), and
/// `eps = -expm1(-k_e delta / h)`. Tends to 0 like `k_e delta^2 / (3 h D)` as delta -> 0.
fn flexing_factors_small(
    deflection_m: f64,
    diameter_m: f64,
    section_height_m: f64,
    k_e: f64,
) -> f64 {
    let eps = -(-k_e * deflection_m / section_height_m).exp_m1();
    let alpha = 2.0 * (deflection_m / diameter_m).sqrt().asin();
    let x2 = 4.0 * alpha * alpha;
    eps * x2 / 48.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0))
}

/// Bekker's bulldozing resistance (N), in the simplified form Wong gives:
/// `R_b = b (0.667 c z0 K_pc + 0.5 z0^2 gamma K_pgamma)`, with
/// `K_pc = (N_c - tan phi) cos^2 phi`, `K_pgamma = (2 N_gamma / tan phi + 1) cos^2 phi` and
/// the bearing-capacity factors of Prandtl/Reissner (N_q, N_c) and Vesic (N_gamma).
pub(crate) fn bulldozing_n(soil: &Soil, width_m: f64, sinkage_m: f64) -> f64 {
    let phi = soil.friction_angle_rad;
    let (kpc, kpg) = bulldozing_coefficients(phi);
    width_m
        * (0.667 * soil.cohesion_pa * sinkage_m * kpc
            + 0.5 * sinkage_m * sinkage_m * soil.unit_weight_n_per_m3 * kpg)
}

fn bulldozing_coefficients(phi: f64) -> (f64, f64) {
    use std::f64::consts::{FRAC_PI_4, PI};
    let c2 = phi.cos().powi(2);
    if phi < 1e-6 {
        // Limits as phi -> 0: N_c -> 2 + pi, 2 N_gamma / tan(phi) -> 4 (N_q + 1) = 8.
        return ((2.0 + PI) * c2, 9.0 * c2);
    }
    let t = phi.tan();
    let nq = (PI * t).exp() * (FRAC_PI_4 + phi / 2.0).tan().powi(2);
    let nc = (nq - 1.0) / t;
    let two_ng_over_tan = 4.0 * (nq + 1.0);
    ((nc - t) * c2, (two_ng_over_tan + 1.0) * c2)
}

#[cfg(test)]
mod tests {
    use super::super::testdata::*;
    use super::*;

    /// MODEL.md section 7: the printed states give back the printed R_x within 0.5%.
    #[test]
    fn published_rows_give_back_their_resistance() {
        let s = medium_soil();
        // (W kN, l, b, delta, z0, R_x kN)
        let rows = [
            (11.0, 0.3212, 0.0815, 0.0331, 0.0802, 1.4197),
            (23.0, 0.2728, 0.2019, 0.0236, 0.0823, 3.117),
        ];
        for (w_kn, l, b, delta, z0, rx_kn) in rows {
            let divisor = super::super::kc_divisor(b, l);
            let p = s.modulus(divisor) * f64::powf(z0, s.n); // eq. 7 inverted
            let rc = compaction_n(&s, b, divisor, z0);
            let rf = flexing_n(b, 0.8128, p, delta, 0.1575, 7.0);
            let rx = (rc + rf) / 1e3;
            assert!(
                (rx - rx_kn).abs() <= 0.005 * rx_kn,
                "W {w_kn}: R_x {rx:.4} kN vs printed {rx_kn}"
            );
        }
    }

    #[test]
    fn degree_form_of_eq13_equals_radian_form() {
        let (b, d, p, delta, h, ke) = (0.1, 0.8128, 300e3, 0.03, 0.1575, 7.0);
        let eps = 1.0 - f64::exp(-ke * delta / h);
        let alpha_deg = ((d - 2.0 * delta) / d).acos().to_degrees();
        let deg_form = 3.581
            * b
            * d
            * d
            * p
            * eps
            * (0.0349 * alpha_deg - (2.0 * alpha_deg).to_radians().sin())
            / (alpha_deg * (d - 2.0 * delta));
        let rad = flexing_n(b, d, p, delta, h, ke);
        // 3.581 and 0.0349 are rounded constants: agreement to their precision.
        assert!((deg_form - rad).abs() < 2e-3 * rad, "{deg_form} vs {rad}");
    }

    /// Eq. 13 as MODEL.md writes it (radians), for comparison with the series branch.
    fn eq13_direct(b: f64, d: f64, p: f64, delta: f64, h: f64, ke: f64) -> f64 {
        let eps = 1.0 - f64::exp(-ke * delta / h);
        let alpha = ((d - 2.0 * delta) / d).acos();
        b * d * d * p * eps * (2.0 * alpha - (2.0 * alpha).sin())
            / (16.0 * alpha * (d - 2.0 * delta))
    }

    #[test]
    fn eq13_series_and_direct_forms_meet_at_the_switch() {
        let (b, d, p, h, ke) = (0.08, 0.8128, 250e3, 0.1575, 7.0);
        let at = SMALL_DEFLECTION_RATIO * d;
        // Just below the switch (series) against the direct form there, and just above.
        for delta in [at * (1.0 - 1e-9), at, at * (1.0 + 1e-9)] {
            let direct = eq13_direct(b, d, p, delta, h, ke);
            let used = flexing_n(b, d, p, delta, h, ke);
            assert!(
                (used - direct).abs() < 1e-9 * direct,
                "{delta:e}: {used:e} vs {direct:e}"
            );
        }
        // Far above it the direct form is used unchanged (ordinary results stay bit-identical).
        let delta = 0.03;
        assert_eq!(
            flexing_n(b, d, p, delta, h, ke),
            eq13_direct(b, d, p, delta, h, ke)
        );
    }

    #[test]
    fn eq13_tends_to_its_leading_term_as_the_deflection_vanishes() {
        // alpha^2 = 4 delta / D + ..., (2a - sin 2a)/(16 a) = alpha^2/12 + ..., eps = k_e delta/h + ...:
        // R_f -> b p k_e delta^2 / (3 h), finite and continuous down to delta = 0.
        let (b, d, p, h, ke) = (0.08, 0.8128, 250e3, 0.1575, 7.0);
        assert_eq!(flexing_n(b, d, p, 0.0, h, ke), 0.0);
        let mut prev_rel = f64::INFINITY;
        for delta in [1e-6, 1e-9, 1e-12, 1e-15, 1e-18, 1e-24, 1e-100] {
            let rf = flexing_n(b, d, p, delta, h, ke);
            let lead = b * p * ke * delta * delta / (3.0 * h);
            assert!(rf.is_finite() && rf > 0.0, "{delta:e}: {rf}");
            let rel = (rf / lead - 1.0).abs();
            // The next terms are O(delta): the relative gap shrinks with delta, to rounding.
            assert!(
                rel < 1e-4 && (rel <= prev_rel || rel < 1e-14),
                "{delta:e}: {rel:e}"
            );
            prev_rel = rel;
        }
        // The direct form reads 0/0 here: this is what the series form is for.
        assert!(eq13_direct(b, d, p, 1e-18, h, ke).is_nan());
    }

    #[test]
    fn bulldozing_grows_with_sinkage_and_vanishes_at_zero() {
        let s = medium_soil();
        assert_eq!(bulldozing_n(&s, 0.2, 0.0), 0.0);
        let a = bulldozing_n(&s, 0.2, 0.05);
        let b = bulldozing_n(&s, 0.2, 0.10);
        assert!(a > 0.0 && b > 2.0 * a);
    }
}
