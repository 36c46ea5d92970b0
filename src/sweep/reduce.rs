//! Streaming results of a sweep: nothing is stored per pose, and nothing grows with the number
//! of poses (the front holds at most [`FRONT_COLUMNS`] poses, the heat maps at most
//! [`MAP_MAX_X`] x [`MAP_MAX_Y`] cells). Every result is a min, a max, a count, an exact integer
//! sum, a per-cell reduction or a set (the column Pareto front) with deterministic
//! tie-breaking (the smaller pose index wins), so shards merge to exactly the unsharded result
//! whatever the order of the work.
//!
//! [`Accum`] is the mergeable, serialisable state (a shard file holds one); [`ThreadAcc`] is its
//! hot, per-thread form.

use serde::{Deserialize, Serialize};

use super::grid::{PoseGrid, Shard};
use super::kernel::{Kernel, OuterBuf, STATUS_FAILED, STATUS_INTERFERING};
use crate::physics::PoseVar;

/// A value and the flat index of the pose that reaches it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Extreme {
    pub value: f64,
    pub index: u64,
}

/// Raw extreme for the hot loop: `index == u64::MAX` means none yet.
#[derive(Debug, Clone, Copy)]
struct Ext {
    value: f64,
    index: u64,
}

impl Ext {
    const NONE_MIN: Ext = Ext {
        value: f64::INFINITY,
        index: u64::MAX,
    };
    const NONE_MAX: Ext = Ext {
        value: f64::NEG_INFINITY,
        index: u64::MAX,
    };
    #[inline(always)]
    fn min(&mut self, v: f64, i: u64) {
        if v < self.value || (v == self.value && i < self.index) {
            self.value = v;
            self.index = i;
        }
    }
    #[inline(always)]
    fn max(&mut self, v: f64, i: u64) {
        if v > self.value || (v == self.value && i < self.index) {
            self.value = v;
            self.index = i;
        }
    }
    fn out(self) -> Option<Extreme> {
        (self.index != u64::MAX).then_some(Extreme {
            value: self.value,
            index: self.index,
        })
    }
}

fn merge_min(a: Option<Extreme>, b: Option<Extreme>) -> Option<Extreme> {
    match (a, b) {
        (Some(x), Some(y)) => Some(
            if y.value < x.value || (y.value == x.value && y.index < x.index) {
                y
            } else {
                x
            },
        ),
        (x, None) => x,
        (None, y) => y,
    }
}

fn merge_max(a: Option<Extreme>, b: Option<Extreme>) -> Option<Extreme> {
    match (a, b) {
        (Some(x), Some(y)) => Some(
            if y.value > x.value || (y.value == x.value && y.index < x.index) {
                y
            } else {
                x
            },
        ),
        (x, None) => x,
        (None, y) => y,
    }
}

const TWO_52: f64 = 4_503_599_627_370_496.0;

/// floor(u) for 0 <= u < 2^32, exactly, as the low bits of floor(u) + 2^52 (vectorises where a
/// float-to-integer cast does not).
#[inline(always)]
fn small_int(u: f64) -> u32 {
    (u.floor() + TWO_52).to_bits() as u32
}

/// R_x in whole mN (half up), for the exact integer sum; exact below 2^52 mN.
// max/min, not clamp: a NaN must land inside the range, not pass through.
#[allow(clippy::manual_clamp)]
#[inline(always)]
fn milli(rx_n: f64) -> u64 {
    let u = (rx_n * 1e3 + 0.5).max(0.0).min(TWO_52 - 1.0);
    (u.floor() + TWO_52).to_bits() - TWO_52.to_bits()
}

/// Lanes for whole-array minima: independent accumulators the compiler can keep in registers.
const LANES: usize = 8;

/// The least (or, with `better` = greater-than, the largest) value of `xs` in LANES
/// independent accumulators; NaN is never taken, and `none` is the result for no value.
#[inline(always)]
fn lanes_best(xs: &[f64], none: f64, better: impl Fn(f64, f64) -> bool) -> f64 {
    let pick = |x: f64, l: f64| if better(x, l) { x } else { l };
    let mut l = [none; LANES];
    let chunks = xs.chunks_exact(LANES);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..LANES {
            l[k] = pick(c[k], l[k]);
        }
    }
    for &x in rest {
        l[0] = pick(x, l[0]);
    }
    l.iter().fold(none, |a, &b| pick(b, a))
}

#[inline(always)]
fn lanes_min(xs: &[f64]) -> f64 {
    lanes_best(xs, f64::INFINITY, |x, l| x < l)
}

#[inline(always)]
fn lanes_max(xs: &[f64]) -> f64 {
    lanes_best(xs, f64::NEG_INFINITY, |x, l| x > l)
}

/// A histogram's hot form: slot 0 under, 1..=bins the bins, bins+1 over, four interleaved
/// copies so that runs of equal bins (neighbouring theta1) do not wait on each other's stores.
#[derive(Debug, Clone)]
struct FastHist {
    lo: f64,
    scale: f64,
    top: f64,
    /// Power-of-two sized, so that a masked slot needs no bounds check.
    counts: Box<[u64; HIST_CAP]>,
}

/// Room for four interleaved copies of `HIST_BINS + 2` slots.
const HIST_CAP: usize = 1024;
const _: () = assert!(4 * (HIST_BINS + 2) <= HIST_CAP);

impl FastHist {
    fn new(h: &Histogram) -> FastHist {
        let nb = h.counts.len();
        FastHist {
            lo: h.lo,
            scale: h.scale(),
            top: nb as f64,
            counts: {
                assert!(4 * (nb + 2) <= HIST_CAP, "{nb} histogram bins");
                Box::new([0; HIST_CAP])
            },
        }
    }

    #[inline(always)]
    fn slot_of(&self, x: f64) -> usize {
        // In [0, top + 1]; truncation puts [0, 1) in slot 0 (under), top + 1 in the overflow.
        ((x - self.lo) * self.scale + 1.0)
            .max(0.0)
            .min(self.top + 1.0) as usize
    }

    #[inline(always)]
    fn add(&mut self, x: f64, lane: usize) {
        let k = self.slot_of(x);
        self.counts[(4 * k + (lane & 3)) & (HIST_CAP - 1)] += 1;
    }

    /// The slot of `x` as [`Self::slot_of`] finds it, in a form that vectorises (the integer read
    /// from the bits of floor(u) + 2^52 rather than a saturating cast).
    // max/min, not clamp: a NaN must land in a slot, not index out of range.
    #[allow(clippy::manual_clamp)]
    #[inline(always)]
    fn slot_vec(&self, x: f64) -> u32 {
        small_int(
            ((x - self.lo) * self.scale + 1.0)
                .max(0.0)
                .min(self.top + 1.0),
        )
    }

    /// Counts the first `n` slots of `slots` (which it pads and truncates back to `n`).
    #[inline(always)]
    fn add_runs(&mut self, slots: &mut Vec<u32>, n: usize) {
        // Above this many bin changes in 64 poses, counting them one by one is cheaper.
        const SCATTER_ABOVE: u32 = 12;
        // Neighbouring theta1 mostly share a bin: count runs of equal slots (one update per
        // run, found from a bit mask of the places where the slot changes).
        slots.truncate(n);
        if n == 0 {
            return;
        }
        let last = slots[n - 1];
        let words = n.div_ceil(64);
        // change_masks reads one slot past the last whole word: pad with the last value.
        let padded = 64 * words + 1;
        slots.resize(padded, 0);
        slots[n..padded].fill(last);
        let counts = &mut *self.counts;
        let mut masks = [0u64; 64];
        let mut start = 0usize;
        let mut w0 = 0;
        while w0 < words {
            let nw = (words - w0).min(masks.len());
            change_masks(&slots[64 * w0..], &mut masks[..nw]);
            for (w, &m) in masks[..nw].iter().enumerate() {
                let mut m = m;
                let at = 64 * (w0 + w);
                if m.count_ones() > SCATTER_ABOVE && at + 64 <= n {
                    // Many short runs: count the word's poses one by one (four interleaved
                    // copies, so that neighbours do not wait on each other's stores), after
                    // closing the run that reaches into it.
                    if at > start {
                        counts[(4 * slots[at - 1] as usize) & (HIST_CAP - 1)] +=
                            (at - start) as u64;
                    }
                    for (b, &k) in slots[at..at + 64].iter().enumerate() {
                        counts[(4 * k as usize + (b & 3)) & (HIST_CAP - 1)] += 1;
                    }
                    start = at + 64;
                    continue;
                }
                while m != 0 {
                    // The slot changes between at + b and at + b + 1 (the padding never does).
                    let end = at + m.trailing_zeros() as usize + 1;
                    let k = slots[(end - 1).min(padded - 1)] as usize;
                    counts[(4 * k) & (HIST_CAP - 1)] += (end - start) as u64;
                    start = end;
                    m &= m - 1;
                }
            }
            w0 += nw;
        }
        counts[(4 * last as usize) & (HIST_CAP - 1)] += (n - start) as u64;
        slots.truncate(n);
    }

    fn into_histogram(self, mut h: Histogram) -> Histogram {
        let nb = h.counts.len();
        let sum = |k: usize| self.counts[4 * k..4 * k + 4].iter().sum::<u64>();
        h.under += sum(0);
        for b in 0..nb {
            h.counts[b] += sum(b + 1);
        }
        h.over += sum(nb + 1);
        h
    }
}

/// Bit b of `out[w]`: whether `slots[64 w + b] != slots[64 w + b + 1]`; `slots` must hold
/// `64 out.len() + 1` values.
#[inline(always)]
fn change_masks(slots: &[u32], out: &mut [u64]) {
    #[cfg(target_arch = "x86_64")]
    if super::kernel::cpu_has_avx2_cached() {
        // SAFETY: AVX2 is present (checked above).
        unsafe { change_masks_avx2(slots, out) };
        return;
    }
    for (w, o) in out.iter_mut().enumerate() {
        let s = &slots[64 * w..64 * w + 65];
        let mut m = 0u64;
        for b in 0..64 {
            m |= ((s[b] != s[b + 1]) as u64) << b;
        }
        *o = m;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn change_masks_avx2(slots: &[u32], out: &mut [u64]) {
    use std::arch::x86_64::*;
    assert!(slots.len() > 64 * out.len());
    let p = slots.as_ptr();
    for (w, o) in out.iter_mut().enumerate() {
        let mut m = 0u64;
        for g in 0..8 {
            let q = 64 * w + 8 * g;
            // SAFETY: q + 9 <= 64 w + 65 <= slots.len() (asserted).
            let a = _mm256_loadu_si256(p.add(q) as *const __m256i);
            let b = _mm256_loadu_si256(p.add(q + 1) as *const __m256i);
            let eq = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(a, b))) as u32;
            m |= ((!eq & 0xFF) as u64) << (8 * g);
        }
        *o = m;
    }
}

/// What one pass over a clean lane gives: minima of margin, R_x, the four loads, the
/// longitudinal and lateral margins; maxima of the first six; the R_x sum in mN; the slip,
/// skid and stable-and-mobile counts.
struct LaneStats {
    min: [f64; 8],
    max: [f64; 6],
    milli: u64,
    slip: u64,
    skid: u64,
    fine: u64,
}

/// [`LaneStats`] of the columns `[margin, rx, load 0..4, lon, lat]`, writing each of the six
/// histograms' slots into `slots` and lowering the worst-margin row (unless it is empty), in
/// separate passes that vectorise.
#[inline(always)]
fn lane_stats(
    fast: &[FastHist; 6],
    cols: &[&[f64]; 8],
    slots: &mut [Vec<u32>; 6],
    worst: &mut [f64],
) -> LaneStats {
    let min = std::array::from_fn(|q| lanes_min(cols[q]));
    let max = std::array::from_fn(|q| lanes_max(cols[q]));
    for ((h, row), xs) in fast.iter().zip(slots.iter_mut()).zip(cols) {
        for (k, &x) in row.iter_mut().zip(xs.iter()) {
            *k = h.slot_vec(x);
        }
    }
    for (a, &m) in worst.iter_mut().zip(cols[0]) {
        *a = a.min(m);
    }
    let milli_sum: u64 = cols[1].iter().map(|&r| milli(r)).sum();
    let (mut slip, mut skid, mut fine) = (0u64, 0u64, 0u64);
    for (&lo, &la) in cols[6].iter().zip(cols[7]) {
        let (a, b) = (lo < 1.0, la < 1.0);
        slip += a as u64;
        skid += b as u64;
        fine += (!a && !b) as u64;
    }
    LaneStats {
        min,
        max,
        milli: milli_sum,
        slip,
        skid,
        fine,
    }
}

/// [`lane_stats`] in one pass, eight poses per AVX-512 vector, with the same results: the
/// minima and maxima are exact whatever the grouping, and each slot, worst-margin cell, mN
/// value and count is computed by the same operations as the scalar code.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,bmi2,avx2,fma")]
unsafe fn lane_stats_avx512(
    fast: &[FastHist; 6],
    cols: &[&[f64]; 8],
    slots: &mut [Vec<u32>; 6],
    worst: &mut [f64],
) -> LaneStats {
    use std::arch::x86_64::*;
    let n = cols.iter().map(|c| c.len()).min().unwrap_or(0);
    let n = slots.iter().map(|s| s.len()).fold(n, usize::min);
    // An empty worst row: the caller lowers it itself (binned theta1).
    let do_worst = !worst.is_empty();
    assert!(!do_worst || worst.len() >= n);
    let full = n - n % 8;
    let inf = _mm512_set1_pd(f64::INFINITY);
    let ninf = _mm512_set1_pd(f64::NEG_INFINITY);
    let zero = _mm512_setzero_pd();
    let one = _mm512_set1_pd(1.0);
    let lo: [__m512d; 6] = std::array::from_fn(|q| _mm512_set1_pd(fast[q].lo));
    let scale: [__m512d; 6] = std::array::from_fn(|q| _mm512_set1_pd(fast[q].scale));
    let top1: [__m512d; 6] = std::array::from_fn(|q| _mm512_set1_pd(fast[q].top + 1.0));
    let two52 = _mm512_set1_pd(TWO_52);
    let two52_bits = _mm512_set1_epi64(TWO_52.to_bits() as i64);
    let thousand = _mm512_set1_pd(1e3);
    let half = _mm512_set1_pd(0.5);
    let milli_top = _mm512_set1_pd(TWO_52 - 1.0);
    let mut mn = [inf; 8];
    let mut mx = [ninf; 6];
    let mut msum = _mm512_setzero_si512();
    let (mut slip, mut skid, mut fine) = (0u64, 0u64, 0u64);
    let mut j = 0;
    while j < full {
        // SAFETY (loads and stores): j + 8 <= n <= every column's, row's and worst's length.
        let v: [__m512d; 8] = std::array::from_fn(|q| _mm512_loadu_pd(cols[q].as_ptr().add(j)));
        for q in 0..8 {
            // min(v, acc): acc where v is NaN, as `if v < acc { v } else { acc }`.
            mn[q] = _mm512_min_pd(v[q], mn[q]);
        }
        for q in 0..6 {
            mx[q] = _mm512_max_pd(v[q], mx[q]);
            // ((x - lo) * scale + 1).max(0).min(top + 1), floored: the scalar slot_vec.
            let u = _mm512_add_pd(_mm512_mul_pd(_mm512_sub_pd(v[q], lo[q]), scale[q]), one);
            let u = _mm512_min_pd(_mm512_max_pd(u, zero), top1[q]);
            let k = _mm512_cvttpd_epu32(u);
            _mm256_storeu_si256(slots[q].as_mut_ptr().add(j) as *mut __m256i, k);
        }
        if do_worst {
            let w = _mm512_loadu_pd(worst.as_ptr().add(j));
            // worst.min(m): worst where m is NaN.
            _mm512_storeu_pd(worst.as_mut_ptr().add(j), _mm512_min_pd(v[0], w));
        }
        let u = _mm512_add_pd(_mm512_mul_pd(v[1], thousand), half);
        let u = _mm512_min_pd(_mm512_max_pd(u, zero), milli_top);
        let f = _mm512_add_pd(_mm512_roundscale_pd::<0x09>(u), two52);
        msum = _mm512_add_epi64(msum, _mm512_sub_epi64(_mm512_castpd_si512(f), two52_bits));
        let a = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(v[6], one);
        let b = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(v[7], one);
        slip += a.count_ones() as u64;
        skid += b.count_ones() as u64;
        fine += (!(a | b)).count_ones() as u64;
        j += 8;
    }
    let lane = |v: __m512d| {
        let mut t = [0.0f64; 8];
        _mm512_storeu_pd(t.as_mut_ptr(), v);
        t
    };
    let mut lmn: [f64; 8] = std::array::from_fn(|q| lanes_min(&lane(mn[q])));
    let mut lmx: [f64; 6] = std::array::from_fn(|q| lanes_max(&lane(mx[q])));
    let mut ms = [0u64; 8];
    _mm512_storeu_si512(ms.as_mut_ptr() as *mut _, msum);
    let mut milli_sum: u64 = ms.iter().sum();
    for j in full..n {
        for q in 0..8 {
            let x = cols[q][j];
            lmn[q] = if x < lmn[q] { x } else { lmn[q] };
        }
        for q in 0..6 {
            let x = cols[q][j];
            lmx[q] = if x > lmx[q] { x } else { lmx[q] };
            slots[q][j] = fast[q].slot_vec(x);
        }
        if do_worst {
            worst[j] = worst[j].min(cols[0][j]);
        }
        milli_sum += milli(cols[1][j]);
        let (a, b) = (cols[6][j] < 1.0, cols[7][j] < 1.0);
        slip += a as u64;
        skid += b as u64;
        fine += (!a && !b) as u64;
    }
    LaneStats {
        min: lmn,
        max: lmx,
        milli: milli_sum,
        slip,
        skid,
        fine,
    }
}

/// A fixed-range histogram with under- and overflow counts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Histogram {
    pub quantity: String,
    pub lo: f64,
    pub hi: f64,
    pub counts: Vec<u64>,
    pub under: u64,
    pub over: u64,
}

impl Histogram {
    pub fn new(quantity: &str, lo: f64, hi: f64, bins: usize) -> Histogram {
        Histogram {
            quantity: quantity.into(),
            lo,
            hi: if hi > lo { hi } else { lo + 1.0 },
            counts: vec![0; bins],
            under: 0,
            over: 0,
        }
    }

    fn scale(&self) -> f64 {
        self.counts.len() as f64 / (self.hi - self.lo)
    }

    fn merge(&mut self, o: &Histogram) {
        for (a, b) in self.counts.iter_mut().zip(&o.counts) {
            *a += b;
        }
        self.under += o.under;
        self.over += o.over;
    }
}

/// A point of the Pareto front: low rolling resistance, high stability margin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrontPoint {
    pub rx_n: f64,
    pub margin_m: f64,
    pub index: u64,
}

/// Columns of the Pareto front: the R_x axis `[0, FRONT_COLUMNS * step)` is cut into this many
/// columns (the last one also takes everything above), and the front keeps at most one pose
/// per column.
pub const FRONT_COLUMNS: usize = 4096;

/// The column of a total rolling resistance.
#[inline(always)]
fn column_of(rx_n: f64, inv_step: f64) -> usize {
    ((rx_n * inv_step) as usize).min(FRONT_COLUMNS - 1)
}

/// The better representative of a column: larger margin, then smaller R_x, then smaller pose
/// index (a total order, so the choice does not depend on the order of the work).
#[inline(always)]
fn better(q: &FrontPoint, r: &FrontPoint) -> bool {
    q.margin_m > r.margin_m
        || (q.margin_m == r.margin_m
            && (q.rx_n < r.rx_n || (q.rx_n == r.rx_n && q.index < r.index)))
}

const NO_POINT: FrontPoint = FrontPoint {
    rx_n: f64::INFINITY,
    margin_m: f64::NEG_INFINITY,
    index: u64::MAX,
};

/// The front of column representatives: ascending columns, each kept only if its margin is
/// above every kept one before it (a representative of a lower column has a smaller R_x, so
/// one with no more margin is dominated).
fn front_of_columns<'p>(reps: impl Iterator<Item = &'p FrontPoint>) -> Vec<FrontPoint> {
    let mut out: Vec<FrontPoint> = Vec::new();
    for r in reps {
        if r.index == u64::MAX {
            continue;
        }
        if out.last().is_none_or(|l| r.margin_m > l.margin_m) {
            out.push(*r);
        }
    }
    out
}

/// The column front (an epsilon-Pareto archive in R_x) of any set of points.
pub fn column_front(points: &[FrontPoint], rx_step_n: f64) -> Vec<FrontPoint> {
    let inv = 1.0 / rx_step_n;
    let mut cols: std::collections::BTreeMap<usize, FrontPoint> = Default::default();
    for p in points {
        let c = column_of(p.rx_n, inv);
        let e = cols.entry(c).or_insert(NO_POINT);
        if better(p, e) {
            *e = *p;
        }
    }
    front_of_columns(cols.values())
}

/// The hot form of the column front.
#[derive(Debug, Clone)]
struct Front {
    inv_step: f64,
    /// Best pose of each column.
    rep: Vec<FrontPoint>,
    /// Largest representative margin of the columns below (non-decreasing).
    below: Vec<f64>,
    /// `max(below[c], rep[c].margin_m)`: a pose of column c with less margin changes nothing.
    gate: Vec<f64>,
}

impl Front {
    fn new(rx_step_n: f64) -> Front {
        Front {
            inv_step: 1.0 / rx_step_n,
            rep: vec![NO_POINT; FRONT_COLUMNS],
            below: vec![f64::NEG_INFINITY; FRONT_COLUMNS],
            gate: vec![f64::NEG_INFINITY; FRONT_COLUMNS],
        }
    }

    #[inline(always)]
    fn insert(&mut self, q: FrontPoint) {
        let c = column_of(q.rx_n, self.inv_step);
        // A pose dominated by a lower column's representative is never on the front, and
        // one with less margin than its column's representative never represents it.
        if !(q.margin_m >= self.gate[c]) || !better(&q, &self.rep[c]) {
            return;
        }
        let m = q.margin_m;
        self.rep[c] = q;
        if self.gate[c] < m {
            self.gate[c] = m;
        }
        for k in c + 1..FRONT_COLUMNS {
            if self.below[k] >= m {
                break;
            }
            self.below[k] = m;
            if self.gate[k] < m {
                self.gate[k] = m;
            }
        }
    }

    fn points(&self) -> Vec<FrontPoint> {
        front_of_columns(self.rep.iter())
    }
}

/// Most heat-map cells along theta1 (x) and along theta3 or ext (y): a finer grid puts
/// `factor` consecutive grid values in one cell, so the maps' memory does not grow with the grid.
pub const MAP_MAX_X: usize = 512;
pub const MAP_MAX_Y: usize = 256;

/// How a grid axis of `n` values maps onto map cells: `factor` consecutive values per cell
/// (the last cell may hold fewer), `factor` the least that keeps the cells within `max`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Binning {
    pub n: usize,
    pub factor: usize,
    pub cells: usize,
}

impl Binning {
    pub fn new(n: usize, max: usize) -> Binning {
        let factor = n.div_ceil(max.max(1)).max(1);
        Binning {
            n,
            factor,
            cells: n.div_ceil(factor),
        }
    }

    #[inline(always)]
    pub fn cell(&self, i: usize) -> usize {
        i / self.factor
    }

    /// Grid indices of cell `c`.
    pub fn range(&self, c: usize) -> std::ops::Range<usize> {
        c * self.factor..((c + 1) * self.factor).min(self.n)
    }
}

/// A 2-D map over two grid axes (row-major, `x` fastest); `None` where no pose counts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Map2 {
    pub quantity: String,
    pub x_var: PoseVar,
    pub y_var: PoseVar,
    /// Cells along x and y.
    pub nx: usize,
    pub ny: usize,
    pub x_bins: Binning,
    pub y_bins: Binning,
    /// What the other variables are: a reduction ("min over ...") or a slice ("at ...");
    /// where a cell holds several grid values, the margin maps keep the least and the R_x map
    /// the largest of them.
    pub over: String,
    pub cells: Vec<Option<f64>>,
}

/// A 2-D count map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CountMap2 {
    pub x_var: PoseVar,
    pub y_var: PoseVar,
    pub nx: usize,
    pub ny: usize,
    pub x_bins: Binning,
    pub y_bins: Binning,
    pub rollover: Vec<u64>,
    pub evaluated: Vec<u64>,
}

/// Where the slices of the heat maps are taken: outer axis index fixed for each outer axis
/// (theta3 free in the theta1 x theta3 slice).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SliceSpec {
    pub fixed: Vec<(PoseVar, u32)>,
}

/// Mergeable sweep state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Accum {
    pub grid_fingerprint: String,
    /// Outer-tuple ranges covered, sorted; a full sweep is `[(0, n_outer)]`.
    pub covered: Vec<(u64, u64)>,
    pub poses_total: u64,
    pub poses_interfering: u64,
    pub poses_evaluated: u64,
    pub poses_failed: u64,
    pub poses_rollover: u64,
    pub poses_liftoff: u64,
    pub poses_longitudinal_slip: u64,
    pub poses_lateral_skid: u64,
    /// Poses rollover-free and below no margin... (stable and mobile): in equilibrium,
    /// longitudinal and lateral margins >= 1.
    pub poses_stable_and_mobile: u64,
    pub pair_hits: Vec<u64>,
    pub wheel_min_load: [Option<Extreme>; 4],
    pub wheel_max_load: [Option<Extreme>; 4],
    pub margin_min: Option<Extreme>,
    pub margin_max: Option<Extreme>,
    pub rx_min: Option<Extreme>,
    pub rx_max: Option<Extreme>,
    pub longitudinal_min: Option<Extreme>,
    pub lateral_min: Option<Extreme>,
    /// Sum of total R_x over poses in equilibrium, in mN (exact integer arithmetic).
    pub rx_sum_mn: u128,
    pub hist_margin: Histogram,
    pub hist_rx: Histogram,
    pub hist_load: [Histogram; 4],
    /// The Pareto front of total R_x against margin, one pose at most per R_x column of this
    /// width (see [`column_front`]).
    pub front_rx_step_n: f64,
    pub front: Vec<FrontPoint>,
    pub worst_margin: Map2,
    pub slice_margin: Map2,
    pub slice_rx: Map2,
    pub rollover_map: CountMap2,
    pub slice: SliceSpec,
}

/// Per-thread hot state.
pub struct ThreadAcc {
    c: [u64; 9],
    pair_hits: Vec<u64>,
    wmin: [Ext; 4],
    wmax: [Ext; 4],
    mmin: Ext,
    mmax: Ext,
    rmin: Ext,
    rmax: Ext,
    lmin: Ext,
    latmin: Ext,
    rx_sum_mn: u128,
    hist_margin: Histogram,
    hist_rx: Histogram,
    hist_load: [Histogram; 4],
    /// Hot forms of: margin, rx, the four loads.
    fast: [FastHist; 6],
    front: Front,
    front_rx_step_n: f64,
    worst: Vec<f64>,
    slice_margin: Vec<f64>,
    slice_rx: Vec<f64>,
    roll: Vec<u64>,
    eval: Vec<u64>,
    covered: Vec<(u64, u64)>,
    // Geometry of the maps.
    t3_axis: usize,
    ext_axis: usize,
    n1: usize,
    /// Map binning: theta1, theta3, ext.
    b1: Binning,
    b3: Binning,
    be: Binning,
    slice_fixed: Vec<(usize, u32)>,
    idx: Vec<u32>,
    avx2: bool,
    avx512: bool,
    /// Histogram slots of one lane, per histogram (the fused pass of `add_clean`).
    slot_rows: [Vec<u32>; 6],
    /// Pareto candidates of one outer tuple (theta1 indices).
    cand: Vec<u32>,
}

/// Layout shared by every accumulator of one sweep.
pub struct Layout {
    pub fingerprint: String,
    pub n_pairs: usize,
    /// Histogram ranges: margin, total R_x, each wheel's load (see [`Layout::fit_ranges`]).
    pub margin_range: (f64, f64),
    pub rx_range: (f64, f64),
    pub load_range: [(f64, f64); 4],
    /// One tire's R_x under the whole weight: the front's R_x columns span `[0, rx_hi)`.
    pub rx_hi: f64,
    pub slice: SliceSpec,
    /// Most map cells along x and y (default [`MAP_MAX_X`], [`MAP_MAX_Y`]).
    pub map_max: (usize, usize),
}

pub const HIST_BINS: usize = 200;

impl Layout {
    /// `slice_at`: the pose whose outer values fix the slices (ext is set to its maximum).
    pub fn new(kernel: &Kernel, slice_at: &crate::physics::Pose) -> Layout {
        let grid = kernel.grid;
        let m_hi = kernel.max_margin_m();
        let rx_hi = kernel
            .tables
            .iter()
            .filter_map(|t| t.response(kernel.normal_n).ok())
            .map(|s| s.rolling_resistance_n)
            .fold(0.0, f64::max);
        let fixed = grid
            .outer
            .iter()
            .filter(|a| a.var != PoseVar::Theta3)
            .map(|a| {
                let i = if a.var == PoseVar::Ext {
                    a.values.len() - 1
                } else {
                    PoseGrid::nearest(a, slice_at.get(a.var))
                };
                (a.var, i as u32)
            })
            .collect();
        Layout {
            fingerprint: fingerprint(grid),
            n_pairs: kernel.interference.n_pairs(),
            margin_range: (-m_hi, m_hi),
            rx_range: (0.0, if rx_hi > 0.0 { rx_hi } else { 1.0 }),
            load_range: [(0.0, kernel.normal_n); 4],
            rx_hi: if rx_hi > 0.0 { rx_hi } else { 1.0 },
            slice: SliceSpec { fixed },
            map_max: (MAP_MAX_X, MAP_MAX_Y),
        }
    }

    /// Narrows the histogram ranges to what the poses use, from a sweep of `probe` (the same
    /// machine on a coarse grid): each range becomes the probe's least and largest value widened
    /// by a quarter of their spread on both sides, kept within the bounds every pose obeys
    /// (loads and R_x not below zero, loads not above the weight, margins not above the
    /// support polygon's inradius). Poses outside still count, in the under- and overflow bins.
    /// The probe is a function of the scenario and the grid only, so every shard of a sweep
    /// gets the same ranges. Without a probe pose in equilibrium the bounds stay as they are.
    pub fn fit_ranges(&mut self, probe: &Kernel) {
        let n1 = probe.grid.n_theta1();
        let mut lo = [f64::INFINITY; 6];
        let mut hi = [f64::NEG_INFINITY; 6];
        let mut s = probe.scratch();
        for o in 0..probe.grid.n_outer() {
            let b = probe.outer(o, &mut s);
            for j in 0..n1 {
                if b.status[j] != 0 {
                    continue;
                }
                // The margin histogram counts rollover poses too; the others do not.
                let vals = [
                    b.margin_m[j],
                    b.rx_n[j],
                    b.load_n[0][j],
                    b.load_n[1][j],
                    b.load_n[2][j],
                    b.load_n[3][j],
                ];
                let n = if b.rollover[j] { 1 } else { 6 };
                for q in 0..n {
                    if vals[q].is_finite() {
                        lo[q] = lo[q].min(vals[q]);
                        hi[q] = hi[q].max(vals[q]);
                    }
                }
            }
        }
        let widen = |q: usize, floor: f64, ceil: f64, current: (f64, f64)| {
            if !(lo[q].is_finite() && hi[q].is_finite()) {
                return current;
            }
            let pad = 0.25 * (hi[q] - lo[q]) + 1e-9 * hi[q].abs().max(lo[q].abs()).max(1e-9);
            let (a, b) = ((lo[q] - pad).max(floor), (hi[q] + pad).min(ceil));
            if b > a {
                (a, b)
            } else {
                current
            }
        };
        self.margin_range = widen(0, f64::NEG_INFINITY, self.margin_range.1, self.margin_range);
        self.rx_range = widen(1, 0.0, f64::INFINITY, self.rx_range);
        let w = probe.normal_n;
        for i in 0..4 {
            self.load_range[i] = widen(2 + i, 0.0, w, self.load_range[i]);
        }
    }
}

/// The probe grid of [`Layout::fit_ranges`]: 5 deg and 0.5 m, or the sweep's own steps if
/// coarser.
pub fn probe_spec(spec: super::grid::GridSpec) -> super::grid::GridSpec {
    super::grid::GridSpec {
        step_deg: spec.step_deg.max(5.0),
        ext_step_m: spec.ext_step_m.max(0.5),
    }
}

/// A string that two sweeps share only if they ran on the same grid and machine layout.
pub fn fingerprint(grid: &PoseGrid) -> String {
    let mut s = format!(
        "step_deg={} ext_step_m={} theta1:{}[{},{}]",
        grid.spec.step_deg,
        grid.spec.ext_step_m,
        grid.n_theta1(),
        grid.theta1.values[0],
        grid.theta1.values[grid.n_theta1() - 1]
    );
    for a in &grid.outer {
        s += &format!(
            " {}:{}[{},{}]",
            a.var.field_name(),
            a.values.len(),
            a.values[0],
            a.values[a.values.len() - 1]
        );
    }
    s
}

impl ThreadAcc {
    pub fn new(grid: &PoseGrid, layout: &Layout) -> ThreadAcc {
        let hm = Histogram::new(
            "stability margin (m)",
            layout.margin_range.0,
            layout.margin_range.1,
            HIST_BINS,
        );
        let hr = Histogram::new(
            "total rolling resistance (N)",
            layout.rx_range.0,
            layout.rx_range.1,
            HIST_BINS,
        );
        let hl: [Histogram; 4] = std::array::from_fn(|i| {
            Histogram::new(
                &format!("{} load (N)", crate::physics::WheelId::ALL[i].name()),
                layout.load_range[i].0,
                layout.load_range[i].1,
                HIST_BINS,
            )
        });
        let fast = [
            FastHist::new(&hm),
            FastHist::new(&hr),
            FastHist::new(&hl[0]),
            FastHist::new(&hl[1]),
            FastHist::new(&hl[2]),
            FastHist::new(&hl[3]),
        ];
        let (t3_axis, a3) = grid.outer_axis(PoseVar::Theta3).expect("theta3 axis");
        let (ext_axis, ae) = grid.outer_axis(PoseVar::Ext).expect("ext axis");
        let (n1, n3, ne) = (grid.n_theta1(), a3.values.len(), ae.values.len());
        let (b1, b3, be) = (
            Binning::new(n1, layout.map_max.0),
            Binning::new(n3, layout.map_max.1),
            Binning::new(ne, layout.map_max.1),
        );
        let slice_fixed = layout
            .slice
            .fixed
            .iter()
            .map(|(v, i)| (grid.outer_axis(*v).map(|a| a.0).unwrap_or(0), *i))
            .collect();
        ThreadAcc {
            c: [0; 9],
            pair_hits: vec![0; layout.n_pairs],
            wmin: [Ext::NONE_MIN; 4],
            wmax: [Ext::NONE_MAX; 4],
            mmin: Ext::NONE_MIN,
            mmax: Ext::NONE_MAX,
            rmin: Ext::NONE_MIN,
            rmax: Ext::NONE_MAX,
            lmin: Ext::NONE_MIN,
            latmin: Ext::NONE_MIN,
            rx_sum_mn: 0,
            hist_margin: hm,
            hist_rx: hr,
            hist_load: hl,
            fast,
            front: Front::new(layout.rx_hi / FRONT_COLUMNS as f64),
            front_rx_step_n: layout.rx_hi / FRONT_COLUMNS as f64,
            worst: vec![f64::INFINITY; b1.cells * b3.cells],
            slice_margin: vec![f64::NAN; b1.cells * b3.cells],
            slice_rx: vec![f64::NAN; b1.cells * b3.cells],
            roll: vec![0; b3.cells * be.cells],
            eval: vec![0; b3.cells * be.cells],
            covered: Vec::new(),
            t3_axis,
            ext_axis,
            n1,
            b1,
            b3,
            be,
            slice_fixed,
            idx: vec![0; grid.outer.len()],
            avx2: super::kernel::cpu_has_avx2(),
            avx512: super::kernel::cpu_has_avx512(),
            slot_rows: std::array::from_fn(|_| Vec::with_capacity(n1 + 65)),
            cand: Vec::with_capacity(n1 + 1),
        }
    }

    /// Notes that outer tuples `[a, b)` were swept by this accumulator.
    pub fn cover(&mut self, a: u64, b: u64) {
        if let Some(last) = self.covered.last_mut() {
            if last.1 == a {
                last.1 = b;
                return;
            }
        }
        self.covered.push((a, b));
    }

    #[inline(always)]
    fn front_candidate(&mut self, rx: f64, margin: f64, index: u64) {
        self.front.insert(FrontPoint {
            rx_n: rx,
            margin_m: margin,
            index,
        });
    }

    /// Folds one outer tuple's results in.
    pub fn add(&mut self, grid: &PoseGrid, buf: &OuterBuf) {
        for &(p, c) in &buf.pair_hits {
            self.pair_hits[p] += c as u64;
        }
        grid.outer_indices(buf.outer_index, &mut self.idx);
        let i3 = self.idx[self.t3_axis] as usize;
        let ie = self.idx[self.ext_axis] as usize;
        let in_slice = self.slice_fixed.iter().all(|&(a, i)| self.idx[a] == i);
        let clean = buf.clean;
        if clean {
            #[cfg(target_arch = "x86_64")]
            if self.avx512 {
                // SAFETY: the CPU was checked for AVX-512 when the accumulator was made.
                unsafe { self.add_clean_avx512(buf, i3, ie, in_slice) };
                return;
            }
            #[cfg(target_arch = "x86_64")]
            if self.avx2 {
                // SAFETY: the CPU was checked for AVX2 and FMA when the accumulator was made.
                unsafe { self.add_clean_avx2(buf, i3, ie, in_slice) };
                return;
            }
            self.add_clean(buf, i3, ie, in_slice);
        } else {
            self.add_each(buf, i3, ie, in_slice);
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,bmi2,avx2,fma")]
    unsafe fn add_clean_avx512(&mut self, buf: &OuterBuf, i3: usize, ie: usize, in_slice: bool) {
        self.add_clean(buf, i3, ie, in_slice)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn add_clean_avx2(&mut self, buf: &OuterBuf, i3: usize, ie: usize, in_slice: bool) {
        self.add_clean(buf, i3, ie, in_slice)
    }

    /// The common case, every pose evaluated and in equilibrium: whole-array reductions.
    // max/min, not clamp, in the Pareto pre-filter: a NaN must stay in range.
    #[allow(clippy::manual_clamp)]
    #[inline(always)]
    fn add_clean(&mut self, buf: &OuterBuf, i3: usize, ie: usize, in_slice: bool) {
        let n1 = self.n1;
        let base = buf.outer_index * n1 as u64;
        let margin = &buf.margin_m[..n1];
        let rx = &buf.rx_n[..n1];
        let (lon, lat) = (&buf.longitudinal[..n1], &buf.lateral[..n1]);
        let [l0, l1, l2, l3] = &buf.load_n;
        let ld = [&l0[..n1], &l1[..n1], &l2[..n1], &l3[..n1]];
        self.c[0] += n1 as u64;
        self.c[2] += n1 as u64;
        self.c[5] += buf.contact[..n1].iter().filter(|&&c| c != 0b1111).count() as u64;
        let mut slots = std::mem::take(&mut self.slot_rows);
        for row in slots.iter_mut() {
            row.resize(n1, 0);
        }
        let cols: [&[f64]; 8] = [margin, rx, ld[0], ld[1], ld[2], ld[3], lon, lat];
        let (cx, row) = (self.b1.cells, self.b3.cell(i3));
        // One cell per theta1 (the worst-margin row is lowered in the pass), or binned after.
        let direct = self.b1.factor == 1;
        let worst: &mut [f64] = if direct {
            &mut self.worst[row * cx..(row + 1) * cx]
        } else {
            &mut []
        };
        #[cfg(target_arch = "x86_64")]
        let st = if self.avx512 {
            // SAFETY: the CPU was checked for AVX-512 when the accumulator was made.
            unsafe { lane_stats_avx512(&self.fast, &cols, &mut slots, worst) }
        } else {
            lane_stats(&self.fast, &cols, &mut slots, worst)
        };
        #[cfg(not(target_arch = "x86_64"))]
        let st = lane_stats(&self.fast, &cols, &mut slots, worst);
        if !direct {
            let worst = &mut self.worst[row * cx..(row + 1) * cx];
            for (j, &m) in margin.iter().enumerate() {
                let a = &mut worst[self.b1.cell(j)];
                *a = a.min(m);
            }
        }
        let (lane_min, lane_max) = (st.min, st.max);
        // On a tie the smaller pose index wins (a worker's chunks come in increasing order,
        // but the rule does not depend on it).
        let lower = |e: &mut Ext, m: f64, xs: &[f64]| {
            // (An infinite m is no value: a lane of NaN, such as the lateral margin on level
            // ground.)
            if m < e.value || (m == e.value && base < e.index && m.is_finite()) {
                if let Some(j) = xs.iter().position(|&x| x == m) {
                    e.min(m, base + j as u64);
                }
            }
        };
        let raise = |e: &mut Ext, m: f64, xs: &[f64]| {
            if m > e.value || (m == e.value && base < e.index && m.is_finite()) {
                if let Some(j) = xs.iter().position(|&x| x == m) {
                    e.max(m, base + j as u64);
                }
            }
        };
        lower(&mut self.mmin, lane_min[0], cols[0]);
        raise(&mut self.mmax, lane_max[0], cols[0]);
        lower(&mut self.rmin, lane_min[1], cols[1]);
        raise(&mut self.rmax, lane_max[1], cols[1]);
        for w in 0..4 {
            lower(&mut self.wmin[w], lane_min[2 + w], cols[2 + w]);
            raise(&mut self.wmax[w], lane_max[2 + w], cols[2 + w]);
        }
        lower(&mut self.lmin, lane_min[6], cols[6]);
        lower(&mut self.latmin, lane_min[7], cols[7]);
        for (h, row) in self.fast.iter_mut().zip(slots.iter_mut()) {
            h.add_runs(row, n1);
        }
        self.slot_rows = slots;
        if in_slice {
            for (j, (&m, &r)) in margin.iter().zip(rx).enumerate() {
                self.slice_cell(row * cx + self.b1.cell(j), m, r);
            }
        }
        self.rx_sum_mn += st.milli as u128;
        self.c[6] += st.slip;
        self.c[7] += st.skid;
        self.c[8] += st.fine;
        // Pareto: a pose of column c can change the front only with a margin of at least
        // gate[c], so when the lane's largest margin is under every gate of the columns its
        // R_x spans, no pose of it can (the common case once the front has formed). Otherwise
        // first the poses that pass the gate as it stands (branch-free, into a list), then
        // those in pose order through `insert`, which checks again against the gate as raised
        // by the earlier ones (gates only rise, so this admits exactly the poses a one-by-one
        // pass would).
        let (lane_rx_min, lane_rx_max, lane_margin_max) = (lane_min[1], lane_max[1], lane_max[0]);
        let (c_min, c_max) = (
            column_of(lane_rx_min, self.front.inv_step),
            column_of(lane_rx_max, self.front.inv_step),
        );
        let gate_min = self.front.gate[c_min..=c_max.max(c_min)]
            .iter()
            .fold(f64::INFINITY, |a, &g| if g < a { g } else { a });
        if lane_margin_max >= gate_min {
            let mut cand = std::mem::take(&mut self.cand);
            cand.resize(n1 + 1, 0);
            let mut nc = 0usize;
            {
                let (gate, inv) = (&self.front.gate[..FRONT_COLUMNS], self.front.inv_step);
                for j in 0..n1 {
                    let k =
                        small_int((rx[j] * inv).max(0.0).min((FRONT_COLUMNS - 1) as f64)) as usize;
                    cand[nc] = j as u32;
                    nc += (margin[j] >= gate[k & (FRONT_COLUMNS - 1)]) as usize;
                }
            }
            for &j in &cand[..nc] {
                let j = j as usize;
                self.front_candidate(rx[j], margin[j], base + j as u64);
            }
            self.cand = cand;
        }
        let cell = self.b3.cell(i3) + self.b3.cells * self.be.cell(ie);
        self.eval[cell] += n1 as u64;
    }

    /// A slice cell takes the least margin and the largest R_x of its poses (one pose, unless
    /// the cell holds several grid values).
    #[inline(always)]
    fn slice_cell(&mut self, cell: usize, margin: f64, rx: f64) {
        let (m, r) = (&mut self.slice_margin[cell], &mut self.slice_rx[cell]);
        *m = if m.is_nan() { margin } else { m.min(margin) };
        *r = if r.is_nan() { rx } else { r.max(rx) };
    }

    /// Pose by pose, for outer tuples with interference, failures or rollover.
    fn add_each(&mut self, buf: &OuterBuf, i3: usize, ie: usize, in_slice: bool) {
        let n1 = self.n1;
        let base = buf.outer_index * n1 as u64;
        let mut roll = 0u64;
        let mut eval = 0u64;
        self.c[0] += n1 as u64;
        for j in 0..n1 {
            let st = buf.status[j];
            if st == STATUS_INTERFERING {
                self.c[1] += 1;
                continue;
            }
            self.c[2] += 1;
            if st == STATUS_FAILED {
                self.c[3] += 1;
                continue;
            }
            eval += 1;
            let index = base + j as u64;
            let margin = buf.margin_m[j];
            let rx = buf.rx_n[j];
            self.fast[0].add(margin, j);
            self.mmin.min(margin, index);
            self.mmax.max(margin, index);
            let cell = self.b3.cell(i3) * self.b1.cells + self.b1.cell(j);
            if margin < self.worst[cell] {
                self.worst[cell] = margin;
            }
            if in_slice {
                self.slice_cell(cell, margin, rx);
            }
            if buf.rollover[j] {
                self.c[4] += 1;
                roll += 1;
                continue;
            }
            if buf.contact[j] != 0b1111 {
                self.c[5] += 1;
            }
            for w in 0..4 {
                let l = buf.load_n[w][j];
                self.wmin[w].min(l, index);
                self.wmax[w].max(l, index);
                self.fast[2 + w].add(l, j);
            }
            self.rmin.min(rx, index);
            self.rmax.max(rx, index);
            self.fast[1].add(rx, j);
            self.rx_sum_mn += milli(rx) as u128;
            let (lon, lat) = (buf.longitudinal[j], buf.lateral[j]);
            let lon_ok = !(lon < 1.0);
            let lat_ok = !(lat < 1.0);
            if !lon.is_nan() {
                self.lmin.min(lon, index);
            }
            if !lat.is_nan() {
                self.latmin.min(lat, index);
            }
            self.c[6] += !lon_ok as u64;
            self.c[7] += !lat_ok as u64;
            self.c[8] += (lon_ok && lat_ok) as u64;
            self.front_candidate(rx, margin, index);
        }
        let cell = self.b3.cell(i3) + self.b3.cells * self.be.cell(ie);
        self.roll[cell] += roll;
        self.eval[cell] += eval;
    }

    /// The mergeable form.
    pub fn finish(self, grid: &PoseGrid, layout: &Layout) -> Accum {
        let fast = self.fast.clone();
        let opt = |v: Vec<f64>, inf: bool| -> Vec<Option<f64>> {
            v.into_iter()
                .map(|x| (!(x.is_nan() || (inf && x.is_infinite()))).then_some(x))
                .collect()
        };
        let slice_desc = layout
            .slice
            .fixed
            .iter()
            .map(|(v, i)| {
                let (_, a) = grid.outer_axis(*v).expect("axis");
                let x = a.values[*i as usize];
                let x = if v.is_angle() { x.to_degrees() } else { x };
                format!("{} = {x:.4}", v.field_name())
            })
            .collect::<Vec<_>>()
            .join(", ");
        let map = |q: &str, over: String, cells| Map2 {
            quantity: q.into(),
            x_var: PoseVar::Theta1,
            y_var: PoseVar::Theta3,
            nx: self.b1.cells,
            ny: self.b3.cells,
            x_bins: self.b1,
            y_bins: self.b3,
            over,
            cells,
        };
        Accum {
            grid_fingerprint: layout.fingerprint.clone(),
            covered: self.covered,
            poses_total: self.c[0],
            poses_interfering: self.c[1],
            poses_evaluated: self.c[2],
            poses_failed: self.c[3],
            poses_rollover: self.c[4],
            poses_liftoff: self.c[5],
            poses_longitudinal_slip: self.c[6],
            poses_lateral_skid: self.c[7],
            poses_stable_and_mobile: self.c[8],
            pair_hits: self.pair_hits,
            wheel_min_load: self.wmin.map(Ext::out),
            wheel_max_load: self.wmax.map(Ext::out),
            margin_min: self.mmin.out(),
            margin_max: self.mmax.out(),
            rx_min: self.rmin.out(),
            rx_max: self.rmax.out(),
            longitudinal_min: self.lmin.out(),
            lateral_min: self.latmin.out(),
            rx_sum_mn: self.rx_sum_mn,
            hist_margin: fast[0].clone().into_histogram(self.hist_margin),
            hist_rx: fast[1].clone().into_histogram(self.hist_rx),
            hist_load: {
                let [a, b, c, d] = self.hist_load;
                [
                    fast[2].clone().into_histogram(a),
                    fast[3].clone().into_histogram(b),
                    fast[4].clone().into_histogram(c),
                    fast[5].clone().into_histogram(d),
                ]
            },
            front_rx_step_n: self.front_rx_step_n,
            front: self.front.points(),
            worst_margin: map(
                "worst stability margin (m)",
                "min over the other variables".into(),
                opt(self.worst, true),
            ),
            slice_margin: map(
                "stability margin (m)",
                format!("at {slice_desc}"),
                opt(self.slice_margin, false),
            ),
            slice_rx: map(
                "total rolling resistance (N)",
                format!("at {slice_desc}"),
                opt(self.slice_rx, false),
            ),
            rollover_map: CountMap2 {
                x_var: PoseVar::Theta3,
                y_var: PoseVar::Ext,
                nx: self.b3.cells,
                ny: self.be.cells,
                x_bins: self.b3,
                y_bins: self.be,
                rollover: self.roll,
                evaluated: self.eval,
            },
            slice: layout.slice.clone(),
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MergeError {
    #[error("shard files come from different grids or machines:\n  {a}\n  {b}")]
    DifferentGrids { a: String, b: String },
    #[error("shards overlap: outer tuples {0}..{1} are covered twice")]
    Overlap(u64, u64),
}

fn merge_cells(a: &mut [Option<f64>], b: &[Option<f64>], pick: fn(f64, f64) -> f64) {
    for (x, y) in a.iter_mut().zip(b) {
        *x = match (*x, *y) {
            (Some(p), Some(q)) => Some(pick(p, q)),
            (p, None) => p,
            (None, q) => q,
        };
    }
}

impl Accum {
    /// Merges `o` into `self`.
    pub fn merge(&mut self, o: &Accum) -> Result<(), MergeError> {
        let same_range = |a: &Histogram, b: &Histogram| {
            a.lo.to_bits() == b.lo.to_bits()
                && a.hi.to_bits() == b.hi.to_bits()
                && a.counts.len() == b.counts.len()
        };
        let same_hists = same_range(&self.hist_margin, &o.hist_margin)
            && same_range(&self.hist_rx, &o.hist_rx)
            && (0..4).all(|w| same_range(&self.hist_load[w], &o.hist_load[w]));
        if self.grid_fingerprint != o.grid_fingerprint
            || self.slice != o.slice
            || self.front_rx_step_n.to_bits() != o.front_rx_step_n.to_bits()
            || !same_hists
        {
            return Err(MergeError::DifferentGrids {
                a: self.grid_fingerprint.clone(),
                b: o.grid_fingerprint.clone(),
            });
        }
        let mut cov: Vec<(u64, u64)> = self.covered.iter().chain(&o.covered).copied().collect();
        cov.sort();
        let mut merged: Vec<(u64, u64)> = Vec::new();
        for (a, b) in cov {
            match merged.last_mut() {
                Some(last) if a < last.1 => return Err(MergeError::Overlap(a, last.1.min(b))),
                Some(last) if a == last.1 => last.1 = b,
                _ => merged.push((a, b)),
            }
        }
        self.covered = merged;
        self.poses_total += o.poses_total;
        self.poses_interfering += o.poses_interfering;
        self.poses_evaluated += o.poses_evaluated;
        self.poses_failed += o.poses_failed;
        self.poses_rollover += o.poses_rollover;
        self.poses_liftoff += o.poses_liftoff;
        self.poses_longitudinal_slip += o.poses_longitudinal_slip;
        self.poses_lateral_skid += o.poses_lateral_skid;
        self.poses_stable_and_mobile += o.poses_stable_and_mobile;
        for (a, b) in self.pair_hits.iter_mut().zip(&o.pair_hits) {
            *a += b;
        }
        for w in 0..4 {
            self.wheel_min_load[w] = merge_min(self.wheel_min_load[w], o.wheel_min_load[w]);
            self.wheel_max_load[w] = merge_max(self.wheel_max_load[w], o.wheel_max_load[w]);
            self.hist_load[w].merge(&o.hist_load[w]);
        }
        self.margin_min = merge_min(self.margin_min, o.margin_min);
        self.margin_max = merge_max(self.margin_max, o.margin_max);
        self.rx_min = merge_min(self.rx_min, o.rx_min);
        self.rx_max = merge_max(self.rx_max, o.rx_max);
        self.longitudinal_min = merge_min(self.longitudinal_min, o.longitudinal_min);
        self.lateral_min = merge_min(self.lateral_min, o.lateral_min);
        self.rx_sum_mn += o.rx_sum_mn;
        self.hist_margin.merge(&o.hist_margin);
        self.hist_rx.merge(&o.hist_rx);
        let mut both = std::mem::take(&mut self.front);
        both.extend_from_slice(&o.front);
        self.front = column_front(&both, self.front_rx_step_n);
        merge_cells(
            &mut self.worst_margin.cells,
            &o.worst_margin.cells,
            f64::min,
        );
        // A slice cell is written by exactly one pose, so at most one side holds it.
        merge_cells(
            &mut self.slice_margin.cells,
            &o.slice_margin.cells,
            f64::min,
        );
        merge_cells(&mut self.slice_rx.cells, &o.slice_rx.cells, f64::max);
        for (a, b) in self
            .rollover_map
            .rollover
            .iter_mut()
            .zip(&o.rollover_map.rollover)
        {
            *a += b;
        }
        for (a, b) in self
            .rollover_map
            .evaluated
            .iter_mut()
            .zip(&o.rollover_map.evaluated)
        {
            *a += b;
        }
        Ok(())
    }

    /// Whether this state covers outer tuples `[0, n_outer)` exactly once.
    pub fn is_complete(&self, n_outer: u64) -> bool {
        self.covered == [(0, n_outer)]
    }
}

/// The shard a state was computed for, for file names.
pub fn shard_name(shard: Shard) -> String {
    format!("shard-{}-of-{}", shard.index, shard.count)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mk(&(r, m, i): &(f64, f64, u64)) -> FrontPoint {
        FrontPoint {
            rx_n: r,
            margin_m: m,
            index: i,
        }
    }

    fn hot_front(pts: &[FrontPoint], step: f64) -> Vec<FrontPoint> {
        let mut f = Front::new(step);
        for p in pts {
            f.insert(*p);
        }
        f.points()
    }

    #[test]
    fn front_keeps_only_non_dominated_points_whatever_the_order() {
        let pts: Vec<FrontPoint> = [
            (5.0, 0.1, 0),
            (4.0, 0.2, 1),
            (6.0, 0.5, 2),
            (4.0, 0.2, 3),
            (7.0, 0.4, 4),
            (3.0, 0.05, 5),
            (6.0, 0.5, 6),
        ]
        .iter()
        .map(mk)
        .collect();
        // Columns narrower than any gap between the points: the exact front.
        let step = 1e-3;
        let a = hot_front(&pts, step);
        let rev: Vec<FrontPoint> = pts.iter().rev().copied().collect();
        let b = hot_front(&rev, step);
        let idx: Vec<u64> = a.iter().map(|p| p.index).collect();
        assert_eq!(idx, vec![5, 1, 2]);
        assert_eq!(a, b);
        assert_eq!(column_front(&pts, step), a);
    }

    /// Random points with many ties and near-ties, split and merged in any order: the same
    /// front, which epsilon-dominates the exact front and holds no dominated point.
    #[test]
    fn column_front_is_order_free_bounded_and_covers_the_exact_front() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut rnd = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let step = 0.05;
        let pts: Vec<FrontPoint> = (0..4000u64)
            .map(|i| {
                // A curved trade-off with noise, rounded so that ties occur.
                let u = rnd();
                let rx = ((10.0 * u + rnd()) * 100.0).round() / 100.0;
                let m = ((u.sqrt() - 0.3 * rnd()) * 100.0).round() / 100.0;
                FrontPoint {
                    rx_n: rx,
                    margin_m: m,
                    index: i,
                }
            })
            .collect();
        let whole = hot_front(&pts, step);
        assert!(whole.len() > 5 && whole.len() <= FRONT_COLUMNS);
        // Split in three, merged in reverse order through column_front.
        let parts: Vec<Vec<FrontPoint>> = pts.chunks(1500).map(|c| hot_front(c, step)).collect();
        let mut merged = parts[2].clone();
        merged.extend_from_slice(&parts[1]);
        merged = column_front(&merged, step);
        merged.extend_from_slice(&parts[0]);
        merged = column_front(&merged, step);
        assert_eq!(merged, whole);
        // No point of the result dominates another; all are input points.
        for (k, p) in whole.iter().enumerate() {
            assert!(pts.contains(p));
            for (l, q) in whole.iter().enumerate() {
                if k != l {
                    assert!(
                        !(p.rx_n <= q.rx_n && p.margin_m >= q.margin_m),
                        "{p:?} {q:?}"
                    );
                }
            }
        }
        // Every exact Pareto point is within one column of R_x of a front point with at least
        // its margin.
        let exact: Vec<&FrontPoint> = pts
            .iter()
            .filter(|q| {
                !pts.iter().any(|p| {
                    p.rx_n <= q.rx_n
                        && p.margin_m >= q.margin_m
                        && (p.rx_n < q.rx_n || p.margin_m > q.margin_m)
                })
            })
            .collect();
        assert!(!exact.is_empty());
        for q in exact {
            assert!(
                whole
                    .iter()
                    .any(|p| p.margin_m >= q.margin_m && p.rx_n < q.rx_n + step),
                "{q:?} not covered"
            );
        }
    }

    /// The one-pass AVX-512 lane reduction gives the separate passes' results bit for bit:
    /// minima and maxima (with ties and NaN mobility margins), slots (under and overflow
    /// included), the worst-margin row, the R_x sum in mN and the counts.
    #[test]
    fn avx512_lane_stats_equal_the_separate_passes() {
        if !crate::sweep::kernel::cpu_has_avx512() {
            eprintln!("no AVX-512 on this CPU: the separate passes are the only ones here");
            return;
        }
        let mut rng = crate::sweep::fixture::Rng(5);
        let hists: [FastHist; 6] = std::array::from_fn(|q| {
            FastHist::new(&Histogram::new(
                "x",
                -1.0 + q as f64,
                2.0 + 3.0 * q as f64,
                HIST_BINS,
            ))
        });
        for case in 0..30 {
            let n = 1 + (rng.next_f64() * 420.0) as usize;
            let cols: Vec<Vec<f64>> = (0..8)
                .map(|q| {
                    (0..n)
                        .map(|_| {
                            let x = (rng.next_f64() * 24.0 - 4.0).round() / 4.0 * (q + 1) as f64;
                            // NaN mobility margins (no demand) now and then.
                            if q >= 6 && rng.next_f64() < 0.1 {
                                f64::NAN
                            } else {
                                x
                            }
                        })
                        .collect()
                })
                .collect();
            let c: [&[f64]; 8] = std::array::from_fn(|q| &cols[q][..]);
            let worst0: Vec<f64> = (0..n).map(|_| rng.next_f64() * 3.0 - 1.0).collect();
            let run = |avx: bool| {
                let mut slots: [Vec<u32>; 6] = std::array::from_fn(|_| vec![0; n]);
                let mut worst = worst0.clone();
                let st = if avx {
                    // SAFETY: AVX-512 is present (checked above).
                    unsafe { lane_stats_avx512(&hists, &c, &mut slots, &mut worst) }
                } else {
                    lane_stats(&hists, &c, &mut slots, &mut worst)
                };
                (st, slots, worst)
            };
            let (a, sa, wa) = run(true);
            let (p, sp, wp) = run(false);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a.min), bits(&p.min), "case {case}");
            assert_eq!(bits(&a.max), bits(&p.max), "case {case}");
            assert_eq!(
                (a.milli, a.slip, a.skid, a.fine),
                (p.milli, p.slip, p.skid, p.fine),
                "case {case}"
            );
            assert_eq!(sa, sp, "case {case}");
            assert_eq!(bits(&wa), bits(&wp), "case {case}");
            assert!(p.slip + p.fine <= n as u64 && p.skid + p.fine <= n as u64);
        }
    }

    /// Run counting (sparse bin changes) and one-by-one counting (dense ones, per word of 64)
    /// give the plain histogram of the slots, at every density and length.
    #[test]
    fn run_counting_equals_plain_counting() {
        let mut rng = crate::sweep::fixture::Rng(11);
        let h = Histogram::new("x", 0.0, 1.0, HIST_BINS);
        for case in 0..200 {
            let n = (rng.next_f64() * 700.0) as usize;
            let p_change = [0.0, 0.02, 0.1, 0.3, 0.9][case % 5];
            let mut k = (rng.next_f64() * (HIST_BINS + 2) as f64) as u32;
            let slots: Vec<u32> = (0..n)
                .map(|_| {
                    if rng.next_f64() < p_change {
                        k = (rng.next_f64() * (HIST_BINS + 2) as f64) as u32;
                    }
                    k
                })
                .collect();
            let mut fast = FastHist::new(&h);
            let mut row = slots.clone();
            fast.add_runs(&mut row, n);
            assert_eq!(row, slots, "the slots are given back unchanged");
            let got = fast.into_histogram(h.clone());
            let mut want = h.clone();
            for &k in &slots {
                match k as usize {
                    0 => want.under += 1,
                    b if b <= HIST_BINS => want.counts[b - 1] += 1,
                    _ => want.over += 1,
                }
            }
            assert_eq!(got, want, "case {case}, n {n}, p {p_change}");
        }
    }
}
