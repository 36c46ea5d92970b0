//! Streaming results of a sweep: nothing is stored per pose, and nothing grows with the number
//! of poses (the front holds at most `FRONT_COLUMNS` poses, the heat maps at most
//! [`MAP_MAX_X`] x [`MAP_MAX_Y`] cells). Every result is a min, a max, a count, an exact integer
//! sum, a per-cell reduction or a set (the column Pareto front) with deterministic
//! tie-breaking (the smaller pose index wins), so shards merge to exactly the unsharded result
//! whatever the order of the work.
//!
//! [`Accum`] is the mergeable, serialisable state (a shard file holds one); `ThreadAcc` is its
//! hot, per-thread form.
//!
//! By concern: `extreme` (min/max with the pose), `hist` (histograms), [`front`] (the Pareto
//! front), [`maps`] (heat maps), [`layout`] (what all accumulators of a sweep share),
//! `lane` (the clean-lane pass), [`thread`] (the per-thread accumulator); the merge here.

use serde::{Deserialize, Serialize};

use super::grid::Shard;

pub(crate) mod extreme;
pub mod front;
pub(crate) mod hist;
pub(crate) mod lane;
pub mod layout;
pub mod maps;
pub mod thread;

pub(crate) use extreme::Extreme;
use extreme::{merge_max, merge_min};
pub(crate) use front::{column_front, FrontPoint};
pub(crate) use hist::Histogram;
pub(crate) use layout::{probe_spec, Layout};
pub(crate) use maps::{Binning, CountMap2, SliceSpec};
pub use maps::{Map2, MAP_MAX_X, MAP_MAX_Y};
pub(crate) use thread::ThreadAcc;

/// Mergeable sweep state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Accum {
    /// A hash of the grid and machine: only states of one sweep merge.
    pub grid_fingerprint: String,
    /// Outer-tuple ranges covered, sorted; a full sweep is `[(0, n_outer)]`.
    pub covered: Vec<(u64, u64)>,
    /// Poses in the covered tuples.
    pub poses_total: u64,
    /// Poses blocked by interference.
    pub poses_interfering: u64,
    /// Poses evaluated.
    pub poses_evaluated: u64,
    /// Poses whose solve failed.
    pub poses_failed: u64,
    /// Poses that roll over.
    pub poses_rollover: u64,
    /// Poses in equilibrium with a wheel off the ground.
    pub poses_liftoff: u64,
    /// Poses in equilibrium whose longitudinal margin is below 1.
    pub poses_longitudinal_slip: u64,
    /// Poses in equilibrium whose lateral margin is below 1.
    pub poses_lateral_skid: u64,
    /// Poses rollover-free and below no margin... (stable and mobile): in equilibrium,
    /// longitudinal and lateral margins >= 1.
    pub poses_stable_and_mobile: u64,
    /// Poses each interference pair blocked, in the order of the shard's pair names.
    pub pair_hits: Vec<u64>,
    /// Each wheel's smallest normal load (N) and its pose index, over the poses in equilibrium.
    pub wheel_min_load: [Option<Extreme>; 4],
    /// Each wheel's largest normal load (N) and its pose index.
    pub wheel_max_load: [Option<Extreme>; 4],
    /// Smallest stability margin (m) and its pose index.
    pub margin_min: Option<Extreme>,
    /// Largest stability margin (m) and its pose index.
    pub margin_max: Option<Extreme>,
    /// Smallest total rolling resistance (N) and its pose index.
    pub rx_min: Option<Extreme>,
    /// Largest total rolling resistance (N) and its pose index.
    pub rx_max: Option<Extreme>,
    /// Smallest longitudinal mobility margin and its pose index; `None` while unbounded everywhere.
    pub longitudinal_min: Option<Extreme>,
    /// Smallest lateral mobility margin and its pose index; `None` while unbounded everywhere.
    pub lateral_min: Option<Extreme>,
    /// Sum of total R_x over poses in equilibrium, in mN (exact integer arithmetic).
    pub rx_sum_mn: u128,
    /// Histogram of the stability margin, m.
    pub hist_margin: Histogram,
    /// Histogram of the total rolling resistance, N.
    pub hist_rx: Histogram,
    /// Histograms of each wheel's normal load, N.
    pub hist_load: [Histogram; 4],
    /// The Pareto front of total R_x against margin, one pose at most per R_x column of this
    /// width (see `column_front`).
    pub front_rx_step_n: f64,
    /// The front's poses (R_x, margin, index), sorted by R_x.
    pub front: Vec<FrontPoint>,
    /// Worst margin over the other variables, per theta1 x theta3 cell, m.
    pub worst_margin: Map2,
    /// Margin at full extension, per theta1 x theta3 cell, m.
    pub slice_margin: Map2,
    /// Total rolling resistance at full extension, per theta1 x theta3 cell, N.
    pub slice_rx: Map2,
    /// Rollover counts per theta3 x extension cell.
    pub rollover_map: CountMap2,
    /// Where the full-extension slice lies on the grid.
    pub slice: SliceSpec,
}

/// Why two sweep states do not merge.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MergeError {
    /// States of different grids or machines.
    #[error("shard files come from different grids or machines:\n  {a}\n  {b}")]
    DifferentGrids {
        /// The first state's fingerprint.
        a: String,
        /// The other's.
        b: String,
    },
    /// Two states cover the same outer tuples (the range covered twice).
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
    pub(crate) fn is_complete(&self, n_outer: u64) -> bool {
        self.covered == [(0, n_outer)]
    }
}

/// The shard a state was computed for, for file names.
pub(crate) fn shard_name(shard: Shard) -> String {
    format!("shard-{}-of-{}", shard.index, shard.count)
}
