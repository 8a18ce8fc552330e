//! One mesh primitive to [`MeshData`]: attributes, indices, and the
//! primitive mode turned into a triangle list. A primitive with
//! KHR_draco_mesh_compression takes its mapped attributes and its
//! triangles from the decoded stream ([`super::draco`]), the rest from its
//! accessors.

use gltf::json;
use gltf::json::mesh::{Mode, Semantic};
use gltf::json::validation::Checked;

use super::Cx;
use super::accessor::{self, Buffers};
use super::draco;
use super::quantization::Attribute;
use crate::error::Result;
use crate::scene::MeshData;

/// The accessors a primitive reads from buffers (for loading only the
/// buffers needed): not those its Draco stream supplies.
pub(super) fn accessors_of(p: &json::mesh::Primitive) -> Vec<usize> {
    let from_stream = draco::stream_accessors(p);
    let mut out: Vec<usize> = [Semantic::Positions, Semantic::Normals]
        .into_iter()
        .filter_map(|s| p.attributes.get(&Checked::Valid(s)).map(|a| a.value()))
        .collect();
    out.extend(p.indices.map(|i| i.value()));
    out.retain(|a| !from_stream.contains(a));
    out
}

/// Every accessor a primitive names for glint (for messages).
pub(super) fn all_accessors_of(p: &json::mesh::Primitive) -> Vec<usize> {
    let mut out: Vec<usize> = [Semantic::Positions, Semantic::Normals]
        .into_iter()
        .filter_map(|s| p.attributes.get(&Checked::Valid(s)).map(|a| a.value()))
        .collect();
    out.extend(p.indices.map(|i| i.value()));
    out
}

/// Vertices and triangles a triangle primitive will have, from the
/// accessor counts alone (as [`assemble`] makes them).
pub(super) fn size_of(root: &json::Root, p: &json::mesh::Primitive, mode: Mode) -> (u64, u64) {
    let count = |a: usize| root.accessors[a].count.0;
    let vertices = p
        .attributes
        .get(&Checked::Valid(Semantic::Positions))
        .map_or(0, |a| count(a.value()));
    let n = p.indices.map_or(vertices, |i| count(i.value()));
    let triangles = match mode {
        Mode::TriangleStrip | Mode::TriangleFan => n.saturating_sub(2),
        _ => n / 3,
    };
    (vertices, triangles)
}

/// The primitive's mode, or `None` (with a warning) when it is not made of
/// triangles.
pub(super) fn triangle_mode(cx: &mut Cx, root: &json::Root, m: usize, p: usize) -> Option<Mode> {
    let mode = match root.meshes[m].primitives[p].mode {
        Checked::Valid(mode) => mode,
        Checked::Invalid => return None, // refused by validation before
    };
    let name = match mode {
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan => return Some(mode),
        Mode::Points => "POINTS",
        Mode::Lines => "LINES",
        Mode::LineLoop => "LINE_LOOP",
        Mode::LineStrip => "LINE_STRIP",
    };
    cx.warn(
        &primitive_item(root, m, p),
        format!("mode {name} is skipped: glint renders triangles only"),
    );
    None
}

/// `meshes[m].primitives[p]`, with the mesh's name when it has one.
pub(super) fn primitive_item(root: &json::Root, m: usize, p: usize) -> String {
    match &root.meshes[m].name {
        Some(name) => format!("meshes[{m}] (\"{name}\").primitives[{p}]"),
        None => format!("meshes[{m}].primitives[{p}]"),
    }
}

/// Decodes a triangle primitive (its mode checked by [`triangle_mode`]).
pub(super) fn decode(
    cx: &mut Cx,
    root: &json::Root,
    buffers: &Buffers,
    m: usize,
    p: usize,
    mode: Mode,
) -> Result<MeshData> {
    let item = primitive_item(root, m, p);
    let prim = &root.meshes[m].primitives[p];
    let attr = |s| prim.attributes.get(&Checked::Valid(s)).map(|a| a.value());
    let Some(pa) = attr(Semantic::Positions) else {
        return Err(cx.err(item, "has no POSITION attribute"));
    };
    let stream = match draco::extension(cx, root, prim, &item)? {
        Some(ext) => {
            if mode == Mode::TriangleFan {
                return Err(cx.err(
                    item,
                    "mode TRIANGLE_FAN cannot carry KHR_draco_mesh_compression (TRIANGLES or TRIANGLE_STRIP only)",
                ));
            }
            Some(draco::decode(cx, root, buffers, prim, &item, &ext)?)
        }
        None => None,
    };
    let stream_vec3 = |semantic: &str| {
        let s = stream.as_ref()?;
        s.channels.get(semantic).map(|c| c.vec3s())
    };
    let positions = match stream_vec3("POSITION") {
        Some(p) => p,
        None => accessor::read_vec3(cx, root, buffers, pa, Attribute::Position, "POSITION")?,
    };
    let normals = match attr(Semantic::Normals) {
        Some(na) => {
            let normals = match stream_vec3("NORMAL") {
                Some(n) => n,
                None => accessor::read_vec3(cx, root, buffers, na, Attribute::Normal, "NORMAL")?,
            };
            if normals.len() != positions.len() {
                return Err(cx.err(
                    item,
                    format!(
                        "NORMAL (accessors[{na}]) has {} elements but POSITION (accessors[{pa}]) has {}",
                        normals.len(),
                        positions.len()
                    ),
                ));
            }
            Some(normals)
        }
        None => None,
    };
    let vertices = positions.len();
    if vertices > u32::MAX as usize {
        return Err(cx.err(
            item,
            format!("{vertices} vertices are more than glint's 32-bit indices address"),
        ));
    }
    let indices = match (stream, prim.indices) {
        // Draco streams hold triangle lists, whatever the mode says.
        (Some(s), _) => {
            debug_assert_eq!(s.points, vertices);
            return Ok(MeshData {
                positions,
                normals,
                triangles: s
                    .indices
                    .chunks_exact(3)
                    .map(|t| [t[0], t[1], t[2]])
                    .collect(),
            });
        }
        (None, Some(ia)) => {
            let ia = ia.value();
            let indices = accessor::read_indices(cx, root, buffers, ia)?;
            if let Some((k, &i)) = indices
                .iter()
                .enumerate()
                .find(|&(_, &i)| i as usize >= vertices)
            {
                return Err(cx.err(
                    item,
                    format!(
                        "index {i} (element {k} of accessors[{ia}]) is out of range: POSITION (accessors[{pa}]) has {vertices} vertices"
                    ),
                ));
            }
            indices
        }
        (None, None) => (0..vertices as u32).collect(),
    };
    let triangles = assemble(cx, &item, mode, &indices);
    Ok(MeshData {
        positions,
        normals,
        triangles,
    })
}

/// The triangle list of `mode` over `v` (the glTF spec's definitions):
/// triangles `(v[3i], v[3i+1], v[3i+2])`; strips `(v[i], v[i+1+i%2],
/// v[i+2-i%2])`; fans `(v[i+1], v[i+2], v[0])`.
pub(super) fn assemble(cx: &mut Cx, item: &str, mode: Mode, v: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::TriangleStrip => (0..v.len().saturating_sub(2))
            .map(|i| [v[i], v[i + 1 + i % 2], v[i + 2 - i % 2]])
            .collect(),
        Mode::TriangleFan => (0..v.len().saturating_sub(2))
            .map(|i| [v[i + 1], v[i + 2], v[0]])
            .collect(),
        _ => {
            if !v.len().is_multiple_of(3) {
                cx.warn(
                    item,
                    format!(
                        "{} vertices is not a multiple of 3: the last {} are ignored",
                        v.len(),
                        v.len() % 3
                    ),
                );
            }
            v.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect()
        }
    }
}
