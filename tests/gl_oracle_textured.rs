//! Textured scenes against the independent OpenGL implementation
//! (`tools/gl-oracle`), by textures.md's rule for textured images: interior
//! pixels within 2e-3, the pixels the oracle marks `Excluded` (within 1e-5
//! texel units of a NEAREST texel boundary, or within 1e-4 of an alpha
//! cutoff) counted, not compared, and under 0.1 % of the image.
//!
//! The scenes:
//! - every case of the oracle's generator (`tools/gl-oracle/make_cases.py`)
//!   whose rule is "textured" (wrap modes, sRGB, KHR_texture_transform,
//!   NEAREST, MASK, normal maps with and without TANGENT, TEXCOORD_1,
//!   WebP, JPEG, ...), written and described by the oracle, not here;
//! - a real asset, Khronos's BoxTextured (its copy in
//!   `scenes/assets/BoxTextured/`, and, with Debian's assimp-testmodels or
//!   `GLINT_ASSIMP_MODELS`, its `.gltf`, `.glb` and embedded variants);
//! - with assimp-testmodels, the ClearCoat sample's JPEG normal map and
//!   PNG label texture on a TOML material (the model itself uses
//!   KHR_materials_clearcoat, BLEND and coplanar layers, none of which the
//!   cross-check covers).
//!
//! JPEG: decoders differ by a few LSB (textures.md, "Decoders"), so the
//! oracle is given glint's decoded texels, re-encoded losslessly as PNG
//! (its `--texel-override`), made here with glint's own decoder.
//!
//! Each scene is rendered by the `glint` binary with both backends in
//! every shading model at 1 spp without shadows (the scenes say
//! `texture_filter = "bilinear"`), and the oracle compares every image with
//! its own. Skipped without the oracle unless `GLINT_REQUIRE_GL=1`.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::oracle::{BACKENDS, batch, make_cases, manifest_dir, python, renderer_or_skip};
use common::oracle::{required, run_glint};
use serde_json::{Value, json};

const MODELS: [&str; 3] = ["flat", "gouraud", "phong"];
/// textures.md's tolerance for interior pixels of textured images.
const TEXTURED_TOLERANCE: f64 = 2e-3;
/// Each check must compare at least this many interior pixels on a triangle.
const MIN_INTERIOR_SHOWN: u64 = 100;

/// One scene to check.
struct Case {
    name: String,
    toml: PathBuf,
    models: Vec<String>,
    /// The oracle's `--texel-override` folder, when the scene has a JPEG.
    overrides: Option<PathBuf>,
}

/// The assimp test models folder, when present.
fn assimp_models() -> Option<PathBuf> {
    let dir = std::env::var_os("GLINT_ASSIMP_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/usr/share/assimp/models"));
    dir.join("glTF2").is_dir().then_some(dir)
}

/// The bytes of image `index` of the glTF file `model` (a `.glb` with its
/// image in a bufferView, or a `.gltf` / `.glb` naming a file by `uri`).
fn gltf_image_bytes(model: &Path, index: usize) -> Vec<u8> {
    let data = std::fs::read(model).unwrap();
    let (json, bin): (Value, &[u8]) = if data.starts_with(b"glTF") {
        let u32_at = |k: usize| u32::from_le_bytes(data[k..k + 4].try_into().unwrap()) as usize;
        let json_len = u32_at(12);
        let json = serde_json::from_slice(&data[20..20 + json_len]).unwrap();
        let bin_at = 20 + json_len;
        let bin: &[u8] = if data.len() > bin_at + 8 {
            &data[bin_at + 8..bin_at + 8 + u32_at(bin_at)]
        } else {
            &[]
        };
        (json, bin)
    } else {
        (serde_json::from_slice(&data).unwrap(), &[])
    };
    let image = &json["images"][index];
    if let Some(uri) = image["uri"].as_str() {
        return std::fs::read(model.parent().unwrap().join(uri)).unwrap();
    }
    let view = &json["bufferViews"][image["bufferView"].as_u64().unwrap() as usize];
    let at = view["byteOffset"].as_u64().unwrap_or(0) as usize;
    bin[at..at + view["byteLength"].as_u64().unwrap() as usize].to_vec()
}

/// Writes glint's decoded texels of the image `bytes` (named `name`) as an
/// 8-bit RGBA PNG at `out`: the stored bytes, which every texel decode
/// starts from.
fn write_texel_override(bytes: &[u8], name: &str, out: &Path) {
    use glint::texture::{BitDepth, ColorSpace, DecodeLimits, decode_image};
    let limits = DecodeLimits { max_bytes: 1 << 30 };
    let t = decode_image(bytes, name, None, &limits).unwrap().texture;
    assert_eq!(t.bit_depth(), BitDepth::Eight, "{name}: an 8-bit image");
    let (w, h) = (t.width(), t.height());
    let mut rgba = Vec::with_capacity((w * h * 4) as usize);
    for j in 0..h {
        for i in 0..w {
            let v = t.texel(i, j, ColorSpace::Linear).unwrap();
            rgba.extend(v.to_array().map(|c| (c * 255.0).round() as u8));
        }
    }
    image::RgbaImage::from_raw(w, h, rgba)
        .unwrap()
        .save(out)
        .unwrap();
}

/// The oracle's textured cases, with their texel overrides written.
fn oracle_cases(py: &Path, dir: &Path, mikktspace: bool) -> Vec<Case> {
    let out = dir.join("cases");
    let listed = make_cases(py, &out);
    let mut cases = Vec::new();
    for c in listed.iter().filter(|c| c["rule"] == "textured") {
        let name = c["name"].as_str().unwrap().to_string();
        let needs: Vec<&str> = c["needs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_str().unwrap())
            .collect();
        if needs.contains(&"mikktspace") && !mikktspace {
            assert!(
                !required(),
                "{name} needs pymikktspace (tools/gl-oracle/install_mikktspace.sh)"
            );
            println!(
                "gl_oracle_textured: {name} left out: no pymikktspace in {}",
                py.display()
            );
            continue;
        }
        assert_eq!(c["tolerance"].as_f64(), Some(TEXTURED_TOLERANCE), "{name}");
        let mut overrides = None;
        if needs.contains(&"texel_override") {
            let folder = out.join(format!("{name}-texels"));
            std::fs::create_dir_all(&folder).unwrap();
            for file in c["texel_overrides"].as_array().unwrap() {
                // "<glTF file>.images<i>.png"
                let file = file.as_str().unwrap();
                let stem = file.strip_suffix(".png").unwrap();
                let (model, index) = stem.rsplit_once(".images").unwrap();
                let bytes = gltf_image_bytes(&out.join(model), index.parse().unwrap());
                write_texel_override(&bytes, file, &folder.join(file));
            }
            overrides = Some(folder);
        }
        let models = match c["models"].as_array() {
            Some(m) => m.iter().map(|m| m.as_str().unwrap().to_string()).collect(),
            None => panic!("{name}: a textured case without shading models"),
        };
        cases.push(Case {
            name,
            toml: out.join(c["scene"].as_str().unwrap()),
            models,
            overrides,
        });
    }
    cases
}

const LIGHTS: &str = "[ambient]\nintensity = [0.2, 0.2, 0.2]\n\
[[lights]]\ntype = \"point\"\nposition = [3.0, 4.0, 5.0]\ndiffuse = [0.8, 0.8, 0.8]\nspecular = [1.0, 1.0, 1.0]\n\
[[lights]]\ntype = \"directional\"\ndirection = [-1.0, 0.3, 0.5]\ndiffuse = [0.25, 0.25, 0.3]\n";

fn render_table(w: u32, h: u32) -> String {
    format!(
        "[render]\nwidth = {w}\nheight = {h}\nbackground = [0.1, 0.1, 0.12]\ntexture_filter = \"bilinear\"\n"
    )
}

/// BoxTextured (a 1-unit cube, the Cesium logo as base colour, REPEAT ×
/// CLAMP_TO_EDGE, LINEAR) seen from a corner, three faces showing.
fn box_scene(model: &Path) -> String {
    format!(
        "{}[camera]\nposition = [1.6, 1.3, 2.2]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 40.0\n{LIGHTS}\
[[objects]]\nmesh = {}\nrotation_axis = [0.0, 1.0, 0.0]\nrotation_degrees = 20.0\n",
        render_table(200, 150),
        serde_json::to_string(&model.to_string_lossy()).unwrap()
    )
}

/// The real assets: the committed BoxTextured, its assimp variants and
/// ClearCoat's textures, when there.
fn asset_cases(dir: &Path, mikktspace: bool) -> Vec<Case> {
    let all: Vec<String> = MODELS.iter().map(|m| m.to_string()).collect();
    let mut models = vec![(
        "box-committed".to_string(),
        manifest_dir().join("scenes/assets/BoxTextured/BoxTextured.glb"),
    )];
    let assimp = assimp_models();
    if let Some(a) = &assimp {
        let g = a.join("glTF2");
        for (tag, file) in [
            ("gltf", "BoxTextured-glTF/BoxTextured.gltf"),
            ("glb", "BoxTextured-glTF-Binary/BoxTextured.glb"),
            ("embedded", "BoxTextured-glTF-Embedded/BoxTextured.gltf"),
        ] {
            models.push((format!("box-assimp-{tag}"), g.join(file)));
        }
    } else {
        assert!(
            !required() || std::env::var_os("GLINT_ASSIMP_MODELS").is_none(),
            "GLINT_ASSIMP_MODELS is set but has no glTF2 folder"
        );
        println!("gl_oracle_textured: assimp-testmodels absent: only the committed BoxTextured");
    }
    let mut cases: Vec<Case> = models
        .into_iter()
        .map(|(name, model)| {
            assert!(model.exists(), "{}", model.display());
            let toml = dir.join(format!("{name}.toml"));
            std::fs::write(&toml, box_scene(&model)).unwrap();
            Case {
                name,
                toml,
                models: all.clone(),
                overrides: None,
            }
        })
        .collect();
    if let Some(a) = assimp.as_ref().filter(|_| mikktspace) {
        // ClearCoat's JPEG normal map (and its PNG labels as Kd) on a
        // sphere; the oracle reads glint's texels of the JPEG.
        let cc = a.join("glTF2/ClearCoat-glTF");
        let folder = dir.join("clearcoat-texels");
        std::fs::create_dir_all(&folder).unwrap();
        for file in ["PlasticWrap_normals.jpg", "ClearCoatLabels.png"] {
            std::fs::copy(cc.join(file), dir.join(file)).unwrap();
        }
        let name = "PlasticWrap_normals.jpg.png";
        let jpg = std::fs::read(dir.join("PlasticWrap_normals.jpg")).unwrap();
        write_texel_override(&jpg, name, &folder.join(name));
        let sphere = dir.join("sphere.glb");
        let mesh = glint::primitives::uv_sphere(1.0, 32, 16);
        glint::scene::glb::write_glb(&sphere, &[glint::scene::glb::GlbMesh::new(&mesh)]).unwrap();
        let toml = dir.join("clearcoat-textures.toml");
        std::fs::write(
            &toml,
            format!(
                "{}[camera]\nposition = [0.0, 0.5, 3.2]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 45.0\n{LIGHTS}\
[materials.wrap]\nkd = [0.9, 0.8, 0.7]\nks = [0.6, 0.6, 0.6]\nshininess = 30.0\n\
kd_texture = \"ClearCoatLabels.png\"\nnormal_texture = \"PlasticWrap_normals.jpg\"\n\
[[objects]]\nmesh = \"sphere.glb\"\nmaterial = \"wrap\"\n",
                render_table(200, 150)
            ),
        )
        .unwrap();
        cases.push(Case {
            name: "clearcoat-textures".into(),
            toml,
            models: all,
            overrides: Some(folder),
        });
    }
    cases
}

#[test]
fn textured_scenes_match_opengl_by_the_textured_rule() {
    let py = python();
    let Some(renderer) = renderer_or_skip(&py, "gl_oracle_textured") else {
        return;
    };
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gl-oracle-textured");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mikktspace = Command::new(&py)
        .args(["-c", "import mikktspace"])
        .status()
        .is_ok_and(|s| s.success());
    let mut cases = oracle_cases(&py, &dir, mikktspace);
    let generated = cases.len();
    assert!(
        generated >= 20,
        "make_cases.py gave {generated} textured cases"
    );
    cases.extend(asset_cases(&dir, mikktspace));

    // (case, backend, model, exr), rendered two at a time.
    let mut jobs = Vec::new();
    for (c, case) in cases.iter().enumerate() {
        for model in &case.models {
            for backend in BACKENDS {
                let exr = dir.join(format!("{}-{backend}-{model}.exr", case.name));
                jobs.push((c, backend, model.as_str(), exr));
            }
        }
    }
    let next = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                while let Some((c, backend, model, exr)) =
                    jobs.get(next.fetch_add(1, std::sync::atomic::Ordering::Relaxed))
                {
                    run_glint(&cases[*c].toml, backend, model, None, exr);
                }
            });
        }
    });

    let mut manifest = Vec::new();
    let mut order = Vec::new();
    for (c, case) in cases.iter().enumerate() {
        for model in &case.models {
            let mine: Vec<usize> = (0..jobs.len())
                .filter(|&k| jobs[k].0 == c && jobs[k].2 == model)
                .collect();
            let mut job = json!({
                "scene": case.toml,
                "shading": model,
                "against": mine.iter().map(|&k| &jobs[k].3).collect::<Vec<_>>(),
                "save": dir.join(format!("{}-oracle-{model}.exr", case.name)),
                "tolerance": TEXTURED_TOLERANCE,
            });
            if let Some(o) = &case.overrides {
                job["texel_override"] = json!(o);
            }
            manifest.push(job);
            order.extend(mine);
        }
    }
    let results = batch(&py, &manifest, &dir.join("manifest.json"), &[], order.len());

    let mut table: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    let mut failures = Vec::new();
    let mut worst = 0.0f64;
    for (r, &k) in results.iter().zip(&order) {
        let (c, backend, model, exr) = &jobs[k];
        let case = &cases[*c];
        let check = format!("{} --backend {backend} --shading {model}", case.name);
        let imax = r["interior_max"].as_f64().unwrap_or(f64::NAN);
        let shown = r["interior_shown"].as_u64().unwrap_or(0);
        let excluded = r["excluded_share"].as_f64().unwrap_or(f64::NAN);
        assert_eq!(
            r["rule"], "textured",
            "{check}: the oracle did not apply the textured rule"
        );
        let pass = r["pass"].as_bool().unwrap_or(false);
        table.entry(*c).or_default().push(format!(
            "{backend}/{model} {imax:.2e} ex {:.3}% n {shown}",
            excluded * 100.0
        ));
        worst = worst.max(imax);
        if !pass {
            let oracle = dir.join(format!("{}-oracle-{model}.exr", case.name));
            let images = match (glint::image_io::read(exr), glint::image_io::read(&oracle)) {
                (Ok(mine), Ok(gl)) => common::write_failure_images(
                    &format!("gl_oracle_textured/{}-{backend}-{model}", case.name),
                    &mine.image,
                    &gl.image,
                    TEXTURED_TOLERANCE,
                )
                .display()
                .to_string(),
                (a, b) => format!("none ({:?} / {:?})", a.err(), b.err()),
            };
            failures.push(format!(
                "{check}: {}; images in {images}\n    {r}",
                r["why"].as_str().unwrap_or("?")
            ));
        } else if shown < MIN_INTERIOR_SHOWN {
            failures.push(format!(
                "{check}: only {shown} interior pixels on triangles"
            ));
        }
    }
    println!(
        "\ngl_oracle_textured: glint vs OpenGL ({renderer}), textured rule: max interior difference, excluded share, interior pixels on a triangle"
    );
    for (c, row) in &table {
        println!("{:<28} {}", cases[*c].name, row.join(" | "));
    }
    println!(
        "gl_oracle_textured: {} checks on {} scenes ({generated} from make_cases.py), worst interior difference {worst:.3e}, tolerance {TEXTURED_TOLERANCE:e}",
        results.len(),
        cases.len()
    );
    assert!(
        failures.is_empty(),
        "{} checks fail textures.md's comparison (files in {}):\n{}",
        failures.len(),
        dir.display(),
        failures.join("\n")
    );
}
