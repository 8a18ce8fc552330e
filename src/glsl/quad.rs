//! GL's 2×2 quads for a program that takes derivatives (`dFdx`, `dFdy`,
//! `fwidth` and their `Fine`/`Coarse` forms): each record becomes the quad
//! of window pixels that holds its pixel, one real lane and three helpers.
//!
//! The quad is aligned in window coordinates, as GL's: columns `xw & !1`,
//! `(xw & !1) + 1` and rows `yw & !1`, `(yw & !1) + 1` with `yw` counted up
//! from the bottom edge (`yw = height − 1 − y`; on a film of odd height the
//! top row's quads reach one row above the film, as in GL, whose quads
//! then hang over the window's top edge). glint-glsl's lane order is
//! (xw, yw), (xw + 1, yw), (xw, yw + 1), (xw + 1, yw + 1): lane row 1 is
//! one pixel UP the window, one pixel up the film (sy − 1).
//!
//! Every helper lane is the record's own triangle extended as a plane, as
//! GL's helper invocations are (they interpolate their primitive, never
//! what the neighbouring pixel actually sees), evaluated one pixel away
//! from the record's film position (the sample's own position, jittered or
//! not, ±1 pixel). Its perspective-correct barycentrics solve the
//! triangle's clip-space positions (the program's `gl_Position`) for that
//! window position, which is GL's own interpolation; both backends do it
//! here from the same record, so the ray tracer's derivatives (its "ray
//! differentials") are the rasterizer's. The record's lane keeps the
//! record's barycentrics and `gl_FragCoord` exactly; a helper takes them
//! plus the plane's change from the record's position to its own.

use glint_glsl::LANES;

use crate::camera::FilmMap;
use crate::vis::SampleHit;

/// Records per fragment run when each takes a quad of lanes.
pub const RECORDS: usize = LANES / 4;

/// One lane of a quad: the smooth barycentrics of the triangle's corners
/// 0, 1, 2 and `gl_FragCoord`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadLane {
    pub smooth: [f32; 3],
    pub frag_coord: [f32; 4],
}

/// The triangle's plane at a window position: perspective-correct
/// barycentrics, NDC z and 1/w.
struct PlanePoint {
    b: [f64; 3],
    z_ndc: f64,
    inv_w: f64,
}

/// Where the triangle with clip-space corners `clip` (x, y, z, w each)
/// covers NDC (x, y): the weights `b` with `Σ b_k·(x_k − x·w_k) = 0`,
/// `Σ b_k·(y_k − y·w_k) = 0`, `Σ b_k = 1` (homogeneous rasterization: no
/// clipping needed), or `None` for a triangle seen edge-on.
fn plane_at(clip: &[[f64; 4]; 3], x: f64, y: f64) -> Option<PlanePoint> {
    let u: [f64; 3] = std::array::from_fn(|k| clip[k][0] - x * clip[k][3]);
    let v: [f64; 3] = std::array::from_fn(|k| clip[k][1] - y * clip[k][3]);
    let c = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let s = c[0] + c[1] + c[2];
    if s == 0.0 || !s.is_finite() {
        return None;
    }
    let b = c.map(|ck| ck / s);
    let w: f64 = (0..3).map(|k| b[k] * clip[k][3]).sum();
    let z: f64 = (0..3).map(|k| b[k] * clip[k][2]).sum();
    (w != 0.0 && w.is_finite()).then(|| PlanePoint {
        b,
        z_ndc: z / w,
        inv_w: 1.0 / w,
    })
}

/// The four lanes of record `h`'s quad (lane order of the
/// [module docs](self)) and which of them is the record's own. `clip` are
/// its triangle's corners in clip space, `smooth` and `frag_coord` the
/// record's own values. Where the plane cannot be solved (a triangle seen
/// edge-on) a helper repeats the record's barycentrics and depth, only its
/// window position moves.
pub fn lanes(
    film: &FilmMap,
    clip: &[[f64; 4]; 3],
    h: &SampleHit,
    smooth: [f32; 3],
    frag_coord: [f32; 4],
) -> ([QuadLane; 4], usize) {
    let (w, ht) = (film.width() as f64, film.height() as f64);
    let col0 = (h.at.x & 1) as i32;
    let row0 = ((film.height() - 1 - h.at.y) & 1) as i32;
    let own = (col0 + 2 * row0) as usize;
    let ndc = |sx: f64, sy: f64| (2.0 * sx / w - 1.0, 1.0 - 2.0 * sy / ht);
    let (sx, sy) = (h.at.sx as f64, h.at.sy as f64);
    let (x0, y0) = ndc(sx, sy);
    let here = plane_at(clip, x0, y0);
    let out = std::array::from_fn(|j| {
        if j == own {
            return QuadLane { smooth, frag_coord };
        }
        let (col, row) = ((j & 1) as i32, (j >> 1) as i32);
        // one column right on the film is one right in the window; one
        // row up the window is one row up the film
        let (lx, ly) = (sx + (col - col0) as f64, sy + (row0 - row) as f64);
        let mut lane = QuadLane {
            smooth,
            frag_coord: [lx as f32, (ht - ly) as f32, frag_coord[2], frag_coord[3]],
        };
        let (x, y) = ndc(lx, ly);
        if let (Some(a), Some(p)) = (&here, plane_at(clip, x, y)) {
            lane.smooth = std::array::from_fn(|k| (smooth[k] as f64 + (p.b[k] - a.b[k])) as f32);
            lane.frag_coord[2] = (frag_coord[2] as f64 + 0.5 * (p.z_ndc - a.z_ndc)) as f32;
            lane.frag_coord[3] = (frag_coord[3] as f64 + (p.inv_w - a.inv_w)) as f32;
        }
        lane
    });
    (out, own)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{Camera, FilmSample};

    /// A triangle in the plane z = 0 seen by an orthographic identity:
    /// clip = (x, y, 0, 1), so b is affine in NDC and every helper's
    /// weights are known by hand.
    #[test]
    fn helpers_extend_the_plane_and_rows_go_up_the_window() {
        let film = Camera::default().film(4, 4);
        let clip = [
            [-1.0, -1.0, 0.0, 1.0],
            [1.0, -1.0, 0.5, 1.0],
            [-1.0, 1.0, 0.0, 1.0],
        ];
        // pixel (1, 1): window row 4 − 1 − 1 = 2 (even), column 1 (odd)
        let at = FilmSample {
            x: 1,
            y: 1,
            index: 0,
            sx: 1.5,
            sy: 1.5,
        };
        let h = SampleHit::on(at, 0, 0.375, 0.625, 1.0);
        // b1 = (x + 1)/2, b2 = (y + 1)/2 with NDC x = sx/2 − 1, y = 1 − sy/2
        let (lanes, own) = lanes(&film, &clip, &h, [0.0, 0.375, 0.625], [1.5, 2.5, 0.6, 1.0]);
        assert_eq!(own, 1);
        // lane 0: one pixel left; lane 2: up the window (sy − 1); lane 3: both
        let want = [
            (0.125, 0.625, [0.5, 2.5]),
            (0.375, 0.625, [1.5, 2.5]),
            (0.125, 0.875, [0.5, 3.5]),
            (0.375, 0.875, [1.5, 3.5]),
        ];
        for (l, (b1, b2, xy)) in lanes.iter().zip(want) {
            assert_eq!(l.smooth[1], b1);
            assert_eq!(l.smooth[2], b2);
            assert_eq!(l.smooth[0], 1.0 - b1 - b2);
            assert_eq!([l.frag_coord[0], l.frag_coord[1]], xy);
        }
        // window z = 0.5·(NDC z) + 0.5 with NDC z = b1/2: a quarter of Δb1
        assert_eq!(lanes[0].frag_coord[2], 0.6 - 0.25 * 0.25);
        assert_eq!(lanes[0].frag_coord[3], 1.0);
    }

    #[test]
    fn odd_heights_align_quads_on_window_rows() {
        // height 3: film row 0 is window row 2, the bottom of its quad
        let film = Camera::default().film(2, 3);
        let clip = [
            [-1.0, -1.0, 0.0, 1.0],
            [1.0, -1.0, 0.0, 1.0],
            [-1.0, 1.0, 0.0, 1.0],
        ];
        let at = FilmSample {
            x: 0,
            y: 0,
            index: 0,
            sx: 0.5,
            sy: 0.5,
        };
        let h = SampleHit::on(at, 0, 0.25, 5.0 / 6.0, 1.0);
        let (lanes, own) = lanes(
            &film,
            &clip,
            &h,
            [-1.0 / 12.0, 0.25, 5.0 / 6.0],
            [0.5, 2.5, 0.5, 1.0],
        );
        assert_eq!(own, 0);
        assert_eq!(lanes[2].frag_coord[1], 3.5);
    }
}
