//! `boomsim check`: the stability-standard check (ANSI/SAIA A92.2 style) over the whole pose
//! space: 1.5 x rated platform load on firm level ground, 1 1/3 x on a 5 deg slope.

use std::path::PathBuf;

use anyhow::Context;
use boomsim::check::{pose_grid, run_case, Case, CaseResult, DEFAULT_MAX_POSES};
use boomsim::output::job::DEFAULT_MAX_FRAMES;
use boomsim::report::PoseRecord;
use boomsim::sweep::grid::GridSpec;
use serde::Serialize;

use super::common::ScenarioArgs;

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
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_POSES)]
    pub max_poses: u64,
}

#[derive(Serialize)]
struct CaseRecord<'a> {
    name: &'a str,
    load_factor: f64,
    payload_kg: f64,
    slope_deg: f64,
    passed: bool,
    poses_checked: u64,
    worst_margin_m: f64,
    worst_edge: &'a str,
    worst_pose: PoseRecord,
    worst_downhill_deg: Option<f64>,
    worst_side_tilt_deg: f64,
    worst_inclination_deg: f64,
    /// The worst pose rendered, relative to the output folder.
    worst_png: Option<String>,
}

#[derive(Serialize)]
struct CheckRecord<'a> {
    scenario: &'a str,
    rated_platform_load_kg: f64,
    grid: GridSpec,
    /// Poses on the grid (each case evaluates each of them, the slope case once per direction).
    grid_poses: u64,
    passed: bool,
    cases: Vec<CaseRecord<'a>>,
    elapsed_s: f64,
}

pub fn run(args: CheckArgs) -> anyhow::Result<()> {
    if !(1..=360).contains(&args.directions) {
        anyhow::bail!("--directions must be in [1, 360] (got {})", args.directions);
    }
    let sc = args.scenario.load()?;
    let rated = sc.machine.boom.rated_platform_load_kg;
    if rated <= 0.0 {
        anyhow::bail!(
            "{}: boom.rated_platform_load_kg is 0; the check multiplies the rated platform load, so set it (kg, > 0)",
            sc.origin
        );
    }
    let spec = GridSpec {
        step_deg: args.step_deg,
        ext_step_m: args.ext_step_m,
    };
    let grid = pose_grid(&sc.machine, spec, args.max_poses)
        .with_context(|| format!("checking `{}`", sc.name))?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&sc.name).join("check"));
    let mut outputs = vec![dir.join("check.json")];
    if !args.no_render {
        outputs.extend(WORST_PNGS.iter().map(|n| dir.join(n)));
    }
    boomsim::output::preflight(&outputs)?;
    boomsim::output::remove_stale_partials(&dir)?;
    let start = std::time::Instant::now();
    let bar = indicatif::ProgressBar::new_spinner().with_message("checking the pose space");
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    let results: Vec<CaseResult> = Case::standard()
        .iter()
        .map(|c| run_case(&sc.machine, c, &grid, args.directions))
        .collect();
    bar.finish_and_clear();
    let elapsed_s = start.elapsed().as_secs_f64();
    let mut rec = CheckRecord {
        scenario: &sc.name,
        rated_platform_load_kg: rated,
        grid: spec,
        grid_poses: grid.n_poses(),
        passed: results.iter().all(|r| r.passed),
        cases: results
            .iter()
            .map(|r| CaseRecord {
                name: &r.case.name,
                load_factor: r.case.load_factor,
                payload_kg: r.case.load_factor * rated,
                slope_deg: r.case.slope_deg,
                passed: r.passed,
                poses_checked: r.poses_checked,
                worst_margin_m: r.worst_margin_m,
                worst_edge: &r.worst_edge,
                worst_pose: PoseRecord::from(&r.worst_pose),
                worst_downhill_deg: r.worst_downhill_deg,
                worst_side_tilt_deg: r.worst_ground.side_tilt_rad.to_degrees(),
                worst_inclination_deg: r.worst_ground.inclination_rad.to_degrees(),
                worst_png: None,
            })
            .collect(),
        elapsed_s,
    };
    if !args.no_render {
        for (i, r) in results.iter().enumerate() {
            let name = WORST_PNGS[usize::from(r.case.slope_deg != 0.0)];
            render_worst(&sc, r, &dir.join(name), args.cpu)
                .with_context(|| format!("rendering the worst pose of `{}`", r.case.name))?;
            rec.cases[i].worst_png = Some(name.to_string());
        }
    }
    let json_path = dir.join("check.json");
    let json = boomsim::output::finite_json(&json_path, &rec)?;
    boomsim::output::write_atomic(&json_path, json.as_bytes())?;
    if args.json {
        println!("{json}");
        return Ok(());
    }
    println!(
        "boomsim check: {} ({}), rated platform load {rated:.0} kg",
        sc.name, sc.origin
    );
    println!(
        "grid: {} deg, {} m, {} poses; {:.2} s",
        args.step_deg, args.ext_step_m, rec.grid_poses, elapsed_s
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
    for c in rec.cases.iter().filter_map(|c| c.worst_png.as_ref()) {
        println!("wrote {}", dir.join(c).display());
    }
    println!("wrote {}", dir.join("check.json").display());
    Ok(())
}

/// The worst poses' images: level case, slope case.
const WORST_PNGS: [&str; 2] = ["worst_level.png", "worst_slope.png"];

/// Renders the worst pose of a case (its load, its ground) to one PNG.
fn render_worst(
    sc: &boomsim::scenario::Scenario,
    r: &CaseResult,
    png: &std::path::Path,
    cpu: bool,
) -> anyhow::Result<()> {
    let mut one = sc.clone();
    one.machine.boom.payload_kg = r.case.load_factor * sc.machine.boom.rated_platform_load_kg;
    one.machine.ground = r.worst_ground;
    one.animation = boomsim::scenario::Animation {
        keyframes: vec![(0.0, r.worst_pose)],
        creep_speed_m_per_s: 0.0,
    };
    // A temporary folder of ours (`.NAME.PID.partial`), so that a killed check's is removed
    // by the next one (output::remove_stale_partials).
    let tmp = boomsim::output::temp_path(&png.with_file_name("worst"));
    let adapter = if cpu {
        boomsim::render::AdapterChoice::Cpu
    } else {
        boomsim::render::AdapterChoice::Auto
    };
    let rendered = (|| {
        super::render::render_scenario(
            &one,
            Some((0, Some(1))),
            tmp.clone(),
            adapter,
            false,
            DEFAULT_MAX_FRAMES,
        )?;
        let frame = boomsim::output::png::frame_path(&tmp.join("frames"), 0);
        std::fs::rename(&frame, png)
            .with_context(|| format!("moving {} to {}", frame.display(), png.display()))
    })();
    let _ = std::fs::remove_dir_all(&tmp);
    rendered?;
    Ok(())
}
