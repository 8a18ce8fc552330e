//! Any bytes as a .glb model: loading must fail cleanly or succeed.
#![no_main]

use glint::scene::gltf::{GltfOptions, load_bytes};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let name = if data.first() == Some(&b'{') { "fuzz.gltf" } else { "fuzz.glb" };
    let dir = std::env::temp_dir();
    let _ = load_bytes(data, &dir.join(name), &GltfOptions::default());
});
