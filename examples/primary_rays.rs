//! Times glint's primary-ray render on the benchmark scene: an irregular
//! noise-displaced sphere of about N triangles filling a 1024² view, Phong,
//! one point light, 1 spp, no shadows.
//!
//! ```text
//! cargo run --release --example primary_rays -- --triangles 1000000 [--size 1024]
//!     [--threads 2] [--reps 5] [--paths plain,packets] [--simd avx512|avx2|portable]
//!     [--quality medium|binned-sah|...] [--trace-reps N] [--check]
//! ```
//!
//! For each path it prints build ms, the best render ms of `--reps`
//! renders (everything after the build until the image is in memory),
//! Mrays/s (primary rays / render time), bytes per triangle of what the
//! path reads (BVH + triangle table), and with `--check` whether the
//! images agree byte for byte. The last line is one JSON object per path.

use std::time::Instant;

use glint::film::Region;
use glint::geometry::Geometry;
use glint::progress::NoProgress;
use glint::raytrace::{self, BuildQuality, Bvh, Simd, Traversal};
use glint::render::{Engine, render_engine};

type Res<T> = Result<T, Box<dyn std::error::Error + Send + Sync>>;

fn main() -> Res<()> {
    let mut triangles = 1_000_000usize;
    let mut size = 1024u32;
    let mut threads = 2usize;
    let mut reps = 5usize;
    let mut paths = "plain,packets".to_string();
    let mut simd = Simd::detect();
    let mut quality = BuildQuality::Medium;
    let mut check = false;
    let mut trace_reps = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut val = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--triangles" => triangles = val()?.parse()?,
            "--size" => size = val()?.parse()?,
            "--threads" => threads = val()?.parse()?,
            "--reps" => reps = val()?.parse()?,
            "--paths" => paths = val()?,
            "--simd" => {
                simd = match val()?.as_str() {
                    "avx512" => Simd::Avx512,
                    "avx2" => Simd::Avx2,
                    "portable" => Simd::Portable,
                    s => return Err(format!("unknown --simd {s}").into()),
                }
            }
            "--quality" => {
                quality = match val()?.as_str() {
                    "fastest" => BuildQuality::Fastest,
                    "fast" => BuildQuality::Fast,
                    "medium" => BuildQuality::Medium,
                    "slow" => BuildQuality::Slow,
                    "binned-sah" => BuildQuality::BinnedSah,
                    s => return Err(format!("unknown --quality {s}").into()),
                }
            }
            "--trace-reps" => trace_reps = Some(val()?.parse::<usize>()?),
            "--check" => check = true,
            _ => return Err(format!("unknown argument {a}").into()),
        }
    }
    if !simd.available() {
        return Err(format!("this CPU cannot run the {} kernel", simd.name()).into());
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| -> Res<()> {
        let t0 = Instant::now();
        let scene = glint::workload::primary_ray_scene(triangles, size, 1);
        let geometry = Geometry::from_scene(&scene);
        let tris = geometry.triangle_count();
        eprintln!(
            "scene: {tris} triangles, {size}x{size}, {threads} threads, made in {:.0} ms",
            t0.elapsed().as_secs_f64() * 1e3
        );
        let bvh = Bvh::build(&geometry, quality);
        let build_ms = bvh.build_time.as_secs_f64() * 1e3;
        let settings = scene.render.settings();
        let region = Region::full(size, size);
        let mut json = Vec::new();
        let mut images = Vec::new();
        for name in paths.split(',') {
            let traversal = match name {
                "plain" => Traversal::Plain,
                "packets" => Traversal::Packets(simd),
                s => return Err(format!("unknown path {s}").into()),
            };
            let mut best = f64::INFINITY;
            let mut best_cpu = f64::INFINITY;
            let mut last = None;
            for _ in 0..reps.max(1) {
                let cpu0 = cpu_ns();
                let engine = Engine::RayTrace {
                    bvh: Some(&bvh),
                    traversal,
                };
                let out =
                    render_engine(&scene, &geometry, &settings, Some(region), &NoProgress, engine)?;
                best_cpu = best_cpu.min((cpu_ns() - cpu0) as f64 * 1e-6);
                best = best.min(out.stats.render.as_secs_f64() * 1e3);
                last = Some(out);
            }
            let out = last.expect("at least one rep");
            let mut trace_best = f64::INFINITY;
            for _ in 0..trace_reps.unwrap_or(reps).max(1) {
                let t = Instant::now();
                let hits = raytrace::primary_hits(&bvh, &scene.camera, size, size, region, traversal);
                trace_best = trace_best.min(t.elapsed().as_secs_f64() * 1e3);
                std::hint::black_box(hits);
            }
            let mrays = out.stats.camera_rays as f64 / (best * 1e3);
            let bytes = out.stats.accel_bytes as f64 / tris as f64;
            let hits = out.image.triangle.iter().filter(|&&t| t != u32::MAX).count();
            eprintln!(
                "{:<16} build {build_ms:8.1} ms  render {best:8.1} ms (cpu {best_cpu:8.1} ms)  {mrays:6.2} Mrays/s  {bytes:5.1} B/tri  ({:.0}% of pixels hit); trace only {trace_best:.1} ms",
                traversal.name(),
                100.0 * hits as f64 / (size as f64 * size as f64)
            );
            json.push(format!(
                "{{\"path\":\"{}\",\"triangles\":{tris},\"width\":{size},\"height\":{size},\"threads\":{threads},\"build_ms\":{build_ms:.2},\"render_ms\":{best:.2},\"render_cpu_ms\":{best_cpu:.2},\"mrays_per_s\":{mrays:.3},\"trace_only_ms\":{trace_best:.2},\"bytes_per_triangle\":{bytes:.1}}}",
                traversal.name()
            ));
            images.push((traversal.name(), out.image));
        }
        if check && images.len() > 1 {
            let (n0, i0) = &images[0];
            for (n, img) in &images[1..] {
                let same_rgb = i0.to_rgb8(false) == img.to_rgb8(false);
                let same_tri = i0.triangle == img.triangle;
                let same_f = i0.rgb == img.rgb;
                eprintln!("check {n0} vs {n}: bytes {same_rgb}, triangles {same_tri}, floats {same_f}");
            }
        }
        println!("[{}]", json.join(","));
        Ok(())
    })
}

/// On-CPU nanoseconds of all this process's threads so far (Linux
/// schedstat; 0 elsewhere). Unlike wall time, it does not count waiting
/// for a core on a shared machine.
fn cpu_ns() -> u64 {
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return 0;
    };
    dir.filter_map(|e| e.ok())
        .filter_map(|e| std::fs::read_to_string(e.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<u64>().ok())
        .sum()
}
