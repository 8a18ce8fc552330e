//! KHR_draco_mesh_compression: a primitive whose extension names a
//! bufferView holding a Draco mesh stream, decoded by the pure-Rust
//! `draco-core` decoder into a [`DracoPrimitive`].
//!
//! The extension's `attributes` map a glTF semantic to the Draco
//! attribute's *unique id*. Every semantic glint or its texture work uses
//! (POSITION, NORMAL, TANGENT, TEXCOORD_n, COLOR_n) is decoded, checked
//! against its accessor and dequantized like a plain accessor; JOINTS_n,
//! WEIGHTS_n and custom `_NAME` attributes are skipped. The triangles
//! come from the decoded faces (the primitive's `indices` accessor only
//! declares their count). Semantics of the primitive that the extension
//! does not map are read from their accessors as usual (the caller's job).
//!
//! # Hostile streams
//! The accessors "must match the decompressed data" (the extension's
//! words), so their counts are the budget: the decoder runs under
//! [`DecodeLimits`] of at most the declared faces (indices count / 3) and
//! at most [`MAX_BYTES_PER_POINT`] decoded attribute bytes per declared
//! point, and the model's triangle and vertex limits were checked on the
//! same counts before any decoding. draco-core itself grows its buffers
//! as data arrives and refuses reservations the stream cannot back (its
//! `decode_budget`), so a header that declares 2^31 points over a short
//! stream is refused without a large allocation (tests/gltf_compressed.rs
//! measures it). After decoding: the point count must equal every mapped
//! accessor's `count`, the corner count the indices accessor's, every
//! index must name a point, each attribute's component count and type
//! must be its accessor's, and every value must be finite.

use std::collections::{BTreeMap, HashSet};

use draco_core::{DataType, DecodeLimits, DecoderBuffer, FaceIndex, Mesh, MeshDecoder};
use gltf::json;
use gltf::json::accessor::ComponentType;
use gltf::json::validation::Checked;
use serde_json::Value;

use super::Cx;
use super::accessor::{self, Buffers};
use super::quantization::{self, Attribute, Channel};
use crate::error::Result;

/// The extension's name.
pub(super) const EXTENSION: &str = "KHR_draco_mesh_compression";

/// Most decoded attribute bytes per declared point: room for 16 VEC4
/// FLOAT attributes, far more than any glTF primitive carries.
pub const MAX_BYTES_PER_POINT: u64 = 256;

/// A primitive's KHR_draco_mesh_compression object.
#[derive(Debug, Clone)]
pub(super) struct DracoExt {
    /// The bufferView holding the Draco stream.
    pub view: usize,
    /// glTF semantic -> Draco unique id.
    pub attributes: BTreeMap<String, u32>,
}

/// A decoded Draco primitive: what the stream holds, checked against the
/// primitive's accessors.
///
/// For the texture work: `channels` holds every mapped POSITION, NORMAL,
/// TANGENT, TEXCOORD_n and COLOR_n, keyed by its glTF semantic name, as
/// f32 values already dequantized by the accessor's component type and
/// `normalized` flag; [`Channel::vec2s`] gives TEXCOORD_n,
/// [`Channel::vec4s`] TANGENT (xyz, w = handedness) and COLOR_n (RGB gets
/// alpha 1). A semantic missing here is read from its accessor
/// (`accessor::read_channel` with the same [`Attribute`]).
#[derive(Debug, Clone)]
pub(super) struct DracoPrimitive {
    /// Decoded points (vertices): the POSITION accessor's count.
    pub points: usize,
    /// Decoded attributes by glTF semantic (`"TEXCOORD_0"`), each with
    /// `points` elements.
    pub channels: BTreeMap<String, Channel>,
    /// Triangle corners, three per face, each below `points`.
    pub indices: Vec<u32>,
}

/// The role of a semantic in glint, or `None` for semantics it skips.
pub(super) fn attribute_of(semantic: &str) -> Option<Attribute> {
    let set = |prefix: &str| {
        semantic
            .strip_prefix(prefix)
            .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
    };
    match semantic {
        "POSITION" => Some(Attribute::Position),
        "NORMAL" => Some(Attribute::Normal),
        "TANGENT" => Some(Attribute::Tangent),
        _ if set("TEXCOORD_") => Some(Attribute::TexCoord),
        _ if set("COLOR_") => Some(Attribute::Color),
        _ => None,
    }
}

fn extension_value(prim: &json::mesh::Primitive) -> Option<&Value> {
    prim.extensions.as_ref()?.others.get(EXTENSION)
}

/// The accessor of `semantic` in the primitive's `attributes`.
pub(super) fn accessor_of(prim: &json::mesh::Primitive, semantic: &str) -> Option<usize> {
    prim.attributes
        .iter()
        .find(|(k, _)| k.to_string() == semantic)
        .map(|(_, a)| a.value())
}

/// The accessors whose data the primitive's Draco stream supplies (so
/// they need no bufferView and are not read), read leniently: its indices
/// and its mapped attributes; empty without the extension.
/// [`extension`] checks the extension properly.
pub(super) fn stream_accessors(prim: &json::mesh::Primitive) -> Vec<usize> {
    let Some(ext) = extension_value(prim) else {
        return Vec::new();
    };
    let mut out: Vec<usize> = prim.indices.map(|i| i.value()).into_iter().collect();
    if let Some(map) = ext.get("attributes").and_then(Value::as_object) {
        out.extend(map.keys().filter_map(|k| accessor_of(prim, k)));
    }
    out
}

/// [`stream_accessors`] over every primitive of the document.
pub(super) fn all_stream_accessors(root: &json::Root) -> HashSet<usize> {
    root.meshes
        .iter()
        .flat_map(|m| &m.primitives)
        .flat_map(stream_accessors)
        .collect()
}

/// The primitive's extension, checked (bufferView in range, ids valid), or
/// `None` when it has none. `item` names the primitive.
pub(super) fn extension(
    cx: &Cx,
    root: &json::Root,
    prim: &json::mesh::Primitive,
    item: &str,
) -> Result<Option<DracoExt>> {
    let Some(ext) = extension_value(prim) else {
        return Ok(None);
    };
    let at = format!("{item}.extensions.{EXTENSION}");
    let view = match ext.get("bufferView") {
        Some(v) => v.as_u64().ok_or_else(|| {
            cx.err(
                format!("{at}.bufferView"),
                format!("{v} is not a bufferView index"),
            )
        })?,
        None => return Err(cx.err(format!("{at}.bufferView"), "is missing")),
    };
    if view >= root.buffer_views.len() as u64 {
        return Err(cx.err(
            format!("{at}.bufferView"),
            format!(
                "refers to bufferViews[{view}], but the model has {} bufferViews",
                root.buffer_views.len()
            ),
        ));
    }
    let Some(map) = ext.get("attributes").and_then(Value::as_object) else {
        return Err(cx.err(format!("{at}.attributes"), "is missing or not an object"));
    };
    let mut attributes = BTreeMap::new();
    for (semantic, id) in map {
        let id = id
            .as_u64()
            .filter(|&i| i <= u32::MAX as u64)
            .ok_or_else(|| {
                cx.err(
                    format!("{at}.attributes.{semantic}"),
                    format!("{id} is not a Draco attribute id"),
                )
            })?;
        if accessor_of(prim, semantic).is_none() {
            return Err(cx.err(
                format!("{at}.attributes.{semantic}"),
                "names an attribute the primitive's attributes do not have",
            ));
        }
        attributes.insert(semantic.clone(), id as u32);
    }
    if !attributes.contains_key("POSITION") {
        return Err(cx.err(
            format!("{at}.attributes"),
            "has no POSITION: glint needs the positions from the Draco stream",
        ));
    }
    Ok(Some(DracoExt {
        view: view as usize,
        attributes,
    }))
}

/// The Draco data type that stores components of glTF type `c`.
fn data_type_of(c: ComponentType) -> DataType {
    match c {
        ComponentType::I8 => DataType::Int8,
        ComponentType::U8 => DataType::Uint8,
        ComponentType::I16 => DataType::Int16,
        ComponentType::U16 => DataType::Uint16,
        ComponentType::U32 => DataType::Uint32,
        ComponentType::F32 => DataType::Float32,
    }
}

/// Decodes the Draco stream of primitive `prim` (named `item`), whose
/// extension is `ext`.
pub(super) fn decode(
    cx: &Cx,
    root: &json::Root,
    buffers: &Buffers,
    prim: &json::mesh::Primitive,
    item: &str,
    ext: &DracoExt,
) -> Result<DracoPrimitive> {
    let pa = accessor_of(prim, "POSITION").expect("checked by extension()");
    let points = root.accessors[pa].count.0;
    let corners = match prim.indices {
        Some(ia) => {
            let n = root.accessors[ia.value()].count.0;
            if !n.is_multiple_of(3) {
                return Err(cx.err(
                    item,
                    format!(
                        "the indices (accessors[{}]) declare {n} corners, not a multiple of 3 (Draco streams hold triangles)",
                        ia.value()
                    ),
                ));
            }
            n
        }
        None => points,
    };
    let stream = accessor::view_bytes(cx, root, buffers, ext.view)?;
    let limits = DecodeLimits::default()
        .with_max_points(points)
        .with_max_faces(corners / 3)
        .with_max_decoded_bytes(points.saturating_mul(MAX_BYTES_PER_POINT));
    let mut mesh = Mesh::new();
    let mut input = DecoderBuffer::new(stream).with_limits(limits);
    MeshDecoder::new()
        .decode(&mut input, &mut mesh)
        .map_err(|e| {
            cx.err(
                item,
                format!(
                    "the Draco stream in bufferViews[{}] ({} bytes) does not decode: {e}",
                    ext.view,
                    stream.len()
                ),
            )
        })?;
    let n = mesh.num_points();
    if n as u64 != points {
        return Err(cx.err(
            item,
            format!(
                "the Draco stream in bufferViews[{}] decodes {n} points, but POSITION (accessors[{pa}]) declares count {points}",
                ext.view
            ),
        ));
    }
    let faces = mesh.num_faces();
    if faces as u64 * 3 != corners {
        let by = match prim.indices {
            Some(ia) => format!("the indices (accessors[{}])", ia.value()),
            None => "POSITION (without indices)".to_string(),
        };
        return Err(cx.err(
            item,
            format!(
                "the Draco stream in bufferViews[{}] decodes {faces} triangles, but {by} declare {corners} corners",
                ext.view
            ),
        ));
    }
    let mut indices = Vec::with_capacity(faces * 3);
    for f in 0..faces {
        for p in mesh.face(FaceIndex(f as u32)) {
            if p.0 as usize >= n {
                return Err(cx.err(
                    item,
                    format!(
                        "Draco face {f} names point {}, but the stream has {n} points",
                        p.0
                    ),
                ));
            }
            indices.push(p.0);
        }
    }
    let mut channels = BTreeMap::new();
    for (semantic, &id) in &ext.attributes {
        let Some(attribute) = attribute_of(semantic) else {
            continue;
        };
        let a = accessor_of(prim, semantic).expect("checked by extension()");
        let channel = read_attribute(cx, root, &mesh, (semantic, attribute, id), a, item)?;
        channels.insert(semantic.clone(), channel);
    }
    Ok(DracoPrimitive {
        points: n,
        channels,
        indices,
    })
}

/// One decoded attribute, checked against accessor `a`.
fn read_attribute(
    cx: &Cx,
    root: &json::Root,
    mesh: &Mesh,
    (semantic, attribute, id): (&str, Attribute, u32),
    a: usize,
    item: &str,
) -> Result<Channel> {
    let acc = &root.accessors[a];
    let n = mesh.num_points();
    let at = format!("{item}: {semantic} (accessors[{a}])");
    let (Checked::Valid(t), Checked::Valid(c)) = (&acc.type_, &acc.component_type) else {
        return Err(cx.err(format!("accessors[{a}]"), "has an invalid type"));
    };
    let (t, c) = (*t, c.0);
    if !attribute.types().contains(&t) || !attribute.allows(c, acc.normalized) {
        let norm = if acc.normalized { "normalized " } else { "" };
        return Err(cx.err(
            format!("accessors[{a}]"),
            format!(
                "{semantic} must be {}; found {norm}{} {}",
                attribute.allowed_list(),
                quantization::name(c),
                quantization::type_name(t)
            ),
        ));
    }
    if acc.count.0 != n as u64 {
        return Err(cx.err(
            at,
            format!(
                "declares count {}, but the Draco stream decodes {n} points",
                acc.count.0
            ),
        ));
    }
    let Some(att) = mesh.attribute_by_unique_id(id) else {
        return Err(cx.err(
            at,
            format!("the Draco stream has no attribute with unique id {id}"),
        ));
    };
    let components = t.multiplicity();
    if att.num_components() as usize != components {
        return Err(cx.err(
            at,
            format!(
                "the accessor is {} but Draco attribute {id} has {} components",
                quantization::type_name(t),
                att.num_components()
            ),
        ));
    }
    if att.data_type() != data_type_of(c) {
        return Err(cx.err(
            at,
            format!(
                "the accessor is {} but Draco attribute {id} holds {:?} values",
                quantization::name(c),
                att.data_type()
            ),
        ));
    }
    let mut values = att.read_f32s(n, components);
    for v in &mut values {
        *v = quantization::dequantize(c, acc.normalized, *v);
    }
    let channel = Channel { components, values };
    if let Some((i, k)) = channel.first_non_finite() {
        return Err(cx.err(at, format!("Draco point {i} component {k} is not finite")));
    }
    Ok(channel)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn semantics_glint_uses() {
        assert_eq!(attribute_of("POSITION"), Some(Attribute::Position));
        assert_eq!(attribute_of("NORMAL"), Some(Attribute::Normal));
        assert_eq!(attribute_of("TANGENT"), Some(Attribute::Tangent));
        assert_eq!(attribute_of("TEXCOORD_0"), Some(Attribute::TexCoord));
        assert_eq!(attribute_of("TEXCOORD_12"), Some(Attribute::TexCoord));
        assert_eq!(attribute_of("COLOR_0"), Some(Attribute::Color));
        assert_eq!(attribute_of("TEXCOORD_"), None);
        assert_eq!(attribute_of("TEXCOORD_x"), None);
        assert_eq!(attribute_of("JOINTS_0"), None);
        assert_eq!(attribute_of("WEIGHTS_0"), None);
        assert_eq!(attribute_of("_BATCHID"), None);
    }
}

#[cfg(test)]
#[path = "draco_tests.rs"]
mod stream_tests;
