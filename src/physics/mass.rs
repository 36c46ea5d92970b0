//! Mass model: total mass, centre of gravity, and the effective weight point on a slope.
//!
//! On a tilted ground plane the in-plane part of gravity acts at each mass's height; the
//! normal reactions then balance a normal force equal to the weight's normal component acting
//! where the line of gravity through the centre of gravity meets the ground plane (MODEL.md 2).

use glam::{DMat3, DVec2, DVec3};

use super::kinematics::BoomState;
use super::model::{Ground, Machine, WheelId};
use crate::units::G_M_PER_S2;

/// A point mass in the truck frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PointMass {
    pub mass_kg: f64,
    pub at_in_truck: DVec3,
}

/// Every mass of the machine at this pose: truck parts, unsprung masses, boom links, payload.
pub(crate) fn point_masses(machine: &Machine, boom: &BoomState) -> Vec<PointMass> {
    let mut out = Vec::with_capacity(machine.parts.len() + 4 + boom.com_in_truck.len() + 1);
    out.extend(machine.parts.iter().map(|p| PointMass {
        mass_kg: p.mass_kg,
        at_in_truck: p.com,
    }));
    out.extend(WheelId::ALL.iter().map(|&w| PointMass {
        mass_kg: machine.wheels[w.index()].unsprung_mass_kg,
        at_in_truck: machine.wheel_centre_in_truck(w),
    }));
    out.extend(
        machine
            .boom
            .links
            .iter()
            .zip(&boom.com_in_truck)
            .map(|(l, &c)| PointMass {
                mass_kg: l.solid.mass_kg,
                at_in_truck: c,
            }),
    );
    if let Some(p) = boom.payload_in_truck {
        if machine.boom.payload_kg > 0.0 {
            out.push(PointMass {
                mass_kg: machine.boom.payload_kg,
                at_in_truck: p,
            });
        }
    }
    out
}

/// Total mass and centre of gravity.
pub(crate) fn centre_of_gravity(masses: &[PointMass]) -> (f64, DVec3) {
    let m: f64 = masses.iter().map(|p| p.mass_kg).sum();
    let first: DVec3 = masses.iter().map(|p| p.at_in_truck * p.mass_kg).sum();
    (m, first / m)
}

/// Unit direction of gravity in the truck frame (z is the ground normal).
///
/// The truck frame is the world frame turned by the side tilt about x (left side down for a
/// positive tilt) and then by the inclination about y (nose up for a positive inclination).
pub(crate) fn gravity_dir_in_truck(ground: &Ground) -> DVec3 {
    // world_from_truck = Ry(-inclination) * Rx(-side_tilt): with these signs a positive side
    // tilt lowers +y (left) and a positive inclination raises +x (front).
    let world_from_truck = DMat3::from_rotation_y(-ground.inclination_rad)
        * DMat3::from_rotation_x(-ground.side_tilt_rad);
    world_from_truck.transpose() * DVec3::NEG_Z
}

/// The loads the ground must carry for a set of masses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WeightLoad {
    /// Total weight m g (N).
    pub weight_n: f64,
    /// Component normal to the ground plane (N), carried by the wheel normal reactions.
    pub normal_n: f64,
    /// In-plane component along the truck's x (N), positive forwards.
    pub along_x_n: f64,
    /// In-plane component along the truck's y (N), positive to the left.
    pub along_y_n: f64,
    /// Where the line of gravity through the centre of gravity meets the ground plane.
    pub point_in_truck: DVec2,
    pub cog_in_truck: DVec3,
    pub mass_kg: f64,
}

/// The point where the line of gravity through `p` meets the ground plane z = 0.
pub(crate) fn ground_point_of(p: DVec3, g_dir: DVec3) -> DVec2 {
    // p + t g with z = 0; g.z < 0 on any admissible slope.
    let t = -p.z / g_dir.z;
    DVec2::new(p.x + t * g_dir.x, p.y + t * g_dir.y)
}

pub(crate) fn weight_load(masses: &[PointMass], ground: &Ground) -> WeightLoad {
    let (mass_kg, cog) = centre_of_gravity(masses);
    let g_dir = gravity_dir_in_truck(ground);
    let weight_n = mass_kg * G_M_PER_S2;
    WeightLoad {
        weight_n,
        normal_n: -g_dir.z * weight_n,
        along_x_n: g_dir.x * weight_n,
        along_y_n: g_dir.y * weight_n,
        point_in_truck: ground_point_of(cog, g_dir),
        cog_in_truck: cog,
        mass_kg,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_ground_puts_the_weight_point_under_the_cog() {
        let m = [
            PointMass {
                mass_kg: 2.0,
                at_in_truck: DVec3::new(1.0, 0.0, 1.0),
            },
            PointMass {
                mass_kg: 1.0,
                at_in_truck: DVec3::new(4.0, 3.0, 2.0),
            },
        ];
        let w = weight_load(&m, &Ground::default());
        assert!((w.point_in_truck - DVec2::new(2.0, 1.0)).length() < 1e-12);
        assert!((w.normal_n - 3.0 * G_M_PER_S2).abs() < 1e-9);
        assert!(w.along_x_n.abs() < 1e-12 && w.along_y_n.abs() < 1e-12);
    }

    #[test]
    fn side_tilt_moves_the_weight_point_downhill_by_h_tan_phi() {
        let phi = 10f64.to_radians();
        let m = [PointMass {
            mass_kg: 1.0,
            at_in_truck: DVec3::new(0.0, 0.0, 1.5),
        }];
        let w = weight_load(
            &m,
            &Ground {
                side_tilt_rad: phi,
                inclination_rad: 0.0,
            },
        );
        // Left side lower: the point moves to +y by h tan(phi).
        assert!(
            (w.point_in_truck.y - 1.5 * phi.tan()).abs() < 1e-12,
            "{:?}",
            w
        );
        assert!((w.normal_n - G_M_PER_S2 * phi.cos()).abs() < 1e-12);
    }

    #[test]
    fn nose_up_moves_the_weight_point_rearwards() {
        let th = 8f64.to_radians();
        let m = [PointMass {
            mass_kg: 1.0,
            at_in_truck: DVec3::new(0.0, 0.0, 2.0),
        }];
        let w = weight_load(
            &m,
            &Ground {
                side_tilt_rad: 0.0,
                inclination_rad: th,
            },
        );
        assert!(
            (w.point_in_truck.x + 2.0 * th.tan()).abs() < 1e-12,
            "{:?}",
            w
        );
        assert!(
            w.along_x_n < 0.0,
            "gravity pulls the truck back down the slope"
        );
    }
}
