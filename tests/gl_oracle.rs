//! The outside check, run from inside: glint's EXR against an independent
//! OpenGL implementation of the shading contract (`tools/gl-oracle/oracle.py`,
//! moderngl on headless EGL, Mesa llvmpipe without a GPU).
//!
//! Case scenes are written here with the scene format's spec keys only,
//! their meshes as .glb files made by glint's GLB writer from the built-in
//! primitives; the lecture's scenes in `scenes/` are converted the same way
//! (each `primitive` object becomes a .glb, the `[gallery]` table, which
//! does not change pixels, is left out). The oracle's own spot-light and
//! orthographic-camera cases come from its generator
//! (`tools/gl-oracle/make_cases.py`, [`ORACLE_CASES`]). Every scene is rendered by the
//! `glint` binary with both backends in every shading model at 1 spp
//! without shadows (`-o x.exr --aov triangle`) and compared by the oracle
//! the contract's way: interior pixels (3×3 neighbourhood on one triangle
//! in both images) within 1e-3, pixels that see different triangles under
//! 1% of the image and all on edges.
//!
//! Area lights: without shadows the ray tracer takes them on the contract's
//! n×n grid, as the oracle and the rasterizer do (`area_sampling = "auto"`),
//! so every check is judged at the scene's own `samples`; scenes with area
//! lights are also compared with every area light's `samples` raised to
//! [`AREA_CONVERGED_SAMPLES`].
//!
//! A failing check leaves glint's image (`actual`), the oracle's
//! (`expected`) and their difference under
//! `out/test-failures/gl_oracle/<case>-<backend>-<model>/` (`tests/common`).
//!
//! Without Python + moderngl + an EGL driver the test is skipped with a
//! message, unless `GLINT_REQUIRE_GL=1` (CI sets it), when that is a
//! failure. The Python is `$GLINT_GL_PYTHON`, else
//! `target/gl-oracle-venv/bin/python` when it exists (`.ci/run` makes it),
//! else `python3`.

mod common;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use common::oracle::{
    BACKENDS, batch, manifest_dir, oracle_script, probe, python, renderer_or_skip, required,
    run_glint,
};
use glam::{Mat4, Quat, Vec3};
use glint::primitives;
use glint::scene::glb::{GlbMesh, write_glb};
use glint::scene::{Material, MeshData};
use toml_edit::{DocumentMut, Item};

#[path = "gl_oracle/shaders.rs"]
mod shaders;

const TOLERANCE: f64 = 1e-3;
const MAX_DIFFERING: f64 = 0.01;
/// Area-light samples for the ray tracer's converged comparison (a 32×32
/// grid in the oracle).
const AREA_CONVERGED_SAMPLES: u32 = 1024;
/// The converged renders of lecture scenes are made at most this many pixels.
const MAX_CONVERGED_PIXELS: f64 = 240.0 * 160.0;
/// Lecture scenes with a mesh of this many triangles are rendered at 1.5
/// times their size, so that their triangles have interior pixels.
const FINE_MESH: usize = 5000;
/// Every judged check must compare at least this many interior pixels
/// that show a triangle.
const MIN_INTERIOR_SHOWN: u64 = 100;
const MODELS: [&str; 3] = ["flat", "gouraud", "phong"];

// ---------------------------------------------------------------------------
// Scenes

/// One scene to check: its TOML file, its size, and what the oracle runs.
struct Case {
    name: String,
    toml: PathBuf,
    /// Extra glint arguments (size overrides for the lecture scenes).
    size: Option<(u32, u32)>,
    /// The same scene with area lights at [`AREA_CONVERGED_SAMPLES`], for
    /// the ray tracer, when the scene has area lights.
    converged: Option<PathBuf>,
}

impl Case {
    /// The size to render at: the converged render of a large lecture
    /// scene (1024 light samples per point) is made smaller, same aspect.
    fn size_for(&self, converged: bool) -> Option<(u32, u32)> {
        let (w, h) = self.size?;
        let scale = (MAX_CONVERGED_PIXELS / (w as f64 * h as f64)).sqrt();
        if !converged || scale >= 1.0 {
            return Some((w, h));
        }
        Some((
            (w as f64 * scale).round() as u32,
            (h as f64 * scale).round() as u32,
        ))
    }
}

fn material(name: &str, kd: [f32; 3], ks: [f32; 3], shininess: f32) -> Material {
    Material {
        name: name.into(),
        ka: kd.into(),
        kd: kd.into(),
        ks: ks.into(),
        shininess,
    }
}

fn strip_normals(mut m: MeshData) -> MeshData {
    m.normals = None;
    m
}

const CAMERA: &str =
    "[camera]\nposition = [0.0, 0.4, 4.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 40.0\n";

fn render_table(bg: [f32; 3]) -> String {
    format!(
        "[render]\nwidth = 160\nheight = 120\nbackground = [{:?}, {:?}, {:?}]\n",
        bg[0] as f64, bg[1] as f64, bg[2] as f64
    )
}

/// Writes the generated cases into `dir`; returns their TOML files.
fn generated_cases(dir: &Path) -> Vec<(String, String)> {
    let glb = |name: &str, meshes: &[GlbMesh]| {
        write_glb(&dir.join(name), meshes).unwrap();
    };
    let lowpoly = primitives::uv_sphere(1.0, 12, 8);
    let sphere = primitives::uv_sphere(1.0, 24, 12);
    let ico1 = primitives::icosphere(1.0, 1);
    let ico2 = primitives::icosphere(1.0, 2);
    let ico3 = primitives::icosphere(1.0, 3);
    let cube = primitives::cube(1.4);
    let torus = primitives::torus(1.0, 0.35, 32, 16);
    let plane = primitives::plane(6.0, 4);
    glb("lowpoly.glb", &[GlbMesh::new(&lowpoly)]);
    glb("sphere.glb", &[GlbMesh::new(&sphere)]);
    glb("ico1.glb", &[GlbMesh::new(&ico1)]);
    glb("ico2.glb", &[GlbMesh::new(&ico2)]);
    glb("ico3.glb", &[GlbMesh::new(&ico3)]);
    glb("cube.glb", &[GlbMesh::new(&cube)]);
    glb("torus.glb", &[GlbMesh::new(&torus)]);
    glb("plane.glb", &[GlbMesh::new(&plane)]);
    let ico1_bare = strip_normals(ico1.clone());
    let torus_bare = strip_normals(primitives::torus(1.0, 0.4, 20, 10));
    glb("ico1-bare.glb", &[GlbMesh::new(&ico1_bare)]);
    glb("torus-bare.glb", &[GlbMesh::new(&torus_bare)]);
    // Two meshes in one file, each with its node matrix (one mirrored).
    let left = Mat4::from_scale_rotation_translation(
        Vec3::new(0.7, 0.9, 0.7),
        Quat::from_axis_angle(Vec3::new(1.0, 0.0, 1.0).normalize(), 0.6),
        Vec3::new(-1.0, 0.0, 0.0),
    );
    let right = Mat4::from_translation(Vec3::new(1.1, 0.0, 0.0))
        * Mat4::from_scale(Vec3::new(-0.8, 0.8, 0.8));
    glb(
        "pair.glb",
        &[
            GlbMesh::new(&cube).with_transform(left),
            GlbMesh::new(&ico2).with_transform(right),
        ],
    );
    // Materials carried by the file (glint's writer puts exact Phong terms
    // in `extras`); the scene gives none.
    let teal = material("teal", [0.1, 0.6, 0.55], [0.9, 0.9, 0.6], 60.0);
    let plum = material("plum", [0.5, 0.1, 0.4], [0.3, 0.3, 0.3], 8.0);
    glb(
        "own-materials.glb",
        &[
            GlbMesh::new(&ico3)
                .with_transform(Mat4::from_translation(Vec3::new(-0.9, 0.0, 0.0)))
                .with_material(&teal),
            GlbMesh::new(&torus)
                .with_transform(
                    Mat4::from_translation(Vec3::new(1.0, 0.0, 0.0))
                        * Mat4::from_rotation_x(1.2)
                        * Mat4::from_scale(Vec3::splat(0.6)),
                )
                .with_material(&plum),
            GlbMesh::new(&lowpoly).with_transform(
                Mat4::from_translation(Vec3::new(0.0, 1.3, -1.0))
                    * Mat4::from_scale(Vec3::splat(0.4)),
            ),
        ],
    );

    let orange = "[materials.orange]\nka = [1.0, 0.3, 0.0]\nkd = [1.0, 0.3, 0.0]\nks = [0.8, 0.8, 0.8]\nshininess = 40.0\n";
    let white_light = "[[lights]]\ntype = \"point\"\nposition = [3.0, 4.0, 5.0]\ndiffuse = [0.8, 0.8, 0.8]\nspecular = [1.0, 1.0, 1.0]\n";
    let ambient = |a: f32| format!("[ambient]\nintensity = [{a:?}, {a:?}, {a:?}]\n");
    let mut cases: Vec<(String, String)> = Vec::new();
    let mut add = |name: &str, body: String| cases.push((name.to_string(), body));

    add(
        "lowpoly-sphere",
        format!(
            "{}{CAMERA}{}{white_light}{orange}[[objects]]\nmesh = \"lowpoly.glb\"\nmaterial = \"orange\"\n",
            render_table([0.0; 3]),
            ambient(0.2)
        ),
    );
    add(
        "icosphere-coloured-lights",
        format!(
            "{}{CAMERA}{}\
[[lights]]\ntype = \"point\"\nposition = [-4.0, -1.5, 3.0]\ndiffuse = [0.9, 0.0, 0.0]\n\
[[lights]]\ntype = \"point\"\nposition = [0.0, 4.5, 3.0]\ndiffuse = [0.0, 0.9, 0.0]\nspecular = [0.2, 1.0, 0.2]\n\
[[lights]]\ntype = \"directional\"\ndirection = [4.0, -1.5, 3.0]\ndiffuse = [0.0, 0.0, 0.9]\n\
[materials.white]\nkd = [0.9, 0.9, 0.9]\nks = [0.5, 0.5, 0.5]\nshininess = 40.0\n\
[[objects]]\nmesh = \"ico2.glb\"\nmaterial = \"white\"\n",
            render_table([0.05, 0.05, 0.1]),
            ambient(0.08)
        ),
    );
    add(
        "cube-rotated",
        format!(
            "{}{CAMERA}{}\
[[lights]]\ntype = \"directional\"\ndirection = [0.3, 1.0, 0.6]\ndiffuse = [0.5, 0.45, 0.4]\n\
[[lights]]\ntype = \"directional\"\ndirection = [-1.0, 0.2, 0.4]\ndiffuse = [0.2, 0.25, 0.4]\nspecular = [0.6, 0.6, 0.6]\n\
[[lights]]\ntype = \"point\"\nposition = [1.5, 1.5, 3.0]\ndiffuse = [0.4, 0.4, 0.4]\n\
[materials.blue]\nkd = [0.2, 0.35, 0.85]\nks = [0.6, 0.6, 0.6]\nshininess = 20.0\n\
[[objects]]\nmesh = \"cube.glb\"\nmaterial = \"blue\"\nrotation_axis = [1.0, 1.0, 0.0]\nrotation_degrees = 35.0\n",
            render_table([0.0; 3]),
            ambient(0.15)
        ),
    );
    add(
        "torus-all-lights",
        format!(
            "{}[camera]\nposition = [0.0, 2.5, 3.2]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 45.0\n{}\
[[lights]]\ntype = \"directional\"\ndirection = [0.0, 1.0, 0.5]\ndiffuse = [0.3, 0.3, 0.3]\n\
[[lights]]\ntype = \"point\"\nposition = [-2.0, 2.5, 1.0]\ndiffuse = [0.5, 0.4, 0.3]\nspecular = [0.9, 0.9, 0.9]\n\
[[lights]]\ntype = \"area\"\ncenter = [1.5, 2.0, 1.5]\nedge_u = [1.0, 0.0, 0.0]\nedge_v = [0.0, 0.0, 1.0]\ndiffuse = [0.4, 0.5, 0.6]\nsamples = 16\n\
[materials.gold]\nka = [0.25, 0.2, 0.05]\nkd = [0.6, 0.45, 0.1]\nks = [1.0, 0.8, 0.4]\nshininess = 30.0\n\
[[objects]]\nmesh = \"torus.glb\"\nmaterial = \"gold\"\n",
            render_table([0.0; 3]),
            ambient(0.1)
        ),
    );
    add(
        "squashed-sphere",
        format!(
            "{}{CAMERA}{}{white_light}\
[materials.shiny]\nkd = [0.7, 0.2, 0.2]\nks = [1.0, 1.0, 1.0]\nshininess = 100.0\n\
[[objects]]\nmesh = \"sphere.glb\"\nmaterial = \"shiny\"\nscale = [1.6, 0.6, 1.0]\nrotation_axis = [0.3, 1.0, 0.2]\nrotation_degrees = 40.0\ntranslation = [0.1, -0.1, 0.0]\n",
            render_table([0.0; 3]),
            ambient(0.1)
        ),
    );
    add(
        "close-camera",
        format!(
            "{}[camera]\nposition = [0.3, 0.5, 1.35]\ntarget = [0.0, 0.0, 0.0]\nup = [0.1, 1.0, 0.0]\nfov_y = 60.0\nnear = 0.05\nfar = 10.0\n{}\
[[lights]]\ntype = \"point\"\nposition = [0.6, 1.2, 1.6]\ndiffuse = [0.7, 0.7, 0.7]\n\
[materials.green]\nkd = [0.2, 0.7, 0.3]\nks = [0.9, 0.9, 0.9]\nshininess = 64.0\n\
[[objects]]\nmesh = \"ico3.glb\"\nmaterial = \"green\"\n",
            render_table([0.0; 3]),
            ambient(0.2)
        ),
    );
    add(
        "no-normals",
        format!(
            "{}{CAMERA}{}{white_light}{orange}\
[materials.grey]\nkd = [0.6, 0.6, 0.6]\nks = [0.4, 0.4, 0.4]\nshininess = 16.0\n\
[[objects]]\nmesh = \"ico1-bare.glb\"\nmaterial = \"orange\"\ntranslation = [-1.0, 0.0, 0.0]\nscale = [0.8, 1.2, 0.8]\n\
[[objects]]\nmesh = \"torus-bare.glb\"\nmaterial = \"grey\"\ntranslation = [1.1, 0.0, 0.0]\nscale = [0.6, 0.6, 0.6]\nrotation_axis = [1.0, 0.0, 0.0]\nrotation_degrees = 70.0\n",
            render_table([0.0; 3]),
            ambient(0.2)
        ),
    );
    add(
        "mirrored",
        format!(
            "{}{CAMERA}{}{white_light}{orange}\
[[objects]]\nmesh = \"lowpoly.glb\"\nmaterial = \"orange\"\nscale = [-0.9, 0.9, 0.9]\ntranslation = [-1.0, 0.0, 0.0]\nrotation_axis = [0.0, 1.0, 0.0]\nrotation_degrees = 20.0\n\
[[objects]]\nmesh = \"pair.glb\"\nmaterial = \"orange\"\nscale = [1.0, -1.0, 1.0]\ntranslation = [0.6, 0.0, 0.0]\n",
            render_table([0.0; 3]),
            ambient(0.2)
        ),
    );
    add(
        "area-lights",
        format!(
            "{}[camera]\nposition = [0.0, 2.5, 4.5]\ntarget = [0.0, 0.3, 0.0]\nfov_y = 45.0\n{}\
[[lights]]\ntype = \"area\"\ncenter = [0.0, 3.0, 0.5]\nedge_u = [2.0, 0.0, 0.0]\nedge_v = [0.0, 0.0, 1.0]\ndiffuse = [0.8, 0.6, 0.4]\nsamples = 16\n\
[[lights]]\ntype = \"area\"\ncenter = [-2.0, 1.0, 2.0]\nedge_u = [0.0, 1.5, 0.0]\nedge_v = [0.0, 0.0, 0.5]\ndiffuse = [0.1, 0.2, 0.6]\nspecular = [0.3, 0.5, 1.0]\nsamples = 10\n\
[materials.floor]\nkd = [0.8, 0.8, 0.8]\n\
[materials.red]\nkd = [0.85, 0.2, 0.15]\nks = [0.5, 0.5, 0.5]\nshininess = 40.0\n\
[[objects]]\nmesh = \"plane.glb\"\nmaterial = \"floor\"\n\
[[objects]]\nmesh = \"ico2.glb\"\nmaterial = \"red\"\ntranslation = [0.0, 1.0, 0.0]\n",
            render_table([0.0; 3]),
            ambient(0.1)
        ),
    );
    add(
        "shininess-1-to-100",
        format!(
            "{}[camera]\nposition = [0.0, 0.0, 8.5]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 30.0\n{}\
[[lights]]\ntype = \"point\"\nposition = [-4.0, 5.0, 10.0]\ndiffuse = [0.8, 0.8, 0.8]\nspecular = [1.0, 1.0, 1.0]\n\
[materials.s1]\nkd = [0.8, 0.15, 0.1]\nks = [0.8, 0.8, 0.8]\nshininess = 1.0\n\
[materials.s10]\nkd = [0.8, 0.15, 0.1]\nks = [0.8, 0.8, 0.8]\nshininess = 10.0\n\
[materials.s50]\nkd = [0.8, 0.15, 0.1]\nks = [0.8, 0.8, 0.8]\nshininess = 50.0\n\
[materials.s100]\nkd = [0.8, 0.15, 0.1]\nks = [0.8, 0.8, 0.8]\nshininess = 100.0\n\
[[objects]]\nmesh = \"ico2.glb\"\nmaterial = \"s1\"\ntranslation = [-1.5, 1.1, 0.0]\n\
[[objects]]\nmesh = \"ico2.glb\"\nmaterial = \"s10\"\ntranslation = [1.5, 1.1, 0.0]\n\
[[objects]]\nmesh = \"ico2.glb\"\nmaterial = \"s50\"\ntranslation = [-1.5, -1.1, 0.0]\n\
[[objects]]\nmesh = \"ico2.glb\"\nmaterial = \"s100\"\ntranslation = [1.5, -1.1, 0.0]\n",
            render_table([0.1, 0.1, 0.12]),
            ambient(0.2)
        ),
    );
    add(
        "file-materials-and-nodes",
        format!(
            "{}{CAMERA}{}{white_light}\
[[lights]]\ntype = \"directional\"\ndirection = [-1.0, 0.5, 0.2]\ndiffuse = [0.2, 0.2, 0.3]\n\
[[objects]]\nmesh = \"own-materials.glb\"\nrotation_axis = [0.0, 1.0, 0.0]\nrotation_degrees = -15.0\n",
            render_table([0.0; 3]),
            ambient(0.2)
        ),
    );
    add(
        "lights-behind",
        format!(
            "{}{CAMERA}{}\
[[lights]]\ntype = \"point\"\nposition = [0.8, 0.6, -4.0]\ndiffuse = [0.7, 0.6, 0.5]\nspecular = [1.0, 1.0, 1.0]\n\
[[lights]]\ntype = \"directional\"\ndirection = [-0.4, 0.2, -1.0]\ndiffuse = [0.3, 0.4, 0.6]\nspecular = [0.8, 0.8, 1.0]\n\
[[lights]]\ntype = \"point\"\nposition = [-3.0, 0.0, 2.0]\ndiffuse = [0.2, 0.2, 0.2]\n\
[materials.dull]\nkd = [0.7, 0.7, 0.7]\nks = [0.9, 0.9, 0.9]\nshininess = 3.0\n\
[[objects]]\nmesh = \"sphere.glb\"\nmaterial = \"dull\"\n",
            render_table([0.0; 3]),
            ambient(0.05)
        ),
    );
    add(
        "depth-range",
        format!(
            "{}[camera]\nposition = [0.0, 0.6, 2.0]\ntarget = [0.0, 0.3, -2.0]\nfov_y = 50.0\nnear = 0.9\nfar = 5.0\n{}\
[[lights]]\ntype = \"directional\"\ndirection = [0.2, 1.0, 0.4]\ndiffuse = [0.6, 0.6, 0.6]\n\
[[lights]]\ntype = \"point\"\nposition = [0.0, 1.0, 0.0]\ndiffuse = [0.4, 0.4, 0.4]\n\
[materials.floor]\nkd = [0.7, 0.7, 0.6]\nks = [0.3, 0.3, 0.3]\nshininess = 10.0\n\
[[objects]]\nmesh = \"plane.glb\"\nmaterial = \"floor\"\nscale = [2.0, 1.0, 2.0]\n\
[[objects]]\nmesh = \"ico2.glb\"\ntranslation = [0.3, 0.5, 1.0]\nscale = [0.4, 0.4, 0.4]\n",
            render_table([0.2, 0.3, 0.4]),
            ambient(0.1)
        ),
    );
    cases
}

// ---------------------------------------------------------------------------
// The lecture's scenes, converted to spec keys with .glb meshes

const SPEC_TABLES: &[(&str, &[&str])] = &[
    (
        "render",
        &["width", "height", "shading", "spp", "background", "shadows"],
    ),
    (
        "camera",
        &[
            "position",
            "target",
            "up",
            "fov_y",
            "near",
            "far",
            "projection",
            "ortho_height",
        ],
    ),
    ("ambient", &["intensity"]),
];
const SPEC_LIGHT: &[&str] = &[
    "type",
    "direction",
    "position",
    "center",
    "edge_u",
    "edge_v",
    "target",
    "inner_cone_deg",
    "outer_cone_deg",
    "diffuse",
    "specular",
    "samples",
];
const SPEC_MATERIAL: &[&str] = &["ka", "kd", "ks", "shininess"];
const SPEC_OBJECT: &[&str] = &[
    "mesh",
    "material",
    "translation",
    "rotation_axis",
    "rotation_degrees",
    "scale",
];
/// `src/scene/toml.rs`'s PRIMITIVES (with `name`, which only names).
const PRIMITIVE_KEYS: &[&str] = &[
    "primitive",
    "name",
    "radius",
    "segments",
    "rings",
    "subdivisions",
    "size",
    "tube_radius",
    "sides",
];

fn toml_value(v: &toml_edit::Value) -> String {
    use toml_edit::Value as V;
    match v {
        V::Float(f) => format!("{:?}", f.value()),
        V::Integer(i) => i.value().to_string(),
        V::Boolean(b) => b.value().to_string(),
        V::String(s) => serde_json::to_string(s.value()).unwrap(),
        V::Array(a) => {
            let items: Vec<String> = a.iter().map(toml_value).collect();
            format!("[{}]", items.join(", "))
        }
        other => panic!("unexpected TOML value {other:?}"),
    }
}

fn num(t: &toml_edit::Table, key: &str) -> Option<f64> {
    let v = t.get(key)?.as_value()?;
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

fn count(t: &toml_edit::Table, key: &str, default: u32) -> u32 {
    t.get(key)
        .and_then(|v| v.as_integer())
        .map_or(default, |i| i as u32)
}

/// The mesh a `primitive` object stands for (the loader's defaults).
fn primitive_mesh(t: &toml_edit::Table) -> MeshData {
    let radius = num(t, "radius").unwrap_or(1.0) as f32;
    let size = num(t, "size").unwrap_or(2.0) as f32;
    match t["primitive"].as_str().unwrap() {
        "sphere" => primitives::uv_sphere(
            radius,
            count(t, "segments", 32).max(3),
            count(t, "rings", 16).max(2),
        ),
        "icosphere" => primitives::icosphere(radius, count(t, "subdivisions", 3)),
        "plane" => primitives::plane(size, count(t, "subdivisions", 1).max(1)),
        "cube" => primitives::cube(size),
        "torus" => primitives::torus(
            radius,
            num(t, "tube_radius").unwrap_or(0.25) as f32,
            count(t, "segments", 48).max(3),
            count(t, "sides", 24).max(3),
        ),
        other => panic!("unknown primitive {other}"),
    }
}

fn emit_table(out: &mut String, header: &str, t: &toml_edit::Table, keys: &[&str]) {
    writeln!(out, "{header}").unwrap();
    for (k, v) in t.iter() {
        if keys.contains(&k) {
            writeln!(out, "{k} = {}", toml_value(v.as_value().unwrap())).unwrap();
        }
    }
}

/// The lecture scene `src` as spec keys and .glb meshes in `dir`, or why
/// it cannot be (a key outside the spec).
/// Also returns the largest object's triangle count.
fn convert_scene(src: &Path, dir: &Path, stem: &str) -> Result<(PathBuf, usize), String> {
    let text = std::fs::read_to_string(src).unwrap();
    let doc: DocumentMut = text.parse().map_err(|e| format!("not TOML: {e}"))?;
    let mut out = String::new();
    let mut largest = 0;
    for (key, item) in doc.iter() {
        let bad = |k: &str| Err(format!("key {k} is not in the spec"));
        match key {
            "gallery" => {}
            "render" | "camera" | "ambient" => {
                let keys = SPEC_TABLES.iter().find(|(n, _)| *n == key).unwrap().1;
                let t = item.as_table().unwrap();
                if let Some((k, _)) = t.iter().find(|(k, _)| !keys.contains(k)) {
                    return bad(&format!("{key}.{k}"));
                }
                emit_table(&mut out, &format!("[{key}]"), t, keys);
            }
            "lights" => {
                for t in item.as_array_of_tables().unwrap() {
                    if let Some((k, _)) = t.iter().find(|(k, _)| !SPEC_LIGHT.contains(k)) {
                        return bad(&format!("lights.{k}"));
                    }
                    emit_table(&mut out, "[[lights]]", t, SPEC_LIGHT);
                }
            }
            "materials" => {
                for (name, m) in item.as_table().unwrap() {
                    let t = m.as_table().unwrap();
                    if let Some((k, _)) = t.iter().find(|(k, _)| !SPEC_MATERIAL.contains(k)) {
                        return bad(&format!("materials.{name}.{k}"));
                    }
                    let header = format!("[materials.{}]", serde_json::to_string(name).unwrap());
                    emit_table(&mut out, &header, t, SPEC_MATERIAL);
                }
            }
            "objects" => {
                for (i, t) in item.as_array_of_tables().unwrap().iter().enumerate() {
                    if let Some((k, _)) = t
                        .iter()
                        .find(|(k, _)| !SPEC_OBJECT.contains(k) && !PRIMITIVE_KEYS.contains(k))
                    {
                        return bad(&format!("objects.{k}"));
                    }
                    emit_table(&mut out, "[[objects]]", t, &SPEC_OBJECT[1..]);
                    let file = format!("{stem}-{i}.glb");
                    if t.contains_key("primitive") {
                        let mesh = primitive_mesh(t);
                        largest = largest.max(mesh.triangle_count());
                        write_glb(&dir.join(&file), &[GlbMesh::new(&mesh)]).unwrap();
                    } else if let Some(mesh) = t.get("mesh").and_then(Item::as_str) {
                        // The scene's own glTF file, beside the converted scene.
                        if !mesh.ends_with(".glb") {
                            return Err(format!("mesh {mesh}: only .glb files are copied"));
                        }
                        let from = src.parent().unwrap().join(mesh);
                        std::fs::copy(&from, dir.join(&file))
                            .map_err(|e| format!("cannot copy {}: {e}", from.display()))?;
                    } else {
                        return Err(format!("objects[{i}] has neither mesh nor primitive"));
                    }
                    writeln!(out, "mesh = \"{file}\"").unwrap();
                }
            }
            other => return bad(other),
        }
    }
    let path = dir.join(format!("{stem}.toml"));
    std::fs::write(&path, out).unwrap();
    Ok((path, largest))
}

/// The oracle's own cases that glint renders with the built-in shading
/// models: written by `tools/gl-oracle/make_cases.py` (listed in its
/// `cases.json`), not here, so that the scene as well as its rendering is
/// the oracle's.
const ORACLE_CASES: [&str; 2] = ["spot-light", "ortho-camera"];

/// Runs the oracle's case generator into `dir/oracle-cases` and returns
/// [`ORACLE_CASES`] as (name, scene file). Their `[render]` table's
/// `texture_filter = "bilinear"` (which the oracle wants of textured
/// scenes; these have no textures) is dropped from the scene for both
/// sides.
fn oracle_cases(py: &Path, dir: &Path) -> Vec<(String, PathBuf)> {
    let out_dir = dir.join("oracle-cases");
    let listed = common::oracle::make_cases(py, &out_dir);
    ORACLE_CASES
        .iter()
        .map(|&name| {
            let case = listed
                .iter()
                .find(|c| c["name"] == name)
                .unwrap_or_else(|| panic!("cases.json has no case {name}"));
            assert_eq!(case["rule"], "contract", "{name}");
            let toml = out_dir.join(case["scene"].as_str().unwrap());
            let text = std::fs::read_to_string(&toml).unwrap();
            let kept: Vec<&str> = text
                .lines()
                .filter(|l| !l.trim_start().starts_with("texture_filter"))
                .collect();
            std::fs::write(&toml, kept.join("\n") + "\n").unwrap();
            (format!("oracle-{name}"), toml)
        })
        .collect()
}

/// `toml` with every area light's `samples` set to `n`, or `None` when it
/// has no area light.
fn with_area_samples(toml: &Path, n: u32) -> Option<PathBuf> {
    let text = std::fs::read_to_string(toml).unwrap();
    let mut doc: DocumentMut = text.parse().unwrap();
    let mut any = false;
    if let Some(lights) = doc.get_mut("lights").and_then(Item::as_array_of_tables_mut) {
        for t in lights.iter_mut() {
            if t.get("type").and_then(|v| v.as_str()) == Some("area") {
                t["samples"] = toml_edit::value(n as i64);
                any = true;
            }
        }
    }
    if !any {
        return None;
    }
    // Re-emitted from the parsed document so that the format stays ours.
    let mut out = String::new();
    for (key, item) in doc.iter() {
        match item {
            Item::Table(t) if key == "materials" => {
                for (name, m) in t {
                    let header = format!("[materials.{}]", serde_json::to_string(name).unwrap());
                    emit_table(&mut out, &header, m.as_table().unwrap(), SPEC_MATERIAL);
                }
            }
            Item::Table(t) => {
                let keys: Vec<&str> = t.iter().map(|(k, _)| k).collect();
                emit_table(&mut out, &format!("[{key}]"), t, &keys);
            }
            Item::ArrayOfTables(a) => {
                for t in a {
                    let keys: Vec<&str> = t.iter().map(|(k, _)| k).collect();
                    emit_table(&mut out, &format!("[[{key}]]"), t, &keys);
                }
            }
            _ => panic!("{}: unexpected top-level {key}", toml.display()),
        }
    }
    let stem = toml.file_stem().unwrap().to_string_lossy();
    let path = toml.with_file_name(format!("{stem}-converged.toml"));
    std::fs::write(&path, out).unwrap();
    Some(path)
}

/// The lecture scene's own size, 1.5 times larger when its meshes are so
/// fine (triangles of a few pixels) that hardly a pixel would be interior.
fn scene_size(toml: &Path, largest_mesh: usize) -> (u32, u32) {
    let doc: DocumentMut = std::fs::read_to_string(toml).unwrap().parse().unwrap();
    let r = doc.get("render").and_then(Item::as_table);
    let get = |k, d| {
        r.and_then(|r| r.get(k))
            .and_then(Item::as_integer)
            .map_or(d, |v| v as f64)
    };
    let scale = if largest_mesh >= FINE_MESH { 1.5 } else { 1.0 };
    let size = |k, d| (get(k, d) * scale).round() as u32;
    (size("width", 640.0), size("height", 480.0))
}

// ---------------------------------------------------------------------------
// Running glint and the oracle

/// Where the oracle saves its image of `case` (`tag`: "" or "-converged")
/// in shading `model`.
fn oracle_exr(dir: &Path, case: &str, tag: &str, model: &str) -> PathBuf {
    dir.join(format!("{case}{tag}-oracle-{model}.exr"))
}

/// (max interior difference, share of differing triangles, interior pixels
/// on a triangle, judged?) per (backend, model).
type Row = BTreeMap<(&'static str, &'static str), (f64, f64, u64, bool)>;

/// One glint render to check: (case, backend, model, converged?, exr).
struct Job {
    case: usize,
    backend: &'static str,
    model: &'static str,
    converged: bool,
    exr: PathBuf,
}

#[test]
fn glint_matches_an_independent_opengl_implementation() {
    let py = python();
    let Some(renderer) = renderer_or_skip(&py, "gl_oracle") else {
        return;
    };
    println!("gl_oracle: GL renderer {renderer}");
    let started = std::time::Instant::now();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gl-oracle");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();

    let mut cases: Vec<Case> = Vec::new();
    for (name, body) in generated_cases(&dir) {
        let toml = dir.join(format!("{name}.toml"));
        std::fs::write(&toml, body).unwrap();
        let converged = with_area_samples(&toml, AREA_CONVERGED_SAMPLES);
        cases.push(Case {
            name,
            toml,
            size: None,
            converged,
        });
    }
    for (name, toml) in oracle_cases(&py, &dir) {
        cases.push(Case {
            name,
            toml,
            size: None,
            converged: None,
        });
    }
    let mut lecture: Vec<PathBuf> = std::fs::read_dir(manifest_dir().join("scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    lecture.sort();
    let mut skipped = Vec::new();
    for src in &lecture {
        let stem = format!("scene-{}", src.file_stem().unwrap().to_string_lossy());
        // Textured scenes take textures.md's rule and the bilinear filter:
        // tests/gl_oracle_textured.rs checks them.
        let textured = glint::scene::load(src, glint::scene::toml::LoadOptions::default())
            .is_ok_and(|l| !l.scene.textures.is_empty());
        if textured {
            skipped.push(format!(
                "{}: textured (tests/gl_oracle_textured.rs)",
                src.display()
            ));
            continue;
        }
        match convert_scene(src, &dir, &stem) {
            Ok((toml, largest)) => {
                let converged = with_area_samples(&toml, AREA_CONVERGED_SAMPLES);
                cases.push(Case {
                    name: stem,
                    size: Some(scene_size(&toml, largest)),
                    toml,
                    converged,
                });
            }
            Err(why) => skipped.push(format!("{}: {why}", src.display())),
        }
    }
    for s in &skipped {
        println!("gl_oracle: lecture scene left out: {s}");
    }
    assert!(
        cases.len() >= 12 + lecture.len() / 2,
        "too few cases: {skipped:?}"
    );

    // glint renders, two at a time (each with one thread).
    let mut jobs: Vec<Job> = Vec::new();
    for (c, case) in cases.iter().enumerate() {
        for backend in BACKENDS {
            for model in MODELS {
                let mut add = |converged: bool| {
                    let tag = if converged { "-converged" } else { "" };
                    jobs.push(Job {
                        case: c,
                        backend,
                        model,
                        converged,
                        exr: dir.join(format!("{}{tag}-{backend}-{model}.exr", case.name)),
                    });
                };
                add(false);
                if backend == "raytrace" && case.converged.is_some() {
                    add(true);
                }
            }
        }
    }
    let next = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(j) = jobs.get(i) else { break };
                    let case = &cases[j.case];
                    let toml = if j.converged {
                        case.converged.as_ref().unwrap()
                    } else {
                        &case.toml
                    };
                    run_glint(toml, j.backend, j.model, case.size_for(j.converged), &j.exr);
                }
            });
        }
    });
    let glint_time = started.elapsed();

    // One oracle process for every check.
    let mut manifest = Vec::new();
    let mut order: Vec<Vec<usize>> = Vec::new();
    for (c, case) in cases.iter().enumerate() {
        for converged in [false, true] {
            let Some(toml) = (if converged {
                case.converged.as_ref()
            } else {
                Some(&case.toml)
            }) else {
                continue;
            };
            for model in MODELS {
                let mine: Vec<usize> = (0..jobs.len())
                    .filter(|&k| {
                        jobs[k].case == c
                            && jobs[k].model == model
                            && jobs[k].converged == converged
                    })
                    .collect();
                let tag = if converged { "-converged" } else { "" };
                let mut job = serde_json::json!({
                    "scene": toml,
                    "shading": model,
                    "against": mine.iter().map(|&k| &jobs[k].exr).collect::<Vec<_>>(),
                    "save": oracle_exr(&dir, &case.name, tag, model),
                });
                if let Some((w, h)) = case.size_for(converged) {
                    job["width"] = w.into();
                    job["height"] = h.into();
                }
                manifest.push(job);
                order.push(mine);
            }
        }
    }
    let manifest_path = dir.join("manifest.json");
    let expected: usize = order.iter().map(Vec::len).sum();
    let (tolerance, max_differing) = (TOLERANCE.to_string(), MAX_DIFFERING.to_string());
    let results = batch(
        &py,
        &manifest,
        &manifest_path,
        &["--tolerance", &tolerance, "--max-differing", &max_differing],
        expected,
    );
    let flat_order: Vec<usize> = order.into_iter().flatten().collect();

    // The table and the verdict.
    let mut table: BTreeMap<(usize, bool), Row> = BTreeMap::new();
    let mut failures = Vec::new();
    let mut worst = 0.0f64;
    for (r, &k) in results.iter().zip(&flat_order) {
        let j = &jobs[k];
        let case = &cases[j.case];
        let has_area = case.converged.is_some();
        // Every check is judged (the ray tracer's area lights without
        // shadows are the contract's grid, like the oracle's).
        let _ = has_area;
        let judged = true;
        let pass = r["pass"].as_bool().unwrap_or(false);
        let imax = r["interior_max"].as_f64().unwrap_or(f64::NAN);
        let share = r["differing_share"].as_f64().unwrap_or(f64::NAN);
        let shown = r["interior_shown"].as_u64().unwrap_or(0);
        table
            .entry((j.case, j.converged))
            .or_default()
            .insert((j.backend, j.model), (imax, share, shown, judged));
        if judged {
            worst = worst.max(imax);
            if pass && shown < MIN_INTERIOR_SHOWN {
                failures.push(format!(
                    "{} --backend {} --shading {}: only {shown} interior pixels on triangles",
                    case.name, j.backend, j.model
                ));
            }
            if !pass {
                let tag = if j.converged { "-converged" } else { "" };
                let check = format!("gl_oracle/{}{tag}-{}-{}", case.name, j.backend, j.model);
                let images = match (
                    glint::image_io::read(&j.exr),
                    glint::image_io::read(&oracle_exr(&dir, &case.name, tag, j.model)),
                ) {
                    (Ok(mine), Ok(gl)) => {
                        common::write_failure_images(&check, &mine.image, &gl.image, TOLERANCE)
                            .display()
                            .to_string()
                    }
                    (a, b) => format!("none ({:?} / {:?})", a.err(), b.err()),
                };
                failures.push(format!(
                    "{} --backend {} --shading {}{}: {}; images in {images}\n    {}",
                    case.name,
                    j.backend,
                    j.model,
                    if j.converged {
                        " (area samples 1024)"
                    } else {
                        ""
                    },
                    r["why"].as_str().unwrap_or("?"),
                    r
                ));
            }
        }
    }
    let mut text = String::new();
    writeln!(
        text,
        "\ngl_oracle: max abs difference over interior pixels, glint vs OpenGL ({renderer});\n\
         then the share of pixels whose triangle differs and the number of interior pixels on a \
         triangle; * = not judged"
    )
    .unwrap();
    write!(text, "{:<44}", "case").unwrap();
    for b in BACKENDS {
        for m in MODELS {
            write!(text, " {:>24}", format!("{b}/{m}")).unwrap();
        }
    }
    writeln!(text).unwrap();
    for ((c, converged), row) in &table {
        let case = &cases[*c];
        let name = if *converged {
            format!("{} [area 1024]", case.name)
        } else {
            case.name.clone()
        };
        write!(text, "{name:<44}").unwrap();
        for b in BACKENDS {
            for m in MODELS {
                match row.get(&(b, m)) {
                    Some((d, s, n, judged)) => write!(
                        text,
                        " {:>24}",
                        format!(
                            "{d:.2e}{} {:.2}% {n}",
                            if *judged { "" } else { "*" },
                            s * 100.0
                        )
                    )
                    .unwrap(),
                    None => write!(text, " {:>24}", "-").unwrap(),
                }
            }
        }
        writeln!(text).unwrap();
    }
    writeln!(
        text,
        "gl_oracle: {} checks in {:.1} s (glint {:.1} s), worst judged interior difference {worst:.3e}, tolerance {TOLERANCE:e}",
        results.len(),
        started.elapsed().as_secs_f64(),
        glint_time.as_secs_f64()
    )
    .unwrap();
    println!("{text}");
    assert!(
        failures.is_empty(),
        "{} checks fail the contract's comparison (files in {}):\n{}",
        failures.len(),
        dir.display(),
        failures.join("\n")
    );
}
