//! The mesh-size sweep behind `glint bench`: BVH build and render cost of
//! both backends against the triangle count, measured on deterministic
//! procedural meshes ([`meshes`]), written as CSV, Markdown and SVG plots
//! ([`report`], [`plot`]).
//!
//! Every mesh is a sphere of radius [`meshes::RADIUS`] filling most of the
//! default camera's view (at (0, 0, 4), 45° field of view), Phong-shaded under one point light, one
//! sample per pixel, no shadows. For each mesh and backend the whole
//! render ([`render_region`]) is run [`SweepOptions::repeats`] times and
//! the median of each figure is kept, because the machine is shared and
//! single runs are noisy. The ray tracer's trace-only rate is measured
//! apart, through the public single-ray [`Bvh::closest`] on the same
//! camera rays.
//!
//! Memory per triangle comes from [`RenderStats::accel_bytes`] and
//! [`RenderStats::geometry_bytes`] of each render, not from the
//! process's peak resident size, which only grows during a sweep.

pub mod meshes;
pub mod plot;
pub mod report;

use std::cell::Cell;
use std::time::{Duration, Instant};

use glam::Vec3;
use rayon::prelude::*;

use crate::geometry::Geometry;
use crate::progress::{NoProgress, Progress};
use crate::raytrace::{BuildQuality, Bvh};
use crate::render::render_region;
use crate::scene::{Light, Material, Mesh, MeshData, Scene};
use crate::settings::ShadingModel;
use crate::settings::{Backend, RenderSettings, SceneRender};
use crate::stats::RenderStats;

pub use meshes::{BenchMesh, MeshKind};

/// What the sweep measures and how.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOptions {
    /// Largest mesh, in triangles (see [`sweep_sizes`]).
    pub max_triangles: usize,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Runs of every measurement; the median is kept.
    pub repeats: u32,
}

impl SweepOptions {
    /// The full sweep: 1,280 to 4M triangles at 1024×1024, 3 runs each.
    pub fn full() -> Self {
        SweepOptions {
            max_triangles: 4_000_000,
            width: 1024,
            height: 1024,
            repeats: 3,
        }
    }

    /// A sweep of seconds: up to 6,000 triangles at 64×64, one run each.
    pub fn quick() -> Self {
        SweepOptions {
            max_triangles: 6_000,
            width: 64,
            height: 64,
            repeats: 1,
        }
    }
}

/// The sweep's mesh sizes up to `max`: the icosphere sizes 20·4^n and the
/// sizes 40·4^n between them (n ≥ 3, so from 1,280 triangles; about three
/// per decade), and `max` itself when the largest of those is below
/// 0.8·`max`.
pub fn sweep_sizes(max: usize) -> Vec<usize> {
    let mut sizes = Vec::new();
    for n in 3..=11u32 {
        let base = 20usize << (2 * n);
        sizes.extend([base, 2 * base].into_iter().filter(|&s| s <= max));
    }
    match sizes.last() {
        Some(&last) if (last as f64) < 0.8 * max as f64 => sizes.push(max),
        None if max > 0 => sizes.push(max),
        _ => {}
    }
    sizes
}

/// The primary-ray benchmark scene of the performance work: the irregular
/// (noise-displaced) sphere with at least `triangles` triangles
/// ([`crate::primitives::frequency_for`]), `size` × `size`, in [`bench_scene`].
pub fn primary_ray_scene(triangles: usize, size: u32, seed: u64) -> Scene {
    let f = crate::primitives::frequency_for(triangles);
    let mesh = crate::primitives::noisy_icosphere(meshes::RADIUS, f, meshes::AMPLITUDE, seed);
    bench_scene(mesh, size, size)
}

/// The benchmark scene around `data`: the default camera, a lecture
/// material with a highlight, one point light, Phong, 1 spp, no shadows.
pub fn bench_scene(data: MeshData, width: u32, height: u32) -> Scene {
    let mut scene = Scene::default();
    let m = scene.add_material(
        Material::lecture(Vec3::new(0.9, 0.45, 0.2)).with_specular(Vec3::splat(0.6), 40.0),
    );
    scene.meshes.push(Mesh::new("sphere", data, m));
    scene
        .lights
        .push(Light::point(Vec3::new(2.0, 3.0, 4.0), Vec3::splat(0.8)));
    scene.ambient = Vec3::splat(0.2);
    scene.render = SceneRender {
        width: Some(width),
        height: Some(height),
        shading: Some(ShadingModel::Phong),
        spp: Some(1),
        shadows: Some(false),
        ..SceneRender::default()
    };
    scene
}

/// Medians of one backend's runs on one mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// BVH build (ray tracer) or set-up (rasterizer), ms.
    pub build_ms: f64,
    /// Everything after the build until the image is in memory, ms.
    pub render_ms: f64,
    /// Primary rays (ray tracer) or pixel samples (rasterizer) per second
    /// of render time, in millions: width·height·spp / render time.
    pub msamples_per_s: f64,
    /// Ray tracer only: closest-hit rays per second, in millions, of the
    /// single-ray [`Bvh::closest`] on the same camera rays (trace only, no
    /// shading, all threads).
    pub trace_mrays_per_s: Option<f64>,
    /// Heap bytes of the BVH or the raster set-up.
    pub accel_bytes: usize,
    /// Heap bytes of the world-space geometry.
    pub geometry_bytes: usize,
}

impl Measured {
    /// Bytes of acceleration structure and geometry per triangle.
    pub fn bytes_per_triangle(&self, triangles: usize) -> f64 {
        (self.accel_bytes + self.geometry_bytes) as f64 / triangles.max(1) as f64
    }
}

/// One mesh × backend of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Smooth or irregular.
    pub kind: MeshKind,
    /// The generator and its arguments.
    pub mesh: String,
    /// Triangles of the mesh.
    pub triangles: usize,
    /// Which backend.
    pub backend: Backend,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Runs behind each median.
    pub repeats: u32,
    /// The figures, or why the backend could not render (e.g. the
    /// rasterizer is not there yet).
    pub result: Result<Measured, String>,
}

/// The median of `v` (the mean of the middle two for an even count).
pub fn median(v: &mut [f64]) -> f64 {
    assert!(!v.is_empty(), "median of nothing");
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Work units of one measurement of a mesh, for the progress bar: a run
/// costs roughly its triangles plus its pixels.
fn units(triangles: usize, options: &SweepOptions) -> u64 {
    triangles as u64 + options.width as u64 * options.height as u64
}

/// Runs the sweep over both mesh kinds at every [`sweep_sizes`] size,
/// reporting each finished run on `progress` and a line per mesh to `log`.
pub fn run_sweep(options: &SweepOptions, progress: &dyn Progress, log: &dyn Fn(&str)) -> Vec<Row> {
    let sizes = sweep_sizes(options.max_triangles);
    let repeats = options.repeats.max(1);
    // Per mesh: `repeats` renders per backend and `repeats` trace runs.
    let total: u64 = sizes
        .iter()
        .map(|&s| 2 * 3 * repeats as u64 * units(s, options))
        .sum();
    progress.begin("bench", total);
    let mut rows = Vec::new();
    for &size in &sizes {
        for kind in MeshKind::ALL {
            let mesh = BenchMesh::new(kind, size);
            let tris = mesh.triangles();
            let step = units(size, options);
            let scene = bench_scene(mesh.data, options.width, options.height);
            // Runs done for this mesh; a backend that fails early has its
            // share of the bar filled at the end.
            let runs = Cell::new(0u64);
            let tick = || {
                runs.set(runs.get() + 1);
                progress.advance(step);
            };
            for backend in [Backend::RayTrace, Backend::Raster] {
                let mut result = measure_renders(&scene, backend, repeats, &tick);
                if let (Backend::RayTrace, Ok(m)) = (backend, result.as_mut()) {
                    m.trace_mrays_per_s = Some(trace_only(&scene, repeats, &tick));
                }
                log(&report::log_line(kind, tris, backend, &result));
                rows.push(Row {
                    kind,
                    mesh: mesh.name.clone(),
                    triangles: tris,
                    backend,
                    width: options.width,
                    height: options.height,
                    repeats,
                    result,
                });
            }
            progress.advance((3 * repeats as u64).saturating_sub(runs.get()) * step);
        }
    }
    progress.end();
    rows
}

/// Renders `scene` `repeats` times with `backend` and keeps the medians;
/// the backend's error message when it cannot render.
pub fn measure_renders(
    scene: &Scene,
    backend: Backend,
    repeats: u32,
    done: &dyn Fn(),
) -> Result<Measured, String> {
    let settings = RenderSettings {
        backend,
        ..scene.render.settings()
    };
    let mut build = Vec::new();
    let mut render = Vec::new();
    let mut last = RenderStats::default();
    for _ in 0..repeats.max(1) {
        let out = render_region(scene, &settings, None, &NoProgress).map_err(|e| e.to_string())?;
        build.push(ms(out.stats.build));
        render.push(ms(out.stats.render));
        last = out.stats;
        done();
    }
    let render_ms = median(&mut render);
    let samples = settings.width as f64 * settings.height as f64 * settings.spp as f64;
    Ok(Measured {
        build_ms: median(&mut build),
        render_ms,
        msamples_per_s: samples / (render_ms * 1e-3).max(1e-12) / 1e6,
        trace_mrays_per_s: None,
        accel_bytes: last.accel_bytes,
        geometry_bytes: last.geometry_bytes,
    })
}

/// The camera's primary-ray directions through every pixel centre of the
/// scene's image, row by row.
pub fn primary_directions(scene: &Scene) -> Vec<Vec3> {
    let s = scene.render.settings();
    let (w, h) = (s.width, s.height);
    let rays = scene.camera.rays(w, h);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| rays.direction(x as f32 + 0.5, y as f32 + 0.5))
        .collect()
}

/// Median rate, in millions of rays per second, of [`Bvh::closest`] on
/// every primary ray of `scene`, over all threads.
pub fn trace_only(scene: &Scene, repeats: u32, done: &dyn Fn()) -> f64 {
    let geometry = Geometry::from_scene(scene);
    let bvh = Bvh::build(&geometry, BuildQuality::default());
    let s = scene.render.settings();
    let rays = scene.camera.rays(s.width, s.height);
    let dirs = primary_directions(scene);
    let width = s.width as usize;
    let mut rates = Vec::new();
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        let hits: usize = dirs
            .par_chunks(width)
            .map(|row| {
                row.iter()
                    .filter(|&&d| bvh.closest(rays.origin, d, rays.near, rays.far).is_some())
                    .count()
            })
            .sum();
        let secs = start.elapsed().as_secs_f64().max(1e-12);
        std::hint::black_box(hits);
        rates.push(dirs.len() as f64 / secs / 1e6);
        done();
    }
    median(&mut rates)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_follow_the_documented_rule() {
        assert_eq!(sweep_sizes(6_000), vec![1280, 2560, 5120]);
        let full = sweep_sizes(4_000_000);
        assert_eq!(full.first(), Some(&1280));
        assert_eq!(full.last(), Some(&4_000_000));
        assert_eq!(full[full.len() - 2], 2_621_440);
        assert!(full.contains(&10_240));
        // No extra point when the last regular size is close to the cap.
        assert_eq!(sweep_sizes(1300), vec![1280]);
        assert_eq!(sweep_sizes(500), vec![500]);
    }

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
    }
}
