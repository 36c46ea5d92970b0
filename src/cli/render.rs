//! `boomsim render SCENARIO`: animates the scenario's keyframes, solves every frame with the
//! physics core and renders PNG frames, `video.mp4`, `frames.csv`/`frames.json` and `run.json`
//! into `out/<scenario name>/` (or `--out`). `--bench` measures instead (see
//! docs/rendering.md).

use std::path::PathBuf;

use anyhow::{bail, Context};
use boomsim::output::job::{self, JobOptions, Progress, RunRecord};
use boomsim::render::AdapterChoice;
use boomsim::scenario::Scenario;

use super::common::ScenarioArgs;

#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Output folder (default: out/<scenario name>/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Frames to render, half-open: `A..B`, `A..` or `..B` (frame i is at t = i / fps).
    #[arg(long, value_name = "A..B")]
    pub frames: Option<String>,
    /// Frame width in pixels (16 to 7680); same as --set render.width_px=W.
    #[arg(long)]
    pub width: Option<u32>,
    /// Frame height in pixels (16 to 4320).
    #[arg(long)]
    pub height: Option<u32>,
    /// Multisampling: 1 or 4.
    #[arg(long)]
    pub msaa: Option<u32>,
    /// Frames per second (1 to 120).
    #[arg(long)]
    pub fps: Option<f64>,
    /// Camera preset: iso, side, rear, top or follow, replacing the scenario's camera path if
    /// it has one (a scenario with a [route] is always seen by the chase camera that follows
    /// the truck; docs/rendering.md).
    #[arg(long)]
    pub camera: Option<String>,
    /// Use the CPU (software) adapter even when a GPU exists (also: BOOMSIM_FORCE_CPU=1).
    #[arg(long)]
    pub cpu: bool,
    /// PNG frames and data only, no video.mp4.
    #[arg(long)]
    pub no_video: bool,
    /// Measure render-and-readback alone and the whole pipeline over the frame range, print
    /// both, and write the outputs to a temporary folder.
    #[arg(long)]
    pub bench: bool,
    /// Refuse an animation of more frames than this (every frame is solved, even outside
    /// --frames); see docs/limits.md.
    #[arg(long, value_name = "N", default_value_t = job::DEFAULT_MAX_FRAMES)]
    pub max_frames: usize,
}

/// `A..B`, `A..`, `..B` (end exclusive).
pub fn parse_frames(s: &str) -> anyhow::Result<(usize, Option<usize>)> {
    let (a, b) = s
        .split_once("..")
        .with_context(|| format!("--frames {s}: expected A..B (e.g. 0..30), A.. or ..B"))?;
    let num = |t: &str, what: &str| -> anyhow::Result<Option<usize>> {
        let t = t.trim();
        if t.is_empty() {
            return Ok(None);
        }
        t.parse::<usize>()
            .map(Some)
            .with_context(|| format!("--frames {s}: {what} `{t}` is not a frame number >= 0"))
    };
    Ok((num(a, "start")?.unwrap_or(0), num(b, "end")?))
}

impl RenderArgs {
    /// The flags as `--set` overrides (after the scenario's own, `--dynamics` and the slope
    /// shorthands included), so the scenario validates them like the file.
    fn overrides(&self) -> Vec<String> {
        let mut set = self.scenario.overrides();
        let mut push = |k: &str, v: Option<String>| {
            if let Some(v) = v {
                set.push(format!("render.{k}={v}"));
            }
        };
        push("width_px", self.width.map(|v| v.to_string()));
        push("height_px", self.height.map(|v| v.to_string()));
        push("msaa", self.msaa.map(|v| v.to_string()));
        push("fps", self.fps.map(|v| v.to_string()));
        // A preset asked for on the command line replaces the file's camera path.
        push(
            "camera.path",
            self.camera.as_ref().map(|_| "[]".to_string()),
        );
        push("camera.preset", self.camera.clone());
        set
    }
}

pub fn run(args: RenderArgs) -> anyhow::Result<()> {
    let sc = crate::cli::common::load_scenario(&args.scenario.scenario, &args.overrides())?;
    let frames = args.frames.as_deref().map(parse_frames).transpose()?;
    if args.bench {
        return bench(&sc, frames, args.cpu, args.max_frames);
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&sc.name));
    let rec = render_scenario(
        &sc,
        frames,
        out,
        AdapterChoice::cpu_if(args.cpu),
        !args.no_video,
        args.max_frames,
    )?;
    report(&rec);
    Ok(())
}

/// Renders `sc` into `out` (shared with `demo`) with the progress bar, refusing
/// an animation of more than `max_frames` frames before any work.
pub fn render_scenario(
    sc: &Scenario,
    frames: Option<(usize, Option<usize>)>,
    out: PathBuf,
    adapter: AdapterChoice,
    video: bool,
    max_frames: usize,
) -> anyhow::Result<RunRecord> {
    let render = &sc.render;
    let count = job::checked_frame_count(job::render_duration_s(sc)?, render.fps(), max_frames)
        .with_context(|| format!("rendering `{}`", sc.name))?;
    eprintln!(
        "boomsim render: {} ({}), {} frames at {} fps, {}x{} MSAA {} -> {}",
        sc.name,
        sc.origin,
        count,
        render.fps(),
        render.width_px(),
        render.height_px(),
        render.msaa(),
        out.display()
    );
    let bar = job::frame_progress_bar();
    let rec = job::render_scenario(
        sc,
        &JobOptions {
            out_dir: out.clone(),
            frames,
            adapter,
            video,
            max_frames,
            progress: Progress::Bar(&bar),
        },
    );
    bar.finish_and_clear();
    rec.with_context(|| format!("rendering `{}` into {}", sc.name, out.display()))
}

fn report(rec: &RunRecord) {
    match &rec.adapter {
        Some(a) => eprintln!("adapter: {a}"),
        None => eprintln!("adapter: none needed (every frame was already complete)"),
    }
    let s = &rec.stage_ms_per_rendered_frame;
    eprintln!(
        "frames {}..{}: {} rendered, {} reused from an earlier run; {:.1} s, {:.1} frames/s",
        rec.frames_first,
        rec.frames_end,
        rec.frames_rendered,
        rec.frames_reused,
        rec.wall_s,
        rec.frames_per_s
    );
    eprintln!(
        "per rendered frame: solve {:.2} ms, scene {:.1} ms, render+readback {:.1} ms, overlay {:.1} ms, waiting for encoders {:.1} ms",
        s.solve_ms, s.scene_ms, s.render_and_readback_ms, s.overlay_ms, s.encoder_wait_ms
    );
    if let Some(v) = &rec.video {
        eprintln!("video: {v}");
    }
}

/// Render-and-readback alone over the range, then the whole pipeline into a temporary folder.
fn bench(
    sc: &Scenario,
    frames: Option<(usize, Option<usize>)>,
    cpu: bool,
    max_frames: usize,
) -> anyhow::Result<()> {
    let spec = &sc.render;
    let count = job::checked_frame_count(job::render_duration_s(sc)?, spec.fps(), max_frames)?;
    let (a, b) = frames.unwrap_or((0, Some(count.min(60))));
    let b = b.unwrap_or(count);
    if a >= b || b > count {
        bail!("--frames {a}..{b}: the animation has frames 0..{count}");
    }
    let alone = job::render_alone(sc, a..b, AdapterChoice::cpu_if(cpu))?;
    let cpu1 = job::process_cpu_s();
    eprintln!("adapter: {}", alone.adapter);
    let (render_s, alone_s, triangles) = (alone.render_s, alone.total_s, alone.triangles);
    let n = (b - a) as f64;
    let tmp = tempfile_dir()?;
    let rec = render_scenario(
        sc,
        Some((a, Some(b))),
        tmp.clone(),
        AdapterChoice::cpu_if(cpu),
        true,
        max_frames,
    )?;
    let cpu2 = job::process_cpu_s();
    let _ = std::fs::remove_dir_all(&tmp);
    let e2e_ms = rec.wall_s * 1e3 / n;
    let render_ms = render_s * 1e3 / n;
    println!(
        "frames {a}..{b} of `{}`, {}x{} MSAA {}, {triangles} triangles",
        sc.name,
        spec.width_px(),
        spec.height_px(),
        spec.msaa()
    );
    println!(
        "render + readback alone:     {render_ms:7.1} ms/frame  ({:.1} frames/s)",
        1e3 / render_ms
    );
    println!(
        "solve + scene + render alone: {:7.1} ms/frame",
        alone_s * 1e3 / n
    );
    println!(
        "end to end (+ overlay, PNG, MP4): {e2e_ms:7.1} ms/frame  ({:.1} frames/s), {:.2}x render+readback",
        1e3 / e2e_ms,
        e2e_ms / render_ms
    );
    if let (Some(c0), Some(c1), Some(c2)) = (alone.cpu_s, cpu1, cpu2) {
        println!(
            "CPU time per frame (all threads): render alone {:.1} ms; end to end {:.1} ms in boomsim + {:.1} ms in ffmpeg",
            c0 * 1e3 / n,
            (c2.process_s - c1.process_s) * 1e3 / n,
            (c2.children_s - c1.children_s) * 1e3 / n
        );
    }
    if let Ok(load) = std::fs::read_to_string("/proc/loadavg") {
        println!(
            "load average at the end: {}",
            load.split_whitespace()
                .take(3)
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    Ok(())
}

fn tempfile_dir() -> anyhow::Result<PathBuf> {
    let dir = std::env::temp_dir().join(format!("boomsim-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    Ok(dir)
}

#[cfg(test)]
mod tests {
    use super::parse_frames;

    #[test]
    fn frame_ranges_parse_and_bad_ones_say_why() {
        assert_eq!(parse_frames("3..10").unwrap(), (3, Some(10)));
        assert_eq!(parse_frames("5..").unwrap(), (5, None));
        assert_eq!(parse_frames("..4").unwrap(), (0, Some(4)));
        let e = parse_frames("x..4").unwrap_err().to_string();
        assert!(e.contains("start `x`"), "{e}");
        assert!(parse_frames("7").is_err());
    }
}
