//! The mesh-size sweep behind `glint bench`: BVH build and render cost of
//! both backends against the triangle count, measured on deterministic
//! procedural meshes ([`glint::workload`]), written as CSV, Markdown and
//! SVG plots (`report`, `plot`).
//!
//! Every mesh is a sphere of radius [`glint::workload::RADIUS`] filling most of the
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

use std::cell::Cell;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use glint::geometry::Geometry;
use glint::progress::{NoProgress, Progress};
use glint::raytrace::{BuildQuality, Bvh};
use glint::render::render_region;
use glint::scene::Scene;
use glint::settings::{Backend, RenderSettings};
use glint::stats::RenderStats;
use glint::workload::{BenchMesh, MeshKind, bench_scene, primary_directions};

use super::report;
pub use super::row::{Measured, Row};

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

/// Median rate, in millions of rays per second, of [`Bvh::closest`] on
/// every primary ray of `scene`, over all threads.
pub fn trace_only(scene: &Scene, repeats: u32, done: &dyn Fn()) -> f64 {
    let geometry = Geometry::from_scene(scene);
    let bvh = Bvh::build(&geometry, BuildQuality::default());
    let s = scene.render.settings();
    let film = scene.camera.film(s.width, s.height);
    let (o, near, far) = (scene.camera.position, film.near(), film.far());
    let dirs = primary_directions(scene);
    let width = s.width as usize;
    let mut rates = Vec::new();
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        let hits: usize = dirs
            .par_chunks(width)
            .map(|row| {
                row.iter()
                    .filter(|&&d| bvh.closest(o, d, near, far).is_some())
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
