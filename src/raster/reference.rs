//! The plain rasterizer: triangles one after another in order, every
//! candidate pixel tested on its own, one depth buffer and one visibility
//! buffer of records for the whole region, then the shading pass; once
//! per sample when supersampling. No binning, no threads, no incremental arithmetic:
//! the oracle for [`super::tiled`].

use super::coverage::for_each_plain;
use super::setup::{Target, setup_triangle};
use super::vertex::{Vertices, centre, fixed, hit_at};
use crate::camera::FilmMap;
use crate::film::{Image, PixelSum, Region};
use crate::geometry::Geometry;
use crate::pass::{Batch, Job};
use crate::shading::NoShadows;
use crate::stats::BackendFigures;
use crate::vis::SampleHit;

/// Fills `image` (the job's region): one pass per sample index, every
/// triangle in order, every candidate pixel tested at its sample position,
/// then every pixel's record through the shading pass.
pub(super) fn render(verts: &Vertices, job: &Job, image: &mut Image) -> BackendFigures {
    let (region, film, pattern, pass) = (job.region(), job.film(), job.pattern(), job.pass());
    let geometry = job.geometry();
    let target = Target::new(region, pattern.spp);
    let rw = region.width() as usize;
    let index = |i: u32, j: u32| (j - region.y0) as usize * rw + (i - region.x0) as usize;
    let mut sums = vec![PixelSum::EMPTY; region.pixel_count()];
    let mut depth = vec![f32::INFINITY; region.pixel_count()];
    let mut vis = vec![SampleHit::NONE; region.pixel_count()];
    let mut batch = Batch::new();
    let mut fragments = 0u64;
    for s in 0..pattern.spp {
        depth.fill(f32::INFINITY);
        for j in region.y0..region.y1 {
            for i in region.x0..region.x1 {
                vis[index(i, j)] = SampleHit::miss(film.sample(i, j, s, pattern));
            }
        }
        for t in 0..geometry.triangle_count() {
            setup_triangle(t, geometry, verts, film, target, |prim, bounds, corners| {
                let at = |i, j| {
                    let fs = film.sample(i, j, s, pattern);
                    fixed(fs.sx, fs.sy)
                };
                for_each_plain(&prim, bounds, at, |i, j| {
                    let z = prim.depth_at_fixed(at(i, j));
                    let k = index(i, j);
                    if z < depth[k] {
                        depth[k] = z;
                        vis[k] = hit_at(corners, prim.tri, vis[k].at);
                    }
                });
            });
        }
        for (k, &hit) in vis.iter().enumerate() {
            fragments += hit.is_hit() as u64;
            batch.push(k as u32, hit);
            if batch.is_full() {
                pass.shade(&mut batch, &NoShadows, &mut sums);
            }
        }
        if !batch.is_empty() {
            pass.shade(&mut batch, &NoShadows, &mut sums);
        }
    }
    let mut band = image
        .bands(region.height())
        .pop()
        .expect("a non-empty region");
    for (k, sum) in sums.iter().enumerate() {
        band.write(k, sum, pattern.spp);
    }
    BackendFigures {
        fragments,
        accel_bytes: verts.heap_bytes()
            + depth.capacity() * 4
            + vis.capacity() * std::mem::size_of::<SampleHit>(),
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
    let rw = region.width() as usize;
    let mut counts = vec![0u32; region.pixel_count()];
    for t in 0..geometry.triangle_count() {
        setup_triangle(
            t,
            geometry,
            verts,
            film,
            Target::new(region, 1),
            |prim, bounds, _| {
                for_each_plain(&prim, bounds, centre, |i, j| {
                    counts[(j - region.y0) as usize * rw + (i - region.x0) as usize] += 1;
                });
            },
        );
    }
    counts
}
