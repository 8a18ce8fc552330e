//! Which pixel centres a prim covers: the plain test pixel by pixel, and
//! the incremental walk the tiled rasterizer uses. Both decide with the
//! same exact integer edge functions and the top-left rule, so they agree
//! on every pixel (a unit test and the reference-vs-tiled image test check
//! it).

use super::setup::{Bounds, Prim};
use super::vertex::{HALF, ONE};

#[cfg(test)]
use super::vertex::centre;

/// Calls `f(i, j)` for every pixel of `b` whose sample, at fixed-point
/// position `at(i, j)`, `p` covers, testing each pixel on its own
/// ([`Prim::covers_at`]). Row by row, left to right.
#[inline]
pub fn for_each_plain(
    p: &Prim,
    b: Bounds,
    at: impl Fn(u32, u32) -> (i64, i64),
    mut f: impl FnMut(u32, u32),
) {
    for j in b.j0..b.j1 {
        for i in b.i0..b.i1 {
            if p.covers_at(at(i, j)) {
                f(i, j);
            }
        }
    }
}

/// As [`for_each_plain`], with the edge functions evaluated from their
/// coefficients ([`Prim::edges`]): for samples that are not on a regular
/// grid (supersampling).
#[inline]
pub fn for_each_direct(
    p: &Prim,
    b: Bounds,
    at: impl Fn(u32, u32) -> (i64, i64),
    mut f: impl FnMut(u32, u32),
) {
    let e = p.edges();
    for j in b.j0..b.j1 {
        for i in b.i0..b.i1 {
            let (px, py) = at(i, j);
            let v = |k: usize| e[k].a * px + e[k].b * py + e[k].c;
            if (v(0) | v(1) | v(2)) >= 0 {
                f(i, j);
            }
        }
    }
}

/// Calls `f(i, j)` for every pixel of `b` whose centre `p` covers,
/// stepping the edge functions by one pixel at a time (exact in integers,
/// so the set of pixels equals [`for_each_plain`]'s at the centres). Row
/// by row, left to right.
#[inline(always)]
pub fn for_each_incremental(p: &Prim, b: Bounds, mut f: impl FnMut(u32, u32)) {
    let [e0, e1, e2] = p.edges();
    let px = b.i0 as i64 * ONE + HALF;
    let py = b.j0 as i64 * ONE + HALF;
    let mut row = [
        e0.a * px + e0.b * py + e0.c,
        e1.a * px + e1.b * py + e1.c,
        e2.a * px + e2.b * py + e2.c,
    ];
    let dx = [e0.a * ONE, e1.a * ONE, e2.a * ONE];
    let dy = [e0.b * ONE, e1.b * ONE, e2.b * ONE];
    for j in b.j0..b.j1 {
        let mut e = row;
        for i in b.i0..b.i1 {
            if (e[0] | e[1] | e[2]) >= 0 {
                f(i, j);
            }
            e[0] += dx[0];
            e[1] += dx[1];
            e[2] += dx[2];
        }
        row[0] += dy[0];
        row[1] += dy[1];
        row[2] += dy[2];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::film::Region;
    use crate::raster::setup::{NOT_CLIPPED, Target, make_prim};
    use crate::raster::vertex::Corner;
    use glam::DVec3;

    #[test]
    fn incremental_walk_visits_the_plain_set() {
        // A fan of awkward triangles, some with edges through centres.
        let shapes = [
            [(0.5, 0.5), (20.5, 3.5), (4.5, 17.5)],
            [(3.25, 30.0), (3.3, 0.1), (29.9, 14.7)],
            [(10.5, 10.5), (10.5, 2.5), (2.5, 10.5)],
            [(1.0, 1.0), (31.0, 31.0), (1.0, 31.0)],
        ];
        let region = Region::full(32, 32);
        for s in shapes {
            let c = s.map(|(x, y)| Corner {
                win: DVec3::new(x, y, 0.5),
                inv_w: 1.0,
                bary: DVec3::ZERO,
            });
            let (p, b) = make_prim(0, &c, NOT_CLIPPED, Target::new(region, 1)).unwrap();
            let mut plain = Vec::new();
            for_each_plain(&p, b, centre, |i, j| plain.push((i, j)));
            let mut inc = Vec::new();
            for_each_incremental(&p, b, |i, j| inc.push((i, j)));
            let mut direct = Vec::new();
            for_each_direct(&p, b, centre, |i, j| direct.push((i, j)));
            assert!(!plain.is_empty());
            assert_eq!(plain, inc, "{s:?}");
            assert_eq!(plain, direct, "{s:?}");
            // Jittered samples: the direct walk equals the plain test.
            let (p, b) = make_prim(0, &c, NOT_CLIPPED, Target::new(region, 4)).unwrap();
            let at = |i: u32, j: u32| {
                let h = crate::sampling::hash(1, (j * 32 + i) as u64, 0, 0);
                (
                    i as i64 * ONE + (h & 255) as i64,
                    j as i64 * ONE + ((h >> 8) & 255) as i64,
                )
            };
            let (mut plain, mut direct) = (Vec::new(), Vec::new());
            for_each_plain(&p, b, at, |i, j| plain.push((i, j)));
            for_each_direct(&p, b, at, |i, j| direct.push((i, j)));
            assert_eq!(plain, direct, "{s:?}");
        }
    }
}
