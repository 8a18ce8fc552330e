//! The primitive records the wide builder sorts ([`Prim`]: one triangle's
//! box and id in 32 bytes), axis-aligned boxes ([`Aabb`]) and the bounds
//! of a range of primitives ([`Bounds`]: their boxes' union and the box
//! of their doubled centroids).

use glam::{Vec3A, Vec4};
use rayon::prelude::*;

/// Ranges at least this long have their bounds found by several threads
/// (merged with min/max, so the result does not depend on how the range
/// was cut).
pub(super) const PAR_BIN: usize = 1 << 16;

/// One primitive's box, with its triangle id in `lo.w`, 32 bytes.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(32))]
pub struct Prim {
    /// Box minimum; `w` holds the triangle id (bits flipped, see `ID_FLIP`).
    pub lo: Vec4,
    /// Box maximum; `w` is 0.
    pub hi: Vec4,
}

/// The id is stored as the float of bits `id ^ ID_FLIP`: the SIMD box
/// arithmetic also runs on the `w` lane, and a small id's own bits would
/// be a denormal float, which costs a microcode assist (about a hundred
/// cycles) per operation on x86. Flipped, ids below 2³⁰ are normal floats
/// (or NaN, which costs nothing).
const ID_FLIP: u32 = 0x4000_0000;

impl Prim {
    /// The record of triangle `id` with corners `c`.
    #[inline]
    pub fn new(id: u32, c: [glam::Vec3; 3]) -> Prim {
        let lo = c[0].min(c[1]).min(c[2]);
        let hi = c[0].max(c[1]).max(c[2]);
        Prim {
            lo: lo.extend(f32::from_bits(id ^ ID_FLIP)),
            hi: hi.extend(0.0),
        }
    }

    /// The triangle id.
    #[inline]
    pub fn id(&self) -> u32 {
        self.lo.w.to_bits() ^ ID_FLIP
    }

    #[inline]
    pub(super) fn lo3(&self) -> Vec3A {
        Vec3A::from_vec4(self.lo)
    }

    #[inline]
    pub(super) fn hi3(&self) -> Vec3A {
        Vec3A::from_vec4(self.hi)
    }

    /// The doubled centroid.
    #[inline]
    pub(super) fn c2(&self) -> Vec3A {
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
    pub(super) fn add(&mut self, p: &Prim) {
        self.geo.grow(p.lo3(), p.hi3());
        let c = p.c2();
        self.cen.grow(c, c);
    }

    pub(super) fn join(mut self, o: Bounds) -> Bounds {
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

/// Primitive `id`: a right triangle of legs 0.1 in z = 0 with its right
/// angle at (x, 0, 0) (for the split tests).
#[cfg(test)]
pub(super) fn tri_at(id: u32, x: f32) -> Prim {
    Prim::new(
        id,
        [
            glam::Vec3::new(x, 0.0, 0.0),
            glam::Vec3::new(x + 0.1, 0.0, 0.0),
            glam::Vec3::new(x, 0.1, 0.0),
        ],
    )
}
