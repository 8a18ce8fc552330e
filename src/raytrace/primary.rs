//! The closest hits of 1-spp camera rays without shading
//! ([`primary_hits`]), for tests and for timing the tracing alone.

use rayon::prelude::*;

use super::packet::{self, Packet, SIDE, Scratch};
use super::{Bvh, RayHitInfo, Traversal};
use crate::camera::{Camera, FilmMap};
use crate::film::Region;

/// The closest hit of the 1-spp camera ray through every pixel of
/// `region` (row-major), without shading: for tests (every traversal must
/// give the same answer) and for timing the tracing alone.
pub fn primary_hits(
    bvh: &Bvh,
    camera: &Camera,
    width: u32,
    height: u32,
    region: Region,
    traversal: Traversal,
) -> Vec<Option<RayHitInfo>> {
    let film = camera.film(width, height);
    let (traversal, proj) = traversal.for_film(&film);
    let rw = region.width() as usize;
    let side = SIDE as u32;
    let n = rw * region.height() as usize;
    // Each band of `SIDE` rows writes its own part of the answer, every
    // pixel once (no fill before, no copy after).
    let mut hits: Vec<Option<RayHitInfo>> = Vec::with_capacity(n);
    let bands = hits.spare_capacity_mut()[..n].par_chunks_mut(SIDE * rw.max(1));
    bands.enumerate().for_each(|(b, out)| {
        let y0 = region.y0 + b as u32 * side;
        let y1 = (y0 + side).min(region.y1);
        match traversal {
            Traversal::Plain => {
                for y in y0..y1 {
                    for x in region.x0..region.x1 {
                        let (sx, sy) = FilmMap::pixel_centre(x, y);
                        let ray = film.ray(sx, sy);
                        out[(y - y0) as usize * rw + (x - region.x0) as usize].write(bvh.closest(
                            ray.origin,
                            ray.dir,
                            film.near(),
                            film.far(),
                        ));
                    }
                }
            }
            Traversal::Packets(simd) => {
                let proj = proj
                    .as_ref()
                    .expect("packets only with a culling projection");
                let mut packet = Packet::default();
                let mut scratch = Scratch::default();
                for tx in (region.x0..region.x1).step_by(SIDE) {
                    let w = (region.x1 - tx).min(side);
                    packet.reset(tx, y0);
                    for j in 0..y1 - y0 {
                        // The pixel centres of row j ([`FilmMap::pixel_centre`]).
                        let (mut sx, mut sy) = ([0.5; SIDE], [0.5; SIDE]);
                        for i in 0..w as usize {
                            (sx[i], sy[i]) = FilmMap::pixel_centre(tx + i as u32, y0 + j);
                        }
                        packet.set_row(&film, j as usize, w as usize, (&sx, &sy), film.far());
                    }
                    packet::trace(bvh, proj, film.near(), &mut packet, &mut scratch, simd);
                    for j in 0..y1 - y0 {
                        for i in 0..w {
                            let lane = (j * side + i) as usize;
                            out[j as usize * rw + (tx + i - region.x0) as usize]
                                .write(packet.hit(lane));
                        }
                    }
                }
            }
        }
    });
    // SAFETY: the bands cover the first `n` slots, and each band wrote
    // every pixel of its rows (all columns of the region).
    unsafe { hits.set_len(n) };
    hits
}
