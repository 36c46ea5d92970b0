//! `plan --side-by-side`'s video: two renders of one route side by side, each half under its
//! running totals (docs/plan.md).

mod render_support;

use boomsim::output::job::JobOptions;
use boomsim::output::side_by_side::{render_side_by_side, running_totals};
use boomsim::render::AdapterChoice;
use boomsim::scenario::load;

fn small(extra: &[&str]) -> boomsim::scenario::Scenario {
    let mut sets = vec![
        "render.width_px=160",
        "render.height_px=90",
        "render.msaa=1",
    ];
    sets.extend_from_slice(extra);
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    load("second-pass", &sets).unwrap()
}

#[test]
fn two_route_renders_become_one_video_twice_as_wide() {
    if !boomsim::output::video::ffmpeg_available() {
        panic!("ffmpeg is needed (scripts/setup installs it)");
    }
    let fixed = small(&[]);
    let planned = small(&["boom.payload_kg=150"]);
    let dir = tempfile::tempdir().unwrap();
    let mut opts = JobOptions::new(dir.path());
    // Frames after the start time, so that the truck moves and the totals grow.
    opts.frames = Some((70, Some(76)));
    opts.adapter = AdapterChoice::Cpu;
    let files = match render_side_by_side(&fixed, &planned, dir.path(), &opts) {
        Ok(f) => f,
        Err(e) if e.to_string().contains("adapter") => {
            render_support::no_adapter(&e.to_string());
            return;
        }
        Err(e) => panic!("{e}"),
    };
    let probe = std::process::Command::new("ffprobe")
        .args(["-v", "error", "-select_streams", "v:0", "-count_frames"])
        .args([
            "-show_entries",
            "stream=width,height,nb_read_frames",
            "-of",
            "csv=p=0",
        ])
        .arg(&files.video)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&probe.stdout);
    assert_eq!(text.trim(), "320,90,6", "{text}");
    assert!(files.fixed_dir.join("frames.json").is_file());
    assert!(files.planned_dir.join("frames.json").is_file());
    assert!(!files.fixed_dir.join("video.mp4").exists());
}

#[test]
fn the_running_work_is_the_resistance_times_the_distance_driven() {
    use boomsim::output::frames_data::FrameRecord;
    let sc = small(&[]);
    let dir = tempfile::tempdir().unwrap();
    let mut opts = JobOptions::new(dir.path());
    opts.frames = Some((70, Some(74)));
    opts.video = false;
    opts.adapter = AdapterChoice::Cpu;
    let rec = match boomsim::output::job::render_scenario_records(&sc, &opts) {
        Ok(r) => r,
        Err(e) if e.to_string().contains("adapter") => {
            render_support::no_adapter(&e.to_string());
            return;
        }
        Err(e) => panic!("{e}"),
    };
    let frames: &[FrameRecord] = &rec.frames;
    let t = running_totals(frames);
    let s = |f: &FrameRecord| f.route.as_ref().unwrap().route_distance_m;
    assert_eq!(t[0].rolling_resistance_work_j, 0.0);
    let mut want = 0.0;
    for k in 1..frames.len() {
        want += frames[k].solve.total_rolling_resistance_n * (s(&frames[k]) - s(&frames[k - 1]));
        assert_eq!(t[k].rolling_resistance_work_j, want);
        assert!(
            t[k].route_distance_m > t[k - 1].route_distance_m,
            "the truck moves"
        );
    }
    assert!(want > 0.0);
}
