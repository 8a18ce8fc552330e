//! The one shading core both backends call.
//!
//! A backend only finds what each sample sees, a [`Hit`]: the triangle and
//! the barycentric weights of its second and third corners. [`Shader`]
//! turns that into a colour by the chosen [`ShadingModel`]:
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
//! caches). With shadows, flat and Gouraud keep each light's term apart and
//! scale it by the light's visible fraction at the sample.

pub mod lights;
pub mod phong;

use glam::Vec3;
use rayon::prelude::*;

use crate::geometry::Geometry;
use crate::scene::{Light, Material};
use crate::settings::{AreaSampling, ShadingModel};
pub use lights::{NoShadows, Occluder, SampleKey, SurfacePoint};

/// What a sample sees: a triangle and the barycentric weights of its
/// second (`b1`) and third (`b2`) corners.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Global triangle index into [`Geometry::triangles`].
    pub tri: u32,
    /// Weight of corner 1.
    pub b1: f32,
    /// Weight of corner 2.
    pub b2: f32,
}

/// The lights and the eye, shared by every evaluation.
#[derive(Debug, Clone, Copy)]
pub struct Lighting<'a> {
    /// All lights.
    pub lights: &'a [Light],
    /// Ia.
    pub ambient: Vec3,
    /// The camera position (V points from the surface to here).
    pub eye: Vec3,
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
        m: &Material,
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

/// Colours computed ahead of the samples for flat (per face) and Gouraud
/// (per vertex) shading.
#[derive(Debug, Clone)]
enum Cache {
    None,
    /// The whole equation per face or vertex.
    Total(Vec<Vec3>),
    /// Ka·Ia and each light's term apart, so that shadows can scale them.
    PerLight {
        ambient: Vec<Vec3>,
        lights: Vec<Vec<Vec3>>,
    },
}

/// Shades hits by one shading model; made once per render.
#[derive(Debug, Clone)]
pub struct Shader<'a> {
    /// The scene geometry.
    pub geometry: &'a Geometry,
    /// Materials indexed by [`Geometry::materials`].
    pub materials: &'a [Material],
    /// Lights and eye.
    pub lighting: Lighting<'a>,
    /// The shading model.
    pub model: ShadingModel,
    cache: Cache,
}

impl<'a> Shader<'a> {
    /// Makes a shader, computing the flat or Gouraud colour caches. With
    /// `split_lights` the caches keep each light's term apart, for
    /// [`Shader::shade`] with an occluder that casts shadows.
    pub fn new(
        geometry: &'a Geometry,
        materials: &'a [Material],
        lighting: Lighting<'a>,
        model: ShadingModel,
        split_lights: bool,
    ) -> Self {
        let cache = match model {
            ShadingModel::Phong => Cache::None,
            ShadingModel::Flat => {
                let points = |f: usize| {
                    let [a, b, c] = geometry.corners(f);
                    let n = geometry.face_normals[f];
                    let p = (a + b + c) / 3.0;
                    let m = &materials[geometry.materials[f] as usize];
                    (m, surface(p, n, n, lighting.eye), SampleKey::face(f as u32))
                };
                build_cache(geometry.triangle_count(), &lighting, split_lights, points)
            }
            ShadingModel::Gouraud => {
                let vertex_material = vertex_materials(geometry);
                let points = |v: usize| {
                    let p = geometry.positions[v];
                    let n = geometry.normals[v];
                    let m = &materials[vertex_material[v] as usize];
                    (
                        m,
                        surface(p, n, n, lighting.eye),
                        SampleKey::vertex(v as u32),
                    )
                };
                build_cache(geometry.positions.len(), &lighting, split_lights, points)
            }
        };
        Shader {
            geometry,
            materials,
            lighting,
            model,
            cache,
        }
    }

    /// The material of triangle `tri`.
    #[inline]
    pub fn material(&self, tri: u32) -> &Material {
        &self.materials[self.geometry.materials[tri as usize] as usize]
    }

    /// World position, unit shading normal and unit geometric normal of a hit.
    #[inline]
    pub fn surface_at(&self, hit: Hit) -> (Vec3, Vec3, Vec3) {
        let g = self.geometry;
        let t = hit.tri as usize;
        let p = g.blend(&g.positions, t, hit.b1, hit.b2);
        let ng = g.face_normals[t];
        let n = match self.model {
            ShadingModel::Flat => ng,
            _ => g.blend(&g.normals, t, hit.b1, hit.b2).normalize_or_zero(),
        };
        (p, n, ng)
    }

    /// The colour of one sample. `key` seeds the area-light points of
    /// Phong evaluations and of shadow tests; `occ` answers shadow queries
    /// (pass [`NoShadows`] for none).
    #[inline]
    pub fn shade<O: Occluder>(&self, hit: Hit, key: SampleKey, occ: &O) -> Vec3 {
        let g = self.geometry;
        let t = hit.tri as usize;
        match self.model {
            ShadingModel::Phong => {
                let (p, n, ng) = self.surface_at(hit);
                let s = surface(p, n, ng, self.lighting.eye);
                self.lighting.eval(self.material(hit.tri), &s, key, occ)
            }
            // The cached face or vertex colours: the face's own (flat) or
            // its corners' blended (Gouraud).
            ShadingModel::Flat | ShadingModel::Gouraud => {
                let at = |v: &[Vec3]| match self.model {
                    ShadingModel::Flat => v[t],
                    _ => g.blend(v, t, hit.b1, hit.b2),
                };
                match &self.cache {
                    Cache::Total(c) => at(c),
                    Cache::PerLight { ambient, lights } => {
                        let p = g.blend(&g.positions, t, hit.b1, hit.b2);
                        let ng = g.face_normals[t];
                        let mut c = at(ambient);
                        for (li, per) in lights.iter().enumerate() {
                            c += at(per) * self.visible(li, p, ng, key, occ);
                        }
                        c
                    }
                    Cache::None => unreachable!("flat and Gouraud shading always have a cache"),
                }
            }
        }
    }

    /// [`Shader::shade`], and with `aovs` the sample's unit shading normal
    /// and Kd for the AOVs.
    #[inline]
    pub fn shade_sample<O: Occluder>(
        &self,
        hit: Hit,
        key: SampleKey,
        occ: &O,
        aovs: bool,
    ) -> (Vec3, Option<(Vec3, Vec3)>) {
        let colour = self.shade(hit, key, occ);
        let aov = aovs.then(|| (self.surface_at(hit).1, self.material(hit.tri).kd));
        (colour, aov)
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

#[inline]
fn surface(p: Vec3, n: Vec3, ng: Vec3, eye: Vec3) -> SurfacePoint {
    SurfacePoint {
        p,
        n,
        ng,
        v: (eye - p).normalize_or_zero(),
    }
}

/// The material of each vertex: that of (the last) triangle using it.
fn vertex_materials(g: &Geometry) -> Vec<u32> {
    let mut out = vec![0u32; g.positions.len()];
    for (t, tri) in g.triangles.iter().enumerate() {
        for &v in tri {
            out[v as usize] = g.materials[t];
        }
    }
    out
}

fn build_cache<'m, F>(count: usize, lighting: &Lighting, split: bool, point: F) -> Cache
where
    F: Fn(usize) -> (&'m Material, SurfacePoint, SampleKey) + Sync,
{
    if !split {
        let total = (0..count)
            .into_par_iter()
            .map(|i| {
                let (m, s, key) = point(i);
                lighting.eval(m, &s, key, &NoShadows)
            })
            .collect();
        return Cache::Total(total);
    }
    let ambient = (0..count)
        .into_par_iter()
        .map(|i| phong::ambient(point(i).0, lighting.ambient))
        .collect();
    let lights = lighting
        .lights
        .iter()
        .enumerate()
        .map(|(li, light)| {
            (0..count)
                .into_par_iter()
                .map(|i| {
                    let (m, s, key) = point(i);
                    lights::light_response(
                        light,
                        li,
                        m,
                        &s,
                        lighting.sampling,
                        lighting.seed,
                        key,
                        &NoShadows,
                    )
                })
                .collect()
        })
        .collect();
    Cache::PerLight { ambient, lights }
}
