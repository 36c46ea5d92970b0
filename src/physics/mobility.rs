//! Mobility margins (MODEL.md section 6): what the soil can carry in shear against what the
//! truck asks of it.
//!
//! A contact patch of area A under load W carries at most `A c + W tan(phi)` (Mohr-Coulomb).
//! - Longitudinal: the driven wheels' capacity over the total motion resistance plus the grade
//!   force. Travel is taken uphill (the worst case), so the grade adds |in-plane x component|.
//! - Lateral: all wheels' capacity over the in-plane side force.
//!
//! A margin above 1 holds; below 1 the truck slips (or skids). `None` means there is no demand
//! (no resistance and no grade, or no side force), so the margin is unbounded.

use super::model::Soil;

/// A soil's Mohr-Coulomb shear strength, with `tan(phi)` taken once (the sweep evaluates it
/// for every pose and wheel).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ShearStrength {
    pub cohesion_pa: f64,
    pub tan_friction: f64,
}

impl ShearStrength {
    pub fn of(soil: &Soil) -> ShearStrength {
        ShearStrength {
            cohesion_pa: soil.cohesion_pa,
            tan_friction: soil.friction_angle_rad.tan(),
        }
    }

    /// Shear capacity of one contact patch (N): `A c + W tan(phi)`.
    #[inline(always)]
    pub(crate) fn capacity_n(self, contact_area_m2: f64, load_n: f64) -> f64 {
        contact_area_m2 * self.cohesion_pa + load_n * self.tan_friction
    }
}

/// Shear capacity of one contact patch (N).
#[cfg(test)]
fn shear_capacity_n(soil: &Soil, contact_area_m2: f64, load_n: f64) -> f64 {
    ShearStrength::of(soil).capacity_n(contact_area_m2, load_n)
}

/// Capacity over demand, `None` when there is no demand, or a demand so small against the
/// capacity that their ratio is beyond f64's range (unbounded either way).
pub fn margin(capacity_n: f64, demand_n: f64) -> Option<f64> {
    let m = margin_or_nan(capacity_n, demand_n);
    (!m.is_nan()).then_some(m)
}

/// [`margin`] as a plain number, NaN for `None` (branch-free, for the sweep's loops).
#[inline(always)]
pub(crate) fn margin_or_nan(capacity_n: f64, demand_n: f64) -> f64 {
    let m = capacity_n / demand_n;
    if demand_n > 0.0 && m.is_finite() {
        m
    } else {
        f64::NAN
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::terra::testdata::medium_soil;

    #[test]
    fn mohr_coulomb_capacity() {
        let s = medium_soil();
        let c = shear_capacity_n(&s, 0.05, 10e3);
        let expect = 0.05 * 8.62e3 + 10e3 * 22.5f64.to_radians().tan();
        assert!((c - expect).abs() < 1e-9);
        assert_eq!(margin(c, 0.0), None);
        assert!((margin(c, c / 2.0).unwrap() - 2.0).abs() < 1e-12);
        // A demand of 5e-324 N against kilonewtons of capacity: unbounded, not infinity.
        assert_eq!(margin(c, 5e-324), None);
    }
}
