//! Any bytes as a TOML scene: loading must fail cleanly or succeed, and a
//! loaded scene must render (tiny) without panicking.
#![no_main]

use std::path::Path;

use glint::settings::RenderSettings;
use glint::scene::toml::{LoadOptions, parse};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let options = LoadOptions {
        max_primitive_triangles: 200_000,
        ..LoadOptions::default()
    };
    if let Ok(loaded) = parse(text, Path::new("fuzz.toml"), options) {
        let settings = RenderSettings {
            width: 8,
            height: 6,
            spp: loaded.scene.render.settings().spp.min(4),
            ..loaded.scene.render.settings()
        };
        let _ = glint::render(&loaded.scene, &settings);
    }
});
