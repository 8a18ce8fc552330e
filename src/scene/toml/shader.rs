//! The `[shader]` table: a scene's own GLSL program, its attribute and
//! uniform bindings, read, compiled and checked before anything renders.

use toml_edit::{Item, Value};

use super::reader::{Tbl, describe, resolve};
use crate::error::{Error, Result};
use crate::scene::program::{
    AttributeSource, Literal, Quantity, ShaderFile, ShaderProgram, TextureBinding, UniformSource,
};
use crate::scene::texture_table::{ImageKey, TextureTable};
use crate::texture::{ColorSpace, MagFilter, Sampler, Wrap};

/// Reads `[shader]` (`t`) for a scene with `lights` lights, compiles the
/// program and checks its bindings: a shader error is the shader's own
/// `file:line:col: message`; a binding error names the scene file, line and
/// key; unused bindings become warnings. A `sampler2D`'s image is decoded
/// into `textures` (the scene's, under its byte budget).
pub(super) fn read_shader(
    t: &Tbl,
    lights: usize,
    textures: &mut TextureTable,
) -> Result<ShaderProgram> {
    t.only(&["vertex", "fragment", "attributes", "uniforms"])?;
    let file = |key: &str| -> Result<ShaderFile> {
        let Some(rel) = t.string(key)? else {
            return Err(t.table_err(format!(
                "a [shader] needs `{key} = \"file\"` (a path relative to the scene)"
            )));
        };
        let path = resolve(t.cx.file, rel);
        let bytes = crate::scene::read::read_scene_input(
            t.cx.options.embedded,
            &path,
            glint_glsl::limits::MAX_SOURCE_BYTES as u64,
            "shader source",
        )
        .map_err(|e| t.err(key, e.to_string()))?;
        let text = String::from_utf8(bytes).map_err(|e| {
            t.err(
                key,
                format!(
                    "{}: not a text file: invalid UTF-8 at byte {}",
                    path.display(),
                    e.utf8_error().valid_up_to()
                ),
            )
        })?;
        Ok(ShaderFile {
            path: path.display().to_string(),
            text,
        })
    };
    let vertex = file("vertex")?;
    let fragment = file("fragment")?;
    let mut attributes = Vec::new();
    if let Some(a) = t.sub("attributes")? {
        for (name, item) in a.table.iter() {
            let src = match item.as_str() {
                Some(s) => AttributeSource::from_name(s),
                None => None,
            };
            match src {
                Some(src) => attributes.push((name.to_string(), src)),
                None => {
                    return Err(a.err(
                        name,
                        format!(
                            "expected one of \"position\", \"normal\", \"uv0\", \"uv1\", \"tangent\", \"color\", found {}",
                            describe(item)
                        ),
                    ));
                }
            }
        }
    }
    let mut uniforms = Vec::new();
    if let Some(u) = t.sub("uniforms")? {
        for (name, item) in u.table.iter() {
            if item.is_table_like() {
                let sub = u.sub(name)?.expect("iterated keys are present");
                let binding = texture_binding(&sub, name, textures)?;
                uniforms.push((name.to_string(), UniformSource::Texture(binding)));
                continue;
            }
            let src = match item.as_value() {
                Some(Value::String(s)) => match Quantity::from_name(s.value()) {
                    Some(q) => UniformSource::Quantity(q),
                    None => {
                        return Err(u.err(
                            name,
                            format!(
                                "unknown quantity \"{}\" (see docs/conventions.md, \"Scene-supplied programs\")",
                                s.value()
                            ),
                        ));
                    }
                },
                Some(v) => UniformSource::Literal(literal(v).map_err(|m| u.err(name, m))?),
                None => {
                    return Err(u.err(
                        name,
                        format!(
                            "expected a quantity name or a literal, found {}",
                            describe(item)
                        ),
                    ));
                }
            };
            uniforms.push((name.to_string(), src));
        }
    }
    let program = ShaderProgram {
        vertex,
        fragment,
        attributes,
        uniforms,
    };
    let compiled = program.compile().map_err(Error::Invalid)?;
    let warnings = program
        .check(&compiled, lights)
        .map_err(|p| shader_key_err(t, &p.key, p.message))?;
    for w in warnings {
        key_warn(t, &w.key, w.message);
    }
    Ok(program)
}

/// A `sampler2D`'s table `t` (uniform `name`): `texture` (a PNG or JPEG
/// path relative to the scene, required), `srgb` (default false),
/// `wrap_s` / `wrap_t` (repeat, mirrored_repeat, clamp_to_edge; default
/// repeat), `filter` (linear, the default, or nearest).
fn texture_binding(t: &Tbl, name: &str, textures: &mut TextureTable) -> Result<TextureBinding> {
    t.only(&["texture", "srgb", "wrap_s", "wrap_t", "filter"])?;
    let Some(file) = t.string("texture")? else {
        return Err(t.table_err(format!(
            "uniform `{name}`: a texture table needs `texture = \"file.png\"` (a path relative to the scene)"
        )));
    };
    let space = match t.boolean("srgb")? {
        Some(true) => ColorSpace::Srgb,
        _ => ColorSpace::Linear,
    };
    let wrap = |key: &str| -> Result<Wrap> {
        Ok(match t.string(key)? {
            None | Some("repeat") => Wrap::Repeat,
            Some("mirrored_repeat") => Wrap::MirroredRepeat,
            Some("clamp_to_edge") => Wrap::ClampToEdge,
            Some(other) => {
                return Err(t.err(
                    key,
                    format!(
                        "uniform `{name}`: expected \"repeat\", \"mirrored_repeat\" or \"clamp_to_edge\", found \"{other}\""
                    ),
                ));
            }
        })
    };
    let mag_filter = match t.string("filter")? {
        None | Some("linear") => MagFilter::Linear,
        Some("nearest") => MagFilter::Nearest,
        Some(other) => {
            return Err(t.err(
                "filter",
                format!("uniform `{name}`: expected \"linear\" or \"nearest\", found \"{other}\""),
            ));
        }
    };
    let sampler = Sampler {
        wrap_s: wrap("wrap_s")?,
        wrap_t: wrap("wrap_t")?,
        mag_filter,
    };
    let path = resolve(t.cx.file, file);
    let added = textures
        .get_or_decode(
            ImageKey::file(&path),
            &path.display().to_string(),
            None,
            space,
            || super::textured::read_image(t.cx.options.embedded, &path),
        )
        .map_err(|why| t.err("texture", format!("uniform `{name}`: \"{file}\": {why}")))?;
    Ok(TextureBinding {
        texture: added.id,
        space,
        sampler,
    })
}

/// The sub-table and key of a dotted `attributes.x` / `uniforms.x`.
fn split(key: &str) -> (&str, &str) {
    key.split_once('.').unwrap_or(("", key))
}

/// An error about the `[shader]` key `key` (`attributes.aPos`,
/// `uniforms.Ka`, …) of `t`, placed at that key where it exists.
pub(super) fn shader_key_err(t: &Tbl, key: &str, msg: String) -> Error {
    let (table, name) = split(key);
    match t.sub(table).ok().flatten() {
        Some(sub) if sub.get(name).is_some() => sub.err(name, msg),
        _ => t.table_err(format!("{key}: {msg}")),
    }
}

fn key_warn(t: &Tbl, key: &str, msg: String) {
    let (table, name) = split(key);
    match t.sub(table).ok().flatten() {
        Some(sub) => sub.warn(name, msg),
        None => t.warn(key, msg),
    }
}

fn literal(v: &Value) -> std::result::Result<Literal, String> {
    Ok(match v {
        Value::Integer(i) => Literal::Int(*i.value()),
        Value::Float(f) => {
            if !f.value().is_finite() {
                return Err(format!("must be finite, found {}", f.value()));
            }
            Literal::Float(*f.value())
        }
        Value::Boolean(b) => Literal::Bool(*b.value()),
        Value::Array(a) => {
            if a.len() > glint_glsl::limits::MAX_VARIABLE_COMPONENTS {
                return Err(format!("an array of {} items is too long", a.len()));
            }
            Literal::Array(
                a.iter()
                    .map(literal)
                    .collect::<std::result::Result<_, _>>()?,
            )
        }
        other => {
            return Err(format!(
                "expected a quantity name, a number, a bool or an array, found {}",
                describe(&Item::Value(other.clone()))
            ));
        }
    })
}
