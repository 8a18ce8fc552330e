//! The dispatcher: the checks a scene passes before either backend sees
//! it, the pieces both backends share, and the one `match` that runs a
//! backend.
//!
//! [`render_region`] checks the settings, the region and the scene,
//! prepares the world-space [`Geometry`], and then, for the chosen
//! [`Engine`]: the backend's build (the BVH, or the rasterizer's vertex
//! stage and binning) and its [`Plan`] (what it does with the settings);
//! from the plan the shading pass ([`ShadingPass`]: the [`Shader`] with its
//! lighting, over the camera's [`FilmMap`](crate::camera::FilmMap) and
//! sample pattern); the [`Image`]; the backend's fill through a [`Job`];
//! and the [`Rendered`] with its [`RenderStats`], assembled here once for
//! both backends.

use std::time::{Duration, Instant};

use crate::error::{Error, Result};
use crate::film::{Image, Region};
use crate::geometry::Geometry;
use crate::glsl::UserShader;
use crate::limits::{MAX_SCENE_TRIANGLES, PEAK_BYTES_PER_TRIANGLE, available_memory};
use crate::pass::{Job, Plan, ShadingPass};
use crate::progress::{NoProgress, Progress};
use crate::raster::{self, Rasterizer};
use crate::raytrace::{self, BuildQuality, Bvh, Traversal};
use crate::scene::Scene;
use crate::settings::{Backend, RenderSettings, ShadingModel};
use crate::shading::{Lighting, Shader, Texturing};
use crate::stats::{BackendFigures, RenderStats, Rendered};

/// Renders the whole image of `scene` with `settings`.
///
/// ```
/// use glint::prelude::*;
///
/// let mut scene = Scene::default();
/// let red = scene.add_material(Material::lecture(Vec3::new(1.0, 0.3, 0.0)));
/// scene.meshes.push(Mesh::new("ball", glint::primitives::uv_sphere(1.0, 16, 8), red));
/// scene.lights.push(Light::directional(Vec3::new(0.0, 1.0, 0.5), Vec3::splat(0.5)));
/// scene.ambient = Vec3::splat(0.3);
///
/// let settings = RenderSettings { width: 64, height: 48, ..RenderSettings::default() };
/// let out = glint::render(&scene, &settings).unwrap();
/// // The sphere's centre faces the camera: lit, orange.
/// let c = out.image.pixel(32, 24);
/// assert!(c.x > c.y && c.y > c.z);
/// ```
pub fn render(scene: &Scene, settings: &RenderSettings) -> Result<Rendered> {
    render_region(scene, settings, None, &NoProgress)
}

/// Renders `region` of the image (the whole image for `None`), reporting
/// progress. Each pixel is computed exactly as in a whole render.
pub fn render_region(
    scene: &Scene,
    settings: &RenderSettings,
    region: Option<Region>,
    progress: &dyn Progress,
) -> Result<Rendered> {
    let region = checked_region(settings, region)?;
    check_scene(scene)?;
    let start = Instant::now();
    let geometry = Geometry::from_scene(scene);
    let prepare = start.elapsed();
    let engine = Engine::of(settings.backend);
    let mut out = dispatch(scene, &geometry, settings, region, progress, engine)?;
    out.stats.prepare = prepare;
    out.image.expose(settings.exposure);
    Ok(out)
}

/// A backend with its options: what [`Backend`] picks, and what tests and
/// benchmarks pick beyond it.
#[derive(Clone, Copy)]
pub enum Engine<'a> {
    /// The ray tracer with a traversal, over a BVH already built over the
    /// geometry (so that benchmarks time renders apart from builds) or
    /// `None` to build one.
    RayTrace {
        /// A BVH built over the same geometry, or `None`.
        bvh: Option<&'a Bvh>,
        /// How camera rays go through it.
        traversal: Traversal,
    },
    /// The rasterizer, by one of its two paths.
    Raster(Rasterizer),
}

impl Engine<'_> {
    /// The engine a render with `backend` uses: the default traversal (a
    /// BVH built per render) or the tiled rasterizer.
    pub fn of(backend: Backend) -> Self {
        match backend {
            Backend::RayTrace => Engine::RayTrace {
                bvh: None,
                traversal: Traversal::default(),
            },
            Backend::Raster => Engine::Raster(Rasterizer::Tiled),
        }
    }
}

/// Renders `region` (the whole image for `None`) of `scene`, whose
/// world-space geometry is `geometry` ([`Geometry::from_scene`]), by
/// `engine` instead of `settings.backend`. The stats' `prepare` is 0 (the
/// geometry was made by the caller); with a BVH given, `build` is its
/// build time.
pub fn render_engine(
    scene: &Scene,
    geometry: &Geometry,
    settings: &RenderSettings,
    region: Option<Region>,
    progress: &dyn Progress,
    engine: Engine,
) -> Result<Rendered> {
    let region = checked_region(settings, region)?;
    check_scene(scene)?;
    dispatch(scene, geometry, settings, region, progress, engine)
}

/// The whole image for `None`, once the settings are known good; refuses a
/// region that is empty or outside the image.
fn checked_region(settings: &RenderSettings, region: Option<Region>) -> Result<Region> {
    settings.validate()?;
    let region = region.unwrap_or(Region::full(settings.width, settings.height));
    if !region.fits(settings.width, settings.height) {
        return Err(Error::Invalid(format!(
            "region x {}..{}, y {}..{} is empty or outside the {}×{} image",
            region.x0, region.x1, region.y0, region.y1, settings.width, settings.height
        )));
    }
    Ok(region)
}

/// The one `match` on the backend: its build and plan, then [`finish`].
fn dispatch(
    scene: &Scene,
    geometry: &Geometry,
    settings: &RenderSettings,
    region: Region,
    progress: &dyn Progress,
    engine: Engine,
) -> Result<Rendered> {
    let film = scene.camera.film(settings.width, settings.height);
    let program = match &scene.program {
        Some(spec) => {
            let user = UserShader::new(spec, scene, geometry, settings.width, settings.height)?;
            user.refuse(match engine {
                Engine::RayTrace { .. } => Backend::RayTrace,
                Engine::Raster(_) => Backend::Raster,
            })?;
            Some(user)
        }
        None => None,
    };
    let shared = Shared {
        scene,
        geometry,
        settings,
        region,
        progress,
        program: program.as_ref(),
    };
    match engine {
        Engine::RayTrace { bvh, traversal } => {
            let built;
            let bvh = match bvh {
                Some(bvh) => bvh,
                None => {
                    built = Bvh::build(geometry, BuildQuality::default());
                    &built
                }
            };
            let plan = raytrace::plan(settings);
            shared.finish(plan, film, bvh.build_time, |job, image| {
                raytrace::render(bvh, job, image, traversal)
            })
        }
        Engine::Raster(rasterizer) => {
            let mut plan = raster::plan(settings);
            plan.warnings.extend(raster::blend_warning(scene));
            let start = Instant::now();
            let clip = program.as_ref().map(UserShader::clip_positions);
            let setup =
                raster::Setup::with_clip(rasterizer, geometry, &film, region, plan.pattern, clip)?;
            let build = start.elapsed();
            shared.finish(plan, film, build, |job, image| setup.render(job, image))
        }
    }
}

/// What every backend's render shares.
struct Shared<'a> {
    scene: &'a Scene,
    geometry: &'a Geometry,
    settings: &'a RenderSettings,
    region: Region,
    progress: &'a dyn Progress,
    /// The scene's own program, compiled and through its vertex stage.
    program: Option<&'a UserShader>,
}

impl Shared<'_> {
    /// Makes the shading pass of `plan` over `film` and the image, has
    /// `fill` fill it, and assembles the result. `build` is the backend's
    /// build time; the render time runs from here until the image is in
    /// memory.
    fn finish(
        &self,
        plan: Plan,
        film: crate::camera::FilmMap,
        build: Duration,
        fill: impl FnOnce(&Job, &mut Image) -> BackendFigures,
    ) -> Result<Rendered> {
        let (scene, settings, geometry) = (self.scene, self.settings, self.geometry);
        let start = Instant::now();
        let lighting = Lighting {
            lights: &scene.lights,
            ambient: scene.ambient,
            viewer: scene.camera.viewer(),
            sampling: plan.area_sampling,
            seed: settings.seed,
        };
        // A program replaces the shading model (no flat/Gouraud caches).
        let model = match self.program {
            Some(_) => ShadingModel::Phong,
            None => settings.shading,
        };
        let texturing = Texturing::new(scene, film, settings.texture_filter, plan.texture_lod);
        let shader = Shader::textured(
            geometry,
            &scene.materials,
            lighting,
            model,
            plan.shadows,
            texturing,
        );
        scene.build_mips(settings.texture_filter);
        let pass = ShadingPass::new(
            shader,
            film,
            plan.pattern,
            settings.background,
            settings.aovs,
        )
        .with_program(self.program);
        let (w, h) = (settings.width, settings.height);
        let mut image = match plan.writes_every_pixel {
            // Only the ray tracer leaves ids out (the rasterizer keeps them).
            true => Image::to_overwrite(w, h, self.region, settings.aovs, settings.triangle_ids),
            false => Image::new(w, h, self.region, settings.background, settings.aovs),
        };
        let figures = fill(&Job::new(&pass, self.region, self.progress), &mut image);
        let render = start.elapsed();
        let mut warnings = plan.warnings;
        if let Some(program) = self.program {
            if let Some(e) = program.error() {
                return Err(Error::Invalid(e));
            }
            warnings.extend(program.warnings.iter().cloned());
        }
        Ok(Rendered {
            image,
            stats: RenderStats {
                triangles: geometry.triangle_count(),
                prepare: Duration::ZERO,
                build,
                render,
                camera_rays: figures.camera_rays,
                fragments: figures.fragments,
                shadow_rays: figures.shadow_rays,
                accel_bytes: figures.accel_bytes,
                geometry_bytes: geometry.heap_bytes(),
                split: figures.split,
            },
            warnings,
        })
    }
}

/// Refuses scenes the backends cannot use: dangling material or vertex
/// indices, and more triangles than [`MAX_SCENE_TRIANGLES`].
pub fn check_scene(scene: &Scene) -> Result<()> {
    let tris = scene.triangle_count();
    if tris > MAX_SCENE_TRIANGLES {
        return Err(Error::Invalid(format!(
            "the scene has {tris} triangles, over the limit of {MAX_SCENE_TRIANGLES}"
        )));
    }
    let need = tris as u64 * PEAK_BYTES_PER_TRIANGLE;
    if let Some(free) = available_memory().filter(|&free| need > free) {
        let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
        return Err(Error::Invalid(format!(
            "the scene has {tris} triangles: rendering them needs about {:.1} GiB at peak \
             ({PEAK_BYTES_PER_TRIANGLE} bytes per triangle), but only {:.1} GiB of memory is available",
            gib(need),
            gib(free)
        )));
    }
    for mesh in &scene.meshes {
        if mesh.material >= scene.materials.len() {
            return Err(Error::Invalid(format!(
                "mesh \"{}\" uses material {} but the scene has {} materials",
                mesh.name,
                mesh.material,
                scene.materials.len()
            )));
        }
        let n = mesh.data.positions.len();
        if let Some(normals) = mesh.data.normals.as_ref().filter(|v| v.len() != n) {
            return Err(Error::Invalid(format!(
                "mesh \"{}\" has {} normals for {n} positions",
                mesh.name,
                normals.len()
            )));
        }
        if let Some(t) = mesh
            .data
            .triangles
            .iter()
            .find(|t| t.iter().any(|&v| v as usize >= n))
        {
            return Err(Error::Invalid(format!(
                "mesh \"{}\" has a triangle {t:?} indexing past its {n} vertices",
                mesh.name
            )));
        }
        if !mesh.transform.is_finite() {
            return Err(Error::Invalid(format!(
                "mesh \"{}\" has a non-finite transform",
                mesh.name
            )));
        }
        if glam::Mat3::from_mat4(mesh.transform).determinant() == 0.0 {
            return Err(Error::Invalid(format!(
                "mesh \"{}\" has a singular transform (a zero scale flattens it)",
                mesh.name
            )));
        }
        if let Some(i) = mesh.data.positions.iter().position(|p| !p.is_finite()) {
            return Err(Error::Invalid(format!(
                "mesh \"{}\": vertex {i} has a non-finite position",
                mesh.name
            )));
        }
    }
    Ok(())
}
