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
//! Acceptance: a series of [`NODE_COUNTS`] nodes (12, then 16) is accepted when its last two
//! coefficients are below [`TAIL_REL`] (1e-7) of the largest value at the nodes, for R_x, the
//! contact area and the sinkage; the coefficients of these curves fall by about 7x per degree
//! (measured on the paper preset: 7.8e-8 at 12 nodes, 1.8e-9 at 14, 2.9e-11 at 16), so the
//! truncation error is a fraction of that tail, an order below the 1e-6 bound. A kink (the kc divisor switching from width to length) or a jump (an
//! `auto` mode change) inside the load range fails that test: the range is then cut into
//! [`PIECES`] equal pieces in ln W, each tried the same way, and the loads of a piece that
//! still fails are solved exactly. The claimed bound, relative error below 1e-6 at every load, is
//! measured by the tests on random soils and dense loads.

use crate::physics::terra::{solve_tire, TerraError};
use crate::physics::{ModelOptions, Soil, Tire};

/// Node counts of the series tried on a segment, in order.
pub const NODE_COUNTS: [usize; 2] = [12, 16];
/// A series is accepted when its last two coefficients are below this fraction of the largest
/// value at its nodes.
pub const TAIL_REL: f64 = 1e-7;
/// Where the whole range fails, it is cut into this many equal pieces in ln W, each tried
/// again (a kink or a jump then costs exact solves only in its own piece).
pub const PIECES: usize = 4;

/// One load's response (what the study needs of a tire).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Response {
    pub rolling_resistance_n: f64,
    pub contact_area_m2: f64,
    pub sinkage_m: f64,
}

/// A range of ln W with the loads inside it and the Chebyshev basis at them.
#[derive(Debug, Clone)]
struct Segment {
    ln_lo: f64,
    ln_hi: f64,
    /// Indices into [`LoadBasis::loads_n`].
    loads: Vec<usize>,
    /// `basis[s][i * n + k]`: T_k at the segment's load i, for `NODE_COUNTS[s]` nodes.
    basis: Vec<Vec<f64>>,
}

/// The Chebyshev bases at a fixed set of positive loads: the whole range and its pieces.
#[derive(Debug, Clone)]
pub struct LoadBasis {
    pub loads_n: Vec<f64>,
    whole: Segment,
    pieces: Vec<Segment>,
    /// `dct[s][k * n + j]`: cos(pi k (j + 1/2) / n), the node-to-coefficient transform.
    dct: Vec<Vec<f64>>,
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

impl Segment {
    fn new(loads_n: &[f64], ln_lo: f64, ln_hi: f64, loads: Vec<usize>) -> Segment {
        let basis = NODE_COUNTS
            .iter()
            .map(|&n| {
                let mut b = Vec::with_capacity(loads.len() * n);
                for &i in &loads {
                    cheb_row(Self::x_of(ln_lo, ln_hi, loads_n[i]), n, &mut b);
                }
                b
            })
            .collect();
        Segment {
            ln_lo,
            ln_hi,
            loads,
            basis,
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
}

impl LoadBasis {
    /// The bases at `loads_n` (each positive and finite).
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
        let whole = Segment::new(&loads_n, ln_lo, ln_hi, (0..loads_n.len()).collect());
        let width = (ln_hi - ln_lo) / PIECES as f64;
        let mut members = vec![Vec::new(); PIECES];
        for (i, &w) in loads_n.iter().enumerate() {
            let k = if width > 0.0 {
                (((w.ln() - ln_lo) / width) as usize).min(PIECES - 1)
            } else {
                0
            };
            members[k].push(i);
        }
        let pieces = members
            .into_iter()
            .enumerate()
            .map(|(k, m)| {
                let a = ln_lo + k as f64 * width;
                let b = if k + 1 == PIECES { ln_hi } else { a + width };
                Segment::new(&loads_n, a, b, m)
            })
            .collect();
        let dct = NODE_COUNTS
            .iter()
            .map(|&n| {
                let mut d = Vec::with_capacity(n * n);
                for k in 0..n {
                    for j in 0..n {
                        d.push(
                            (std::f64::consts::PI * k as f64 * (j as f64 + 0.5) / n as f64).cos(),
                        );
                    }
                }
                d
            })
            .collect();
        LoadBasis {
            loads_n,
            whole,
            pieces,
            dct,
        }
    }

    /// The responses at every load for one soil, and whether a series was used for all of
    /// them (false: some or all loads were solved exactly).
    pub fn responses(
        &self,
        tire: &Tire,
        soil: &Soil,
        options: &ModelOptions,
        ground_clearance_m: f64,
        out: &mut Vec<Response>,
    ) -> Result<bool, TerraError> {
        out.clear();
        out.resize(self.loads_n.len(), Response::default());
        let exact = |w: f64| -> Result<Response, TerraError> {
            let s = solve_tire(tire, soil, w, options, ground_clearance_m)?;
            Ok(Response {
                rolling_resistance_n: s.rolling_resistance_n,
                contact_area_m2: s.contact_area_m2,
                sinkage_m: s.sinkage_m,
            })
        };
        if self.fit(&self.whole, &exact, out) {
            return Ok(true);
        }
        let mut all = true;
        for seg in &self.pieces {
            if !self.fit(seg, &exact, out) {
                all = false;
                for &i in &seg.loads {
                    out[i] = exact(self.loads_n[i])?;
                }
            }
        }
        Ok(all)
    }

    /// Fills the segment's loads from an accepted series; false if none is accepted (or the
    /// segment has no more loads than nodes, when solving them is cheaper).
    fn fit(
        &self,
        seg: &Segment,
        exact: &dyn Fn(f64) -> Result<Response, TerraError>,
        out: &mut [Response],
    ) -> bool {
        if seg.ln_hi <= seg.ln_lo {
            return false;
        }
        for (s, &n) in NODE_COUNTS.iter().enumerate() {
            if n >= seg.loads.len() {
                return false;
            }
            let Some(coef) = self.series(seg, s, n, exact) else {
                continue;
            };
            let b = &seg.basis[s];
            for (row_i, &i) in seg.loads.iter().enumerate() {
                let row = &b[row_i * n..(row_i + 1) * n];
                let mut r = [0.0; 3];
                for (k, &t) in row.iter().enumerate() {
                    for (m, acc) in r.iter_mut().enumerate() {
                        *acc += coef[m][k] * t;
                    }
                }
                out[i] = Response {
                    rolling_resistance_n: r[0],
                    contact_area_m2: r[1],
                    sinkage_m: r[2],
                };
            }
            return true;
        }
        false
    }

    /// The series of `n` nodes on a segment for R_x, area and sinkage, or `None` if a node
    /// fails or the tail is too large.
    fn series(
        &self,
        seg: &Segment,
        s: usize,
        n: usize,
        exact: &dyn Fn(f64) -> Result<Response, TerraError>,
    ) -> Option<[Vec<f64>; 3]> {
        let xs = nodes(n);
        let mut f = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        for (j, &x) in xs.iter().enumerate() {
            let r = exact(seg.load_at(x)).ok()?;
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
