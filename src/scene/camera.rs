//! Cameras: the presets (iso, side, rear, top, follow) and free placement, as an eye, a target
//! and a field of view in the world frame, turned into GPU matrices.

use glam::{Mat4, Vec3};

use crate::scenario::settings::{CameraPreset, CameraSettings};

/// A perspective camera in the world frame (z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    pub fov_y_rad: f32,
    pub near_m: f32,
    pub far_m: f32,
}

impl Camera {
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let view = glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up);
        let proj = glam::camera::rh::proj::directx::perspective(
            self.fov_y_rad,
            aspect,
            self.near_m,
            self.far_m,
        );
        proj * view
    }

    /// Pixel position of a world point in a `width` x `height` frame, `None` behind the eye.
    pub fn project(&self, p: Vec3, width: u32, height: u32) -> Option<(f32, f32)> {
        let clip = self.view_proj(width as f32 / height as f32) * p.extend(1.0);
        if clip.w <= 1e-6 {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        Some((
            (ndc.x * 0.5 + 0.5) * width as f32,
            (0.5 - ndc.y * 0.5) * height as f32,
        ))
    }
}

/// What the camera frames: the truck's extent and where it is now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Framing {
    /// Centre of the machine's footprint at time 0 (world frame).
    pub centre: Vec3,
    /// Radius that holds the truck and the boom at full reach.
    pub radius_m: f32,
    /// How far the truck has crept forward (m), along world x.
    pub travel_m: f32,
}

/// The camera for `spec` at the current framing. Free placement (`eye_m` and/or `target_m`,
/// truck frame at time 0) overrides the preset's eye and/or target.
pub fn camera_for(spec: &CameraSettings, framing: &Framing) -> Camera {
    let fov = (spec.fov_deg() as f32).to_radians();
    // Distance at which a sphere of the framing radius fills the vertical field of view.
    let dist = framing.radius_m / (0.5 * fov).sin() * 0.66;
    let follow = Vec3::X * framing.travel_m;
    let centre = framing.centre + Vec3::Z * 0.18 * framing.radius_m;
    let dir = |v: Vec3| v.normalize();
    let (eye, target, up) = match spec.camera_preset() {
        CameraPreset::Iso => (
            centre + dir(Vec3::new(1.0, -1.15, 0.75)) * dist,
            centre,
            Vec3::Z,
        ),
        CameraPreset::Side => (
            centre + dir(Vec3::new(0.0, -1.0, 0.12)) * dist,
            centre,
            Vec3::Z,
        ),
        CameraPreset::Rear => (
            centre + dir(Vec3::new(-1.0, 0.0, 0.25)) * dist,
            centre,
            Vec3::Z,
        ),
        CameraPreset::Top => (centre + Vec3::Z * dist, centre, Vec3::X),
        CameraPreset::Follow => (
            centre + follow + dir(Vec3::new(-1.0, -0.7, 0.55)) * dist,
            centre + follow,
            Vec3::Z,
        ),
    };
    let eye = spec
        .eye_m()
        .map(|e| Vec3::new(e[0] as f32, e[1] as f32, e[2] as f32))
        .unwrap_or(eye);
    let target = spec
        .target_m()
        .map(|t| Vec3::new(t[0] as f32, t[1] as f32, t[2] as f32))
        .unwrap_or(target);
    let up = if (eye - target).normalize_or_zero().cross(up).length() < 1e-3 {
        Vec3::X
    } else {
        up
    };
    Camera {
        eye,
        target,
        up,
        fov_y_rad: fov,
        near_m: 0.1,
        far_m: 400.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn framing() -> Framing {
        Framing {
            centre: Vec3::new(2.0, 0.0, 0.0),
            radius_m: 6.0,
            travel_m: 0.0,
        }
    }

    #[test]
    fn every_preset_sees_the_centre_in_the_middle() {
        for preset in [
            CameraPreset::Iso,
            CameraPreset::Side,
            CameraPreset::Rear,
            CameraPreset::Top,
            CameraPreset::Follow,
        ] {
            let spec = CameraSettings::preset(preset);
            let cam = camera_for(&spec, &framing());
            let (x, y) = cam.project(cam.target, 200, 100).expect("in front");
            assert!(
                (x - 100.0).abs() < 1e-3 && (y - 50.0).abs() < 1e-3,
                "{preset:?}"
            );
        }
    }

    #[test]
    fn side_camera_looks_from_the_right_so_forward_is_screen_right() {
        let spec = CameraSettings::preset(CameraPreset::Side);
        let cam = camera_for(&spec, &framing());
        let (x0, _) = cam
            .project(Vec3::new(0.0, 0.0, 0.0), 200, 100)
            .expect("front");
        let (x1, _) = cam
            .project(Vec3::new(4.0, 0.0, 0.0), 200, 100)
            .expect("front");
        assert!(x1 > x0);
    }

    #[test]
    fn free_placement_overrides_the_preset() {
        // Free cameras come only from a validated scenario.
        let sc = crate::scenario::load(
            "paper-fig4",
            &[
                "render.camera.eye_m=[10.0, 0.0, 3.0]".into(),
                "render.camera.target_m=[0.0, 0.0, 1.0]".into(),
            ],
        )
        .unwrap();
        let cam = camera_for(sc.render.camera(), &framing());
        assert_eq!(cam.eye, Vec3::new(10.0, 0.0, 3.0));
        assert_eq!(cam.target, Vec3::new(0.0, 0.0, 1.0));
    }
}
