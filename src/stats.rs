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
    /// Camera rays traced: one per sample, plus one each time a ray went
    /// on past a MASK cut-out, a BLEND layer or a `discard` (one more
    /// traversal of it); the ray tracer's count, 0 for the rasterizer.
    pub camera_rays: u64,
    /// Fragments shaded: the rasterizer's count, 0 for the ray tracer.
    pub fragments: u64,
    /// Shadow rays.
    pub shadow_rays: u64,
    /// Heap bytes of the BVH or raster set-up.
    pub accel_bytes: usize,
    /// Heap bytes of the world-space geometry.
    pub geometry_bytes: usize,
    /// Where the ray tracer's workers spent their time.
    pub split: TimeSplit,
}

impl RenderStats {
    /// Camera rays (ray tracer, continuations included) or fragments
    /// (rasterizer).
    pub fn samples_shaded(&self) -> u64 {
        self.camera_rays + self.fragments
    }

    /// Rays (camera rays plus shadow rays; the rasterizer has none) per
    /// second of render time: the `--stats` field `mrays_per_s`, in
    /// millions (README, "Throughput").
    pub fn rays_per_second(&self) -> f64 {
        (self.camera_rays + self.shadow_rays) as f64 / self.render.as_secs_f64().max(1e-9)
    }
}

/// What a backend counted while filling its region.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BackendFigures {
    /// Camera rays traced, continuations included (ray tracer;
    /// [`RenderStats::camera_rays`]).
    pub camera_rays: u64,
    /// Fragments shaded (rasterizer).
    pub fragments: u64,
    /// Shadow rays traced.
    pub shadow_rays: u64,
    /// Heap bytes of what it traversed (BVH, or raster set-up and buffers).
    pub accel_bytes: usize,
    /// Where its workers spent their time (ray tracer; zero otherwise).
    pub split: TimeSplit,
}

/// Where the ray tracer's workers spent their time, each summed over the
/// worker threads: tracing camera rays, tracing shadow rays, and all of
/// it (the rest is shading and film).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TimeSplit {
    /// Tracing camera rays.
    pub camera_rays: Duration,
    /// Tracing shadow rays.
    pub shadow_rays: Duration,
    /// Everything the workers did.
    pub work: Duration,
}

impl TimeSplit {
    /// Both splits' times added.
    pub fn plus(self, o: TimeSplit) -> TimeSplit {
        TimeSplit {
            camera_rays: self.camera_rays + o.camera_rays,
            shadow_rays: self.shadow_rays + o.shadow_rays,
            work: self.work + o.work,
        }
    }

    /// The split scaled to `wall` (the render's wall time): camera rays,
    /// shadow rays and the rest (shading and film) in ms, summing to
    /// `wall`'s share spent in the workers. None without figures.
    pub fn wall_ms(&self, wall: Duration) -> Option<[f64; 3]> {
        let work = self.work.as_secs_f64();
        if work <= 0.0 {
            return None;
        }
        let k = wall.as_secs_f64() * 1e3 / work;
        let (c, s) = (
            self.camera_rays.as_secs_f64(),
            self.shadow_rays.as_secs_f64(),
        );
        Some([c * k, s * k, (work - c - s).max(0.0) * k])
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
