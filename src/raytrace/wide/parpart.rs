//! The partition of a long range on several threads, in place (no second
//! array: the build's memory peak does not move).
//!
//! The range is cut into blocks of [`BLOCK`] primitives at fixed
//! positions, and each block is partitioned on its own by the sequential
//! partition, so that block i holds its left primitives, then its right
//! ones. The left side of the whole range is its first `L = Σ left_i`
//! positions: the right primitives lying there and the left ones lying
//! from `L` on are equally many, and the k-th of the first (in position
//! order) trades places with the k-th of the second, in pieces of at most
//! [`BLOCK`] swapped in parallel. Every position is a function of the
//! input alone, whatever the thread count; the sides' bounds are the
//! blocks' merged with min/max in block order, the same as one loop's.

use rayon::prelude::*;

use super::prim::{Bounds, Prim};

/// The shortest range worth partitioning in parallel (the builder
/// chooses which: `build.rs`).
pub(super) const PAR_PART: usize = 1 << 17;

/// Primitives per block (512 KiB of them).
const BLOCK: usize = 1 << 14;

/// Partitions `prims` with `part`, the sequential partition of one block
/// (returning the bounds of both sides and the left one's length), on
/// several threads; the same contract as `part`'s on the whole range, the
/// order within each side aside.
pub(super) fn partition<F>(prims: &mut [Prim], part: F) -> (Bounds, Bounds, usize)
where
    F: Fn(&mut [Prim]) -> (Bounds, Bounds, usize) + Sync,
{
    let n = prims.len();
    let sides: Vec<(Bounds, Bounds, usize)> = prims.par_chunks_mut(BLOCK).map(&part).collect();
    let (mut left, mut right, mut nl) = (Bounds::EMPTY, Bounds::EMPTY, 0);
    for (l, r, k) in &sides {
        left = left.join(*l);
        right = right.join(*r);
        nl += k;
    }
    // Misplaced runs (start, length) in position order: right primitives
    // before `nl`, left ones from `nl` on.
    let (mut wrong_r, mut wrong_l) = (Vec::new(), Vec::new());
    for (i, &(_, _, k)) in sides.iter().enumerate() {
        let s = i * BLOCK;
        let e = (s + BLOCK).min(n);
        let (ls, le) = (s.max(nl), s + k);
        if ls < le {
            wrong_l.push((ls, le - ls));
        }
        let (rs, re) = (s + k, e.min(nl));
        if rs < re {
            wrong_r.push((rs, re - rs));
        }
    }
    // Pair them up in pieces of equal length (at most BLOCK).
    let mut pieces: Vec<(usize, usize, usize)> = Vec::new();
    let (mut a, mut b) = (wrong_r.iter().copied(), wrong_l.iter().copied());
    let (mut ra, mut rb) = (a.next(), b.next());
    while let (Some((sa, la)), Some((sb, lb))) = (ra, rb) {
        let len = la.min(lb).min(BLOCK);
        pieces.push((sa, sb, len));
        ra = if la > len {
            Some((sa + len, la - len))
        } else {
            a.next()
        };
        rb = if lb > len {
            Some((sb + len, lb - len))
        } else {
            b.next()
        };
    }
    debug_assert!(ra.is_none() && rb.is_none(), "unequal misplaced counts");
    let (lo, hi) = prims.split_at_mut(nl);
    let xs = runs(lo, 0, pieces.iter().map(|&(s, _, l)| (s, l)));
    let ys = runs(hi, nl, pieces.iter().map(|&(_, s, l)| (s, l)));
    xs.into_par_iter()
        .zip(ys)
        .for_each(|(x, y)| x.swap_with_slice(y));
    (left, right, nl)
}

/// The runs `(start, length)` of `s` (whose first element is at global
/// position `base`), disjoint and in increasing order, as slices.
fn runs(
    mut s: &mut [Prim],
    mut base: usize,
    runs: impl Iterator<Item = (usize, usize)>,
) -> Vec<&mut [Prim]> {
    let mut out = Vec::new();
    for (start, len) in runs {
        let (_, tail) = std::mem::take(&mut s).split_at_mut(start - base);
        let (run, tail) = tail.split_at_mut(len);
        out.push(run);
        s = tail;
        base = start + len;
    }
    out
}
