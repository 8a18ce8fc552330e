//! Times both backends on one scene at several mesh sizes: an icosphere of
//! subdivisions 4..=8 (20·4^n triangles, 1.3M at 8) filling most of a
//! 1024×1024 image, one point light, Phong (or the model given).
//!
//! ```sh
//! cargo run --release --example raster_bench               # phong, subdivisions 4..=8
//! cargo run --release --example raster_bench -- gouraud 6 8
//! cargo run --release --example raster_bench -- phong 8 8 raster   # one backend only
//! ```
//!
//! Set-up is the backend's `build` figure (BVH build, or vertex stage,
//! clipping and binning), render the rest until the image is in memory;
//! preparing the world-space geometry (shared by both) is shown apart.
//! "cpu" is the processor time of the whole `glint::render` call summed
//! over threads (Linux; from /proc/self/task/*/schedstat), a figure that
//! other load on the machine inflates less than wall time. The scene is
//! built outside the timings. Nothing is asserted.

use glint::prelude::*;
use glint::primitives;

/// Processor time of this process so far, in ms (0 where unknown).
fn cpu_ms() -> f64 {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return 0.0;
    };
    let mut ns = 0u64;
    for t in tasks.flatten() {
        if let Ok(s) = std::fs::read_to_string(t.path().join("schedstat")) {
            ns += s
                .split_whitespace()
                .next()
                .and_then(|v| v.parse::<u64>().ok())
                .unwrap_or(0);
        }
    }
    ns as f64 / 1e6
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let model: ShadingModel = args
        .first()
        .map(|s| s.parse().expect("flat, gouraud or phong"))
        .unwrap_or(ShadingModel::Phong);
    let lo: u32 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(4);
    let hi: u32 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(8);
    let only: Option<Backend> = args.get(3).map(|s| match s.as_str() {
        "raster" => Backend::Raster,
        _ => Backend::RayTrace,
    });
    let (w, h) = (1024, 1024);
    println!(
        "{w}×{h}, {model}, {} threads; times in ms (best of 3)",
        rayon::current_num_threads()
    );
    println!(
        "{:>4} {:>9} | {:>7} | {:>8} {:>8} {:>8} {:>7} | {:>8} {:>8} {:>8} {:>7}",
        "subd",
        "triangles",
        "prepare",
        "rt setup",
        "rt rend",
        "rt total",
        "rt cpu",
        "ra setup",
        "ra rend",
        "ra total",
        "ra cpu"
    );
    for n in lo..=hi {
        let mut scene = Scene::default();
        let m = scene.add_material(
            Material::lecture(Vec3::new(1.0, 0.3, 0.0)).with_specular(Vec3::splat(0.8), 40.0),
        );
        scene
            .meshes
            .push(Mesh::new("ball", primitives::icosphere(1.0, n), m));
        scene
            .lights
            .push(Light::point(Vec3::new(3.0, 4.0, 5.0), Vec3::splat(0.8)));
        scene.ambient = Vec3::splat(0.2);
        scene.camera = Camera {
            position: Vec3::new(0.0, 0.0, 2.8),
            ..Camera::default()
        };
        let best = |backend| {
            if only.is_some_and(|o| o != backend) {
                return (glint::RenderStats::default(), 0.0);
            }
            let s = RenderSettings {
                width: w,
                height: h,
                shading: model,
                backend,
                ..RenderSettings::default()
            };
            (0..3)
                .map(|_| {
                    let c0 = cpu_ms();
                    let stats = glint::render(&scene, &s).unwrap().stats;
                    (stats, cpu_ms() - c0)
                })
                .min_by(|a, b| (a.0.build + a.0.render).cmp(&(b.0.build + b.0.render)))
                .unwrap()
        };
        let (rt, rt_cpu) = best(Backend::RayTrace);
        let (ra, ra_cpu) = best(Backend::Raster);
        let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
        println!(
            "{n:>4} {:>9} | {:>7.1} | {:>8.1} {:>8.1} {:>8.1} {:>7.0} | {:>8.1} {:>8.1} {:>8.1} {:>7.0}",
            ra.triangles.max(rt.triangles),
            ms(ra.prepare.max(rt.prepare)),
            ms(rt.build),
            ms(rt.render),
            ms(rt.build + rt.render),
            rt_cpu,
            ms(ra.build),
            ms(ra.render),
            ms(ra.build + ra.render),
            ra_cpu,
        );
    }
}
