//! Ray throughput of glint's BVH on the camera's primary rays (pixel
//! centres of a `GLINT_BENCH_RES`² image, default 256²): closest hit
//! (`Bvh::closest`) on one thread and on all threads, any-hit
//! (`Bvh::any_hit`) on the same rays, and shadow rays from every primary
//! hit toward the scene's point light. Criterion's throughput is rays per
//! second (Melem/s = Mrays/s). The BVH, the rays and the shadow-ray
//! origins are made outside the timed closures.

mod common;

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use glint::raytrace::{BuildQuality, Bvh};
use glint::scene::LightKind;
use glint::workload::primary_directions;
use rayon::prelude::*;

/// Shadow rays toward `light` from every primary hit, leaving the surface
/// on the light's side as the renderer does: (origin, direction, tmax).
fn shadow_rays(
    bvh: &Bvh,
    input: &common::Input,
    dirs: &[Vec3],
    light: Vec3,
) -> Vec<(Vec3, Vec3, f32)> {
    let cam = &input.scene.camera;
    let o = cam.position;
    dirs.iter()
        .filter_map(|&d| bvh.closest(o, d, cam.near, cam.far).map(|h| (d, h)))
        .map(|(d, h)| {
            let p = o + d * h.t;
            let ng = input.geometry.face_normals[h.tri as usize];
            let to_light = light - p;
            let eps = 1e-4 * (1.0 + p.abs().max_element());
            let side = if ng.dot(to_light) >= 0.0 { 1.0 } else { -1.0 };
            (p + ng * (eps * side), to_light, 1.0 - 1e-4)
        })
        .collect()
}

fn traces(c: &mut Criterion) {
    for input in common::inputs() {
        let bvh = Bvh::build(&input.geometry, BuildQuality::default());
        let dirs = primary_directions(&input.scene);
        let cam = &input.scene.camera;
        let (o, near, far) = (cam.position, cam.near, cam.far);
        let light = match input.scene.lights[0].kind {
            LightKind::Point { position } => position,
            _ => unreachable!("the benchmark scene has one point light"),
        };
        let shadows = shadow_rays(&bvh, &input, &dirs, light);
        let width = input.scene.render.settings().width as usize;

        let mut group = c.benchmark_group(format!("rays/{}", input.kind));
        group.throughput(Throughput::Elements(dirs.len() as u64));
        group.bench_function(BenchmarkId::new("closest", input.triangles), |b| {
            b.iter(|| {
                dirs.iter()
                    .filter(|&&d| bvh.closest(o, black_box(d), near, far).is_some())
                    .count()
            })
        });
        group.bench_function(
            BenchmarkId::new("closest_all_threads", input.triangles),
            |b| {
                b.iter(|| {
                    dirs.par_chunks(width)
                        .map(|row| {
                            row.iter()
                                .filter(|&&d| bvh.closest(o, black_box(d), near, far).is_some())
                                .count()
                        })
                        .sum::<usize>()
                })
            },
        );
        group.bench_function(BenchmarkId::new("any_hit", input.triangles), |b| {
            b.iter(|| {
                dirs.iter()
                    .filter(|&&d| bvh.any_hit(o, black_box(d), near, far))
                    .count()
            })
        });
        group.throughput(Throughput::Elements(shadows.len().max(1) as u64));
        group.bench_function(BenchmarkId::new("shadow", input.triangles), |b| {
            b.iter(|| {
                shadows
                    .iter()
                    .filter(|&&(p, d, t)| bvh.any_hit(black_box(p), d, 0.0, t))
                    .count()
            })
        });
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = common::config();
    targets = traces
}
criterion_main!(benches);
