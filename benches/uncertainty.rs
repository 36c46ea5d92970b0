//! Soil uncertainty speed: `cargo bench --bench uncertainty` (numbers in docs/uncertainty.md).
//!
//! 1. 1e4 soil samples over the Fig. 4 sweep (386 poses) of `paper-fig4` and
//!    `soft-soil-traction`, on 2 threads and on 1 (median and best of 3 runs).
//! 2. Per-sample set-up: one tire's series through the study's loads (16 or 32 exact solves
//!    and the product with the basis) against the sweep's full `TireTable` for the same soil.
//! 3. The pose grid (`--over pose-grid` at its defaults: the sweep's whole grid at 15 deg and
//!    0.5 m, 13,608 poses on `paper-fig4`, 1e3 samples): cost per pose-sample, and 1e3
//!    samples over the sweep's whole default grid (1.07e8 poses each) projected two ways: this
//!    per-pose path, and the sweep kernel rebuilt per sample (one full sweep measured on a
//!    sampled soil); with the number of 2-core machines that makes each an hour.
//!
//! Wall times and CPU times (`/proc/self/stat`) are printed: on a loaded machine only the
//! latter are comparable between runs. `UNCERTAINTY_PROFILE=N` runs only N samples of the
//! Fig. 4 study on one thread, for `valgrind --tool=callgrind`.

use std::time::Instant;

use boomsim::scenario;
use boomsim::sweep::tire_table::TireTable;
use boomsim::uncertainty::curve::LoadBasis;
use boomsim::uncertainty::eval::Study;
use boomsim::uncertainty::state::{Over, StudyState};
use boomsim::uncertainty::study::{fig4_poses, grid_poses};

const SCATTER: &[&str] = &[
    "soil.uncertainty.n.distribution=normal",
    "soil.uncertainty.n.sd=0.06",
    "soil.uncertainty.kphi_kn_per_m_n2.distribution=lognormal",
    "soil.uncertainty.kphi_kn_per_m_n2.sigma_log=0.35",
    "soil.uncertainty.kc_kn_per_m_n1.distribution=uniform",
    "soil.uncertainty.kc_kn_per_m_n1.half_width=5",
    "soil.uncertainty.cohesion_kpa.distribution=normal",
    "soil.uncertainty.cohesion_kpa.sd=2",
];

fn load(preset: &str, samples: u64) -> scenario::Scenario {
    let mut sets: Vec<String> = SCATTER.iter().map(|s| s.to_string()).collect();
    sets.push(format!("soil.uncertainty.samples={samples}"));
    scenario::load(preset, &sets).unwrap()
}

/// CPU seconds of this process so far (user + system, all threads; Linux `/proc/self/stat`,
/// 100 ticks per second): on a loaded machine the wall time includes waiting for a core.
fn cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let tick = |i: usize| {
        f.get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    (tick(11) + tick(12)) / 100.0
}

fn median(mut v: Vec<f64>) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], v[0])
}

fn run_fig4(sc: &scenario::Scenario, threads: usize) -> (f64, f64, f64, u64, u64) {
    let scatter = sc.uncertainty.as_ref().unwrap();
    let study = Study::new(
        &sc.machine,
        scatter,
        fig4_poses(&sc.machine, &sc.pose).poses,
    )
    .unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut times = Vec::new();
    let mut cpu = Vec::new();
    let mut last = None;
    for _ in 0..3 {
        let (t, c) = (Instant::now(), cpu_s());
        let s = pool.install(|| StudyState::run(&study, &sc.name, "", Over::Fig4, 0, 1, &|_| {}));
        times.push(t.elapsed().as_secs_f64());
        cpu.push(cpu_s() - c);
        last = Some(s);
    }
    let s = last.unwrap();
    let (m, b) = median(times);
    (m, b, median(cpu).0, s.tire_series, s.tire_exact)
}

/// `UNCERTAINTY_PROFILE=N cargo bench --bench uncertainty`: only N samples of `paper-fig4`'s
/// Fig. 4 study on one thread, for `valgrind --tool=callgrind` (instruction counts).
fn profile(n: u64) {
    let sc = load("paper-fig4", n);
    let scatter = sc.uncertainty.as_ref().unwrap();
    let study = Study::new(
        &sc.machine,
        scatter,
        fig4_poses(&sc.machine, &sc.pose).poses,
    )
    .unwrap();
    let mut rx = 0.0;
    for j in 0..n {
        let o = std::hint::black_box(study.sample(j));
        rx += o.rx_n.iter().sum::<f64>();
    }
    println!("profile: {n} samples, sum of R_x {rx:.6e} N");
}

fn main() {
    if let Some(n) = std::env::var("UNCERTAINTY_PROFILE")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        return profile(n);
    }
    println!(
        "cores available: {:?}",
        std::thread::available_parallelism().map(|n| n.get())
    );
    for preset in ["paper-fig4", "soft-soil-traction"] {
        let sc = load(preset, 10_000);
        for threads in [2, 1] {
            let (m, b, cpu, series, exact) = run_fig4(&sc, threads);
            println!(
                "fig4 {preset}: 1e4 samples x 386 poses, {threads} thread(s): median {m:.3} s, best {b:.3} s ({:.1} us per sample per thread); CPU time median {cpu:.2} s ({:.1} us per sample); tire series {series}, load by load {exact}",
                m * threads as f64 / 1e4 * 1e6,
                cpu / 1e4 * 1e6
            );
        }
    }

    // Per-sample set-up for one soil.
    let sc = load("paper-fig4", 100);
    let scatter = sc.uncertainty.as_ref().unwrap();
    let m = &sc.machine;
    let study_loads: Vec<Vec<f64>> = {
        let mut loads = vec![Vec::new(); m.tires.len()];
        for pose in fig4_poses(m, &sc.pose).poses {
            let r = boomsim::physics::solve_pose(m, &pose).unwrap();
            for w in &r.wheels {
                if w.normal_load_n > 0.0 {
                    loads[m.wheels[w.id.index()].tire].push(w.normal_load_n);
                }
            }
        }
        loads
    };
    let bases: Vec<LoadBasis> = study_loads.into_iter().map(LoadBasis::new).collect();
    let n = 200;
    let t = Instant::now();
    let mut out = Vec::new();
    for j in 0..n {
        let soil = scatter.soil(&m.soil, j);
        for (ti, b) in bases.iter().enumerate() {
            b.responses(
                &m.tires[ti],
                &soil,
                &m.options,
                m.ground_clearance_m,
                &mut out,
            )
            .unwrap();
        }
    }
    let series_us = t.elapsed().as_secs_f64() / (n as f64 * bases.len() as f64) * 1e6;
    let weight = boomsim::physics::solve_pose(m, &sc.pose).unwrap().weight_n;
    let t = Instant::now();
    let k = 10;
    for j in 0..k {
        let soil = scatter.soil(&m.soil, j);
        for tire in &m.tires {
            std::hint::black_box(TireTable::build(
                tire,
                &soil,
                &m.options,
                m.ground_clearance_m,
                weight,
            ));
        }
    }
    let table_ms = t.elapsed().as_secs_f64() / (k as f64 * m.tires.len() as f64) * 1e3;
    println!(
        "set-up per soil and tire: series through {} + {} loads {series_us:.1} us; sweep TireTable (rayon) {table_ms:.2} ms",
        bases[0].loads_n.len(),
        bases[1].loads_n.len()
    );

    // The whole pose grid (`--over pose-grid`) at its default steps, 100 samples.
    let spec = boomsim::sweep::grid::GridSpec {
        step_deg: boomsim::uncertainty::study::DEFAULT_STEP_DEG,
        ext_step_m: boomsim::uncertainty::study::DEFAULT_EXT_STEP_M,
    };
    let g = grid_poses(m, spec, boomsim::uncertainty::study::DEFAULT_MAX_POSES).unwrap();
    let n_poses = g.poses.len();
    let grid_samples = 1000.0;
    let sc_grid = load("paper-fig4", grid_samples as u64);
    let t = Instant::now();
    let study = Study::new(m, sc_grid.uncertainty.as_ref().unwrap(), g.poses).unwrap();
    let setup_s = t.elapsed().as_secs_f64();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let t = Instant::now();
    let s = pool.install(|| StudyState::run(&study, &sc.name, "", Over::PoseGrid, 0, 1, &|_| {}));
    let grid_s = t.elapsed().as_secs_f64();
    let per_pose_ns = grid_s * 2.0 / (grid_samples * n_poses as f64) * 1e9;
    let full = boomsim::sweep::grid::PoseGrid::new(m, Default::default())
        .unwrap()
        .n_poses() as f64;
    let proj_core_h = per_pose_ns * 1e-9 * full * 1e3 / 3600.0;
    println!(
        "pose grid (whole, {} deg, {} m): 1e3 samples x {n_poses} poses, 2 threads: {grid_s:.2} s ({per_pose_ns:.0} ns per pose-sample per thread; nominal set-up {setup_s:.3} s; series {}, load by load {})",
        spec.step_deg,
        spec.ext_step_m,
        s.tire_series, s.tire_exact
    );
    println!(
        "  projected, this path: 1e3 samples x {full:.3e} poses = {proj_core_h:.0} core-hours: {:.0} two-core machines for an hour",
        (proj_core_h / 2.0).ceil()
    );
    // The sweep kernel on one sampled soil (tables rebuilt for it), whole default grid.
    let mut ms = m.clone();
    ms.soil = scatter.soil(&m.soil, 1);
    let t = Instant::now();
    let out = boomsim::sweep::run::sweep(&ms, &sc.pose, Default::default()).unwrap();
    let sweep_s = t.elapsed().as_secs_f64();
    let threads = rayon::current_num_threads();
    let core_h = sweep_s * threads as f64 * 1e3 / 3600.0;
    println!(
        "  projected, sweep kernel per sample: one full sweep on a sampled soil {sweep_s:.2} s on {threads} threads (set-up {:.3} s) -> 1e3 samples = {core_h:.2} core-hours: {:.0} two-core machine(s) for an hour",
        out.setup_s,
        (core_h / 2.0).ceil()
    );
}
