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
    let bands = region.height().div_ceil(side);
    let per_band: Vec<Vec<Option<RayHitInfo>>> = (0..bands)
        .into_par_iter()
        .map(|b| {
            let y0 = region.y0 + b * side;
            let y1 = (y0 + side).min(region.y1);
            let mut out = vec![None; (y1 - y0) as usize * rw];
            match traversal {
                Traversal::Plain => {
                    for y in y0..y1 {
                        for x in region.x0..region.x1 {
                            let (sx, sy) = FilmMap::pixel_centre(x, y);
                            let ray = film.ray(sx, sy);
                            out[(y - y0) as usize * rw + (x - region.x0) as usize] =
                                bvh.closest(ray.origin, ray.dir, film.near(), film.far());
                        }
                    }
                }
                Traversal::Packets(simd) => {
                    let mut packet = Packet::default();
                    let mut scratch = Scratch::default();
                    for tx in (region.x0..region.x1).step_by(SIDE) {
                        let w = (region.x1 - tx).min(side);
                        packet.reset(tx, y0);
                        for j in 0..y1 - y0 {
                            for i in 0..w {
                                let (sx, sy) = FilmMap::pixel_centre(tx + i, y0 + j);
                                packet.set_ray(
                                    (j * side + i) as usize,
                                    film.direction(sx, sy),
                                    film.far(),
                                );
                            }
                        }
                        let proj = proj
                            .as_ref()
                            .expect("packets only with a culling projection");
                        packet::trace(bvh, proj, film.near(), &mut packet, &mut scratch, simd);
                        for j in 0..y1 - y0 {
                            for i in 0..w {
                                let lane = (j * side + i) as usize;
                                out[j as usize * rw + (tx + i - region.x0) as usize] =
                                    packet.hit(lane);
                            }
                        }
                    }
                }
            }
            out
        })
        .collect();
    per_band.concat()
}
