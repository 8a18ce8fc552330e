//! The camera, and the one pixel mapping both backends derive from it.
//!
//! [`Camera`] is the scene's camera (position, target, up, field of view,
//! near, far, [`Projection`]) with its `gluLookAt` view matrix and its
//! `gluPerspective` or `glOrtho` projection matrix, and the [`Viewer`]
//! the shading's V points to. [`FilmMap`] (`film_map.rs`) is that camera over a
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
//! parameter t equals its eye-space depth -z_eye. An orthographic camera's
//! rays start on the camera plane at eye + right·x·w/2 + up·y·h/2 (h =
//! ortho_height, w = h·aspect) and all run along the view direction, so t
//! is the eye depth there too.

mod film_map;

use glam::{Mat4, Vec3, Vec4};

pub use film_map::{FilmMap, FilmSample, Lens, Ray, SamplePattern};

/// How the camera projects: through its eye, or along its view direction.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Projection {
    /// Rays from the eye; the vertical field of view is
    /// [`Camera::fov_y`] (`gluPerspective`).
    #[default]
    Perspective,
    /// Parallel rays along the view direction, one per film position,
    /// starting on the camera's plane (scene-format.md: `projection =
    /// "orthographic"`, `ortho_height`): the view volume is `height` world
    /// units high at every depth and `height`·aspect wide (`glOrtho`).
    /// [`Camera::fov_y`] is not used.
    Orthographic {
        /// Full height of the view volume in world units, > 0.
        height: f32,
    },
}

/// Where the shading's V (unit vector from the shaded point toward the
/// viewer) comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Viewer {
    /// A perspective camera's eye: V = normalize(eye − P).
    At(Vec3),
    /// An orthographic camera: V is this one unit vector at every point,
    /// normalize(position − target) (scene-format.md; GL's non-local
    /// viewer).
    Along(Vec3),
}

impl Viewer {
    /// V at world point `p` (zero where `p` is the eye itself).
    #[inline]
    pub fn toward(&self, p: Vec3) -> Vec3 {
        match *self {
            Viewer::At(eye) => (eye - p).normalize_or_zero(),
            Viewer::Along(v) => v,
        }
    }
}

/// A camera as the scene format describes it.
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
    /// Perspective or orthographic.
    pub projection: Projection,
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
            projection: Projection::Perspective,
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

    /// Eye to clip space (OpenGL depth range [-1, 1]): `gluPerspective`,
    /// or for an orthographic camera `glOrtho(−h·aspect/2, h·aspect/2,
    /// −h/2, h/2, near, far)`, h = `ortho_height`.
    pub fn projection_matrix(&self, aspect: f32) -> Mat4 {
        let (n, fa) = (self.near, self.far);
        let r = 1.0 / (n - fa);
        match self.projection {
            Projection::Perspective => {
                let f = 1.0 / (self.fov_y.to_radians() * 0.5).tan();
                Mat4::from_cols(
                    Vec4::new(f / aspect, 0.0, 0.0, 0.0),
                    Vec4::new(0.0, f, 0.0, 0.0),
                    Vec4::new(0.0, 0.0, (fa + n) * r, -1.0),
                    Vec4::new(0.0, 0.0, 2.0 * fa * n * r, 0.0),
                )
            }
            Projection::Orthographic { height } => {
                // glOrtho with right = −left = height·aspect/2 and top =
                // −bottom = height/2: x and y scale by 2/(right − left)
                // and 2/(top − bottom), z by −2/(far − near), w stays 1.
                let (sx, sy) = (2.0 / (height * aspect), 2.0 / height);
                Mat4::from_cols(
                    Vec4::new(sx, 0.0, 0.0, 0.0),
                    Vec4::new(0.0, sy, 0.0, 0.0),
                    Vec4::new(0.0, 0.0, 2.0 * r, 0.0),
                    Vec4::new(0.0, 0.0, (fa + n) * r, 1.0),
                )
            }
        }
    }

    /// Where the shading's V points ([`Viewer`]).
    pub fn viewer(&self) -> Viewer {
        match self.projection {
            Projection::Perspective => Viewer::At(self.position),
            Projection::Orthographic { .. } => {
                Viewer::Along((self.position - self.target).normalize())
            }
        }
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

    #[test]
    fn orthographic_projection_is_gl_ortho() {
        // glOrtho(l, r, b, t, n, f) written out from its definition, and a
        // known point: eye (x, y, z) = (0.75, −0.5, −2.5) with h = 2,
        // aspect 1.5 (r = 1.5, t = 1), near 1, far 4 lands at NDC
        // (0.75/1.5, −0.5/1, (2·2.5 − 5)/3) = (0.5, −0.5, 0), w = 1.
        let cam = Camera {
            near: 1.0,
            far: 4.0,
            projection: Projection::Orthographic { height: 2.0 },
            ..Camera::default()
        };
        let ours = cam.projection_matrix(1.5);
        let (l, r, b, t, n, f) = (-1.5f32, 1.5f32, -1.0f32, 1.0f32, 1.0f32, 4.0f32);
        let gl = Mat4::from_cols(
            Vec4::new(2.0 / (r - l), 0.0, 0.0, 0.0),
            Vec4::new(0.0, 2.0 / (t - b), 0.0, 0.0),
            Vec4::new(0.0, 0.0, -2.0 / (f - n), 0.0),
            Vec4::new(
                -(r + l) / (r - l),
                -(t + b) / (t - b),
                -(f + n) / (f - n),
                1.0,
            ),
        );
        assert!(ours.abs_diff_eq(gl, 1e-6), "{ours:?} vs {gl:?}");
        let glams = glam::camera::rh::proj::opengl::orthographic(l, r, b, t, n, f);
        assert!(ours.abs_diff_eq(glams, 1e-6), "{ours:?} vs {glams:?}");
        let c = ours * Vec4::new(0.75, -0.5, -2.5, 1.0);
        assert!(
            (c - Vec4::new(0.5, -0.5, 0.0, 1.0)).abs().max_element() < 1e-6,
            "{c}"
        );
        // Near and far map to NDC z −1 and 1.
        assert!(((ours * Vec4::new(0.0, 0.0, -1.0, 1.0)).z + 1.0).abs() < 1e-6);
        assert!(((ours * Vec4::new(0.0, 0.0, -4.0, 1.0)).z - 1.0).abs() < 1e-6);
    }

    #[test]
    fn the_viewer_is_the_eye_or_the_view_axis() {
        let p = Vec3::new(1.0, 0.0, 0.0);
        let persp = Camera::default();
        assert_eq!(persp.viewer(), Viewer::At(persp.position));
        let v = persp.viewer().toward(p);
        assert!((v - Vec3::new(-1.0, 0.0, 4.0).normalize()).length() < 1e-6);
        let ortho = Camera {
            position: Vec3::new(0.0, 3.0, 4.0),
            projection: Projection::Orthographic { height: 2.0 },
            ..Camera::default()
        };
        // normalize(position − target) = (0, 0.6, 0.8) everywhere.
        for q in [p, Vec3::new(-5.0, 2.0, 9.0)] {
            let v = ortho.viewer().toward(q);
            assert!((v - Vec3::new(0.0, 0.6, 0.8)).length() < 1e-6, "{v}");
        }
    }
}
