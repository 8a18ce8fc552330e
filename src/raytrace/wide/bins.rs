//! The binned SAH split of a range of primitives ([`Prim`], in
//! `prim.rs`): the bins, the best split of one range, and the
//! in-place partition that carries it out.
//!
//! Centroids are kept doubled (`lo + hi`, no halving) everywhere: the bin
//! of a primitive is computed by one function (`Binner::bin`) for the
//! binning and for the partition, so both always agree.

pub use super::prim::{Aabb, Bounds, Prim};
use super::small;
pub use super::small::{Orders, SMALL};
use glam::Vec3A;

/// Most bins per axis.
pub const BINS: usize = 16;

/// Bins per axis for a range of `n` primitives: fewer for short ranges,
/// where the fixed cost of the bins and their sweep would dominate.
#[inline]
fn bins_for(n: usize) -> usize {
    (4 + n / 20).min(BINS)
}

/// Ranges at least this long choose their split from a sample: every
/// `stride`-th primitive (at fixed positions, so the choice is still a
/// pure function of the input), the stride the power of two that leaves
/// [`SAMPLES`] to [`2 · SAMPLES`](SAMPLES) of them. The plane is about as
/// good (tree SAH within 0.1 % on the benchmark meshes), for a fraction
/// of the binning; the partition then moves every primitive.
const SAMPLE_MIN: usize = 1 << 14;
/// See [`SAMPLE_MIN`].
const SAMPLES: usize = 1 << 12;
/// Shorter ranges, from this length on, are sampled too, down to
/// [`MID_SAMPLES`] to [`2 · MID_SAMPLES`](MID_SAMPLES) primitives: on
/// the 4M-triangle benchmark mesh this spares the binning of four of the
/// dozen binary levels that were binned whole (about 7 % of the build's
/// instructions) for a tree SAH 0.15–0.2 % higher (25.70 → 25.74 at 1M
/// triangles, 25.51 → 25.56 at 4M). Shorter ranges than this are binned
/// whole: their planes set the leaves.
const MID_SAMPLE_MIN: usize = 1 << 10;
/// See [`MID_SAMPLE_MIN`].
const MID_SAMPLES: usize = 1 << 8;

/// The sampling stride for a range of `n` primitives (a power of two).
#[inline]
fn stride_for(n: usize) -> usize {
    if n >= SAMPLE_MIN {
        pow2_floor(n / SAMPLES)
    } else if n >= MID_SAMPLE_MIN {
        pow2_floor(n / MID_SAMPLES)
    } else {
        1
    }
}

/// The largest power of two at most `s` (at least 1).
#[inline]
fn pow2_floor(s: usize) -> usize {
    1usize << (usize::BITS - 1 - s.max(1).leading_zeros())
}

/// Maps doubled centroids to bins for one range.
#[derive(Debug, Clone, Copy)]
struct Binner {
    base: Vec3A,
    scale: Vec3A,
    /// Bins per axis in use.
    nb: usize,
}

impl Binner {
    fn new(cen: &Aabb, nb: usize) -> Binner {
        let ext = cen.hi - cen.lo;
        let k = nb as f32 * (1.0 - 1e-5);
        let s = |e: f32| if e > 0.0 && e.is_finite() { k / e } else { 0.0 };
        Binner {
            base: cen.lo,
            scale: Vec3A::new(s(ext.x), s(ext.y), s(ext.z)),
            nb,
        }
    }

    /// The bin of `p` along each axis (NaN and overflow go to the ends).
    #[inline(always)]
    fn bin(&self, p: &Prim) -> [usize; 3] {
        let f = ((p.c2() - self.base) * self.scale)
            .max(Vec3A::ZERO)
            .min(Vec3A::splat((self.nb - 1) as f32));
        #[cfg(target_arch = "x86_64")]
        {
            // SSE2 (always there on x86-64): one truncating conversion
            // of the lanes, already clamped to [0, BINS - 1].
            use std::arch::x86_64::{__m128i, _mm_cvttps_epi32, _mm_storeu_si128};
            let mut k = [0i32; 4];
            // SAFETY: SSE2 is part of x86-64; `k` holds four i32.
            unsafe { _mm_storeu_si128(k.as_mut_ptr() as *mut __m128i, _mm_cvttps_epi32(f.into())) };
            [k[0] as usize, k[1] as usize, k[2] as usize]
        }
        #[cfg(not(target_arch = "x86_64"))]
        [f.x as usize, f.y as usize, f.z as usize]
    }

    /// Whether `p` falls in bins `0..=k` along axis `a`: the same
    /// operations as [`bin`](Self::bin)'s lane `a` (clamped, truncated,
    /// it is at most `k < nb - 1` exactly when `x < k + 1`, NaN going to
    /// bin 0), without the conversion.
    #[cfg(test)]
    #[inline(always)]
    fn left_of(&self, p: &Prim, a: usize, k: usize) -> bool {
        k >= self.nb - 1
            || match a {
                0 => self.left_at::<0>(p, k),
                1 => self.left_at::<1>(p, k),
                _ => self.left_at::<2>(p, k),
            }
    }

    /// [`left_of`](Self::left_of) along axis `A`, for `k < nb - 1`.
    #[inline(always)]
    fn left_at<const A: usize>(&self, p: &Prim, k: usize) -> bool {
        let c = lane::<A>(p.lo3()) + lane::<A>(p.hi3());
        let x = (c - lane::<A>(self.base)) * lane::<A>(self.scale);
        x < (k + 1) as f32 || x.is_nan()
    }
}

/// Lane `A` of `v` (a constant index: no branch).
#[inline(always)]
fn lane<const A: usize>(v: Vec3A) -> f32 {
    match A {
        0 => v.x,
        1 => v.y,
        _ => v.z,
    }
}

/// The boxes and counts of the bins of one range.
#[derive(Clone)]
struct Bins {
    boxes: [[Aabb; BINS]; 3],
    counts: [[u32; BINS]; 3],
}

impl Bins {
    fn new() -> Bins {
        Bins {
            boxes: [[Aabb::EMPTY; BINS]; 3],
            counts: [[0; BINS]; 3],
        }
    }

    #[inline(always)]
    fn add(&mut self, binner: &Binner, p: &Prim) {
        let k = binner.bin(p);
        let (lo, hi) = (p.lo3(), p.hi3());
        for (a, &ka) in k.iter().enumerate() {
            // `bin` clamps to `nb - 1 < BINS`: the mask only spares the
            // bounds check.
            let ka = ka & (BINS - 1);
            self.boxes[a][ka].grow(lo, hi);
            self.counts[a][ka] += 1;
        }
    }

    /// Bins `prims`. Neighbours in memory are often neighbours in space
    /// and fall into the same bins, so every other primitive goes to a
    /// second set of bins, to halve the chains of dependent updates.
    fn fill(&mut self, binner: &Binner, prims: &[Prim]) {
        if prims.len() < 256 {
            for p in prims {
                self.add(binner, p);
            }
            return;
        }
        let mut b = Bins::new();
        let mut c = Bins::new();
        let mut d = Bins::new();
        let mut quads = prims.chunks_exact(4);
        for (i, q) in (&mut quads).enumerate() {
            prefetch_ahead(prims, 4 * i + 16);
            prefetch_ahead(prims, 4 * i + 18);
            self.add(binner, &q[0]);
            b.add(binner, &q[1]);
            c.add(binner, &q[2]);
            d.add(binner, &q[3]);
        }
        for p in quads.remainder() {
            self.add(binner, p);
        }
        self.merge(&b);
        self.merge(&c);
        self.merge(&d);
    }

    fn merge(&mut self, o: &Bins) {
        for a in 0..3 {
            for k in 0..BINS {
                if self.counts[a][k] == 0 && o.counts[a][k] == 0 {
                    continue;
                }
                self.boxes[a][k].join(&o.boxes[a][k]);
                self.counts[a][k] += o.counts[a][k];
            }
        }
    }

    /// Bins every `stride`-th primitive of `prims` (from the first).
    fn fill_sampled(&mut self, binner: &Binner, prims: &[Prim], stride: usize) {
        if stride == 1 {
            self.fill(binner, prims);
        } else {
            let mut o = Bins::new();
            let mut it = prims.iter().step_by(stride);
            while let (Some(p), q) = (it.next(), it.next()) {
                self.add(binner, p);
                if let Some(q) = q {
                    o.add(binner, q);
                }
            }
            self.merge(&o);
        }
    }

    /// Bins `prims` (a sample of them for long ranges: a few thousand
    /// primitives, binned by one thread), in place: a `Bins` is 1.7 KB,
    /// not worth moving.
    fn fill_of(&mut self, binner: &Binner, prims: &[Prim]) {
        self.fill_sampled(binner, prims, stride_for(prims.len()));
    }

    /// The bins of `prims`, as [`fill_of`](Self::fill_of) makes them.
    #[cfg(test)]
    fn of(binner: &Binner, prims: &[Prim]) -> Bins {
        let mut b = Bins::new();
        b.fill_of(binner, prims);
        b
    }
}

/// Asks for `prims[i]`'s cache line (ignored past the end).
#[inline(always)]
fn prefetch_ahead(prims: &[Prim], i: usize) {
    #[cfg(target_arch = "x86_64")]
    if let Some(p) = prims.get(i) {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        // SAFETY: prefetching has no effect on memory.
        unsafe { _mm_prefetch::<_MM_HINT_T0>((p as *const Prim).cast()) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (prims, i);
}

/// How a split cuts its range.
#[derive(Debug, Clone, Copy)]
enum Cut {
    /// Left = bins `0..=bin` along `axis`.
    Binned {
        axis: usize,
        bin: usize,
        binner: Binner,
    },
    /// Left = the first `left` of `orders[axis]` (the range's indices
    /// in (doubled centroid, id) order along each axis: `small.rs`).
    Sorted { orders: Orders, axis: u8 },
}

/// The best split of a range.
#[derive(Debug, Clone, Copy)]
pub struct Split {
    cut: Cut,
    /// Σ half-area · count over both sides (the SAH numerator; counted
    /// over the samples for very long ranges).
    pub cost: f32,
    /// Primitives on the left (of the samples, for very long ranges).
    pub left: usize,
}

/// The cheapest split of `prims` (whose bounds are `b`) by the surface-area
/// heuristic: exact for at most [`SMALL`] primitives, else over [`BINS`]
/// bins per axis; `None` for one primitive, or when the centroids of a
/// long range do not spread over two bins along any axis (coincident or
/// nearly so). Ties go to the lower axis, then the lower position, so the
/// choice is a pure function of the input.
pub fn best_split(prims: &[Prim], b: &Bounds) -> Option<Split> {
    best_split_with(prims, b, None)
}

/// [`best_split`], given the orders of a short range when its parent's
/// exact split handed them down ([`child_orders`]; else sorted here).
pub fn best_split_with(prims: &[Prim], b: &Bounds, sorted: Option<&Orders>) -> Option<Split> {
    if prims.len() <= SMALL {
        if prims.len() < 2 {
            return None;
        }
        let orders = match sorted {
            Some(o) => *o,
            None => small::orders_of(prims),
        };
        return small::best(prims, &orders).map(|(cost, a, left)| Split {
            cut: Cut::Sorted {
                orders,
                axis: a as u8,
            },
            cost,
            left,
        });
    }
    let nb = bins_for(prims.len());
    let binner = Binner::new(&b.cen, nb);
    if binner.scale == Vec3A::ZERO {
        return None;
    }
    let mut bins = Bins::new();
    bins.fill_of(&binner, prims);
    // The sweeps of the three axes side by side (three independent
    // chains of box growth), then the planes read in (axis, bin) order.
    // Right sweep: area·count of bins k.. for each k.
    let mut right_cost = [[0.0f32; BINS]; 3];
    let mut acc = [Aabb::EMPTY; 3];
    let mut count = [0u32; 3];
    for k in (1..nb).rev() {
        for a in 0..3 {
            acc[a].join(&bins.boxes[a][k]);
            count[a] += bins.counts[a][k];
            right_cost[a][k] = acc[a].half_area() * count[a] as f32;
        }
    }
    // Left sweep: the cost of the plane after bin k, and the count
    // left of it.
    let mut planes = [[(0.0f32, 0u32); BINS]; 3];
    let mut acc = [Aabb::EMPTY; 3];
    let mut count = [0u32; 3];
    for k in 0..nb - 1 {
        for a in 0..3 {
            acc[a].join(&bins.boxes[a][k]);
            count[a] += bins.counts[a][k];
            let n = count[a];
            planes[a][k] = (acc[a].half_area() * n as f32 + right_cost[a][k + 1], n);
        }
    }
    let mut best: Option<Split> = None;
    for (a, planes) in planes.iter().enumerate() {
        if binner.scale[a] == 0.0 {
            continue;
        }
        for (k, &(cost, n)) in planes[..nb - 1].iter().enumerate() {
            if n == 0 || n as usize == prims.len() {
                continue;
            }
            if best.is_none_or(|s| cost < s.cost) {
                best = Some(Split {
                    cut: Cut::Binned {
                        axis: a,
                        bin: k,
                        binner,
                    },
                    cost,
                    left: n as usize,
                });
            }
        }
    }
    best
}

/// The orders of the two sides of an exact split of a range of `n`
/// primitives, once [`partition`] has carried it out, for each side that
/// will look for an exact split of its own (`None` for a binned split
/// and for sides of fewer than three primitives, which never do: one is
/// a leaf, two are a leaf or sort two).
pub fn child_orders(split: &Split, n: usize) -> Option<(Option<Orders>, Option<Orders>)> {
    match split.cut {
        Cut::Sorted { orders, axis } if split.left >= 3 || n - split.left >= 3 => {
            let (l, r) = small::child_orders(&orders, axis as usize, split.left, n);
            let keep = |o: Orders, len: usize| (len >= 3).then_some(o);
            Some((keep(l, split.left), keep(r, n - split.left)))
        }
        _ => None,
    }
}

/// Reorders `prims` (on several threads when `par`, in blocks at fixed
/// positions: `parpart.rs`) so that the left side of `split` comes first; returns
/// the bounds of both sides and the length of the left one (never 0 nor
/// the whole range: the split's sides are non-empty among the samples).
pub fn partition(prims: &mut [Prim], split: &Split, par: bool) -> (Bounds, Bounds, usize) {
    match split.cut {
        Cut::Binned { axis, bin, binner } => {
            // The sweep never splits after the last bin.
            debug_assert!(bin < binner.nb - 1);
            let r = match axis {
                0 => partition_on::<0>(prims, &binner, bin, par),
                1 => partition_on::<1>(prims, &binner, bin, par),
                _ => partition_on::<2>(prims, &binner, bin, par),
            };
            debug_assert!(stride_for(prims.len()) > 1 || r.2 == split.left);
            r
        }
        Cut::Sorted { orders, axis } => {
            small::reorder(prims, &orders[axis as usize]);
            let (l, r) = prims.split_at(split.left);
            (Bounds::of(l), Bounds::of(r), split.left)
        }
    }
}

/// The binned partition along axis `A`, on several threads when `par`
/// ([`parpart`](super::parpart)).
fn partition_on<const A: usize>(
    prims: &mut [Prim],
    binner: &Binner,
    bin: usize,
    par: bool,
) -> (Bounds, Bounds, usize) {
    if par {
        super::parpart::partition(prims, |p| partition_at::<A, true>(p, binner, bin))
    } else if prims.len() >= SAMPLE_MIN {
        partition_at::<A, true>(prims, binner, bin)
    } else {
        partition_at::<A, false>(prims, binner, bin)
    }
}

/// The binned partition along axis `A`: bins `0..=bin` to the left.
/// With `PF`, the primitives ahead are prefetched: for ranges whose
/// split was chosen from a sample (shorter ones were all just binned,
/// and at most 512 KiB of them are still in the core's cache).
fn partition_at<const A: usize, const PF: bool>(
    prims: &mut [Prim],
    binner: &Binner,
    bin: usize,
) -> (Bounds, Bounds, usize) {
    let mut left = Bounds::EMPTY;
    let mut right = Bounds::EMPTY;
    let is_left = |p: &Prim| binner.left_at::<A>(p, bin);
    // Hoare's scheme: every primitive tested once, one swap per pair of
    // misplaced ones.
    let (mut i, mut j) = (0, prims.len());
    loop {
        while i < j && is_left(&prims[i]) {
            if PF {
                prefetch_ahead(prims, i + 16);
            }
            left.add(&prims[i]);
            i += 1;
        }
        while i < j && !is_left(&prims[j - 1]) {
            if PF && j >= 17 {
                prefetch_ahead(prims, j - 17);
            }
            right.add(&prims[j - 1]);
            j -= 1;
        }
        if i >= j {
            break;
        }
        // prims[i] goes right, prims[j - 1] left.
        prims.swap(i, j - 1);
        left.add(&prims[i]);
        right.add(&prims[j - 1]);
        i += 1;
        j -= 1;
    }
    (left, right, i)
}

/// The fallback split for coincident centroids: the first and second half
/// of the range in its present order; returns the bounds of both halves.
pub fn halves(prims: &[Prim]) -> (Bounds, Bounds) {
    let (l, r) = prims.split_at(prims.len() / 2);
    (Bounds::of(l), Bounds::of(r))
}

#[cfg(test)]
#[path = "bins_tests.rs"]
mod tests;
