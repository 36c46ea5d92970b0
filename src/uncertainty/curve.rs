//! One tire's response on one sampled soil at a fixed set of loads: interpolated in ln W by a
//! Chebyshev series through exact solves, or solved exactly where the series does not converge.
//!
//! Why not the sweep's [`TireTable`](crate::sweep::tire_table::TireTable): it covers every load
//! from 1e-12 W to W in 640 pieces checked at 7 points each (about 4,500 exact solves, 9 ms per
//! soil on this machine), where a study over the Fig. 4 sweep needs a few hundred loads of two
//! tires per soil. The loads of a study do not depend on the soil (without coupled sinkage),
//! so the series is evaluated at the same loads for every sample: the Chebyshev basis at the
//! loads is computed once ([`LoadBasis`]) and each sample's curve is a small matrix product.
//!
//! Acceptance: the series of [`NODES_FIRST`] nodes, then of [`NODES_SECOND`], is accepted when
//! its last two coefficients are below [`TAIL_REL`] of the largest value at the nodes, for
//! R_x, the contact area and the sinkage; a kink (the kc divisor switching from width to
//! length) or a jump (an `auto` mode change) inside the load range fails that test and the
//! loads are solved exactly. The claimed bound, relative error below 1e-6 at every load, is
//! measured by the tests on random soils and dense loads.

use crate::physics::terra::{solve_tire, TerraError};
use crate::physics::{ModelOptions, Soil, Tire};

/// Nodes of the first series tried.
pub const NODES_FIRST: usize = 16;
/// Nodes of the second series, when the first's tail is too large.
pub const NODES_SECOND: usize = 32;
/// A series is accepted when its last two coefficients are below this fraction of the largest
/// value at its nodes.
pub const TAIL_REL: f64 = 1e-10;

/// One load's response (what the study needs of a tire).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Response {
    pub rolling_resistance_n: f64,
    pub contact_area_m2: f64,
    pub sinkage_m: f64,
}

/// The Chebyshev basis at a fixed set of positive loads, for both series lengths.
#[derive(Debug, Clone)]
pub struct LoadBasis {
    pub loads_n: Vec<f64>,
    ln_lo: f64,
    ln_hi: f64,
    /// `basis[s][i * n + k]`: T_k at load i, for series s of n nodes.
    basis: [Vec<f64>; 2],
    /// `dct[s][k * n + j]`: cos(pi k (j + 1/2) / n), the node-to-coefficient transform.
    dct: [Vec<f64>; 2],
}

fn nodes(n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| (std::f64::consts::PI * (k as f64 + 0.5) / n as f64).cos())
        .collect()
}

fn cheb_row(x: f64, n: usize, out: &mut Vec<f64>) {
    let (mut t0, mut t1) = (1.0, x);
    for k in 0..n {
        out.push(if k == 0 { t0 } else { t1 });
        if k > 0 {
            let t2 = 2.0 * x * t1 - t0;
            t0 = t1;
            t1 = t2;
        }
    }
}

impl LoadBasis {
    /// The basis at `loads_n` (each positive and finite).
    pub fn new(loads_n: Vec<f64>) -> LoadBasis {
        let (lo, hi) = loads_n
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &w| {
                (a.min(w), b.max(w))
            });
        let (ln_lo, ln_hi) = if loads_n.is_empty() {
            (0.0, 1.0)
        } else {
            (lo.ln(), hi.ln())
        };
        let mut basis = [Vec::new(), Vec::new()];
        let mut dct = [Vec::new(), Vec::new()];
        for (s, n) in [NODES_FIRST, NODES_SECOND].into_iter().enumerate() {
            for &w in &loads_n {
                cheb_row(Self::x_of(ln_lo, ln_hi, w), n, &mut basis[s]);
            }
            for k in 0..n {
                for j in 0..n {
                    dct[s].push(
                        (std::f64::consts::PI * k as f64 * (j as f64 + 0.5) / n as f64).cos(),
                    );
                }
            }
        }
        LoadBasis {
            loads_n,
            ln_lo,
            ln_hi,
            basis,
            dct,
        }
    }

    fn x_of(ln_lo: f64, ln_hi: f64, w: f64) -> f64 {
        if ln_hi > ln_lo {
            (2.0 * (w.ln() - ln_lo) / (ln_hi - ln_lo) - 1.0).clamp(-1.0, 1.0)
        } else {
            0.0
        }
    }

    fn load_at(&self, x: f64) -> f64 {
        (self.ln_lo + (x + 1.0) * 0.5 * (self.ln_hi - self.ln_lo)).exp()
    }

    /// The responses at every load for one soil, and whether the series was used (false:
    /// every load solved exactly).
    pub fn responses(
        &self,
        tire: &Tire,
        soil: &Soil,
        options: &ModelOptions,
        ground_clearance_m: f64,
        out: &mut Vec<Response>,
    ) -> Result<bool, TerraError> {
        out.clear();
        let exact = |w: f64| -> Result<Response, TerraError> {
            let s = solve_tire(tire, soil, w, options, ground_clearance_m)?;
            Ok(Response {
                rolling_resistance_n: s.rolling_resistance_n,
                contact_area_m2: s.contact_area_m2,
                sinkage_m: s.sinkage_m,
            })
        };
        // Few loads, or one: solving them is cheaper than any series.
        if self.loads_n.len() <= NODES_FIRST || self.ln_hi <= self.ln_lo {
            for &w in &self.loads_n {
                out.push(exact(w)?);
            }
            return Ok(false);
        }
        for (s, n) in [NODES_FIRST, NODES_SECOND].into_iter().enumerate() {
            if n >= self.loads_n.len() {
                break;
            }
            let Some(coef) = self.series(s, n, &exact) else {
                continue;
            };
            let b = &self.basis[s];
            for i in 0..self.loads_n.len() {
                let row = &b[i * n..(i + 1) * n];
                let mut r = [0.0; 3];
                for (k, &t) in row.iter().enumerate() {
                    for (m, acc) in r.iter_mut().enumerate() {
                        *acc += coef[m][k] * t;
                    }
                }
                out.push(Response {
                    rolling_resistance_n: r[0],
                    contact_area_m2: r[1],
                    sinkage_m: r[2],
                });
            }
            return Ok(true);
        }
        for &w in &self.loads_n {
            out.push(exact(w)?);
        }
        Ok(false)
    }

    /// The series of `n` nodes for R_x, area and sinkage, or `None` if a node fails or the
    /// tail is too large.
    fn series(
        &self,
        s: usize,
        n: usize,
        exact: &dyn Fn(f64) -> Result<Response, TerraError>,
    ) -> Option<[Vec<f64>; 3]> {
        let xs = nodes(n);
        let mut f = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        for (j, &x) in xs.iter().enumerate() {
            let r = exact(self.load_at(x)).ok()?;
            f[0][j] = r.rolling_resistance_n;
            f[1][j] = r.contact_area_m2;
            f[2][j] = r.sinkage_m;
        }
        let mut coef = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        for m in 0..3 {
            let scale = f[m].iter().fold(0.0f64, |a, v| a.max(v.abs()));
            for k in 0..n {
                let row = &self.dct[s][k * n..(k + 1) * n];
                let sum: f64 = row.iter().zip(&f[m]).map(|(c, v)| c * v).sum();
                coef[m][k] = sum * if k == 0 { 1.0 } else { 2.0 } / n as f64;
            }
            let tail = coef[m][n - 1].abs().max(coef[m][n - 2].abs());
            if !(tail <= TAIL_REL * scale) {
                return None;
            }
        }
        Some(coef)
    }
}
