//! The camera, and the one pixel mapping both backends derive from it.
//!
//! [`Camera`] is the scene's camera (position, target, up, field of view,
//! near, far) with its `gluLookAt` view and `gluPerspective` projection
//! matrices. [`FilmMap`] (`film_map.rs`) is that camera over a
//! `width` × `height` film: pixel centres, film position <-> NDC, the
//! sample positions of every pixel, the ray through a film position and
//! the clip-space transform. The ray tracer's primary rays, its packet
//! culling and the rasterizer's vertex stage and viewport are all made
//! from a `FilmMap`, so the pixel-centre and row-order conventions live in
//! one place.
//!
//! Conventions (docs/conventions.md, "Spaces and camera" and "Pixels and
//! samples"): right-handed world, +Y up, the camera looks down its own -Z.
//! Pixel (i, j) is column i from the left and row j from the top; its
//! centre is (i + 0.5, j + 0.5). A sample at film position (sx, sy), in
//! pixels, has NDC x = 2·sx/W - 1, y = 1 - 2·sy/H and the eye-space ray
//! direction (x·tan(fov_y/2)·aspect, y·tan(fov_y/2), -1), so a hit's ray
//! parameter t equals its eye-space depth -z_eye.

mod film_map;

use glam::{Mat4, Vec3, Vec4};

pub use film_map::{FilmMap, FilmSample, Lens, Ray, SamplePattern};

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

    /// The pixel mapping of a `width` × `height` film seen through this
    /// camera ([`FilmMap`]).
    pub fn film(&self, width: u32, height: u32) -> FilmMap {
        FilmMap::new(self, width, height)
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
}
