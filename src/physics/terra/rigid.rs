//! Rigid-wheel mode (MODEL.md eq. 8): the tire stays round, sinks by z0, does not deflect.
//!
//! With the kc divisor rule the load-sinkage relation is
//! `W(z) = b (3-n)/3 (kc/d(z) + kphi) sqrt(D) z^(n+1/2)`, `d(z) = min(b, sqrt(D z))`, which
//! increases strictly with z; eq. 8 is its closed-form inverse when `d = b`. Where the patch is
//! shorter than the width the same relation is inverted by a bracketed root find.

use super::{kc_divisor, Contact, TerraError};
use crate::physics::model::{Soil, Tire};
use crate::physics::roots::brent;

/// Load carried at sinkage `z` (N).
pub(crate) fn load_at_sinkage_n(tire: &Tire, soil: &Soil, z_m: f64) -> f64 {
    if z_m <= 0.0 {
        // The kc/d(z) term would read inf * 0 here; the load at zero sinkage is zero.
        return 0.0;
    }
    let b = tire.section_width_m();
    let d = tire.diameter_m;
    let n = soil.n;
    let divisor = kc_divisor(b, (d * z_m).sqrt());
    b * (3.0 - n) / 3.0 * soil.modulus(divisor) * d.sqrt() * z_m.powf(n + 0.5)
}

/// Eq. 8 with divisor b.
pub(crate) fn sinkage_eq8_m(tire: &Tire, soil: &Soil, load_n: f64) -> f64 {
    let b = tire.section_width_m();
    let d = tire.diameter_m;
    let n = soil.n;
    (3.0 * load_n / (b * (3.0 - n) * soil.modulus(b) * d.sqrt())).powf(2.0 / (2.0 * n + 1.0))
}

/// Solves the rigid-wheel contact (MODEL.md eq. 7 and 8) of `tire` on `soil` at `load_n` N.
pub fn solve(tire: &Tire, soil: &Soil, load_n: f64) -> Result<Contact, TerraError> {
    let b = tire.section_width_m();
    let d = tire.diameter_m;
    let z_b = sinkage_eq8_m(tire, soil, load_n);
    if !(z_b >= f64::MIN_POSITIVE) {
        // The load is so small that eq. 8's sinkage underflows: no resolvable patch (the caller
        // takes it as no load; see `terra::resolved`).
        return Ok(Contact {
            deflection_m: 0.0,
            width_m: b,
            length_m: 0.0,
            ground_pressure_pa: 0.0,
            sinkage_m: 0.0,
        });
    }
    let sinkage_m = if (d * z_b).sqrt() >= b {
        z_b
    } else {
        // The shorter patch raises the modulus, so the true sinkage lies in (0, z_b]; solve on
        // u = z / z_b so the tolerances are relative.
        let f = |u: f64| load_at_sinkage_n(tire, soil, u * z_b) / load_n - 1.0;
        // At a vanishing load on a soil with a small n the sinkage is orders of magnitude
        // below z_b (W ~ z^n with kc/l dominating): bracket the decade that holds it.
        let top = super::elastic::decade_of_root(&f);
        let u = brent(f, 0.0, top, 1e-15 * top, 1e-13, 200).map_err(|_| TerraError::NoRoot {
            tire: tire.name.clone(),
            load_n,
        })?;
        u * z_b
    };
    let length_m = (d * sinkage_m).sqrt();
    Ok(Contact {
        deflection_m: 0.0,
        width_m: b,
        length_m,
        ground_pressure_pa: load_n / (b * length_m),
        sinkage_m,
    })
}

#[cfg(test)]
mod tests {
    use super::super::testdata::*;
    use super::*;

    #[test]
    fn eq8_sinkage_carries_the_load() {
        let t = tire(true);
        let s = medium_soil();
        for w in [2e3, 11e3, 30e3] {
            let c = solve(&t, &s, w).unwrap();
            let back = load_at_sinkage_n(&t, &s, c.sinkage_m);
            assert!((back - w).abs() < 1e-9 * w, "{w}: {back}");
            assert_eq!(c.deflection_m, 0.0);
        }
    }

    #[test]
    fn short_patch_uses_length_as_divisor() {
        // The wide rear pair at a light load: sqrt(D z0) < b, so the divisor is the length.
        let t = tire(false);
        let s = medium_soil();
        let c = solve(&t, &s, 5e3).unwrap();
        assert!(c.length_m < c.width_m);
        let z_b = sinkage_eq8_m(&t, &s, 5e3);
        assert!(c.sinkage_m < z_b, "a stiffer modulus sinks less");
        let back = load_at_sinkage_n(&t, &s, c.sinkage_m);
        assert!((back - 5e3).abs() < 1e-9 * 5e3);
    }
}
