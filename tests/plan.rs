//! `boomsim plan` (issue 13): the DP against a brute force, the plan re-solved directly, the
//! plan against the fixed travel pose, the flat-route plan against `advise`, the planned
//! scenario replayed by `drive`, and the errors.

use boomsim::physics::solve::solve_pose_on;
use boomsim::physics::Pose;
use boomsim::plan::dp::{self, Problem};
use boomsim::plan::fast::{Constraints, Envelope, Margins};
use boomsim::plan::lattice::lerp_pose;
use boomsim::plan::{self, Goal, PlanError, PlanOptions};
use boomsim::scenario::{self, plan::BoomRates, Scenario};
use boomsim::sweep::interference::Interference;

fn paper_text() -> &'static str {
    scenario::PRESETS
        .iter()
        .find(|p| p.0 == "paper-fig4")
        .expect("paper-fig4 preset")
        .1
}

/// A seeded LCG in [0, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// paper-fig4 on a short straight route over random bumps (seeded).
fn bumpy(seed: u64, length_m: f64) -> Scenario {
    let mut r = Lcg(seed);
    let mut text = paper_text().to_string();
    text.push_str(&format!(
        "\n[route]\nwaypoints_m = [[0.0, 0.0], [{length_m}, 0.0]]\nspeed_m_per_s = 1.5\n\n[terrain]\n"
    ));
    for _ in 0..6 {
        text.push_str(&format!(
            "\n[[terrain.features]]\nkind = \"bump\"\ncentre_m = [{}, {}]\nheight_m = {}\nradius_m = {}\n",
            -1.0 + (length_m + 6.0) * r.next(),
            -1.5 + 3.0 * r.next(),
            -0.25 + 0.5 * r.next(),
            0.8 + 1.5 * r.next()
        ));
    }
    scenario::from_text("bumpy.toml", &text, &[]).expect("the bumpy scenario loads")
}

fn fast_rates() -> BoomRates {
    BoomRates {
        theta1_rad_per_s: 360f64.to_radians(),
        theta2_rad_per_s: 1.0,
        theta3_rad_per_s: 90f64.to_radians(),
        theta4_rad_per_s: 1.0,
        ext_m_per_s: 4.0,
    }
}

fn options(goal: Goal, lattice: &str, stage_m: f64, min_margin_m: f64) -> PlanOptions {
    PlanOptions {
        goal,
        weight_margin_n: 2000.0,
        stage_m,
        constraints: Constraints {
            min_margin_m,
            min_longitudinal_margin: None,
            envelope: Envelope::default(),
        },
        lattice: lattice.into(),
        rates: fast_rates(),
        margins: Margins::default(),
        refine_sweeps: 0,
        max_stage_poses: boomsim::plan::DEFAULT_MAX_STAGE_POSES,
        progress: false,
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn the_dp_equals_a_brute_force_over_all_sequences_on_random_terrains() {
    for (seed, lattice, min_margin_m) in [
        (1, "theta1=180,ext=3.683", 0.3),
        (2, "theta3=45", 0.6),
        (3, "theta1=180,theta3=90", 0.45),
    ] {
        let sc = bumpy(seed, 2.0);
        let o = options(Goal::MinEnergy, lattice, 0.5, min_margin_m);
        plan::with_scenario_input(&sc, |input| {
            plan::with_model(input, &o, |pre| {
                let m = pre.model;
                assert!(m.max_stages() >= 2, "{lattice}: moves span several stages");
                let energy = plan::cost_of(Goal::MinEnergy, 0.0);
                let weighted = plan::cost_of(Goal::Weighted, 2000.0);
                let mut best_e: Option<f64> = None;
                let mut best_w: Option<f64> = None;
                let mut best_b = f64::NEG_INFINITY;
                let mut best_relaxed = (u32::MAX, f64::INFINITY);
                let mut paths = 0;
                dp::for_each_path(m, &mut |p| {
                    paths += 1;
                    if let Some((_, v)) = dp::path_additive(m, p, &energy, min_margin_m, false) {
                        best_e = Some(best_e.map_or(v, |b: f64| b.min(v)));
                    }
                    if let Some((_, v)) = dp::path_additive(m, p, &weighted, min_margin_m, false) {
                        best_w = Some(best_w.map_or(v, |b: f64| b.min(v)));
                    }
                    best_b = best_b.max(dp::path_bottleneck(m, p));
                    let r = dp::path_additive(m, p, &energy, min_margin_m, true).unwrap();
                    if r.0 < best_relaxed.0 || (r.0 == best_relaxed.0 && r.1 < best_relaxed.1) {
                        best_relaxed = r;
                    }
                });
                assert!(paths > 50, "{lattice}: only {paths} paths");
                let none = || {};
                let got_e = dp::additive(m, &energy, min_margin_m, false, &none);
                assert_eq!(got_e.is_some(), best_e.is_some(), "{lattice}");
                if let (Some((path, (_, v))), Some(b)) = (&got_e, best_e) {
                    assert!(close(*v, b), "{lattice}: DP {v} brute force {b}");
                    let again = dp::path_additive(m, path, &energy, min_margin_m, false).unwrap();
                    assert!(close(again.1, *v));
                }
                let got_w = dp::additive(m, &weighted, min_margin_m, false, &none);
                if let (Some((_, (_, v))), Some(b)) = (&got_w, best_w) {
                    assert!(close(*v, b), "{lattice}: weighted DP {v} brute force {b}");
                }
                let got_b = dp::bottleneck(m, &none);
                match got_b {
                    Some((path, v)) => {
                        assert!(close(v, best_b), "{lattice}: bottleneck {v} vs {best_b}");
                        assert!(close(dp::path_bottleneck(m, &path), v));
                    }
                    None => assert_eq!(best_b, f64::NEG_INFINITY),
                }
                let (_, r) = dp::additive(m, &energy, min_margin_m, true, &none).unwrap();
                assert_eq!(r.0, best_relaxed.0, "{lattice}");
                assert!(close(r.1, best_relaxed.1), "{lattice}");
                Ok(())
            })
        })
        .unwrap();
    }
}

/// The terrain demo with a plan small enough for a debug test.
fn demo() -> Scenario {
    scenario::load("assets/scenarios/terrain-demo.toml", &[]).unwrap()
}

fn demo_options(goal: Goal) -> PlanOptions {
    let mut o = options(goal, "theta1=45,theta3=30", 1.0, 0.3);
    o.rates = BoomRates {
        theta1_rad_per_s: 30f64.to_radians(),
        theta3_rad_per_s: 20f64.to_radians(),
        ..fast_rates()
    };
    o
}

#[test]
fn every_planned_pose_and_ten_points_of_every_move_meet_the_constraints_when_re_solved() {
    let sc = demo();
    let o = demo_options(Goal::MaxMargin);
    let p = plan::plan_scenario(&sc, &o).unwrap();
    assert!(p.verification.ok, "{:?}", p.verification.violations);
    let route = boomsim::report::drive::route_of(&sc).unwrap();
    let rg = boomsim::plan::ground::RouteGround {
        machine: &sc.machine,
        surface: sc.terrain.as_deref().unwrap(),
        soil_map: sc.soil_map.as_deref(),
        route: &route,
    };
    let interference = Interference::new(&sc.machine);
    let check = |pose: &Pose, d: f64| {
        let f = rg.footing_at(d).unwrap();
        let r = solve_pose_on(&sc.machine, pose, &f).unwrap();
        assert!(
            r.stability.margin_m >= 0.3 - 1e-9,
            "margin {} at {d} m",
            r.stability.margin_m
        );
        assert!(!r.rollover, "rollover at {d} m");
        assert!(
            r.wheels.iter().all(|w| !w.tire.immobilised),
            "immobilised at {d} m"
        );
        let boom = boomsim::physics::kinematics::forward(&sc.machine.boom, pose);
        assert!(
            interference.pose_hits(&boom).is_empty(),
            "interference at {d} m"
        );
    };
    let d: Vec<f64> = p.records.iter().map(|r| r.route_distance_m).collect();
    for k in 0..p.poses.len() {
        check(&p.poses[k], d[k]);
        if k + 1 < p.poses.len() {
            for i in 1..=10 {
                let u = i as f64 / 11.0;
                check(
                    &lerp_pose(&p.poses[k], &p.poses[k + 1], u),
                    d[k] + u * (d[k + 1] - d[k]),
                );
            }
        }
    }
    // The plan moves the boom somewhere (else this test shows nothing about moves).
    assert!(
        p.poses.windows(2).any(|w| w[0] != w[1]),
        "the plan never moves"
    );
}

#[test]
fn the_plan_is_never_worse_than_the_fixed_travel_pose_in_its_objective() {
    let mut scenarios = vec![demo()];
    if scenario::PRESETS.iter().any(|p| p.0 == "right-of-way") {
        scenarios.push(scenario::load("right-of-way", &[]).unwrap());
    }
    for sc in &scenarios {
        for goal in [Goal::MinEnergy, Goal::MaxMargin, Goal::Weighted] {
            let p = plan::plan_scenario(sc, &demo_options(goal)).unwrap();
            let fixed = p.objective.fixed;
            match goal {
                Goal::MaxMargin => {
                    assert!(fixed.is_none_or(|f| p.objective.planned >= f), "{goal:?}")
                }
                _ => assert!(fixed.is_none_or(|f| p.objective.planned <= f), "{goal:?}"),
            }
            // And in the direct solve, within the fast model's stated agreement.
            let c = &p.comparison;
            let tol = boomsim::sweep::kernel::RX_TOL_REL * c.fixed.rolling_energy_j.abs();
            if goal == Goal::MinEnergy && fixed.is_some() {
                assert!(c.planned.energy_j <= c.fixed.energy_j + tol, "{}", sc.name);
            }
            if goal == Goal::MaxMargin && fixed.is_some() {
                assert!(
                    c.planned.min_stability_margin_m.value
                        >= c.fixed.min_stability_margin_m.value - 1e-9
                );
            }
        }
    }
}

#[test]
fn on_a_flat_uniform_route_the_min_energy_plan_holds_the_advise_pose() {
    let mut text = paper_text().to_string();
    text.push_str("\n[route]\nwaypoints_m = [[0.0, 0.0], [5.0, 0.0]]\nspeed_m_per_s = 1.5\n");
    // The travel pose on the advise grid's corner, so that the lattice is that grid.
    let sets = [
        "pose.theta1_deg=-15".to_string(),
        "pose.theta3_deg=-13.5".to_string(),
        "pose.ext_m=0".to_string(),
    ];
    let sc = scenario::from_text("flat.toml", &text, &sets).unwrap();
    let mut o = options(
        Goal::MinEnergy,
        "theta1=45,theta3=45,theta4=45,ext=2",
        1.0,
        0.3,
    );
    o.rates = BoomRates {
        theta4_rad_per_s: 90f64.to_radians(),
        ..fast_rates()
    };
    let p = plan::plan_scenario(&sc, &o).unwrap();
    assert_eq!(p.lattice_poses, 10 * 4 * 3 * 3);
    let held = p.poses[0];
    assert!(
        p.poses.iter().all(|q| *q == held),
        "the plan moves on a flat route"
    );
    let advice = boomsim::sweep::advise::advise(
        &sc.machine,
        &sc.pose,
        boomsim::sweep::advise::AdviseOptions {
            goal: boomsim::sweep::advise::Goal::MinResistance,
            constraints: boomsim::sweep::advise::Constraints {
                min_margin_m: 0.3,
                bucket_height_min_m: None,
                bucket_at: None,
            },
            grid: boomsim::sweep::grid::GridSpec {
                step_deg: 45.0,
                ext_step_m: 2.0,
            },
            progress: false,
        },
    )
    .unwrap();
    // advise's grid search, on the same grid (its kernel), before its local refinement.
    let spec = boomsim::sweep::grid::GridSpec {
        step_deg: 45.0,
        ext_step_m: 2.0,
    };
    let grid = boomsim::sweep::grid::PoseGrid::new(&sc.machine, spec).unwrap();
    let kernel = boomsim::sweep::kernel::Kernel::new(&sc.machine, &grid).unwrap();
    let mut scratch = kernel.scratch();
    let mut best: Option<(f64, Pose)> = None;
    for o in 0..grid.n_outer() {
        let buf = kernel.outer(o, &mut scratch);
        for j in 0..grid.n_theta1() {
            let ok = buf.status[j] == boomsim::sweep::kernel::Status::Ok
                && !buf.rollover[j]
                && buf.margin_m[j] >= 0.3;
            if ok && best.is_none_or(|(r, _)| buf.rx_n[j] < r) {
                best = Some((buf.rx_n[j], grid.pose(o, j)));
            }
        }
    }
    let (grid_rx, grid_pose) = best.unwrap();
    assert_eq!(grid.n_poses(), p.lattice_poses as u64);
    for v in boomsim::physics::PoseVar::ALL {
        assert!(
            (grid_pose.get(v) - held.get(v)).abs() < 1e-9,
            "{v:?}: {grid_pose:?} vs {held:?}"
        );
    }
    let planned_rx = p.records[0].planned.total_rolling_resistance_n;
    assert!((grid_rx - planned_rx).abs() <= boomsim::sweep::kernel::RX_TOL_REL * planned_rx);
    // advise then refines off the grid: never to more resistance.
    assert!(advice.advised.total_rolling_resistance_n <= planned_rx * (1.0 + 1e-6));
}

#[test]
fn the_planned_scenario_loads_and_drive_replays_the_planned_loads() {
    let sc = demo();
    let p = plan::plan_scenario(&sc, &demo_options(Goal::MaxMargin)).unwrap();
    let text = plan::files::planned_scenario_toml(&sc, &p).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("terrain-demo-plan.toml");
    std::fs::write(&path, text).unwrap();
    let replay = scenario::load(path.to_str().unwrap(), &[]).unwrap();
    let (records, _) = boomsim::report::drive::drive_scenario_collect(&replay, 1.0).unwrap();
    assert_eq!(records.len(), p.records.len());
    for (d, r) in records.iter().zip(&p.records) {
        assert!(close(d.route_distance_m, r.route_distance_m));
        let w = r.planned.normal_weight_n;
        for (a, b) in d.solve.wheels.iter().zip(&r.planned.wheels) {
            assert!(
                (a.normal_load_n - b.normal_load_n).abs() <= 1e-9 * w,
                "at {} m",
                r.route_distance_m
            );
        }
        assert!((d.solve.stability_margin_m - r.planned.stability_margin_m).abs() <= 1e-9);
        // The drive rides in the ruts the plan ignores: never more resistance than virgin soil.
        assert!(
            d.solve.total_rolling_resistance_n
                <= r.planned.total_rolling_resistance_n * (1.0 + 1e-9) + 1e-6
        );
    }
}

#[test]
fn bad_options_and_an_infeasible_case_give_clear_errors() {
    let sc = demo();
    let err = |o: &PlanOptions| plan::plan_scenario(&sc, o).unwrap_err().to_string();
    let mut o = demo_options(Goal::MinEnergy);
    o.stage_m = 0.0;
    assert!(err(&o).contains("--stage-m 0: give a finite stage length in [0.05, 100] m"));
    let mut o = demo_options(Goal::MinEnergy);
    o.lattice = "theta9=3".into();
    assert!(
        err(&o).contains("`theta9` is not a pose variable"),
        "{}",
        err(&o)
    );
    let mut o = demo_options(Goal::MinEnergy);
    o.constraints.min_margin_m = 4.0;
    let e = plan::plan_scenario(&sc, &o).unwrap_err();
    assert!(matches!(e, PlanError::Infeasible(_)));
    let e = e.to_string();
    assert!(
        e.contains("at stage 0 (route distance 0 m) no lattice pose is feasible"),
        "{e}"
    );
    assert!(e.contains("stability margin below the minimum"), "{e}");
    assert!(e.contains("the best infeasible plan"), "{e}");
    // The command says the same.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_boomsim"))
        .args([
            "plan",
            "assets/scenarios/terrain-demo.toml",
            "--goal",
            "max-margin",
        ])
        .args([
            "--lattice",
            "theta1=90",
            "--stage-m",
            "2",
            "--min-margin-m",
            "4",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("no lattice pose is feasible"), "{stderr}");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_boomsim"))
        .args([
            "plan",
            "assets/scenarios/terrain-demo.toml",
            "--goal",
            "min-energy",
        ])
        .args(["--travel-envelope", "tip-height=3"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--travel-envelope `tip-height=3`"),
        "{stderr}"
    );
}

#[test]
fn the_plan_figure_csv_has_a_row_per_stage_with_both_sides() {
    let sc = demo();
    let p = plan::plan_scenario(&sc, &demo_options(Goal::MinEnergy)).unwrap();
    let rows = boomsim::output::figure::plan::rows(&p.records);
    let csv = boomsim::output::figure::plan::to_csv(&rows).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("route_distance_m,planned_pose_theta1_deg,"),
        "{header}"
    );
    assert!(header.contains(",fixed_stability_margin_m,"), "{header}");
    assert_eq!(lines.count(), p.records.len());
    // The work so far grows with R_x > 0 and ends at the trapezoid sum of the records.
    let last = rows.last().unwrap();
    assert!(rows
        .windows(2)
        .all(|w| w[1].planned.rolling_energy_j > w[0].planned.rolling_energy_j));
    let total = p.comparison.planned.rolling_energy_j;
    assert!((last.planned.rolling_energy_j - total).abs() <= 1e-9 * total);
}

#[test]
fn the_fast_model_agrees_with_the_direct_solve_on_every_stage_and_pose() {
    let sc = bumpy(7, 4.0);
    let mut o = options(Goal::MinEnergy, "theta1=60,theta3=30", 0.5, 0.3);
    // The mobility margins are formed where a margin set or constraint asks for them.
    o.margins = Margins::parse("stability,longitudinal,lateral").unwrap();
    plan::with_scenario_input(&sc, |input| {
        plan::with_model(input, &o, |pre| {
            let m = pre.model;
            let mut compared = 0;
            for k in 0..m.n_stages() {
                for p in 0..m.n_poses() {
                    let pose = m.lattice.pose(p);
                    let fast = m.fast.eval(&m.stages.ctx[k], &m.posed[p]);
                    let r = solve_pose_on(&sc.machine, &pose, &pre.footings[k]).unwrap();
                    assert!((fast.margin_m - r.stability.margin_m).abs() <= 1e-9);
                    if r.rollover {
                        continue;
                    }
                    compared += 1;
                    for (i, w) in r.wheels.iter().enumerate() {
                        assert!(
                            (fast.load_n[i] - w.normal_load_n).abs() <= 1e-9 * r.normal_weight_n
                        );
                    }
                    let rx = r.total_rolling_resistance_n;
                    assert!(
                        (fast.rx_n - rx).abs() <= boomsim::sweep::kernel::RX_TOL_REL * rx,
                        "stage {k} pose {p}: {} vs {rx}",
                        fast.rx_n
                    );
                    let mobility = [
                        (fast.longitudinal, r.longitudinal_margin),
                        (fast.lateral, r.lateral_margin),
                    ];
                    for (f, d) in mobility {
                        let d = d.unwrap_or(f64::INFINITY);
                        assert!(
                            f == d || (f - d).abs() <= boomsim::sweep::kernel::RX_TOL_REL * d,
                            "stage {k} pose {p}: mobility margin {f} vs {d}"
                        );
                    }
                    let stuck = r.wheels.iter().any(|w| w.tire.immobilised);
                    assert_eq!(
                        fast.flags & boomsim::plan::fast::flag::IMMOBILISED != 0,
                        stuck
                    );
                }
            }
            assert!(compared > 100, "{compared}");
            Ok(())
        })
    })
    .unwrap();
}

/// Every stage pose of `p` and ten points inside every segment, re-solved directly, meet the
/// constraints (stability margin, rollover, immobilised wheel, interference, and the
/// longitudinal minimum where one is set).
fn assert_meets_constraints(sc: &Scenario, p: &plan::Plan) {
    let c = p.options.constraints;
    let route = boomsim::report::drive::route_of(sc).unwrap();
    let rg = boomsim::plan::ground::RouteGround {
        machine: &sc.machine,
        surface: sc.terrain.as_deref().unwrap(),
        soil_map: sc.soil_map.as_deref(),
        route: &route,
    };
    let interference = Interference::new(&sc.machine);
    let check = |pose: &Pose, d: f64| {
        let f = rg.footing_at(d).unwrap();
        let r = solve_pose_on(&sc.machine, pose, &f).unwrap();
        assert!(
            r.stability.margin_m >= c.min_margin_m - 1e-9,
            "margin {} at {d} m",
            r.stability.margin_m
        );
        assert!(!r.rollover, "rollover at {d} m");
        assert!(
            r.wheels.iter().all(|w| !w.tire.immobilised),
            "immobilised at {d} m"
        );
        if let (Some(min), Some(m)) = (c.min_longitudinal_margin, r.longitudinal_margin) {
            assert!(m >= min * (1.0 - 1e-6), "longitudinal {m} at {d} m");
        }
        let boom = boomsim::physics::kinematics::forward(&sc.machine.boom, pose);
        assert!(
            interference.pose_hits(&boom).is_empty(),
            "interference at {d} m"
        );
        for v in boomsim::physics::PoseVar::ALL {
            let [lo, hi] = sc.machine.boom.limits.get(v);
            assert!(
                (lo..=hi).contains(&pose.get(v)),
                "{v:?} off its limits at {d} m"
            );
        }
    };
    let d: Vec<f64> = p.records.iter().map(|r| r.route_distance_m).collect();
    for k in 0..p.poses.len() {
        check(&p.poses[k], d[k]);
        if k + 1 < p.poses.len() {
            for i in 1..=10 {
                let u = i as f64 / 11.0;
                check(
                    &lerp_pose(&p.poses[k], &p.poses[k + 1], u),
                    d[k] + u * (d[k + 1] - d[k]),
                );
            }
        }
    }
}

#[test]
fn the_refined_plan_is_never_worse_than_the_dp_plan_and_breaks_no_constraint() {
    let sc = demo();
    let route = boomsim::report::drive::route_of(&sc).unwrap();
    for goal in [Goal::MinEnergy, Goal::MaxMargin, Goal::Weighted] {
        let o = demo_options(goal);
        let dp_plan = plan::plan_scenario(&sc, &o).unwrap();
        assert!(dp_plan.refinement.is_none());
        let mut o = o;
        o.refine_sweeps = 4;
        let p = plan::plan_scenario(&sc, &o).unwrap();
        let r = p.refinement.as_ref().expect("a refinement");
        assert!(r.accepted, "{goal:?}: {:?}", r.note);
        assert!(p.verification.ok, "{:?}", p.verification.violations);
        // The refinement evaluates the DP's plan as the DP does.
        let dp_value = dp_plan.objective.planned;
        assert!(
            (r.dp.objective - dp_value).abs() <= 1e-9 * (1.0 + dp_value.abs()),
            "{goal:?}: {} vs the DP's {dp_value}",
            r.dp.objective
        );
        // Never worse in the goal's objective (max-margin: the bottleneck, then the energy).
        match goal {
            Goal::MaxMargin => {
                assert!(r.refined.bottleneck >= r.dp.bottleneck, "{goal:?}");
                assert!(
                    r.refined.bottleneck > r.dp.bottleneck || r.refined.energy_j <= r.dp.energy_j,
                    "{goal:?}"
                );
            }
            _ => assert!(r.refined.objective <= r.dp.objective, "{goal:?}"),
        }
        assert!(r.gain >= 0.0);
        assert_eq!(p.objective.planned, r.refined.objective);
        // Within the rates, segment by segment, and the limits; verified directly.
        assert!(r.max_rate_use <= 1.0 + 1e-9, "{}", r.max_rate_use);
        for (k, w) in p.poses.windows(2).enumerate() {
            let dt = (p.records[k + 1].route_distance_m - p.records[k].route_distance_m)
                / route.speed_m_per_s();
            for v in boomsim::physics::PoseVar::ALL {
                let rate = o.rates.get(v);
                assert!((w[1].get(v) - w[0].get(v)).abs() <= rate * dt * (1.0 + 1e-9));
            }
        }
        assert_meets_constraints(&sc, &p);
        if goal == Goal::MinEnergy {
            // It does move the poses off the lattice, for less energy.
            assert!(r.gain > 0.0 && r.stages_moved > 0, "{r:?}");
            let l = plan::lattice::Lattice::parse(&o.lattice, &sc.machine, &sc.pose).unwrap();
            let off_lattice = |q: &Pose| {
                l.axes.iter().any(|a| {
                    let x = q.get(a.var);
                    !a.values.iter().any(|v| (v - x).abs() < 1e-12)
                })
            };
            assert!(p.poses.iter().any(off_lattice), "no pose off the lattice");
            assert!(p.poses.iter().zip(&dp_plan.poses).any(|(a, b)| a != b));
        }
    }
}

#[test]
fn the_refined_plan_replays_as_keyframes() {
    let sc = demo();
    let mut o = demo_options(Goal::MinEnergy);
    o.refine_sweeps = 3;
    let p = plan::plan_scenario(&sc, &o).unwrap();
    assert!(p.refinement.as_ref().is_some_and(|r| r.accepted));
    let text = plan::files::planned_scenario_toml(&sc, &p).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("terrain-demo-plan.toml");
    std::fs::write(&path, text).unwrap();
    let replay = scenario::load(path.to_str().unwrap(), &[]).unwrap();
    let (records, _) = boomsim::report::drive::drive_scenario_collect(&replay, 1.0).unwrap();
    assert_eq!(records.len(), p.records.len());
    for (d, r) in records.iter().zip(&p.records) {
        let (a, b) = (&d.solve.pose, &r.planned.pose);
        for (x, y) in [
            (a.theta1_deg, b.theta1_deg),
            (a.theta2_deg, b.theta2_deg),
            (a.theta3_deg, b.theta3_deg),
            (a.theta4_deg, b.theta4_deg),
            (a.ext_m, b.ext_m),
        ] {
            assert!(
                (x - y).abs() <= 1e-6,
                "at {} m: {x} vs {y}",
                r.route_distance_m
            );
        }
    }
}

#[test]
fn the_dp_equals_a_brute_force_with_mobility_margins_and_a_longitudinal_minimum() {
    let chosen = [
        "stability,longitudinal",
        "longitudinal,lateral",
        "stability,longitudinal,lateral",
    ];
    for (seed, lattice, margins, min_lon) in [
        (4, "theta1=180,ext=3.683", chosen[0], None),
        (5, "theta3=45", chosen[1], Some(0.6)),
        (6, "theta1=180,theta3=90", chosen[2], Some(0.5)),
    ] {
        let sc = bumpy(seed, 2.0);
        let mut o = options(Goal::MaxMargin, lattice, 0.5, 0.3);
        o.margins = Margins::parse(margins).unwrap();
        o.constraints.min_longitudinal_margin = min_lon;
        plan::with_scenario_input(&sc, |input| {
            plan::with_model(input, &o, |pre| {
                let m = pre.model;
                let energy = plan::cost_of(Goal::MinEnergy, 0.0);
                // Brute force: the largest bottleneck, then the least energy at it.
                let mut best: Option<(f64, f64)> = None;
                let mut scores_differ = false;
                dp::for_each_path(m, &mut |p| {
                    let b = dp::path_bottleneck(m, p);
                    p.points(m, &mut |c| scores_differ |= c.score != c.margin_m);
                    if b == f64::NEG_INFINITY {
                        return;
                    }
                    let (_, e) = dp::path_additive(m, p, &energy, b, false).unwrap();
                    let better = best.is_none_or(|(bb, be)| b > bb || (b == bb && e < be));
                    if better {
                        best = Some((b, e));
                    }
                });
                assert!(
                    scores_differ,
                    "{margins}: the score is the stability margin"
                );
                let got = plan::solve_dp(m, &o, &|| {});
                match (got, best) {
                    (Some((path, b, _)), Some((bb, be))) => {
                        assert!(close(b, bb), "{margins}: DP {b} brute force {bb}");
                        let (_, e) = dp::path_additive(m, &path, &energy, b, false).unwrap();
                        assert!(close(e, be), "{margins}: DP energy {e} brute force {be}");
                    }
                    (None, None) => {}
                    (g, b) => panic!("{margins}: DP {:?} brute force {b:?}", g.map(|x| x.1)),
                }
                Ok(())
            })
        })
        .unwrap();
    }
}

#[test]
fn counting_the_longitudinal_margin_changes_the_max_margin_plan() {
    let sc = demo();
    let stab = plan::plan_scenario(&sc, &demo_options(Goal::MaxMargin)).unwrap();
    let mut o = demo_options(Goal::MaxMargin);
    o.margins = Margins::parse("stability,longitudinal").unwrap();
    let both = plan::plan_scenario(&sc, &o).unwrap();
    assert!(stab.verification.ok && both.verification.ok);
    assert_ne!(stab.poses, both.poses, "the same plan");
    let lon = |p: &plan::Plan| {
        p.comparison
            .planned
            .min_longitudinal_margin
            .clone()
            .unwrap()
    };
    let stability = |p: &plan::Plan| p.comparison.planned.min_stability_margin_m.value;
    // Each plan is the better in what it counts (direct solves at the stages).
    assert!(
        lon(&both).value > lon(&stab).value,
        "{:?} {:?}",
        lon(&both),
        lon(&stab)
    );
    assert!(stability(&stab) >= stability(&both));
    // And the longitudinal margin as a constraint: a minimum the max-margin plan reaches
    // holds at every point of the min-energy plan, at some energy; one above it cannot hold.
    let b = both.objective.planned;
    assert!(
        b < stability(&both) / 0.3,
        "the bottleneck is the longitudinal margin: {b}"
    );
    let free = plan::plan_scenario(&sc, &demo_options(Goal::MinEnergy)).unwrap();
    let mut o = demo_options(Goal::MinEnergy);
    o.constraints.min_longitudinal_margin = Some(0.99 * b);
    let held = plan::plan_scenario(&sc, &o).unwrap();
    assert!(held.verification.ok, "{:?}", held.verification.violations);
    assert!(held.objective.planned >= free.objective.planned);
    assert!(lon(&free).value < 0.99 * b, "the constraint binds");
    assert_meets_constraints(&sc, &held);
    o.constraints.min_longitudinal_margin = Some(1.01 * b);
    let e = plan::plan_scenario(&sc, &o).unwrap_err().to_string();
    assert!(e.contains("longitudinal margin below the minimum"), "{e}");
    o.constraints.min_longitudinal_margin = Some(f64::NAN);
    let e = plan::plan_scenario(&sc, &o).unwrap_err().to_string();
    assert!(e.contains("--min-longitudinal-margin NaN"), "{e}");
}
