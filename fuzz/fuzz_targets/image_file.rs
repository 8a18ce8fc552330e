//! Any bytes as an image file for `merge` and `compare`: the first byte
//! picks .exr or .png (a real run mostly finds each format by its magic);
//! reading the header, the pixels and planning a merge must fail cleanly
//! or succeed.
#![no_main]

use glint::image_io;
use glint::tiles::{self, TileHeader};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // SAFETY: libFuzzer runs the target on one thread.
    unsafe { std::env::set_var("GLINT_MAX_MEMORY", "256M") };
    let ext = if data.first().is_some_and(|b| b & 1 == 0) { "exr" } else { "png" };
    let path = std::env::temp_dir().join(format!("glint-fuzz-{}.{ext}", std::process::id()));
    if std::fs::write(&path, data).is_err() {
        return;
    }
    if let Ok(header) = image_io::read_header(&path) {
        let _ = tiles::plan(&[TileHeader { path: path.clone(), header }]);
        let _ = image_io::read(&path);
    }
});
