//! What derivatives cost a scene program: scenes/shaders/aa-checker (its
//! checker antialiased with `fwidth`, so every record runs as a 2×2 quad
//! of lanes) against the same program with `fwidth(uv)` replaced by a
//! constant (one lane per record), same scene, both backends, median of 5
//! interleaved rounds at 1024 × 768, 2 threads by default.
//!
//! `cargo run --release --example deriv_bench [-- THREADS]`

use std::time::Instant;

use glint::scene::toml::LoadOptions;
use glint::{Backend, RenderSettings, ShadingModel};

fn main() {
    let threads: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(2);
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/shaders");
    let dir = std::env::temp_dir().join(format!("glint-deriv-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for f in ["aa-checker.toml", "aa-checker.frag", "checker.vert"] {
        std::fs::copy(src.join(f), dir.join(f)).unwrap();
    }
    let frag = std::fs::read_to_string(src.join("aa-checker.frag")).unwrap();
    let plain = frag.replace("vec2 w = fwidth(uv);", "vec2 w = vec2(0.02);");
    assert_ne!(
        plain, frag,
        "aa-checker.frag no longer says `vec2 w = fwidth(uv);`"
    );
    std::fs::write(dir.join("plain.frag"), plain).unwrap();
    let toml = std::fs::read_to_string(dir.join("aa-checker.toml")).unwrap();
    std::fs::write(
        dir.join("plain.toml"),
        toml.replace("\"aa-checker.frag\"", "\"plain.frag\""),
    )
    .unwrap();
    let load = |name: &str| {
        glint::scene::load(&dir.join(name), LoadOptions::default())
            .unwrap()
            .scene
    };
    let (quads, plain) = (load("aa-checker.toml"), load("plain.toml"));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    println!("1024 × 768, {threads} threads, median of 5");
    for backend in [Backend::RayTrace, Backend::Raster] {
        let s = RenderSettings {
            width: 1024,
            height: 768,
            backend,
            shading: ShadingModel::Phong,
            shadows: false,
            ..RenderSettings::default()
        };
        let mut times = [Vec::new(), Vec::new()];
        for _ in 0..5 {
            for (k, sc) in [&plain, &quads].into_iter().enumerate() {
                let t = Instant::now();
                pool.install(|| glint::render(sc, &s)).unwrap();
                times[k].push(t.elapsed().as_secs_f64());
            }
        }
        let med = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let (p, q) = (med(&mut times[0]), med(&mut times[1]));
        println!(
            "{backend:?}: without derivatives {:.1} ms, with fwidth (2×2 quads) {:.1} ms, ratio {:.2}",
            p * 1e3,
            q * 1e3,
            q / p
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
