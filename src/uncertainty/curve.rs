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
//! Acceptance: a series of `NODE_COUNTS` nodes (12, then 16) is accepted when its last two
//! coefficients are below `TAIL_REL` (1e-7) of the largest value at the nodes, for R_x, the
//! contact area and the sinkage; the coefficients of these curves fall by about 7x per degree
//! (measured on the paper preset: 7.8e-8 at 12 nodes, 1.8e-9 at 14, 2.9e-11 at 16), so the
//! truncation error is a fraction of that tail, an order below the 1e-6 bound. A kink (the kc divisor switching from width to length) or a jump (an
//! `auto` mode change) inside the load range fails that test: the range is then cut into
//! `PIECES` equal pieces in ln W, each tried the same way; a piece that still fails is
//! halved, up to `HALVINGS` times, and only the loads of a smallest failing piece are solved
//! exactly. The claimed bound, relative error below 1e-6 at every load, is
//! measured by the tests on random soils and dense loads.

use crate::physics::terra::{solve_tire, TerraError};
use crate::physics::{ModelOptions, Soil, Tire};

/// Node counts of the series tried on a segment, in order.
pub(crate) const NODE_COUNTS: [usize; 2] = [12, 16];
/// A series is accepted when its last two coefficients are below this fraction of the largest
/// value at its nodes.
pub(crate) const TAIL_REL: f64 = 1e-7;
/// Where the whole range fails, it is cut into this many equal pieces in ln W, each tried
/// again (a kink or a jump then costs exact solves only in its own piece).
pub(crate) const PIECES: usize = 4;
/// A piece that still fails is halved in ln W, each half tried again, down to this many
/// levels of halving (pieces of 1/32 of the range); only the loads of a smallest piece that
/// fails (or of a piece with no more loads than nodes) are solved exactly.
pub(crate) const HALVINGS: usize = 3;

/// The most nodes of a series ([`NODE_COUNTS`]).
const MAX_NODES: usize = 16;
/// A series' coefficients for R_x, area and sinkage (the first n of each row used).
type Coefficients = [[f64; MAX_NODES]; 3];

/// [`eval_rows`] in 256-bit lanes where the CPU has AVX2 (detected at run time), else in
/// SSE2's 128-bit lanes. No fused multiply-add is used either way and the partial sums are
/// the same, so both give the same bits (the shards of a study may run on different CPUs).
fn eval_dispatch<const N: usize>(
    b: &[f64],
    loads: &[usize],
    coef: &Coefficients,
    out: &mut [Response],
) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        unsafe { eval_rows_avx2::<N>(b, loads, coef, out) };
        return;
    }
    eval_rows::<N>(b, loads, coef, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn eval_rows_avx2<const N: usize>(
    b: &[f64],
    loads: &[usize],
    coef: &Coefficients,
    out: &mut [Response],
) {
    eval_rows::<N>(b, loads, coef, out)
}

/// Evaluates a series of `N` coefficients at a segment's loads: `b` holds the basis rows (N
/// values each, in the order of `loads`). Four partial sums per value, so the loop runs in
/// SIMD lanes (N is a multiple of 4); the order of the sums is fixed, so results do not depend
/// on the machine beyond its f64 arithmetic.
#[inline(always)]
fn eval_rows<const N: usize>(
    b: &[f64],
    loads: &[usize],
    coef: &Coefficients,
    out: &mut [Response],
) {
    let mut c = [[0.0; N]; 3];
    for m in 0..3 {
        c[m].copy_from_slice(&coef[m][..N]);
    }
    for (row, &i) in b.chunks_exact(N).zip(loads) {
        let mut acc = [[0.0f64; 4]; 3];
        for k in (0..N).step_by(4) {
            for l in 0..4 {
                let t = row[k + l];
                acc[0][l] += c[0][k + l] * t;
                acc[1][l] += c[1][k + l] * t;
                acc[2][l] += c[2][k + l] * t;
            }
        }
        let sum = |a: [f64; 4]| (a[0] + a[1]) + (a[2] + a[3]);
        out[i] = Response {
            rolling_resistance_n: sum(acc[0]),
            contact_area_m2: sum(acc[1]),
            sinkage_m: sum(acc[2]),
        };
    }
}

/// One load's response (what the study needs of a tire).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Response {
    /// Rolling resistance, N.
    pub rolling_resistance_n: f64,
    /// Contact area, m^2.
    pub contact_area_m2: f64,
    /// Sinkage, m.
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
    /// The loads, N, all above 0.
    pub loads_n: Vec<f64>,
    whole: Segment,
    /// `pieces[l]`: the range cut into `PIECES << l` equal pieces in ln W (l = 0 to
    /// [`HALVINGS`]); piece k of level l is pieces 2k and 2k + 1 of level l + 1.
    pieces: Vec<Vec<Segment>>,
    /// `dct[s][k * n + j]`: cos(pi k (j + 1/2) / n), the node-to-coefficient transform.
    dct: Vec<Vec<f64>>,
    /// `nodes[s]`: the Chebyshev nodes of `NODE_COUNTS[s]` points in [-1, 1].
    nodes: Vec<Vec<f64>>,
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
        let pieces = (0..=HALVINGS)
            .map(|l| Self::cut(&loads_n, ln_lo, ln_hi, PIECES << l))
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
            nodes: NODE_COUNTS.iter().map(|&n| nodes(n)).collect(),
        }
    }

    /// The range cut into `count` equal pieces in ln W, each with its loads and bases.
    fn cut(loads_n: &[f64], ln_lo: f64, ln_hi: f64, count: usize) -> Vec<Segment> {
        let width = (ln_hi - ln_lo) / count as f64;
        let mut members = vec![Vec::new(); count];
        for (i, &w) in loads_n.iter().enumerate() {
            let k = if width > 0.0 {
                (((w.ln() - ln_lo) / width) as usize).min(count - 1)
            } else {
                0
            };
            members[k].push(i);
        }
        members
            .into_iter()
            .enumerate()
            .map(|(k, m)| {
                let a = ln_lo + k as f64 * width;
                let b = if k + 1 == count { ln_hi } else { a + width };
                Segment::new(loads_n, a, b, m)
            })
            .collect()
    }

    /// Fills piece k of level l: its series, else its halves, else exact solves. True if
    /// every load came from a series.
    fn fill(
        &self,
        l: usize,
        k: usize,
        exact: &dyn Fn(f64) -> Result<Response, TerraError>,
        out: &mut [Response],
    ) -> Result<bool, TerraError> {
        let seg = &self.pieces[l][k];
        if seg.loads.is_empty() || self.fit(seg, exact, out) {
            return Ok(true);
        }
        if l < HALVINGS && seg.loads.len() > 2 * NODE_COUNTS[0] {
            let a = self.fill(l + 1, 2 * k, exact, out)?;
            let b = self.fill(l + 1, 2 * k + 1, exact, out)?;
            return Ok(a && b);
        }
        for &i in &seg.loads {
            out[i] = exact(self.loads_n[i])?;
        }
        Ok(false)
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
        self.responses_into(tire, soil, options, ground_clearance_m, out)
    }

    /// [`LoadBasis::responses`] into a slice of exactly `loads_n.len()` entries (a part of a
    /// larger array: no copy).
    pub(crate) fn responses_into(
        &self,
        tire: &Tire,
        soil: &Soil,
        options: &ModelOptions,
        ground_clearance_m: f64,
        out: &mut [Response],
    ) -> Result<bool, TerraError> {
        assert_eq!(out.len(), self.loads_n.len(), "one response per load");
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
        for k in 0..PIECES {
            all &= self.fill(0, k, &exact, out)?;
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
            match n {
                12 => eval_dispatch::<12>(b, &seg.loads, &coef, out),
                16 => eval_dispatch::<16>(b, &seg.loads, &coef, out),
                _ => unreachable!("NODE_COUNTS are 12 and 16"),
            }
            return true;
        }
        false
    }

    /// The series of `n` nodes on a segment for R_x, area and sinkage (coefficients in the
    /// first `n` entries), or `None` if a node fails or the tail is too large.
    fn series(
        &self,
        seg: &Segment,
        s: usize,
        n: usize,
        exact: &dyn Fn(f64) -> Result<Response, TerraError>,
    ) -> Option<Coefficients> {
        let mut f = [[0.0; MAX_NODES]; 3];
        for (j, &x) in self.nodes[s].iter().enumerate() {
            let r = exact(seg.load_at(x)).ok()?;
            f[0][j] = r.rolling_resistance_n;
            f[1][j] = r.contact_area_m2;
            f[2][j] = r.sinkage_m;
        }
        let mut coef = [[0.0; MAX_NODES]; 3];
        for m in 0..3 {
            let scale = f[m][..n].iter().fold(0.0f64, |a, v| a.max(v.abs()));
            for k in 0..n {
                let row = &self.dct[s][k * n..(k + 1) * n];
                let sum: f64 = row.iter().zip(&f[m][..n]).map(|(c, v)| c * v).sum();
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

#[cfg(test)]
mod tests {
    use super::*;

    fn data<const N: usize>(rows: usize) -> (Vec<f64>, Vec<usize>, Coefficients) {
        let mut x = 0.37f64;
        let mut next = || {
            x = (x * 3.9 * (1.0 - x)).clamp(1e-3, 1.0 - 1e-3);
            x - 0.5
        };
        let b: Vec<f64> = (0..rows * N).map(|_| next()).collect();
        let mut c = [[0.0; MAX_NODES]; 3];
        for row in c.iter_mut() {
            for v in row.iter_mut().take(N) {
                *v = next() * 1e3;
            }
        }
        (b, (0..rows).rev().collect(), c)
    }

    fn check<const N: usize>() {
        let rows = 37;
        let (b, loads, c) = data::<N>(rows);
        let mut out = vec![Response::default(); rows];
        eval_rows::<N>(&b, &loads, &c, &mut out);
        for (r, &i) in loads.iter().enumerate() {
            let row = &b[r * N..(r + 1) * N];
            let want: [f64; 3] =
                std::array::from_fn(|m| row.iter().zip(&c[m]).map(|(t, k)| t * k).sum());
            let got = [
                out[i].rolling_resistance_n,
                out[i].contact_area_m2,
                out[i].sinkage_m,
            ];
            for m in 0..3 {
                assert!(
                    (got[m] - want[m]).abs() <= 1e-12 * 1e3 * N as f64,
                    "row {r} value {m}: {} vs {}",
                    got[m],
                    want[m]
                );
            }
        }
        // The dispatched (AVX2 where present) evaluation gives the same bits.
        let mut fast = vec![Response::default(); rows];
        eval_dispatch::<N>(&b, &loads, &c, &mut fast);
        for (a, f) in out.iter().zip(&fast) {
            assert_eq!(
                a.rolling_resistance_n.to_bits(),
                f.rolling_resistance_n.to_bits()
            );
            assert_eq!(a.contact_area_m2.to_bits(), f.contact_area_m2.to_bits());
            assert_eq!(a.sinkage_m.to_bits(), f.sinkage_m.to_bits());
        }
    }

    #[test]
    fn lane_evaluation_is_the_dot_product_and_the_same_bits_with_avx2() {
        check::<12>();
        check::<16>();
    }
}
