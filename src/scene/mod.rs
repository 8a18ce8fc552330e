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

mod embedded;
pub mod glb;
pub mod gltf;
mod load;
pub mod material_inputs;
pub mod material_terms;
mod primitive_uvs;
pub mod primitives;
pub mod program;
pub mod read;
pub mod tangent_frames;
pub mod texture_table;
pub mod toml;
pub mod vertex_attributes;

use glam::{Mat4, Vec2, Vec3, Vec4};

use crate::camera::Camera;
use crate::settings::{SceneRender, TextureFilter};

pub use embedded::{EMBEDDED_ROOT, EmbeddedFiles, embedded_file};
pub use load::{Loaded, check_values, load};
pub use material_inputs::{
    AlphaMode, AttributeNeeds, GltfInputs, MaterialInputs, PhongOverrides, Slot, SpecularInputs,
    TextureId, TextureRef, TomlInputs,
};
pub use material_terms::{SurfaceTerms, VertexTerms};
pub use texture_table::SceneTexture;

/// Phong material: the lecture's reflectivities Ka, Kd, Ks and shininess s.
///
/// These are a material's *constant* terms: all there is for a TOML
/// material without textures (and for programs), and for a glTF material
/// its terms with every texture and vertex colour at 1 (textures.md's
/// mapping of the factors, `extras` applied). What a material reads per
/// texel or vertex is its [`MaterialInputs`] ([`Scene::inputs`]); the
/// shading stage evaluates both together with
/// [`MaterialInputs::terms`] (see [`material_inputs`] for the design).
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
    /// KHR_lights_punctual's spot light: a point source at `position`
    /// whose light fills a cone around `axis`. Full intensity within the
    /// inner cone, none outside the outer cone, and between them the factor
    /// t², t = clamp((cos θ − cos outer) / max(0.001, cos inner − cos outer),
    /// 0, 1), θ the angle between `axis` and the ray from the light to the
    /// point (docs/conventions.md, "Lights").
    Spot {
        /// World-space position.
        position: Vec3,
        /// Unit vector along the cone's axis, from the light outward.
        axis: Vec3,
        /// Cosine of the inner cone's half-angle.
        cos_inner: f32,
        /// Cosine of the outer cone's half-angle (≤ `cos_inner`).
        cos_outer: f32,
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
    /// Optional distance attenuation 1 / (c + l·d + q·d²) for point, spot
    /// and area lights; `None` (the lecture's choice) means no attenuation.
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

    /// A spot light at `position` shining toward `target`, with inner and
    /// outer cone half-angles in degrees (0 ≤ inner ≤ outer ≤ 90, outer >
    /// 0; not checked here), Id = Is = `intensity`, no attenuation.
    pub fn spot(
        position: Vec3,
        target: Vec3,
        inner_deg: f32,
        outer_deg: f32,
        intensity: Vec3,
    ) -> Self {
        Light {
            kind: LightKind::Spot {
                position,
                axis: (target - position).normalize(),
                cos_inner: inner_deg.to_radians().cos(),
                cos_outer: outer_deg.to_radians().cos(),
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
///
/// Every per-vertex attribute has one value per position. Texture
/// coordinates follow glTF: (0, 0) is the top-left corner of an image, v
/// runs down.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshData {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Vertex normals, one per position, or `None` to derive them
    /// (area-weighted face normals: docs/conventions.md, "Spaces and camera").
    pub normals: Option<Vec<Vec3>>,
    /// Counter-clockwise triangles, indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
    /// Texture coordinate sets: `uvs[n]` is TEXCOORD_n. The glTF loader
    /// fills the sets 0 up to the highest one the mesh's material reads
    /// (none for an untextured material); the built-in primitives have
    /// set 0.
    pub uvs: Vec<Vec<Vec2>>,
    /// COLOR_0 as linear RGBA (an RGB accessor gets alpha 1), where the
    /// mesh's material reads it (glTF materials only).
    pub colors: Option<Vec<Vec4>>,
    /// Model-space tangents: xyz and the handedness w = ±1 (glTF's TANGENT:
    /// bitangent = cross(N, T)·w), where the mesh's material has a normal
    /// map: the file's TANGENT, or MikkTSpace ([`tangent_frames`]).
    pub tangents: Option<Vec<Vec4>>,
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
    /// Materials, referenced by index from meshes: their constant terms.
    /// A material whose inputs are [`MaterialInputs::Gltf`] takes its
    /// Phong terms per texel from those inputs (the file's factors and
    /// textures), not from here: to change such a material's terms, set
    /// its inputs to [`MaterialInputs::Constant`] as well (what
    /// `tests/gltf_compressed.rs` does to compare diffuse shading only).
    pub materials: Vec<Material>,
    /// What each material reads per texel or vertex, by the same index
    /// as `materials`. Shorter than `materials` where the rest are
    /// [`MaterialInputs::Constant`] (so a program that pushes plain
    /// materials need not touch it); read it through [`Scene::inputs`].
    pub material_inputs: Vec<MaterialInputs>,
    /// The decoded images the materials' [`TextureRef`]s name, each
    /// decoded once however many materials or colour spaces use it.
    pub textures: Vec<SceneTexture>,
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
            material_inputs: Vec::new(),
            textures: Vec::new(),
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

    /// Adds a material with what it reads per texel or vertex, and returns
    /// its id.
    pub fn add_material_with(&mut self, material: Material, inputs: MaterialInputs) -> MaterialId {
        let id = self.add_material(material);
        if !matches!(inputs, MaterialInputs::Constant) {
            self.material_inputs
                .resize_with(id, || MaterialInputs::Constant);
            self.material_inputs.push(inputs);
        }
        id
    }

    /// What material `id` reads per texel or vertex
    /// ([`MaterialInputs::Constant`] where `material_inputs` says nothing).
    pub fn inputs(&self, id: MaterialId) -> &MaterialInputs {
        self.material_inputs
            .get(id)
            .unwrap_or(&MaterialInputs::Constant)
    }

    /// Bytes the scene's textures hold when rendered with `filter`: every
    /// image's texels, plus with [`TextureFilter::Mipmapped`] one mip chain
    /// per colour space it is read in (built or not). For the memory
    /// check before a render.
    pub fn texture_bytes(&self, filter: TextureFilter) -> u64 {
        self.textures.iter().map(|t| t.bytes(filter)).sum()
    }

    /// Builds now the mip chains a render with `filter` samples (none for
    /// [`TextureFilter::Bilinear`]), so that no render thread waits for one.
    pub fn build_mips(&self, filter: TextureFilter) {
        if filter == TextureFilter::Mipmapped {
            for t in &self.textures {
                t.build_mips();
            }
        }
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
