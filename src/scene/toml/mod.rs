//! The TOML scene loader, strict: an unknown key, a wrong type or a bad
//! value is an error naming the file, the line and the key.
//!
//! The keys are those of the scene-format spec plus a few extensions, all
//! documented in the README ("Scene format"). Paths inside a scene are
//! relative to the scene file.
//!
//! Files: `reader` (a typed reader of one table whose errors name the
//! file, line and key), `sections` (`[render]`, `[gallery]`, `[camera]`,
//! `[[lights]]`, `[materials]`), `objects` (primitives and transforms)
//! and `assemble` (the whole scene, glTF meshes included).

mod assemble;
mod objects;
mod reader;
mod sections;
mod shader;

use std::cell::RefCell;
use std::path::Path;

use toml_edit::ImDocument;

use crate::error::{Error, Result};
use crate::limits::{MAX_SCENE_BYTES, MAX_SCENE_TRIANGLES};
use crate::scene::Loaded;
use crate::scene::gltf::GltfOptions;
use assemble::read_scene;
use reader::{Cx, Tbl, line_of};

/// Options of scene loading.
#[derive(Debug, Clone, Copy)]
pub struct LoadOptions {
    /// Let glTF models read buffers outside their own folder.
    pub gltf: GltfOptions,
    /// Most triangles a built-in primitive may have (checked before it is
    /// generated); [`MAX_SCENE_TRIANGLES`] by default.
    pub max_primitive_triangles: usize,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            gltf: GltfOptions::default(),
            max_primitive_triangles: MAX_SCENE_TRIANGLES,
        }
    }
}

/// Reads and parses the scene file at `path`.
pub fn load(path: &Path, options: LoadOptions) -> Result<Loaded> {
    let bytes = crate::scene::read_input_file(path, MAX_SCENE_BYTES, "scene file")?;
    let text = String::from_utf8(bytes).map_err(|e| {
        Error::input(
            path,
            None,
            "",
            format!(
                "not a text file: invalid UTF-8 at byte {}",
                e.utf8_error().valid_up_to()
            ),
        )
    })?;
    parse(&text, path, options)
}

/// Parses scene text; `path` names it in messages and anchors relative paths.
pub fn parse(text: &str, path: &Path, options: LoadOptions) -> Result<Loaded> {
    let doc = ImDocument::parse(text).map_err(|e| {
        let line = e.span().map(|s| line_of(text, s.start));
        let msg = e
            .message()
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join("; ");
        Error::input(path, line, "", format!("TOML syntax error: {msg}"))
    })?;
    let cx = Cx {
        file: path,
        text,
        warnings: RefCell::new(Vec::new()),
        options,
    };
    let root = Tbl {
        cx: &cx,
        name: String::new(),
        table: doc.as_table(),
        span: None,
    };
    let scene = read_scene(&root)?;
    Ok(Loaded {
        scene,
        warnings: cx.warnings.into_inner(),
    })
}
