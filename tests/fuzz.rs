//! A mutation fuzzer on stable Rust for the scene loaders: arbitrary and
//! mutated bytes, seeded with the project's own scenes and GLB models,
//! fed to the TOML and glTF loaders (and, when a scene loads, to a tiny
//! render). Nothing may panic; every crash found stays as a regression test.
//!
//! The suite runs a short bounded pass. The long run:
//! `GLINT_FUZZ_SECONDS=600 cargo test --release --test fuzz -- --ignored --nocapture`

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::time::{Duration, Instant};

use glint::scene::toml::{LoadOptions, parse};
use glint::settings::RenderSettings;

#[path = "common/rng.rs"]
mod rng;
use rng::Rng;

const INTERESTING: &[&str] = &[
    "0",
    "-1",
    "1",
    "-0.0",
    "1e39",
    "-1e39",
    "3.4e38",
    "nan",
    "inf",
    "-inf",
    "65536",
    "65537",
    "4294967296",
    "9223372036854775807",
    "1e-45",
    "180",
    "0.0",
    "\"\"",
    "[]",
    "[0, 0, 0]",
    "[1e38, 1e38, 1e38]",
    "{}",
    "true",
    "\"phong\"",
    "\"area\"",
    "\"torus\"",
    "1979-05-27",
];

const TOKENS: &[&str] = &[
    "[",
    "]",
    "[[",
    "]]",
    "{",
    "}",
    "=",
    ",",
    ".",
    "\"",
    "'",
    "\n",
    "#",
    " ",
    "\\",
    "\"\"\"",
    "[render]",
    "[camera]",
    "[[lights]]",
    "[[objects]]",
    "[materials.x]",
    "type = ",
    "samples = ",
    "primitive = ",
    "subdivisions = ",
    "segments = ",
    "material = \"x\"",
    "mesh = \"a.glb\"",
];

/// One mutation of `input`, sometimes splicing in a piece of `other`.
fn mutate(rng: &mut Rng, input: &[u8], other: &[u8]) -> Vec<u8> {
    let mut v = input.to_vec();
    for _ in 0..1 + rng.below(4) {
        let len = v.len();
        match rng.below(7) {
            0 if len > 0 => {
                let i = rng.below(len);
                v[i] ^= 1 << rng.below(8);
            }
            1 if len > 0 => {
                let i = rng.below(len);
                let n = rng.below(16).min(len - i);
                v.drain(i..i + n);
            }
            2 => {
                let i = rng.below(len + 1);
                let t = TOKENS[rng.below(TOKENS.len())].as_bytes();
                v.splice(i..i, t.iter().copied());
            }
            3 => {
                // Replace a number with an interesting value.
                let starts: Vec<usize> = (0..len)
                    .filter(|&i| {
                        v[i].is_ascii_digit() && (i == 0 || !v[i - 1].is_ascii_alphanumeric())
                    })
                    .collect();
                if !starts.is_empty() {
                    let s = starts[rng.below(starts.len())];
                    let mut e = s;
                    while e < len
                        && (v[e].is_ascii_digit() || v[e] == b'.' || v[e] == b'e' || v[e] == b'-')
                    {
                        e += 1;
                    }
                    let t = INTERESTING[rng.below(INTERESTING.len())].as_bytes();
                    v.splice(s..e, t.iter().copied());
                }
            }
            4 if !other.is_empty() => {
                let a = rng.below(other.len());
                let b = (a + rng.below(256)).min(other.len());
                let i = rng.below(len + 1);
                v.splice(i..i, other[a..b].iter().copied());
            }
            5 if len > 0 => {
                let i = rng.below(len);
                let n = rng.below(64).min(len - i);
                let piece: Vec<u8> = v[i..i + n].to_vec();
                v.splice(i..i, piece);
            }
            _ => {
                let i = rng.below(len + 1);
                v.insert(i, rng.next() as u8);
            }
        }
    }
    v
}

fn seeds() -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    for p in paths {
        out.push(std::fs::read(p).unwrap());
    }
    out.push(
        br#"[render]
width = 8
height = 8
spp = 2
shadows = true
background = [0.1, 0.2, 0.3]
seed = 3
[camera]
position = [0, 1, 4]
up = [0, 1, 0]
fov_y = 45
near = 0.1
far = 100
[ambient]
intensity = [0.3, 0.3, 0.3]
[[lights]]
type = "directional"
direction = [0, 1, 0.5]
[[lights]]
type = "point"
position = [2, 3, 4]
attenuation = [1, 0, 0.1]
[[lights]]
type = "area"
center = [0, 3, 0]
edge_u = [1, 0, 0]
edge_v = [0, 0, 1]
samples = 4
[materials.x]
ka = [1, 0.3, 0]
kd = [1, 0.3, 0]
ks = [1, 1, 1]
shininess = 50
[[objects]]
primitive = "torus"
segments = 8
sides = 6
material = "x"
rotation_axis = [1, 0, 0]
rotation_degrees = 30
scale = [1, 2, 1]
[[objects]]
primitive = "icosphere"
subdivisions = 1
translation = [0, -1, 0]
"#
        .to_vec(),
    );
    out
}

/// Loads (and if it loads, renders tiny) one input; returns whether it
/// loaded. Panics propagate to the caller's catch_unwind.
fn exercise(input: &[u8]) -> bool {
    let Ok(text) = std::str::from_utf8(input) else {
        return false;
    };
    let options = LoadOptions {
        max_primitive_triangles: 200_000,
        ..LoadOptions::default()
    };
    let Ok(loaded) = parse(text, Path::new("fuzz.toml"), options) else {
        return false;
    };
    let settings = RenderSettings {
        width: 8,
        height: 6,
        spp: loaded.scene.render.settings().spp.min(4),
        ..loaded.scene.render.settings()
    };
    let _ = glint::render(&loaded.scene, &settings);
    true
}

fn run(budget: Duration, max_inputs: usize, seed: u64) -> (usize, usize) {
    let seeds = seeds();
    let mut rng = Rng(seed);
    let start = Instant::now();
    let (mut inputs, mut loaded) = (0, 0);
    let mut pool: Vec<Vec<u8>> = seeds.clone();
    while inputs < max_inputs && start.elapsed() < budget {
        let base = &pool[rng.below(pool.len())];
        let other = &seeds[rng.below(seeds.len())];
        let input = if rng.below(50) == 0 {
            (0..rng.below(200)).map(|_| rng.next() as u8).collect()
        } else {
            mutate(&mut rng, base, other)
        };
        let result = catch_unwind(AssertUnwindSafe(|| exercise(&input)));
        inputs += 1;
        match result {
            Ok(true) => {
                loaded += 1;
                // Keep inputs that still load: they reach deeper code.
                if pool.len() < 512 {
                    pool.push(input);
                }
            }
            Ok(false) => {}
            Err(_) => panic!(
                "the loader panicked on input {inputs} (seed {seed}):\n{}",
                String::from_utf8_lossy(&input)
            ),
        }
    }
    (inputs, loaded)
}

#[test]
fn toml_loader_survives_mutated_scenes() {
    let (inputs, loaded) = run(Duration::from_secs(20), 30_000, 1);
    eprintln!("fuzz: {inputs} inputs, {loaded} loaded and rendered");
    assert!(
        inputs >= 5000,
        "the bounded run is too short ({inputs} inputs)"
    );
    assert!(loaded > 50, "mutations keep some scenes valid ({loaded})");
}

/// A binary mutation: flip bits, cut, duplicate, or overwrite a 32-bit
/// little-endian word (GLB lengths, offsets, counts) with a boundary value.
fn mutate_binary(rng: &mut Rng, input: &[u8], other: &[u8]) -> Vec<u8> {
    const WORDS: &[u32] = &[
        0,
        1,
        3,
        4,
        12,
        0x7fff_ffff,
        0x8000_0000,
        0xffff_ffff,
        0x4e4f_534a,
        0x004e_4942,
        1 << 20,
    ];
    let mut v = input.to_vec();
    for _ in 0..1 + rng.below(3) {
        let len = v.len();
        match rng.below(5) {
            0 if len >= 4 => {
                let i = rng.below(len - 3) & !3;
                let w = WORDS[rng.below(WORDS.len())];
                v[i..i + 4].copy_from_slice(&w.to_le_bytes());
            }
            1 if len > 0 => {
                let i = rng.below(len);
                v[i] ^= 1 << rng.below(8);
            }
            2 if len > 0 => {
                v.truncate(rng.below(len));
            }
            3 if len > 0 => {
                let i = rng.below(len);
                let n = rng.below(64).min(len - i);
                v.drain(i..i + n);
            }
            _ => v = mutate(rng, &v, other),
        }
    }
    v
}

fn gltf_seeds() -> Vec<Vec<u8>> {
    use glint::scene::Material;
    use glint::scene::glb::{GlbMesh, glb_bytes};
    let cube = glint::primitives::cube(1.0);
    let ball = glint::primitives::icosphere(1.0, 1);
    let mut knot = glint::primitives::torus(1.0, 0.3, 6, 4);
    knot.normals = None;
    let m = Material::default().with_specular(glint::Vec3::splat(0.5), 20.0);
    let moved = glint::Mat4::from_translation(glint::Vec3::new(1.0, 2.0, 3.0));
    // Draco (Edgebreaker and sequential), meshopt and quantized models.
    let compressed = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/compressed");
    let compressed = [
        "parts-draco.glb",
        "parts-draco-seq.glb",
        "parts-meshopt.glb",
        "parts-quantized.glb",
    ]
    .map(|f| std::fs::read(compressed.join(f)).unwrap());
    let mut seeds = vec![
        glb_bytes(&[GlbMesh::new(&cube)]),
        glb_bytes(&[GlbMesh::new(&ball).with_material(&m), GlbMesh::new(&knot).with_transform(moved)]),
        br#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0,"translation":[0,0,-1]}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0},"mode":5}]}],
"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
"bufferViews":[{"buffer":0,"byteLength":48}],
"buffers":[{"byteLength":48,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAACAPwAAgD8AAAAA"}]}"#
            .to_vec(),
    ];
    seeds.extend(compressed);
    // A real textured asset: images, samplers, textures, TEXCOORD_0.
    let textured =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/assets/BoxTextured/BoxTextured.glb");
    seeds.push(std::fs::read(textured).unwrap());
    seeds
}

fn exercise_gltf(input: &[u8]) -> bool {
    use glint::scene::gltf::{GltfOptions, load_bytes};
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-gltf");
    let name = if input.first() == Some(&b'{') {
        "fuzz.gltf"
    } else {
        "fuzz.glb"
    };
    let Ok(model) = load_bytes(input, &dir.join(name), &GltfOptions::default()) else {
        return false;
    };
    let mut scene = glint::scene::Scene {
        materials: model.materials.clone(),
        ..Default::default()
    };
    for m in model.meshes {
        if m.data.triangles.len() > 100_000 {
            return true;
        }
        scene.meshes.push(glint::scene::Mesh {
            name: m.name,
            data: m.data,
            transform: m.transform,
            material: m.material,
        });
    }
    scene.lights = model.lights;
    let settings = RenderSettings {
        width: 8,
        height: 6,
        ..RenderSettings::default()
    };
    let _ = glint::render(&scene, &settings);
    true
}

fn run_gltf(budget: Duration, max_inputs: usize, seed: u64) -> (usize, usize) {
    let seeds = gltf_seeds();
    let mut rng = Rng(seed);
    let (mut inputs, mut loaded) = (0, 0);
    let start = Instant::now();
    while inputs < max_inputs && start.elapsed() < budget {
        let base = &seeds[rng.below(seeds.len())];
        let other = &seeds[rng.below(seeds.len())];
        let input = mutate_binary(&mut rng, base, other);
        match catch_unwind(AssertUnwindSafe(|| exercise_gltf(&input))) {
            Ok(ok) => loaded += ok as usize,
            Err(_) => panic!(
                "the glTF loader panicked on input {inputs} (seed {seed}): {:?}",
                String::from_utf8_lossy(&input)
            ),
        }
        inputs += 1;
    }
    (inputs, loaded)
}

#[test]
fn gltf_loader_survives_mutated_models() {
    for s in &gltf_seeds() {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-gltf");
        let name = if s[0] == b'{' {
            "seed.gltf"
        } else {
            "seed.glb"
        };
        let r = glint::scene::gltf::load_bytes(s, &dir.join(name), &Default::default());
        assert!(r.is_ok(), "every seed loads: {:?}", r.err());
    }
    let (inputs, loaded) = run_gltf(Duration::from_secs(20), 100_000, 7);
    eprintln!("fuzz glTF: {inputs} inputs, {loaded} loaded");
    assert!(
        inputs >= 10_000 && loaded > 100,
        "{inputs} inputs, {loaded} loaded"
    );
}

/// Found by the fuzzer: gltf-json's validation indexed `accessors` with an
/// out-of-range POSITION index and panicked.
#[test]
fn regression_position_accessor_out_of_range() {
    let json = br#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}]}"#;
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-gltf");
    let e = glint::scene::gltf::load_bytes(json, &dir.join("r.gltf"), &Default::default())
        .expect_err("refused");
    let msg = e.to_string();
    assert!(
        msg.contains("meshes[0].primitives[0].attributes.POSITION") && msg.contains("accessors[0]"),
        "{msg}"
    );
}

/// The long run, for minutes: `GLINT_FUZZ_SECONDS=600 cargo test --release
/// --test fuzz -- --ignored --nocapture`.
#[test]
#[ignore]
fn loaders_long_fuzz() {
    let secs = std::env::var("GLINT_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    let seed = std::env::var("GLINT_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(42);
    let (inputs, loaded) = run(Duration::from_secs(secs / 2), usize::MAX, seed);
    eprintln!(
        "fuzz TOML: {inputs} inputs in {} s, {loaded} loaded and rendered, no panic",
        secs / 2
    );
    let (inputs, loaded) = run_gltf(Duration::from_secs(secs / 2), usize::MAX, seed);
    eprintln!(
        "fuzz glTF: {inputs} inputs in {} s, {loaded} loaded and rendered, no panic",
        secs / 2
    );
}
