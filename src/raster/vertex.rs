//! The vertex stage, the viewport mapping and interpolation: clip-space
//! positions, window coordinates and their snapping to fixed point, and
//! the perspective-correct barycentrics of a sample ([`hit_at`], which
//! makes the sample's [`SampleHit`]).
//!
//! Coordinates: window x and y are the camera's film positions
//! ([`FilmMap`]): x right and y DOWN from the top of the image, in pixels,
//! so pixel (i, j) covers [i, i+1) × [j, j+1) and is sampled at its centre
//! (i + 0.5, j + 0.5). Window z is NDC z mapped to [0, 1]
//! (`glDepthRange(0, 1)`). The clip transform and the viewport mapping are
//! the `FilmMap`'s ([`FilmMap::clip_from_world`],
//! [`FilmMap::window_from_clip`]).
//!
//! Interpolation weights use the unsnapped window coordinates (snapping
//! would move the weights by up to 1/512 pixel, more than the 1e-4 the
//! ray tracer must be matched to).

use glam::{DVec3, DVec4, Mat4, Vec3, Vec4};
use rayon::prelude::*;

use super::clip;
use crate::camera::{FilmMap, FilmSample, Lens};
use crate::geometry::Geometry;
use crate::vis::SampleHit;

/// Sub-pixel bits of the snapped vertex positions.
pub const SUBPIXEL: u32 = 8;
/// One pixel in fixed point.
pub const ONE: i64 = 1 << SUBPIXEL;
/// Half a pixel in fixed point: pixel centres sit at `i·ONE + HALF`.
pub const HALF: i64 = ONE / 2;

/// One vertex after the vertex stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vertex {
    /// Window x, y, z and 1/w ([`corner`]); meaningful only when
    /// `outcode` is 0 (a triangle with any other corner is clipped, which
    /// starts again from the clip-space position).
    pub win: DVec4,
    /// Window x and y snapped to fixed point.
    pub fixed: [i32; 2],
    /// Which clip planes the vertex lies outside of ([`clip::outcode`]).
    pub outcode: u8,
}

/// The output of the vertex stage.
#[derive(Debug, Clone, Default)]
pub struct Vertices {
    /// P·V, world to clip space.
    pub view_projection: Mat4,
    /// Every vertex of the geometry, transformed.
    pub vertices: Vec<Vertex>,
    /// A scene program's `gl_Position` per vertex, when it has one.
    pub program_clip: Option<Vec<Vec4>>,
}

impl Vertices {
    /// Runs the vertex stage: geometry is already in world space, so the
    /// model matrix is folded in and clip = P·V·p (`film`'s
    /// [`FilmMap::clip_from_world`]); then the viewport mapping and
    /// snapping of every vertex inside the view volume, done once per
    /// vertex rather than once per triangle corner.
    pub fn transform(geometry: &Geometry, film: &FilmMap) -> Self {
        let view_projection: Mat4 = film.clip_from_world();
        let vertices = geometry
            .positions
            .par_iter()
            .map(|p| vertex(film, view_projection * p.extend(1.0)))
            .collect();
        Vertices {
            view_projection,
            vertices,
            program_clip: None,
        }
    }

    /// The vertex stage of a scene's own program: its `gl_Position` per
    /// vertex (`clip`, one per geometry vertex) instead of P·V·p, then the
    /// same viewport mapping and snapping.
    pub fn from_program(clip: Vec<Vec4>, film: &FilmMap) -> Self {
        let vertices = clip.par_iter().map(|&c| vertex(film, c)).collect();
        Vertices {
            view_projection: film.clip_from_world(),
            vertices,
            program_clip: Some(clip),
        }
    }

    /// The clip-space position of geometry vertex `v` (at world position
    /// `p`): the program's `gl_Position`, or P·V·p.
    #[inline]
    pub fn clip_of(&self, v: usize, p: Vec3) -> Vec4 {
        match &self.program_clip {
            Some(c) => c[v],
            None => self.clip(p),
        }
    }

    /// The clip-space position of world point `p` (the same arithmetic as
    /// the vertex stage).
    #[inline]
    pub fn clip(&self, p: Vec3) -> Vec4 {
        self.view_projection * p.extend(1.0)
    }

    /// Heap bytes.
    pub fn heap_bytes(&self) -> usize {
        self.vertices.capacity() * std::mem::size_of::<Vertex>()
            + self.program_clip.as_ref().map_or(0, |c| c.capacity() * 16)
    }
}

/// One vertex at clip-space position `c`: its outcode and, inside the
/// view volume, its window position, snapped.
#[inline]
fn vertex(film: &FilmMap, c: Vec4) -> Vertex {
    let outcode = clip::outcode(c);
    if outcode != 0 {
        return Vertex {
            win: DVec4::ZERO,
            fixed: [0, 0],
            outcode,
        };
    }
    let k = corner(film, c.as_dvec4(), DVec3::ZERO);
    Vertex {
        win: k.win.extend(k.inv_w),
        fixed: [snap(k.win.x), snap(k.win.y)],
        outcode,
    }
}

/// The corner at clip-space point `p` (w > 0) with barycentrics `bary`:
/// its window position by `film`'s viewport ([`FilmMap::window_from_clip`]).
#[inline]
pub fn corner(film: &FilmMap, p: DVec4, bary: DVec3) -> Corner {
    let (win, inv_w) = film.window_from_clip(p);
    Corner { win, inv_w, bary }
}

/// A corner of a (clipped) triangle as interpolation needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corner {
    /// Unsnapped window position.
    pub win: DVec3,
    /// 1 / clip w (w is the eye depth).
    pub inv_w: f64,
    /// Barycentric coordinates with respect to the original triangle.
    pub bary: DVec3,
}

/// The corners of an unclipped triangle `t` (every corner inside the view
/// volume).
#[inline]
pub fn triangle_corners(t: usize, geometry: &Geometry, verts: &Vertices) -> [Corner; 3] {
    let idx = geometry.triangles[t];
    let bary = [DVec3::X, DVec3::Y, DVec3::Z];
    std::array::from_fn(|k| {
        let w = verts.vertices[idx[k] as usize].win;
        Corner {
            win: w.truncate(),
            inv_w: w.w,
            bary: bary[k],
        }
    })
}

/// The fixed-point position of the centre of pixel (i, j).
#[inline(always)]
pub fn centre(i: u32, j: u32) -> (i64, i64) {
    (i as i64 * ONE + HALF, j as i64 * ONE + HALF)
}

/// The fixed-point position of a sample at window position (sx, sy) >= 0,
/// rounded down to the 1/256 pixel grid: a sample of pixel (i, j) stays in
/// [i·ONE, (i + 1)·ONE) (rounding to nearest could move a sample at the
/// far edge of the image onto the border, where clipping cuts), and the
/// pixel centre (i + 0.5, j + 0.5) becomes exactly [`centre`]`(i, j)`.
#[inline]
pub fn fixed(sx: f32, sy: f32) -> (i64, i64) {
    // Truncation is the floor for the non-negative positions of pixels.
    (
        (sx as f64 * ONE as f64) as i64,
        (sy as f64 * ONE as f64) as i64,
    )
}

/// Window coordinate to fixed point, rounded to the nearest 1/256 pixel
/// (ties to even). Adding and subtracting 1.5·2^52 rounds an f64 of
/// magnitude below 2^51 to an integer in the default rounding mode, with
/// no call into libm.
#[inline]
pub fn snap(v: f64) -> i32 {
    const ROUND: f64 = 6_755_399_441_055_744.0;
    // Clipped coordinates lie in [0, 16384] (plus rounding): far inside i32.
    let r = (v * ONE as f64).clamp(-1073741824.0, 1073741824.0);
    ((r + ROUND) - ROUND) as i32
}

/// What the sample `at` sees of the (clipped) triangle `tri` with corners
/// `c` through `film`: its record, with the perspective-correct
/// barycentrics of the original triangle's corners 1 and 2 and the eye
/// depth.
///
/// The screen-space weights λ of the (clipped) corners come from the
/// unsnapped window positions at the sample's film position (not
/// snapped), are divided by each corner's w and renormalized, then mapped
/// through the corners' barycentrics of the original triangle. The eye
/// depth is the interpolated clip w under perspective, and from the
/// screen-linear window depth under an orthographic lens (whose w is 1:
/// [`FilmMap::eye_depth`]).
#[inline]
pub fn hit_at(film: &FilmMap, c: &[Corner; 3], tri: u32, at: FilmSample) -> SampleHit {
    let (sx, sy) = (at.sx as f64, at.sy as f64);
    let w =
        |a: &Corner, b: &Corner| (a.win.x - sx) * (b.win.y - sy) - (a.win.y - sy) * (b.win.x - sx);
    // Twice the signed areas of the sub-triangles opposite each corner.
    let l = [w(&c[1], &c[2]), w(&c[2], &c[0]), w(&c[0], &c[1])];
    // λ_k = l_k / Σl; the common factor cancels in the perspective
    // renormalization, so only its sign matters: q_k = λ_k / w_k.
    let q = [l[0] * c[0].inv_w, l[1] * c[1].inv_w, l[2] * c[2].inv_w];
    let s = q[0] + q[1] + q[2];
    let area = l[0] + l[1] + l[2];
    let bary = (c[0].bary * q[0] + c[1].bary * q[1] + c[2].bary * q[2]) / s;
    // Σλ/w = s / area is 1/w at the pixel.
    let depth = match film.lens() {
        Lens::Perspective { .. } => area / s,
        Lens::Orthographic { .. } => {
            let z = (l[0] * c[0].win.z + l[1] * c[1].win.z + l[2] * c[2].win.z) / area;
            film.eye_depth(z, area / s)
        }
    };
    SampleHit::on(at, tri, bary.y as f32, bary.z as f32, depth as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snapping_rounds_to_the_nearest_subpixel() {
        assert_eq!(snap(1.0), 256);
        assert_eq!(snap(1.0 + 0.4 / 256.0), 256);
        assert_eq!(snap(1.0 + 0.6 / 256.0), 257);
        assert_eq!(snap(-1.0 - 0.6 / 256.0), -257);
        assert_eq!(snap(0.5 / 256.0), 0);
        assert_eq!(snap(1.5 / 256.0), 2);
        assert_eq!(snap(1e30), 1 << 30);
    }

    #[test]
    fn weights_are_perspective_correct() {
        // A corner twice as far (w = 2) pulls the screen midpoint's
        // weights toward the near corner: along an edge from w=1 to w=2,
        // the screen midpoint is at parameter 1/3 in space.
        let c = [
            Corner {
                win: DVec3::new(0.0, 0.5, 0.0),
                inv_w: 1.0,
                bary: DVec3::X,
            },
            Corner {
                win: DVec3::new(8.0, 0.5, 0.0),
                inv_w: 0.5,
                bary: DVec3::Y,
            },
            Corner {
                win: DVec3::new(0.0, 100.5, 0.0),
                inv_w: 1.0,
                bary: DVec3::Z,
            },
        ];
        // Pixel (3, 0) has its centre at x = 3.5, y = 0.5 on edge 0-1;
        // screen parameter s = 3.5/8, space parameter t = s·w0/(s·w0 + (1-s)·w1)... with
        // 1/w interpolating linearly: t = (s/2) / ((1-s) + s/2).
        let s = 3.5 / 8.0;
        let t = (s / 2.0) / ((1.0 - s) + s / 2.0);
        let at = FilmSample {
            x: 3,
            y: 0,
            index: 0,
            sx: 3.5,
            sy: 0.5,
        };
        let film = crate::camera::Camera::default().film(16, 16);
        let w = hit_at(&film, &c, 7, at);
        assert_eq!((w.tri, w.at), (7, at));
        assert!((w.b1 as f64 - t).abs() < 1e-7, "{} vs {t}", w.b1);
        assert!(w.b2.abs() < 1e-7);
        let depth = 1.0 / ((1.0 - s) * 1.0 + s * 0.5);
        assert!((w.depth as f64 - depth).abs() < 1e-6);
    }
}
