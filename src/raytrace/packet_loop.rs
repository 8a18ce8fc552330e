//! The packet loop: a band's pixels as 8×8 packets of camera rays, one
//! per sample index, each traced through the wide BVH ([`packet::trace`])
//! and handed to the shading pass as one batch
//! ([`Batch::push_square`]); the pixel sums kept as lanes
//! ([`SquareSums`]) where no layers, cut-outs, AOVs or program need
//! [`PixelSum`]s.

use std::time::Duration;

use super::blend::{Layers, layers};
use super::cut_outs::see_through;
use super::packet::{self, LANES, NO_HIT, Packet, SIDE, Scratch, prefetch};
use super::{Band, CullProjection, Simd};
use crate::camera::FilmSample;
use crate::film::{FilmBand, PixelSum};
use crate::pass::{Batch, SquareSamples, SquareSums};
use crate::shading::Occluder;
use crate::ticks;
use crate::vis::SampleHit;

/// Triangles from which the packets prefetch the geometry their hits'
/// shading reads ([`Band::prefetch_shading`]): below, it is in cache.
const PREFETCH_MIN: usize = 1 << 15;

impl Band<'_> {
    /// Asks for the geometry that shading the hits of `packet` reads, in
    /// two rounds (the triangles, then their vertices), so that the
    /// shading that follows finds it in cache.
    #[inline]
    fn prefetch_shading(&self, packet: &Packet) {
        let g = self.job.geometry();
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

    /// 8×8 packets, one per sample index, each one batch of the pass:
    /// [`Band::packets_any`], built for AVX2 where the CPU has it (the
    /// ray set-up, the records and the film then compile to 8-wide
    /// instructions; the same operations without fused multiply-adds,
    /// so the same bits).
    pub(super) fn run_packets<O: Occluder>(
        &self,
        proj: &CullProjection,
        y0: u32,
        y1: u32,
        out: &mut FilmBand,
        occ: &O,
        simd: Simd,
    ) -> (Duration, u64) {
        #[cfg(target_arch = "x86_64")]
        if simd != Simd::Portable && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.packets_avx2(proj, y0, y1, out, occ, simd) };
        }
        self.packets_any(proj, y0, y1, out, occ, simd)
    }

    /// [`Band::packets_any`] built for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn packets_avx2<O: Occluder>(
        &self,
        proj: &CullProjection,
        y0: u32,
        y1: u32,
        out: &mut FilmBand,
        occ: &O,
        simd: Simd,
    ) -> (Duration, u64) {
        self.packets_any(proj, y0, y1, out, occ, simd)
    }

    #[inline(always)]
    fn packets_any<O: Occluder>(
        &self,
        proj: &CullProjection,
        y0: u32,
        y1: u32,
        out: &mut FilmBand,
        occ: &O,
        simd: Simd,
    ) -> (Duration, u64) {
        // Camera-ray time in ticks (the system clock per packet costs a
        // percent of a small render), made a share of the band's time.
        let span = ticks::Span::start();
        let mut traced = 0u64;
        let mut continued = 0;
        let job = self.job;
        let (r, film, pattern, pass) = (job.region(), job.film(), job.pattern(), job.pass());
        let rw = r.width() as usize;
        let mut packet = Packet::default();
        let mut scratch = Scratch::default();
        let mut batch = Batch::new();
        let blend = self.blend();
        let mut ls = Layers::default();
        let mut acc = [PixelSum::EMPTY; LANES];
        let side = SIDE as u32;
        let cut_outs = (pass.shader().texturing.as_ref()).is_some_and(|t| t.has_cut_outs());
        // Without layers, cut-outs, AOVs or a program the pixel sums stay
        // lanes ([`SquareSums`]).
        let squares = blend.is_none() && !cut_outs && pass.shades_squares();
        let mut sq = SquareSums::default();
        // Small geometry stays in cache: prefetching it only costs.
        let prefetch_shading = job.geometry().triangles.len() >= PREFETCH_MIN;
        for tx in (r.x0..r.x1).step_by(SIDE) {
            for ty in (y0..y1).step_by(SIDE) {
                let (w, h) = ((r.x1 - tx).min(side), (y1 - ty).min(side));
                match squares {
                    true => sq.clear(),
                    false => acc.fill(PixelSum::EMPTY),
                }
                for k in 0..pattern.spp {
                    // The rays first; each sample's record once its hit
                    // is known.
                    packet.reset(tx, ty);
                    let (mut sx, mut sy) = ([[0.5; SIDE]; SIDE], [[0.5; SIDE]; SIDE]);
                    for j in 0..h as usize {
                        for i in 0..w as usize {
                            let at = film.sample(tx + i as u32, ty + j as u32, k, pattern);
                            (sx[j][i], sy[j][i]) = (at.sx, at.sy);
                        }
                        packet.set_row(film, j, w as usize, (&sx[j], &sy[j]), film.far());
                    }
                    let t0 = ticks::now();
                    packet::trace(self.bvh, proj, film.near(), &mut packet, &mut scratch, simd);
                    traced += ticks::now().wrapping_sub(t0);
                    if prefetch_shading {
                        self.prefetch_shading(&packet);
                    }
                    if blend.is_none() && !cut_outs {
                        batch.push_square(&SquareSamples {
                            x0: tx,
                            y0: ty,
                            index: k,
                            w,
                            h,
                            sx: &sx,
                            sy: &sy,
                            tri: &packet.tri,
                            b1: &packet.b1,
                            b2: &packet.b2,
                            depth: &packet.t,
                        });
                        match squares {
                            true => pass.shade_square(&mut batch, occ, &mut sq),
                            false => pass.shade(&mut batch, occ, &mut acc),
                        }
                        continue;
                    }
                    for j in 0..h {
                        for i in 0..w {
                            let lane = j * side + i;
                            let at = FilmSample {
                                x: tx + i,
                                y: ty + j,
                                index: k,
                                sx: sx[j as usize][i as usize],
                                sy: sy[j as usize][i as usize],
                            };
                            let hit = match packet.hit(lane as usize) {
                                Some(h) => SampleHit::on(at, h.tri, h.b1, h.b2, h.t),
                                None => SampleHit::miss(at),
                            };
                            if let Some(blend) = blend {
                                layers(self.bvh, blend, hit, &mut ls, &mut continued);
                                if batch.room() < ls.len() {
                                    pass.shade(&mut batch, occ, &mut acc);
                                }
                                ls.push_into(&mut batch, lane);
                            } else {
                                batch.push(lane, see_through(self.bvh, job, hit, &mut continued));
                            }
                        }
                    }
                    pass.shade(&mut batch, occ, &mut acc);
                }
                for j in 0..h {
                    let idx = (ty + j - y0) as usize * rw + (tx - r.x0) as usize;
                    let (row, w) = ((j * side) as usize, w as usize);
                    match squares {
                        true => sq.write_run(out, idx, row, w, pattern.spp),
                        false => out.write_run(idx, &acc[row..row + w], pattern.spp),
                    }
                }
            }
        }
        (span.elapsed_and_share(traced).1, continued)
    }
}
