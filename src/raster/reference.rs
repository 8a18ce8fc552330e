//! The plain rasterizer: triangles one after another in order, every
//! candidate pixel tested on its own, one depth buffer and one visibility
//! buffer for the whole region, then one shading pass; once per sample
//! when supersampling. No binning, no threads, no incremental arithmetic:
//! the oracle for [`super::tiled`].

use std::time::Instant;

use super::coverage::for_each_plain;
use super::setup::{Target, setup_triangle};
use super::vertex::{Vertices, Weights, centre, fixed, weights_at};
use super::{shade_into, shader};
use crate::camera::{FilmMap, SamplePattern};
use crate::error::Result;
use crate::film::{Image, PixelSum, Region};
use crate::geometry::Geometry;
use crate::scene::Scene;
use crate::settings::RenderSettings;
use crate::stats::{RenderStats, Rendered};

/// What a pixel sees: the triangle and its weights.
#[derive(Debug, Clone, Copy)]
struct Vis {
    tri: u32,
    w: Weights,
}

pub(super) fn render(
    scene: &Scene,
    geometry: &Geometry,
    settings: &RenderSettings,
    region: Region,
    spp: u32,
) -> Result<Rendered> {
    let start = Instant::now();
    let (width, height) = (settings.width, settings.height);
    let film = scene.camera.film(width, height);
    let verts = Vertices::transform(geometry, &film);
    let shader = shader(scene, geometry, settings);
    let build = start.elapsed();

    let start = Instant::now();
    let target = Target::new(region, spp);
    let pattern = SamplePattern::new(spp, settings.seed);
    let sample = |i: u32, j: u32, k: u32| {
        let at = film.sample(i, j, k, pattern);
        (at.sx, at.sy)
    };
    let rw = region.width() as usize;
    let index = |i: u32, j: u32| (j - region.y0) as usize * rw + (i - region.x0) as usize;
    let mut image = Image::new(width, height, region, settings.background, settings.aovs);
    let mut sums = vec![PixelSum::EMPTY; region.pixel_count()];
    let mut depth = vec![f32::INFINITY; region.pixel_count()];
    let mut vis: Vec<Option<Vis>> = vec![None; region.pixel_count()];
    let mut fragments = 0u64;
    // One pass per sample: every triangle in order, every candidate pixel
    // tested at its sample position, then every pixel shaded.
    for s in 0..spp {
        depth.fill(f32::INFINITY);
        vis.fill(None);
        for t in 0..geometry.triangle_count() {
            setup_triangle(
                t,
                geometry,
                &verts,
                &film,
                target,
                |prim, bounds, corners| {
                    let at = |i, j| {
                        let (sx, sy) = sample(i, j, s);
                        fixed(sx, sy)
                    };
                    for_each_plain(&prim, bounds, at, |i, j| {
                        let z = prim.depth_at_fixed(at(i, j));
                        let k = index(i, j);
                        if z < depth[k] {
                            depth[k] = z;
                            let (sx, sy) = sample(i, j, s);
                            vis[k] = Some(Vis {
                                tri: prim.tri,
                                w: weights_at(corners, sx, sy),
                            });
                        }
                    });
                },
            );
        }
        for j in region.y0..region.y1 {
            for i in region.x0..region.x1 {
                let k = index(i, j);
                match vis[k] {
                    Some(v) => {
                        let pixel = j as u64 * width as u64 + i as u64;
                        shade_into(
                            &mut sums[k],
                            &shader,
                            pixel,
                            s,
                            spp,
                            v.tri,
                            v.w,
                            settings.aovs,
                        );
                        fragments += 1;
                    }
                    None => sums[k].add_background(settings.background),
                }
            }
        }
    }
    let mut film = image
        .bands(region.height())
        .pop()
        .expect("a non-empty region");
    for (k, sum) in sums.iter().enumerate() {
        film.write(k, sum, spp);
    }
    Ok(Rendered {
        image,
        stats: RenderStats {
            triangles: geometry.triangle_count(),
            build,
            render: start.elapsed(),
            fragments,
            accel_bytes: verts.heap_bytes()
                + depth.capacity() * 4
                + vis.capacity() * std::mem::size_of::<Option<Vis>>(),
            ..RenderStats::default()
        },
        warnings: Vec::new(),
    })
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
