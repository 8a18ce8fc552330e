//! Single rays through the wide tree: the closest hit and any hit.
//!
//! Each node's eight child boxes are tested at once by the slab test (the
//! loop over the eight lanes vectorizes; an AVX2 build of the same code is
//! picked at run time). The test is conservative: boxes are padded
//! ([`pad_box`](super::pad_box)) and the far distance is widened by the
//! rounding bound of the slab arithmetic, so a box is only culled when no
//! ray point in it lies in `[tmin, tmax]`; a NaN lane (a ray lying in a
//! box face, parallel to it) can only be a box the ray cannot hit inside,
//! because the padding puts every triangle strictly inside its box.
//! Triangles are tested by [`PreTri::intersect`], the one Möller–Trumbore
//! of every path, and the nearest `t` wins, ties to the lower triangle id,
//! so the answer is brute force's, bit for bit, whatever the tree.

use std::ops::Deref;

use glam::Vec3;

use super::{EMPTY, WIDTH, WideNode};
use crate::raytrace::tri::{PreTri, RayHitInfo};

/// What a traversal reads: nodes (as [`WideNode`]s, stored or decoded)
/// and the triangle at each leaf position.
pub(crate) trait Source {
    /// A node, borrowed or decoded.
    type Node<'a>: Deref<Target = WideNode>
    where
        Self: 'a;
    /// True when there is no tree.
    fn is_empty(&self) -> bool;
    /// Node `i`.
    fn node(&self, i: u32) -> Self::Node<'_>;
    /// The triangle at leaf position `k`.
    fn tri(&self, k: u32) -> PreTri;
}

/// The uncompressed tree and triangle table.
pub(crate) struct Plain<'a> {
    pub nodes: &'a [WideNode],
    pub tris: &'a [PreTri],
}

impl Source for Plain<'_> {
    type Node<'b>
        = &'b WideNode
    where
        Self: 'b;
    #[inline(always)]
    fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
    #[inline(always)]
    fn node(&self, i: u32) -> &WideNode {
        &self.nodes[i as usize]
    }
    #[inline(always)]
    fn tri(&self, k: u32) -> PreTri {
        self.tris[k as usize]
    }
}

/// Widening of the far distance: 1 + 2γ₃ (γₙ = nε / (1 - nε)), the
/// rounding bound of the slab test's subtract-multiply-compare.
const ROBUST: f32 = 1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

/// Stack entries kept on the stack before spilling to the heap (a tree of
/// binary depth 36 never spills).
const STACK: usize = 256;

#[derive(Debug, Clone, Copy)]
pub(crate) struct Entry {
    /// Node index, or first triangle of a leaf.
    pub node: u32,
    /// Triangles of a leaf, 0 for a node.
    pub count: u32,
    /// Entry distance of the box.
    pub near: f32,
}

/// A traversal stack that spills to the heap only for very deep trees.
pub(crate) struct Stack {
    buf: [Entry; STACK],
    len: usize,
    spill: Vec<Entry>,
}

impl Stack {
    #[inline(always)]
    pub fn new() -> Stack {
        Stack {
            buf: [Entry {
                node: 0,
                count: 0,
                near: 0.0,
            }; STACK],
            len: 0,
            spill: Vec::new(),
        }
    }

    #[inline(always)]
    pub fn push(&mut self, e: Entry) {
        if self.len < STACK {
            self.buf[self.len] = e;
            self.len += 1;
        } else {
            self.spill.push(e);
        }
    }

    #[inline(always)]
    pub fn pop(&mut self) -> Option<Entry> {
        if let Some(e) = self.spill.pop() {
            return Some(e);
        }
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        Some(self.buf[self.len])
    }
}

/// The ray's constants for the slab test.
#[derive(Clone, Copy)]
pub(crate) struct RayConsts {
    o: Vec3,
    inv: Vec3,
    /// Per axis: whether the near plane is the box maximum (negative
    /// direction).
    neg: [bool; 3],
}

impl RayConsts {
    #[inline(always)]
    pub fn new(o: Vec3, d: Vec3) -> RayConsts {
        let inv = Vec3::new(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
        RayConsts {
            o,
            inv,
            neg: [inv.x < 0.0, inv.y < 0.0, inv.z < 0.0],
        }
    }
}

#[inline(always)]
fn max(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

#[inline(always)]
fn min(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

/// The entry distances of `n`'s children and the mask of those the ray
/// reaches within `[tmin, tmax]`.
#[inline(always)]
pub(crate) fn slabs(n: &WideNode, r: &RayConsts, tmin: f32, tmax: f32) -> ([f32; WIDTH], u32) {
    let pick = |neg: bool, lo: &'_ [f32; WIDTH], hi: &'_ [f32; WIDTH]| {
        if neg { (*hi, *lo) } else { (*lo, *hi) }
    };
    let (nx, fx) = pick(r.neg[0], &n.min_x, &n.max_x);
    let (ny, fy) = pick(r.neg[1], &n.min_y, &n.max_y);
    let (nz, fz) = pick(r.neg[2], &n.min_z, &n.max_z);
    let mut near = [0.0f32; WIDTH];
    let mut mask = 0u32;
    for i in 0..WIDTH {
        let tnx = (nx[i] - r.o.x) * r.inv.x;
        let tny = (ny[i] - r.o.y) * r.inv.y;
        let tnz = (nz[i] - r.o.z) * r.inv.z;
        let tfx = (fx[i] - r.o.x) * r.inv.x;
        let tfy = (fy[i] - r.o.y) * r.inv.y;
        let tfz = (fz[i] - r.o.z) * r.inv.z;
        let t0 = max(max(tnx, tny), max(tnz, tmin));
        let t1 = min(min(tfx, tfy), min(tfz, tmax)) * ROBUST;
        near[i] = t0;
        mask |= ((t0 <= t1) as u32) << i;
    }
    let mut valid = 0u32;
    for i in 0..WIDTH {
        valid |= ((n.child[i] != EMPTY) as u32) << i;
    }
    (near, mask & valid)
}

/// Pushes the children of `n` in `mask`, farthest first.
#[inline(always)]
pub(crate) fn push_sorted(stack: &mut Stack, n: &WideNode, near: &[f32; WIDTH], mut mask: u32) {
    let mut list = [(0.0f32, 0usize); WIDTH];
    let mut k = 0;
    while mask != 0 {
        let i = mask.trailing_zeros() as usize;
        mask &= mask - 1;
        let d = near[i];
        let mut j = k;
        while j > 0 && list[j - 1].0 < d {
            list[j] = list[j - 1];
            j -= 1;
        }
        list[j] = (d, i);
        k += 1;
    }
    for &(d, i) in &list[..k] {
        stack.push(Entry {
            node: n.child[i],
            count: n.count[i],
            near: d,
        });
    }
}

#[inline(always)]
fn closest_impl<S: Source>(src: &S, o: Vec3, d: Vec3, tmin: f32, tmax: f32) -> Option<RayHitInfo> {
    let r = RayConsts::new(o, d);
    let mut best: Option<RayHitInfo> = None;
    let mut far = tmax;
    let mut stack = Stack::new();
    stack.push(Entry {
        node: 0,
        count: 0,
        near: f32::NEG_INFINITY,
    });
    while let Some(e) = stack.pop() {
        // Strictly beyond the best hit only: nodes at exactly its `t` may
        // hold a tie with a lower id.
        if e.near > far {
            continue;
        }
        if e.count > 0 {
            for k in e.node..e.node + e.count {
                let tri = src.tri(k);
                if let Some((t, b1, b2)) = tri.intersect(o, d, tmin, far) {
                    let id = tri.id;
                    if best.is_none_or(|b| t < b.t || (t == b.t && id < b.tri)) {
                        best = Some(RayHitInfo { tri: id, t, b1, b2 });
                        far = t;
                    }
                }
            }
            continue;
        }
        let n = src.node(e.node);
        let (near, mask) = slabs(&n, &r, tmin, far);
        push_sorted(&mut stack, &n, &near, mask);
    }
    best
}

#[inline(always)]
fn any_hit_impl<S: Source>(src: &S, o: Vec3, d: Vec3, tmin: f32, tmax: f32) -> bool {
    let r = RayConsts::new(o, d);
    let mut stack = Stack::new();
    stack.push(Entry {
        node: 0,
        count: 0,
        near: f32::NEG_INFINITY,
    });
    while let Some(e) = stack.pop() {
        if e.count > 0 {
            if (e.node..e.node + e.count).any(|k| src.tri(k).intersect(o, d, tmin, tmax).is_some())
            {
                return true;
            }
            continue;
        }
        let n = src.node(e.node);
        let (_, mut mask) = slabs(&n, &r, tmin, tmax);
        while mask != 0 {
            let i = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            stack.push(Entry {
                node: n.child[i],
                count: n.count[i],
                near: 0.0,
            });
        }
    }
    false
}

#[cfg(target_arch = "x86_64")]
fn has_avx2() -> bool {
    is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn closest_avx2<S: Source>(
    src: &S,
    o: Vec3,
    d: Vec3,
    tmin: f32,
    tmax: f32,
) -> Option<RayHitInfo> {
    closest_impl(src, o, d, tmin, tmax)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn any_hit_avx2<S: Source>(src: &S, o: Vec3, d: Vec3, tmin: f32, tmax: f32) -> bool {
    any_hit_impl(src, o, d, tmin, tmax)
}

/// The closest hit of `o + t·d` with `tmin <= t <= tmax` in the tree of
/// `src` (ties to the lower triangle id).
pub(crate) fn closest_in<S: Source>(
    src: &S,
    o: Vec3,
    d: Vec3,
    tmin: f32,
    tmax: f32,
) -> Option<RayHitInfo> {
    if src.is_empty() {
        return None;
    }
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has AVX2 and FMA.
        return unsafe { closest_avx2(src, o, d, tmin, tmax) };
    }
    closest_impl(src, o, d, tmin, tmax)
}

/// True when some triangle of `src` lies on `o + t·d` with
/// `tmin <= t <= tmax`; stops at the first one found.
pub(crate) fn any_hit_in<S: Source>(src: &S, o: Vec3, d: Vec3, tmin: f32, tmax: f32) -> bool {
    if src.is_empty() {
        return false;
    }
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has AVX2 and FMA.
        return unsafe { any_hit_avx2(src, o, d, tmin, tmax) };
    }
    any_hit_impl(src, o, d, tmin, tmax)
}

/// The closest hit of `o + t·d` with `tmin <= t <= tmax` in the tree
/// `nodes` over `tris` (ties to the lower triangle id).
pub fn closest(
    nodes: &[WideNode],
    tris: &[PreTri],
    o: Vec3,
    d: Vec3,
    tmin: f32,
    tmax: f32,
) -> Option<RayHitInfo> {
    closest_in(&Plain { nodes, tris }, o, d, tmin, tmax)
}

/// True when some triangle of `tris` lies on `o + t·d` with
/// `tmin <= t <= tmax`; stops at the first one found.
pub fn any_hit(
    nodes: &[WideNode],
    tris: &[PreTri],
    o: Vec3,
    d: Vec3,
    tmin: f32,
    tmax: f32,
) -> bool {
    any_hit_in(&Plain { nodes, tris }, o, d, tmin, tmax)
}
