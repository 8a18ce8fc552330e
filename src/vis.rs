//! What a sample sees: the one visibility record, [`SampleHit`].
//!
//! Both backends find, for every sample of every pixel, the surface it
//! sees, and hand it over as this record: the ray tracer from its closest
//! hit, the rasterizer from its visibility buffer after the depth test.
//! The [shading pass](crate::pass) turns batches of records into film
//! samples; nothing else leaves a backend. A feature added to the record
//! and the pass (textures, shaders, AOVs) reaches both backends at once.
//!
//! The record holds exactly what both backends know the same way:
//! - **where**: the pixel, the sample's index and its film position
//!   ([`FilmSample`], from [`crate::camera::FilmMap::sample`]);
//! - **what**: the global triangle id ([`crate::geometry::Geometry::triangles`]),
//!   or [`NO_TRIANGLE`] for a sample that sees the background;
//! - **where on it**: the perspective-correct barycentric weights `b1`, `b2`
//!   of the triangle's corners 1 and 2 (corner 0 has `1 − b1 − b2`) and
//!   the eye depth (−z_eye: the ray parameter of a camera ray, the clip w
//!   of a fragment).
//!
//! What later work derives from it, rather than stores (so both backends
//! give the same values by construction, or each by its documented rule):
//! - **screen-space derivatives** (textures' mip LOD, GLSL `dFdx`/`dFdy`):
//!   the barycentrics of the same triangle's plane at neighbouring film
//!   positions, from the camera's [`FilmMap`](crate::camera::FilmMap) and
//!   the triangle's corners ([`crate::shading::BaryDerivatives`]): for the
//!   ray tracer's texture LOD at (sx + 1, sy) and (sx, sy + 1), for the
//!   rasterizer's at the pixel centres of its GL 2×2 quad
//!   ([`crate::shading::LodRule`], the backend's plan says which); a GLSL
//!   program's 2×2 quad solves the triangle's `gl_Position`s at the
//!   quad's other pixels instead (`glsl/quad.rs`), which is GL's own plane;
//! - **front-facing**: `doubleSided` turns on the side of the flat rule's
//!   face normal toward the viewer (`ng·V ≥ 0`,
//!   [`crate::shading::SurfacePoint::faces_viewer`]); GLSL's
//!   `gl_FrontFacing` is the window-space winding instead, which differs
//!   only under a mirroring model matrix (the sign of
//!   `((p1 − p0) × (p2 − p0))·V` with world-space corners);
//! - **`gl_FragCoord`**: [`crate::camera::FilmMap::frag_coord`] of (`sx`,
//!   `sy`, depth): y counted from the bottom, z the window depth.
//!
//! **Several surfaces per sample (BLEND).** The ray tracer composites the
//! surfaces along a ray front to back (docs/conventions.md "Alpha and
//! sides"). Such a sample is several records with the same
//! [`SampleHit::at`], consecutive in a batch, nearest first, each with its
//! alpha ([`crate::pass::Batch::push_layer`]; the last, the surface behind
//! or the background, with alpha 1); the pass shades each and its film
//! stage composites the run into one film sample, with the nearest
//! record's triangle and depth for the AOVs. Every other sample is
//! exactly one record (a hit or a miss), and the rasterizer's always are
//! (it draws BLEND as MASK at 0.5). **Cut-outs (alpha MASK)** are a
//! visibility matter: a point the material cuts out never becomes a
//! record (the ray continues, the fragment is discarded).

use crate::camera::FilmSample;
use crate::film::NO_TRIANGLE;

/// What one sample sees ([module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleHit {
    /// The pixel, the sample's index and its film position.
    pub at: FilmSample,
    /// Global triangle id, or [`NO_TRIANGLE`] for the background.
    pub tri: u32,
    /// Perspective-correct barycentric weight of corner 1.
    pub b1: f32,
    /// Perspective-correct barycentric weight of corner 2.
    pub b2: f32,
    /// Eye depth −z_eye of the point seen; +∞ for the background.
    pub depth: f32,
}

impl SampleHit {
    /// A placeholder record (pixel (0, 0), background), for filling arrays.
    pub const NONE: SampleHit = SampleHit::miss(FilmSample {
        x: 0,
        y: 0,
        index: 0,
        sx: 0.5,
        sy: 0.5,
    });

    /// The sample `at` sees the background.
    #[inline]
    pub const fn miss(at: FilmSample) -> Self {
        SampleHit {
            at,
            tri: NO_TRIANGLE,
            b1: 0.0,
            b2: 0.0,
            depth: f32::INFINITY,
        }
    }

    /// The sample `at` sees triangle `tri` at weights `b1`, `b2` and eye
    /// depth `depth`.
    #[inline]
    pub const fn on(at: FilmSample, tri: u32, b1: f32, b2: f32, depth: f32) -> Self {
        SampleHit {
            at,
            tri,
            b1,
            b2,
            depth,
        }
    }

    /// True when the sample sees a triangle.
    #[inline]
    pub fn is_hit(&self) -> bool {
        self.tri != NO_TRIANGLE
    }
}
