//! The file itself: the GLB container (header and chunks), the JSON
//! document (parsed, version-checked, validated) and the buffers.

use super::json_path::json_path;
use std::borrow::Cow;
use std::io::Read;
use std::path::Path;

use gltf::json;
use gltf::json::validation::{Error as Invalid, Validate};

use super::Cx;
use super::uri::{self, Reach, Source};
use crate::error::{Error, Result};
use crate::limits::{MAX_MODEL_BYTES, check_memory};

/// Extensions a model may require: glint implements them, or they only
/// concern what glint ignores (variants), or the textures that need them
/// are refused one by one where they have no plain source (KTX2, AVIF,
/// DDS images).
const USABLE_REQUIRED: &[&str] = &[
    "KHR_draco_mesh_compression",
    "EXT_meshopt_compression",
    "KHR_meshopt_compression",
    "KHR_mesh_quantization",
    "KHR_lights_punctual",
    "KHR_materials_specular",
    "KHR_materials_ior",
    "KHR_materials_emissive_strength",
    "KHR_materials_variants",
    "KHR_texture_transform",
    "KHR_texture_basisu",
    "EXT_texture_webp",
    "EXT_texture_avif",
    "MSFT_texture_dds",
];

/// The JSON document and the GLB's BIN chunk, if any.
pub(super) struct Parsed<'a> {
    pub doc: gltf::Document,
    pub bin: Option<&'a [u8]>,
    pub is_glb: bool,
}

/// Parses `bytes` (the whole file) as GLB or as glTF JSON.
pub(super) fn parse<'a>(cx: &mut Cx, bytes: &'a [u8]) -> Result<Parsed<'a>> {
    if bytes.is_empty() {
        return Err(cx.err("", "the file is empty (0 bytes): not a glTF model"));
    }
    let glb_by_name = cx
        .file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    let (json_bytes, bin, is_glb) = if bytes.starts_with(b"glTF") || glb_by_name {
        let (j, b) = split_glb(cx, bytes)?;
        (j, b, true)
    } else {
        (bytes, None, false)
    };
    let item = if is_glb { "JSON chunk" } else { "" };
    // glTF forbids a byte-order mark, but editors add one: read past it.
    let json_bytes = match json_bytes.strip_prefix(b"\xEF\xBB\xBF") {
        Some(rest) => {
            cx.warn(
                item,
                "the JSON starts with a UTF-8 byte-order mark, which glTF forbids: read past it",
            );
            rest
        }
        None => json_bytes,
    };
    let first = json_bytes.iter().find(|b| !b.is_ascii_whitespace());
    if first != Some(&b'{') {
        return Err(cx.err(
            item,
            "not a glTF file: expected a GLB (starting with \"glTF\") or a JSON object",
        ));
    }
    let mut root: json::Root = serde_json::from_slice(json_bytes)
        .map_err(|e| cx.err(item, format!("not a valid glTF 2.0 JSON document: {e}")))?;
    check_version(cx, &root)?;
    check_required(cx, &root)?;
    // Checked above against what glint can render; the crate's own list
    // would refuse some of them.
    root.extensions_required.clear();
    validate(cx, &root)?;
    Ok(Parsed {
        doc: gltf::Document::from_json_without_validation(root),
        bin,
        is_glb,
    })
}

fn le32(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// Splits a GLB into its JSON chunk and (first) BIN chunk.
fn split_glb<'a>(cx: &mut Cx, bytes: &'a [u8]) -> Result<(&'a [u8], Option<&'a [u8]>)> {
    if bytes.len() < 12 {
        if !bytes.starts_with(&b"glTF"[..bytes.len().min(4)]) {
            return Err(cx.err(
                "",
                format!(
                    "not a GLB file: the magic is {} instead of \"glTF\"",
                    show_magic(bytes)
                ),
            ));
        }
        return Err(cx.err(
            "GLB header",
            format!(
                "truncated: the 12-byte header is cut off (the file has {} bytes)",
                bytes.len()
            ),
        ));
    }
    if &bytes[..4] != b"glTF" {
        return Err(cx.err(
            "",
            format!(
                "not a GLB file: the magic is {} instead of \"glTF\"",
                show_magic(bytes)
            ),
        ));
    }
    let version = le32(bytes, 4);
    if version != 2 {
        return Err(cx.err(
            "GLB header",
            format!("GLB version {version} is not supported (glTF 2.0 files have version 2)"),
        ));
    }
    let length = le32(bytes, 8) as u64;
    if length != bytes.len() as u64 {
        let why = if length > bytes.len() as u64 {
            "truncated: "
        } else {
            ""
        };
        return Err(cx.err(
            "GLB header",
            format!(
                "{why}the header declares {length} bytes but the file has {}",
                bytes.len()
            ),
        ));
    }
    let mut at = 12usize;
    let mut json = None;
    let mut bin = None;
    let mut index = 0;
    while at < bytes.len() {
        if bytes.len() - at < 8 {
            return Err(cx.err(
                format!("GLB chunk {index}"),
                format!("truncated: the chunk header at byte {at} is cut off"),
            ));
        }
        let len = le32(bytes, at) as usize;
        let kind = &bytes[at + 4..at + 8];
        let name = match kind {
            b"JSON" => "JSON chunk".to_string(),
            b"BIN\0" => "BIN chunk".to_string(),
            _ => format!("GLB chunk {index} ({})", show_magic(kind)),
        };
        let left = bytes.len() - at - 8;
        if len > left {
            return Err(cx.err(
                name,
                format!("the chunk length {len} runs past the end of the file (only {left} bytes follow its header at byte {at})"),
            ));
        }
        let data = &bytes[at + 8..at + 8 + len];
        match (index, kind) {
            (0, b"JSON") => json = Some(data),
            (0, _) => return Err(cx.err(name, "the first GLB chunk must be the JSON chunk")),
            (_, b"JSON") => return Err(cx.err(name, "a second JSON chunk")),
            (1, b"BIN\0") => bin = Some(data),
            (_, b"BIN\0") => cx.warn(&name, "a second BIN chunk is ignored"),
            _ => {} // Unknown chunks are skipped, as the spec asks.
        }
        at += 8 + len;
        index += 1;
    }
    let Some(json) = json else {
        return Err(cx.err("GLB header", "the GLB has no JSON chunk"));
    };
    Ok((json, bin))
}

fn show_magic(b: &[u8]) -> String {
    let head = &b[..b.len().min(4)];
    format!("\"{}\"", head.escape_ascii())
}

fn check_version(cx: &Cx, root: &json::Root) -> Result<()> {
    let major = |v: &str| v.split('.').next().map(str::to_string).unwrap_or_default();
    if major(&root.asset.version) != "2" {
        return Err(cx.err(
            "asset.version",
            format!(
                "glTF version \"{}\" is not supported: glint reads glTF 2.x",
                root.asset.version
            ),
        ));
    }
    if let Some(min) = root.asset.min_version.as_ref().filter(|m| *m != "2.0") {
        return Err(cx.err(
            "asset.minVersion",
            format!("the model needs glTF \"{min}\": glint reads glTF 2.0"),
        ));
    }
    Ok(())
}

fn check_required(cx: &Cx, root: &json::Root) -> Result<()> {
    for (i, ext) in root.extensions_required.iter().enumerate() {
        if USABLE_REQUIRED.contains(&ext.as_str()) {
            continue;
        }
        return Err(cx.err(
            format!("extensionsRequired[{i}]"),
            format!(
                "the model requires the glTF extension {ext}, which glint does not support; re-export the model without it"
            ),
        ));
    }
    Ok(())
}

/// The crate's validation (references in range, enums known, required
/// fields present), reported as the first problem plus a count. Missing
/// POSITION min/max is tolerated: glint computes its own bounds; so is a
/// missing bufferView of an accessor a Draco stream fills (the stream and
/// the accessor's counts are checked when it is decoded).
fn validate(cx: &Cx, root: &json::Root) -> Result<()> {
    // gltf-json 1.4.1's primitive hook indexes `accessors` with the POSITION
    // index before checking it (and panics when it is out of range): check
    // it here first.
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let position = prim.attributes.get(&json::validation::Checked::Valid(
                json::mesh::Semantic::Positions,
            ));
            if let Some(a) = position.filter(|a| a.value() >= root.accessors.len()) {
                return Err(cx.err(
                    format!("meshes[{m}].primitives[{p}].attributes.POSITION"),
                    format!(
                        "invalid glTF: refers to accessors[{}], but the model has {} accessors",
                        a.value(),
                        root.accessors.len()
                    ),
                ));
            }
        }
    }
    // Accessors filled from a Draco stream have no bufferView.
    let from_stream: Vec<String> = super::draco::all_stream_accessors(root)
        .into_iter()
        .map(|a| format!("accessors[{a}].bufferView"))
        .collect();
    // A texture may take its image from an extension (EXT_texture_webp,
    // KHR_texture_basisu, ...) instead of `source`; the loader refuses it
    // where it is used and has no image glint decodes.
    let from_extension: Vec<String> = root
        .textures
        .iter()
        .enumerate()
        .filter(|(_, t)| {
            t.extensions
                .as_ref()
                .is_some_and(|e| e.others.values().any(|v| v.get("source").is_some()))
        })
        .map(|(i, _)| format!("textures[{i}].source"))
        .collect();
    let mut problems = Vec::new();
    root.validate(root, json::Path::new, &mut |path, error| {
        let path = path();
        let tolerated = error == Invalid::Missing
            && (path.as_str().ends_with("[\"POSITION\"].min")
                || path.as_str().ends_with("[\"POSITION\"].max")
                || from_stream.iter().any(|p| p == path.as_str())
                || from_extension.iter().any(|p| p == path.as_str()));
        if !tolerated {
            problems.push((path, error));
        }
    });
    let Some((path, error)) = problems.first() else {
        return Ok(());
    };
    let why = match error {
        Invalid::IndexOutOfBounds => "refers to an item that does not exist",
        Invalid::Invalid => "has an invalid value",
        Invalid::Missing => "is missing",
        Invalid::Oversize => "is too large",
        Invalid::Unsupported => "names an unsupported extension",
    };
    let more = match problems.len() {
        1 => String::new(),
        n => format!(" (and {} more problems)", n - 1),
    };
    Err(cx.err(
        json_path(path.as_str()),
        format!("invalid glTF: {why}{more}"),
    ))
}

/// Loads buffer `index`, checking its declared byteLength against the data
/// before anything is allocated, and cuts it to that length.
pub(super) fn load_buffer<'a>(
    cx: &Cx,
    parsed: &Parsed<'a>,
    index: usize,
    allow_outside: bool,
) -> Result<Cow<'a, [u8]>> {
    let buffer = &parsed.doc.as_json().buffers[index];
    let item = format!("buffers[{index}]");
    let declared = buffer.byte_length.0;
    let Some(uri) = &buffer.uri else {
        return match (parsed.is_glb, index, parsed.bin) {
            (true, 0, Some(bin)) => {
                if declared > bin.len() as u64 {
                    return Err(cx.err(
                        item,
                        format!(
                            "byteLength {declared} is larger than the GLB's BIN chunk ({} bytes)",
                            bin.len()
                        ),
                    ));
                }
                Ok(Cow::Borrowed(&bin[..declared as usize]))
            }
            (true, 0, None) => Err(cx.err(item, "has no uri and the GLB has no BIN chunk")),
            _ => Err(cx.err(
                item,
                "has no uri (only the first buffer of a .glb may use the BIN chunk)",
            )),
        };
    };
    let dir = cx.file.parent().unwrap_or(Path::new("."));
    let shown = shorten(uri);
    let (source, reach) =
        uri::resolve(uri, dir).map_err(|m| cx.err(&item, format!("URI \"{shown}\": {m}")))?;
    if let (Reach::Outside(why), false) = (&reach, allow_outside) {
        return Err(cx.err(
            &item,
            format!(
                "URI \"{shown}\" is {why}: glint reads only files inside the model's folder unless given --allow-outside-files"
            ),
        ));
    }
    let data = match source {
        Source::Data(data) => data,
        Source::File(path) => {
            if !allow_outside {
                check_no_symlink_escape(cx, &item, &shown, dir, &path)?;
            }
            read_file(cx, &item, &shown, &path, declared)?
        }
    };
    if declared > data.len() as u64 {
        return Err(cx.err(
            item,
            format!(
                "byteLength {declared} is larger than the {} bytes of its URI's data",
                data.len()
            ),
        ));
    }
    let mut data = data;
    data.truncate(declared as usize);
    Ok(Cow::Owned(data))
}

/// A data: URI can be megabytes long; messages show its start.
pub(super) fn shorten(uri: &str) -> String {
    match uri.char_indices().nth(60) {
        Some((at, _)) if uri.starts_with("data:") => format!("{}...", &uri[..at]),
        _ => uri.to_string(),
    }
}

/// A relative name inside the folder may still reach out through a
/// symbolic link: compare the canonical paths.
pub(super) fn check_no_symlink_escape(
    cx: &Cx,
    item: &str,
    uri: &str,
    dir: &Path,
    path: &Path,
) -> Result<()> {
    let (Ok(dir), Ok(target)) = (dir.canonicalize(), path.canonicalize()) else {
        return Ok(()); // Reading reports the missing file.
    };
    if target.starts_with(&dir) {
        return Ok(());
    }
    Err(cx.err(
        item,
        format!(
            "URI \"{uri}\" leads outside the model's folder through a symbolic link (to {}); glint refuses to read it unless given --allow-outside-files",
            target.display()
        ),
    ))
}

/// Reads at most `declared` bytes (more are never needed) of a regular
/// file ([`crate::input::open`]: never a FIFO or device), after checking
/// the file's size and the memory available.
fn read_file(cx: &Cx, item: &str, uri: &str, path: &Path, declared: u64) -> Result<Vec<u8>> {
    let io = |e| {
        Error::io(
            path,
            format!(
                "{}: {item}: cannot read the buffer file (URI \"{uri}\")",
                cx.file.display()
            ),
            e,
        )
    };
    let opened = crate::input::open(path, u64::MAX, "buffer file").map_err(|e| match e {
        Error::Input { message, .. } => cx.err(item, format!("URI \"{uri}\": {message}")),
        other => other,
    });
    let opened = match opened {
        Err(Error::Io { source, .. }) => return Err(io(source)),
        other => other?,
    };
    let size = opened.len;
    if declared > size {
        return Err(cx.err(
            item,
            format!("byteLength {declared} is larger than the file \"{uri}\" ({size} bytes)"),
        ));
    }
    if declared > MAX_MODEL_BYTES {
        return Err(cx.err(
            item,
            format!(
                "byteLength {declared} of \"{uri}\" is over glint's limit of {MAX_MODEL_BYTES} bytes for a model"
            ),
        ));
    }
    check_memory(declared, &format!("reading {declared} bytes of \"{uri}\""))
        .map_err(|m| cx.err(item, m))?;
    let mut data = Vec::new();
    data.try_reserve_exact(declared as usize).map_err(|_| {
        cx.err(
            item,
            format!("cannot hold {declared} bytes of \"{uri}\" in memory"),
        )
    })?;
    opened
        .file
        .take(declared)
        .read_to_end(&mut data)
        .map_err(io)?;
    Ok(data)
}
