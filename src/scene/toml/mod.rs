//! The TOML scene loader, strict: an unknown key, a wrong type or a bad
//! value is an error naming the file, the line and the key.
//!
//! The keys are those of the scene-format spec plus a few extensions, all
//! documented in the README ("Scene format"). Paths inside a scene are
//! relative to the scene file.
//!
//! Files: `reader` (a typed reader of one table whose errors name the
//! file, line and key), `overrides` (`--set key.path=value`, read in place
//! of the file's value), `sections` (`[render]`, `[gallery]`, `[camera]`,
//! `[[lights]]`, `[materials]`), `textured` (a material's texture keys),
//! `objects` (primitives and transforms)
//! and `assemble` (the whole scene, glTF meshes included, with the
//! scene-wide budgets: objects, lights, triangles in total).

mod assemble;
mod normalize;
mod objects;
mod overrides;
mod reader;
mod sections;
mod shader;
mod textured;

use std::path::Path;

use std::cell::{Cell, OnceCell, RefCell};

use toml_edit::ImDocument;

use crate::error::{Error, Result};
use crate::limits::{MAX_SCENE_BYTES, MAX_SCENE_TRIANGLES, MAX_TEXTURE_BYTES};
use crate::scene::Loaded;
use crate::scene::gltf::GltfOptions;
use assemble::read_scene;
pub use overrides::Override;
use reader::{Cx, Tbl, line_of};

/// Options of scene loading.
#[derive(Debug, Clone)]
pub struct LoadOptions {
    /// Let glTF models read buffers outside their own folder.
    pub gltf: GltfOptions,
    /// Most triangles the scene may have in all, its built-in primitives
    /// and glTF models together (counted before any is generated);
    /// [`MAX_SCENE_TRIANGLES`] by default.
    pub max_primitive_triangles: usize,
    /// Most bytes the scene's decoded textures may take (texels and mip
    /// chains, `scene::texture_table`), lowered to the memory available;
    /// [`MAX_TEXTURE_BYTES`] by default.
    pub max_texture_bytes: u64,
    /// `--set` values, read in place of the file's.
    pub overrides: Vec<Override>,
    /// Files built into the program: a mesh path under
    /// [`crate::scene::EMBEDDED_ROOT`] is read from here.
    pub embedded: crate::scene::EmbeddedFiles,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            gltf: GltfOptions::default(),
            max_primitive_triangles: MAX_SCENE_TRIANGLES,
            max_texture_bytes: MAX_TEXTURE_BYTES,
            overrides: Vec::new(),
            embedded: &[],
        }
    }
}

/// Reads and parses the scene file at `path`.
pub fn load(path: &Path, options: LoadOptions) -> Result<Loaded> {
    let bytes = crate::scene::read::read_input_file(path, MAX_SCENE_BYTES, "scene file")?;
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
        options: &options,
        line_starts: OnceCell::new(),
        empty: toml_edit::Table::new(),
        triangles: Cell::new(0),
    };
    let root = Tbl {
        cx: &cx,
        name: String::new(),
        table: doc.as_table(),
        span: None,
    };
    let scene = read_scene(&root)?;
    cx.check_overrides_used()?;
    Ok(Loaded {
        scene,
        warnings: cx.warnings.into_inner(),
    })
}

/// A `[render]` table made of `--set render.*` values alone (for a glTF
/// model, which has none), read by the same reader.
pub fn render_from_overrides(overrides: &[Override]) -> Result<crate::settings::SceneRender> {
    let options = LoadOptions {
        overrides: overrides.to_vec(),
        ..LoadOptions::default()
    };
    let cx = Cx {
        file: Path::new("--set"),
        text: "",
        warnings: RefCell::new(Vec::new()),
        options: &options,
        line_starts: OnceCell::new(),
        empty: toml_edit::Table::new(),
        triangles: Cell::new(0),
    };
    let root = Tbl {
        cx: &cx,
        name: String::new(),
        table: &cx.empty,
        span: None,
    };
    let render = match root.sub("render")? {
        Some(t) => sections::read_render(&t)?,
        None => crate::settings::SceneRender::default(),
    };
    cx.check_overrides_used()?;
    Ok(render)
}
