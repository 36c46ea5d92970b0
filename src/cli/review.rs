//! `boomsim review`: one self-contained HTML page for a safety reviewer: the video, the event
//! list with thumbnails (click to jump), the load and margin figures, the stability-standard
//! check's verdict, and the scenario as resolved. Written to `out/<scenario>/review.html`.
//!
//! The events are the render's own (`events.json`, written by the render job from the same
//! solved frames the video shows), not solved again here.

use std::path::{Path, PathBuf};

use anyhow::Context;
use boomsim::check::{pose_grid_capped, run_case, Case, DEFAULT_MAX_POSES};
use boomsim::output::job::DEFAULT_MAX_FRAMES;
use boomsim::output::png::frame_path;
use boomsim::output::review::{html, CheckRow, EventRow, Review, VideoRef};
use boomsim::render::AdapterChoice;
use boomsim::sweep::grid::{GridSpec, PoseCap};
use serde::Deserialize;

use super::common::ScenarioArgs;

/// Videos up to this size are embedded in the page; larger ones are linked beside it.
const EMBED_VIDEO_MAX_BYTES: u64 = 40 << 20;

#[derive(Debug, clap::Args)]
pub struct ReviewArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Output folder (default out/<scenario>/); frames already rendered there are reused.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Grid step of the stability check's boom angles (deg).
    #[arg(long, default_value_t = 5.0)]
    pub check_step_deg: f64,
    /// Grid step of the stability check's extension (m).
    #[arg(long, default_value_t = 0.25)]
    pub check_ext_step_m: f64,
    /// Use the CPU (software) adapter even where a GPU is present.
    #[arg(long)]
    pub cpu: bool,
    /// Refuse an animation of more frames than this (see docs/limits.md).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_FRAMES)]
    pub max_frames: usize,
    /// Refuse a stability-check grid of more poses than this (see docs/limits.md).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_POSES, value_parser = super::common::parse_count)]
    pub max_check_poses: u64,
}

/// The figures the page shows (stems in `figures/`) and their captions.
const FIGURES: [(&str, &str); 2] = [
    (
        "loads_theta1",
        "Wheel loads against turntable angle (the rest of the pose as in [pose])",
    ),
    (
        "margins",
        "Stability and mobility margins over the animation",
    ),
];

/// The part of the render's `events.json` the page shows.
#[derive(Debug, Deserialize)]
struct EventsFile {
    frames_first: usize,
    frames_end: usize,
    events: Vec<EventIn>,
}

#[derive(Debug, Deserialize)]
struct EventIn {
    frame: usize,
    time_s: f64,
    kind: String,
    hazard: bool,
    message: String,
}

/// The events of a whole-animation render in `out`, with a thumbnail of each event's frame.
fn read_events(out: &Path, frame_count: usize) -> anyhow::Result<Vec<EventRow>> {
    let path = out.join("events.json");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("reading {} (written by the render)", path.display()))?;
    let file: EventsFile = serde_json::from_str(&text)
        .with_context(|| format!("{} is not an events file", path.display()))?;
    if file.frames_first != 0 || file.frames_end != frame_count {
        anyhow::bail!(
            "{} covers frames {}..{}, not the whole animation (0..{frame_count})",
            path.display(),
            file.frames_first,
            file.frames_end
        );
    }
    Ok(file
        .events
        .into_iter()
        .map(|e| EventRow {
            time_s: e.time_s,
            frame: e.frame,
            kind: e.kind.replace('_', " "),
            hazard: e.hazard,
            message: e.message,
            thumbnail_png: thumbnail(&frame_path(&out.join("frames"), e.frame)),
        })
        .collect())
}

fn thumbnail(png: &Path) -> Option<Vec<u8>> {
    let img = image::open(png).ok()?;
    let t = img.thumbnail(320, 320);
    let mut out = std::io::Cursor::new(Vec::new());
    t.write_to(&mut out, image::ImageFormat::Png).ok()?;
    Some(out.into_inner())
}

pub fn run(args: ReviewArgs) -> anyhow::Result<()> {
    if !(args.check_step_deg > 0.0 && args.check_step_deg <= 90.0) {
        anyhow::bail!(
            "--check-step-deg must be in (0, 90] (got {})",
            args.check_step_deg
        );
    }
    if !(args.check_ext_step_m > 0.0 && args.check_ext_step_m <= 10.0) {
        anyhow::bail!(
            "--check-ext-step-m must be in (0, 10] (got {})",
            args.check_ext_step_m
        );
    }
    let sc = args.scenario.load()?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&sc.name));
    // Every bound and every output path before the first frame: a grid too large or a path
    // in the way fails now, not after the render.
    let grid_spec = GridSpec {
        step_deg: args.check_step_deg,
        ext_step_m: args.check_ext_step_m,
    };
    let rated = sc.machine.boom.rated_platform_load_kg;
    let grid = if rated > 0.0 {
        let cap = PoseCap {
            max_poses: args.max_check_poses,
            flag: "--max-check-poses",
            step_flags: "--check-step-deg, --check-ext-step-m",
        };
        Some(
            pose_grid_capped(&sc.machine, grid_spec, cap)
                .context("the stability check of the review")?,
        )
    } else {
        None
    };
    boomsim::output::job::checked_frame_count(
        sc.animation.duration_s(),
        sc.render.fps(),
        args.max_frames,
    )
    .with_context(|| format!("rendering `{}`", sc.name))?;
    let fig_dir = out.join("figures");
    let mut outputs = vec![out.join("review.html")];
    for (stem, _) in FIGURES {
        outputs.extend(["png", "svg", "csv"].map(|ext| fig_dir.join(format!("{stem}.{ext}"))));
    }
    boomsim::output::preflight(&outputs)?;
    boomsim::output::remove_stale_partials(&out)?;
    let adapter = if args.cpu {
        AdapterChoice::Cpu
    } else {
        AdapterChoice::Auto
    };
    eprintln!("review 1/4: rendering the animation into {}", out.display());
    let run =
        super::render::render_scenario(&sc, None, out.clone(), adapter, true, args.max_frames)?;

    eprintln!("review 2/4: events (from the render's events.json)");
    let events = read_events(&out, run.frame_count)?;

    eprintln!("review 3/4: figures");
    super::figure::loads_figure(
        &args.scenario.scenario,
        &args.scenario.overrides(),
        &fig_dir,
    )?;
    super::figure::margins_figure_from_frames(&out.join("frames.csv"), &fig_dir)?;
    let mut figures = Vec::new();
    for (stem, caption) in FIGURES {
        let p = fig_dir.join(format!("{stem}.png"));
        let bytes = std::fs::read(&p).with_context(|| format!("reading {}", p.display()))?;
        figures.push((caption.to_string(), bytes));
    }

    eprintln!("review 4/4: stability-standard check");
    let (check, check_note) = if let Some(grid) = &grid {
        let rows = Case::standard()
            .iter()
            .map(|c| {
                let r = run_case(&sc.machine, c, grid, 24);
                let p = boomsim::report::PoseRecord::from(&r.worst_pose);
                CheckRow {
                    name: format!("{} ({:.0} kg)", c.name, c.load_factor * rated),
                    passed: r.passed,
                    worst: format!(
                        "theta1 {:.1}, theta3 {:.1}, theta4 {:.1} deg, ext {:.2} m: margin {:.3} m to the {} edge{}",
                        p.theta1_deg,
                        p.theta3_deg,
                        p.theta4_deg,
                        p.ext_m,
                        r.worst_margin_m,
                        r.worst_edge,
                        r.worst_downhill_deg
                            .map(|d| format!(", downhill towards {d:.0} deg"))
                            .unwrap_or_default()
                    ),
                }
            })
            .collect();
        (
            rows,
            format!(
                "Rated platform load {rated:.0} kg; grid {} deg / {} m; firm ground (support polygon only). A screening of the ANSI/SAIA A92.2 stability criterion, not a certification.",
                args.check_step_deg, args.check_ext_step_m
            ),
        )
    } else {
        (
            Vec::new(),
            "boom.rated_platform_load_kg is 0: no check.".into(),
        )
    };

    let video_path = out.join("video.mp4");
    let video = match std::fs::metadata(&video_path) {
        Ok(m) if m.len() <= EMBED_VIDEO_MAX_BYTES => VideoRef::Embedded(
            std::fs::read(&video_path)
                .with_context(|| format!("reading {}", video_path.display()))?,
        ),
        Ok(_) => VideoRef::Beside("video.mp4".into()),
        Err(_) => VideoRef::None,
    };
    let facts = vec![
        (
            "scenario".to_string(),
            format!("{} ({})", sc.name, sc.origin),
        ),
        (
            "adapter".to_string(),
            run.adapter
                .as_ref()
                .map(|a| a.to_string())
                .unwrap_or_else(|| "frames reused".into()),
        ),
        (
            "frames".to_string(),
            format!(
                "{} at {} fps, {}x{}",
                run.frame_count, run.fps, run.width_px, run.height_px
            ),
        ),
        ("boomsim".to_string(), env!("CARGO_PKG_VERSION").to_string()),
    ];
    let review = Review {
        title: format!("boomsim review: {}", sc.name),
        subtitle: sc.spec.description.clone(),
        video,
        events,
        figures,
        check,
        check_note,
        scenario_toml: sc.resolved_toml(),
        facts,
    };
    let page = out.join("review.html");
    boomsim::output::write_atomic(&page, html(&review).as_bytes())?;
    println!("wrote {}", page.display());
    Ok(())
}
