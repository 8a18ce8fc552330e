//! One scene by both backends, compared: the ray tracer, then the
//! rasterizer at the ray tracer's very sample positions (so that
//! anti-aliased images compare like for like), then [`compare()`] with
//! triangle ids.

use super::{Comparison, compare};
use crate::error::Result;
use crate::film::Region;
use crate::progress::Progress;
use crate::render::render_region;
use crate::scene::Scene;
use crate::settings::{Backend, PixelSamples, RenderSettings};
use crate::stats::Rendered;

/// The comparison's tolerance for interior pixels: 1e-3 per channel
/// (docs/conventions.md, "Comparison rule").
pub const TOLERANCE: f64 = 1e-3;

/// The largest share of pixels that may be over [`TOLERANCE`], or show
/// different triangles: 1 %.
pub const MAX_SHARE: f64 = 0.01;

/// Both renders of one scene and their comparison.
#[derive(Debug, Clone)]
pub struct BothResult {
    /// The settings the ray tracer rendered with.
    pub raytrace_settings: RenderSettings,
    /// The ray tracer's render.
    pub raytrace: Rendered,
    /// The settings the rasterizer rendered with.
    pub raster_settings: RenderSettings,
    /// The rasterizer's render, at the ray tracer's samples.
    pub raster: Rendered,
    /// Ray tracer against rasterizer, with triangle ids.
    pub comparison: Comparison,
}

/// Renders `region` of `scene` (the whole image for `None`) with the ray
/// tracer and with the rasterizer, both from `settings` (its `backend` is
/// ignored; the rasterizer takes the ray tracer's sample positions,
/// [`PixelSamples::RayTracer`]), and compares the two at `tolerance`
/// ([`TOLERANCE`] for the comparison rule of docs/conventions.md) with
/// triangle ids.
pub fn render_both(
    scene: &Scene,
    settings: &RenderSettings,
    region: Option<Region>,
    progress: &dyn Progress,
    tolerance: f64,
) -> Result<BothResult> {
    let with = |backend| RenderSettings {
        backend,
        raster_samples: PixelSamples::RayTracer,
        ..settings.clone()
    };
    let (raytrace_settings, raster_settings) = (with(Backend::RayTrace), with(Backend::Raster));
    let raytrace = render_region(scene, &raytrace_settings, region, progress)?;
    let raster = render_region(scene, &raster_settings, region, progress)?;
    let comparison = compare(&raytrace.image, &raster.image, tolerance, true)?;
    Ok(BothResult {
        raytrace_settings,
        raytrace,
        raster_settings,
        raster,
        comparison,
    })
}
