//! What a render returns: the image, its figures and its warnings. A
//! backend reports its own counts ([`BackendFigures`]); the dispatcher
//! ([`crate::render()`]) times the stages and assembles [`Rendered`], once
//! for both backends.

use std::time::Duration;

use crate::film::Image;

/// Figures of one render.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RenderStats {
    /// Triangles in the scene.
    pub triangles: usize,
    /// Preparing world-space geometry from the scene.
    pub prepare: Duration,
    /// BVH build (ray tracer) or vertex stage and binning (rasterizer).
    pub build: Duration,
    /// Everything after the build until the image is in memory (the
    /// shading pass's set-up, e.g. flat and Gouraud's colour caches,
    /// included).
    pub render: Duration,
    /// Camera (primary) rays traced: the ray tracer's count, 0 for the
    /// rasterizer.
    pub camera_rays: u64,
    /// Fragments shaded: the rasterizer's count, 0 for the ray tracer.
    pub fragments: u64,
    /// Shadow rays.
    pub shadow_rays: u64,
    /// Heap bytes of the BVH or raster set-up.
    pub accel_bytes: usize,
    /// Heap bytes of the world-space geometry.
    pub geometry_bytes: usize,
}

impl RenderStats {
    /// Samples that found what they see: camera rays (ray tracer) or
    /// fragments (rasterizer). The `--stats` field `primary_rays`.
    pub fn samples_shaded(&self) -> u64 {
        self.camera_rays + self.fragments
    }

    /// [`RenderStats::samples_shaded`] plus shadow rays, per second of
    /// render time (the `--stats` field `mrays_per_s`, in millions).
    pub fn rays_per_second(&self) -> f64 {
        (self.samples_shaded() + self.shadow_rays) as f64 / self.render.as_secs_f64().max(1e-9)
    }
}

/// What a backend counted while filling its region.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BackendFigures {
    /// Camera rays traced (ray tracer).
    pub camera_rays: u64,
    /// Fragments shaded (rasterizer).
    pub fragments: u64,
    /// Shadow rays traced.
    pub shadow_rays: u64,
    /// Heap bytes of what it traversed (BVH, or raster set-up and buffers).
    pub accel_bytes: usize,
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
