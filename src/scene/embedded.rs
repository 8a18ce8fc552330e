//! Files built into the program (every file under `scenes/`): the
//! gallery's scenes, their meshes, textures and shader sources, read by
//! an installed binary from any folder.

use std::path::Path;

/// The pseudo folder of files built into a program
/// ([`toml::LoadOptions::embedded`]): a scene there is named
/// `<built-in>/still.toml` and its meshes are looked up among the
/// embedded files.
pub const EMBEDDED_ROOT: &str = "<built-in>";

/// Files built into a program: (path relative to [`EMBEDDED_ROOT`], bytes).
pub type EmbeddedFiles = &'static [(&'static str, &'static [u8])];

/// The bytes of the embedded file `path` names (`<built-in>/meshes/x.glb`).
pub fn embedded_file(files: EmbeddedFiles, path: &Path) -> Option<&'static [u8]> {
    let rel = path.strip_prefix(EMBEDDED_ROOT).ok()?;
    let rel: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let rel = rel.join("/");
    files.iter().find(|(n, _)| *n == rel).map(|(_, b)| *b)
}
