//! Any bytes as a scene program's fragment shader: the scene of
//! tests/data/fuzz_shaders/ (a small sphere, its vertex shader and
//! bindings) with the fragment source replaced, then what the CLI does:
//! parse, validate, compile and link, check the bindings, and a tiny
//! render that runs both stages. It must succeed or fail with a message
//! naming a shader file; nothing may panic or hang (the instruction
//! budget stops loops). The bounded stable run is tests/fuzz_shaders.rs.
#![no_main]

use std::path::Path;

use glint::scene::EMBEDDED_ROOT;
use glint::scene::toml::{LoadOptions, parse};
use libfuzzer_sys::fuzz_target;

static FILES: &[(&str, &[u8])] = &[
    (
        "s.vert",
        include_bytes!("../../tests/data/fuzz_shaders/s.vert"),
    ),
    (
        "s.frag",
        include_bytes!("../../tests/data/fuzz_shaders/s.frag"),
    ),
];
const SCENE: &str = include_str!("../../tests/data/fuzz_shaders/scene.toml");

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let options = LoadOptions {
        embedded: FILES,
        ..LoadOptions::default()
    };
    let path = Path::new(EMBEDDED_ROOT).join("scene.toml");
    let mut scene = parse(SCENE, &path, options)
        .expect("the fuzz scene loads")
        .scene;
    let program = scene.program.as_mut().expect("a [shader]");
    program.fragment.path = "fuzz.frag".into();
    program.fragment.text = text.to_string();
    match program.compile() {
        Ok(p) => {
            let _ = program.check(&p, scene.lights.len());
            let _ = glint::render(&scene, &scene.render.settings());
        }
        Err(e) => assert!(
            e.contains("fuzz.frag") || e.contains("s.vert"),
            "a compile error names no shader file: {e}"
        ),
    }
});
