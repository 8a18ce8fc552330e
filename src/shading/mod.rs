//! The one shading core: what the [shading pass](crate::pass) calls for
//! every record, whichever backend found it.
//!
//! A backend only finds what each sample sees, a [`SampleHit`]: the triangle and the barycentric
//! weights of its second and third corners. [`Shader`] turns that into a
//! surface ([`Shader::surface`], `surface.rs`) and a colour
//! ([`Shader::colour`]) by the chosen [`ShadingModel`]:
//!
//! - **flat**: the equation once per triangle, at its centroid, with its
//!   face normal; every sample of the triangle gets that colour.
//! - **gouraud**: the equation once per vertex, with the vertex normal; the
//!   sample's colour is the barycentric blend of its triangle's three.
//! - **phong**: position and normal blended to the sample, the normal
//!   renormalized, and the equation evaluated there.
//!
//! The per-face and per-vertex colours are computed once, when the shader
//! is made (the rasterizer's vertex stage and the ray tracer use the same
//! caches, `caches.rs`). With shadows, flat and Gouraud keep each light's
//! term apart and scale it by the light's visible fraction at the sample.
//! With textures, flat and Gouraud follow textures.md's GL_MODULATE rule:
//! the caches hold the sums the base colour (kd) texture multiplies apart
//! from the rest, lit with COLOR_0, and the sample's texel
//! ([`Surface::modulation`]) multiplies them.

mod caches;
pub mod lanes;
pub mod lights;
pub mod occluder;
pub mod phong;
pub mod surface;
mod surface_lanes;
pub mod texturing;

use glam::Vec3;

use crate::camera::Viewer;
use crate::geometry::Geometry;
use crate::scene::{Light, Material};
use crate::settings::{AreaSampling, ShadingModel};
use crate::texture::PhongTerms;
use crate::vis::SampleHit;
pub use lanes::PhongLanes;
pub use lights::{SampleKey, SurfacePoint};
pub use occluder::{Lanes3, NoShadows, Occluder, QueryLanes, Replay, ShadowQuery};
pub use surface::{BaryDerivatives, LodRule, Needs, Surface, plane_barycentrics};
pub use surface_lanes::HitLanes;
pub use texturing::{Coverage, Texturing};

use caches::Caches;

/// The Phong terms of a material (no emission, opaque): what the
/// equation reads of it.
pub fn material_terms(m: &Material) -> PhongTerms {
    PhongTerms {
        ka: m.ka,
        kd: m.kd,
        ks: m.ks,
        shininess: m.shininess,
        emission: Vec3::ZERO,
        alpha: 1.0,
    }
}

/// The lights and the eye, shared by every evaluation.
#[derive(Debug, Clone, Copy)]
pub struct Lighting<'a> {
    /// All lights.
    pub lights: &'a [Light],
    /// Ia.
    pub ambient: Vec3,
    /// Where V points: the camera's eye, or its view axis under an
    /// orthographic camera ([`Camera::viewer`](crate::camera::Camera::viewer)).
    pub viewer: Viewer,
    /// How area lights are split into points: `Grid` or `Jittered`
    /// ([`AreaSampling::resolve`]d; `Auto` reads as `Grid`).
    pub sampling: AreaSampling,
    /// The render's seed, for jittered area-light points.
    pub seed: u64,
}

impl Lighting<'_> {
    /// The whole equation at one surface point: Ka·Ia plus every light.
    #[inline]
    pub fn eval<O: Occluder>(
        &self,
        m: &PhongTerms,
        s: &SurfacePoint,
        key: SampleKey,
        occ: &O,
    ) -> Vec3 {
        let mut c = phong::ambient(m, self.ambient);
        for (li, light) in self.lights.iter().enumerate() {
            c += lights::light_response(light, li, m, s, self.sampling, self.seed, key, occ);
        }
        c
    }
}

/// Shades records by one shading model; made once per render.
#[derive(Debug, Clone)]
pub struct Shader<'a> {
    /// The scene geometry.
    pub geometry: &'a Geometry,
    /// The Phong terms of each material, indexed by [`Geometry::materials`].
    pub terms: Vec<PhongTerms>,
    /// Lights and eye.
    pub lighting: Lighting<'a>,
    /// The shading model.
    pub model: ShadingModel,
    /// Whether the occluder casts shadows (the caches then keep each
    /// light's term apart).
    pub shadows: bool,
    /// Per-texel materials, where some material has more than constant
    /// terms ([`Shader::textured`]).
    pub texturing: Option<Texturing<'a>>,
    /// The flat or Gouraud sums (`caches.rs`); `None` for Phong.
    caches: Option<Caches>,
}

impl<'a> Shader<'a> {
    /// Makes a shader of constant materials, computing the flat or Gouraud
    /// colour caches. With `shadows` the caches keep each light's term
    /// apart, for [`Shader::colour`] with an occluder that casts shadows.
    pub fn new(
        geometry: &'a Geometry,
        materials: &[Material],
        lighting: Lighting<'a>,
        model: ShadingModel,
        shadows: bool,
    ) -> Self {
        Self::textured(geometry, materials, lighting, model, shadows, None)
    }

    /// [`Shader::new`] with per-texel materials (`None`: the same): flat
    /// and Gouraud then light their caches by textures.md's GL_MODULATE
    /// rule (`caches.rs`).
    pub fn textured(
        geometry: &'a Geometry,
        materials: &[Material],
        lighting: Lighting<'a>,
        model: ShadingModel,
        shadows: bool,
        texturing: Option<Texturing<'a>>,
    ) -> Self {
        let terms: Vec<PhongTerms> = materials.iter().map(material_terms).collect();
        let caches = Caches::build(
            geometry,
            &terms,
            &lighting,
            model,
            shadows,
            texturing.as_ref(),
        );
        Shader {
            geometry,
            terms,
            lighting,
            model,
            shadows,
            texturing,
            caches,
        }
    }

    /// The colour of record `hit` (a hit) whose surface stage gave `s`.
    /// `key` seeds the area-light points of Phong evaluations and of
    /// shadow tests; `occ` answers shadow queries ([`NoShadows`] for none).
    ///
    /// Phong evaluates the equation at `s`; flat and Gouraud read the
    /// cached face colour or blend the cached vertex colours, each light's
    /// term scaled by its visible fraction at `s` when there are shadows.
    #[inline]
    pub fn colour<O: Occluder>(
        &self,
        hit: &SampleHit,
        s: &Surface,
        key: SampleKey,
        occ: &O,
    ) -> Vec3 {
        let c = self.lit(hit, s, key, occ);
        match &self.texturing {
            Some(_) => c + s.terms.emission,
            None => c,
        }
    }

    #[inline]
    fn lit<O: Occluder>(&self, hit: &SampleHit, s: &Surface, key: SampleKey, occ: &O) -> Vec3 {
        match self.model {
            ShadingModel::Phong => self.lighting.eval(&s.terms, &s.point, key, occ),
            // The cached face or vertex sums: the face's own (flat) or its
            // corners' blended (Gouraud).
            ShadingModel::Flat | ShadingModel::Gouraud => {
                let caches = self
                    .caches
                    .as_ref()
                    .expect("flat and Gouraud shading always have caches");
                let at = caches::At {
                    flat: self.model == ShadingModel::Flat,
                    t: hit.tri as usize,
                    b1: hit.b1,
                    b2: hit.b2,
                    modulation: s.modulation,
                };
                let (p, ng) = (s.point.p, s.point.ng);
                caches.read(self.geometry, at, |li| self.visible(li, p, ng, key, occ))
            }
        }
    }

    /// Shadow queries [`Shader::colour`] asks per hit when it casts
    /// shadows: the same for every hit of a render.
    pub fn shadow_query_count(&self) -> usize {
        let mode = self.lighting.sampling;
        self.lighting
            .lights
            .iter()
            .map(|l| lights::shadow_query_count(l, mode))
            .sum()
    }

    /// The shadow queries [`Shader::colour`] asks at the surface point `s`
    /// for `key`, to `out` as (index, query), in the order and with the
    /// arguments it asks them (every model asks each light's in turn).
    #[inline]
    pub fn shadow_queries(
        &self,
        s: &SurfacePoint,
        key: SampleKey,
        mut out: impl FnMut(usize, ShadowQuery),
    ) {
        let l = &self.lighting;
        let mut k = 0;
        for (li, light) in l.lights.iter().enumerate() {
            let mut put = |q| {
                out(k, q);
                k += 1;
            };
            lights::shadow_queries(light, li, s.p, s.ng, l.sampling, l.seed, key, &mut put);
        }
    }

    fn visible<O: Occluder>(&self, li: usize, p: Vec3, ng: Vec3, key: SampleKey, occ: &O) -> f32 {
        lights::visible_fraction(
            &self.lighting.lights[li],
            li,
            p,
            ng,
            self.lighting.sampling,
            self.lighting.seed,
            key,
            occ,
        )
    }
}

/// The surface point at `p` with normals `n`, `ng`, seen by `viewer`.
#[inline]
fn surface_point(p: Vec3, n: Vec3, ng: Vec3, viewer: Viewer) -> SurfacePoint {
    SurfacePoint {
        p,
        n,
        ng,
        v: viewer.toward(p),
    }
}
