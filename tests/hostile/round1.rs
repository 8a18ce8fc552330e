//! The first round's inventory of bad scene files, shared by
//! `tests/hostile_scene.rs` (each refused naming its culprit) and the
//! bounded-resource harness (each under the limits).

use super::{Case, Expect, Setup, write};

/// (case, scene text, what the message must contain)
pub const REFUSED: &[(&str, &str, &[&str])] = &[
    (
        "syntax error",
        "[camera]\nfov_y = = 3\n",
        &["bad.toml:2:", "TOML syntax error"],
    ),
    (
        "unknown key",
        "[render]\nwidht = 3\n",
        &["bad.toml:2:", "render.widht", "unknown key"],
    ),
    (
        "unknown table",
        "[lighting]\n",
        &["bad.toml:1:", "lighting", "unknown key"],
    ),
    (
        "wrong type",
        "[render]\nwidth = \"wide\"\n",
        &["bad.toml:2:", "render.width", "expected an integer"],
    ),
    (
        "wrong type in array",
        "[ambient]\nintensity = [0.1, \"x\", 0.3]\n",
        &["bad.toml:2:", "ambient.intensity", "element 1"],
    ),
    (
        "bad shading",
        "[render]\nshading = \"toon\"\n",
        &["bad.toml:2:", "render.shading", "\"toon\""],
    ),
    (
        "bad light type",
        "[[lights]]\ntype = \"laser\"\n",
        &["bad.toml:2:", "lights[0].type", "\"laser\""],
    ),
    (
        "bad primitive",
        "[[objects]]\nprimitive = \"teapot\"\n",
        &["bad.toml:2:", "objects[0].primitive", "\"teapot\""],
    ),
    (
        "nan number",
        "[camera]\nfov_y = nan\n",
        &["bad.toml:2:", "camera.fov_y", "finite"],
    ),
    (
        "infinite number",
        "[camera]\nposition = [inf, 0, 4]\n",
        &["bad.toml:2:", "camera.position", "finite"],
    ),
    (
        "zero direction",
        "[[lights]]\ntype = \"directional\"\ndirection = [0, 0, 0]\n",
        &["bad.toml:3:", "lights[0].direction", "non-zero"],
    ),
    (
        "zero up",
        "[camera]\nup = [0, 0, 0]\n",
        &["bad.toml:2:", "camera.up", "non-zero"],
    ),
    (
        "up parallel to view",
        "[camera]\nposition = [0, 0, 4]\nup = [0, 0, 2]\n",
        &["bad.toml:3:", "camera.up", "parallel"],
    ),
    (
        "target at the eye",
        "[camera]\nposition = [1, 1, 1]\ntarget = [1, 1, 1]\n",
        &["bad.toml:3:", "camera.target"],
    ),
    (
        "zero shininess",
        "[materials.m]\nshininess = 0\n",
        &["bad.toml:2:", "materials.m.shininess", "greater than 0"],
    ),
    (
        "negative shininess",
        "[materials.m]\nshininess = -4.0\n",
        &["bad.toml:2:", "materials.m.shininess"],
    ),
    (
        "zero-area area light",
        "[[lights]]\ntype = \"area\"\ncenter = [0, 3, 0]\nedge_u = [1, 0, 0]\nedge_v = [2, 0, 0]\n",
        &["lights[0].edge_v", "zero area"],
    ),
    (
        "zero samples",
        "[[lights]]\ntype = \"area\"\ncenter = [0, 3, 0]\nedge_u = [1, 0, 0]\nedge_v = [0, 0, 1]\nsamples = 0\n",
        &["bad.toml:6:", "lights[0].samples", "out of range"],
    ),
    (
        "fov 0",
        "[camera]\nfov_y = 0\n",
        &["bad.toml:2:", "camera.fov_y", "between 0 and 180"],
    ),
    (
        "fov 180",
        "[camera]\nfov_y = 180\n",
        &["camera.fov_y", "between 0 and 180"],
    ),
    (
        "near >= far",
        "[camera]\nnear = 10\nfar = 5\n",
        &["bad.toml:3:", "camera.far", "greater than near"],
    ),
    (
        "near 0",
        "[camera]\nnear = 0\n",
        &["bad.toml:2:", "camera.near"],
    ),
    (
        "width 0",
        "[render]\nwidth = 0\n",
        &["bad.toml:2:", "render.width", "out of range"],
    ),
    (
        "absurd width",
        "[render]\nwidth = 10000000\n",
        &["bad.toml:2:", "render.width", "out of range"],
    ),
    (
        "too many pixels",
        "[render]\nwidth = 20000\nheight = 20000\n",
        &["render.height", "limit", "2^28"],
    ),
    (
        "missing material",
        "[[objects]]\nprimitive = \"cube\"\nmaterial = \"gold\"\n",
        &["bad.toml:3:", "objects[0].material", "\"gold\""],
    ),
    (
        "neither mesh nor primitive",
        "[[objects]]\nname = \"x\"\n",
        &["bad.toml:1:", "objects[0]", "needs mesh"],
    ),
    (
        "both mesh and primitive",
        "[[objects]]\nmesh = \"a.glb\"\nprimitive = \"cube\"\n",
        &["objects[0].primitive", "not both"],
    ),
    (
        "light without type",
        "[[lights]]\nposition = [0, 1, 0]\n",
        &["bad.toml:1:", "lights[0]", "needs a type"],
    ),
    (
        "directional without direction",
        "[[lights]]\ntype = \"directional\"\n",
        &["lights[0]", "needs a direction"],
    ),
    (
        "zero scale",
        "[[objects]]\nprimitive = \"cube\"\nscale = [1, 0, 1]\n",
        &["bad.toml:3:", "objects[0].scale", "zero"],
    ),
    (
        "too many triangles",
        "[[objects]]\nprimitive = \"torus\"\nsegments = 65536\nsides = 65536\n",
        &["objects[0].sides", "triangles", "limit"],
    ),
    (
        "negative seed",
        "[render]\nseed = -1\n",
        &["bad.toml:2:", "render.seed"],
    ),
    (
        "key of the wrong light",
        "[[lights]]\ntype = \"directional\"\ndirection = [0, 1, 0]\nsamples = 4\n",
        &["bad.toml:4:", "lights[0].samples", "unknown key"],
    ),
    (
        "missing glTF file",
        "[[objects]]\nmesh = \"nowhere.glb\"\n",
        &["nowhere.glb"],
    ),
];

/// The first round's scene files as harness cases (class 0): each must be
/// refused with exit status 1.
pub fn all() -> Vec<Case> {
    REFUSED
        .iter()
        .map(|&(name, text, _)| {
            Case::new(
                0,
                &format!("round 1: {name}"),
                Expect::Refused(&[]),
                move |dir| {
                    write(dir, "bad.toml", text);
                    Setup::new(&["render", "bad.toml", "-o", "out.png"])
                        .inputs(dir, &["bad.toml"])
                        .outputs(dir, &["out.png"])
                },
            )
        })
        .collect()
}
