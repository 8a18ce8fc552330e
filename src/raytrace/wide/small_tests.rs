//! Tests of the exact small split (`small.rs`).

use super::*;
use crate::raytrace::wide::prim::tri_at;
use glam::Vec3;

/// A deterministic stream of floats in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// `n` triangles with corners in the unit cube, on a coarse grid so that
/// equal centroids (ties broken by id) are common; ids scattered.
fn range(rng: &mut Lcg, n: usize) -> Vec<Prim> {
    (0..n)
        .map(|i| {
            let mut v = || {
                let g = |r: &mut Lcg| (r.next() * 4.0).floor() * 0.25;
                Vec3::new(g(rng), g(rng), g(rng))
            };
            let c = [v(), v(), v()];
            Prim::new(((i * 37) % 101) as u32, c)
        })
        .collect()
}

fn union(prims: &[Prim]) -> Aabb {
    let mut b = Aabb::EMPTY;
    for p in prims {
        b.grow(p.lo3(), p.hi3());
    }
    b
}

/// Every cut of every axis of random short ranges: the orders handed to
/// the two sides are the orders the sides sort for themselves, so their
/// own exact splits are the same.
#[test]
fn handed_down_orders_are_the_sorted_ones() {
    let mut rng = Lcg(7);
    for n in 2..=SMALL {
        for _ in 0..20 {
            let prims = range(&mut rng, n);
            let orders = orders_of(&prims);
            for axis in 0..3 {
                for left in 1..n {
                    let mut p = prims.clone();
                    reorder(&mut p, &orders[axis]);
                    let (l, r) = child_orders(&orders, axis, left, n);
                    let (pl, pr) = p.split_at(left);
                    let (sl, sr) = (orders_of(pl), orders_of(pr));
                    for a in 0..3 {
                        assert_eq!(l[a][..left], sl[a][..left], "n {n} axis {axis} left {left}");
                        assert_eq!(r[a][..n - left], sr[a][..n - left]);
                    }
                    assert_eq!(best(pl, &l), best(pl, &sl));
                }
            }
        }
    }
}

/// The ranks against a plain sort of the keys (the first `n` of each
/// row a permutation of `0..n`), on random ranges with many equal
/// centroids, and on ranges whose centroids are all equal: then the ids
/// alone give the order.
#[test]
fn ranks_equal_a_plain_sort() {
    let mut rng = Lcg(3);
    for n in 1..=SMALL {
        for _ in 0..50 {
            let prims = range(&mut rng, n);
            let o = orders_of(&prims);
            for (a, row) in o.iter().enumerate() {
                let mut want: Vec<usize> = (0..n).collect();
                want.sort_by_key(|&i| order_key(&prims[i], a));
                let got: Vec<usize> = row[..n].iter().map(|&i| i as usize).collect();
                assert_eq!(got, want, "n {n} axis {a}");
            }
        }
        // Ids n-1, ..., 0 on one spot: reversed.
        let same: Vec<Prim> = (0..n).map(|i| tri_at((n - 1 - i) as u32, 0.5)).collect();
        let o = orders_of(&same);
        for row in &o {
            let want: Vec<u8> = (0..n as u8).rev().collect();
            assert_eq!(row[..n], want[..], "n {n}");
        }
    }
}

/// Sorting by hand: centroids x = 3, 1, 1 (ids 5, 9, 2): ids 2 and 9 tie
/// on x and go by id.
#[test]
fn orders_break_ties_by_id() {
    let prims = [tri_at(5, 3.0), tri_at(9, 1.0), tri_at(2, 1.0)];
    let o = orders_of(&prims);
    assert_eq!(o[0][..3], [2, 1, 0]);
    // All equal along y and z: id order.
    assert_eq!(o[1][..3], [2, 0, 1]);
    assert_eq!(o[2][..3], [2, 0, 1]);
}

/// The floor is below the cost of the best split (so of every split),
/// and when it says no split pays, the builder's test on the best split
/// says a leaf too.
#[test]
fn floor_never_passes_over_a_paying_split() {
    let mut rng = Lcg(11);
    let mut fired = 0;
    for n in 2..=8 {
        for _ in 0..500 {
            let prims = range(&mut rng, n);
            let b = union(&prims);
            let (cost, _, _) = best(&prims, &orders_of(&prims)).unwrap();
            let floor = cost_floor(&prims).unwrap();
            assert!(floor <= cost * (1.0 + 1e-6), "{floor} > {cost}");
            for c in [2.0f32, 4.0] {
                if no_split_pays(&prims, &b, c) {
                    fired += 1;
                    let split_cost = c + cost / b.half_area();
                    assert!(split_cost >= n as f32, "n {n} c {c}: {split_cost}");
                }
            }
        }
    }
    assert!(fired > 100, "{fired}");
}

/// Hand-computed floors: three coincident triangles (each box the
/// union: floor 3·a, and every split costs 3·a, never paying at
/// c_split 2) and three spread along x (0.01 each against a union of
/// half area 0.51: the floor proves nothing).
#[test]
fn floor_by_hand() {
    let same = [tri_at(0, 1.0), tri_at(1, 1.0), tri_at(2, 1.0)];
    let f = cost_floor(&same).unwrap();
    assert!((f - 0.03).abs() < 1e-7, "{f}");
    assert!(no_split_pays(&same, &union(&same), 2.0));
    let spread = [tri_at(0, 0.0), tri_at(1, 1.0), tri_at(2, 5.0)];
    assert!((union(&spread).half_area() - 0.51).abs() < 1e-6);
    assert!(!no_split_pays(&spread, &union(&spread), 2.0));
    // Flat union (area 0): never decided by the floor.
    let line = [Prim::new(0, [Vec3::ZERO, Vec3::X, Vec3::X]); 3];
    assert!(!no_split_pays(&line, &union(&line), 2.0));
}
