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
//! The batch lookup of a theta1 lane (`TireTable::lookup_main`) takes, on a CPU with
//! AVX-512, eight loads at a time and picks their pieces' coefficients by permutes from a
//! window of 16 neighbouring pieces kept in registers (the table is also stored transposed for
//! it, code in [`crate::sweep::simd`]); elsewhere it evaluates each load's two cubics from the
//! piece's `[R_x, A]` pairs on one 64-byte line. Both give the scalar evaluation's values bit
//! for bit.
//!
//! Error control: every piece is checked against the exact solve at 1/6, 1/2 and 5/6; a piece
//! whose relative error there exceeds `ACCEPT_REL` (R_x or A) is split in two, recursively, so
//! kinks (the kc divisor switching between width and length) and jumps (an `auto` mode change)
//! get pieces that shrink onto them. A piece still failing at depth `MAX_DEPTH` (a relative
//! width below 2^-28), or one where the exact solve fails, is marked exact: loads there are solved
//! directly, as are loads below the last octave (< 1e-12 W_hi) and above `W_hi`. The claimed
//! bound, relative error of R_x and A below 1e-6 for every load, is measured densely by the
//! tests (random loads over the whole range) and by `boomsim sweep --bench`.

use rayon::prelude::*;

use super::simd::{eval_pair, SupportedIsa};
use crate::physics::terra::{solve_tire, TerraError};
use crate::physics::{ModelOptions, Soil, Tire};

/// Octaves below `W_hi` that are tabulated.
pub(crate) const OCTAVES: usize = 40;
pub(super) const SUB_BITS: u32 = 4;
/// Pieces per octave.
pub(crate) const SUB: usize = 1 << SUB_BITS;
/// A piece is accepted when its checks are within this relative error.
pub(crate) const ACCEPT_REL: f64 = 2e-8;
/// Deepest split of a main piece.
pub(crate) const MAX_DEPTH: u32 = 24;

pub(super) const FRAC_BITS: u32 = 52 - SUB_BITS;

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
    /// Rolling resistance, N.
    pub rolling_resistance_n: f64,
    /// Contact area, m^2.
    pub contact_area_m2: f64,
}

/// Build statistics, reported by the sweep.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct TableStats {
    /// Pieces of the table (load intervals, each a fitted polynomial or solved exactly).
    pub pieces: usize,
    /// Pieces solved exactly at every load (no fit met the error bound there).
    pub exact_pieces: usize,
    /// Deepest bisection of the load range.
    pub deepest_split: u32,
    /// Largest relative error seen at the accepted pieces' check points.
    pub max_check_rel_error: f64,
    /// Direct tire solves spent building and checking the table.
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
    /// checks, each coefficient as the pair `[R_x, A]` so that both cubics of a load come from
    /// one 64-byte line.
    main_pair: Box<[Pairs; MAIN_SLOTS]>,
    main_kind: Box<[u32; MAIN_SLOTS]>,
    /// The main pieces transposed for the AVX-512 lookup: `lane_coef[m][k]` is coefficient m
    /// (R_x c0..c3, then A c0..c3) of piece k, and `lane_kind[k]` is 0 for a cubic piece, -1
    /// otherwise; padded by [`WINDOW`] so that any 16-piece window starting at a slot is in
    /// bounds.
    lane_coef: Box<[[f64; LANE_SLOTS]; 8]>,
    lane_kind: Box<[i64; LANE_SLOTS]>,
    /// The table's build statistics.
    pub stats: TableStats,
}

/// Pieces one AVX-512 permute selects from (two registers of eight).
pub(super) const WINDOW: usize = 16;
pub(super) const LANE_SLOTS: usize = MAIN_SLOTS + WINDOW;

/// One piece's coefficients `[R_x c_m, A c_m]` for m = 0..4, on one 64-byte line.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct Pairs([[f64; 2]; 4]);

/// Loads per block of the batch lookup (its index and position scratch live on the stack).
pub(super) const BLOCK: usize = 64;

/// A power of two at least `OCTAVES * SUB`.
const MAIN_SLOTS: usize = 1024;
const _: () = assert!(OCTAVES * SUB < MAIN_SLOTS);
/// The slot of loads outside the tabulated octaves: past the main pieces, so never a cubic.
pub(super) const OUTSIDE_SLOT: u32 = MAIN_SLOTS as u32 - 1;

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
    pub(crate) fn lookup_main(
        &self,
        isa: SupportedIsa,
        loads: &[f64],
        rx: &mut [f64],
        area: &mut [f64],
        ok: &mut [bool],
    ) -> bool {
        isa.lookup_main(self, loads, rx, area, ok)
    }

    /// `1 / W_hi`.
    pub(super) fn inv_w_hi(&self) -> f64 {
        self.inv_w_hi
    }

    /// The main pieces transposed (coefficient m of piece k at `[m][k]`) and their kinds (0
    /// for a cubic), padded so that any 16-piece window from a slot up to [`OUTSIDE_SLOT`]
    /// is in bounds.
    pub(super) fn lanes(&self) -> (&[[f64; LANE_SLOTS]; 8], &[i64; LANE_SLOTS]) {
        (&self.lane_coef, &self.lane_kind)
    }

    /// R_x and area at position `t` of main slot `k`, and whether the slot is a cubic (else
    /// the values are meaningless).
    #[inline(always)]
    pub(super) fn main_eval(&self, k: u32, t: f64) -> (f64, f64, bool) {
        let k = k as usize & (MAIN_SLOTS - 1);
        let (r, a) = eval_pair(&self.main_pair[k].0, t);
        (r, a, self.main_kind[k] == KIND_CUBIC)
    }

    /// The main piece of a load and its position in it, read from the bits of `W / W_hi`: for
    /// `W / W_hi` in (0, 1) the sign is 0 and the biased exponent is 1022 - octave. Zero,
    /// negative and non-finite loads, loads at or above `W_hi` and the octaves below the table
    /// all land outside 0..OCTAVES (as u64, negative octaves wrap to huge values) and get
    /// [`OUTSIDE_SLOT`], which is never a cubic. Plain arithmetic, so that loops over it
    /// vectorise.
    #[inline(always)]
    pub(super) fn main_slot(&self, load_n: f64) -> (u32, f64) {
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
    pub(super) fn main_each(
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
            let o;
            (rx[q], area[q], o) = self.main_eval(k, t);
            ok[q] = o;
            all &= o;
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

    /// The largest load the table covers, N.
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
    pub(crate) fn lookup(&self, load_n: f64) -> Option<TireSample> {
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
    pub(crate) fn response(&self, load_n: f64) -> Result<TireSample, TerraError> {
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
        let Ok(avx512) = crate::sweep::simd::Isa::Avx512.check() else {
            eprintln!("no AVX-512 on this CPU: the portable lookup is the only one here");
            return;
        };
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
                    let isa = if avx {
                        avx512
                    } else {
                        crate::sweep::simd::SupportedIsa::PORTABLE
                    };
                    let all = t.lookup_main(isa, &loads, &mut rx, &mut area, &mut ok);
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
