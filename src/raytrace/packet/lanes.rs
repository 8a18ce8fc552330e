//! The lane-parallel pieces of the packet traversal, behind one trait that
//! each instruction set implements: the Möller–Trumbore test of one
//! triangle against a block of lanes ([`mt_lanes`], exactly the plain
//! path's arithmetic), depth masks and the packet's farthest `t`. This
//! file holds the portable version; `x86.rs` the AVX2 and AVX-512 ones.

use glam::Vec3;

use super::cull::{ChildCull, rect_mask};
use super::{LANES, Packet};
use crate::raytrace::tri::PreTri;
use crate::raytrace::wide::{EMPTY, WIDTH};

/// One instruction-set version of the lane-parallel pieces.
pub(super) trait Lanes {
    /// Lanes per triangle test.
    const N: usize;
    /// [`mt_lanes`] for `N` lanes from `l0` (a multiple of `N`).
    #[allow(clippy::too_many_arguments)]
    fn mt(
        p: &mut Packet,
        l0: usize,
        bits: u64,
        tri: &PreTri,
        s: Vec3,
        q: Vec3,
        e2q: f32,
        id: u32,
        tmin: f32,
    );
    /// Lanes whose `t` is at least `x`.
    fn ge_mask(t: &[f32; LANES], x: f32) -> u64;
    /// The largest `t` of all lanes.
    fn max_t(t: &[f32; LANES]) -> f32;
    /// Tests the lanes of `m` (at most [`Lanes::N`] of them) against
    /// every triangle of `tris` packed into one vector, as [`Lanes::mt`]
    /// would one block at a time (camera at `o`); false where the
    /// instruction set has no such packing (nothing done).
    #[inline(always)]
    fn mt_packed(p: &mut Packet, m: u64, tris: &[PreTri], o: Vec3, tmin: f32) -> bool {
        let _ = (p, m, tris, o, tmin);
        false
    }
    /// The children of a node (`child`: its slots, `c`: their
    /// projections) that some lane of `m` may reach, sorted by depth far
    /// first (equal depths in slot order) with their lanes, and how many
    /// there are: empty slots, boxes off the packet, boxes wholly beyond
    /// `far` and boxes no lane of `m` reaches are left out.
    #[inline(always)]
    fn children(c: &ChildCull, child: &[u32; WIDTH], m: u64, far: f32) -> (Children, usize) {
        let mut list = [(0.0f32, 0usize, 0u64); WIDTH];
        let mut n = 0;
        for (i, &slot) in child.iter().enumerate() {
            if slot == EMPTY || c.c0[i] > 7 || c.depth[i] > far {
                continue;
            }
            let mm = m & rect_mask(c.c0[i], c.c1[i], c.r0[i], c.r1[i]);
            if mm == 0 {
                continue;
            }
            insert(&mut list, &mut n, (c.depth[i], i, mm));
        }
        (list, n)
    }
}

/// Children to visit: (nearest depth, slot, lanes).
pub(super) type Children = [(f32, usize, u64); WIDTH];

/// Inserts `x` into the first `n` of `list`, which stay sorted by depth,
/// far first (after those of equal depth).
#[inline(always)]
pub(super) fn insert(list: &mut Children, n: &mut usize, x: (f32, usize, u64)) {
    let mut j = *n;
    while j > 0 && list[j - 1].0 < x.0 {
        list[j] = list[j - 1];
        j -= 1;
    }
    list[j] = x;
    *n += 1;
}

/// The portable version: plain Rust over 8 lanes.
pub(super) struct Portable;

impl Lanes for Portable {
    const N: usize = 8;
    #[inline(always)]
    fn mt(
        p: &mut Packet,
        l0: usize,
        bits: u64,
        tri: &PreTri,
        s: Vec3,
        q: Vec3,
        e2q: f32,
        id: u32,
        tmin: f32,
    ) {
        mt_lanes::<8>(p, l0, bits, tri, s, q, e2q, id, tmin);
    }
    #[inline(always)]
    fn ge_mask(t: &[f32; LANES], x: f32) -> u64 {
        let mut m = 0u64;
        for (i, &v) in t.iter().enumerate() {
            m |= ((v >= x) as u64) << i;
        }
        m
    }
    #[inline(always)]
    fn max_t(t: &[f32; LANES]) -> f32 {
        let mut best = [f32::NEG_INFINITY; 8];
        for c in t.chunks_exact(8) {
            for i in 0..8 {
                best[i] = if c[i] > best[i] { c[i] } else { best[i] };
            }
        }
        best.iter()
            .fold(f32::NEG_INFINITY, |a, &b| if b > a { b } else { a })
    }
}

/// The Möller–Trumbore test of one triangle against `N` consecutive lanes
/// from `l0` (those set in `bits`), keeping each lane's closest hit.
/// `s = o - v0`, `q = s × e1` and `e2q = e2 · q` are shared by all lanes.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn mt_lanes<const N: usize>(
    p: &mut Packet,
    l0: usize,
    bits: u64,
    tri: &PreTri,
    s: Vec3,
    q: Vec3,
    e2q: f32,
    id: u32,
    tmin: f32,
) {
    let (e1, e2) = (tri.e1, tri.e2);
    let dx: &[f32; N] = p.dx[l0..l0 + N].try_into().unwrap();
    let dy: &[f32; N] = p.dy[l0..l0 + N].try_into().unwrap();
    let dz: &[f32; N] = p.dz[l0..l0 + N].try_into().unwrap();
    let mut hit = [false; N];
    let mut th = [0.0f32; N];
    let mut u = [0.0f32; N];
    let mut v = [0.0f32; N];
    for l in 0..N {
        let (x, y, z) = (dx[l], dy[l], dz[l]);
        // p = d × e2, det = e1 · p: glam's operation order.
        let px = y * e2.z - e2.y * z;
        let py = z * e2.x - e2.z * x;
        let pz = x * e2.y - e2.x * y;
        let det = e1.x * px + e1.y * py + e1.z * pz;
        let inv = 1.0 / det;
        let b1 = (s.x * px + s.y * py + s.z * pz) * inv;
        let b2 = (x * q.x + y * q.y + z * q.z) * inv;
        let t = e2q * inv;
        let ok_b1 = (0.0..=1.0).contains(&b1);
        let ok_b2 = !((b2 < 0.0) | (b1 + b2 > 1.0));
        let on = (bits >> l) & 1 != 0;
        hit[l] = on & (det != 0.0) & ok_b1 & ok_b2 & (t >= tmin);
        th[l] = t;
        u[l] = b1;
        v[l] = b2;
    }
    let tb: &mut [f32; N] = (&mut p.t[l0..l0 + N]).try_into().unwrap();
    let mut better = [false; N];
    for l in 0..N {
        better[l] = hit[l] & ((th[l] < tb[l]) | ((th[l] == tb[l]) & (id < p.tri[l0 + l])));
        tb[l] = if better[l] { th[l] } else { tb[l] };
    }
    for l in 0..N {
        let i = l0 + l;
        p.tri[i] = if better[l] { id } else { p.tri[i] };
        p.b1[i] = if better[l] { u[l] } else { p.b1[i] };
        p.b2[i] = if better[l] { v[l] } else { p.b2[i] };
    }
}
