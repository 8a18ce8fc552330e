//! A compact form of the wide tree, for the memory budget: 80-byte nodes
//! with child boxes quantized to 8 bits per plane, and a triangle table of
//! 4-byte ids whose corners are read from the world geometry.
//!
//! Not yet what the renderer traces (the packet kernel reads [`WideNode`]
//! and [`PreTri`]); it exists so that the cost of the compact layout, in
//! bytes and in single-ray speed, is measured rather than guessed
//! (`examples/bvh_vs_embree`), and as the converter the packet kernel will
//! use.
//!
//! Layout. A node's inner children are consecutive nodes from
//! `child_base` (in slot order), its leaves' triangles consecutive entries
//! of `ids` from `tri_base` (in slot order, `count[i]` each), so one node
//! needs no per-child index. Child boxes are stored relative to the
//! node's `origin` in steps of `2^exp[axis]`; the decoded plane
//! `origin + q · 2^exp` (computed in f32 exactly as the traversal computes
//! it) is checked to lie outside the true plane, moving `q` outward until
//! it does, so the quantized boxes hold the padded boxes they replace and
//! culling stays conservative. Triangles are tested by
//! [`PreTri::intersect`] on corners rebuilt from the geometry
//! ([`PreTri::of`]: the same subtractions as the table's), so hits are
//! the same bits as the uncompressed tree's.

use glam::Vec3;

use super::ray;
use super::{EMPTY, WIDTH, WideNode};
use crate::geometry::Geometry;
use crate::raytrace::tri::{PreTri, RayHitInfo};

/// One quantized 8-wide node, 80 bytes.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(16))]
pub struct QNode {
    /// Decoding origin.
    pub origin: [f32; 3],
    /// Step per axis is `2^exp`.
    pub exp: [i8; 3],
    /// Bit i: child i is an inner node.
    pub inner: u8,
    /// Node index of the first inner child.
    pub child_base: u32,
    /// Position in `ids` of the first leaf triangle.
    pub tri_base: u32,
    /// Triangles of leaf child i (0 for an inner child or empty slot).
    pub count: [u8; WIDTH],
    /// Quantized planes: lo x, y, z, hi x, y, z of each child.
    pub q: [[u8; WIDTH]; 6],
}

/// The compact tree.
#[derive(Debug, Clone, Default)]
pub struct CompactTree {
    /// Nodes; 0 is the root.
    pub nodes: Vec<QNode>,
    /// Global triangle id of each leaf position.
    pub ids: Vec<u32>,
}

/// The step `2^e` as f32.
#[inline(always)]
fn step(e: i8) -> f32 {
    f32::from_bits(((e as i32 + 127) as u32) << 23)
}

/// The decoded plane, as the traversal computes it.
#[inline(always)]
fn decode(origin: f32, q: u8, s: f32) -> f32 {
    origin + q as f32 * s
}

/// The exponent for an axis from `lo` spanning `ext`: 255 steps cover the
/// extent with room to spare, and a step is not lost in `lo`'s rounding.
fn exponent(lo: f32, hi: f32) -> i8 {
    let ext = (hi - lo).max(0.0);
    let mut e: i32 = -126;
    while e < 126 {
        let s = step(e as i8);
        if s * 254.0 >= ext && s >= lo.abs() * 2.0 * f32::EPSILON && decode(lo, 255, s) >= hi {
            break;
        }
        e += 1;
    }
    e as i8
}

fn quantize_lo(origin: f32, v: f32, s: f32) -> u8 {
    let mut q = ((v - origin) / s).floor().clamp(0.0, 255.0) as u8;
    while q > 0 && decode(origin, q, s) > v {
        q -= 1;
    }
    q
}

fn quantize_hi(origin: f32, v: f32, s: f32) -> u8 {
    let mut q = ((v - origin) / s).ceil().clamp(0.0, 255.0) as u8;
    while q < 255 && decode(origin, q, s) < v {
        q += 1;
    }
    q
}

impl CompactTree {
    /// Converts the wide tree `nodes` over the triangle table `tris`.
    pub fn from_wide(nodes: &[WideNode], tris: &[PreTri]) -> CompactTree {
        let mut out = CompactTree::default();
        if nodes.is_empty() {
            return out;
        }
        out.nodes.reserve(nodes.len());
        out.ids.reserve(tris.len());
        // Breadth first: a node's inner children are placed together.
        let mut queue = std::collections::VecDeque::from([0u32]);
        out.nodes.push(QNode::zeroed());
        let mut next = 1u32;
        let mut at = 0usize;
        while let Some(w) = queue.pop_front() {
            let n = &nodes[w as usize];
            let mut q = QNode::zeroed();
            let slots: Vec<usize> = (0..WIDTH).filter(|&s| n.child[s] != EMPTY).collect();
            let lo = |a: &[f32; WIDTH]| slots.iter().map(|&s| a[s]).fold(f32::INFINITY, f32::min);
            let hi = |a: &[f32; WIDTH]| {
                slots
                    .iter()
                    .map(|&s| a[s])
                    .fold(f32::NEG_INFINITY, f32::max)
            };
            let planes = [
                (&n.min_x, &n.max_x),
                (&n.min_y, &n.max_y),
                (&n.min_z, &n.max_z),
            ];
            for (a, (mn, mx)) in planes.iter().enumerate() {
                let (l, h) = (lo(mn), hi(mx));
                q.origin[a] = l;
                q.exp[a] = exponent(l, h);
                let s = step(q.exp[a]);
                for &i in &slots {
                    q.q[a][i] = quantize_lo(l, mn[i], s);
                    q.q[3 + a][i] = quantize_hi(l, mx[i], s);
                }
            }
            q.child_base = next;
            q.tri_base = out.ids.len() as u32;
            for &i in &slots {
                if n.count[i] > 0 {
                    let (f, c) = (n.child[i] as usize, n.count[i] as usize);
                    assert!(c <= u8::MAX as usize, "a leaf of {c} triangles");
                    q.count[i] = c as u8;
                    out.ids.extend(tris[f..f + c].iter().map(|t| t.id));
                } else {
                    q.inner |= 1 << i;
                    queue.push_back(n.child[i]);
                    out.nodes.push(QNode::zeroed());
                    next += 1;
                }
            }
            out.nodes[at] = q;
            at += 1;
        }
        out
    }

    /// Heap bytes.
    pub fn heap_bytes(&self) -> usize {
        self.nodes.capacity() * size_of::<QNode>() + self.ids.capacity() * 4
    }

    /// The closest hit, as [`ray::closest`], reading triangle corners
    /// from `g` (the geometry the tree was built over).
    pub fn closest(
        &self,
        g: &Geometry,
        o: Vec3,
        d: Vec3,
        tmin: f32,
        tmax: f32,
    ) -> Option<RayHitInfo> {
        ray::closest_in(&Compact { tree: self, g }, o, d, tmin, tmax)
    }

    /// Any hit, as [`ray::any_hit`].
    pub fn any_hit(&self, g: &Geometry, o: Vec3, d: Vec3, tmin: f32, tmax: f32) -> bool {
        ray::any_hit_in(&Compact { tree: self, g }, o, d, tmin, tmax)
    }
}

/// A decoded node.
pub(crate) struct Decoded(WideNode);

impl std::ops::Deref for Decoded {
    type Target = WideNode;
    #[inline(always)]
    fn deref(&self) -> &WideNode {
        &self.0
    }
}

struct Compact<'a> {
    tree: &'a CompactTree,
    g: &'a Geometry,
}

impl ray::Source for Compact<'_> {
    type Node<'b>
        = Decoded
    where
        Self: 'b;
    #[inline(always)]
    fn is_empty(&self) -> bool {
        self.tree.nodes.is_empty()
    }
    #[inline(always)]
    fn node(&self, i: u32) -> Decoded {
        Decoded(self.tree.nodes[i as usize].decode())
    }
    #[inline(always)]
    fn tri(&self, k: u32) -> PreTri {
        PreTri::of(self.g, self.tree.ids[k as usize])
    }
}

impl QNode {
    fn zeroed() -> QNode {
        QNode {
            origin: [0.0; 3],
            exp: [0; 3],
            inner: 0,
            child_base: 0,
            tri_base: 0,
            count: [0; WIDTH],
            q: [[0; WIDTH]; 6],
        }
    }

    /// The node as a [`WideNode`] (decoded boxes, absolute child and
    /// triangle indices), for the shared slab test.
    #[inline(always)]
    fn decode(&self) -> WideNode {
        let mut w = WideNode::empty();
        let s = [step(self.exp[0]), step(self.exp[1]), step(self.exp[2])];
        let o = self.origin;
        let planes = [
            &mut w.min_x,
            &mut w.min_y,
            &mut w.min_z,
            &mut w.max_x,
            &mut w.max_y,
            &mut w.max_z,
        ];
        for (p, dst) in planes.into_iter().enumerate() {
            let a = p % 3;
            for (d, &q) in dst.iter_mut().zip(&self.q[p]) {
                *d = decode(o[a], q, s[a]);
            }
        }
        let mut inner = self.child_base;
        let mut tri = self.tri_base;
        for i in 0..WIDTH {
            if self.inner >> i & 1 == 1 {
                w.child[i] = inner;
                inner += 1;
            } else if self.count[i] > 0 {
                w.child[i] = tri;
                w.count[i] = self.count[i] as u32;
                tri += self.count[i] as u32;
            }
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantized_planes_hold_the_true_ones() {
        let cases = [
            (0.0f32, 1.0f32, 0.3f32, 0.7f32),
            (-5.0, 5.0, -5.0, 5.0),
            (1000.0, 1000.001, 1000.0004, 1000.0007),
            (-1e-30, 1e-30, 0.0, 1e-31),
            (3.0, 3.0, 3.0, 3.0),
        ];
        for (lo, hi, a, b) in cases {
            let e = exponent(lo, hi);
            let s = step(e);
            let (ql, qh) = (quantize_lo(lo, a, s), quantize_hi(lo, b, s));
            assert!(decode(lo, ql, s) <= a, "{lo} {hi} {a}");
            assert!(decode(lo, qh, s) >= b, "{lo} {hi} {b}");
            assert!(decode(lo, 255, s) >= hi);
        }
    }

    #[test]
    fn steps_are_powers_of_two() {
        assert_eq!(step(0), 1.0);
        assert_eq!(step(-3), 0.125);
        assert_eq!(step(10), 1024.0);
        assert_eq!(size_of::<QNode>(), 80);
    }
}
