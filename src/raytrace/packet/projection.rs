//! The camera and film as the packet culling sees them: the camera frame
//! and the affine map from eye-space slopes to film columns and rows,
//! derived from the [`FilmMap`] whose rays the packets trace.

use glam::Vec3;

use crate::camera::{FilmMap, Lens};

/// What the culling needs to know of the camera and film.
#[derive(Debug, Clone, Copy)]
pub struct CullProjection {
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

impl CullProjection {
    /// The culling projection of `film`'s camera rays, or `None` when the
    /// packet culling cannot serve its lens (rays that share no origin;
    /// none today, see [`Lens`]): the caller then traces one ray at a time.
    pub fn new(film: &FilmMap) -> Option<CullProjection> {
        let origin = film.shared_origin()?;
        let f = film.frame();
        let (width, height) = (film.width() as f32, film.height() as f32);
        match film.lens() {
            Lens::Perspective { scale_x, scale_y } => Some(CullProjection {
                origin,
                right: f.right,
                up: f.up,
                forward: f.forward,
                abs_right: f.right.abs(),
                abs_up: f.up.abs(),
                abs_forward: f.forward.abs(),
                ax: width / (2.0 * scale_x),
                bx: width * 0.5,
                ay: height / (2.0 * scale_y),
                by: height * 0.5,
                near_cull: film.near() * (1.0 - 1e-3),
            }),
        }
    }
}
