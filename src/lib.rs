//! # glint
//!
//! A CPU ray tracer, and a reference rasterizer with OpenGL semantics, that
//! reproduce the classic illumination lecture exactly: the Phong
//! illumination model (ambient + diffuse + specular per RGB channel), point,
//! directional and area lights, and flat, Gouraud and Phong shading.
//!
//! ## The pipeline
//! Data moves one way:
//!
//! 1. a scene file ([`scene::toml`]) or glTF model ([`scene::gltf`]) becomes
//!    plain [`scene::Scene`] data (or a program builds one);
//! 2. [`geometry::Geometry`] flattens it to world space (normal matrix,
//!    derived normals, face normals);
//! 3. the camera's [`camera::FilmMap`] is the one pixel mapping: pixel
//!    centres and sample positions, the ray through a film position, the
//!    clip transform and viewport;
//! 4. a backend finds what each sample sees and fills batches of
//!    [`vis::SampleHit`] records (pixel, sample, film position, triangle,
//!    barycentrics, eye depth): the ray tracer ([`raytrace`], an obvhs BVH
//!    traced in 8×8 packets) or the rasterizer ([`raster`], GL's pipeline
//!    in tiles);
//! 5. the one shading pass, [`pass::ShadingPass`], turns each batch into
//!    film samples in three stages (surface, lighting, film) through the
//!    one shading core, [`shading::Shader`], by the chosen
//!    [`ShadingModel`];
//! 6. the [`film::Image`] (in a [`Rendered`] with its [`RenderStats`]) is
//!    written as PNG or EXR by [`image_io`].
//!
//! The dispatcher, [`render()`] ([`mod@render`]), runs these steps: it
//! checks the scene, builds the geometry, the backend's acceleration
//! structure and the shading pass, gives the backend a [`pass::Job`] and
//! assembles the result once for both backends.
//!
//! ## Conventions
//! Every convention (spaces and camera, pixels and samples, the
//! illumination equation, the shading models, lights, output encoding,
//! the comparison rule, settings precedence, limits, the scene-format and
//! texture rules) is stated once, in `docs/conventions.md` in the
//! repository; the module docs point there. How to render is
//! [`RenderSettings`] ([`settings`], a leaf module), built by the one
//! precedence rule [`RenderSettings::from_layers`]: built-in defaults <
//! the scene's `[render]` table ([`scene::Scene::render`]) < the command
//! line. The named limits are in [`limits`].
//!
//! ## Example
//! ```
//! use glint::prelude::*;
//!
//! let mut scene = Scene::default();
//! let m = scene.add_material(
//!     Material::lecture(Vec3::new(1.0, 0.3, 0.0)).with_specular(Vec3::ONE, 50.0),
//! );
//! scene.meshes.push(Mesh::new("sphere", glint::primitives::icosphere(1.0, 3), m));
//! scene.lights.push(Light::point(Vec3::new(2.0, 3.0, 4.0), Vec3::splat(0.8)));
//! scene.ambient = Vec3::splat(0.2);
//!
//! let settings = RenderSettings {
//!     width: 80,
//!     height: 60,
//!     shading: ShadingModel::Gouraud,
//!     ..RenderSettings::default()
//! };
//! let out = glint::render(&scene, &settings)?;
//! assert_eq!(out.image.rgb.len(), 80 * 60);
//! # Ok::<(), glint::Error>(())
//! ```

pub mod camera;
pub mod compare;
pub mod error;
pub mod film;
pub mod flip;
pub mod geometry;
pub mod glsl;
pub mod huge;
pub mod image_io;
pub mod input;
pub mod limits;
pub mod output;
pub mod pass;
pub mod progress;
pub mod raster;
pub mod raytrace;
pub mod render;
pub mod sampling;
pub mod scene;
pub mod settings;
pub mod shading;
pub mod stats;
pub mod texture;
pub mod ticks;
pub mod tiles;
pub mod vis;
pub mod workload;

pub use error::{Error, Result};
pub use glam::{Mat4, Vec3};
pub use render::{render, render_region};
/// The built-in meshes ([`scene::primitives`]).
pub use scene::primitives;
pub use settings::{AreaSampling, Backend, PixelSamples, RenderSettings, ShadingModel};
pub use stats::{RenderStats, Rendered};

/// The types most programs need.
pub mod prelude {
    pub use crate::camera::Camera;
    pub use crate::film::{Image, Region};
    pub use crate::render::render;
    pub use crate::scene::{Light, Material, Mesh, MeshData, Scene};
    pub use crate::settings::{Backend, RenderSettings, ShadingModel};
    pub use crate::stats::Rendered;
    pub use glam::{Mat4, Vec3};
}
