//! The render job end to end on the CPU adapter: frame files, video (frame count, size and
//! duration by ffprobe when present and by reading the MP4 boxes always), per-frame data, and
//! resuming an interrupted render.

mod render_support;

use std::path::Path;

use boomsim::output::job::{self, RenderJob};
use boomsim::physics::Pose;
use boomsim::render::AdapterChoice;
use boomsim::scenario::RenderSettings;
use render_support::*;

const FPS: f64 = 8.0;
const DURATION_S: f64 = 1.375; // 12 frames at 8 fps

/// Validated render settings (paper-fig4's `[render]` is the defaults, iso camera) with
/// `sets` applied, as the loader makes them.
fn render_settings(sets: &[&str]) -> RenderSettings {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    boomsim::scenario::load("paper-fig4", &sets)
        .expect("settings are valid")
        .render
}

fn sweep(t: f64) -> Pose {
    pose(-15.0 + 60.0 * t, 5.0, 2.0)
}

fn run_job(
    machine: &boomsim::physics::Machine,
    dir: &Path,
    frames: Option<(usize, Option<usize>)>,
    video: bool,
) -> job::RunRecord {
    let spec = render_settings(&[
        "render.width_px=96",
        "render.height_px=54",
        "render.msaa=1",
        &format!("render.fps={FPS}"),
    ]);
    assert_eq!(spec.fps(), FPS);
    let job = RenderJob {
        name: "test".into(),
        origin: "test".into(),
        resolved_toml: "name = \"test\"\n".into(),
        machine,
        render: spec,
        margin_threshold_m: 0.15,
        duration_s: DURATION_S,
        creep_speed_m_per_s: 0.5,
        state_at: &|t| boomsim::physics::dynamics::profile::PoseState::at_rest(sweep(t)),
        frames,
        out_dir: dir.to_path_buf(),
        adapter: AdapterChoice::Cpu,
        video,
    };
    job::run(&job).expect("render job")
}

/// Number of cells of a CSV line, honouring quotes.
fn csv_cells(line: &str) -> usize {
    let mut quoted = false;
    1 + line
        .chars()
        .filter(|&c| {
            if c == '"' {
                quoted = !quoted;
            }
            c == ',' && !quoted
        })
        .count()
}

fn have_adapter() -> bool {
    renderer(16, 16, 1).is_some()
}

/// Minimal MP4 reader: (track width, height, sample count, duration in seconds).
fn mp4_facts(bytes: &[u8]) -> (u32, u32, u32, f64) {
    fn boxes(b: &[u8]) -> Vec<(&[u8], &[u8])> {
        let mut out = Vec::new();
        let mut i = 0;
        while i + 8 <= b.len() {
            let size = u32::from_be_bytes(b[i..i + 4].try_into().unwrap()) as usize;
            let kind = &b[i + 4..i + 8];
            if size < 8 || i + size > b.len() {
                break;
            }
            out.push((kind, &b[i + 8..i + size]));
            i += size;
        }
        out
    }
    fn find<'a>(b: &'a [u8], path: &[&[u8]]) -> Option<&'a [u8]> {
        let mut cur = b;
        for p in path {
            cur = boxes(cur).into_iter().find(|(k, _)| k == p)?.1;
        }
        Some(cur)
    }
    let be32 = |b: &[u8], at: usize| u32::from_be_bytes(b[at..at + 4].try_into().unwrap());
    let mvhd = find(bytes, &[b"moov", b"mvhd"]).expect("mvhd");
    let (timescale, duration) = if mvhd[0] == 1 {
        (
            be32(mvhd, 20) as f64,
            u64::from_be_bytes(mvhd[24..32].try_into().unwrap()) as f64,
        )
    } else {
        (be32(mvhd, 12) as f64, be32(mvhd, 16) as f64)
    };
    let tkhd = find(bytes, &[b"moov", b"trak", b"tkhd"]).expect("tkhd");
    let n = tkhd.len();
    let (w, h) = (be32(tkhd, n - 8) >> 16, be32(tkhd, n - 4) >> 16);
    let stsz = find(
        bytes,
        &[b"moov", b"trak", b"mdia", b"minf", b"stbl", b"stsz"],
    )
    .expect("stsz");
    (w, h, be32(stsz, 8), duration / timescale)
}

#[test]
fn video_has_every_frame_at_the_frame_size_and_duration() {
    if !have_adapter() {
        return;
    }
    if !boomsim::output::video::ffmpeg_available() {
        eprintln!("SKIPPED: ffmpeg is not installed (Debian package `ffmpeg`)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let m = machine(100.0);
    let rec = run_job(&m, dir.path(), None, true);
    assert_eq!(rec.frame_count, 12);
    assert_eq!(rec.frames_rendered, 12);
    let video = std::fs::read(dir.path().join("video.mp4")).unwrap();
    let (w, h, n, dur) = mp4_facts(&video);
    assert_eq!((w, h, n), (96, 54, 12));
    assert!((dur - 12.0 / FPS).abs() < 0.05, "duration {dur}");
    // moov before mdat: +faststart, so browsers can start playing at once.
    let moov = video.windows(4).position(|w| w == b"moov").unwrap();
    let mdat = video.windows(4).position(|w| w == b"mdat").unwrap();
    assert!(moov < mdat, "moov after mdat: not faststart");
    if let Ok(out) = std::process::Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args([
            "-show_entries",
            "stream=width,height,nb_read_frames,pix_fmt,codec_name",
        ])
        .args(["-of", "default=noprint_wrappers=1"])
        .arg(dir.path().join("video.mp4"))
        .output()
    {
        let s = String::from_utf8_lossy(&out.stdout);
        for want in [
            "codec_name=h264",
            "width=96",
            "height=54",
            "pix_fmt=yuv420p",
            "nb_read_frames=12",
        ] {
            assert!(s.contains(want), "ffprobe lacks {want}: {s}");
        }
    }
    for i in 0..12 {
        assert!(dir.path().join(format!("frames/frame_{i:05}.png")).exists());
    }
    let csv = std::fs::read_to_string(dir.path().join("frames.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 13);
    let cols = csv_cells(lines[0]);
    assert!(
        lines[1..].iter().all(|l| csv_cells(l) == cols),
        "ragged CSV"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("frames.json")).unwrap())
            .unwrap();
    let frames = json.as_array().unwrap();
    assert_eq!(frames.len(), 12);
    assert_eq!(frames[11]["wheels"].as_array().unwrap().len(), 4);
    let theta1 = frames[4]["pose"]["theta1_deg"].as_f64().unwrap();
    assert!((theta1 - sweep(4.0 / FPS).theta1_rad.to_degrees()).abs() < 1e-9);
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("run.json")).unwrap())
            .unwrap();
    assert!(run["adapter"]["name"]
        .as_str()
        .is_some_and(|s| !s.is_empty()));
    assert_eq!(run["scenario_resolved_toml"], "name = \"test\"\n");
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".partial"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left behind");
}

#[test]
fn an_interrupted_render_resumes_and_gives_the_same_frames() {
    if !have_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let m = machine(100.0);
    run_job(&m, dir.path(), None, false);
    let frame = |i: usize| dir.path().join(format!("frames/frame_{i:05}.png"));
    let before: Vec<Vec<u8>> = (0..12).map(|i| std::fs::read(frame(i)).unwrap()).collect();
    // An interruption: two frames never written, one left half-written under its temp name,
    // one truncated in place (as if written by something that does not rename).
    std::fs::remove_file(frame(3)).unwrap();
    std::fs::remove_file(frame(7)).unwrap();
    std::fs::write(
        dir.path().join("frames/.frame_00007.png.99.partial"),
        &before[7][..100],
    )
    .unwrap();
    std::fs::write(frame(9), &before[9][..before[9].len() / 3]).unwrap();
    let rec = run_job(&m, dir.path(), None, false);
    assert_eq!((rec.frames_rendered, rec.frames_reused), (3, 9));
    for i in [3, 7, 9] {
        assert!(
            std::fs::read(frame(i)).unwrap() == before[i],
            "frame {i} differs after resume (the creep rut history must be replayed)"
        );
    }
}

#[test]
fn a_frame_range_renders_only_those_frames() {
    if !have_adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let m = machine(100.0);
    let rec = run_job(&m, dir.path(), Some((4, Some(6))), false);
    assert_eq!(
        (rec.frames_first, rec.frames_end, rec.frames_rendered),
        (4, 6, 2)
    );
    let names: Vec<String> = std::fs::read_dir(dir.path().join("frames"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn a_bad_frame_range_is_refused_with_the_allowed_range() {
    let dir = tempfile::tempdir().unwrap();
    let m = machine(100.0);
    let job = RenderJob {
        name: "t".into(),
        origin: "t".into(),
        resolved_toml: String::new(),
        machine: &m,
        render: render_settings(&[&format!("render.fps={FPS}")]),
        margin_threshold_m: 0.15,
        duration_s: DURATION_S,
        creep_speed_m_per_s: 0.0,
        state_at: &|t| boomsim::physics::dynamics::profile::PoseState::at_rest(sweep(t)),
        frames: Some((5, Some(40))),
        out_dir: dir.path().to_path_buf(),
        adapter: AdapterChoice::Cpu,
        video: false,
    };
    let e = job::run(&job).unwrap_err().to_string();
    assert!(e.contains("0..12"), "{e}");
}
