//! The vertex stage of a scene's program: every vertex of every mesh, its
//! attributes in model space, once, into one array per output component
//! in the geometry's vertex order.
//!
//! Attributes: `position` and `normal` (the mesh's normals, or the
//! area-weighted ones, normalized) have 3 components, `color` 4 (COLOR_0,
//! or (1, 1, 1, 1) for a mesh without it), `uv0`/`uv1` 2 (TEXCOORD_0/_1 as
//! the file gives them; a mesh without the set is refused by name, as the
//! OpenGL oracle does), `tangent` 4 (TANGENT or MikkTSpace on uv0, the
//! loader's); an
//! attribute with more components than its source gets GL's defaults
//! (0, 0, 0, 1) for the rest (a vec4 fed from a position has w = 1), one
//! with fewer takes the first components.

use rayon::prelude::*;

use glint_glsl::{AttributeData, NoHost, Program, VertexOutputSoa, VertexSoaMut};

use super::Draw;
use crate::error::{Error, Result};
use crate::geometry::area_weighted_normals;
use crate::scene::program::{AttributeSource, ShaderProgram};
use crate::scene::{Mesh, Scene};

/// Vertices per piece of work (one runner each).
const CHUNK: usize = 1 << 14;

/// `k` component arrays from `rows`: component `c < width` is `get(row, c)`,
/// the rest GL's defaults (0, and 1 for w).
fn columns<T>(rows: &[T], width: usize, k: usize, get: impl Fn(&T, usize) -> f32) -> Vec<Vec<f32>> {
    (0..k)
        .map(|c| match c {
            c if c < width => rows.iter().map(|r| get(r, c)).collect(),
            3 => vec![1.0; rows.len()],
            _ => vec![0.0; rows.len()],
        })
        .collect()
}

/// The component arrays of one attribute of `mesh`, `k` components.
fn attribute(
    mesh: &Mesh,
    src: AttributeSource,
    k: usize,
) -> std::result::Result<Vec<Vec<f32>>, String> {
    if let Some(why) = src.missing_in(mesh) {
        return Err(why);
    }
    let n = mesh.data.positions.len();
    let vec3 = |v: &glam::Vec3, c: usize| v[c];
    Ok(match src {
        AttributeSource::Position => columns(&mesh.data.positions, 3, k, vec3),
        AttributeSource::Normal => match &mesh.data.normals {
            Some(ns) => {
                let unit: Vec<glam::Vec3> = ns.iter().map(|v| v.normalize_or_zero()).collect();
                columns(&unit, 3, k, vec3)
            }
            None => columns(&area_weighted_normals(&mesh.data), 3, k, vec3),
        },
        AttributeSource::Color => match &mesh.data.colors {
            Some(cs) if cs.len() == n => columns(cs, 4, k, |v, c| v[c]),
            _ => (0..k).map(|_| vec![1.0; n]).collect(),
        },
        AttributeSource::Uv0 | AttributeSource::Uv1 => {
            let set = usize::from(src == AttributeSource::Uv1);
            columns(&mesh.data.uvs[set], 2, k, |v, c| v[c])
        }
        AttributeSource::Tangent => {
            let ts = mesh.data.tangents.as_deref().unwrap_or_default();
            columns(ts, 4, k, |v, c| v[c])
        }
    })
}

/// Runs the vertex shader over every vertex (`vertices` in all).
pub(super) fn run(
    program: &Program,
    spec: &ShaderProgram,
    scene: &Scene,
    draws: &[Draw],
    vertices: usize,
) -> Result<VertexOutputSoa> {
    let refl = program.reflection();
    let mut out = VertexOutputSoa::new(refl.varying_components, vertices);
    let mut rest: VertexSoaMut = out.as_mut();
    // (draw, first vertex in the mesh, output slice)
    let mut pieces = Vec::new();
    for (d, mesh) in scene.meshes.iter().enumerate() {
        let n = mesh.data.positions.len();
        let mut done = 0;
        while done < n {
            let len = CHUNK.min(n - done);
            let (piece, tail) = rest.split_at(len);
            rest = tail;
            pieces.push((d, done, piece));
            done += len;
        }
    }
    // The attribute arrays of every mesh, made once.
    let streams: Vec<Vec<Option<Vec<Vec<f32>>>>> = scene
        .meshes
        .iter()
        .map(|mesh| {
            refl.attributes
                .iter()
                .map(|a| {
                    let Some(src) = spec.attribute(&a.name).filter(|_| a.active) else {
                        return Ok(None);
                    };
                    attribute(mesh, src, a.ty.components())
                        .map(Some)
                        .map_err(|why| {
                            Error::Invalid(format!(
                                "[shader]: attributes.{} = \"{}\": {why}",
                                a.name,
                                src.name()
                            ))
                        })
                })
                .collect::<Result<Vec<_>>>()
        })
        .collect::<Result<Vec<_>>>()?;
    pieces.into_par_iter().try_for_each(|(d, first, piece)| {
        let comps: Vec<Vec<&[f32]>> = streams[d]
            .iter()
            .map(|s| s.iter().flatten().map(|c| &c[..]).collect())
            .collect();
        let data: Vec<AttributeData> = streams[d]
            .iter()
            .zip(&comps)
            .map(|(s, c)| match s {
                Some(_) => AttributeData::Planar(c),
                None => AttributeData::Unused,
            })
            .collect();
        program
            .vertex_runner(&draws[d].bound)
            .run_vertex_soa(&data, first, piece, &mut NoHost)
            .map_err(|e| Error::Invalid(e.to_string()))
    })?;
    Ok(out)
}
