//! Tests of the binned SAH split (`bins.rs`).

use super::*;
use crate::raytrace::wide::prim::tri_at;

#[test]
fn two_clusters_split_between_them() {
    let mut prims: Vec<Prim> = (0..40u32)
        .map(|i| tri_at(i, if i % 2 == 0 { 0.0 } else { 10.0 } + (i as f32) * 1e-3))
        .collect();
    let b = Bounds::of(&prims);
    let s = best_split(&prims, &b).unwrap();
    assert_eq!(s.left, 20);
    let (l, r, nl) = partition(&mut prims, &s, false);
    assert_eq!(nl, 20);
    assert!(prims[..20].iter().all(|p| p.lo.x < 1.0));
    assert!(prims[20..].iter().all(|p| p.lo.x > 9.0));
    assert_eq!(l, Bounds::of(&prims[..20]));
    assert_eq!(r, Bounds::of(&prims[20..]));
    // Known answer: each side is 20 triangles spanning 0.1 × 0.1 (plus
    // the 0.039 of spread along x on the odd/even side).
    let side = |x: f32| x * 0.1;
    let expect = 20.0 * side(0.1 + 0.038) + 20.0 * side(0.1 + 0.038);
    assert!((s.cost - expect).abs() < 1e-3, "{} vs {expect}", s.cost);
}

#[test]
fn coincident_centroids_have_no_binned_split() {
    let prims: Vec<Prim> = (0..100).map(|i| tri_at(i, 1.0)).collect();
    assert!(best_split(&prims, &Bounds::of(&prims)).is_none());
    let (l, r) = halves(&prims);
    assert_eq!(l.geo, r.geo);
    // A short range is split exactly, by id among equal centroids, at
    // the cost of two full boxes.
    let mut few = prims[..6].to_vec();
    few.reverse();
    let s = best_split(&few, &Bounds::of(&few)).unwrap();
    let (l, r, _) = partition(&mut few, &s, false);
    assert_eq!(l.geo, r.geo);
    let ids: Vec<u32> = few.iter().map(Prim::id).collect();
    assert_eq!(ids, [0, 1, 2, 3, 4, 5]);
    let a = l.geo.half_area();
    assert_eq!(s.cost, a * s.left as f32 + a * (6 - s.left) as f32);
}

/// The exact split of a short range against every position tried by
/// hand: three triangles on x = 0, 1 and 5 split after the second.
#[test]
fn small_ranges_split_exactly() {
    let mut prims = vec![tri_at(7, 5.0), tri_at(8, 0.0), tri_at(9, 1.0)];
    let s = best_split(&prims, &Bounds::of(&prims)).unwrap();
    assert_eq!(s.left, 2);
    // Left box: x 0..1.1, y 0..0.1 → half area 0.11; right 0.01.
    assert!((s.cost - (0.11 * 2.0 + 0.01)).abs() < 1e-6, "{}", s.cost);
    partition(&mut prims, &s, false);
    let ids: Vec<u32> = prims.iter().map(Prim::id).collect();
    assert_eq!(ids, [8, 9, 7]);
}

#[test]
fn ids_survive_the_record() {
    for id in [0, 1, 12345, u32::MAX >> 4, u32::MAX] {
        assert_eq!(tri_at(id, 0.0).id(), id);
    }
}

/// Binning (sampled for long ranges: every 4th of 16,461 primitives,
/// every 16th of 65,613; for mid-length ones every 4th of 1,024, every
/// 32nd of 16,383; none of 1,023) against plain loops over the
/// primitives that should be sampled: the same bins, so the same split;
/// and parallel bounds against a serial loop.
#[test]
fn sampled_binning_equals_plain_loop() {
    assert_eq!((SAMPLE_MIN, SAMPLES), (16_384, 4_096));
    assert_eq!((MID_SAMPLE_MIN, MID_SAMPLES), (1_024, 256));
    for (len, stride) in [
        (1_023u32, 1),
        (1_024, 4),
        (2_047, 4),
        (16_383, 32),
        (16_461, 4),
        (65_613, 16),
        (65_535, 8),
    ] {
        let prims: Vec<Prim> = (0..len)
            .map(|i| tri_at(i, ((i * 7919) % 1000) as f32 * 0.01))
            .collect();
        let b = Bounds::of(&prims);
        let mut serial = Bounds::EMPTY;
        for p in &prims {
            serial.add(p);
        }
        assert_eq!(b, serial);
        let binner = Binner::new(&b.cen, BINS);
        for p in &prims {
            for (a, &ka) in binner.bin(p).iter().enumerate() {
                for bin in 0..BINS {
                    assert_eq!(binner.left_of(p, a, bin), ka <= bin);
                }
            }
        }
        let par = Bins::of(&binner, &prims);
        let mut ser = Bins::new();
        for p in prims.iter().step_by(stride) {
            ser.add(&binner, p);
        }
        assert_eq!(par.counts, ser.counts, "{len}");
        for a in 0..3 {
            for k in 0..BINS {
                assert_eq!(par.boxes[a][k], ser.boxes[a][k]);
            }
        }
    }
}

/// The parallel partition of long ranges (`parpart.rs`) against the
/// sequential one, on 1 and 3 threads: every primitive on its side, the
/// same left count and bounds, the same ids on each side, and the same
/// order for both thread counts. Scattered sides (short misplaced runs)
/// and sorted ones (runs longer than a block).
#[test]
fn parallel_partition_matches_sequential() {
    let n = 300_007u32;
    let scattered = |i: u32| ((i * 7919) % 1000) as f32 * 0.01;
    let sorted = |i: u32| (n - i) as f32 * 1e-5;
    for x in [&scattered as &dyn Fn(u32) -> f32, &sorted] {
        let prims: Vec<Prim> = (0..n).map(|i| tri_at(i, x(i))).collect();
        let binner = Binner::new(&Bounds::of(&prims).cen, BINS);
        let bin = 5;
        let mut seq = prims.clone();
        let want = partition_at::<0, false>(&mut seq, &binner, bin);
        let nl = want.2;
        assert!(nl > 0 && nl < n as usize);
        let ids = |p: &[Prim]| {
            let mut v: Vec<u32> = p.iter().map(Prim::id).collect();
            v.sort_unstable();
            v
        };
        let mut orders = Vec::new();
        for threads in [1, 3] {
            let mut p = prims.clone();
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let got = pool.install(|| partition_on::<0>(&mut p, &binner, bin, true));
            assert_eq!(got, want, "{threads} threads");
            assert!(p[..nl].iter().all(|q| binner.left_at::<0>(q, bin)));
            assert!(!p[nl..].iter().any(|q| binner.left_at::<0>(q, bin)));
            assert_eq!(ids(&p[..nl]), ids(&seq[..nl]));
            orders.push(p.iter().map(Prim::id).collect::<Vec<u32>>());
        }
        assert_eq!(orders[0], orders[1]);
    }
}
