//! The closest hits of 1-spp camera rays without shading
//! ([`primary_hits`]), for tests and for timing the tracing alone.

use rayon::prelude::*;

use std::mem::MaybeUninit;

use super::packet::{self, CullProjection, Packet, SIDE, Scratch, Simd};
use super::{Bvh, RayHitInfo, Traversal};
use crate::camera::{Camera, FilmMap};
use crate::film::Region;

/// The closest hit of the 1-spp camera ray through every pixel of
/// `region` (row-major), without shading: for tests (every traversal must
/// give the same answer) and for timing the tracing alone.
pub fn primary_hits(
    bvh: &Bvh,
    camera: &Camera,
    width: u32,
    height: u32,
    region: Region,
    traversal: Traversal,
) -> Vec<Option<RayHitInfo>> {
    let film = camera.film(width, height);
    let (traversal, proj) = traversal.for_film(&film);
    let rw = region.width() as usize;
    let side = SIDE as u32;
    let n = rw * region.height() as usize;
    // Each band of `SIDE` rows writes its own part of the answer, every
    // pixel once (no fill before, no copy after).
    let mut hits: Vec<Option<RayHitInfo>> = Vec::with_capacity(n);
    let bands = hits.spare_capacity_mut()[..n].par_chunks_mut(SIDE * rw.max(1));
    bands.enumerate().for_each(|(b, out)| {
        let y0 = region.y0 + b as u32 * side;
        let y1 = (y0 + side).min(region.y1);
        match traversal {
            Traversal::Plain => {
                for y in y0..y1 {
                    for x in region.x0..region.x1 {
                        let (sx, sy) = FilmMap::pixel_centre(x, y);
                        let ray = film.ray(sx, sy);
                        out[(y - y0) as usize * rw + (x - region.x0) as usize].write(bvh.closest(
                            ray.origin,
                            ray.dir,
                            film.near(),
                            film.far(),
                        ));
                    }
                }
            }
            Traversal::Packets(simd) => {
                let proj = proj
                    .as_ref()
                    .expect("packets only with a culling projection");
                let band = Band {
                    bvh,
                    film: &film,
                    proj,
                    simd,
                    region,
                    y0,
                    y1,
                };
                band.run(out);
            }
        }
    });
    // SAFETY: the bands cover the first `n` slots, and each band wrote
    // every pixel of its rows (all columns of the region).
    unsafe { hits.set_len(n) };
    hits
}

/// One band of `SIDE` rows traced as packets.
struct Band<'a> {
    bvh: &'a Bvh,
    film: &'a FilmMap,
    proj: &'a CullProjection,
    simd: Simd,
    region: Region,
    y0: u32,
    y1: u32,
}

impl Band<'_> {
    /// [`Band::packets`], built for AVX2 where the CPU has it (the
    /// ray set-up and the copying out then run eight lanes at a time;
    /// the same operations, so the same rays).
    fn run(&self, out: &mut [MaybeUninit<Option<RayHitInfo>>]) {
        #[cfg(target_arch = "x86_64")]
        if self.simd != Simd::Portable && Simd::Avx2.available() {
            // SAFETY: the CPU has the features.
            return unsafe { self.packets_avx2(out) };
        }
        self.packets(out)
    }

    /// [`Band::packets`] built for AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn packets_avx2(&self, out: &mut [MaybeUninit<Option<RayHitInfo>>]) {
        self.packets(out)
    }

    #[inline(always)]
    fn packets(&self, out: &mut [MaybeUninit<Option<RayHitInfo>>]) {
        let (film, region, y0, y1) = (self.film, self.region, self.y0, self.y1);
        let rw = region.width() as usize;
        let side = SIDE as u32;
        let mut packet = Packet::default();
        let mut scratch = Scratch::default();
        for tx in (region.x0..region.x1).step_by(SIDE) {
            let w = (region.x1 - tx).min(side);
            packet.reset(tx, y0);
            // The pixel centres ([`FilmMap::pixel_centre`]): the same
            // columns on every row.
            let mut sx = [0.5; SIDE];
            for (i, sx) in sx.iter_mut().enumerate().take(w as usize) {
                *sx = FilmMap::pixel_centre(tx + i as u32, y0).0;
            }
            for j in 0..y1 - y0 {
                let sy = [FilmMap::pixel_centre(tx, y0 + j).1; SIDE];
                packet.set_row(film, j as usize, w as usize, (&sx, &sy), film.far());
            }
            packet::trace(
                self.bvh,
                self.proj,
                film.near(),
                &mut packet,
                &mut scratch,
                self.simd,
            );
            for j in 0..y1 - y0 {
                for i in 0..w {
                    let lane = (j * side + i) as usize;
                    out[j as usize * rw + (tx + i - region.x0) as usize].write(packet.hit(lane));
                }
            }
        }
    }
}
