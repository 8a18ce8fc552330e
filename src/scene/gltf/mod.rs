//! The glTF 2.0 loader (.glb, and .gltf with external or data-URI buffers).
//!
//! The file is parsed by the `gltf` crate's JSON types, but the container
//! and the buffers are handled here (not by `gltf::import`, which reads any
//! path a model names and decodes every image): the GLB header and chunk
//! lengths are checked, buffer URIs are resolved inside the model's folder,
//! and every accessor range is checked before anything is allocated.
//!
//! # What is loaded
//! Every triangle primitive (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN; POINTS
//! and LINES* are skipped with a warning) reached from the default scene —
//! no default scene: the first scene; no scenes: every root node — placed
//! by its node's world transform (matrix, or T·R·S; parents first). A
//! primitive needs VEC3 positions; VEC3 normals are used when present
//! (otherwise glint derives them); both FLOAT or, with
//! KHR_mesh_quantization, the integer types its table allows (module
//! `quantization`); indices are u8, u16, u32 or absent; sparse accessors
//! are supported. Compressed geometry is decoded first:
//! KHR_draco_mesh_compression primitives by `draco-core` (module `draco`),
//! EXT_meshopt_compression bufferViews by meshoptimizer (module
//! `meshopt`). Skins and morph targets are drawn at the rest pose (module
//! `deform`): morph targets at their default weights (node.weights, else
//! mesh.weights), then skins by their joints' world transforms and
//! inverse bind matrices, the skinned mesh's own node transform ignored
//! (glTF's rule). Animations are ignored with a warning (the rest pose).
//!
//! # Materials → Phong
//! With `c` = baseColorFactor.rgb, `m` = metallicFactor, `r` =
//! roughnessFactor (all clamped to [0, 1]):
//! - Kd = c·(1 − m), Ka = Kd;
//! - Ks = F·(1 − m) + c·m, where the dielectric reflectance F = 0.04, or
//!   with KHR_materials_ior (ior ≥ 1) F = ((ior − 1)/(ior + 1))², and with
//!   KHR_materials_specular F = min(F·specularColorFactor, 1)·specularFactor;
//! - shininess s = clamp(2/α² − 2, 1, 1000) with α = r² (r = 0.5 gives 30);
//! - the material's `extras` may give the Phong terms exactly,
//!   `{"ka": [r, g, b], "kd": [..], "ks": [..], "shininess": s}`, any
//!   subset, each replacing the mapped value (Ka follows an extras Kd
//!   unless Ka is given too). glint's GLB writer stores materials this way.
//!
//! Primitives without a material get the scene format's default material
//! (Kd = Ka = 0.8, Ks = 0, s = 32), appended after the model's materials.
//!
//! # Cameras and lights
//! The first camera reached (depth first, in node order) is placed by its
//! node: eye at the node's origin, looking down its −Z, up its +Y. A
//! perspective camera has fov_y = yfov in degrees, near = znear, far = zfar
//! or, when zfar is absent (infinite), max(1000·znear, 2·(distance from
//! the eye to the centre of the model's bounding sphere + its radius); the
//! sphere is centred on the world bounding box, its radius that of the
//! farthest vertex). An orthographic camera has ortho_height = 2·ymag,
//! near = znear (0 becomes 1e-6·zfar, with a warning), far = zfar; the
//! image keeps the render's width and height (xmag/ymag is only the
//! camera's preferred aspect, like a perspective camera's aspectRatio).
//!
//! KHR_lights_punctual lights are placed by their nodes, with Id = Is =
//! color·intensity: a directional light shines down its node's −Z (so the
//! scene's direction toward the light is the node's +Z in world space), with
//! no attenuation (the intensity in lux becomes the intensity as is); a
//! point light sits at its node's origin, its intensity in candela falling
//! off with the inverse square of the distance (attenuation [0, 0, 1]); a
//! spot light is such a point light shining down its node's −Z, scaled by
//! the extension's cone falloff (innerConeAngle, outerConeAngle; out of
//! 0 ≤ inner ≤ outer ≤ π/2, outer > 0 is an error); `range` is ignored
//! (with a warning).
//!
//! # A model as a whole scene ([`load_scene`])
//! The model's meshes and materials; its camera, or else one framing the
//! bounding sphere (see [`framing_camera`]); its lights, or else one
//! directional light from over the camera's right shoulder, Id = Is = 0.8
//! (see [`default_light`]); ambient Ia = 0.2; render settings at their
//! defaults.
//!
//! # Safety of untrusted files
//! Buffer URIs must be `data:` URIs or relative file names that stay inside
//! the model's folder (also through symbolic links); `../` escapes,
//! absolute paths and `file:` URIs are refused unless
//! [`GltfOptions::allow_outside_files`] (`--allow-outside-files`). Other
//! URI schemes are refused. A declared byteLength must not exceed the data
//! (checked against the file size before reading); accessors must lie in
//! their bufferViews and bufferViews in their buffers; accessors without a
//! bufferView hold at most [`crate::limits::MAX_UNBACKED_COUNT`] elements;
//! the instanced total is at most [`MAX_SCENE_TRIANGLES`] triangles and as
//! many vertices (counted from the accessors, before anything is decoded,
//! Draco primitives included); the file itself at most
//! [`MAX_MODEL_BYTES`]; its meshopt views decode to at most
//! [`MAX_MESHOPT_DECODED_BYTES`] in all; a Draco stream decodes under
//! ceilings taken from its accessors.

mod accessor;
mod buffer_total;
mod container;
mod deform;
mod draco;
mod ignored;
mod json_path;
mod material;
mod mesh;
mod meshopt;
mod morph;
mod nodes;
mod quantization;
mod skin;
mod textures;
mod uri;
mod view;
mod whole_scene;

use std::collections::{BTreeSet, HashMap};
use std::fmt::Display;
use std::path::Path;

use glam::{Mat3, Mat4};

use super::texture_table::{TextureTable, default_budget};
use super::{AttributeNeeds, Light, Material, MaterialInputs, MeshData, SceneTexture};
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::limits::{MAX_MODEL_BYTES, MAX_SCENE_TRIANGLES, MAX_TEXTURE_BYTES};

pub use draco::MAX_BYTES_PER_POINT as MAX_DRACO_BYTES_PER_POINT;
pub use material::{MAX_SHININESS, roughness_from_shininess, shininess_from_roughness};
pub use meshopt::MAX_DECODED_BYTES as MAX_MESHOPT_DECODED_BYTES;
pub use view::{
    DEFAULT_LIGHT, FAR_PER_NEAR, FRAMING_DIRECTION, FRAMING_FOV_Y, FRAMING_MARGIN, default_light,
    framing_camera,
};
pub use whole_scene::{load_scene, load_scene_with_budget};

/// Ambient intensity of a scene made from a model alone.
pub const DEFAULT_AMBIENT: f32 = 0.2;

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
    /// The model's materials' constant Phong terms, then one default
    /// material for primitives without one.
    pub materials: Vec<Material>,
    /// What each material reads per texel or vertex, by the same index
    /// ([`MaterialInputs::Constant`] for the default material and for
    /// materials no reached primitive uses, whose textures are not loaded).
    pub material_inputs: Vec<MaterialInputs>,
    /// The decoded images the inputs' references name (empty when the
    /// model was loaded into a scene's table).
    pub textures: Vec<SceneTexture>,
    /// The first camera of the default scene, placed by its node, with its
    /// aspect ratio if the file gives one.
    pub camera: Option<(Camera, Option<f32>)>,
    /// KHR_lights_punctual lights placed by their nodes.
    pub lights: Vec<Light>,
    /// Problems that did not stop loading (skipped primitives and such).
    pub warnings: Vec<String>,
}

/// The file being loaded, for messages.
struct Cx<'p> {
    file: &'p Path,
    warnings: Vec<String>,
}

impl Cx<'_> {
    fn err(&self, item: impl Into<String>, message: impl Into<String>) -> Error {
        Error::input(self.file, None, item, message)
    }

    fn warn(&mut self, item: &str, message: impl Display) {
        let w = if item.is_empty() {
            format!("{}: {message}", self.file.display())
        } else {
            format!("{}: {item}: {message}", self.file.display())
        };
        self.warnings.push(w);
    }
}

/// Loads the glTF file at `path`, its textures under the default budget
/// ([`crate::limits::MAX_TEXTURE_BYTES`], lowered to the memory
/// available).
pub fn load(path: &Path, options: &GltfOptions) -> Result<GltfModel> {
    let bytes = super::read::read_input_file(path, MAX_MODEL_BYTES, "glTF file")?;
    load_bytes(&bytes, path, options)
}

/// Loads a glTF model held in memory; `path` names it in messages and
/// anchors its relative buffer and image URIs.
pub fn load_bytes(bytes: &[u8], path: &Path, options: &GltfOptions) -> Result<GltfModel> {
    let mut table = TextureTable::new(default_budget(MAX_TEXTURE_BYTES));
    let none = AttributeNeeds::default();
    let mut model = load_into(bytes, path, options, &mut table, None, none)?;
    model.textures = table.into_textures();
    Ok(model)
}

/// Loads the glTF file at `path` into a scene being built: its images go
/// into `table` (the returned model's `textures` stays empty; its
/// materials' references index `table`). With `material_override`, the
/// scene's material replaces the model's own: their textures are not
/// loaded, and the primitives are read for what the override reads.
pub(in crate::scene) fn load_with(
    path: &Path,
    options: &GltfOptions,
    table: &mut TextureTable,
    material_override: Option<&MaterialInputs>,
    program_needs: AttributeNeeds,
) -> Result<GltfModel> {
    let bytes = super::read::read_input_file(path, MAX_MODEL_BYTES, "glTF file")?;
    let needs = program_needs;
    load_into(&bytes, path, options, table, material_override, needs)
}

/// [`load_with`] for a model held in memory (an embedded file); `path`
/// names it in messages and anchors its relative URIs.
pub(in crate::scene) fn load_bytes_with(
    bytes: &[u8],
    path: &Path,
    options: &GltfOptions,
    table: &mut TextureTable,
    material_override: Option<&MaterialInputs>,
    program_needs: AttributeNeeds,
) -> Result<GltfModel> {
    load_into(
        bytes,
        path,
        options,
        table,
        material_override,
        program_needs,
    )
}

fn load_into(
    bytes: &[u8],
    path: &Path,
    options: &GltfOptions,
    table: &mut TextureTable,
    material_override: Option<&MaterialInputs>,
    program_needs: AttributeNeeds,
) -> Result<GltfModel> {
    let mut cx = Cx {
        file: path,
        warnings: Vec::new(),
    };
    let parsed = container::parse(&mut cx, bytes)?;
    let root = parsed.doc.as_json();
    let placed = nodes::reached(&mut cx, root)?;

    // Every material's inputs, their texture references holding glTF
    // texture indices until the images are decoded.
    let mut materials = Vec::new();
    let mut inputs = Vec::new();
    for i in 0..root.materials.len() {
        let (m, g) = material::read(&mut cx, &parsed.doc, i)?;
        materials.push(m);
        inputs.push(MaterialInputs::Gltf(Box::new(g)));
    }
    let needs_of = |prim: &gltf::json::mesh::Primitive| match (material_override, prim.material) {
        (Some(o), _) => o.attribute_needs(),
        (None, Some(m)) => inputs[m.value()].attribute_needs(),
        (None, None) => AttributeNeeds::default(),
    };

    // The mesh instances, and the primitives to decode: each once, however
    // often it is instanced (the last instance takes the decoded data).
    let mut instances = Vec::new();
    let mut modes = HashMap::new();
    let mut needs_by_prim: HashMap<(usize, usize), AttributeNeeds> = HashMap::new();
    let mut uses: HashMap<(usize, usize), usize> = HashMap::new();
    let mut views = BTreeSet::new();
    let mut used_materials = BTreeSet::new();
    let (mut total_tris, mut total_verts, mut deformed) = (0u64, 0u64, 0u64);
    for p in &placed {
        let Some(m) = root.nodes[p.node].mesh.map(|m| m.value()) else {
            continue;
        };
        let skinned = deform::Deform::skinned(root, p.node);
        if !skinned && Mat3::from_mat4(p.world).determinant() == 0.0 {
            cx.warn(
                &format!("nodes[{}]", p.node),
                format!("its world transform is singular (a zero scale): meshes[{m}] is skipped"),
            );
            continue;
        }
        let all_needs = |prim: &gltf::json::mesh::Primitive| needs_of(prim).union(program_needs);
        let at = (p.node, m);
        let d = deform::plan(&mut cx, root, at, all_needs, &mut views, &mut deformed)?;
        for (i, prim) in root.meshes[m].primitives.iter().enumerate() {
            *uses.entry((m, i)).or_default() += usize::from(!d.changes(i));
            if modes.contains_key(&(m, i)) {
                continue;
            }
            let mode = mesh::triangle_mode(&mut cx, root, m, i);
            if mode.is_some() {
                let needs = needs_of(prim);
                needs_by_prim.insert((m, i), needs);
                mesh::check_sets(&cx, root, m, i, needs, material_override.is_some())?;
                if material_override.is_none() {
                    used_materials.extend(prim.material.map(|m| m.value()));
                }
                for a in mesh::accessors_of(prim, needs) {
                    accessor::views_of(root, a, &mut views);
                }
                let item = mesh::primitive_item(root, m, i);
                if let Some(ext) = draco::extension(&cx, root, prim, &item)? {
                    views.insert(ext.view);
                }
            }
            modes.insert((m, i), mode);
        }
        instances.push((p.node, p.world, m, d));
        // Refuse an instancing bomb from the counts alone, before decoding.
        for (i, prim) in root.meshes[m].primitives.iter().enumerate() {
            if let Some(mode) = modes[&(m, i)] {
                let (v, t) = mesh::size_of(root, prim, mode);
                if v.max(t) > MAX_SCENE_TRIANGLES as u64 {
                    let list: Vec<String> = mesh::all_accessors_of(prim)
                        .iter()
                        .map(|a| format!("accessors[{a}]"))
                        .collect();
                    return Err(cx.err(
                        mesh::primitive_item(root, m, i),
                        format!(
                            "{} declare {v} vertices and {t} triangles, over glint's limit of {MAX_SCENE_TRIANGLES}",
                            list.join(" and ")
                        ),
                    ));
                }
                total_verts = total_verts.saturating_add(v);
                total_tris = total_tris.saturating_add(t);
            }
        }
        if total_tris > MAX_SCENE_TRIANGLES as u64 || total_verts > MAX_SCENE_TRIANGLES as u64 {
            return Err(cx.err(
                format!("nodes[{}]", p.node),
                format!(
                    "instancing meshes[{m}] here brings the model over glint's limit of {MAX_SCENE_TRIANGLES} triangles or vertices"
                ),
            ));
        }
    }
    // The images the used materials show, and the bufferViews they sit in.
    let mut plan = textures::Plan::default();
    let mut fallbacks = BTreeSet::new();
    for &m in &used_materials {
        for (slot, r) in inputs[m].textures() {
            let image = textures::source_of(&cx, root, r.texture, &mut fallbacks)?;
            plan.add(r.texture, image, slot.color_space());
            views.extend(textures::image_view(root, image));
        }
    }
    // The buffers the needed views read: a compressed view reads its
    // extension's buffer, never its (fallback) parent buffer.
    let mut needed = vec![false; root.buffers.len()];
    let mut compressed = Vec::new();
    for &v in &views {
        match meshopt::compression(&cx, root, v)? {
            Some(c) => {
                needed[c.buffer] = true;
                compressed.push((v, c));
            }
            None => needed[root.buffer_views[v].buffer.value()] = true,
        }
    }
    buffer_total::check(&cx, &parsed, &needed)?;
    let mut buffers = accessor::Buffers {
        data: Vec::new(),
        decoded: HashMap::new(),
    };
    for (i, &need) in needed.iter().enumerate() {
        let data = match need {
            true if meshopt::is_fallback(root, i) && root.buffers[i].uri.is_none() => {
                return Err(cx.err(
                    format!("buffers[{i}]"),
                    "is an EXT_meshopt_compression fallback buffer without data, but a bufferView without the extension reads it",
                ));
            }
            true => Some(container::load_buffer(
                &cx,
                &parsed,
                i,
                options.allow_outside_files,
            )?),
            false => None,
        };
        buffers.data.push(data);
    }
    let mut budget = meshopt::MAX_DECODED_BYTES;
    for (v, c) in &compressed {
        let data = buffers.data[c.buffer].as_deref().unwrap_or(&[]);
        let decoded = meshopt::decode_view(&cx, data, c, &mut budget)?;
        buffers.decoded.insert(*v, decoded);
    }

    // Decode the images; the used materials' references now index `table`,
    // the unused materials keep their constant terms only.
    let ids = textures::decode_images(
        &mut cx,
        root,
        &buffers,
        &plan,
        table,
        options.allow_outside_files,
    )?;
    for (m, input) in inputs.iter_mut().enumerate() {
        if used_materials.contains(&m) {
            input.map_textures(|t| ids[&t]);
        } else {
            *input = MaterialInputs::Constant;
        }
    }
    ignored::warn(&mut cx, root, &used_materials, &fallbacks);
    let mut default_material = None;

    let mut decoded: HashMap<(usize, usize), MeshData> = HashMap::new();
    let mut meshes = Vec::new();
    let mut worlds = None;
    for (_, world, m, d) in &instances {
        let (world, m) = (*world, *m);
        let json_mesh = &root.meshes[m];
        for (i, prim) in json_mesh.primitives.iter().enumerate() {
            let Some(mode) = modes[&(m, i)] else {
                continue;
            };
            let needs = needs_by_prim[&(m, i)].union(program_needs);
            let (data, transform) = if d.changes(i) {
                let b = &buffers;
                deform::posed(&mut cx, root, b, &mut worlds, d, (m, i, mode), needs, world)?
            } else {
                let mut decode =
                    |cx: &mut Cx| mesh::decode_with_tangents(cx, root, &buffers, m, i, mode, needs);
                let key = (m, i);
                let data = mesh::shared(&mut cx, &mut decoded, &mut uses, key, &mut decode)?;
                (data, world)
            };
            let material = match prim.material {
                Some(mat) => mat.value(),
                None => *default_material.get_or_insert_with(|| {
                    materials.push(Material::default());
                    inputs.push(MaterialInputs::Constant);
                    materials.len() - 1
                }),
            };
            let name = match &json_mesh.name {
                Some(n) => format!("{n}/{i}"),
                None => format!("meshes[{m}]/{i}"),
            };
            meshes.push(GltfMesh {
                name,
                data,
                transform,
                material,
            });
        }
    }

    let sphere = view::bounding_sphere(meshes.iter().map(|m| (&m.data.positions[..], m.transform)));
    let camera = view::camera(&mut cx, &parsed.doc, &placed, sphere)?;
    let lights = view::lights(&mut cx, &parsed.doc, &placed)?;
    Ok(GltfModel {
        meshes,
        materials,
        material_inputs: inputs,
        textures: Vec::new(),
        camera,
        lights,
        warnings: cx.warnings,
    })
}
