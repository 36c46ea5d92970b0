//! `boomsim figure ...`: publication figures (PNG + SVG + CSV) from a scenario.
//!
//! Each subcommand loads the scenario (file or preset, `--set` overrides), checks its ranges
//! before any work, computes the figure's data with the physics, and writes
//! `out/<scenario>/figures/<figure>.{png,svg,csv}` (or under `--out DIR`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use boomsim::output::figure::{
    self,
    loads::{self, LoadsPlot},
    margins::{self, MarginsPlot},
    range::{Grid, Sweep},
    reference,
    resistance::{self, ResistancePlot, SinkagePlot, TireCurves},
    FigureFiles,
};
use boomsim::physics::{Machine, Pose, PoseVar};

#[derive(Debug, clap::Subcommand)]
pub enum FigureCommand {
    /// Wheel loads against a swept pose variable (the reference study's Fig. 4).
    Loads(LoadsArgs),
    /// Motion resistance R_x and its coefficient f against load, front and rear tire.
    Resistance(TireArgs),
    /// Sinkage and contact patch size against load, front and rear tire.
    Sinkage(TireArgs),
    /// Stability and mobility margins over time: along a scenario's animation, or from a render
    /// run's frames.csv.
    Margins(MarginsArgs),
    /// A drive along the scenario's route: elevation, wheel loads, R_x, sinkage and margin
    /// against route distance, soil regions shaded.
    Route(super::drive::RouteFigureArgs),
}

/// What every scenario figure takes: the scenario with its overrides (shared with the other
/// scenario commands) and the output folder.
#[derive(Debug, clap::Args)]
pub struct FigureScenarioArgs {
    #[command(flatten)]
    pub source: super::common::ScenarioArgs,
    /// Output folder [default: out/<scenario name>/figures].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct LoadsArgs {
    #[command(flatten)]
    pub scenario: FigureScenarioArgs,
    /// The swept pose variable and its grid, VAR=START:STOP:STEP (degrees, or m for ext); the
    /// other variables stay at the scenario's [pose] [default: theta1 over its joint limits in
    /// 1-degree steps].
    #[arg(long, value_name = "VAR=START:STOP:STEP")]
    pub sweep: Option<String>,
    /// Print how long each step took (solve, draw, write) to stderr.
    #[arg(long)]
    pub timing: bool,
}

#[derive(Debug, clap::Args)]
pub struct TireArgs {
    #[command(flatten)]
    pub scenario: FigureScenarioArgs,
    /// Loads in kN, START:STOP:STEP.
    #[arg(
        long,
        value_name = "START:STOP:STEP",
        default_value = "2:24:0.5",
        allow_hyphen_values = true
    )]
    pub loads_kn: String,
    /// Reference points to draw (CSV with `tire` and `load_kn` columns, see
    /// assets/reference/README.md) [default: the ten published rows of Patel, Vantsevich,
    /// Whitson, Table 4 for a paper preset, unless --set changes its tires, soil or model].
    #[arg(long, value_name = "CSV")]
    pub reference: Option<PathBuf>,
    /// Draw no reference points, even for a paper preset.
    #[arg(long, conflicts_with = "reference")]
    pub no_reference: bool,
}

#[derive(Debug, clap::Args)]
pub struct MarginsArgs {
    /// A render run's frames.csv (a path ending in .csv; needs `time_s` and margin columns), or
    /// a scenario (file or preset) whose animation is solved directly, without rendering.
    #[command(flatten)]
    pub scenario: FigureScenarioArgs,
    /// Time step for a scenario's animation (s, > 0) [default: 1 / render.fps].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub step_s: Option<f64>,
}

/// The loads figure (theta1 over its joint limits) of a scenario into `out`, for other commands
/// (the review page) that should not depend on this command's argument layout.
pub fn loads_figure(scenario: &str, overrides: &[String], out: &Path) -> anyhow::Result<()> {
    run_loads(LoadsArgs {
        scenario: FigureScenarioArgs {
            source: super::common::ScenarioArgs {
                scenario: scenario.to_string(),
                set: overrides.to_vec(),
                side_tilt_deg: None,
                inclination_deg: None,
            },
            out: Some(out.to_path_buf()),
        },
        sweep: None,
        timing: false,
    })
}

/// The margins figure of a render run's `frames.csv` into `out`, for other commands.
pub fn margins_figure_from_frames(frames_csv: &Path, out: &Path) -> anyhow::Result<()> {
    margins_from_frames(&MarginsArgs {
        scenario: FigureScenarioArgs {
            source: super::common::ScenarioArgs {
                scenario: frames_csv.display().to_string(),
                set: Vec::new(),
                side_tilt_deg: None,
                inclination_deg: None,
            },
            out: Some(out.to_path_buf()),
        },
        step_s: None,
    })
}

pub fn run(cmd: FigureCommand) -> anyhow::Result<()> {
    match cmd {
        FigureCommand::Loads(a) => run_loads(a),
        FigureCommand::Resistance(a) => run_tire(a, TireFigure::Resistance),
        FigureCommand::Sinkage(a) => run_tire(a, TireFigure::Sinkage),
        FigureCommand::Margins(a) => run_margins(a),
        FigureCommand::Route(a) => super::drive::run_figure(a),
    }
}

/// What the figures need from a scenario.
struct Loaded {
    name: String,
    origin: String,
    machine: Machine,
    pose: Pose,
}

fn load_scenario(args: &FigureScenarioArgs) -> anyhow::Result<Loaded> {
    let sc = args.source.load()?;
    Ok(Loaded {
        name: sc.name,
        origin: sc.origin,
        machine: sc.machine,
        pose: sc.pose,
    })
}

fn out_dir(args: &FigureScenarioArgs, scenario_name: &str) -> PathBuf {
    args.out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(scenario_name).join("figures"))
}

fn progress(len: usize, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{msg} [{bar:40}] {pos}/{len} ({per_sec}, {eta} left)",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

fn report(files: &FigureFiles) {
    for p in [&files.png, &files.svg, &files.csv] {
        println!("wrote {}", p.display());
    }
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

/// theta1 over its joint limits in 1-degree steps, refused (before any work) when the limits
/// are so wide that it would take more than [`figure::range::MAX_POINTS`] samples.
fn default_sweep(machine: &Machine) -> Result<Sweep, figure::FigureError> {
    let [lo, hi] = machine.boom.limits.get(PoseVar::Theta1);
    // Limits are stored in radians; round so that -15 deg does not read -14.999999999999998.
    let deg = |x: f64| {
        let d = x.to_degrees();
        let tidy = (d * 1e9).round() / 1e9;
        if tidy.is_finite() {
            tidy
        } else {
            d
        }
    };
    let grid = Grid {
        start: deg(lo),
        stop: deg(hi),
        step: 1.0,
    };
    let max = figure::range::MAX_POINTS;
    if grid.count() > max {
        return Err(figure::FigureError::TooManySamples {
            what: format!(
                "the default sweep (theta1 over its joint limits [{}, {}] deg in 1-degree steps)",
                figure::range::num_text(grid.start),
                figure::range::num_text(grid.stop)
            ),
            count: figure::range::count_text(grid.count()),
            max,
            how: format!(
                "give --sweep theta1=START:STOP:STEP with a STEP of at least {} deg over these limits (or a narrower range), or narrow boom.limits.theta1_deg",
                figure::range::num_text(grid.least_step())
            ),
        });
    }
    Ok(Sweep {
        var: PoseVar::Theta1,
        grid,
    })
}

/// Reads a small input file (a reference CSV, a frames.csv), refusing one over `max_bytes`
/// (or an endless stream such as /dev/zero) before it fills memory.
fn read_capped(path: &Path, max_bytes: u64, what: &str) -> anyhow::Result<String> {
    use std::io::Read;
    // A FIFO would block and a folder gives a bare I/O error: refuse both before opening.
    let meta =
        std::fs::metadata(path).with_context(|| format!("{what}: reading {}", path.display()))?;
    if !meta.is_file() {
        anyhow::bail!(
            "{what}: {} is not a regular file (a folder, device, FIFO or socket)",
            path.display()
        );
    }
    let file =
        std::fs::File::open(path).with_context(|| format!("{what}: reading {}", path.display()))?;
    let mut bytes = Vec::new();
    file.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("{what}: reading {}", path.display()))?;
    if bytes.len() as u64 > max_bytes {
        anyhow::bail!(
            "{what}: {} is larger than {} MB, more than a figure reads; give a smaller file",
            path.display(),
            max_bytes >> 20
        );
    }
    String::from_utf8(bytes)
        .map_err(|e| anyhow::anyhow!("{what}: {} is not UTF-8 text: {e}", path.display()))
}

/// Largest reference CSV read (a table of points: kilobytes).
const MAX_REFERENCE_BYTES: u64 = 16 << 20;
/// Largest frames.csv read: [`figure::range::MAX_POINTS`] rows of a few kB at most.
const MAX_FRAMES_CSV_BYTES: u64 = 256 << 20;

fn run_loads(args: LoadsArgs) -> anyhow::Result<()> {
    let t_all = Instant::now();
    let sweep = args.sweep.as_deref().map(Sweep::parse).transpose()?;
    let sc = load_scenario(&args.scenario)?;
    let sweep = match sweep {
        Some(s) => s,
        None => default_sweep(&sc.machine)?,
    };
    loads::check_sweep(&sc.machine, &sc.pose, &sweep)?;
    let dir = out_dir(&args.scenario, &sc.name);
    let stem = format!(
        "loads_{}",
        sweep.var.field_name().split('_').next().unwrap_or("var")
    );
    figure::check_targets(&dir, &stem)?;
    let t_solve = Instant::now();
    let bar = progress(sweep.grid.count(), "solving poses");
    let series = loads::sweep_loads(&sc.machine, &sc.pose, &sweep, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let solve_ms = ms(t_solve);
    let t_draw = Instant::now();
    let plot = LoadsPlot::new(&series, &sc.name, &sc.pose);
    let drawn = figure::render(&plot)?;
    let csv = series.to_table()?.to_csv();
    let draw_ms = ms(t_draw);
    let t_write = Instant::now();
    let files = figure::write_rendered(&dir, &stem, &drawn, &csv)
        .with_context(|| format!("writing the loads figure to {}", dir.display()))?;
    let write_ms = ms(t_write);
    report(&files);
    if args.timing {
        eprintln!(
            "timing: {} poses solved in {solve_ms:.1} ms, figure drawn (PNG {}x{} + SVG + CSV) in {draw_ms:.1} ms, written in {write_ms:.1} ms; total {:.1} ms (scenario {})",
            series.xs.len(),
            figure::canvas::SIZE_PX.0 * 2,
            figure::canvas::SIZE_PX.1 * 2,
            ms(t_all),
            sc.origin
        );
    }
    Ok(())
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TireFigure {
    Resistance,
    Sinkage,
}

/// Reference points: `--reference FILE`, else the published rows for a paper preset.
fn reference_points(
    args: &TireArgs,
    origin: &str,
) -> anyhow::Result<(Vec<reference::ReferenceRow>, String)> {
    if args.no_reference {
        return Ok((Vec::new(), String::new()));
    }
    if let Some(path) = &args.reference {
        let text = read_capped(path, MAX_REFERENCE_BYTES, "--reference")?;
        let rows = reference::parse(&path.display().to_string(), &text)?;
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        return Ok((rows, format!("reference ({name})")));
    }
    if is_paper_preset(origin) && !changes_tire_or_soil(&args.scenario.source.overrides()) {
        return Ok((
            reference::published_rows()?,
            format!("published: {}", reference::TABLE4_SOURCE),
        ));
    }
    Ok((Vec::new(), String::new()))
}

/// Whether any override touches what the published rows depend on (tires, soil, model).
fn changes_tire_or_soil(sets: &[String]) -> bool {
    sets.iter().any(|s| {
        let key = s.trim_start();
        ["tires", "soil", "model"].iter().any(|p| {
            key.strip_prefix(p)
                .is_some_and(|rest| rest.starts_with('.') || rest.starts_with('='))
        })
    })
}

/// The paper presets are those whose published rows belong with them.
fn is_paper_preset(origin: &str) -> bool {
    origin
        .strip_prefix("preset:")
        .is_some_and(|name| name.starts_with("paper"))
}

fn run_tire(args: TireArgs, which: TireFigure) -> anyhow::Result<()> {
    let grid = Grid::parse("--loads-kn", &args.loads_kn)?;
    let sc = load_scenario(&args.scenario)?;
    let (reference, reference_label) = reference_points(&args, &sc.origin)?;
    let dir = out_dir(&args.scenario, &sc.name);
    let stem = match which {
        TireFigure::Resistance => "resistance",
        TireFigure::Sinkage => "sinkage",
    };
    figure::check_targets(&dir, stem)?;
    let bar = progress(2 * grid.count(), "solving tires");
    let curves = resistance::tire_curves(&sc.machine, &grid, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let data = TireCurves {
        curves,
        reference,
        reference_label,
    };
    let subtitle = resistance::tire_subtitle(&data.curves, &sc.name, &sc.machine.soil.name);
    let csv = data.to_table()?.to_csv();
    let files = match which {
        TireFigure::Resistance => figure::write_figure(
            &dir,
            stem,
            &ResistancePlot {
                data: &data,
                title: "Motion resistance and its coefficient against load".into(),
                subtitle,
            },
            &csv,
        ),
        TireFigure::Sinkage => figure::write_figure(
            &dir,
            stem,
            &SinkagePlot {
                data: &data,
                title: "Sinkage, contact patch and deflection against load".into(),
                subtitle,
            },
            &csv,
        ),
    }
    .with_context(|| format!("writing the figure to {}", dir.display()))?;
    report(&files);
    Ok(())
}

fn run_margins(args: MarginsArgs) -> anyhow::Result<()> {
    let source = &args.scenario.source;
    if source.scenario.ends_with(".csv") {
        return margins_from_frames(&args);
    }
    let sc = source.load()?;
    let step_s = args.step_s.unwrap_or(1.0 / sc.render.fps());
    let duration_s = sc.animation.duration_s();
    if !(step_s.is_finite() && step_s > 0.0) {
        anyhow::bail!("--step-s: {step_s} is not a time step; give a number > 0 (seconds)");
    }
    let n = (duration_s / step_s + 1e-9).floor() as usize + 1;
    if !(2..=figure::range::MAX_POINTS).contains(&n) {
        anyhow::bail!(
            "--step-s: {step_s} s gives {n} samples over the {duration_s} s animation; choose a step that gives 2 to {}",
            figure::range::MAX_POINTS
        );
    }
    let dir = out_dir(&args.scenario, &sc.name);
    figure::check_targets(&dir, "margins")?;
    let samples: Vec<(f64, Pose)> = (0..n)
        .map(|i| {
            let t = (i as f64 * step_s).min(duration_s);
            (t, sc.animation.pose_at(t))
        })
        .collect();
    let bar = progress(n, "solving frames");
    let series = margins::margins_along(
        &sc.machine,
        &samples,
        Some(sc.safety.margin_threshold_m()),
        &|| bar.inc(1),
    )?;
    bar.finish_and_clear();
    let plot = MarginsPlot {
        series: &series,
        title: "Stability and mobility margins along the animation".into(),
        subtitle: format!(
            "scenario {}; {n} poses, every {} s over {} s",
            sc.name,
            loads::trim_num(step_s, 4),
            loads::trim_num(duration_s, 3)
        ),
    };
    let files = figure::write_figure(&dir, "margins", &plot, &series.to_table()?.to_csv())
        .with_context(|| format!("writing the figure to {}", dir.display()))?;
    report(&files);
    Ok(())
}

fn margins_from_frames(args: &MarginsArgs) -> anyhow::Result<()> {
    let source = &args.scenario.source;
    if !source.overrides().is_empty() || args.step_s.is_some() {
        anyhow::bail!(
            "--set, --side-tilt-deg, --inclination-deg and --step-s apply to a scenario, not to a frames.csv ({})",
            source.scenario
        );
    }
    let path = Path::new(&source.scenario);
    let dir = args.scenario.out.clone().unwrap_or_else(|| {
        path.parent()
            .unwrap_or_else(|| Path::new("."))
            .join("figures")
    });
    figure::check_targets(&dir, "margins")?;
    let text = read_capped(path, MAX_FRAMES_CSV_BYTES, "frames.csv")?;
    let series = margins::parse_frames(&path.display().to_string(), &text)?;
    let plot = MarginsPlot {
        series: &series,
        title: "Stability and mobility margins over time".into(),
        subtitle: format!("from {}", path.display()),
    };
    let files = figure::write_figure(&dir, "margins", &plot, &series.to_table()?.to_csv())
        .with_context(|| format!("writing the figure to {}", dir.display()))?;
    report(&files);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figure_arguments_are_well_formed() {
        use clap::CommandFactory;
        super::super::Cli::command().debug_assert();
    }

    #[test]
    fn the_default_sweep_is_bounded_by_the_joint_limits() {
        let mut m = boomsim::scenario::load("paper-fig4", &[]).unwrap().machine;
        let s = default_sweep(&m).unwrap();
        assert_eq!(
            (s.grid.start, s.grid.stop, s.grid.count()),
            (-15.0, 370.0, 386)
        );
        // Limits no validation may refuse: 1e7 deg, even 1e300 deg (no overflow, no panic).
        for hi_deg in [1e7, 1e300] {
            m.boom.limits.theta1_rad = [(-15f64).to_radians(), f64::to_radians(hi_deg)];
            let e = default_sweep(&m).unwrap_err().to_string();
            assert!(
                e.contains("default sweep")
                    && e.contains("--sweep theta1=")
                    && e.contains("boom.limits.theta1_deg")
                    && e.contains("10000"),
                "{e}"
            );
            assert!(e.len() < 400, "no 300-digit numbers: {e}");
        }
    }

    #[test]
    fn paper_presets_get_the_published_rows() {
        assert!(is_paper_preset("preset:paper-fig4"));
        assert!(!is_paper_preset("preset:soft-soil"));
        assert!(!is_paper_preset("paper-fig4.toml"));
    }

    #[test]
    fn tire_and_soil_overrides_drop_the_default_reference() {
        let sets = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert!(changes_tire_or_soil(&sets(&["soil.n=1.1"])));
        assert!(changes_tire_or_soil(&sets(&[
            "pose.theta1_deg=3",
            "tires.front.inflation_pressure_kpa=300"
        ])));
        assert!(!changes_tire_or_soil(&sets(&[
            "pose.theta1_deg=3",
            "soils_extra.x=1"
        ])));
        assert!(!changes_tire_or_soil(&[]));
    }
}
