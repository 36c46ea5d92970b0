//! Sweep the turntable angle theta1 over its limits at the preset's other joint values and
//! write the wheel loads and the stability margin per angle to a CSV.
//!
//! `cargo run --example sweep_theta1 [OUT_DIR]` (default: a new temporary folder, kept).
//! Writes `OUT_DIR/loads_vs_theta1.csv` and prints its path.

use std::fmt::Write as _;
use std::path::PathBuf;

use boomsim::physics::{solve_pose, WheelId};

/// Points of the sweep, both limits included.
const POINTS: usize = 73;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out_dir = match std::env::args().nth(1) {
        Some(d) => PathBuf::from(d),
        None => tempfile::tempdir()?.keep(),
    };
    let sc = boomsim::scenario::load("paper-fig4", &[])?;
    let [lo, hi] = sc.machine.boom.limits.theta1_rad;
    let mut csv = String::from("theta1_deg");
    for w in WheelId::ALL {
        write!(csv, ",{}_normal_load_n", w.name())?;
    }
    csv.push_str(",stability_margin_m\n");
    for i in 0..POINTS {
        let mut pose = sc.pose;
        pose.theta1_rad = lo + (hi - lo) * i as f64 / (POINTS - 1) as f64;
        let r = solve_pose(&sc.machine, &pose)?;
        write!(csv, "{}", pose.theta1_rad.to_degrees())?;
        for w in &r.wheels {
            write!(csv, ",{}", w.normal_load_n)?;
        }
        writeln!(csv, ",{}", r.stability.margin_m)?;
    }
    std::fs::create_dir_all(&out_dir)?;
    let path = out_dir.join("loads_vs_theta1.csv");
    std::fs::write(&path, csv)?;
    println!("{}", path.display());
    Ok(())
}
