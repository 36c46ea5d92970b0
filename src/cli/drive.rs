//! `boomsim drive`: drive the scenario's route, write `route.csv` and `route.json` (one record
//! per step, streamed) into `out/<scenario name>/` (or `--out`), print a summary.

use std::path::{Path, PathBuf};

use anyhow::Context;
use boomsim::physics::num::Fixed;
use boomsim::report::drive::{self, AtDistance, DriveSummary};

use super::common::ScenarioArgs;

#[derive(Debug, clap::Args)]
pub struct DriveArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Route step (m).
    #[arg(long, value_name = "M", default_value_t = 0.01)]
    pub step_m: f64,
    /// Output folder (default: out/<scenario name>/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

pub fn run(args: DriveArgs) -> anyhow::Result<()> {
    let sc = args.scenario.load()?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&sc.name));
    let files = boomsim::output::drive::write_drive(&sc, args.step_m, &out)?;
    print_summary(&sc.name, &out, &files.summary);
    Ok(())
}

fn at_text(a: &Option<AtDistance>, scale: f64, digits: usize, unit: &str) -> String {
    match a {
        Some(a) => format!(
            "{} {unit}{} at {} m",
            Fixed(a.value * scale, digits),
            a.wheel.map(|w| format!(" ({w})")).unwrap_or_default(),
            Fixed(a.route_distance_m, 2)
        ),
        None => "none".into(),
    }
}

fn print_summary(name: &str, out: &Path, s: &DriveSummary) {
    println!("boomsim drive: {name}");
    println!(
        "route {} m, {} steps of {} m; wrote {} and {}",
        Fixed(s.route_length_m, 2),
        s.steps,
        s.step_m,
        out.join("route.csv").display(),
        out.join("route.json").display()
    );
    println!(
        "wheel load: max {}, min {}",
        at_text(&s.max_wheel_load_n, 1e-3, 3, "kN"),
        at_text(&s.min_wheel_load_n, 1e-3, 3, "kN")
    );
    if s.lift_offs.is_empty() {
        println!("lift-off: none");
    } else {
        for l in &s.lift_offs {
            println!(
                "lift-off: {} at {} m",
                l.wheel.unwrap_or("a wheel"),
                Fixed(l.route_distance_m, 2)
            );
        }
    }
    println!(
        "lowest stability margin: {}",
        at_text(&s.lowest_stability_margin_m, 1.0, 3, "m")
    );
    match s.rollover_at_m {
        Some(d) => println!("rollover: YES, first at {} m", Fixed(d, 2)),
        None => println!("rollover: no"),
    }
    for i in &s.immobilised {
        println!(
            "immobilised: {} at {} m",
            i.wheel.unwrap_or("a wheel"),
            Fixed(i.route_distance_m, 2)
        );
    }
    println!(
        "rolling resistance: {} kJ over the route, {} J/m (the mean total R_x, N); {} events",
        Fixed(s.rolling_energy_j / 1e3, 2),
        Fixed(s.energy_per_m_j, 1),
        s.events
    );
}

/// `boomsim figure route`: the drive against route distance.
#[derive(Debug, clap::Args)]
pub struct RouteFigureArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Route step of the drive (m); the figure plots at most 2000 of its steps.
    #[arg(long, value_name = "M", default_value_t = 0.01)]
    pub step_m: f64,
    /// Output folder [default: out/<scenario name>/figures].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Most samples the route figure draws.
const FIGURE_SAMPLES: f64 = 2000.0;

pub fn run_figure(args: RouteFigureArgs) -> anyhow::Result<()> {
    use boomsim::output::figure::{self, route::RoutePlot, route::RouteSeries};
    let sc = args.scenario.load()?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&sc.name).join("figures"));
    figure::check_targets(&dir, "route")?;
    let length_m = drive::route_of(&sc)?.length_m();
    let every = ((length_m / args.step_m) / FIGURE_SAMPLES).ceil().max(1.0) as usize;
    let mut series = RouteSeries::default();
    let mut last = None;
    let mut ruts = drive::virgin_ground()?;
    let summary = drive::drive_scenario(&sc, args.step_m, &mut ruts, |r| -> anyhow::Result<()> {
        if r.step % every == 0 {
            series.push(r);
            last = None;
        } else {
            last = Some(r.clone());
        }
        Ok(())
    })
    .with_context(|| format!("driving the route of {}", sc.name))?;
    if let Some(r) = last {
        series.push(&r);
    }
    let plot = RoutePlot {
        series: &series,
        title: format!("Driving the route of {}", sc.name),
        subtitle: format!(
            "{} m in {} steps of {} m ({}); rolling resistance {} J/m on average",
            Fixed(summary.route_length_m, 1),
            summary.steps,
            args.step_m,
            if every == 1 {
                "all drawn".to_string()
            } else {
                format!("one in {every} drawn")
            },
            Fixed(summary.energy_per_m_j, 0)
        ),
    };
    let files = figure::write_figure(&dir, "route", &plot, &series.to_csv()?)
        .with_context(|| format!("writing the figure to {}", dir.display()))?;
    for p in [&files.png, &files.svg, &files.csv] {
        println!("wrote {}", p.display());
    }
    Ok(())
}
