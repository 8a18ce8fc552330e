//! The reference rasterizer backend: the GL pipeline on the CPU.
//!
//! 1. **Vertex stage** ([`vertex`]): clip = P·V·p with the
//!    camera's `gluPerspective` / `gluLookAt` matrices, as the camera's
//!    [`FilmMap`] gives them (the geometry is already in world space, so
//!    the model matrix and the normal matrix were applied by
//!    [`Geometry`]). Gouraud's per-vertex and flat's per-face colours are
//!    the shading pass's caches, lit with area lights as the n×n grid of
//!    docs/conventions.md ("Lights", [`AreaSampling::Grid`], which
//!    [`plan`] asks for).
//! 2. **Clipping** ([`clip`]) in homogeneous clip space against the near,
//!    far and four side planes (Sutherland–Hodgman); clipped vertices carry
//!    their barycentrics with respect to the original triangle.
//! 3. **Set-up** ([`setup`]): viewport mapping (pixel centres at +0.5, row
//!    0 at the top), vertices snapped to 1/256 pixel, exact integer edge
//!    functions with the top-left fill rule, the window-z plane. No
//!    back-face culling.
//! 4. **Rasterization** ([`coverage`]): every covered pixel centre is
//!    depth-tested (LESS on a float buffer, window z linear in screen space;
//!    the first triangle drawn wins a tie) into a visibility buffer.
//! 5. **Shading**: each pixel's (triangle, perspective-correct
//!    barycentrics, depth) becomes a [`SampleHit`](crate::vis::SampleHit)
//!    ([`vertex::hit_at`]), and batches of them go through the shading
//!    pass ([`crate::pass`]), the very code the ray tracer's hits go
//!    through.
//!
//! [`Rasterizer::Tiled`] is the fast path ([`tiled`]): triangles set up in
//! chunks in parallel and binned to tiles, tiles rasterized in parallel
//! with incremental edge functions, shading deferred per tile.
//! [`Rasterizer::Reference`] is the plain path, one triangle after another
//! over one buffer: the oracle the fast path is tested against. Both give
//! the same bits whatever the thread count. [`Setup::new`] is the build
//! (vertex stage, and binning for the tiled path), [`Setup::render`] the
//! rest.
//!
//! The rasterizer has no shadow rays (`shadows = true` is ignored with a
//! warning). As a GL program it samples each pixel once, at its centre,
//! exactly where the ray tracer's primary ray goes at 1 spp; the scene's
//! `spp` is the ray tracer's and is ignored with a warning. To compare with
//! an anti-aliased ray-traced image, [`PixelSamples::RayTracer`] draws one
//! pass per ray-tracer sample at its very position and averages them as
//! the ray tracer does (`glint render --backend both` does this).

pub mod clip;
pub mod coverage;
mod reference;
pub mod setup;
pub mod tiled;
pub mod vertex;

use crate::camera::{Camera, FilmMap, SamplePattern};
use crate::error::{Error, Result};
use crate::film::{Image, Region};
use crate::geometry::Geometry;
use crate::limits::MAX_RASTER_TRIANGLES;
use crate::pass::{Job, Plan};
use crate::scene::{AlphaMode, Scene};
use crate::settings::{AreaSampling, PixelSamples, RenderSettings};
use crate::shading::LodRule;
use crate::stats::BackendFigures;
use vertex::Vertices;

/// Which of the two rasterizers runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Rasterizer {
    /// Binned tiles in parallel ([`tiled`]).
    #[default]
    Tiled,
    /// The plain oracle: one triangle after another, every pixel tested on
    /// its own, one thread. Slow; the tests' oracle.
    Reference,
}

/// How the rasterizer honours `settings`: no shadows, area lights as n×n
/// grids, each pixel sampled once at its centre or at the ray tracer's
/// samples ([`RenderSettings::raster_samples`]), with a warning for each
/// setting it ignores.
pub fn plan(settings: &RenderSettings) -> Plan {
    let samples = settings.raster_samples;
    Plan {
        shadows: false,
        area_sampling: AreaSampling::Grid,
        pattern: SamplePattern::new(samples.count(settings.spp), settings.seed),
        texture_lod: LodRule::Quad,
        warnings: warnings(settings, samples),
        writes_every_pixel: false,
    }
}

/// The rasterizer's build: the vertex stage, and for the tiled path the
/// set-up and binning of every triangle.
pub struct Setup {
    verts: Vertices,
    /// The tiled path's bins; `None` for the reference path.
    binned: Option<tiled::Binned>,
}

impl Setup {
    /// Runs the vertex stage of `geometry` through `film` and, for the
    /// tiled path, bins its triangles for `region` sampled by `pattern`.
    pub fn new(
        rasterizer: Rasterizer,
        geometry: &Geometry,
        film: &FilmMap,
        region: Region,
        pattern: SamplePattern,
    ) -> Result<Setup> {
        Self::with_clip(rasterizer, geometry, film, region, pattern, None)
    }

    /// [`Setup::new`] with a scene program's `gl_Position` per vertex
    /// (`clip`) in place of the camera's P·V·p.
    pub fn with_clip(
        rasterizer: Rasterizer,
        geometry: &Geometry,
        film: &FilmMap,
        region: Region,
        pattern: SamplePattern,
        clip: Option<Vec<glam::Vec4>>,
    ) -> Result<Setup> {
        let tiled = match rasterizer {
            Rasterizer::Tiled => true,
            Rasterizer::Reference => false,
        };
        if tiled && geometry.triangle_count() > MAX_RASTER_TRIANGLES {
            return Err(Error::Invalid(format!(
                "the raster backend draws at most {MAX_RASTER_TRIANGLES} triangles; the scene has {}",
                geometry.triangle_count()
            )));
        }
        let verts = match clip {
            Some(clip) => Vertices::from_program(clip, film),
            None => Vertices::transform(geometry, film),
        };
        let binned = tiled.then(|| {
            tiled::Binned::new(
                geometry,
                &verts,
                film,
                region,
                pattern.spp,
                tiled::MAX_TILES,
            )
        });
        Ok(Setup { verts, binned })
    }

    /// Fills `image` (the job's region, which the set-up was made for).
    pub fn render(&self, job: &Job, image: &mut Image) -> BackendFigures {
        match &self.binned {
            Some(binned) => tiled::render(binned, &self.verts, job, image),
            None => reference::render(&self.verts, job, image),
        }
    }
}

/// How many times each pixel of a `width` × `height` image is covered by
/// the triangles of `geometry` seen from `camera`, without depth test: a
/// hook for testing the fill rule (a closed surface of triangles sharing
/// edges covers each pixel of its silhouette exactly once per layer).
pub fn coverage_counts(
    geometry: &Geometry,
    camera: &Camera,
    width: u32,
    height: u32,
    rasterizer: Rasterizer,
) -> Vec<u32> {
    let region = Region::full(width, height);
    let film = camera.film(width, height);
    let verts = Vertices::transform(geometry, &film);
    match rasterizer {
        Rasterizer::Reference => reference::coverage(geometry, &verts, &film, region),
        Rasterizer::Tiled => tiled::coverage(geometry, &verts, &film, region),
    }
}

/// The rasterizer's rule for alphaMode BLEND (textures.md "Alpha, sides":
/// drawn as MASK at 0.5, outside the cross-check), as one warning naming
/// the first BLEND material the meshes use and counting them; `None`
/// without any.
pub fn blend_warning(scene: &Scene) -> Option<String> {
    let mut used: Vec<usize> = scene.meshes.iter().map(|m| m.material).collect();
    used.sort_unstable();
    used.dedup();
    used.retain(|&m| scene.inputs(m).alpha_mode() == AlphaMode::Blend);
    let first = scene.materials.get(*used.first()?)?;
    Some(format!(
        "material \"{}\": alphaMode BLEND ({} material(s)) is drawn by the raster backend as \
         MASK with alpha cutoff 0.5 (the ray tracer composites BLEND surfaces)",
        first.name,
        used.len()
    ))
}

/// The settings the rasterizer cannot honour, as user-facing warnings.
pub fn warnings(settings: &RenderSettings, samples: PixelSamples) -> Vec<String> {
    let mut w = Vec::new();
    if settings.shadows {
        w.push("the raster backend has no shadow rays; shadows ignored".to_string());
    }
    if settings.spp > 1 && samples == PixelSamples::Centre {
        w.push(format!(
            "the raster backend samples each pixel once, at its centre, as GL does; spp = {} (the ray tracer's samples) ignored",
            settings.spp
        ));
    }
    w
}
