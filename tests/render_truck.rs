//! Pixel tests of the truck's drawn shapes (`scene::truck`, `render.truck`): the cab's windows
//! are darker than its paint; the tread shows blocks against grooves where a plain cylinder is
//! even; a dual pair shows the gap between its two tires; the fly section is narrower on screen
//! than the base section it slides out of; `render.truck = "boxes"` draws no window. And the
//! scenario key `look`: refused, naming the field and the values, when unknown. CPU adapter.

mod render_support;

use boomsim::physics::{Machine, PoseResult};
use boomsim::scenario::settings::TruckDrawing;
use boomsim::scenario::{CameraPreset, ColorBy};
use boomsim::scene::truck::{TruckLook, GLASS_RGB};
use boomsim::scene::{Camera, Layer, Scene, SceneBuilder};
use glam::Vec3;
use image::RgbaImage;
use render_support::*;

const W: u32 = 640;
const H: u32 = 480;

/// The truck look a scenario with `render.truck` set to `drawing` gives (through the loader and
/// `Look::from_render`, so that a test fails if the key is ignored on the way).
fn look_of(drawing: TruckDrawing) -> TruckLook {
    let value = match drawing {
        TruckDrawing::Shaped => "shaped",
        TruckDrawing::Boxes => "boxes",
    };
    let sc = boomsim::scenario::load("paper-fig4", &[format!("render.truck=\"{value}\"")])
        .expect("render.truck loads");
    let look = boomsim::scene::Look::from_render(&sc.render).truck;
    assert_eq!(look, TruckLook::new(drawing));
    look
}

/// The scene of `pose` drawn as `drawing`, the colour range `range_si` on rolling resistance.
fn scene_as(m: &Machine, result: &PoseResult, drawing: TruckDrawing, range_si: [f64; 2]) -> Scene {
    let mut s = settings(CameraPreset::Iso, ColorBy::RollingResistanceN, range_si);
    s.look.truck = look_of(drawing);
    let mut b = SceneBuilder::new(m, s);
    b.advance(0.0, result);
    b.scene(0.0, result)
}

fn look_at(eye: Vec3, target: Vec3) -> Camera {
    Camera {
        eye,
        target,
        up: Vec3::Z,
        fov_y_rad: 40f32.to_radians(),
        near_m: 0.1,
        far_m: 500.0,
    }
}

/// Rec. 709 luminance of the sRGB pixel at `(x, y)`, 0 to 255.
fn luminance(img: &RgbaImage, x: f32, y: f32) -> f32 {
    let p = img.get_pixel(x.round() as u32, y.round() as u32).0;
    0.2126 * p[0] as f32 + 0.7152 * p[1] as f32 + 0.0722 * p[2] as f32
}

/// Keeps a frame for a person to look at (`target/tmp/render-truck/`).
fn keep(img: &RgbaImage, name: &str) {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("render-truck");
    std::fs::create_dir_all(&dir).unwrap();
    img.save(dir.join(format!("{name}.png"))).unwrap();
}

fn pixel(scene: &Scene, p: Vec3) -> (f32, f32) {
    let (x, y) = scene
        .camera
        .project(p, W, H)
        .expect("in front of the camera");
    assert!(
        (2.0..W as f32 - 2.0).contains(&x) && (2.0..H as f32 - 2.0).contains(&y),
        "{p} projects outside the frame: ({x}, {y})"
    );
    (x, y)
}

/// The largest glass quad facing +y (the truck's left side), as its four corners.
fn left_side_window(scene: &Scene) -> Option<[Vec3; 4]> {
    let solid = scene.meshes.iter().find(|m| m.layer == Layer::Solid)?;
    solid
        .vertices
        .chunks(4)
        .filter(|q| {
            q.len() == 4
                && q.iter().all(|v| v.color[..3] == GLASS_RGB)
                && Vec3::from(q[0].normal).y > 0.9
        })
        .map(|q| q.iter().map(|v| Vec3::from(v.position)).collect::<Vec<_>>())
        .map(|q| [q[0], q[1], q[2], q[3]])
        .max_by(|a, b| {
            let area = |q: &[Vec3; 4]| (q[1] - q[0]).cross(q[3] - q[0]).length();
            area(a).total_cmp(&area(b))
        })
}

fn has_glass(scene: &Scene) -> bool {
    scene
        .meshes
        .iter()
        .any(|m| m.vertices.iter().any(|v| v.color[..3] == GLASS_RGB))
}

/// Where the left door window's centre is, and a point on the door's paint below it.
fn window_and_paint(scene: &Scene) -> (Vec3, Vec3) {
    let q = left_side_window(scene).expect("the shaped cab has a left side window");
    let centre = q.iter().copied().sum::<Vec3>() / 4.0;
    let bottom = q.iter().map(|p| p.z).fold(f32::INFINITY, f32::min);
    // Below the belt line, on the door's lower half (the cab's paint).
    let paint = Vec3::new(centre.x, centre.y, bottom - 0.35);
    (centre, paint)
}

fn side_camera() -> Camera {
    // The test truck's cab spans x 3.3..4.9 m, its left side at y = 1 m.
    look_at(Vec3::new(4.1, 7.0, 1.9), Vec3::new(4.1, 0.0, 1.6))
}

#[test]
fn the_cab_windows_are_darker_than_the_paint_around_them() {
    let Some(mut r) = renderer(W, H, 1) else {
        return;
    };
    let m = machine(0.0);
    let res = solve(&m, &pose(180.0, 10.0, 0.5));
    let mut scene = scene_as(&m, &res, TruckDrawing::Shaped, [500.0, 4000.0]);
    scene.camera = side_camera();
    let (window, paint) = window_and_paint(&scene);
    let img = r.render(&scene).unwrap();
    let (wx, wy) = pixel(&scene, window);
    let (px, py) = pixel(&scene, paint);
    let (lw, lp) = (luminance(&img, wx, wy), luminance(&img, px, py));
    keep(&img, "cab-shaped");
    eprintln!("window {lw:.0} paint {lp:.0}");
    assert!(
        lw < 0.5 * lp && lp > 80.0,
        "window {lw:.0} at ({wx:.0}, {wy:.0}) vs paint {lp:.0} at ({px:.0}, {py:.0})"
    );
}

#[test]
fn render_truck_boxes_draws_no_window() {
    let Some(mut r) = renderer(W, H, 1) else {
        return;
    };
    let m = machine(0.0);
    let res = solve(&m, &pose(180.0, 10.0, 0.5));
    let shaped = scene_as(&m, &res, TruckDrawing::Shaped, [500.0, 4000.0]);
    let (window, paint) = window_and_paint(&shaped);
    let mut boxes = scene_as(&m, &res, TruckDrawing::Boxes, [500.0, 4000.0]);
    boxes.camera = side_camera();
    assert!(!has_glass(&boxes), "boxes draw glass");
    let img = r.render(&boxes).unwrap();
    let (wx, wy) = pixel(&boxes, window);
    let (px, py) = pixel(&boxes, paint);
    let (lw, lp) = (luminance(&img, wx, wy), luminance(&img, px, py));
    keep(&img, "cab-boxes");
    eprintln!("boxes: window place {lw:.0} paint {lp:.0}");
    // Where the shaped cab has its window, the box shows its paint.
    assert!(
        lw > 0.75 * lp && lw > 80.0,
        "box at the window's place {lw:.0} vs its paint {lp:.0}"
    );
}

/// The spread (max - min) of luminance along the front of the front left tire's tread (80 to
/// 125 degrees from the top, under the fender), on the outer half of the tread.
fn tread_spread(r: &mut boomsim::render::Renderer, drawing: TruckDrawing) -> f32 {
    let m = machine(0.0);
    let res = solve(&m, &pose(180.0, 10.0, 0.5));
    // Low range: the tint is the bright end of the map, the grooves stay dark.
    let mut scene = scene_as(&m, &res, drawing, [0.0, 100.0]);
    let tire = m.tire_of(boomsim::physics::WheelId::FrontLeft);
    let radius = tire.radius_m() as f32;
    let w = &res.wheels[boomsim::physics::WheelId::FrontLeft.index()];
    let drop = (w.tire.sinkage_m + w.tire.deflection_m) as f32;
    let centre = Vec3::new(4.3, 0.875, radius - drop);
    // Ahead, outside and a little above: the tread's front below the fender faces it.
    scene.camera = look_at(centre + Vec3::new(2.2, 1.2, 0.2), centre);
    scene.lighting.sun_dir = Vec3::new(0.6, 0.3, 0.75).normalize();
    let img = r.render(&scene).unwrap();
    keep(&img, &format!("tread-{drawing:?}"));
    let half_width = 0.18 * tire.single_section_width_m as f32;
    let samples: Vec<f32> = (0..45)
        .map(|k| {
            let a = (80.0 + k as f32).to_radians();
            let p =
                centre + Vec3::new(a.sin(), 0.0, a.cos()) * (radius - 0.004) + Vec3::Y * half_width;
            let (x, y) = pixel(&scene, p);
            luminance(&img, x, y)
        })
        .collect();
    let max = samples.iter().copied().fold(f32::MIN, f32::max);
    let min = samples.iter().copied().fold(f32::MAX, f32::min);
    max - min
}

#[test]
fn the_tread_shows_blocks_against_grooves_where_a_plain_tire_is_even() {
    let Some(mut r) = renderer(W, H, 1) else {
        return;
    };
    let shaped = tread_spread(&mut r, TruckDrawing::Shaped);
    let plain = tread_spread(&mut r, TruckDrawing::Boxes);
    eprintln!("tread spread shaped {shaped:.0} plain {plain:.0}");
    assert!(
        shaped > 60.0 && shaped > 2.0 * plain,
        "tread luminance spread: shaped {shaped:.0}, plain cylinder {plain:.0}"
    );
}

#[test]
fn a_dual_pair_shows_the_gap_between_its_two_tires() {
    let Some(mut r) = renderer(W, H, 1) else {
        return;
    };
    let m = machine(0.0);
    let res = solve(&m, &pose(180.0, 10.0, 0.5));
    // Dark tint (values below the range): the tires read dark against what the gap shows.
    let mut scene = scene_as(&m, &res, TruckDrawing::Shaped, [1e6, 2e6]);
    // Without the ground and the overlays, what the gap shows is the background behind.
    scene.meshes.retain(|m| m.layer == Layer::Solid);
    let tire = m.tire_of(boomsim::physics::WheelId::RearLeft);
    let y_gap = 0.85;
    let offset = 0.5 * tire.single_section_width_m as f32 + 0.015;
    // Straight behind the gap, low (under the rear bumper), looking down through it edge on:
    // the line of sight passes under the front tire.
    scene.camera = look_at(Vec3::new(-2.5, y_gap, 0.55), Vec3::new(0.0, y_gap, 0.15));
    let img = r.render(&scene).unwrap();
    let at = |y: f32| {
        let (x, py) = pixel(&scene, Vec3::new(0.0, y, 0.15));
        luminance(&img, x, py)
    };
    let (gap, inner, outer) = (at(y_gap), at(y_gap - offset), at(y_gap + offset));
    keep(&img, "dual-gap");
    eprintln!("gap {gap:.0} inner {inner:.0} outer {outer:.0}");
    assert!(
        gap > inner.max(outer) + 30.0,
        "gap {gap:.0}, inner tire {inner:.0}, outer tire {outer:.0}"
    );
}

/// Blue pixels (the test truck's boom colour) in the column through `p`, within 80 px.
fn blue_run(img: &RgbaImage, (x, y): (f32, f32)) -> usize {
    let x = x.round() as u32;
    (y as i32 - 80..y as i32 + 80)
        .filter(|&py| py >= 0 && py < H as i32)
        .filter(|&py| {
            let p = img.get_pixel(x, py as u32).0;
            let (r, g, b) = (p[0] as f32, p[1] as f32, p[2] as f32);
            b > 40.0 && b > 1.4 * r.max(g)
        })
        .count()
}

#[test]
fn the_fly_section_is_narrower_on_screen_than_the_base() {
    let Some(mut r) = renderer(W, H, 1) else {
        return;
    };
    let mut m = machine(0.0);
    // A fly section as thick as its base: the shapes still nest it inside.
    let base = m.boom.links[1].solid.clone();
    let fly = &mut m.boom.links[2].solid;
    for k in [1, 2] {
        fly.box_min[k] = base.box_min[k];
        fly.box_max[k] = base.box_max[k];
    }
    let res = solve(&m, &pose(0.0, 20.0, 2.0));
    let link_point = |i: usize, x: f64| {
        res.boom.truck_from_link[i]
            .transform_point3(glam::DVec3::new(x, 0.0, 0.0))
            .as_vec3()
    };
    let (base_p, fly_p) = (link_point(1, 2.5), link_point(2, 3.6));
    let mid = 0.5 * (base_p + fly_p);
    for (drawing, narrower) in [(TruckDrawing::Shaped, true), (TruckDrawing::Boxes, false)] {
        let mut scene = scene_as(&m, &res, drawing, [500.0, 4000.0]);
        // From the side, square to the boom.
        scene.camera = look_at(mid + Vec3::new(0.0, 9.0, 0.0), mid);
        let img = r.render(&scene).unwrap();
        let b = blue_run(&img, pixel(&scene, base_p));
        let f = blue_run(&img, pixel(&scene, fly_p));
        keep(&img, &format!("boom-{drawing:?}"));
        eprintln!("{drawing:?}: base {b} fly {f}");
        assert!(b > 5, "{drawing:?}: base section not found ({b} px)");
        if narrower {
            assert!(
                f > 3 && (f as f32) < 0.9 * b as f32,
                "{drawing:?}: fly {f} px vs base {b} px"
            );
        } else {
            // The control: the boxes are as thick as each other.
            assert!(f.abs_diff(b) <= 2, "{drawing:?}: fly {f} px vs base {b} px");
        }
    }
}

#[test]
fn an_unknown_look_is_refused_naming_the_field_and_the_values() {
    let err = boomsim::scenario::load("paper-fig4", &["truck.parts[2].look=\"spaceship\"".into()])
        .expect_err("an unknown look loads");
    let text = err.to_string();
    assert!(text.contains("truck.parts[2].look"), "{text}");
    assert!(
        text.contains("spaceship") && text.contains("utility_body") && text.contains("boom_fly"),
        "{text}"
    );
    let ok = boomsim::scenario::load(
        "paper-fig4",
        &[
            "truck.parts[2].look=\"cab\"".into(),
            "render.truck=\"boxes\"".into(),
        ],
    )
    .expect("a known look and render.truck load");
    assert_eq!(
        ok.video.part_looks[2],
        Some(boomsim::scene::truck::PartLook::Cab)
    );
    assert_eq!(ok.render.truck(), TruckDrawing::Boxes);
}

/// The solid layer's triangles of the `paper-fig4` preset at frame 30, shaped and as boxes.
fn preset_solid_triangles(drawing: TruckDrawing) -> usize {
    let sc = boomsim::scenario::load("paper-fig4", &[]).expect("preset loads");
    let t = 1.0;
    let res = boomsim::physics::solve_pose(&sc.machine, &sc.animation.pose_at(t)).unwrap();
    let scene = scene_as(&sc.machine, &res, drawing, [300.0, 4500.0]);
    scene
        .meshes
        .iter()
        .filter(|m| m.layer == Layer::Solid)
        .map(|m| m.triangle_count())
        .sum()
}

#[test]
fn the_shaped_truck_stays_under_forty_thousand_triangles() {
    let shaped = preset_solid_triangles(TruckDrawing::Shaped);
    let boxes = preset_solid_triangles(TruckDrawing::Boxes);
    eprintln!("paper-fig4 solid triangles: shaped {shaped}, boxes {boxes}");
    assert!(shaped < 40_000, "{shaped} triangles");
    assert!(shaped > boxes, "shaped {shaped} vs boxes {boxes}");
}
