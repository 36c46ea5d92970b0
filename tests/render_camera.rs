//! Cameras placed in the world, auto-framing and camera paths (issue 15, "Cameras and story"):
//! CPU projections of the scene's own meshes (no adapter needed), and one frame on the CPU
//! adapter whose machine pixels are counted.

mod render_support;

use boomsim::physics::{solve_pose, Machine, Pose, PoseResult, WheelId};
use boomsim::scenario::{CameraFrame, CameraPreset, CameraSettings, ColorBy, Scenario};
use boomsim::scene::camera::{
    orbit_centre, orbit_distance, sample_frames, view_dir, Camera, PATH_FIT_MARGIN,
};
use boomsim::scene::{Layer, Scene, SceneBuilder, SceneSettings};
use glam::{Mat3, Vec3};
use render_support::*;

const W: u32 = 1280;
const H: u32 = 720;

fn load(name: &str, sets: &[&str]) -> Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    boomsim::scenario::load(name, &sets).unwrap()
}

fn scene_settings(machine_creep: (f64, f64), camera: CameraSettings) -> SceneSettings {
    let mut s = settings(
        CameraPreset::Iso,
        ColorBy::RollingResistanceN,
        [0.0, 4000.0],
    );
    s.camera = camera;
    (s.creep_speed_m_per_s, s.duration_s) = machine_creep;
    s
}

fn solved(m: &Machine, pose_at: &dyn Fn(f64) -> Pose, times: &[f64]) -> Vec<(f64, PoseResult)> {
    times
        .iter()
        .map(|&t| (t, solve_pose(m, &pose_at(t)).expect("the pose solves")))
        .collect()
}

/// Frame times `0, 1/fps, ...` of a `duration_s` animation at 30 fps.
fn frame_count(duration_s: f64) -> usize {
    (duration_s * 30.0).floor() as usize + 1
}

/// A builder framed as the render job frames it: on the animation's sampled frames, at 16:9.
fn framed(
    m: &Machine,
    pose_at: &dyn Fn(f64) -> Pose,
    duration_s: f64,
    camera: CameraSettings,
) -> SceneBuilder {
    let times: Vec<f64> = sample_frames(frame_count(duration_s))
        .iter()
        .map(|&i| i as f64 / 30.0)
        .collect();
    SceneBuilder::new(m, scene_settings((0.0, duration_s), camera))
        .framed_on(&solved(m, pose_at, &times), W as f32 / H as f32)
}

fn framed_scenario(sc: &Scenario, camera: CameraSettings) -> SceneBuilder {
    framed(
        &sc.machine,
        &|t| sc.animation.pose_at(t),
        sc.animation.duration_s(),
        camera,
    )
}

fn px(cam: &Camera, p: Vec3) -> (f32, f32) {
    cam.project(p, W, H).expect("in front of the eye")
}

/// Screen angle of the segment a-b from the screen's horizontal (deg, y up).
fn screen_angle_deg(cam: &Camera, a: Vec3, b: Vec3) -> f32 {
    let ((x0, y0), (x1, y1)) = (px(cam, a), px(cam, b));
    let (dx, dy) = (x1 - x0, y0 - y1);
    let deg = dy.atan2(dx).to_degrees();
    // A line's direction: fold into (-90, 90].
    if deg > 90.0 {
        deg - 180.0
    } else if deg <= -90.0 {
        deg + 180.0
    } else {
        deg
    }
}

/// World from the ground frame, the physics' convention (MODEL.md section 2).
fn world_from_ground(m: &Machine) -> Mat3 {
    Mat3::from_rotation_y(-m.ground.inclination_rad as f32)
        * Mat3::from_rotation_x(-m.ground.side_tilt_rad as f32)
}

/// (world vertical's tilt from the screen's vertical, the horizon's tilt, the rear axle's
/// tilt), in degrees, seen by the rear camera of `frame` on side-slope-rollover.
fn tilts_on_the_side_slope(frame: CameraFrame) -> (f32, f32, f32) {
    let sc = load("side-slope-rollover", &[]);
    let cam = CameraSettings::preset(CameraPreset::Rear).with_frame(frame);
    let mut b = framed_scenario(&sc, cam);
    let r = solve_pose(&sc.machine, &sc.animation.pose_at(0.0)).unwrap();
    b.advance(0.0, &r);
    let cam = b.scene(0.0, &r).camera;
    let vertical = 90.0 - screen_angle_deg(&cam, cam.target, cam.target + Vec3::Z * 3.0).abs();
    // The horizon: far points at the eye's height, either side of the view direction.
    let ahead = (cam.target - cam.eye).with_z(0.0).normalize();
    let far = |deg: f32| cam.eye + Mat3::from_rotation_z(deg.to_radians()) * ahead * 2000.0;
    let horizon = screen_angle_deg(&cam, far(-15.0), far(15.0));
    let wfg = world_from_ground(&sc.machine);
    let contact = |id: WheelId| {
        let c = sc.machine.wheels[id.index()].contact_in_truck;
        wfg * Vec3::new(c.x as f32, c.y as f32, 0.0)
    };
    let axle = screen_angle_deg(
        &cam,
        contact(WheelId::RearLeft),
        contact(WheelId::RearRight),
    );
    (vertical, horizon, axle)
}

#[test]
fn on_a_side_slope_the_world_camera_keeps_gravity_down_and_shows_the_truck_leaning() {
    let slope = 10.0;
    let (vertical, horizon, axle) = tilts_on_the_side_slope(CameraFrame::World);
    assert!(vertical.abs() < 0.2, "world vertical tilted {vertical} deg");
    assert!(horizon.abs() < 0.2, "horizon tilted {horizon} deg");
    assert!(
        (axle.abs() - slope).abs() < 1.5,
        "the axle should lean by about the slope: {axle} deg"
    );
}

#[test]
fn on_a_side_slope_the_truck_camera_keeps_the_truck_level_and_tilts_the_world() {
    let slope = 10.0;
    let (vertical, horizon, axle) = tilts_on_the_side_slope(CameraFrame::Truck);
    assert!(
        (vertical.abs() - slope).abs() < 1.5,
        "world vertical tilted {vertical} deg"
    );
    assert!(
        (horizon.abs() - slope).abs() < 1.5,
        "horizon tilted {horizon} deg"
    );
    assert!(axle.abs() < 0.2, "the axle should look level: {axle} deg");
}

/// Every solid vertex of every frame at `times` inside the frame (1 % from its edges); the
/// smallest fraction of the frame's height that the solids' projected bounding box covers.
fn framing_fill(
    b: &mut SceneBuilder,
    m: &Machine,
    pose_at: &dyn Fn(f64) -> Pose,
    times: &[f64],
) -> f32 {
    let (mx, my) = (0.01 * W as f32, 0.01 * H as f32);
    let mut fill = f32::MAX;
    for (t, r) in solved(m, pose_at, times) {
        b.advance(t, &r);
        let scene = b.scene(t, &r);
        let (mut y0, mut y1) = (f32::MAX, f32::MIN);
        for p in scene.solid_points() {
            let (x, y) = px(&scene.camera, p);
            assert!(
                x >= mx && x <= W as f32 - mx && y >= my && y <= H as f32 - my,
                "t = {t}: a solid vertex at ({x}, {y}) px leaves the {W} x {H} frame"
            );
            (y0, y1) = (y0.min(y), y1.max(y));
        }
        fill = fill.min((y1 - y0) / H as f32);
    }
    fill
}

/// Every 7th frame and the last: mostly between the framing's samples.
fn check_times(duration_s: f64) -> Vec<f64> {
    let n = frame_count(duration_s);
    let mut t: Vec<f64> = (0..n).step_by(7).map(|i| i as f64 / 30.0).collect();
    t.push((n - 1) as f64 / 30.0);
    t
}

#[test]
fn the_default_iso_camera_fills_the_frame_with_paper_fig4_and_keeps_it_inside() {
    let sc = load("paper-fig4", &[]);
    assert_eq!(sc.render.camera().camera_preset(), CameraPreset::Iso);
    let pose_at = |t: f64| sc.animation.pose_at(t);
    let d = sc.animation.duration_s();
    let mut b = framed_scenario(&sc, *sc.render.camera());
    let fill = framing_fill(&mut b, &sc.machine, &pose_at, &check_times(d));
    eprintln!(
        "paper-fig4, iso: the machine covers at least {fill:.3} of the frame height ({} framing points)",
        b.framing().points.len()
    );
    assert!(fill >= 0.4, "{fill}");
}

#[test]
fn the_default_iso_camera_fills_the_frame_with_the_test_truck_and_keeps_it_inside() {
    let m = machine(100.0);
    // The boom swings over the side, raised and out.
    let pose_at = |t: f64| pose(30.0 * t, 10.0 + 5.0 * t, 0.5 * t);
    let d = 6.0;
    let cam = CameraSettings::preset(CameraPreset::Iso);
    let mut b = framed(&m, &pose_at, d, cam);
    let fill = framing_fill(&mut b, &m, &pose_at, &check_times(d));
    eprintln!("test truck, iso: the machine covers at least {fill:.3} of the frame height");
    assert!(fill >= 0.4, "{fill}");
}

/// The other presets keep the machine inside too (their fill depends on the machine's shape).
#[test]
fn every_preset_keeps_the_machine_inside_the_frame() {
    let sc = load("side-slope-rollover", &[]);
    let pose_at = |t: f64| sc.animation.pose_at(t);
    let d = sc.animation.duration_s();
    for preset in [
        CameraPreset::Side,
        CameraPreset::Rear,
        CameraPreset::Top,
        CameraPreset::Follow,
    ] {
        for frame in [CameraFrame::World, CameraFrame::Truck] {
            let cam = CameraSettings::preset(preset).with_frame(frame);
            let mut b = framed_scenario(&sc, cam);
            let fill = framing_fill(&mut b, &sc.machine, &pose_at, &check_times(d));
            assert!(fill > 0.2, "{preset:?} {frame:?}: {fill}");
        }
    }
}

/// The frame of `scene` with only these layers' meshes.
fn only(scene: &Scene, keep: &[Layer]) -> Scene {
    Scene {
        meshes: scene
            .meshes
            .iter()
            .filter(|m| keep.contains(&m.layer))
            .cloned()
            .collect(),
        statics: Vec::new(),
        ..scene.clone()
    }
}

#[test]
fn on_the_cpu_adapter_the_machine_spans_at_least_40_percent_of_the_height() {
    let (w, h) = (320, 180);
    let Some(mut r) = renderer(w, h, 1) else {
        return;
    };
    let sc = load("paper-fig4", &[]);
    let mut b = framed_scenario(&sc, *sc.render.camera());
    let res = solve_pose(&sc.machine, &sc.animation.pose_at(0.0)).unwrap();
    b.advance(0.0, &res);
    let scene = b.scene(0.0, &res);
    // The machine alone against the sky, and the sky alone: the machine's pixels differ.
    let machine = r.render_3d(&only(&scene, &[Layer::Solid])).unwrap();
    let sky = r.render_3d(&only(&scene, &[])).unwrap();
    let rows: Vec<u32> = (0..h)
        .filter(|&y| {
            (0..w).any(|x| {
                let (a, b) = (machine.get_pixel(x, y).0, sky.get_pixel(x, y).0);
                (0..3).any(|k| a[k].abs_diff(b[k]) > 24)
            })
        })
        .collect();
    let (Some(top), Some(bottom)) = (rows.first(), rows.last()) else {
        panic!("no machine pixel in the frame");
    };
    let span = (bottom - top + 1) as f32 / h as f32;
    // The same frame projected on the CPU.
    let (mut y0, mut y1) = (f32::MAX, f32::MIN);
    for p in scene.solid_points() {
        let (_, y) = scene.camera.project(p, w, h).unwrap();
        (y0, y1) = (y0.min(y), y1.max(y));
    }
    let projected = (y1 - y0) / h as f32;
    eprintln!("machine pixels span {span:.3} of the height (projected: {projected:.3})");
    assert!(span >= 0.4, "{span}");
    assert!((span - projected).abs() < 0.05, "{span} vs {projected}");
    assert!(
        *top > 0 && *bottom < h - 1,
        "the machine touches the frame's edge"
    );
}

const PATH: &str = "render.camera.path=[\
    {time_s = 0.0, azimuth_deg = -50.0, elevation_deg = 25.0}, \
    {time_s = 5.0, azimuth_deg = 40.0, elevation_deg = 12.0, distance = 0.7, \
     target_m = [0.0, 0.0, 0.8], fov_deg = 32.0}, \
    {time_s = 10.0, azimuth_deg = 130.0, elevation_deg = 30.0, distance = 1.3}]";

/// paper-fig4 with [`PATH`]: the scenario and the camera at any time.
fn path_camera() -> (Scenario, impl Fn(f64) -> Camera) {
    let sc = load("paper-fig4", &[PATH]);
    let mut b = framed_scenario(&sc, *sc.render.camera());
    let r = solve_pose(&sc.machine, &sc.animation.pose_at(0.0)).unwrap();
    b.advance(0.0, &r);
    // No creep: the camera depends on the time alone.
    (sc, move |t: f64| b.scene(t, &r).camera)
}

#[test]
fn a_camera_path_hits_its_keyframes_exactly() {
    let sc = load("paper-fig4", &[PATH]);
    let b = framed_scenario(&sc, *sc.render.camera());
    let (_, cam_at) = path_camera();
    let wfg = world_from_ground(&sc.machine);
    let points: Vec<Vec3> = b.framing().points.iter().map(|p| wfg * p.at_m).collect();
    let aspect = W as f32 / H as f32;
    for k in sc.render.camera().path() {
        let cam = cam_at(k.time_s);
        let to_eye = cam.eye - cam.target;
        let az = to_eye.y.atan2(to_eye.x).to_degrees() as f64;
        let el = (to_eye.z / to_eye.length()).asin().to_degrees() as f64;
        let turns = ((k.azimuth_deg - az) / 360.0).round();
        assert!(
            (az + 360.0 * turns - k.azimuth_deg).abs() < 1e-3,
            "{}: azimuth {az}",
            k.time_s
        );
        assert!(
            (el - k.elevation_deg).abs() < 1e-3,
            "{}: elevation {el}",
            k.time_s
        );
        assert!((cam.fov_y_rad.to_degrees() as f64 - k.fov_deg).abs() < 1e-4);
        let fov = (k.fov_deg as f32).to_radians();
        let centre = orbit_centre(&points);
        let auto = orbit_distance(
            &points,
            centre,
            view_dir(k.azimuth_deg, k.elevation_deg),
            Vec3::Z,
            fov,
            aspect,
            PATH_FIT_MARGIN,
        );
        let want = centre + Vec3::from(k.target_offset_m.map(|v| v as f32));
        assert!(
            (cam.target - want).length() < 1e-3,
            "{}: target {} (the orbit's centre {want})",
            k.time_s,
            cam.target
        );
        let dist = auto * k.distance as f32;
        assert!(
            (to_eye.length() - dist).abs() < 1e-3 * dist,
            "{}: distance {} (want {dist})",
            k.time_s,
            to_eye.length()
        );
    }
}

#[test]
fn a_camera_path_moves_smoothly_and_holds_outside_its_keys() {
    let (_, cam_at) = path_camera();
    let eye = |t: f64| cam_at(t).eye;
    let e = 0.01;
    // The fastest the eye moves, for the scale of the tolerances.
    let speed = (0..100)
        .map(|i| (eye(i as f64 * 0.1 + e) - eye(i as f64 * 0.1)).length() / e as f32)
        .fold(0.0f32, f32::max);
    assert!(speed > 1.0, "the eye hardly moves: {speed} m/s");
    for t in [0.0, 2.5, 5.0, 7.3, 10.0] {
        let back = (eye(t) - eye(t - e)) / e as f32;
        let ahead = (eye(t + e) - eye(t)) / e as f32;
        // Position continuous, and its derivative: a kink would differ by about the speed.
        assert!(
            (eye(t + 1e-4) - eye(t - 1e-4)).length() < 1e-3 * speed,
            "t = {t}: the eye jumps"
        );
        assert!(
            (ahead - back).length() < 0.03 * speed,
            "t = {t}: velocity {back} before, {ahead} after (speed scale {speed})"
        );
    }
    // Held before the first key and after the last.
    assert_eq!(cam_at(-3.0), cam_at(0.0));
    assert_eq!(cam_at(10.5), cam_at(10.0));
    assert_eq!(cam_at(12.0), cam_at(10.0));
    // Between keys, it does move.
    assert!((eye(2.5) - eye(0.0)).length() > 1.0);
}

/// side-slope-rollover's training orbit keeps the machine inside the frame all along.
#[test]
fn the_side_slope_rollover_orbit_keeps_the_machine_inside_the_frame() {
    let sc = load("side-slope-rollover", &[]);
    assert_eq!(sc.render.camera().path().len(), 3);
    let pose_at = |t: f64| sc.animation.pose_at(t);
    let d = sc.animation.duration_s();
    let mut b = framed_scenario(&sc, *sc.render.camera());
    let fill = framing_fill(&mut b, &sc.machine, &pose_at, &check_times(d));
    eprintln!("side-slope-rollover orbit: the machine covers at least {fill:.3} of the height");
    assert!(fill > 0.3, "{fill}");
}
