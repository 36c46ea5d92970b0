//! The sweep benchmark behind `boomsim sweep --bench`: poses per second of the fast sweep,
//! peak memory at two grid sizes (it must not grow with the grid), the rate of the direct
//! per-pose computation and the speed-up, and the tire tables' error on dense random loads.

use std::time::Instant;

use serde::Serialize;

use super::grid::{GridSpec, PoseGrid};
use super::interference::Interference;
use super::kernel::{direct, Kernel};
use super::rng::Rng;
use super::run::{sweep, SweepError, SweepOptions};
use super::tire_table::TireTable;
use crate::physics::{Machine, Pose};

/// One timed sweep of the benchmark.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRun {
    /// The grid's angle step, deg.
    pub step_deg: f64,
    /// The grid's extension step, m.
    pub ext_step_m: f64,
    /// Poses in the grid.
    pub poses: u64,
    /// Set-up time (tables, statics), s.
    pub setup_s: f64,
    /// Sweep time, s.
    pub sweep_s: f64,
    /// `poses / sweep_s`.
    pub poses_per_s: f64,
    /// Peak resident memory of the process after this run (kB), from /proc/self/status VmHWM.
    pub vm_hwm_kb: Option<u64>,
}

/// The checked error of one tire's table against the direct solve on random loads.
#[derive(Debug, Clone, Serialize)]
pub struct TableError {
    /// The tire's name.
    pub tire: String,
    /// Random loads checked.
    pub loads_checked: usize,
    /// Largest relative error of the rolling resistance.
    pub max_rel_error_rx: f64,
    /// Largest relative error of the contact area.
    pub max_rel_error_area: f64,
    /// Pieces of the table.
    pub pieces: usize,
}

/// What `boomsim sweep --bench` reports.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// Worker threads.
    pub threads: usize,
    /// The timed sweeps (two grid sizes).
    pub runs: Vec<BenchRun>,
    /// Poses computed the direct way (one thread).
    pub direct_poses: usize,
    /// Rate of the direct computation, poses/s.
    pub direct_poses_per_s: f64,
    /// Fast sweep (all threads) over the direct computation (one thread).
    pub speedup: f64,
    /// The same per thread.
    pub speedup_per_thread: f64,
    /// Each tire table's checked error.
    pub tables: Vec<TableError>,
}

/// VmHWM of this process in kB (Linux), if readable.
pub(crate) fn vm_hwm_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()
}

fn rel(a: f64, b: f64) -> f64 {
    if b == 0.0 {
        a.abs()
    } else {
        ((a - b) / b).abs()
    }
}

/// Runs the benchmark for `spec` (and a grid four times coarser first, for the memory check).
pub fn run(
    machine: &Machine,
    pose: &Pose,
    spec: GridSpec,
    direct_samples: usize,
    table_samples: usize,
) -> Result<BenchReport, SweepError> {
    let mut runs = Vec::new();
    let coarse = GridSpec {
        step_deg: (spec.step_deg * 4.0).min(90.0),
        ext_step_m: (spec.ext_step_m * 4.0).min(10.0),
    };
    let mut threads = 1;
    for s in [coarse, spec] {
        let out = sweep(
            machine,
            pose,
            SweepOptions {
                grid: s,
                ..Default::default()
            },
        )?;
        threads = out.threads;
        runs.push(BenchRun {
            step_deg: s.step_deg,
            ext_step_m: s.ext_step_m,
            poses: out.accum.poses_total,
            setup_s: out.setup_s,
            sweep_s: out.sweep_s,
            poses_per_s: out.accum.poses_total as f64 / out.sweep_s.max(1e-12),
            vm_hwm_kb: vm_hwm_kb(),
        });
    }
    // The direct computation on random grid poses, one thread.
    let grid = PoseGrid::new(machine, spec)?;
    let interference = Interference::new(machine);
    let mut rng = Rng(1);
    let poses: Vec<Pose> = (0..direct_samples)
        .map(|_| grid.pose_of_index(rng.below(grid.n_poses())))
        .collect();
    let t = Instant::now();
    let mut sink = 0.0;
    for p in &poses {
        sink += direct(machine, &interference, p).rx_n;
    }
    let direct_s = t.elapsed().as_secs_f64();
    std::hint::black_box(sink);
    let direct_rate = direct_samples as f64 / direct_s.max(1e-12);
    // Table error on dense random loads.
    let kernel = Kernel::new(machine, &grid)?;
    let w_max = kernel.normal_n;
    let tables = kernel
        .tables
        .iter()
        .zip(&machine.tires)
        .map(|(t, tire): (&TireTable, _)| {
            let (mut erx, mut ea, mut n) = (0.0f64, 0.0f64, 0);
            for i in 0..table_samples {
                let w = if i % 2 == 0 {
                    w_max * 10f64.powf(-10.0 * rng.next_f64())
                } else {
                    w_max * rng.next_f64()
                };
                if let (Some(f), Ok(e)) = (t.lookup(w), t.exact(w)) {
                    erx = erx.max(rel(f.rolling_resistance_n, e.rolling_resistance_n));
                    ea = ea.max(rel(f.contact_area_m2, e.contact_area_m2));
                    n += 1;
                }
            }
            TableError {
                tire: tire.name.clone(),
                loads_checked: n,
                max_rel_error_rx: erx,
                max_rel_error_area: ea,
                pieces: t.stats.pieces,
            }
        })
        .collect();
    let fast = runs.last().map(|r| r.poses_per_s).unwrap_or(0.0);
    Ok(BenchReport {
        threads,
        runs,
        direct_poses: direct_samples,
        direct_poses_per_s: direct_rate,
        speedup: fast / direct_rate,
        speedup_per_thread: fast / direct_rate / threads as f64,
        tables,
    })
}
