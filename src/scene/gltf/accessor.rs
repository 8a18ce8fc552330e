//! Bounds-checked accessor reading. Every range (accessor in its
//! bufferView, bufferView in its buffer, sparse indices and values) is
//! checked with overflow-free arithmetic before a single element is
//! allocated, so a hostile count is refused at the cost of a comparison.

use std::borrow::Cow;

use glam::Vec3;
use gltf::json;
use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;

use super::Cx;
use crate::error::Result;
use crate::limits::MAX_UNBACKED_COUNT;

/// The loaded buffers (`None` for buffers nothing reads).
pub(super) struct Buffers<'a> {
    pub data: Vec<Option<Cow<'a, [u8]>>>,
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
    match t {
        Some(Type::Scalar) => "SCALAR",
        Some(Type::Vec2) => "VEC2",
        Some(Type::Vec3) => "VEC3",
        Some(Type::Vec4) => "VEC4",
        Some(Type::Mat2) => "MAT2",
        Some(Type::Mat3) => "MAT3",
        Some(Type::Mat4) => "MAT4",
        None => "an invalid type",
    }
}

fn component_name(c: Option<ComponentType>) -> &'static str {
    match c {
        Some(ComponentType::I8) => "BYTE",
        Some(ComponentType::U8) => "UNSIGNED_BYTE",
        Some(ComponentType::I16) => "SHORT",
        Some(ComponentType::U16) => "UNSIGNED_SHORT",
        Some(ComponentType::U32) => "UNSIGNED_INT",
        Some(ComponentType::F32) => "FLOAT",
        None => "an invalid component type",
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
    let buffer = v.buffer.value();
    let data: &[u8] = buffers.data[buffer].as_deref().unwrap_or(&[]);
    let view_start = v.byte_offset.map_or(0, |o| o.0);
    let view_len = v.byte_length.0;
    let view_end = view_start.checked_add(view_len);
    if view_end.is_none_or(|e| e > data.len() as u64) {
        return Err(cx.err(
            format!("bufferViews[{view}]"),
            format!(
                "bytes {view_start}..{} run past the end of buffers[{buffer}] ({} bytes)",
                view_start as u128 + view_len as u128,
                data.len()
            ),
        ));
    }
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
    let start = (view_start + offset.min(view_len)) as usize;
    Ok((
        &data[start..(view_start + view_len) as usize],
        stride as usize,
    ))
}

fn f32_at(b: &[u8], at: usize) -> f32 {
    f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn uint_at(b: &[u8], at: usize, c: ComponentType) -> u32 {
    match c {
        ComponentType::U8 => b[at] as u32,
        ComponentType::U16 => u16::from_le_bytes([b[at], b[at + 1]]) as u32,
        _ => u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]),
    }
}

/// Reads a FLOAT VEC3 accessor (POSITION, NORMAL), sparse included, and
/// refuses non-finite values. `what` names the attribute in messages.
pub(super) fn read_vec3(
    cx: &Cx,
    root: &json::Root,
    buffers: &Buffers,
    index: usize,
    what: &str,
) -> Result<Vec<Vec3>> {
    let item = format!("accessors[{index}]");
    let (t, c) = kind(root, index);
    if t != Some(Type::Vec3) || c != Some(ComponentType::F32) {
        return Err(cx.err(
            &item,
            format!(
                "{what} must be FLOAT VEC3, found {} {} (quantized attributes are not supported)",
                component_name(c),
                type_name(t)
            ),
        ));
    }
    let elem = 12;
    let read = |b: &[u8], at: usize| Vec3::new(f32_at(b, at), f32_at(b, at + 4), f32_at(b, at + 8));
    let values = read_elements(cx, root, buffers, index, elem, Vec3::ZERO, read)?;
    if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(cx.err(
            item,
            format!(
                "{what} element {i} is not finite: [{}, {}, {}]",
                v.x, v.y, v.z
            ),
        ));
    }
    Ok(values)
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
