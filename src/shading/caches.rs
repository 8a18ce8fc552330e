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
//! flipped copy placed after the vertices ([`Caches::corners`]). Likewise
//! a vertex shared by triangles of different materials is lit once per
//! material, as GL lights each draw's vertices with its own material (a
//! scene's meshes never share vertices, so only a hand-made [`Geometry`]
//! has such vertices; every other cache is as before, bit for bit).
//!
//! [`Shader`]: super::Shader
//! [`Shader::colour`]: super::Shader::colour
//! [`MaterialInputs::vertex_terms`]: crate::scene::MaterialInputs::vertex_terms

use std::collections::HashMap;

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
    /// Gouraud with `doubleSided` triangles facing away or vertices shared
    /// across materials: each triangle's three entries (its vertices, or
    /// their copies past the vertex count, [`Entries`]). `None`: every
    /// triangle reads its vertices.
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
                let Entries {
                    owner,
                    copies,
                    corners,
                } = gouraud_entries(geometry, |_| false);
                let vertices = geometry.positions.len();
                let points = |i: usize| {
                    let (v, m, _) = entry(&owner, &copies, i);
                    let p = geometry.positions[v];
                    let n = geometry.normals[v];
                    (
                        terms[m],
                        surface_point(p, n, n, viewer),
                        SampleKey::vertex(v as u32),
                    )
                };
                let count = vertices + copies.len();
                Caches {
                    rest: build_cache(count, lighting, split_lights, points),
                    modulated: None,
                    corners,
                }
            }
            (ShadingModel::Flat, Some(tx)) => {
                let points = |f: usize| {
                    let [a, b, c] = geometry.corners(f);
                    let p = (a + b + c) / 3.0;
                    let m = geometry.materials[f] as usize;
                    let mut n = geometry.face_normals[f];
                    if tx.turned_away(geometry, f, viewer) {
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
                let Entries {
                    owner,
                    copies,
                    corners,
                } = gouraud_entries(geometry, |t| tx.turned_away(geometry, t, viewer));
                let vertices = geometry.positions.len();
                let points = |i: usize| {
                    let (v, m, flip) = entry(&owner, &copies, i);
                    let p = geometry.positions[v];
                    let n = match flip {
                        true => -geometry.normals[v],
                        false => geometry.normals[v],
                    };
                    let terms = tx.vertex_terms(m, tx.colour_of_vertex(m, v));
                    (
                        terms,
                        surface_point(p, n, n, viewer),
                        SampleKey::vertex(v as u32),
                    )
                };
                let count = vertices + copies.len();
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

/// Gouraud's entries: each vertex's own, lit with the material of the
/// first triangle using it, then copies where a triangle needs the vertex
/// lit otherwise: with its own material where the vertex is shared by
/// triangles of different materials (GL lights each draw's vertices with
/// that draw's material), or with the normal negated where a `doubleSided`
/// triangle looks away from the viewer (its face normal against the view
/// at its centroid, textures.md).
struct Entries {
    /// The material of each vertex's own entry (0 for an unused vertex).
    owner: Vec<u32>,
    /// (vertex, material, negated) of each copy, placed past the vertex
    /// count, one per distinct triple.
    copies: Vec<(u32, u32, bool)>,
    /// [`Caches::corners`]: `None` where no triangle needs a copy.
    corners: Option<Vec<[u32; 3]>>,
}

/// The [`Entries`] of `g`, `flipped(t)` telling whether triangle `t` looks
/// away with a `doubleSided` material. A mesh of one material per vertex
/// (every scene's: each mesh has its own vertices and one material) and
/// no flipped triangle gets no copies, at the cost of one pass.
fn gouraud_entries(g: &Geometry, flipped: impl Fn(usize) -> bool) -> Entries {
    let vertices = g.positions.len();
    let mut owner = vec![u32::MAX; vertices];
    for (tri, &m) in g.triangles.iter().zip(&g.materials) {
        for &v in tri {
            if owner[v as usize] == u32::MAX {
                owner[v as usize] = m;
            }
        }
    }
    let mut copies: Vec<(u32, u32, bool)> = Vec::new();
    let mut index: HashMap<(u32, u32, bool), u32> = HashMap::new();
    let mut corners: Option<Vec<[u32; 3]>> = None;
    for (t, (tri, &m)) in g.triangles.iter().zip(&g.materials).enumerate() {
        let flip = flipped(t);
        if !flip && tri.iter().all(|&v| owner[v as usize] == m) {
            continue;
        }
        let k = corners.get_or_insert_with(|| g.triangles.clone());
        for (slot, &v) in k[t].iter_mut().zip(tri) {
            if !flip && owner[v as usize] == m {
                continue;
            }
            let next = (vertices + copies.len()) as u32;
            *slot = *index.entry((v, m, flip)).or_insert_with(|| {
                copies.push((v, m, flip));
                next
            });
        }
    }
    for m in &mut owner {
        if *m == u32::MAX {
            *m = 0;
        }
    }
    Entries {
        owner,
        copies,
        corners,
    }
}

/// Gouraud entry `i`: (vertex, material, negated).
#[inline]
fn entry(owner: &[u32], copies: &[(u32, u32, bool)], i: usize) -> (usize, usize, bool) {
    match i.checked_sub(owner.len()) {
        None => (i, owner[i] as usize, false),
        Some(k) => {
            let (v, m, flip) = copies[k];
            (v as usize, m as usize, flip)
        }
    }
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
