//! The truck's attitude on real ground (MODEL.md section 8): the least-squares plane through
//! the four wheels' ground points, its pitch and roll, and each ground point's warp offset.
//!
//! The plane `z = a + b x + c y` is fitted in the world frame (x east, y north, z up) through
//! the four ground points `(X_i, Y_i, Z_i)`. With the truck heading `psi` (from +x east,
//! counter-clockwise), the plane rises `s_f = b cos(psi) + c sin(psi)` per metre forwards and
//! `s_l = -b sin(psi) + c cos(psi)` per metre to the left. The truck frame is the heading frame
//! turned by the inclination and then the side tilt exactly as in
//! `gravity_dir_in_truck` (pitch, then roll), so
//! its z axis is the plane normal `n ∝ (-s_f, -s_l, 1)` when
//!
//! ```text
//! inclination = atan(s_f)                       (> 0: the front is higher)
//! side tilt   = atan2(-s_l, sqrt(1 + s_f²))     (> 0: the left side is lower)
//! ```
//!
//! A ground point's offset is its height above the plane measured along the normal,
//! `e_i = (Z_i - a - b X_i - c Y_i) / sqrt(1 + b² + c²)`, positive when the ground is higher
//! than the plane (that wheel's spring is compressed more). On a planar terrain every `e_i` is
//! zero to rounding and the attitude is the slope of the slope shorthand.

use glam::{DMat3, DVec3};

use crate::physics::model::{Ground, WheelId};
use crate::physics::num::Sig;

/// The steepest pitch or roll the model holds (deg): the limit of `[ground]`'s
/// `side_tilt_deg` and `inclination_deg` (the range table, `scenario::ranges`; MODEL.md's
/// statics on a slope). A route footing beyond it is refused, naming the route distance.
pub const MAX_ATTITUDE_DEG: f64 = 45.0;

/// The fitted attitude of the truck on four ground points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attitude {
    /// The plane's pitch and roll in the truck's heading, with the slope shorthand's signs.
    pub ground: Ground,
    /// The plane `z = a + b x + c y` in the world frame, as `(a, b, c)`.
    pub plane_in_world: DVec3,
    /// Each ground point's height above the plane along its normal (m), in
    /// [`WheelId::index`] order; positive when the ground is higher.
    pub offset_m: [f64; 4],
}

/// Why no attitude could be fitted.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum AttitudeError {
    /// A ground point or the heading is NaN or infinite.
    #[error("the {} ground point ({}, {}, {}) m or the heading {} rad is not finite: the terrain or the route gave no elevation there", wheel.name(), Sig(point_in_world.x), Sig(point_in_world.y), Sig(point_in_world.z), Sig(*heading_rad))]
    NotFinite {
        /// The wheel whose ground point is bad.
        wheel: WheelId,
        /// That ground point in the world frame, m.
        point_in_world: DVec3,
        /// The truck's heading, rad.
        heading_rad: f64,
    },
    /// The four points' horizontal positions are (nearly) collinear: no plane is determined.
    #[error("the four wheels' ground points are (nearly) collinear seen from above, so no ground plane fits them: check the wheel layout and the route's wheel positions")]
    Collinear,
}

/// Fits the attitude to the four wheels' ground points (world frame, [`WheelId::index`]
/// order) for a truck heading `heading_rad` (from +x east, counter-clockwise).
pub fn fit(points_in_world: &[DVec3; 4], heading_rad: f64) -> Result<Attitude, AttitudeError> {
    for w in WheelId::ALL {
        let p = points_in_world[w.index()];
        if !p.is_finite() || !heading_rad.is_finite() {
            return Err(AttitudeError::NotFinite {
                wheel: w,
                point_in_world: p,
                heading_rad,
            });
        }
    }
    // Centre the points first: the normal equations of a far-away site are badly scaled.
    let centre = points_in_world.iter().copied().sum::<DVec3>() / 4.0;
    let mut m = DMat3::ZERO;
    let mut rhs = DVec3::ZERO;
    for p in points_in_world {
        let d = *p - centre;
        let r = DVec3::new(1.0, d.x, d.y);
        m += DMat3::from_cols(r * r.x, r * r.y, r * r.z);
        rhs += r * d.z;
    }
    let spread = m.y_axis.y + m.z_axis.z;
    if !(m.determinant().abs() > 1e-12 * (4.0 * spread * spread).max(f64::MIN_POSITIVE)) {
        return Err(AttitudeError::Collinear);
    }
    let local = m.inverse() * rhs;
    let (b, c) = (local.y, local.z);
    let a = centre.z + local.x - b * centre.x - c * centre.y;
    let (sin_h, cos_h) = heading_rad.sin_cos();
    let s_f = b * cos_h + c * sin_h;
    let s_l = -b * sin_h + c * cos_h;
    let ground = Ground {
        inclination_rad: s_f.atan(),
        side_tilt_rad: (-s_l).atan2((1.0 + s_f * s_f).sqrt()),
    };
    let inv_norm = 1.0 / (1.0 + b * b + c * c).sqrt();
    let offset_m = points_in_world.map(|p| {
        let d = p - centre;
        (d.z - local.x - b * d.x - c * d.y) * inv_norm
    });
    Ok(Attitude {
        ground,
        plane_in_world: DVec3::new(a, b, c),
        offset_m,
    })
}

/// The rotation from the truck frame to the world frame for a heading and an attitude:
/// `Rz(heading) Ry(-inclination) Rx(-side tilt)`, the turn that
/// `gravity_dir_in_truck` undoes.
pub(crate) fn world_from_truck(heading_rad: f64, ground: &Ground) -> DMat3 {
    DMat3::from_rotation_z(heading_rad)
        * DMat3::from_rotation_y(-ground.inclination_rad)
        * DMat3::from_rotation_x(-ground.side_tilt_rad)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::mass::gravity_dir_in_truck;
    use glam::DVec2;

    /// A truck's contact points in its own frame (front left, front right, rear left, rear
    /// right), with a wider rear track.
    const CONTACTS: [DVec2; 4] = [
        DVec2::new(4.2, 1.0),
        DVec2::new(4.2, -1.0),
        DVec2::new(0.0, 1.1),
        DVec2::new(0.0, -1.1),
    ];

    fn placed(origin: DVec3, heading_rad: f64, ground: &Ground) -> [DVec3; 4] {
        let r = world_from_truck(heading_rad, ground);
        CONTACTS.map(|c| origin + r * c.extend(0.0))
    }

    #[test]
    fn a_tilted_plane_gives_its_own_angles_and_no_offsets() {
        let origin = DVec3::new(512_000.0, 4_300_000.0, 210.0);
        for heading_deg in [0.0, 30.0, 90.0, 145.0, 200.0, -60.0] {
            for (incl_deg, tilt_deg) in [(0.0, 0.0), (6.0, 0.0), (0.0, -9.0), (-4.0, 11.0)] {
                let g = Ground {
                    inclination_rad: f64::to_radians(incl_deg),
                    side_tilt_rad: f64::to_radians(tilt_deg),
                };
                let heading = f64::to_radians(heading_deg);
                let att = fit(&placed(origin, heading, &g), heading).unwrap();
                let at = format!("heading {heading_deg}, {incl_deg}/{tilt_deg} deg");
                assert!(
                    (att.ground.inclination_rad - g.inclination_rad).abs() < 1e-9,
                    "{at}: {:?}",
                    att.ground
                );
                assert!(
                    (att.ground.side_tilt_rad - g.side_tilt_rad).abs() < 1e-9,
                    "{at}: {:?}",
                    att.ground
                );
                for e in att.offset_m {
                    assert!(e.abs() < 1e-8, "{at}: {:?}", att.offset_m);
                }
                // The plane's normal is the truck's z axis: gravity in the truck frame is the
                // world's down turned back.
                let g_truck = world_from_truck(heading, &g).transpose() * DVec3::NEG_Z;
                assert!(
                    (gravity_dir_in_truck(&att.ground) - g_truck).length() < 1e-9,
                    "{at}"
                );
            }
        }
    }

    #[test]
    fn world_grade_and_cross_slope_in_closed_form() {
        // z = 0.1 x (a 10% grade rising east): heading east is nose up by atan(0.1); heading
        // north has the ground rising to the right, so the left side is lower by atan(0.1).
        let pts = |h: f64| {
            let (s, c) = h.sin_cos();
            CONTACTS.map(|p| {
                let (x, y) = (p.x * c - p.y * s, p.x * s + p.y * c);
                DVec3::new(x, y, 0.1 * x + 3.0)
            })
        };
        let east = fit(&pts(0.0), 0.0).unwrap();
        assert!((east.ground.inclination_rad - 0.1f64.atan()).abs() < 1e-12);
        assert!(east.ground.side_tilt_rad.abs() < 1e-12);
        let north = fit(
            &pts(std::f64::consts::FRAC_PI_2),
            std::f64::consts::FRAC_PI_2,
        )
        .unwrap();
        assert!(north.ground.inclination_rad.abs() < 1e-12);
        assert!((north.ground.side_tilt_rad - 0.1f64.atan()).abs() < 1e-12);
        assert!((east.plane_in_world - DVec3::new(3.0, 0.1, 0.0)).length() < 1e-12);
    }

    #[test]
    fn a_twist_is_all_offset() {
        // On a rectangle the twist pattern (+, -, -, +) is orthogonal to 1, x and y, so it
        // leaves the plane alone and appears whole in the offsets (scaled onto the normal).
        let rect = [
            DVec2::new(4.0, 1.0),
            DVec2::new(4.0, -1.0),
            DVec2::new(0.0, 1.0),
            DVec2::new(0.0, -1.0),
        ];
        let (b, c, h) = (0.05, -0.02, 0.03);
        let sign = [1.0, -1.0, -1.0, 1.0];
        let pts: [DVec3; 4] = std::array::from_fn(|i| {
            rect[i].extend(1.0 + b * rect[i].x + c * rect[i].y + h * sign[i])
        });
        let att = fit(&pts, 0.0).unwrap();
        assert!((att.plane_in_world - DVec3::new(1.0, b, c)).length() < 1e-12);
        let n = (1.0f64 + b * b + c * c).sqrt();
        for i in 0..4 {
            assert!(
                (att.offset_m[i] - h * sign[i] / n).abs() < 1e-12,
                "{:?}",
                att.offset_m
            );
        }
    }

    #[test]
    fn collinear_and_non_finite_points_are_refused() {
        let line = [0.0, 1.0, 2.0, 3.0].map(|x| DVec3::new(x, 2.0 * x, 0.0));
        assert_eq!(fit(&line, 0.0), Err(AttitudeError::Collinear));
        let mut p = placed(DVec3::ZERO, 0.0, &Ground::default());
        p[2].z = f64::NAN;
        let e = fit(&p, 0.0).unwrap_err();
        assert!(
            matches!(
                e,
                AttitudeError::NotFinite {
                    wheel: WheelId::RearLeft,
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("rear_left"), "{e}");
    }
}
