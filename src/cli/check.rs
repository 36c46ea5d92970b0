//! `boomsim check`: the stability-standard check (ANSI/SAIA A92.2 style) over the whole pose
//! space: 1.5 x rated platform load on firm level ground, 1 1/3 x on a 5 deg slope. Its exit
//! status is the verdict: 0 PASS, [`super::EXIT_CHECK_FAILED`] (3) FAIL, 1 an error.

use std::path::PathBuf;
use std::process::ExitCode;

use boomsim::check::report::{run_check, CheckOptions};
use boomsim::check::DEFAULT_MAX_POSES;
use boomsim::render::AdapterChoice;
use boomsim::sweep::grid::GridSpec;

use super::common::ScenarioArgs;

/// The exit statuses, as `check --help` lists them (keep in step with [`super::EXIT_CHECK_FAILED`]
/// and docs/safety.md).
pub const EXIT_STATUS_HELP: &str = "Exit status:\n  \
    0  the check ran and every case passed (verdict: PASS)\n  \
    3  the check ran and a case failed (verdict: FAIL); the report is still printed and \
    check.json still written, so `boomsim check truck.toml && ...` stops at a failing truck\n  \
    1  an error (bad scenario or flag, refused work, an output that cannot be written)\n  \
    2  a usage error (unknown flag, missing argument)";

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Grid step of the boom angles (deg).
    #[arg(long, default_value_t = 5.0)]
    pub step_deg: f64,
    /// Grid step of the telescope extension (m).
    #[arg(long, default_value_t = 0.25)]
    pub ext_step_m: f64,
    /// Downhill directions tried for the slope case, evenly around the truck.
    #[arg(long, default_value_t = 24)]
    pub directions: usize,
    /// Output folder (default out/<scenario>/check/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// Do not render the worst pose of each case to a PNG.
    #[arg(long)]
    pub no_render: bool,
    /// Use the CPU (software) adapter even where a GPU is present.
    #[arg(long)]
    pub cpu: bool,
    /// Refuse a grid of more poses than this (the slope case evaluates each pose once per
    /// direction); see docs/limits.md.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_POSES, value_parser = super::common::parse_count)]
    pub max_poses: u64,
}

/// Runs the check and prints its report; `Ok` with status 0 on PASS and
/// [`super::EXIT_CHECK_FAILED`] on FAIL, `Err` when the check could not run.
pub fn run(args: CheckArgs) -> anyhow::Result<ExitCode> {
    if !(1..=360).contains(&args.directions) {
        anyhow::bail!("--directions must be in [1, 360] (got {})", args.directions);
    }
    let sc = args.scenario.load()?;
    super::common::note_static_study(&sc, "check's pose space");
    let opts = CheckOptions {
        grid: GridSpec {
            step_deg: args.step_deg,
            ext_step_m: args.ext_step_m,
        },
        directions: args.directions,
        max_poses: args.max_poses,
        out_dir: args
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from("out").join(&sc.name).join("check")),
        render: (!args.no_render).then_some(AdapterChoice::cpu_if(args.cpu)),
    };
    let bar = indicatif::ProgressBar::new_spinner().with_message("checking the pose space");
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    let report = run_check(&sc, &opts);
    bar.finish_and_clear();
    let report = report?;
    let status = if report.record.passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(super::EXIT_CHECK_FAILED)
    };
    if args.json {
        println!("{}", report.json);
        return Ok(status);
    }
    let rec = &report.record;
    println!(
        "boomsim check: {} ({}), rated platform load {:.0} kg",
        sc.name, sc.origin, rec.rated_platform_load_kg
    );
    println!(
        "grid: {} deg, {} m, {} poses; {:.2} s",
        args.step_deg, args.ext_step_m, rec.grid_poses, rec.elapsed_s
    );
    for c in &rec.cases {
        let p = &c.worst_pose;
        println!(
            "  {}: {} (payload {:.0} kg, {} evaluations)\n    worst pose theta1 {:.1}, theta2 {:.1}, theta3 {:.1}, theta4 {:.1} deg, ext {:.3} m: margin {:.3} m to the {} edge{}",
            c.name,
            if c.passed { "PASS" } else { "FAIL" },
            c.payload_kg,
            c.poses_checked,
            p.theta1_deg,
            p.theta2_deg,
            p.theta3_deg,
            p.theta4_deg,
            p.ext_m,
            c.worst_margin_m,
            c.worst_edge,
            c.worst_downhill_deg
                .map(|d| format!(" (downhill towards {d:.0} deg from the front)"))
                .unwrap_or_default()
        );
    }
    println!("verdict: {}", if rec.passed { "PASS" } else { "FAIL" });
    for png in &report.pngs {
        println!("wrote {}", png.display());
    }
    println!("wrote {}", report.json_path.display());
    Ok(status)
}
