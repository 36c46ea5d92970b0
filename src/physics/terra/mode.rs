//! Tire operating mode (MODEL.md eq. 1): rigid when inflation plus carcass pressure exceeds the
//! critical ground pressure, elastic otherwise.

use super::{rigid, TerraError};
use crate::physics::model::{Soil, Tire, TireMode};

/// Critical ground pressure p_gcr (Pa), eq. 1.
///
/// Eq. 1 is the Bekker pressure at the bottom of a rigid wheel at its eq. 8 sinkage,
/// `(kc/b + kphi) z0^n`; it is computed in that form so that the kc divisor rule (contact length
/// where it is shorter than the width) applies to both in one place.
pub fn critical_pressure_pa(tire: &Tire, soil: &Soil, load_n: f64) -> Result<f64, TerraError> {
    if load_n <= 0.0 {
        return Ok(0.0);
    }
    let c = rigid::solve(tire, soil, load_n)?;
    if !(c.sinkage_m >= f64::MIN_POSITIVE && c.length_m >= f64::MIN_POSITIVE) {
        // Below what f64 resolves: the zero-load value (see `terra::resolved`).
        return Ok(0.0);
    }
    let divisor = super::kc_divisor(c.width_m, c.length_m);
    Ok(soil.modulus(divisor) * c.sinkage_m.powf(soil.n))
}

/// The mode eq. 1 predicts.
pub fn predict(tire: &Tire, critical_pressure_pa: f64) -> TireMode {
    if tire.inflation_pressure_pa + tire.carcass_pressure_pa > critical_pressure_pa {
        TireMode::Rigid
    } else {
        TireMode::Elastic
    }
}

#[cfg(test)]
mod tests {
    use super::super::testdata::*;
    use super::*;

    #[test]
    fn eq1_closed_form_on_hand_values() {
        // Front tire, 11 kN, medium soil, divisor b (the rigid patch is longer than 0.2261 m).
        let t = tire(true);
        let s = medium_soil();
        let (w, b, d, n) = (11e3, 0.2261, 0.8128f64, 0.8);
        let k = s.kc / b + s.kphi;
        let expect = k.powf(1.0 / (2.0 * n + 1.0))
            * (3.0 * w / ((3.0 - n) * b * d.sqrt())).powf(2.0 * n / (2.0 * n + 1.0));
        let got = critical_pressure_pa(&t, &s, w).unwrap();
        assert!((got - expect).abs() < 1e-9 * expect, "{got} vs {expect}");
        // MODEL.md: with b = section width eq. 1 predicts rigid for the reference tire.
        assert_eq!(predict(&t, got), TireMode::Rigid);
        assert!(got < 524e3, "p_gcr {got}");
    }

    #[test]
    fn soft_tire_on_stiff_soil_is_elastic() {
        let mut t = tire(true);
        t.inflation_pressure_pa = 50e3;
        let s = medium_soil();
        let p = critical_pressure_pa(&t, &s, 11e3).unwrap();
        assert_eq!(predict(&t, p), TireMode::Elastic, "p_gcr {p}");
    }
}
