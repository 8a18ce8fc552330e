//! Builds the list of the files under `scenes/` for the binary to embed
//! (`include_bytes!`), so that an installed `glint` renders the gallery
//! and its meshes from any folder (src/cli/scenes.rs).

use std::path::{Path, PathBuf};

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(read) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in read.flatten() {
        let p = entry.path();
        if p.is_dir() {
            walk(&p, out);
        } else if p.is_file() {
            out.push(p);
        }
    }
}

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    let scenes = root.join("scenes");
    println!("cargo:rerun-if-changed=scenes");
    let mut files = Vec::new();
    walk(&scenes, &mut files);
    files.sort();
    let mut code = String::from(
        "/// Every file under scenes/, by its path relative to scenes/.\npub const FILES: &[(&str, &[u8])] = &[\n",
    );
    for f in &files {
        let rel = f.strip_prefix(&scenes).unwrap();
        let rel: Vec<String> = rel
            .components()
            .map(|c| c.as_os_str().to_string_lossy().into_owned())
            .collect();
        code += &format!(
            "    ({:?}, include_bytes!({:?})),\n",
            rel.join("/"),
            f.display().to_string()
        );
    }
    code += "];\n";
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap()).join("embedded_scenes.rs");
    std::fs::write(out, code).unwrap();
}
