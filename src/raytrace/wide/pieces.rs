//! The subtrees that the builder's tasks make (`build.rs`), and their
//! joining into one vector of nodes in depth-first preorder.
//!
//! Each task stores the subtree it built in one shared [`Arena`], in the
//! order the tasks finish; a [`Piece`] says where. Once every task is
//! done the pieces' places in preorder follow from their lengths, and
//! the nodes are copied there on several threads, so the joined tree is
//! the same bytes whatever the thread count and the finishing order.

use std::sync::Mutex;

use rayon::prelude::*;

use super::{EMPTY, WIDTH, WideNode};

/// `n` with its inner children's indices moved by `off`.
fn offset_children(mut n: WideNode, off: u32) -> WideNode {
    for s in 0..WIDTH {
        if n.count[s] == 0 && n.child[s] != EMPTY {
            n.child[s] += off;
        }
    }
    n
}

/// A subtree in the making: the nodes of a subtree built by one task (in
/// preorder, inner children's indices relative to its first node; at
/// `start..start + len` of the [`Arena`]), or a wide node whose inner
/// children (slot, piece) were built by tasks of their own.
pub(super) enum Piece {
    Nodes { start: usize, len: usize },
    Node(Box<WideNode>, Vec<(usize, Piece)>),
}

/// Where the tasks put the subtrees they built, one after the other in
/// the order they finish: one allocation, freed whole once the pieces
/// are joined (many small vectors, freed, would stay in the allocator's
/// arenas and add to the resident peak of the triangle table that
/// follows).
pub(super) struct Arena(pub(super) Mutex<Vec<WideNode>>);

impl Arena {
    /// Stores `nodes`; returns where they start.
    pub(super) fn put(&self, nodes: &[WideNode]) -> usize {
        let mut a = self.0.lock().unwrap_or_else(|e| e.into_inner());
        let start = a.len();
        if a.capacity() - start < nodes.len() {
            // Grow by a quarter, not double: the arena is the build's
            // largest vector after the primitives.
            let more = nodes.len().max(a.capacity() / 4);
            a.reserve_exact(more);
        }
        a.extend_from_slice(nodes);
        start
    }
}

impl Piece {
    /// Appends the subtree's runs to `segs` in preorder, the first at
    /// position `*at` of the joined tree; advances `*at` past it.
    fn plan(self, at: &mut usize, segs: &mut Vec<Seg>) {
        match self {
            Piece::Nodes { start, len } => {
                segs.push(Seg {
                    at: *at,
                    from: Source::Arena(start),
                });
                *at += len;
            }
            Piece::Node(mut n, kids) => {
                let here = segs.len();
                // Its node goes in once its children's places are known.
                segs.push(Seg {
                    at: *at,
                    from: Source::Arena(0),
                });
                *at += 1;
                for (i, p) in kids {
                    n.child[i] = *at as u32;
                    p.plan(at, segs);
                }
                segs[here].from = Source::Node(n);
            }
        }
    }
}

/// A run of the joined tree, from position `at` on.
struct Seg {
    at: usize,
    from: Source,
}

/// Where a [`Seg`]'s nodes come from.
enum Source {
    /// The arena's nodes from this index on (a [`Piece::Nodes`]), their
    /// inner children's indices to be moved by the run's position.
    Arena(usize),
    /// One node (a [`Piece::Node`]'s), its children's indices final.
    Node(Box<WideNode>),
}

/// The pieces of `part` joined in preorder into one vector, written on
/// several threads: the runs' places are known from their lengths, so
/// every node is a function of its position.
pub(super) fn join(part: Piece, arena: &[WideNode]) -> Vec<WideNode> {
    let mut segs = Vec::new();
    let mut total = 0;
    part.plan(&mut total, &mut segs);
    let node = |i: usize| {
        let s = &segs[segs.partition_point(|s| s.at <= i) - 1];
        match &s.from {
            Source::Arena(start) => offset_children(arena[start + i - s.at], s.at as u32),
            Source::Node(n) => **n,
        }
    };
    let mut nodes = crate::huge::vec_with_capacity(total);
    nodes.par_extend((0..total).into_par_iter().map(node));
    nodes
}
