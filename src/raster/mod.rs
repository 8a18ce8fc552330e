//! The reference rasterizer backend: the GL pipeline on the CPU.
//!
//! 1. **Vertex stage** ([`vertex`]): clip = P·V·p with the
//!    camera's `gluPerspective` / `gluLookAt` matrices (the geometry is
//!    already in world space, so the model matrix and the normal matrix
//!    were applied by [`Geometry`]). Gouraud's per-vertex and flat's
//!    per-face colours are the shared [`Shader`]'s caches, computed here
//!    with area lights as the n×n grid of docs/conventions.md ("Lights",
//!    [`AreaSampling::Grid`]).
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
//! 5. **Shading**: one pass over the visibility buffer turns each pixel's
//!    (triangle, perspective-correct barycentrics) into a
//!    [`crate::shading::Hit`] and calls [`Shader::shade`], the very code the
//!    ray tracer calls.
//!
//! [`render`] is the fast path ([`tiled`]): triangles set up in chunks in
//! parallel and binned to tiles, tiles rasterized in parallel with
//! incremental edge functions, shading deferred per tile. [`reference()`] is
//! the plain path, one triangle after another over one buffer: the oracle
//! the fast path is tested against. Both give the same bits whatever the
//! thread count.
//!
//! The rasterizer has no shadow rays (`shadows = true` is ignored with a
//! warning). As a GL program it samples each pixel once, at its centre,
//! exactly where the ray tracer's primary ray goes at 1 spp; the scene's
//! `spp` is the ray tracer's and is ignored with a warning. To compare with
//! an anti-aliased ray-traced image, [`render_with`] and
//! [`PixelSamples::RayTracer`] draw one pass per ray-tracer sample at its
//! very position and average them as the ray tracer does (`glint render
//! --backend both` does this).

pub mod clip;
pub mod coverage;
mod reference;
pub mod setup;
pub mod tiled;
pub mod vertex;

use crate::camera::Camera;
use crate::error::Result;
use crate::film::{PixelSum, Region};
use crate::geometry::Geometry;
use crate::progress::Progress;
use crate::scene::Scene;
use crate::settings::{AreaSampling, PixelSamples, RenderSettings};
use crate::shading::{Hit, Lighting, NoShadows, SampleKey, Shader};
use crate::stats::Rendered;
use vertex::{Vertices, Weights};

/// Which of the two rasterizers runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Rasterizer {
    /// Binned tiles in parallel ([`render`]).
    #[default]
    Tiled,
    /// The plain oracle ([`reference()`]).
    Reference,
}

/// Renders `region` of `scene` the way a GL pipeline does: the backend
/// ([`PixelSamples::Centre`], the fast path).
pub fn render(
    scene: &Scene,
    geometry: &Geometry,
    settings: &RenderSettings,
    region: Region,
    progress: &dyn Progress,
) -> Result<Rendered> {
    render_with(
        scene,
        geometry,
        settings,
        region,
        progress,
        PixelSamples::Centre,
    )
}

/// Renders `region` by the fast path with the given pixel samples.
pub fn render_with(
    scene: &Scene,
    geometry: &Geometry,
    settings: &RenderSettings,
    region: Region,
    progress: &dyn Progress,
    samples: PixelSamples,
) -> Result<Rendered> {
    let mut out = tiled::render(
        scene,
        geometry,
        settings,
        region,
        progress,
        samples.count(settings.spp),
    )?;
    out.warnings = warnings(settings, samples);
    Ok(out)
}

/// The same image by the plain path: one triangle after another, every
/// pixel tested on its own, one thread. Slow; the tests' oracle.
pub fn reference(
    scene: &Scene,
    geometry: &Geometry,
    settings: &RenderSettings,
    region: Region,
    samples: PixelSamples,
) -> Result<Rendered> {
    let mut out = reference::render(
        scene,
        geometry,
        settings,
        region,
        samples.count(settings.spp),
    )?;
    out.warnings = warnings(settings, samples);
    Ok(out)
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

/// The lights as the rasterizer sees them: area lights as n×n grids.
fn lighting(scene: &Scene) -> Lighting<'_> {
    Lighting {
        lights: &scene.lights,
        ambient: scene.ambient,
        eye: scene.camera.position,
        sampling: AreaSampling::Grid,
        seed: 0,
    }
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

/// Shades sample `sample` of pixel `pixel` (whole-image number), which
/// sees triangle `tri` with weights `w`, into `sum`: what the ray tracer
/// sums, in the same order.
#[inline]
#[allow(clippy::too_many_arguments)]
fn shade_into(
    sum: &mut PixelSum,
    shader: &Shader,
    pixel: u64,
    sample: u32,
    spp: u32,
    tri: u32,
    w: Weights,
    aovs: bool,
) {
    let hit = Hit {
        tri,
        b1: w.b1,
        b2: w.b2,
    };
    let key = SampleKey::pixel(pixel, sample, spp);
    let (colour, aov) = shader.shade_sample(hit, key, &NoShadows, aovs);
    sum.add(sample, colour, tri, w.depth, aov);
}

/// The shader both rasterizers use: the shared caches, area lights as grids.
fn shader<'a>(scene: &'a Scene, geometry: &'a Geometry, settings: &RenderSettings) -> Shader<'a> {
    Shader::new(
        geometry,
        &scene.materials,
        lighting(scene),
        settings.shading,
        false,
    )
}
