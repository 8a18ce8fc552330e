//! A glTF model as a whole scene, for `glint render model.glb`: its
//! meshes, materials and textures, its camera or one framing it, its
//! lights or a default one, ambient 0.2 (see the module docs of [`super`]).

use std::path::Path;

use glam::Vec3;

use super::view::{self, default_light, framing_camera};
use super::{DEFAULT_AMBIENT, GltfOptions, load_with};
use crate::error::Result;
use crate::limits::MAX_TEXTURE_BYTES;
use crate::scene::texture_table::{TextureTable, default_budget};
use crate::scene::{Loaded, Mesh, Scene};

/// A whole scene from a glTF file: its meshes and materials, its camera
/// (or one framing its bounds), its KHR_lights_punctual lights (or a
/// default light), ambient 0.2 (see the module docs).
pub fn load_scene(path: &Path, options: &GltfOptions) -> Result<Loaded> {
    load_scene_with_budget(path, options, MAX_TEXTURE_BYTES)
}

/// [`load_scene`] with its textures limited to `max_texture_bytes`
/// (lowered to the memory available).
pub fn load_scene_with_budget(
    path: &Path,
    options: &GltfOptions,
    max_texture_bytes: u64,
) -> Result<Loaded> {
    let mut table = TextureTable::new(default_budget(max_texture_bytes));
    let mut model = load_with(path, options, &mut table, None, Default::default())?;
    model.textures = table.into_textures();
    let mut warnings = model.warnings;
    if model.meshes.is_empty() {
        warnings.push(format!(
            "{}: the model holds no triangles: only the background will be rendered",
            path.display()
        ));
    }
    let sphere = view::bounding_sphere(
        model
            .meshes
            .iter()
            .map(|m| (&m.data.positions[..], m.transform)),
    );
    let camera = match model.camera {
        Some((camera, _aspect)) => camera,
        None => framing_camera(sphere),
    };
    let lights = match model.lights.is_empty() {
        true => vec![default_light(&camera)],
        false => model.lights,
    };
    let scene = Scene {
        camera,
        ambient: Vec3::splat(DEFAULT_AMBIENT),
        lights,
        materials: model.materials,
        material_inputs: model.material_inputs,
        textures: model.textures,
        meshes: model
            .meshes
            .into_iter()
            .map(|m| Mesh {
                name: m.name,
                data: m.data,
                transform: m.transform,
                material: m.material,
            })
            .collect(),
        ..Scene::default()
    };
    Ok(Loaded { scene, warnings })
}
