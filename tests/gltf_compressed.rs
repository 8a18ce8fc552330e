//! Compressed geometry renders the same triangles as its uncompressed
//! original: Draco (KHR_draco_mesh_compression), meshopt
//! (EXT_meshopt_compression) and quantized (KHR_mesh_quantization)
//! versions of two models made by gltf-transform
//! (tests/data/compressed/README.md), and the Khronos 2CylinderEngine
//! sample with its Draco twin when Debian's assimp-testmodels is installed.
//!
//! The oracle is the uncompressed original, read by the plain accessor
//! path: the same number of triangles, matched one to one up to order and
//! corner rotation (winding kept) with every corner within the encoder's
//! quantization error; corner normals within a stated angle; and renders
//! by both backends whose triangle ids agree, through that matching, on
//! every interior pixel, with interior colours close.

mod compressed;

use std::path::PathBuf;

use compressed::{
    Matched, data, degenerate, extent, load, match_into, match_triangles, original, world_triangles,
};
use glint::film::NO_TRIANGLE;
use glint::scene::gltf::{self, GltfOptions};
use glint::scene::{MaterialInputs, Mesh, Scene};
use glint::{Backend, RenderSettings, Vec3};

/// gltf-transform 4.5.1 quantizes positions to 14 bits over each mesh's
/// largest extent (its default for `draco`, `meshopt` and `quantize`):
/// for signed normalized storage a step is extent/(2^13 − 1), and
/// rounding moves a corner by at most half a step per axis, √3/2 of a step
/// in 3D (measured: up to 0.49 of a step). The tolerance is one step of
/// the whole model's world extent.
const POSITION_BITS: i32 = 14;

fn tolerance(extent: f32) -> f32 {
    extent / (2f32.powi(POSITION_BITS - 1) - 1.0)
}

/// Corner normals: 10-bit Draco normals (~0.1°) and 8-bit octahedral
/// meshopt normals (~1°, measured 1.1° in meshopt_tests.rs) stay under 2°.
const NORMAL_DEGREES: f32 = 2.0;

fn compare_models(model: &str, variant: &str) -> Matched {
    let orig = world_triangles(&load(&original(model)));
    let path = data(&format!("{model}-{variant}.glb"));
    let dec = world_triangles(&load(&path));
    let tol = tolerance(extent(&orig));
    let m = match_triangles(&orig, &dec, tol).unwrap_or_else(|e| panic!("{model}-{variant}: {e}"));
    eprintln!(
        "{model}-{variant}: {} triangles matched; max corner error {:.3e} = {:.2} steps (tolerance 1 step, {tol:.3e}), max normal angle {:.3}°",
        dec.len(),
        m.max_position_error,
        m.max_position_error / tol,
        m.max_normal_angle.to_degrees()
    );
    assert!(
        m.max_normal_angle.to_degrees() < NORMAL_DEGREES,
        "{model}-{variant}: normals off by {}°",
        m.max_normal_angle.to_degrees()
    );
    m
}

#[test]
fn draco_meshopt_and_quantized_models_hold_the_original_triangles() {
    for model in ["knot", "parts"] {
        for variant in ["draco", "meshopt", "quantized"] {
            compare_models(model, variant);
        }
    }
    // Sequential connectivity (no Edgebreaker) decodes the same.
    compare_models("parts", "draco-seq");
}

/// The model's scene (camera, lights) with the meshes of `variant`, and
/// no specular term (see below).
fn scene_with(model: &str, variant: Option<&str>) -> Scene {
    let loaded = gltf::load_scene(&original(model), &GltfOptions::default()).unwrap();
    let mut scene = loaded.scene;
    if let Some(v) = variant {
        let m = load(&data(&format!("{model}-{v}.glb")));
        scene.materials = m.materials;
        scene.material_inputs = m.material_inputs;
        scene.meshes = m
            .meshes
            .into_iter()
            .map(|g| Mesh {
                name: g.name,
                data: g.data,
                transform: g.transform,
                material: g.material,
            })
            .collect();
    }
    // The models are untextured: their constant terms are all there is,
    // and with Constant inputs the shading reads those (a glTF material's
    // own inputs recompute Ks from the file, which would undo ks = 0).
    assert_eq!(scene.materials.len(), scene.material_inputs.len());
    for (m, inputs) in scene.materials.iter_mut().zip(&mut scene.material_inputs) {
        m.ks = Vec3::ZERO;
        *inputs = MaterialInputs::Constant;
    }
    scene
}

#[test]
fn renders_of_both_backends_agree_with_the_originals() {
    for model in ["knot", "parts"] {
        for variant in ["draco", "meshopt", "quantized"] {
            let matched = compare_models(model, variant);
            let a = scene_with(model, None);
            let b = scene_with(model, Some(variant));
            let light = a
                .lights
                .iter()
                .map(|l| l.diffuse.max_element())
                .fold(0.0, f32::max);
            let kd = a
                .materials
                .iter()
                .map(|m| m.kd.max_element())
                .fold(0.0, f32::max);
            for backend in [Backend::RayTrace, Backend::Raster] {
                let settings = RenderSettings {
                    width: 320,
                    height: 240,
                    backend,
                    // A shadow boundary moved by the quantization error
                    // flips whole pixels: compare the shading alone.
                    shadows: false,
                    ..a.render.settings()
                };
                let ia = glint::render(&a, &settings).unwrap().image;
                let ib = glint::render(&b, &settings).unwrap().image;
                // Every pixel: the triangle seen must be the matched one,
                // except where an edge moved by the quantization error
                // crosses the pixel's sample point (a handful). Where they
                // agree, the diffuse shading Id·Kd·max(N·L, 0) can differ
                // by at most Id·Kd·sin(δ) for a normal δ off (δ: the
                // largest corner normal error; interpolation does not
                // exceed it): all but a few pixels (a grazing surface at a
                // silhouette flips its shading normal) within that.
                let bound = light * kd * matched.max_normal_angle.sin() + 1e-4;
                let (mut covered, mut wrong, mut agree, mut off, mut sum) = (0, 0, 0, 0, 0.0f64);
                for i in 0..ia.triangle.len() {
                    let mapped = match ib.triangle[i] {
                        NO_TRIANGLE => NO_TRIANGLE,
                        t => matched.to_original[&(t as usize)] as u32,
                    };
                    covered += (ia.triangle[i] != NO_TRIANGLE) as usize;
                    if mapped != ia.triangle[i] {
                        wrong += 1;
                    } else if mapped != NO_TRIANGLE {
                        let d = (ia.rgb[i] - ib.rgb[i]).abs().max_element();
                        agree += 1;
                        off += (d > bound) as usize;
                        sum += d as f64;
                    }
                }
                let mean = sum / agree as f64;
                eprintln!(
                    "{model}-{variant} {}: {covered} covered pixels, {wrong} see another triangle; where they agree, mean colour difference {mean:.2e}, {off} pixels over the bound {bound:.2e}",
                    backend
                );
                assert!(covered > 10_000, "{model}: the model fills the image");
                assert!(
                    wrong * 100 < covered,
                    "{model}-{variant} {}: {wrong} pixels see another triangle",
                    backend
                );
                assert!(
                    off * 200 < agree,
                    "{model}-{variant} {}: colours differ ({off} pixels over {bound})",
                    backend
                );
            }
        }
    }
}

/// The smallest altitude of a triangle.
fn altitude(t: &compressed::Tri) -> f32 {
    let [a, b, c] = t.p;
    let longest = (b - a).length().max((c - a).length()).max((c - b).length());
    (b - a).cross(c - a).length() / longest
}

/// Debian's assimp-testmodels, or the folder named by GLINT_ASSIMP_MODELS
/// (its `models` directory).
fn assimp_models() -> Option<PathBuf> {
    let dir = std::env::var_os("GLINT_ASSIMP_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/usr/share/assimp/models"));
    dir.join("glTF2/draco/2CylinderEngine.gltf")
        .is_file()
        .then_some(dir)
}

/// The Khronos 2CylinderEngine (CC-BY 4.0 © Cesium) and its Draco twin
/// (an external .bin, from an older Draco encoder that dropped the
/// model's zero-area triangles).
#[test]
fn khronos_draco_sample_matches_its_uncompressed_twin() {
    let Some(dir) = assimp_models() else {
        eprintln!(
            "SKIPPED: the Khronos 2CylinderEngine Draco sample needs Debian's assimp-testmodels (/usr/share/assimp/models) or GLINT_ASSIMP_MODELS"
        );
        return;
    };
    let plain = load(&dir.join("glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb"));
    let draco = load(&dir.join("glTF2/draco/2CylinderEngine.gltf"));
    assert_eq!(plain.meshes.len(), draco.meshes.len());
    let orig = world_triangles(&plain);
    let dec = world_triangles(&draco);
    // Draco's own encoder quantizes positions to 11 bits by default, over
    // each primitive's range: one 11-bit step of the whole model bounds it.
    let tol = extent(&orig) / (2f32.powi(11) - 1.0);
    // Every decoded triangle is an original one; the originals left over
    // must be the zero-area ones the encoder dropped, or slivers thinner
    // than the quantization step (which quantizing flattens).
    let m = match_into(&orig, &dec, tol).unwrap_or_else(|e| panic!("{e}"));
    let dropped_degenerate = m
        .unmatched
        .iter()
        .filter(|&&o| degenerate(&orig[o]))
        .count();
    let dropped_slivers = m
        .unmatched
        .iter()
        .filter(|&&o| !degenerate(&orig[o]) && altitude(&orig[o]) < tol)
        .count();
    eprintln!(
        "2CylinderEngine: {} triangles, {} decoded, all matched; {} originals left over: {dropped_degenerate} of zero area, {dropped_slivers} slivers thinner than a step; max corner error {:.3e} (tolerance {tol:.3e}), normals within {:.3}°",
        orig.len(),
        dec.len(),
        m.unmatched.len(),
        m.max_position_error,
        m.max_normal_angle.to_degrees()
    );
    assert_eq!(
        dropped_degenerate + dropped_slivers,
        m.unmatched.len(),
        "only zero-area triangles are missing"
    );
    assert!(m.max_normal_angle.to_degrees() < NORMAL_DEGREES);
}

/// KHR_meshopt_compression (the ratified successor) has the same JSON:
/// the meshopt model with the extension renamed decodes the same.
#[test]
fn khr_meshopt_compression_reads_as_ext() {
    let mut g = compressed::Glb::read(&data("parts-meshopt.glb"));
    let text = serde_json::to_string(&g.json).unwrap();
    g.json =
        serde_json::from_str(&text.replace("EXT_meshopt_compression", "KHR_meshopt_compression"))
            .unwrap();
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("khr-meshopt");
    std::fs::create_dir_all(&d).unwrap();
    let path = d.join("parts-khr-meshopt.glb");
    std::fs::write(&path, g.bytes()).unwrap();
    let orig = world_triangles(&load(&original("parts")));
    let dec = world_triangles(&load(&path));
    match_triangles(&orig, &dec, tolerance(extent(&orig))).unwrap();
}
