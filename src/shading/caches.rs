//! The flat (per face) and Gouraud (per vertex) sums a [`Shader`] lights
//! once, when it is made, and reads per sample (the rasterizer's vertex
//! stage and the ray tracer read the same caches).
//!
//! Without textures (the shader carries no [`Texturing`]) each entry is
//! the whole equation from the material's constant terms. With textures,
//! textures.md's rule (GL_MODULATE with GL_SEPARATE_SPECULAR_COLOR): each
//! entry is lit with [`MaterialInputs::vertex_terms`] at the face's mean
//! COLOR_0 (flat) or the vertex's (Gouraud), with the normal negated where
//! a `doubleSided` triangle looks away from the viewer, as two sums:
//! - `modulated`: the Ka·Ia and Kd terms the material's texture multiplies
//!   per pixel (kept only where some material has such a texture);
//! - `rest`: everything else: S, and the Ka or Kd set by `extras` (the
//!   whole equation for a material without that texture, so an untextured
//!   material lights as before, bit for bit).
//!
//! The sample's colour is then `rest + texel·modulated` (the emission is
//! added by [`Shader::colour`]). With shadows both keep Ka·Ia and each
//! light's term apart, each light's scaled by its visible fraction at the
//! sample.
//!
//! Gouraud decides the `doubleSided` side per corner, by its triangle's
//! facing: a vertex shared by triangles facing both ways is lit twice, its
//! flipped copy placed after the vertices ([`Caches::corners`]).
//!
//! [`Shader`]: super::Shader
//! [`Shader::colour`]: super::Shader::colour
//! [`MaterialInputs::vertex_terms`]: crate::scene::MaterialInputs::vertex_terms

use glam::Vec3;
use rayon::prelude::*;

use super::lights::{self, SampleKey, SurfacePoint};
use super::occluder::NoShadows;
use super::texturing::Texturing;
use super::{Lighting, phong, surface_point};
use crate::geometry::{Geometry, interpolate};
use crate::scene::VertexTerms;
use crate::settings::ShadingModel;
use crate::texture::PhongTerms;

/// One sum per face or vertex.
#[derive(Debug, Clone)]
pub(super) enum Cache {
    /// The whole sum per entry.
    Total(Vec<Vec3>),
    /// Ka·Ia and each light's term apart, so that shadows can scale them.
    PerLight {
        ambient: Vec<Vec3>,
        lights: Vec<Vec<Vec3>>,
    },
}

/// The caches of a flat or Gouraud shader ([module docs](self)).
#[derive(Debug, Clone)]
pub(super) struct Caches {
    /// The sum no texture multiplies.
    rest: Cache,
    /// The sum the sample's texel multiplies, where some material has a
    /// modulating texture.
    modulated: Option<Cache>,
    /// Gouraud with `doubleSided` triangles facing away: each triangle's
    /// three entries (its vertices, or their flipped copies past the
    /// vertex count). `None`: every triangle reads its vertices.
    corners: Option<Vec<[u32; 3]>>,
}

/// Where a flat or Gouraud sample is: its triangle, weights and texel.
#[derive(Debug, Clone, Copy)]
pub(super) struct At {
    pub flat: bool,
    pub t: usize,
    pub b1: f32,
    pub b2: f32,
    /// [`Surface::modulation`](super::Surface::modulation).
    pub modulation: Vec3,
}

impl Caches {
    /// The caches of `model` (`None` for Phong), with each light's term
    /// apart when `split_lights`; `terms` are the materials' constant
    /// terms, read where there is no `texturing`.
    pub fn build(
        geometry: &Geometry,
        terms: &[PhongTerms],
        lighting: &Lighting,
        model: ShadingModel,
        split_lights: bool,
        texturing: Option<&Texturing>,
    ) -> Option<Caches> {
        let viewer = lighting.viewer;
        let untextured = |rest| Caches {
            rest,
            modulated: None,
            corners: None,
        };
        let caches = match (model, texturing) {
            (ShadingModel::Phong, _) => return None,
            (ShadingModel::Flat, None) => {
                let points = |f: usize| {
                    let [a, b, c] = geometry.corners(f);
                    let n = geometry.face_normals[f];
                    let p = (a + b + c) / 3.0;
                    let m = terms[geometry.materials[f] as usize];
                    (m, surface_point(p, n, n, viewer), SampleKey::face(f as u32))
                };
                untextured(build_cache(
                    geometry.triangle_count(),
                    lighting,
                    split_lights,
                    points,
                ))
            }
            (ShadingModel::Gouraud, None) => {
                let vertex_material = vertex_materials(geometry);
                let points = |v: usize| {
                    let p = geometry.positions[v];
                    let n = geometry.normals[v];
                    let m = terms[vertex_material[v] as usize];
                    (
                        m,
                        surface_point(p, n, n, viewer),
                        SampleKey::vertex(v as u32),
                    )
                };
                untextured(build_cache(
                    geometry.positions.len(),
                    lighting,
                    split_lights,
                    points,
                ))
            }
            (ShadingModel::Flat, Some(tx)) => {
                let points = |f: usize| {
                    let [a, b, c] = geometry.corners(f);
                    let p = (a + b + c) / 3.0;
                    let m = geometry.materials[f] as usize;
                    let mut n = geometry.face_normals[f];
                    if tx.inputs(m).double_sided() && n.dot(viewer.toward(p)) < 0.0 {
                        n = -n;
                    }
                    let v = tx.vertex_terms(m, tx.colour_of_face(geometry, m, f));
                    (v, surface_point(p, n, n, viewer), SampleKey::face(f as u32))
                };
                let count = geometry.triangle_count();
                let (rest, modulated) = split_sums(count, lighting, split_lights, tx, points);
                Caches {
                    rest,
                    modulated,
                    corners: None,
                }
            }
            (ShadingModel::Gouraud, Some(tx)) => {
                let vertex_material = vertex_materials(geometry);
                let Flipped {
                    copies: flipped,
                    corners,
                } = flipped_corners(geometry, tx, lighting);
                let vertices = geometry.positions.len();
                let points = |i: usize| {
                    let (v, m, sign) = match i.checked_sub(vertices) {
                        None => (i, vertex_material[i] as usize, 1.0),
                        Some(k) => (flipped[k].0 as usize, flipped[k].1 as usize, -1.0),
                    };
                    let p = geometry.positions[v];
                    let n = geometry.normals[v] * sign;
                    let terms = tx.vertex_terms(m, tx.colour_of_vertex(m, v));
                    (
                        terms,
                        surface_point(p, n, n, viewer),
                        SampleKey::vertex(v as u32),
                    )
                };
                let count = vertices + flipped.len();
                let (rest, modulated) = split_sums(count, lighting, split_lights, tx, points);
                Caches {
                    rest,
                    modulated,
                    corners,
                }
            }
        };
        Some(caches)
    }

    /// The cached colour at `at` (without the emission). `visible(li)` is
    /// light `li`'s visible fraction at the sample, asked once per light
    /// in order, and only when the caches keep the lights apart.
    #[inline]
    pub fn read(&self, g: &Geometry, at: At, mut visible: impl FnMut(usize) -> f32) -> Vec3 {
        let (t, b1, b2) = (at.t, at.b1, at.b2);
        let get = |v: &[Vec3]| {
            if at.flat {
                return v[t];
            }
            match &self.corners {
                None => g.blend(v, t, b1, b2),
                Some(k) => {
                    let [a, b, c] = k[t];
                    interpolate([v[a as usize], v[b as usize], v[c as usize]], b1, b2)
                }
            }
        };
        match (&self.rest, &self.modulated) {
            (Cache::Total(c), None) => get(c),
            (Cache::Total(c), Some(Cache::Total(m))) => get(c) + at.modulation * get(m),
            (Cache::PerLight { ambient, lights }, m) => {
                let m = match m {
                    Some(Cache::PerLight { ambient, lights }) => Some((ambient, lights)),
                    _ => None,
                };
                let mut c = get(ambient);
                let mut cm = m.map(|(a, _)| get(a));
                for (li, per) in lights.iter().enumerate() {
                    let f = visible(li);
                    c += get(per) * f;
                    if let (Some(cm), Some((_, ml))) = (cm.as_mut(), m) {
                        *cm += get(&ml[li]) * f;
                    }
                }
                match cm {
                    Some(cm) => c + at.modulation * cm,
                    None => c,
                }
            }
            (Cache::Total(_), Some(Cache::PerLight { .. })) => {
                unreachable!("both caches keep the lights apart or neither does")
            }
        }
    }
}

/// The `rest` and (where some material has a modulating texture) the
/// `modulated` caches of `count` entries ([module docs](self)).
fn split_sums<F>(
    count: usize,
    lighting: &Lighting,
    split_lights: bool,
    tx: &Texturing,
    point: F,
) -> (Cache, Option<Cache>)
where
    F: Fn(usize) -> (VertexTerms, SurfacePoint, SampleKey) + Sync,
{
    let rest = build_cache(count, lighting, split_lights, |i| {
        let (v, s, key) = point(i);
        (rest_terms(&v), s, key)
    });
    let modulated = tx.has_modulation().then(|| {
        build_cache(count, lighting, split_lights, |i| {
            let (v, s, key) = point(i);
            (modulated_terms(&v), s, key)
        })
    });
    (rest, modulated)
}

/// The terms of the sum no texture multiplies: all but the modulated Ka
/// and Kd.
fn rest_terms(v: &VertexTerms) -> PhongTerms {
    let mut t = v.phong;
    if v.modulate_ka {
        t.ka = Vec3::ZERO;
    }
    if v.modulate_kd {
        t.kd = Vec3::ZERO;
    }
    t
}

/// The terms of the sum the texel multiplies: the modulated Ka and Kd.
fn modulated_terms(v: &VertexTerms) -> PhongTerms {
    let pick = |on: bool, k: Vec3| if on { k } else { Vec3::ZERO };
    PhongTerms {
        ka: pick(v.modulate_ka, v.phong.ka),
        kd: pick(v.modulate_kd, v.phong.kd),
        ks: Vec3::ZERO,
        ..v.phong
    }
}

/// Gouraud's `doubleSided` copies: where some `doubleSided` triangle looks
/// away from the viewer (its face normal against the view at its
/// centroid, textures.md), its vertices' flipped copies and each
/// triangle's entries; else nothing.
struct Flipped {
    /// (vertex, material) of each copy, placed past the vertex count.
    copies: Vec<(u32, u32)>,
    /// [`Caches::corners`].
    corners: Option<Vec<[u32; 3]>>,
}

fn flipped_corners(g: &Geometry, tx: &Texturing, lighting: &Lighting) -> Flipped {
    let vertices = g.positions.len();
    let mut flipped: Vec<(u32, u32)> = Vec::new();
    let mut copy = vec![u32::MAX; vertices];
    let mut corners: Option<Vec<[u32; 3]>> = None;
    for t in 0..g.triangle_count() {
        let m = g.materials[t];
        if !tx.inputs(m as usize).double_sided() {
            continue;
        }
        let [a, b, c] = g.corners(t);
        let p = (a + b + c) / 3.0;
        if g.face_normals[t].dot(lighting.viewer.toward(p)) >= 0.0 {
            continue;
        }
        let k = corners.get_or_insert_with(|| g.triangles.clone());
        for (slot, &v) in k[t].iter_mut().zip(&g.triangles[t]) {
            let v = v as usize;
            if copy[v] == u32::MAX {
                copy[v] = (vertices + flipped.len()) as u32;
                flipped.push((v as u32, m));
            } else {
                // The last triangle's material, as for the vertices.
                flipped[copy[v] as usize - vertices].1 = m;
            }
            *slot = copy[v];
        }
    }
    Flipped {
        copies: flipped,
        corners,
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

fn build_cache<F>(count: usize, lighting: &Lighting, split: bool, point: F) -> Cache
where
    F: Fn(usize) -> (PhongTerms, SurfacePoint, SampleKey) + Sync,
{
    if !split {
        let total = (0..count)
            .into_par_iter()
            .map(|i| {
                let (m, s, key) = point(i);
                lighting.eval(&m, &s, key, &NoShadows)
            })
            .collect();
        return Cache::Total(total);
    }
    let ambient = (0..count)
        .into_par_iter()
        .map(|i| phong::ambient(&point(i).0, lighting.ambient))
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
                        &m,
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
