//! Statics on real ground (MODEL.md section 8): a planar terrain is the slope shorthand, a
//! bump and a hollow load and lift the wheels as a hand computation says, and coupled sinkage
//! leans the truck towards the softer side.
#![allow(clippy::needless_range_loop)] // per-wheel arrays side by side read best by index

use boomsim::physics::solve::{solve_pose_on, Footing, GroundPoints};
use boomsim::physics::{solve_pose, Ground, Machine, Pose, PoseResult, Soil, WheelId};
use boomsim::scenario;
use glam::{DMat3, DVec2, DVec3};

fn preset(name: &str) -> (Machine, Pose) {
    let sc = scenario::load(name, &[]).expect("preset");
    // The preset's pose with the boom turned 30 deg off the truck's axis, so that the weight
    // point sits off the centre line.
    let pose = Pose {
        theta1_rad: 30f64.to_radians(),
        ..sc.pose
    };
    (sc.machine, pose)
}

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale
}

/// The wheels' horizontal positions in the world for a truck at `origin` heading `heading_rad`.
fn horizontal(m: &Machine, origin: DVec2, heading_rad: f64) -> [DVec2; 4] {
    let (s, c) = heading_rad.sin_cos();
    WheelId::ALL.map(|w| {
        let p = m.wheels[w.index()].contact_in_truck;
        origin + DVec2::new(p.x * c - p.y * s, p.x * s + p.y * c)
    })
}

fn same_result(a: &PoseResult, b: &PoseResult, what: &str) {
    let w = a.normal_weight_n;
    assert!(
        rel(a.normal_weight_n, b.normal_weight_n, w) < 1e-9,
        "{what}"
    );
    for i in 0..4 {
        let (x, y) = (&a.wheels[i], &b.wheels[i]);
        assert_eq!(x.in_contact, y.in_contact, "{what}: wheel {i}");
        assert!(
            rel(x.normal_load_n, y.normal_load_n, w) < 1e-9,
            "{what}: wheel {i}: {} vs {}",
            x.normal_load_n,
            y.normal_load_n
        );
        assert!(
            rel(
                x.tire.sinkage_m,
                y.tire.sinkage_m,
                y.tire.sinkage_m.abs().max(1e-6)
            ) < 1e-9,
            "{what}: wheel {i} sinkage"
        );
    }
    assert!(
        rel(a.stability.margin_m, b.stability.margin_m, 1.0) < 1e-9,
        "{what}"
    );
    assert!(
        rel(
            a.total_rolling_resistance_n,
            b.total_rolling_resistance_n,
            b.total_rolling_resistance_n
        ) < 1e-9,
        "{what}"
    );
    assert!(rel(a.grade_force_n, b.grade_force_n, w) < 1e-9, "{what}");
    assert!(rel(a.side_force_n, b.side_force_n, w) < 1e-9, "{what}");
}

#[test]
fn a_planar_terrain_is_the_slope_shorthand_at_every_heading() {
    let (base, pose) = preset("paper-fig4");
    let soil = [&base.soil; 4];
    // z = z0 + b x + c y: a grade rising east and a cross slope rising north.
    for (b, c) in [
        (0.0, 0.0),
        (0.08, 0.0),
        (0.0, -0.12),
        (0.06, 0.1),
        (-0.1, 0.04),
    ] {
        for heading_deg in [0.0f64, 35.0, 90.0, 160.0, 250.0, -40.0] {
            let heading = heading_deg.to_radians();
            let origin = DVec2::new(320_000.0, 5_100_000.0);
            let points_in_world = horizontal(&base, origin, heading).map(|p| {
                DVec3::new(
                    p.x,
                    p.y,
                    150.0 + b * (p.x - origin.x) + c * (p.y - origin.y),
                )
            });
            // The slope this plane is for a truck with this heading: rises s_f forwards and
            // s_l to the left; pitch atan(s_f), then roll about the pitched x axis.
            let (sn, cs) = heading.sin_cos();
            let (s_f, s_l) = (b * cs + c * sn, -b * sn + c * cs);
            let slope = Ground {
                inclination_rad: s_f.atan(),
                side_tilt_rad: (-s_l).atan2((1.0 + s_f * s_f).sqrt()),
            };
            // That slope's truck z axis is the plane's normal, and its x axis points along the
            // heading (independent of the code under test: the rotation of MODEL.md section 2).
            let world_from_truck = DMat3::from_rotation_z(heading)
                * DMat3::from_rotation_y(-slope.inclination_rad)
                * DMat3::from_rotation_x(-slope.side_tilt_rad);
            let normal = DVec3::new(-b, -c, 1.0).normalize();
            assert!((world_from_truck * DVec3::Z - normal).length() < 1e-12);
            let fwd = world_from_truck * DVec3::X;
            assert!(fwd.truncate().perp_dot(DVec2::new(cs, sn)).abs() < 1e-12);

            let mut m = base.clone();
            m.ground = slope;
            let shorthand = solve_pose(&m, &pose).unwrap();
            let footing = Footing::on_terrain(
                GroundPoints {
                    heading_rad: heading,
                    points_in_world,
                },
                soil,
            )
            .unwrap();
            for e in footing.offset_m {
                assert!(e.abs() < 1e-9, "{:?}", footing.offset_m);
            }
            let on = solve_pose_on(&base, &pose, &footing).unwrap();
            let what = format!("grade {b}, cross {c}, heading {heading_deg} deg");
            assert!(
                (on.ground.inclination_rad - slope.inclination_rad).abs() < 1e-9,
                "{what}"
            );
            assert!(
                (on.ground.side_tilt_rad - slope.side_tilt_rad).abs() < 1e-9,
                "{what}"
            );
            same_result(&on, &shorthand, &what);
        }
    }
}

/// The paper truck with its rear track made equal to the front one (a rectangle, so that the
/// hand computation below is short).
fn rectangle_truck() -> (Machine, Pose, f64, f64) {
    let (mut m, pose) = preset("paper-fig4");
    let (l, half) = (4.19, 0.95);
    for w in WheelId::ALL {
        let x = if w.is_front() { l } else { 0.0 };
        let y = if w.index() % 2 == 0 { half } else { -half };
        m.wheels[w.index()].contact_in_truck = DVec2::new(x, y);
    }
    (m, pose, l, half)
}

fn bump_and_hollow(m: &Machine, h_m: f64) -> Footing<'_> {
    // Flat ground at z = 0, the front left wheel on a bump of h, the front right over a hollow
    // of depth h.
    let lift = [h_m, -h_m, 0.0, 0.0];
    let pts = horizontal(m, DVec2::ZERO, 0.0);
    Footing::on_terrain(
        GroundPoints {
            heading_rad: 0.0,
            points_in_world: std::array::from_fn(|i| pts[i].extend(lift[i])),
        },
        [&m.soil; 4],
    )
    .unwrap()
}

#[test]
fn bump_and_hollow_by_hand() {
    let (m, pose, l, half) = rectangle_truck();
    let k_f = m.support_stiffness_n_per_m(WheelId::FrontLeft);
    let k_r = m.support_stiffness_n_per_m(WheelId::RearLeft);
    for h in [0.005, 0.01, 0.02] {
        let footing = bump_and_hollow(&m, h);
        // Heights (h, -h, 0, 0) on the rectangle are a roll (h/2)(1, -1, 1, -1), i.e. the plane
        // z = (h / 2B) y, plus the twist (h/2)(1, -1, -1, 1), which is orthogonal to 1, x, y.
        let c = h / (2.0 * half);
        let eps = 0.5 * h / (1.0 + c * c).sqrt();
        assert!((footing.ground.side_tilt_rad + c.atan()).abs() < 1e-12);
        assert!(footing.ground.inclination_rad.abs() < 1e-12);
        let twist = [1.0, -1.0, -1.0, 1.0];
        for i in 0..4 {
            assert!((footing.offset_m[i] - eps * twist[i]).abs() < 1e-12);
        }
        let r = solve_pose_on(&m, &pose, &footing).unwrap();
        assert!(!r.rollover);
        let (w, p) = (r.normal_weight_n, r.weight_point_in_truck);
        // Four wheels, by hand: the twist is self-balanced in force and in pitch moment, so the
        // axles carry the lever-rule shares; in roll, 2B [(k_f + k_r) s_y B + (k_f - k_r) eps]
        // = W y_g.
        let front = w * p.x / l;
        let rear = w - front;
        let s_y_b = (w * p.y / (2.0 * half) - (k_f - k_r) * eps) / (k_f + k_r);
        let expect = [
            front / 2.0 + k_f * (s_y_b + eps),
            front / 2.0 - k_f * (s_y_b + eps),
            rear / 2.0 + k_r * (s_y_b - eps),
            rear / 2.0 - k_r * (s_y_b - eps),
        ];
        // These bumps are small enough to keep all four wheels down.
        assert!(expect.iter().all(|&x| x > 0.0), "h = {h}: {expect:?}");
        assert!(r.wheels.iter().all(|w| w.in_contact), "h = {h}");
        for i in 0..4 {
            assert!(
                rel(r.wheels[i].normal_load_n, expect[i], w) < 1e-9,
                "h = {h}, wheel {i}: {} vs {}",
                r.wheels[i].normal_load_n,
                expect[i]
            );
        }
        // The bump carries more than on the plane, the hollow less.
        let flat = solve_pose(&m, &pose).unwrap();
        assert!(r.wheels[0].normal_load_n > flat.wheels[0].normal_load_n);
        assert!(r.wheels[1].normal_load_n < flat.wheels[1].normal_load_n);
    }
}

#[test]
fn bump_and_hollow_lifting_the_hollow_wheel_by_hand() {
    let (m, pose, l, half) = rectangle_truck();
    // A hollow this deep leaves the front right wheel hanging (five-set rule): the other three
    // carry the barycentric shares of the weight point in the triangle FL (L, B), RL (0, B),
    // RR (0, -B), whatever their stiffnesses.
    let r = solve_pose_on(&m, &pose, &bump_and_hollow(&m, 0.3)).unwrap();
    assert!(!r.rollover);
    let (w, p) = (r.normal_weight_n, r.weight_point_in_truck);
    assert!(!r.wheels[1].in_contact && r.wheels[1].compression_m <= 0.0);
    let u_fl = p.x / l;
    let u_rr = 0.5 * (1.0 - p.y / half);
    let expect = [u_fl * w, 0.0, (1.0 - u_fl - u_rr) * w, u_rr * w];
    for i in 0..4 {
        assert!(
            rel(r.wheels[i].normal_load_n, expect[i], w) < 1e-9,
            "wheel {i}: {} vs {}",
            r.wheels[i].normal_load_n,
            expect[i]
        );
    }
}

#[test]
fn coupled_sinkage_leans_the_truck_towards_the_softer_side() {
    let (mut m, pose) = preset("soft-soil-traction");
    m.ground = Ground::default();
    let firm = m.soil.clone();
    let soft = Soil {
        name: "softer".into(),
        kc: firm.kc * 0.5,
        kphi: firm.kphi * 0.5,
        ..firm.clone()
    };
    // Left wheels (front left, rear left) on the softer soil.
    let soils = [&soft, &firm, &soft, &firm];
    let footing = Footing {
        soil: soils,
        ..Footing::uniform(&m)
    };
    let loose = solve_pose_on(&m, &pose, &footing).unwrap();
    m.options.sinkage_in_statics = true;
    let coupled = solve_pose_on(&m, &pose, &footing).unwrap();
    assert_eq!(loose.ground.side_tilt_rad, 0.0);
    // Positive side tilt: the left side lower.
    assert!(coupled.ground.side_tilt_rad > 1e-4, "{:?}", coupled.ground);
    let left = |r: &PoseResult| r.wheels[0].normal_load_n + r.wheels[2].normal_load_n;
    assert!(
        left(&coupled) > left(&loose),
        "{} vs {}",
        left(&coupled),
        left(&loose)
    );
    // The left wheels sink deeper than the right ones.
    assert!(coupled.wheels[0].tire.sinkage_m > coupled.wheels[1].tire.sinkage_m);
    // The same truck on the firm soil alone, coupled: the boom's offset load tilts it a little
    // (towards the boom, which is on the left at theta1 = 30 deg), less than the soft left side.
    let even = solve_pose_on(&m, &pose, &Footing::uniform(&m)).unwrap();
    assert!(
        even.ground.side_tilt_rad < coupled.ground.side_tilt_rad,
        "{:?} vs {:?}",
        even.ground,
        coupled.ground
    );
}

#[test]
fn the_machine_footing_is_solve_pose() {
    let (m, pose) = preset("side-slope-rollover");
    let a = solve_pose(&m, &pose).unwrap();
    let b = solve_pose_on(&m, &pose, &Footing::uniform(&m)).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.ground, m.ground);
    assert_eq!(a.ground_offset_m, [0.0; 4]);
}

#[test]
fn the_sweep_refuses_coupled_sinkage() {
    use boomsim::sweep::grid::{GridSpec, PoseGrid};
    use boomsim::sweep::kernel::{Kernel, KernelError};
    let (mut m, _) = preset("paper-fig4");
    let grid = PoseGrid::new(&m, GridSpec::default()).unwrap();
    m.options.sinkage_in_statics = true;
    let e = Kernel::new(&m, &grid).err().expect("refused");
    assert_eq!(e, KernelError::SinkageInStatics);
    assert!(e.to_string().contains("model.sinkage_in_statics"), "{e}");
}
