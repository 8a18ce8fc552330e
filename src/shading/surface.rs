//! The surface a record sees, rebuilt from the geometry: what the shading
//! pass's surface stage computes per record, and the derivative hook.
//!
//! [`Shader::surface`] turns a [`SampleHit`] into a [`Surface`]: the world
//! position, the shading and geometric normals, the direction to the eye
//! and the material's Phong terms at that point. It computes only what the
//! shading model and the outputs read ([`Needs`]): flat and Gouraud shading
//! read their cached colours and need no surface unless shadows or AOVs
//! ask for one. Texturing belongs here (per-texel terms, normal maps), and
//! [`BaryDerivatives`] gives it the screen-space derivatives a mip LOD needs.

use glam::{Vec2, Vec3};

use super::lights::SurfacePoint;
use super::{Shader, surface_point};
use crate::camera::{FilmMap, FilmSample};
use crate::settings::ShadingModel;
use crate::texture::PhongTerms;
use crate::vis::SampleHit;

/// What one record's surface stage produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Position, normals and view direction.
    pub point: SurfacePoint,
    /// The material's terms at the point (today the triangle material's;
    /// emission 0 and alpha 1 until materials carry them).
    pub terms: PhongTerms,
    /// Flat and Gouraud with textures: the texel (linear rgb) that
    /// multiplies the modulated sums per pixel (GL_MODULATE: the base
    /// colour or kd_texture), one where the material has none. Written by
    /// [`Texturing::apply`](super::Texturing::apply); read only where the
    /// shader keeps modulated caches.
    pub modulation: Vec3,
}

impl Surface {
    /// An all-zero surface, for filling arrays.
    pub const ZERO: Surface = Surface {
        point: SurfacePoint {
            p: Vec3::ZERO,
            n: Vec3::ZERO,
            ng: Vec3::ZERO,
            v: Vec3::ZERO,
        },
        terms: PhongTerms {
            ka: Vec3::ZERO,
            kd: Vec3::ZERO,
            ks: Vec3::ZERO,
            shininess: 1.0,
            emission: Vec3::ZERO,
            alpha: 1.0,
        },
        modulation: Vec3::ONE,
    };
}

/// Which parts of a [`Surface`] the rest of the pass reads; the others are
/// left as they were.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Needs {
    /// Position `p` and geometric normal `ng` (Phong, or shadow rays).
    pub point: bool,
    /// Shading normal `n` (Phong, or the normal AOV).
    pub normal: bool,
    /// View direction `v` (Phong).
    pub view: bool,
    /// The material terms (Phong, or the albedo AOV).
    pub terms: bool,
}

impl Needs {
    /// What `model` with or without `shadows` and `aovs` reads.
    pub fn of(model: ShadingModel, shadows: bool, aovs: bool) -> Needs {
        let phong = model == ShadingModel::Phong;
        Needs {
            point: phong || shadows,
            normal: phong || aovs,
            view: phong,
            terms: phong || aovs,
        }
    }
}

impl Shader<'_> {
    /// The surface record `hit` sees (a hit, not a miss), as far as
    /// `needs` asks, written over `out`. The shading normal is the face
    /// normal for flat shading, else the blended vertex normals
    /// renormalized (docs/conventions.md, "Shading models").
    #[inline]
    pub fn surface(&self, hit: &SampleHit, needs: Needs, out: &mut Surface) {
        let g = self.geometry;
        let t = hit.tri as usize;
        let s = &mut out.point;
        if needs.point {
            s.p = g.blend(&g.positions, t, hit.b1, hit.b2);
            s.ng = g.face_normals[t];
        }
        if needs.normal {
            s.n = match self.model {
                ShadingModel::Flat => g.face_normals[t],
                _ => g.blend(&g.normals, t, hit.b1, hit.b2).normalize_or_zero(),
            };
        }
        if needs.view {
            *s = surface_point(s.p, s.n, s.ng, self.lighting.viewer);
        }
        if needs.terms {
            out.terms = self.terms[g.materials[t] as usize];
        }
        if let Some(tx) = &self.texturing {
            let phong = self.model == ShadingModel::Phong;
            tx.apply(g, hit, phong, self.lighting.viewer, out);
            // Flat and Gouraud: a `doubleSided` triangle turned away was
            // lit with its normals negated (`caches.rs`); its shadow rays
            // and normal AOV take them negated too, as Phong's do.
            if !phong && tx.turned_away(g, t, self.lighting.viewer) {
                let s = &mut out.point;
                if needs.point {
                    s.ng = -s.ng;
                }
                if needs.normal {
                    s.n = -s.n;
                }
            }
        }
    }
}

/// How a record's barycentrics change per pixel on the film: the hook for
/// texture LOD (`duv` = the UV blend of these) and GLSL `dFdx`/`dFdy` of
/// smooth varyings.
///
/// Two rules, both on the plane of the record's triangle (the barycentrics
/// where camera rays through film positions cross it, from the
/// [`FilmMap`], inside the triangle or not, as GL's helper lanes extend
/// their primitive): [`BaryDerivatives::at`], forward differences at the
/// sample's own position (the ray tracer's ray differentials), and
/// [`BaryDerivatives::of_quad`], GL's coarse differences over the record's
/// 2×2 window quad at pixel centres (the rasterizer's texture LOD, see
/// [`LodRule`]). For barycentrics linear on the film (an orthographic
/// camera) the two agree; under perspective they differ by the second
/// derivative over the distance between the points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaryDerivatives {
    /// (∂b1/∂x, ∂b2/∂x) per pixel.
    pub dx: Vec2,
    /// (∂b1/∂y, ∂b2/∂y) per pixel (film y runs down).
    pub dy: Vec2,
}

impl BaryDerivatives {
    /// The derivatives at film position (sx, sy) of the triangle with
    /// world-space `corners` seen through `film`, or `None` where a ray
    /// runs parallel to its plane.
    pub fn at(film: &FilmMap, corners: [Vec3; 3], sx: f32, sy: f32) -> Option<Self> {
        let here = plane_barycentrics(film, corners, sx, sy)?;
        let right = plane_barycentrics(film, corners, sx + 1.0, sy)?;
        let down = plane_barycentrics(film, corners, sx, sy + 1.0)?;
        Some(BaryDerivatives {
            dx: right - here,
            dy: down - here,
        })
    }

    /// GL's per-quad derivatives for the pixel (`x`, `y`) (film row `y`
    /// from the top) of a film of `film.height()` rows, as Mesa's llvmpipe
    /// takes them for an implicit-LOD texture lookup (measured with
    /// `tools/gl-oracle/lod_probe.py`): one pair per 2×2 window quad,
    /// columns `x & !1`, `+1` and window rows `yw & !1`, `+1` with
    /// `yw = height − 1 − y` counted up from the bottom edge; coarse, from
    /// the quad's bottom-left pixel to its right-hand and upper
    /// neighbours, all four at their pixel centres whatever the sample's
    /// own position (GL evaluates an MSAA fragment's derivatives at the
    /// centres). `dy` is per pixel down the film, as in
    /// [`BaryDerivatives::at`]: the bottom-left minus the pixel above it.
    /// `None` where a ray runs parallel to the triangle's plane.
    pub fn of_quad(film: &FilmMap, corners: [Vec3; 3], x: u32, y: u32) -> Option<Self> {
        let h = film.height();
        // the quad's bottom window row, as a film row (always on the film;
        // its upper row is one above, off the film at the top of an odd one)
        let bottom = h - 1 - ((h - 1 - y) & !1);
        let (sx, sy) = ((x & !1) as f32 + 0.5, bottom as f32 + 0.5);
        let base = plane_barycentrics(film, corners, sx, sy)?;
        let right = plane_barycentrics(film, corners, sx + 1.0, sy)?;
        let up = plane_barycentrics(film, corners, sx, sy - 1.0)?;
        Some(BaryDerivatives {
            dx: right - base,
            dy: base - up,
        })
    }
}

/// Where a backend's texture level of detail comes from (mipmapped mode):
/// the one choice of [`BaryDerivatives`] rule, made by the backend's plan
/// ([`crate::pass::Plan::texture_lod`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LodRule {
    /// The ray tracer: the primary ray's footprint, as ray differentials
    /// at the sample's own film position ([`BaryDerivatives::at`]).
    #[default]
    Footprint,
    /// The rasterizer: GL's coarse 2×2 quad at pixel centres
    /// ([`BaryDerivatives::of_quad`]); every sample of a pixel, and every
    /// pixel of a quad on the same triangle, gets the same level of detail.
    Quad,
}

impl LodRule {
    /// The barycentric derivatives this rule gives the record at `at` on
    /// the triangle with world-space `corners`.
    #[inline]
    pub fn derivatives(
        self,
        film: &FilmMap,
        corners: [Vec3; 3],
        at: &FilmSample,
    ) -> Option<BaryDerivatives> {
        match self {
            LodRule::Footprint => BaryDerivatives::at(film, corners, at.sx, at.sy),
            LodRule::Quad => BaryDerivatives::of_quad(film, corners, at.x, at.y),
        }
    }
}

/// The barycentric weights (b1, b2) of the point where the camera ray
/// through film position (sx, sy) crosses the plane of the triangle with
/// world-space `corners` (anywhere on the plane, inside the triangle or
/// not), or `None` when the ray runs parallel to the plane.
pub fn plane_barycentrics(film: &FilmMap, [a, b, c]: [Vec3; 3], sx: f32, sy: f32) -> Option<Vec2> {
    let r = film.ray(sx, sy);
    let (e1, e2) = (b - a, c - a);
    let p = r.dir.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = r.origin - a;
    let q = s.cross(e1);
    Some(Vec2::new(s.dot(p) * inv, r.dir.dot(q) * inv))
}
