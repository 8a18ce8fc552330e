//! Times only the 1-spp camera packets (`raytrace::primary_hits` with the
//! default traversal) on a scene, for quick old-against-new runs:
//!
//! ```text
//! cargo run --release --example packet_rate -- SCENE.toml [--threads 2] [--reps 9]
//! ```
//!
//! Prints the build ms, each rep's wall ms, the median, Mrays/s, the
//! median CPU ms of all threads and a hash of every hit's bits.

use std::time::Instant;

use glint::film::Region;
use glint::geometry::Geometry;
use glint::raytrace::wide::build::Options;
use glint::raytrace::{self, Bvh, Traversal};
use glint::scene::toml::LoadOptions;

type Res<T> = Result<T, Box<dyn std::error::Error + Send + Sync>>;

fn cpu_ns() -> u64 {
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return 0;
    };
    dir.filter_map(|e| e.ok())
        .filter_map(|e| std::fs::read_to_string(e.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<u64>().ok())
        .sum()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Res<()> {
    let mut args = std::env::args().skip(1);
    let scene_path = args
        .next()
        .ok_or("usage: packet_rate SCENE.toml [--threads N] [--reps N]")?;
    let (mut threads, mut reps) = (2usize, 9usize);
    while let Some(k) = args.next() {
        let v = args.next().ok_or(format!("{k} needs a value"))?;
        match k.as_str() {
            "--threads" => threads = v.parse()?,
            "--reps" => reps = v.parse::<usize>()?.max(1),
            _ => return Err(format!("unknown argument {k}").into()),
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let scene =
        glint::scene::load(std::path::Path::new(&scene_path), LoadOptions::default())?.scene;
    let g = Geometry::from_scene(&scene);
    let bvh = pool.install(|| Bvh::build_binned(&g, &Options::default()));
    let st = scene.render.settings();
    let (w, h) = (st.width, st.height);
    let cam = &scene.camera;
    let (mut ms, mut cpu) = (Vec::new(), Vec::new());
    let mut hash = 0u64;
    for _ in 0..reps {
        let c = cpu_ns();
        let t = Instant::now();
        let hits = pool.install(|| {
            raytrace::primary_hits(&bvh, cam, w, h, Region::full(w, h), Traversal::default())
        });
        ms.push(t.elapsed().as_secs_f64() * 1e3);
        cpu.push((cpu_ns() - c) as f64 * 1e-6);
        hash = 0xcbf2_9ce4_8422_2325;
        for hit in &hits {
            let bits = hit.map_or([u32::MAX; 4], |h| {
                [h.tri, h.t.to_bits(), h.b1.to_bits(), h.b2.to_bits()]
            });
            for b in bits {
                hash = (hash ^ b as u64).wrapping_mul(0x100_0000_01b3);
            }
        }
    }
    let each: Vec<String> = ms.iter().map(|m| format!("{m:.1}")).collect();
    let med = median(ms);
    println!(
        "build {:.0} ms; packets ms [{}] median {med:.2} = {:.2} Mrays/s, cpu {:.1} ms; hash {hash:016x}",
        bvh.build_time.as_secs_f64() * 1e3,
        each.join(" "),
        (w as f64 * h as f64) / (med * 1e3),
        median(cpu),
    );
    Ok(())
}
