//! Golden images on the CPU adapter: small frames of fixed poses of the hand-made test truck,
//! compared with `tests/golden/*.png` within the tolerance in `tests/golden/tolerance.toml`.
//! On failure `*-actual.png` and `*-difference.png` are written (path printed) for a person to
//! look at. `BOOMSIM_BLESS=1 cargo test --test render_golden` rewrites the references.

mod render_support;

use std::path::{Path, PathBuf};

use boomsim::physics::Pose;
use boomsim::scenario::{CameraPreset, ColorBy};
use boomsim::scene::SceneBuilder;
use image::RgbaImage;
use render_support::*;

const W: u32 = 256;
const H: u32 = 144;

struct Tolerance {
    mean_abs_max: f64,
    p99_abs_max: f64,
}

fn tolerance() -> Tolerance {
    let text = std::fs::read_to_string(golden_dir().join("tolerance.toml")).unwrap();
    let t: toml::Table = text.parse().unwrap();
    let get = |k: &str| {
        t.get(k)
            .and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64)))
            .unwrap_or_else(|| panic!("tolerance.toml lacks {k}"))
    };
    Tolerance {
        mean_abs_max: get("mean_abs_max"),
        p99_abs_max: get("p99_abs_max"),
    }
}

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// (mean absolute channel difference, 99th percentile of the per-pixel max difference,
/// difference image).
fn compare(a: &RgbaImage, b: &RgbaImage) -> (f64, f64, RgbaImage) {
    assert_eq!(a.dimensions(), b.dimensions());
    let mut sum = 0u64;
    let mut per_pixel: Vec<u8> = Vec::with_capacity((a.width() * a.height()) as usize);
    let diff = RgbaImage::from_fn(a.width(), a.height(), |x, y| {
        let (p, q) = (a.get_pixel(x, y), b.get_pixel(x, y));
        let d: [u8; 3] = [0, 1, 2].map(|k| p.0[k].abs_diff(q.0[k]));
        sum += d.iter().map(|&v| v as u64).sum::<u64>();
        let m = *d.iter().max().unwrap_or(&0);
        per_pixel.push(m);
        let v = (m as u32 * 4).min(255) as u8;
        image::Rgba([v, v / 3, v / 3, 255])
    });
    per_pixel.sort_unstable();
    let p99 = per_pixel[(per_pixel.len() * 99 / 100).min(per_pixel.len() - 1)] as f64;
    let n = (a.width() * a.height() * 3) as f64;
    (sum as f64 / n, p99, diff)
}

fn frame(preset: CameraPreset, payload_kg: f64, p: Pose) -> Option<RgbaImage> {
    let mut r = renderer(W, H, 4)?;
    let m = machine(payload_kg);
    let res = solve(&m, &p);
    let mut b = SceneBuilder::new(
        &m,
        settings(preset, ColorBy::RollingResistanceN, [500.0, 4000.0]),
    );
    b.advance(0.0, &res);
    Some(r.render(&b.scene(0.0, &res)).unwrap())
}

fn check(name: &str, img: &RgbaImage) {
    let path = golden_dir().join(format!("{name}.png"));
    if std::env::var("BOOMSIM_BLESS").is_ok_and(|v| v == "1") {
        img.save(&path).unwrap();
        eprintln!("blessed {}", path.display());
        return;
    }
    let reference = image::open(&path)
        .unwrap_or_else(|e| {
            panic!(
                "{}: {e} (run with BOOMSIM_BLESS=1 to create it)",
                path.display()
            )
        })
        .to_rgba8();
    let (mean, p99, diff) = compare(img, &reference);
    let tol = tolerance();
    if mean > tol.mean_abs_max || p99 > tol.p99_abs_max {
        let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("golden");
        std::fs::create_dir_all(&out).unwrap();
        img.save(out.join(format!("{name}-actual.png"))).unwrap();
        diff.save(out.join(format!("{name}-difference.png")))
            .unwrap();
        panic!(
            "{name}: mean {mean:.3} (max {}), p99 {p99} (max {}); see {}/{name}-actual.png and -difference.png",
            tol.mean_abs_max,
            tol.p99_abs_max,
            out.display()
        );
    }
}

#[test]
fn iso_boom_over_the_side() {
    if let Some(img) = frame(CameraPreset::Iso, 100.0, pose(60.0, 10.0, 3.0)) {
        check("iso_boom_over_the_side", &img);
    }
}

#[test]
fn rear_view_rollover() {
    if let Some(img) = frame(CameraPreset::Rear, 2500.0, pose(90.0, 0.0, 3.683)) {
        check("rear_view_rollover", &img);
    }
}

#[test]
fn side_view_boom_raised() {
    if let Some(img) = frame(CameraPreset::Side, 0.0, pose(0.0, 60.0, 1.0)) {
        check("side_view_boom_raised", &img);
    }
}

#[test]
fn a_small_pose_change_fails_the_comparison() {
    let (Some(a), Some(b)) = (
        frame(CameraPreset::Iso, 100.0, pose(60.0, 10.0, 3.0)),
        frame(CameraPreset::Iso, 100.0, pose(63.0, 10.0, 3.0)),
    ) else {
        return;
    };
    let (mean, p99, _) = compare(&a, &b);
    let tol = tolerance();
    assert!(
        mean > tol.mean_abs_max || p99 > tol.p99_abs_max,
        "turning the boom 3 degrees stays within tolerance (mean {mean:.3}, p99 {p99})"
    );
    let (mean0, p990, _) = compare(&a, &a);
    assert_eq!((mean0, p990), (0.0, 0.0));
}
