//! The ray-tracing backend: one primary ray per sample through the 8-wide
//! BVH ([`bvh`], [`wide`]), the closest hit shaded by the shared [`Shader`], shadow rays
//! (any-hit) toward every light when asked.
//!
//! Samples: at 1 spp the pixel centre, exactly where a GL rasterizer
//! samples; at `spp > 1` stratified points jittered inside the pixel and
//! averaged with equal weights (a box filter). Every random number is a
//! hash of (seed, pixel, sample), so the image is the same whatever the
//! thread count and a region is computed exactly as in the whole image.
//!
//! Work is split into bands of [`TILE`] rows, which rayon shares out and
//! which write their rows of the image in place.
//!
//! Two traversals find the same hits (bit for bit; `tests/bvh.rs`):
//! - [`Traversal::Plain`]: one ray at a time through the wide tree
//!   ([`Bvh::closest`]), in [`TILE`]×[`TILE`] tiles;
//! - [`Traversal::Packets`] (the default): each sample index of an 8×8
//!   block of pixels is one packet of camera rays traced together through
//!   the same tree ([`packet`]), with
//!   AVX-512, AVX2 or portable kernels picked at run time.
//!
//! Both sum a pixel's samples through the same code in the same order, so
//! their images are byte-identical. Shadow rays take [`Bvh::any_hit`].

pub mod bvh;
pub mod packet;
pub mod tri;
pub mod wide;

use std::cell::Cell;
use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;

pub use bvh::{BuildQuality, Bvh, PreTri, RayHitInfo};
pub use packet::Simd;

use crate::camera::RayGen;
use crate::error::Result;
use crate::film::{FilmBand, Image, PixelSum, Region};
use crate::geometry::Geometry;
use crate::progress::Progress;
use crate::sampling;
use crate::scene::Scene;
use crate::settings::RenderSettings;
use crate::shading::{Hit, Lighting, NoShadows, Occluder, SampleKey, Shader};
use crate::stats::{RenderStats, Rendered};
use packet::{LANES, NO_HIT, Packet, Projection, SIDE, Scratch, prefetch};

/// Side of the square tiles pixels are traced in.
pub const TILE: u32 = 16;

/// Dimension of the hash stream for the in-pixel jitter.
const DIM_PIXEL: u64 = 0;

/// Shadow queries answered by the BVH, counting the rays cast.
struct BvhShadows<'a> {
    bvh: &'a Bvh,
    rays: Cell<u64>,
}

impl Occluder for BvhShadows<'_> {
    #[inline]
    fn occluded(&self, p: Vec3, ng: Vec3, dir: Vec3, max_t: f32) -> bool {
        self.rays.set(self.rays.get() + 1);
        // Leave the surface on the light's side, by an offset that grows
        // with the magnitude of the coordinates.
        let scale = 1.0 + p.abs().max_element();
        let eps = 1e-4 * scale;
        let side = if ng.dot(dir) >= 0.0 { 1.0 } else { -1.0 };
        let o = p + ng * (eps * side);
        let tmax = if max_t.is_finite() {
            max_t - 2.0 * eps
        } else {
            f32::MAX
        };
        tmax > 0.0 && self.bvh.any_hit(o, dir, 0.0, tmax)
    }
}

/// The film position of sample `s` of pixel (x, y) at `spp` samples.
#[inline]
pub fn sample_position(x: u32, y: u32, s: u32, spp: u32, seed: u64, width: u32) -> (f32, f32) {
    if spp == 1 {
        return (x as f32 + 0.5, y as f32 + 0.5);
    }
    let pixel = y as u64 * width as u64 + x as u64;
    let (u, v) = sampling::stratified(sampling::strata(spp), s, seed, pixel, DIM_PIXEL);
    (x as f32 + u, y as f32 + v)
}

/// How primary rays go through the BVH.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Traversal {
    /// One ray at a time through the wide tree ([`Bvh::closest`]).
    Plain,
    /// 8×8 packets through the wide BVH ([`packet`]), by the given kernel.
    Packets(Simd),
}

impl Default for Traversal {
    /// Packets, with the best kernel this CPU runs.
    fn default() -> Self {
        Traversal::Packets(Simd::detect())
    }
}

impl Traversal {
    /// A short name for reports: `plain`, `packets-avx512`, ….
    pub fn name(self) -> String {
        match self {
            Traversal::Plain => "plain".into(),
            Traversal::Packets(s) => format!("packets-{}", s.name()),
        }
    }
}

/// Renders `region` of `scene` by ray tracing: builds the BVH, then
/// [`render_bvh`] with the default traversal.
pub fn render(
    scene: &Scene,
    geometry: &Geometry,
    settings: &RenderSettings,
    region: Region,
    progress: &dyn Progress,
) -> Result<Rendered> {
    let bvh = Bvh::build(geometry, BuildQuality::default());
    render_bvh(
        &bvh,
        scene,
        geometry,
        settings,
        region,
        progress,
        Traversal::default(),
    )
}

/// Renders `region` with a BVH already built over `geometry` (so that
/// benchmarks can time renders apart from builds). The stats' `build` is
/// the BVH's build time, `render` everything from here until the image is
/// in memory.
pub fn render_bvh(
    bvh: &Bvh,
    scene: &Scene,
    geometry: &Geometry,
    settings: &RenderSettings,
    region: Region,
    progress: &dyn Progress,
    traversal: Traversal,
) -> Result<Rendered> {
    let start = Instant::now();
    let lighting = Lighting {
        lights: &scene.lights,
        ambient: scene.ambient,
        eye: scene.camera.position,
        sampling: settings.area_sampling.resolve(settings.shadows),
        seed: settings.seed,
    };
    let shader = Shader::new(
        geometry,
        &scene.materials,
        lighting,
        settings.shading,
        settings.shadows,
    );
    let rays = scene.camera.rays(settings.width, settings.height);
    let proj = Projection::new(&scene.camera, settings.width, settings.height);
    let mut image = Image::new(
        settings.width,
        settings.height,
        region,
        settings.background,
        settings.aovs,
    );
    progress.begin("ray tracing", region.height() as u64);
    let band = Band {
        bvh,
        geometry,
        shader: &shader,
        rays: &rays,
        proj: &proj,
        settings,
        region,
        traversal,
    };
    // Each band writes its rows of the image in place.
    let views = image.bands(TILE);
    let shadow_rays: u64 = views
        .into_par_iter()
        .enumerate()
        .map(|(b, mut view)| {
            let (rows, shadow_rays) = band.run(b as u32, &mut view);
            progress.advance(rows as u64);
            shadow_rays
        })
        .sum();
    progress.end();
    let render = start.elapsed();
    let primary = region.pixel_count() as u64 * settings.spp as u64;
    Ok(Rendered {
        image,
        stats: RenderStats {
            triangles: geometry.triangle_count(),
            build: bvh.build_time,
            render,
            camera_rays: primary,
            shadow_rays,
            accel_bytes: bvh.heap_bytes(),
            ..RenderStats::default()
        },
        warnings: Vec::new(),
    })
}

/// What every band needs.
struct Band<'a> {
    bvh: &'a Bvh,
    geometry: &'a Geometry,
    shader: &'a Shader<'a>,
    rays: &'a RayGen,
    proj: &'a Projection,
    settings: &'a RenderSettings,
    region: Region,
    traversal: Traversal,
}

impl Band<'_> {
    /// Adds sample `k` of global pixel `pixel`, which saw `found`. Both
    /// traversals go through here, so that they sum in the same order.
    #[inline]
    fn add_sample(
        &self,
        acc: &mut PixelSum,
        pixel: u64,
        k: u32,
        found: Option<RayHitInfo>,
        shadows: &BvhShadows,
    ) {
        let s = self.settings;
        let Some(h) = found else {
            acc.add_background(s.background);
            return;
        };
        let key = SampleKey::pixel(pixel, k, s.spp);
        let hit = Hit {
            tri: h.tri,
            b1: h.b1,
            b2: h.b2,
        };
        let (colour, aov) = if s.shadows {
            self.shader.shade_sample(hit, key, shadows, s.aovs)
        } else {
            self.shader.shade_sample(hit, key, &NoShadows, s.aovs)
        };
        acc.add(k, colour, h.tri, h.t, aov);
    }

    /// Traces band `b` (rows `y0 + b·TILE ..`) into `out`; returns the
    /// rows done and the shadow rays cast.
    fn run(&self, b: u32, out: &mut FilmBand) -> (u32, u64) {
        let r = self.region;
        let y0 = r.y0 + b * TILE;
        let y1 = (y0 + TILE).min(r.y1);
        let shadows = BvhShadows {
            bvh: self.bvh,
            rays: Cell::new(0),
        };
        match self.traversal {
            Traversal::Plain => self.run_plain(y0, y1, out, &shadows),
            Traversal::Packets(simd) => self.run_packets(y0, y1, out, &shadows, simd),
        }
        (y1 - y0, shadows.rays.get())
    }

    /// Asks for the geometry that shading the hits of `packet` reads, in
    /// two rounds (the triangles, then their vertices), so that the
    /// shading that follows finds it in cache.
    #[inline]
    fn prefetch_shading(&self, packet: &Packet) {
        let g = self.geometry;
        let hits = || (0..LANES).map(|l| packet.tri[l]).filter(|&t| t != NO_HIT);
        for t in hits() {
            prefetch(&g.triangles[t as usize]);
            prefetch(&g.face_normals[t as usize]);
            prefetch(&g.materials[t as usize]);
        }
        for t in hits() {
            for v in g.triangles[t as usize] {
                prefetch(&g.positions[v as usize]);
                prefetch(&g.normals[v as usize]);
            }
        }
    }

    /// One ray at a time, in TILE × TILE tiles.
    fn run_plain(&self, y0: u32, y1: u32, out: &mut FilmBand, shadows: &BvhShadows) {
        let r = self.region;
        let rw = r.width() as usize;
        let s = self.settings;
        for tx in (r.x0..r.x1).step_by(TILE as usize) {
            for y in y0..y1 {
                for x in tx..(tx + TILE).min(r.x1) {
                    let i = (y - y0) as usize * rw + (x - r.x0) as usize;
                    let pixel = y as u64 * s.width as u64 + x as u64;
                    let mut acc = PixelSum::EMPTY;
                    for k in 0..s.spp {
                        let (sx, sy) = sample_position(x, y, k, s.spp, s.seed, s.width);
                        let d = self.rays.direction(sx, sy);
                        let found =
                            self.bvh
                                .closest(self.rays.origin, d, self.rays.near, self.rays.far);
                        self.add_sample(&mut acc, pixel, k, found, shadows);
                    }
                    out.write(i, &acc, s.spp);
                }
            }
        }
    }

    /// 8×8 packets, one per sample index.
    fn run_packets(&self, y0: u32, y1: u32, out: &mut FilmBand, shadows: &BvhShadows, simd: Simd) {
        let r = self.region;
        let rw = r.width() as usize;
        let s = self.settings;
        let mut packet = Packet::default();
        let mut scratch = Scratch::default();
        let mut acc = [PixelSum::EMPTY; LANES];
        let side = SIDE as u32;
        for tx in (r.x0..r.x1).step_by(SIDE) {
            for ty in (y0..y1).step_by(SIDE) {
                let (w, h) = ((r.x1 - tx).min(side), (y1 - ty).min(side));
                acc.fill(PixelSum::EMPTY);
                for k in 0..s.spp {
                    packet.reset(tx, ty);
                    for j in 0..h {
                        for i in 0..w {
                            let (sx, sy) =
                                sample_position(tx + i, ty + j, k, s.spp, s.seed, s.width);
                            let d = self.rays.direction(sx, sy);
                            packet.set_ray((j * side + i) as usize, d, self.rays.far);
                        }
                    }
                    packet::trace(
                        self.bvh,
                        self.proj,
                        self.rays.near,
                        &mut packet,
                        &mut scratch,
                        simd,
                    );
                    self.prefetch_shading(&packet);
                    for j in 0..h {
                        for i in 0..w {
                            let lane = (j * side + i) as usize;
                            let found = packet.hit(lane);
                            let pixel = (ty + j) as u64 * s.width as u64 + (tx + i) as u64;
                            self.add_sample(&mut acc[lane], pixel, k, found, shadows);
                        }
                    }
                }
                for j in 0..h {
                    for i in 0..w {
                        let idx = (ty + j - y0) as usize * rw + (tx + i - r.x0) as usize;
                        out.write(idx, &acc[(j * side + i) as usize], s.spp);
                    }
                }
            }
        }
    }
}

/// The closest hit of the 1-spp camera ray through every pixel of
/// `region` (row-major), without shading: for tests (every traversal must
/// give the same answer) and for timing the tracing alone.
pub fn primary_hits(
    bvh: &Bvh,
    camera: &crate::camera::Camera,
    width: u32,
    height: u32,
    region: Region,
    traversal: Traversal,
) -> Vec<Option<RayHitInfo>> {
    let rays = camera.rays(width, height);
    let proj = Projection::new(camera, width, height);
    let rw = region.width() as usize;
    let side = SIDE as u32;
    let bands = region.height().div_ceil(side);
    let per_band: Vec<Vec<Option<RayHitInfo>>> = (0..bands)
        .into_par_iter()
        .map(|b| {
            let y0 = region.y0 + b * side;
            let y1 = (y0 + side).min(region.y1);
            let mut out = vec![None; (y1 - y0) as usize * rw];
            match traversal {
                Traversal::Plain => {
                    for y in y0..y1 {
                        for x in region.x0..region.x1 {
                            let d = rays.direction(x as f32 + 0.5, y as f32 + 0.5);
                            out[(y - y0) as usize * rw + (x - region.x0) as usize] =
                                bvh.closest(rays.origin, d, rays.near, rays.far);
                        }
                    }
                }
                Traversal::Packets(simd) => {
                    let mut packet = Packet::default();
                    let mut scratch = Scratch::default();
                    for tx in (region.x0..region.x1).step_by(SIDE) {
                        let w = (region.x1 - tx).min(side);
                        packet.reset(tx, y0);
                        for j in 0..y1 - y0 {
                            for i in 0..w {
                                let d =
                                    rays.direction((tx + i) as f32 + 0.5, (y0 + j) as f32 + 0.5);
                                packet.set_ray((j * side + i) as usize, d, rays.far);
                            }
                        }
                        packet::trace(bvh, &proj, rays.near, &mut packet, &mut scratch, simd);
                        for j in 0..y1 - y0 {
                            for i in 0..w {
                                let lane = (j * side + i) as usize;
                                out[j as usize * rw + (tx + i - region.x0) as usize] =
                                    packet.hit(lane);
                            }
                        }
                    }
                }
            }
            out
        })
        .collect();
    per_band.concat()
}
