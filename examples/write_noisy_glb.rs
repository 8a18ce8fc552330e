//! Writes the benchmark mesh (noise-displaced icosphere) as a .glb, for
//! timing `glint render` the way an outside check does:
//!
//! `cargo run --release --example write_noisy_glb -- OUT.glb [TRIANGLES] [--no-normals]`
use glint::scene::glb::{GlbMesh, write_glb};

fn main() -> glint::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = args.first().map(String::as_str).unwrap_or("noisy.glb");
    let tris: usize = args
        .get(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let f = glint::primitives::frequency_for(tris);
    let mut mesh = glint::primitives::noisy_icosphere(1.0, f, 0.08, 1);
    if args.iter().any(|a| a == "--no-normals") {
        mesh.normals = None;
    }
    write_glb(std::path::Path::new(out), &[GlbMesh::new(&mesh)])?;
    println!("wrote {out}: {} triangles", mesh.triangles.len());
    Ok(())
}
