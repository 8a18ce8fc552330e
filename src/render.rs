//! Render settings, the backend choice and the one `match` that picks a
//! backend.

use std::fmt;
use std::str::FromStr;
use std::time::{Duration, Instant};

use glam::Vec3;

use crate::error::{Error, Result};
use crate::film::{Image, Region};
use crate::geometry::Geometry;
use crate::progress::{NoProgress, Progress};
use crate::scene::Scene;
use crate::shading::ShadingModel;
use crate::{raster, raytrace};

/// Largest image glint renders: 2^28 pixels (16384 × 16384), checked
/// before anything is allocated.
pub const MAX_PIXELS: u64 = 1 << 28;

/// Largest scene glint renders: 2^26 (67M) triangles, about 10 GB with
/// the BVH, checked before the geometry is prepared.
pub const MAX_TRIANGLES: usize = 1 << 26;

/// Largest `spp` accepted.
pub const MAX_SPP: u32 = 1 << 16;

/// Which renderer finds what each pixel sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Backend {
    /// Primary rays through a BVH (the default).
    #[default]
    RayTrace,
    /// The reference GL-style rasterizer.
    Raster,
}

impl Backend {
    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Backend::RayTrace => "raytrace",
            Backend::Raster => "raster",
        }
    }
}

impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Backend {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "raytrace" => Ok(Backend::RayTrace),
            "raster" => Ok(Backend::Raster),
            _ => Err(format!(
                "unknown backend \"{s}\" (expected \"raytrace\" or \"raster\")"
            )),
        }
    }
}

/// How to render: the scene's `[render]` table, overridden by the
/// command line or by a program.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderSettings {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Flat, Gouraud or Phong.
    pub shading: ShadingModel,
    /// Ray tracer samples per pixel (1 = the pixel centre).
    pub spp: u32,
    /// Colour where no triangle is seen.
    pub background: Vec3,
    /// Ray tracer: cast shadow rays toward every light.
    pub shadows: bool,
    /// Seed of every random number of the render.
    pub seed: u64,
    /// Which backend renders.
    pub backend: Backend,
    /// Compute the depth, normal and albedo AOVs.
    pub aovs: bool,
}

impl Default for RenderSettings {
    /// The scene format's defaults: 640×480, Phong, 1 spp, black, no shadows.
    fn default() -> Self {
        RenderSettings {
            width: 640,
            height: 480,
            shading: ShadingModel::Phong,
            spp: 1,
            background: Vec3::ZERO,
            shadows: false,
            seed: 0,
            backend: Backend::RayTrace,
            aovs: false,
        }
    }
}

impl RenderSettings {
    /// Refuses sizes and counts glint cannot render.
    pub fn validate(&self) -> Result<()> {
        if self.width == 0 || self.height == 0 {
            return Err(Error::Invalid(format!(
                "image size {}×{} is empty: width and height must be at least 1",
                self.width, self.height
            )));
        }
        let pixels = self.width as u64 * self.height as u64;
        if pixels > MAX_PIXELS {
            return Err(Error::Invalid(format!(
                "image size {}×{} = {pixels} pixels is over the limit of {MAX_PIXELS} (2^28)",
                self.width, self.height
            )));
        }
        if self.spp == 0 || self.spp > MAX_SPP {
            return Err(Error::Invalid(format!(
                "spp = {} is out of range: it must be in 1..={MAX_SPP}",
                self.spp
            )));
        }
        Ok(())
    }
}

/// Figures of one render.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RenderStats {
    /// Triangles in the scene.
    pub triangles: usize,
    /// Preparing world-space geometry from the scene.
    pub prepare: Duration,
    /// BVH build (ray tracer) or vertex stage and binning (rasterizer).
    pub build: Duration,
    /// Everything after the build until the image is in memory.
    pub render: Duration,
    /// Primary rays (ray tracer) or fragments shaded (rasterizer).
    pub primary_rays: u64,
    /// Shadow rays.
    pub shadow_rays: u64,
    /// Heap bytes of the BVH or raster set-up.
    pub accel_bytes: usize,
    /// Heap bytes of the world-space geometry.
    pub geometry_bytes: usize,
}

impl RenderStats {
    /// Rays (primary and shadow) per second of render time.
    pub fn rays_per_second(&self) -> f64 {
        (self.primary_rays + self.shadow_rays) as f64 / self.render.as_secs_f64().max(1e-9)
    }
}

/// A finished render: the image and its figures.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// The rendered region.
    pub image: Image,
    /// How long it took and how much it traced.
    pub stats: RenderStats,
    /// Settings the backend could not honour (e.g. shadows in the
    /// rasterizer), for the caller to show.
    pub warnings: Vec<String>,
}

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
    settings.validate()?;
    let region = region.unwrap_or(Region::full(settings.width, settings.height));
    if !region.fits(settings.width, settings.height) {
        return Err(Error::Invalid(format!(
            "region x {}..{}, y {}..{} is empty or outside the {}×{} image",
            region.x0, region.x1, region.y0, region.y1, settings.width, settings.height
        )));
    }
    check_scene(scene)?;
    let start = Instant::now();
    let geometry = Geometry::from_scene(scene);
    let prepare = start.elapsed();
    let mut out = match settings.backend {
        Backend::RayTrace => raytrace::render(scene, &geometry, settings, region, progress),
        Backend::Raster => raster::render(scene, &geometry, settings, region, progress),
    }?;
    out.stats.prepare = prepare;
    out.stats.geometry_bytes = geometry.heap_bytes();
    Ok(out)
}

/// Refuses scenes the backends cannot use: dangling material or vertex
/// indices, and more triangles than [`MAX_TRIANGLES`].
pub fn check_scene(scene: &Scene) -> Result<()> {
    let tris = scene.triangle_count();
    if tris > MAX_TRIANGLES {
        return Err(Error::Invalid(format!(
            "the scene has {tris} triangles, over the limit of {MAX_TRIANGLES}"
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
