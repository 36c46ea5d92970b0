//! A truck driving a route in the quasi-static mode (docs/dynamics.md "Routes", MODEL.md 11.1
//! "Truck motion"): the inertial force of a constant-speed circle against the rigid-body hand
//! computation, the normal reactions carrying gravity and inertia, the static model's keys of a
//! quasi-static drive against a static drive, the speed sections' times, and the refusals of
//! bad speed sections and limits.

mod cli_support;

use boomsim::report::drive::{drive_scenario_collect, DriveRecord, DriveSummary};
use boomsim::scenario::{load, Scenario};
use cli_support::boomsim;

/// A circle of radius `R` m centred at (0, R), driven from the origin heading east (left
/// turns): four quarter corners whose arcs use up every straight.
fn circle_waypoints(r: f64) -> String {
    format!(
        "route.waypoints_m=[[0.0, 0.0], [{r}, 0.0], [{r}, {d}], [-{r}, {d}], [-{r}, 0.0], [0.0, 0.0]]",
        d = 2.0 * r
    )
}

fn scenario(sets: &[String]) -> Scenario {
    load("curve-at-speed", sets).unwrap_or_else(|e| panic!("{e}"))
}

/// The curve-at-speed truck on a circle of radius `r` at `v`, quick to reach its speed.
fn on_circle(r: f64, v: f64, extra: &[&str]) -> Scenario {
    let mut sets = vec![
        circle_waypoints(r),
        format!("route.corner_radius_m={r}"),
        format!("route.speed_m_per_s={v}"),
        "route.accel_m_per_s2=10.0".into(),
        "route.brake_m_per_s2=10.0".into(),
    ];
    sets.extend(extra.iter().map(|s| s.to_string()));
    scenario(&sets)
}

fn drive(sc: &Scenario, step_m: f64) -> (Vec<DriveRecord>, DriveSummary) {
    drive_scenario_collect(sc, step_m).unwrap_or_else(|e| panic!("{e}"))
}

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale
}

#[test]
fn a_truck_at_constant_speed_on_a_circle_carries_its_centripetal_force() {
    let (r, v) = (10.0, 3.0);
    let sc = on_circle(r, v, &[]);
    let (records, summary) = drive(&sc, 0.5);
    assert_eq!(summary.dynamics, "quasi-static");
    assert!(
        rel(summary.route_length_m, 2.0 * std::f64::consts::PI * r, 1.0) < 1e-9,
        "{}",
        summary.route_length_m
    );
    let omega = v / r;
    let mut cruising = 0;
    for rec in &records {
        let s = &rec.solve;
        if !(rec.route_accel_m_per_s2 == 0.0 && rec.route_speed_m_per_s == v) {
            continue;
        }
        cruising += 1;
        let m = s.mass_kg;
        let [x, y, _] = s.cog_m;
        // Every point of the rigid truck turns about the circle's centre (0, R) in the truck
        // frame at omega = v / R: the inertial force is -M a_cog, a_cog = -omega^2 (r_cog - C).
        let want = [m * omega * omega * x, m * omega * omega * (y - r), 0.0];
        let scale = m * v * v / r;
        for k in 0..3 {
            assert!(
                rel(s.inertial_force_n[k], want[k], scale) < 1e-9,
                "at {} m: inertial_force_n {:?}, want {want:?}",
                rec.route_distance_m,
                s.inertial_force_n
            );
        }
        // Left turn: the lateral inertial force points right, -m v^2 / R at the path (and
        // m omega^2 (R - y_cog) at the centre of gravity's own radius).
        assert!(rel(s.inertial_force_n[1], -m * v * v / r * (1.0 - y / r), scale) < 1e-9);
        assert!(rel(s.truck_acceleration_m_per_s2[1], v * v / r, 1.0) < 1e-15);
        assert!(rel(s.truck_angular_velocity_rad_per_s[2], omega, 1.0) < 1e-15);
        // Flat ground, no vertical motion: the wheels carry the weight alone.
        let loads: f64 = s.wheels.iter().map(|w| w.normal_load_n).sum();
        assert!(rel(loads, s.normal_weight_n, s.normal_weight_n) < 1e-9);
        // The margin of the moving truck differs from the static one.
        assert!(s.stability_margin_m != s.static_stability_margin_m);
    }
    assert!(cruising > 100, "{cruising} cruising steps");
}

#[test]
fn the_normal_reactions_carry_gravity_and_inertia_on_a_side_slope() {
    // The circle on a plane rising 8 % to the north: the fitted pitch changes with the heading,
    // so the route has a vertical curvature and the inertia a normal component.
    let plane = "terrain.features=[{kind = \"plane\", heading_deg = 90.0, grade_percent = 8.0}]";
    let sc = on_circle(10.0, 3.0, &[plane]);
    let (records, _) = drive(&sc, 0.5);
    let mut largest_normal_inertia_n: f64 = 0.0;
    for rec in &records {
        let s = &rec.solve;
        let loads: f64 = s.wheels.iter().map(|w| w.normal_load_n).sum();
        // N = -F_z = M g cos(roll) cos(pitch) - (inertial force)_z.
        let want = s.normal_weight_n - s.inertial_force_n[2];
        assert!(
            rel(loads, want, s.normal_weight_n) < 1e-9,
            "at {} m: loads {loads}, want {want}",
            rec.route_distance_m
        );
        let statics: f64 = s
            .wheels
            .iter()
            .map(|w| w.static_normal_load_n.unwrap())
            .sum();
        assert!(rel(statics, s.normal_weight_n, s.normal_weight_n) < 1e-9);
        largest_normal_inertia_n = largest_normal_inertia_n.max(s.inertial_force_n[2].abs());
    }
    assert!(
        largest_normal_inertia_n > 10.0,
        "{largest_normal_inertia_n}"
    );
}

#[test]
fn a_quasi_static_drive_keeps_the_static_drive_beside_it() {
    let quasi = scenario(&[]);
    let stat = scenario(&["dynamics.mode=static".into()]);
    let (q, qs) = drive(&quasi, 0.25);
    let (s, ss) = drive(&stat, 0.25);
    assert_eq!((qs.dynamics, ss.dynamics), ("quasi-static", "static"));
    assert_eq!(q.len(), s.len());
    let v = stat.spec.route.as_ref().unwrap().speed_m_per_s;
    for (a, b) in q.iter().zip(&s) {
        assert_eq!(a.route_distance_m, b.route_distance_m);
        // The static drive: one speed, t = s / v bit for bit, nothing inertial.
        assert_eq!(b.time_s, b.route_distance_m / v);
        assert_eq!((b.route_speed_m_per_s, b.route_accel_m_per_s2), (v, 0.0));
        assert_eq!(b.solve.inertial_force_n, [0.0; 3]);
        assert_eq!(
            b.solve.stability_margin_m,
            b.solve.static_stability_margin_m
        );
        // The quasi-static drive's static keys are the static drive's results.
        assert_eq!(
            a.solve.static_stability_margin_m,
            b.solve.stability_margin_m
        );
        assert_eq!(a.solve.static_rollover, b.solve.rollover);
        for (wa, wb) in a.solve.wheels.iter().zip(&b.solve.wheels) {
            assert_eq!(
                wa.static_normal_load_n,
                Some(wb.normal_load_n),
                "{}",
                wa.name
            );
            assert_eq!(wb.static_normal_load_n, Some(wb.normal_load_n));
        }
    }
    // Side by side in the summary: the static least margin is the static drive's.
    let (qm, qsm) = (
        qs.lowest_stability_margin_m.unwrap(),
        qs.lowest_static_stability_margin_m.unwrap(),
    );
    assert_eq!(
        qsm.value,
        ss.lowest_stability_margin_m.as_ref().unwrap().value
    );
    assert_eq!(
        ss.lowest_static_stability_margin_m,
        ss.lowest_stability_margin_m
    );
    // The corner taken at speed with the boom over the outside costs margin.
    assert!(qm.value < qsm.value - 0.1, "{} vs {}", qm.value, qsm.value);
    // The quasi-static truck starts and ends at rest, so it takes longer.
    assert!(qs.route_duration_s > ss.route_duration_s);
    assert_eq!(q[0].route_speed_m_per_s, 0.0);
    assert_eq!(q.last().unwrap().route_speed_m_per_s, 0.0);
}

#[test]
fn speed_sections_set_the_times_of_both_modes() {
    // 2 m/s from the start, 0.5 m/s from 10 m on, along the preset's route.
    let sections = "route.speeds=[{from_m = 10.0, speed_m_per_s = 0.5}]";
    let sets = |mode: &str| {
        vec![
            sections.to_string(),
            "route.speed_m_per_s=2.0".into(),
            format!("dynamics.mode={mode}"),
        ]
    };
    let (stepped, _) = drive(&scenario(&sets("static")), 0.5);
    for rec in &stepped {
        let s = rec.route_distance_m;
        let want = if s < 10.0 {
            s / 2.0
        } else {
            5.0 + (s - 10.0) / 0.5
        };
        assert!(
            rel(rec.time_s, want, 1.0) < 1e-12,
            "at {s} m: {}",
            rec.time_s
        );
        let v = if s < 10.0 { 2.0 } else { 0.5 };
        assert_eq!(rec.route_speed_m_per_s, v, "at {s} m");
    }
    // Ramped: the truck brakes at 3.4 m/s^2 ahead of the slower section and arrives at its
    // speed: v^2 = 0.25 + 2 b (10 - s) in the braking stretch (2 m/s is reached at 2 m).
    let (ramped, _) = drive(&scenario(&sets("quasi-static")), 0.25);
    let brake_from_m = 10.0 - (4.0 - 0.25) / (2.0 * 3.4);
    for rec in &ramped {
        let s = rec.route_distance_m;
        let v = rec.route_speed_m_per_s;
        if (10.0..20.0).contains(&s) {
            assert_eq!(v, 0.5, "at {s} m");
        } else if s > brake_from_m && s < 10.0 {
            assert_eq!(rec.route_accel_m_per_s2, -3.4, "at {s} m");
            assert!(
                rel(v * v, 0.25 + 2.0 * 3.4 * (10.0 - s), 1.0) < 1e-12,
                "at {s} m"
            );
        } else if s > 2.0 && s < brake_from_m {
            assert_eq!(v, 2.0, "at {s} m");
        }
    }
    let at_10 = ramped.iter().find(|r| r.route_distance_m == 10.0).unwrap();
    assert_eq!(at_10.route_speed_m_per_s, 0.5);
}

/// `boomsim drive curve-at-speed --set ...` fails; its stderr.
fn refused(sets: &[&str]) -> String {
    let mut args = vec![
        "drive",
        "curve-at-speed",
        "--out",
        "/nonexistent/never-written",
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    let out = boomsim(&args);
    assert!(!out.status.success(), "{sets:?} was accepted");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn bad_speed_sections_and_limits_are_refused_naming_the_field() {
    let e = refused(&["route.speeds=[{from_m = 50.0, speed_m_per_s = 1.0}]"]);
    assert!(
        e.contains("curve-at-speed")
            && e.contains("route.speeds[0].from_m")
            && e.contains("39.634 m long as driven"),
        "{e}"
    );
    let e = refused(&["route.speeds=[{from_m = 0.0, speed_m_per_s = 1.0}]"]);
    assert!(
        e.contains("route.speeds[0].from_m") && e.contains("above 0 m"),
        "{e}"
    );
    let e = refused(&[
        "route.speeds=[{from_m = 20.0, speed_m_per_s = 1.0}, {from_m = 15.0, speed_m_per_s = 2.0}]",
    ]);
    assert!(
        e.contains("route.speeds[1].from_m") && e.contains("increasing from_m"),
        "{e}"
    );
    let e = refused(&["route.speeds=[{from_m = 5.0, speed_m_per_s = 0.0}]"]);
    assert!(e.contains("route.speeds[0].speed_m_per_s"), "{e}");
    let e = refused(&["route.speeds=[{from_m = 5.0}]"]);
    assert!(e.contains("speed_m_per_s"), "{e}");
    for (field, bad) in [("accel_m_per_s2", "20.0"), ("brake_m_per_s2", "0.0")] {
        let e = refused(&[&format!("route.{field}={bad}")]);
        assert!(
            e.contains(&format!("route.{field}")) && e.contains("m/s^2"),
            "{field}: {e}"
        );
    }
}

#[test]
fn the_render_clock_follows_the_speed_profile() {
    use boomsim::output::job::{render_duration_s, route_distance_at_m};
    use boomsim::physics::terrain::drive::Drive;
    use boomsim::physics::terrain::Terrain;
    let sc = scenario(&["route.start_time_s=3.0".into()]);
    let route = boomsim::report::drive::route_of(&sc).unwrap();
    let state_at = |t: f64| sc.animation.state_at(t);
    let flat = Terrain::default();
    let d = Drive {
        machine: &sc.machine,
        surface: &flat,
        soil_map: None,
        route: &route,
        start_time_s: 3.0,
        state_at: &state_at,
    };
    // Standing before the start, then from rest at 1 m/s^2: s = t^2 / 2 up to 4 m/s at 8 m.
    assert_eq!(route_distance_at_m(&d, 0.0), 0.0);
    assert_eq!(route_distance_at_m(&d, 3.0), 0.0);
    assert!(rel(route_distance_at_m(&d, 5.0), 2.0, 1.0) < 1e-12);
    assert!(rel(route_distance_at_m(&d, 3.0 + 4.0 + 1.0), 8.0 + 4.0, 1.0) < 1e-12);
    assert_eq!(route_distance_at_m(&d, 1e4), route.length_m());
    // The render lasts until the truck has stopped at the end.
    let end_s = 3.0 + route.duration_s();
    assert_eq!(render_duration_s(&sc).unwrap(), end_s);
    // 12.5 m east, a quarter of radius 12.5, 7.5 m north; 4 s (8 m) up to 4 m/s, braking at
    // 3.4 m/s^2 over 16 / 6.8 m in 4 / 3.4 s.
    let length_m = 20.0 + 12.5 * std::f64::consts::FRAC_PI_2;
    assert!(rel(route.length_m(), length_m, 1.0) < 1e-12);
    let want_s = 4.0 + (length_m - 8.0 - 16.0 / 6.8) / 4.0 + 4.0 / 3.4;
    assert!(rel(route.duration_s(), want_s, 1.0) < 1e-12);
    // The static mode's clock is length / speed.
    let st = scenario(&["dynamics.mode=static".into()]);
    let r = boomsim::report::drive::route_of(&st).unwrap();
    assert_eq!(r.duration_s(), r.length_m() / 4.0);
}

#[test]
fn the_route_figure_draws_the_static_margin_beside_the_dynamic_one() {
    let dir = tempfile::tempdir().unwrap();
    let o = boomsim(&[
        "figure",
        "route",
        "curve-at-speed",
        "--step-m",
        "1.0",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(dir.path().join("route.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (d, m, st) = (
        col("route_distance_m"),
        col("stability_margin_m"),
        col("static_stability_margin_m"),
    );
    let quasi: Vec<[f64; 3]> = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            [d, m, st].map(|k| f[k].parse::<f64>().unwrap())
        })
        .collect();
    // The static column is the static drive's margin at the same distances; the dynamic one
    // drops below it in the corner.
    let (stat, _) = drive(&scenario(&["dynamics.mode=static".into()]), 1.0);
    assert_eq!(quasi.len(), stat.len());
    for (q, s) in quasi.iter().zip(&stat) {
        assert_eq!(q[0], s.route_distance_m);
        assert_eq!(q[2], s.solve.stability_margin_m, "at {} m", q[0]);
    }
    assert!(quasi.iter().any(|q| q[1] < q[2] - 0.1));
}

#[test]
fn a_crest_unloads_the_wheels_and_a_sag_loads_them() {
    // Straight east over a cosine bump 0.3 m high, 6 m in radius, at 3 m/s: over its top the
    // fitted pitch falls (a crest, kappa_v < 0), at its feet it rises (sags).
    let sets = [
        "route.waypoints_m=[[-16.0, 0.0], [16.0, 0.0]]".to_string(),
        "route.speed_m_per_s=3.0".into(),
        "route.accel_m_per_s2=10.0".into(),
        "route.brake_m_per_s2=10.0".into(),
        "terrain.features=[{kind = \"bump\", centre_m = [0.0, 0.0], height_m = 0.3, radius_m = 6.0}]"
            .into(),
    ];
    let (records, _) = drive(&scenario(&sets), 0.25);
    // The truck frame's origin is the rear axle; its wheels straddle the bump's top when the
    // rear axle is half the wheelbase (4.19 m) behind it.
    let centred = records.iter().find(|r| r.position_m[0] >= -2.095).unwrap();
    let s = &centred.solve;
    assert!(s.inertial_force_n[2] > 0.0, "{:?}", s.inertial_force_n);
    assert!(s.truck_acceleration_m_per_s2[2] < 0.0);
    let loads = |r: &DriveRecord| -> (f64, f64) {
        let w = &r.solve.wheels;
        (
            w.iter().map(|w| w.normal_load_n).sum(),
            w.iter().map(|w| w.static_normal_load_n.unwrap()).sum(),
        )
    };
    let (dynamic, statics) = loads(centred);
    assert!(dynamic < statics, "{dynamic} {statics}");
    // Somewhere at the bump's feet it is a sag: the wheels carry more than the weight.
    assert!(records.iter().any(|r| {
        let (d, s) = loads(r);
        r.solve.truck_acceleration_m_per_s2[2] > 0.0 && d > s
    }));
}
