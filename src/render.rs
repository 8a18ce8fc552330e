//! The one `match` that picks a backend, and the checks a scene passes
//! before either backend sees it.

use std::time::Instant;

use crate::error::{Error, Result};
use crate::film::Region;
use crate::geometry::Geometry;
use crate::limits::{MAX_SCENE_TRIANGLES, PEAK_BYTES_PER_TRIANGLE, available_memory};
use crate::progress::{NoProgress, Progress};
use crate::scene::Scene;
use crate::settings::{Backend, RenderSettings};
use crate::stats::Rendered;
use crate::{raster, raytrace};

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
