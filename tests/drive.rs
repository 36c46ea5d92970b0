//! Driving a route (docs/terrain.md, "Driving a route"): the drive loop against the slope
//! shorthand on a planar terrain, a second pass in the first pass's ruts, the terrain demo end
//! to end, and `solve --at-m` against the drive's record.

mod cli_support;

use boomsim::output::columns::CsvColumns;
use boomsim::physics::dynamics::profile::PoseState;
use boomsim::physics::terrain::drive::{drive_collect, Drive, DriveStep, RUT_CELL_M};
use boomsim::physics::terrain::features::Feature;
use boomsim::physics::terrain::route::Route;
use boomsim::physics::terrain::ruts::RutField;
use boomsim::physics::terrain::{Surface, Terrain};
use boomsim::physics::{solve_pose, Ground, PoseResult};
use boomsim::report::drive::{drive_scenario_collect, solve_at};
use boomsim::report::ensure_finite;
use boomsim::scenario::{load, Scenario};
use cli_support::boomsim;
use glam::DVec2;

const DEMO: &str = "assets/scenarios/terrain-demo.toml";

fn paper() -> Scenario {
    load("paper-fig4", &[]).unwrap()
}

/// `|a - b| <= 1e-9 |b|`, with `scale` standing in for `|b|` where that is near 0.
fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(scale)
}

/// A straight route along `heading_rad` on a plane rising `grade` along it and `cross_slope`
/// to its left.
fn planar(heading_rad: f64, grade: f64, cross_slope: f64) -> (Terrain, Route) {
    let start = DVec2::new(5.0, -3.0);
    let plane = Feature::Plane {
        origin_m: DVec2::new(1.0, 2.0),
        elevation_m: 0.7,
        heading_rad,
        grade,
        cross_slope,
    };
    let terrain = Terrain {
        grid: None,
        features: vec![plane],
    };
    let end = start + 12.0 * DVec2::from_angle(heading_rad);
    (terrain, Route::new(&[start, end], 0.0, 1.5).unwrap())
}

fn steps<'a>(
    sc: &'a Scenario,
    surface: &'a dyn Surface,
    route: &'a Route,
    state_at: &'a (dyn Fn(f64) -> PoseState + Sync),
    ruts: &mut RutField,
) -> Vec<DriveStep<'a>> {
    let d = Drive {
        machine: &sc.machine,
        surface,
        soil_map: None,
        route,
        start_time_s: 3.0,
        state_at,
    };
    drive_collect(&d, 0.25, ruts).unwrap()
}

fn assert_same_statics(got: &PoseResult, want: &PoseResult, at_m: f64) {
    let w = want.normal_weight_n;
    assert!(close(got.normal_weight_n, w, 1.0), "{at_m} m");
    for (g, e) in got.wheels.iter().zip(&want.wheels) {
        let name = e.id.name();
        assert!(
            close(g.normal_load_n, e.normal_load_n, 1e-6 * w),
            "{name} at {at_m} m: {} vs {}",
            g.normal_load_n,
            e.normal_load_n
        );
        assert!(
            close(g.compression_m, e.compression_m, 1e-9),
            "{name} at {at_m} m"
        );
        assert_eq!(g.in_contact, e.in_contact, "{name} at {at_m} m");
    }
    let (gm, em) = (got.stability.margin_m, want.stability.margin_m);
    assert!(close(gm, em, 1e-3), "margin at {at_m} m: {gm} vs {em}");
    assert_eq!(got.rollover, want.rollover);
}

#[test]
fn a_planar_terrain_gives_the_slope_shorthand_at_every_step() {
    let sc = paper();
    let pose_at = |t: f64| {
        // The boom swings and reaches out along the drive, so every step differs.
        let mut p = sc.pose;
        p.theta1_rad = 0.2 * t;
        p
    };
    for (heading_rad, grade, cross_slope) in [(0.3, 0.06, 0.04), (2.5, -0.05, -0.08)] {
        let (terrain, route) = planar(heading_rad, grade, cross_slope);
        let mut ruts = RutField::new(RUT_CELL_M).unwrap();
        let state_at = |t: f64| PoseState::at_rest(pose_at(t));
        let got = steps(&sc, &terrain, &route, &state_at, &mut ruts);
        assert_eq!(got.len(), 49, "12 m at 0.25 m: 0, 0.25, ..., 12");
        // The slope shorthand's angles for this plane, by hand: the plane normal in the
        // heading frame is (-grade, -cross_slope, 1); the truck's z axis after pitching by the
        // inclination and rolling by the side tilt is (-cos(roll) sin(pitch), sin(roll),
        // cos(roll) cos(pitch)). So tan(pitch) = grade, tan(roll) = -cross_slope cos(pitch).
        let inclination_rad = grade.atan();
        let side_tilt_rad = (-cross_slope * inclination_rad.cos()).atan();
        let mut machine = sc.machine.clone();
        machine.ground = Ground {
            side_tilt_rad,
            inclination_rad,
        };
        for s in &got {
            let d = s.route_distance_m;
            assert!(close(s.time_s, 3.0 + d / 1.5, 1.0), "time at {d} m");
            let want = solve_pose(&machine, &pose_at(s.time_s)).unwrap();
            assert_same_statics(&s.result, &want, d);
            assert!(close(
                s.result.ground.inclination_rad,
                inclination_rad,
                1e-9
            ));
            assert!(close(s.result.ground.side_tilt_rad, side_tilt_rad, 1e-9));
            let o = s.position_in_world;
            assert!(
                close(o.z, terrain.elevation_m(o.truncate()), 1.0),
                "z at {d} m"
            );
            for (i, g) in s.wheels.iter().enumerate() {
                assert!(g.ground_offset_m.abs() <= 1e-9, "warp on a plane at {d} m");
                let virgin = &want.wheels[i].tire;
                assert!(close(g.pass.virgin_sinkage_m, virgin.sinkage_m, 1e-6));
                // In virgin soil or in a front tire's rut: never more than the solve's.
                let rc = s.result.wheels[i].tire.compaction_resistance_n;
                assert!(
                    rc <= virgin.compaction_resistance_n * (1.0 + 1e-9),
                    "{i} at {d} m"
                );
            }
            // The front tires run on virgin soil (their own rut is held back).
            for i in 0..2 {
                let (g, e) = (&s.result.wheels[i].tire, &want.wheels[i].tire);
                assert!(close(
                    g.compaction_resistance_n,
                    e.compaction_resistance_n,
                    1e-6
                ));
            }
        }
    }
}

#[test]
fn a_second_pass_in_the_same_ruts_compacts_nothing_at_the_same_load() {
    let sc = load("soft-soil-traction", &[]).unwrap();
    let state_at = |_t: f64| PoseState::at_rest(sc.pose);
    let (terrain, route) = planar(0.0, 0.03, 0.0);
    let mut ruts = RutField::new(RUT_CELL_M).unwrap();
    let first = steps(&sc, &terrain, &route, &state_at, &mut ruts);
    let second = steps(&sc, &terrain, &route, &state_at, &mut ruts);
    assert_eq!(first.len(), second.len());
    let mut paid = 0.0;
    for (a, b) in first.iter().zip(&second) {
        for i in 0..4 {
            let (ta, tb) = (&a.result.wheels[i].tire, &b.result.wheels[i].tire);
            assert_eq!(ta.normal_load_n, tb.normal_load_n, "same load");
            assert!(ta.normal_load_n > 0.0);
            paid += ta.compaction_resistance_n;
            assert_eq!(
                tb.compaction_resistance_n, 0.0,
                "wheel {i}, {} m",
                b.route_distance_m
            );
            assert!(b.wheels[i].pass.in_rut);
            assert!(b.wheels[i].pass.rut_depth_m >= b.wheels[i].pass.virgin_sinkage_m);
            // Flexing is unchanged: the second pass's R_x is the first's less its compaction.
            let want = ta.rolling_resistance_n - ta.compaction_resistance_n;
            assert!(close(tb.rolling_resistance_n, want, 1e-9));
        }
        assert!(b.result.total_rolling_resistance_n < a.result.total_rolling_resistance_n);
    }
    assert!(paid > 0.0, "the first pass must compact something");
}

#[test]
fn the_terrain_demo_drives_end_to_end_with_finite_records() {
    let sc = load(DEMO, &[]).unwrap();
    let (records, summary) = drive_scenario_collect(&sc, 0.25).unwrap();
    let length_m = records.last().unwrap().route_distance_m;
    assert_eq!(records.len(), summary.steps);
    assert_eq!(records.len(), (length_m / 0.25).ceil() as usize + 1);
    let mut csv = CsvColumns::new();
    for r in &records {
        ensure_finite(r).unwrap();
        csv.lines(&r.csv_row()).unwrap();
    }
    // The story the demo tells: the ditch lifts a wheel off, the clay patch is its soil.
    assert!(
        !summary.lift_offs.is_empty(),
        "a wheel lifts off over the ditch"
    );
    let soils: Vec<&str> = records
        .iter()
        .flat_map(|r| r.ground.iter().map(|g| g.soil.as_str()))
        .collect();
    for soil in ["sandy-loam-15", "clayey-soil-55"] {
        assert!(
            soils.iter().any(|s| s.contains(soil)),
            "{soil} under a wheel"
        );
    }
    assert!(summary.energy_per_m_j > 0.0);
}

#[test]
fn solve_at_matches_the_drive_record_at_that_distance() {
    let sc = load(DEMO, &[]).unwrap();
    let (records, _) = drive_scenario_collect(&sc, 0.25).unwrap();
    let at = solve_at(&sc, 0.25, 35.0).unwrap();
    let rec = records.iter().find(|r| r.route_distance_m == 35.0).unwrap();
    let (a, b) = (
        serde_json::to_value(&at.solve).unwrap(),
        serde_json::to_value(&rec.solve).unwrap(),
    );
    assert_eq!(a, b);
    assert_eq!(at.ground, rec.ground);
    // And the command prints that record.
    let out = boomsim(&["solve", DEMO, "--at-m", "35", "--step-m", "0.25", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let printed: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(printed["route_distance_m"], 35.0);
    assert_eq!(printed["wheels"], b["wheels"]);
}

#[test]
fn solve_at_outside_the_route_or_without_one_is_refused() {
    let sc = load(DEMO, &[]).unwrap();
    let length = boomsim::report::drive::route_of(&sc).unwrap().length_m();
    let out = boomsim(&["solve", DEMO, "--at-m", "500"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("500 m is outside the route"), "{err}");
    assert!(err.contains(&format!("0 to {:.1}", length)[..8]), "{err}");
    let out = boomsim(&["solve", DEMO, "--at-m=-1"]);
    assert!(!out.status.success());
    let out = boomsim(&["solve", "paper-fig4", "--at-m", "3"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("has no [route]"),
        "{err}"
    );
}

/// The route benchmark for docs/terrain.md: 1 km at 1 cm steps on the demo terrain (laps of a
/// rounded square inside the field, so later laps run in the earlier laps' ruts), the whole
/// drive loop (statics, tires, ruts) and a split of where the time goes. Run optimised:
/// `CARGO_PROFILE_DEV_OPT_LEVEL=3 cargo test --test drive -- --ignored --nocapture`.
#[test]
#[ignore]
fn route_timing_one_km_at_one_cm() {
    use boomsim::physics::solve::{solve_pose_on, Footing, GroundPoints};
    use boomsim::physics::terrain::attitude;
    use boomsim::physics::terrain::drive::{drive_to, step_distances_m, DriveError};
    use boomsim::physics::terrain::route::wheel_ground_points;
    use boomsim::report::drive::DriveRecord;

    let sc = load(DEMO, &[]).unwrap();
    let terrain = sc.terrain.as_deref().unwrap();
    let lap = [(12.0, 12.0), (52.0, 12.0), (52.0, 52.0), (12.0, 52.0)];
    let waypoints: Vec<DVec2> = (0..8 * 4 + 1).map(|i| DVec2::from(lap[i % 4])).collect();
    let route = Route::new(&waypoints, 6.0, 1.5).unwrap();
    assert!(route.length_m() > 1000.0);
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
    // This thread's CPU time, so that other load on a shared machine does not count.
    struct Instant(f64);
    impl Instant {
        fn now() -> Instant {
            let mut ts = libc::timespec {
                tv_sec: 0,
                tv_nsec: 0,
            };
            // SAFETY: clock_gettime writes one timespec, which lives on this stack frame.
            unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
            Instant(ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64)
        }
    }
    let per_s = |n: usize, t: Instant| n as f64 / (Instant::now().0 - t.0);

    // drive_to solves on other threads too: its CPU time is the process's, and its wall clock
    // says what the threads gave together (on a shared machine, with the others' load).
    let process_cpu_s = || {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: clock_gettime writes one timespec, which lives on this stack frame.
        unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
        ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64
    };
    let (t, wall) = (process_cpu_s(), std::time::Instant::now());
    let mut ruts = RutField::new(RUT_CELL_M).unwrap();
    let n = drive_to(&d, step_m, end_m, &mut ruts, |_| Ok::<(), DriveError>(())).unwrap();
    let full = n as f64 / (process_cpu_s() - t);
    let full_wall = n as f64 / wall.elapsed().as_secs_f64();
    let tiles = ruts.tile_count();
    // The same steps one at a time on this thread.
    let t = Instant::now();
    let mut ruts = RutField::new(RUT_CELL_M).unwrap();
    let mut driver = boomsim::physics::terrain::drive::Driver::new(d).unwrap();
    for s in step_distances_m(step_m, end_m) {
        let time_s = d.start_time_s + route.time_at_s(s).unwrap();
        driver.step_at(s, time_s, &mut ruts).unwrap();
    }
    let one_thread = per_s(n, t);

    let t = process_cpu_s();
    let mut ruts = RutField::new(RUT_CELL_M).unwrap();
    let mut sink = 0.0;
    drive_to(&d, step_m, end_m, &mut ruts, |s| {
        sink += DriveRecord::new(s, &[]).solve.total_rolling_resistance_n;
        Ok::<(), DriveError>(())
    })
    .unwrap();
    let with_records = n as f64 / (process_cpu_s() - t);

    let contacts = sc.machine.wheels.each_ref().map(|w| w.contact_in_truck);
    let footing_at = |s: f64| {
        let p = route.pose_at(s).unwrap();
        let points = wheel_ground_points(p, &contacts, terrain).unwrap();
        (p, points)
    };
    let t = Instant::now();
    for s in step_distances_m(step_m, end_m) {
        sink += footing_at(s).1[0].z;
    }
    let kinematics = per_s(n, t);
    let t = Instant::now();
    for s in step_distances_m(step_m, end_m) {
        let (p, points) = footing_at(s);
        sink += attitude::fit(&points, p.heading_rad).unwrap().offset_m[0];
    }
    let fitted = per_s(n, t);
    let t = Instant::now();
    for s in step_distances_m(step_m, end_m) {
        let (p, points) = footing_at(s);
        let soil = [&sc.machine.soil; 4];
        let gp = GroundPoints {
            heading_rad: p.heading_rad,
            points_in_world: points,
        };
        let footing = Footing::on_terrain(gp, soil).unwrap();
        let pose = state_at(2.0 + s / 1.5).q;
        sink += solve_pose_on(&sc.machine, &pose, &footing)
            .unwrap()
            .normal_weight_n;
    }
    let solved = per_s(n, t);
    let t = Instant::now();
    for s in step_distances_m(step_m, end_m) {
        sink += solve_pose(&sc.machine, &state_at(2.0 + s / 1.5).q)
            .unwrap()
            .normal_weight_n;
    }
    let plane_solve = per_s(n, t);
    assert!(sink.is_finite());
    let us = |r: f64| 1e6 / r;
    println!(
        "route timing (CPU time): {n} steps over {end_m} m at {step_m} m, {tiles} rut tiles, {} rayon threads",
        rayon::current_num_threads()
    );
    println!(
        "  drive_to (statics, tires, ruts), all threads' CPU: {full:.0} steps/s ({:.2} us/step); wall clock {full_wall:.0} steps/s",
        us(full)
    );
    println!(
        "  + records (SolveRecord etc.), all threads' CPU:    {with_records:.0} steps/s ({:.2} us/step)",
        us(with_records)
    );
    println!(
        "  one step at a time (Driver::step_at), this thread: {one_thread:.0} steps/s ({:.2} us/step)",
        us(one_thread)
    );
    println!("  split, cumulative us/step (this thread): route + ground points {:.2}, + attitude fit {:.2}, + solve_pose_on {:.2}; ruts the rest of one step ({:.2})",
        us(kinematics), us(fitted), us(solved), us(one_thread) - us(solved));
    println!(
        "  solve_pose on the plane alone: {:.2} us/pose",
        us(plane_solve)
    );
}

#[test]
fn drive_and_figure_route_write_their_files() {
    let dir = std::env::temp_dir().join(format!("boomsim-drive-test-{}", std::process::id()));
    let out = dir.to_str().unwrap();
    let run = boomsim(&["drive", DEMO, "--step-m", "0.5", "--out", out]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let printed = String::from_utf8_lossy(&run.stdout);
    assert!(printed.contains("118 steps of 0.5 m"), "{printed}");
    // route.json: the events and the summary; the steps are route.csv's rows, one a metre
    // (the default record interval) and the route's end.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("route.json")).unwrap()).unwrap();
    let summary = &json["summary"];
    assert_eq!(summary["steps"], 118);
    assert_eq!(summary["record_every_m"], 1.0);
    let length_m = summary["route_length_m"].as_f64().unwrap();
    let rows = length_m.floor() as usize + 2;
    assert_eq!(summary["rows"], rows);
    let events = json["events"].as_array().unwrap();
    assert_eq!(events.len() as u64, summary["events"].as_u64().unwrap());
    assert!(!events.is_empty(), "the demo's lift-offs");
    for e in events {
        assert!(e["route_distance_m"].as_f64().unwrap() <= length_m, "{e}");
        assert!(e["kind"].is_string(), "{e}");
    }
    let csv = std::fs::read_to_string(dir.join("route.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    let col = header
        .split(',')
        .position(|c| c == "route_distance_m")
        .unwrap();
    let distances: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(col).unwrap().parse().unwrap())
        .collect();
    assert_eq!(distances.len(), rows);
    assert_eq!(&distances[..3], &[0.0, 1.0, 2.0]);
    assert_eq!(*distances.last().unwrap(), length_m);
    for column in [
        "route_distance_m",
        "position_z_m",
        "pitch_deg",
        "rear_left_rut_depth_before_m",
        "front_right_soil",
        "front_left_compaction_resistance_n",
    ] {
        assert!(header.split(',').any(|c| c == column), "{column}");
    }
    // Every step a row when the interval is the step.
    let every = boomsim(&[
        "drive",
        DEMO,
        "--step-m",
        "0.5",
        "--record-every-m",
        "0.5",
        "--out",
        out,
    ]);
    assert!(every.status.success());
    let csv = std::fs::read_to_string(dir.join("route.csv")).unwrap();
    assert_eq!(csv.lines().count(), 119);
    let figs = dir.join("figures");
    let fig = boomsim(&[
        "figure",
        "route",
        DEMO,
        "--step-m",
        "0.5",
        "--out",
        figs.to_str().unwrap(),
    ]);
    assert!(
        fig.status.success(),
        "{}",
        String::from_utf8_lossy(&fig.stderr)
    );
    for f in ["route.png", "route.svg"] {
        assert!(std::fs::metadata(figs.join(f)).unwrap().len() > 1000, "{f}");
    }
    let table = std::fs::read_to_string(figs.join("route.csv")).unwrap();
    assert!(table.starts_with("route_distance_m,front_left_ground_elevation_m,"));
    assert_eq!(table.lines().count(), 119, "every step drawn at 0.5 m");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The stepper a render uses makes the drive's own steps when given the drive's distances and
/// times, holds a footprint once while the truck stands, and refuses to go back.
#[test]
fn the_stepper_repeats_the_drive_and_stands_still_in_flat_memory() {
    use boomsim::physics::terrain::drive::{step_distances_m, DriveError, Driver};
    let sc = load(DEMO, &[]).unwrap();
    let route = boomsim::report::drive::route_of(&sc).unwrap();
    let terrain = sc.terrain.as_deref().unwrap();
    let state_at = |t: f64| sc.animation.state_at(t);
    let d = Drive {
        machine: &sc.machine,
        surface: terrain,
        soil_map: sc.soil_map.as_deref(),
        route: &route,
        start_time_s: 1.0,
        state_at: &state_at,
    };
    let step_m = 0.5;
    let mut ruts_a = RutField::new(RUT_CELL_M).unwrap();
    let want = drive_collect(&d, step_m, &mut ruts_a).unwrap();
    let mut ruts_b = RutField::new(RUT_CELL_M).unwrap();
    let mut driver = Driver::new(d).unwrap();
    for (k, s) in step_distances_m(step_m, route.length_m()).enumerate() {
        let t = d.start_time_s + route.time_at_s(s).unwrap();
        let got = driver.step_at(s, t, &mut ruts_b).unwrap();
        assert_eq!(got, want[k], "step {k} at {s} m");
    }
    let mut same = ruts_b.clone();
    driver.clone().finish(&mut same);
    assert!(same == ruts_a, "the stepper's ruts differ from the drive's");
    // Standing at the end with the boom still: the footprints do not pile up.
    let end = route.length_m();
    let t_end = d.start_time_s + route.time_at_s(end).unwrap();
    let first = driver.step_at(end, t_end + 100.0, &mut ruts_b).unwrap();
    let held = driver.held_footprints();
    for k in 0..50 {
        let again = driver
            .step_at(end, t_end + 100.0 + k as f64 * 0.01, &mut ruts_b)
            .unwrap();
        assert_eq!(again.result.wheels, first.result.wheels);
    }
    assert_eq!(driver.steps(), want.len() + 51);
    assert_eq!(driver.held_footprints(), held);
    let back = driver.step_at(end - 1.0, t_end + 200.0, &mut ruts_b);
    assert!(
        matches!(back, Err(DriveError::Backwards { .. })),
        "{back:?}"
    );
    let outside = driver.step_at(end + 1.0, t_end + 200.0, &mut ruts_b);
    assert!(
        matches!(outside, Err(DriveError::Outside { .. })),
        "{outside:?}"
    );
    driver.finish(&mut ruts_b);
}
