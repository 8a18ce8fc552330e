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
use crate::camera::{FilmMap, FilmSample, SamplePattern};
use crate::film::{FilmBand, PixelSum};
use crate::pass::{Batch, ShadingPass, SquareSamples, SquareSums};
use crate::shading::Occluder;
use crate::ticks;
use crate::vis::SampleHit;

/// Triangles from which the packets prefetch the geometry their hits'
/// shading reads ([`Band::prefetch_shading`]): below, it is in cache.
const PREFETCH_MIN: usize = 1 << 15;

impl Band<'_> {
    /// Asks for the triangles (corner indices, face normals, materials)
    /// that shading the hits of `packet` reads: the first of two rounds
    /// ([`Band::prefetch_vertices`]), so that the shading finds them in
    /// cache.
    #[inline]
    fn prefetch_triangles(&self, packet: &Packet) {
        let g = self.job.geometry();
        for t in (0..LANES).map(|l| packet.tri[l]).filter(|&t| t != NO_HIT) {
            prefetch(&g.triangles[t as usize]);
            prefetch(&g.face_normals[t as usize]);
            prefetch(&g.materials[t as usize]);
        }
    }

    /// The second round: the corners' positions and normals (reading the
    /// corner indices the first round brought in).
    #[inline]
    fn prefetch_vertices(&self, packet: &Packet) {
        let g = self.job.geometry();
        for t in (0..LANES).map(|l| packet.tri[l]).filter(|&t| t != NO_HIT) {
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

    /// Without BLEND layers or cut-outs, [`Band::squares`]; else
    /// [`Band::records`].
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
        let tx = self.job.pass().shader().texturing.as_ref();
        match self.blend().is_none() && !tx.is_some_and(|t| t.has_cut_outs()) {
            true => (self.squares(proj, y0, y1, out, occ, simd), 0),
            false => self.records(proj, y0, y1, out, occ, simd),
        }
    }

    /// Each packet's hits into the pass as one square
    /// ([`Batch::push_square`]), a packet ahead: packet n + 1 is traced
    /// before packet n is shaded, so that the geometry the shading of n
    /// reads, asked for after its trace ([`Band::prefetch_triangles`],
    /// [`Band::prefetch_vertices`]), arrives while n + 1 is traced. The
    /// same records, shaded and added in the same order. The pixel sums
    /// are lanes ([`SquareSums`]) where no AOVs or program need
    /// [`PixelSum`]s. Returns the camera-ray time.
    #[inline(always)]
    fn squares<O: Occluder>(
        &self,
        proj: &CullProjection,
        y0: u32,
        y1: u32,
        out: &mut FilmBand,
        occ: &O,
        simd: Simd,
    ) -> Duration {
        let span = ticks::Span::start();
        let mut traced = 0u64;
        let job = self.job;
        let (r, film, pattern, pass) = (job.region(), job.film(), job.pattern(), job.pass());
        let rw = r.width() as usize;
        let (mut cur, mut next) = (Box::<Traced>::default(), Box::<Traced>::default());
        let mut scratch = Scratch::default();
        // Small geometry stays in cache: prefetching it only costs.
        let prefetch = job.geometry().triangles.len() >= PREFETCH_MIN;
        let side = SIDE as u32;
        let squares = (r.x0..r.x1).step_by(SIDE).flat_map(|tx| {
            (y0..y1)
                .step_by(SIDE)
                .flat_map(move |ty| (0..pattern.spp).map(move |k| (tx, ty, k)))
        });
        let mut sums = Sums {
            lanes: pass.shades_squares(),
            sq: SquareSums::default(),
            acc: [PixelSum::EMPTY; LANES],
            batch: Batch::new(),
        };
        let at = BandRows {
            x0: r.x0,
            y0,
            width: rw,
        };
        let mut pending = false;
        for (tx, ty, k) in squares {
            let (w, h) = ((r.x1 - tx).min(side), (y1 - ty).min(side));
            next.start(film, pattern, [tx, ty, w, h], k);
            // The pixels its sums go to, while it is traced (the image's
            // pages are new: nothing of them is in cache). Below
            // PREFETCH_MIN triangles it measured no faster.
            if prefetch && k + 1 == pattern.spp {
                for j in 0..h {
                    let idx = at.index(tx, ty + j);
                    packet::prefetch(&out.rgb[idx]);
                    packet::prefetch(&out.rgb[idx + w as usize - 1]);
                }
            }
            if pending && prefetch {
                self.prefetch_vertices(&cur.packet);
            }
            let t0 = ticks::now();
            packet::trace(
                self.bvh,
                proj,
                film.near(),
                &mut next.packet,
                &mut scratch,
                simd,
            );
            traced += ticks::now().wrapping_sub(t0);
            if prefetch {
                self.prefetch_triangles(&next.packet);
            }
            if pending {
                sums.shade(pass, &cur, occ, out, at);
            }
            std::mem::swap(&mut cur, &mut next);
            pending = true;
        }
        if pending {
            if prefetch {
                self.prefetch_vertices(&cur.packet);
            }
            sums.shade(pass, &cur, occ, out, at);
        }
        span.elapsed_and_share(traced).1
    }

    /// Records one at a time: each packet's hits through cut-outs
    /// ([`see_through`]) or as BLEND layers ([`layers`]), into
    /// [`PixelSum`]s. Returns the camera-ray time and the rays continued.
    #[inline(always)]
    fn records<O: Occluder>(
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
        let mut t = Box::<Traced>::default();
        let mut scratch = Scratch::default();
        let mut batch = Batch::new();
        let blend = self.blend();
        let mut ls = Layers::default();
        let mut acc = [PixelSum::EMPTY; LANES];
        let side = SIDE as u32;
        // Small geometry stays in cache: prefetching it only costs.
        let prefetch = job.geometry().triangles.len() >= PREFETCH_MIN;
        for tx in (r.x0..r.x1).step_by(SIDE) {
            for ty in (y0..y1).step_by(SIDE) {
                let (w, h) = ((r.x1 - tx).min(side), (y1 - ty).min(side));
                acc.fill(PixelSum::EMPTY);
                for k in 0..pattern.spp {
                    // The rays first; each sample's record once its hit
                    // is known.
                    t.start(film, pattern, [tx, ty, w, h], k);
                    let t0 = ticks::now();
                    packet::trace(
                        self.bvh,
                        proj,
                        film.near(),
                        &mut t.packet,
                        &mut scratch,
                        simd,
                    );
                    traced += ticks::now().wrapping_sub(t0);
                    let (packet, sx, sy) = (&t.packet, &t.sx, &t.sy);
                    if prefetch {
                        self.prefetch_triangles(packet);
                        self.prefetch_vertices(packet);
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
                let at = BandRows {
                    x0: r.x0,
                    y0,
                    width: rw,
                };
                for j in 0..h {
                    let idx = at.index(tx, ty + j);
                    let (row, w) = ((j * side) as usize, w as usize);
                    out.write_run(idx, &acc[row..row + w], pattern.spp);
                }
            }
        }
        (span.elapsed_and_share(traced).1, continued)
    }
}

/// One packet of camera rays, traced, with what shading its hits needs.
#[derive(Debug, Default)]
struct Traced {
    packet: Packet,
    /// Each lane's film position.
    sx: [[f32; SIDE]; SIDE],
    sy: [[f32; SIDE]; SIDE],
    /// The square: its corner pixel, its size in the region, the sample
    /// index.
    x0: u32,
    y0: u32,
    w: u32,
    h: u32,
    k: u32,
}

impl Traced {
    /// Sample `k`'s rays of the square at (x0, y0) of w × h pixels, not
    /// yet traced.
    #[inline(always)]
    fn start(&mut self, film: &FilmMap, pattern: SamplePattern, [x0, y0, w, h]: [u32; 4], k: u32) {
        (self.x0, self.y0, self.w, self.h, self.k) = (x0, y0, w, h, k);
        self.packet.reset(x0, y0);
        (self.sx, self.sy) = ([[0.5; SIDE]; SIDE], [[0.5; SIDE]; SIDE]);
        for j in 0..h as usize {
            // A whole row as one loop of constant length: no masked
            // stores for a loop of unknown length (slow on AMD's cores).
            let row = |i: usize| film.sample(x0 + i as u32, y0 + j as u32, k, pattern);
            match w as usize {
                SIDE => {
                    for i in 0..SIDE {
                        let at = row(i);
                        (self.sx[j][i], self.sy[j][i]) = (at.sx, at.sy);
                    }
                }
                _ => {
                    for i in 0..w as usize {
                        let at = row(i);
                        (self.sx[j][i], self.sy[j][i]) = (at.sx, at.sy);
                    }
                }
            }
            let (sx, sy) = (&self.sx[j], &self.sy[j]);
            self.packet
                .set_row(film, j, w as usize, (sx, sy), film.far());
        }
    }

    /// Its records, for [`Batch::push_square`].
    #[inline(always)]
    fn samples(&self) -> SquareSamples<'_> {
        let p = &self.packet;
        SquareSamples {
            x0: self.x0,
            y0: self.y0,
            index: self.k,
            w: self.w,
            h: self.h,
            sx: &self.sx,
            sy: &self.sy,
            tri: &p.tri,
            b1: &p.b1,
            b2: &p.b2,
            depth: &p.t,
        }
    }
}

/// Where [`Band::squares`] shades its packets and sums their pixels.
struct Sums {
    /// The pass shades squares into `sq` ([`ShadingPass::shades_squares`]),
    /// else into `acc`.
    lanes: bool,
    sq: SquareSums,
    acc: [PixelSum; LANES],
    batch: Batch,
}

impl Sums {
    /// Shades `t`'s records into the sums (cleared first at sample 0) and,
    /// after the last sample, writes its square's pixels to `out`, laid
    /// out as `at` says (a method, not a closure: it is inlined into the
    /// caller's AVX2 build).
    #[inline(always)]
    fn shade<O: Occluder>(
        &mut self,
        pass: &ShadingPass,
        t: &Traced,
        occ: &O,
        out: &mut FilmBand,
        at: BandRows,
    ) {
        let spp = pass.pattern().spp;
        if t.k == 0 {
            match self.lanes {
                true => self.sq.clear(),
                false => self.acc.fill(PixelSum::EMPTY),
            }
        }
        self.batch.push_square(&t.samples());
        match self.lanes {
            true => pass.shade_square(&mut self.batch, occ, &mut self.sq),
            false => pass.shade(&mut self.batch, occ, &mut self.acc),
        }
        if t.k + 1 < spp {
            return;
        }
        for j in 0..t.h {
            let idx = at.index(t.x0, t.y0 + j);
            let (row, w) = (j as usize * SIDE, t.w as usize);
            match self.lanes {
                true => self.sq.write_run(out, idx, row, w, spp),
                false => out.write_run(idx, &self.acc[row..row + w], spp),
            }
        }
    }
}

/// Where a band's pixels are in its [`FilmBand`]: pixel (`x0`, `y0`) at
/// index 0, `width` to a row.
#[derive(Clone, Copy)]
struct BandRows {
    x0: u32,
    y0: u32,
    width: usize,
}

impl BandRows {
    /// The index of pixel (x, y).
    #[inline(always)]
    fn index(self, x: u32, y: u32) -> usize {
        (y - self.y0) as usize * self.width + (x - self.x0) as usize
    }
}
