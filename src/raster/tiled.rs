//! The fast rasterizer: binned tiles in parallel, deterministic.
//!
//! - **Set-up and binning**: triangles are cut into fixed chunks of
//!   [`CHUNK`] (a constant, never the thread count); chunks are set up in
//!   parallel, and each records, per tile of [`TILE`]×[`TILE`] pixels (more
//!   for very large images, see [`MAX_TILES`]), which
//!   of its prims touch that tile, in triangle order.
//! - **Rasterization**: rows of tiles run in parallel. A tile walks the
//!   chunks in order and each chunk's prims in order, so every pixel sees
//!   its triangles in the original draw order; with the LESS test the first
//!   triangle drawn wins a tie, exactly as in the plain path. Edge functions
//!   step incrementally (exact integers); the depth test comes first and
//!   only the prim's id is stored (early depth test, visibility buffer).
//! - **Shading** is deferred: once a tile is rasterized, each covered
//!   pixel's barycentrics are computed from the winning prim and shaded
//!   once.
//!
//! The visibility buffer holds `chunk << 16 | prim`: a chunk of [`CHUNK`]
//! triangles makes at most 7·[`CHUNK`] < 2^16 prims.

mod peel;

use rayon::prelude::*;

use super::coverage::{for_each_direct, for_each_incremental};
use super::setup::{Bounds, MAX_PRIMS_PER_TRIANGLE, NOT_CLIPPED, Prim, Target, setup_triangle};
use super::vertex::{Corner, Vertices, fixed, hit_at, triangle_corners};
use crate::camera::FilmMap;
use crate::film::{Image, PixelSum, Region};
use crate::geometry::Geometry;
use crate::limits::MAX_RASTER_TRIANGLES;
use crate::pass::{Batch, Job};
use crate::stats::BackendFigures;
use crate::vis::SampleHit;

/// Side of the square tiles, in pixels, for images of up to
/// [`MAX_TILES`] such tiles; bigger images take tiles of 128 or 256.
pub const TILE: u32 = 64;

/// Most tiles before the tiles grow (each chunk keeps a start index per
/// tile, so this bounds the binning's memory).
pub const MAX_TILES: u32 = 4096;

/// Triangles per set-up chunk.
pub const CHUNK: usize = 8192;

const _: () = assert!(CHUNK * MAX_PRIMS_PER_TRIANGLE < 1 << 16);

// The visibility buffer's ids name up to MAX_RASTER_TRIANGLES triangles:
// 2^16 prims in each chunk.
const _: () = assert!(MAX_RASTER_TRIANGLES == CHUNK << 16);

/// Visibility-buffer value of a pixel no prim covers.
const NO_PRIM: u32 = u32::MAX;

/// The tile grid over a region.
#[derive(Debug, Clone, Copy)]
struct Grid {
    target: Target,
    region: Region,
    /// Side of the tiles.
    tile: u32,
    cols: u32,
    rows: u32,
}

impl Grid {
    fn new(target: Target, max_tiles: u32) -> Self {
        let region = target.region;
        let count = |t: u32| region.width().div_ceil(t) * region.height().div_ceil(t);
        let tile = [TILE, 2 * TILE, 4 * TILE]
            .into_iter()
            .find(|&t| count(t) <= max_tiles)
            .unwrap_or(4 * TILE);
        Grid {
            target,
            region,
            tile,
            cols: region.width().div_ceil(tile),
            rows: region.height().div_ceil(tile),
        }
    }

    fn tiles(&self) -> usize {
        (self.cols * self.rows) as usize
    }

    /// The pixels of tile (tx, ty).
    fn bounds(&self, tx: u32, ty: u32) -> Bounds {
        let r = self.region;
        Bounds {
            i0: r.x0 + tx * self.tile,
            i1: (r.x0 + (tx + 1) * self.tile).min(r.x1),
            j0: r.y0 + ty * self.tile,
            j1: (r.y0 + (ty + 1) * self.tile).min(r.y1),
        }
    }

    /// The tiles `b` overlaps: columns tx0..=tx1, rows ty0..=ty1.
    #[inline]
    fn span(&self, b: Bounds) -> [u32; 4] {
        let r = self.region;
        [
            (b.i0 - r.x0) / self.tile,
            (b.i1 - 1 - r.x0) / self.tile,
            (b.j0 - r.y0) / self.tile,
            (b.j1 - 1 - r.y0) / self.tile,
        ]
    }
}

/// The set-up output of one chunk of triangles.
struct Chunk {
    /// Prims in triangle order.
    prims: Vec<Prim>,
    /// Corners of the prims made by clipping ([`Prim::clipped`] indexes this).
    clipped: Vec<[Corner; 3]>,
    /// Tile t's prims are `list[start[t]..start[t + 1]]`.
    start: Vec<u32>,
    /// Prim indices, tile by tile, in order.
    list: Vec<u16>,
}

impl Chunk {
    fn tile(&self, t: usize) -> &[u16] {
        &self.list[self.start[t] as usize..self.start[t + 1] as usize]
    }

    fn heap_bytes(&self) -> usize {
        self.prims.capacity() * std::mem::size_of::<Prim>()
            + self.clipped.capacity() * std::mem::size_of::<[Corner; 3]>()
            + self.start.capacity() * 4
            + self.list.capacity() * 2
    }
}

/// Sets up triangles `range` and bins their prims.
fn bin_chunk(
    range: std::ops::Range<usize>,
    geometry: &Geometry,
    verts: &Vertices,
    film: &FilmMap,
    grid: Grid,
) -> Chunk {
    let mut prims = Vec::with_capacity(range.len() / 2);
    let mut clipped = Vec::new();
    let mut start = vec![0u32; grid.tiles() + 1];
    for t in range {
        setup_triangle(t, geometry, verts, film, grid.target, |mut p, b, c| {
            if p.clipped != NOT_CLIPPED {
                p.clipped = clipped.len() as u32;
                clipped.push(*c);
            }
            let s = grid.span(b);
            for ty in s[2]..=s[3] {
                for tx in s[0]..=s[1] {
                    start[(ty * grid.cols + tx) as usize + 1] += 1;
                }
            }
            prims.push(p);
        });
    }
    for t in 0..grid.tiles() {
        start[t + 1] += start[t];
    }
    let mut list = vec![0u16; start[grid.tiles()] as usize];
    let mut at: Vec<u32> = start[..grid.tiles()].to_vec();
    for (k, p) in prims.iter().enumerate() {
        let s = grid.span(p.bounds(grid.target).expect("a binned prim covers a pixel"));
        for ty in s[2]..=s[3] {
            for tx in s[0]..=s[1] {
                let t = (ty * grid.cols + tx) as usize;
                list[at[t] as usize] = k as u16;
                at[t] += 1;
            }
        }
    }
    Chunk {
        prims,
        clipped,
        start,
        list,
    }
}

/// Sets up and bins every triangle, chunks in parallel.
fn bin(geometry: &Geometry, verts: &Vertices, film: &FilmMap, grid: Grid) -> Vec<Chunk> {
    let n = geometry.triangle_count();
    (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            bin_chunk(
                c * CHUNK..((c + 1) * CHUNK).min(n),
                geometry,
                verts,
                film,
                grid,
            )
        })
        .collect()
}

/// Rasterizes tile (tx, ty) into `depth` / `ids` (tile-local, row-major,
/// one tile wide): the id of the nearest prim per pixel. `samples` holds the
/// fixed-point sample position of every tile pixel when supersampling;
/// `None` samples the pixel centres with the incremental walk.
#[inline]
fn raster_tile(
    chunks: &[Chunk],
    grid: Grid,
    (tx, ty): (u32, u32),
    depth: &mut [f32],
    ids: &mut [u32],
    samples: Option<&[(i64, i64)]>,
    keep: Option<&Keep>,
) {
    let tb = grid.bounds(tx, ty);
    let t = (ty * grid.cols + tx) as usize;
    let at = |i: u32, j: u32| ((j - tb.j0) * grid.tile + (i - tb.i0)) as usize;
    depth.fill(f32::INFINITY);
    ids.fill(NO_PRIM);
    for (c, chunk) in chunks.iter().enumerate() {
        for &local in chunk.tile(t) {
            let p = &chunk.prims[local as usize];
            let Some(b) = clamp(p.bounds(grid.target), tb) else {
                continue;
            };
            let id = (c as u32) << 16 | local as u32;
            match samples {
                None => for_each_incremental(p, b, |i, j| {
                    let k = at(i, j);
                    let z = p.depth_at(i, j);
                    if z < depth[k] && keep.is_none_or(|f| f(chunk, p, i, j, k)) {
                        depth[k] = z;
                        ids[k] = id;
                    }
                }),
                Some(pos) => for_each_direct(
                    p,
                    b,
                    |i, j| pos[at(i, j)],
                    |i, j| {
                        let k = at(i, j);
                        let z = p.depth_at_fixed(pos[k]);
                        if z < depth[k] && keep.is_none_or(|f| f(chunk, p, i, j, k)) {
                            depth[k] = z;
                            ids[k] = id;
                        }
                    },
                ),
            }
        }
    }
}

/// The fragment test before the depth write: false discards the fragment
/// of prim `p` (of `chunk`) at pixel (i, j), tile-local index k (alpha
/// MASK, textures.md).
type Keep<'a> = dyn Fn(&Chunk, &Prim, u32, u32, usize) -> bool + 'a;

/// The corners of prim `p` of `chunk` (clipped or not).
#[inline]
fn prim_corners(chunk: &Chunk, p: &Prim, geometry: &Geometry, verts: &Vertices) -> [Corner; 3] {
    if p.clipped == NOT_CLIPPED {
        triangle_corners(p.tri as usize, geometry, verts)
    } else {
        chunk.clipped[p.clipped as usize]
    }
}

#[inline]
fn clamp(b: Option<Bounds>, t: Bounds) -> Option<Bounds> {
    let b = b?;
    let c = Bounds {
        i0: b.i0.max(t.i0),
        i1: b.i1.min(t.i1),
        j0: b.j0.max(t.j0),
        j1: b.j1.min(t.j1),
    };
    (c.i0 < c.i1 && c.j0 < c.j1).then_some(c)
}

/// The set-up and binning of every triangle for a region: the tiled
/// path's build.
pub struct Binned {
    grid: Grid,
    chunks: Vec<Chunk>,
}

impl Binned {
    /// Sets up and bins every triangle of `geometry` (through the vertex
    /// stage's `verts`) for `region` at `spp` samples per pixel, in at most
    /// `max_tiles` tiles before they grow.
    pub fn new(
        geometry: &Geometry,
        verts: &Vertices,
        film: &FilmMap,
        region: Region,
        spp: u32,
        max_tiles: u32,
    ) -> Self {
        let grid = Grid::new(Target::new(region, spp), max_tiles);
        let chunks = bin(geometry, verts, film, grid);
        Binned { grid, chunks }
    }

    /// Heap bytes of the bins.
    pub fn heap_bytes(&self) -> usize {
        self.chunks.iter().map(Chunk::heap_bytes).sum()
    }
}

/// Fills `image` (the job's region, which `binned` was made for): rows of
/// tiles in parallel; in each tile, per sample index, rasterization into
/// the tile's visibility buffer, then its pixels' records through the
/// shading pass a row at a time.
pub(super) fn render(
    binned: &Binned,
    verts: &Vertices,
    job: &Job,
    image: &mut Image,
) -> BackendFigures {
    let (grid, chunks) = (binned.grid, &binned.chunks[..]);
    let (region, film, pattern, pass) = (job.region(), job.film(), job.pattern(), job.pass());
    let geometry = job.geometry();
    let cut_outs = pass
        .shader()
        .texturing
        .as_ref()
        .filter(|t| t.has_cut_outs());
    let spp = pattern.spp;
    let progress = job.progress();
    progress.begin("rasterizing", grid.rows as u64);
    let bands = image.bands(grid.tile);
    let n = (grid.tile * grid.tile) as usize;
    let fragments: u64 = bands
        .into_par_iter()
        .enumerate()
        .map(|(ty, mut band)| {
            let ty = ty as u32;
            let mut depth = vec![0f32; n];
            let mut ids = vec![0u32; n];
            let mut sums = vec![PixelSum::EMPTY; n];
            let mut fixed_pos = vec![(0i64, 0i64); if spp > 1 { n } else { 0 }];
            let mut samples = vec![SampleHit::NONE.at; if spp > 1 { n } else { 0 }];
            let mut batch = Batch::new();
            let mut fragments = 0u64;
            for tx in 0..grid.cols {
                let tb = grid.bounds(tx, ty);
                let at = |i: u32, j: u32| ((j - tb.j0) * grid.tile + (i - tb.i0)) as usize;
                let film_at = |i: u32, j: u32| {
                    (j - tb.j0) as usize * region.width() as usize + (i - region.x0) as usize
                };
                sums.fill(PixelSum::EMPTY);
                let tile = (ty * grid.cols + tx) as usize;
                let peel = peel::Peel {
                    chunks,
                    grid,
                    tile,
                    geometry,
                    verts,
                    film,
                };
                for s in 0..spp {
                    let fixed_samples = if spp == 1 {
                        None
                    } else {
                        for j in tb.j0..tb.j1 {
                            for i in tb.i0..tb.i1 {
                                let fs = film.sample(i, j, s, pattern);
                                samples[at(i, j)] = fs;
                                fixed_pos[at(i, j)] = fixed(fs.sx, fs.sy);
                            }
                        }
                        Some(&fixed_pos[..])
                    };
                    let samples = &samples;
                    let keep = |chunk: &Chunk, p: &Prim, i: u32, j: u32, k: usize| {
                        let Some(tx) = cut_outs else { return true };
                        let fs = if spp == 1 {
                            film.sample(i, j, 0, pattern)
                        } else {
                            samples[k]
                        };
                        let corners = prim_corners(chunk, p, geometry, verts);
                        let h = hit_at(film, &corners, p.tri, fs);
                        !tx.cut_out(geometry, p.tri as usize, h.b1, h.b2, Some(&h.at))
                    };
                    let keep = cut_outs.map(|_| &keep as &Keep);
                    raster_tile(
                        chunks,
                        grid,
                        (tx, ty),
                        &mut depth,
                        &mut ids,
                        fixed_samples,
                        keep,
                    );
                    for j in tb.j0..tb.j1 {
                        for i in tb.i0..tb.i1 {
                            let k = at(i, j);
                            let fs = if spp == 1 {
                                film.sample(i, j, 0, pattern)
                            } else {
                                samples[k]
                            };
                            let id = ids[k];
                            let hit = if id == NO_PRIM {
                                SampleHit::miss(fs)
                            } else {
                                let chunk = &chunks[(id >> 16) as usize];
                                let p = &chunk.prims[(id & 0xffff) as usize];
                                let corners = prim_corners(chunk, p, geometry, verts);
                                fragments += 1;
                                hit_at(film, &corners, p.tri, fs)
                            };
                            batch.push(k as u32, hit);
                            if batch.is_full() {
                                peel.shade(pass, &mut batch, &mut sums);
                            }
                        }
                    }
                    if !batch.is_empty() {
                        peel.shade(pass, &mut batch, &mut sums);
                    }
                }
                for j in tb.j0..tb.j1 {
                    for i in tb.i0..tb.i1 {
                        band.write(film_at(i, j), &sums[at(i, j)], spp);
                    }
                }
            }
            progress.advance(1);
            fragments
        })
        .sum();
    progress.end();
    BackendFigures {
        fragments,
        accel_bytes: verts.heap_bytes() + binned.heap_bytes(),
        ..BackendFigures::default()
    }
}

/// Coverage count per pixel of `region`, every prim, no depth test.
pub(super) fn coverage(
    geometry: &Geometry,
    verts: &Vertices,
    film: &FilmMap,
    region: Region,
) -> Vec<u32> {
    let grid = Grid::new(Target::new(region, 1), MAX_TILES);
    let chunks = bin(geometry, verts, film, grid);
    let rw = region.width() as usize;
    let mut counts = vec![0u32; region.pixel_count()];
    for ty in 0..grid.rows {
        for tx in 0..grid.cols {
            let tb = grid.bounds(tx, ty);
            let t = (ty * grid.cols + tx) as usize;
            for chunk in &chunks {
                for &local in chunk.tile(t) {
                    let p = &chunk.prims[local as usize];
                    if let Some(b) = clamp(p.bounds(grid.target), tb) {
                        for_each_incremental(p, b, |i, j| {
                            counts[(j - region.y0) as usize * rw + (i - region.x0) as usize] += 1;
                        });
                    }
                }
            }
        }
    }
    counts
}

#[cfg(test)]
#[path = "tiled_tests.rs"]
mod tests;
