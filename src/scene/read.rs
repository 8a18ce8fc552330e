//! Reading a scene or model file whole, after the checks that need only
//! its type, size and first bytes (a GLB header of the file's very
//! length, a `.gltf` that starts with a JSON object).

use std::path::Path;

use crate::error::{Error, Result};
use crate::scene::{EmbeddedFiles, embedded_file};

/// [`read_input_file`], or, for a path under
/// [`EMBEDDED_ROOT`](crate::scene::EMBEDDED_ROOT) that names one of
/// `embedded`, that file's bytes (under the same size limit): a built-in
/// scene's textures and shader sources are the binary's own.
pub fn read_scene_input(
    embedded: EmbeddedFiles,
    path: &Path,
    max_bytes: u64,
    what: &str,
) -> Result<Vec<u8>> {
    match embedded_file(embedded, path) {
        Some(bytes) if bytes.len() as u64 > max_bytes => Err(Error::input(
            path,
            None,
            "",
            format!("the {what} is over the limit of {max_bytes} bytes"),
        )),
        Some(bytes) => Ok(bytes.to_vec()),
        None => read_input_file(path, max_bytes, what),
    }
}

/// Reads an input file whole, refusing before reading what cannot be a
/// scene or model: a folder, a device or pipe, an empty file, or a file
/// larger than `max_bytes` ([`crate::input::open`]); a `.glb` whose
/// 12-byte header is not a GLB header of the file's very length, and a
/// `.gltf` that does not start with a JSON object, are refused after
/// reading only their first bytes.
pub fn read_input_file(path: &Path, max_bytes: u64, what: &str) -> Result<Vec<u8>> {
    let opened = crate::input::open(path, max_bytes, what)?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let head = crate::input::head(&opened, 64)
        .map_err(|e| Error::io(path, format!("cannot read the {what}"), e))?;
    match ext.as_deref() {
        Some("glb") => check_glb_head(path, &head, opened.len)?,
        Some("gltf") if !head.starts_with(b"glTF") => {
            let body = head.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&head);
            let first = body.iter().find(|b| !b.is_ascii_whitespace());
            if first.is_some_and(|&b| b != b'{') {
                return Err(Error::input(
                    path,
                    None,
                    "",
                    "not a glTF file: expected a GLB (starting with \"glTF\") or a JSON object",
                ));
            }
        }
        _ => {}
    }
    crate::input::read_all(path, opened, max_bytes, what)
}

/// The GLB header (magic, version 2, total length) against the file's
/// length, before the file is read.
fn check_glb_head(path: &Path, head: &[u8], len: u64) -> Result<()> {
    let bad = |item: &str, m: String| Err(Error::input(path, None, item, m));
    if !head.starts_with(&b"glTF"[..head.len().min(4)]) {
        return bad(
            "",
            format!(
                "not a GLB file: the magic is \"{}\" instead of \"glTF\"",
                head[..head.len().min(4)].escape_ascii()
            ),
        );
    }
    if head.len() < 12 {
        return bad(
            "GLB header",
            format!(
                "truncated: the 12-byte header is cut off (the file has {} bytes)",
                head.len()
            ),
        );
    }
    let le = |at: usize| u32::from_le_bytes([head[at], head[at + 1], head[at + 2], head[at + 3]]);
    let version = le(4);
    if version != 2 {
        return bad(
            "GLB header",
            format!("GLB version {version} is not supported (glTF 2.0 files have version 2)"),
        );
    }
    let declared = le(8) as u64;
    if declared != len {
        let why = if declared > len { "truncated: " } else { "" };
        return bad(
            "GLB header",
            format!("{why}the header declares {declared} bytes but the file has {len}"),
        );
    }
    Ok(())
}
