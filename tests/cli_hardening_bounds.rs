//! Issue 11 (items 3 to 6), as a user meets them: every command bounds its work from its
//! inputs before starting and says which limit was hit and how to change it; an output path
//! in the way fails before the work; temporary files of killed runs are removed by the next.
//! The commands here fail in their first milliseconds (no frame is rendered), except the one
//! stale-file render, which draws one 64x48 frame.

use std::path::Path;
use std::time::{Duration, Instant};

mod cli_support;

/// Runs boomsim on the CPU adapter; (success, stderr, how long it took).
fn run(args: &[&str]) -> (bool, String, Duration) {
    let t = Instant::now();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_boomsim"))
        .args(args)
        .env("BOOMSIM_FORCE_CPU", "1")
        .output()
        .expect("runs");
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        t.elapsed(),
    )
}

/// Fails with a message holding every one of `needles`, quickly, without a panic.
fn refused(args: &[&str], needles: &[&str]) -> String {
    let (ok, err, took) = run(args);
    assert!(!ok, "{args:?} succeeded");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: no `{n}` in: {err}");
    }
    assert!(took < Duration::from_secs(20), "{args:?} took {took:?}");
    err
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = match std::fs::read_dir(dir) {
        Ok(rd) => rd
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect(),
        Err(_) => Vec::new(),
    };
    v.sort();
    v
}

/// The pid of a process that has ended.
fn dead_pid() -> u32 {
    let mut c = std::process::Command::new("true").spawn().unwrap();
    let pid = c.id();
    c.wait().unwrap();
    pid
}

/// The latest keyframe time the scenario ranges accept (1e5 s): still far too many frames.
const FAR_KEYFRAME: &str = "animation.keyframes[1].time_s=1e5";

#[test]
fn a_far_keyframe_is_refused_by_render_demo_and_review_instead_of_running_without_end() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let o = out.to_str().unwrap();
    // 1e5 s at 30 fps: 3 000 001 frames, above the default limit.
    let limit = [
        "3000001 frames",
        "above the limit of 1000000",
        "--max-frames",
    ];
    refused(
        &[
            "render",
            "paper-fig4",
            "--set",
            FAR_KEYFRAME,
            "--frames",
            "0..2",
            "--no-video",
            "--out",
            o,
        ],
        &limit,
    );
    refused(
        &["demo", "--set", FAR_KEYFRAME, "--no-video", "--out", o],
        &["frames, above the limit of 1000000", "--max-frames"],
    );
    refused(
        &["review", "paper-fig4", "--set", FAR_KEYFRAME, "--out", o],
        &limit,
    );
    // 1e300 s: refused by the scenario's range for keyframe times before any frame is counted
    // (the frame-count arithmetic itself never wraps: `job`'s unit tests count 1e300 s).
    let err = refused(
        &[
            "render",
            "paper-fig4",
            "--set",
            "animation.keyframes[1].time_s=1e300",
            "--frames",
            "0..2",
            "--out",
            o,
        ],
        &["animation.keyframes[1].time_s", "1e300"],
    );
    assert!(!err.contains(" 0 frames"), "{err}");
    assert!(files_in(&out.join("frames")).is_empty());
}

#[test]
fn review_refuses_a_check_grid_over_its_limit_before_rendering() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().to_str().unwrap();
    refused(
        &[
            "review",
            "paper-fig4",
            "--check-step-deg",
            "1e-3",
            "--out",
            o,
        ],
        &[
            "poses, above the limit of 20000000",
            "--max-check-poses",
            "--check-step-deg",
        ],
    );
    assert!(files_in(&dir.path().join("frames")).is_empty());
}

#[test]
fn output_paths_that_are_directories_fail_before_any_work() {
    for blocker in [
        "frames.csv",
        "frames.json",
        "video.mp4",
        "run.json",
        "frames/frame_00001.png",
    ] {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(dir.path().join(blocker)).unwrap();
        refused(
            &[
                "render",
                "paper-fig4",
                "--frames",
                "0..3",
                "--width",
                "64",
                "--height",
                "48",
                "--out",
                dir.path().to_str().unwrap(),
            ],
            &[blocker, "is a directory"],
        );
        let frames: Vec<String> = files_in(&dir.path().join("frames"))
            .into_iter()
            .filter(|n| n.ends_with(".png") && !blocker.ends_with(n.as_str()))
            .collect();
        assert!(frames.is_empty(), "{blocker}: {frames:?} written");
    }
    // review: its page and its figures are checked before the render.
    for blocker in ["review.html", "figures/margins.png"] {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(dir.path().join(blocker)).unwrap();
        refused(
            &[
                "review",
                "paper-fig4",
                "--out",
                dir.path().to_str().unwrap(),
            ],
            &[blocker, "is a directory"],
        );
        assert!(!dir.path().join("frames.csv").exists());
    }
    // sweep: before the sweep, not after it.
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("summary.json")).unwrap();
    refused(
        &["sweep", "paper-fig4", "--out", dir.path().to_str().unwrap()],
        &["summary.json", "is a directory"],
    );
    assert_eq!(files_in(dir.path()), ["summary.json"]);
    // A file where the output folder should be.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("plain");
    std::fs::write(&file, b"x").unwrap();
    refused(
        &[
            "check",
            "paper-fig4",
            "--no-render",
            "--out",
            file.to_str().unwrap(),
        ],
        &["check.json", "cannot be created"],
    );
}

#[test]
fn a_render_removes_the_temporary_files_that_killed_runs_left() {
    if !cli_support::has_cpu_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path();
    let dead = dead_pid();
    let mine = std::process::id();
    std::fs::create_dir_all(out.join("frames")).unwrap();
    let stale = [
        format!(".frames.csv.{dead}.partial"),
        format!(".frames.json.{dead}.partial"),
        format!(".video.mp4.{dead}.partial"),
        format!("frames/.frame_00007.png.{dead}.partial"),
    ];
    // A live process's temporary file (this test's) and a file of someone else's stay.
    let keep = [
        format!(".frames.csv.{mine}.partial"),
        "notes.txt".to_string(),
    ];
    for n in stale.iter().chain(&keep) {
        std::fs::write(out.join(n), b"x").unwrap();
    }
    let (ok, err, _) = run(&[
        "render",
        "paper-fig4",
        "--frames",
        "0..1",
        "--width",
        "64",
        "--height",
        "48",
        "--msaa",
        "1",
        "--no-video",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    for n in &stale {
        assert!(!out.join(n).exists(), "{n} left");
    }
    for n in &keep {
        assert!(out.join(n).exists(), "{n} removed");
    }
    assert_eq!(files_in(&out.join("frames")), ["frame_00000.png"]);
}
