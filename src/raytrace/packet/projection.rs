//! The camera and film as the packet culling sees them: the camera frame
//! and the affine map from eye-space slopes to film columns and rows (the
//! same mapping [`Camera::rays`] inverts).

use glam::Vec3;

use crate::camera::Camera;

/// What the culling needs to know of the camera and film.
#[derive(Debug, Clone, Copy)]
pub struct Projection {
    pub(super) origin: Vec3,
    pub(super) right: Vec3,
    pub(super) up: Vec3,
    pub(super) forward: Vec3,
    pub(super) abs_right: Vec3,
    pub(super) abs_up: Vec3,
    pub(super) abs_forward: Vec3,
    /// Film column = ex · ax + bx, with ex = x_eye / depth.
    pub(super) ax: f32,
    pub(super) bx: f32,
    /// Film row = by - ey · ay, with ey = y_eye / depth.
    pub(super) ay: f32,
    pub(super) by: f32,
    /// Boxes wholly nearer than this (eye depth) hold no hit.
    pub(super) near_cull: f32,
}

impl Projection {
    /// The projection of `camera`'s rays for a `width` × `height` film
    /// (the same one [`Camera::rays`] makes).
    pub fn new(camera: &Camera, width: u32, height: u32) -> Projection {
        let f = camera.frame();
        let aspect = width as f32 / height as f32;
        let tan_half = (camera.fov_y.to_radians() * 0.5).tan();
        let (sx, sy) = (tan_half * aspect, tan_half);
        Projection {
            origin: camera.position,
            right: f.right,
            up: f.up,
            forward: f.forward,
            abs_right: f.right.abs(),
            abs_up: f.up.abs(),
            abs_forward: f.forward.abs(),
            ax: width as f32 / (2.0 * sx),
            bx: width as f32 * 0.5,
            ay: height as f32 / (2.0 * sy),
            by: height as f32 * 0.5,
            near_cull: camera.near * (1.0 - 1e-3),
        }
    }
}
