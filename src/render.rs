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

/// Largest scene glint renders: 2^25 (33.5M) triangles, about 11 GB at
/// the peak of the BVH build, checked before the geometry is prepared
/// (and scenes that would not fit the memory available are refused too).
pub const MAX_TRIANGLES: usize = 1 << 25;

/// Peak memory of a render per triangle, in bytes, for the memory check
/// before anything is built: measured 310 (a 10M-triangle scene peaked at
/// 3.1 GB, during the BVH build; the BVH and geometry then hold 107).
pub const PEAK_BYTES_PER_TRIANGLE: u64 = 320;

/// Memory a render may use: `MemAvailable` of /proc/meminfo, lowered to
/// the cgroup's remaining limit where one is set, and to the environment
/// variable `GLINT_MAX_MEMORY` (bytes, or with a K, M or G suffix) where
/// given. `None` when none of them is known.
pub fn available_memory() -> Option<u64> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok();
    let system = meminfo.as_deref().and_then(|m| {
        m.lines()
            .find(|l| l.starts_with("MemAvailable:"))?
            .split_whitespace()
            .nth(1)?
            .parse::<u64>()
            .ok()
            .map(|kb| kb * 1024)
    });
    let read = |f: &str| {
        std::fs::read_to_string(format!("/sys/fs/cgroup/{f}"))
            .ok()
            .and_then(|s| s.trim().parse::<u64>().ok())
    };
    let cgroup = match (read("memory.max"), read("memory.current")) {
        (Some(max), Some(current)) => Some(max.saturating_sub(current)),
        _ => None,
    };
    let user = std::env::var("GLINT_MAX_MEMORY")
        .ok()
        .and_then(|v| parse_bytes(&v));
    [system, cgroup, user].into_iter().flatten().min()
}

/// `123`, `64K`, `512M`, `2G` (powers of 1024) as bytes.
fn parse_bytes(s: &str) -> Option<u64> {
    let s = s.trim();
    let (digits, shift) = match s.chars().last()? {
        'k' | 'K' => (&s[..s.len() - 1], 10),
        'm' | 'M' => (&s[..s.len() - 1], 20),
        'g' | 'G' => (&s[..s.len() - 1], 30),
        _ => (s, 0),
    };
    digits.trim().parse::<u64>().ok()?.checked_mul(1 << shift)
}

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
    /// How the ray tracer splits area lights into points.
    pub area_sampling: AreaSamplingMode,
    /// Where the rasterizer samples each pixel: once at its centre (as GL
    /// does, the default) or at the ray tracer's `spp` sample positions
    /// (to compare anti-aliased images like for like).
    pub raster_samples: raster::PixelSamples,
}

/// How the ray tracer splits an area light into points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum AreaSamplingMode {
    /// `grid` without shadows, `jittered` with them (the default): with no
    /// visibility to sample, the cell-centre grid is the noise-free
    /// estimate (and the rasterizer's, so the backends agree); with
    /// shadows, jitter turns the grid's banded shadows into soft ones.
    #[default]
    Auto,
    /// The contract's n×n grid of cell centres, n = ceil(sqrt(samples)).
    Grid,
    /// `samples` stratified points, jittered by a hash of seed, pixel and
    /// sample.
    Jittered,
}

impl AreaSamplingMode {
    /// The name used in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            AreaSamplingMode::Auto => "auto",
            AreaSamplingMode::Grid => "grid",
            AreaSamplingMode::Jittered => "jittered",
        }
    }

    /// The ray tracer's sampling for these settings.
    pub fn resolve(self, shadows: bool, seed: u64) -> crate::shading::AreaSampling {
        use crate::shading::AreaSampling;
        match (self, shadows) {
            (AreaSamplingMode::Grid, _) | (AreaSamplingMode::Auto, false) => AreaSampling::Grid,
            _ => AreaSampling::Stratified { seed },
        }
    }
}

impl FromStr for AreaSamplingMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(AreaSamplingMode::Auto),
            "grid" => Ok(AreaSamplingMode::Grid),
            "jittered" => Ok(AreaSamplingMode::Jittered),
            _ => Err(format!(
                "unknown area sampling \"{s}\" (expected \"auto\", \"grid\" or \"jittered\")"
            )),
        }
    }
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
            area_sampling: AreaSamplingMode::Auto,
            raster_samples: raster::PixelSamples::Centre,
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
        Backend::Raster => raster::render_with(
            scene,
            &geometry,
            settings,
            region,
            progress,
            settings.raster_samples,
        ),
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
