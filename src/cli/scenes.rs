//! The gallery's scenes and their meshes, built into the binary (every
//! file under `scenes/`, listed by build.rs), so that an installed
//! `glint gallery` works from any folder. They load under the pseudo
//! folder [`glint::scene::EMBEDDED_ROOT`], which messages name.

use std::path::PathBuf;

use glint::scene::EMBEDDED_ROOT;

mod embedded {
    include!(concat!(env!("OUT_DIR"), "/embedded_scenes.rs"));
}

/// Every embedded file: (path relative to `scenes/`, bytes).
pub const FILES: &[(&str, &[u8])] = embedded::FILES;

/// The embedded `.toml` scenes (top level), sorted by name, as (the
/// pseudo path that names it, its text).
pub fn scenes() -> Vec<(PathBuf, &'static str)> {
    FILES
        .iter()
        .filter(|(name, _)| name.ends_with(".toml") && !name.contains('/'))
        .filter_map(|(name, bytes)| {
            let text = std::str::from_utf8(bytes).ok()?;
            Some((PathBuf::from(EMBEDDED_ROOT).join(name), text))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_gallery_and_its_mesh_are_embedded() {
        let names: Vec<&str> = super::FILES.iter().map(|(n, _)| *n).collect();
        assert!(names.contains(&"still.toml") && names.contains(&"meshes/knot.glb"));
        assert!(super::scenes().len() >= 12);
    }
}
