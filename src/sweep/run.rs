//! The parallel driver: builds the kernel once, runs one worker per rayon thread, each taking
//! chunks of the shard's outer tuples in turn and folding them into its own `ThreadAcc`, and
//! merges the workers' results.
//!
//! Memory: per worker one [`OuterBuf`](super::kernel::OuterBuf) (a few arrays of n_theta1) and
//! one accumulator (histograms, the Pareto front of at most
//! `FRONT_COLUMNS` poses and heat maps of at most
//! [`MAP_MAX_X`] x [`MAP_MAX_Y`] cells);
//! nothing grows with the number of poses.

use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::sync::atomic::{AtomicU64, Ordering};

use super::grid::{GridError, GridSpec, PoseGrid, Shard};
use super::kernel::{Kernel, KernelError};
use super::reduce::{probe_spec, Accum, Layout, MergeError, ThreadAcc, MAP_MAX_X, MAP_MAX_Y};
use super::simd::{Isa, IsaError};
use super::tire_table::TableStats;
use crate::physics::{Machine, Pose};

/// Why a sweep could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// The grid could not be built.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// The kernel could not be built.
    #[error(transparent)]
    Kernel(#[from] KernelError),
    /// Thread states did not merge (a bug if it happens).
    #[error(transparent)]
    Merge(#[from] MergeError),
    /// The instruction set asked for is not supported here.
    #[error(transparent)]
    Isa(#[from] IsaError),
}

/// How to sweep.
#[derive(Debug, Clone, Copy)]
pub struct SweepOptions {
    /// The grid's steps.
    pub grid: GridSpec,
    /// The part of the grid to sweep (`Shard::WHOLE` for all).
    pub shard: Shard,
    /// Show a progress bar on stderr (drawn only on a terminal).
    pub progress: bool,
    /// Most heat-map cells along x (theta1) and y (theta3, ext); finer grids are binned.
    pub map_max: (usize, usize),
    /// The instruction set of the hot loops; every one gives the same results bit for bit.
    /// Default [`Isa::detect`] (the best this CPU runs, not AVX-512 with `BOOMSIM_NO_AVX512`
    /// set); one this CPU does not run is refused.
    pub isa: Isa,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            grid: GridSpec::default(),
            shard: Shard::WHOLE,
            progress: false,
            map_max: (MAP_MAX_X, MAP_MAX_Y),
            isa: Isa::detect(),
        }
    }
}

/// A finished sweep (or shard).
#[derive(Debug, Clone)]
pub struct SweepOutput {
    /// The mergeable results.
    pub accum: Accum,
    /// The grid swept.
    pub grid: PoseGrid,
    /// Kernel set-up (tire tables, matrices), seconds.
    pub setup_s: f64,
    /// The sweep proper, seconds.
    pub sweep_s: f64,
    /// Each tire table's size and checked error.
    pub table_stats: Vec<TableStats>,
    /// The interference pairs checked, in counter order.
    pub pair_names: Vec<super::interference::PairName>,
    /// The pairs left out of the check.
    pub excluded_pairs: Vec<super::interference::PairName>,
    /// Worker threads.
    pub threads: usize,
    /// The instruction set the hot loops ran on.
    pub isa: Isa,
}

impl SweepOutput {
    /// `setup_s + sweep_s`.
    pub fn elapsed_s(&self) -> f64 {
        self.setup_s + self.sweep_s
    }
}

fn progress_bar(len: u64, show: bool) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(
        "{spinner} sweep [{elapsed_precise}] {wide_bar} {pos}/{len} boom configurations ({eta} left)",
    ) {
        pb.set_style(style);
    }
    pb
}

/// Outer tuples per chunk of work (at most).
const CHUNK_OUTER: u64 = 64;

/// Sweeps the shard. `slice_at` fixes the heat-map slices (the scenario's pose).
pub fn sweep(
    machine: &Machine,
    slice_at: &Pose,
    opts: SweepOptions,
) -> Result<SweepOutput, SweepError> {
    let t0 = Instant::now();
    let isa = opts.isa.check()?;
    let grid = PoseGrid::new(machine, opts.grid)?;
    let kernel = Kernel::with_isa(machine, &grid, isa)?;
    let mut layout = Layout::new(&kernel, slice_at);
    layout.map_max = opts.map_max;
    // Histogram ranges from a coarse probe of the same machine (a function of the scenario and
    // the grid only, so every shard gets the same ones).
    if let Ok(probe_grid) = PoseGrid::new(machine, probe_spec(opts.grid)) {
        let probe = kernel.on_grid(&probe_grid)?;
        layout.fit_ranges(&probe);
    }
    let setup_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let (start, end) = opts.shard.outer_range(grid.n_outer());
    let pb = progress_bar(end - start, opts.progress);
    let threads = rayon::current_num_threads();
    // Small chunks of whole outer tuples, handed out in order from a counter to one worker
    // per thread, each with one accumulator for the whole sweep: the number of accumulators
    // (and so the memory) does not grow with the grid, and the load balances itself.
    let n = end - start;
    let chunk = CHUNK_OUTER.min(n.div_ceil(threads as u64 * 4).max(1));
    let n_chunks = n.div_ceil(chunk);
    let next = AtomicU64::new(0);
    let accs: Vec<Accum> = rayon::broadcast(|_| {
        let mut acc = ThreadAcc::new(&grid, &layout);
        let mut scratch = kernel.scratch();
        loop {
            let c = next.fetch_add(1, Ordering::Relaxed);
            if c >= n_chunks {
                break;
            }
            let (a, b) = (start + c * chunk, (start + (c + 1) * chunk).min(end));
            for o in a..b {
                let buf = kernel.outer(o, &mut scratch);
                acc.add(&grid, buf);
            }
            pb.inc(b - a);
            acc.cover(a, b);
        }
        acc.finish(&grid, &layout)
    });
    pb.finish_and_clear();
    // Merging is exact and order-free.
    let mut accs = accs.into_iter();
    let mut accum = accs.next().expect("rayon runs at least one thread");
    for a in accs {
        accum.merge(&a)?;
    }
    if accum.covered.is_empty() {
        accum.covered.push((start, start));
    }
    let interference = &kernel.interference;
    let pair_names = (0..interference.n_pairs())
        .map(|i| interference.pair_name(i))
        .collect();
    let excluded_pairs = interference.excluded_pairs();
    let table_stats = kernel.tables.iter().map(|t| t.stats).collect();
    drop(kernel);
    Ok(SweepOutput {
        accum,
        setup_s,
        sweep_s: t1.elapsed().as_secs_f64(),
        table_stats,
        pair_names,
        excluded_pairs,
        threads,
        grid,
        isa: isa.isa(),
    })
}
