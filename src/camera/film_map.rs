//! The camera over a `width` × `height` film: the one pixel mapping.
//!
//! Everything that turns a pixel into a ray, or a world point into a
//! pixel, is derived here: the ray tracer's primary rays ([`FilmMap::ray`])
//! and its packet culling (which reads [`FilmMap::lens`]), the
//! rasterizer's clip transform ([`FilmMap::clip_from_world`]) and viewport
//! ([`FilmMap::window_from_clip`]), and the sample positions of every
//! pixel ([`FilmMap::sample`]) that both backends take.
//!
//! Film positions (sx, sy) are in pixels: x right, y down from the top
//! edge, pixel (i, j) covering [i, i+1) × [j, j+1) with its centre at
//! (i + 0.5, j + 0.5). NDC x = 2·sx/W − 1, y = 1 − 2·sy/H
//! (docs/conventions.md, "Pixels and samples").

use glam::{DVec3, DVec4, Mat4, Vec3};

use super::{Camera, Frame};
use crate::sampling;

/// Dimension of the hash stream for the in-pixel jitter.
const DIM_PIXEL: u64 = 0;

/// How NDC positions become rays: the camera's projection.
///
/// One variant today. An orthographic camera (scene-format.md, "Added
/// keys": `projection = "orthographic"`, `ortho_height`) is one more:
/// `Orthographic { half_width, half_height }`, whose rays all run along
/// `forward` (eye-space direction (0, 0, −1), so `t` stays the eye depth)
/// from origins on the camera plane, `eye + right·x·half_width +
/// up·y·half_height`. Adding it means one arm in each `match` on the lens:
/// [`FilmMap::ray`], [`FilmMap::direction`], [`FilmMap::shared_origin`]
/// (`None`: the rays share no origin), [`FilmMap::clip_from_world`]
/// (`glOrtho`'s matrix) and [`FilmMap::frag_coord`] (depth linear in z),
/// plus the packet culling's
/// (`raytrace::packet::CullProjection::new`, which may return `None` until
/// it learns parallel rays: the ray tracer then traces one ray at a time),
/// and the shading's view vector V (−forward instead of toward the eye).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lens {
    /// Rays from the eye. The eye-space direction through NDC (x, y) is
    /// (x·scale_x, y·scale_y, −1): `scale_y` = tan(fov_y/2) and `scale_x`
    /// = `scale_y`·aspect.
    Perspective {
        /// tan(fov_y/2)·width/height.
        scale_x: f32,
        /// tan(fov_y/2).
        scale_y: f32,
    },
}

/// A ray from the camera. `dir` is not unit length: its eye-space z is
/// −1, so the ray parameter `t` of a point is its eye depth −z_eye.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// World-space origin.
    pub origin: Vec3,
    /// World-space direction (eye-space z = −1).
    pub dir: Vec3,
}

impl Ray {
    /// The point at parameter (eye depth) `t`.
    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }
}

/// Where a pixel's samples lie: `spp` per pixel, jittered by `seed`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SamplePattern {
    /// Samples per pixel (1 = the pixel centre).
    pub spp: u32,
    /// The render's seed.
    pub seed: u64,
    strata: (u32, u32),
}

impl SamplePattern {
    /// `spp` samples per pixel (at least 1) jittered by `seed`.
    pub fn new(spp: u32, seed: u64) -> Self {
        let spp = spp.max(1);
        SamplePattern {
            spp,
            seed,
            strata: sampling::strata(spp),
        }
    }
}

/// One sample of one pixel: which it is and where it lies on the film.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilmSample {
    /// Column of the pixel (whole image).
    pub x: u32,
    /// Row of the pixel (whole image, from the top).
    pub y: u32,
    /// Which of the pixel's samples (0 ..spp).
    pub index: u32,
    /// Film x of the sample, in pixels (inside [x, x + 1)).
    pub sx: f32,
    /// Film y of the sample, in pixels (inside [y, y + 1)).
    pub sy: f32,
}

/// A camera over a `width` × `height` film: the pixel mapping of both
/// backends ([`crate::camera`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilmMap {
    camera: Camera,
    width: u32,
    height: u32,
    inv_w: f32,
    inv_h: f32,
    frame: Frame,
    lens: Lens,
}

impl FilmMap {
    /// `camera` over a `width` × `height` film (both at least 1).
    pub fn new(camera: &Camera, width: u32, height: u32) -> FilmMap {
        let aspect = width as f32 / height as f32;
        let tan_half = (camera.fov_y.to_radians() * 0.5).tan();
        FilmMap {
            camera: *camera,
            width,
            height,
            inv_w: 1.0 / width as f32,
            inv_h: 1.0 / height as f32,
            frame: camera.frame(),
            lens: Lens::Perspective {
                scale_x: tan_half * aspect,
                scale_y: tan_half,
            },
        }
    }

    /// The camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// Film width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Film height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The camera's frame in world space.
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// The projection.
    pub fn lens(&self) -> Lens {
        self.lens
    }

    /// The nearest eye depth that is seen.
    pub fn near(&self) -> f32 {
        self.camera.near
    }

    /// The farthest eye depth that is seen.
    pub fn far(&self) -> f32 {
        self.camera.far
    }

    /// The number of pixel (x, y), row-major over the whole film (the key
    /// of its random numbers).
    #[inline]
    pub fn pixel_number(&self, x: u32, y: u32) -> u64 {
        y as u64 * self.width as u64 + x as u64
    }

    /// The centre of pixel (x, y): (x + 0.5, y + 0.5).
    #[inline]
    pub fn pixel_centre(x: u32, y: u32) -> (f32, f32) {
        (x as f32 + 0.5, y as f32 + 0.5)
    }

    /// Sample `index` of pixel (x, y) under `pattern`: at 1 spp the pixel
    /// centre, otherwise the `index`-th of `spp` stratified points jittered
    /// by a hash of (seed, pixel number, index), inside the pixel.
    #[inline]
    pub fn sample(&self, x: u32, y: u32, index: u32, pattern: SamplePattern) -> FilmSample {
        let (sx, sy) = if pattern.spp == 1 {
            Self::pixel_centre(x, y)
        } else {
            let (u, v) = sampling::stratified(
                pattern.strata,
                index,
                pattern.seed,
                self.pixel_number(x, y),
                DIM_PIXEL,
            );
            (x as f32 + u, y as f32 + v)
        };
        FilmSample {
            x,
            y,
            index,
            sx,
            sy,
        }
    }

    /// NDC (x right, y up, in [−1, 1] over the film) of film position
    /// (sx, sy), in f32 as the rays take it.
    #[inline]
    pub fn ndc(&self, sx: f32, sy: f32) -> (f32, f32) {
        (2.0 * sx * self.inv_w - 1.0, 1.0 - 2.0 * sy * self.inv_h)
    }

    /// Film position of NDC (x, y), in f64 as the rasterizer takes it:
    /// the inverse of [`FilmMap::ndc`].
    #[inline]
    pub fn film_from_ndc(&self, x: f64, y: f64) -> (f64, f64) {
        (
            (x + 1.0) * 0.5 * self.width as f64,
            (1.0 - y) * 0.5 * self.height as f64,
        )
    }

    /// The viewport transform of a clip-space point with w > 0: window
    /// (film x, film y, depth z in [0, 1] as `glDepthRange(0, 1)`) and 1/w.
    #[inline]
    pub fn window_from_clip(&self, p: DVec4) -> (DVec3, f64) {
        let inv = 1.0 / p.w;
        let (x, y) = self.film_from_ndc(p.x * inv, p.y * inv);
        (DVec3::new(x, y, p.z * inv * 0.5 + 0.5), inv)
    }

    /// World to clip space: the projection (OpenGL depth range [−1, 1])
    /// times the view matrix. Its clip w is the eye depth.
    pub fn clip_from_world(&self) -> Mat4 {
        match self.lens {
            Lens::Perspective { .. } => {
                let aspect = self.width as f32 / self.height as f32;
                self.camera.projection_matrix(aspect) * self.camera.view_matrix()
            }
        }
    }

    /// GLSL's `gl_FragCoord` of a point seen at film position (sx, sy) at
    /// eye depth `depth`: window x, window y counted up from the bottom
    /// edge (`height − sy`), the window depth in [0, 1] and 1/w (w being
    /// the eye depth), as the viewport and the clip transform give them.
    pub fn frag_coord(&self, sx: f32, sy: f32, depth: f32) -> [f32; 4] {
        let z_ndc = match self.lens {
            Lens::Perspective { .. } => {
                // Clip z = a·z_eye + b and clip w = −z_eye = depth
                // (gluPerspective), so NDC z = (b − a·depth) / depth.
                let (n, f) = (self.camera.near as f64, self.camera.far as f64);
                let (a, b) = ((f + n) / (n - f), 2.0 * f * n / (n - f));
                let d = depth as f64;
                (b - a * d) / d
            }
        };
        [
            sx,
            self.height as f32 - sy,
            (z_ndc * 0.5 + 0.5) as f32,
            1.0 / depth,
        ]
    }

    /// The world-space direction of the ray through film position
    /// (sx, sy) ([`Ray::dir`]).
    #[inline]
    pub fn direction(&self, sx: f32, sy: f32) -> Vec3 {
        let (x, y) = self.ndc(sx, sy);
        match self.lens {
            Lens::Perspective { scale_x, scale_y } => {
                let ex = x * scale_x;
                let ey = y * scale_y;
                self.frame.right * ex + self.frame.up * ey + self.frame.forward
            }
        }
    }

    /// The ray through film position (sx, sy).
    #[inline]
    pub fn ray(&self, sx: f32, sy: f32) -> Ray {
        match self.lens {
            Lens::Perspective { .. } => Ray {
                origin: self.camera.position,
                dir: self.direction(sx, sy),
            },
        }
    }

    /// The origin every camera ray shares, when they share one (what the
    /// packet culling needs).
    #[inline]
    pub fn shared_origin(&self) -> Option<Vec3> {
        match self.lens {
            Lens::Perspective { .. } => Some(self.camera.position),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_ray_looks_at_target_and_t_is_eye_depth() {
        let cam = Camera::default();
        let film = cam.film(64, 32);
        let d = film.direction(32.0, 16.0);
        assert!((d - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-6);
        // A point 2 units in front of the eye along any ray has eye depth 2.
        let p = film.ray(3.5, 27.5).at(2.0);
        let eye = cam.view_matrix().transform_point3(p);
        assert!((eye.z + 2.0).abs() < 1e-5, "{eye:?}");
    }

    #[test]
    fn ray_through_a_film_position_projects_back_to_it() {
        // The ray side (ndc, direction) and the raster side (clip
        // transform, viewport) of one FilmMap invert each other.
        let cam = Camera {
            position: Vec3::new(0.3, 1.0, 5.0),
            target: Vec3::new(0.0, 0.5, 0.0),
            fov_y: 60.0,
            ..Camera::default()
        };
        let (w, h) = (40u32, 30u32);
        let film = cam.film(w, h);
        let clip = film.clip_from_world();
        for (sx, sy) in [(0.5, 0.5), (39.5, 29.5), (12.5, 7.5), (3.1, 28.9)] {
            let p = film.ray(sx, sy).at(3.0);
            let (win, inv_w) = film.window_from_clip((clip * p.extend(1.0)).as_dvec4());
            assert!(
                (win.x - sx as f64).abs() < 1e-3 && (win.y - sy as f64).abs() < 1e-3,
                "{win:?} vs {sx},{sy}"
            );
            assert!((1.0 / inv_w - 3.0).abs() < 1e-4, "clip w is the eye depth");
            assert!(win.z > 0.0 && win.z < 1.0);
        }
    }

    #[test]
    fn frag_coord_is_the_viewport_of_the_clip_transform() {
        let cam = Camera {
            position: Vec3::new(0.5, 1.5, 4.0),
            near: 0.5,
            far: 20.0,
            ..Camera::default()
        };
        let film = cam.film(64, 48);
        let clip = film.clip_from_world();
        for (sx, sy, depth) in [(10.5, 7.5, 0.6), (32.0, 24.0, 3.0), (63.9, 0.1, 19.0)] {
            let p = film.ray(sx, sy).at(depth);
            let (win, inv_w) = film.window_from_clip((clip * p.extend(1.0)).as_dvec4());
            let fc = film.frag_coord(sx, sy, depth);
            assert!((fc[0] as f64 - win.x).abs() < 1e-3, "{fc:?} {win:?}");
            assert!(
                (fc[1] as f64 - (48.0 - win.y)).abs() < 1e-3,
                "{fc:?} {win:?}"
            );
            assert!((fc[2] as f64 - win.z).abs() < 1e-5, "{fc:?} {win:?}");
            assert!((fc[3] as f64 - inv_w).abs() < 1e-5, "{fc:?} {inv_w}");
        }
        // Near and far map to window depths 0 and 1.
        assert!(film.frag_coord(1.0, 1.0, 0.5)[2].abs() < 1e-6);
        assert!((film.frag_coord(1.0, 1.0, 20.0)[2] - 1.0).abs() < 1e-6);
    }

    #[test]
    fn ndc_and_film_positions_are_inverse() {
        let film = Camera::default().film(200, 100);
        assert_eq!(film.ndc(0.0, 0.0), (-1.0, 1.0));
        assert_eq!(film.ndc(200.0, 100.0), (1.0, -1.0));
        assert_eq!(film.ndc(100.0, 50.0), (0.0, 0.0));
        assert_eq!(film.film_from_ndc(-1.0, 1.0), (0.0, 0.0));
        assert_eq!(film.film_from_ndc(0.5, -0.5), (150.0, 75.0));
    }

    #[test]
    fn samples_sit_at_centres_or_inside_their_pixel() {
        let film = Camera::default().film(7, 5);
        let one = SamplePattern::new(1, 3);
        let s = film.sample(2, 4, 0, one);
        assert_eq!((s.sx, s.sy), (2.5, 4.5));
        let four = SamplePattern::new(4, 3);
        let mut cells = Vec::new();
        for k in 0..4 {
            let s = film.sample(6, 1, k, four);
            assert!(
                (6.0..7.0).contains(&s.sx) && (1.0..2.0).contains(&s.sy),
                "{s:?}"
            );
            // One sample per stratum of the 2×2 grid.
            cells.push(((s.sx - 6.0) * 2.0) as u32 + 2 * ((s.sy - 1.0) * 2.0) as u32);
            assert_eq!((s.x, s.y, s.index), (6, 1, k));
        }
        cells.sort();
        assert_eq!(cells, [0, 1, 2, 3]);
        // Another seed moves the jitter; the same seed repeats it.
        assert_ne!(
            film.sample(6, 1, 0, SamplePattern::new(4, 4)),
            film.sample(6, 1, 0, four)
        );
        assert_eq!(film.sample(6, 1, 0, four), film.sample(6, 1, 0, four));
        assert_eq!(film.shared_origin(), Some(Camera::default().position));
    }
}
