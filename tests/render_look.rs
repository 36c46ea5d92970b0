//! Writes frames of the `paper-fig4` preset from every camera preset to
//! `target/tmp/render-look/` for a person to look at; checks only that each frame has content
//! (not one flat colour) and the size asked for.

mod render_support;

use boomsim::scenario::CameraPreset;
use boomsim::scene::SceneBuilder;
use render_support::renderer;

#[test]
fn preset_frames_for_people_to_look_at() {
    let Some(mut r) = renderer(1280, 720, 4) else {
        return;
    };
    let sc = boomsim::scenario::load("paper-fig4", &[]).expect("preset loads");
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("render-look");
    std::fs::create_dir_all(&dir).unwrap();
    for (name, preset, t) in [
        ("iso", CameraPreset::Iso, 2.0),
        ("side", CameraPreset::Side, 0.5),
        ("top", CameraPreset::Top, 4.0),
        ("rear", CameraPreset::Rear, 6.0),
        ("follow", CameraPreset::Follow, 9.0),
    ] {
        let res = boomsim::physics::solve_pose(&sc.machine, &sc.animation.pose_at(t)).unwrap();
        let mut settings = render_support::scenario_settings(&sc, [300.0, 4500.0]);
        settings.camera = settings.camera.with_preset(preset);
        let mut b = SceneBuilder::new(&sc.machine, settings);
        b.advance(t, &res);
        let img = r.render(&b.scene(t, &res)).unwrap();
        assert_eq!(img.dimensions(), (1280, 720));
        let first = *img.get_pixel(0, img.height() - 1);
        assert!(img.pixels().any(|p| *p != first), "{name} is blank");
        img.save(dir.join(format!("{name}.png"))).unwrap();
    }
}
