//! What a wide tree costs: its SAH cost and its shape, so that a faster
//! build that makes a worse tree shows.
//!
//! The SAH cost is the expected work of a random ray that hits the root
//! box (rays uniformly distributed in direction and position, so the
//! chance of entering a box is its surface area over the root's):
//!
//! `SAH = Σ_inner nodes C_NODE · A(node) / A(root) + Σ_leaves C_TRI · n · A(leaf) / A(root)`
//!
//! with [`C_NODE`] = 1 (one 8-wide node test) and [`C_TRI`] = 1 (one
//! triangle test), A the surface area of the box the parent stores for
//! the node (the root's box is the union of its children's), n the
//! triangles of the leaf. Boxes are taken as stored, padded.

use super::{EMPTY, WIDTH, WideNode};

/// SAH cost of visiting one wide node.
pub const C_NODE: f64 = 1.0;
/// SAH cost of one triangle test.
pub const C_TRI: f64 = 1.0;

/// The shape and cost of a wide tree.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TreeStats {
    /// Wide nodes.
    pub nodes: usize,
    /// Leaves.
    pub leaves: usize,
    /// Triangle references in leaves.
    pub leaf_tris: usize,
    /// Deepest wide level (the root is level 1).
    pub depth: usize,
    /// Mean used child slots per node.
    pub mean_children: f64,
    /// SAH cost (module doc).
    pub sah: f64,
}

fn area(n: &WideNode, s: usize) -> f64 {
    let dx = (n.max_x[s] - n.min_x[s]).max(0.0) as f64;
    let dy = (n.max_y[s] - n.min_y[s]).max(0.0) as f64;
    let dz = (n.max_z[s] - n.min_z[s]).max(0.0) as f64;
    2.0 * (dx * dy + dy * dz + dz * dx)
}

fn root_area(n: &WideNode) -> f64 {
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for s in 0..WIDTH {
        if n.child[s] == EMPTY {
            continue;
        }
        lo = [
            lo[0].min(n.min_x[s]),
            lo[1].min(n.min_y[s]),
            lo[2].min(n.min_z[s]),
        ];
        hi = [
            hi[0].max(n.max_x[s]),
            hi[1].max(n.max_y[s]),
            hi[2].max(n.max_z[s]),
        ];
    }
    let d: Vec<f64> = (0..3).map(|a| (hi[a] - lo[a]).max(0.0) as f64).collect();
    2.0 * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0])
}

/// Measures the tree `nodes` (root first).
pub fn stats(nodes: &[WideNode]) -> TreeStats {
    let mut st = TreeStats {
        nodes: nodes.len(),
        ..TreeStats::default()
    };
    let Some(root) = nodes.first() else {
        return st;
    };
    let ra = root_area(root);
    // A root of zero area (all triangles in one point): count visits only.
    let rel = |a: f64| if ra > 0.0 { a / ra } else { 1.0 };
    let mut used = 0usize;
    let mut sah = C_NODE;
    // (node, depth)
    let mut work = vec![(0u32, 1usize)];
    while let Some((i, depth)) = work.pop() {
        st.depth = st.depth.max(depth);
        let n = &nodes[i as usize];
        for s in 0..WIDTH {
            if n.child[s] == EMPTY {
                continue;
            }
            used += 1;
            let a = rel(area(n, s));
            if n.count[s] > 0 {
                st.leaves += 1;
                st.leaf_tris += n.count[s] as usize;
                sah += C_TRI * n.count[s] as f64 * a;
            } else {
                sah += C_NODE * a;
                work.push((n.child[s], depth + 1));
            }
        }
    }
    st.sah = sah;
    st.mean_children = used as f64 / nodes.len() as f64;
    st
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slot(n: &mut WideNode, s: usize, lo: [f32; 3], hi: [f32; 3], child: u32, count: u32) {
        n.min_x[s] = lo[0];
        n.min_y[s] = lo[1];
        n.min_z[s] = lo[2];
        n.max_x[s] = hi[0];
        n.max_y[s] = hi[1];
        n.max_z[s] = hi[2];
        n.child[s] = child;
        n.count[s] = count;
    }

    /// Root: a unit cube leaf of 2 triangles and a node (half the cube's
    /// x extent) holding one leaf of 3 triangles (a quarter).
    #[test]
    fn known_answer() {
        let mut root = WideNode::empty();
        slot(&mut root, 0, [0.0; 3], [1.0; 3], 0, 2);
        slot(&mut root, 1, [0.0; 3], [0.5, 1.0, 1.0], 1, 0);
        let mut inner = WideNode::empty();
        slot(&mut inner, 0, [0.0; 3], [0.25, 1.0, 1.0], 2, 3);
        let st = stats(&[root, inner]);
        // Areas relative to the cube's 6: 1, (0.5+1+0.5)·2/6 = 2/3,
        // (0.25+1+0.25)·2/6 = 1/2.
        let expect = 1.0 + 2.0 * 1.0 + 2.0 / 3.0 + 3.0 * 0.5;
        assert!((st.sah - expect).abs() < 1e-9, "{} vs {expect}", st.sah);
        assert_eq!((st.nodes, st.leaves, st.leaf_tris, st.depth), (2, 2, 5, 2));
        assert_eq!(st.mean_children, 1.5);
    }
}
