//! `boomsim demo`: the README's "run the main job". Renders the `paper-fig4` preset's
//! turntable sweep (-15 to 370 degrees), shortened to a few seconds, to `out/demo/`: PNG
//! frames, `video.mp4`, per-frame data and `run.json`. Sized to finish in well under two
//! minutes on a 2-core machine without a GPU (see docs/rendering.md for the numbers).

use std::path::PathBuf;

use super::render::render_scenario;
use boomsim::render::AdapterChoice;

#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
    /// Use the CPU (software) adapter even when a GPU exists.
    #[arg(long)]
    pub cpu: bool,
    /// PNG frames and data only, no video.mp4 (for machines without ffmpeg).
    #[arg(long)]
    pub no_video: bool,
    /// Extra overrides on top of the demo's, e.g. `--set render.camera.preset=side`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Refuse an animation of more frames than this (see docs/limits.md).
    #[arg(long, value_name = "N", default_value_t = boomsim::output::job::DEFAULT_MAX_FRAMES)]
    pub max_frames: usize,
}

/// The demo's changes to the preset: the sweep in 6 s at 24 fps (145 frames), 1280x720,
/// MSAA 4, with two captions.
pub const DEMO_OVERRIDES: &[&str] = &[
    "name=demo",
    "animation.keyframes[1].time_s=6.0",
    "render.fps=24",
    "render.width_px=1280",
    "render.height_px=720",
    "render.msaa=4",
    // Two training captions on the demo's 6 s clock (lower-thirds, docs/rendering.md).
    "captions=[{ start_s = 0.2, end_s = 2.9, text = \"The turntable swings the boom round: its weight moves over each wheel in turn\", position = \"lower_left\" }, { start_s = 3.1, end_s = 5.9, text = \"Soil and tires coloured by rolling resistance: more load, deeper rut, more resistance\", position = \"lower_left\" }]",
];

pub fn run(args: DemoArgs) -> anyhow::Result<()> {
    let mut set: Vec<String> = DEMO_OVERRIDES.iter().map(|s| s.to_string()).collect();
    set.extend(args.set.iter().cloned());
    let sc = crate::cli::common::load_scenario("paper-fig4", &set)?;
    let adapter = AdapterChoice::cpu_if(args.cpu);
    let rec = render_scenario(
        &sc,
        None,
        args.out.clone(),
        adapter,
        !args.no_video,
        args.max_frames,
    )?;
    if let Some(a) = &rec.adapter {
        eprintln!("adapter: {a}");
    }
    eprintln!(
        "demo: {} frames in {:.1} s ({:.1} frames/s) -> {}",
        rec.frames_end - rec.frames_first,
        rec.wall_s,
        rec.frames_per_s,
        args.out.display()
    );
    Ok(())
}
