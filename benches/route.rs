//! Route kinematics and the rut update per route step: `cargo bench --bench route`.
//!
//! A route of about 1 km (four straights, three corners of 10 m radius) over a rolling analytic
//! surface, driven at 1 cm steps by the reference truck's four wheels (front singles 11 kN,
//! rear duals 23 kN, solved once on the medium soil). Per step: `pose_at`, the four ground
//! points, and per wheel its footprint, the release of its held stamps, the mean rut depth
//! over the footprint and the multi-pass rule. The tire solve and statics are not in it (they
//! are not part of this cost). Prints the median and the best of several runs of each variant:
//! the kinematics alone, a first pass over virgin ground (it allocates the tiles), and a second
//! pass over the ruts of the first.
//!
//! Then the whole drive loop (statics, tires and ruts: `drive::drive_to`) on the route of
//! `tests/drive.rs`'s timing test: 1 km of laps of a rounded square on the terrain demo (its
//! grid, ditch, soil map and boom keyframes), wall clock, with rayon's threads (set
//! `RAYON_NUM_THREADS`) and one step at a time (`Driver::step_at`, the same steps).

use std::hint::black_box;
use std::time::Instant;

use boomsim::physics::model::ModelOptions;
use boomsim::physics::reference::{medium_mineral_soil, tire_225_70r19_5};
use boomsim::physics::terra::{solve_tire, TireState};
use boomsim::physics::terrain::route::{wheel_ground_points, Route};
use boomsim::physics::terrain::ruts::{pass_over_rut, Footprint, RutField, WheelTrack};
use boomsim::physics::terrain::Surface;
use glam::DVec2;

use boomsim::physics::terrain::drive::{drive_to, step_distances_m, Drive, DriveError, Driver};

const STEP_M: f64 = 0.01;
const CELL_M: f64 = 0.02;
const RUNS: usize = 5;

struct Rolling;

impl Surface for Rolling {
    fn elevation_m(&self, at: DVec2) -> f64 {
        0.3 * (at.x / 13.0).sin() + 0.2 * (at.y / 7.0).cos()
    }
}

struct Truck {
    contacts: [DVec2; 4],
    states: [TireState; 4],
}

fn truck() -> Truck {
    let soil = medium_mineral_soil();
    let solve = |front: bool, load_n: f64| {
        solve_tire(
            &tire_225_70r19_5(front),
            &soil,
            load_n,
            &ModelOptions::default(),
            1.0,
        )
        .expect("the reference tire solves on the medium soil")
    };
    let (front, rear) = (solve(true, 11e3), solve(false, 23e3));
    let (wheelbase, half_track) = (3.9, 0.95);
    Truck {
        contacts: [
            DVec2::new(wheelbase, half_track),
            DVec2::new(wheelbase, -half_track),
            DVec2::new(0.0, half_track),
            DVec2::new(0.0, -half_track),
        ],
        states: [front.clone(), front, rear.clone(), rear],
    }
}

fn stations(route: &Route) -> impl Iterator<Item = f64> + '_ {
    let n = (route.length_m() / STEP_M).round() as usize;
    (0..=n).map(move |k| route.length_m() * (k as f64 / n as f64))
}

/// pose_at and the four ground points only.
fn kinematics(route: &Route, truck: &Truck) -> usize {
    let mut steps = 0;
    for s in stations(route) {
        let pose = route.pose_at(s).expect("on the route");
        let ground = wheel_ground_points(pose, &truck.contacts, &Rolling).expect("on the surface");
        black_box(ground);
        steps += 1;
    }
    steps
}

/// One pass: kinematics, footprints, held stamps, mean rut depth, multi-pass rule.
fn pass(route: &Route, truck: &Truck, field: &mut RutField) -> (usize, f64) {
    let soil = medium_mineral_soil();
    let mut tracks: [WheelTrack; 4] = Default::default();
    let (mut steps, mut compaction_j) = (0, 0.0);
    for s in stations(route) {
        let pose = route.pose_at(s).expect("on the route");
        let ground = wheel_ground_points(pose, &truck.contacts, &Rolling).expect("on the surface");
        for w in 0..4 {
            let state = &truck.states[w];
            let fp = Footprint::of_tire(ground[w].truncate(), pose.heading_rad, state)
                .expect("a valid footprint");
            tracks[w].release(field, &fp);
            let rut = pass_over_rut(state, &soil, field.mean_depth_m(&fp)).expect("a valid pass");
            tracks[w]
                .hold(fp, state.sinkage_m)
                .expect("a valid sinkage");
            compaction_j += rut.compaction_resistance_n * STEP_M;
        }
        steps += 1;
    }
    for track in &mut tracks {
        track.flush(field);
    }
    (steps, compaction_j)
}

fn report(name: &str, seconds: &mut [f64], steps: usize) {
    seconds.sort_by(f64::total_cmp);
    let median = seconds[seconds.len() / 2];
    let best = seconds[0];
    println!(
        "{name:<28} {steps} steps: median {:.1} ms ({:.3e} steps/s, {:.0} ns/step), best {:.1} ms ({:.3e} steps/s)",
        median * 1e3,
        steps as f64 / median,
        median * 1e9 / steps as f64,
        best * 1e3,
        steps as f64 / best,
    );
}

fn main() {
    let waypoints = [
        DVec2::new(0.0, 0.0),
        DVec2::new(300.0, 0.0),
        DVec2::new(500.0, 100.0),
        DVec2::new(800.0, 100.0),
        DVec2::new(950.0, 0.0),
    ];
    let route = Route::new(&waypoints, 10.0, 2.0).expect("a valid route");
    let truck = truck();
    println!(
        "route {:.1} m at {STEP_M} m steps, rut cells {CELL_M} m",
        route.length_m()
    );

    let mut t = Vec::new();
    let mut steps = 0;
    for _ in 0..RUNS {
        let start = Instant::now();
        steps = black_box(kinematics(&route, &truck));
        t.push(start.elapsed().as_secs_f64());
    }
    report("kinematics (pose + ground)", &mut t, steps);

    let (mut first, mut second) = (Vec::new(), Vec::new());
    let mut field = RutField::new(CELL_M).expect("a valid cell size");
    let (mut work_first, mut work_second) = (0.0, 0.0);
    for _ in 0..RUNS {
        field = RutField::new(CELL_M).expect("a valid cell size");
        let start = Instant::now();
        let (n, work) = pass(&route, &truck, &mut field);
        first.push(start.elapsed().as_secs_f64());
        let start = Instant::now();
        let (_, work2) = pass(&route, &truck, &mut field);
        second.push(start.elapsed().as_secs_f64());
        (steps, work_first, work_second) = (n, work, work2);
    }
    report("first pass (virgin, allocs)", &mut first, steps);
    report("second pass (in the ruts)", &mut second, steps);
    println!(
        "rut field: {} tiles, {:.1} MB; compaction work first pass {:.1} kJ, second {:.1} kJ",
        field.tile_count(),
        field.allocated_bytes() as f64 / 1e6,
        work_first / 1e3,
        work_second / 1e3,
    );
    drive_loop();
}

/// The whole drive loop on the terrain demo, parallel and one step at a time.
fn drive_loop() {
    let sc = boomsim::scenario::load("assets/scenarios/terrain-demo.toml", &[])
        .expect("the terrain demo loads (run from the crate root)");
    let terrain = sc.terrain.as_deref().expect("the demo has a terrain");
    let lap = [(12.0, 12.0), (52.0, 12.0), (52.0, 52.0), (12.0, 52.0)];
    let waypoints: Vec<DVec2> = (0..8 * 4 + 1).map(|i| DVec2::from(lap[i % 4])).collect();
    let route = Route::new(&waypoints, 6.0, 1.5).expect("a valid route");
    let state_at = |t: f64| sc.animation.state_at(t);
    let d = Drive {
        machine: &sc.machine,
        surface: terrain,
        soil_map: sc.soil_map.as_deref(),
        route: &route,
        start_time_s: 2.0,
        state_at: &state_at,
    };
    let (step_m, end_m) = (0.01, 1000.0);
    println!(
        "drive loop: {end_m} m of the terrain demo at {step_m} m, {} rayon threads",
        rayon::current_num_threads()
    );
    let (mut par, mut seq) = (Vec::new(), Vec::new());
    let (mut par_cpu, mut par_main_cpu, mut seq_cpu) = (Vec::new(), Vec::new(), Vec::new());
    let mut steps = 0;
    for _ in 0..3 {
        let mut ruts = RutField::new(CELL_M).expect("a valid cell size");
        let (start, cpu, main_cpu) = (Instant::now(), cpu_s(PROCESS), cpu_s(THREAD));
        steps = drive_to(&d, step_m, end_m, &mut ruts, |s| {
            black_box(s.result.total_rolling_resistance_n);
            Ok::<(), DriveError>(())
        })
        .expect("the demo drives");
        par.push(start.elapsed().as_secs_f64());
        par_cpu.push(cpu_s(PROCESS) - cpu);
        par_main_cpu.push(cpu_s(THREAD) - main_cpu);

        let mut ruts = RutField::new(CELL_M).expect("a valid cell size");
        let (start, cpu) = (Instant::now(), cpu_s(THREAD));
        let mut driver = Driver::new(d).expect("a valid start");
        for s in step_distances_m(step_m, end_m) {
            let t = d.start_time_s + route.time_at_s(s).expect("on the route");
            let step = driver.step_at(s, t, &mut ruts).expect("the demo drives");
            black_box(step.result.total_rolling_resistance_n);
        }
        driver.finish(&mut ruts);
        seq.push(start.elapsed().as_secs_f64());
        seq_cpu.push(cpu_s(THREAD) - cpu);
    }
    println!("wall clock (shared machine: see the load average):");
    report("drive_to (parallel batches)", &mut par, steps);
    report("Driver::step_at (one thread)", &mut seq, steps);
    println!("CPU time (not counting other processes' load):");
    report("drive_to, all threads", &mut par_cpu, steps);
    report("drive_to, calling thread", &mut par_main_cpu, steps);
    report("Driver::step_at", &mut seq_cpu, steps);
    par_cpu.sort_by(f64::total_cmp);
    par_main_cpu.sort_by(f64::total_cmp);
    let cores = 2.0;
    let bound_s = (par_cpu[1] / cores).max(par_main_cpu[1]);
    println!(
        "on {cores} idle cores drive_to would take at least max(all CPU / {cores}, the calling thread's CPU) = {:.1} ms: {:.3e} steps/s",
        bound_s * 1e3,
        steps as f64 / bound_s
    );
}

const PROCESS: libc::clockid_t = libc::CLOCK_PROCESS_CPUTIME_ID;
const THREAD: libc::clockid_t = libc::CLOCK_THREAD_CPUTIME_ID;

/// CPU time of this process or thread (s).
fn cpu_s(clock: libc::clockid_t) -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec, which lives on this stack frame.
    unsafe { libc::clock_gettime(clock, &mut ts) };
    ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64
}
