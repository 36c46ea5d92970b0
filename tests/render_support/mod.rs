//! Shared by the `render_*` tests: a small hand-made machine (an F-450-like truck with a
//! four-link boom) that does not depend on the scenario presets, scene settings, and a CPU
//! renderer that skips the test, loudly, when no adapter exists, or fails it when
//! `BOOMSIM_REQUIRE_ADAPTER` is set (as `scripts/test` does, so that CI cannot pass without
//! having rendered anything).
#![allow(dead_code)]

use boomsim::physics::kinematics;
use boomsim::physics::model::*;
use boomsim::physics::reference::{medium_mineral_soil, tire_225_70r19_5};
use boomsim::physics::PoseResult;
use boomsim::render::{AdapterChoice, RenderError, RenderOptions, Renderer};
use boomsim::scenario::{CameraPreset, CameraSettings, ColorBy, Colormap};
use boomsim::scene::colormap::ColorScale;
use boomsim::scene::SceneSettings;
use glam::{DVec2, DVec3};

pub const BOOM_RGB: [f32; 3] = [0.0, 0.0, 1.0];

fn solid(name: &str, mass_kg: f64, min: [f64; 3], max: [f64; 3], rgb: [f32; 3]) -> Solid {
    let (a, b) = (DVec3::from(min), DVec3::from(max));
    Solid {
        name: name.into(),
        mass_kg,
        com: 0.5 * (a + b),
        box_min: a,
        box_max: b,
        shape: ShapeKind::Box,
        color_rgb: rgb,
    }
}

fn wheel(id: WheelId, x: f64, y: f64, tire: usize) -> Wheel {
    Wheel {
        id,
        contact_in_truck: DVec2::new(x, y),
        tire,
        suspension_stiffness_n_per_m: 3e5,
        unsprung_mass_kg: 150.0,
        driven: !id.is_front(),
    }
}

/// A utility truck: wheelbase 4.3 m, front track 1.75 m, rear track 1.70 m (dual), boom on
/// the bed behind the cab. `payload_kg` sits in the bucket.
pub fn machine(payload_kg: f64) -> Machine {
    let white = [0.80, 0.80, 0.78];
    let grey = [0.08, 0.08, 0.09];
    let parts = vec![
        solid("frame", 700.0, [-1.3, -0.5, 0.55], [5.4, 0.5, 0.8], grey),
        solid("cab", 900.0, [3.3, -1.0, 0.8], [4.9, 1.0, 2.45], white),
        solid("hood", 400.0, [4.9, -0.9, 0.8], [6.0, 0.9, 1.6], white),
        solid("body", 1400.0, [-1.3, -1.15, 0.8], [3.2, 1.15, 1.95], white),
    ];
    let link = |name: &str, joint: Joint, origin: [f64; 3], min, max, mass, payload| Link {
        joint,
        origin_in_parent: DVec3::from(origin),
        solid: solid(name, mass, min, max, BOOM_RGB),
        carries_payload: payload,
    };
    let links = vec![
        link(
            "turntable",
            Joint::Revolute {
                axis: DVec3::Z,
                var: PoseVar::Theta1,
                offset_rad: 0.0,
            },
            [0.0, 0.0, 0.0],
            [-0.4, -0.4, 0.0],
            [0.4, 0.4, 0.5],
            400.0,
            false,
        ),
        link(
            "lower_boom",
            Joint::Revolute {
                axis: DVec3::NEG_Y,
                var: PoseVar::Theta3,
                offset_rad: 0.0,
            },
            [0.0, 0.0, 0.5],
            [-0.3, -0.17, -0.17],
            [4.2, 0.17, 0.17],
            600.0,
            false,
        ),
        link(
            "upper_boom",
            Joint::Prismatic {
                axis: DVec3::X,
                var: PoseVar::Ext,
            },
            [0.3, 0.0, 0.0],
            [0.0, -0.12, -0.12],
            [4.2, 0.12, 0.12],
            300.0,
            false,
        ),
        link(
            "bucket",
            Joint::Revolute {
                axis: DVec3::NEG_Y,
                var: PoseVar::Theta4,
                offset_rad: 0.0,
            },
            [4.2, 0.0, 0.0],
            [0.0, -0.4, -1.0],
            [0.7, 0.4, 0.1],
            150.0,
            true,
        ),
    ];
    Machine {
        wheels: [
            wheel(WheelId::FrontLeft, 4.3, 0.875, 0),
            wheel(WheelId::FrontRight, 4.3, -0.875, 0),
            wheel(WheelId::RearLeft, 0.0, 0.85, 1),
            wheel(WheelId::RearRight, 0.0, -0.85, 1),
        ],
        tires: vec![tire_225_70r19_5(true), tire_225_70r19_5(false)],
        parts,
        boom: Boom {
            mount_in_truck: DVec3::new(0.4, 0.0, 1.95),
            links,
            payload_kg,
            rated_platform_load_kg: 200.0,
            limits: PoseLimits {
                theta1_rad: [-15f64.to_radians(), 370f64.to_radians()],
                theta2_rad: [0.0, 0.0],
                theta3_rad: [-13.5f64.to_radians(), 80f64.to_radians()],
                theta4_rad: [0.0, 76f64.to_radians()],
                ext_m: [0.0, 3.683],
            },
        },
        ground_clearance_m: 0.3,
        soil: medium_mineral_soil(),
        ground: Ground::default(),
        options: ModelOptions::default(),
    }
}

pub fn pose(theta1_deg: f64, theta3_deg: f64, ext_m: f64) -> Pose {
    Pose {
        theta1_rad: theta1_deg.to_radians(),
        theta2_rad: 0.0,
        theta3_rad: theta3_deg.to_radians(),
        theta4_rad: 0.0,
        ext_m,
    }
}

pub fn solve(m: &Machine, p: &Pose) -> PoseResult {
    boomsim::physics::solve_pose(m, p).expect("test pose solves")
}

pub fn settings(preset: CameraPreset, color_by: ColorBy, range_si: [f64; 2]) -> SceneSettings {
    SceneSettings {
        color: ColorScale::new(color_by, Colormap::Viridis, range_si[0], range_si[1]),
        camera: CameraSettings::preset(preset),
        creep_speed_m_per_s: 0.0,
        duration_s: 1.0,
        margin_threshold_m: 0.15,
        look: boomsim::scene::Look::default(),
    }
}

/// The scene settings of a loaded scenario as its `[render]`, `[animation]` and `[safety]`
/// give them, the colour scale over `range_si` (SI units of `render.color_by`).
pub fn scenario_settings(sc: &boomsim::scenario::Scenario, range_si: [f64; 2]) -> SceneSettings {
    let spec = &sc.render;
    SceneSettings {
        color: ColorScale::new(spec.color_by(), spec.colormap(), range_si[0], range_si[1]),
        camera: *spec.camera(),
        creep_speed_m_per_s: sc.animation.creep_speed_m_per_s,
        duration_s: sc.animation.duration_s(),
        margin_threshold_m: sc.safety.margin_threshold_m(),
        look: boomsim::scene::Look::from_render(spec),
    }
}

/// What to install when there is no adapter.
pub const ADAPTER_PACKAGES: &str = "libvulkan1 mesa-vulkan-drivers";

/// Whether a missing adapter fails the test instead of skipping it.
pub fn adapter_required() -> bool {
    std::env::var_os("BOOMSIM_REQUIRE_ADAPTER").is_some_and(|v| !v.is_empty() && v != "0")
}

/// Skips the test (returns) with a message, or panics when `BOOMSIM_REQUIRE_ADAPTER` is set.
pub fn no_adapter(why: &str) {
    if adapter_required() {
        panic!(
            "no graphics adapter ({why}), and BOOMSIM_REQUIRE_ADAPTER is set (scripts/test sets it): \
             install the Debian packages {ADAPTER_PACKAGES} (Mesa's lavapipe, the software Vulkan \
             driver), or run with BOOMSIM_REQUIRE_ADAPTER=0 to skip the render tests"
        );
    }
    eprintln!(
        "SKIPPED: no graphics adapter ({why}); install the Debian packages {ADAPTER_PACKAGES}"
    );
}

/// The CPU renderer, or `None` (with a message saying why the test is skipped; a panic when
/// [`adapter_required`]).
pub fn renderer(width: u32, height: u32, msaa: u32) -> Option<Renderer> {
    match Renderer::new(RenderOptions {
        width_px: width,
        height_px: height,
        msaa,
        adapter: AdapterChoice::Cpu,
    }) {
        Ok(r) => Some(r),
        Err(e @ RenderError::NoAdapter) => {
            no_adapter(&e.to_string());
            None
        }
        Err(e) => panic!("renderer: {e}"),
    }
}

pub fn _unused(_: &kinematics::BoomState) {}
