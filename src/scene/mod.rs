//! Plain scene data: what a scene file or a glTF model becomes, and what a
//! Rust program builds by hand.
//!
//! Nothing here knows about TOML or glTF (the loaders in [`toml`] and
//! [`gltf`] produce these types) and nothing here knows about rays or
//! fragments (the backends read [`crate::geometry::Geometry`], which is
//! prepared from a [`Scene`]).
//!
//! ```
//! use glint::scene::{Scene, Material, Light, Mesh};
//! use glint::Vec3;
//!
//! let mut scene = Scene::default();
//! let orange = scene.add_material(Material::lecture(Vec3::new(1.0, 0.3, 0.0)));
//! scene.meshes.push(Mesh::new("ground", glint::primitives::plane(4.0, 1), orange));
//! scene.lights.push(Light::directional(Vec3::new(0.0, 1.0, 0.5), Vec3::splat(0.5)));
//! scene.ambient = Vec3::splat(0.3);
//! ```

pub mod glb;
pub mod gltf;
pub mod primitives;
pub mod program;
pub mod toml;

use std::path::Path;

use glam::{Mat4, Vec3};

use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::settings::SceneRender;

/// Phong material: the lecture's reflectivities Ka, Kd, Ks and shininess s.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name used in messages (the scene file's table name, or the glTF name).
    pub name: String,
    /// Ambient reflectivity per channel, in [0, 1].
    pub ka: Vec3,
    /// Diffuse reflectivity per channel, in [0, 1].
    pub kd: Vec3,
    /// Specular reflectivity per channel, in [0, 1].
    pub ks: Vec3,
    /// Shininess exponent s > 0.
    pub shininess: f32,
}

impl Default for Material {
    /// The scene format's defaults: Kd = 0.8, Ka = Kd, Ks = 0, s = 32.
    fn default() -> Self {
        Material {
            name: "default".into(),
            ka: Vec3::splat(0.8),
            kd: Vec3::splat(0.8),
            ks: Vec3::ZERO,
            shininess: 32.0,
        }
    }
}

impl Material {
    /// The lecture's material: Ka = Kd = `colour`, no specular.
    pub fn lecture(colour: Vec3) -> Self {
        Material {
            name: "lecture".into(),
            ka: colour,
            kd: colour,
            ks: Vec3::ZERO,
            shininess: 32.0,
        }
    }

    /// Adds a specular term `ks` with shininess `s`.
    #[must_use]
    pub fn with_specular(mut self, ks: Vec3, shininess: f32) -> Self {
        self.ks = ks;
        self.shininess = shininess;
        self
    }
}

/// Where a light's rays come from.
#[derive(Debug, Clone, PartialEq)]
pub enum LightKind {
    /// Parallel source: `direction` points toward the light (unit length).
    Directional {
        /// Unit vector toward the light, world space.
        direction: Vec3,
    },
    /// Point source at `position`.
    Point {
        /// World-space position.
        position: Vec3,
    },
    /// Distributed source: the rectangle `center ± edge_u/2 ± edge_v/2`.
    Area {
        /// Centre of the rectangle, world space.
        center: Vec3,
        /// Full first edge vector.
        edge_u: Vec3,
        /// Full second edge vector.
        edge_v: Vec3,
        /// Ray tracer: samples per shading point. Rasterizer: an n×n grid
        /// of point lights with n = ceil(sqrt(samples)).
        samples: u32,
    },
}

/// A light source with the lecture's diffuse and specular intensities.
#[derive(Debug, Clone, PartialEq)]
pub struct Light {
    /// The light's geometry.
    pub kind: LightKind,
    /// Id: diffuse intensity per channel.
    pub diffuse: Vec3,
    /// Is: specular intensity per channel.
    pub specular: Vec3,
    /// Optional distance attenuation 1 / (c + l·d + q·d²) for point and
    /// area lights; `None` (the lecture's choice) means no attenuation.
    pub attenuation: Option<[f32; 3]>,
}

impl Light {
    /// A directional light toward `direction` (normalized here) with Id = Is = `intensity`.
    pub fn directional(direction: Vec3, intensity: Vec3) -> Self {
        Light {
            kind: LightKind::Directional {
                direction: direction.normalize(),
            },
            diffuse: intensity,
            specular: intensity,
            attenuation: None,
        }
    }

    /// A point light at `position` with Id = Is = `intensity`.
    pub fn point(position: Vec3, intensity: Vec3) -> Self {
        Light {
            kind: LightKind::Point { position },
            diffuse: intensity,
            specular: intensity,
            attenuation: None,
        }
    }

    /// A rectangular area light with Id = Is = `intensity`.
    pub fn area(center: Vec3, edge_u: Vec3, edge_v: Vec3, samples: u32, intensity: Vec3) -> Self {
        Light {
            kind: LightKind::Area {
                center,
                edge_u,
                edge_v,
                samples,
            },
            diffuse: intensity,
            specular: intensity,
            attenuation: None,
        }
    }
}

/// Index of a material in [`Scene::materials`].
pub type MaterialId = usize;

/// Object-space triangle data, as a loader or a generator produces it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshData {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Vertex normals, one per position, or `None` to derive them
    /// (area-weighted face normals: docs/conventions.md, "Spaces and camera").
    pub normals: Option<Vec<Vec3>>,
    /// Counter-clockwise triangles, indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
}

impl MeshData {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }
}

/// A triangle mesh placed in the world with one material.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Name used in messages and statistics.
    pub name: String,
    /// Object-space geometry.
    pub data: MeshData,
    /// Model matrix: object space to world space.
    pub transform: Mat4,
    /// The material of every triangle.
    pub material: MaterialId,
}

impl Mesh {
    /// A mesh with the identity transform.
    pub fn new(name: impl Into<String>, data: MeshData, material: MaterialId) -> Self {
        Mesh {
            name: name.into(),
            data,
            transform: Mat4::IDENTITY,
            material,
        }
    }

    /// Places the mesh with a model matrix.
    #[must_use]
    pub fn with_transform(mut self, transform: Mat4) -> Self {
        self.transform = transform;
        self
    }
}

/// Everything that is rendered: geometry, materials, lights, camera, and
/// what the scene file's `[render]` table says. How to render is the
/// [`crate::settings::RenderSettings`] given to [`crate::render()`]; the
/// `[render]` table is one layer of it
/// ([`crate::settings::RenderSettings::from_layers`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The scene file's `[render]` table (all `None` for a glTF model or a
    /// scene built by a program).
    pub render: SceneRender,
    /// The camera.
    pub camera: Camera,
    /// Ia: the scene-wide ambient intensity.
    pub ambient: Vec3,
    /// All light sources.
    pub lights: Vec<Light>,
    /// Materials, referenced by index from meshes.
    pub materials: Vec<Material>,
    /// All meshes.
    pub meshes: Vec<Mesh>,
    /// What the scene shows, for the gallery (the scene file's `[gallery]`).
    pub info: SceneInfo,
    /// The scene's own GLSL program (`[shader]`), replacing the shading
    /// model in both backends.
    pub program: Option<program::ShaderProgram>,
}

/// A scene's description for the gallery; rendering ignores it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneInfo {
    /// A short title.
    pub title: Option<String>,
    /// The lecture slide the scene reproduces.
    pub slide: Option<String>,
    /// What the images show.
    pub caption: Option<String>,
    /// The shading models the gallery renders (empty: the scene's own).
    pub models: Vec<crate::settings::ShadingModel>,
    /// The README shows this scene (`glint gallery --docs` writes it).
    pub readme: bool,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            info: SceneInfo::default(),
            render: SceneRender::default(),
            camera: Camera::default(),
            ambient: Vec3::ZERO,
            lights: Vec::new(),
            materials: Vec::new(),
            meshes: Vec::new(),
            program: None,
        }
    }
}

impl Scene {
    /// Adds a material and returns its id.
    pub fn add_material(&mut self, material: Material) -> MaterialId {
        self.materials.push(material);
        self.materials.len() - 1
    }

    /// Total number of triangles over all meshes.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.data.triangle_count()).sum()
    }

    /// World-space bounds of all vertices, `None` for an empty scene.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        let mut any = false;
        for mesh in &self.meshes {
            for &p in &mesh.data.positions {
                let w = mesh.transform.transform_point3(p);
                lo = lo.min(w);
                hi = hi.max(w);
                any = true;
            }
        }
        any.then_some((lo, hi))
    }
}

/// A loaded scene and the warnings its loading raised (each naming its
/// file, line and key).
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The scene.
    pub scene: Scene,
    /// Problems that did not stop loading.
    pub warnings: Vec<String>,
}

/// Reads an input file whole, refusing before reading what cannot be a
/// scene or model: a folder, a device or pipe, an empty file, or a file
/// larger than `max_bytes`.
pub fn read_input_file(path: &Path, max_bytes: u64, what: &str) -> Result<Vec<u8>> {
    use std::io::Read;
    let meta = std::fs::metadata(path)
        .map_err(|e| Error::io(path, format!("cannot read the {what}"), e))?;
    if meta.is_dir() {
        return Err(Error::input(
            path,
            None,
            "",
            format!("is a folder, not a {what}"),
        ));
    }
    if !meta.is_file() {
        return Err(Error::input(
            path,
            None,
            "",
            format!("is not a regular file (a device or pipe?), not a {what}"),
        ));
    }
    if meta.len() == 0 {
        return Err(Error::input(path, None, "", format!("the {what} is empty")));
    }
    if meta.len() > max_bytes {
        return Err(Error::input(
            path,
            None,
            "",
            format!(
                "the {what} is {} bytes, over the limit of {max_bytes} bytes",
                meta.len()
            ),
        ));
    }
    let file = std::fs::File::open(path)
        .map_err(|e| Error::io(path, format!("cannot read the {what}"), e))?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, format!("cannot read the {what}"), e))?;
    if bytes.len() as u64 > max_bytes {
        return Err(Error::input(
            path,
            None,
            "",
            format!("the {what} grew past the limit of {max_bytes} bytes while being read"),
        ));
    }
    Ok(bytes)
}

/// Loads a scene file (.toml) or a glTF model (.glb, .gltf) as a scene.
pub fn load(path: &Path, options: toml::LoadOptions) -> Result<Loaded> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("toml") => toml::load(path, options),
        Some("glb") | Some("gltf") => gltf::load_scene(path, &options.gltf),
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
