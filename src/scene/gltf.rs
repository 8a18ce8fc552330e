//! The glTF 2.0 loader (.glb, and .gltf with external or data-URI buffers).
//!
//! Interface only in this commit; the loader itself lands separately.

use std::path::Path;

use glam::Mat4;

use super::{Light, Material, MeshData};
use crate::camera::Camera;
use crate::error::{Error, Result};

/// Options of glTF loading.
#[derive(Debug, Clone, Copy, Default)]
pub struct GltfOptions {
    /// Let buffer URIs point outside the model's folder (`../`, absolute
    /// paths, `file:` URIs). Off by default: a downloaded model must not
    /// read arbitrary files.
    pub allow_outside_files: bool,
}

/// One triangle primitive of the model, placed by its node.
#[derive(Debug, Clone)]
pub struct GltfMesh {
    /// `mesh name/primitive index`, for messages and statistics.
    pub name: String,
    /// Object-space triangles.
    pub data: MeshData,
    /// The node's world transform.
    pub transform: Mat4,
    /// Index into [`GltfModel::materials`].
    pub material: usize,
}

/// What a glTF file holds that glint renders.
#[derive(Debug, Clone, Default)]
pub struct GltfModel {
    /// Every triangle primitive of the default scene.
    pub meshes: Vec<GltfMesh>,
    /// The model's materials mapped to Phong terms, then one default
    /// material for primitives without one.
    pub materials: Vec<Material>,
    /// The first camera of the default scene, placed by its node, with its
    /// aspect ratio if the file gives one.
    pub camera: Option<(Camera, Option<f32>)>,
    /// KHR_lights_punctual lights placed by their nodes.
    pub lights: Vec<Light>,
    /// Problems that did not stop loading (skipped primitives and such).
    pub warnings: Vec<String>,
}

/// Loads the glTF file at `path`.
pub fn load(path: &Path, _options: &GltfOptions) -> Result<GltfModel> {
    Err(Error::input(
        path,
        None,
        "",
        "glTF loading is not implemented yet",
    ))
}

/// A whole scene from a glTF file: its meshes and materials, its camera
/// (or one framing its bounds), its KHR_lights_punctual lights (or a
/// default light).
pub fn load_scene(path: &Path, options: &GltfOptions) -> Result<super::toml::Loaded> {
    let _ = load(path, options)?;
    Err(Error::input(
        path,
        None,
        "",
        "glTF scenes are not implemented yet",
    ))
}
