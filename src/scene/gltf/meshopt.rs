//! EXT_meshopt_compression (and its successor KHR_meshopt_compression,
//! the same JSON): a compressed bufferView is decoded, before any accessor
//! is read, into the plain bytes its accessors then read as usual.
//!
//! The extension object gives the compressed range (`buffer`,
//! `byteOffset`, `byteLength`), the layout (`count` elements of
//! `byteStride` bytes), the `mode` (ATTRIBUTES, TRIANGLES, INDICES) and
//! for ATTRIBUTES a `filter` (NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL,
//! COLOR). The parent bufferView's own buffer may be a *fallback*: a
//! placeholder with no data (`{"byteLength": N}`), which is never read for
//! a compressed view (and never loaded when nothing else uses it).
//!
//! Decoding is meshoptimizer's C++ decoder (the `meshopt` crate), called
//! through its C functions because glTF gives the stride at run time.
//! Before anything is allocated: every rule of the extension on
//! stride/count/mode/filter (the C code asserts some of them), the parent
//! byteLength equal to count·byteStride, the compressed range inside its
//! buffer, the stream at least as long as the codec needs for `count`
//! elements ([`least_stream_bytes`]: a stream that lies about its count is
//! refused here, not after a huge allocation), and the total decoded bytes
//! of the file at most [`MAX_DECODED_BYTES`].

use gltf::json;
use serde_json::Value;

use super::Cx;
use crate::error::Result;

/// Most bytes the compressed bufferViews of one file may decode to, in
/// total: as much as the largest file glint reads (2 GiB), so a
/// compressed model costs no more memory than the largest plain one.
pub const MAX_DECODED_BYTES: u64 = crate::limits::MAX_MODEL_BYTES;

/// The extension names, each with the same JSON.
const NAMES: [&str; 2] = ["EXT_meshopt_compression", "KHR_meshopt_compression"];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Attributes,
    Triangles,
    Indices,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Filter {
    None,
    Octahedral,
    Quaternion,
    Exponential,
    Color,
}

impl Mode {
    fn name(self) -> &'static str {
        match self {
            Mode::Attributes => "ATTRIBUTES",
            Mode::Triangles => "TRIANGLES",
            Mode::Indices => "INDICES",
        }
    }
}

impl Filter {
    fn name(self) -> &'static str {
        match self {
            Filter::None => "NONE",
            Filter::Octahedral => "OCTAHEDRAL",
            Filter::Quaternion => "QUATERNION",
            Filter::Exponential => "EXPONENTIAL",
            Filter::Color => "COLOR",
        }
    }
}

/// A compressed bufferView, read and checked from its extension object.
#[derive(Debug, Clone)]
pub(super) struct Compressed {
    /// `bufferViews[v].extensions.EXT_meshopt_compression`, for messages.
    item: String,
    pub buffer: usize,
    offset: u64,
    length: u64,
    stride: u64,
    count: u64,
    mode: Mode,
    filter: Filter,
}

/// The extension object of bufferView `view`, if it has one.
fn extension(view: &json::buffer::View) -> Option<(&'static str, &Value)> {
    let others = &view.extensions.as_ref()?.others;
    NAMES.iter().find_map(|&n| others.get(n).map(|v| (n, v)))
}

/// Whether buffer `index` is tagged as a fallback (placeholder) buffer.
pub(super) fn is_fallback(root: &json::Root, index: usize) -> bool {
    let Some(ext) = root.buffers[index].extensions.as_ref() else {
        return false;
    };
    NAMES.iter().any(|&n| {
        ext.others
            .get(n)
            .and_then(|e| e.get("fallback"))
            .and_then(Value::as_bool)
            == Some(true)
    })
}

/// The compression of bufferView `view`, checked against the extension's
/// rules (but not yet against the data), or `None` for a plain view.
pub(super) fn compression(cx: &Cx, root: &json::Root, view: usize) -> Result<Option<Compressed>> {
    let v = &root.buffer_views[view];
    let Some((name, ext)) = extension(v) else {
        return Ok(None);
    };
    let item = format!("bufferViews[{view}].extensions.{name}");
    let field = |key: &str| format!("{item}.{key}");
    let uint = |key: &str, default: Option<u64>| -> Result<u64> {
        match ext.get(key) {
            Some(x) => x
                .as_u64()
                .ok_or_else(|| cx.err(field(key), format!("{x} is not a non-negative integer"))),
            None => default.ok_or_else(|| cx.err(field(key), "is missing")),
        }
    };
    let text = |key: &str, default: Option<&'static str>| -> Result<String> {
        match ext.get(key) {
            Some(Value::String(s)) => Ok(s.clone()),
            Some(x) => Err(cx.err(field(key), format!("{x} is not a string"))),
            None => default
                .map(str::to_string)
                .ok_or_else(|| cx.err(field(key), "is missing")),
        }
    };
    let buffer = uint("buffer", None)?;
    if buffer >= root.buffers.len() as u64 {
        return Err(cx.err(
            field("buffer"),
            format!(
                "refers to buffers[{buffer}], but the model has {} buffers",
                root.buffers.len()
            ),
        ));
    }
    let buffer = buffer as usize;
    let offset = uint("byteOffset", Some(0))?;
    let length = uint("byteLength", None)?;
    let stride = uint("byteStride", None)?;
    let count = uint("count", None)?;
    let mode = match text("mode", None)?.as_str() {
        "ATTRIBUTES" => Mode::Attributes,
        "TRIANGLES" => Mode::Triangles,
        "INDICES" => Mode::Indices,
        m => {
            return Err(cx.err(
                field("mode"),
                format!("\"{m}\" is not ATTRIBUTES, TRIANGLES or INDICES"),
            ));
        }
    };
    let filter = match text("filter", Some("NONE"))?.as_str() {
        "NONE" => Filter::None,
        "OCTAHEDRAL" => Filter::Octahedral,
        "QUATERNION" => Filter::Quaternion,
        "EXPONENTIAL" => Filter::Exponential,
        "COLOR" => Filter::Color,
        f => {
            return Err(cx.err(
                field("filter"),
                format!("\"{f}\" is not NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL or COLOR"),
            ));
        }
    };
    let c = Compressed {
        item,
        buffer,
        offset,
        length,
        stride,
        count,
        mode,
        filter,
    };
    check_layout(cx, v, &c)?;
    Ok(Some(c))
}

/// The extension's rules on the layout (each one the C decoder would
/// otherwise assert or misread).
fn check_layout(cx: &Cx, parent: &json::buffer::View, c: &Compressed) -> Result<()> {
    let (s, n) = (c.stride, c.count);
    let bad = |why: String| Err(cx.err(&c.item, why));
    let stride_ok = match (c.mode, c.filter) {
        (Mode::Attributes, Filter::None | Filter::Exponential) => s > 0 && s <= 256 && s % 4 == 0,
        (Mode::Attributes, Filter::Octahedral | Filter::Color) => s == 4 || s == 8,
        (Mode::Attributes, Filter::Quaternion) => s == 8,
        (Mode::Triangles | Mode::Indices, Filter::None) => s == 2 || s == 4,
        (Mode::Triangles | Mode::Indices, f) => {
            return bad(format!(
                "the {} filter is for ATTRIBUTES only; {} data takes NONE",
                f.name(),
                c.mode.name()
            ));
        }
    };
    if !stride_ok {
        let need = match (c.mode, c.filter) {
            (Mode::Attributes, Filter::None | Filter::Exponential) => {
                "a multiple of 4 from 4 to 256"
            }
            (Mode::Attributes, Filter::Quaternion) => "8",
            _ => "2 or 4 for indices, 4 or 8 for this filter",
        };
        return bad(format!(
            "byteStride {s} is not allowed here: it must be {need}"
        ));
    }
    if c.mode == Mode::Triangles && n % 3 != 0 {
        return bad(format!("count {n} of TRIANGLES is not a multiple of 3"));
    }
    if let Some(ps) = parent.byte_stride.filter(|ps| ps.0 as u64 != s) {
        return bad(format!(
            "byteStride {s} differs from the bufferView's byteStride {}",
            ps.0
        ));
    }
    let decoded = s as u128 * n as u128;
    if decoded != parent.byte_length.0 as u128 {
        return bad(format!(
            "count {n} × byteStride {s} = {decoded} bytes, but the bufferView's byteLength is {}",
            parent.byte_length.0
        ));
    }
    Ok(())
}

/// The fewest bytes a stream of `count` elements of `stride` bytes can
/// have in `mode` (and, for ATTRIBUTES, in the vertex codec version its
/// first byte names), by the bitstream's layout: the decoder refuses
/// anything shorter, so shorter streams are refused before allocating.
///
/// - TRIANGLES: the header byte, a code byte per triangle, 16 bytes of
///   data-end padding.
/// - INDICES: the header byte, a byte per index, 4 bytes of padding.
/// - ATTRIBUTES v0: the header byte; per block of up to
///   min(8192/stride & !15, 256) elements and per byte of the element,
///   the 2-bit group headers of its 16-element groups (whole bytes); the
///   tail, the baseline element padded to 32 bytes.
/// - ATTRIBUTES v1: the header byte; per block, one control byte per 4
///   bytes of the element (a block of zero deltas needs nothing more);
///   the tail, the element and its channel bytes, padded to 24 bytes.
///
/// `None`: an unknown vertex codec version.
fn least_stream_bytes(mode: Mode, stride: u64, count: u64, header: Option<u8>) -> Option<u128> {
    let (s, n) = (stride as u128, count as u128);
    match mode {
        Mode::Triangles => Some(1 + n / 3 + 16),
        Mode::Indices => Some(1 + n + 4),
        Mode::Attributes => {
            let block = ((8192 / s) & !15).min(256);
            let blocks = n / block;
            let rest = n % block;
            let groups_bytes = |elements: u128| elements.div_ceil(16).div_ceil(4);
            match header {
                Some(0xa0) | None => {
                    let per_byte = blocks * groups_bytes(block) + groups_bytes(rest);
                    Some(1 + s * per_byte + s.max(32))
                }
                Some(0xa1) => {
                    let all_blocks = n.div_ceil(block);
                    Some(1 + all_blocks * (s / 4) + (s + s / 4).max(24))
                }
                Some(_) => None,
            }
        }
    }
}

/// Decodes a bufferView compressed as `c`, whose extension's buffer holds
/// `data`, charging its size to `budget` (bytes still allowed).
pub(super) fn decode_view(
    cx: &Cx,
    data: &[u8],
    c: &Compressed,
    budget: &mut u64,
) -> Result<DecodedView> {
    let end = c.offset.checked_add(c.length);
    let Some(end) = end.filter(|&e| e <= data.len() as u64) else {
        return Err(cx.err(
            format!("{}.byteLength", c.item),
            format!(
                "bytes {}..{} run past the end of buffers[{}] ({} bytes)",
                c.offset,
                c.offset as u128 + c.length as u128,
                c.buffer,
                data.len()
            ),
        ));
    };
    let src = &data[c.offset as usize..end as usize];
    let size = c.stride * c.count; // checked equal to a u64 byteLength
    if size > *budget {
        return Err(cx.err(
            &c.item,
            format!(
                "decodes to {size} bytes, which brings the model's decompressed data over glint's limit of {MAX_DECODED_BYTES} bytes"
            ),
        ));
    }
    let header = (c.mode == Mode::Attributes)
        .then(|| src.first().copied())
        .flatten();
    let Some(least) = least_stream_bytes(c.mode, c.stride, c.count, header) else {
        return Err(cx.err(
            &c.item,
            format!(
                "the stream starts with byte {:#04x}, not a meshopt vertex codec header (0xa0 or 0xa1)",
                header.unwrap_or(0)
            ),
        ));
    };
    if (src.len() as u128) < least {
        return Err(cx.err(
            &c.item,
            format!(
                "truncated or lying: {} elements of {} bytes need a stream of at least {least} bytes, but byteLength is {}",
                c.count,
                c.stride,
                src.len()
            ),
        ));
    }
    let bytes = decode(src, c).map_err(|rc| {
        cx.err(
            &c.item,
            format!(
                "the {} stream ({} bytes for {} elements of {} bytes) does not decode: meshopt error {rc} ({})",
                c.mode.name(),
                src.len(),
                c.count,
                c.stride,
                if rc == -2 { "truncated" } else { "malformed" }
            ),
        )
    })?;
    *budget -= size;
    Ok(bytes)
}

/// Runs the decoder and the filter; `Err` is meshopt's return code.
/// Preconditions (checked by [`compression`]): the stride/count/filter
/// rules of [`check_layout`].
fn decode(src: &[u8], c: &Compressed) -> std::result::Result<DecodedView, i32> {
    let (count, stride) = (c.count as usize, c.stride as usize);
    let size = count * stride;
    // u32 words: the filters read 4-byte aligned data.
    let mut words = vec![0u32; size.div_ceil(4)];
    let dst = words.as_mut_ptr().cast::<std::ffi::c_void>();
    use meshopt::ffi;
    // SAFETY: `dst` holds at least count·stride bytes; `src` is a valid
    // slice; the stride and count satisfy every precondition the C
    // functions state (checked in `check_layout`), and the decoders are
    // documented as safe for untrusted input.
    let rc = unsafe {
        match c.mode {
            Mode::Attributes => {
                ffi::meshopt_decodeVertexBuffer(dst, count, stride, src.as_ptr(), src.len())
            }
            Mode::Triangles => {
                ffi::meshopt_decodeIndexBuffer(dst, count, stride, src.as_ptr(), src.len())
            }
            Mode::Indices => {
                ffi::meshopt_decodeIndexSequence(dst, count, stride, src.as_ptr(), src.len())
            }
        }
    };
    if rc != 0 {
        return Err(rc);
    }
    // SAFETY: as above; the filters only transform the decoded bytes in
    // place, and their stride rules are checked in `check_layout`.
    unsafe {
        match c.filter {
            Filter::None => {}
            Filter::Octahedral => ffi::meshopt_decodeFilterOct(dst, count, stride),
            Filter::Quaternion => ffi::meshopt_decodeFilterQuat(dst, count, stride),
            Filter::Exponential => ffi::meshopt_decodeFilterExp(dst, count, stride),
            Filter::Color => ffi::meshopt_decodeFilterColor(dst, count, stride),
        }
    }
    Ok(DecodedView { words, len: size })
}

/// The decoded bytes of a bufferView, held in u32 words because the
/// filters work on 4-byte aligned data.
#[derive(Debug, Clone)]
pub(super) struct DecodedView {
    words: Vec<u32>,
    len: usize,
}

impl DecodedView {
    /// The bytes (the bufferView's byteLength of them), in the order the
    /// decoder wrote them: glTF's little-endian layout.
    pub fn bytes(&self) -> &[u8] {
        // SAFETY: the words are initialized, u8 has alignment 1, and
        // `len` <= 4·words.len() bytes lie inside the allocation.
        unsafe { std::slice::from_raw_parts(self.words.as_ptr().cast::<u8>(), self.len) }
    }
}

#[cfg(test)]
#[path = "meshopt_tests.rs"]
mod tests;
