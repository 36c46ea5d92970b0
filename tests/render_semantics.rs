//! Pixel tests that check what a frame means, not how it looks: the soil under the wheel with
//! the higher rolling resistance is drawn hotter; a rollover pose shows the red support
//! polygon; the boom points where theta1 says. Run on the CPU adapter (lavapipe).

mod render_support;

use boomsim::scenario::{CameraPreset, ColorBy, Colormap};
use boomsim::scene::colormap::position_of;
use boomsim::scene::{Scene, SceneBuilder};
use glam::Vec3;
use image::RgbaImage;
use render_support::*;

const W: u32 = 480;
const H: u32 = 360;

fn scene_for(
    m: &boomsim::physics::Machine,
    pose: &boomsim::physics::Pose,
    preset: CameraPreset,
) -> (Scene, boomsim::physics::PoseResult) {
    let r = solve(m, pose);
    let mut b = SceneBuilder::new(
        m,
        settings(preset, ColorBy::RollingResistanceN, [500.0, 4000.0]),
    );
    b.advance(0.0, &r);
    (b.scene(0.0, &r), r)
}

fn mean_rgb(img: &RgbaImage, x: f32, y: f32, half: i32) -> [u8; 3] {
    let mut s = [0u32; 3];
    let mut n = 0;
    for dy in -half..=half {
        for dx in -half..=half {
            let p = img.get_pixel((x as i32 + dx) as u32, (y as i32 + dy) as u32);
            for (acc, v) in s.iter_mut().zip(p.0) {
                *acc += v as u32;
            }
            n += 1;
        }
    }
    s.map(|v| (v / n) as u8)
}

#[test]
fn soil_under_the_wheel_with_more_rolling_resistance_is_hotter() {
    let Some(mut r) = renderer(W, H, 1) else {
        return;
    };
    let m = machine(0.0);
    // Boom over the left side: the left wheels carry more and resist more.
    let (mut scene, res) = scene_for(&m, &pose(90.0, 0.0, 0.5), CameraPreset::Top);
    // Sun overhead: no shadow falls on the samples, so both sides are lit alike.
    scene.lighting.sun_dir = Vec3::Z;
    // Straight down onto the rear axle from far away with a narrow view (nearly orthographic),
    // so that the stain just outboard of the body is not hidden by it.
    scene.camera.eye = Vec3::new(0.0, 0.0, 30.0);
    scene.camera.target = Vec3::new(0.0, 0.0, 0.0);
    scene.camera.up = Vec3::X;
    scene.camera.fov_y_rad = 12f32.to_radians();
    let rx = |i: usize| res.wheels[2 + i].tire.rolling_resistance_n;
    assert!(
        res.wheels.iter().all(|w| w.in_contact),
        "precondition: all wheels down"
    );
    assert!(
        rx(0) > rx(1) + 300.0,
        "precondition: rear left R_x {} vs right {}",
        rx(0),
        rx(1)
    );
    let img = r.render_3d(&scene).unwrap();
    img.save(std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("semantics-hotter.png"))
        .unwrap();
    // Beside each rear wheel pair, outboard of the body (half-width 1.15 m), inside the stain.
    // Half a metre behind the axle: clear of the load arrow, still inside the stain.
    let at = |y: f32| {
        scene
            .camera
            .project(Vec3::new(-0.35, y, 0.0), W, H)
            .unwrap()
    };
    let (lx, ly) = at(1.4);
    let (rx_, ry) = at(-1.4);
    eprintln!(
        "left px ({lx:.0},{ly:.0}) rgb {:?}, right px ({rx_:.0},{ry:.0}) rgb {:?}",
        mean_rgb(&img, lx, ly, 1),
        mean_rgb(&img, rx_, ry, 1)
    );
    let left = position_of(Colormap::Viridis, mean_rgb(&img, lx, ly, 1));
    let right = position_of(Colormap::Viridis, mean_rgb(&img, rx_, ry, 1));
    let expect = |v: f64| (v - 500.0) / 3500.0;
    assert!(left > right + 0.1, "left {left:.2} (R_x {:.0} N, map {:.2}) should be hotter than right {right:.2} (R_x {:.0} N, map {:.2})", rx(0), expect(rx(0)), rx(1), expect(rx(1)));
    assert!(
        (left - expect(rx(0))).abs() < 0.2,
        "left reads {left:.2}, expected {:.2}",
        expect(rx(0))
    );
    assert!(
        (right - expect(rx(1))).abs() < 0.2,
        "right reads {right:.2}, expected {:.2}",
        expect(rx(1))
    );
}

fn red_pixels(img: &RgbaImage) -> usize {
    img.pixels()
        .filter(|p| p.0[0] > 170 && p.0[1] < 80 && p.0[2] < 80)
        .count()
}

#[test]
fn a_rollover_pose_shows_the_red_polygon_and_a_stable_one_does_not() {
    let Some(mut r) = renderer(W, H, 1) else {
        return;
    };
    let heavy = machine(2500.0);
    let (scene, res) = scene_for(&heavy, &pose(90.0, 0.0, 3.683), CameraPreset::Top);
    assert!(
        res.rollover,
        "precondition: the heavy pose must be a rollover"
    );
    let red = red_pixels(&r.render_3d(&scene).unwrap());
    let light = machine(0.0);
    let (scene, res) = scene_for(&light, &pose(0.0, 0.0, 0.0), CameraPreset::Top);
    assert!(!res.rollover);
    let calm = red_pixels(&r.render_3d(&scene).unwrap());
    assert!(red > 400, "rollover shows only {red} red pixels");
    assert_eq!(calm, 0, "a stable pose shows {calm} red pixels");
}

/// Screen-space angle from the projected mount to the centroid of the boom's (pure blue)
/// pixels, against the projected direction theta1 gives.
#[test]
fn the_boom_points_where_theta1_says() {
    let Some(mut r) = renderer(W, H, 1) else {
        return;
    };
    let m = machine(0.0);
    for theta1 in [0.0f32, 90.0, 200.0, 300.0] {
        let (scene, _) = scene_for(&m, &pose(theta1 as f64, 0.0, 3.0), CameraPreset::Top);
        let img = r.render_3d(&scene).unwrap();
        let (mut sx, mut sy, mut n) = (0.0f32, 0.0f32, 0usize);
        for (x, y, p) in img.enumerate_pixels() {
            if p.0[2] > 150 && p.0[0] < 40 && p.0[1] < 40 {
                sx += x as f32;
                sy += y as f32;
                n += 1;
            }
        }
        assert!(n > 200, "theta1 {theta1}: only {n} boom pixels");
        let mount = Vec3::new(0.4, 0.0, 2.5);
        let (mx, my) = scene.camera.project(mount, W, H).unwrap();
        let a = theta1.to_radians();
        let (dx, dy) = scene
            .camera
            .project(mount + Vec3::new(a.cos(), a.sin(), 0.0), W, H)
            .unwrap();
        let seen = (sy / n as f32 - my).atan2(sx / n as f32 - mx);
        let expect = (dy - my).atan2(dx - mx);
        let diff = (seen - expect + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU)
            - std::f32::consts::PI;
        assert!(
            diff.abs() < 8f32.to_radians(),
            "theta1 {theta1}: boom seen at {:.1} deg on screen, expected {:.1}",
            seen.to_degrees(),
            expect.to_degrees()
        );
    }
}
