//! The pinhole camera: the single source of the ray tracer's primary rays
//! and the rasterizer's view and projection matrices, so that the
//! pixel-centre and row-order conventions live in one place.
//!
//! Conventions (docs/conventions.md, "Spaces and camera" and "Pixels and
//! samples"): right-handed world, +Y up, the
//! camera looks down its own -Z. Pixel (i, j) is column i from the left and
//! row j from the top; its centre is (i + 0.5, j + 0.5). A sample at film
//! position (sx, sy), in pixels, has NDC x = 2·sx/W - 1, y = 1 - 2·sy/H and
//! the eye-space ray direction (x·tan(fov_y/2)·aspect, y·tan(fov_y/2), -1),
//! so a hit's ray parameter t equals its eye-space depth -z_eye.

use glam::{Mat4, Vec3, Vec4};

/// A perspective camera as the scene format describes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position, world space.
    pub position: Vec3,
    /// Point looked at, world space.
    pub target: Vec3,
    /// Up hint, world space (not necessarily orthogonal to the view).
    pub up: Vec3,
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_y: f32,
    /// Near clipping distance (eye depth), > 0.
    pub near: f32,
    /// Far clipping distance (eye depth), > near.
    pub far: f32,
}

impl Default for Camera {
    /// The scene format's defaults: at (0, 0, 4) looking at the origin,
    /// +Y up, 45° vertical field of view, near 0.1, far 100.
    fn default() -> Self {
        Camera {
            position: Vec3::new(0.0, 0.0, 4.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y: 45.0,
            near: 0.1,
            far: 100.0,
        }
    }
}

/// The camera's orthonormal frame in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Eye-space +X in world space.
    pub right: Vec3,
    /// Eye-space +Y in world space.
    pub up: Vec3,
    /// Eye-space -Z in world space (the view direction).
    pub forward: Vec3,
}

impl Camera {
    /// The camera's frame (the same construction as `gluLookAt`).
    pub fn frame(&self) -> Frame {
        let forward = (self.target - self.position).normalize();
        let right = forward.cross(self.up).normalize();
        let up = right.cross(forward);
        Frame { right, up, forward }
    }

    /// World to eye space (`gluLookAt`).
    pub fn view_matrix(&self) -> Mat4 {
        let Frame { right, up, forward } = self.frame();
        let p = self.position;
        Mat4::from_cols(
            Vec4::new(right.x, up.x, -forward.x, 0.0),
            Vec4::new(right.y, up.y, -forward.y, 0.0),
            Vec4::new(right.z, up.z, -forward.z, 0.0),
            Vec4::new(-right.dot(p), -up.dot(p), forward.dot(p), 1.0),
        )
    }

    /// Eye to clip space (`gluPerspective`, OpenGL depth range [-1, 1]).
    pub fn projection_matrix(&self, aspect: f32) -> Mat4 {
        let f = 1.0 / (self.fov_y.to_radians() * 0.5).tan();
        let (n, fa) = (self.near, self.far);
        let r = 1.0 / (n - fa);
        Mat4::from_cols(
            Vec4::new(f / aspect, 0.0, 0.0, 0.0),
            Vec4::new(0.0, f, 0.0, 0.0),
            Vec4::new(0.0, 0.0, (fa + n) * r, -1.0),
            Vec4::new(0.0, 0.0, 2.0 * fa * n * r, 0.0),
        )
    }

    /// Precomputes what primary rays need for a `width` × `height` film.
    pub fn rays(&self, width: u32, height: u32) -> RayGen {
        let frame = self.frame();
        let aspect = width as f32 / height as f32;
        let tan_half = (self.fov_y.to_radians() * 0.5).tan();
        RayGen {
            origin: self.position,
            frame,
            scale_x: tan_half * aspect,
            scale_y: tan_half,
            inv_w: 1.0 / width as f32,
            inv_h: 1.0 / height as f32,
            near: self.near,
            far: self.far,
        }
    }
}

/// Primary-ray generator for one film size.
#[derive(Debug, Clone, Copy)]
pub struct RayGen {
    /// Ray origin (the eye).
    pub origin: Vec3,
    /// Camera frame.
    pub frame: Frame,
    scale_x: f32,
    scale_y: f32,
    inv_w: f32,
    inv_h: f32,
    /// Nearest eye depth that counts as a hit.
    pub near: f32,
    /// Farthest eye depth that counts as a hit.
    pub far: f32,
}

impl RayGen {
    /// World-space direction through film position (`sx`, `sy`) in pixels
    /// (pixel centres at +0.5). Not unit length: its eye-space z is -1, so
    /// the ray parameter of a hit is its eye depth.
    #[inline]
    pub fn direction(&self, sx: f32, sy: f32) -> Vec3 {
        let x = 2.0 * sx * self.inv_w - 1.0;
        let y = 1.0 - 2.0 * sy * self.inv_h;
        let ex = x * self.scale_x;
        let ey = y * self.scale_y;
        self.frame.right * ex + self.frame.up * ey + self.frame.forward
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn view_matrix_matches_glam_look_at() {
        let cam = Camera {
            position: Vec3::new(1.0, 2.0, 3.0),
            target: Vec3::new(-0.5, 0.2, 0.1),
            up: Vec3::Y,
            ..Camera::default()
        };
        let ours = cam.view_matrix();
        let glams = glam::camera::rh::view::look_at_mat4(cam.position, cam.target, cam.up);
        assert!(ours.abs_diff_eq(glams, 1e-6), "{ours:?} vs {glams:?}");
    }

    #[test]
    fn projection_matches_glam_glu_perspective() {
        let cam = Camera {
            fov_y: 50.0,
            near: 0.25,
            far: 40.0,
            ..Camera::default()
        };
        let ours = cam.projection_matrix(1.5);
        let glams =
            glam::camera::rh::proj::opengl::perspective(50f32.to_radians(), 1.5, 0.25, 40.0);
        assert!(ours.abs_diff_eq(glams, 1e-6), "{ours:?} vs {glams:?}");
    }

    #[test]
    fn centre_ray_looks_at_target_and_t_is_eye_depth() {
        let cam = Camera::default();
        let rays = cam.rays(64, 32);
        let d = rays.direction(32.0, 16.0);
        assert!((d - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-6);
        // A point 2 units in front of the eye along any ray has eye depth 2.
        let d = rays.direction(3.5, 27.5);
        let p = rays.origin + d * 2.0;
        let eye = cam.view_matrix().transform_point3(p);
        assert!((eye.z + 2.0).abs() < 1e-5, "{eye:?}");
    }

    #[test]
    fn ray_through_pixel_projects_back_to_its_centre() {
        let cam = Camera {
            position: Vec3::new(0.3, 1.0, 5.0),
            target: Vec3::new(0.0, 0.5, 0.0),
            fov_y: 60.0,
            ..Camera::default()
        };
        let (w, h) = (40u32, 30u32);
        let rays = cam.rays(w, h);
        let vp = cam.projection_matrix(w as f32 / h as f32) * cam.view_matrix();
        for (i, j) in [(0u32, 0u32), (39, 29), (12, 7)] {
            let (sx, sy) = (i as f32 + 0.5, j as f32 + 0.5);
            let p = rays.origin + rays.direction(sx, sy) * 3.0;
            let clip = vp * p.extend(1.0);
            let ndc = clip.truncate() / clip.w;
            let px = (ndc.x + 1.0) * 0.5 * w as f32;
            let py = (1.0 - ndc.y) * 0.5 * h as f32;
            assert!(
                (px - sx).abs() < 1e-3 && (py - sy).abs() < 1e-3,
                "{px},{py}"
            );
        }
    }
}
