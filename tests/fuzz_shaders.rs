//! A bounded, deterministic mutation fuzzer for scene programs' GLSL, the
//! stable counterpart of `fuzz/fuzz_targets/shader_source.rs`: a fixed
//! number of mutated fragment shaders (seeded with the fuzz scene's own
//! and every `.frag` of `scenes/shaders/`), each put into the scene of
//! `tests/data/fuzz_shaders/` and taken through what the CLI does: parse,
//! validate, compile and link, check the bindings, a tiny render that
//! runs both stages. Nothing may panic; a compile error must name a
//! shader file on one line.
//!
//! The long run: `GLINT_FUZZ_SHADERS=100000 cargo test --release --test
//! fuzz_shaders -- --nocapture`.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::time::Instant;

use glint::scene::toml::{LoadOptions, parse};
use glint::scene::{EMBEDDED_ROOT, Scene};

static FILES: &[(&str, &[u8])] = &[
    ("s.vert", include_bytes!("data/fuzz_shaders/s.vert")),
    ("s.frag", include_bytes!("data/fuzz_shaders/s.frag")),
];
const SCENE: &str = include_str!("data/fuzz_shaders/scene.toml");

#[path = "common/rng.rs"]
mod rng;
use rng::Rng;

const TOKENS: &[&str] = &[
    "(",
    ")",
    "{",
    "}",
    "[",
    "]",
    ";",
    ",",
    ".",
    "=",
    "+",
    "-",
    "*",
    "/",
    "%",
    "<",
    ">",
    "!",
    "&&",
    "||",
    "?",
    ":",
    "\n",
    " ",
    "#",
    "#version 300 es\n",
    "#version 330\n",
    "#version 100\n",
    "#define X 1\n",
    "float",
    "int",
    "vec2",
    "vec3",
    "vec4",
    "mat3",
    "mat4",
    "bool",
    "void",
    "uniform",
    "varying",
    "attribute",
    "in",
    "out",
    "flat",
    "const",
    "struct S { float x; };",
    "for (int i = 0; i < 100000; i++) {",
    "while (true) {",
    "do {",
    "} while (false);",
    "break;",
    "continue;",
    "return;",
    "discard;",
    "if (",
    "else",
    "gl_FragColor",
    "gl_FragCoord",
    "gl_FrontFacing",
    "gl_Position",
    "texture2D(",
    "sampler2D",
    "dFdx(",
    "fwidth(",
    "glint_visibility(",
    "main",
    "normalize(",
    "inversesqrt(",
    "pow(",
    "sqrt(-1.0)",
    "1.0 / 0.0",
    "0.0 / 0.0",
    "1e38",
    "-1e38",
    "[4096]",
    "[4097]",
    "[0]",
    "[-1]",
    "[100000]",
    "uColor",
    "vN",
    "vUV",
    "uCount",
    "uBands",
    ".xyzw",
    ".xxxx",
    ".s",
    "++",
    "--",
    "+=",
    "float f(float x) { return f(x); }\n",
];

/// One mutation of `input`, sometimes splicing in a piece of `other`.
fn mutate(rng: &mut Rng, input: &[u8], other: &[u8]) -> Vec<u8> {
    let mut v = input.to_vec();
    for _ in 0..1 + rng.below(2) {
        let len = v.len();
        match rng.below(6) {
            0 if len > 0 => {
                let i = rng.below(len);
                v[i] ^= 1 << rng.below(7);
            }
            1 if len > 0 => {
                let i = rng.below(len);
                let n = rng.below(24).min(len - i);
                v.drain(i..i + n);
            }
            2 | 3 => {
                let i = rng.below(len + 1);
                let t = TOKENS[rng.below(TOKENS.len())].as_bytes();
                v.splice(i..i, t.iter().copied());
            }
            4 if !other.is_empty() => {
                let a = rng.below(other.len());
                let b = (a + rng.below(128)).min(other.len());
                let i = rng.below(len + 1);
                v.splice(i..i, other[a..b].iter().copied());
            }
            _ if len > 0 => {
                let i = rng.below(len);
                let n = rng.below(48).min(len - i);
                let piece: Vec<u8> = v[i..i + n].to_vec();
                v.splice(i..i, piece);
            }
            _ => v.push(rng.next() as u8),
        }
    }
    v
}

fn seeds() -> Vec<Vec<u8>> {
    let mut out = vec![FILES[1].1.to_vec()];
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz_shaders");
    let shaders = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/shaders");
    for dir in [data, shaders] {
        let mut paths: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "frag"))
            .collect();
        paths.sort();
        out.extend(paths.into_iter().map(|p| std::fs::read(p).unwrap()));
    }
    out
}

fn scene() -> Scene {
    let options = LoadOptions {
        embedded: FILES,
        ..LoadOptions::default()
    };
    let path = Path::new(EMBEDDED_ROOT).join("scene.toml");
    parse(SCENE, &path, options)
        .expect("the fuzz scene loads")
        .scene
}

/// What happened to one input.
#[derive(Debug, PartialEq)]
enum Outcome {
    NotText,
    Refused,
    Rendered,
    RenderFailed,
}

/// One input through the CLI's path; `Err` for a broken promise.
fn one(base: &Scene, data: &[u8]) -> Result<Outcome, String> {
    let Ok(text) = std::str::from_utf8(data) else {
        return Ok(Outcome::NotText);
    };
    let mut scene = base.clone();
    let program = scene.program.as_mut().unwrap();
    program.fragment.path = "fuzz.frag".into();
    program.fragment.text = text.to_string();
    match program.compile() {
        Err(e) => {
            if !(e.starts_with("fuzz.frag") || e.contains("s.vert")) || e.contains('\n') {
                return Err(format!(
                    "a compile error names no shader file on one line: {e:?}"
                ));
            }
            Ok(Outcome::Refused)
        }
        Ok(p) => {
            let _ = program.check(&p, scene.lights.len());
            match glint::render(&scene, &scene.render.settings()) {
                Ok(_) => Ok(Outcome::Rendered),
                Err(e) if e.to_string().trim().is_empty() => Err("an empty render error".into()),
                Err(_) => Ok(Outcome::RenderFailed),
            }
        }
    }
}

fn run(count: usize, seed: u64) -> Vec<(Outcome, usize)> {
    let base = scene();
    let seeds = seeds();
    let mut rng = Rng(seed);
    let mut tally: Vec<(Outcome, usize)> = Vec::new();
    let mut failures = Vec::new();
    let mut current = seeds[0].clone();
    for k in 0..count {
        if k % 8 == 0 {
            current = seeds[rng.below(seeds.len())].clone();
        }
        let other = &seeds[rng.below(seeds.len())];
        let input = mutate(&mut rng, &current, other);
        let r = catch_unwind(AssertUnwindSafe(|| one(&base, &input)));
        match r {
            Ok(Ok(o)) => {
                if o == Outcome::Rendered {
                    current = input.clone(); // keep what still works
                }
                match tally.iter_mut().find(|(t, _)| *t == o) {
                    Some((_, n)) => *n += 1,
                    None => tally.push((o, 1)),
                }
            }
            Ok(Err(why)) => failures.push(format!(
                "{why}\n--- input ---\n{}",
                String::from_utf8_lossy(&input)
            )),
            Err(_) => failures.push(format!("PANIC on:\n{}", String::from_utf8_lossy(&input))),
        }
        if failures.len() >= 3 {
            break;
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n=====\n"));
    tally
}

#[test]
fn every_seed_renders_or_is_refused_cleanly() {
    let base = scene();
    for s in seeds() {
        one(&base, &s).unwrap();
    }
    // The fuzz scene's own program renders: the fuzzer starts from a working shader.
    assert_eq!(one(&base, FILES[1].1).unwrap(), Outcome::Rendered);
}

#[test]
fn shader_sources_survive_mutation() {
    let count = std::env::var("GLINT_FUZZ_SHADERS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(8000);
    let start = Instant::now();
    let tally = run(count, 14);
    eprintln!(
        "fuzz_shaders: {count} inputs in {:.1} s: {tally:?}",
        start.elapsed().as_secs_f64()
    );
    let rendered = tally
        .iter()
        .find(|(o, _)| *o == Outcome::Rendered)
        .map_or(0, |t| t.1);
    assert!(rendered > 0, "no mutated input rendered: {tally:?}");
}
