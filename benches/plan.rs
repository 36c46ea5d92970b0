//! `boomsim plan` timing: a 200 m route at 0.5 m stages with a lattice of about 1e4 poses
//! (theta1 every 3.85 deg x theta3 every 0.95 deg), the default rates, on analytic terrain
//! (bumps, a ditch, a side slope). Prints the stages of the work and the peak resident memory.
//!
//! `cargo bench --bench plan` (release). `BENCH_PLAN_LENGTH_M=100` plans a shorter route (for
//! the memory against route length); `BENCH_PLAN_GOAL=max-margin` the other goal.

use std::time::Instant;

use boomsim::plan::fast::{Constraints, Envelope};
use boomsim::plan::{self, Goal, PlanOptions};

fn scenario(length_m: f64) -> boomsim::scenario::Scenario {
    let text = boomsim::scenario::PRESETS
        .iter()
        .find(|p| p.0 == "paper-fig4")
        .expect("paper-fig4")
        .1;
    let mut text = text.to_string();
    let third = length_m / 3.0;
    text.push_str(&format!(
        "\n[route]\nwaypoints_m = [[0.0, 0.0], [{third}, 0.0], [{}, 6.0], [{length_m}, 6.0]]\nspeed_m_per_s = 1.5\ncorner_radius_m = 20.0\n\n[terrain]\n\n[[terrain.features]]\nkind = \"plane\"\norigin_m = [0.0, 0.0]\ngrade_percent = 1.0\ncross_slope_percent = 4.0\n",
        2.0 * third
    ));
    for k in 0..(length_m / 10.0) as usize {
        let x = 5.0 + 10.0 * k as f64;
        let h = if k % 2 == 0 { 0.15 } else { -0.12 };
        let y = if k % 3 == 0 { 0.9 } else { -0.9 };
        text.push_str(&format!(
            "\n[[terrain.features]]\nkind = \"bump\"\ncentre_m = [{x}, {y}]\nheight_m = {h}\nradius_m = 1.2\n"
        ));
    }
    text.push_str(&format!(
        "\n[[terrain.features]]\nkind = \"ditch\"\naxis_m = [[{0}, -20.0], [{0}, 30.0]]\ndepth_m = 0.3\nbottom_width_m = 0.4\nside_slope_h_per_v = 3.0\n",
        0.5 * length_m
    ));
    boomsim::scenario::from_text("bench-plan.toml", &text, &[]).expect("the bench scenario")
}

fn peak_rss_mib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn main() {
    let length_m: f64 = std::env::var("BENCH_PLAN_LENGTH_M")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(200.0);
    let goal = match std::env::var("BENCH_PLAN_GOAL").as_deref() {
        Ok("max-margin") => Goal::MaxMargin,
        Ok("weighted") => Goal::Weighted,
        _ => Goal::MinEnergy,
    };
    let sc = scenario(length_m);
    let settings = boomsim::scenario::plan::settings(&sc);
    let o = PlanOptions {
        goal,
        weight_margin_n: 1000.0,
        stage_m: 0.5,
        constraints: Constraints {
            min_margin_m: 0.3,
            min_longitudinal_margin: None,
            envelope: Envelope::default(),
        },
        lattice: "theta1=3.85,theta3=0.95".into(),
        rates: settings.rates,
        margins: Default::default(),
        refine_sweeps: std::env::var("BENCH_PLAN_REFINE")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(0),
        // The bench measures the sizes it is given: no work bound.
        max_stage_poses: u64::MAX,
        progress: false,
    };
    let t = Instant::now();
    let p = plan::plan_scenario(&sc, &o).expect("the bench plan");
    let total = t.elapsed().as_secs_f64();
    let tm = p.timings;
    println!(
        "plan {goal:?}: {} m, {} stages, lattice {} = {} poses, {} move offsets, moves up to {} stages, {} rayon threads",
        length_m,
        p.stages,
        p.lattice,
        p.lattice_poses,
        p.move_offsets,
        p.longest_move_stages,
        rayon::current_num_threads()
    );
    println!(
        "total {total:.2} s: footings {:.3} s, tire tables {:.3} s, posing {:.2} s, DP {:.2} s, refinement {:.2} s, verification {:.2} s",
        tm.footings_s, tm.tables_s, tm.posing_s, tm.dp_s, tm.refine_s, tm.verify_s
    );
    println!(
        "energy planned {:.1} kJ vs fixed {:.1} kJ; least margin planned {:.3} m vs fixed {:.3} m; verified {}",
        p.comparison.planned.energy_j / 1e3,
        p.comparison.fixed.energy_j / 1e3,
        p.comparison.planned.min_stability_margin_m.value,
        p.comparison.fixed.min_stability_margin_m.value,
        p.verification.ok
    );
    if let Some(m) = peak_rss_mib() {
        println!("peak resident memory {m:.1} MiB");
    }
}
