//! The quasi-static solve against the static one, per pose: `cargo bench --bench dynamics`.
//!
//! The swing-stop preset's machine, 2000 states of its motion profile (every rate and
//! acceleration the swing has), solved by `physics::solve_state` in the static mode and in the
//! quasi-static mode (the same states; the static mode ignores their rates). Prints the median
//! and the best of several runs of each, per pose, and their ratio (the target: at most 2).
//! Single thread, plain `Instant` timing.

use std::hint::black_box;
use std::time::Instant;

use boomsim::physics::dynamics::DynamicsMode;
use boomsim::physics::solve_state;

const POSES: usize = 2000;
const RUNS: usize = 7;

fn main() {
    let sc = boomsim::scenario::load("swing-stop", &[]).expect("the swing-stop preset loads");
    let end_s = sc.animation.duration_s();
    let states: Vec<_> = (0..POSES)
        .map(|i| sc.animation.state_at(end_s * i as f64 / (POSES - 1) as f64))
        .collect();
    let mut per_mode = Vec::new();
    for mode in [DynamicsMode::Static, DynamicsMode::QuasiStatic] {
        let mut machine = sc.machine.clone();
        machine.options.dynamics = mode;
        let mut times_us = Vec::with_capacity(RUNS);
        for _ in 0..RUNS {
            let t = Instant::now();
            let mut sink = 0.0;
            for s in &states {
                let r = solve_state(&machine, s).expect("every state of the swing solves");
                sink += r.wheels[0].normal_load_n;
            }
            black_box(sink);
            times_us.push(t.elapsed().as_secs_f64() * 1e6 / POSES as f64);
        }
        times_us.sort_by(f64::total_cmp);
        let (median, best) = (times_us[RUNS / 2], times_us[0]);
        println!(
            "{:<13} {:>8.2} us/pose median, {:>8.2} us/pose best ({POSES} poses, {RUNS} runs)",
            mode.name(),
            median,
            best
        );
        per_mode.push(median);
    }
    println!(
        "quasi-static / static: {:.2} (median over median; target at most 2)",
        per_mode[1] / per_mode[0]
    );
}
