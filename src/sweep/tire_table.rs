//! The tire response against load, tabulated once per scenario and tire, so that a sweep does
//! no root finding per pose.
//!
//! What is tabulated: the rolling resistance R_x and the contact area A (for the shear
//! capacity) of [`physics::terra::solve_tire`](crate::physics::terra::solve_tire), for loads in
//! `(0, W_hi)`, where `W_hi` is just above the machine's whole normal weight (no wheel can carry
//! more).
//!
//! Layout: the load axis is cut in octaves `[2^-(o+1), 2^-o) W_hi` (40 of them) and each octave
//! in 16 equal pieces, so every piece spans at most 1/16 of its own lower end: the relative
//! resolution is the same at 50 N as at 50 kN. The piece of a load is read straight from the
//! bits of the f64 `W / W_hi` (exponent = octave, top mantissa bits = piece, the rest = position
//! in the piece), with no search. On each piece the table holds the cubic through the exact
//! values at 0, 1/3, 2/3 and 1 of the piece (monomial coefficients, evaluated by Estrin's scheme).
//!
//! The batch lookup of a theta1 lane ([`TireTable::lookup_main`]) takes, on a CPU with
//! AVX-512, eight loads at a time and picks their pieces' coefficients by permutes from a
//! window of 16 neighbouring pieces kept in registers (the table is also stored transposed for
//! it); elsewhere it evaluates each load's two cubics in one SSE2 vector. Both give the scalar
//! evaluation's values bit for bit.
//!
//! Error control: every piece is checked against the exact solve at 1/6, 1/2 and 5/6; a piece
//! whose relative error there exceeds [`ACCEPT_REL`] (R_x or A) is split in two, recursively, so
//! kinks (the kc divisor switching between width and length) and jumps (an `auto` mode change)
//! get pieces that shrink onto them. A piece still failing at depth [`MAX_DEPTH`] (a relative
//! width below 2^-28), or one where the exact solve fails, is marked exact: loads there are solved
//! directly, as are loads below the last octave (< 1e-12 W_hi) and above `W_hi`. The claimed
//! bound, relative error of R_x and A below 1e-6 for every load, is measured densely by the
//! tests (random loads over the whole range) and by `boomsim sweep --bench`.

use rayon::prelude::*;

use crate::physics::terra::{solve_tire, TerraError};
use crate::physics::{ModelOptions, Soil, Tire};

/// Octaves below `W_hi` that are tabulated.
pub const OCTAVES: usize = 40;
const SUB_BITS: u32 = 4;
/// Pieces per octave.
pub const SUB: usize = 1 << SUB_BITS;
/// A piece is accepted when its checks are within this relative error.
pub const ACCEPT_REL: f64 = 2e-8;
/// Deepest split of a main piece.
pub const MAX_DEPTH: u32 = 24;

const FRAC_BITS: u32 = 52 - SUB_BITS;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Piece {
    /// Monomial coefficients in t (position in the piece): R_x then A.
    Cubic {
        rx: [f64; 4],
        area: [f64; 4],
    },
    Split(u32, u32),
    Exact,
}

/// R_x and contact area at one load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TireSample {
    pub rolling_resistance_n: f64,
    pub contact_area_m2: f64,
}

/// Build statistics, reported by the sweep.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct TableStats {
    pub pieces: usize,
    pub exact_pieces: usize,
    pub deepest_split: u32,
    /// Largest relative error seen at the accepted pieces' check points.
    pub max_check_rel_error: f64,
    pub exact_solves: usize,
}

/// One tire's tabulated response.
#[derive(Debug, Clone)]
pub struct TireTable {
    tire: Tire,
    soil: Soil,
    options: ModelOptions,
    ground_clearance_m: f64,
    w_hi_n: f64,
    inv_w_hi: f64,
    /// The pieces laid out for the lookup: coefficients (R_x then A) and the kind of each piece
    /// ([`KIND_CUBIC`], [`KIND_EXACT`], or the index of the left child, the right one after it).
    coef: Vec<[f64; 8]>,
    kind: Vec<u32>,
    /// The main pieces again, in fixed-size arrays so that the batch lookup needs no bounds
    /// checks, each coefficient as the pair `[R_x, A]` so that both cubics of a load are
    /// evaluated together in one two-lane vector (no gathers, no shuffles).
    main_pair: Box<[Pairs; MAIN_SLOTS]>,
    main_kind: Box<[u32; MAIN_SLOTS]>,
    /// The main pieces transposed for the AVX-512 lookup: `lane_coef[m][k]` is coefficient m
    /// (R_x c0..c3, then A c0..c3) of piece k, and `lane_kind[k]` is 0 for a cubic piece, -1
    /// otherwise; padded by [`WINDOW`] so that any 16-piece window starting at a slot is in
    /// bounds.
    lane_coef: Box<[[f64; LANE_SLOTS]; 8]>,
    lane_kind: Box<[i64; LANE_SLOTS]>,
    /// Whether this CPU runs the AVX-512 lookup.
    avx512: bool,
    pub stats: TableStats,
}

/// Pieces one AVX-512 permute selects from (two registers of eight).
const WINDOW: usize = 16;
const LANE_SLOTS: usize = MAIN_SLOTS + WINDOW;

/// One piece's coefficients `[R_x c_m, A c_m]` for m = 0..4, on one 64-byte line.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct Pairs([[f64; 2]; 4]);

/// Loads per block of the batch lookup (its index and position scratch live on the stack).
const BLOCK: usize = 64;

/// A power of two at least `OCTAVES * SUB`.
const MAIN_SLOTS: usize = 1024;
const _: () = assert!(OCTAVES * SUB < MAIN_SLOTS);
/// The slot of loads outside the tabulated octaves: past the main pieces, so never a cubic.
const OUTSIDE_SLOT: u32 = MAIN_SLOTS as u32 - 1;

const KIND_CUBIC: u32 = 0;
const KIND_EXACT: u32 = u32::MAX;

/// The position in its piece of a load whose `W / W_hi` has this mantissa: the low
/// `FRAC_BITS` bits as a fraction in [0, 1). Built as the float 1.f minus 1 (exact), with no
/// integer-to-float conversion, so that the batch lookup vectorises.
#[inline(always)]
fn frac_of(mantissa: u64) -> f64 {
    let f = mantissa & ((1u64 << FRAC_BITS) - 1);
    f64::from_bits(0x3FF0_0000_0000_0000 | (f << SUB_BITS)) - 1.0
}

/// The cubic through `f` at t = 0, 1/3, 2/3, 1, as monomial coefficients in t.
fn newton(f: [f64; 4]) -> [f64; 4] {
    // Newton form in s = 3t: c0 + c1 s + c2 s(s-1) + c3 s(s-1)(s-2), then expanded.
    let c1 = f[1] - f[0];
    let c2 = (f[2] - 2.0 * f[1] + f[0]) / 2.0;
    let c3 = (f[3] - 3.0 * f[2] + 3.0 * f[1] - f[0]) / 6.0;
    [
        f[0],
        3.0 * (c1 - c2 + 2.0 * c3),
        9.0 * (c2 - 3.0 * c3),
        27.0 * c3,
    ]
}

/// Estrin's scheme: two short chains instead of one long one. The table's checks use this
/// same evaluation, so what is checked is what the sweep computes.
#[inline(always)]
fn eval_newton(c: &[f64; 4], t: f64) -> f64 {
    (c[0] + c[1] * t) + (t * t) * (c[2] + c[3] * t)
}

/// [`eval_newton`] of `[c[m][0]]` and of `[c[m][1]]` at `t`, in one two-lane vector.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn eval_pair(c: &[[f64; 2]; 4], t: f64) -> (f64, f64) {
    use std::arch::x86_64::*;
    // SAFETY: SSE2 is part of x86_64; the loads read the four pairs of `c` (unaligned loads).
    unsafe {
        let tt = _mm_set1_pd(t);
        let t2 = _mm_mul_pd(tt, tt);
        let c0 = _mm_loadu_pd(c[0].as_ptr());
        let c1 = _mm_loadu_pd(c[1].as_ptr());
        let c2 = _mm_loadu_pd(c[2].as_ptr());
        let c3 = _mm_loadu_pd(c[3].as_ptr());
        let lo = _mm_add_pd(c0, _mm_mul_pd(c1, tt));
        let hi = _mm_add_pd(c2, _mm_mul_pd(c3, tt));
        let v = _mm_add_pd(lo, _mm_mul_pd(t2, hi));
        (_mm_cvtsd_f64(v), _mm_cvtsd_f64(_mm_unpackhi_pd(v, v)))
    }
}

#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
fn eval_pair(c: &[[f64; 2]; 4], t: f64) -> (f64, f64) {
    let t2 = t * t;
    (
        (c[0][0] + c[1][0] * t) + t2 * (c[2][0] + c[3][0] * t),
        (c[0][1] + c[1][1] * t) + t2 * (c[2][1] + c[3][1] * t),
    )
}

fn rel_err(approx: f64, exact: f64) -> f64 {
    if exact == 0.0 {
        approx.abs()
    } else {
        ((approx - exact) / exact).abs()
    }
}

struct Builder<'a> {
    table: &'a TireTable,
}

#[derive(Default)]
struct LocalTree {
    nodes: Vec<Piece>,
    stats: TableStats,
}

impl Builder<'_> {
    fn sample(&self, w: f64, stats: &mut TableStats) -> Option<TireSample> {
        stats.exact_solves += 1;
        self.table.exact(w).ok()
    }

    /// Builds the subtree for loads `[w_lo, w_hi]` and returns its local index.
    fn build(&self, w_lo: f64, w_hi: f64, depth: u32, tree: &mut LocalTree) -> u32 {
        let at = |t: f64| w_lo + t * (w_hi - w_lo);
        let nodes: Vec<Option<TireSample>> = [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0]
            .iter()
            .map(|&t| self.sample(at(t), &mut tree.stats))
            .collect();
        let checks: Vec<(f64, Option<TireSample>)> = [1.0 / 6.0, 0.5, 5.0 / 6.0]
            .iter()
            .map(|&t| (t, self.sample(at(t), &mut tree.stats)))
            .collect();
        let all_failed = nodes.iter().all(Option::is_none) && checks.iter().all(|c| c.1.is_none());
        let me = tree.nodes.len() as u32;
        tree.nodes.push(Piece::Exact);
        tree.stats.deepest_split = tree.stats.deepest_split.max(depth);
        if all_failed {
            tree.stats.exact_pieces += 1;
            return me;
        }
        let fitted = if nodes.iter().all(Option::is_some) && checks.iter().all(|c| c.1.is_some()) {
            let n: Vec<TireSample> = nodes.iter().flatten().copied().collect();
            let rx = newton([0, 1, 2, 3].map(|i| n[i].rolling_resistance_n));
            let area = newton([0, 1, 2, 3].map(|i| n[i].contact_area_m2));
            let err = checks
                .iter()
                .filter_map(|(t, s)| s.map(|s| (t, s)))
                .map(|(&t, s)| {
                    rel_err(eval_newton(&rx, t), s.rolling_resistance_n)
                        .max(rel_err(eval_newton(&area, t), s.contact_area_m2))
                })
                .fold(0.0f64, f64::max);
            (err <= ACCEPT_REL).then_some((rx, area, err))
        } else {
            None
        };
        if let Some((rx, area, err)) = fitted {
            tree.nodes[me as usize] = Piece::Cubic { rx, area };
            tree.stats.max_check_rel_error = tree.stats.max_check_rel_error.max(err);
            return me;
        }
        if depth >= MAX_DEPTH {
            tree.stats.exact_pieces += 1;
            return me;
        }
        let mid = 0.5 * (w_lo + w_hi);
        let l = self.build(w_lo, mid, depth + 1, tree);
        let r = self.build(mid, w_hi, depth + 1, tree);
        tree.nodes[me as usize] = Piece::Split(l, r);
        me
    }
}

impl TireTable {
    /// Tabulates `tire` on `soil` for loads up to `max_load_n`.
    pub fn build(
        tire: &Tire,
        soil: &Soil,
        options: &ModelOptions,
        ground_clearance_m: f64,
        max_load_n: f64,
    ) -> TireTable {
        // Just above the largest load, so that W / W_hi < 1 for every admissible load.
        let w_hi_n = max_load_n.max(1.0) * (1.0 + 1e-6);
        let mut table = TireTable {
            tire: tire.clone(),
            soil: soil.clone(),
            options: *options,
            ground_clearance_m,
            w_hi_n,
            inv_w_hi: 1.0 / w_hi_n,
            coef: Vec::new(),
            kind: Vec::new(),
            main_pair: Box::new([Pairs([[0.0; 2]; 4]); MAIN_SLOTS]),
            main_kind: Box::new([KIND_EXACT; MAIN_SLOTS]),
            lane_coef: Box::new([[0.0; LANE_SLOTS]; 8]),
            lane_kind: Box::new([-1; LANE_SLOTS]),
            avx512: super::kernel::cpu_has_avx512(),
            stats: TableStats::default(),
        };
        let builder = Builder { table: &table };
        let trees: Vec<LocalTree> = (0..OCTAVES * SUB)
            .into_par_iter()
            .map(|k| {
                let (lo, hi) = table.piece_bounds(k);
                let mut tree = LocalTree::default();
                builder.build(lo, hi, 0, &mut tree);
                tree
            })
            .collect();
        // Main pieces first (index k), their subtrees appended after.
        let mut pieces: Vec<Piece> = vec![Piece::Exact; OCTAVES * SUB];
        let mut stats = TableStats::default();
        for (k, tree) in trees.into_iter().enumerate() {
            let offset = pieces.len() as u32 - 1;
            // Local node 0 is the main piece; others go after, shifted by `offset`.
            let remap = |i: u32| if i == 0 { k as u32 } else { i + offset };
            for (i, node) in tree.nodes.iter().enumerate() {
                let node = match *node {
                    Piece::Split(l, r) => Piece::Split(remap(l), remap(r)),
                    other => other,
                };
                if i == 0 {
                    pieces[k] = node;
                } else {
                    pieces.push(node);
                }
            }
            stats.exact_pieces += tree.stats.exact_pieces;
            stats.exact_solves += tree.stats.exact_solves;
            stats.deepest_split = stats.deepest_split.max(tree.stats.deepest_split);
            stats.max_check_rel_error = stats
                .max_check_rel_error
                .max(tree.stats.max_check_rel_error);
        }
        stats.pieces = pieces.len();
        table.flatten(&pieces);
        table.stats = stats;
        table
    }

    /// Lays the tree out for the lookup: children of a split sit next to each other.
    fn flatten(&mut self, pieces: &[Piece]) {
        let mut coef = vec![[0.0; 8]; OCTAVES * SUB];
        let mut kind = vec![KIND_EXACT; OCTAVES * SUB];
        // (slot to fill, source piece)
        let mut todo: Vec<(usize, usize)> = (0..OCTAVES * SUB).map(|k| (k, k)).collect();
        while let Some((slot, src)) = todo.pop() {
            match pieces[src] {
                Piece::Cubic { rx, area } => {
                    coef[slot][..4].copy_from_slice(&rx);
                    coef[slot][4..].copy_from_slice(&area);
                    kind[slot] = KIND_CUBIC;
                }
                Piece::Exact => kind[slot] = KIND_EXACT,
                Piece::Split(l, r) => {
                    let base = coef.len();
                    coef.extend([[0.0; 8]; 2]);
                    kind.extend([KIND_EXACT; 2]);
                    kind[slot] = base as u32;
                    todo.push((base, l as usize));
                    todo.push((base + 1, r as usize));
                }
            }
        }
        for k in 0..OCTAVES * SUB {
            self.main_pair[k] = Pairs(std::array::from_fn(|m| [coef[k][m], coef[k][4 + m]]));
            self.main_kind[k] = kind[k];
            for m in 0..8 {
                self.lane_coef[m][k] = coef[k][m];
            }
            self.lane_kind[k] = if kind[k] == KIND_CUBIC { 0 } else { -1 };
        }
        self.coef = coef;
        self.kind = kind;
    }

    /// R_x and area for every load of `loads`, from the main pieces, with no branches;
    /// `ok[j]` is false where the load needs [`Self::response`] instead (a split or exact
    /// piece, zero, or out of range), and the values there are meaningless. Returns whether
    /// every `ok[j]` is true (then no load needs [`Self::response`]).
    #[inline(always)]
    pub fn lookup_main(
        &self,
        loads: &[f64],
        rx: &mut [f64],
        area: &mut [f64],
        ok: &mut [bool],
    ) -> bool {
        #[cfg(target_arch = "x86_64")]
        if self.avx512 {
            // SAFETY: the CPU was checked for AVX-512 F and BMI2 when the table was built.
            return unsafe { self.lookup_main_avx512(loads, rx, area, ok) };
        }
        self.lookup_main_portable(loads, rx, area, ok)
    }

    /// The main piece of a load and its position in it, read from the bits of `W / W_hi`: for
    /// `W / W_hi` in (0, 1) the sign is 0 and the biased exponent is 1022 - octave. Zero,
    /// negative and non-finite loads, loads at or above `W_hi` and the octaves below the table
    /// all land outside 0..OCTAVES (as u64, negative octaves wrap to huge values) and get
    /// [`OUTSIDE_SLOT`], which is never a cubic. Plain arithmetic, so that loops over it
    /// vectorise.
    #[inline(always)]
    fn main_slot(&self, load_n: f64) -> (u32, f64) {
        let bits = (load_n * self.inv_w_hi).to_bits();
        let octave = 1022u64.wrapping_sub(bits >> 52);
        let inside = octave < OCTAVES as u64;
        let mantissa = bits & ((1u64 << 52) - 1);
        let k = octave
            .wrapping_mul(SUB as u64)
            .wrapping_add(mantissa >> FRAC_BITS)
            & (MAIN_SLOTS as u64 - 1);
        (
            if inside { k as u32 } else { OUTSIDE_SLOT },
            frac_of(mantissa),
        )
    }

    /// Loads `range` of the batch through the main pieces one by one (as
    /// [`Self::lookup_main`] writes them); whether all were cubic pieces.
    #[inline(always)]
    fn main_each(
        &self,
        loads: &[f64],
        rx: &mut [f64],
        area: &mut [f64],
        ok: &mut [bool],
        range: std::ops::Range<usize>,
    ) -> bool {
        let mut all = true;
        for q in range {
            let (k, t) = self.main_slot(loads[q]);
            let k = k as usize & (MAIN_SLOTS - 1);
            (rx[q], area[q]) = eval_pair(&self.main_pair[k].0, t);
            ok[q] = self.main_kind[k] == KIND_CUBIC;
            all &= ok[q];
        }
        all
    }

    /// [`Self::lookup_main`] eight loads at a time: the piece and position of each load from
    /// its bits as in the scalar code, then, where the eight pieces lie in a window of 16
    /// (nearly always: neighbouring theta1 give neighbouring loads), every coefficient picked
    /// from the window by one two-register permute and both cubics evaluated in eight lanes,
    /// with the same multiplies and adds in the same order as [`eval_newton`] (bit-identical).
    /// Other groups, and the last `n % 8` loads, go one by one.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,bmi2,avx2,fma")]
    unsafe fn lookup_main_avx512(
        &self,
        loads: &[f64],
        rx: &mut [f64],
        area: &mut [f64],
        ok: &mut [bool],
    ) -> bool {
        use std::arch::x86_64::*;
        let n = loads.len().min(rx.len()).min(area.len()).min(ok.len());
        let inv = _mm512_set1_pd(self.inv_w_hi);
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
            // SAFETY (all pointer reads and writes below): j + 8 <= n, and every window start
            // is at most OUTSIDE_SLOT, so `start + WINDOW <= LANE_SLOTS`.
            let l = _mm512_loadu_pd(loads.as_ptr().add(j));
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
                cur_base = (k0 - 7).max(0);
                let b = cur_base as usize;
                for (m, w) in win.iter_mut().enumerate() {
                    let row = self.lane_coef[m].as_ptr().add(b);
                    *w = (_mm512_loadu_pd(row), _mm512_loadu_pd(row.add(8)));
                }
                let row = self.lane_kind.as_ptr().add(b);
                win_kind = (
                    _mm512_loadu_si512(row as *const _),
                    _mm512_loadu_si512(row.add(8) as *const _),
                );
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
                _mm512_storeu_pd(rx.as_mut_ptr().add(j), r);
                _mm512_storeu_pd(area.as_mut_ptr().add(j), a);
                // One byte (0 or 1) per load.
                let bytes = _pdep_u64(cubic as u64, 0x0101_0101_0101_0101);
                (ok.as_mut_ptr().add(j) as *mut u64).write_unaligned(bytes);
                all &= cubic == 0xFF;
            } else {
                all &= self.main_each(loads, rx, area, ok, j..j + 8);
            }
            j += 8;
        }
        all & self.main_each(loads, rx, area, ok, j..n)
    }

    /// [`Self::lookup_main`] without AVX-512.
    #[inline(always)]
    fn lookup_main_portable(
        &self,
        loads: &[f64],
        rx: &mut [f64],
        area: &mut [f64],
        ok: &mut [bool],
    ) -> bool {
        let n = loads.len().min(rx.len()).min(area.len()).min(ok.len());
        let mut all = true;
        let mut ks = [0u32; BLOCK];
        let mut ts = [0.0f64; BLOCK];
        let mut at = 0;
        while at < n {
            let m = (n - at).min(BLOCK);
            let (ld, okb) = (&loads[at..at + m], &mut ok[at..at + m]);
            // Piece and position of every load of the block (a loop that vectorises); a load
            // outside the octaves gets the last slot, which is never a cubic.
            for j in 0..m {
                (ks[j], ts[j]) = self.main_slot(ld[j]);
            }
            // Both cubics at once, lane 0 R_x and lane 1 A: the same multiplies and adds, in
            // the same order, as `eval_newton` on each (so bit-identical to it).
            let (rxb, arb) = (&mut rx[at..at + m], &mut area[at..at + m]);
            for j in 0..m {
                let k = ks[j] as usize & (MAIN_SLOTS - 1);
                let (r, a) = eval_pair(&self.main_pair[k].0, ts[j]);
                rxb[j] = r;
                arb[j] = a;
                let o = self.main_kind[k] == KIND_CUBIC;
                okb[j] = o;
                all &= o;
            }
            at += m;
        }
        all
    }

    /// Loads `[lo, hi]` of main piece `k`.
    fn piece_bounds(&self, k: usize) -> (f64, f64) {
        let (o, j) = (k / SUB, k % SUB);
        let base = self.w_hi_n * 0.5f64.powi(o as i32 + 1);
        let lo = base * (1.0 + j as f64 / SUB as f64);
        let hi = base * (1.0 + (j + 1) as f64 / SUB as f64);
        (lo, hi)
    }

    pub fn max_load_n(&self) -> f64 {
        self.w_hi_n
    }

    /// The exact model at `load_n`.
    pub fn exact(&self, load_n: f64) -> Result<TireSample, TerraError> {
        let s = solve_tire(
            &self.tire,
            &self.soil,
            load_n,
            &self.options,
            self.ground_clearance_m,
        )?;
        Ok(TireSample {
            rolling_resistance_n: s.rolling_resistance_n,
            contact_area_m2: s.contact_area_m2,
        })
    }

    /// The tabulated response, or `None` where the load must be solved exactly.
    #[inline(always)]
    pub fn lookup(&self, load_n: f64) -> Option<TireSample> {
        let (k, mut t) = self.main_slot(load_n);
        if k == OUTSIDE_SLOT {
            return (load_n == 0.0).then_some(TireSample {
                rolling_resistance_n: 0.0,
                contact_area_m2: 0.0,
            });
        }
        let mut k = k as usize;
        loop {
            let kind = self.kind[k];
            if kind == KIND_CUBIC {
                let c = &self.coef[k];
                let t2 = t * t;
                return Some(TireSample {
                    rolling_resistance_n: (c[0] + c[1] * t) + t2 * (c[2] + c[3] * t),
                    contact_area_m2: (c[4] + c[5] * t) + t2 * (c[6] + c[7] * t),
                });
            }
            if kind == KIND_EXACT {
                return None;
            }
            let right = t >= 0.5;
            k = kind as usize + right as usize;
            t = 2.0 * t - right as u32 as f64;
        }
    }

    /// Tabulated where possible, exact otherwise.
    pub fn response(&self, load_n: f64) -> Result<TireSample, TerraError> {
        match self.lookup(load_n) {
            Some(s) => Ok(s),
            None => self.exact(load_n),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::fixture;

    #[test]
    fn piece_lookup_matches_piece_bounds() {
        let m = fixture::reference_like_machine();
        let t = TireTable::build(&m.tires[0], &m.soil, &m.options, m.ground_clearance_m, 60e3);
        // A load at a main piece's lower end reads t = 0 of that piece.
        for k in [0, 5, 17, 300, OCTAVES * SUB - 1] {
            let (lo, hi) = t.piece_bounds(k);
            let x = lo * t.inv_w_hi;
            let bits = x.to_bits();
            let octave = 1022 - ((bits >> 52) as i64 & 0x7ff);
            let j = ((bits & ((1u64 << 52) - 1)) >> FRAC_BITS) as usize;
            assert_eq!(octave as usize * SUB + j, k, "{lo} {hi}");
        }
    }

    fn worst_error_at_random_loads(m: &crate::physics::Machine, seed: u64) -> f64 {
        let mut rng = fixture::Rng(seed);
        let mut worst = 0.0f64;
        for tire in &m.tires {
            let t = TireTable::build(tire, &m.soil, &m.options, m.ground_clearance_m, 60e3);
            let mut tabulated = 0;
            for i in 0..400 {
                // Half log-uniform over 12 decades, half uniform.
                let w = if i % 2 == 0 {
                    60e3 * 10f64.powf(-12.0 * rng.next_f64())
                } else {
                    60e3 * rng.next_f64()
                };
                let Some(fast) = t.lookup(w) else { continue };
                tabulated += 1;
                let exact = t.exact(w).unwrap();
                worst = worst
                    .max(rel_err(
                        fast.rolling_resistance_n,
                        exact.rolling_resistance_n,
                    ))
                    .max(rel_err(fast.contact_area_m2, exact.contact_area_m2));
            }
            // The table, not the exact fallback, answers almost every load.
            assert!(
                tabulated >= 390,
                "{}: only {tabulated} of 400 tabulated",
                tire.name
            );
        }
        worst
    }

    #[test]
    fn table_agrees_with_the_exact_solve_at_random_loads() {
        let m = fixture::reference_like_machine();
        let worst = worst_error_at_random_loads(&m, 12345);
        assert!(worst < 1e-6, "worst relative error {worst:e}");
    }

    #[test]
    fn auto_mode_and_exact_entry_arc_refine_onto_the_mode_jump() {
        // With `auto` the tire switches between rigid and elastic at some load: R_x jumps there,
        // and the table must split onto the jump rather than interpolate across it.
        let mut m = fixture::reference_like_machine();
        m.options.entry_arc = crate::physics::EntryArcModel::Exact;
        for t in &mut m.tires {
            t.mode = crate::physics::ModeSetting::Auto;
        }
        let worst = worst_error_at_random_loads(&m, 777);
        assert!(worst < 1e-6, "worst relative error {worst:e}");
        let t = TireTable::build(&m.tires[0], &m.soil, &m.options, m.ground_clearance_m, 60e3);
        assert!(t.stats.deepest_split > 0, "{:?}", t.stats);
    }

    /// The AVX-512 batch lookup gives the portable one's values bit for bit, on smooth
    /// sinusoidal lanes (the sweep's case: windows nearly always hit) and on random loads,
    /// zeros, split pieces and loads out of range (where the groups go one by one).
    #[test]
    fn avx512_lookup_equals_the_portable_one() {
        if !crate::sweep::kernel::cpu_has_avx512() {
            eprintln!("no AVX-512 on this CPU: the portable lookup is the only one here");
            return;
        }
        let mut m = fixture::reference_like_machine();
        m.options.entry_arc = crate::physics::EntryArcModel::Exact;
        m.tires[1].mode = crate::physics::ModeSetting::Auto;
        let mut rng = fixture::Rng(99);
        for tire in &m.tires {
            let t = TireTable::build(tire, &m.soil, &m.options, m.ground_clearance_m, 60e3);
            for case in 0..40 {
                let n = 1 + (rng.next_f64() * 500.0) as usize;
                let (a, b) = (60e3 * rng.next_f64(), 30e3 * rng.next_f64());
                let loads: Vec<f64> = (0..n)
                    .map(|j| match case % 4 {
                        // Whole lanes of a sinusoid, clamped at zero as the kernel stores them.
                        0 | 1 => (a + b * (j as f64 * 0.017).cos()).max(0.0),
                        2 => 60e3 * 10f64.powf(-13.0 * rng.next_f64()),
                        _ => [0.0, 60e3, 1e6, 1e-300, 30e3][j % 5] * rng.next_f64().round(),
                    })
                    .collect();
                let out = |avx: bool| {
                    let (mut rx, mut area, mut ok) = (vec![0.0; n], vec![0.0; n], vec![false; n]);
                    let all = if avx {
                        // SAFETY: AVX-512 is present (checked above).
                        unsafe { t.lookup_main_avx512(&loads, &mut rx, &mut area, &mut ok) }
                    } else {
                        t.lookup_main_portable(&loads, &mut rx, &mut area, &mut ok)
                    };
                    (all, rx, area, ok)
                };
                let (all_a, rx_a, area_a, ok_a) = out(true);
                let (all_p, rx_p, area_p, ok_p) = out(false);
                assert_eq!(all_a, all_p, "case {case}");
                assert_eq!(ok_a, ok_p, "case {case}");
                for j in (0..n).filter(|&j| ok_p[j]) {
                    assert_eq!(
                        rx_a[j].to_bits(),
                        rx_p[j].to_bits(),
                        "case {case} load {}",
                        loads[j]
                    );
                    assert_eq!(area_a[j].to_bits(), area_p[j].to_bits(), "case {case}");
                }
            }
        }
    }
}
