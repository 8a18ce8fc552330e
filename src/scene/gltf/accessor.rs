//! Bounds-checked accessor reading. Every range (accessor in its
//! bufferView, bufferView in its buffer, sparse indices and values) is
//! checked with overflow-free arithmetic before a single element is
//! allocated, so a hostile count is refused at the cost of a comparison.
//! A bufferView compressed by EXT_meshopt_compression is read from its
//! decoded bytes ([`Buffers::decoded`], filled by [`super::meshopt`]).

use std::borrow::Cow;
use std::collections::HashMap;

use glam::Vec3;
use gltf::json;
use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;

use super::Cx;
use super::meshopt::DecodedView;
use super::quantization::{self, Attribute, Channel};
use crate::error::Result;
use crate::limits::MAX_UNBACKED_COUNT;

/// The loaded buffers (`None` for buffers nothing reads), and the decoded
/// bytes of the compressed bufferViews that are read.
pub(super) struct Buffers<'a> {
    pub data: Vec<Option<Cow<'a, [u8]>>>,
    /// bufferView index -> its decompressed bytes (exactly its byteLength).
    pub decoded: HashMap<usize, DecodedView>,
}

/// The accessor's type and component type, for messages and checks.
fn kind(root: &json::Root, index: usize) -> (Option<Type>, Option<ComponentType>) {
    let a = &root.accessors[index];
    let t = match &a.type_ {
        Checked::Valid(t) => Some(*t),
        Checked::Invalid => None,
    };
    let c = match &a.component_type {
        Checked::Valid(c) => Some(c.0),
        Checked::Invalid => None,
    };
    (t, c)
}

fn type_name(t: Option<Type>) -> &'static str {
    t.map_or("an invalid type", quantization::type_name)
}

fn component_name(c: Option<ComponentType>) -> &'static str {
    c.map_or("an invalid component type", quantization::name)
}

/// The bytes of bufferView `view`: its range of its buffer, checked, or
/// its decoded bytes when it is compressed.
pub(super) fn view_bytes<'b>(
    cx: &Cx,
    root: &json::Root,
    buffers: &'b Buffers,
    view: usize,
) -> Result<&'b [u8]> {
    if let Some(bytes) = buffers.decoded.get(&view) {
        return Ok(bytes.bytes());
    }
    let v = &root.buffer_views[view];
    let buffer = v.buffer.value();
    let data: &[u8] = buffers.data[buffer].as_deref().unwrap_or(&[]);
    let view_start = v.byte_offset.map_or(0, |o| o.0);
    let view_len = v.byte_length.0;
    let view_end = view_start.checked_add(view_len);
    match view_end {
        Some(end) if end <= data.len() as u64 => Ok(&data[view_start as usize..end as usize]),
        _ => Err(cx.err(
            format!("bufferViews[{view}]"),
            format!(
                "bytes {view_start}..{} run past the end of buffers[{buffer}] ({} bytes)",
                view_start as u128 + view_len as u128,
                data.len()
            ),
        )),
    }
}

/// Where elements sit: `count` elements of `elem` bytes from `offset` in
/// bufferView `view`, the view's byteStride apart unless `tight`.
struct Span {
    view: usize,
    offset: u64,
    count: u64,
    elem: u64,
    tight: bool,
}

/// The checked byte slice (from the first element to the end of the view)
/// that holds `span`, and the stride.
fn view_range<'b>(
    cx: &Cx,
    root: &json::Root,
    buffers: &'b Buffers,
    item: &str,
    span: Span,
) -> Result<(&'b [u8], usize)> {
    let Span {
        view,
        offset,
        count,
        elem,
        tight,
    } = span;
    let v = &root.buffer_views[view];
    let data = view_bytes(cx, root, buffers, view)?;
    let view_len = data.len() as u64;
    let stride = match (v.byte_stride, tight) {
        (Some(s), false) => s.0 as u64,
        _ => elem,
    };
    if stride < elem {
        return Err(cx.err(
            format!("bufferViews[{view}].byteStride"),
            format!("{stride} is smaller than the {elem}-byte elements of {item}"),
        ));
    }
    if count > 0 {
        // offset + (count - 1)·stride + elem <= view_len, in u128: no overflow.
        let need = offset as u128 + (count as u128 - 1) * stride as u128 + elem as u128;
        if need > view_len as u128 {
            return Err(cx.err(
                item,
                format!(
                    "{count} elements of {elem} bytes (stride {stride}) from byteOffset {offset} need {need} bytes, but bufferViews[{view}] holds {view_len}"
                ),
            ));
        }
    }
    Ok((&data[offset.min(view_len) as usize..], stride as usize))
}

fn uint_at(b: &[u8], at: usize, c: ComponentType) -> u32 {
    match c {
        ComponentType::U8 => b[at] as u32,
        ComponentType::U16 => u16::from_le_bytes([b[at], b[at + 1]]) as u32,
        _ => u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]),
    }
}

/// Reads a vertex attribute accessor in any format the
/// [`quantization`] table allows for `attribute`, dequantized to f32,
/// sparse included, and refuses non-finite values. `what` names the
/// attribute in messages (`POSITION`, `TEXCOORD_1`).
pub(super) fn read_channel(
    cx: &Cx,
    root: &json::Root,
    buffers: &Buffers,
    index: usize,
    attribute: Attribute,
    what: &str,
) -> Result<Channel> {
    let item = format!("accessors[{index}]");
    let a = &root.accessors[index];
    let (t, c) = kind(root, index);
    let format = t
        .zip(c)
        .filter(|&(t, c)| attribute.types().contains(&t) && attribute.allows(c, a.normalized));
    let Some((t, c)) = format else {
        let norm = if a.normalized { "normalized " } else { "" };
        return Err(cx.err(
            &item,
            format!(
                "{what} must be {}; found {norm}{} {}",
                attribute.allowed_list(),
                component_name(c),
                type_name(t)
            ),
        ));
    };
    let components = t.multiplicity();
    let normalized = a.normalized;
    let elem = (components * c.size()) as u64;
    let zero = [0.0f32; 4];
    let read = |b: &[u8], at: usize| {
        let mut v = [0.0f32; 4];
        for (k, slot) in v.iter_mut().enumerate().take(components) {
            *slot =
                quantization::dequantize(c, normalized, quantization::raw_component(b, at, c, k));
        }
        v
    };
    let elements = read_elements(cx, root, buffers, index, elem, zero, read)?;
    let channel = Channel {
        components,
        values: elements
            .iter()
            .flat_map(|v| v[..components].iter().copied())
            .collect(),
    };
    if let Some((i, _)) = channel.first_non_finite() {
        let shown: Vec<String> = channel.values[i * components..(i + 1) * components]
            .iter()
            .map(|v| v.to_string())
            .collect();
        return Err(cx.err(
            item,
            format!("{what} element {i} is not finite: [{}]", shown.join(", ")),
        ));
    }
    Ok(channel)
}

/// Reads a POSITION or NORMAL accessor (see [`read_channel`]).
pub(super) fn read_vec3(
    cx: &Cx,
    root: &json::Root,
    buffers: &Buffers,
    index: usize,
    attribute: Attribute,
    what: &str,
) -> Result<Vec<Vec3>> {
    Ok(read_channel(cx, root, buffers, index, attribute, what)?.vec3s())
}

/// Adds the bufferViews accessor `a` reads (its own and its sparse ones).
pub(super) fn views_of(root: &json::Root, a: usize, views: &mut std::collections::BTreeSet<usize>) {
    let acc = &root.accessors[a];
    if let Some(v) = acc.buffer_view {
        views.insert(v.value());
    }
    if let Some(s) = &acc.sparse {
        views.insert(s.indices.buffer_view.value());
        views.insert(s.values.buffer_view.value());
    }
}

/// Reads a MAT4 FLOAT accessor (a skin's inverseBindMatrices), column
/// major as glTF stores it, refusing non-finite values.
pub(super) fn read_matrices(
    cx: &Cx,
    root: &json::Root,
    buffers: &Buffers,
    index: usize,
    what: &str,
) -> Result<Vec<glam::Mat4>> {
    let item = format!("accessors[{index}]");
    let (t, c) = kind(root, index);
    if (t, c) != (Some(Type::Mat4), Some(ComponentType::F32)) || root.accessors[index].normalized {
        return Err(cx.err(
            item,
            format!(
                "{what} must be MAT4 FLOAT; found {} {}",
                component_name(c),
                type_name(t)
            ),
        ));
    }
    let read = |b: &[u8], at: usize| {
        glam::Mat4::from_cols_array(&std::array::from_fn(|k| {
            quantization::raw_component(b, at, ComponentType::F32, k)
        }))
    };
    let m = read_elements(cx, root, buffers, index, 64, glam::Mat4::ZERO, read)?;
    if let Some(k) = m.iter().position(|m| !m.is_finite()) {
        return Err(cx.err(item, format!("{what} element {k} is not finite")));
    }
    Ok(m)
}

/// Reads an index accessor: SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or
/// UNSIGNED_INT.
pub(super) fn read_indices(
    cx: &Cx,
    root: &json::Root,
    buffers: &Buffers,
    index: usize,
) -> Result<Vec<u32>> {
    let (t, c) = kind(root, index);
    let c = match (t, c) {
        (
            Some(Type::Scalar),
            Some(c @ (ComponentType::U8 | ComponentType::U16 | ComponentType::U32)),
        ) => c,
        _ => {
            return Err(cx.err(
                format!("accessors[{index}]"),
                format!(
                    "indices must be SCALAR UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT, found {} {}",
                    type_name(t),
                    component_name(c)
                ),
            ));
        }
    };
    let elem = c.size() as u64;
    read_elements(cx, root, buffers, index, elem, 0u32, |b, at| {
        uint_at(b, at, c)
    })
}

/// The common part: base values from the bufferView (or zeros), then the
/// sparse substitutions.
fn read_elements<T: Copy>(
    cx: &Cx,
    root: &json::Root,
    buffers: &Buffers,
    index: usize,
    elem: u64,
    zero: T,
    read: impl Fn(&[u8], usize) -> T,
) -> Result<Vec<T>> {
    let item = format!("accessors[{index}]");
    let a = &root.accessors[index];
    let count = a.count.0;
    let offset = a.byte_offset.map_or(0, |o| o.0);
    let mut values = match a.buffer_view {
        Some(view) => {
            let span = Span {
                view: view.value(),
                offset,
                count,
                elem,
                tight: false,
            };
            let (bytes, stride) = view_range(cx, root, buffers, &item, span)?;
            (0..count as usize)
                .map(|i| read(bytes, i * stride))
                .collect::<Vec<T>>()
        }
        None => {
            if count > MAX_UNBACKED_COUNT {
                return Err(cx.err(
                    &item,
                    format!(
                        "count {count} without a bufferView (all zeros) is over glint's limit of {MAX_UNBACKED_COUNT} for such accessors"
                    ),
                ));
            }
            vec![zero; count as usize]
        }
    };
    if let Some(sparse) = &a.sparse {
        let n = sparse.count.0;
        if n > count {
            return Err(cx.err(
                format!("{item}.sparse.count"),
                format!("{n} is larger than the accessor's count {count}"),
            ));
        }
        let ic = match &sparse.indices.component_type {
            Checked::Valid(c) => c.0,
            Checked::Invalid => {
                return Err(cx.err(format!("{item}.sparse.indices.componentType"), "is invalid"));
            }
        };
        let ie = ic.size() as u64;
        let i_item = format!("{item}.sparse.indices");
        let v_item = format!("{item}.sparse.values");
        let indices = Span {
            view: sparse.indices.buffer_view.value(),
            offset: sparse.indices.byte_offset.0,
            count: n,
            elem: ie,
            tight: true,
        };
        let (ib, _) = view_range(cx, root, buffers, &i_item, indices)?;
        let values_span = Span {
            view: sparse.values.buffer_view.value(),
            offset: sparse.values.byte_offset.0,
            count: n,
            elem,
            tight: true,
        };
        let (vb, _) = view_range(cx, root, buffers, &v_item, values_span)?;
        for k in 0..n as usize {
            let at = uint_at(ib, k * ie as usize, ic) as usize;
            let Some(slot) = values.get_mut(at) else {
                return Err(cx.err(
                    i_item,
                    format!("index {at} (element {k}) is out of range: the accessor has {count} elements"),
                ));
            };
            *slot = read(vb, k * elem as usize);
        }
    }
    Ok(values)
}
