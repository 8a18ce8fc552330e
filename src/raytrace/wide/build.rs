//! glint's own BVH builder: top-down binned SAH straight to 8-wide nodes.
//!
//! A wide node starts as one range of primitives; the range of largest
//! surface area that the SAH says to split is split in two (the best of
//! [`BINS`](super::bins::BINS) binned planes per axis) until there are
//! eight children or none is worth splitting, which is the greedy collapse
//! of the binary SAH tree done on the fly, without storing that tree. A
//! range is split when it has more than `max_leaf` triangles or when the
//! split pays, `c + (A_l·n_l + A_r·n_r) / A < n` (costs relative to one
//! triangle test), where the cost `c` of a split is `c_split` while the
//! node has free slots and `c_node` (a new wide node) for a child that
//! would have to become a node of its own.
//!
//! Degenerate input stays O(n log n): when the centroids of a range do not
//! spread over two bins (coincident triangles, identical cubes) it is cut
//! into the halves of its present order, and below `max_sah_depth` binary
//! levels every range is cut that way, so no sequence of lopsided SAH
//! splits can make the build quadratic.
//!
//! Determinism: every decision is a function of the range's primitives
//! only (ties to the lower axis and bin; bounds found in parallel merge
//! with min/max; samples at fixed positions; long ranges are partitioned
//! on several threads in blocks at fixed positions, `parpart.rs`), and
//! the nodes are laid out in depth-first
//! preorder whether a subtree was built by this thread or another, so the
//! tree is the same bytes for any thread count.

use std::sync::Mutex;

use rayon::prelude::*;

use super::bins::{self, Aabb, Bounds, Prim};
use super::pieces::{Arena, Piece, join};
use super::{WIDTH, WideNode, pad_box};

/// Subtrees of at least this many primitives are built as rayon tasks.
const PAR_SUBTREE: usize = 1 << 14;

/// The ranges partitioned on several threads: those of at least an
/// eighth of all primitives (the top binary levels, split before there
/// are subtrees for every thread to build; below, the threads are busy
/// with subtrees and the parallel partition's extra swaps would only add
/// work), and of at least `parpart::PAR_PART`. A function of the
/// primitive count alone, so the tree does not depend on the thread count.
fn par_partition_min(n: usize) -> usize {
    (n / 8).max(super::parpart::PAR_PART)
}

/// The builder's parameters. Costs are relative to one triangle test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// SAH cost of a split that stays inside the wide node being filled
    /// (one more child box, tested with the others anyway).
    pub c_split: f32,
    /// SAH cost of opening a new wide node for a child.
    pub c_node: f32,
    /// Most triangles in a leaf (larger ranges are always split).
    pub max_leaf: usize,
    /// Below this many binary levels every split is a halving.
    pub max_sah_depth: u32,
}

impl Default for Options {
    fn default() -> Self {
        // Tuned on the primary-ray benchmark (1M triangles, 1024²): the
        // packet kernel projects all eight boxes of a node, so full nodes
        // and leaves of about four triangles trace fastest.
        Options {
            c_split: 2.0,
            c_node: 4.0,
            max_leaf: 8,
            max_sah_depth: 48,
        }
    }
}

/// Counters of one build, for tests and reports.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// Primitives visited by binning and partitioning, summed over every
    /// split: the work of the build (O(n log n) for any input).
    pub work: u64,
    /// Binary splits made.
    pub splits: u64,
    /// Of which halvings (coincident centroids or too deep).
    pub halvings: u64,
    /// Deepest binary level reached.
    pub max_depth: u32,
}

impl Counters {
    fn add(&mut self, o: &Counters) {
        self.work += o.work;
        self.splits += o.splits;
        self.halvings += o.halvings;
        self.max_depth = self.max_depth.max(o.max_depth);
    }
}

/// What the builder makes: the wide nodes (root first) and the triangle
/// ids in leaf order (leaves index this order).
#[derive(Debug, Clone)]
pub struct Built {
    /// Wide nodes in depth-first preorder; node 0 is the root.
    pub nodes: Vec<WideNode>,
    /// Triangle id of each position of the leaf order.
    pub order: Vec<u32>,
    /// Counters of the build.
    pub counters: Counters,
}

/// One child in the making: a range of `prims` and what is known of it.
#[derive(Debug, Clone, Copy)]
struct Cand {
    start: usize,
    len: usize,
    b: Bounds,
    depth: u32,
    /// The leaf decision has been made: this range is a leaf.
    leaf: bool,
    /// Its best split, once computed (`Some(None)`: none possible).
    best: Option<Option<bins::Split>>,
    /// Its orders along each axis when a short range's exact split made
    /// it (`small.rs`), so that its own exact split need not sort.
    sorted: Option<bins::Orders>,
}

/// Builds the tree over `prims` (reordered in place into leaf order).
pub fn build(mut prims: Vec<Prim>, opt: &Options) -> Built {
    let mut counters = Counters::default();
    if prims.is_empty() {
        return Built {
            nodes: Vec::new(),
            order: Vec::new(),
            counters,
        };
    }
    let b = Bounds::of(&prims);
    let root = Cand {
        start: 0,
        len: prims.len(),
        b,
        depth: 0,
        leaf: false,
        best: None,
        sorted: None,
    };
    // Every subtree of at least PAR_SUBTREE primitives has its inner
    // children built as rayon tasks, each below that size into the arena
    // (in the order the tasks finish); the pieces are joined in preorder
    // once the primitives are gone: their 32 bytes each are freed before
    // the nodes are copied, so the copy does not raise the build's peak.
    // About one node per 14 to 25 triangles with the default options
    // (25 on the 1M-triangle benchmark mesh, 14 on the 4M one): room for
    // one per 12, so that the arena is not grown (a copy of all its
    // nodes, under its lock, into memory not advised for huge pages: at
    // 4M triangles the room for one per 20 was grown twice, 115 MB
    // copied). Room only: pages never written are never resident.
    let arena = Arena(Mutex::new(crate::huge::vec_with_capacity(
        prims.len() / 12 + 1,
    )));
    let par_min = par_partition_min(prims.len());
    let part = piece(
        &mut prims,
        0,
        root,
        opt,
        par_min,
        &arena,
        &mut Vec::new(),
        &mut counters,
    );
    let mut order = crate::huge::vec_with_capacity(prims.len());
    order.par_extend(prims.par_iter().map(Prim::id));
    drop(prims);
    let arena = arena.0.into_inner().unwrap_or_else(|e| e.into_inner());
    let nodes = join(part, &arena);
    drop(arena);
    Built {
        nodes,
        order,
        counters,
    }
}

/// What the SAH says to do with a candidate.
enum Decision {
    Leaf,
    Sah(bins::Split),
    Halve,
}

/// The leaf-or-split decision for `c`, whose primitives are `prims`, when
/// a split costs `c_split`. A range that may be a leaf is made one
/// without a split search when a floor of every split's cost already
/// says that none pays ([`no_split_pays`](super::small::no_split_pays)):
/// the decision the search would give, for less work.
fn decide(prims: &[Prim], c: &mut Cand, c_split: f32, opt: &Options, k: &mut Counters) -> Decision {
    let n = c.len;
    // A split costs c_split plus a positive term, so it never beats the
    // leaf's n when n <= c_split.
    if n <= 1 || (n as f32 <= c_split && n <= opt.max_leaf) {
        return Decision::Leaf;
    }
    if c.depth >= opt.max_sah_depth {
        return if n <= opt.max_leaf {
            Decision::Leaf
        } else {
            Decision::Halve
        };
    }
    if n <= opt.max_leaf
        && c.best.is_none()
        && super::small::no_split_pays(prims, &c.b.geo, c_split)
    {
        return Decision::Leaf;
    }
    let best = *c.best.get_or_insert_with(|| {
        k.work += n as u64;
        bins::best_split_with(prims, &c.b, c.sorted.as_ref())
    });
    match best {
        Some(s) => {
            let split_cost = c_split + s.cost / c.b.geo.half_area();
            // A flat or degenerate box (area 0, cost NaN) never pays.
            if n <= opt.max_leaf && (split_cost >= n as f32 || split_cost.is_nan()) {
                Decision::Leaf
            } else {
                Decision::Sah(s)
            }
        }
        None if n <= opt.max_leaf => Decision::Leaf,
        None => Decision::Halve,
    }
}

/// Carries out a split decision on `c`: its two halves (partitioned on
/// several threads when `par`).
fn split(prims: &mut [Prim], c: &Cand, how: Decision, par: bool, k: &mut Counters) -> (Cand, Cand) {
    let n = c.len;
    k.splits += 1;
    k.work += n as u64;
    let (bl, br, nl, orders) = match how {
        Decision::Sah(s) => {
            let (l, r, nl) = bins::partition(prims, &s, par);
            (l, r, nl, bins::child_orders(&s, n))
        }
        _ => {
            k.halvings += 1;
            let (l, r) = bins::halves(prims);
            (l, r, n / 2, None)
        }
    };
    let depth = c.depth + 1;
    k.max_depth = k.max_depth.max(depth);
    let side = |start, len, b, sorted| Cand {
        start,
        len,
        b,
        depth,
        leaf: false,
        best: None,
        sorted,
    };
    (
        side(c.start, nl, bl, orders.and_then(|o| o.0)),
        side(c.start + nl, n - nl, br, orders.and_then(|o| o.1)),
    )
}

/// Chooses the children of the wide node over `root` (at most
/// [`WIDTH`]), splitting the widest candidate that is worth it first;
/// ranges of at least `par_min` are partitioned on several threads.
fn children(
    prims: &mut [Prim],
    base: usize,
    root: &Cand,
    opt: &Options,
    par_min: usize,
    k: &mut Counters,
) -> Vec<Cand> {
    // The candidates in the order they were made (`pool`, never moved)
    // and their half areas; `slot` lists them in child order (a split's
    // right side right after its left one).
    let mut pool = Vec::with_capacity(WIDTH);
    let mut area = [0.0f32; WIDTH];
    let mut slot = [0u8; WIDTH];
    let mut used = 1;
    area[0] = root.b.geo.half_area();
    pool.push(*root);
    let range = |c: &Cand| c.start - base..c.start - base + c.len;
    while used < WIDTH {
        // Largest area first; equal areas to the earlier child.
        let mut pick: Option<usize> = None;
        for s in 0..used {
            let i = slot[s] as usize;
            let wider = |p: usize| area[i].total_cmp(&area[slot[p] as usize]).is_gt();
            if !pool[i].leaf && pick.is_none_or(wider) {
                pick = Some(s);
            }
        }
        let Some(s) = pick else { break };
        let i = slot[s] as usize;
        let c = &mut pool[i];
        let p = &mut prims[range(c)];
        match decide(p, c, opt.c_split, opt, k) {
            Decision::Leaf => c.leaf = true,
            how => {
                let (l, r) = split(p, c, how, c.len >= par_min, k);
                let j = pool.len();
                (area[i], area[j]) = (l.b.geo.half_area(), r.b.geo.half_area());
                pool[i] = l;
                pool.push(r);
                slot.copy_within(s + 1..used, s + 2);
                slot[s + 1] = j as u8;
                used += 1;
            }
        }
    }
    // Small children not yet decided: decide now, so that no child
    // becomes a node holding one leaf.
    for c in pool.iter_mut() {
        if !c.leaf && c.len <= opt.max_leaf {
            let r = range(c);
            let d = decide(&prims[r], c, opt.c_node, opt, k);
            c.leaf = matches!(d, Decision::Leaf);
        }
    }
    slot[..used].iter().map(|&i| pool[i as usize]).collect()
}

/// Builds the subtree of `root` (whose primitives are `prims`, starting at
/// global position `base`): when one of its inner children has at least
/// [`PAR_SUBTREE`] primitives, each inner child is a rayon task, else the
/// whole subtree is built here (into `scratch`, then the arena).
#[allow(clippy::too_many_arguments)]
fn piece(
    prims: &mut [Prim],
    base: usize,
    root: Cand,
    opt: &Options,
    par_min: usize,
    arena: &Arena,
    scratch: &mut Vec<WideNode>,
    k: &mut Counters,
) -> Piece {
    let kids = children(prims, base, &root, opt, par_min, k);
    let inner: Vec<usize> = (0..kids.len()).filter(|&i| !kids[i].leaf).collect();
    if !inner.iter().any(|&i| kids[i].len >= PAR_SUBTREE) {
        scratch.clear();
        subtree_of(prims, base, kids, opt, scratch, k);
        let start = arena.put(scratch);
        return Piece::Nodes {
            start,
            len: scratch.len(),
        };
    }
    let node = node_of(&kids);
    let parts = cut(prims, base, &kids, &inner);
    let built: Vec<(Piece, Counters)> = parts
        .into_par_iter()
        .map_init(Vec::new, |scratch, (p, c)| {
            let mut kk = Counters::default();
            (
                piece(p, c.start, c, opt, par_min, arena, scratch, &mut kk),
                kk,
            )
        })
        .collect();
    let mut pieces = Vec::with_capacity(inner.len());
    for (i, (p, kk)) in inner.into_iter().zip(built) {
        k.add(&kk);
        pieces.push((i, p));
    }
    Piece::Node(Box::new(node), pieces)
}

/// `prims` (starting at global position `base`) cut into the disjoint
/// ranges of the children `inner` of `kids`, each with its candidate.
fn cut<'a>(
    prims: &'a mut [Prim],
    base: usize,
    kids: &[Cand],
    inner: &[usize],
) -> Vec<(&'a mut [Prim], Cand)> {
    let mut parts: Vec<(&mut [Prim], Cand)> = Vec::with_capacity(inner.len());
    let mut rest: &mut [Prim] = prims;
    let mut at = base;
    for &i in inner {
        let c = kids[i];
        let (_, tail) = std::mem::take(&mut rest).split_at_mut(c.start - at);
        let (mine, tail) = tail.split_at_mut(c.len);
        parts.push((mine, c));
        rest = tail;
        at = c.start + c.len;
    }
    parts
}

/// Appends to `out`, in preorder, the subtree whose root's children
/// `kids` (over `prims`, starting at global position `base`) are chosen;
/// inner children's indices are relative to `out`'s start.
fn subtree_of(
    prims: &mut [Prim],
    base: usize,
    kids: Vec<Cand>,
    opt: &Options,
    out: &mut Vec<WideNode>,
    k: &mut Counters,
) {
    let here = out.len();
    out.push(node_of(&kids));
    for (i, c) in kids.iter().enumerate() {
        if c.leaf {
            continue;
        }
        out[here].child[i] = out.len() as u32;
        let p = &mut prims[c.start - base..c.start - base + c.len];
        let grand = children(p, c.start, c, opt, usize::MAX, k);
        subtree_of(p, c.start, grand, opt, out, k);
    }
}

/// The wide node over `kids`: padded boxes, leaves' ranges; inner
/// children's indices are filled in by the caller.
fn node_of(kids: &[Cand]) -> WideNode {
    let mut n = WideNode::empty();
    for (s, c) in kids.iter().enumerate() {
        let Aabb { lo, hi } = pad_box(c.b.geo);
        n.min_x[s] = lo.x;
        n.min_y[s] = lo.y;
        n.min_z[s] = lo.z;
        n.max_x[s] = hi.x;
        n.max_y[s] = hi.y;
        n.max_z[s] = hi.z;
        if c.leaf {
            n.child[s] = c.start as u32;
            n.count[s] = c.len as u32;
        } else {
            // Placeholder until the child's index is known.
            n.child[s] = 0;
        }
    }
    n
}
