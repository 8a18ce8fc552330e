//! Triangle set-up: frustum rejection and clipping, the fill rule's
//! edge functions on snapped corners, the depth plane, and which pixels a
//! triangle may cover.
//!
//! Coverage is decided on corners snapped to 1/256 pixel
//! ([`super::vertex::SUBPIXEL`] bits) with exact integer edge functions and the top-left
//! rule, so two triangles sharing an edge cover each pixel along it
//! exactly once. The depth plane uses the unsnapped window coordinates.

use super::clip::{self, NOT_FINITE};
use super::vertex::{Corner, HALF, ONE, Vertices, centre, corner, snap, triangle_corners};
use crate::camera::FilmMap;
use crate::film::Region;
use crate::geometry::Geometry;

/// Prims (clipped triangles) a triangle can become: a 9-gon's fan.
pub const MAX_PRIMS_PER_TRIANGLE: usize = clip::MAX_VERTICES - 2;

/// Pixels `[i0, i1) × [j0, j1)` (whole-image columns and rows).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bounds {
    /// First column.
    pub i0: u32,
    /// One past the last column.
    pub i1: u32,
    /// First row.
    pub j0: u32,
    /// One past the last row.
    pub j1: u32,
}

/// A triangle ready to rasterize: snapped corners oriented so that the
/// edge functions are positive inside, and the depth plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prim {
    /// Snapped window x of the corners (1/256 pixel).
    pub x: [i32; 3],
    /// Snapped window y of the corners (1/256 pixel, down).
    pub y: [i32; 3],
    /// Window z at snapped corner 0.
    pub z0: f32,
    /// dz per pixel along x.
    pub dzdx: f32,
    /// dz per pixel along y.
    pub dzdy: f32,
    /// The original triangle.
    pub tri: u32,
    /// Index of this prim's corners in its chunk's table of clipped
    /// triangles, or [`NOT_CLIPPED`] (the corners are then the original
    /// triangle's, [`triangle_corners`]).
    pub clipped: u32,
}

/// [`Prim::clipped`] of a triangle drawn whole.
pub const NOT_CLIPPED: u32 = u32::MAX;

/// One edge function `e(P) = a·Px + b·Py + c` in fixed point, with the
/// fill rule folded into `c`: a sample is covered when `e >= 0` for all
/// three edges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Edge {
    /// Coefficient of Px.
    pub a: i64,
    /// Coefficient of Py.
    pub b: i64,
    /// Constant, fill-rule bias included.
    pub c: i64,
}

/// True when the edge from `(xa, ya)` to `(xb, yb)` of a triangle with
/// positive area is a top or a left edge. With y down and positive area
/// (the interior lies where the edge function is positive), a top edge is
/// horizontal and runs toward +x, and a left edge runs up (toward -y).
#[inline]
pub fn is_top_left(xa: i64, ya: i64, xb: i64, yb: i64) -> bool {
    let (dx, dy) = (xb - xa, yb - ya);
    dy < 0 || (dy == 0 && dx > 0)
}

impl Prim {
    /// Snapped corner `k` in fixed point.
    #[inline]
    pub fn corner(&self, k: usize) -> (i64, i64) {
        (self.x[k] as i64, self.y[k] as i64)
    }

    /// The three edge functions (edge k runs from corner k to corner k+1).
    #[inline]
    pub fn edges(&self) -> [Edge; 3] {
        std::array::from_fn(|k| {
            let (xa, ya) = self.corner(k);
            let (xb, yb) = self.corner((k + 1) % 3);
            // e(P) = (xb - xa)(Py - ya) - (yb - ya)(Px - xa)
            let a = ya - yb;
            let b = xb - xa;
            let bias = if is_top_left(xa, ya, xb, yb) { 0 } else { -1 };
            Edge {
                a,
                b,
                c: -a * xa - b * ya + bias,
            }
        })
    }

    /// The plain coverage test of the centre of pixel (i, j).
    pub fn covers(&self, i: u32, j: u32) -> bool {
        self.covers_at(centre(i, j))
    }

    /// The plain coverage test of the sample at fixed-point position
    /// `(px, py)`: it lies strictly inside every edge, or on an edge that
    /// is top or left. This is the reference the incremental loops are
    /// checked against.
    pub fn covers_at(&self, (px, py): (i64, i64)) -> bool {
        (0..3).all(|k| {
            let (xa, ya) = self.corner(k);
            let (xb, yb) = self.corner((k + 1) % 3);
            let e = (xb - xa) * (py - ya) - (yb - ya) * (px - xa);
            e > 0 || (e == 0 && is_top_left(xa, ya, xb, yb))
        })
    }

    /// Window z at the centre of pixel (i, j).
    #[inline(always)]
    pub fn depth_at(&self, i: u32, j: u32) -> f32 {
        self.depth_at_fixed(centre(i, j))
    }

    /// Window z at the fixed-point sample position `(px, py)`, linear in
    /// screen space as GL interpolates depth. Both rasterizers call this
    /// one function, so their depth tests see the same bits.
    #[inline(always)]
    pub fn depth_at_fixed(&self, (px, py): (i64, i64)) -> f32 {
        const INV_ONE: f32 = 1.0 / ONE as f32;
        let dx = (px - self.x[0] as i64) as f32 * INV_ONE;
        let dy = (py - self.y[0] as i64) as f32 * INV_ONE;
        self.z0 + self.dzdx * dx + self.dzdy * dy
    }

    /// The pixels of `target.region` whose samples the prim may cover, or
    /// `None`: the pixels whose centres lie in its bounding box when only
    /// centres are sampled, else those whose squares touch it.
    #[inline]
    pub fn bounds(&self, target: Target) -> Option<Bounds> {
        let region = target.region;
        let min_x = self.x[0].min(self.x[1]).min(self.x[2]) as i64;
        let max_x = self.x[0].max(self.x[1]).max(self.x[2]) as i64;
        let min_y = self.y[0].min(self.y[1]).min(self.y[2]) as i64;
        let max_y = self.y[0].max(self.y[1]).max(self.y[2]) as i64;
        let (i0, i1, j0, j1) = match target.footprint {
            // First centre i·ONE + HALF >= min, last <= max.
            Footprint::Centres => (
                (min_x - HALF + ONE - 1).div_euclid(ONE),
                (max_x - HALF).div_euclid(ONE) + 1,
                (min_y - HALF + ONE - 1).div_euclid(ONE),
                (max_y - HALF).div_euclid(ONE) + 1,
            ),
            // A sample of pixel i lies in [i·ONE, (i + 1)·ONE) ([`fixed`]).
            Footprint::Pixels => (
                min_x.div_euclid(ONE),
                max_x.div_euclid(ONE) + 1,
                min_y.div_euclid(ONE),
                max_y.div_euclid(ONE) + 1,
            ),
        };
        let i0 = i0.max(region.x0 as i64);
        let i1 = i1.min(region.x1 as i64);
        let j0 = j0.max(region.y0 as i64);
        let j1 = j1.min(region.y1 as i64);
        (i0 < i1 && j0 < j1).then_some(Bounds {
            i0: i0 as u32,
            i1: i1 as u32,
            j0: j0 as u32,
            j1: j1 as u32,
        })
    }
}

/// Which samples of a pixel are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Footprint {
    /// Only the pixel centres (1 sample per pixel).
    Centres,
    /// Anywhere inside the pixel (several samples per pixel).
    Pixels,
}

/// The pixels to draw and where they are sampled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Target {
    /// The pixels computed.
    pub region: Region,
    /// Where in each pixel samples may lie.
    pub footprint: Footprint,
}

impl Target {
    /// `region` sampled at `spp` samples per pixel.
    pub fn new(region: Region, spp: u32) -> Self {
        Target {
            region,
            footprint: if spp <= 1 {
                Footprint::Centres
            } else {
                Footprint::Pixels
            },
        }
    }
}

/// The prim of snapped corners `x`, `y` (any winding) and its pixel
/// bounds, without its depth plane, or `None` when it has no area or
/// covers no sample of `target`.
#[inline]
fn coverage_prim(
    tri: u32,
    mut x: [i32; 3],
    mut y: [i32; 3],
    target: Target,
) -> Option<(Prim, Bounds)> {
    let area = (x[1] as i64 - x[0] as i64) * (y[2] as i64 - y[0] as i64)
        - (y[1] as i64 - y[0] as i64) * (x[2] as i64 - x[0] as i64);
    if area == 0 {
        return None;
    }
    if area < 0 {
        // No culling: a clockwise triangle is drawn with two corners swapped.
        x.swap(1, 2);
        y.swap(1, 2);
    }
    let prim = Prim {
        x,
        y,
        z0: 0.0,
        dzdx: 0.0,
        dzdy: 0.0,
        tri,
        clipped: NOT_CLIPPED,
    };
    let bounds = prim.bounds(target)?;
    Some((prim, bounds))
}

/// Sets the depth plane of `prim` through its unsnapped corners `c`
/// (corner 0 is never swapped, so it is the prim's snapped corner 0).
#[inline]
fn set_depth_plane(prim: &mut Prim, c: &[Corner; 3]) {
    let (p0, p1, p2) = (c[0].win, c[1].win, c[2].win);
    let (e1, e2) = (p1 - p0, p2 - p0);
    let d = e1.x * e2.y - e1.y * e2.x;
    let (dzdx, dzdy) = if d != 0.0 {
        (
            (e1.z * e2.y - e2.z * e1.y) / d,
            (e1.x * e2.z - e2.x * e1.z) / d,
        )
    } else {
        (0.0, 0.0)
    };
    let ox = prim.x[0] as f64 / ONE as f64;
    let oy = prim.y[0] as f64 / ONE as f64;
    prim.z0 = (p0.z + dzdx * (ox - p0.x) + dzdy * (oy - p0.y)) as f32;
    prim.dzdx = dzdx as f32;
    prim.dzdy = dzdy as f32;
}

/// Makes the prim of corners `c` and its pixel bounds, or `None` when it
/// has no area after snapping or covers no sample of `target`.
#[inline]
pub fn make_prim(
    tri: u32,
    c: &[Corner; 3],
    clipped: u32,
    target: Target,
) -> Option<(Prim, Bounds)> {
    let x = [snap(c[0].win.x), snap(c[1].win.x), snap(c[2].win.x)];
    let y = [snap(c[0].win.y), snap(c[1].win.y), snap(c[2].win.y)];
    let (mut prim, bounds) = coverage_prim(tri, x, y, target)?;
    prim.clipped = clipped;
    set_depth_plane(&mut prim, c);
    Some((prim, bounds))
}

/// Sets up triangle `t`: drops it when it lies outside one clip plane,
/// clips it when it crosses any, and calls `emit` with each resulting prim
/// (in fan order), its pixel bounds and its corners.
///
/// A prim made by clipping arrives with `clipped == 0`: a caller that
/// keeps prims for later sets [`Prim::clipped`] to where it stores the
/// corners. An unclipped prim has [`NOT_CLIPPED`], and its corners can be
/// rebuilt by [`triangle_corners`].
#[inline]
pub fn setup_triangle(
    t: usize,
    geometry: &Geometry,
    verts: &Vertices,
    film: &FilmMap,
    target: Target,
    mut emit: impl FnMut(Prim, Bounds, &[Corner; 3]),
) {
    let idx = geometry.triangles[t];
    let v = idx.map(|i| &verts.vertices[i as usize]);
    let (o0, o1, o2) = (v[0].outcode, v[1].outcode, v[2].outcode);
    let any = o0 | o1 | o2;
    if any == 0 {
        let x = [v[0].fixed[0], v[1].fixed[0], v[2].fixed[0]];
        let y = [v[0].fixed[1], v[1].fixed[1], v[2].fixed[1]];
        if let Some((mut p, b)) = coverage_prim(t as u32, x, y, target) {
            let c = triangle_corners(t, geometry, verts);
            set_depth_plane(&mut p, &c);
            emit(p, b, &c);
        }
        return;
    }
    if any & NOT_FINITE != 0 || o0 & o1 & o2 != 0 {
        return;
    }
    let pos = idx.map(|i| {
        verts
            .clip_of(i as usize, geometry.positions[i as usize])
            .as_dvec4()
    });
    let poly = clip::clip_triangle(pos, any);
    let v = poly.vertices();
    if v.len() < 3 {
        return;
    }
    let corner = |cv: &clip::ClipVertex| corner(film, cv.pos, cv.bary);
    let first = corner(&v[0]);
    for k in 1..v.len() - 1 {
        let c = [first, corner(&v[k]), corner(&v[k + 1])];
        if let Some((p, b)) = make_prim(t as u32, &c, 0, target) {
            emit(p, b, &c);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::vertex::fixed;
    use glam::DVec3;

    fn prim_of(pts: [(f64, f64); 3]) -> Prim {
        let c = pts.map(|(x, y)| Corner {
            win: DVec3::new(x, y, 0.5),
            inv_w: 1.0,
            bary: DVec3::ZERO,
        });
        make_prim(0, &c, NOT_CLIPPED, Target::new(Region::full(64, 64), 1))
            .unwrap()
            .0
    }

    #[test]
    fn sample_positions_stay_in_their_pixel() {
        assert_eq!(fixed(3.5, 7.5), centre(3, 7));
        assert_eq!(fixed(3.0, 0.0), (3 * ONE, 0));
        let last = 4.0f32 - f32::EPSILON * 4.0;
        assert_eq!(fixed(last, last).0, 4 * ONE - 1);
        // A sliver between two centres covers no centre but may cover a
        // jittered sample: only supersampling keeps it.
        let c = [(3.6, 1.0), (4.4, 1.0), (4.0, 9.0)].map(|(x, y)| Corner {
            win: DVec3::new(x, y, 0.5),
            inv_w: 1.0,
            bary: DVec3::ZERO,
        });
        let region = Region::full(64, 64);
        assert!(make_prim(0, &c, NOT_CLIPPED, Target::new(region, 1)).is_none());
        let (_, b) = make_prim(0, &c, NOT_CLIPPED, Target::new(region, 4)).unwrap();
        assert_eq!((b.i0, b.i1, b.j0, b.j1), (3, 5, 1, 10));
    }

    #[test]
    fn incremental_form_equals_plain_test() {
        let p = prim_of([(1.5, 1.5), (9.5, 3.5), (2.5, 12.5)]);
        let e = p.edges();
        for j in 0..16u32 {
            for i in 0..16u32 {
                let (px, py) = (i as i64 * ONE + HALF, j as i64 * ONE + HALF);
                let inc = e.iter().all(|e| e.a * px + e.b * py + e.c >= 0);
                assert_eq!(inc, p.covers(i, j), "pixel {i},{j}");
            }
        }
    }

    #[test]
    fn shared_diagonal_through_centres_is_covered_once() {
        // Two triangles of a square split along a diagonal through pixel
        // centres, and their outer edges through centres too.
        let (a, b, c, d) = ((0.5, 0.5), (8.5, 0.5), (8.5, 8.5), (0.5, 8.5));
        let t1 = prim_of([a, b, c]);
        let t2 = prim_of([a, c, d]);
        for j in 0..10 {
            for i in 0..10 {
                let n = t1.covers(i, j) as u32 + t2.covers(i, j) as u32;
                // Top-left: rows 0..8 and columns 0..8 are in, row 8 and
                // column 8 (bottom and right edges) are out.
                let inside = i < 8 && j < 8;
                assert_eq!(n, inside as u32, "pixel {i},{j}");
            }
        }
    }

    #[test]
    fn winding_does_not_matter() {
        let p = prim_of([(1.2, 1.7), (9.1, 3.3), (2.9, 12.4)]);
        let q = prim_of([(1.2, 1.7), (2.9, 12.4), (9.1, 3.3)]);
        for j in 0..16 {
            for i in 0..16 {
                assert_eq!(p.covers(i, j), q.covers(i, j));
            }
        }
    }

    #[test]
    fn bounds_hold_exactly_the_candidate_centres() {
        let p = prim_of([(2.5, 2.5), (4.4, 2.5), (2.5, 5.6)]);
        let b = p.bounds(Target::new(Region::full(64, 64), 1)).unwrap();
        assert_eq!((b.i0, b.i1, b.j0, b.j1), (2, 4, 2, 6));
        // A sliver between two centres covers none: no prim.
        let c = [(3.6, 1.0), (4.4, 1.0), (4.0, 9.0)].map(|(x, y)| Corner {
            win: DVec3::new(x, y, 0.5),
            inv_w: 1.0,
            bary: DVec3::ZERO,
        });
        assert!(make_prim(0, &c, NOT_CLIPPED, Target::new(Region::full(64, 64), 1)).is_none());
    }
}
