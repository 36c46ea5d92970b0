//! The cargo examples (`examples/`) run and do what they say. `cargo test` builds them into
//! `target/<profile>/examples/`; this test runs those binaries (so `cargo test --test examples`
//! alone needs `cargo build --examples` first).

use std::path::PathBuf;
use std::process::{Command, Output};

use boomsim::physics::{solve_pose, WheelId};

/// The built example `name`, beside this test binary's `deps/` folder.
fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let path = exe
        .ancestors()
        .map(|d| {
            d.join("examples")
                .join(format!("{name}{}", std::env::consts::EXE_SUFFIX))
        })
        .find(|p| p.is_file());
    path.unwrap_or_else(|| {
        panic!(
            "example `{name}` is not built near {}: run the whole `cargo test` (it builds the examples) or `cargo build --examples`",
            exe.display()
        )
    })
}

fn run(name: &str, args: &[&std::ffi::OsStr]) -> Output {
    let o = Command::new(example(name))
        .args(args)
        .env("BOOMSIM_FORCE_CPU", "1")
        .output()
        .expect("runs");
    assert!(
        o.status.success(),
        "{name}: {}\n{}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// `key value` lines.
fn keyed(stdout: &[u8]) -> std::collections::HashMap<String, String> {
    String::from_utf8_lossy(stdout)
        .lines()
        .filter_map(|l| l.split_once(' '))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

#[test]
fn solve_pose_prints_four_wheel_loads_that_carry_the_normal_weight() {
    let o = run("solve_pose", &[]);
    let kv = keyed(&o.stdout);
    let num = |k: &str| -> f64 {
        kv.get(k)
            .unwrap_or_else(|| panic!("no `{k}` in {kv:?}"))
            .parse()
            .unwrap()
    };
    let sum: f64 = WheelId::ALL
        .iter()
        .map(|w| num(&format!("{}_normal_load_n", w.name())))
        .sum();
    let weight = num("normal_weight_n");
    assert!(weight > 0.0);
    assert!((sum - weight).abs() < 1e-4 * weight, "{sum} vs {weight}");
    // The same numbers as the library gives directly.
    let sc = boomsim::scenario::load("paper-fig4", &[]).unwrap();
    let r = solve_pose(&sc.machine, &sc.pose).unwrap();
    assert!((num("stability_margin_m") - r.stability.margin_m).abs() < 1e-6);
    assert_eq!(kv["rollover"], r.rollover.to_string());
}

#[test]
fn sweep_theta1_writes_a_csv_over_the_turntable_limits() {
    let dir = tempfile::tempdir().unwrap();
    let o = run("sweep_theta1", &[dir.path().as_os_str()]);
    let path = PathBuf::from(String::from_utf8_lossy(&o.stdout).trim());
    assert_eq!(path, dir.path().join("loads_vs_theta1.csv"));
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut expected = vec!["theta1_deg".to_string()];
    expected.extend(
        WheelId::ALL
            .iter()
            .map(|w| format!("{}_normal_load_n", w.name())),
    );
    expected.push("stability_margin_m".into());
    assert_eq!(header, expected);
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() >= 10, "{} rows", rows.len());
    assert!(rows.iter().all(|r| r.len() == header.len()));
    assert!(rows.iter().flatten().all(|v| v.is_finite()));
    let sc = boomsim::scenario::load("paper-fig4", &[]).unwrap();
    let [lo, hi] = sc.machine.boom.limits.theta1_rad;
    assert!((rows[0][0] - lo.to_degrees()).abs() < 1e-9);
    assert!((rows[rows.len() - 1][0] - hi.to_degrees()).abs() < 1e-9);
    assert!(rows.windows(2).all(|w| w[1][0] > w[0][0]));
    // Turning the boom moves load between the wheels.
    let fl: Vec<f64> = rows.iter().map(|r| r[1]).collect();
    let (min, max) = fl
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    assert!(max - min > 100.0, "front left load {min}..{max} N");
}

#[test]
fn render_still_writes_one_png_of_the_asked_size() {
    if let Err(e) = boomsim::render::Renderer::new(boomsim::render::RenderOptions {
        width_px: 16,
        height_px: 16,
        msaa: 1,
        adapter: boomsim::render::AdapterChoice::Cpu,
    }) {
        eprintln!("SKIPPED: {e}");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let o = run("render_still", &[dir.path().as_os_str()]);
    let path = PathBuf::from(String::from_utf8_lossy(&o.stdout).trim());
    assert_eq!(path, dir.path().join("still.png"));
    let img = image::open(&path).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (320, 180));
    // A picture, not a blank frame.
    let first = img.get_pixel(0, 0);
    assert!(img.pixels().filter(|p| *p != first).count() > 320 * 180 / 10);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}
