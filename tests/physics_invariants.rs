//! Physics invariants over seeded random inputs: equilibrium, symmetry, the contact-set rule,
//! rollover at the polygon edge, the contact solve and the published rows.

use boomsim::physics::statics::{solve_by_removal, solve_exact, Support};
use boomsim::physics::terra::{elastic, solve_tire};
use boomsim::physics::{solve_pose, EntryArcModel, Ground, Machine, Pose, Warning};
use boomsim::scenario;
use glam::DVec2;

/// xorshift64*: a small seeded generator, so runs are repeatable without a dependency.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn paper() -> scenario::Scenario {
    scenario::load("paper-fig4", &[]).expect("paper preset")
}

fn random_pose(rng: &mut Rng, m: &Machine) -> Pose {
    let l = &m.boom.limits;
    Pose {
        theta1_rad: rng.range(l.theta1_rad[0], l.theta1_rad[1]),
        theta2_rad: rng.range(l.theta2_rad[0], l.theta2_rad[1]),
        theta3_rad: rng.range(l.theta3_rad[0], l.theta3_rad[1]),
        theta4_rad: rng.range(l.theta4_rad[0], l.theta4_rad[1]),
        ext_m: rng.range(l.ext_m[0], l.ext_m[1]),
    }
}

#[test]
fn reactions_balance_weight_and_moments_over_random_poses_slopes_and_masses() {
    let base = paper();
    let mut rng = Rng(0x5eed_b00f);
    let mut checked = 0;
    for _ in 0..400 {
        let mut m = base.machine.clone();
        m.ground = Ground {
            side_tilt_rad: rng.range(-12.0, 12.0).to_radians(),
            inclination_rad: rng.range(-12.0, 12.0).to_radians(),
        };
        m.boom.payload_kg = rng.range(0.0, 400.0);
        for p in &mut m.parts {
            p.mass_kg *= rng.range(0.7, 1.3);
        }
        let pose = random_pose(&mut rng, &m);
        let r = solve_pose(&m, &pose).expect("solve");
        if r.rollover {
            continue;
        }
        checked += 1;
        let w = r.normal_weight_n;
        let sum: f64 = r.wheels.iter().map(|w| w.normal_load_n).sum();
        assert!((sum - w).abs() <= 1e-9 * w, "sum {sum} vs {w}");
        let mx: f64 = r
            .wheels
            .iter()
            .map(|wh| wh.normal_load_n * m.wheels[wh.id.index()].contact_in_truck.x)
            .sum();
        let my: f64 = r
            .wheels
            .iter()
            .map(|wh| wh.normal_load_n * m.wheels[wh.id.index()].contact_in_truck.y)
            .sum();
        let p = r.weight_point_in_truck;
        let scale = w * 5.0;
        assert!(
            (mx - w * p.x).abs() <= 1e-9 * scale,
            "moment about y: {mx} vs {}",
            w * p.x
        );
        assert!(
            (my - w * p.y).abs() <= 1e-9 * scale,
            "moment about x: {my} vs {}",
            w * p.y
        );
        assert!(r.wheels.iter().all(|w| w.normal_load_n >= 0.0));
    }
    assert!(checked > 200, "most random cases stand ({checked})");
}

#[test]
fn symmetric_poses_give_symmetric_loads() {
    let s = paper();
    let at = |deg: f64| {
        let mut p = s.pose;
        p.theta1_rad = deg.to_radians();
        solve_pose(&s.machine, &p).unwrap()
    };
    for deg in [0.0, 180.0] {
        let r = at(deg);
        let l: Vec<f64> = r.wheels.iter().map(|w| w.normal_load_n).collect();
        assert!(
            (l[0] - l[1]).abs() < 1e-6 && (l[2] - l[3]).abs() < 1e-6,
            "{deg}: {l:?}"
        );
    }
    for deg in [30.0, 90.0, 135.0] {
        let a = at(deg);
        let b = at(360.0 - deg);
        let (la, lb): (Vec<f64>, Vec<f64>) = (
            a.wheels.iter().map(|w| w.normal_load_n).collect(),
            b.wheels.iter().map(|w| w.normal_load_n).collect(),
        );
        assert!(
            (la[0] - lb[1]).abs() < 1e-6 && (la[2] - lb[3]).abs() < 1e-6,
            "{deg}: {la:?} vs {lb:?}"
        );
        assert!((a.total_rolling_resistance_n - b.total_rolling_resistance_n).abs() < 1e-6);
    }
}

#[test]
fn exact_contact_set_equals_the_removal_rule_on_random_layouts() {
    let mut rng = Rng(42);
    let mut lifted = 0;
    for _ in 0..50_000 {
        // A random convex-ish quadrilateral: front and rear axles with random tracks and offsets.
        let wb = rng.range(2.0, 6.0);
        let (tf, tr) = (rng.range(1.2, 2.4), rng.range(1.2, 2.4));
        let (of, or) = (rng.range(-0.3, 0.3), rng.range(-0.3, 0.3));
        let at = [
            DVec2::new(wb, of + tf / 2.0),
            DVec2::new(wb, of - tf / 2.0),
            DVec2::new(0.0, or + tr / 2.0),
            DVec2::new(0.0, or - tr / 2.0),
        ];
        let s: [Support; 4] = std::array::from_fn(|i| Support {
            at: at[i],
            stiffness_n_per_m: rng.range(5e4, 2e6),
        });
        let p = DVec2::new(rng.range(-0.5, wb + 0.5), rng.range(-1.4, 1.4));
        let w = rng.range(1e3, 1e5);
        let a = solve_exact(&s, w, p);
        let b = solve_by_removal(&s, w, p);
        match (a, b) {
            (Ok(a), Ok(b)) => {
                assert_eq!(a.in_contact, b.in_contact, "p {p}");
                for i in 0..4 {
                    assert!((a.load_n[i] - b.load_n[i]).abs() <= 1e-9 * w);
                }
                if a.in_contact.iter().any(|c| !c) {
                    lifted += 1;
                }
            }
            (Err(_), Err(_)) => {}
            (a, b) => panic!("rules disagree at {p}: {a:?} vs {b:?}"),
        }
    }
    assert!(lifted > 1000, "the sample exercises lift-off ({lifted})");
}

#[test]
fn rollover_just_inside_and_just_outside_the_support_polygon() {
    // Boom over the left side, fully out; find the payload at which the margin reaches zero.
    let s = paper();
    let mut pose = s.pose;
    pose.theta1_rad = 90f64.to_radians();
    let margin = |payload: f64| {
        let mut m = s.machine.clone();
        m.boom.payload_kg = payload;
        solve_pose(&m, &pose).unwrap()
    };
    let (mut lo, mut hi) = (0.0, 5000.0);
    assert!(!margin(lo).rollover && margin(hi).rollover);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if margin(mid).stability.margin_m > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let inside = margin(lo * (1.0 - 1e-6));
    let outside = margin(hi * (1.0 + 1e-6));
    assert!(!inside.rollover && inside.stability.margin_m > 0.0);
    assert!(inside.stability.moment_ratio.unwrap() > 1.0);
    assert!(outside.rollover && outside.stability.margin_m < 0.0);
    assert!(outside.stability.moment_ratio.unwrap() < 1.0);
    assert_eq!(outside.stability.tipping_edge.describe(), "left side");
    assert!(outside.warnings.iter().any(|w| w.wheel.is_none()
        && matches!(w.warning, Warning::Rollover { edge, overhang_m }
            if edge == outside.stability.tipping_edge && overhang_m == -outside.stability.margin_m)
        && w.to_string().starts_with("ROLLOVER")));
    // Just inside, the right-hand wheels have lifted: the truck stands on the left edge.
    assert!(
        !inside.wheels[1].in_contact && !inside.wheels[3].in_contact
            || inside.wheels[1].normal_load_n < 1.0
    );
}

#[test]
fn rolling_resistance_grows_with_load_and_the_balance_holds() {
    let s = paper();
    let m = &s.machine;
    for tire in &m.tires {
        for model in [EntryArcModel::Paper, EntryArcModel::Exact] {
            let mut opts = m.options;
            opts.entry_arc = model;
            let mut prev = 0.0;
            for i in 1..=80 {
                let w = 500.0 * i as f64;
                let st = solve_tire(tire, &m.soil, w, &opts, m.ground_clearance_m).unwrap();
                assert!(
                    st.rolling_resistance_n > prev,
                    "{} {model:?} at {w}",
                    tire.name
                );
                prev = st.rolling_resistance_n;
                let c = elastic::solve(tire, &m.soil, w, model).unwrap();
                assert!(elastic::residual(tire, &m.soil, w, model, &c) <= 1e-9);
            }
        }
    }
}

#[test]
fn the_well_posed_solve_lands_where_model_md_says() {
    // MODEL.md section 7: the well-posed solve gives R_x about 1.476 kN (front, 11 kN) and
    // 3.140 kN (rear, 23 kN), not the printed 1.4197 / 3.117. "About" = to the 4 digits given.
    let s = paper();
    let m = &s.machine;
    for (name, w, expect_n) in [("front", 11e3, 1476.0), ("rear", 23e3, 3140.0)] {
        let t = m.tires.iter().find(|t| t.name == name).unwrap();
        let st = solve_tire(t, &m.soil, w, &m.options, m.ground_clearance_m).unwrap();
        let rx_n = st.rolling_resistance_n;
        assert!((rx_n - expect_n).abs() < 1.5, "{name}: {rx_n} N");
    }
}

#[test]
fn a_lifted_wheel_carries_nothing_and_is_reported() {
    let s = paper();
    let mut m = s.machine.clone();
    m.boom.payload_kg = 300.0;
    let mut pose = s.pose;
    pose.theta1_rad = 90f64.to_radians();
    let r = solve_pose(&m, &pose).unwrap();
    assert!(!r.rollover);
    let lifted: Vec<_> = r.wheels.iter().filter(|w| !w.in_contact).collect();
    assert_eq!(
        lifted.len(),
        1,
        "{:?}",
        r.wheels.iter().map(|w| w.normal_load_n).collect::<Vec<_>>()
    );
    assert_eq!(lifted[0].normal_load_n, 0.0);
    assert_eq!(lifted[0].tire.rolling_resistance_n, 0.0);
    assert!(lifted[0].compression_m < 0.0);
    let lift: Vec<_> = r
        .warnings
        .iter()
        .filter(|w| w.code() == "wheel_lifted_off")
        .collect();
    assert_eq!(lift.len(), 1, "{:?}", r.warnings);
    assert_eq!(lift[0].wheel, Some(lifted[0].id));
    assert_eq!(
        lift[0].warning,
        Warning::LiftedOff {
            clearance_m: -lifted[0].compression_m
        }
    );
    assert!(
        lift[0]
            .to_string()
            .starts_with(&format!("{} wheel lifted off (", lifted[0].id.name())),
        "{}",
        lift[0]
    );
}

/// Issue 11: at the point of lift-off the rear right wheel carried 3.1e-12 N and its flexing
/// resistance read 0/0. Approached from both sides (still loaded, already lifted) every wheel
/// quantity is finite, and the lifting wheel's load, resistance and coefficient go to 0.
#[test]
fn the_lift_off_point_is_continuous_from_both_sides() {
    let s = paper();
    let mut m = s.machine.clone();
    m.boom.payload_kg = 300.0;
    let theta_star = 49.84028058607223f64;
    let at = |d_deg: f64| {
        let mut pose = s.pose;
        pose.theta1_rad = (theta_star + d_deg).to_radians();
        solve_pose(&m, &pose).unwrap_or_else(|e| panic!("{d_deg:e} deg: {e}"))
    };
    let rr = 3;
    let finite = |r: &boomsim::physics::PoseResult| {
        let rec = boomsim::report::SolveRecord::from(r);
        boomsim::report::ensure_finite(&rec).unwrap();
    };
    finite(&at(0.0));
    let steps: Vec<f64> = (1..=12).map(|k| 10f64.powi(-k)).collect();
    let mut sides = Vec::new();
    for sign in [-1.0, 1.0] {
        let rs: Vec<_> = steps.iter().map(|&d| at(sign * d)).collect();
        rs.iter().for_each(finite);
        let w: Vec<f64> = rs.iter().map(|r| r.wheels[rr].normal_load_n).collect();
        let rx: Vec<f64> = rs
            .iter()
            .map(|r| r.wheels[rr].tire.rolling_resistance_n)
            .collect();
        let f: Vec<f64> = rs
            .iter()
            .map(|r| r.wheels[rr].tire.rolling_resistance_coefficient)
            .collect();
        if w[0] == 0.0 {
            // The lifted side: nothing at all.
            assert!(
                w.iter().chain(&rx).chain(&f).all(|&x| x == 0.0),
                "{w:?} {rx:?}"
            );
            // Lifted at 0.1 deg past the point; closer, a load within the statics' sign
            // tolerance (1e-12 of the weight) may still count as contact, carrying 0.
            assert!(!rs[0].wheels[rr].in_contact);
        } else {
            // The loaded side, down to loads of rounding size (the load is linear in the angle
            // near the crossing, so 11 decades of angle are about 11 of load).
            for i in 1..steps.len() {
                assert!(
                    w[i] <= w[i - 1] && rx[i] <= rx[i - 1] && f[i] <= f[i - 1],
                    "{w:?}\n{rx:?}\n{f:?}"
                );
            }
            // R_x goes like W^1.38 (rigid-like entry arc, n = 0.8), f like W^0.38.
            assert!(rx[9] < 1e-6 * rx[0], "{rx:?}");
            assert!(f[9] < 1e-2 * f[0], "{f:?}");
        }
        sides.push(rs);
    }
    // One side loaded, one lifted: the window straddles lift-off.
    let loaded = |rs: &Vec<boomsim::physics::PoseResult>| rs[0].wheels[rr].normal_load_n > 0.0;
    assert!(loaded(&sides[0]) != loaded(&sides[1]));
    // And the rest of the truck does not jump across it.
    let total = |r: &boomsim::physics::PoseResult| r.total_rolling_resistance_n;
    let (a, b) = (total(&sides[0][11]), total(&sides[1][11]));
    assert!((a - b).abs() < 1e-6 * a, "{a} vs {b}");
}
