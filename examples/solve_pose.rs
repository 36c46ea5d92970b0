//! Load a scenario preset, solve its pose with the physics core, print the wheel loads.
//!
//! `cargo run --example solve_pose [PRESET]` (default `paper-fig4`). Prints one `key value`
//! line per quantity: the normal weight, each wheel's normal load, the stability margin.

use boomsim::physics::solve_pose;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let preset = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "paper-fig4".into());
    // A preset name or a TOML file, and `--set`-style overrides (none here).
    let sc = boomsim::scenario::load(&preset, &[])?;
    let r = solve_pose(&sc.machine, &sc.pose)?;
    println!("scenario {}", sc.name);
    println!("normal_weight_n {:.6}", r.normal_weight_n);
    for w in &r.wheels {
        println!("{}_normal_load_n {:.6}", w.id.name(), w.normal_load_n);
    }
    println!("stability_margin_m {:.6}", r.stability.margin_m);
    println!("rollover {}", r.rollover);
    Ok(())
}
