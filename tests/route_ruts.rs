//! Route kinematics and the rut field with the multi-pass rule (MODEL.md section 8), checked
//! against closed forms: a straight, off-tracking on a circular arc, continuity through rounded
//! corners, and the multi-pass cases the rule exists for (a second pass, a heavier second pass,
//! the rear duals in the front tires' ruts).

use boomsim::physics::model::{ModeSetting, ModelOptions, Soil, Tire};
use boomsim::physics::reference::{medium_mineral_soil, tire_225_70r19_5};
use boomsim::physics::terra::{kc_divisor, resistance::compaction_n, solve_tire, TireState};
use boomsim::physics::terrain::route::{wheel_ground_points, Route};
use boomsim::physics::terrain::ruts::{
    multi_pass, pass_over_rut, Footprint, RutField, RutPass, WheelTrack, TILE_CELLS,
};
use boomsim::physics::terrain::Surface;
use glam::DVec2;

const CELL_M: f64 = 0.02;

struct Plane {
    grade: f64,
    cross: f64,
}

impl Surface for Plane {
    fn elevation_m(&self, at: DVec2) -> f64 {
        self.grade * at.x + self.cross * at.y
    }
}

fn p(x: f64, y: f64) -> DVec2 {
    DVec2::new(x, y)
}

/// Distances 0 to the route's end in about `step_m` steps, both ends included.
fn stations(route: &Route, step_m: f64) -> Vec<f64> {
    let n = (route.length_m() / step_m).round() as usize;
    (0..=n)
        .map(|k| route.length_m() * (k as f64 / n as f64))
        .collect()
}

#[test]
fn a_straight_segment_is_exact() {
    let route = Route::new(&[p(1.0, 2.0), p(4.0, 6.0)], 2.0, 2.0).unwrap();
    assert_eq!(route.length_m(), 5.0);
    let pose = route.pose_at(2.5).unwrap();
    assert!(
        pose.origin_in_world.distance(p(2.5, 4.0)) < 1e-14,
        "{pose:?}"
    );
    assert!((pose.heading_rad - 4f64.atan2(3.0)).abs() < 1e-15);
    assert_eq!(pose.curvature_per_m, 0.0);
    let end = route.pose_at(5.0).unwrap();
    assert!(end.origin_in_world.distance(p(4.0, 6.0)) < 1e-14);
    // A point 2 m ahead and 1 m to the left of the rear axle centre.
    let (f, l) = (p(0.6, 0.8), p(-0.8, 0.6));
    let ahead = pose.point_in_world(p(2.0, 1.0));
    assert!(ahead.distance(p(2.5, 4.0) + 2.0 * f + l) < 1e-14);
}

#[test]
fn off_tracking_on_an_arc_is_the_closed_form() {
    // 20 m east then 20 m north, corner radius R: the arc runs from (20 - R, 0) to (20, R)
    // about the centre (20 - R, R).
    let r = 8.0;
    let (wheelbase, track) = (3.9, 1.8);
    let route = Route::new(&[p(0.0, 0.0), p(20.0, 0.0), p(20.0, 20.0)], r, 1.0).unwrap();
    let centre = p(20.0 - r, r);
    let contacts = [
        p(wheelbase, 0.5 * track),
        p(wheelbase, -0.5 * track),
        p(0.0, 0.5 * track),
        p(0.0, -0.5 * track),
    ];
    let plane = Plane {
        grade: 0.05,
        cross: -0.02,
    };
    let arc_m = 0.5 * std::f64::consts::PI * r;
    for k in 0..=20 {
        let s = 20.0 - r + arc_m * (k as f64 + 0.5) / 21.0;
        let pose = route.pose_at(s).unwrap();
        assert!((pose.curvature_per_m - 1.0 / r).abs() < 1e-15);
        // The rear axle centre stays on the arc, heading along its tangent.
        let spoke = pose.origin_in_world - centre;
        assert!((spoke.length() - r).abs() < 1e-12, "s {s}: {pose:?}");
        assert!(spoke.dot(pose.forward_in_world()).abs() < 1e-12);
        // The front axle centre runs at sqrt(R^2 + L^2): it off-tracks outwards by that
        // minus R; each wheel at sqrt((R -+ t/2)^2 + L^2), the left one inside the turn.
        let front = pose.point_in_world(p(wheelbase, 0.0));
        let front_radius = (r * r + wheelbase * wheelbase).sqrt();
        assert!((front.distance(centre) - front_radius).abs() < 1e-12);
        let off_tracking = front.distance(centre) - spoke.length();
        assert!((off_tracking - (front_radius - r)).abs() < 1e-12);
        let ground = wheel_ground_points(pose, &contacts, &plane).unwrap();
        let radii = [
            ((r - 0.5 * track).powi(2) + wheelbase * wheelbase).sqrt(),
            ((r + 0.5 * track).powi(2) + wheelbase * wheelbase).sqrt(),
            r - 0.5 * track,
            r + 0.5 * track,
        ];
        for (g, want) in ground.iter().zip(radii) {
            assert!((g.truncate().distance(centre) - want).abs() < 1e-12, "{g}");
            assert!((g.z - plane.elevation_m(g.truncate())).abs() < 1e-15);
        }
    }
}

#[test]
fn the_heading_is_continuous_through_rounded_corners() {
    let waypoints = [
        p(0.0, 0.0),
        p(15.0, 0.0),
        p(25.0, 12.0),
        p(10.0, 30.0),
        p(-5.0, 22.0),
    ];
    let r = 4.0;
    let route = Route::new(&waypoints, r, 1.0).unwrap();
    let step_m = 0.01;
    let s = stations(&route, step_m);
    let poses: Vec<_> = s.iter().map(|&d| route.pose_at(d).unwrap()).collect();
    let ds = s[1] - s[0];
    for w in poses.windows(2) {
        // Heading changes at most by ds / R, the position at most by ds.
        assert!((w[1].heading_rad - w[0].heading_rad).abs() <= ds / r + 1e-12);
        assert!(w[1].origin_in_world.distance(w[0].origin_in_world) <= ds + 1e-12);
    }
    // The total turn is the sum of the polyline's turning angles.
    let seg: Vec<DVec2> = waypoints.windows(2).map(|w| w[1] - w[0]).collect();
    let total: f64 = seg.windows(2).map(|w| w[0].angle_to(w[1])).sum();
    let turned = poses.last().unwrap().heading_rad - poses[0].heading_rad;
    assert!((turned - total).abs() < 1e-12, "{turned} vs {total}");

    // With radius 0 the heading jumps at each corner by its turning angle.
    let sharp = Route::new(&waypoints, 0.0, 1.0).unwrap();
    let corner_m = seg[0].length();
    let jump = sharp.pose_at(corner_m).unwrap().heading_rad
        - sharp.pose_at(corner_m - 1e-9).unwrap().heading_rad;
    assert!((jump - seg[0].angle_to(seg[1])).abs() < 1e-12);
}

#[test]
fn distance_and_time_round_trip() {
    let route = Route::new(&[p(0.0, 0.0), p(30.0, 0.0), p(30.0, 25.0)], 5.0, 1.7).unwrap();
    assert!((route.duration_s() - route.length_m() / 1.7).abs() < 1e-12);
    for d in stations(&route, 0.37) {
        let t = route.time_at_s(d).unwrap();
        assert!((t * 1.7 - d).abs() <= 1e-12 * d.max(1.0));
        let back = route.distance_at_m(t).unwrap();
        assert!(
            (back - d).abs() <= 1e-12 * d.max(1.0),
            "{d} -> {t} -> {back}"
        );
    }
    assert!(route.distance_at_m(route.duration_s() * 1.001).is_err());
}

/// One wheel position: where it is on the truck and its solved (virgin-soil) state.
struct Wheel<'a> {
    contact_in_truck: DVec2,
    state: &'a TireState,
}

/// Drives the route once at `step_m` steps: at each station, each wheel reads the mean rut
/// depth over its footprint and passes over it; its stamps follow once it has rolled clear.
/// Returns the passes, `[station][wheel]`.
fn drive(
    route: &Route,
    field: &mut RutField,
    wheels: &[Wheel],
    soil: &Soil,
    step_m: f64,
) -> Vec<(f64, Vec<RutPass>)> {
    let mut tracks: Vec<WheelTrack> = wheels.iter().map(|_| WheelTrack::new()).collect();
    let mut out = Vec::new();
    for s in stations(route, step_m) {
        let pose = route.pose_at(s).unwrap();
        let mut passes = Vec::new();
        for (wheel, track) in wheels.iter().zip(&mut tracks) {
            let centre = pose.point_in_world(wheel.contact_in_truck);
            let fp = Footprint::of_tire(centre, pose.heading_rad, wheel.state).unwrap();
            track.release(field, &fp);
            let pass = pass_over_rut(wheel.state, soil, field.mean_depth_m(&fp)).unwrap();
            track.hold(fp, wheel.state.sinkage_m).unwrap();
            passes.push(pass);
        }
        out.push((s, passes));
    }
    for track in &mut tracks {
        track.flush(field);
    }
    out
}

fn solve(tire: &Tire, soil: &Soil, load_n: f64) -> TireState {
    solve_tire(tire, soil, load_n, &ModelOptions::default(), 1.0).unwrap()
}

#[test]
fn a_wheel_never_reads_the_rut_it_is_making() {
    let soil = medium_mineral_soil();
    let state = solve(&tire_225_70r19_5(true), &soil, 11e3);
    let route = Route::new(&[p(0.3, 0.4137), p(5.3, 0.4137)], 0.0, 1.0).unwrap();
    let mut field = RutField::new(CELL_M).unwrap();
    let wheel = Wheel {
        contact_in_truck: DVec2::ZERO,
        state: &state,
    };
    let passes = drive(&route, &mut field, &[wheel], &soil, 0.01);
    for (s, pass) in &passes {
        assert_eq!(pass[0].rut_depth_m, 0.0, "at {s} m");
        assert_eq!(
            pass[0].compaction_resistance_n, state.compaction_resistance_n,
            "at {s} m"
        );
    }
    // It left its rut behind: z0 along the whole track.
    for x in [0.4, 2.0, 5.2] {
        assert_eq!(field.depth_at_m(p(x, 0.4137)), state.sinkage_m);
    }
    // Stamping at once instead would have the wheel read its own rut one step later.
    let mut naive = RutField::new(CELL_M).unwrap();
    let a = Footprint::of_tire(p(1.0, 0.4137), 0.0, &state).unwrap();
    let b = Footprint::of_tire(p(1.01, 0.4137), 0.0, &state).unwrap();
    naive.stamp(&a, state.sinkage_m).unwrap();
    assert!(naive.mean_depth_m(&b) > 0.9 * state.sinkage_m);
}

/// Reference front tires (single) at `(wheelbase, +-track/2)`, rear duals at `(0, +-track/2)`.
fn truck<'a>(front: &'a TireState, rear: &'a TireState) -> [Wheel<'a>; 4] {
    let (wheelbase, half_track) = (3.9, 0.9537);
    [
        (p(wheelbase, half_track), front),
        (p(wheelbase, -half_track), front),
        (p(0.0, half_track), rear),
        (p(0.0, -half_track), rear),
    ]
    .map(|(contact_in_truck, state)| Wheel {
        contact_in_truck,
        state,
    })
}

#[test]
fn a_second_pass_with_the_same_loads_has_no_compaction_resistance() {
    let soil = medium_mineral_soil();
    let front = solve(&tire_225_70r19_5(true), &soil, 11e3);
    let rear = solve(&tire_225_70r19_5(false), &soil, 23e3);
    let wheels = truck(&front, &rear);
    // A route with a curve, so the footprints turn across the grid.
    let route = Route::new(&[p(0.0, 0.0), p(6.0, 0.0), p(12.0, 4.0)], 6.0, 1.0).unwrap();
    let mut field = RutField::new(CELL_M).unwrap();
    let first = drive(&route, &mut field, &wheels, &soil, 0.02);
    // First pass: the front wheels compact virgin soil in full.
    for (_, passes) in &first {
        for pass in &passes[..2] {
            assert_eq!(pass.compaction_resistance_n, front.compaction_resistance_n);
        }
    }
    let second = drive(&route, &mut field, &wheels, &soil, 0.02);
    for (s, passes) in &second {
        for (pass, wheel) in passes.iter().zip(&wheels) {
            assert!(pass.in_rut, "at {s} m: {pass:?}");
            assert_eq!(pass.compaction_resistance_n, 0.0, "at {s} m");
            assert_eq!(pass.sinkage_m, pass.rut_depth_m);
            assert!(pass.sinkage_m >= wheel.state.sinkage_m);
            // Flexing is unchanged, so the pass costs the flexing resistance alone.
            assert_eq!(
                pass.rolling_resistance_n(wheel.state),
                wheel.state.flexing_resistance_n
            );
        }
    }
}

#[test]
fn a_heavier_second_pass_pays_exactly_the_increment() {
    // Rigid mode: the patch is the section width wide at every load and longer than wide, so
    // both passes have the same b and kc divisor and the light pass's rut is as wide as the
    // heavy wheel's footprint.
    let soil = medium_mineral_soil();
    let mut tire = tire_225_70r19_5(true);
    tire.mode = ModeSetting::Rigid;
    let light = solve(&tire, &soil, 10e3);
    let heavy = solve(&tire, &soil, 16e3);
    assert_eq!(light.contact_width_m, heavy.contact_width_m);
    assert!(light.contact_length_m > light.contact_width_m);
    assert!(heavy.sinkage_m > light.sinkage_m);
    let route = Route::new(&[p(0.0, 0.2913), p(6.0, 0.2913)], 0.0, 1.0).unwrap();
    let mut field = RutField::new(CELL_M).unwrap();
    let at = |state| {
        [Wheel {
            contact_in_truck: DVec2::ZERO,
            state,
        }]
    };
    drive(&route, &mut field, &at(&light), &soil, 0.01);
    let second = drive(&route, &mut field, &at(&heavy), &soil, 0.01);
    let increment = heavy.compaction_resistance_n - light.compaction_resistance_n;
    let mut checked = 0;
    for (s, passes) in &second {
        // Where the heavy footprint lies wholly on the light pass's rut.
        let half = 0.5 * heavy.contact_length_m;
        if *s < half + CELL_M || *s > route.length_m() - half - CELL_M {
            continue;
        }
        let pass = passes[0];
        assert_eq!(pass.rut_depth_m, light.sinkage_m, "at {s} m");
        assert!(!pass.in_rut);
        assert!(
            (pass.compaction_resistance_n - increment).abs() <= 1e-12 * increment,
            "at {s} m: {} vs {increment}",
            pass.compaction_resistance_n
        );
        checked += 1;
    }
    assert!(checked > 500);
}

/// Rows of `CELL_M` cells whose centres lie within `half_m` of `y_m`, counted one by one.
fn rows_within(y_m: f64, half_m: f64) -> usize {
    let lo = ((y_m - half_m) / CELL_M).floor() as i64 - 2;
    let hi = ((y_m + half_m) / CELL_M).ceil() as i64 + 2;
    (lo..=hi)
        .filter(|&j| ((j as f64 + 0.5) * CELL_M - y_m).abs() <= half_m)
        .count()
}

#[test]
fn the_rear_duals_run_in_the_front_tires_ruts() {
    let soil = medium_mineral_soil();
    let front = solve(&tire_225_70r19_5(true), &soil, 11e3);
    let rear = solve(&tire_225_70r19_5(false), &soil, 23e3);
    // The front rut is narrower than the dual pair's patch and lies within it.
    assert!(front.contact_width_m < rear.contact_width_m);
    let wheels = truck(&front, &rear);
    let route = Route::new(&[p(0.0, 0.0), p(10.0, 0.0)], 0.0, 1.0).unwrap();
    let mut field = RutField::new(CELL_M).unwrap();
    let passes = drive(&route, &mut field, &wheels, &soil, 0.01);
    let y = wheels[2].contact_in_truck.y;
    // Heading along x: both patches are whole columns of cells, so the rear patch's mean is
    // the front depth times the share of its rows that the front rut covers.
    let share = rows_within(y, 0.5 * front.contact_width_m) as f64
        / rows_within(y, 0.5 * rear.contact_width_m) as f64;
    let z_prev = front.sinkage_m * share;
    let n1 = soil.n + 1.0;
    let b = rear.contact_width_m;
    let d = kc_divisor(b, rear.contact_length_m);
    let want_rc = b * (soil.kc / d + soil.kphi) * (rear.sinkage_m.powf(n1) - z_prev.powf(n1)) / n1;
    let mut checked = 0;
    for (s, passes) in &passes {
        let rear_pass = passes[2];
        // The rear patch wholly on ground the front tire has left.
        if *s < 3.9 + 0.5 * rear.contact_length_m + CELL_M {
            assert!(rear_pass.rut_depth_m < z_prev + 1e-15, "at {s} m");
            continue;
        }
        assert!(
            (rear_pass.rut_depth_m - z_prev).abs() <= 1e-15,
            "at {s} m: {} vs {z_prev}",
            rear_pass.rut_depth_m
        );
        assert!(!rear_pass.in_rut);
        assert!((rear_pass.compaction_resistance_n - want_rc).abs() <= 1e-9 * want_rc);
        assert!(rear_pass.compaction_resistance_n < rear.compaction_resistance_n);
        // Both sides alike.
        assert_eq!(passes[3].rut_depth_m, rear_pass.rut_depth_m);
        checked += 1;
    }
    assert!(checked > 500);
    // After the pass the rut is as deep as the deeper of the two tires made it.
    assert_eq!(
        field.depth_at_m(p(6.0, y)),
        front.sinkage_m.max(rear.sinkage_m)
    );
}

/// A seeded xorshift in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn stamping_is_a_max_and_does_not_depend_on_the_order() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let stamps: Vec<(Footprint, f64)> = (0..40)
        .map(|_| {
            let centre = p(rng.next() * 1.6 - 0.8, rng.next() * 1.6 - 0.8);
            let fp = Footprint::new(
                centre,
                rng.next() * 6.3,
                0.1 + 0.3 * rng.next(),
                0.05 + 0.25 * rng.next(),
            )
            .unwrap();
            (fp, 0.1 * rng.next())
        })
        .collect();
    let mut forward = RutField::new(CELL_M).unwrap();
    let mut backward = RutField::new(CELL_M).unwrap();
    for (fp, z) in &stamps {
        forward.stamp(fp, *z).unwrap();
    }
    for (fp, z) in stamps.iter().rev() {
        backward.stamp(fp, *z).unwrap();
    }
    assert_eq!(forward, backward);
    // Each cell holds the deepest stamp whose footprint contains its centre, or 0.
    let mut written = 0;
    for j in -60..60 {
        for i in -60..60 {
            let c = p(i as f64 + 0.5, j as f64 + 0.5) * CELL_M;
            let want = stamps
                .iter()
                .filter(|(fp, _)| fp.contains(c))
                .map(|(_, z)| *z)
                .fold(0.0, f64::max);
            assert_eq!(forward.depth_at_m(c), want, "cell ({i}, {j})");
            written += usize::from(want > 0.0);
        }
    }
    assert!(written > 1000);
    // And the mean over a footprint is the mean of those cells.
    let probe = Footprint::new(p(0.05, -0.1), 0.4, 0.3, 0.2).unwrap();
    let (mut sum, mut count) = (0.0, 0);
    for j in -60..60 {
        for i in -60..60 {
            let c = p(i as f64 + 0.5, j as f64 + 0.5) * CELL_M;
            if probe.contains(c) {
                sum += forward.depth_at_m(c);
                count += 1;
            }
        }
    }
    assert!((forward.mean_depth_m(&probe) - sum / count as f64).abs() < 1e-15);
}

#[test]
fn a_1_km_route_allocates_only_the_tiles_along_its_band() {
    // The band straddles a tile row boundary (0.64 m): two rows of tiles along it.
    let (x0, y0, length, width) = (0.0071, 0.6137, 0.3, 0.5);
    let mut field = RutField::new(CELL_M).unwrap();
    // Stamps every 0.25 m with 0.3 m long footprints: a continuous band, 1 km long.
    let n = 4000;
    for k in 0..=n {
        let x = x0 + 1000.0 * k as f64 / n as f64;
        let fp = Footprint::new(p(x, y0), 0.0, length, width).unwrap();
        field.stamp(&fp, 0.05).unwrap();
    }
    // Cells with centres in [x0 - l/2, x0 + 1000 + l/2] x [y0 - w/2, y0 + w/2], by tiles.
    let first = |lo: f64| (lo / CELL_M - 0.5).ceil() as i64;
    let last = |hi: f64| (hi / CELL_M - 0.5).floor() as i64;
    let tiles = |a: i64, b: i64| {
        let t = TILE_CELLS as i64;
        (b.div_euclid(t) - a.div_euclid(t) + 1) as usize
    };
    let columns = tiles(first(x0 - 0.5 * length), last(x0 + 1000.0 + 0.5 * length));
    let rows = tiles(first(y0 - 0.5 * width), last(y0 + 0.5 * width));
    assert_eq!(rows, 2);
    assert_eq!(field.tile_count(), columns * rows);
    let tile_bytes = TILE_CELLS * TILE_CELLS * std::mem::size_of::<f64>();
    assert_eq!(field.allocated_bytes(), field.tile_count() * tile_bytes);
    // A dense grid over 1 km x 1 km would be 2.5e9 cells, 20 GB.
    let dense_bytes = (1000.0 / CELL_M).powi(2) * 8.0;
    assert!((field.allocated_bytes() as f64) < 2e-3 * dense_bytes);
    // The band itself: 1000 m x 0.5 m at 2 cm is 1.25e6 cells; two rows of 0.64 m tiles hold
    // 1.28 m / 0.5 m = 2.56 times that.
    let band_cells = 1000.0 * width / (CELL_M * CELL_M);
    let tile_cells = (field.tile_count() * TILE_CELLS * TILE_CELLS) as f64;
    assert!(tile_cells < 2.6 * band_cells, "{tile_cells} cells");
}

#[test]
fn the_multi_pass_rule_on_the_reference_soil_matches_eq12_differences() {
    // The rule's work from z_prev to z0 is eq. 12 at z0 minus eq. 12 at z_prev, same patch.
    let soil = medium_mineral_soil();
    let (b, d) = (0.2019, 0.2019);
    for (z0, zp) in [(0.08, 0.0), (0.08, 0.03), (0.12, 0.0799)] {
        let pass = multi_pass(&soil, b, d, z0, zp).unwrap();
        let want = compaction_n(&soil, b, d, z0) - compaction_n(&soil, b, d, zp);
        assert!((pass.compaction_resistance_n - want).abs() <= 1e-12 * want);
    }
}

/// The field allocates no tile beyond its limit: the stamp that needs one is refused, the field
/// reports itself full, and its memory stays at the limit (issue 20, item 1).
#[test]
fn a_rut_field_stops_at_its_tile_limit() {
    use boomsim::physics::terrain::ruts::{RutError, TILE_BYTES};
    let mut field = RutField::new(0.02).unwrap().with_max_tiles(3);
    assert_eq!(field.max_tiles(), 3);
    // 0.2 m footprints at the centres of 0.64 m tiles: one new tile each.
    for k in 0..3 {
        let fp = Footprint::new(DVec2::new(0.64 * k as f64 + 0.32, 0.32), 0.0, 0.2, 0.2).unwrap();
        field.stamp(&fp, 0.05).unwrap();
    }
    assert_eq!(field.tile_count(), 3);
    field.check_full().unwrap();
    // Inside an allocated tile: still fine.
    let again = Footprint::new(DVec2::new(0.35, 0.32), 0.0, 0.2, 0.2).unwrap();
    field.stamp(&again, 0.08).unwrap();
    let beyond = Footprint::new(DVec2::new(5.3, 0.32), 0.0, 0.2, 0.2).unwrap();
    let e = field.stamp(&beyond, 0.05).unwrap_err();
    assert!(
        matches!(e, RutError::TooManyTiles { limit: 3, .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("--max-rut-tiles"), "{e}");
    assert_eq!(field.tile_count(), 3);
    assert_eq!(field.allocated_bytes(), 3 * TILE_BYTES);
    assert_eq!(field.check_full(), Err(e));
}
