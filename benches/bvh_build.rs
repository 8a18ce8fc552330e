//! BVH build time per triangle: obvhs' BVH2 and CWBVH builders at the
//! presets fastest / fast / medium / slow, and glint's `Bvh::build` with
//! its own binned-SAH builder (the default) and with obvhs BVH2 medium
//! (each plus the 8-wide tree and the leaf-ordered triangle table), on
//! smooth and irregular meshes. Criterion's throughput is triangles per second; its
//! inverse is the build time per triangle. The obvhs triangles are made
//! outside the timed closure. See `common` for the sizes.

mod common;

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glint::raytrace::{BuildQuality, Bvh};
use obvhs::BvhBuildParams;
use obvhs::bvh2::builder::build_bvh2_from_tris;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::triangle::Triangle;

const PRESETS: [(&str, BvhBuildParams); 4] = [
    ("fastest", BvhBuildParams::fastest_build()),
    ("fast", BvhBuildParams::fast_build()),
    ("medium", BvhBuildParams::medium_build()),
    ("slow", BvhBuildParams::slow_build()),
];

fn builds(c: &mut Criterion) {
    for input in common::inputs() {
        let g = &input.geometry;
        let tris: Vec<Triangle> = (0..g.triangle_count())
            .map(|t| {
                let [a, b, c] = g.corners(t);
                Triangle {
                    v0: a.into(),
                    v1: b.into(),
                    v2: c.into(),
                }
            })
            .collect();
        let mut group = c.benchmark_group(format!("build/{}", input.kind));
        group.throughput(Throughput::Elements(input.triangles as u64));
        for (name, params) in PRESETS {
            group.bench_with_input(
                BenchmarkId::new(format!("obvhs_bvh2_{name}"), input.triangles),
                &tris,
                |b, tris| {
                    b.iter_with_large_drop(|| {
                        build_bvh2_from_tris(black_box(tris), params, &mut Duration::default())
                    })
                },
            );
            group.bench_with_input(
                BenchmarkId::new(format!("obvhs_cwbvh_{name}"), input.triangles),
                &tris,
                |b, tris| {
                    b.iter_with_large_drop(|| {
                        build_cwbvh_from_tris(black_box(tris), params, &mut Duration::default())
                    })
                },
            );
        }
        for (name, q) in [
            ("glint_bvh_binned_sah", BuildQuality::BinnedSah),
            ("glint_bvh_obvhs_medium", BuildQuality::Medium),
        ] {
            group.bench_with_input(BenchmarkId::new(name, input.triangles), g, |b, g| {
                b.iter_with_large_drop(|| Bvh::build(black_box(g), q))
            });
        }
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = common::config();
    targets = builds
}
criterion_main!(benches);
