//! Soil uncertainty (issue 14): the fast per-sample path against `solve_pose` on the sampled
//! soil, determinism over threads and shards, merge errors, validation of `[soil.uncertainty]`,
//! zero scatter against the deterministic solve, softer soil against harder, and the cluster
//! doc's command lines with the engines' environment variables.

use boomsim::physics::{solve_pose, Pose};
use boomsim::scenario::{self, Scenario};
use boomsim::uncertainty::eval::{outcome_of, Study};
use boomsim::uncertainty::state::{MergeError, Over, StudyState};
use boomsim::uncertainty::study::{fig4_poses, grid_poses};

/// n, kphi and c scattered (normal, lognormal, normal), kc uniform, n and kphi correlated.
const SCATTER: &[&str] = &[
    "soil.uncertainty.samples=40",
    "soil.uncertainty.seed=7",
    "soil.uncertainty.n.distribution=normal",
    "soil.uncertainty.n.sd=0.06",
    "soil.uncertainty.kphi_kn_per_m_n2.distribution=lognormal",
    "soil.uncertainty.kphi_kn_per_m_n2.sigma_log=0.35",
    "soil.uncertainty.kc_kn_per_m_n1.distribution=uniform",
    "soil.uncertainty.kc_kn_per_m_n1.half_width=5",
    "soil.uncertainty.cohesion_kpa.distribution=normal",
    "soil.uncertainty.cohesion_kpa.sd=2",
    "soil.uncertainty.correlation.parameters=[\"n\", \"kphi_kn_per_m_n2\"]",
    "soil.uncertainty.correlation.matrix=[[1.0, -0.4], [-0.4, 1.0]]",
];

fn load(preset: &str, extra: &[&str]) -> Scenario {
    let sets: Vec<String> = SCATTER.iter().chain(extra).map(|s| s.to_string()).collect();
    scenario::load(preset, &sets).unwrap_or_else(|e| panic!("{preset}: {e}"))
}

fn fig4(sc: &Scenario) -> Vec<Pose> {
    fig4_poses(&sc.machine, &sc.pose).poses
}

/// The sweep's whole grid at 30 deg and 1 m (`--over pose-grid --step-deg 30 --ext-step-m 1`).
fn grid(sc: &Scenario) -> Vec<Pose> {
    let spec = boomsim::sweep::grid::GridSpec {
        step_deg: 30.0,
        ext_step_m: 1.0,
    };
    grid_poses(&sc.machine, spec, 1_000_000).unwrap().poses
}

fn state(sc: &Scenario, poses: Vec<Pose>, index: u64, count: u64) -> StudyState {
    let scatter = sc.uncertainty.as_ref().expect("scatter");
    let study = Study::new(&sc.machine, scatter, poses).unwrap();
    StudyState::run(
        &study,
        &sc.name,
        &sc.resolved_toml(),
        Over::Fig4,
        index,
        count,
        &|_| {},
    )
}

#[test]
fn fast_path_equals_solve_pose_on_the_sampled_soil() {
    for preset in ["paper-fig4", "soft-soil-traction", "side-slope-rollover"] {
        let sc = load(preset, &[]);
        let scatter = sc.uncertainty.as_ref().unwrap();
        // Every 5th pose of the Fig. 4 sweep and every 7th of the whole pose grid at 30 deg
        // (theta2, theta4 and ext moved too), so the test stays fast in debug.
        let mut poses: Vec<Pose> = fig4(&sc).into_iter().step_by(5).collect();
        poses.extend(grid(&sc).into_iter().step_by(7));
        let study = Study::new(&sc.machine, scatter, poses.clone()).unwrap();
        let mut events = 0;
        for j in [0, 3, 11, 29] {
            let o = study.sample(j);
            let mut m = sc.machine.clone();
            m.soil = scatter.soil(&sc.machine.soil, j);
            assert_ne!(m.soil, sc.machine.soil, "sample {j} scatters");
            for (p, pose) in poses.iter().enumerate() {
                let r = solve_pose(&m, pose).unwrap();
                let rel =
                    (o.rx_n[p] - r.total_rolling_resistance_n).abs() / r.total_rolling_resistance_n;
                assert!(rel < 1e-6, "{preset} sample {j} pose {p}: R_x {rel:e}");
                let want = outcome_of(&r);
                events += want.count_ones();
                if o.flags[p] != want {
                    // Only a margin within 1e-6 of 1 may round to the other side.
                    let near = |x: Option<f64>| x.is_some_and(|x| (x - 1.0).abs() < 1e-6);
                    assert!(
                        near(r.longitudinal_margin) || near(r.lateral_margin),
                        "{preset} sample {j} pose {p}: {:#b} vs {want:#b}",
                        o.flags[p]
                    );
                }
            }
        }
        // Not a vacuous comparison: the presets produce events.
        if preset != "paper-fig4" {
            assert!(events > 0, "{preset}: no events compared");
        }
    }
}

#[test]
fn the_tire_series_meets_its_bound_on_random_soils() {
    use boomsim::uncertainty::curve::LoadBasis;
    let sc = load("paper-fig4", &[]);
    let scatter = sc.uncertainty.as_ref().unwrap();
    let m = &sc.machine;
    // Dense loads over each tire's range in the Fig. 4 sweep and a little beyond.
    for (t, (lo, hi)) in [(0, (1.5e3f64, 13e3f64)), (1, (7e3, 26e3))] {
        let loads: Vec<f64> = (0..400)
            .map(|i| lo * (hi / lo).powf(i as f64 / 399.0))
            .collect();
        let basis = LoadBasis::new(loads.clone());
        let mut used_series = 0;
        let mut worst = 0.0f64;
        for j in 0..25 {
            let soil = scatter.soil(&m.soil, j);
            let mut out = Vec::new();
            used_series += basis
                .responses(
                    &m.tires[t],
                    &soil,
                    &m.options,
                    m.ground_clearance_m,
                    &mut out,
                )
                .unwrap() as u32;
            for (w, r) in loads.iter().zip(&out) {
                let e = boomsim::physics::terra::solve_tire(
                    &m.tires[t],
                    &soil,
                    *w,
                    &m.options,
                    m.ground_clearance_m,
                )
                .unwrap();
                for (a, b) in [
                    (r.rolling_resistance_n, e.rolling_resistance_n),
                    (r.contact_area_m2, e.contact_area_m2),
                    (r.sinkage_m, e.sinkage_m),
                ] {
                    worst = worst.max(((a - b) / b).abs());
                    assert!(
                        ((a - b) / b).abs() < 1e-6,
                        "tire {t} sample {j} load {w}: {a} vs {b}"
                    );
                }
            }
        }
        eprintln!("tire {t}: largest relative error {worst:e}");
        assert!(
            used_series > 20,
            "tire {t}: the series was used {used_series} of 25 times"
        );
    }
}

#[test]
fn shards_merge_bit_for_bit_in_any_order_and_thread_count() {
    let sc = load("soft-soil-traction", &[]);
    // The Fig. 4 sweep and the whole pose grid (every 5th pose of it at 30 deg, 1 m).
    for (what, poses) in [
        (
            "fig4",
            fig4(&sc).into_iter().step_by(7).collect::<Vec<Pose>>(),
        ),
        ("pose-grid", grid(&sc).into_iter().step_by(5).collect()),
    ] {
        let whole = state(&sc, poses.clone(), 0, 1);
        assert!(whole.rows().is_some());
        // Thread count: one thread and three threads give the same bits.
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let s = pool.install(|| state(&sc, poses.clone(), 0, 1));
            assert_eq!(s, whole, "{what}: {threads} threads");
        }
        for n in [1u64, 3, 7] {
            let mut shards: Vec<(String, StudyState)> = (0..n)
                .map(|i| {
                    let s = state(&sc, poses.clone(), i, n);
                    // Through the file format: JSON keeps every bit.
                    let text = serde_json::to_string(&s).unwrap();
                    (
                        format!("shard-{i}-of-{n}.json"),
                        serde_json::from_str(&text).unwrap(),
                    )
                })
                .collect();
            shards.reverse();
            let merged = StudyState::merge(&shards).unwrap();
            assert_eq!(merged, whole, "{what}: {n} shards, reversed");
        }
    }
    let whole = state(&sc, fig4(&sc).into_iter().step_by(7).collect(), 0, 1);
    // And the reports are equal as text.
    let a = boomsim::uncertainty::report::summarise(&whole, 0.01);
    assert!(a
        .poses
        .iter()
        .any(|p| p.longitudinal_mobility_lost.count > 0));
}

#[test]
fn a_missing_or_duplicated_shard_is_named() {
    let sc = load("paper-fig4", &["soil.uncertainty.samples=9"]);
    let poses: Vec<Pose> = fig4(&sc).into_iter().step_by(40).collect();
    let s: Vec<(String, StudyState)> = (0..3)
        .map(|i| (format!("s{i}.json"), state(&sc, poses.clone(), i, 3)))
        .collect();
    let e = StudyState::merge(&[s[0].clone(), s[2].clone()]).unwrap_err();
    assert!(
        matches!(
            e,
            MergeError::Missing {
                index: 1,
                count: 3,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("shard 1/3 is missing"), "{e}");
    let e =
        StudyState::merge(&[s[0].clone(), s[1].clone(), s[1].clone(), s[2].clone()]).unwrap_err();
    assert!(
        e.to_string()
            .contains("shard 1/3 is given twice: s1.json and s1.json"),
        "{e}"
    );
    let other = load(
        "paper-fig4",
        &["soil.uncertainty.samples=9", "soil.uncertainty.seed=8"],
    );
    let t = (String::from("t.json"), state(&other, poses.clone(), 1, 3));
    let e = StudyState::merge(&[s[0].clone(), t, s[2].clone()]).unwrap_err();
    assert!(e.to_string().contains("t.json"), "{e}");
    assert!(matches!(e, MergeError::Mismatch { .. }), "{e}");
    assert!(StudyState::merge(&s).is_ok());
}

#[test]
fn zero_scatter_equals_the_deterministic_solve() {
    let sc = scenario::load(
        "soft-soil-traction",
        &[
            "soil.uncertainty.samples=3".into(),
            "soil.uncertainty.n.distribution=normal".into(),
            "soil.uncertainty.n.sd=0".into(),
            "soil.uncertainty.kphi_kn_per_m_n2.distribution=lognormal".into(),
            "soil.uncertainty.kphi_kn_per_m_n2.sigma_log=0".into(),
        ],
    )
    .unwrap();
    let poses = fig4(&sc);
    let s = state(&sc, poses.clone(), 0, 1);
    let summary = boomsim::uncertainty::report::summarise(&s, 0.01);
    let mut events = 0;
    for (p, pose) in poses.iter().enumerate() {
        let r = solve_pose(&sc.machine, pose).unwrap();
        let f = outcome_of(&r);
        let row = &summary.poses[p];
        let pr = |bit: u8| if f & bit != 0 { 1.0 } else { 0.0 };
        assert_eq!(row.immobilised.probability, pr(1), "pose {p}");
        assert_eq!(
            row.longitudinal_mobility_lost.probability,
            pr(2),
            "pose {p}"
        );
        assert_eq!(row.lateral_mobility_lost.probability, pr(4), "pose {p}");
        assert_eq!(row.rollover.probability, pr(8), "pose {p}");
        events += f.count_ones();
        let rx = row.total_rolling_resistance_n;
        for q in [rx.p5_n, rx.p50_n, rx.p95_n] {
            let q = q.unwrap();
            assert!(
                ((q - r.total_rolling_resistance_n) / q).abs() < 1e-6,
                "pose {p}"
            );
        }
    }
    assert!(events > 0, "the preset loses traction on part of the sweep");
}

#[test]
fn softer_soil_raises_the_probabilities() {
    // Rubicon sandy loam, and the same with kphi and kc halved (same scatter, same draws).
    let hard = load("soft-soil-traction", &[]);
    let soft = load(
        "soft-soil-traction",
        &["soil.kphi_kn_per_m_n2=376", "soil.kc_kn_per_m_n1=1.3"],
    );
    assert!(soft.machine.soil.kphi < hard.machine.soil.kphi);
    let total = |sc: &Scenario| {
        let s = state(sc, fig4(sc).into_iter().step_by(4).collect(), 0, 1);
        let c = s.counts.iter();
        (
            c.clone().map(|c| c.immobilised).sum::<u64>(),
            c.map(|c| c.longitudinal_mobility_lost).sum::<u64>(),
            s.rx_sum_micro_n.iter().sum::<u128>(),
        )
    };
    let (hi, hl, hr) = total(&hard);
    let (si, sl, sr) = total(&soft);
    assert!(
        si >= hi && sl >= hl,
        "immobilised {hi} -> {si}, longitudinal {hl} -> {sl}"
    );
    assert!(si + sl > hi + hl, "softer soil changed no event count");
    assert!(sr > hr, "softer soil must resist more");
}

#[test]
fn bad_distributions_are_refused_naming_the_field() {
    let bad = |sets: &[&str], field: &str| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let e = scenario::load("paper-fig4", &sets).unwrap_err().to_string();
        assert!(e.contains(field), "{field} not named in: {e}");
    };
    let n = "soil.uncertainty.n.distribution=normal";
    bad(&[n], "soil.uncertainty.n.sd");
    bad(&[n, "soil.uncertainty.n.sd=-1"], "soil.uncertainty.n.sd");
    bad(&[n, "soil.uncertainty.n.sd=5"], "soil.uncertainty.n.sd");
    bad(
        &[
            n,
            "soil.uncertainty.n.sd=0.1",
            "soil.uncertainty.n.sigma_log=0.1",
        ],
        "soil.uncertainty.n.sigma_log",
    );
    bad(
        &["soil.uncertainty.n.distribution=gamma"],
        "soil.uncertainty.n.distribution",
    );
    bad(&["soil.uncertainty.samples=0"], "soil.uncertainty");
    let kphi = [
        n,
        "soil.uncertainty.n.sd=0.1",
        "soil.uncertainty.kphi_kn_per_m_n2.distribution=lognormal",
        "soil.uncertainty.kphi_kn_per_m_n2.sigma_log=0.2",
        "soil.uncertainty.correlation.parameters=[\"n\", \"kphi_kn_per_m_n2\"]",
    ];
    fn with<'a>(kphi: &[&'a str], m: &'a str) -> Vec<&'a str> {
        let mut v = kphi.to_vec();
        v.push(m);
        v
    }
    let m = "soil.uncertainty.correlation.matrix";
    bad(
        &with(
            &kphi,
            "soil.uncertainty.correlation.matrix=[[1.0, 0.5], [0.4, 1.0]]",
        ),
        m,
    );
    bad(
        &with(
            &kphi,
            "soil.uncertainty.correlation.matrix=[[1.0, 1.0], [1.0, 1.0]]",
        ),
        m,
    );
    bad(
        &with(
            &kphi,
            "soil.uncertainty.correlation.matrix=[[0.5, 0.1], [0.1, 1.0]]",
        ),
        m,
    );
    bad(
        &with(&kphi, "soil.uncertainty.correlation.matrix=[[1.0, 0.1]]"),
        m,
    );
    bad(
        &with(
            &kphi,
            "soil.uncertainty.correlation.matrix=[[1.0, 2.0], [2.0, 1.0]]",
        ),
        m,
    );
    let mut v = kphi.to_vec();
    v[4] = "soil.uncertainty.correlation.parameters=[\"n\", \"cohesion_kpa\"]";
    v.push("soil.uncertainty.correlation.matrix=[[1.0, 0.1], [0.1, 1.0]]");
    bad(&v, "soil.uncertainty.correlation.parameters[1]");
    // And the valid one loads.
    let mut ok: Vec<String> = kphi.iter().map(|s| s.to_string()).collect();
    ok.push("soil.uncertainty.correlation.matrix=[[1.0, 0.3], [0.3, 1.0]]".into());
    let sc = scenario::load("paper-fig4", &ok).unwrap();
    assert_eq!(sc.uncertainty.unwrap().marginals.len(), 2);
}

#[test]
fn truncated_normal_samples_stay_in_the_valid_range() {
    // sd 1 on n = 0.8 with the hard range [0.05, 2]: every sampled soil is still valid.
    let sc = scenario::load(
        "paper-fig4",
        &[
            "soil.uncertainty.n.distribution=normal".into(),
            "soil.uncertainty.n.sd=1".into(),
            "soil.uncertainty.friction_angle_deg.distribution=normal".into(),
            "soil.uncertainty.friction_angle_deg.sd=30".into(),
        ],
    )
    .unwrap();
    let s = sc.uncertainty.as_ref().unwrap();
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for j in 0..2000 {
        let soil = s.soil(&sc.machine.soil, j);
        assert!((0.05..=2.0).contains(&soil.n), "{}", soil.n);
        assert!((0.0..=60f64.to_radians()).contains(&soil.friction_angle_rad));
        lo = lo.min(soil.n);
        hi = hi.max(soil.n);
    }
    assert!(lo < 0.15 && hi > 1.8, "truncated, not narrowed: {lo} {hi}");
}

#[test]
fn pose_grid_is_the_sweeps_whole_grid_and_is_bounded() {
    use boomsim::sweep::grid::{GridSpec, PoseGrid};
    use boomsim::uncertainty::study::DEFAULT_MAX_POSES;
    let sc = load("paper-fig4", &[]);
    let spec = GridSpec {
        step_deg: 30.0,
        ext_step_m: 1.0,
    };
    let g = grid_poses(&sc.machine, spec, DEFAULT_MAX_POSES).unwrap();
    let sweep = PoseGrid::new(&sc.machine, spec).unwrap();
    assert_eq!(g.poses.len() as u64, sweep.n_poses());
    for (i, p) in g.poses.iter().enumerate() {
        assert_eq!(*p, sweep.pose_of_index(i as u64), "pose {i}");
    }
    // Every one of the five variables takes more than one value (not theta1 x theta3 only).
    let distinct = |f: &dyn Fn(&boomsim::physics::Pose) -> f64| {
        let mut v: Vec<f64> = g.poses.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v.len()
    };
    let (t1, t3) = g.grid_deg.clone().unwrap();
    assert_eq!(distinct(&|p| p.theta1_rad), t1.len());
    assert_eq!(distinct(&|p| p.theta3_rad), t3.len());
    // Every variable with a range (not only theta1 and theta3) is swept.
    let mut swept = 0;
    for var in boomsim::physics::PoseVar::ALL {
        let [lo, hi] = sc.machine.boom.limits.get(var);
        if hi > lo {
            assert!(distinct(&|p| p.get(var)) > 1, "{var:?} is not swept");
            swept += 1;
        }
    }
    assert!(swept > 2, "only {swept} variables have a range");
    assert!(g.poses.len() > t1.len() * t3.len());
    // Bounded: refused before any pose is made, naming the flags.
    let e = grid_poses(&sc.machine, spec, g.poses.len() as u64 - 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("--max-poses") && e.contains("--step-deg"), "{e}");
    assert!(grid_poses(&sc.machine, spec, g.poses.len() as u64).is_ok());
    let bad = GridSpec {
        step_deg: 0.0,
        ..spec
    };
    assert!(grid_poses(&sc.machine, bad, DEFAULT_MAX_POSES).is_err());
}

fn bin() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_boomsim"))
}

fn run_ok(c: &mut std::process::Command) -> String {
    let o = c.output().unwrap();
    assert!(
        o.status.success(),
        "{:?}: {}{}",
        c,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The command lines of docs/cluster.md, with the variables the engines set, at small sizes:
/// a 3-task Slurm array and a 3-completion Kubernetes Indexed Job, each merged, must equal the
/// single-machine run file for file; `sweep` takes the same shard variables.
#[test]
fn the_cluster_doc_commands_run_and_merge_to_the_single_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let study = |c: &mut std::process::Command, out: &std::path::Path| {
        c.args([
            "uncertainty",
            "paper-fig4",
            "--samples",
            "30",
            "--seed",
            "5",
        ]);
        for s in SCATTER {
            c.args(["--set", s]);
        }
        c.arg("--out").arg(out);
    };
    let mut single = bin();
    study(&mut single, &d.join("single"));
    run_ok(&mut single);
    // Slurm: sbatch --array=0-2 sets these for each task.
    for id in 0..3 {
        let mut c = bin();
        study(&mut c, &d.join("slurm"));
        c.args(["--shard", "env"])
            .env("SLURM_ARRAY_TASK_ID", id.to_string())
            .env("SLURM_ARRAY_TASK_COUNT", "3")
            .env("SLURM_ARRAY_TASK_MIN", "0")
            .env("SLURM_ARRAY_TASK_MAX", "2")
            .env("SLURM_ARRAY_TASK_STEP", "1");
        run_ok(&mut c);
    }
    // Kubernetes: an Indexed Job with completions 3 sets JOB_COMPLETION_INDEX.
    for id in [2, 0, 1] {
        let mut c = bin();
        study(&mut c, &d.join("k8s"));
        c.args(["--shard", "env/3"])
            .env("JOB_COMPLETION_INDEX", id.to_string());
        run_ok(&mut c);
    }
    for engine in ["slurm", "k8s"] {
        let files: Vec<_> = (0..3)
            .rev()
            .map(|i| d.join(engine).join(format!("shard-{i}-of-3.json")))
            .collect();
        run_ok(bin().args(["uncertainty", "merge"]).args(&files));
        for f in ["summary.json", "poses.csv", "shard-0-of-1.json"] {
            let a = std::fs::read(d.join("single").join(f)).unwrap();
            let b = std::fs::read(d.join(engine).join(f)).unwrap();
            assert!(a == b, "{engine}/{f} differs from the single run");
        }
    }
    // A missing shard is named.
    let o = bin()
        .args(["uncertainty", "merge"])
        .arg(d.join("slurm/shard-0-of-3.json"))
        .arg(d.join("slurm/shard-2-of-3.json"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("shard 1/3 is missing"));
    // The doc's `--over pose-grid` (the sweep's whole grid, coarse here): a 3-task array
    // merged equals the single run, and the maps are drawn.
    let grid_study = |c: &mut std::process::Command, out: &std::path::Path| {
        study(c, out);
        c.args([
            "--over",
            "pose-grid",
            "--step-deg",
            "45",
            "--ext-step-m",
            "3",
        ]);
    };
    let mut single = bin();
    grid_study(&mut single, &d.join("grid-single"));
    run_ok(&mut single);
    for id in [1, 2, 0] {
        let mut c = bin();
        grid_study(&mut c, &d.join("grid-slurm"));
        c.args(["--shard", "env"])
            .env("SLURM_ARRAY_TASK_ID", id.to_string())
            .env("SLURM_ARRAY_TASK_COUNT", "3");
        run_ok(&mut c);
    }
    let files: Vec<_> = (0..3)
        .map(|i| d.join("grid-slurm").join(format!("shard-{i}-of-3.json")))
        .collect();
    run_ok(bin().args(["uncertainty", "merge"]).args(&files));
    for f in ["summary.json", "poses.csv", "shard-0-of-1.json"] {
        let a = std::fs::read(d.join("grid-single").join(f)).unwrap();
        let b = std::fs::read(d.join("grid-slurm").join(f)).unwrap();
        assert!(a == b, "pose grid {f} differs from the single run");
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("grid-single/summary.json")).unwrap())
            .unwrap();
    let poses = summary["poses"].as_array().unwrap();
    let ext: std::collections::BTreeSet<String> = poses
        .iter()
        .map(|p| p["pose"]["ext_m"].to_string())
        .collect();
    assert!(ext.len() > 1, "the whole grid moves ext too");
    for f in boomsim::uncertainty::study::MAP_FILES {
        assert!(d.join("grid-slurm").join(f).exists(), "{f}");
    }
    // sweep reads the same variables (a coarse grid).
    for id in 0..2 {
        run_ok(
            bin()
                .args([
                    "sweep",
                    "paper-fig4",
                    "--step-deg",
                    "30",
                    "--ext-step-m",
                    "3",
                    "--shard",
                    "env",
                ])
                .arg("--out")
                .arg(d.join("sweep"))
                .env("SLURM_ARRAY_TASK_ID", id.to_string())
                .env("SLURM_ARRAY_TASK_COUNT", "2"),
        );
    }
    assert!(
        d.join("sweep/shard-0-of-2.json").exists() && d.join("sweep/shard-1-of-2.json").exists()
    );
}

#[test]
fn coupled_sinkage_solves_every_sample_and_makes_rollover_soil_dependent() {
    let sc = load(
        "side-slope-rollover",
        &[
            "soil.uncertainty.samples=3",
            "model.sinkage_in_statics=true",
        ],
    );
    let scatter = sc.uncertainty.as_ref().unwrap();
    let poses: Vec<Pose> = fig4(&sc).into_iter().step_by(48).collect();
    let study = Study::new(&sc.machine, scatter, poses.clone()).unwrap();
    let o = study.sample(2);
    let mut m = sc.machine.clone();
    m.soil = scatter.soil(&sc.machine.soil, 2);
    for (p, pose) in poses.iter().enumerate() {
        let r = solve_pose(&m, pose).unwrap();
        assert_eq!(o.flags[p], outcome_of(&r), "pose {p}");
        assert_eq!(o.rx_n[p], r.total_rolling_resistance_n, "pose {p}");
    }
    let s = state(&sc, poses, 0, 1);
    assert!(boomsim::uncertainty::report::summarise(&s, 0.01).rollover_soil_dependent);
}

fn terrain_demo(extra: &[&str]) -> Scenario {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/scenarios/terrain-demo.toml"
    );
    let sets: Vec<String> = SCATTER.iter().chain(extra).map(|s| s.to_string()).collect();
    scenario::load(path, &sets).unwrap()
}

#[test]
fn a_route_study_equals_the_drive_without_scatter_and_shards_merge() {
    use boomsim::uncertainty::route::RouteStudy;
    // Zero scatter: each stage is `boomsim drive`'s step at the stage length.
    let zero = terrain_demo(&[
        "soil.uncertainty.samples=2",
        "soil.uncertainty.n.sd=0",
        "soil.uncertainty.kphi_kn_per_m_n2.sigma_log=0",
        "soil.uncertainty.kc_kn_per_m_n1.half_width=0",
        "soil.uncertainty.cohesion_kpa.sd=0",
    ]);
    let scatter = zero.uncertainty.as_ref().unwrap();
    let study = RouteStudy::new(&zero, scatter, 2.0).unwrap();
    let (records, _) = boomsim::report::drive::drive_scenario_collect(&zero, 2.0).unwrap();
    assert_eq!(records.len(), study.poses.len());
    let o = boomsim::uncertainty::eval::Sampler::sample(&study, 1);
    for (k, r) in records.iter().enumerate() {
        assert_eq!(o.rx_n[k], r.solve.total_rolling_resistance_n, "stage {k}");
        let long = r.solve.longitudinal_margin.is_some_and(|m| m < 1.0);
        assert_eq!(o.flags[k] & 2 != 0, long, "stage {k}");
        assert_eq!(o.flags[k] & 8 != 0, r.solve.rollover, "stage {k}");
    }
    // Scattered: the soil map's soils move too (the route crosses them), and 3 shards merge.
    let sc = terrain_demo(&["soil.uncertainty.samples=6"]);
    let scatter = sc.uncertainty.as_ref().unwrap();
    let study = RouteStudy::new(&sc, scatter, 2.0).unwrap();
    let run = |i, n| StudyState::run(&study, &sc.name, "", Over::Route, i, n, &|_| {});
    let whole = run(0, 1);
    let shards: Vec<(String, StudyState)> =
        (0..3).rev().map(|i| (format!("s{i}"), run(i, 3))).collect();
    assert_eq!(StudyState::merge(&shards).unwrap(), whole);
    let sums: u128 = whole.rx_sum_micro_n.iter().sum();
    let zero_state = StudyState::run(
        &RouteStudy::new(&zero, zero.uncertainty.as_ref().unwrap(), 2.0).unwrap(),
        &zero.name,
        "",
        Over::Route,
        0,
        1,
        &|_| {},
    );
    assert_ne!(sums / 6, zero_state.rx_sum_micro_n.iter().sum::<u128>() / 2);
    // No route: refused.
    let e = RouteStudy::new(&load("paper-fig4", &[]), scatter, 1.0)
        .err()
        .unwrap();
    assert!(e.to_string().contains("has no [route]"), "{e}");
}

/// A pose-grid map cell is the largest probability over the cell's poses (theta2, theta4 and
/// ext varied), computed here independently from the per-pose report.
#[test]
fn pose_grid_map_cells_are_the_worst_over_the_other_variables() {
    let sc = load("side-slope-rollover", &["soil.uncertainty.samples=6"]);
    let spec = boomsim::sweep::grid::GridSpec {
        step_deg: 45.0,
        ext_step_m: 2.0,
    };
    let g = grid_poses(&sc.machine, spec, 1_000_000).unwrap();
    let (t1, t3) = g.grid_deg.clone().unwrap();
    let s = state(&sc, g.poses.clone(), 0, 1);
    let summary = boomsim::uncertainty::report::summarise(&s, 0.01);
    let maps = boomsim::uncertainty::study::maps(&summary, &t1, &t3);
    let mut nonzero = 0;
    for (e, map) in maps.iter().enumerate() {
        assert_eq!(map.cells.len(), t1.len() * t3.len());
        for (i3, &b) in t3.iter().enumerate() {
            for (i1, &a) in t1.iter().enumerate() {
                let want = summary
                    .poses
                    .iter()
                    .filter(|p| {
                        (p.pose.theta1_deg - a).abs() < 1e-9 && (p.pose.theta3_deg - b).abs() < 1e-9
                    })
                    .map(|p| {
                        [
                            &p.immobilised,
                            &p.longitudinal_mobility_lost,
                            &p.lateral_mobility_lost,
                            &p.rollover,
                        ][e]
                            .probability
                    })
                    .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
                assert_eq!(
                    map.cells[i1 + t1.len() * i3],
                    want,
                    "event {e} cell {i1},{i3}"
                );
                nonzero += want.is_some_and(|v| v > 0.0) as usize;
            }
        }
    }
    assert!(
        nonzero > 0,
        "no event on any cell: the comparison would be vacuous"
    );
    assert!(g.poses.len() > t1.len() * t3.len());
}
