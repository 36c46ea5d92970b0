//! The scene is built from the solver's numbers (no GPU needed): tires sit at the computed
//! sinkage with a flat of the computed deflection, a slope tilts the world, and a creeping
//! truck leaves a rut as deep as the sinkage it had there.

mod render_support;

use boomsim::scenario::{CameraPreset, ColorBy};
use boomsim::scene::{Layer, SceneBuilder};
use glam::Vec3;
use render_support::*;

fn positions(scene: &boomsim::scene::Scene, layer: Layer) -> Vec<Vec3> {
    scene
        .meshes
        .iter()
        .filter(|m| m.layer == layer)
        .flat_map(|m| m.vertices.iter().map(|v| Vec3::from(v.position)))
        .collect()
}

#[test]
fn tires_sit_at_the_computed_sinkage() {
    let m = machine(100.0);
    let res = solve(&m, &pose(0.0, 0.0, 2.0));
    let mut b = SceneBuilder::new(
        &m,
        settings(CameraPreset::Iso, ColorBy::SinkageM, [0.0, 0.1]),
    );
    b.advance(0.0, &res);
    let scene = b.scene(0.0, &res);
    let solids = positions(&scene, Layer::Solid);
    let fl = &res.wheels[0];
    // Lowest solid point near the front-left contact: the bottom of the tire's flat.
    let lowest = solids
        .iter()
        .filter(|p| (p.x - 4.3).abs() < 0.5 && (p.y - 0.875).abs() < 0.2)
        .map(|p| p.z)
        .fold(f32::INFINITY, f32::min);
    assert!(
        (lowest + fl.tire.sinkage_m as f32).abs() < 2e-3,
        "tire bottom at {lowest} m, sinkage {} m",
        fl.tire.sinkage_m
    );
    // And the soil under it is pressed to the same depth.
    let soil_lowest = positions(&scene, Layer::Ground)
        .iter()
        .filter(|p| (p.x - 4.3).abs() < 0.5 && (p.y - 0.875).abs() < 0.2)
        .map(|p| p.z)
        .fold(f32::INFINITY, f32::min);
    assert!(
        (soil_lowest + fl.tire.sinkage_m as f32).abs() < 1e-3,
        "soil {soil_lowest}"
    );
}

#[test]
fn a_side_tilt_lowers_the_left_of_the_world() {
    let mut m = machine(0.0);
    m.ground.side_tilt_rad = 10f64.to_radians();
    let res = solve(&m, &pose(0.0, 0.0, 0.0));
    let mut b = SceneBuilder::new(
        &m,
        settings(CameraPreset::Iso, ColorBy::SinkageM, [0.0, 0.1]),
    );
    b.advance(0.0, &res);
    let scene = b.scene(0.0, &res);
    let ground = positions(&scene, Layer::Ground);
    let far_left = ground
        .iter()
        .filter(|p| p.y > 50.0)
        .map(|p| p.z)
        .fold(f32::INFINITY, f32::min);
    let far_right = ground
        .iter()
        .filter(|p| p.y < -50.0)
        .map(|p| p.z)
        .fold(f32::NEG_INFINITY, f32::max);
    assert!(
        far_left < -5.0 && far_right > 5.0,
        "left {far_left}, right {far_right}"
    );
}

#[test]
fn a_creeping_truck_leaves_a_rut_as_deep_as_its_sinkage_there() {
    let m = machine(100.0);
    let mut s = settings(CameraPreset::Follow, ColorBy::SinkageM, [0.0, 0.1]);
    s.creep_speed_m_per_s = 1.0;
    s.duration_s = 2.0;
    let mut b = SceneBuilder::new(&m, s);
    let mut rear_left_sinkage_at_start = 0.0;
    for k in 0..=20 {
        let t = k as f64 * 0.1;
        let res = solve(&m, &pose(0.0, 0.0, 2.0));
        if k == 0 {
            rear_left_sinkage_at_start = res.wheels[2].tire.sinkage_m as f32;
        }
        b.advance(t, &res);
        if k == 20 {
            let scene = b.scene(t, &res);
            // Where the rear-left wheel stood at t = 0 (x = 0), two metres behind it now.
            let rut = positions(&scene, Layer::Ground)
                .iter()
                .filter(|p| p.x.abs() < 0.05 && (p.y - 0.85).abs() < 0.05)
                .map(|p| p.z)
                .fold(f32::INFINITY, f32::min);
            assert!(
                (rut + rear_left_sinkage_at_start).abs() < 1e-3,
                "rut {rut} vs sinkage {rear_left_sinkage_at_start}"
            );
        }
    }
}
