//! The AVX-512 lane tests (one block, and packed) against the plain
//! path's [`PreTri::intersect`] and its choice (closer `t`, ties to the
//! lower id), lane by lane, on rays aimed at the triangles' edges and
//! corners, best hits already at or next to the new hit's `t`, and
//! `tmin` next to it (where any shortcut in the kernels would first go
//! wrong); and the AVX-512 child masks and visiting lists against
//! hand-made rectangles and the portable ones.

#![cfg(target_arch = "x86_64")]

use glam::Vec3;

use super::cull::{ChildCull, rect_mask};
use super::lanes::{Children, Lanes, Portable};
use super::{LANES, NO_HIT, Packet, Simd, x86};
use crate::raytrace::tri::PreTri;
use crate::raytrace::wide::{EMPTY, WIDTH};
use crate::sampling::mix64;

/// What the plain path makes of lane `l` of `p` meeting `tri`.
fn expected(p: &Packet, l: usize, tri: &PreTri, o: Vec3, tmin: f32) -> (f32, u32, f32, f32) {
    let d = Vec3::new(p.dx[l], p.dy[l], p.dz[l]);
    let keep = (p.t[l], p.tri[l], p.b1[l], p.b2[l]);
    match tri.intersect(o, d, tmin, p.t[l]) {
        Some((t, b1, b2)) if t < p.t[l] || (t == p.t[l] && tri.id < p.tri[l]) => {
            (t, tri.id, b1, b2)
        }
        _ => keep,
    }
}

fn bits(v: (f32, u32, f32, f32)) -> (u32, u32, u32, u32) {
    (v.0.to_bits(), v.1, v.2.to_bits(), v.3.to_bits())
}

#[test]
fn lane_tests_match_the_plain_intersection_at_the_edges() {
    if !Simd::Avx512.available() {
        return;
    }
    let mut k = 77u64;
    let mut r = || {
        k += 1;
        (mix64(k) >> 40) as f32 / (1u64 << 24) as f32
    };
    let o = Vec3::new(0.05, -0.1, 3.2);
    let (mut hits, mut near_misses) = (0, 0);
    for round in 0..3000 {
        let c = Vec3::new(r() - 0.5, r() - 0.5, r() - 0.5);
        let size = [1e-3, 0.01, 0.3][round % 3];
        let mut e = || Vec3::new(r() - 0.5, r() - 0.5, r() - 0.5) * size;
        let mut tri = PreTri::new([c, c + e(), c + e()]);
        tri.id = 10 + (round % 7) as u32;
        let tmin = if round % 11 == 0 {
            (c - o).length()
        } else {
            0.1
        };
        let mut p = Packet::default();
        p.reset(0, 0);
        for lane in 0..LANES {
            // A point on an edge, at a corner or inside, nudged by a few
            // ulps either way.
            let (mut b1, mut b2) = match lane % 6 {
                0 => (0.0, r()),
                1 => (r(), 0.0),
                2 => {
                    let a = r();
                    (a, 1.0 - a)
                }
                3 => ([0.0, 1.0, 0.0][lane % 3], [0.0, 0.0, 1.0][lane % 3]),
                _ => (r() * 0.5, r() * 0.5),
            };
            let nudge = [0.0, 1e-7, -1e-7, 3e-7, -3e-7][(lane / 6) % 5];
            b1 += nudge;
            b2 -= nudge * 0.5;
            let x = tri.v0 + tri.e1 * b1 + tri.e2 * b2;
            let d = x - o;
            let d = if lane % 2 == 0 { d } else { d.normalize() };
            p.set_ray(lane, d, 100.0);
        }
        // Best hits so far: none, or at, just before or just after the
        // lane's hit on this triangle, with a lower or higher id.
        for lane in 0..LANES {
            let d = Vec3::new(p.dx[lane], p.dy[lane], p.dz[lane]);
            if let Some((t, _, _)) = tri.intersect(o, d, f32::NEG_INFINITY, f32::INFINITY) {
                let s = [0.0, 1e-7, -1e-7, 0.0][(lane / 3) % 4];
                match (lane + round) % 4 {
                    0 => {}
                    1 => (p.t[lane], p.tri[lane]) = (t * (1.0 + s), 3),
                    2 => (p.t[lane], p.tri[lane]) = (t * (1.0 + s), 30),
                    _ => (p.t[lane], p.tri[lane]) = (t, NO_HIT),
                }
            }
        }
        let want: Vec<_> = (0..LANES).map(|l| expected(&p, l, &tri, o, tmin)).collect();
        let s = o - tri.v0;
        let q = s.cross(tri.e1);
        let mut a = p.clone();
        for l0 in (0..LANES).step_by(16) {
            // SAFETY: checked above.
            unsafe { x86::avx512_mt(&mut a, l0, 0xFFFF, &tri, s, q, tri.e2.dot(q), tri.id, tmin) };
        }
        // The packed kernel on 16 lanes spread over the blocks.
        let m = (0..16).fold(0u64, |m, i| m | 1 << ((i * 4 + round % 4) % 64));
        let mut b = p.clone();
        // SAFETY: checked above; `m` has 16 lanes.
        unsafe { x86::avx512_mt_packed(&mut b, m, std::slice::from_ref(&tri), o, tmin) };
        for (l, w) in want.iter().enumerate() {
            let got = (a.t[l], a.tri[l], a.b1[l], a.b2[l]);
            assert_eq!(bits(got), bits(*w), "round {round} lane {l}");
            let packed = (b.t[l], b.tri[l], b.b1[l], b.b2[l]);
            let w = if (m >> l) & 1 == 1 {
                *w
            } else {
                (p.t[l], p.tri[l], p.b1[l], p.b2[l])
            };
            assert_eq!(bits(packed), bits(w), "packed: round {round} lane {l}");
            hits += usize::from(w.1 == tri.id);
            let d = Vec3::new(p.dx[l], p.dy[l], p.dz[l]);
            near_misses += usize::from(w.1 != tri.id && tri.intersect(o, d, tmin, 1e9).is_none());
        }
    }
    // Both outcomes are common, so the comparison covers both sides.
    assert!(
        hits > 20_000 && near_misses > 20_000,
        "{hits} {near_misses}"
    );
}

/// Random projections (the values `project_children` gives: columns and
/// rows in 0..=7, or the (8, 0, 0, 0) of a box off the packet; depths
/// around `far`, NaN included; empty slots), the masks by hand and by
/// the AVX-512 and AVX2 kernels (those the CPU runs).
#[test]
fn child_masks_match_the_rectangles() {
    let (avx512, avx2) = (Simd::Avx512.available(), Simd::Avx2.available());
    if !avx512 && !avx2 {
        return;
    }
    let mut k = 3u64;
    let mut r = |n: u64| {
        k += 1;
        (mix64(k) % n) as i32
    };
    let mut live_children = 0;
    for round in 0..20_000 {
        let mut c = ChildCull {
            c0: [0; WIDTH],
            c1: [0; WIDTH],
            r0: [0; WIDTH],
            r1: [0; WIDTH],
            depth: [0.0; WIDTH],
        };
        let mut child = [0u32; WIDTH];
        for (i, slot) in child.iter_mut().enumerate() {
            let (a, b) = (r(8), r(8));
            let (e, f) = (r(8), r(8));
            (c.c0[i], c.c1[i]) = (a.min(b), a.max(b));
            (c.r0[i], c.r1[i]) = (e.min(f), e.max(f));
            if r(9) == 0 {
                (c.c0[i], c.c1[i], c.r0[i], c.r1[i]) = (8, 0, 0, 0);
            }
            c.depth[i] = [1.0, 2.0, 3.0, f32::NAN][r(4) as usize];
            *slot = if r(7) == 0 { EMPTY } else { 1 + r(1000) as u32 };
        }
        let m = mix64(round) & mix64(round + 99);
        let far = 2.0;
        let mut want = [0u64; WIDTH];
        for i in 0..WIDTH {
            let off = child[i] == EMPTY || c.c0[i] == 8 || c.depth[i] > far;
            if !off {
                want[i] = m & rect_mask(c.c0[i], c.c1[i], c.r0[i], c.r1[i]);
            }
        }
        let want_live = (0..WIDTH).fold(0u32, |b, i| b | u32::from(want[i] != 0) << i);
        live_children += want_live.count_ones();
        if avx512 {
            // SAFETY: checked above.
            let got = unsafe { super::cull::avx512_child_masks(&c, &child, m, far) };
            assert_eq!(got, (want, want_live), "round {round}");
        }
        if avx2 {
            // SAFETY: checked above.
            let got = unsafe { super::cull::avx2_child_masks(&c, &child, m, far) };
            assert_eq!(got, (want, want_live), "round {round}, AVX2");
        }
        // The visiting lists, portable and AVX-512: the same children
        // with the same lanes in the same order (compared as bits: NaN
        // depths).
        let bits = |(l, n): (Children, usize)| {
            l[..n]
                .iter()
                .map(|&(d, i, mm)| (d.to_bits(), i, mm))
                .collect::<Vec<_>>()
        };
        let portable = bits(Portable::children(&c, &child, m, far));
        assert_eq!(
            portable.len(),
            want_live.count_ones() as usize,
            "round {round}"
        );
        for &(_, i, mm) in &portable {
            assert_eq!(mm, want[i], "round {round} child {i}");
        }
        if avx512 {
            let got = bits(x86::Avx512::children(&c, &child, m, far));
            assert_eq!(got, portable, "round {round}");
        }
        if avx2 {
            let got = bits(x86::Avx2::children(&c, &child, m, far));
            assert_eq!(got, portable, "round {round}, AVX2");
        }
    }
    assert!(live_children > 20_000, "{live_children}");
}
