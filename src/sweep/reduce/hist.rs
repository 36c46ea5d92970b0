//! Fixed-range histograms: the mergeable [`Histogram`] and its hot, run-counting form.

use serde::{Deserialize, Serialize};

use crate::sweep::simd::SupportedIsa;

pub(crate) const HIST_BINS: usize = 200;

pub(crate) const TWO_52: f64 = 4_503_599_627_370_496.0;

/// floor(u) for 0 <= u < 2^32, exactly, as the low bits of floor(u) + 2^52 (vectorises where a
/// float-to-integer cast does not).
#[inline(always)]
pub(crate) fn small_int(u: f64) -> u32 {
    (u.floor() + TWO_52).to_bits() as u32
}

/// A histogram's hot form: slot 0 under, 1..=bins the bins, bins+1 over, four interleaved
/// copies so that runs of equal bins (neighbouring theta1) do not wait on each other's stores.
#[derive(Debug, Clone)]
pub(crate) struct FastHist {
    pub(crate) lo: f64,
    pub(crate) scale: f64,
    pub(crate) top: f64,
    /// Power-of-two sized, so that a masked slot needs no bounds check.
    counts: Box<[u64; HIST_CAP]>,
}

/// Room for four interleaved copies of `HIST_BINS + 2` slots.
const HIST_CAP: usize = 1024;
const _: () = assert!(4 * (HIST_BINS + 2) <= HIST_CAP);

impl FastHist {
    pub(crate) fn new(h: &Histogram) -> FastHist {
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
    pub(crate) fn add(&mut self, x: f64, lane: usize) {
        let k = self.slot_of(x);
        self.counts[(4 * k + (lane & 3)) & (HIST_CAP - 1)] += 1;
    }

    /// The slot of `x` as [`Self::slot_of`] finds it, in a form that vectorises (the integer read
    /// from the bits of floor(u) + 2^52 rather than a saturating cast).
    // max/min, not clamp: a NaN must land in a slot, not index out of range.
    #[allow(clippy::manual_clamp)]
    #[inline(always)]
    pub(crate) fn slot_vec(&self, x: f64) -> u32 {
        small_int(
            ((x - self.lo) * self.scale + 1.0)
                .max(0.0)
                .min(self.top + 1.0),
        )
    }

    /// Counts the first `n` slots of `slots` (which it pads and truncates back to `n`), finding
    /// the runs with `isa`'s change masks.
    #[inline(always)]
    pub(crate) fn add_runs(&mut self, isa: SupportedIsa, slots: &mut Vec<u32>, n: usize) {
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
            isa.change_masks(&slots[64 * w0..], &mut masks[..nw]);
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
                    // In groups of four, so that each pose's copy is a constant offset.
                    for quad in slots[at..at + 64].chunks_exact(4) {
                        for (copy, &k) in quad.iter().enumerate() {
                            counts[(4 * k as usize + copy) & (HIST_CAP - 1)] += 1;
                        }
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

    pub(crate) fn into_histogram(self, mut h: Histogram) -> Histogram {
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

    pub(crate) fn scale(&self) -> f64 {
        self.counts.len() as f64 / (self.hi - self.lo)
    }

    pub(crate) fn merge(&mut self, o: &Histogram) {
        for (a, b) in self.counts.iter_mut().zip(&o.counts) {
            *a += b;
        }
        self.under += o.under;
        self.over += o.over;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
            let mut want = h.clone();
            for &k in &slots {
                match k as usize {
                    0 => want.under += 1,
                    b if b <= HIST_BINS => want.counts[b - 1] += 1,
                    _ => want.over += 1,
                }
            }
            for isa in crate::sweep::simd::Isa::available() {
                let mut fast = FastHist::new(&h);
                let mut row = slots.clone();
                fast.add_runs(isa.check().unwrap(), &mut row, n);
                assert_eq!(row, slots, "the slots are given back unchanged");
                let got = fast.into_histogram(h.clone());
                assert_eq!(got, want, "{isa}: case {case}, n {n}, p {p_change}");
            }
        }
    }
}
