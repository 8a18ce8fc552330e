//! A batch of records on their way through the shading pass: the records a
//! backend pushed, the pixel sum each goes to, and each stage's output.

use glam::Vec3;

use crate::camera::FilmSample;
use crate::film::NO_TRIANGLE;
use crate::shading::{HitLanes, PhongLanes, ShadowQuery, Surface};
use crate::vis::SampleHit;

/// Records per batch: one 8×8 ray packet, or 64 pixels of a raster tile
/// (GLSL's lane count too).
pub const BATCH: usize = 64;

/// The side of a square of pixels whose samples fill a batch
/// ([`Batch::push_square`]).
pub const SQUARE: usize = 8;

const _: () = assert!(SQUARE * SQUARE == BATCH);

/// Up to [`BATCH`] records and the stages' outputs for them. A backend
/// keeps one per worker: it [`push`](Batch::push)es records with the index
/// of the pixel sum each belongs to (a packet lane, a tile pixel), and
/// hands the batch to [`ShadingPass::shade`](super::ShadingPass::shade)
/// when it [is full](Batch::is_full) or its records are all there. Records
/// of one pixel must be pushed in sample order (the pass adds them in
/// order, so sums are bit-for-bit the same however the batches fall).
#[derive(Debug, Clone)]
pub struct Batch {
    len: usize,
    pub(super) recs: Records,
    pub(super) slots: [u32; BATCH],
    /// Stage (a)'s output per record (meaningful for hits only).
    pub(super) surfaces: [Surface; BATCH],
    /// Stage (b)'s output per record (meaningful for hits only).
    pub(super) colours: [Vec3; BATCH],
    /// Stage (b)'s shadow queries, query `k` of record `r` at
    /// `k·BATCH + r` (when the occluder batches them).
    pub(super) queries: Vec<ShadowQuery>,
    /// Their answers: bit `r` of entry `k`.
    pub(super) answers: Vec<u64>,
    /// Each record's alpha, for a batch of BLEND layers
    /// ([`Batch::push_layer`]).
    pub(super) alphas: [f32; BATCH],
    /// Records were pushed as layers: stage (c) composites runs of them.
    pub(super) layered: bool,
    /// The records are a whole square, each in its own lane's slot
    /// ([`Batch::push_square`]'s copy).
    pub(super) whole_square: bool,
    /// Stage (b)'s Phong lanes (inputs and scratch).
    pub(super) lanes: Box<PhongLanes>,
    /// The records as [`SampleHit`]s, for a scene program's executor.
    pub(super) program_hits: Vec<SampleHit>,
}

/// A batch's records, one array per field of [`SampleHit`]: what the
/// lanes stages read as lanes, and what a packet's arrays are copied
/// into.
#[derive(Debug, Clone)]
pub(super) struct Records {
    pub x: [u32; BATCH],
    pub y: [u32; BATCH],
    pub index: [u32; BATCH],
    pub sx: [f32; BATCH],
    pub sy: [f32; BATCH],
    pub tri: [u32; BATCH],
    pub b1: [f32; BATCH],
    pub b2: [f32; BATCH],
    pub depth: [f32; BATCH],
}

impl Records {
    const NONE: Records = Records {
        x: [0; BATCH],
        y: [0; BATCH],
        index: [0; BATCH],
        sx: [0.5; BATCH],
        sy: [0.5; BATCH],
        tri: [NO_TRIANGLE; BATCH],
        b1: [0.0; BATCH],
        b2: [0.0; BATCH],
        depth: [f32::INFINITY; BATCH],
    };

    /// Record `r` becomes `hit`.
    #[inline(always)]
    pub fn set(&mut self, r: usize, hit: &SampleHit) {
        let at = &hit.at;
        (self.x[r], self.y[r], self.index[r]) = (at.x, at.y, at.index);
        (self.sx[r], self.sy[r]) = (at.sx, at.sy);
        (self.tri[r], self.b1[r], self.b2[r]) = (hit.tri, hit.b1, hit.b2);
        self.depth[r] = hit.depth;
    }

    /// Record `r`.
    #[inline(always)]
    pub fn get(&self, r: usize) -> SampleHit {
        let at = FilmSample {
            x: self.x[r],
            y: self.y[r],
            index: self.index[r],
            sx: self.sx[r],
            sy: self.sy[r],
        };
        SampleHit::on(at, self.tri[r], self.b1[r], self.b2[r], self.depth[r])
    }

    /// True where record `r` sees a triangle ([`SampleHit::is_hit`]).
    #[inline(always)]
    pub fn is_hit(&self, r: usize) -> bool {
        self.tri[r] != NO_TRIANGLE
    }

    /// Bit `r` set for each of the first `n` records that is a hit.
    #[inline(always)]
    pub fn hit_mask(&self, n: usize) -> u64 {
        (self.tri[..n].iter().enumerate())
            .fold(0u64, |m, (r, &t)| m | ((t != NO_TRIANGLE) as u64) << r)
    }

    /// The hits' triangles and barycentrics as lanes.
    #[inline(always)]
    pub fn hit_lanes(&self) -> HitLanes<'_> {
        HitLanes {
            tri: &self.tri,
            b1: &self.b1,
            b2: &self.b2,
        }
    }
}

/// One sample index's samples of a square of up to [`SQUARE`] ×
/// [`SQUARE`] pixels (a camera-ray packet's), by lane: pixel (x0 + i,
/// y0 + j), at film position (`sx[j][i]`, `sy[j][i]`), is lane
/// j·SQUARE + i, and what its ray found is lane `l` of `tri`, `b1`, `b2`
/// and `depth` ([`NO_TRIANGLE`]: nothing; then the rest of the lane is
/// not read).
#[derive(Debug, Clone, Copy)]
pub struct SquareSamples<'a> {
    pub x0: u32,
    pub y0: u32,
    pub index: u32,
    /// Columns and rows of the square that are pixels of the region.
    pub w: u32,
    pub h: u32,
    pub sx: &'a [[f32; SQUARE]; SQUARE],
    pub sy: &'a [[f32; SQUARE]; SQUARE],
    pub tri: &'a [u32; BATCH],
    pub b1: &'a [f32; BATCH],
    pub b2: &'a [f32; BATCH],
    pub depth: &'a [f32; BATCH],
}

impl SquareSamples<'_> {
    /// Lane `l`'s record: [`SampleHit::on`] or, where nothing was found,
    /// [`SampleHit::miss`].
    #[inline(always)]
    fn hit(&self, l: usize) -> SampleHit {
        let (i, j) = (l % SQUARE, l / SQUARE);
        let at = FilmSample {
            x: self.x0 + i as u32,
            y: self.y0 + j as u32,
            index: self.index,
            sx: self.sx[j][i],
            sy: self.sy[j][i],
        };
        match self.tri[l] {
            NO_TRIANGLE => SampleHit::miss(at),
            t => SampleHit::on(at, t, self.b1[l], self.b2[l], self.depth[l]),
        }
    }
}

impl Default for Batch {
    fn default() -> Self {
        Batch {
            len: 0,
            recs: Records::NONE,
            slots: [0; BATCH],
            surfaces: [Surface::ZERO; BATCH],
            colours: [Vec3::ZERO; BATCH],
            queries: Vec::new(),
            answers: Vec::new(),
            alphas: [1.0; BATCH],
            layered: false,
            whole_square: false,
            lanes: Box::default(),
            program_hits: Vec::new(),
        }
    }
}

impl Batch {
    /// An empty batch.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `hit`, whose sample belongs to pixel sum `slot` of the slice
    /// the batch will be shaded into. The batch must not be full.
    #[inline]
    pub fn push(&mut self, slot: u32, hit: SampleHit) {
        debug_assert!(self.len < BATCH, "push into a full batch");
        self.recs.set(self.len, &hit);
        self.slots[self.len] = slot;
        self.len += 1;
    }

    /// Adds the records of `square`'s pixels, row by row, each with its
    /// lane as its slot: what [`Batch::push`] of each would do. A whole
    /// square into an empty batch is copied lane array by lane array.
    /// The batch must have room for them.
    #[inline(always)]
    pub fn push_square(&mut self, sq: &SquareSamples) {
        debug_assert!(sq.w as usize <= SQUARE && sq.h as usize <= SQUARE);
        debug_assert!(
            self.room() >= (sq.w * sq.h) as usize,
            "no room for the square"
        );
        if !(self.len == 0 && sq.w as usize == SQUARE && sq.h as usize == SQUARE) {
            for j in 0..sq.h as usize {
                for i in 0..sq.w as usize {
                    let l = j * SQUARE + i;
                    self.push(l as u32, sq.hit(l));
                }
            }
            return;
        }
        let r = &mut self.recs;
        let (sx, sy) = (sq.sx.as_flattened(), sq.sy.as_flattened());
        for l in 0..BATCH {
            let seen = sq.tri[l] != NO_TRIANGLE;
            r.x[l] = sq.x0 + (l % SQUARE) as u32;
            r.y[l] = sq.y0 + (l / SQUARE) as u32;
            r.index[l] = sq.index;
            (r.sx[l], r.sy[l]) = (sx[l], sy[l]);
            r.tri[l] = sq.tri[l];
            // A miss's, as SampleHit::miss has them.
            r.b1[l] = if seen { sq.b1[l] } else { 0.0 };
            r.b2[l] = if seen { sq.b2[l] } else { 0.0 };
            r.depth[l] = if seen { sq.depth[l] } else { f32::INFINITY };
            self.slots[l] = l as u32;
        }
        self.len = BATCH;
        self.whole_square = true;
    }

    /// Adds `hit` as one layer of its sample (BLEND, [`crate::vis`]): a
    /// sample's layers go in one after another, nearest first, the last
    /// with `alpha` 1 (the surface that hides the rest, or the
    /// background); the pass composites them front to back. Every record
    /// of a batch goes in this way once one does, and a sample's layers
    /// must all go into the same batch ([`Batch::room`]).
    #[inline]
    pub fn push_layer(&mut self, slot: u32, hit: SampleHit, alpha: f32) {
        debug_assert!(self.len < BATCH, "push into a full batch");
        self.recs.set(self.len, &hit);
        self.slots[self.len] = slot;
        self.alphas[self.len] = alpha;
        self.len += 1;
        self.layered = true;
    }

    /// Records that still fit.
    #[inline]
    pub fn room(&self) -> usize {
        BATCH - self.len
    }

    /// Records held.
    #[inline]
    pub fn len(&self) -> usize {
        self.len
    }

    /// True with no records.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// True with [`BATCH`] records.
    #[inline]
    pub fn is_full(&self) -> bool {
        self.len == BATCH
    }

    /// Drops every record.
    #[inline]
    pub fn clear(&mut self) {
        self.len = 0;
        self.layered = false;
        self.whole_square = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A square's lanes pushed at once hold what pushing each lane's
    /// record (made by hand: SampleHit::on or ::miss) gives, for a whole
    /// square into an empty batch (the copy), a part of one, and a whole
    /// one behind other records.
    #[test]
    fn a_pushed_square_is_its_lanes_pushed_one_by_one() {
        let mut tri = [NO_TRIANGLE; BATCH];
        let (mut b1, mut b2, mut depth) = ([0.0; BATCH], [0.0; BATCH], [0.0; BATCH]);
        let (mut sx, mut sy) = ([[0.0; SQUARE]; SQUARE], [[0.0; SQUARE]; SQUARE]);
        for l in 0..BATCH {
            // Every third lane a miss, with values in its arrays that a
            // miss's record must not take.
            tri[l] = if l % 3 == 0 {
                NO_TRIANGLE
            } else {
                7 * l as u32
            };
            (b1[l], b2[l], depth[l]) = (0.01 * l as f32, 0.5 - 0.003 * l as f32, 2.0 + l as f32);
            let (i, j) = (l % SQUARE, l / SQUARE);
            sx[j][i] = 40.0 + i as f32 + 0.25;
            sy[j][i] = 16.0 + j as f32 + 0.75;
        }
        for (w, h, before) in [(8, 8, 0), (5, 3, 0), (8, 8, 2), (1, 8, 0)] {
            let sq = SquareSamples {
                x0: 40,
                y0: 16,
                index: 3,
                w,
                h,
                sx: &sx,
                sy: &sy,
                tri: &tri,
                b1: &b1,
                b2: &b2,
                depth: &depth,
            };
            let (mut got, mut want) = (Batch::new(), Batch::new());
            let (mut got_recs, mut want_recs) = (Vec::new(), Vec::new());
            if before > 0 {
                // The whole square does not fit behind two records: push
                // a part of it.
                let first = SampleHit::miss(FilmSample {
                    x: 1,
                    y: 2,
                    index: 0,
                    sx: 1.5,
                    sy: 2.5,
                });
                for b in [&mut got, &mut want] {
                    (0..before).for_each(|_| b.push(99, first));
                }
            }
            let sq = SquareSamples {
                h: if before > 0 { 7 } else { h },
                ..sq
            };
            got.push_square(&sq);
            for j in 0..sq.h {
                for i in 0..sq.w {
                    let l = (j * 8 + i) as usize;
                    let at = FilmSample {
                        x: 40 + i,
                        y: 16 + j,
                        index: 3,
                        sx: sx[j as usize][i as usize],
                        sy: sy[j as usize][i as usize],
                    };
                    let hit = match l % 3 {
                        0 => SampleHit::miss(at),
                        _ => SampleHit::on(at, 7 * l as u32, b1[l], b2[l], depth[l]),
                    };
                    want.push(l as u32, hit);
                }
            }
            assert_eq!(got.len(), want.len(), "{w}×{h} behind {before}");
            assert_eq!(got.len(), before + (sq.w * sq.h) as usize);
            for r in 0..got.len() {
                got_recs.push((got.slots[r], got.recs.get(r)));
                want_recs.push((want.slots[r], want.recs.get(r)));
            }
            assert_eq!(got_recs, want_recs, "{w}×{h} behind {before}");
        }
    }

    /// A record set and read back is the record; the hit mask names the
    /// hits.
    #[test]
    fn records_hold_what_is_pushed() {
        let mut b = Batch::new();
        let at = FilmSample {
            x: 3,
            y: 4,
            index: 2,
            sx: 3.1,
            sy: 4.9,
        };
        let hits = [
            SampleHit::on(at, 5, 0.25, 0.5, 7.0),
            SampleHit::miss(at),
            SampleHit::on(at, 0, 0.0, 1.0, 0.5),
        ];
        for (k, h) in hits.iter().enumerate() {
            b.push(k as u32 * 10, *h);
        }
        for (k, h) in hits.iter().enumerate() {
            assert_eq!(b.recs.get(k), *h);
            assert_eq!(b.slots[k], k as u32 * 10);
        }
        assert_eq!(b.recs.hit_mask(3), 0b101);
    }
}
