//! `boomsim uncertainty`: Monte-Carlo over the soil's scatter, sharded or not, and
//! `uncertainty merge` (docs/uncertainty.md, docs/cluster.md).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::Context;
use boomsim::output::uncertainty::{merge_files, run_study};
use boomsim::uncertainty::files::RunOptions;
use boomsim::uncertainty::report::Summary;
use boomsim::uncertainty::Over;

use super::common::ScenarioArgs;

#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct UncertaintyArgs {
    #[command(subcommand)]
    pub command: Option<UncertaintyCommand>,
    #[command(flatten)]
    pub scenario: Option<ScenarioArgs>,
    /// Soil samples (default: `soil.uncertainty.samples`, else 1000).
    #[arg(long, value_parser = super::common::parse_count)]
    pub samples: Option<u64>,
    /// Seed of the counter-based generator (default: `soil.uncertainty.seed`, else 0).
    #[arg(long)]
    pub seed: Option<u64>,
    /// The poses: `fig4` (theta1 over its limits by 1 deg, the rest at [pose]), `pose-grid`
    /// (the sweep's whole grid, every joint by --step-deg and ext by --ext-step-m; heat maps
    /// over theta1 x theta3, each cell the worst over the other variables) or `route` (the
    /// scenario's [route], one point per drive stage of --stage-m).
    #[arg(long, value_enum, default_value_t = Over::Fig4)]
    pub over: Over,
    /// Angle step of `--over pose-grid` (deg), in (0, 90] (coarse by default: every pose is
    /// evaluated on every sample; the sweep's 1 deg grid is 1e8 poses).
    #[arg(long, default_value_t = boomsim::uncertainty::study::DEFAULT_STEP_DEG)]
    pub step_deg: f64,
    /// Extension step of `--over pose-grid` (m), in (0, 10].
    #[arg(long, default_value_t = boomsim::uncertainty::study::DEFAULT_EXT_STEP_M)]
    pub ext_step_m: f64,
    /// Most points per sample, counted before any work: the poses of `--over pose-grid` (from
    /// the grid), the stages of `--over route` (from the route's length and --stage-m).
    #[arg(long, default_value_t = boomsim::uncertainty::study::DEFAULT_MAX_POSES, value_name = "N", value_parser = super::common::parse_count)]
    pub max_poses: u64,
    /// Most pose-samples (points x samples of this run, a shard's share when sharded), counted
    /// before any work [default: 1e10 for fig4 and pose-grid, about 0.3 s per 1e6 per core;
    /// 1e8 for route and with model.sinkage_in_statics, where each is a full solve].
    #[arg(long, value_name = "N", value_parser = super::common::parse_count)]
    pub max_pose_samples: Option<u64>,
    /// Stage length of `--over route` (m): the drive's step, at least 1e-4.
    #[arg(long, default_value_t = 1.0)]
    pub stage_m: f64,
    /// Run only shard i of N of the samples (`0/4`); `env` or `env/N` read the index (and
    /// count) from a Slurm array or a Kubernetes Indexed Job (docs/cluster.md). Merge the shard
    /// files with `boomsim uncertainty merge`.
    #[arg(long, value_name = "i/N|env|env/N")]
    pub shard: Option<String>,
    /// 95% half-width for the sample-count estimate of the convergence report.
    #[arg(long, default_value_t = 0.01)]
    pub half_width: f64,
    /// Output folder (default `out/<scenario>/uncertainty-<over>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary (without the per-pose list) as JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, clap::Subcommand)]
pub enum UncertaintyCommand {
    /// Merge the shard files of one study into the whole result.
    Merge(MergeArgs),
}

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Shard files (`shard-i-of-N.json`), in any order.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Output folder (default: the first file's folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// 95% half-width for the sample-count estimate.
    #[arg(long, default_value_t = 0.01)]
    pub half_width: f64,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

fn check_half_width(w: f64) -> anyhow::Result<()> {
    if !(w > 0.0 && w < 0.5) {
        anyhow::bail!("--half-width {w} must be in (0, 0.5)");
    }
    Ok(())
}

pub fn run(args: UncertaintyArgs) -> anyhow::Result<()> {
    if let Some(UncertaintyCommand::Merge(m)) = args.command {
        check_half_width(m.half_width)?;
        let s = merge_files(&m.files, m.out.as_deref(), m.half_width)?;
        return print_summary(&s, m.json);
    }
    check_half_width(args.half_width)?;
    let sa = args
        .scenario
        .as_ref()
        .context("give a scenario (file or preset name), or `merge FILES...`")?;
    let sc = sa.load()?;
    let shard = match &args.shard {
        Some(s) => boomsim::shard_env::resolve(s, &boomsim::shard_env::process_env)?,
        None => (0, 1),
    };
    let dir = args.out.clone().unwrap_or_else(|| {
        Path::new("out")
            .join(&sc.name)
            .join(format!("uncertainty-{}", args.over.name()))
    });
    let opts = RunOptions {
        over: args.over,
        samples: args.samples,
        seed: args.seed,
        step_deg: args.step_deg,
        ext_step_m: args.ext_step_m,
        max_poses: args.max_poses,
        stage_m: args.stage_m,
        max_pose_samples: args.max_pose_samples,
        shard,
        half_width: args.half_width,
    };
    let bar = indicatif::ProgressBar::new(0);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "soil samples [{bar:40}] {pos}/{len} ({per_sec}, {eta} left)",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    if !std::io::stderr().is_terminal() {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let t = std::time::Instant::now();
    let progress = |done: u64, total: u64| {
        bar.set_length(total);
        bar.set_position(done);
    };
    let summary = run_study(&sc, &opts, &dir, &progress)?;
    bar.finish_and_clear();
    match summary {
        None => {
            let f = boomsim::uncertainty::files::shard_file(shard.0, shard.1);
            println!(
                "wrote {} ({:.2} s); merge all {} with `boomsim uncertainty merge`",
                dir.join(f).display(),
                t.elapsed().as_secs_f64(),
                shard.1
            );
            Ok(())
        }
        Some(s) => {
            if !args.json {
                println!("{} ({:.2} s)", dir.display(), t.elapsed().as_secs_f64());
            }
            print_summary(&s, args.json)
        }
    }
}

fn print_summary(s: &Summary, json: bool) -> anyhow::Result<()> {
    if json {
        let mut v = serde_json::to_value(s)?;
        if let Some(o) = v.as_object_mut() {
            o.remove("poses");
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!(
        "{}: {} soil samples (seed {}) over {} poses ({}); {} pose-samples refused by the model",
        s.scenario, s.samples, s.seed, s.poses_total, s.over, s.failed_total
    );
    for w in &s.worst {
        println!(
            "  worst P({}) = {:.4} [{:.4}, {:.4}] at point {}: theta1 {:.1}, theta2 {:.1}, theta3 {:.1}, theta4 {:.1} deg, ext {:.2} m",
            w.event,
            w.probability.probability,
            w.probability.wilson_lo,
            w.probability.wilson_hi,
            w.pose_index,
            w.pose.theta1_deg,
            w.pose.theta2_deg,
            w.pose.theta3_deg,
            w.pose.theta4_deg,
            w.pose.ext_m
        );
    }
    if !s.rollover_soil_dependent {
        println!("  (rollover does not depend on the soil without model.sinkage_in_statics)");
    }
    println!(
        "  samples for a 95% half-width of {}: {} at these estimates, {} in the worst case",
        s.samples_needed.half_width_requested,
        s.samples_needed.at_estimates,
        s.samples_needed.worst_case
    );
    Ok(())
}
