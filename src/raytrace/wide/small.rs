//! The exact SAH split of a short range (at most [`SMALL`] primitives):
//! every position in (doubled centroid, id) order along each axis is
//! tried.
//!
//! The three orders are sorted once per range that comes from a binned
//! split; a range cut by an exact split hands its children their orders
//! ([`child_orders`]): the parent's order along each axis with the other
//! side's primitives left out. The key order is total (ids break ties),
//! so a subsequence of it is the sorted order of its elements: the
//! children's orders, costs and choices are the same as if each child
//! sorted its own.

use super::prim::{Aabb, Prim};

/// Ranges of at most this many primitives are split exactly.
pub const SMALL: usize = 16;

/// A short range's indices in key order along each axis (the first `n`
/// entries of each row).
pub type Orders = [[u8; SMALL]; 3];

/// The (doubled centroid, id) order along axis `a` as one integer: the
/// float's bits made monotonic (negatives flipped), then the id.
#[inline]
fn order_key(p: &Prim, a: usize) -> u64 {
    let c = (p.lo[a] + p.hi[a]).to_bits();
    let mono = if c & 0x8000_0000 != 0 {
        !c
    } else {
        c | 0x8000_0000
    };
    ((mono as u64) << 32) | p.id() as u64
}

/// The indices of `prims` (at most [`SMALL`], with distinct ids, as the
/// builder's are: one record per triangle) in key order along each axis.
/// Each primitive's place is its rank, the number of smaller keys (ids
/// distinct, keys are): n² comparisons without a branch on their
/// outcome, where an insertion sort mispredicts about once per element.
pub fn orders_of(prims: &[Prim]) -> Orders {
    let n = prims.len().min(SMALL);
    let mut orders = [[0u8; SMALL]; 3];
    for (a, order) in orders.iter_mut().enumerate() {
        let mut keys = [0u64; SMALL];
        for (k, p) in keys.iter_mut().zip(prims) {
            *k = order_key(p, a);
        }
        let keys = &keys[..n];
        for (i, &key) in keys.iter().enumerate() {
            let mut before = 0usize;
            for &k in keys {
                before += (k < key) as usize;
            }
            order[before & (SMALL - 1)] = i as u8;
        }
    }
    debug_assert!(orders.iter().all(|o| {
        let mut seen = [false; SMALL];
        o[..n]
            .iter()
            .all(|&i| !std::mem::replace(&mut seen[i as usize], true))
    }));
    orders
}

/// The cheapest exact split of `prims` (2 to [`SMALL`] of them, in
/// `orders`): (Σ half-area · count over both sides, axis, primitives on
/// the left); ties to the lower axis and position.
pub fn best(prims: &[Prim], orders: &Orders) -> Option<(f32, usize, usize)> {
    let n = prims.len();
    if n < 2 {
        return None;
    }
    // The sweeps of the three axes side by side (three independent
    // chains of box growth instead of one), then the costs read in
    // (axis, position) order: the same arithmetic and the same choice
    // as one axis after the other.
    let mut right_cost = [[0.0f32; SMALL]; 3];
    let mut acc = [Aabb::EMPTY; 3];
    for k in (1..n).rev() {
        let w = (n - k) as f32;
        for a in 0..3 {
            let p = &prims[orders[a][k] as usize];
            acc[a].grow(p.lo3(), p.hi3());
            right_cost[a][k] = acc[a].half_area() * w;
        }
    }
    let mut costs = [[0.0f32; SMALL]; 3];
    let mut acc = [Aabb::EMPTY; 3];
    for k in 0..n - 1 {
        let w = (k + 1) as f32;
        for a in 0..3 {
            let p = &prims[orders[a][k] as usize];
            acc[a].grow(p.lo3(), p.hi3());
            costs[a][k] = acc[a].half_area() * w + right_cost[a][k + 1];
        }
    }
    let mut best: Option<(f32, usize, usize)> = None;
    for (a, costs) in costs.iter().enumerate() {
        for (k, &cost) in costs[..n - 1].iter().enumerate() {
            if best.is_none_or(|b| cost < b.0) {
                best = Some((cost, a, k + 1));
            }
        }
    }
    best
}

/// Reorders `prims` into `order` (the first `prims.len()` entries).
pub fn reorder(prims: &mut [Prim], order: &[u8; SMALL]) {
    let n = prims.len();
    let mut sorted = [prims[0]; SMALL];
    for (i, &o) in order[..n].iter().enumerate() {
        sorted[i] = prims[o as usize];
    }
    prims.copy_from_slice(&sorted[..n]);
}

/// The orders of the two sides of a range of `n` primitives cut after
/// the first `left` of `orders[axis]` (and reordered so, [`reorder`]):
/// each side's positions, relative to its own start, in the order the
/// parent had them along each axis.
pub fn child_orders(orders: &Orders, axis: usize, left: usize, n: usize) -> (Orders, Orders) {
    // New position of each old index.
    let mut pos = [0u8; SMALL];
    for (new, &old) in orders[axis][..n].iter().enumerate() {
        pos[old as usize & (SMALL - 1)] = new as u8;
    }
    let mut l = [[0u8; SMALL]; 3];
    let mut r = [[0u8; SMALL]; 3];
    for a in 0..3 {
        if a == axis {
            // Along the cut's axis both sides are in order already.
            for k in 0..SMALL {
                l[a][k] = k as u8;
                r[a][k] = k as u8;
            }
            continue;
        }
        // Both rows written at every step, the one the primitive belongs
        // to advanced (no branch on the side).
        let (mut i, mut j) = (0usize, 0usize);
        for &old in &orders[a][..n] {
            let p = pos[old as usize & (SMALL - 1)] as usize;
            let is_l = p < left;
            l[a][i & (SMALL - 1)] = p as u8;
            r[a][j & (SMALL - 1)] = p.wrapping_sub(left) as u8;
            i += is_l as usize;
            j += !is_l as usize;
        }
    }
    (l, r)
}

/// A floor of Σ half-area · count over both sides of any split of
/// `prims`: each primitive's box lies in its side's box, so the sum of
/// their own half areas (`None` when not finite).
pub fn cost_floor(prims: &[Prim]) -> Option<f32> {
    let s: f32 = prims
        .iter()
        .map(|p| {
            Aabb {
                lo: p.lo3(),
                hi: p.hi3(),
            }
            .half_area()
        })
        .sum();
    s.is_finite().then_some(s)
}

/// Whether no split of `prims` (whose boxes' union is `b`) can cost less
/// than a leaf when a split costs `c_split` (the builder's test for a
/// split: `c_split + cost / area(b) < n`), by [`cost_floor`]: then the
/// builder makes the leaf without looking for the best split, and it is
/// the decision the best split would give. The margin (1e-4, relative) is far above
/// the rounding of the floor and of a split's cost (a few ulps over at
/// most [`SMALL`] terms; half areas grow with the box in floats too), so
/// that no split whose computed cost beats the leaf's is passed over.
pub fn no_split_pays(prims: &[Prim], b: &Aabb, c_split: f32) -> bool {
    let a = b.half_area();
    match cost_floor(prims) {
        Some(f) if a > 0.0 && a.is_finite() => {
            c_split + (f / a) * (1.0 - 1e-4) >= prims.len() as f32
        }
        _ => false,
    }
}

#[cfg(test)]
#[path = "small_tests.rs"]
mod tests;
