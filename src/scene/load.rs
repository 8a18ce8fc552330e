//! Loading a scene file or a glTF model as a scene, checked against the
//! scene-wide limits.

use std::path::Path;

use glam::Vec3;

use super::{Scene, gltf, toml};
use crate::error::{Error, Result};
use crate::limits::{MAX_COEFFICIENT, MAX_INTENSITY, MAX_LIGHTS, MAX_MESHES, peak_intensity};

/// A loaded scene and the warnings its loading raised (each naming its
/// file, line and key).
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The scene.
    pub scene: Scene,
    /// Problems that did not stop loading.
    pub warnings: Vec<String>,
}

/// Refuses a loaded scene over the scene-wide limits, whatever file it
/// came from: more than [`MAX_MESHES`] meshes or [`MAX_LIGHTS`] lights,
/// intensities or reflectivities that would overflow the image (a glTF
/// light's color × intensity included; a TOML file's values are checked,
/// with their lines, as they are read).
// `!(x <= max)` is meant: a NaN fails it too.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub fn check_values(path: &Path, scene: &Scene) -> Result<()> {
    let bad = |item: String, m: String| Err(Error::input(path, None, item, m));
    if scene.meshes.len() > MAX_MESHES {
        return bad(
            String::new(),
            format!(
                "the scene has {} meshes, over the limit of {MAX_MESHES}",
                scene.meshes.len()
            ),
        );
    }
    if scene.lights.len() > MAX_LIGHTS {
        return bad(
            String::new(),
            format!(
                "the scene has {} lights, over the limit of {MAX_LIGHTS}",
                scene.lights.len()
            ),
        );
    }
    let too_big = |v: Vec3, max: f32| !v.is_finite() || v.abs().max_element() > max;
    for (k, l) in scene.lights.iter().enumerate() {
        let peak = l.diffuse.abs().max(l.specular.abs()).max_element();
        let c = l.attenuation.map(|a| a[0]);
        if too_big(l.diffuse, MAX_INTENSITY)
            || too_big(l.specular, MAX_INTENSITY)
            || !(peak_intensity(peak, c) <= MAX_INTENSITY)
        {
            return bad(
                format!("light {k}"),
                format!(
                    "intensity {peak:e} (with attenuation, at its peak {:e}) is too large: intensities are limited to ±{MAX_INTENSITY:e} (larger ones overflow the image)",
                    peak_intensity(peak, c)
                ),
            );
        }
    }
    if too_big(scene.ambient, MAX_INTENSITY) {
        return bad(
            "ambient".into(),
            format!(
                "{} is too large: intensities are limited to ±{MAX_INTENSITY:e}",
                scene.ambient
            ),
        );
    }
    for m in &scene.materials {
        for (name, v) in [("ka", m.ka), ("kd", m.kd), ("ks", m.ks)] {
            if too_big(v, MAX_COEFFICIENT) {
                return bad(
                    format!("material \"{}\"", m.name),
                    format!(
                        "{name} {v} is too large: reflectivities are limited to ±{MAX_COEFFICIENT:e}"
                    ),
                );
            }
        }
    }
    Ok(())
}

/// Loads a scene file (.toml) or a glTF model (.glb, .gltf) as a scene,
/// checked against the scene-wide limits ([`check_values`]).
pub fn load(path: &Path, options: toml::LoadOptions) -> Result<Loaded> {
    let loaded = load_unchecked(path, options)?;
    check_values(path, &loaded.scene)?;
    Ok(loaded)
}

fn load_unchecked(path: &Path, options: toml::LoadOptions) -> Result<Loaded> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("toml") => toml::load(path, options),
        Some("glb") | Some("gltf") => {
            if let Some(o) = options
                .overrides
                .iter()
                .find(|o| !o.path.starts_with("render."))
            {
                return Err(Error::input(
                    Path::new(&o.source),
                    None,
                    o.path.clone(),
                    "a glTF model takes only render.* values from --set (its camera, lights and materials are the file's)",
                ));
            }
            let mut loaded =
                gltf::load_scene_with_budget(path, &options.gltf, options.max_texture_bytes)?;
            if !options.overrides.is_empty() {
                loaded.scene.render = toml::render_from_overrides(&options.overrides)?;
            }
            Ok(loaded)
        }
        _ => {
            if path.is_dir() {
                return Err(Error::Invalid(format!(
                    "{}: is a folder, not a scene file",
                    path.display()
                )));
            }
            Err(Error::Invalid(format!(
                "{}: unknown scene type: expected a .toml scene or a .glb / .gltf model",
                path.display()
            )))
        }
    }
}
