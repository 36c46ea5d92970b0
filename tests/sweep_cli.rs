//! `boomsim sweep`, `sweep merge` and `advise` as a user runs them: keys, files, exit codes,
//! errors that name the field.

mod cli_support;
use cli_support::{boomsim, json};

const COARSE: &[&str] = &["--step-deg", "15", "--ext-step-m", "1"];

fn without_timing(mut v: serde_json::Value) -> serde_json::Value {
    for k in [
        "elapsed_s",
        "setup_s",
        "sweep_s",
        "poses_per_s",
        "shards",
        "files",
    ] {
        v.as_object_mut().unwrap().remove(k);
    }
    v
}

#[test]
fn sweep_json_has_the_promised_keys_and_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let mut args = vec!["sweep", "paper-fig4", "--json", "--out", out];
    args.extend(COARSE);
    let v = json(&args);
    for k in [
        "poses_evaluated",
        "poses_rollover",
        "poses_interfering",
        "elapsed_s",
        "rollover_fraction",
        "wheels",
        "histograms",
        "pareto_front_points",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    let total = v["poses_total"].as_u64().unwrap();
    assert_eq!(
        total,
        v["poses_evaluated"].as_u64().unwrap() + v["poses_interfering"].as_u64().unwrap()
    );
    let wheels = v["wheels"].as_array().unwrap();
    assert_eq!(wheels.len(), 4);
    for w in wheels {
        let (lo, hi) = (
            w["min_load_n"].as_f64().unwrap(),
            w["max_load_n"].as_f64().unwrap(),
        );
        assert!(0.0 <= lo && lo <= hi, "{w}");
        assert!(w["min_pose"]["theta1_deg"].is_number());
        assert!(w["max_pose"]["ext_m"].is_number());
    }
    for f in [
        "summary.json",
        "pareto_front.csv",
        "shard-0-of-1.json",
        "worst_margin_theta1_theta3.png",
        "margin_theta1_theta3_full_extension.png",
        "resistance_theta1_theta3_full_extension.png",
        "rollover_fraction_theta3_ext.png",
    ] {
        let p = dir.path().join(f);
        assert!(p.metadata().map(|m| m.len() > 100).unwrap_or(false), "{f}");
    }
    // The front through the column table: the keys of `solve --json`, the pose nested as there.
    let csv = std::fs::read_to_string(dir.path().join("pareto_front.csv")).unwrap();
    let front = boomsim::output::columns::ReadTable::parse("pareto_front.csv", &csv).unwrap();
    assert_eq!(
        front.columns(),
        [
            "total_rolling_resistance_n",
            "stability_margin_m",
            "pose_index",
            "pose_theta1_deg",
            "pose_theta2_deg",
            "pose_theta3_deg",
            "pose_theta4_deg",
            "pose_ext_m"
        ]
    );
    assert_eq!(
        front.rows().len() as u64,
        v["pareto_front_points"].as_u64().unwrap()
    );
    let rx = |r| front.number(r, 0).unwrap().unwrap();
    assert!(
        front.rows().windows(2).all(|p| rx(&p[0]) <= rx(&p[1])),
        "sorted by R_x"
    );
    // The maps are drawn on the figures' canvas (at its logical size).
    let png = image::open(dir.path().join("worst_margin_theta1_theta3.png")).unwrap();
    assert_eq!((png.width(), png.height()), (1200, 750));
}

#[test]
fn cli_shards_merge_to_the_unsharded_summary() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    let parts = dir.path().join("parts");
    let (w, p) = (whole.to_str().unwrap(), parts.to_str().unwrap());
    let mut args = vec!["sweep", "paper-fig4", "--json", "--out", w];
    args.extend(COARSE);
    let full = json(&args);
    let mut files = Vec::new();
    for i in 0..3 {
        let shard = format!("{i}/3");
        let mut args = vec![
            "sweep",
            "paper-fig4",
            "--json",
            "--out",
            p,
            "--shard",
            &shard,
        ];
        args.extend(COARSE);
        let part = json(&args);
        assert_eq!(part["complete"], false);
        files.push(parts.join(format!("shard-{i}-of-3.json")));
    }
    let mut args = vec!["sweep", "merge", "--json"];
    let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    args.extend(names.iter().map(String::as_str));
    let merged = json(&args);
    assert_eq!(merged["complete"], true);
    assert_eq!(without_timing(merged), without_timing(full));
}

#[test]
fn bad_sweep_input_names_the_option_and_its_range() {
    for (args, needle) in [
        (vec!["sweep", "paper-fig4", "--step-deg", "0"], "--step-deg"),
        (
            vec!["sweep", "paper-fig4", "--ext-step-m", "-1"],
            "--ext-step-m",
        ),
        (vec!["sweep", "paper-fig4", "--shard", "3/2"], "--shard"),
        (vec!["sweep", "paper-fig4", "--shard", "half"], "i/N"),
        (
            vec![
                "advise",
                "paper-fig4",
                "--goal",
                "max-traction",
                "--min-margin-m",
                "NaN",
            ],
            "--min-margin-m",
        ),
    ] {
        let out = boomsim(&args);
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn advise_json_reports_before_and_after() {
    let v = json(&[
        "advise",
        "paper-fig4",
        "--goal",
        "max-traction",
        "--step-deg",
        "10",
        "--ext-step-m",
        "0.5",
        "--json",
    ]);
    let (before, after) = (&v["current"], &v["advised"]);
    assert_eq!(after["feasible"], true);
    let gain = v["gain"].as_f64().unwrap();
    assert!(
        gain >= 0.0,
        "traction never gets worse than the current pose: {gain}"
    );
    assert!(
        (after["driven_load_n"].as_f64().unwrap()
            - before["driven_load_n"].as_f64().unwrap()
            - gain)
            .abs()
            < 1e-6
    );
    assert_eq!(before["wheel_loads_n"].as_array().unwrap().len(), 4);
    assert_eq!(after["wheel_loads_n"].as_array().unwrap().len(), 4);
}

#[test]
fn isa_flag_picks_the_kernel_and_every_set_gives_the_same_summary() {
    let run = |isa: &str| {
        let dir = tempfile::tempdir().unwrap();
        let mut args = vec!["sweep", "paper-fig4", "--json", "--isa", isa];
        args.extend(COARSE);
        args.extend(["--out", dir.path().to_str().unwrap()]);
        without_timing(json(&args))
    };
    let portable = run("portable");
    for isa in boomsim::sweep::simd::Isa::available() {
        let name = isa.to_string();
        assert_eq!(run(&name), portable, "--isa {name}");
    }
    let out = boomsim(&["sweep", "paper-fig4", "--isa", "sse9"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("sse9") && err.contains("portable"), "{err}");
}

#[test]
fn sweep_and_advise_refuse_a_grid_over_max_poses_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let o = out.to_str().unwrap();
    let t = std::time::Instant::now();
    for (args, needles) in [
        (
            vec!["sweep", "paper-fig4", "--step-deg", "0.01", "--out", o],
            &[
                "above the limit of 100000000000 poses per run",
                "--shard",
                "--max-poses",
            ][..],
        ),
        (
            vec![
                "sweep",
                "paper-fig4",
                "--step-deg",
                "0.01",
                "--shard",
                "0/1000",
                "--out",
                o,
            ],
            &["in each of the 1000 shards", "--max-poses"][..],
        ),
        (
            vec![
                "advise",
                "paper-fig4",
                "--goal",
                "max-traction",
                "--step-deg",
                "0.01",
            ],
            &[
                "above the limit of 100000000000 poses per run",
                "--max-poses",
            ][..],
        ),
        (
            vec!["sweep", "paper-fig4", "--max-poses", "1000", "--out", o],
            &["above the limit of 1000 poses"][..],
        ),
    ] {
        let r = boomsim(&args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{args:?}");
        for n in needles {
            assert!(err.contains(n), "{args:?}: no `{n}` in {err}");
        }
        if args[0] == "advise" {
            assert!(!err.contains("--shard"), "{err}");
        }
    }
    assert!(t.elapsed().as_secs() < 20, "{:?}", t.elapsed());
    assert!(!out.join("summary.json").exists());
    // Within the limit the same grid runs.
    let mut args = vec![
        "sweep",
        "paper-fig4",
        "--json",
        "--max-poses",
        "1e6",
        "--out",
        o,
    ];
    args.extend(COARSE);
    assert!(json(&args)["poses_total"].as_u64().unwrap() <= 1_000_000);
}
