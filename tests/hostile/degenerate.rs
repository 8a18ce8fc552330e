//! Class 4 of issue 15, degenerate geometry: coincident triangles and
//! identical cubes, which once made the BVH build quadratic.

use super::cases::triangle_bin;
use super::{Case, Expect, Setup, write};

/// A .glb of `copies` coincident triangles: three vertices and an index
/// buffer `0 1 2` repeated (20,000 copies are 240 KB).
pub fn coincident_glb(copies: usize) -> Vec<u8> {
    let mut bin = triangle_bin();
    let positions = bin.len();
    for _ in 0..copies {
        for i in 0u32..3 {
            bin.extend_from_slice(&i.to_le_bytes());
        }
    }
    let mut json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
{{"bufferView":1,"componentType":5125,"count":{},"type":"SCALAR"}}],
"bufferViews":[{{"buffer":0,"byteLength":{positions}}},{{"buffer":0,"byteOffset":{positions},"byteLength":{}}}],
"buffers":[{{"byteLength":{}}}]}}"#,
        3 * copies,
        bin.len() - positions,
        bin.len()
    )
    .into_bytes();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut glb = Vec::with_capacity(total);
    glb.extend_from_slice(b"glTF");
    glb.extend_from_slice(&2u32.to_le_bytes());
    glb.extend_from_slice(&(total as u32).to_le_bytes());
    glb.extend_from_slice(&(json.len() as u32).to_le_bytes());
    glb.extend_from_slice(b"JSON");
    glb.extend_from_slice(&json);
    glb.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    glb.extend_from_slice(b"BIN\0");
    glb.extend_from_slice(&bin);
    glb
}

/// A scene of `copies` identical unit cubes at the origin, 32×32 pixels.
pub fn identical_cubes(copies: usize) -> String {
    "[render]\nwidth = 32\nheight = 32\n".to_string()
        + &"[[objects]]\nprimitive = \"cube\"\n".repeat(copies)
}

/// Degenerate geometry: coincident triangles and identical cubes once
/// made the build quadratic (20,000 copies 14–24 s, 65,536 over a
/// minute); the harness's time limit catches a return of that, and
/// `tests/hostile_inventory.rs` bounds the trees these scenes build.
pub fn class4() -> Vec<Case> {
    let mut v = Vec::new();
    for copies in [20_000, 65_536] {
        v.push(Case::new(
            4,
            &format!("{copies} copies of one triangle"),
            Expect::Done(&[]),
            move |d| {
                write(d, "m.glb", coincident_glb(copies));
                Setup::new(&[
                    "render", "m.glb", "-o", "out.png", "--width", "32", "--height", "32",
                    "--quiet",
                ])
                .inputs(d, &["m.glb"])
            },
        ));
    }
    v.push(Case::new(
        4,
        "20,000 identical cubes",
        Expect::Done(&[]),
        |d| {
            write(d, "s.toml", identical_cubes(20_000));
            Setup::new(&["render", "s.toml", "-o", "out.png", "--quiet"]).inputs(d, &["s.toml"])
        },
    ));
    v
}
