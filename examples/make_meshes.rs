//! Generates the meshes of `scenes/meshes/` (committed, so that scenes and
//! outside checks can use them as glTF files):
//!
//! `cargo run --release --example make_meshes`
//!
//! - `knot.glb`: a trefoil knot tube, 256 × 24 quads (12288 triangles), with
//!   smooth normals and its own Phong material in the glTF `extras`.

use std::f32::consts::TAU;

use glint::Vec3;
use glint::scene::glb::{GlbMesh, write_glb};
use glint::scene::{Material, MeshData};

/// Centre line of the trefoil knot.
fn trefoil(t: f32) -> Vec3 {
    Vec3::new(
        t.sin() + 2.0 * (2.0 * t).sin(),
        t.cos() - 2.0 * (2.0 * t).cos(),
        -(3.0 * t).sin(),
    )
}

/// A tube of `radius` around a closed curve, with frames carried along the
/// curve by parallel transport (twist spread evenly to close the loop).
fn tube(curve: impl Fn(f32) -> Vec3, along: u32, around: u32, radius: f32) -> MeshData {
    let centre: Vec<Vec3> = (0..along)
        .map(|i| curve(TAU * i as f32 / along as f32))
        .collect();
    let tangent = |i: u32| {
        let n = along as usize;
        (centre[(i as usize + 1) % n] - centre[(i as usize + n - 1) % n]).normalize()
    };
    // Parallel transport of a normal.
    let mut normals = Vec::with_capacity(along as usize);
    let t0 = tangent(0);
    let mut n = t0.any_orthonormal_vector();
    for i in 0..along {
        let t = tangent(i);
        n = (n - t * n.dot(t)).normalize();
        normals.push(n);
    }
    // Twist left over after one turn, spread over the loop.
    let end = normals[along as usize - 1];
    let t = tangent(0);
    let n_back = (end - t * end.dot(t)).normalize();
    let b0 = t.cross(normals[0]);
    let twist = n_back.dot(b0).atan2(n_back.dot(normals[0]));
    let mut positions = Vec::new();
    let mut vertex_normals = Vec::new();
    for i in 0..along {
        let t = tangent(i);
        let a = -twist * i as f32 / along as f32;
        let (n, b) = (normals[i as usize], t.cross(normals[i as usize]));
        let (n, b) = (n * a.cos() + b * a.sin(), b * a.cos() - n * a.sin());
        for j in 0..around {
            let phi = TAU * j as f32 / around as f32;
            let dir = n * phi.cos() + b * phi.sin();
            positions.push(centre[i as usize] + dir * radius);
            vertex_normals.push(dir);
        }
    }
    let at = |i: u32, j: u32| (i % along) * around + j % around;
    let mut triangles = Vec::new();
    for i in 0..along {
        for j in 0..around {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            triangles.push([a, d, c]);
            triangles.push([a, c, b]);
        }
    }
    MeshData {
        positions,
        normals: Some(vertex_normals),
        triangles,
        ..MeshData::default()
    }
}

fn main() -> glint::Result<()> {
    let mut knot = tube(trefoil, 256, 24, 0.45);
    // Outward winding check: flip if the first triangle faces inward.
    let [a, b, c] = knot.triangles[0];
    let (pa, pb, pc) = (
        knot.positions[a as usize],
        knot.positions[b as usize],
        knot.positions[c as usize],
    );
    let n = knot.normals.as_ref().unwrap()[a as usize];
    if (pb - pa).cross(pc - pa).dot(n) < 0.0 {
        for t in &mut knot.triangles {
            t.swap(1, 2);
        }
    }
    for p in &mut knot.positions {
        *p *= 0.4;
    }
    let material = Material {
        name: "knot".into(),
        ka: Vec3::new(0.85, 0.55, 0.15),
        kd: Vec3::new(0.85, 0.55, 0.15),
        ks: Vec3::splat(0.6),
        shininess: 60.0,
    };
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/meshes/knot.glb");
    write_glb(
        &path,
        &[GlbMesh::new(&knot)
            .with_name("knot")
            .with_material(&material)],
    )?;
    println!(
        "wrote {} ({} triangles)",
        path.display(),
        knot.triangles.len()
    );
    Ok(())
}
