//! The wheel force elements of the time-domain dynamics (shared/MODEL.md 11.2), pure and
//! engine-free: what the ground does to one wheel, given how deep the wheel's unloaded contact
//! point is below the soil surface (the penetration `h`, along the ground normal), how fast
//! that changes, and how fast the contact point moves in the ground plane.
//!
//! - [`LoadingCurve`]: the static load-penetration curve of sections 2-4, tabulated once per
//!   (tire, suspension, soil): `h(W) = W / k + z0(W)`, `k` the series spring of tire and
//!   suspension ([`crate::physics::Machine::support_stiffness_n_per_m`]) and `z0` the tire's
//!   sinkage at load `W` ([`crate::physics::terra::solve_tire`]); inverted to `W(h)` by a
//!   monotone cubic (Fritsch-Carlson, as SciPy's PCHIP). The rolling resistance `R_x(W)` and
//!   the patch area `A(W)` of the same solves are tabulated with it.
//! - [`step`]: the normal force. Plastic soil: on the loading curve while `h` exceeds the
//!   deepest penetration so far ([`SoilMemory`], explicit state advanced by `step`); below it,
//!   unloading and reloading on a stiffer elastic line (Wong's `k_u = k0 + A_u z_max`, in series
//!   with `k`). A damper `c h'` acts while in contact. The ground never pulls.
//! - [`plane_force`]: rolling resistance against the rolling direction and a regularised
//!   Coulomb friction limited by the Mohr-Coulomb capacity `A c + N tan(phi)` (section 6).
//! - [`damping_n_s_per_m`]: the damper from a ratio of critical damping.
//!
//! SI units throughout; docs/dynamics.md ("Time domain: the wheel force elements") has the
//! formulas and the assumptions.

use crate::physics::mobility::ShearStrength;
use crate::physics::model::{ModelOptions, Soil, Tire};
use crate::physics::num::Sig;
use crate::physics::roots;
use crate::physics::terra::{self, TerraError};

/// Intervals of the load table. The loads are graded towards zero (see
/// [`TABLE_GRADING_EXPONENT`]), where the sinkage grows fastest with the load.
pub const TABLE_INTERVALS: usize = 256;

/// Node `i` of the table carries `W_max (i / TABLE_INTERVALS)^3`: the sinkage goes like a
/// power of the load below 1 near zero load (`z0 ~ W^(2/(2n+1))` in rigid mode), so equal
/// steps in load would spend the table where the curve is nearly straight.
pub const TABLE_GRADING_EXPONENT: f64 = 3.0;

/// The default top of the table as a multiple of the whole truck's weight (assumption: one
/// wheel carrying twice the whole truck is an impact far beyond anything the model is for).
/// Beyond the table the curve goes on straight with its last slope, and [`NormalForce`] says
/// so ([`NormalForce::beyond_table`]).
pub const MAX_LOAD_WEIGHT_FACTOR: f64 = 2.0;

/// Default ratio of critical damping of the wheel damper (assumption, MODEL.md 11.2: "about
/// 0.3 of critical"; a typical passenger-car and truck suspension range is 0.2 to 0.4).
pub const DEFAULT_DAMPING_RATIO: f64 = 0.3;

/// Default regularisation speed of the friction and of the rolling resistance, m/s
/// (assumption). Below it the Coulomb force grows like `tanh(v / v_s)`; a force `F` below the
/// capacity `F_max` holds the wheel at a creep speed `v_s atanh(F / F_max)` (5.5 mm/s at half
/// the capacity): small enough for seconds of simulation, and at a 1 ms step the viscous
/// slope `F_max / v_s` of a wheel stays within explicit stability for a corner mass of a few
/// hundred kg and up.
pub const DEFAULT_SLIP_SPEED_M_PER_S: f64 = 0.01;

/// Wong's unloading stiffness `k_u = k0 + A_u z_max` of the soil, per unit patch area (the
/// form from J. Y. Wong, *Theory of Ground Vehicles*, 3rd ed., Wiley 2001, section 2.4, the
/// soil's response to repetitive loading: unloading and reloading follow a line of slope
/// `k_u`, in pressure over sinkage, from the deepest sinkage `z_max` reached).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoilUnloading {
    /// `k0`, Pa/m (N/m^3), 0 or more.
    pub k0_pa_per_m: f64,
    /// `A_u`, Pa/m^2 (N/m^4), 0 or more.
    pub a_u_pa_per_m2: f64,
}

impl SoilUnloading {
    /// The defaults, both assumptions (no measured values for the presets' soils): `k0 = 0`
    /// and `A_u = 5e8 N/m^4`, of the order of the values Wong tabulates for mineral soils (not
    /// checked against his table here). Under the reference front tire at its static load on
    /// medium mineral soil (11.7 kN, 7.4 cm sinkage, 0.028 m^2 patch) that gives
    /// `k_u A = 1.05e6 N/m`, 1.75 times the soil curve's own tangent there (5.96e5 N/m).
    pub const DEFAULT: SoilUnloading = SoilUnloading {
        k0_pa_per_m: 0.0,
        a_u_pa_per_m2: 5e8,
    };

    /// `k_u = k0 + A_u z_max`, Pa/m.
    pub fn stiffness_pa_per_m(self, deepest_sinkage_m: f64) -> f64 {
        self.k0_pa_per_m + self.a_u_pa_per_m2 * deepest_sinkage_m
    }
}

impl Default for SoilUnloading {
    fn default() -> Self {
        SoilUnloading::DEFAULT
    }
}

/// Why a wheel force element could not be built. Each names the tire (and the soil where it
/// matters) and says what range is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WheelForceError {
    /// The series spring is not a positive finite number.
    #[error("tire `{tire}`: the support stiffness {} N/m must be positive and finite", Sig(*stiffness_n_per_m))]
    BadStiffness {
        /// The tire's name.
        tire: String,
        /// The stiffness given, N/m.
        stiffness_n_per_m: f64,
    },
    /// The table's top load is not a positive finite number.
    #[error("tire `{tire}`: the loading curve's top load {} N must be positive and finite", Sig(*max_load_n))]
    BadMaxLoad {
        /// The tire's name.
        tire: String,
        /// The load given, N.
        max_load_n: f64,
    },
    /// Wong's unloading parameters are negative or not finite.
    #[error("soil `{soil}`: the unloading stiffness k_u = k0 + A_u z_max needs k0 >= 0 and A_u >= 0, finite (k0 = {} Pa/m, A_u = {} Pa/m^2)", Sig(*k0_pa_per_m), Sig(*a_u_pa_per_m2))]
    BadUnloading {
        /// The soil's name.
        soil: String,
        /// `k0` given, Pa/m.
        k0_pa_per_m: f64,
        /// `A_u` given, Pa/m^2.
        a_u_pa_per_m2: f64,
    },
    /// The tire-soil model does not solve at a load of the table.
    #[error("tire `{tire}` on soil `{soil}`: the loading curve cannot be tabulated up to {} N: {source}; lower the table's top load or change the tire or soil", Sig(*max_load_n))]
    Tire {
        /// The tire's name.
        tire: String,
        /// The soil's name.
        soil: String,
        /// The table's top load, N.
        max_load_n: f64,
        /// The tire model's error (it names the load).
        #[source]
        source: TerraError,
    },
    /// The penetration or the sinkage does not grow with the load (e.g. a jump in the tire's
    /// predicted mode): `W(h)` would not be a function, or unloading would create energy.
    #[error("tire `{tire}` on soil `{soil}`: the {quantity} falls from {} m at {} N to {} m at {} N, so the load-penetration curve is not monotone; force the tire's mode (`elastic` or `rigid`) so that eq. 1 does not switch it along the curve", Sig(*previous_m), Sig(*previous_load_n), Sig(*value_m), Sig(*load_n))]
    NotMonotonic {
        /// The tire's name.
        tire: String,
        /// The soil's name.
        soil: String,
        /// `penetration` or `sinkage`.
        quantity: &'static str,
        /// The lower load, N.
        previous_load_n: f64,
        /// The quantity there, m.
        previous_m: f64,
        /// The higher load, N.
        load_n: f64,
        /// The quantity there, m.
        value_m: f64,
    },
    /// A damper input outside its range.
    #[error("wheel damper: the {quantity} {} must be {allowed}", Sig(*value))]
    BadDamper {
        /// `ratio of critical damping`, `stiffness (N/m)` or `mass (kg)`.
        quantity: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range in words.
        allowed: &'static str,
    },
}

/// The load-penetration curve of one (tire, suspension, soil), with the rolling resistance and
/// the patch area along it, and the soil's unloading law and shear strength.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadingCurve {
    tire: String,
    soil: String,
    stiffness_n_per_m: f64,
    unloading: SoilUnloading,
    shear: ShearStrength,
    /// Node loads, N: 0 first, strictly increasing.
    load_n: Vec<f64>,
    /// Node penetrations `W / k + z0(W)`, m: strictly increasing.
    penetration_m: Vec<f64>,
    /// Node sinkages `z0(W)`, m: non-decreasing.
    sinkage_m: Vec<f64>,
    /// `dW/dh` at the nodes (PCHIP), N/m.
    load_slope: Vec<f64>,
    rolling_resistance_n: Vec<f64>,
    rolling_resistance_slope: Vec<f64>,
    contact_area_m2: Vec<f64>,
    contact_area_slope: Vec<f64>,
    /// Where the tire's predicted mode switches above the table's top, N
    /// ([`LoadingCurve::tabulate_below_mode_switch`]).
    mode_switch_load_n: Option<f64>,
}

/// The default top of a table: [`MAX_LOAD_WEIGHT_FACTOR`] times the whole truck's weight, N.
pub fn default_max_load_n(total_weight_n: f64) -> f64 {
    MAX_LOAD_WEIGHT_FACTOR * total_weight_n
}

impl LoadingCurve {
    /// Tabulates the curve from 0 to `max_load_n` on [`TABLE_INTERVALS`] graded intervals.
    /// `stiffness_n_per_m` is the series spring of tire and suspension; `ground_clearance_m`
    /// and `options` go to the tire model as in the static solve. Refuses a tire that does not
    /// solve at some load of the table, and a penetration or sinkage that falls with the load.
    pub fn tabulate(
        tire: &Tire,
        soil: &Soil,
        options: &ModelOptions,
        ground_clearance_m: f64,
        stiffness_n_per_m: f64,
        max_load_n: f64,
        unloading: SoilUnloading,
    ) -> Result<LoadingCurve, WheelForceError> {
        if !(stiffness_n_per_m.is_finite() && stiffness_n_per_m > 0.0) {
            return Err(WheelForceError::BadStiffness {
                tire: tire.name.clone(),
                stiffness_n_per_m,
            });
        }
        if !(max_load_n.is_finite() && max_load_n > 0.0) {
            return Err(WheelForceError::BadMaxLoad {
                tire: tire.name.clone(),
                max_load_n,
            });
        }
        let ok = |x: f64| x.is_finite() && x >= 0.0;
        if !(ok(unloading.k0_pa_per_m) && ok(unloading.a_u_pa_per_m2)) {
            return Err(WheelForceError::BadUnloading {
                soil: soil.name.clone(),
                k0_pa_per_m: unloading.k0_pa_per_m,
                a_u_pa_per_m2: unloading.a_u_pa_per_m2,
            });
        }
        let n = TABLE_INTERVALS;
        let mut load_n = Vec::with_capacity(n + 1);
        let mut penetration_m = Vec::with_capacity(n + 1);
        let mut sinkage_m = Vec::with_capacity(n + 1);
        let mut rolling_resistance_n = Vec::with_capacity(n + 1);
        let mut contact_area_m2 = Vec::with_capacity(n + 1);
        for i in 0..=n {
            let w = if i == n {
                max_load_n
            } else {
                max_load_n * (i as f64 / n as f64).powf(TABLE_GRADING_EXPONENT)
            };
            let state = terra::solve_tire(tire, soil, w, options, ground_clearance_m).map_err(
                |source| WheelForceError::Tire {
                    tire: tire.name.clone(),
                    soil: soil.name.clone(),
                    max_load_n,
                    source,
                },
            )?;
            let h = w / stiffness_n_per_m + state.sinkage_m;
            if let (Some(&w0), Some(&h0), Some(&z0)) =
                (load_n.last(), penetration_m.last(), sinkage_m.last())
            {
                let falls = |quantity, previous_m, value_m| WheelForceError::NotMonotonic {
                    tire: tire.name.clone(),
                    soil: soil.name.clone(),
                    quantity,
                    previous_load_n: w0,
                    previous_m,
                    load_n: w,
                    value_m,
                };
                if h <= h0 {
                    return Err(falls("penetration", h0, h));
                }
                if state.sinkage_m < z0 {
                    return Err(falls("sinkage", z0, state.sinkage_m));
                }
            }
            load_n.push(w);
            penetration_m.push(h);
            sinkage_m.push(state.sinkage_m);
            rolling_resistance_n.push(state.rolling_resistance_n);
            contact_area_m2.push(state.contact_area_m2);
        }
        let load_slope = pchip_slopes(&penetration_m, &load_n);
        let rolling_resistance_slope = pchip_slopes(&load_n, &rolling_resistance_n);
        let contact_area_slope = pchip_slopes(&load_n, &contact_area_m2);
        Ok(LoadingCurve {
            tire: tire.name.clone(),
            soil: soil.name.clone(),
            stiffness_n_per_m,
            unloading,
            shear: ShearStrength::of(soil),
            load_n,
            penetration_m,
            sinkage_m,
            load_slope,
            rolling_resistance_n,
            rolling_resistance_slope,
            contact_area_m2,
            contact_area_slope,
            mode_switch_load_n: None,
        })
    }

    /// [`Self::tabulate`], except where the tire's mode is `auto` and eq. 1 switches it (rigid
    /// to elastic) below `max_load_n` so that the curve would fall there: then the table stops
    /// just below the switch load (found by bisection to 1e-9 relative), and
    /// [`Self::mode_switch_load_n`] says where it is. Above it the curve goes on straight
    /// ([`NormalForce::beyond_table`]), so a caller should warn when a wheel gets there. The
    /// presets with `mode = "auto"` on medium mineral soil switch at about 32 kN (front) and
    /// 65 kN (rear), well above their static loads. Any other fall is refused as by
    /// [`Self::tabulate`].
    pub fn tabulate_below_mode_switch(
        tire: &Tire,
        soil: &Soil,
        options: &ModelOptions,
        ground_clearance_m: f64,
        stiffness_n_per_m: f64,
        max_load_n: f64,
        unloading: SoilUnloading,
    ) -> Result<LoadingCurve, WheelForceError> {
        let tab = |max| {
            LoadingCurve::tabulate(
                tire,
                soil,
                options,
                ground_clearance_m,
                stiffness_n_per_m,
                max,
                unloading,
            )
        };
        let err = match tab(max_load_n) {
            Err(e @ WheelForceError::NotMonotonic { .. }) => e,
            other => return other,
        };
        let WheelForceError::NotMonotonic {
            previous_load_n,
            load_n,
            ..
        } = err
        else {
            unreachable!("matched above")
        };
        let mode_at = |w| {
            terra::solve_tire(tire, soil, w, options, ground_clearance_m)
                .map(|s| s.mode_predicted)
                .map_err(|source| WheelForceError::Tire {
                    tire: tire.name.clone(),
                    soil: soil.name.clone(),
                    max_load_n,
                    source,
                })
        };
        let (mut lo, mut hi) = (previous_load_n, load_n);
        let below = mode_at(lo)?;
        if tire.mode != crate::physics::model::ModeSetting::Auto || mode_at(hi)? == below {
            return Err(err);
        }
        while hi - lo > 1e-9 * hi {
            let mid = 0.5 * (lo + hi);
            if mode_at(mid)? == below {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let mut curve = tab(lo)?;
        curve.mode_switch_load_n = Some(hi);
        Ok(curve)
    }

    /// The load at which the tire's predicted mode switches just above the table's top, N, for
    /// a table that [`Self::tabulate_below_mode_switch`] stopped there; `None` otherwise.
    pub fn mode_switch_load_n(&self) -> Option<f64> {
        self.mode_switch_load_n
    }

    /// The tire's name.
    pub fn tire(&self) -> &str {
        &self.tire
    }

    /// The soil's name.
    pub fn soil(&self) -> &str {
        &self.soil
    }

    /// The series spring of tire and suspension, N/m.
    pub fn stiffness_n_per_m(&self) -> f64 {
        self.stiffness_n_per_m
    }

    /// The soil's unloading law.
    pub fn unloading(&self) -> SoilUnloading {
        self.unloading
    }

    /// The table's top load, N.
    pub fn max_load_n(&self) -> f64 {
        *self.load_n.last().expect("the table has nodes")
    }

    /// The penetration at the table's top load, m.
    pub fn max_penetration_m(&self) -> f64 {
        *self.penetration_m.last().expect("the table has nodes")
    }

    /// The table's nodes `(W, h)`: exactly the tire model's `W / k + z0(W)` at each.
    pub fn nodes(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.load_n
            .iter()
            .copied()
            .zip(self.penetration_m.iter().copied())
    }

    /// The load on the loading (virgin) curve at penetration `h`, N: 0 for `h <= 0`; beyond
    /// the table, straight on with the last interval's slope.
    pub fn load_on_curve_n(&self, penetration_m: f64) -> f64 {
        let (x, y, d) = (&self.penetration_m, &self.load_n, &self.load_slope);
        if penetration_m <= 0.0 {
            return 0.0;
        }
        let last = x.len() - 1;
        if penetration_m >= x[last] {
            return y[last] + self.end_slope_n_per_m() * (penetration_m - x[last]);
        }
        let i = interval(x, penetration_m);
        hermite(
            x[i],
            x[i + 1],
            y[i],
            y[i + 1],
            d[i],
            d[i + 1],
            penetration_m,
        )
    }

    /// `dW/dh` of the loading curve at `h`, N/m (the interpolant's own slope).
    pub fn slope_on_curve_n_per_m(&self, penetration_m: f64) -> f64 {
        let (x, y, d) = (&self.penetration_m, &self.load_n, &self.load_slope);
        let last = x.len() - 1;
        if penetration_m >= x[last] {
            return self.end_slope_n_per_m();
        }
        let p = penetration_m.max(0.0);
        let i = interval(x, p);
        hermite_slope(x[i], x[i + 1], y[i], y[i + 1], d[i], d[i + 1], p)
    }

    /// The penetration at load `W` on the loading curve, m: the exact inverse of
    /// [`Self::load_on_curve_n`] (to rounding), 0 for `W <= 0`.
    pub fn penetration_m(&self, load_n: f64) -> f64 {
        let (x, y, d) = (&self.penetration_m, &self.load_n, &self.load_slope);
        if load_n <= 0.0 {
            return 0.0;
        }
        let last = y.len() - 1;
        if load_n >= y[last] {
            return x[last] + (load_n - y[last]) / self.end_slope_n_per_m();
        }
        let i = interval(y, load_n);
        if load_n == y[i] {
            return x[i];
        }
        let f = |h: f64| hermite(x[i], x[i + 1], y[i], y[i + 1], d[i], d[i + 1], h) - load_n;
        // Each interval of a Fritsch-Carlson interpolant is monotone, so the root is bracketed
        // and unique; Brent to the last bit.
        roots::brent(f, x[i], x[i + 1], f64::MIN_POSITIVE, 0.0, 200).unwrap_or_else(|_| {
            // Cannot happen for a monotone piece with a sign change; bisect's midpoint is the
            // best a failure could give and stays inside the interval.
            0.5 * (x[i] + x[i + 1])
        })
    }

    /// The soil sinkage on the loading curve at load `W`, m: `h(W) - W / k`.
    pub fn sinkage_m(&self, load_n: f64) -> f64 {
        (self.penetration_m(load_n) - load_n / self.stiffness_n_per_m).max(0.0)
    }

    /// The tire model's rolling resistance `R_x` at load `W`, N (monotone cubic in the load;
    /// beyond the table, its last value).
    pub fn rolling_resistance_n(&self, load_n: f64) -> f64 {
        along_load(
            &self.load_n,
            &self.rolling_resistance_n,
            &self.rolling_resistance_slope,
            load_n,
        )
    }

    /// The contact patch area at load `W`, m^2 (as [`Self::rolling_resistance_n`]).
    pub fn contact_area_m2(&self, load_n: f64) -> f64 {
        along_load(
            &self.load_n,
            &self.contact_area_m2,
            &self.contact_area_slope,
            load_n,
        )
    }

    /// The Mohr-Coulomb shear capacity `A(N) c + N tan(phi)` of the patch at load `N`, N.
    pub fn shear_capacity_n(&self, load_n: f64) -> f64 {
        let n = load_n.max(0.0);
        self.shear.capacity_n(self.contact_area_m2(n), n)
    }

    /// The slope the curve goes on with beyond the table: the last interval's secant.
    fn end_slope_n_per_m(&self) -> f64 {
        let (x, y) = (&self.penetration_m, &self.load_n);
        let last = x.len() - 1;
        (y[last] - y[last - 1]) / (x[last] - x[last - 1])
    }

    /// The soil memory after the wheel has reached `deepest_penetration_m` on the loading
    /// curve: the peak load there and the elastic line below it.
    ///
    /// The soil's unloading stiffness (a force per sinkage) is Wong's `k_u A`, `A` the patch
    /// area at the peak load, but never softer than the loading curve itself below the peak:
    /// at least every secant `(W_max - W) / (z_max - z0(W))` of the tabulated soil curve and
    /// its tangent at the peak. A softer line would give back more work on unloading than
    /// the loading took (a cycle creating energy), or leave the rut above the undisturbed
    /// surface. In series with the spring `k` it makes the line's stiffness `k_e`.
    pub fn memory(&self, deepest_penetration_m: f64) -> SoilMemory {
        if !(deepest_penetration_m > 0.0) {
            return SoilMemory::virgin(self.stiffness_n_per_m);
        }
        let k = self.stiffness_n_per_m;
        let peak_load_n = self.load_on_curve_n(deepest_penetration_m);
        let z_max = deepest_penetration_m - peak_load_n / k;
        let wong =
            self.unloading.stiffness_pa_per_m(z_max.max(0.0)) * self.contact_area_m2(peak_load_n);
        let mut floor = {
            let k_v = self.slope_on_curve_n_per_m(deepest_penetration_m);
            let inv = 1.0 / k_v - 1.0 / k;
            if inv > 0.0 {
                1.0 / inv
            } else {
                f64::INFINITY
            }
        };
        for (&w, &z) in self.load_n.iter().zip(&self.sinkage_m) {
            if w >= peak_load_n {
                break;
            }
            let dz = z_max - z;
            let secant = if dz > 0.0 {
                (peak_load_n - w) / dz
            } else {
                f64::INFINITY
            };
            floor = floor.max(secant);
        }
        let soil_n_per_m = wong.max(floor);
        let line = 1.0 / (1.0 / k + 1.0 / soil_n_per_m);
        SoilMemory {
            deepest_penetration_m,
            peak_load_n,
            soil_unloading_n_per_m: soil_n_per_m,
            line_stiffness_n_per_m: line,
        }
    }
}

/// What the soil under one wheel remembers: the deepest penetration reached and the elastic
/// line below it. Advanced only by [`step`] (or made by [`LoadingCurve::memory`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoilMemory {
    deepest_penetration_m: f64,
    peak_load_n: f64,
    soil_unloading_n_per_m: f64,
    line_stiffness_n_per_m: f64,
}

impl SoilMemory {
    /// Undisturbed soil: nothing reached yet (the line is the spring alone; it carries no load).
    pub fn virgin(stiffness_n_per_m: f64) -> SoilMemory {
        SoilMemory {
            deepest_penetration_m: 0.0,
            peak_load_n: 0.0,
            soil_unloading_n_per_m: f64::INFINITY,
            line_stiffness_n_per_m: stiffness_n_per_m,
        }
    }

    /// The deepest penetration so far, m.
    pub fn deepest_penetration_m(&self) -> f64 {
        self.deepest_penetration_m
    }

    /// The load on the loading curve there, N.
    pub fn peak_load_n(&self) -> f64 {
        self.peak_load_n
    }

    /// The soil's unloading stiffness as a force per sinkage, N/m (infinite: rigid; for
    /// undisturbed soil).
    pub fn soil_unloading_n_per_m(&self) -> f64 {
        self.soil_unloading_n_per_m
    }

    /// The elastic line's stiffness `k_e = 1 / (1/k + 1/K_u)`, N/m.
    pub fn line_stiffness_n_per_m(&self) -> f64 {
        self.line_stiffness_n_per_m
    }

    /// The penetration below which the wheel is off the ground, m: where the elastic line
    /// reaches zero load (0 on undisturbed soil; the rut's rebound depth after loading).
    pub fn contact_penetration_m(&self) -> f64 {
        self.deepest_penetration_m - self.peak_load_n / self.line_stiffness_n_per_m
    }
}

/// The normal force of one wheel at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalForce {
    /// The ground's push along its normal, N: the elastic part plus the damper, never
    /// negative; 0 off the ground.
    pub normal_n: f64,
    /// The elastic (spring and soil) part, N.
    pub elastic_n: f64,
    /// The damper's part as it acts, N (`normal_n - elastic_n`: `c h'` unless that would pull).
    pub damper_n: f64,
    /// Whether the wheel touches the ground (`h` above [`SoilMemory::contact_penetration_m`]).
    pub in_contact: bool,
    /// Whether the soil is yielding: `h` at or beyond the deepest penetration, on the loading
    /// curve (false: on the elastic line, or off the ground).
    pub on_loading_curve: bool,
    /// Whether the load is beyond the table's top (the curve extrapolated straight).
    pub beyond_table: bool,
}

/// The normal force at penetration `h` (m, positive into the soil) moving at `h'` (m/s,
/// positive deeper), with the soil's memory before this instant; returns the force and the
/// memory after it. `damping_n_s_per_m` is the wheel's damper ([`damping_n_s_per_m`]).
/// The inputs must be finite (the engine's state; a NaN penetration or rate reads as off the
/// ground or as no force, so the caller checks its state, not this result).
pub fn step(
    curve: &LoadingCurve,
    memory: &SoilMemory,
    penetration_m: f64,
    penetration_rate_m_per_s: f64,
    damping_n_s_per_m: f64,
) -> (NormalForce, SoilMemory) {
    let loading = penetration_m > 0.0 && penetration_m >= memory.deepest_penetration_m;
    let (elastic_n, after) = if loading {
        let after = if penetration_m > memory.deepest_penetration_m {
            curve.memory(penetration_m)
        } else {
            *memory
        };
        (curve.load_on_curve_n(penetration_m), after)
    } else {
        let below = memory.deepest_penetration_m - penetration_m;
        let w = memory.peak_load_n - memory.line_stiffness_n_per_m * below;
        (w.max(0.0), *memory)
    };
    let in_contact = elastic_n > 0.0;
    let normal_n = if in_contact {
        (elastic_n + damping_n_s_per_m * penetration_rate_m_per_s).max(0.0)
    } else {
        0.0
    };
    let force = NormalForce {
        normal_n,
        elastic_n,
        damper_n: normal_n - elastic_n,
        in_contact,
        on_loading_curve: loading && in_contact,
        beyond_table: elastic_n > curve.max_load_n(),
    };
    (force, after)
}

/// The damper coefficient for a ratio `zeta` of critical damping of a mass `m` on a spring
/// `k`: `c = 2 zeta sqrt(k m)`, N s/m. For a wheel: `k` the series spring of tire and
/// suspension (or the loading curve's slope at the static load) and `m` the corner's sprung
/// mass (its static load over g); default ratio [`DEFAULT_DAMPING_RATIO`].
pub fn damping_n_s_per_m(
    ratio: f64,
    stiffness_n_per_m: f64,
    mass_kg: f64,
) -> Result<f64, WheelForceError> {
    let bad = |quantity, value, allowed| {
        Err(WheelForceError::BadDamper {
            quantity,
            value,
            allowed,
        })
    };
    if !(ratio.is_finite() && ratio >= 0.0) {
        return bad("ratio of critical damping", ratio, "0 or more, finite");
    }
    if !(stiffness_n_per_m.is_finite() && stiffness_n_per_m > 0.0) {
        return bad("stiffness (N/m)", stiffness_n_per_m, "positive, finite");
    }
    if !(mass_kg.is_finite() && mass_kg > 0.0) {
        return bad("mass (kg)", mass_kg, "positive, finite");
    }
    Ok(2.0 * ratio * (stiffness_n_per_m * mass_kg).sqrt())
}

/// How the wheel meets the ground along its rolling direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Longitudinal {
    /// A free-rolling wheel: the rolling resistance acts against the rolling direction, the
    /// friction only laterally.
    Rolling,
    /// A braked (locked) wheel: the friction acts against the whole in-plane slip velocity,
    /// within the capacity's circle; no rolling resistance (the wheel does not roll).
    Braked,
}

/// The in-plane force of one wheel, wheel-frame components (x along the rolling direction,
/// y to its left), N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneForce {
    /// Along the rolling direction, N.
    pub longitudinal_n: f64,
    /// Across it, N.
    pub lateral_n: f64,
    /// The rolling resistance `R_x(N)` of the tire model at this load, N (its full value; the
    /// force applies `-R_x tanh(v_x / v_s)`).
    pub rolling_resistance_n: f64,
    /// The Mohr-Coulomb capacity `A(N) c + N tan(phi)`, N: the bound of the friction.
    pub shear_capacity_n: f64,
}

/// The in-plane force at normal load `N` with the contact point moving at
/// `(velocity_x, velocity_y)` m/s over the ground (wheel frame), regularised over
/// `slip_speed_m_per_s` ([`DEFAULT_SLIP_SPEED_M_PER_S`]): friction
/// `-F_max tanh(|v| / v_s) v / |v|` (braked; laterally only when rolling, with `v_y`), so
/// `|friction| < F_max`; the rolling resistance `-R_x(N) tanh(v_x / v_s)`. Odd in the velocity;
/// zero off the ground (`N = 0` has no patch) and at rest.
pub fn plane_force(
    curve: &LoadingCurve,
    normal_n: f64,
    velocity_m_per_s: [f64; 2],
    longitudinal: Longitudinal,
    slip_speed_m_per_s: f64,
) -> PlaneForce {
    let n = normal_n.max(0.0);
    if n == 0.0 {
        return PlaneForce {
            longitudinal_n: 0.0,
            lateral_n: 0.0,
            rolling_resistance_n: 0.0,
            shear_capacity_n: 0.0,
        };
    }
    let capacity = curve.shear_capacity_n(n);
    let rolling = curve.rolling_resistance_n(n);
    let [vx, vy] = velocity_m_per_s;
    let v_s = slip_speed_m_per_s;
    let (longitudinal_n, lateral_n) = match longitudinal {
        Longitudinal::Rolling => (-rolling * (vx / v_s).tanh(), -capacity * (vy / v_s).tanh()),
        Longitudinal::Braked => {
            let speed = vx.hypot(vy);
            if speed == 0.0 {
                (0.0, 0.0)
            } else {
                let per_speed = capacity * (speed / v_s).tanh() / speed;
                (-per_speed * vx, -per_speed * vy)
            }
        }
    };
    PlaneForce {
        longitudinal_n,
        lateral_n,
        rolling_resistance_n: rolling,
        shear_capacity_n: capacity,
    }
}

/// The interval `i` with `xs[i] <= x < xs[i + 1]`, for `xs[0] <= x < xs[last]`.
fn interval(xs: &[f64], x: f64) -> usize {
    let i = xs.partition_point(|&v| v <= x);
    i.saturating_sub(1).min(xs.len() - 2)
}

/// A quantity tabulated against the load, monotone cubic between the nodes, 0 below the first
/// (zero) load and its last value beyond the table.
fn along_load(loads: &[f64], ys: &[f64], ds: &[f64], load_n: f64) -> f64 {
    let last = loads.len() - 1;
    if load_n <= 0.0 {
        return ys[0];
    }
    if load_n >= loads[last] {
        return ys[last];
    }
    let i = interval(loads, load_n);
    hermite(
        loads[i],
        loads[i + 1],
        ys[i],
        ys[i + 1],
        ds[i],
        ds[i + 1],
        load_n,
    )
}

/// Fritsch-Carlson slopes of the monotone cubic through `(x, y)` (`x` strictly increasing), in
/// SciPy's PCHIP form: a weighted harmonic mean of the neighbouring secants where they have
/// the same sign, 0 at a local extremum; the one-sided three-point end slopes, limited to keep
/// the end pieces monotone. Every piece is then monotone between its end values.
fn pchip_slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let delta: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    let mut d = vec![0.0; n];
    if n == 2 {
        d[0] = delta[0];
        d[1] = delta[0];
        return d;
    }
    for k in 1..n - 1 {
        let (s0, s1) = (delta[k - 1], delta[k]);
        if s0 * s1 > 0.0 {
            let w1 = 2.0 * h[k] + h[k - 1];
            let w2 = h[k] + 2.0 * h[k - 1];
            d[k] = (w1 + w2) / (w1 / s0 + w2 / s1);
        }
    }
    let end = |h0: f64, h1: f64, s0: f64, s1: f64| {
        let d = ((2.0 * h0 + h1) * s0 - h0 * s1) / (h0 + h1);
        if d.signum() != s0.signum() || s0 == 0.0 {
            0.0
        } else if s0.signum() != s1.signum() && d.abs() > 3.0 * s0.abs() {
            3.0 * s0
        } else {
            d
        }
    };
    d[0] = end(h[0], h[1], delta[0], delta[1]);
    d[n - 1] = end(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
    d
}

/// The cubic Hermite piece on `[x0, x1]` with values `y0, y1` and slopes `d0, d1`, at `x`.
fn hermite(x0: f64, x1: f64, y0: f64, y1: f64, d0: f64, d1: f64, x: f64) -> f64 {
    let h = x1 - x0;
    let t = (x - x0) / h;
    let t2 = t * t;
    let t3 = t2 * t;
    (2.0 * t3 - 3.0 * t2 + 1.0) * y0
        + (t3 - 2.0 * t2 + t) * h * d0
        + (-2.0 * t3 + 3.0 * t2) * y1
        + (t3 - t2) * h * d1
}

/// The slope of [`hermite`] at `x`.
fn hermite_slope(x0: f64, x1: f64, y0: f64, y1: f64, d0: f64, d1: f64, x: f64) -> f64 {
    let h = x1 - x0;
    let t = (x - x0) / h;
    let t2 = t * t;
    ((6.0 * t2 - 6.0 * t) * (y0 - y1)) / h
        + (3.0 * t2 - 4.0 * t + 1.0) * d0
        + (3.0 * t2 - 2.0 * t) * d1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::model::{Machine, WheelId};
    use crate::physics::solve::solve_pose;

    fn paper() -> (crate::scenario::Scenario, Machine) {
        let sc = crate::scenario::load("paper-fig4", &[]).unwrap();
        let machine = sc.machine.clone();
        (sc, machine)
    }

    fn curve_of(machine: &Machine, wheel: WheelId, max_load_n: f64) -> LoadingCurve {
        LoadingCurve::tabulate(
            machine.tire_of(wheel),
            &machine.soil,
            &machine.options,
            machine.ground_clearance_m,
            machine.support_stiffness_n_per_m(wheel),
            max_load_n,
            SoilUnloading::DEFAULT,
        )
        .unwrap()
    }

    /// The front-left and rear-left curves of the reference machine, to twice its weight.
    fn paper_curves() -> (Machine, f64, [LoadingCurve; 2]) {
        let (sc, machine) = paper();
        let weight_n = solve_pose(&machine, &sc.pose).unwrap().weight_n;
        let max = default_max_load_n(weight_n);
        let curves = [WheelId::ALL[0], WheelId::ALL[2]].map(|w| curve_of(&machine, w, max));
        (machine, weight_n, curves)
    }

    #[test]
    fn the_table_inverts_and_its_nodes_are_the_tire_model() {
        let (machine, _, curves) = paper_curves();
        for (curve, wheel) in curves.iter().zip([WheelId::ALL[0], WheelId::ALL[2]]) {
            let k = machine.support_stiffness_n_per_m(wheel);
            let max = curve.max_load_n();
            // Off the nodes: 1 N to the top, 97 loads spaced by a constant ratio.
            for j in 0..=96 {
                let w = max * (1.0 / max).powf(1.0 - j as f64 / 96.0);
                let back = curve.load_on_curve_n(curve.penetration_m(w));
                assert!((back - w).abs() <= 1e-9 * w, "{w} -> {back}");
            }
            // On the nodes: the tire model's own W / k + z0(W), and the load back exactly.
            for (i, (w, h)) in curve.nodes().enumerate().step_by(37) {
                let z0 = terra::solve_tire(
                    machine.tire_of(wheel),
                    &machine.soil,
                    w,
                    &machine.options,
                    machine.ground_clearance_m,
                )
                .unwrap()
                .sinkage_m;
                assert_eq!(h, w / k + z0, "node {i}");
                assert_eq!(curve.load_on_curve_n(h), w, "node {i}");
            }
            assert_eq!(curve.load_on_curve_n(0.0), 0.0);
            assert_eq!(curve.load_on_curve_n(-0.01), 0.0);
        }
    }

    /// The largest relative gap between the table and the tire model at the static loads of
    /// the reference poses, measured 9.6e-8 (the cubic's own error between the nodes of
    /// [`TABLE_INTERVALS`] graded intervals); the bound is that with a margin of 2.5.
    pub(super) const STATIC_TABLE_TOL: f64 = 2.5e-7;

    #[test]
    fn the_table_reproduces_the_static_model_at_the_static_loads() {
        let (sc, machine) = paper();
        let weight_n = solve_pose(&machine, &sc.pose).unwrap().weight_n;
        let max = default_max_load_n(weight_n);
        let curves = WheelId::ALL.map(|w| curve_of(&machine, w, max));
        let mut worst: f64 = 0.0;
        for theta1_deg in [-15.0, 90.0, 180.0, 270.0] {
            let mut pose = sc.pose;
            pose.theta1_rad = f64::to_radians(theta1_deg);
            let r = solve_pose(&machine, &pose).unwrap();
            for (w, curve) in r.wheels.iter().zip(&curves) {
                let k = machine.support_stiffness_n_per_m(w.id);
                let expect = w.normal_load_n / k + w.tire.sinkage_m;
                let h = curve.penetration_m(w.normal_load_n);
                worst = worst.max((h - expect).abs() / expect);
                assert!(
                    (h - expect).abs() <= STATIC_TABLE_TOL * expect,
                    "{theta1_deg} deg, {:?}: table {h}, model {expect}",
                    w.id
                );
                let z = curve.sinkage_m(w.normal_load_n);
                assert!((z - w.tire.sinkage_m).abs() <= STATIC_TABLE_TOL * expect);
                let rx = curve.rolling_resistance_n(w.normal_load_n);
                assert!(
                    (rx - w.tire.rolling_resistance_n).abs() <= 1e-4 * rx,
                    "{rx}"
                );
            }
        }
    }

    #[test]
    fn unloading_follows_wongs_line_in_series_with_the_spring() {
        let (machine, _, [front, _]) = paper_curves();
        let k = front.stiffness_n_per_m();
        let c = 0.0;
        let mut m = SoilMemory::virgin(k);
        let h_max = front.penetration_m(15e3);
        for i in 1..=20 {
            let (f, next) = step(&front, &m, h_max * i as f64 / 20.0, 0.0, c);
            assert!(f.on_loading_curve && f.in_contact);
            m = next;
        }
        assert_eq!(m.deepest_penetration_m(), h_max);
        let w_max = m.peak_load_n();
        assert!((w_max - 15e3).abs() < 1e-9 * 15e3);
        let z_max = h_max - w_max / k;
        let wong = (SoilUnloading::DEFAULT.k0_pa_per_m
            + SoilUnloading::DEFAULT.a_u_pa_per_m2 * z_max)
            * front.contact_area_m2(w_max);
        // The default is Wong's own line here, not the floor.
        assert_eq!(m.soil_unloading_n_per_m(), wong);
        let k_e = 1.0 / (1.0 / k + 1.0 / wong);
        for dh in [1e-4, 1e-3, 0.5 * m.peak_load_n() / k_e] {
            let (f, after) = step(&front, &m, h_max - dh, 0.0, c);
            assert_eq!(after, m, "unloading leaves the memory");
            assert!(!f.on_loading_curve);
            let stiffness = (w_max - f.normal_n) / dh;
            assert!(
                (stiffness - k_e).abs() <= 1e-9 * k_e,
                "{stiffness} vs {k_e}"
            );
            // Stiffer than the loading curve there.
            assert!(f.normal_n < front.load_on_curve_n(h_max - dh));
        }
        // Off the ground below the rebound depth, which is a rut (above 0, below h_max).
        let lift = m.contact_penetration_m();
        assert!(lift > 0.0 && lift < h_max, "{lift}");
        let (f, _) = step(&front, &m, lift, -1.0, 1e4);
        assert_eq!((f.normal_n, f.in_contact), (0.0, false));
        let _ = machine;
    }

    #[test]
    fn a_soft_unloading_law_is_floored_by_the_loading_curve() {
        let (machine, weight_n, _) = paper_curves();
        let wheel = WheelId::ALL[0];
        let soft = LoadingCurve::tabulate(
            machine.tire_of(wheel),
            &machine.soil,
            &machine.options,
            machine.ground_clearance_m,
            machine.support_stiffness_n_per_m(wheel),
            default_max_load_n(weight_n),
            SoilUnloading {
                k0_pa_per_m: 0.0,
                a_u_pa_per_m2: 0.0,
            },
        )
        .unwrap();
        let h_max = soft.penetration_m(20e3);
        let m = soft.memory(h_max);
        assert!(m.soil_unloading_n_per_m().is_finite());
        assert!(
            m.contact_penetration_m() >= -1e-12,
            "the rut is never a mound"
        );
        // The line stays at or below the loading curve everywhere below the peak.
        for (w, h) in soft.nodes().take_while(|&(w, _)| w < 20e3) {
            let (f, _) = step(&soft, &m, h, 0.0, 0.0);
            assert!(
                f.elastic_n <= w * (1.0 + 1e-12) + 1e-9,
                "{h}: {} > {w}",
                f.elastic_n
            );
        }
    }

    #[test]
    fn the_normal_force_never_pulls() {
        let (_, _, [front, rear]) = paper_curves();
        let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for curve in [&front, &rear] {
            let mut m = SoilMemory::virgin(curve.stiffness_n_per_m());
            let c = damping_n_s_per_m(0.3, curve.stiffness_n_per_m(), 1500.0).unwrap();
            for _ in 0..2000 {
                let h = -0.02 + 0.12 * next();
                let rate = 4.0 * (next() - 0.5);
                let (f, after) = step(curve, &m, h, rate, c);
                assert!(f.normal_n >= 0.0 && f.elastic_n >= 0.0, "{f:?}");
                assert!(f.normal_n.is_finite());
                if h <= m.contact_penetration_m() {
                    assert_eq!(f.normal_n, 0.0);
                    assert!(!f.in_contact);
                }
                assert!(after.deepest_penetration_m() >= m.deepest_penetration_m());
                m = after;
            }
        }
    }

    #[test]
    fn the_damper_is_the_critical_ratio_of_the_corner() {
        let (k, m) = (4e5, 1800.0);
        let c = damping_n_s_per_m(1.0, k, m).unwrap();
        // Critical: the characteristic equation m s^2 + c s + k has a double root.
        assert!((c * c - 4.0 * k * m).abs() <= 1e-12 * c * c);
        let c3 = damping_n_s_per_m(DEFAULT_DAMPING_RATIO, k, m).unwrap();
        assert!((c3 / c - 0.3).abs() < 1e-15);
        assert_eq!(damping_n_s_per_m(0.0, k, m).unwrap(), 0.0);
        for (r, k, m) in [
            (-0.1, k, m),
            (f64::NAN, k, m),
            (0.3, 0.0, m),
            (0.3, k, -1.0),
        ] {
            assert!(matches!(
                damping_n_s_per_m(r, k, m),
                Err(WheelForceError::BadDamper { .. })
            ));
        }
        // The damper adds c h' in contact, and never makes the force negative.
        let (_, _, [front, _]) = paper_curves();
        let mem = front.memory(front.penetration_m(10e3));
        let h = front.penetration_m(10e3) - 1e-3;
        let (still, _) = step(&front, &mem, h, 0.0, c3);
        let (moving, _) = step(&front, &mem, h, 0.01, c3);
        assert!((moving.normal_n - still.normal_n - c3 * 0.01).abs() < 1e-9 * still.normal_n);
        let (away, _) = step(&front, &mem, h, -100.0, c3);
        assert_eq!(away.normal_n, 0.0);
        assert!(away.in_contact);
    }

    #[test]
    fn friction_is_bounded_by_the_capacity_and_odd_in_the_velocity() {
        let (machine, _, [front, _]) = paper_curves();
        let shear = ShearStrength::of(&machine.soil);
        let n = 12e3;
        let cap = shear.capacity_n(front.contact_area_m2(n), n);
        let v_s = DEFAULT_SLIP_SPEED_M_PER_S;
        for mode in [Longitudinal::Rolling, Longitudinal::Braked] {
            for vx in [-3.0, -0.02, -1e-3, 0.0, 1e-4, 0.005, 0.5] {
                for vy in [-1.0, -0.004, 0.0, 2e-3, 0.3, 7.0] {
                    let f = plane_force(&front, n, [vx, vy], mode, v_s);
                    let g = plane_force(&front, n, [-vx, -vy], mode, v_s);
                    assert_eq!(f.shear_capacity_n, cap);
                    assert_eq!(
                        (g.longitudinal_n, g.lateral_n),
                        (-f.longitudinal_n, -f.lateral_n)
                    );
                    let friction = match mode {
                        Longitudinal::Rolling => f.lateral_n.abs(),
                        Longitudinal::Braked => f.longitudinal_n.hypot(f.lateral_n),
                    };
                    // The bound holds to the rounding of `hypot` and of the unit vector.
                    let bound = cap * (1.0 + 4.0 * f64::EPSILON);
                    assert!(friction <= bound, "{mode:?} {vx} {vy}: {friction} > {cap}");
                    if mode == Longitudinal::Rolling {
                        assert!(f.longitudinal_n.abs() <= f.rolling_resistance_n);
                        assert!(f.longitudinal_n * vx <= 0.0 && f.lateral_n * vy <= 0.0);
                    } else {
                        assert!(f.longitudinal_n * vx + f.lateral_n * vy <= 0.0);
                    }
                }
            }
        }
        // Sliding fast: the full capacity against the slip; at rest: nothing.
        let f = plane_force(&front, n, [0.0, 2.0], Longitudinal::Rolling, v_s);
        assert!((f.lateral_n + cap).abs() < 1e-9 * cap);
        let f = plane_force(&front, n, [3.0, 4.0], Longitudinal::Braked, v_s);
        assert!((f.longitudinal_n + 0.6 * cap).abs() < 1e-9 * cap);
        assert!((f.lateral_n + 0.8 * cap).abs() < 1e-9 * cap);
        let f = plane_force(&front, n, [0.0, 0.0], Longitudinal::Braked, v_s);
        assert_eq!((f.longitudinal_n, f.lateral_n), (0.0, 0.0));
        let f = plane_force(&front, 0.0, [1.0, 1.0], Longitudinal::Braked, v_s);
        assert_eq!(
            (f.longitudinal_n, f.lateral_n, f.shear_capacity_n),
            (0.0, 0.0, 0.0)
        );
    }

    /// `∫ N dh` along a path of penetrations (trapezoids), advancing the memory.
    fn work_j(curve: &LoadingCurve, memory: &mut SoilMemory, path: &[f64]) -> (f64, Vec<f64>) {
        let mut loads = Vec::with_capacity(path.len());
        let mut work = 0.0;
        for (i, &h) in path.iter().enumerate() {
            let (f, after) = step(curve, memory, h, 0.0, 0.0);
            *memory = after;
            if i > 0 {
                work += 0.5 * (f.normal_n + loads[i - 1]) * (h - path[i - 1]);
            }
            loads.push(f.normal_n);
        }
        (work, loads)
    }

    fn ramp(from: f64, to: f64, steps: usize) -> Vec<f64> {
        (0..=steps)
            .map(|i| {
                if i == steps {
                    to
                } else {
                    from + (to - from) * i as f64 / steps as f64
                }
            })
            .collect()
    }

    #[test]
    fn a_plastic_cycle_dissipates_and_an_elastic_one_returns() {
        let (_, _, [front, rear]) = paper_curves();
        for curve in [&front, &rear] {
            let mut m = SoilMemory::virgin(curve.stiffness_n_per_m());
            let h1 = curve.penetration_m(18e3);
            let (work_in, _) = work_j(curve, &mut m, &ramp(0.0, h1, 400));
            let (work_out, down) = work_j(curve, &mut m, &ramp(h1, 0.0, 400));
            let dissipated = work_in + work_out;
            assert!(work_in > 0.0 && dissipated > 0.0, "{work_in} {work_out}");
            assert!(dissipated < work_in);
            assert_eq!(*down.last().unwrap(), 0.0);
            // Below the deepest penetration: the same force at the same depth both ways.
            let (lo, hi) = (0.6 * h1, 0.95 * h1);
            let up = ramp(lo, hi, 50);
            let (w_up, f_up) = work_j(curve, &mut m, &up);
            let back: Vec<f64> = up.iter().rev().copied().collect();
            let (w_back, f_back) = work_j(curve, &mut m, &back);
            let f_back: Vec<f64> = f_back.into_iter().rev().collect();
            assert_eq!(f_up, f_back);
            assert!((w_up + w_back).abs() <= 1e-12 * w_up.abs());
            assert_eq!(m.deepest_penetration_m(), h1);
        }
    }

    #[test]
    fn bad_inputs_are_refused_with_the_tire_named() {
        let (machine, _, _) = paper_curves();
        let wheel = WheelId::ALL[0];
        let tab = |k: f64, max: f64, u: SoilUnloading| {
            LoadingCurve::tabulate(
                machine.tire_of(wheel),
                &machine.soil,
                &machine.options,
                machine.ground_clearance_m,
                k,
                max,
                u,
            )
        };
        let d = SoilUnloading::DEFAULT;
        let e = tab(0.0, 1e4, d).unwrap_err();
        assert!(matches!(e, WheelForceError::BadStiffness { .. }), "{e}");
        assert!(e.to_string().contains(&machine.tire_of(wheel).name));
        let e = tab(4e5, f64::INFINITY, d).unwrap_err();
        assert!(matches!(e, WheelForceError::BadMaxLoad { .. }), "{e}");
        let bad = SoilUnloading {
            k0_pa_per_m: -1.0,
            ..d
        };
        assert!(matches!(
            tab(4e5, 1e4, bad),
            Err(WheelForceError::BadUnloading { .. })
        ));
        // A top load at which the tire deflects beyond its radius (eq. 3) does not solve.
        let e = tab(4e5, 1e7, d).unwrap_err();
        assert!(matches!(e, WheelForceError::Tire { .. }), "{e}");
    }
}

#[cfg(test)]
mod preset_tests {
    use super::*;
    use crate::physics::model::WheelId;
    use crate::physics::solve::solve_pose;

    /// Every preset's wheels tabulate to twice the truck's weight, the `auto`-mode ones below
    /// the switch of eq. 1 (and those only: a forced mode never switches).
    #[test]
    fn every_preset_tabulates_its_wheels() {
        for (name, _) in crate::scenario::PRESETS {
            let sc = crate::scenario::load(name, &[]).unwrap();
            let m = &sc.machine;
            let r = solve_pose(m, &sc.pose).unwrap();
            let max = default_max_load_n(r.weight_n);
            for w in WheelId::ALL {
                let tire = m.tire_of(w);
                let k = m.support_stiffness_n_per_m(w);
                let args = (&m.soil, &m.options, m.ground_clearance_m, k, max);
                let plain = LoadingCurve::tabulate(
                    tire,
                    args.0,
                    args.1,
                    args.2,
                    args.3,
                    args.4,
                    SoilUnloading::DEFAULT,
                );
                let c = LoadingCurve::tabulate_below_mode_switch(
                    tire,
                    args.0,
                    args.1,
                    args.2,
                    args.3,
                    args.4,
                    SoilUnloading::DEFAULT,
                )
                .unwrap_or_else(|e| panic!("{name} {w:?}: {e}"));
                match c.mode_switch_load_n() {
                    None => assert_eq!(Ok(&c), plain.as_ref(), "{name} {w:?}"),
                    Some(at) => {
                        assert!(matches!(plain, Err(WheelForceError::NotMonotonic { .. })));
                        assert_eq!(tire.mode, crate::physics::model::ModeSetting::Auto);
                        assert!(c.max_load_n() < at && at - c.max_load_n() <= 1e-9 * at);
                        let s = |l| {
                            terra::solve_tire(tire, args.0, l, args.1, args.2)
                                .unwrap()
                                .mode_predicted
                        };
                        assert_ne!(s(c.max_load_n()), s(at), "{name} {w:?}");
                    }
                }
                // The static load of the preset's pose is inside every table.
                let static_n = r.wheels[w.index()].normal_load_n;
                assert!(static_n < c.max_load_n(), "{name} {w:?}: {static_n}");
                let expect = static_n / k + r.wheels[w.index()].tire.sinkage_m;
                let gap = (c.penetration_m(static_n) - expect).abs() / expect;
                assert!(gap <= super::tests::STATIC_TABLE_TOL, "{name} {w:?}: {gap}");
            }
        }
    }
}
