//! The stability-standard check: its worst pose agrees with a direct solve, a light rated load
//! passes, an excessive one fails, and the slope case is never easier than level ground.

use boomsim::check::{pose_grid, run_case, Case};
use boomsim::physics::{solve_pose, Machine, PoseVar};
use boomsim::scenario;
use boomsim::sweep::grid::{axis_values, chain_order, Axis, GridSpec, PoseGrid};
use std::process::Output;

mod cli_support;
use cli_support::boomsim;

const SPEC: GridSpec = GridSpec {
    step_deg: 10.0,
    ext_step_m: 0.5,
};

fn grid(m: &Machine) -> PoseGrid {
    pose_grid(m, SPEC, u64::MAX).unwrap()
}

#[test]
fn worst_pose_margin_equals_the_direct_solve() {
    let s = scenario::load("paper-fig4", &[]).unwrap();
    for case in Case::standard() {
        let r = run_case(&s.machine, &case, &grid(&s.machine), 12);
        let mut m = s.machine.clone();
        m.boom.payload_kg = case.load_factor * m.boom.rated_platform_load_kg;
        m.ground = r.worst_ground;
        let direct = solve_pose(&m, &r.worst_pose).unwrap();
        assert!(
            (direct.stability.margin_m - r.worst_margin_m).abs() < 1e-9,
            "{}: {} vs {}",
            case.name,
            direct.stability.margin_m,
            r.worst_margin_m
        );
        assert_eq!(direct.rollover, !r.passed);
        assert_eq!(direct.stability.tipping_edge.describe(), r.worst_edge);
    }
}

#[test]
fn light_rating_passes_heavy_rating_fails() {
    let light = scenario::load("paper-fig4", &["boom.rated_platform_load_kg=20".into()]).unwrap();
    let heavy = scenario::load("paper-fig4", &["boom.rated_platform_load_kg=1000".into()]).unwrap();
    let [level, slope] = Case::standard();
    assert!(run_case(&light.machine, &level, &grid(&light.machine), 12).passed);
    assert!(run_case(&light.machine, &slope, &grid(&light.machine), 12).passed);
    let r = run_case(&heavy.machine, &level, &grid(&heavy.machine), 12);
    assert!(!r.passed && r.worst_margin_m < 0.0);
    // The worst pose of a heavy bucket is fully extended, pointing backwards: the turntable
    // sits 0.6 m behind the rear axle, closer to that edge than to either side.
    assert!((r.worst_pose.ext_m - heavy.machine.boom.limits.ext_m[1]).abs() < 1e-12);
    assert_eq!(r.worst_edge, "rear axle");
    assert!(r.worst_pose.theta1_rad.cos() < -0.9, "{:?}", r.worst_pose);
}

#[test]
fn a_slope_is_never_easier_than_level_ground() {
    let s = scenario::load("paper-fig4", &[]).unwrap();
    let level = Case {
        name: "level".into(),
        load_factor: 1.0,
        slope_deg: 0.0,
    };
    let slope = Case {
        name: "slope".into(),
        load_factor: 1.0,
        slope_deg: 5.0,
    };
    let a = run_case(&s.machine, &level, &grid(&s.machine), 12);
    let b = run_case(&s.machine, &slope, &grid(&s.machine), 12);
    assert!(
        b.worst_margin_m < a.worst_margin_m,
        "{} vs {}",
        b.worst_margin_m,
        a.worst_margin_m
    );
    assert_eq!(b.poses_checked, 12 * a.poses_checked);
}

#[test]
fn check_command_reports_both_cases_and_renders_the_worst_poses() {
    let dir = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_boomsim"))
        .args([
            "check",
            "paper-fig4",
            "--json",
            "--cpu",
            "--step-deg",
            "15",
            "--ext-step-m",
            "1",
        ])
        .args([
            "--set",
            "render.width_px=160",
            "--set",
            "render.height_px=90",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    assert_eq!(
        v["passed"].as_bool(),
        Some(cases.iter().all(|c| c["passed"] == true))
    );
    // The exit status is the verdict: 0 PASS, 3 FAIL (never an error's 1).
    let expected = if v["passed"] == true { 0 } else { 3 };
    assert_eq!(
        out.status.code(),
        Some(expected),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for c in cases {
        let png = dir.path().join(c["worst_png"].as_str().unwrap());
        let img = image::open(&png).unwrap();
        assert_eq!((img.width(), img.height()), (160, 90));
    }
    assert!(dir.path().join("check.json").exists());
}

/// Runs `check SCENARIO` on a coarse grid without rendering, writing to `out`.
fn check_run(scenario: &str, sets: &[&str], json: bool, out: &std::path::Path) -> Output {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_boomsim"));
    cmd.args([
        "check",
        scenario,
        "--no-render",
        "--step-deg",
        "15",
        "--ext-step-m",
        "1",
    ]);
    for s in sets {
        cmd.args(["--set", s]);
    }
    if json {
        cmd.arg("--json");
    }
    cmd.arg("--out").arg(out).output().unwrap()
}

#[test]
fn check_exits_3_on_a_fail_verdict_and_still_writes_its_report() {
    // `boomsim check truck.toml && ...` must stop at a failing truck (the README's use).
    let dir = tempfile::tempdir().unwrap();
    let fail = dir.path().join("fail");
    let out = check_run("side-slope-rollover", &[], false, &fail);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(3),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("verdict: FAIL"), "{stdout}");
    assert!(stdout.contains("wrote "), "{stdout}");
    assert!(!String::from_utf8_lossy(&out.stderr).contains("error:"));
    let file: serde_json::Value =
        serde_json::from_slice(&std::fs::read(fail.join("check.json")).unwrap()).unwrap();
    assert_eq!(file["passed"], false);

    // With --json the same record is printed, the status still the verdict's.
    let json_dir = dir.path().join("json");
    let out = check_run("side-slope-rollover", &[], true, &json_dir);
    assert_eq!(out.status.code(), Some(3));
    let printed: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let written: serde_json::Value =
        serde_json::from_slice(&std::fs::read(json_dir.join("check.json")).unwrap()).unwrap();
    assert_eq!(printed["passed"], false);
    assert_eq!(printed["cases"], written["cases"]);
    assert_eq!(printed["grid_poses"], written["grid_poses"]);

    // A truck that passes (the paper preset rated 20 kg) exits 0.
    let pass = dir.path().join("pass");
    let out = check_run(
        "paper-fig4",
        &["boom.rated_platform_load_kg=20"],
        false,
        &pass,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(stdout.contains("verdict: PASS"), "{stdout}");
    assert!(pass.join("check.json").exists());

    // An error stays status 1, distinct from a FAIL.
    let out = check_run("side-slope-rollover", &["soil.n=-1"], false, &pass);
    assert_eq!(out.status.code(), Some(1));

    // `check --help` documents the statuses.
    let help = String::from_utf8(boomsim(&["check", "--help"]).stdout).unwrap();
    assert!(help.contains("Exit status:"), "{help}");
    assert!(
        help.contains("3  the check ran and a case failed"),
        "{help}"
    );
}

/// The grid of the check before it took the sweep's: each axis from its lower to its upper
/// limit in `ceil(span / step)` equal steps.
fn evenly_spread(m: &Machine, spec: GridSpec) -> PoseGrid {
    let axis = |var: PoseVar| {
        let [lo, hi] = m.boom.limits.get(var);
        let step = if var.is_angle() {
            spec.step_deg.to_radians()
        } else {
            spec.ext_step_m
        };
        let values = if hi <= lo {
            vec![lo]
        } else {
            let n = ((hi - lo) / step - 1e-9).ceil().max(1.0) as usize;
            (0..=n)
                .map(|i| lo + (hi - lo) * i as f64 / n as f64)
                .collect()
        };
        Axis { var, values }
    };
    PoseGrid {
        spec,
        theta1: axis(PoseVar::Theta1),
        outer: chain_order(m).into_iter().map(axis).collect(),
    }
}

#[test]
fn the_sweeps_spacing_rule_gives_every_preset_the_same_verdict() {
    // A coarse grid (fast in a debug build) whose theta1 span, 385 deg, is not a whole number
    // of steps, so the two rules place different points. At the default 5 deg / 0.25 m with 24
    // directions the margins agree to 0.1 mm on every preset (docs/safety.md).
    let spec = GridSpec {
        step_deg: 30.0,
        ext_step_m: 1.0,
    };
    for (name, _) in scenario::PRESETS {
        let s = scenario::load(name, &[]).unwrap();
        if s.machine.boom.rated_platform_load_kg <= 0.0 {
            continue;
        }
        let new = pose_grid(&s.machine, spec, u64::MAX).unwrap();
        let old = evenly_spread(&s.machine, spec);
        // Same endpoints, the same spacing rule as the sweep's axes.
        assert_eq!(new.theta1.values.first(), old.theta1.values.first());
        assert_eq!(new.theta1.values.last(), old.theta1.values.last());
        let [lo, hi] = s.machine.boom.limits.get(PoseVar::Theta1);
        assert_eq!(new.theta1.values, axis_values(lo, hi, 30f64.to_radians()));
        assert_ne!(new.theta1.values, old.theta1.values);
        for case in Case::standard() {
            let a = run_case(&s.machine, &case, &new, 12);
            let b = run_case(&s.machine, &case, &old, 12);
            assert_eq!(a.passed, b.passed, "{name}: {}", case.name);
        }
    }
}

fn stderr_of(args: &[&str]) -> (bool, String) {
    let o = boomsim(args);
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn an_absurd_grid_is_refused_with_its_size_and_the_flag_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    let out = out.to_str().unwrap();
    for extra in [
        &["--step-deg", "1e-300"][..],
        &["--ext-step-m", "1e-300"],
        &["--step-deg", "1e-8"],
        &["--step-deg", "1e-3"],
    ] {
        let mut args = vec!["check", "paper-fig4", "--no-render", "--out", out];
        args.extend_from_slice(extra);
        let t = std::time::Instant::now();
        let (ok, err) = stderr_of(&args);
        assert!(!ok, "{extra:?}");
        assert!(
            !err.contains("panicked") && !err.contains("capacity"),
            "{err}"
        );
        assert!(
            err.contains("poses, above the limit of 20000000") && err.contains("--max-poses"),
            "{extra:?}: {err}"
        );
        assert!(
            t.elapsed().as_secs() < 20,
            "{extra:?} took {:?}",
            t.elapsed()
        );
        assert!(!std::path::Path::new(out).join("check.json").exists());
    }
    // A joint range of 1e20 deg no longer reaches the grid: the scenario's ranges refuse it,
    // naming the field, before any pose is counted.
    let (ok, err) = stderr_of(&[
        "check",
        "paper-fig4",
        "--no-render",
        "--out",
        out,
        "--set",
        "boom.limits.theta1_deg=[-15,1e20]",
    ]);
    assert!(
        !ok && err.contains("boom.limits.theta1_deg") && !err.contains("panicked"),
        "{err}"
    );
    // The count is exact: the default grid of the preset, with the limit one below it.
    let s = scenario::load("paper-fig4", &[]).unwrap();
    let spec = GridSpec {
        step_deg: 5.0,
        ext_step_m: 0.25,
    };
    let n = PoseGrid::count(&s.machine, spec).unwrap() as u64;
    let limit = (n - 1).to_string();
    let (ok, err) = stderr_of(&["check", "paper-fig4", "--no-render", "--max-poses", &limit]);
    assert!(!ok);
    assert!(
        err.contains(&format!("would hold {n} poses, above the limit of {limit}")),
        "{err}"
    );
}

#[test]
fn check_refuses_an_output_path_that_is_a_directory_before_the_work() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("check.json")).unwrap();
    let (ok, err) = stderr_of(&[
        "check",
        "paper-fig4",
        "--no-render",
        "--step-deg",
        "30",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        err.contains("check.json") && err.contains("is a directory"),
        "{err}"
    );
}

#[test]
fn check_removes_the_temporary_files_of_a_killed_run() {
    let dir = tempfile::tempdir().unwrap();
    // A process that has ended: its pid is not live.
    let mut c = std::process::Command::new("true").spawn().unwrap();
    let dead = c.id();
    c.wait().unwrap();
    let stale = dir.path().join(format!(".check.json.{dead}.partial"));
    let stale_dir = dir.path().join(format!(".worst.{dead}.partial"));
    std::fs::write(&stale, b"{").unwrap();
    std::fs::create_dir_all(stale_dir.join("frames")).unwrap();
    let keep = dir.path().join("notes.txt");
    std::fs::write(&keep, b"mine").unwrap();
    let (ok, err) = stderr_of(&[
        "check",
        "paper-fig4",
        "--no-render",
        "--step-deg",
        "30",
        "--ext-step-m",
        "1",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(!stale.exists() && !stale_dir.exists());
    assert!(keep.exists() && dir.path().join("check.json").exists());
}

#[test]
fn a_worst_pose_still_is_the_frame_a_render_job_draws_of_that_pose() {
    use boomsim::check::report::worst_scenario;
    use boomsim::output::{job, png, still};
    if !cli_support::has_cpu_adapter() {
        return;
    }
    // A heavy rating: the level case fails, so its frame carries the rollover banner.
    let s = scenario::load(
        "paper-fig4",
        &[
            "boom.rated_platform_load_kg=1000".into(),
            "render.width_px=160".into(),
            "render.height_px=90".into(),
        ],
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    for case in Case::standard() {
        let r = run_case(&s.machine, &case, &grid(&s.machine), 12);
        let one = worst_scenario(&s, &r);
        let img = still::render_still(
            &one,
            &r.worst_pose,
            one.render.camera(),
            boomsim::render::AdapterChoice::Cpu,
        )
        .unwrap();
        let out = dir.path().join(format!("{}", case.slope_deg));
        let rec = job::render_scenario(
            &one,
            &job::JobOptions {
                video: false,
                adapter: boomsim::render::AdapterChoice::Cpu,
                ..job::JobOptions::new(&out)
            },
        )
        .unwrap();
        assert_eq!((rec.frames_first, rec.frames_end), (0, 1));
        let frame = std::fs::read(png::frame_path(&out.join("frames"), 0)).unwrap();
        let png_path = dir.path().join("still.png");
        assert_eq!(
            png::encode(&img, &png_path).unwrap(),
            frame,
            "{}: the still differs from the job's frame",
            case.name
        );
        if !r.passed {
            // So the frame compared carries the hazard banner.
            assert!(rec.hazard_event_count > 0, "{}", case.name);
        }
    }
}

#[test]
fn the_library_check_writes_the_record_it_returns() {
    use boomsim::check::report::{run_check, CheckOptions, ReportError};
    let s = scenario::load("paper-fig4", &["boom.rated_platform_load_kg=1000".into()]).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let opts = CheckOptions {
        grid: SPEC,
        directions: 12,
        max_poses: u64::MAX,
        out_dir: dir.path().to_path_buf(),
        render: None,
    };
    let report = run_check(&s, &opts).unwrap();
    assert_eq!(
        std::fs::read_to_string(dir.path().join("check.json")).unwrap(),
        report.json
    );
    let v: serde_json::Value = serde_json::from_str(&report.json).unwrap();
    for (case, c) in Case::standard().iter().zip(v["cases"].as_array().unwrap()) {
        let direct = run_case(&s.machine, case, &grid(&s.machine), 12);
        assert_eq!(c["passed"].as_bool(), Some(direct.passed), "{}", case.name);
        assert_eq!(c["worst_margin_m"].as_f64(), Some(direct.worst_margin_m));
        assert!(c["worst_png"].is_null());
    }
    assert_eq!(v["passed"].as_bool(), Some(false));
    assert!(report.pngs.is_empty());
    // Bad options are refused with what is wrong, before any file is written.
    let empty = tempfile::tempdir().unwrap();
    let bad = CheckOptions {
        directions: 0,
        out_dir: empty.path().to_path_buf(),
        ..opts.clone()
    };
    assert!(matches!(
        run_check(&s, &bad),
        Err(ReportError::Directions(0))
    ));
    let unrated = scenario::load("paper-fig4", &["boom.rated_platform_load_kg=0".into()]).unwrap();
    let bad = CheckOptions {
        out_dir: empty.path().to_path_buf(),
        ..opts
    };
    let e = run_check(&unrated, &bad).unwrap_err().to_string();
    assert!(
        e.contains("preset:paper-fig4") && e.contains("rated_platform_load_kg"),
        "{e}"
    );
    assert!(!empty.path().join("check.json").exists());
}

#[test]
fn the_worst_pose_scenarios_resolved_toml_holds_the_worst_pose_its_load_and_its_slope() {
    use boomsim::check::report::worst_scenario;
    let s = scenario::load("paper-fig4", &["boom.rated_platform_load_kg=1000".into()]).unwrap();
    let before = s.resolved_toml();
    let mut slopes = 0;
    for case in Case::standard() {
        let r = run_case(&s.machine, &case, &grid(&s.machine), 12);
        let one = worst_scenario(&s, &r);
        // What is rendered: the machine, the pose and the one-keyframe animation.
        assert_eq!(one.pose, r.worst_pose);
        assert_eq!(one.machine.ground, r.worst_ground);
        assert_eq!(one.animation.keyframes, vec![(0.0, r.worst_pose)]);
        // The resolved TOML, loaded again through the same validation, describes the same.
        let toml = one.resolved_toml();
        let back = scenario::from_text("resolved", &toml, &[]).unwrap_or_else(|e| panic!("{e}"));
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
        for v in PoseVar::ALL {
            assert!(
                close(back.pose.get(v), r.worst_pose.get(v)),
                "{}: {v:?} {} in the TOML, {} worst",
                case.name,
                back.pose.get(v),
                r.worst_pose.get(v)
            );
        }
        assert_eq!(back.animation.keyframes.len(), 1, "{}", case.name);
        assert_eq!(back.animation.creep_speed_m_per_s, 0.0);
        assert!(close(
            back.machine.boom.payload_kg,
            case.load_factor * 1000.0
        ));
        let (g, w) = (back.machine.ground, r.worst_ground);
        assert!(
            close(g.side_tilt_rad, w.side_tilt_rad),
            "{}: {g:?} vs {w:?}",
            case.name
        );
        assert!(
            close(g.inclination_rad, w.inclination_rad),
            "{}: {g:?} vs {w:?}",
            case.name
        );
        if case.slope_deg != 0.0 {
            slopes += 1;
            // The slope is in the file: the ground normal is the case's slope from vertical
            // (gravity in the truck frame has z = -cos(inclination) cos(side tilt)).
            let slope_deg = (g.inclination_rad.cos() * g.side_tilt_rad.cos())
                .acos()
                .to_degrees();
            assert!(
                (slope_deg - case.slope_deg).abs() < 1e-6,
                "{}: a {slope_deg} deg slope in the TOML",
                case.name
            );
        }
        // The original scenario is untouched.
        assert_eq!(s.resolved_toml(), before);
    }
    assert_eq!(slopes, 1);
}
