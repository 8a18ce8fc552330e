//! Shadow queries and who answers them: the [`Occluder`] a backend
//! passes to the lighting (the ray tracer's BVH, or [`NoShadows`]), one
//! query as a value ([`ShadowQuery`]) for occluders that answer many at
//! once, and [`Replay`], which hands back answers found ahead of the
//! shading.

use glam::Vec3;

use crate::vis::SampleHit;

/// Answers shadow queries: is the segment from a surface point toward a
/// light blocked?
pub trait Occluder {
    /// True when something lies between `p` (on a surface with geometric
    /// normal `ng`) and `p + dir·max_t`. A directional light passes
    /// `max_t = ∞`.
    fn occluded(&self, p: Vec3, ng: Vec3, dir: Vec3, max_t: f32) -> bool;

    /// The fraction of the light that passes the segment of
    /// [`Occluder::occluded`]: 1 or 0 by default; through BLEND surfaces
    /// the product of their (1 − a) (the ray tracer). The lighting asks
    /// this.
    #[inline]
    fn transmittance(&self, p: Vec3, ng: Vec3, dir: Vec3, max_t: f32) -> f32 {
        match self.occluded(p, ng, dir, max_t) {
            true => 0.0,
            false => 1.0,
        }
    }

    /// What the sample of `hit` sees beyond it, for a scene program's
    /// `discard` ([`crate::glsl`]): the ray tracer continues the ray, the
    /// rasterizer takes the next fragment behind. By default, nothing
    /// (the background).
    fn beyond(&self, hit: &SampleHit) -> SampleHit {
        SampleHit::miss(hit.at)
    }

    /// True when this occluder answers many queries together faster than
    /// one at a time: the shading pass then asks [`Occluder::occluded_all`].
    fn batches(&self) -> bool {
        false
    }

    /// The answers to the queries `qs[i]` with bit `i` set in `lanes`
    /// (at most 64), as bit `i` of the result: each exactly what
    /// [`Occluder::occluded`] answers.
    fn occluded_all(&self, qs: &[ShadowQuery], lanes: u64) -> u64 {
        let mut out = 0u64;
        for (i, q) in qs.iter().enumerate().take(64) {
            if lanes >> i & 1 == 1 && self.occluded(q.p, q.ng, q.dir, q.max_t) {
                out |= 1 << i;
            }
        }
        out
    }

    /// [`Occluder::occluded_all`] of queries given as lanes (lane `i`:
    /// `p`, `ng`, `dir` and `max_t` of query `i`), for the lanes of
    /// `lanes`: the same answers.
    fn occluded_lanes(&self, q: &QueryLanes, lanes: u64) -> u64 {
        let qs: [ShadowQuery; LANES] = std::array::from_fn(|i| ShadowQuery {
            p: q.p.get(i),
            ng: q.ng.get(i),
            dir: q.dir.get(i),
            max_t: q.max_t[i],
        });
        self.occluded_all(&qs, lanes)
    }
}

/// A lane's worth of shadow queries ([`Occluder::occluded_lanes`]).
#[derive(Debug, Clone, Copy)]
pub struct QueryLanes<'a> {
    /// The surface points.
    pub p: &'a Lanes3,
    /// Their unit geometric normals.
    pub ng: &'a Lanes3,
    /// Unit directions toward the light point.
    pub dir: &'a Lanes3,
    /// Distances to the light point (∞ for a directional light).
    pub max_t: &'a [f32; LANES],
}

/// Queries per [`QueryLanes`]: the shading pass's batch size.
pub const LANES: usize = 64;

/// A vector per lane, as three arrays.
#[derive(Debug, Clone, Copy)]
pub struct Lanes3 {
    /// x of each lane.
    pub x: [f32; LANES],
    /// y of each lane.
    pub y: [f32; LANES],
    /// z of each lane.
    pub z: [f32; LANES],
}

impl Lanes3 {
    /// All lanes zero.
    pub const ZERO: Lanes3 = Lanes3 {
        x: [0.0; LANES],
        y: [0.0; LANES],
        z: [0.0; LANES],
    };

    /// Sets lane `i` to `v`.
    #[inline(always)]
    pub fn set(&mut self, i: usize, v: Vec3) {
        self.x[i] = v.x;
        self.y[i] = v.y;
        self.z[i] = v.z;
    }

    /// Lane `i`.
    #[inline(always)]
    pub fn get(&self, i: usize) -> Vec3 {
        Vec3::new(self.x[i], self.y[i], self.z[i])
    }
}

/// No shadows: nothing is ever occluded.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoShadows;

impl Occluder for NoShadows {
    #[inline(always)]
    fn occluded(&self, _: Vec3, _: Vec3, _: Vec3, _: f32) -> bool {
        false
    }
}

/// One shadow query: is the segment from `p` (geometric normal `ng`)
/// along `dir` up to `max_t` blocked? ([`Occluder::occluded`]'s arguments.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadowQuery {
    /// The surface point.
    pub p: Vec3,
    /// Its unit geometric normal.
    pub ng: Vec3,
    /// Unit direction toward the light point.
    pub dir: Vec3,
    /// Distance to the light point (∞ for a directional light).
    pub max_t: f32,
}

impl ShadowQuery {
    /// A placeholder, for filling arrays.
    pub const NONE: ShadowQuery = ShadowQuery {
        p: Vec3::ZERO,
        ng: Vec3::ZERO,
        dir: Vec3::ZERO,
        max_t: 0.0,
    };
}

/// Answers replayed: the `k`-th query asked gets bit `lane` of
/// `answers[k]`, whatever its arguments. The shading pass first collects a
/// batch's queries in the order the lighting asks them
/// ([`shadow_queries`]), has them answered together, then shades each
/// record with this.
#[derive(Debug)]
pub struct Replay<'a> {
    answers: &'a [u64],
    lane: u32,
    next: std::cell::Cell<usize>,
}

impl<'a> Replay<'a> {
    /// Replays bit `lane` of each of `answers`, in order.
    pub fn new(answers: &'a [u64], lane: u32) -> Self {
        Replay {
            answers,
            lane,
            next: std::cell::Cell::new(0),
        }
    }

    /// Queries answered so far.
    pub fn asked(&self) -> usize {
        self.next.get()
    }
}

impl Occluder for Replay<'_> {
    #[inline]
    fn occluded(&self, _: Vec3, _: Vec3, _: Vec3, _: f32) -> bool {
        let k = self.next.get();
        self.next.set(k + 1);
        self.answers[k] >> self.lane & 1 == 1
    }
}
