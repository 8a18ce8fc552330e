//! Whole renders (`glint::render_region`: geometry, BVH build or raster
//! set-up, every pixel shaded) per shading model and backend, on smooth
//! and irregular meshes at `GLINT_BENCH_RES`² (default 256²), 1 spp, one
//! point light, no shadows. Criterion's throughput is pixels per second.
//! The rasterizer's benchmarks are skipped, with a line saying why, while
//! its backend returns an error.

mod common;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glint::progress::NoProgress;
use glint::render::render_region;
use glint::settings::ShadingModel;
use glint::settings::{Backend, RenderSettings};

fn renders(c: &mut Criterion) {
    let inputs = common::inputs();
    let mut backends = vec![Backend::RayTrace];
    if let Some(first) = inputs.first() {
        let probe = RenderSettings {
            backend: Backend::Raster,
            width: 8,
            height: 8,
            ..first.scene.render.settings()
        };
        match render_region(&first.scene, &probe, None, &NoProgress) {
            Ok(_) => backends.push(Backend::Raster),
            Err(e) => eprintln!("raster backend unavailable: {e}; its benchmarks are skipped"),
        }
    }
    for input in &inputs {
        let s = &input.scene.render.settings();
        let mut group = c.benchmark_group(format!("render/{}", input.kind));
        group.throughput(Throughput::Elements(s.width as u64 * s.height as u64));
        for &backend in &backends {
            for model in ShadingModel::ALL {
                let settings = RenderSettings {
                    backend,
                    shading: model,
                    ..s.clone()
                };
                group.bench_function(
                    BenchmarkId::new(format!("{backend}_{model}"), input.triangles),
                    |b| {
                        b.iter(|| {
                            render_region(&input.scene, &settings, None, &NoProgress)
                                .expect("the benchmark scene renders")
                        })
                    },
                );
            }
        }
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = common::config();
    targets = renders
}
criterion_main!(benches);
