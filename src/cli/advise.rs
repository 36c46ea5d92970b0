//! `boomsim advise`: the pose that best meets a goal, against the scenario's current pose.

use std::io::IsTerminal;

use anyhow::Context;
use boomsim::physics::WheelId;
use boomsim::sweep::advise::{
    advise, point_text, AdviseOptions, BucketTarget, Constraints, Goal, PoseReport,
};

use super::common::ScenarioArgs;
use super::sweep::GridArgs;

#[derive(Debug, clap::Args)]
pub struct AdviseArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// What to optimise.
    #[arg(long, value_enum)]
    pub goal: Goal,
    /// Least stability margin (m) the pose must keep (default: the scenario's
    /// safety.margin_threshold_m).
    #[arg(long, allow_negative_numbers = true)]
    pub min_margin_m: Option<f64>,
    /// Least bucket height above the ground (m).
    #[arg(long, allow_negative_numbers = true)]
    pub bucket_height_min_m: Option<f64>,
    /// Required bucket position `x,y,z` in the truck frame (m).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true)]
    pub bucket_at: Option<[f64; 3]>,
    /// How far the bucket may be from `--bucket-at` (m).
    #[arg(long, default_value_t = 0.25, allow_negative_numbers = true)]
    pub bucket_tol_m: f64,
    #[command(flatten)]
    pub grid: GridArgs,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

fn parse_point(s: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("`{s}`: {e}; write x,y,z in metres"))?;
    match v.as_slice() {
        [x, y, z] if v.iter().all(|a| a.is_finite()) => Ok([*x, *y, *z]),
        _ => Err(format!("`{s}`: write three finite numbers x,y,z in metres")),
    }
}

/// The goal as the user types it (`max-traction`), not its Rust name.
fn goal_name(goal: Goal) -> String {
    use clap::ValueEnum;
    goal.to_possible_value()
        .map(|v| v.get_name().to_string())
        .unwrap_or_default()
}

pub fn run(args: AdviseArgs) -> anyhow::Result<()> {
    let sc = args.scenario.load()?;
    super::common::note_static_study(&sc, "advise's search");
    let constraints = Constraints {
        min_margin_m: args.min_margin_m.unwrap_or(sc.safety.margin_threshold_m()),
        bucket_height_min_m: args.bucket_height_min_m,
        bucket_at: args.bucket_at.map(|p| BucketTarget {
            at_in_truck_m: p,
            tolerance_m: args.bucket_tol_m,
        }),
    };
    args.grid.check_work(&sc.machine, None)?;
    let a = advise(
        &sc.machine,
        &sc.pose,
        AdviseOptions {
            goal: args.goal,
            constraints,
            grid: args.grid.spec(),
            progress: std::io::stderr().is_terminal(),
        },
    )
    .with_context(|| format!("advising on `{}`", sc.name))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&a)?);
        return Ok(());
    }
    println!("boomsim advise: {} ({})", sc.name, sc.origin);
    println!("goal: {}, {}", goal_name(a.goal), a.objective);
    println!(
        "constraints: margin >= {} m{}{}",
        a.constraints.min_margin_m,
        a.constraints
            .bucket_height_min_m
            .map(|h| format!(", bucket height >= {h} m"))
            .unwrap_or_default(),
        a.constraints
            .bucket_at
            .map(|t| format!(
                ", bucket within {} m of ({}) m in the truck frame",
                t.tolerance_m,
                point_text(t.at_in_truck_m)
            ))
            .unwrap_or_default()
    );
    let show = |label: &str, p: &PoseReport| {
        println!(
            "{label:<8} theta1 {:7.2} deg, theta2 {:5.1} deg, theta3 {:6.2} deg, theta4 {:5.2} deg, ext {:.3} m{}",
            p.theta1_deg,
            p.theta2_deg,
            p.theta3_deg,
            p.theta4_deg,
            p.ext_m,
            if p.feasible { "" } else { "  (does not meet the constraints)" }
        );
    };
    show("current", &a.current);
    show("advised", &a.advised);
    println!("{:<22} {:>12} {:>12}", "", "current", "advised");
    for (i, w) in WheelId::ALL.iter().enumerate() {
        println!(
            "{:<22} {:>9.3} kN {:>9.3} kN",
            format!("{} load", w.name()),
            a.current.wheel_loads_n[i] / 1e3,
            a.advised.wheel_loads_n[i] / 1e3
        );
    }
    println!(
        "{:<22} {:>10.1} N {:>10.1} N",
        "total rolling res.",
        a.current.total_rolling_resistance_n,
        a.advised.total_rolling_resistance_n
    );
    println!(
        "{:<22} {:>9.3} kN {:>9.3} kN",
        "driven-wheel load",
        a.current.driven_load_n / 1e3,
        a.advised.driven_load_n / 1e3
    );
    println!(
        "{:<22} {:>10.3} m {:>10.3} m",
        "stability margin", a.current.stability_margin_m, a.advised.stability_margin_m
    );
    println!(
        "gain: {:+.4} ({}){}",
        a.gain,
        a.objective,
        a.relative_improvement
            .map(|r| format!(", {:+.2}% better", 100.0 * r))
            .unwrap_or_default()
    );
    println!(
        "searched {} grid poses ({} feasible) and {} refinement solves in {:.2} s; the advised pose is verified by solve_pose",
        a.poses_searched, a.poses_feasible, a.refinement_evaluations, a.elapsed_s
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn goals_print_as_typed() {
        assert_eq!(goal_name(Goal::MaxTraction), "max-traction");
        assert_eq!(goal_name(Goal::MinResistance), "min-resistance");
        assert_eq!(goal_name(Goal::MaxStability), "max-stability");
        assert_eq!(point_text([1.5, -0.25, 3.0]), "1.5, -0.25, 3");
    }
}
