//! What a sample sees behind a `discard`ed fragment of a scene's program:
//! the next prim of the tile at the sample, in the order of the depth test
//! (window depth, then draw order: LESS lets the first drawn win a tie).
//! Taking the fragments in that order until one is not discarded gives
//! exactly GL's result, where a discarded fragment writes no depth.

use glam::Vec3;

use super::{Chunk, Grid, NOT_CLIPPED};
use crate::camera::FilmMap;
use crate::film::PixelSum;
use crate::geometry::Geometry;
use crate::pass::{Batch, ShadingPass};
use crate::raster::vertex::{Vertices, fixed, hit_at, triangle_corners};
use crate::shading::{NoShadows, Occluder};
use crate::vis::SampleHit;

/// The prims of one tile, for peeling (no shadows: nothing is occluded).
pub(super) struct Peel<'a> {
    pub(super) chunks: &'a [Chunk],
    pub(super) grid: Grid,
    /// The tile's index.
    pub(super) tile: usize,
    pub(super) geometry: &'a Geometry,
    pub(super) verts: &'a Vertices,
    pub(super) film: &'a FilmMap,
}

impl Peel<'_> {
    /// Shades `batch` through `pass`: a program's discarded fragments look
    /// behind; without a program nothing can be discarded.
    #[inline]
    pub(super) fn shade(&self, pass: &ShadingPass, batch: &mut Batch, sums: &mut [PixelSum]) {
        match pass.program() {
            Some(_) => pass.shade(batch, self, sums),
            None => pass.shade(batch, &NoShadows, sums),
        }
    }
}

impl Occluder for Peel<'_> {
    #[inline]
    fn occluded(&self, _: Vec3, _: Vec3, _: Vec3, _: f32) -> bool {
        false
    }

    fn beyond(&self, hit: &SampleHit) -> SampleHit {
        let pos = fixed(hit.at.sx, hit.at.sy);
        // (depth, chunk, prim) of every prim of the tile covering the sample
        let covering = || {
            self.chunks.iter().enumerate().flat_map(move |(c, chunk)| {
                chunk.tile(self.tile).iter().filter_map(move |&local| {
                    let p = &chunk.prims[local as usize];
                    p.bounds(self.grid.target)?;
                    p.covers_at(pos)
                        .then(|| (p.depth_at_fixed(pos), c, local as usize))
                })
            })
        };
        let key = |(z, c, l): (f32, usize, usize)| (z, c, l);
        let tri_of = |c: usize, l: usize| self.chunks[c].prims[l].tri;
        // the discarded fragment: its triangle's nearest prim at the sample
        let Some(current) = covering()
            .filter(|&(_, c, l)| tri_of(c, l) == hit.tri)
            .min_by(|a, b| key(*a).partial_cmp(&key(*b)).unwrap())
        else {
            return SampleHit::miss(hit.at);
        };
        let after = |x: &(f32, usize, usize)| key(*x) > key(current);
        let next = covering()
            .filter(after)
            .min_by(|a, b| key(*a).partial_cmp(&key(*b)).unwrap());
        match next {
            None => SampleHit::miss(hit.at),
            Some((_, c, l)) => {
                let chunk = &self.chunks[c];
                let p = &chunk.prims[l];
                let corners = if p.clipped == NOT_CLIPPED {
                    triangle_corners(p.tri as usize, self.geometry, self.verts)
                } else {
                    chunk.clipped[p.clipped as usize]
                };
                hit_at(self.film, &corners, p.tri, hit.at)
            }
        }
    }
}
