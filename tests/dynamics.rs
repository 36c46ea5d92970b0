//! The quasi-static model (MODEL.md 11.1) as users meet it: at rest it is the static model on
//! every preset and on random poses; its inertial loads match closed forms; the motion profile
//! feeds `solve --at-s`; the swing-stop preset lifts a wheel the static model keeps down.

mod cli_support;
mod mutation_support;

use boomsim::physics::dynamics::profile::PoseState;
use boomsim::physics::dynamics::wrench::{RouteMotion, TruckMotion};
use boomsim::physics::dynamics::DynamicsMode;
use boomsim::physics::solve::{solve_moving_on, Footing};
use boomsim::physics::{solve_pose, Ground, Machine, Pose, PoseResult, PoseVar};
use boomsim::scenario::{self, PRESETS};
use cli_support::{boomsim, json};
use glam::DVec3;
use mutation_support::Rng;

const G: f64 = 9.80665;

fn quasi_static(m: &Machine) -> Machine {
    let mut q = m.clone();
    q.options.dynamics = DynamicsMode::QuasiStatic;
    q
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-9 * (scale + a.abs().max(b.abs()))
}

/// Every number the records carry agrees to rounding; the contact sets and flags are equal.
fn assert_same(s: &PoseResult, q: &PoseResult, what: &str) {
    let w_n = s.normal_weight_n;
    assert_eq!(s.dynamics, DynamicsMode::Static, "{what}");
    assert_eq!(q.dynamics, DynamicsMode::QuasiStatic, "{what}");
    assert_eq!(s.rollover, q.rollover, "{what}: rollover");
    assert!(
        close(s.stability.margin_m, q.stability.margin_m, 1.0),
        "{what}: margin {} vs {}",
        s.stability.margin_m,
        q.stability.margin_m
    );
    assert_eq!(
        s.stability.tipping_edge, q.stability.tipping_edge,
        "{what}: edge"
    );
    match (s.stability.moment_ratio, q.stability.moment_ratio) {
        (None, None) => {}
        (Some(a), Some(b)) => assert!(close(a, b, 1.0), "{what}: ratio {a} vs {b}"),
        other => panic!("{what}: moment ratio {other:?}"),
    }
    assert_eq!(
        s.static_stability, s.stability,
        "{what}: static beside itself"
    );
    assert!(
        close(q.static_stability.margin_m, s.stability.margin_m, 1.0),
        "{what}: static margin beside the dynamic one"
    );
    for (a, b) in s.wheels.iter().zip(&q.wheels) {
        let n = a.id.name();
        assert_eq!(a.in_contact, b.in_contact, "{what}: {n} contact");
        assert!(
            close(a.normal_load_n, b.normal_load_n, w_n),
            "{what}: {n} load {} vs {}",
            a.normal_load_n,
            b.normal_load_n
        );
        assert_eq!(
            a.static_normal_load_n, a.normal_load_n,
            "{what}: {n} static"
        );
        assert!(
            close(b.static_normal_load_n, a.normal_load_n, w_n),
            "{what}: {n} static load beside the dynamic one"
        );
        assert!(
            close(
                a.tire.rolling_resistance_n,
                b.tire.rolling_resistance_n,
                1.0
            ),
            "{what}: {n} R_x"
        );
    }
    for (a, b, name) in [
        (s.longitudinal_margin, q.longitudinal_margin, "longitudinal"),
        (s.lateral_margin, q.lateral_margin, "lateral"),
    ] {
        match (a, b) {
            (None, None) => {}
            (Some(a), Some(b)) => assert!(close(a, b, 1.0), "{what}: {name} {a} vs {b}"),
            // A demand of rounding size against kilonewtons of capacity is unbounded in one
            // model and a huge ratio in the other: both mean "no demand".
            (Some(x), None) | (None, Some(x)) => assert!(x > 1e6, "{what}: {name} {x}"),
        }
    }
    assert!(
        q.inertial_force_n.length() <= 1e-9 * w_n,
        "{what}: inertia at rest"
    );
    assert!(
        (q.zero_moment_point_in_truck - s.weight_point_in_truck).length() <= 1e-9,
        "{what}: the zero-moment point at rest is the weight point"
    );
    assert_eq!(
        s.warnings.iter().map(|w| w.code()).collect::<Vec<_>>(),
        q.warnings.iter().map(|w| w.code()).collect::<Vec<_>>(),
        "{what}: warnings"
    );
}

#[test]
fn at_rest_the_quasi_static_model_is_the_static_one_on_every_preset() {
    for (name, _) in PRESETS {
        // The preset as written, but static: its own [dynamics] must not decide the baseline.
        let sc = scenario::load(name, &["dynamics.mode=static".to_string()]).unwrap();
        let q = quasi_static(&sc.machine);
        let end_s = sc.animation.duration_s();
        for k in 0..=4 {
            let t = end_s * k as f64 / 4.0;
            let pose = sc.animation.pose_at(t);
            let s = solve_pose(&sc.machine, &pose).unwrap();
            let d = solve_pose(&q, &pose).unwrap();
            assert_same(&s, &d, &format!("{name} at {t} s"));
        }
    }
}

#[test]
fn at_rest_the_quasi_static_model_is_the_static_one_on_random_poses_and_slopes() {
    let sc = scenario::load("liftoff", &[]).unwrap();
    let mut rng = Rng(21);
    let mut unit = || (rng.next() >> 11) as f64 / (1u64 << 53) as f64;
    let limits = sc.machine.boom.limits;
    for i in 0..60 {
        let mut pose = sc.pose;
        for v in PoseVar::ALL {
            let [lo, hi] = limits.get(v);
            pose.set(v, lo + (hi - lo) * unit());
        }
        let ground = Ground {
            side_tilt_rad: (unit() - 0.5) * 0.5,
            inclination_rad: (unit() - 0.5) * 0.4,
        };
        let s_m = sc.machine_on(ground);
        let s = solve_pose(&s_m, &pose).unwrap();
        let d = solve_pose(&quasi_static(&s_m), &pose).unwrap();
        assert_same(&s, &d, &format!("random pose {i}"));
    }
}

/// The boom links' and the payload's masses and centres at `pose` (the turntable spins them).
fn boom_masses(m: &Machine, pose: &Pose) -> Vec<(f64, DVec3)> {
    let boom = boomsim::physics::kinematics::forward(&m.boom, pose);
    let mut out: Vec<(f64, DVec3)> = m
        .boom
        .links
        .iter()
        .zip(&boom.com_in_truck)
        .map(|(l, &c)| (l.solid.mass_kg, c))
        .collect();
    if let Some(p) = boom.payload_in_truck {
        out.push((m.boom.payload_kg, p));
    }
    out
}

#[test]
fn a_turntable_at_constant_rate_throws_each_link_outward_by_m_omega_squared_r() {
    let sc = scenario::load("paper-fig4", &[]).unwrap();
    let m = quasi_static(&sc.machine_on(Ground::default()));
    let mut pose = sc.pose;
    pose.theta1_rad = 35f64.to_radians();
    pose.ext_m = 2.0;
    let omega = 0.3;
    let state = PoseState {
        q: pose,
        q_dot: [omega, 0.0, 0.0, 0.0, 0.0],
        q_ddot: [0.0; 5],
    };
    let r = solve_moving_on(&m, &state, &TruckMotion::AT_REST, &Footing::uniform(&m)).unwrap();
    // By hand: the turntable axis is the truck's z through the mount; each boom mass carries
    // m omega^2 rho outward, rho its distance from the axis in the ground plane.
    let axis = m.boom.mount_in_truck.truncate();
    let want: DVec3 = boom_masses(&m, &pose)
        .iter()
        .map(|&(mass, c)| mass * omega * omega * (c.truncate() - axis).extend(0.0))
        .sum();
    assert!(want.length() > 10.0, "a real centrifugal load: {want}");
    assert!(
        (r.inertial_force_n - want).length() <= 1e-9 * want.length(),
        "{} vs {want}",
        r.inertial_force_n
    );
    // The normal force is unchanged (the spin is horizontal): the wheels carry the weight.
    let sum: f64 = r.wheels.iter().map(|w| w.normal_load_n).sum();
    assert!(close(sum, r.normal_weight_n, r.normal_weight_n));
}

#[test]
fn a_truck_on_a_circle_carries_m_v_squared_over_r_and_a_sag_loads_the_wheels() {
    let sc = scenario::load("paper-fig4", &[]).unwrap();
    let m = quasi_static(&sc.machine_on(Ground::default()));
    let state = PoseState::at_rest(sc.pose);
    let (v, radius) = (5.0, 12.5);
    let circle = TruckMotion::along_route(&RouteMotion {
        speed_m_s: v,
        accel_m_s2: 0.0,
        curvature_1_m: 1.0 / radius,
        curvature_rate_1_m2: 0.0,
        vertical_curvature_1_m: 0.0,
        vertical_curvature_rate_1_m2: 0.0,
    });
    let r = solve_moving_on(&m, &state, &circle, &Footing::uniform(&m)).unwrap();
    // A left turn: the truck-frame origin (under the rear axle) runs on the circle of radius R
    // about the centre (0, R) to its left. Every mass point turns at omega = v / R about that
    // centre, so the inertial force is m omega^2 (c - centre) at the centre of gravity c: m v^2 / R
    // outward for a centre of gravity on the circle, here with its offset from the rear axle.
    let omega = v / radius;
    let c = r.cog_in_truck;
    let want = r.mass_kg * omega * omega * DVec3::new(c.x, c.y - radius, 0.0);
    assert!(
        (r.inertial_force_n - want).length() <= 1e-9 * want.length(),
        "{} vs {want}",
        r.inertial_force_n
    );
    let lateral = want.y;
    assert!(lateral < 0.0 && (lateral + r.mass_kg * v * v / radius).abs() < 0.1 * lateral.abs());
    // The load moves to the outside (right) wheels, and the lateral demand is |m (g - a)_y|.
    let left = r.wheels[0].normal_load_n + r.wheels[2].normal_load_n;
    let left_static = r.wheels[0].static_normal_load_n + r.wheels[2].static_normal_load_n;
    assert!(left < left_static, "{left} vs {left_static}");
    assert!(close(r.lateral_demand_n, lateral.abs(), 1.0));

    // A sag of radius 50 m at 5 m/s: the wheels carry m (g + v^2 / R_v - omega^2 z) in sum, the
    // centre of gravity at height z turning at omega = v / R_v about the sag's centre above.
    let sag = TruckMotion::along_route(&RouteMotion {
        speed_m_s: v,
        accel_m_s2: 0.0,
        curvature_1_m: 0.0,
        curvature_rate_1_m2: 0.0,
        vertical_curvature_1_m: 1.0 / 50.0,
        vertical_curvature_rate_1_m2: 0.0,
    });
    let r = solve_moving_on(&m, &state, &sag, &Footing::uniform(&m)).unwrap();
    let sum: f64 = r.wheels.iter().map(|w| w.normal_load_n).sum();
    let omega = v / 50.0;
    let want = r.mass_kg * (G + v * v / 50.0 - omega * omega * r.cog_in_truck.z);
    assert!(close(sum, want, 0.0), "{sum} vs {want}");
    assert!(close(r.normal_weight_n, r.mass_kg * G, 0.0));
    let static_sum: f64 = r.wheels.iter().map(|w| w.static_normal_load_n).sum();
    assert!(close(static_sum, r.normal_weight_n, 0.0));
}

#[test]
fn the_swing_stop_preset_lifts_a_wheel_only_in_the_quasi_static_model() {
    let sc = scenario::load("swing-stop", &[]).unwrap();
    assert_eq!(sc.machine.options.dynamics, DynamicsMode::QuasiStatic);
    let end_s = sc.animation.duration_s();
    let (mut least_dynamic, mut least_static) = (f64::INFINITY, f64::INFINITY);
    let mut lifted_at = None;
    for k in 0..=160 {
        let t = end_s * k as f64 / 160.0;
        let r = boomsim::physics::solve_state(&sc.machine, &sc.animation.state_at(t)).unwrap();
        for w in &r.wheels {
            least_dynamic = least_dynamic.min(w.normal_load_n);
            least_static = least_static.min(w.static_normal_load_n);
            if !w.in_contact && lifted_at.is_none() {
                lifted_at = Some((t, w.id, r.pose_accelerations[0]));
            }
        }
        // Held at the end: the loads are the static ones again.
        if t > 7.0 {
            for w in &r.wheels {
                assert!(close(
                    w.normal_load_n,
                    w.static_normal_load_n,
                    r.normal_weight_n
                ));
            }
        }
    }
    assert!(
        least_static > 100.0,
        "static keeps four wheels down: {least_static} N"
    );
    assert_eq!(least_dynamic, 0.0, "the quasi-static model lifts a wheel");
    let (t, wheel, accel) = lifted_at.expect("a wheel lifts");
    assert_eq!(wheel.name(), "rear_right");
    assert!(
        accel < 0.0,
        "it lifts while the turntable brakes (at {t} s, {accel} rad/s^2)"
    );
}

#[test]
fn solve_at_s_echoes_the_profile_and_refuses_times_outside_the_animation() {
    let v = json(&["solve", "swing-stop", "--at-s", "6.2", "--json"]);
    assert_eq!(v["dynamics"], "quasi-static");
    let sc = scenario::load("swing-stop", &[]).unwrap();
    let state = sc.animation.state_at(6.2);
    let rates = &v["pose_rates"];
    let accels = &v["pose_accelerations"];
    assert!(close(
        rates["theta1_deg_per_s"].as_f64().unwrap(),
        state.q_dot[0].to_degrees(),
        1.0
    ));
    assert!(close(
        accels["theta1_deg_per_s2"].as_f64().unwrap(),
        -30.0,
        1.0
    ));
    assert!(close(
        v["pose"]["theta1_deg"].as_f64().unwrap(),
        state.q.theta1_rad.to_degrees(),
        1.0
    ));
    assert!(
        v["static_stability_margin_m"].as_f64().unwrap()
            > v["stability_margin_m"].as_f64().unwrap()
    );
    for w in v["wheels"].as_array().unwrap() {
        assert!(w["static_normal_load_n"].is_number());
    }
    for bad in ["-1", "9", "nan"] {
        let out = boomsim(&["solve", "swing-stop", "--at-s", bad, "--json"]);
        assert!(!out.status.success(), "--at-s {bad}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--at-s") && err.contains("8 s"), "{err}");
    }
    // The static mode takes the pose alone: zero rates in the record.
    let v = json(&[
        "solve",
        "swing-stop",
        "--dynamics",
        "static",
        "--at-s",
        "6.2",
        "--json",
    ]);
    assert_eq!(v["dynamics"], "static");
    assert_eq!(v["pose_rates"]["theta1_deg_per_s"], 0.0);
    assert_eq!(v["inertial_force_n"], serde_json::json!([0.0, 0.0, 0.0]));
}

#[test]
fn a_keyframe_the_joint_limits_cannot_reach_in_time_is_refused_naming_it() {
    // paper-fig4 swings 385 deg in 12 s: more than the default turntable limits allow.
    let out = boomsim(&[
        "solve",
        "paper-fig4",
        "--dynamics",
        "quasi-static",
        "--json",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("animation.keyframes[1].time_s")
            && err.contains("theta1")
            && err.contains("66.4"),
        "{err}"
    );
    // Raised limits make the same swing feasible.
    let v = json(&[
        "solve",
        "paper-fig4",
        "--dynamics",
        "quasi-static",
        "--set",
        "boom.rates.theta1_deg_per_s=40",
        "--set",
        "boom.rates.theta1_accel_deg_per_s2=20",
        "--set",
        "boom.rates.theta1_stop_deg_per_s2=40",
        "--at-s",
        "6",
        "--json",
    ]);
    assert_eq!(v["dynamics"], "quasi-static");
    // Cruising at 36 deg/s: the boom's centrifugal load is in the record.
    let f = v["inertial_force_n"].as_array().unwrap();
    assert!(
        f[0].as_f64().unwrap().hypot(f[1].as_f64().unwrap()) > 100.0,
        "{f:?}"
    );
}

#[test]
fn plan_refuses_the_quasi_static_mode_rather_than_plan_on_the_wrong_clock() {
    // curve-at-speed drives its route in the quasi-static mode: from rest to rest.
    let out = boomsim(&["plan", "curve-at-speed", "--goal", "min-energy", "--json"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("dynamics.mode") && err.contains("--dynamics static"),
        "{err}"
    );
}

#[test]
fn the_margins_figure_of_a_quasi_static_scenario_draws_both_models() {
    let sc = scenario::load("swing-stop", &[]).unwrap();
    let samples: Vec<(f64, PoseState)> = (0..=80)
        .map(|i| {
            let t = i as f64 * 0.1;
            (t, sc.animation.state_at(t))
        })
        .collect();
    let s = boomsim::output::figure::margins::margins_along(&sc.machine, &samples, None, &|| {})
        .unwrap();
    let dynamic = s.stability_margin_m.unwrap();
    let stat = s
        .static_stability_margin_m
        .expect("the static margin beside it");
    let least = |v: &[Option<f64>]| v.iter().flatten().fold(f64::INFINITY, |a, &b| a.min(b));
    // The stop takes the dynamic margin below the static one (0.147 m against 0.245 m).
    assert!(
        least(&dynamic) < least(&stat) - 0.05,
        "{} vs {}",
        least(&dynamic),
        least(&stat)
    );
}
