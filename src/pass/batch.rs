//! A batch of records on their way through the shading pass: the records a
//! backend pushed, the pixel sum each goes to, and each stage's output.

use glam::Vec3;

use crate::shading::{PhongLanes, ShadowQuery, Surface};
use crate::vis::SampleHit;

/// Records per batch: one 8×8 ray packet, or 64 pixels of a raster tile
/// (GLSL's lane count too).
pub const BATCH: usize = 64;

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
    pub(super) hits: [SampleHit; BATCH],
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
    /// Stage (b)'s Phong lanes (inputs and scratch).
    pub(super) lanes: Box<PhongLanes>,
}

impl Default for Batch {
    fn default() -> Self {
        Batch {
            len: 0,
            hits: [SampleHit::NONE; BATCH],
            slots: [0; BATCH],
            surfaces: [Surface::ZERO; BATCH],
            colours: [Vec3::ZERO; BATCH],
            queries: Vec::new(),
            answers: Vec::new(),
            alphas: [1.0; BATCH],
            layered: false,
            lanes: Box::default(),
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
        self.hits[self.len] = hit;
        self.slots[self.len] = slot;
        self.len += 1;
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
        self.hits[self.len] = hit;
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
    }
}
