//! Pixel tests of what the soil, the inset and the shadows show (issue 24, items 1 and 5): the
//! deepest wheel's soil patch covers a real share of a 720p frame at the default iso camera,
//! its rut reads darker than the undisturbed soil with a brightness gradient across its edge,
//! the wheel close-up inset is drawn when on and not when off, shadow edges are ramps, not
//! steps, and the rollover preset's rear view shows the rear wheel's patch. Run on the CPU
//! adapter (lavapipe).

mod render_support;

use boomsim::physics::{Machine, PoseResult, WheelId};
use boomsim::scenario::{CameraPreset, ColorBy};
use boomsim::scene::inset::{rect_px, InsetChoice};
use boomsim::scene::{Layer, Scene, SceneBuilder};
use glam::Vec3;
use image::RgbaImage;
use render_support::*;

fn luminance(p: &image::Rgba<u8>) -> f32 {
    0.2126 * p.0[0] as f32 + 0.7152 * p.0[1] as f32 + 0.0722 * p.0[2] as f32
}

fn deepest(r: &PoseResult) -> WheelId {
    r.wheels
        .iter()
        .filter(|w| w.in_contact)
        .max_by(|a, b| a.tire.sinkage_m.total_cmp(&b.tire.sinkage_m))
        .unwrap()
        .id
}

fn builder(m: &Machine, preset: CameraPreset, inset: InsetChoice) -> SceneBuilder {
    let mut s = settings(preset, ColorBy::RollingResistanceN, [500.0, 4000.0]);
    s.look.ground.inset = inset;
    SceneBuilder::new(m, s)
}

/// The deepest wheel's stained patch (contact plus the stain's reach, as `soil.rs` draws it)
/// at the default iso camera, 1280 x 720: the pixels that change when the soil is pressed and
/// stained (against the same frame with unpressed soil) inside that patch's projected box are
/// at least half the patch's projected area, and at least 800 px.
///
/// Why 800: the stain reaches 0.55 m ahead and behind the contact and 0.35 m beside the tire,
/// about 1.3 m x 0.9 m for this test truck's tires; the iso camera frames the whole boom, so a
/// metre near the wheel is about 40 px across at 720p and the patch, foreshortened at the
/// camera's elevation, projects to about 1260 px (asserted above 1000: the geometry); the tire
/// and its fender hide up to a third of it. Before issue 24 the stain was a glow
/// fading over 0.55 m that changed the soil by a few levels at its rim only. Measured: 853 px
/// of 1393 (824 before the patch grid was made finer on 2026-12-22 evening: the old 16 cm
/// cells beyond the focus smeared the stain's edge outward; 765 with the finer grid while the
/// edge's ramp still ended at the stain's reach instead of being centred on it).
#[test]
fn the_deepest_wheels_patch_covers_a_real_share_of_a_720p_frame() {
    let (w, h) = (1280, 720);
    let Some(mut r) = renderer(w, h, 1) else {
        return;
    };
    let m = machine(0.0);
    // The boom over the right side, towards the iso camera: the deepest wheel is in view.
    let res = solve(&m, &pose(270.0, 0.0, 0.5));
    let wheel = deepest(&res);
    let b0 = builder(&m, CameraPreset::Iso, InsetChoice::Off);
    let mut b1 = b0.clone();
    b1.advance(0.0, &res);
    let flat = r.render_3d(&b0.scene(0.0, &res)).unwrap();
    let scene = b1.scene(0.0, &res);
    let pressed = r.render_3d(&scene).unwrap();
    let wr = &res.wheels[wheel.index()];
    let c = m.wheels[wheel.index()].contact_in_truck.as_vec2();
    let hl = 0.5 * wr.tire.contact_length_m as f32 + 0.55;
    let hw = 0.5 * m.tire_of(wheel).section_width_m() as f32 + 0.35;
    let corners = [(-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw)].map(|(dx, dy)| {
        scene
            .camera
            .project(Vec3::new(c.x + dx, c.y + dy, 0.0), w, h)
            .unwrap()
    });
    // The projected quad's area (shoelace) and its box.
    let area: f32 = 0.5
        * (0..4)
            .map(|k| {
                let (a, b) = (corners[k], corners[(k + 1) % 4]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum::<f32>()
            .abs();
    let x0 = corners
        .iter()
        .map(|p| p.0)
        .fold(f32::INFINITY, f32::min)
        .max(0.0) as u32;
    let x1 = corners
        .iter()
        .map(|p| p.0)
        .fold(0.0, f32::max)
        .min(w as f32 - 1.0) as u32;
    let y0 = corners
        .iter()
        .map(|p| p.1)
        .fold(f32::INFINITY, f32::min)
        .max(0.0) as u32;
    let y1 = corners
        .iter()
        .map(|p| p.1)
        .fold(0.0, f32::max)
        .min(h as f32 - 1.0) as u32;
    let mut changed = 0u32;
    for y in y0..=y1 {
        for x in x0..=x1 {
            let (a, b) = (flat.get_pixel(x, y), pressed.get_pixel(x, y));
            if (0..3).any(|k| a.0[k].abs_diff(b.0[k]) > 12) {
                changed += 1;
            }
        }
    }
    eprintln!("{wheel:?}: {changed} px changed of a patch of {area} px");
    assert!(area > 1000.0, "patch projects to {area} px only");
    assert!(
        changed as f32 >= 0.5 * area && changed >= 800,
        "{wheel:?}: {changed} px changed of a patch of {area} px"
    );
}

/// Seen from straight above with the truck taken out, the rut is darker than the soil beside
/// it and the brightness climbs across its edge over several pixels (shading on the relief,
/// not a flat decal): the luminance along a line out of the rut rises by at least 15 levels
/// from the rut's floor to the undisturbed soil, through at least two intermediate levels.
#[test]
fn the_rut_is_darker_with_a_gradient_across_its_edge() {
    let (w, h) = (320, 240);
    let Some(mut r) = renderer(w, h, 1) else {
        return;
    };
    let m = machine(0.0);
    let res = solve(&m, &pose(90.0, 0.0, 0.5));
    let wheel = deepest(&res);
    let mut s = settings(
        CameraPreset::Top,
        ColorBy::RollingResistanceN,
        [500.0, 4000.0],
    );
    s.look.ground.inset = InsetChoice::Off;
    s.look.ground.sinkage_exaggeration = 3.0;
    s.look.ground.grid_m = Some(0.0);
    let mut b = SceneBuilder::new(&m, s);
    b.advance(0.0, &res);
    let mut scene: Scene = b.scene(0.0, &res);
    scene.meshes.retain(|mesh| mesh.layer == Layer::Ground);
    scene.lighting.ground_texture = 0.0;
    let c = m.wheels[wheel.index()].contact_in_truck.as_vec2();
    let centre = Vec3::new(c.x, c.y, 0.0);
    scene.camera.eye = centre + Vec3::Z * 12.0;
    scene.camera.target = centre;
    scene.camera.up = Vec3::X;
    scene.camera.fov_y_rad = 8f32.to_radians();
    let img: RgbaImage = r.render_3d(&scene).unwrap();
    // Along +x (ahead) from the contact's centre out past the rut's edge and rim.
    let wr = &res.wheels[wheel.index()];
    let half_l = 0.5 * wr.tire.contact_length_m as f32;
    let lum: Vec<f32> = (0..40)
        .map(|k| {
            let x = c.x + half_l * (k as f32 / 40.0) * 2.5;
            let (px, py) = scene.camera.project(Vec3::new(x, c.y, 0.0), w, h).unwrap();
            luminance(img.get_pixel(px as u32, py as u32))
        })
        .collect();
    let floor = lum[0];
    let outside = *lum.last().unwrap();
    assert!(
        outside - floor >= 15.0,
        "rut {floor} vs outside {outside}: {lum:?}"
    );
    let between = lum
        .iter()
        .filter(|&&l| l > floor + 3.0 && l < outside - 3.0)
        .count();
    assert!(between >= 2, "a step, not a gradient: {lum:?}");
}

/// The close-up inset: drawn (its frame and a picture unlike the main view's pixels there)
/// when `render.inset` is auto, absent when off; the same frame otherwise.
#[test]
fn the_inset_is_drawn_when_on_and_not_when_off() {
    let (w, h) = (640, 360);
    let Some(mut r) = renderer(w, h, 1) else {
        return;
    };
    let m = machine(0.0);
    let res = solve(&m, &pose(90.0, 0.0, 0.5));
    let frame = |r: &mut boomsim::render::Renderer, inset| {
        let mut b = builder(&m, CameraPreset::Iso, inset);
        b.advance(0.0, &res);
        let scene = b.scene(0.0, &res);
        assert_eq!(scene.overlay.inset.is_some(), inset != InsetChoice::Off);
        r.render(&scene).unwrap()
    };
    let on = frame(&mut r, InsetChoice::Auto);
    let off = frame(&mut r, InsetChoice::Off);
    let [x, y, iw, ih] = rect_px(w, h).unwrap();
    let frame_px = boomsim::render::gauges::FRAME_SRGB;
    let is_frame = |img: &RgbaImage, px: u32, py: u32| {
        let p = img.get_pixel(px, py);
        (0..3).all(|k| p.0[k].abs_diff(frame_px[k]) <= 2)
    };
    let border: Vec<(u32, u32)> = (x..x + iw)
        .step_by(7)
        .flat_map(|px| [(px, y - 1), (px, y + ih)])
        .collect();
    let on_border = border
        .iter()
        .filter(|&&(px, py)| is_frame(&on, px, py))
        .count();
    let off_border = border
        .iter()
        .filter(|&&(px, py)| is_frame(&off, px, py))
        .count();
    assert!(
        on_border * 10 >= border.len() * 9,
        "{on_border}/{}",
        border.len()
    );
    assert!(
        off_border * 10 <= border.len(),
        "{off_border}/{}",
        border.len()
    );
    // Inside: the close-up's picture, not the main view.
    let mut differ = 0;
    let mut total = 0;
    for py in (y + 4..y + ih / 2).step_by(3) {
        for px in (x + 4..x + iw - 4).step_by(3) {
            total += 1;
            let (a, b) = (on.get_pixel(px, py), off.get_pixel(px, py));
            if (0..3).any(|k| a.0[k].abs_diff(b.0[k]) > 10) {
                differ += 1;
            }
        }
    }
    assert!(differ * 2 > total, "inset picture: {differ}/{total} differ");
    // Outside the inset and the gauge above it, the frames agree.
    let (fx, fy) = (w - 40, h / 2);
    assert_eq!(on.get_pixel(fx, fy), off.get_pixel(fx, fy));
}

/// Filtered shadows: across the shadow edge of the body on the ground, seen from above, the
/// brightness passes through intermediate levels over at least 5 px (the four-tap PCF's ramp
/// is about three shadow texels wide), where a single bilinear tap ramps over one texel.
#[test]
fn shadow_edges_are_ramps() {
    let (w, h) = (320, 240);
    let Some(mut r) = renderer(w, h, 1) else {
        return;
    };
    let m = machine(0.0);
    let res = solve(&m, &pose(0.0, 0.0, 0.0));
    let mut s = settings(
        CameraPreset::Top,
        ColorBy::RollingResistanceN,
        [500.0, 4000.0],
    );
    s.look.ground.inset = InsetChoice::Off;
    s.look.ground.grid_m = Some(0.0);
    let b = SceneBuilder::new(&m, s);
    let mut scene = b.scene(0.0, &res);
    scene.lighting.ground_texture = 0.0;
    // The sun from the +y side, high: the body's long edge casts a shadow edge along x on the
    // ground at y of about -2.6 m, seen from straight above over a strip that the body does
    // not reach (y from -3.3 to -1.9 m); a row of the frame runs across it (screen x is -y).
    scene.lighting.sun_dir = Vec3::new(0.0, 0.5, 0.85).normalize();
    let centre = Vec3::new(0.0, -2.6, 0.0);
    scene.camera.eye = centre + Vec3::Z * 14.0;
    scene.camera.target = centre;
    scene.camera.up = Vec3::X;
    scene.camera.fov_y_rad = 6f32.to_radians();
    let img = r.render_3d(&scene).unwrap();
    let lum: Vec<f32> = (0..w).map(|x| luminance(img.get_pixel(x, h / 2))).collect();
    let (lo, hi) = lum
        .iter()
        .fold((f32::INFINITY, 0.0f32), |(a, b), &l| (a.min(l), b.max(l)));
    assert!(hi - lo > 20.0, "no shadow edge in view: {lo}..{hi}");
    let mid = lum
        .iter()
        .filter(|&&l| l > lo + 0.2 * (hi - lo) && l < hi - 0.2 * (hi - lo))
        .count();
    // One shadow texel is about 2.5 px here: an unfiltered or one-tap edge has 1 or 2 px
    // between the 20 % and 80 % levels; the filtered one about 6.
    assert!(mid >= 5, "shadow edge steps in {mid} px: {lum:?}");
}

/// The world point of the ground (and truck) frame's `(x, y, 0)` on a scenario's slope: pitch
/// by the inclination about y, then roll by the side tilt (the physics' convention, MODEL.md
/// section 2), for a truck standing at the origin.
fn on_ground(g: &boomsim::physics::model::Ground, x: f32, y: f32) -> Vec3 {
    let r = glam::DMat3::from_rotation_y(-g.inclination_rad)
        * glam::DMat3::from_rotation_x(-g.side_tilt_rad);
    (r * glam::DVec3::new(x as f64, y as f64, 0.0)).as_vec3()
}

/// The paper preset's run at its framing frames, its deepest wheel (the inset's pick) and
/// that wheel's deepest frame.
struct DeepestFrame {
    sc: boomsim::scenario::Scenario,
    samples: Vec<(f64, PoseResult)>,
    wheel: WheelId,
    t: f64,
    res: PoseResult,
}

fn deepest_frame_of_the_paper_preset() -> DeepestFrame {
    let sc = boomsim::scenario::load("paper-fig4", &[]).unwrap();
    let fps = sc.render.fps();
    let n = boomsim::output::job::frame_count(sc.animation.duration_s(), fps);
    let samples: Vec<(f64, PoseResult)> = boomsim::scene::camera::framing_frames(n)
        .iter()
        .map(|&i| {
            let t = i as f64 / fps;
            (t, solve(&sc.machine, &sc.animation.pose_at(t)))
        })
        .collect();
    let wheel = boomsim::scene::inset::deepest(samples.iter().map(|s| &s.1)).unwrap();
    let sink = |r: &PoseResult| r.wheels[wheel.index()].tire.sinkage_m;
    let (t, res) = samples
        .iter()
        .max_by(|a, b| sink(&a.1).total_cmp(&sink(&b.1)))
        .cloned()
        .unwrap();
    DeepestFrame {
        sc,
        samples,
        wheel,
        t,
        res,
    }
}

/// The pixels of `wheel`'s stained patch (contact plus the stain's reach, as `soil.rs` draws
/// it) that change between `flat` (unpressed, unstained soil) and `pressed`, and the patch's
/// projected area (px), seen by `camera`.
fn patch_pixels(
    m: &Machine,
    res: &PoseResult,
    wheel: WheelId,
    camera: &boomsim::scene::Camera,
    flat: &RgbaImage,
    pressed: &RgbaImage,
) -> (u32, f32) {
    let (w, h) = flat.dimensions();
    let wr = &res.wheels[wheel.index()];
    let c = m.wheels[wheel.index()].contact_in_truck.as_vec2();
    let hl = 0.5 * wr.tire.contact_length_m as f32 + 0.55;
    let hw = 0.5 * m.tire_of(wheel).section_width_m() as f32 + 0.35;
    let corners = [(-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw)].map(|(dx, dy)| {
        camera
            .project(on_ground(&m.ground, c.x + dx, c.y + dy), w, h)
            .unwrap()
    });
    let area: f32 = 0.5
        * (0..4)
            .map(|k| {
                let (a, b) = (corners[k], corners[(k + 1) % 4]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum::<f32>()
            .abs();
    // Inside the projected quad (convex: the same side of every edge).
    let inside = |x: f32, y: f32| {
        let s: Vec<f32> = (0..4)
            .map(|k| {
                let (a, b) = (corners[k], corners[(k + 1) % 4]);
                (b.0 - a.0) * (y - a.1) - (b.1 - a.1) * (x - a.0)
            })
            .collect();
        s.iter().all(|&v| v >= 0.0) || s.iter().all(|&v| v <= 0.0)
    };
    let mut changed = 0u32;
    for y in 0..h {
        for x in 0..w {
            if !inside(x as f32 + 0.5, y as f32 + 0.5) {
                continue;
            }
            let (a, b) = (flat.get_pixel(x, y), pressed.get_pixel(x, y));
            if (0..3).any(|k| a.0[k].abs_diff(b.0[k]) > 12) {
                changed += 1;
            }
        }
    }
    (changed, area)
}

/// In side-slope-rollover's rear view (its camera path ends behind the truck at t = 6 s, the
/// rear right wheel lifted, the truck leaning on the 10 deg slope), the rear left wheel's
/// patch is seen: at least 40 % of its projected area and at least 1000 px change against
/// unpressed soil. (Issue 24 item 1: "in the rollover preset's rear view the patches vanish";
/// the lifted wheel has no patch, it presses nothing.)
#[test]
fn the_rollover_rear_view_shows_the_rear_wheels_patch() {
    let (w, h) = (1280, 720);
    let Some(mut r) = renderer(w, h, 1) else {
        return;
    };
    let sc = boomsim::scenario::load("side-slope-rollover", &[]).unwrap();
    let m = &sc.machine;
    let fps = sc.render.fps();
    let n = boomsim::output::job::frame_count(sc.animation.duration_s(), fps);
    let samples: Vec<(f64, PoseResult)> = boomsim::scene::camera::framing_frames(n)
        .iter()
        .map(|&i| {
            let t = i as f64 / fps;
            (t, solve(m, &sc.animation.pose_at(t)))
        })
        .collect();
    let mut s = scenario_settings(&sc, [0.0, 12000.0]);
    s.look.ground.inset = InsetChoice::Off;
    let b0 = SceneBuilder::new(m, s).framed_on(&samples, w as f32 / h as f32);
    let t = 6.0;
    let res = solve(m, &sc.animation.pose_at(t));
    assert!(!res.wheels[WheelId::RearRight.index()].in_contact);
    let mut b1 = b0.clone();
    b1.advance(t, &res);
    let flat = r.render_3d(&b0.scene(t, &res)).unwrap();
    let scene = b1.scene(t, &res);
    // Behind the truck: the camera is on the -x side of it.
    assert!(scene.camera.eye.x < -3.0, "{:?}", scene.camera.eye);
    let pressed = r.render_3d(&scene).unwrap();
    let (changed, area) = patch_pixels(m, &res, WheelId::RearLeft, &scene.camera, &flat, &pressed);
    eprintln!("rear view: {changed} px changed of a patch of {area} px");
    assert!(
        changed as f32 >= 0.4 * area && changed >= 1000,
        "rear left: {changed} px changed of a patch of {area} px"
    );
}

/// At the default iso camera of the paper preset's render (framed as the job frames it, on
/// every frame of its animation, 1280 x 720 MSAA 4), the deepest wheel's rut shows a
/// brightness gradient across its edge: with the truck taken out (so that the tire neither
/// hides the rut nor shades it) and the texture off, the luminance along the rut's centre line,
/// projected from its world points through the frame's camera, from the rut's floor forward
/// out past its edge and rim to the stained soil beyond, rises by at least 15 levels, over at
/// least 2 px with a pixel of intermediate level (relief and compaction shading, not a flat
/// decal's step; the check from above, at the pixel scale of the default view).
#[test]
fn the_rut_edge_shows_a_gradient_at_the_default_iso_camera() {
    let (w, h) = (1280, 720);
    let Some(mut r) = renderer(w, h, 4) else {
        return;
    };
    let DeepestFrame {
        sc,
        samples,
        wheel,
        t,
        res,
    } = deepest_frame_of_the_paper_preset();
    let m = &sc.machine;
    let mut s = scenario_settings(&sc, [0.0, 4000.0]);
    s.look.ground.inset = InsetChoice::Off;
    let mut b = SceneBuilder::new(m, s).framed_on(&samples, w as f32 / h as f32);
    b.advance(t, &res);
    let mut scene = b.scene(t, &res);
    scene.meshes.retain(|mesh| mesh.layer == Layer::Ground);
    scene.lighting.ground_texture = 0.0;
    let img = r.render_3d(&scene).unwrap();
    let wr = &res.wheels[wheel.index()];
    let c = m.wheels[wheel.index()].contact_in_truck.as_vec2();
    let half_l = 0.5 * wr.tire.contact_length_m as f32;
    // From the contact's centre forward to 2.5 half-lengths out (the rim ends about 1.9 out),
    // each sample the pixel its world point projects to.
    let line: Vec<((u32, u32), f32)> = (0..40)
        .map(|k| {
            let x = c.x + half_l * (k as f32 / 40.0) * 2.5;
            let (px, py) = scene
                .camera
                .project(on_ground(&m.ground, x, c.y), w, h)
                .unwrap();
            let at = (px as u32, py as u32);
            (at, luminance(img.get_pixel(at.0, at.1)))
        })
        .collect();
    let lum: Vec<f32> = line.iter().map(|s| s.1).collect();
    eprintln!("{wheel:?} at t = {t} s: {lum:?}");
    // The floor: the samples inside the contact (the first 16 of 40); the top: the lightest
    // beyond it (the rim, or the soil past it).
    let floor = lum[..16].iter().sum::<f32>() / 16.0;
    let top = lum[16..].iter().fold(0.0f32, |a, &b| a.max(b));
    assert!(top - floor >= 15.0, "rut {floor} vs beyond {top}: {lum:?}");
    // A gradient: the rise from 10 % to 80 % of the way up takes at least 2 px on screen with
    // a pixel of intermediate level on the way (a crisp step goes from one pixel to the next,
    // at most 1.5 px apart, with none between). Measured: 2.2 px, one pixel between (the
    // edge and rim are about 0.27 m, some 12 px, at this view; most of the rise is the rim's
    // near flank). What it does not tell apart: a hard-edged rut without the rim also passes,
    // as the patch's 7 cm grid and its smooth normals ramp any edge over a cell (tried); the
    // close-up test below and `scene::soil`'s wall-and-rim test catch those (tried: a hard
    // edge, the rim off, the old rim, a 4 cm relief grid each fail one of them).
    let (lo, hi) = (floor + 0.1 * (top - floor), floor + 0.8 * (top - floor));
    let k_hi = (16..40).find(|&k| lum[k] >= hi).unwrap();
    let k_lo = (16..k_hi).rev().find(|&k| lum[k] <= lo).unwrap_or(15);
    let ((x0, y0), (x1, y1)) = (line[k_lo].0, line[k_hi].0);
    let run_px = ((x1 as f32 - x0 as f32).powi(2) + (y1 as f32 - y0 as f32).powi(2)).sqrt();
    let between = (k_lo..k_hi).any(|k| lum[k] > lo && lum[k] < hi);
    assert!(
        run_px >= 2.0 && between,
        "a step, not a gradient: {run_px} px from {lo} to {hi}: {lum:?}"
    );
}

/// The rut's rim reads in the wheel close-up: paper-fig4's inset wheel at its deepest frame,
/// seen through the inset's own camera at the inset's size for a 1280 x 720 frame (320 x
/// 240), the ground alone (the machine's shadow would cross the line), soil texture off.
/// Along a line on the ground out from the tire's outer side at the contact's centre, through
/// the rut and its rim to the stained soil beyond: past the rut's edge the rim shows a lit
/// side at least 10 levels lighter than that flat soil and a shaded side at least 20 darker,
/// and the shaded flank rises back to the flat over at least 3 px through intermediate levels
/// (a lit, rounded lip, not a decal or a step). With the rim off (`GroundLook::rim`), the soil
/// past the rut's edge is flat along the same line: the light and shade come from the relief.
/// Measured: lit 218 and shaded 121 against the flat's 190; without the rim, 190 past the
/// edge. Fails (tried) with the rim off, with the rim of before (a 2 cm swell over 22 cm: no
/// shaded flank) and with the relief band's grid at 4 cm (the flank steps over 2.5 px).
/// Before 2026-12-22 evening (that swell on a 4 cm grid, a rut as wide as the contact's 0.2 m
/// crown only, under the tire) none of this showed.
#[test]
fn the_rim_and_the_rut_read_in_the_close_up() {
    let (w, h) = (320, 240);
    let Some(mut r) = renderer(w, h, 1) else {
        return;
    };
    let DeepestFrame {
        sc,
        samples,
        wheel,
        t,
        res,
    } = deepest_frame_of_the_paper_preset();
    let m = &sc.machine;
    let tire = m.tire_of(wheel);
    let half_w = 0.5 * boomsim::scene::build::outer_width_m(tire);
    let s_m = res.wheels[wheel.index()].tire.sinkage_m as f32;
    let c = m.wheels[wheel.index()].contact_in_truck.as_vec2();
    let out = c.y.signum();
    // From 2 cm inside the tire's side out to 0.3 m beyond it (the rim ends at
    // 0.045 + 1.5 s out, about 0.17 m here; the stain reaches 0.35 m).
    let ys: Vec<f32> = (0..=64)
        .map(|k| c.y + out * (half_w - 0.02 + 0.29 * k as f32 / 64.0))
        .collect();
    let profile = |r: &mut boomsim::render::Renderer, rim: bool| {
        let mut s = scenario_settings(&sc, [0.0, 4000.0]);
        s.look.ground.inset = InsetChoice::Wheel(wheel);
        s.look.ground.rim = rim;
        let mut b = SceneBuilder::new(m, s).framed_on(&samples, 16.0 / 9.0);
        b.advance(t, &res);
        let mut scene = b.scene(t, &res);
        scene.camera = scene.overlay.inset.as_ref().expect("inset on").camera;
        // The ground alone: the machine's shadow would cross the line.
        scene.meshes.retain(|mesh| mesh.layer == Layer::Ground);
        scene.lighting.ground_texture = 0.0;
        let img = r.render_3d(&scene).unwrap();
        let line: Vec<((f32, f32), f32)> = ys
            .iter()
            .map(|&y| {
                let (px, py) = scene
                    .camera
                    .project(on_ground(&m.ground, c.x, y), w, h)
                    .unwrap();
                ((px, py), luminance(img.get_pixel(px as u32, py as u32)))
            })
            .collect();
        line
    };
    let with_rim = profile(&mut r, true);
    let lum: Vec<f32> = with_rim.iter().map(|s| s.1).collect();
    eprintln!("{wheel:?} at t = {t} s, sinkage {s_m} m: {lum:?}");
    // The flat stained soil: the last 10 samples, 0.23-0.27 m out, beyond the rim (which
    // ends 0.045 + 1.5 s, 0.18 m, out of the tire's side here).
    let flat_of = |lum: &[f32]| lum[55..].iter().sum::<f32>() / 10.0;
    // Out of the rut: the first sample at the flat's level (the wall's top or the lit rim).
    let out_of_rut = |lum: &[f32], flat: f32| (0..65).find(|&k| lum[k] >= flat - 3.0).unwrap();
    let flat = flat_of(&lum);
    let k_out = out_of_rut(&lum, flat);
    let (k_dip, dip) = (k_out..65)
        .map(|k| (k, lum[k]))
        .fold((k_out, f32::MAX), |a, b| if b.1 < a.1 { b } else { a });
    let crest = lum[k_out..].iter().fold(f32::MIN, |a, &b| a.max(b));
    assert!(
        crest - flat >= 10.0,
        "no lit rim: {crest} vs flat {flat}: {lum:?}"
    );
    assert!(
        flat - dip >= 20.0,
        "no shaded flank: {dip} vs flat {flat}: {lum:?}"
    );
    // From the shaded flank back up to the flat soil (20 % to 80 % of the way): a rounded
    // flank, at least 3 px with at least 2 samples of intermediate level.
    let (lo, hi) = (dip + 0.2 * (flat - dip), dip + 0.8 * (flat - dip));
    let k_lo = (k_dip..65).take_while(|&k| lum[k] <= lo).last().unwrap();
    let k_hi = (k_lo..65).find(|&k| lum[k] >= hi).unwrap();
    let ((x0, y0), (x1, y1)) = (with_rim[k_lo].0, with_rim[k_hi].0);
    let run_px = (x1 - x0).hypot(y1 - y0);
    let between = (k_lo + 1..k_hi)
        .filter(|&k| lum[k] > lo && lum[k] < hi)
        .count();
    assert!(
        run_px >= 3.0 && between >= 2,
        "the rim's flank steps: {run_px} px, {between} samples between: {lum:?}"
    );
    // Without the rim: past the rut's edge the soil is flat, no shaded flank.
    let lum0: Vec<f32> = profile(&mut r, false).iter().map(|s| s.1).collect();
    eprintln!("without the rim: {lum0:?}");
    let flat0 = flat_of(&lum0);
    let dip0 = lum0[out_of_rut(&lum0, flat0)..]
        .iter()
        .fold(f32::MAX, |a, &b| a.min(b));
    assert!(flat0 - dip0 < 5.0, "a shaded flank without a rim: {lum0:?}");
}
