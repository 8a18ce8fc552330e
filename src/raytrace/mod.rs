//! The ray-tracing backend: one camera ray per sample through the 8-wide
//! BVH ([`bvh`], [`wide`]), each closest hit handed to the
//! [shading pass](crate::pass) as a [`SampleHit`], shadow rays (any-hit)
//! toward every light when asked.
//!
//! Samples are the camera's ([`crate::camera::FilmMap::sample`]): at 1 spp
//! the pixel centre, exactly where a GL rasterizer samples; at `spp > 1`
//! stratified points jittered inside the pixel, averaged with equal
//! weights (a box filter) by the pass. Every random number is a hash of
//! (seed, pixel, sample), so the image is the same whatever the thread
//! count and a region is computed exactly as in the whole image.
//!
//! Work is split into bands of [`TILE`] rows, which rayon shares out and
//! which write their rows of the image in place.
//!
//! Two traversals find the same hits (bit for bit; `tests/bvh.rs`):
//! - [`Traversal::Plain`]: one ray at a time through the wide tree
//!   ([`Bvh::closest`]), in [`TILE`]×[`TILE`] tiles;
//! - [`Traversal::Packets`] (the default): each sample index of an 8×8
//!   block of pixels is one packet of camera rays traced together through
//!   the same tree ([`packet`]), with AVX-512, AVX2 or portable kernels
//!   picked at run time. It needs rays that share an origin
//!   ([`CullProjection::new`]); a lens without one takes the plain
//!   traversal.
//!
//! Both hand each pixel's samples to the pass in sample order, so their
//! images are byte-identical. Shadow rays ([`shadows`]) go through the
//! same tree, a batch's rays toward one light point as one packet.
//!
//! Alpha: camera and shadow rays pass the points MASK materials cut out
//! ([`cut_outs`]); with BLEND materials in the scene, each camera ray's
//! BLEND surfaces become layers of its sample that the pass composites,
//! and each shadow query finds the light's transmittance ([`blend`]).
//! Scenes without them take neither detour.

mod blend;
pub mod bvh;
mod cut_outs;
pub mod packet;
mod packet_loop;
mod primary;
mod shadows;
pub mod tri;
pub mod wide;

use std::time::{Duration, Instant};

use rayon::prelude::*;

pub use blend::MAX_BLEND_LAYERS;
pub use bvh::{BuildQuality, Bvh, PreTri, RayHitInfo};
pub use packet::{CullProjection, Simd};
pub use primary::primary_hits;

use crate::camera::{FilmMap, SamplePattern};
use crate::film::{FilmBand, Image, PixelSum};
use crate::pass::{BATCH, Batch, Job, Plan, SQUARE};
use crate::settings::RenderSettings;
use crate::shading::Texturing;
use crate::shading::{LodRule, NoShadows, Occluder};
use crate::stats::{BackendFigures, TimeSplit};
use crate::vis::SampleHit;
use blend::{Layers, layers};
use cut_outs::see_through;
use packet::{LANES, SIDE};
use shadows::BvhShadows;

/// Side of the square tiles pixels are traced in.
pub const TILE: u32 = 16;

// A packet's lanes fill one batch of the shading pass.
const _: () = assert!(LANES == BATCH && SIDE == SQUARE);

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

    /// This traversal if `film`'s rays allow it, else the plain one (with
    /// the culling projection packets need).
    fn for_film(self, film: &FilmMap) -> (Traversal, Option<CullProjection>) {
        match (self, CullProjection::new(film)) {
            (Traversal::Packets(_), None) => (Traversal::Plain, None),
            (t, proj) => (t, proj),
        }
    }
}

/// How the ray tracer honours `settings`: every sample of `spp`, shadows
/// when asked, area lights sampled as `area_sampling` resolves with them.
pub fn plan(settings: &RenderSettings) -> Plan {
    Plan {
        shadows: settings.shadows,
        area_sampling: settings.area_sampling.resolve(settings.shadows),
        pattern: SamplePattern::new(settings.spp, settings.seed),
        texture_lod: LodRule::Footprint,
        warnings: Vec::new(),
        // Every pixel's sum is written, misses' too (`FilmBand::write`).
        writes_every_pixel: true,
    }
}

/// Fills `image` (the job's region) by tracing `job`'s camera rays through
/// `bvh` (built over the job's geometry) with `traversal`, every record
/// through the job's shading pass.
pub fn render(bvh: &Bvh, job: &Job, image: &mut Image, traversal: Traversal) -> BackendFigures {
    let region = job.region();
    let (traversal, proj) = traversal.for_film(job.film());
    let progress = job.progress();
    progress.begin("ray tracing", region.height() as u64);
    let band = Band {
        bvh,
        job,
        proj: proj.as_ref(),
        traversal,
    };
    // Each band writes its rows of the image in place.
    let (shadow_rays, continued, split) = image
        .bands(TILE)
        .into_par_iter()
        .enumerate()
        .map(|(b, mut view)| {
            let (rows, rays, split) = band.run(b as u32, &mut view);
            progress.advance(rows as u64);
            (rays.shadow, rays.continued, split)
        })
        .reduce(
            || (0, 0, TimeSplit::default()),
            |a, b| (a.0 + b.0, a.1 + b.1, a.2.plus(b.2)),
        );
    progress.end();
    BackendFigures {
        // Each sample's camera ray, and each time one went on past a
        // cut-out, a BLEND layer or a `discard` (one more traversal).
        camera_rays: region.pixel_count() as u64 * job.pattern().spp as u64 + continued,
        shadow_rays,
        accel_bytes: bvh.heap_bytes(),
        fragments: 0,
        split,
    }
}

/// Rays a band traced besides its samples' first camera rays.
#[derive(Debug, Clone, Copy, Default)]
struct BandRays {
    /// Shadow rays.
    shadow: u64,
    /// Camera rays continued past a cut-out, a BLEND layer or a `discard`.
    continued: u64,
}

/// What every band needs.
struct Band<'a> {
    bvh: &'a Bvh,
    job: &'a Job<'a>,
    proj: Option<&'a CullProjection>,
    traversal: Traversal,
}

impl Band<'_> {
    /// Traces band `b` (rows `y0 + b·TILE ..`) into `out`; returns the
    /// rows done, the rays traced besides the first camera rays and where
    /// the time went.
    fn run(&self, b: u32, out: &mut FilmBand) -> (u32, BandRays, TimeSplit) {
        let start = Instant::now();
        let r = self.job.region();
        let y0 = r.y0 + b * TILE;
        let y1 = (y0 + TILE).min(r.y1);
        let pass = self.job.pass();
        if !pass.shadows() && pass.program().is_none() {
            let (camera_rays, continued) = self.run_with(y0, y1, out, &NoShadows);
            let split = TimeSplit {
                camera_rays,
                shadow_rays: Duration::ZERO,
                work: start.elapsed(),
            };
            let rays = BandRays {
                shadow: 0,
                continued,
            };
            return (y1 - y0, rays, split);
        }
        // A scene program's glint_visibility is always answered.
        let builtins = pass.program().is_some_and(|p| p.uses_builtins());
        let cut_outs = pass.shader().texturing.as_ref();
        let shadows = BvhShadows::new(
            self.bvh,
            cut_outs
                .filter(|t| t.has_cut_outs())
                .map(|t| (t, self.job.geometry())),
            pass.shadows() || builtins,
            self.job.film(),
        );
        let (camera_rays, continued) = self.run_with(y0, y1, out, &shadows);
        let (shadow, shadow_rays, discarded) = shadows.figures();
        let split = TimeSplit {
            camera_rays,
            shadow_rays,
            work: start.elapsed(),
        };
        let rays = BandRays {
            shadow,
            continued: continued + discarded,
        };
        (y1 - y0, rays, split)
    }

    /// Returns the time spent tracing camera rays and the camera rays
    /// continued past cut-outs and BLEND layers.
    fn run_with<O: Occluder>(
        &self,
        y0: u32,
        y1: u32,
        out: &mut FilmBand,
        occ: &O,
    ) -> (Duration, u64) {
        match (self.traversal, self.proj) {
            (Traversal::Packets(simd), Some(proj)) => {
                self.run_packets(proj, y0, y1, out, occ, simd)
            }
            _ => self.run_plain(y0, y1, out, occ),
        }
    }

    /// With BLEND materials, what [`layers`] needs: the camera rays
    /// composite the surfaces they cross ([`blend`]).
    fn blend(&self) -> Option<(&Texturing<'_>, &crate::geometry::Geometry, &FilmMap)> {
        let job = self.job;
        let tx = job.pass().shader().texturing.as_ref();
        tx.filter(|t| t.has_blend())
            .map(|t| (t, job.geometry(), job.film()))
    }

    /// One ray at a time, in TILE × TILE tiles, a tile's row of pixels at a
    /// time through the pass.
    fn run_plain<O: Occluder>(
        &self,
        y0: u32,
        y1: u32,
        out: &mut FilmBand,
        occ: &O,
    ) -> (Duration, u64) {
        // Camera-ray time is the whole minus the shading (timed per batch
        // and per row, not per ray: the clock stays off the per-ray path).
        let start = Instant::now();
        let mut shading = Duration::ZERO;
        let job = self.job;
        let (r, film, pattern, pass) = (job.region(), job.film(), job.pattern(), job.pass());
        let rw = r.width() as usize;
        let mut batch = Batch::new();
        let blend = self.blend();
        let mut ls = Layers::default();
        let mut continued = 0;
        let mut sums = [PixelSum::EMPTY; TILE as usize];
        for tx in (r.x0..r.x1).step_by(TILE as usize) {
            let x1 = (tx + TILE).min(r.x1);
            let row = &mut sums[..(x1 - tx) as usize];
            for y in y0..y1 {
                row.fill(PixelSum::EMPTY);
                for x in tx..x1 {
                    for k in 0..pattern.spp {
                        let at = film.sample(x, y, k, pattern);
                        let ray = film.ray(at.sx, at.sy);
                        let found = self
                            .bvh
                            .closest(ray.origin, ray.dir, film.near(), film.far());
                        let hit = match found {
                            Some(h) => SampleHit::on(at, h.tri, h.b1, h.b2, h.t),
                            None => SampleHit::miss(at),
                        };
                        if let Some(blend) = blend {
                            layers(self.bvh, blend, hit, &mut ls, &mut continued);
                            if batch.room() < ls.len() {
                                let t0 = Instant::now();
                                pass.shade(&mut batch, occ, row);
                                shading += t0.elapsed();
                            }
                            ls.push_into(&mut batch, x - tx);
                        } else {
                            let hit = see_through(self.bvh, job, hit, &mut continued);
                            batch.push(x - tx, hit);
                        }
                        if batch.is_full() {
                            let t0 = Instant::now();
                            pass.shade(&mut batch, occ, row);
                            shading += t0.elapsed();
                        }
                    }
                }
                let t0 = Instant::now();
                if !batch.is_empty() {
                    pass.shade(&mut batch, occ, row);
                }
                for (x, sum) in (tx..x1).zip(row.iter()) {
                    let i = (y - y0) as usize * rw + (x - r.x0) as usize;
                    out.write(i, sum, pattern.spp);
                }
                shading += t0.elapsed();
            }
        }
        (start.elapsed().saturating_sub(shading), continued)
    }
}
