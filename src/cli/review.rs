//! `boomsim review`: one self-contained HTML page for a safety reviewer: the video, the event
//! list with thumbnails (click to jump), the load and margin figures, the stability-standard
//! check's verdict, and the scenario as resolved. Written to `out/<scenario>/review.html`.
//!
//! The work is [`boomsim::output::review::review_scenario`]: the page is built from the
//! render's own records in memory (the same solved frames the video shows), not solved again
//! and not read back from the files the render wrote.
//!
//! The exit status does not follow the check's verdict: a page of a failing truck is a review
//! done (status 0); `boomsim check` is the command that exits 3 on FAIL.

use std::path::PathBuf;

use boomsim::check::DEFAULT_MAX_POSES;
use boomsim::output::job::{self, DEFAULT_MAX_FRAMES};
use boomsim::output::review::{review_scenario, ReviewOptions};
use boomsim::render::AdapterChoice;
use boomsim::sweep::grid::GridSpec;

use super::common::ScenarioArgs;

/// The exit statuses, as `review --help` lists them: a page of a truck that fails the
/// stability check is still a review done (the page shows the verdict; `check` gates on it).
pub const EXIT_STATUS_HELP: &str = "Exit status:\n  \
    0  the page was written, whatever the stability check's verdict (the page shows PASS or \
    FAIL; gate on `boomsim check`, which exits 3 on FAIL)\n  \
    1  an error (bad scenario or flag, refused work, an output that cannot be written)\n  \
    2  a usage error (unknown flag, missing argument)";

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

pub fn run(args: ReviewArgs) -> anyhow::Result<()> {
    let sc = args.scenario.load()?;
    let bar = job::frame_progress_bar();
    let on_step = |step: usize, what: &str| {
        if step > 1 {
            // The render (step 1) is done: its bar goes.
            bar.finish_and_clear();
        }
        eprintln!("review {step}/4: {what}");
    };
    let outcome = review_scenario(
        &sc,
        &ReviewOptions {
            out_dir: args
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from("out").join(&sc.name)),
            check_grid: GridSpec {
                step_deg: args.check_step_deg,
                ext_step_m: args.check_ext_step_m,
            },
            max_check_poses: args.max_check_poses,
            adapter: AdapterChoice::cpu_if(args.cpu),
            max_frames: args.max_frames,
            render_progress: job::Progress::Bar(&bar),
            on_step: &on_step,
        },
    );
    bar.finish_and_clear();
    let outcome = outcome?;
    for f in &outcome.figures {
        for p in [&f.png, &f.svg, &f.csv] {
            println!("wrote {}", p.display());
        }
    }
    println!("wrote {}", outcome.page.display());
    Ok(())
}
