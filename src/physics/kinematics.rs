//! Boom forward kinematics: the frame of every link and its centre of mass in the truck frame.
//!
//! The chain is serial: `truck_from_link[i] = truck_from_link[i-1] * translate(origin_i) *
//! joint_i(q)`, starting from the turntable mount. The same frames pose the drawn boom and the
//! collision shapes, so what is drawn is what is weighed.

use glam::{DAffine3, DQuat, DVec3};

use super::model::{Boom, Joint, Pose};

/// The posed boom.
#[derive(Debug, Clone, PartialEq)]
pub struct BoomState {
    /// One transform per link, in chain order.
    pub truck_from_link: Vec<DAffine3>,
    /// Each link's centre of mass in the truck frame.
    pub com_in_truck: Vec<DVec3>,
    /// Where the payload sits (the bucket link's centre of mass), if a link carries it.
    pub payload_in_truck: Option<DVec3>,
}

/// The joint's own motion for pose `pose`.
pub(crate) fn joint_transform(joint: &Joint, pose: &Pose) -> DAffine3 {
    match *joint {
        Joint::Revolute {
            axis,
            var,
            offset_rad,
        } => DAffine3::from_quat(DQuat::from_axis_angle(axis, pose.get(var) + offset_rad)),
        Joint::Prismatic { axis, var } => DAffine3::from_translation(axis * pose.get(var)),
        Joint::Fixed => DAffine3::IDENTITY,
    }
}

/// Poses every link of `boom`.
pub fn forward(boom: &Boom, pose: &Pose) -> BoomState {
    let mut truck_from_link = Vec::with_capacity(boom.links.len());
    let mut com_in_truck = Vec::with_capacity(boom.links.len());
    let mut payload_in_truck = None;
    let mut truck_from_parent = DAffine3::from_translation(boom.mount_in_truck);
    for link in &boom.links {
        let truck_from_this = truck_from_parent
            * DAffine3::from_translation(link.origin_in_parent)
            * joint_transform(&link.joint, pose);
        let com = truck_from_this.transform_point3(link.solid.com);
        if link.carries_payload {
            payload_in_truck = Some(com);
        }
        truck_from_link.push(truck_from_this);
        com_in_truck.push(com);
        truck_from_parent = truck_from_this;
    }
    BoomState {
        truck_from_link,
        com_in_truck,
        payload_in_truck,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::model::Link;
    use crate::physics::model::{PoseLimits, PoseVar, ShapeKind, Solid};

    fn solid(com: DVec3) -> Solid {
        Solid {
            name: "l".into(),
            mass_kg: 1.0,
            com,
            box_min: DVec3::ZERO,
            box_max: DVec3::ONE,
            shape: ShapeKind::Box,
            color_rgb: [1.0; 3],
        }
    }

    fn two_link_boom() -> Boom {
        Boom {
            mount_in_truck: DVec3::new(1.0, 0.0, 2.0),
            links: vec![
                Link {
                    joint: Joint::Revolute {
                        axis: DVec3::Z,
                        var: PoseVar::Theta1,
                        offset_rad: 0.0,
                    },
                    origin_in_parent: DVec3::ZERO,
                    solid: solid(DVec3::ZERO),
                    carries_payload: false,
                },
                Link {
                    // Elevation: rotating about -y lifts +x towards +z.
                    joint: Joint::Revolute {
                        axis: DVec3::NEG_Y,
                        var: PoseVar::Theta3,
                        offset_rad: 0.0,
                    },
                    origin_in_parent: DVec3::new(0.0, 0.0, 0.5),
                    solid: solid(DVec3::new(2.0, 0.0, 0.0)),
                    carries_payload: true,
                },
            ],
            payload_kg: 0.0,
            rated_platform_load_kg: 0.0,
            limits: PoseLimits {
                theta1_rad: [-1.0, 7.0],
                theta2_rad: [0.0, 0.0],
                theta3_rad: [-1.0, 2.0],
                theta4_rad: [0.0, 0.0],
                ext_m: [0.0, 0.0],
            },
        }
    }

    fn pose(theta1_deg: f64, theta3_deg: f64) -> Pose {
        Pose {
            theta1_rad: theta1_deg.to_radians(),
            theta2_rad: 0.0,
            theta3_rad: theta3_deg.to_radians(),
            theta4_rad: 0.0,
            ext_m: 0.0,
        }
    }

    #[test]
    fn turntable_rotation_points_the_boom_where_theta1_says() {
        let boom = two_link_boom();
        let s = forward(&boom, &pose(90.0, 0.0));
        // Boom com 2 m out along the turntable's x, which now points along +y.
        let c = s.com_in_truck[1];
        assert!((c - DVec3::new(1.0, 2.0, 2.5)).length() < 1e-12, "{c}");
    }

    #[test]
    fn elevation_lifts_the_boom() {
        let boom = two_link_boom();
        let s = forward(&boom, &pose(0.0, 30.0));
        let c = s.com_in_truck[1];
        let expect = DVec3::new(1.0 + 2.0 * 30f64.to_radians().cos(), 0.0, 2.5 + 1.0);
        assert!((c - expect).length() < 1e-12, "{c} vs {expect}");
        assert_eq!(s.payload_in_truck, Some(c));
    }
}
