//! `boomsim sweep`: the whole pose space of a scenario, sharded or not, and `sweep merge`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::Context;
use boomsim::output::figure::sweep::{merge_shards, run_sweep};
use boomsim::sweep::grid::{GridSpec, Shard};
use boomsim::sweep::report::Summary;
use boomsim::sweep::run::SweepOptions;

use super::common::ScenarioArgs;

#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    #[command(flatten)]
    pub scenario: Option<ScenarioArgs>,
    #[command(flatten)]
    pub grid: GridArgs,
    /// Sweep only shard i of N (`0/4`); `env` or `env/N` read the index (and count) from a
    /// Slurm array or a Kubernetes Indexed Job (docs/cluster.md); merge the shard files with
    /// `boomsim sweep merge`.
    #[arg(long, value_name = "i/N|env|env/N")]
    pub shard: Option<String>,
    /// Output folder (default `out/<scenario>/sweep`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// Benchmark instead of writing results: poses/s, peak memory at two grid sizes, the
    /// speed-up over per-pose `solve_pose`, the tire tables' error on dense random loads.
    #[arg(long)]
    pub bench: bool,
    /// Instruction set of the sweep kernel: `portable`, `avx2` or `avx512` (default: the best
    /// this CPU has; `BOOMSIM_NO_AVX512=1` stops at AVX2). Every set gives bit-identical results.
    #[arg(long, value_name = "ISA")]
    pub isa: Option<boomsim::sweep::simd::Isa>,
}

#[derive(Debug, Clone, clap::Args)]
pub struct GridArgs {
    /// Angle step (degrees), in (0, 90].
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub step_deg: f64,
    /// Extension step (m), in (0, 10].
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub ext_step_m: f64,
    /// Most poses one run evaluates (one shard of a sweep, or an advise search), counted from
    /// the grid before any work; the default is about 15 minutes at the sweep's 1e8 poses/s.
    #[arg(long, default_value_t = DEFAULT_MAX_POSES, value_name = "N", value_parser = super::common::parse_count)]
    pub max_poses: u64,
}

/// Default of `--max-poses` for `sweep` (per shard) and `advise`.
pub const DEFAULT_MAX_POSES: u64 = 100_000_000_000;

impl GridArgs {
    pub fn spec(&self) -> GridSpec {
        GridSpec {
            step_deg: self.step_deg,
            ext_step_m: self.ext_step_m,
        }
    }

    /// Refuses, before any work, a grid whose share for this run holds more than `--max-poses`
    /// poses, saying how to make it fit. `shards`: how many runs share the grid (`None` for a
    /// command that cannot be sharded).
    pub fn check_work(
        &self,
        machine: &boomsim::physics::Machine,
        shards: Option<u64>,
    ) -> anyhow::Result<()> {
        use boomsim::units::num::Count;
        let total = boomsim::sweep::grid::PoseGrid::count(machine, self.spec())?;
        let n = shards.unwrap_or(1).max(1);
        let per_run = total / n as f64;
        if per_run.is_nan() || per_run > self.max_poses as f64 {
            let share = if n > 1 {
                format!(" ({} in each of the {n} shards)", Count(per_run.ceil()))
            } else {
                String::new()
            };
            let split = if shards.is_some() {
                ", split the sweep with --shard i/N"
            } else {
                ""
            };
            anyhow::bail!(
                "the grid would hold {} poses{share}, above the limit of {} poses per run; use \
                 larger steps (--step-deg, --ext-step-m){split}, or raise the limit with \
                 --max-poses",
                Count(total),
                Count(self.max_poses as f64)
            );
        }
        Ok(())
    }
}

#[derive(Debug, clap::Subcommand)]
pub enum SweepCommand {
    /// Merge shard files of one run into the full result.
    Merge(MergeArgs),
}

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Shard files (`shard-i-of-N.json`).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Output folder (default: the first file's folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: SweepArgs) -> anyhow::Result<()> {
    if let Some(SweepCommand::Merge(m)) = args.command {
        return merge(m);
    }
    let sa = args
        .scenario
        .as_ref()
        .context("give a scenario (file or preset name), or `merge FILES...`")?;
    let sc = sa.load()?;
    super::common::note_static_study(&sc, "the sweep");
    if args.bench {
        let r = boomsim::sweep::bench::run(&sc.machine, &sc.pose, args.grid.spec(), 2000, 100_000)?;
        println!("{}", serde_json::to_string_pretty(&r)?);
        return Ok(());
    }
    let shard = match &args.shard {
        Some(s) => {
            let (i, n) = boomsim::shard_env::resolve(s, &boomsim::shard_env::process_env)?;
            Shard::new(i, n)?
        }
        None => Shard::WHOLE,
    };
    args.grid.check_work(&sc.machine, Some(shard.count))?;
    if shard.count > 1 {
        let n_outer = boomsim::sweep::grid::PoseGrid::new(&sc.machine, args.grid.spec())?.n_outer();
        if shard.count > n_outer {
            anyhow::bail!(
                "--shard {}/{}: the grid has {n_outer} outer tuples (theta2 x theta3 x theta4 x ext values), the sweep's work units: use at most {n_outer} shards so that none is empty",
                shard.index,
                shard.count
            );
        }
    }
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&sc.name).join("sweep"));
    let opts = SweepOptions {
        grid: args.grid.spec(),
        shard,
        progress: std::io::stderr().is_terminal(),
        isa: args.isa.unwrap_or_else(boomsim::sweep::simd::Isa::detect),
        ..Default::default()
    };
    let s = run_sweep(&sc, opts, &dir)?;
    print_summary(&s, args.json)
}

fn merge(args: MergeArgs) -> anyhow::Result<()> {
    let m = merge_shards(&args.files, args.out.as_deref())?;
    if let Some((covered, n_outer)) = &m.partial {
        eprintln!(
            "warning: the shards cover outer tuples {covered} of 0..{n_outer}; the result is partial"
        );
    }
    print_summary(&m.summary, args.json)
}

fn print_summary(s: &Summary, json: bool) -> anyhow::Result<()> {
    boomsim::report::ensure_finite(s)?;
    if json {
        println!("{}", serde_json::to_string_pretty(s)?);
        return Ok(());
    }
    let pct = |n: u64| 100.0 * n as f64 / s.poses_total.max(1) as f64;
    println!("boomsim sweep: {} ({})", s.scenario, s.origin);
    println!(
        "grid: {} poses ({}), step {} deg, {} m{}",
        s.poses_total,
        s.axes
            .iter()
            .map(|(n, k, _, _)| format!("{n} {k}"))
            .collect::<Vec<_>>()
            .join(" x "),
        s.step_deg,
        s.ext_step_m,
        if s.complete {
            ""
        } else {
            " (partial: a shard)"
        }
    );
    println!(
        "interfering {} ({:.2}%), evaluated {}, failed {}, rollover {} ({:.2}% of evaluated), lift-off {}",
        s.poses_interfering,
        pct(s.poses_interfering),
        s.poses_evaluated,
        s.poses_failed,
        s.poses_rollover,
        100.0 * s.rollover_fraction,
        s.poses_liftoff
    );
    println!(
        "time: {:.3} s set-up + {:.3} s sweep on {} threads = {:.3e} poses/s",
        s.setup_s, s.sweep_s, s.threads, s.poses_per_s
    );
    println!("wheel load envelopes (poses in equilibrium):");
    for w in &s.wheels {
        let fmt = |v: Option<f64>, p: &Option<boomsim::sweep::report::PoseRecord>| match (v, p) {
            (Some(v), Some(p)) => format!(
                "{:>8.3} kN at (theta1 {:.1}, theta3 {:.1}, theta4 {:.1}, ext {:.3})",
                v / 1e3,
                p.pose.theta1_deg,
                p.pose.theta3_deg,
                p.pose.theta4_deg,
                p.pose.ext_m
            ),
            _ => "none".into(),
        };
        println!(
            "  {:<12} min {}\n  {:<12} max {}",
            w.wheel,
            fmt(w.min_load_n, &w.min_pose),
            "",
            fmt(w.max_load_n, &w.max_pose)
        );
    }
    if let (Some(lo), Some(hi)) = (&s.rolling_resistance_min_n, &s.rolling_resistance_max_n) {
        println!(
            "total rolling resistance: {:.1} .. {:.1} N (mean {:.1} N)",
            lo.value,
            hi.value,
            s.rolling_resistance_mean_n.unwrap_or(f64::NAN)
        );
    }
    if let (Some(lo), Some(hi)) = (&s.margin_min_m, &s.margin_max_m) {
        println!("stability margin: {:.3} .. {:.3} m", lo.value, hi.value);
    }
    println!(
        "Pareto front (R_x vs margin): {} poses (one per {:.2} N column of R_x at most)",
        s.pareto_front_points, s.pareto_front_rx_step_n
    );
    for p in &s.interference_pairs {
        println!("  interference {} / {}: {} poses", p.a, p.b, p.poses);
    }
    for f in &s.files {
        println!("wrote {f}");
    }
    Ok(())
}
