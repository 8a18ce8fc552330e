//! One mesh primitive to [`MeshData`]: attributes, indices, and the
//! primitive mode turned into a triangle list. A primitive with
//! KHR_draco_mesh_compression takes its mapped attributes and its
//! triangles from the decoded stream ([`super::draco`]), the rest from its
//! accessors. Beyond POSITION and NORMAL, the attributes its material
//! reads ([`AttributeNeeds`]) are read: TEXCOORD_0 up to the highest set a
//! texture uses, COLOR_0 (glTF materials), TANGENT (normal maps).

use gltf::json;
use gltf::json::mesh::{Mode, Semantic};
use gltf::json::validation::Checked;

use super::Cx;
use super::accessor::{self, Buffers};
use super::draco;
use super::quantization::{self, Attribute};
use crate::error::Result;
use crate::scene::tangent_frames::{TangentSource, ensure_tangents};
use crate::scene::{AttributeNeeds, MeshData};

/// The semantics a primitive reads for a material with `needs`.
fn semantics(needs: AttributeNeeds) -> Vec<Semantic> {
    let mut s = vec![Semantic::Positions, Semantic::Normals];
    s.extend((0..needs.uv_sets).map(Semantic::TexCoords));
    if needs.colors {
        s.push(Semantic::Colors(0));
    }
    if needs.tangents {
        s.push(Semantic::Tangents);
    }
    s
}

/// The accessors a primitive reads from buffers for a material with
/// `needs` (for loading only the buffers needed): not those its Draco
/// stream supplies.
pub(super) fn accessors_of(p: &json::mesh::Primitive, needs: AttributeNeeds) -> Vec<usize> {
    let from_stream = draco::stream_accessors(p);
    let mut out: Vec<usize> = semantics(needs)
        .into_iter()
        .filter_map(|s| p.attributes.get(&Checked::Valid(s)).map(|a| a.value()))
        .collect();
    out.extend(p.indices.map(|i| i.value()));
    out.retain(|a| !from_stream.contains(a));
    out
}

/// The TEXCOORD sets 0..`needs.uv_sets` the primitive lacks: the first
/// one missing, if any.
pub(super) fn missing_set(p: &json::mesh::Primitive, needs: AttributeNeeds) -> Option<u32> {
    (0..needs.uv_sets).find(|&n| {
        !p.attributes
            .contains_key(&Checked::Valid(Semantic::TexCoords(n)))
    })
}

/// Refuses a primitive that lacks a TEXCOORD set its material reads.
pub(super) fn check_sets(
    cx: &Cx,
    root: &json::Root,
    m: usize,
    i: usize,
    needs: AttributeNeeds,
    overridden: bool,
) -> Result<()> {
    let prim = &root.meshes[m].primitives[i];
    let Some(set) = missing_set(prim, needs) else {
        return Ok(());
    };
    let who = match (overridden, prim.material) {
        (false, Some(mat)) => format!("its material (materials[{}])", mat.value()),
        _ => "the scene's material for it".to_string(),
    };
    let why = match needs.tangents && set == 0 {
        true => " (its normal map needs it for MikkTSpace tangents, or a TANGENT attribute)",
        false => "",
    };
    // The sets are loaded from 0 up to the highest one read, so the first
    // missing one may be below it; name the one the file asks for.
    let highest = needs.uv_sets - 1;
    let has = |n| {
        prim.attributes
            .contains_key(&Checked::Valid(Semantic::TexCoords(n)))
    };
    let read = match has(highest) {
        true => format!(
            "TEXCOORD_{highest} (glTF's sets run from 0 without a gap; TEXCOORD_{set} is missing)"
        ),
        false if set < highest => format!("TEXCOORD_{highest}"),
        false => format!("TEXCOORD_{set}{why}"),
    };
    Err(cx.err(
        primitive_item(root, m, i),
        format!(
            "{who} reads {read}, but the primitive has {}",
            sets_of(prim)
        ),
    ))
}

/// The TEXCOORD sets the primitive has, for messages (`TEXCOORD_0, TEXCOORD_1`).
pub(super) fn sets_of(p: &json::mesh::Primitive) -> String {
    let mut sets: Vec<u32> = p
        .attributes
        .keys()
        .filter_map(|k| match k {
            Checked::Valid(Semantic::TexCoords(n)) => Some(*n),
            _ => None,
        })
        .collect();
    sets.sort_unstable();
    match sets.is_empty() {
        true => "no TEXCOORD set".to_string(),
        false => sets
            .iter()
            .map(|n| format!("TEXCOORD_{n}"))
            .collect::<Vec<_>>()
            .join(", "),
    }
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
    needs: AttributeNeeds,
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
    let mut data = MeshData {
        positions,
        normals,
        ..MeshData::default()
    };
    read_extra_attributes(
        cx,
        root,
        buffers,
        prim,
        &item,
        stream.as_ref(),
        needs,
        &mut data,
    )?;
    let vertices = data.positions.len();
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
            data.triangles = s
                .indices
                .chunks_exact(3)
                .map(|t| [t[0], t[1], t[2]])
                .collect();
            return Ok(data);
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
    data.triangles = assemble(cx, &item, mode, &indices);
    Ok(data)
}

/// [`decode`], then MikkTSpace tangents where the material has a normal
/// map and the primitive no TANGENT ([`crate::scene::tangent_frames`]),
/// with a warning where corners have degenerate texture coordinates.
#[allow(clippy::too_many_arguments)]
pub(super) fn decode_with_tangents(
    cx: &mut Cx,
    root: &json::Root,
    buffers: &Buffers,
    m: usize,
    p: usize,
    mode: Mode,
    needs: AttributeNeeds,
) -> Result<MeshData> {
    let data = decode(cx, root, buffers, m, p, mode, needs)?;
    add_tangents(cx, root, m, p, needs, data)
}

/// MikkTSpace tangents for decoded (and posed) primitive `p` of mesh `m`
/// where its material has a normal map and it has no TANGENT.
pub(super) fn add_tangents(
    cx: &mut Cx,
    root: &json::Root,
    m: usize,
    p: usize,
    needs: AttributeNeeds,
    mut data: MeshData,
) -> Result<MeshData> {
    if needs.tangents {
        let item = primitive_item(root, m, p);
        match ensure_tangents(&mut data).map_err(|e| cx.err(&item, e))? {
            TangentSource::Generated {
                fallback_corners, ..
            } if fallback_corners > 0 => cx.warn(
                &item,
                format!(
                    "{fallback_corners} triangle corners have degenerate texture coordinates: their MikkTSpace tangents are a fallback"
                ),
            ),
            _ => {}
        }
    }
    Ok(data)
}

/// A primitive shared by its unchanged instances: decoded once, the last
/// of them taking the decoded data.
pub(super) fn shared(
    cx: &mut Cx,
    decoded: &mut std::collections::HashMap<(usize, usize), MeshData>,
    uses: &mut std::collections::HashMap<(usize, usize), usize>,
    key: (usize, usize),
    decode: &mut dyn FnMut(&mut Cx) -> Result<MeshData>,
) -> Result<MeshData> {
    let left = uses.get_mut(&key).expect("counted when planned");
    *left -= 1;
    Ok(match (decoded.remove(&key), *left) {
        (Some(d), 0) => d,
        (None, 0) => decode(cx)?,
        (known, _) => {
            let d = match known {
                Some(d) => d,
                None => decode(cx)?,
            };
            decoded.insert(key, d.clone());
            d
        }
    })
}

/// TEXCOORD_n, COLOR_0 and TANGENT as `needs` asks, from the Draco stream
/// where it maps them, else from their accessors; each must have one
/// value per position. A set `needs` asks for is present (checked before
/// decoding: [`missing_set`]); COLOR_0 and TANGENT may be absent.
#[allow(clippy::too_many_arguments)]
fn read_extra_attributes(
    cx: &mut Cx,
    root: &json::Root,
    buffers: &Buffers,
    prim: &json::mesh::Primitive,
    item: &str,
    stream: Option<&draco::DracoPrimitive>,
    needs: AttributeNeeds,
    data: &mut MeshData,
) -> Result<()> {
    let n = data.positions.len();
    let channel =
        |semantic: Semantic, attribute: Attribute| -> Result<Option<quantization::Channel>> {
            let Some(a) = prim
                .attributes
                .get(&Checked::Valid(semantic.clone()))
                .map(|a| a.value())
            else {
                return Ok(None);
            };
            let name = semantic.to_string();
            let c = match stream.and_then(|s| s.channels.get(&name)) {
                Some(c) => c.clone(),
                None => accessor::read_channel(cx, root, buffers, a, attribute, &name)?,
            };
            if c.len() != n {
                return Err(cx.err(
                    item,
                    format!(
                        "{name} (accessors[{a}]) has {} elements but POSITION has {n}",
                        c.len()
                    ),
                ));
            }
            Ok(Some(c))
        };
    for set in 0..needs.uv_sets {
        let uvs = channel(Semantic::TexCoords(set), Attribute::TexCoord)?
            .map(|c| c.vec2s().into_iter().map(glam::Vec2::from).collect())
            .unwrap_or_default();
        data.uvs.push(uvs);
    }
    if needs.colors {
        data.colors = channel(Semantic::Colors(0), Attribute::Color)?
            .map(|c| c.vec4s().into_iter().map(glam::Vec4::from).collect());
    }
    if needs.tangents {
        data.tangents = channel(Semantic::Tangents, Attribute::Tangent)?
            .map(|c| c.vec4s().into_iter().map(glam::Vec4::from).collect());
    }
    Ok(())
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
