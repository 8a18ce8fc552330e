//! The lecture's Phong program (scenes/shaders/phong.{vert,frag}) against
//! the built-in Phong model, same scene, same run: a 1M-triangle sphere at
//! 1024², 2 threads by default, both backends, median of 5 interleaved
//! rounds (the program's time includes its compile, binding and vertex
//! stage).
//!
//! `cargo run --release --example shader_bench [-- THREADS [SIZE]]`

use std::time::Instant;

use glint::scene::toml::LoadOptions;
use glint::{Backend, RenderSettings, ShadingModel};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let threads: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(2);
    let size: u32 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(1024);
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/shaders/lecture-phong.toml");
    let mut scene = glint::scene::load(&path, LoadOptions::default())
        .unwrap()
        .scene;
    // 1000 × 500 segments: 1M triangles
    scene.meshes[0].data = glint::primitives::uv_sphere(1.0, 1000, 500);
    let mut builtin = scene.clone();
    builtin.program = None;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    println!(
        "{} triangles, {size}², {threads} threads, median of 5",
        scene.triangle_count()
    );
    for backend in [Backend::RayTrace, Backend::Raster] {
        let s = RenderSettings {
            width: size,
            height: size,
            backend,
            shading: ShadingModel::Phong,
            shadows: false,
            ..RenderSettings::default()
        };
        let mut times = [Vec::new(), Vec::new()];
        let mut sums = [0.0f64; 2];
        for _ in 0..5 {
            for (k, sc) in [&builtin, &scene].into_iter().enumerate() {
                let t = Instant::now();
                let out = pool.install(|| glint::render(sc, &s)).unwrap();
                times[k].push(t.elapsed().as_secs_f64());
                sums[k] = out.image.rgb.iter().map(|c| c.x as f64).sum();
            }
        }
        let med = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let (b, p) = (med(&mut times[0]), med(&mut times[1]));
        println!(
            "{backend:?}: built-in Phong {:.1} ms, lecture program {:.1} ms, ratio {:.2} (red sums {:.3} / {:.3})",
            b * 1e3,
            p * 1e3,
            p / b,
            sums[0],
            sums[1]
        );
    }
}
