//! The instruction sets the sweep's hot loops run on, and every hand-written vector routine of
//! the sweep, each beside its portable twin.
//!
//! [`Isa`] is the choice (portable, AVX2 + FMA, AVX-512), made once per sweep and carried in
//! the sweep options ([`SweepOptions::isa`](super::run::SweepOptions::isa)); [`Isa::detect`] picks
//! the best one this CPU runs (`BOOMSIM_NO_AVX512=1` in the environment stops it at AVX2),
//! [`Isa::available`] lists every one it runs. [`Isa::check`] turns a choice into a
//! [`SupportedIsa`], the proof that the CPU has its features, which is the only thing the hot
//! code dispatches on.
//!
//! Two kinds of per-ISA code:
//! - Plain Rust compiled for each instruction set: [`SupportedIsa::run`] calls a [`Body`]
//!   (an `#[inline(always)]` method) from a trampoline compiled with that set's
//!   `#[target_feature]`, so the whole body is vectorised for it. No multiply-add is fused
//!   unless written so, so every build gives the same bits.
//! - Hand-written intrinsics, kept only where they beat the plain loops compiled that way
//!   (callgrind instruction counts in `docs/sweep.md`; wall-clock times on the shared VM were
//!   too noisy to decide): the AVX-512 windowed tire lookup (`lookup_main_avx512`), the AVX-512
//!   one-pass lane reduction (`lane_stats_avx512`), the SSE2 pair evaluation (`eval_pair`,
//!   x86_64's baseline, so it needs no dispatch) and the AVX2 change masks
//!   (`change_masks_avx2`). The plain twins of the last two take 2.1 and 2.4 times their
//!   instructions; they had been dropped on wall-clock evidence and came back on these counts.
//!   The AVX ones are safe `#[target_feature]` functions; the unsafe blocks inside them are
//!   the pointer loads and stores, each with its bounds argument (the SSE2 one's block also
//!   covers the baseline intrinsics, which the compiler wants in `unsafe` there).

#![deny(unsafe_op_in_unsafe_fn)]

use std::fmt;
use std::str::FromStr;

use super::reduce::hist::{FastHist, TWO_52};
use super::reduce::lane::{lanes_max, lanes_min, milli, LaneStats};
use super::tire_table::TireTable;

/// An instruction set the sweep's hot loops can run on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Isa {
    /// The build target's own (SSE2 on x86_64).
    Portable,
    /// AVX2 and FMA (x86_64).
    Avx2,
    /// AVX-512 F, DQ and VL, with BMI2, AVX2 and FMA (x86_64).
    Avx512,
}

/// The environment variable that keeps [`Isa::detect`] off AVX-512.
pub(crate) const NO_AVX512_ENV: &str = "BOOMSIM_NO_AVX512";

/// Why an instruction set cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum IsaError {
    /// The CPU does not run it; the set and the sets it does run.
    #[error("this CPU does not support the `{0}` instruction set; supported here: {1}")]
    Unsupported(Isa, String),
    /// A name that is no instruction set; the name given.
    #[error("unknown instruction set `{0}`: use one of portable, avx2, avx512")]
    Unknown(String),
}

impl Isa {
    /// Every instruction set, in order of preference from the least.
    pub const ALL: [Isa; 3] = [Isa::Portable, Isa::Avx2, Isa::Avx512];

    /// The name users type (`portable`, `avx2`, `avx512`).
    pub fn name(self) -> &'static str {
        match self {
            Isa::Portable => "portable",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
    }

    /// Whether this CPU has every feature the set's code is compiled with.
    pub fn is_supported(self) -> bool {
        match self {
            Isa::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => {
                Isa::Avx2.is_supported()
                    && std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512dq")
                    && std::arch::is_x86_feature_detected!("avx512vl")
                    && std::arch::is_x86_feature_detected!("bmi2")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// Every instruction set this CPU runs, the portable one first.
    pub fn available() -> Vec<Isa> {
        Isa::ALL.into_iter().filter(|i| i.is_supported()).collect()
    }

    /// The best instruction set this CPU runs; with `BOOMSIM_NO_AVX512` set (to anything), not
    /// AVX-512.
    pub fn detect() -> Isa {
        Isa::detect_with(std::env::var_os(NO_AVX512_ENV).is_some())
    }

    /// The best instruction set this CPU runs, not AVX-512 if `no_avx512`.
    pub(crate) fn detect_with(no_avx512: bool) -> Isa {
        Isa::available()
            .into_iter()
            .filter(|&i| !(no_avx512 && i == Isa::Avx512))
            .max()
            .unwrap_or(Isa::Portable)
    }

    /// The proof that this CPU runs the set, or an error naming the sets it does run.
    pub fn check(self) -> Result<SupportedIsa, IsaError> {
        if self.is_supported() {
            Ok(SupportedIsa(self))
        } else {
            let names: Vec<&str> = Isa::available().iter().map(|i| i.name()).collect();
            Err(IsaError::Unsupported(self, names.join(", ")))
        }
    }
}

impl fmt::Display for Isa {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Isa {
    type Err = IsaError;
    fn from_str(s: &str) -> Result<Isa, IsaError> {
        Isa::ALL
            .into_iter()
            .find(|i| i.name() == s)
            .ok_or_else(|| IsaError::Unknown(s.into()))
    }
}

/// An [`Isa`] this CPU was checked to run: made only by [`Isa::check`].
///
/// SAFETY, the one argument for every `unsafe` call in this module's dispatch: a
/// `SupportedIsa(Isa::Avx2)` exists only after `Isa::Avx2.is_supported()` returned true, and a
/// `SupportedIsa(Isa::Avx512)` only after `Isa::Avx512.is_supported()` did (the field is
/// private and the type has no other constructor), so calling a function compiled with that
/// set's `#[target_feature]` list (`AVX2_FEATURES`, `AVX512_FEATURES`, or a subset) is sound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SupportedIsa(Isa);

impl SupportedIsa {
    #[cfg(test)]
    /// The portable set, which every CPU runs.
    pub(crate) const PORTABLE: SupportedIsa = SupportedIsa(Isa::Portable);

    /// [`Isa::detect`], checked.
    pub fn detect() -> SupportedIsa {
        SupportedIsa(Isa::detect())
    }

    /// The instruction set.
    pub fn isa(self) -> Isa {
        self.0
    }

    /// Runs `body` compiled for this instruction set (see [`Body`]).
    #[inline(always)]
    pub fn run<B: Body>(self, body: B) -> B::Out {
        match self.0 {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: see the type.
            Isa::Avx512 => unsafe { run_avx512(body) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: see the type.
            Isa::Avx2 => unsafe { run_avx2(body) },
            _ => body.run(),
        }
    }

    /// R_x and area of every load from the main pieces of `table` (see
    /// [`TireTable::lookup_main`]).
    #[inline(always)]
    pub(crate) fn lookup_main(
        self,
        table: &TireTable,
        loads: &[f64],
        rx: &mut [f64],
        area: &mut [f64],
        ok: &mut [bool],
    ) -> bool {
        #[cfg(target_arch = "x86_64")]
        if self.0 == Isa::Avx512 {
            // SAFETY: see the type.
            return unsafe { lookup_main_avx512(table, loads, rx, area, ok) };
        }
        lookup_main_portable(table, loads, rx, area, ok)
    }

    /// [`lane_stats_portable`], or its one-pass AVX-512 twin.
    #[inline(always)]
    pub(crate) fn lane_stats(
        self,
        fast: &[FastHist; 6],
        cols: &[&[f64]; 8],
        slots: &mut [Vec<u32>; 6],
        worst: &mut [f64],
    ) -> LaneStats {
        #[cfg(target_arch = "x86_64")]
        if self.0 == Isa::Avx512 {
            // SAFETY: see the type.
            return unsafe { lane_stats_avx512(fast, cols, slots, worst) };
        }
        lane_stats_portable(fast, cols, slots, worst)
    }

    /// [`change_masks`], with the AVX2 compares where the set has them.
    #[inline(always)]
    pub(crate) fn change_masks(self, slots: &[u32], out: &mut [u64]) {
        #[cfg(target_arch = "x86_64")]
        if matches!(self.0, Isa::Avx2 | Isa::Avx512) {
            // SAFETY: see the type (AVX-512 as checked includes AVX2).
            return unsafe { change_masks_avx2(slots, out) };
        }
        change_masks(slots, out)
    }
}

/// Code to run compiled for one instruction set: `run` must be `#[inline(always)]` (and so
/// must what it calls in the hot path), so that it is compiled into the trampoline of
/// [`SupportedIsa::run`] with that trampoline's target features.
pub trait Body {
    /// What the body returns.
    type Out;
    /// Runs the body (compiled for the trampoline's instruction set).
    fn run(self) -> Self::Out;
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_avx2<B: Body>(body: B) -> B::Out {
    body.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,bmi2,avx2,fma")]
fn run_avx512<B: Body>(body: B) -> B::Out {
    body.run()
}

// ---------------------------------------------------------------------------------------------
// Tire lookup.

/// [`TireTable::lookup_main`] without AVX-512: blocks of loads, each load's piece and position
/// from its bits (a loop that vectorises), then both cubics of each load from the piece's
/// `[R_x, A]` pairs, with the same multiplies and adds in the same order as the scalar
/// evaluation (bit-identical to it).
#[inline(always)]
pub(crate) fn lookup_main_portable(
    table: &TireTable,
    loads: &[f64],
    rx: &mut [f64],
    area: &mut [f64],
    ok: &mut [bool],
) -> bool {
    use super::tire_table::BLOCK;
    let n = loads.len().min(rx.len()).min(area.len()).min(ok.len());
    let mut all = true;
    let mut ks = [0u32; BLOCK];
    let mut ts = [0.0f64; BLOCK];
    let mut at = 0;
    while at < n {
        let m = (n - at).min(BLOCK);
        let (ld, okb) = (&loads[at..at + m], &mut ok[at..at + m]);
        // A load outside the octaves gets the last slot, which is never a cubic.
        for j in 0..m {
            (ks[j], ts[j]) = table.main_slot(ld[j]);
        }
        let (rxb, arb) = (&mut rx[at..at + m], &mut area[at..at + m]);
        for j in 0..m {
            let (r, a, o) = table.main_eval(ks[j], ts[j]);
            rxb[j] = r;
            arb[j] = a;
            okb[j] = o;
            all &= o;
        }
        at += m;
    }
    all
}

/// [`lookup_main_portable`] eight loads at a time: the piece and position of each load from
/// its bits as in the scalar code, then, where the eight pieces lie in a window of 16
/// (nearly always: neighbouring theta1 give neighbouring loads), every coefficient picked
/// from the window by one two-register permute and both cubics evaluated in eight lanes,
/// with the same multiplies and adds in the same order as the scalar evaluation
/// (bit-identical). Other groups, and the last `n % 8` loads, go one by one.
///
/// # Safety
///
/// Safe to call where the features are enabled; elsewhere only with a [`SupportedIsa`] of
/// that set in hand (see there).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,bmi2,avx2,fma")]
pub(crate) fn lookup_main_avx512(
    table: &TireTable,
    loads: &[f64],
    rx: &mut [f64],
    area: &mut [f64],
    ok: &mut [bool],
) -> bool {
    use super::tire_table::{FRAC_BITS, OCTAVES, OUTSIDE_SLOT, SUB_BITS, WINDOW};
    use std::arch::x86_64::*;
    let n = loads.len().min(rx.len()).min(area.len()).min(ok.len());
    let (lane_coef, lane_kind) = table.lanes();
    let inv = _mm512_set1_pd(table.inv_w_hi());
    let c1022 = _mm512_set1_epi64(1022);
    let mask52 = _mm512_set1_epi64((1i64 << 52) - 1);
    let fracmask = _mm512_set1_epi64((1i64 << FRAC_BITS) - 1);
    let one_bits = _mm512_set1_epi64(0x3FF0_0000_0000_0000);
    let one = _mm512_set1_pd(1.0);
    let octaves = _mm512_set1_epi64(OCTAVES as i64);
    let outside = _mm512_set1_epi64(OUTSIDE_SLOT as i64);
    let window = _mm512_set1_epi64(WINDOW as i64);
    let zero = _mm512_setzero_si512();
    let mut all = true;
    // The window's start and its 16 pieces' coefficients and kinds (none yet: a start
    // no slot difference reaches).
    let mut cur_base: i64 = -(1 << 40);
    let mut win = [(_mm512_setzero_pd(), _mm512_setzero_pd()); 8];
    let mut win_kind = (zero, zero);
    let mut j = 0;
    while j + 8 <= n {
        // SAFETY: j + 8 <= n <= loads.len().
        let l = unsafe { _mm512_loadu_pd(loads.as_ptr().add(j)) };
        let bits = _mm512_castpd_si512(_mm512_mul_pd(l, inv));
        let octave = _mm512_sub_epi64(c1022, _mm512_srli_epi64::<52>(bits));
        let inside = _mm512_cmplt_epu64_mask(octave, octaves);
        let mant = _mm512_and_si512(bits, mask52);
        let k = _mm512_add_epi64(
            _mm512_slli_epi64::<SUB_BITS>(octave),
            _mm512_srli_epi64::<FRAC_BITS>(mant),
        );
        let k = _mm512_mask_blend_epi64(inside, outside, k);
        let t = _mm512_sub_pd(
            _mm512_castsi512_pd(_mm512_or_si512(
                one_bits,
                _mm512_slli_epi64::<SUB_BITS>(_mm512_and_si512(mant, fracmask)),
            )),
            one,
        );
        // A window of 16 pieces, kept in registers from group to group while the loads
        // stay inside it (neighbouring theta1: a lane moves through a few windows), and
        // re-centred on the group's first load when they leave it.
        let mut d = _mm512_sub_epi64(k, _mm512_set1_epi64(cur_base));
        let mut in_window = _mm512_cmplt_epu64_mask(d, window);
        if in_window != 0xFF {
            let k0 = _mm_cvtsi128_si64(_mm512_castsi512_si128(k));
            // k0 <= OUTSIDE_SLOT, so b + WINDOW <= LANE_SLOTS, the rows' length.
            cur_base = (k0 - 7).max(0);
            let b = cur_base as usize;
            assert!(b + WINDOW <= lane_kind.len());
            for (m, w) in win.iter_mut().enumerate() {
                let row = lane_coef[m][b..b + WINDOW].as_ptr();
                // SAFETY: `row` points at WINDOW = 16 values (the slice above).
                *w = unsafe { (_mm512_loadu_pd(row), _mm512_loadu_pd(row.add(8))) };
            }
            let row = lane_kind[b..b + WINDOW].as_ptr();
            // SAFETY: `row` points at WINDOW = 16 values (the slice above).
            win_kind = unsafe {
                (
                    _mm512_loadu_si512(row as *const _),
                    _mm512_loadu_si512(row.add(8) as *const _),
                )
            };
            d = _mm512_sub_epi64(k, _mm512_set1_epi64(cur_base));
            in_window = _mm512_cmplt_epu64_mask(d, window);
        }
        if in_window == 0xFF {
            let pick = |m: usize| _mm512_permutex2var_pd(win[m].0, d, win[m].1);
            let kinds = _mm512_permutex2var_epi64(win_kind.0, d, win_kind.1);
            let cubic = _mm512_cmpeq_epi64_mask(kinds, zero);
            let t2 = _mm512_mul_pd(t, t);
            let r = _mm512_add_pd(
                _mm512_add_pd(pick(0), _mm512_mul_pd(pick(1), t)),
                _mm512_mul_pd(t2, _mm512_add_pd(pick(2), _mm512_mul_pd(pick(3), t))),
            );
            let a = _mm512_add_pd(
                _mm512_add_pd(pick(4), _mm512_mul_pd(pick(5), t)),
                _mm512_mul_pd(t2, _mm512_add_pd(pick(6), _mm512_mul_pd(pick(7), t))),
            );
            // One byte (0 or 1) per load.
            let bytes = _pdep_u64(cubic as u64, 0x0101_0101_0101_0101);
            // SAFETY: j + 8 <= n <= rx.len(), area.len(), ok.len() (bool is one byte).
            unsafe {
                _mm512_storeu_pd(rx.as_mut_ptr().add(j), r);
                _mm512_storeu_pd(area.as_mut_ptr().add(j), a);
                (ok.as_mut_ptr().add(j) as *mut u64).write_unaligned(bytes);
            }
            all &= cubic == 0xFF;
        } else {
            all &= table.main_each(loads, rx, area, ok, j..j + 8);
        }
        j += 8;
    }
    all & table.main_each(loads, rx, area, ok, j..n)
}

// ---------------------------------------------------------------------------------------------
// The clean-lane reduction.

/// [`LaneStats`] of the columns `[margin, rx, load 0..4, lon, lat]`, writing each of the six
/// histograms' slots into `slots` and lowering the worst-margin row (unless it is empty), in
/// separate passes that vectorise.
#[inline(always)]
pub(crate) fn lane_stats_portable(
    fast: &[FastHist; 6],
    cols: &[&[f64]; 8],
    slots: &mut [Vec<u32>; 6],
    worst: &mut [f64],
) -> LaneStats {
    // Plain loops, not `std::array::from_fn`: its closure is not inlined into the caller's
    // `#[target_feature]` body, so the minima would run in baseline SSE2 code (7.6 % of a
    // sweep's time, measured with perf; the cause of a few per cent against `de284f2`).
    let mut min = [0.0f64; 8];
    for (m, xs) in min.iter_mut().zip(cols.iter()) {
        *m = lanes_min(xs);
    }
    let mut max = [0.0f64; 6];
    for (m, xs) in max.iter_mut().zip(cols.iter()) {
        *m = lanes_max(xs);
    }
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

/// [`lane_stats_portable`] in one pass, eight poses per AVX-512 vector, with the same results:
/// the minima and maxima are exact whatever the grouping, and each slot, worst-margin cell, mN
/// value and count is computed by the same operations as the scalar code.
///
/// # Safety
///
/// Safe to call where the features are enabled; elsewhere only with a [`SupportedIsa`] of
/// that set in hand (see there).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,bmi2,avx2,fma")]
pub(crate) fn lane_stats_avx512(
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
        // SAFETY (every load and store of this iteration): j + 8 <= n <= the length of every
        // column, slot row and (when written) the worst row.
        let v: [__m512d; 8] =
            std::array::from_fn(|q| unsafe { _mm512_loadu_pd(cols[q].as_ptr().add(j)) });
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
            // SAFETY: as above.
            unsafe { _mm256_storeu_si256(slots[q].as_mut_ptr().add(j) as *mut __m256i, k) };
        }
        if do_worst {
            // SAFETY: as above.
            unsafe {
                let w = _mm512_loadu_pd(worst.as_ptr().add(j));
                // worst.min(m): worst where m is NaN.
                _mm512_storeu_pd(worst.as_mut_ptr().add(j), _mm512_min_pd(v[0], w));
            }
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
    // SAFETY: same size, and every bit pattern is an f64.
    let lane = |v: __m512d| unsafe { std::mem::transmute::<__m512d, [f64; 8]>(v) };
    // Plain loops for the same reason as in `lane_stats_portable`.
    let mut lmn = [0.0f64; 8];
    for (m, v) in lmn.iter_mut().zip(mn.iter()) {
        *m = lanes_min(&lane(*v));
    }
    let mut lmx = [0.0f64; 6];
    for (m, v) in lmx.iter_mut().zip(mx.iter()) {
        *m = lanes_max(&lane(*v));
    }
    // SAFETY: same size, and every bit pattern is a u64.
    let ms: [u64; 8] = unsafe { std::mem::transmute::<__m512i, [u64; 8]>(msum) };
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

/// The cubic `(c0 + c1 t) + t^2 (c2 + c3 t)` of `[c[m][0]]` and of `[c[m][1]]` at `t`: the
/// table's own evaluation (Estrin's scheme), both cubics in one two-lane SSE2 vector on x86_64
/// (SSE2 is the target's baseline, so no dispatch), [`eval_pair_portable`] elsewhere. The same
/// multiplies and adds in the same order, no fusing: the same bits on every path (tested).
///
/// Hand-written because the compiler does not pair the two cubics itself, not even inside the
/// AVX2 body: the plain twin costs 1.63e9 instructions on the test grid of `docs/sweep.md`
/// ("Restoring the SSE2 pair evaluation and the AVX2 change masks") against 0.76e9 for this one.
#[inline(always)]
pub(crate) fn eval_pair(c: &[[f64; 2]; 4], t: f64) -> (f64, f64) {
    #[cfg(target_arch = "x86_64")]
    {
        eval_pair_sse2(c, t)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        eval_pair_portable(c, t)
    }
}

/// [`eval_pair`] in plain scalar code: the portable twin and the reference of the tests.
#[cfg(any(test, not(target_arch = "x86_64")))]
#[inline(always)]
pub(crate) fn eval_pair_portable(c: &[[f64; 2]; 4], t: f64) -> (f64, f64) {
    let t2 = t * t;
    (
        (c[0][0] + c[1][0] * t) + t2 * (c[2][0] + c[3][0] * t),
        (c[0][1] + c[1][1] * t) + t2 * (c[2][1] + c[3][1] * t),
    )
}

/// [`eval_pair_portable`] with both cubics in one SSE2 vector `[R_x, A]`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn eval_pair_sse2(c: &[[f64; 2]; 4], t: f64) -> (f64, f64) {
    use std::arch::x86_64::*;
    // SAFETY: SSE2 is part of every x86_64 target (the compiler still asks for `unsafe` around
    // its intrinsics outside a `#[target_feature]` function), and each `c[m]` is two f64, the
    // 16 bytes an unaligned two-lane load reads.
    unsafe {
        let [c0, c1, c2, c3] = c.each_ref().map(|p| _mm_loadu_pd(p.as_ptr()));
        let tt = _mm_set1_pd(t);
        let t2 = _mm_mul_pd(tt, tt);
        let lo = _mm_add_pd(c0, _mm_mul_pd(c1, tt));
        let hi = _mm_add_pd(c2, _mm_mul_pd(c3, tt));
        let v = _mm_add_pd(lo, _mm_mul_pd(t2, hi));
        (_mm_cvtsd_f64(v), _mm_cvtsd_f64(_mm_unpackhi_pd(v, v)))
    }
}

/// Bit b of `out[w]`: whether `slots[64 w + b] != slots[64 w + b + 1]`; `slots` must hold
/// `64 out.len() + 1` values. The portable twin of [`change_masks_avx2`].
#[inline(always)]
pub(crate) fn change_masks(slots: &[u32], out: &mut [u64]) {
    for (w, o) in out.iter_mut().enumerate() {
        let s = &slots[64 * w..64 * w + 65];
        let mut m = 0u64;
        for b in 0..64 {
            m |= ((s[b] != s[b + 1]) as u64) << b;
        }
        *o = m;
    }
}

/// [`change_masks`] eight slots per AVX2 compare: each slot against its neighbour, the
/// compare's sign bits read as one byte of the mask. The plain loop compiled for AVX2 takes
/// 2.4 times the instructions (0.31e9 against 0.13e9 on the test grid of `docs/sweep.md`).
///
/// # Safety
///
/// Safe to call where AVX2 is enabled; elsewhere only with a [`SupportedIsa`] of AVX2 or
/// AVX-512 in hand (see there).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(crate) fn change_masks_avx2(slots: &[u32], out: &mut [u64]) {
    use std::arch::x86_64::*;
    assert!(slots.len() > 64 * out.len());
    let p = slots.as_ptr();
    for (w, o) in out.iter_mut().enumerate() {
        let mut m = 0u64;
        for g in 0..8 {
            let q = 64 * w + 8 * g;
            // SAFETY: q + 9 <= 64 w + 65 <= slots.len() (asserted), so both eight-slot loads
            // are inside `slots`.
            let (a, b) = unsafe {
                (
                    _mm256_loadu_si256(p.add(q) as *const __m256i),
                    _mm256_loadu_si256(p.add(q + 1) as *const __m256i),
                )
            };
            let eq = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(a, b))) as u32;
            m |= ((!eq & 0xFF) as u64) << (8 * g);
        }
        *o = m;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::reduce::hist::{Histogram, HIST_BINS};

    /// The one-pass AVX-512 lane reduction gives the separate passes' results bit for bit:
    /// minima and maxima (with ties and NaN mobility margins), slots (under and overflow
    /// included), the worst-margin row, the R_x sum in mN and the counts.
    #[test]
    fn avx512_lane_stats_equal_the_separate_passes() {
        let Ok(avx512) = Isa::Avx512.check() else {
            eprintln!("no AVX-512 on this CPU: the separate passes are the only ones here");
            return;
        };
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
                let isa = if avx { avx512 } else { SupportedIsa::PORTABLE };
                let st = isa.lane_stats(&hists, &c, &mut slots, &mut worst);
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

    /// The SSE2 pair evaluation and the AVX2 change masks give their portable twins' results
    /// bit for bit (NaN, infinities, signed zeros and huge values among the coefficients).
    #[test]
    fn hand_written_twins_equal_the_portable_ones() {
        let mut rng = crate::sweep::fixture::Rng(23);
        let specials = [f64::NAN, f64::INFINITY, -0.0, 0.0, 1e300, -1e-310];
        for case in 0..2000 {
            let mut x = || {
                if rng.next_f64() < 0.05 {
                    specials[(rng.next_f64() * specials.len() as f64) as usize % specials.len()]
                } else {
                    (rng.next_f64() - 0.5) * 10f64.powi((rng.next_f64() * 12.0) as i32 - 6)
                }
            };
            let c = [[x(), x()], [x(), x()], [x(), x()], [x(), x()]];
            let t = x();
            let (a, b) = eval_pair(&c, t);
            let (p, q) = eval_pair_portable(&c, t);
            assert_eq!(
                (a.to_bits(), b.to_bits()),
                (p.to_bits(), q.to_bits()),
                "case {case}"
            );
        }
        for isa in Isa::available() {
            let isa = isa.check().unwrap();
            for case in 0..200 {
                let words = 1 + case % 5;
                let p_change = [0.0, 0.05, 0.5, 1.0][case % 4];
                let mut k = 7u32;
                let slots: Vec<u32> = (0..64 * words + 1)
                    .map(|_| {
                        if rng.next_f64() < p_change {
                            k = (rng.next_f64() * 5.0) as u32;
                        }
                        k
                    })
                    .collect();
                let (mut got, mut want) = (vec![0u64; words], vec![0u64; words]);
                isa.change_masks(&slots, &mut got);
                change_masks(&slots, &mut want);
                assert_eq!(got, want, "{} case {case}", isa.isa());
            }
        }
    }

    #[test]
    fn detect_is_available_and_the_names_round_trip() {
        let avail = Isa::available();
        assert_eq!(avail[0], Isa::Portable);
        assert!(avail.contains(&Isa::detect()));
        for i in Isa::ALL {
            assert_eq!(i.name().parse::<Isa>(), Ok(i));
            assert_eq!(i.check().is_ok(), avail.contains(&i));
        }
        assert!(matches!("sse9".parse::<Isa>(), Err(IsaError::Unknown(_))));
        // BOOMSIM_NO_AVX512 stops the choice at AVX2 (or below), and only that.
        assert_ne!(Isa::detect_with(true), Isa::Avx512);
        assert_eq!(Isa::detect_with(false), *avail.last().unwrap());
        assert_eq!(
            Isa::detect_with(true),
            *avail.iter().rfind(|&&i| i != Isa::Avx512).unwrap()
        );
    }
}
