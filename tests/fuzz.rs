//! A mutation fuzzer on stable Rust for the scene loaders: arbitrary and
//! mutated bytes, seeded with the project's own scenes, fed to the loader
//! (and, when a scene loads, to a tiny render). Nothing may panic.
//!
//! The suite runs a short bounded pass. The long run:
//! `GLINT_FUZZ_SECONDS=600 cargo test --release --test fuzz -- --ignored --nocapture`

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::time::{Duration, Instant};

use glint::render::RenderSettings;
use glint::scene::toml::{LoadOptions, parse};

/// splitmix64: the fuzzer's deterministic random numbers.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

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
        spp: loaded.scene.settings.spp.min(4),
        ..loaded.scene.settings.clone()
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

/// The long run, for minutes: `GLINT_FUZZ_SECONDS=600 cargo test --release
/// --test fuzz -- --ignored --nocapture`.
#[test]
#[ignore]
fn toml_loader_long_fuzz() {
    let secs = std::env::var("GLINT_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    let seed = std::env::var("GLINT_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(42);
    let (inputs, loaded) = run(Duration::from_secs(secs), usize::MAX, seed);
    eprintln!("fuzz: {inputs} inputs in {secs} s, {loaded} loaded and rendered, no panic");
}
