//! A hand-made machine with the reference study's joint limits, tires and soil (MODEL.md
//! section 7), for the sweep's tests and its benchmark when no scenario file is given.
//!
//! The geometry and masses are round, plausible numbers for an F-450 class chassis with a
//! telescopic aerial device (wheelbase 4.3 m, about 6.5 t); they are not the paper preset
//! (`assets/scenarios/paper-fig4.toml`), which a scenario file gives when it is loaded.

use glam::{DVec2, DVec3};

pub use super::rng::Rng;
use crate::physics::reference::{medium_mineral_soil, tire_225_70r19_5};
use crate::physics::{
    Boom, EntryArcModel, Ground, Joint, Link, Machine, ModelOptions, Pose, PoseLimits, PoseVar,
    ShapeKind, Solid, Wheel, WheelId,
};

fn solid(name: &str, mass_kg: f64, min: [f64; 3], max: [f64; 3]) -> Solid {
    let (box_min, box_max) = (DVec3::from(min), DVec3::from(max));
    Solid {
        name: name.into(),
        mass_kg,
        com: 0.5 * (box_min + box_max),
        box_min,
        box_max,
        shape: ShapeKind::Box,
        color_rgb: [0.8, 0.8, 0.8],
    }
}

fn revolute(var: PoseVar, axis: DVec3) -> Joint {
    Joint::Revolute {
        axis,
        var,
        offset_rad: 0.0,
    }
}

/// The reference-like machine.
pub fn reference_like_machine() -> Machine {
    let wheel = |id: WheelId, x: f64, y: f64, tire: usize, k: f64, driven: bool| Wheel {
        id,
        contact_in_truck: DVec2::new(x, y),
        tire,
        suspension_stiffness_n_per_m: k,
        unsprung_mass_kg: if tire == 0 { 90.0 } else { 160.0 },
        driven,
    };
    let link = |joint: Joint, origin: [f64; 3], s: Solid, payload: bool| Link {
        joint,
        origin_in_parent: DVec3::from(origin),
        solid: s,
        carries_payload: payload,
    };
    let deg = f64::to_radians;
    Machine {
        wheels: [
            wheel(WheelId::FrontLeft, 4.3, 0.87, 0, 1.6e5, false),
            wheel(WheelId::FrontRight, 4.3, -0.87, 0, 1.6e5, false),
            wheel(WheelId::RearLeft, 0.0, 0.9, 1, 3.2e5, true),
            wheel(WheelId::RearRight, 0.0, -0.9, 1, 3.2e5, true),
        ],
        tires: vec![tire_225_70r19_5(true), tire_225_70r19_5(false)],
        parts: vec![
            solid("frame", 900.0, [-1.4, -0.45, 0.6], [5.2, 0.45, 0.9]),
            solid("cab", 1100.0, [3.4, -1.0, 0.9], [5.4, 1.0, 2.4]),
            solid("body", 1500.0, [-1.5, -1.15, 0.9], [3.3, 1.15, 1.6]),
            solid("pedestal", 300.0, [-0.5, -0.4, 1.6], [0.3, 0.4, 1.9]),
        ],
        boom: Boom {
            mount_in_truck: DVec3::new(-0.1, 0.0, 1.9),
            links: vec![
                link(
                    revolute(PoseVar::Theta1, DVec3::Z),
                    [0.0; 3],
                    solid("turntable", 350.0, [-0.45, -0.45, 0.0], [0.45, 0.45, 0.4]),
                    false,
                ),
                link(
                    revolute(PoseVar::Theta2, DVec3::NEG_Y),
                    [0.0, 0.0, 0.4],
                    solid("riser", 120.0, [0.0, -0.2, -0.15], [0.7, 0.2, 0.15]),
                    false,
                ),
                link(
                    revolute(PoseVar::Theta3, DVec3::NEG_Y),
                    [0.7, 0.0, 0.0],
                    solid("lower boom", 260.0, [0.0, -0.16, -0.16], [4.2, 0.16, 0.16]),
                    false,
                ),
                link(
                    Joint::Prismatic {
                        axis: DVec3::X,
                        var: PoseVar::Ext,
                    },
                    [0.6, 0.0, 0.0],
                    solid("upper boom", 160.0, [0.0, -0.12, -0.12], [4.0, 0.12, 0.12]),
                    false,
                ),
                link(
                    revolute(PoseVar::Theta4, DVec3::NEG_Y),
                    [4.0, 0.0, 0.0],
                    solid("bucket", 110.0, [-0.1, -0.4, -1.1], [0.7, 0.4, -0.1]),
                    true,
                ),
            ],
            payload_kg: 136.0,
            rated_platform_load_kg: 159.0,
            limits: PoseLimits {
                theta1_rad: [deg(-15.0), deg(370.0)],
                theta2_rad: [deg(15.0), deg(15.0)],
                theta3_rad: [deg(-13.5), deg(80.0)],
                theta4_rad: [0.0, deg(76.0)],
                ext_m: [0.0, 3.683],
            },
        },
        ground_clearance_m: 0.2,
        soil: medium_mineral_soil(),
        ground: Ground::default(),
        options: ModelOptions {
            entry_arc: EntryArcModel::Paper,
            bulldozing: false,
            sinkage_in_statics: false,
            ..Default::default()
        },
    }
}

/// A pose in user units (degrees, metres).
pub fn pose_deg(theta1: f64, theta2: f64, theta3: f64, theta4: f64, ext_m: f64) -> Pose {
    Pose {
        theta1_rad: theta1.to_radians(),
        theta2_rad: theta2.to_radians(),
        theta3_rad: theta3.to_radians(),
        theta4_rad: theta4.to_radians(),
        ext_m,
    }
}
