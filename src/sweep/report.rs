//! Sweep results as numbers: the shard file (the whole mergeable state, JSON), the summary, the
//! Pareto front's rows ([`front_rows`]) and the heat maps' cells ([`maps`]). The sweep computes;
//! it does not draw or write: `output::figure::sweep` draws the maps beside the other figures
//! and writes every file.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::grid::{Axis, GridSpec, PoseGrid, Shard};
use super::interference::PairName;
use super::reduce::{Accum, Extreme, Map2, MergeError};
use super::run::SweepOutput;
use super::tire_table::TableStats;
use crate::physics::{PoseVar, WheelId};
use crate::report::NonFiniteError;

/// Why reading, merging or summarising shard files failed.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// Reading or writing a file failed; the cause follows in the error chain.
    #[error("{action} {path}")]
    Io {
        /// What was being done ("reading", "writing").
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A file that does not parse as a shard file of this format.
    #[error("{path} is not a boomsim sweep shard file: {msg}")]
    BadShardFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with it (the parser's message or the format found).
        msg: String,
    },
    /// A shard file that is not a regular file, or larger than [`MAX_SHARD_FILE_BYTES`]
    /// (the message names the file).
    #[error("{0}")]
    Input(String),
    /// A shard file that parses but does not hold together (counts above the poses, sizes
    /// that disagree with the grid).
    #[error("{path}: not a consistent sweep shard file: {why}")]
    Inconsistent {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// Two shards of different runs: which setting differs, with both values.
    #[error("{what} differs ({a} in the first, {b} in this one); merge shards of one run")]
    Mismatch {
        /// The setting (`--step-deg`, `the resolved scenario`, ...).
        what: String,
        /// Its value in the shards merged so far.
        a: String,
        /// Its value in the other file.
        b: String,
    },
    /// The shards' accumulators do not merge (different layouts).
    #[error(transparent)]
    Merge(#[from] MergeError),
    /// A number of the summary is not finite (nothing more is written).
    #[error("sweep summary: {0}")]
    NonFinite(#[from] NonFiniteError),
}

pub(crate) const SHARD_FORMAT: &str = "boomsim-sweep-shard/1";

/// Largest sweep shard file a merge reads (a shard of the default grid is a few MB: its maps
/// are at most 512 x 256 cells whatever the grid).
pub const MAX_SHARD_FILE_BYTES: u64 = 64 << 20;

/// One grid axis as stored in a shard file: the pose variable and its values in internal units (rad
/// or m), ascending.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisRecord {
    /// The pose variable this axis steps.
    pub var: PoseVar,
    /// Its values, rad for the angles and m for the extension.
    pub values: Vec<f64>,
}

/// Everything a shard computed, enough to merge and report without the scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardFile {
    /// The file format tag, `boomsim-sweep-shard/1`.
    pub format: String,
    /// The scenario's name.
    pub scenario: String,
    /// Where the scenario came from (its file, or the preset's name).
    pub origin: String,
    /// The resolved scenario, so that shards of different settings are never merged.
    pub scenario_toml: String,
    /// The shards this state covers (one when swept, several after merging).
    pub shards: Vec<Shard>,
    /// The grid spacing the sweep ran with.
    pub spec: GridSpec,
    /// The theta1 axis (the inner, tabulated one).
    pub theta1: AxisRecord,
    /// The outer axes (theta2, theta3, theta4, extension), in nesting order.
    pub outer: Vec<AxisRecord>,
    /// The interference pairs checked, in the order of the pair counters.
    pub pair_names: Vec<PairName>,
    /// The pairs left out of the check (touching at the neutral pose, e.g. the pedestal on the
    /// frame).
    pub excluded_pairs: Vec<PairName>,
    /// The tire tables' sizes and checked errors, one per tire.
    pub table_stats: Vec<TableStats>,
    /// Time spent preparing (tire tables, statics, interference setup), s.
    pub setup_s: f64,
    /// Time spent sweeping, s (summed over merged shards).
    pub sweep_s: f64,
    /// Worker threads the sweep ran on.
    pub threads: usize,
    /// The mergeable results (counters, extremes, histograms, front, maps).
    pub accum: Accum,
}

impl ShardFile {
    /// A shard file from a finished sweep of one shard, with the scenario's name, its source and
    /// its resolved TOML (the check against merging different runs).
    pub fn new(
        out: SweepOutput,
        scenario: &str,
        origin: &str,
        scenario_toml: &str,
        shard: Shard,
    ) -> ShardFile {
        let rec = |a: &Axis| AxisRecord {
            var: a.var,
            values: a.values.clone(),
        };
        ShardFile {
            format: SHARD_FORMAT.into(),
            scenario: scenario.into(),
            origin: origin.into(),
            scenario_toml: scenario_toml.into(),
            shards: vec![shard],
            spec: out.grid.spec,
            theta1: rec(&out.grid.theta1),
            outer: out.grid.outer.iter().map(rec).collect(),
            pair_names: out.pair_names,
            excluded_pairs: out.excluded_pairs,
            table_stats: out.table_stats,
            setup_s: out.setup_s,
            sweep_s: out.sweep_s,
            threads: out.threads,
            accum: out.accum,
        }
    }

    /// The pose grid this shard belongs to, rebuilt from the stored axes.
    pub fn grid(&self) -> PoseGrid {
        let ax = |a: &AxisRecord| Axis {
            var: a.var,
            values: a.values.clone(),
        };
        PoseGrid {
            spec: self.spec,
            theta1: ax(&self.theta1),
            outer: self.outer.iter().map(ax).collect(),
        }
    }

    /// Reads and checks a shard file (JSON of this format); errors name the file.
    /// Only a regular file is opened (a FIFO would block, a device would not end), and at most
    /// [`MAX_SHARD_FILE_BYTES`] of it read; then [`ShardFile::validate`].
    pub fn read(path: &Path) -> Result<ShardFile, ReportError> {
        let bytes = crate::input::read_capped(path, MAX_SHARD_FILE_BYTES)
            .map_err(|e| ReportError::Input(e.to_string()))?;
        ShardFile::parse(path, &bytes)
    }

    /// Parses and checks the bytes of a shard file; `path` names it in errors.
    pub fn parse(path: &Path, bytes: &[u8]) -> Result<ShardFile, ReportError> {
        let f: ShardFile =
            serde_json::from_slice(bytes).map_err(|e| ReportError::BadShardFile {
                path: path.to_path_buf(),
                msg: e.to_string(),
            })?;
        if f.format != SHARD_FORMAT {
            return Err(ReportError::BadShardFile {
                path: path.to_path_buf(),
                msg: format!("format `{}`, expected `{SHARD_FORMAT}`", f.format),
            });
        }
        f.validate().map_err(|why| ReportError::Inconsistent {
            path: path.to_path_buf(),
            why,
        })?;
        Ok(f)
    }

    /// Checks that the file holds together: its grid (finite axes, the fingerprint of its
    /// accumulator), its shards (1 to `MAX_SHARDS`, none empty) and the outer tuples they
    /// cover, the counts against the poses covered, and every histogram, map, extreme and
    /// front point against the grid.
    pub fn validate(&self) -> Result<(), String> {
        let all_axes = std::iter::once(&self.theta1).chain(&self.outer);
        for a in all_axes {
            if a.values.is_empty() || a.values.iter().any(|v| !v.is_finite()) {
                return Err(format!(
                    "the {} axis has no values or a non-finite one",
                    a.var.field_name()
                ));
            }
            if a.values.windows(2).any(|w| !(w[0] < w[1])) {
                return Err(format!("the {} axis is not ascending", a.var.field_name()));
            }
        }
        if !(self.spec.step_deg.is_finite() && self.spec.ext_step_m.is_finite()) {
            return Err("the grid steps are not finite".into());
        }
        let n1 = self.theta1.values.len() as u64;
        let n_outer = self
            .outer
            .iter()
            .try_fold(1u64, |n, a| n.checked_mul(a.values.len() as u64))
            .ok_or("the grid's outer tuples overflow")?;
        let n_poses = n_outer.checked_mul(n1).ok_or("the grid's poses overflow")?;
        if self.accum.grid_fingerprint != super::reduce::layout::fingerprint(&self.grid()) {
            return Err("the accumulator's grid fingerprint is not that of the stored axes".into());
        }
        if self.shards.is_empty() {
            return Err("no shards listed".into());
        }
        for sh in &self.shards {
            if sh.count == 0 || sh.count > crate::shard_env::MAX_SHARDS || sh.index >= sh.count {
                return Err(format!(
                    "shard {}/{}: the count must be 1 to {} and the index below it",
                    sh.index,
                    sh.count,
                    crate::shard_env::MAX_SHARDS
                ));
            }
            if sh.count > n_outer {
                return Err(format!(
                    "{} shards of {n_outer} outer tuples: every shard must hold at least one",
                    sh.count
                ));
            }
        }
        let a = &self.accum;
        let mut last_end = 0u64;
        let mut covered = 0u64;
        for (i, &(lo, hi)) in a.covered.iter().enumerate() {
            if lo > hi || hi > n_outer || (i > 0 && lo < last_end) {
                return Err(format!(
                    "covered range {lo}..{hi} is not an ordered, disjoint range of 0..{n_outer}"
                ));
            }
            last_end = hi;
            covered += hi - lo;
        }
        if let [sh] = self.shards.as_slice() {
            let (lo, hi) = sh.outer_range(n_outer);
            if a.covered != [(lo, hi)] {
                return Err(format!(
                    "shard {}/{} covers outer tuples {:?}, not its own {lo}..{hi}",
                    sh.index, sh.count, a.covered
                ));
            }
        }
        let total = covered * n1;
        if a.poses_total != total {
            return Err(format!(
                "poses_total {} is not the {total} poses of the tuples covered",
                a.poses_total
            ));
        }
        if a.poses_interfering.checked_add(a.poses_evaluated) != Some(total) {
            return Err(format!(
                "poses_interfering {} + poses_evaluated {} is not poses_total {total}",
                a.poses_interfering, a.poses_evaluated
            ));
        }
        let sub = [
            ("poses_failed", a.poses_failed),
            ("poses_rollover", a.poses_rollover),
            ("poses_liftoff", a.poses_liftoff),
            ("poses_longitudinal_slip", a.poses_longitudinal_slip),
            ("poses_lateral_skid", a.poses_lateral_skid),
            ("poses_stable_and_mobile", a.poses_stable_and_mobile),
        ];
        for (name, v) in sub {
            if v > a.poses_evaluated {
                return Err(format!(
                    "{name} {v} is above poses_evaluated {}",
                    a.poses_evaluated
                ));
            }
        }
        if a.pair_hits.len() != self.pair_names.len() || a.pair_hits.iter().any(|&h| h > total) {
            return Err(format!(
                "{} interference counts for {} pairs (one per pair, each at most the poses)",
                a.pair_hits.len(),
                self.pair_names.len()
            ));
        }
        let hists = [&a.hist_margin, &a.hist_rx]
            .into_iter()
            .chain(a.hist_load.iter());
        for h in hists {
            let sum = h
                .counts
                .iter()
                .chain([&h.under, &h.over])
                .try_fold(0u64, |s, &c| s.checked_add(c));
            if h.counts.is_empty()
                || h.counts.len() > 1 << 20
                || !(h.lo.is_finite() && h.hi.is_finite() && h.lo < h.hi)
                || sum.is_none_or(|s| s > total)
            {
                return Err(format!(
                    "the histogram of {} is broken (no bins, a bad range, or more counts than poses)",
                    h.quantity
                ));
            }
        }
        let extremes = a
            .wheel_min_load
            .iter()
            .chain(&a.wheel_max_load)
            .chain([
                &a.margin_min,
                &a.margin_max,
                &a.rx_min,
                &a.rx_max,
                &a.longitudinal_min,
                &a.lateral_min,
            ])
            .flatten();
        for e in extremes {
            if !e.value.is_finite() || e.index >= n_poses {
                return Err(format!(
                    "an extreme ({} at pose {}) is not finite or not a pose of the grid",
                    e.value, e.index
                ));
            }
        }
        if !(a.front_rx_step_n.is_finite() && a.front_rx_step_n > 0.0)
            || a.front
                .iter()
                .any(|p| !(p.rx_n.is_finite() && p.margin_m.is_finite()) || p.index >= n_poses)
        {
            return Err("the Pareto front has a non-finite point, a pose off the grid or a bad column width".into());
        }
        let axis_len = |v: PoseVar| {
            if v == PoseVar::Theta1 {
                Some(n1 as usize)
            } else {
                self.outer
                    .iter()
                    .find(|a| a.var == v)
                    .map(|a| a.values.len())
            }
        };
        let bins_ok = |b: &super::reduce::Binning, v: PoseVar, cells: usize| {
            axis_len(v) == Some(b.n)
                && b.factor >= 1
                && b.cells == b.n.div_ceil(b.factor)
                && b.cells == cells
        };
        for m in [&a.worst_margin, &a.slice_margin, &a.slice_rx] {
            if !bins_ok(&m.x_bins, m.x_var, m.nx)
                || !bins_ok(&m.y_bins, m.y_var, m.ny)
                || m.nx.checked_mul(m.ny) != Some(m.cells.len())
                || m.cells.iter().flatten().any(|v| !v.is_finite())
            {
                return Err(format!(
                    "the map of {} does not fit its axes ({} x {} cells, {} given)",
                    m.quantity,
                    m.nx,
                    m.ny,
                    m.cells.len()
                ));
            }
        }
        let r = &a.rollover_map;
        if !bins_ok(&r.x_bins, r.x_var, r.nx)
            || !bins_ok(&r.y_bins, r.y_var, r.ny)
            || r.nx.checked_mul(r.ny) != Some(r.rollover.len())
            || r.evaluated.len() != r.rollover.len()
            || r.rollover.iter().zip(&r.evaluated).any(|(a, b)| a > b)
        {
            return Err(
                "the rollover map does not fit its axes or counts more rollovers than poses".into(),
            );
        }
        for &(v, i) in &a.slice.fixed {
            if axis_len(v).is_none_or(|n| i as usize >= n) {
                return Err(format!(
                    "the maps' slice index {i} of {} is off its axis",
                    v.field_name()
                ));
            }
        }
        Ok(())
    }

    /// The shard as JSON (what `sweep --shard` writes).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Merges another shard of the same run.
    pub fn merge(&mut self, o: &ShardFile) -> Result<(), ReportError> {
        if let Some((what, a, b)) = self.differs(o) {
            return Err(ReportError::Mismatch { what, a, b });
        }
        self.accum.merge(&o.accum)?;
        self.shards.extend(&o.shards);
        self.shards.sort_by_key(|s| (s.count, s.index));
        self.setup_s += o.setup_s;
        self.sweep_s += o.sweep_s;
        Ok(())
    }

    /// The first setting in which `o` differs from this state, with both values.
    fn differs(&self, o: &ShardFile) -> Option<(String, String, String)> {
        let pair = |w: &str, a: String, b: String| Some((w.to_string(), a, b));
        if self.spec.step_deg != o.spec.step_deg {
            return pair(
                "--step-deg",
                self.spec.step_deg.to_string(),
                o.spec.step_deg.to_string(),
            );
        }
        if self.spec.ext_step_m != o.spec.ext_step_m {
            return pair(
                "--ext-step-m",
                self.spec.ext_step_m.to_string(),
                o.spec.ext_step_m.to_string(),
            );
        }
        if self.scenario_toml != o.scenario_toml {
            // The first line of the resolved scenarios that differs.
            let line = self
                .scenario_toml
                .lines()
                .zip(o.scenario_toml.lines())
                .find(|(a, b)| a != b)
                .map(|(a, b)| (a.trim().to_string(), b.trim().to_string()))
                .unwrap_or_else(|| ("(shorter)".into(), "(longer)".into()));
            let origins = if self.origin == o.origin {
                String::new()
            } else {
                format!(" ({} against {})", self.origin, o.origin)
            };
            return pair(
                &format!("the resolved scenario{origins}"),
                format!("`{}`", line.0),
                format!("`{}`", line.1),
            );
        }
        None
    }
}

/// A pose in user units with its flat index.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseRecord {
    /// The pose's flat index in the grid (theta1 innermost).
    pub index: u64,
    /// The pose variables, as `solve --json` writes them (same keys, at this level).
    #[serde(flatten)]
    pub pose: crate::report::PoseRecord,
}

pub(crate) fn pose_record(grid: &PoseGrid, index: u64) -> PoseRecord {
    PoseRecord {
        index,
        pose: (&grid.pose_of_index(index)).into(),
    }
}

/// A value and the pose where the sweep met it (an extreme).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ValueAt {
    /// The value, in the unit of the summary key holding it (`_m`, `_n`, or a ratio).
    pub value: f64,
    /// The pose it occurs at.
    pub pose: PoseRecord,
}

fn at(grid: &PoseGrid, e: Option<Extreme>) -> Option<ValueAt> {
    e.map(|e| ValueAt {
        value: e.value,
        pose: pose_record(grid, e.index),
    })
}

/// One wheel's normal-load envelope over the poses in static equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WheelEnvelope {
    /// The wheel's name (`front_left`, ...).
    pub wheel: &'static str,
    /// Smallest normal load, N; `None` when no pose was in equilibrium.
    pub min_load_n: Option<f64>,
    /// The pose of the smallest load; `None` as for `min_load_n`.
    pub min_pose: Option<PoseRecord>,
    /// Largest normal load, N; `None` when no pose was in equilibrium.
    pub max_load_n: Option<f64>,
    /// The pose of the largest load.
    pub max_pose: Option<PoseRecord>,
}

/// How many poses one interference pair blocked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairCount {
    /// The first body of the pair (a truck part, a boom link or `ground`).
    pub a: String,
    /// The second body.
    pub b: String,
    /// Poses at which the two bodies overlap.
    pub poses: u64,
}

/// One row of the rollover-free region: at this theta3, how far the boom extends without any pose
/// rolling over.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RolloverFreeRow {
    /// The boom elevation of the row, deg (the first grid value of the map cell).
    pub theta3_deg: f64,
    /// Largest extension such that no pose at this theta3 with that or less extension rolls
    /// over (any theta1, theta4); `None` if even the retracted boom rolls over somewhere.
    pub max_ext_m: Option<f64>,
}

/// The JSON summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The scenario's name.
    pub scenario: String,
    /// Where the scenario came from (its file, or the preset's name).
    pub origin: String,
    /// Whether every shard of the grid is in (false for a partial merge).
    pub complete: bool,
    /// The shards merged, sorted by count and index.
    pub shards: Vec<Shard>,
    /// The angle step of the grid, deg.
    pub step_deg: f64,
    /// The extension step of the grid, m.
    pub ext_step_m: f64,
    /// Each axis as (pose key, number of values, first value, last value) in user units (deg, m).
    pub axes: Vec<(String, usize, f64, f64)>,
    /// Poses in the grid (in the shards present).
    pub poses_total: u64,
    /// Poses evaluated (not blocked by interference).
    pub poses_evaluated: u64,
    /// Poses skipped because boom, truck or ground interfere.
    pub poses_interfering: u64,
    /// Poses whose solve failed (counted, not in any envelope).
    pub poses_failed: u64,
    /// Evaluated poses that roll over (no static equilibrium with all wheels' loads >= 0).
    pub poses_rollover: u64,
    /// `poses_rollover / poses_evaluated`, 0 to 1 (0 when nothing was evaluated).
    pub rollover_fraction: f64,
    /// Poses in equilibrium with at least one wheel off the ground.
    pub poses_liftoff: u64,
    /// Poses in equilibrium whose longitudinal mobility margin is below 1 (the driven wheels slip).
    pub poses_longitudinal_slip: u64,
    /// Poses in equilibrium whose lateral mobility margin is below 1 (the truck skids sideways).
    pub poses_lateral_skid: u64,
    /// Poses in equilibrium with both mobility margins at least 1 (or unbounded).
    pub poses_stable_and_mobile: u64,
    /// `setup_s + sweep_s`, s.
    pub elapsed_s: f64,
    /// Time preparing the tables and the statics, s.
    pub setup_s: f64,
    /// Time sweeping, s.
    pub sweep_s: f64,
    /// `poses_total / sweep_s` (0 when no time was measured).
    pub poses_per_s: f64,
    /// Worker threads.
    pub threads: usize,
    /// Over the poses in static equilibrium (rollover poses excluded).
    pub wheels: Vec<WheelEnvelope>,
    /// Smallest stability margin over the poses in equilibrium (m) and its pose; `None` when none
    /// was.
    pub margin_min_m: Option<ValueAt>,
    /// Largest stability margin (m) and its pose; `None` when no pose was in equilibrium.
    pub margin_max_m: Option<ValueAt>,
    /// Smallest total rolling resistance (N) and its pose; `None` when no pose was in equilibrium.
    pub rolling_resistance_min_n: Option<ValueAt>,
    /// Largest total rolling resistance (N) and its pose; `None` as above.
    pub rolling_resistance_max_n: Option<ValueAt>,
    /// Mean total rolling resistance over the poses in equilibrium, N; `None` when none was.
    pub rolling_resistance_mean_n: Option<f64>,
    /// Smallest longitudinal mobility margin (capacity over demand) and its pose; `None` when there
    /// was no demand at any pose.
    pub longitudinal_margin_min: Option<ValueAt>,
    /// Smallest lateral mobility margin and its pose; `None` when there was no demand at any pose.
    pub lateral_margin_min: Option<ValueAt>,
    /// The interference pairs that blocked at least one pose, with their counts.
    pub interference_pairs: Vec<PairCount>,
    /// The pairs left out of the interference check.
    pub interference_pairs_excluded: Vec<PairName>,
    /// The rollover-free extension for each theta3 cell of the rollover map.
    pub rollover_free: Vec<RolloverFreeRow>,
    /// Poses kept on the Pareto front (rolling resistance against stability margin).
    pub pareto_front_points: usize,
    /// Width of the front's R_x columns: the front keeps one pose per column at most, and
    /// covers every pose of the exact front within this much R_x.
    pub pareto_front_rx_step_n: f64,
    /// The margin, rolling resistance and four wheel-load histograms, in that order.
    pub histograms: Vec<super::reduce::Histogram>,
    /// The tire tables' sizes and checked errors.
    pub tire_tables: Vec<TableStats>,
    /// The files written (paths as given), in writing order.
    pub files: Vec<String>,
}

/// The summary of a (merged) shard file; `files` is what the caller wrote.
pub fn summary(f: &ShardFile, files: Vec<String>) -> Summary {
    let grid = f.grid();
    let a = &f.accum;
    let in_eq = a.poses_evaluated - a.poses_failed - a.poses_rollover;
    let wheels = WheelId::ALL
        .iter()
        .map(|w| {
            let (lo, hi) = (
                at(&grid, a.wheel_min_load[w.index()]),
                at(&grid, a.wheel_max_load[w.index()]),
            );
            WheelEnvelope {
                wheel: w.name(),
                min_load_n: lo.as_ref().map(|v| v.value),
                min_pose: lo.map(|v| v.pose),
                max_load_n: hi.as_ref().map(|v| v.value),
                max_pose: hi.map(|v| v.pose),
            }
        })
        .collect();
    let m = &a.rollover_map;
    let ext_values = &grid
        .outer_axis(PoseVar::Ext)
        .map(|x| x.1.values.clone())
        .unwrap_or_default();
    let t3_values = &grid
        .outer_axis(PoseVar::Theta3)
        .map(|x| x.1.values.clone())
        .unwrap_or_default();
    // One row per map cell of theta3 (one theta3 value each unless the grid is finer than the
    // map), the extension the last cell free of rollover reaches.
    let rollover_free = (0..m.nx)
        .map(|c3| {
            let mut best = None;
            for ce in 0..m.ny {
                if m.rollover[c3 + m.nx * ce] > 0 {
                    break;
                }
                best = Some(ext_values[m.y_bins.range(ce).end - 1]);
            }
            RolloverFreeRow {
                theta3_deg: t3_values[m.x_bins.range(c3).start].to_degrees(),
                max_ext_m: best,
            }
        })
        .collect();
    let elapsed_s = f.setup_s + f.sweep_s;
    let mut axes = vec![(
        f.theta1.var.field_name().to_string(),
        f.theta1.values.len(),
        user(f.theta1.var, f.theta1.values[0]),
        user(f.theta1.var, *f.theta1.values.last().unwrap_or(&0.0)),
    )];
    for o in &f.outer {
        axes.push((
            o.var.field_name().to_string(),
            o.values.len(),
            user(o.var, o.values[0]),
            user(o.var, *o.values.last().unwrap_or(&0.0)),
        ));
    }
    let mut hist = vec![a.hist_margin.clone(), a.hist_rx.clone()];
    hist.extend(a.hist_load.iter().cloned());
    Summary {
        scenario: f.scenario.clone(),
        origin: f.origin.clone(),
        complete: a.is_complete(grid.n_outer()),
        shards: f.shards.clone(),
        step_deg: f.spec.step_deg,
        ext_step_m: f.spec.ext_step_m,
        axes,
        poses_total: a.poses_total,
        poses_evaluated: a.poses_evaluated,
        poses_interfering: a.poses_interfering,
        poses_failed: a.poses_failed,
        poses_rollover: a.poses_rollover,
        rollover_fraction: if a.poses_evaluated > 0 {
            a.poses_rollover as f64 / a.poses_evaluated as f64
        } else {
            0.0
        },
        poses_liftoff: a.poses_liftoff,
        poses_longitudinal_slip: a.poses_longitudinal_slip,
        poses_lateral_skid: a.poses_lateral_skid,
        poses_stable_and_mobile: a.poses_stable_and_mobile,
        elapsed_s,
        setup_s: f.setup_s,
        sweep_s: f.sweep_s,
        poses_per_s: if f.sweep_s > 0.0 {
            a.poses_total as f64 / f.sweep_s
        } else {
            0.0
        },
        threads: f.threads,
        wheels,
        margin_min_m: at(&grid, a.margin_min),
        margin_max_m: at(&grid, a.margin_max),
        rolling_resistance_min_n: at(&grid, a.rx_min),
        rolling_resistance_max_n: at(&grid, a.rx_max),
        rolling_resistance_mean_n: (in_eq > 0).then(|| a.rx_sum_mn as f64 * 1e-3 / in_eq as f64),
        longitudinal_margin_min: at(&grid, a.longitudinal_min),
        lateral_margin_min: at(&grid, a.lateral_min),
        interference_pairs: f
            .pair_names
            .iter()
            .zip(&a.pair_hits)
            .filter(|(_, &c)| c > 0)
            .map(|(p, &c)| PairCount {
                a: p.a.clone(),
                b: p.b.clone(),
                poses: c,
            })
            .collect(),
        interference_pairs_excluded: f.excluded_pairs.clone(),
        rollover_free,
        pareto_front_points: a.front.len(),
        pareto_front_rx_step_n: a.front_rx_step_n,
        histograms: hist,
        tire_tables: f.table_stats.clone(),
        files,
    }
}

fn user(var: PoseVar, x: f64) -> f64 {
    if var.is_angle() {
        x.to_degrees()
    } else {
        x
    }
}

/// One pose of the Pareto front: its total rolling resistance, its stability margin and the
/// pose (with its flat index), with the keys of `solve --json` (the CSV's columns through the
/// column table: `pose_index`, `pose_theta1_deg`, ...).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrontRow {
    /// Sum of the four wheels' rolling resistance, N.
    pub total_rolling_resistance_n: f64,
    /// Stability margin, m (distance of the weight point inside the support polygon).
    pub stability_margin_m: f64,
    /// The pose, with its flat index.
    pub pose: PoseRecord,
}

/// The Pareto front, sorted by rolling resistance.
pub fn front_rows(f: &ShardFile) -> Vec<FrontRow> {
    let grid = f.grid();
    f.accum
        .front
        .iter()
        .map(|p| FrontRow {
            total_rolling_resistance_n: p.rx_n,
            stability_margin_m: p.margin_m,
            pose: pose_record(&grid, p.index),
        })
        .collect()
}

/// The numbers of one heat map: cell centres in user units along x and y, `cells[ix + nx *
/// iy]` (`None`: no pose in that cell), and what they are.
#[derive(Debug, Clone, PartialEq)]
pub struct MapData {
    /// The file it is drawn to (`worst_margin_theta1_theta3.png`).
    pub file: &'static str,
    /// The map's title.
    pub title: String,
    /// The x axis label with its unit.
    pub x_label: String,
    /// The y axis label with its unit.
    pub y_label: String,
    /// The quantity and its unit, for the colour bar: `margin (m)`.
    pub unit: &'static str,
    /// Cell centres along x, user units (deg or m).
    pub xs: Vec<f64>,
    /// Cell centres along y, user units.
    pub ys: Vec<f64>,
    /// The cells' values, `cells[ix + nx * iy]`; `None`: no evaluated pose in that cell.
    pub cells: Vec<Option<f64>>,
}

/// The heat maps' file names, in the order [`maps`] gives them.
pub const MAP_FILES: [&str; 4] = [
    "worst_margin_theta1_theta3.png",
    "margin_theta1_theta3_full_extension.png",
    "resistance_theta1_theta3_full_extension.png",
    "rollover_fraction_theta3_ext.png",
];

/// Map cell centres along `v` in user units: the grid value itself, or the middle of the
/// values a cell holds.
fn cell_centres(grid: &PoseGrid, v: PoseVar, bins: &super::reduce::Binning) -> Vec<f64> {
    let vals = if v == PoseVar::Theta1 {
        grid.theta1.values.clone()
    } else {
        grid.outer_axis(v)
            .map(|a| a.1.values.clone())
            .unwrap_or_default()
    };
    (0..bins.cells)
        .filter_map(|c| {
            let r = bins.range(c);
            let (a, b) = (vals.get(r.start)?, vals.get(r.end.checked_sub(1)?)?);
            Some(user(v, 0.5 * (a + b)))
        })
        .collect()
}

fn map_data(file: &'static str, m: &Map2, grid: &PoseGrid, unit: &'static str) -> MapData {
    let label = |v: PoseVar| match v {
        PoseVar::Ext => "ext (m)".to_string(),
        v => format!("{} (deg)", &v.field_name()[..6]),
    };
    MapData {
        file,
        title: format!("{} {}", m.quantity, m.over),
        x_label: label(m.x_var),
        y_label: label(m.y_var),
        unit,
        xs: cell_centres(grid, m.x_var, &m.x_bins),
        ys: cell_centres(grid, m.y_var, &m.y_bins),
        cells: m.cells.clone(),
    }
}

/// The four heat maps of a sweep ([`MAP_FILES`]): the worst margin over theta1 and theta3, the
/// margin and the resistance at full extension, and the fraction of poses that roll over.
pub fn maps(f: &ShardFile) -> [MapData; 4] {
    let grid = f.grid();
    let a = &f.accum;
    let r = &a.rollover_map;
    let fraction = r
        .rollover
        .iter()
        .zip(&r.evaluated)
        .map(|(&k, &n)| (n > 0).then(|| k as f64 / n as f64))
        .collect();
    [
        map_data(MAP_FILES[0], &a.worst_margin, &grid, "margin (m)"),
        map_data(MAP_FILES[1], &a.slice_margin, &grid, "margin (m)"),
        map_data(MAP_FILES[2], &a.slice_rx, &grid, "total R_x (N)"),
        MapData {
            file: MAP_FILES[3],
            title: "fraction of poses that roll over (over theta1, theta4)".into(),
            x_label: "theta3 (deg)".into(),
            y_label: "ext (m)".into(),
            unit: "rollover fraction (-)",
            xs: cell_centres(&grid, PoseVar::Theta3, &r.x_bins),
            ys: cell_centres(&grid, PoseVar::Ext, &r.y_bins),
            cells: fraction,
        },
    ]
}
