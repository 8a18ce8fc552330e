//! The 8-wide BVH that every traversal reads, with the children's boxes
//! stored structure-of-arrays so that one node tests all eight at once.
//!
//! Two ways make it:
//! - [`build`]: glint's own binned-SAH builder, straight to wide nodes
//!   (the default);
//! - [`collapse`] of an obvhs BVH2: the usual greedy collapse. Starting
//!   from a BVH2 node's two children, the inner child of largest surface
//!   area is replaced by its own two children until there are eight or
//!   only leaves remain. Leaves keep obvhs' triangle ranges (in leaf
//!   order), so the wide tree has the same leaves as the BVH2 and only
//!   fewer, wider inner nodes.
//!
//! [`ray`] traces single rays through it (closest hit and any hit),
//! [`occlude`] packets of shadow rays (any hit per lane),
//! [`cost`] measures it (SAH cost, node and leaf counts, bytes);
//! [`compact`] is its 80-byte-node, 4-byte-triangle form.

pub mod bins;
pub mod build;
pub mod compact;
pub mod cost;
pub mod occlude;
mod parpart;
mod pieces;
pub mod prim;
pub mod ray;
pub mod small;

use glam::Vec3A;
use obvhs::bvh2::Bvh2;

use bins::Aabb;

/// Children per node.
pub const WIDTH: usize = 8;

/// Child slot value of an empty slot.
pub const EMPTY: u32 = u32::MAX;

/// One node: up to eight children's boxes (structure of arrays), and for
/// each child either an inner node index (`count == 0`) or a leaf's
/// triangle range `first .. first + count`.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub struct WideNode {
    /// Box minimum x of each child.
    pub min_x: [f32; WIDTH],
    /// Box minimum y of each child.
    pub min_y: [f32; WIDTH],
    /// Box minimum z of each child.
    pub min_z: [f32; WIDTH],
    /// Box maximum x of each child.
    pub max_x: [f32; WIDTH],
    /// Box maximum y of each child.
    pub max_y: [f32; WIDTH],
    /// Box maximum z of each child.
    pub max_z: [f32; WIDTH],
    /// Inner node index, first triangle of a leaf, or [`EMPTY`].
    pub child: [u32; WIDTH],
    /// Triangles of a leaf child; 0 for an inner child or an empty slot.
    pub count: [u32; WIDTH],
}

impl WideNode {
    /// A node with every slot empty.
    pub fn empty() -> Self {
        WideNode {
            min_x: [0.0; WIDTH],
            min_y: [0.0; WIDTH],
            min_z: [0.0; WIDTH],
            max_x: [0.0; WIDTH],
            max_y: [0.0; WIDTH],
            max_z: [0.0; WIDTH],
            child: [EMPTY; WIDTH],
            count: [0; WIDTH],
        }
    }
}

/// Grows a tight box by a margin far above the rounding of a slab test or
/// of the packet kernel's projection, so that a ray that Möller–Trumbore
/// finds on a triangle's edge lying in a face of the box is not culled by
/// that rounding. Only makes the culling more conservative.
#[inline]
pub fn pad_box(b: Aabb) -> Aabb {
    let (lo, hi) = (b.lo, b.hi);
    let pad = (hi - lo).max_element() * 1e-5 + lo.abs().max(hi.abs()).max_element() * 4e-6;
    Aabb {
        lo: lo - Vec3A::splat(pad),
        hi: hi + Vec3A::splat(pad),
    }
}

/// Surface-area measure of a BVH2 node's box (half the area).
fn half_area(tree: &Bvh2, n: u32) -> f32 {
    let b = &tree.nodes[n as usize].aabb;
    let d = b.max - b.min;
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// Collapses `tree` (whose leaves index triangles directly) into wide
/// nodes; node 0 is the root. Empty for an empty tree.
pub fn collapse(tree: &Bvh2) -> Vec<WideNode> {
    let mut out: Vec<WideNode> = Vec::new();
    if tree.nodes.is_empty() {
        return out;
    }
    out.reserve(tree.nodes.len() / 6 + 1);
    // (BVH2 node, wide node to create for it, parent slot to point at it).
    let mut work: Vec<(u32, Option<(usize, usize)>)> = vec![(0, None)];
    while let Some((n2, parent)) = work.pop() {
        let here = out.len();
        out.push(WideNode::empty());
        if let Some((p, slot)) = parent {
            out[p].child[slot] = here as u32;
        }
        let root = &tree.nodes[n2 as usize];
        let mut kids: Vec<u32> = if root.prim_count > 0 {
            // A leaf root (a tiny scene): one leaf child.
            vec![n2]
        } else {
            vec![root.first_index, root.first_index + 1]
        };
        while kids.len() < WIDTH {
            let best = kids
                .iter()
                .enumerate()
                .filter(|&(_, &k)| tree.nodes[k as usize].prim_count == 0)
                .max_by(|a, b| half_area(tree, *a.1).total_cmp(&half_area(tree, *b.1)));
            let Some((i, &k)) = best else { break };
            let first = tree.nodes[k as usize].first_index;
            kids[i] = first;
            kids.push(first + 1);
        }
        let node = &mut out[here];
        for (slot, &k) in kids.iter().enumerate() {
            let c = &tree.nodes[k as usize];
            node.min_x[slot] = c.aabb.min.x;
            node.min_y[slot] = c.aabb.min.y;
            node.min_z[slot] = c.aabb.min.z;
            node.max_x[slot] = c.aabb.max.x;
            node.max_y[slot] = c.aabb.max.y;
            node.max_z[slot] = c.aabb.max.z;
            if c.prim_count > 0 {
                node.child[slot] = c.first_index;
                node.count[slot] = c.prim_count;
            }
        }
        // Inner children: visit in reverse so that the first is laid out
        // right after its parent.
        for (slot, &k) in kids.iter().enumerate().rev() {
            if tree.nodes[k as usize].prim_count == 0 {
                work.push((k, Some((here, slot))));
            }
        }
    }
    out.shrink_to_fit();
    out
}
