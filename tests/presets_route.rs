//! The route presets (docs/terrain.md, "The route presets"): `right-of-way` lifts a wheel
//! during the boom swing at its set-up place and not before, after crossing the ditch and the
//! clay patch; `second-pass`'s second lap costs less on the same stretch than its first, in
//! the first lap's ruts.

use boomsim::events::{EventDetector, EventKind};
use boomsim::physics::terrain::drive::{step_distances_m, Drive, DriveStep, Driver, RUT_CELL_M};
use boomsim::physics::terrain::features::Feature;
use boomsim::physics::terrain::ruts::RutField;
use boomsim::physics::terrain::{Surface, Terrain};
use boomsim::physics::WheelId;
use boomsim::report::drive::route_of;
use boomsim::scenario::{load, Scenario};
use glam::DVec3;

/// One step of a preset's story: the drive along the route, then (`standing`) the truck at
/// the route's end while the animation runs on, as the render's frames step it.
struct Beat {
    route_distance_m: f64,
    time_s: f64,
    standing: bool,
    soils: [String; 4],
    events: Vec<(EventKind, Option<&'static str>)>,
    loads_n: [f64; 4],
    rolling_resistance_n: f64,
    compaction_resistance_n: f64,
    rut_depth_m: [f64; 4],
    ground_offset_m: [f64; 4],
    ground_points_in_world: [DVec3; 4],
    position_in_world: DVec3,
    theta1_rad: f64,
}

fn beat(s: &DriveStep<'_>, standing: bool, detector: &mut EventDetector) -> Beat {
    let events = detector.step(s.index, s.time_s, &s.result);
    Beat {
        route_distance_m: s.route_distance_m,
        time_s: s.time_s,
        standing,
        soils: s.wheels.each_ref().map(|w| w.soil.name.clone()),
        events: events.iter().map(|e| (e.kind, e.wheel)).collect(),
        loads_n: s.result.wheels.each_ref().map(|w| w.normal_load_n),
        rolling_resistance_n: s.result.total_rolling_resistance_n,
        compaction_resistance_n: s
            .result
            .wheels
            .iter()
            .map(|w| w.tire.compaction_resistance_n)
            .sum(),
        rut_depth_m: s.wheels.each_ref().map(|w| w.pass.rut_depth_m),
        ground_offset_m: s.wheels.each_ref().map(|w| w.ground_offset_m),
        ground_points_in_world: s.wheels.each_ref().map(|w| w.ground_point_in_world),
        position_in_world: s.position_in_world,
        theta1_rad: s.result.pose.theta1_rad,
    }
}

/// Drives `sc`'s route at `step_m`, then stands at its end at `dt_s` steps up to the end of
/// the animation; every step through the event detector.
fn story(sc: &Scenario, step_m: f64, dt_s: f64) -> Vec<Beat> {
    let route = route_of(sc).unwrap();
    let flat = Terrain::default();
    let surface = sc.terrain.as_deref().unwrap_or(&flat);
    let state_at = |t: f64| sc.animation.state_at(t);
    let d = Drive {
        machine: &sc.machine,
        surface,
        soil_map: sc.soil_map.as_deref(),
        route: &route,
        start_time_s: sc.route.as_ref().unwrap().start_time_s,
        state_at: &state_at,
    };
    let mut ruts = RutField::new(RUT_CELL_M).unwrap();
    let mut driver = Driver::new(d).unwrap();
    let mut detector = EventDetector::new(sc.safety.margin_threshold_m());
    let mut out = Vec::new();
    let mut t_s = 0.0;
    for s in step_distances_m(step_m, route.length_m()) {
        t_s = d.start_time_s + route.time_at_s(s).unwrap();
        let step = driver.step_at(s, t_s, &mut ruts).unwrap();
        out.push(beat(&step, false, &mut detector));
    }
    let end = route.length_m();
    while t_s < sc.animation.duration_s() {
        t_s = (t_s + dt_s).min(sc.animation.duration_s());
        let step = driver.step_at(end, t_s, &mut ruts).unwrap();
        out.push(beat(&step, true, &mut detector));
    }
    out
}

/// The soils a wheel meets along the drive, in order, repeats collapsed.
fn soils_met(beats: &[Beat], wheel: usize) -> Vec<String> {
    let mut met: Vec<String> = Vec::new();
    for b in beats.iter().filter(|b| !b.standing) {
        if met.last() != Some(&b.soils[wheel]) {
            met.push(b.soils[wheel].clone());
        }
    }
    met
}

#[test]
fn right_of_way_lifts_a_wheel_in_the_swing_at_the_set_up_place_and_not_before() {
    let sc = load("right-of-way", &[]).unwrap();
    let beats = story(&sc, 0.05, 0.05);
    let lifts = |b: &Beat| {
        b.events
            .iter()
            .filter(|e| e.0 == EventKind::LiftOff)
            .map(|e| e.1)
            .collect::<Vec<_>>()
    };
    // Nothing lifts, tips or sticks fast during the drive: every wheel carries load.
    for b in beats.iter().filter(|b| !b.standing) {
        assert!(
            b.loads_n.iter().all(|&w| w > 0.0),
            "a wheel unloaded while driving, at {} m: {:?}",
            b.route_distance_m,
            b.loads_n
        );
        assert!(lifts(b).is_empty(), "lift-off at {} m", b.route_distance_m);
        assert!(
            !b.events
                .iter()
                .any(|e| matches!(e.0, EventKind::Rollover | EventKind::Immobilised)),
            "at {} m: {:?}",
            b.route_distance_m,
            b.events
        );
    }
    // The first lift-off: standing at the route's end, the boom part way round its swing.
    let first = beats
        .iter()
        .position(|b| !lifts(b).is_empty())
        .expect("no wheel lifts off in right-of-way");
    let b = &beats[first];
    assert!(b.standing, "the first lift-off is not at the set-up place");
    let swing_end_rad = sc.animation.pose_at(sc.animation.duration_s()).theta1_rad;
    assert!(
        b.theta1_rad > 0.1 && b.theta1_rad < swing_end_rad,
        "lift-off at theta1 {} rad, outside the swing to {swing_end_rad} rad",
        b.theta1_rad
    );
    // Standing there before it (setting up, the boom extending over the cab, the swing
    // starting), every wheel carried load.
    for b in beats[..first].iter().filter(|b| b.standing) {
        assert!(
            b.loads_n.iter().all(|&w| w > 0.0),
            "at {} s: {:?}",
            b.time_s,
            b.loads_n
        );
    }
    // The wheel that lifts is the one over the ditch edge: its ground is below the field's
    // plane (the ditch's side slope); the others stand on the field.
    let wheel = lifts(b)[0].unwrap();
    let i = WheelId::ALL.iter().position(|w| w.name() == wheel).unwrap();
    let terrain = sc.terrain.as_deref().unwrap();
    let field = Terrain {
        grid: None,
        features: terrain
            .features
            .iter()
            .filter(|f| matches!(f, Feature::Plane { .. }))
            .cloned()
            .collect(),
    };
    let below_field = |p: DVec3| field.elevation_m(p.truncate()) - p.z;
    let depth: Vec<f64> = b
        .ground_points_in_world
        .iter()
        .map(|&p| below_field(p))
        .collect();
    assert!(depth[i] > 0.02, "{wheel} is not over the ditch: {depth:?}");
    for (k, d) in depth.iter().enumerate().filter(|(k, _)| *k != i) {
        assert!(
            d.abs() < 1e-9,
            "{} is in the ditch too: {d}",
            WheelId::ALL[k].name()
        );
    }
    // The warp: a quarter of that wheel's drop, below the fitted plane (its diagonal partner
    // equally so, the other two above it).
    let e = b.ground_offset_m;
    assert!(
        (e[i] + depth[i] / 4.0).abs() < 0.01 * depth[i],
        "{wheel} offset {e:?}, drop {}",
        depth[i]
    );
    // On the way it crossed the ditch (both front wheels down in it, within 0.1 m of its
    // 0.4 m bottom) and the wet clay patch, leaving the track.
    let ditch_m = terrain
        .features
        .iter()
        .find_map(|f| match f {
            Feature::Ditch { depth_m, .. } => Some(*depth_m),
            _ => None,
        })
        .unwrap();
    for w in [0, 1] {
        let deepest = beats
            .iter()
            .filter(|b| !b.standing)
            .map(|b| below_field(b.ground_points_in_world[w]))
            .fold(0.0, f64::max);
        assert!(deepest > ditch_m - 0.1, "wheel {w} deepest {deepest} m");
    }
    for w in 0..4 {
        assert_eq!(
            soils_met(&beats, w),
            [
                "lete-sand",
                "medium-mineral",
                "clayey-soil-55",
                "medium-mineral"
            ],
            "wheel {w}"
        );
    }
}

#[test]
fn second_pass_costs_less_in_the_first_laps_ruts() {
    let sc = load("second-pass", &[]).unwrap();
    let beats = story(&sc, 0.05, 0.5);
    let half_m = route_of(&sc).unwrap().length_m() / 2.0;
    // The stretch: the straight south leg with all four wheels on the soft patch, rear axle
    // at x = 8 to 14 m (the patch is x = 6 to 20 m, the wheelbase 4.19 m).
    let on_stretch = |b: &&Beat| {
        !b.standing
            && b.position_in_world.y.abs() < 1e-6
            && (8.0..=14.0).contains(&b.position_in_world.x)
    };
    let lap1: Vec<&Beat> = beats
        .iter()
        .filter(on_stretch)
        .filter(|b| b.route_distance_m < half_m)
        .collect();
    let lap2: Vec<&Beat> = beats
        .iter()
        .filter(on_stretch)
        .filter(|b| b.route_distance_m > half_m)
        .collect();
    assert!(
        lap1.len() > 100 && lap2.len() > 100,
        "{} {}",
        lap1.len(),
        lap2.len()
    );
    for b in lap1.iter().chain(&lap2) {
        assert!(
            b.soils.iter().all(|s| s == "rubicon-sandy-loam"),
            "{:?}",
            b.soils
        );
    }
    let mean = |v: &[&Beat], f: &dyn Fn(&Beat) -> f64| {
        v.iter().map(|b| f(b)).sum::<f64>() / v.len() as f64
    };
    let rx1 = mean(&lap1, &|b| b.rolling_resistance_n);
    let rx2 = mean(&lap2, &|b| b.rolling_resistance_n);
    let rc1 = mean(&lap1, &|b| b.compaction_resistance_n);
    let rc2 = mean(&lap2, &|b| b.compaction_resistance_n);
    assert!(rx2 < rx1, "lap 2 {rx2} N, lap 1 {rx1} N");
    assert!(rc1 > 0.0);
    // Same loads on the same ground (a plane, the boom stowed) ...
    let loads = lap1[0].loads_n;
    for b in lap1.iter().chain(&lap2) {
        for (w, l) in b.loads_n.iter().zip(loads) {
            assert!((w - l).abs() <= 1e-9 * l, "{:?} vs {loads:?}", b.loads_n);
        }
    }
    // ... so lap 2 compacts nothing, rides in ruts, and saves exactly lap 1's compaction
    // (flexing is unchanged; bulldozing is off).
    assert!(
        rc2 <= 1e-9 * rc1,
        "lap 2 compaction {rc2} N (lap 1 {rc1} N)"
    );
    for b in &lap2 {
        assert!(
            b.rut_depth_m.iter().all(|&z| z > 0.0),
            "{:?}",
            b.rut_depth_m
        );
    }
    let saved = rx1 - rx2;
    assert!(
        (saved - (rc1 - rc2)).abs() <= 1e-9 * rx1,
        "saved {saved} N, compaction {rc1} - {rc2} N"
    );
}

/// `drive_to` solves batches of steps in parallel and applies the rut rule in order: its
/// steps and ruts are those of the stepper made one step at a time, bit for bit, over several
/// batches, with the rear wheels in the front wheels' ruts and a second lap in the first's.
#[test]
fn the_parallel_drive_equals_the_sequential_stepper() {
    use boomsim::physics::terrain::drive::{drive_collect, BATCH_STEPS};
    for name in ["right-of-way", "second-pass"] {
        let sc = load(name, &[]).unwrap();
        let route = route_of(&sc).unwrap();
        let flat = Terrain::default();
        let state_at = |t: f64| sc.animation.state_at(t);
        let d = Drive {
            machine: &sc.machine,
            surface: sc.terrain.as_deref().unwrap_or(&flat),
            soil_map: sc.soil_map.as_deref(),
            route: &route,
            start_time_s: sc.route.as_ref().unwrap().start_time_s,
            state_at: &state_at,
        };
        let step_m = 0.04;
        let mut ruts_par = RutField::new(RUT_CELL_M).unwrap();
        let parallel = drive_collect(&d, step_m, &mut ruts_par).unwrap();
        assert!(
            parallel.len() > 3 * BATCH_STEPS,
            "{name}: {}",
            parallel.len()
        );
        let mut ruts_seq = RutField::new(RUT_CELL_M).unwrap();
        let mut driver = Driver::new(d).unwrap();
        for (k, s) in step_distances_m(step_m, route.length_m()).enumerate() {
            let t = d.start_time_s + route.time_at_s(s).unwrap();
            let one = driver.step_at(s, t, &mut ruts_seq).unwrap();
            assert_eq!(one, parallel[k], "{name}: step {k} at {s} m");
        }
        assert_eq!(driver.steps(), parallel.len());
        driver.finish(&mut ruts_seq);
        assert!(ruts_seq == ruts_par, "{name}: the ruts differ");
        assert!(ruts_par.tile_count() > 0);
    }
}
