//! The binned SAH split of a range of primitives: the primitive records
//! the builder sorts, the bins, the best split of one range, and the
//! in-place partition that carries it out.
//!
//! Centroids are kept doubled (`lo + hi`, no halving) everywhere: the bin
//! of a primitive is computed by one function ([`Binner::bin`]) for the
//! binning and for the partition, so both always agree.

use glam::{Vec3A, Vec4};
use rayon::prelude::*;

/// Bins per axis.
pub const BINS: usize = 16;

/// Ranges at least this long are binned by several threads (the bins are
/// merged with min/max and integer sums, so the result does not depend on
/// how the range was cut).
const PAR_BIN: usize = 1 << 16;

/// One primitive's box, with its triangle id in `lo.w` (as bits), 32 bytes.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(32))]
pub struct Prim {
    /// Box minimum; `w` holds the triangle id's bits.
    pub lo: Vec4,
    /// Box maximum; `w` is 0.
    pub hi: Vec4,
}

impl Prim {
    /// The record of triangle `id` with corners `c`.
    #[inline]
    pub fn new(id: u32, c: [glam::Vec3; 3]) -> Prim {
        let lo = c[0].min(c[1]).min(c[2]);
        let hi = c[0].max(c[1]).max(c[2]);
        Prim {
            lo: lo.extend(f32::from_bits(id)),
            hi: hi.extend(0.0),
        }
    }

    /// The triangle id.
    #[inline]
    pub fn id(&self) -> u32 {
        self.lo.w.to_bits()
    }

    #[inline]
    fn lo3(&self) -> Vec3A {
        Vec3A::from_vec4(self.lo)
    }

    #[inline]
    fn hi3(&self) -> Vec3A {
        Vec3A::from_vec4(self.hi)
    }

    /// The doubled centroid.
    #[inline]
    fn c2(&self) -> Vec3A {
        self.lo3() + self.hi3()
    }
}

/// An axis-aligned box; empty when `lo > hi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Minimum corner.
    pub lo: Vec3A,
    /// Maximum corner.
    pub hi: Vec3A,
}

impl Aabb {
    /// The empty box.
    pub const EMPTY: Aabb = Aabb {
        lo: Vec3A::splat(f32::INFINITY),
        hi: Vec3A::splat(f32::NEG_INFINITY),
    };

    /// Grows the box to hold `lo..hi`.
    #[inline]
    pub fn grow(&mut self, lo: Vec3A, hi: Vec3A) {
        self.lo = self.lo.min(lo);
        self.hi = self.hi.max(hi);
    }

    /// Grows the box to hold `o`.
    #[inline]
    pub fn join(&mut self, o: &Aabb) {
        self.grow(o.lo, o.hi);
    }

    /// Half the surface area (0 for an empty box).
    #[inline]
    pub fn half_area(&self) -> f32 {
        let d = (self.hi - self.lo).max(Vec3A::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

/// A range of primitives as the builder sees it: their boxes' union and
/// the box of their doubled centroids.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Union of the primitives' boxes.
    pub geo: Aabb,
    /// Bounds of their doubled centroids.
    pub cen: Aabb,
}

impl Bounds {
    /// No primitives.
    pub const EMPTY: Bounds = Bounds {
        geo: Aabb::EMPTY,
        cen: Aabb::EMPTY,
    };

    #[inline]
    fn add(&mut self, p: &Prim) {
        self.geo.grow(p.lo3(), p.hi3());
        let c = p.c2();
        self.cen.grow(c, c);
    }

    fn join(mut self, o: Bounds) -> Bounds {
        self.geo.join(&o.geo);
        self.cen.join(&o.cen);
        self
    }

    /// The bounds of `prims` (several threads for long slices).
    pub fn of(prims: &[Prim]) -> Bounds {
        if prims.len() >= PAR_BIN {
            prims
                .par_chunks(PAR_BIN / 4)
                .map(Bounds::of)
                .reduce(|| Bounds::EMPTY, Bounds::join)
        } else {
            let mut b = Bounds::EMPTY;
            for p in prims {
                b.add(p);
            }
            b
        }
    }
}

/// Maps doubled centroids to bins for one range.
#[derive(Debug, Clone, Copy)]
struct Binner {
    base: Vec3A,
    scale: Vec3A,
}

impl Binner {
    fn new(cen: &Aabb) -> Binner {
        let ext = cen.hi - cen.lo;
        let k = BINS as f32 * (1.0 - 1e-5);
        let s = |e: f32| if e > 0.0 && e.is_finite() { k / e } else { 0.0 };
        Binner {
            base: cen.lo,
            scale: Vec3A::new(s(ext.x), s(ext.y), s(ext.z)),
        }
    }

    /// The bin of `p` along each axis (NaN and overflow go to the ends).
    #[inline(always)]
    fn bin(&self, p: &Prim) -> [usize; 3] {
        let f = (p.c2() - self.base) * self.scale;
        let b = |x: f32| (x.max(0.0) as usize).min(BINS - 1);
        [b(f.x), b(f.y), b(f.z)]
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

    fn fill(&mut self, binner: &Binner, prims: &[Prim]) {
        for p in prims {
            let k = binner.bin(p);
            let (lo, hi) = (p.lo3(), p.hi3());
            for a in 0..3 {
                self.boxes[a][k[a]].grow(lo, hi);
                self.counts[a][k[a]] += 1;
            }
        }
    }

    fn merge(mut self, o: Bins) -> Bins {
        for a in 0..3 {
            for k in 0..BINS {
                self.boxes[a][k].join(&o.boxes[a][k]);
                self.counts[a][k] += o.counts[a][k];
            }
        }
        self
    }

    fn of(binner: &Binner, prims: &[Prim]) -> Bins {
        if prims.len() >= PAR_BIN {
            prims
                .par_chunks(PAR_BIN / 4)
                .map(|c| Bins::of(binner, c))
                .reduce(Bins::new, Bins::merge)
        } else {
            let mut b = Bins::new();
            b.fill(binner, prims);
            b
        }
    }
}

/// The best binned split of a range: left = bins `0..=bin` along `axis`.
#[derive(Debug, Clone, Copy)]
pub struct Split {
    axis: usize,
    bin: usize,
    binner: Binner,
    /// Σ half-area · count over both sides (the SAH numerator).
    pub cost: f32,
    /// Primitives on the left.
    pub left: usize,
}

/// The cheapest split of `prims` (whose bounds are `b`) by the surface-area
/// heuristic over [`BINS`] bins per axis; `None` when the centroids do not
/// spread over two bins along any axis (coincident or nearly so). Ties go
/// to the lower axis, then the lower bin, so the choice is a pure function
/// of the input.
pub fn best_split(prims: &[Prim], b: &Bounds) -> Option<Split> {
    let binner = Binner::new(&b.cen);
    if binner.scale == Vec3A::ZERO {
        return None;
    }
    let bins = Bins::of(&binner, prims);
    let mut best: Option<Split> = None;
    for a in 0..3 {
        if binner.scale[a] == 0.0 {
            continue;
        }
        // Right sweep: area·count of bins k.. for each k.
        let mut right_cost = [0.0f32; BINS];
        let mut acc = Aabb::EMPTY;
        let mut n = 0u32;
        for k in (1..BINS).rev() {
            acc.join(&bins.boxes[a][k]);
            n += bins.counts[a][k];
            right_cost[k] = acc.half_area() * n as f32;
        }
        let mut acc = Aabb::EMPTY;
        let mut n = 0u32;
        for k in 0..BINS - 1 {
            acc.join(&bins.boxes[a][k]);
            n += bins.counts[a][k];
            if n == 0 || n as usize == prims.len() {
                continue;
            }
            let cost = acc.half_area() * n as f32 + right_cost[k + 1];
            if best.is_none_or(|s| cost < s.cost) {
                best = Some(Split {
                    axis: a,
                    bin: k,
                    binner,
                    cost,
                    left: n as usize,
                });
            }
        }
    }
    best
}

/// Reorders `prims` so that the left side of `split` comes first; returns
/// the bounds of both sides.
pub fn partition(prims: &mut [Prim], split: &Split) -> (Bounds, Bounds) {
    let (a, k, binner) = (split.axis, split.bin, split.binner);
    let mut left = Bounds::EMPTY;
    let mut right = Bounds::EMPTY;
    let (mut i, mut j) = (0, prims.len());
    while i < j {
        if binner.bin(&prims[i])[a] <= k {
            left.add(&prims[i]);
            i += 1;
        } else {
            j -= 1;
            prims.swap(i, j);
            right.add(&prims[j]);
        }
    }
    debug_assert_eq!(i, split.left);
    (left, right)
}

/// The fallback split for coincident centroids: the first and second half
/// of the range in its present order; returns the bounds of both halves.
pub fn halves(prims: &[Prim]) -> (Bounds, Bounds) {
    let (l, r) = prims.split_at(prims.len() / 2);
    (Bounds::of(l), Bounds::of(r))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn tri_at(id: u32, x: f32) -> Prim {
        Prim::new(
            id,
            [
                Vec3::new(x, 0.0, 0.0),
                Vec3::new(x + 0.1, 0.0, 0.0),
                Vec3::new(x, 0.1, 0.0),
            ],
        )
    }

    #[test]
    fn two_clusters_split_between_them() {
        let mut prims: Vec<Prim> = (0..40)
            .map(|i| tri_at(i, if i % 2 == 0 { 0.0 } else { 10.0 } + (i as f32) * 1e-3))
            .collect();
        let b = Bounds::of(&prims);
        let s = best_split(&prims, &b).unwrap();
        assert_eq!(s.left, 20);
        let (l, r) = partition(&mut prims, &s);
        assert!(prims[..20].iter().all(|p| p.lo.x < 1.0));
        assert!(prims[20..].iter().all(|p| p.lo.x > 9.0));
        assert_eq!(l, Bounds::of(&prims[..20]));
        assert_eq!(r, Bounds::of(&prims[20..]));
        // Known answer: each side is 20 triangles spanning 0.1 × 0.1 (plus
        // the 0.039 of spread along x on the odd/even side).
        let side = |x: f32| x * 0.1;
        let expect = 20.0 * side(0.1 + 0.038) + 20.0 * side(0.1 + 0.038);
        assert!((s.cost - expect).abs() < 1e-3, "{} vs {expect}", s.cost);
    }

    #[test]
    fn coincident_centroids_have_no_binned_split() {
        let prims: Vec<Prim> = (0..100).map(|i| tri_at(i, 1.0)).collect();
        assert!(best_split(&prims, &Bounds::of(&prims)).is_none());
        let (l, r) = halves(&prims);
        assert_eq!(l.geo, r.geo);
    }

    #[test]
    fn ids_survive_the_record() {
        for id in [0, 1, 12345, u32::MAX >> 4, u32::MAX] {
            assert_eq!(tri_at(id, 0.0).id(), id);
        }
    }

    #[test]
    fn parallel_binning_equals_serial() {
        let prims: Vec<Prim> = (0..(PAR_BIN as u32 * 2 + 77))
            .map(|i| tri_at(i, ((i * 7919) % 1000) as f32 * 0.01))
            .collect();
        let b = Bounds::of(&prims);
        let mut serial = Bounds::EMPTY;
        for p in &prims {
            serial.add(p);
        }
        assert_eq!(b, serial);
        let binner = Binner::new(&b.cen);
        let par = Bins::of(&binner, &prims);
        let mut ser = Bins::new();
        ser.fill(&binner, &prims);
        assert_eq!(par.counts, ser.counts);
        for a in 0..3 {
            for k in 0..BINS {
                assert_eq!(par.boxes[a][k], ser.boxes[a][k]);
            }
        }
    }
}
