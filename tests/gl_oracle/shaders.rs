//! Scene programs (`[shader]`) in real OpenGL: each program of
//! `scenes/shaders/` (the lecture's two, verbatim, and eight written for the
//! tests) and a texture program written here, in a scene with spec keys
//! only, rendered by both glint backends and by the oracle from the same
//! GLSL source, compared the contract's way at 1e-3 on interior pixels.

use std::path::Path;

use glint::primitives;
use glint::scene::glb::{GlbMesh, write_glb};

/// (name, scene body after the common head, shader files it uses).
pub fn cases(dir: &Path) -> Vec<(String, String)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/shaders");
    std::fs::create_dir_all(dir.join("shaders")).unwrap();
    for e in std::fs::read_dir(&src).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "vert" || x == "frag") {
            std::fs::copy(&p, dir.join("shaders").join(p.file_name().unwrap())).unwrap();
        }
    }
    write_glb(
        &dir.join("sh-sphere.glb"),
        &[GlbMesh::new(&primitives::uv_sphere(1.0, 32, 16))],
    )
    .unwrap();
    write_glb(
        &dir.join("sh-plane.glb"),
        &[GlbMesh::new(&primitives::plane(2.4, 6))],
    )
    .unwrap();
    let head = "[render]\nwidth = 160\nheight = 120\nbackground = [0.05, 0.05, 0.1]\n\
        [camera]\nposition = [0.0, 0.4, 4.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 40.0\n\
        [ambient]\nintensity = [0.2, 0.2, 0.2]\n";
    let orange = "[materials.orange]\nka = [1.0, 0.3, 0.0]\nkd = [1.0, 0.3, 0.0]\nks = [0.8, 0.8, 0.8]\nshininess = 20.0\n";
    let directional = "[[lights]]\ntype = \"directional\"\ndirection = [0.3, 0.5, 1.0]\ndiffuse = [0.8, 0.8, 0.8]\n";
    let eye_point = "[[lights]]\ntype = \"point\"\nposition = [0.0, 0.4, 4.0]\ndiffuse = [0.7, 0.7, 0.7]\nspecular = [1.0, 1.0, 1.0]\n";
    let point = "[[lights]]\ntype = \"point\"\nposition = [1.5, 2.0, 4.0]\ndiffuse = [0.7, 0.7, 0.7]\nspecular = [1.0, 1.0, 1.0]\n";
    let sphere = |extra: &str| {
        format!("[[objects]]\nmesh = \"sh-sphere.glb\"\nmaterial = \"orange\"\n{extra}")
    };
    let program = |vs: &str, fs: &str, attrs: &[(&str, &str)], unis: &[(&str, &str)]| {
        let mut s = format!(
            "[shader]\nvertex = \"shaders/{vs}\"\nfragment = \"shaders/{fs}\"\n[shader.attributes]\n"
        );
        for (k, v) in attrs {
            s += &format!("{k} = \"{v}\"\n");
        }
        s += "[shader.uniforms]\n";
        for (k, v) in unis {
            s += &format!("{k} = {v}\n");
        }
        s
    };
    let lecture_attrs = [("aVertexPosition", "position"), ("aVertexNormal", "normal")];
    let mut out = Vec::new();
    let mut add = |name: &str, body: String| out.push((name.to_string(), format!("{head}{body}")));
    add(
        "shader-lecture-gouraud",
        directional.to_string()
            + orange
            + &sphere("")
            + &program(
                "gouraud.vert",
                "gouraud.frag",
                &lecture_attrs,
                &[
                    ("uMVMatrix", "\"model_view\""),
                    ("uPMatrix", "\"projection\""),
                    ("uNMatrix", "\"normal_matrix\""),
                    ("L", "\"light0_direction_eye\""),
                    ("Ia", "\"ambient\""),
                    ("Ip", "\"light0_diffuse\""),
                    ("Ka", "\"material_ka\""),
                    ("Kd", "\"material_kd\""),
                ],
            ),
    );
    add(
        "shader-lecture-phong",
        eye_point.to_string()
            + orange
            + &sphere("rotation_axis = [0.0, 1.0, 0.0]\nrotation_degrees = 25.0\n")
            + &program(
                "phong.vert",
                "phong.frag",
                &lecture_attrs,
                &[
                    ("uMVMMatrix", "\"model_view\""),
                    ("uPMMatrix", "\"projection\""),
                    ("uNMatrix", "\"normal_matrix\""),
                    ("uLightSourcePosition", "\"light0_position_model\""),
                    ("Ia", "\"ambient\""),
                    ("Is", "\"light0_specular\""),
                    ("Id", "\"light0_diffuse\""),
                    ("Ka", "\"material_ka\""),
                    ("Ks", "\"material_ks\""),
                    ("Kd", "\"material_kd\""),
                    ("s", "\"material_shininess\""),
                ],
            ),
    );
    add(
        "shader-toon",
        directional.to_string()
            + orange
            + &sphere("scale = [1.0, 0.8, 1.0]\n")
            + &program(
                "toon.vert",
                "toon.frag",
                &[("aPos", "position"), ("aNormal", "normal")],
                &[
                    ("uModel", "\"model\""),
                    ("uViewProj", "\"view_projection\""),
                    ("uWorldNormal", "\"world_normal_matrix\""),
                    ("uLightDir", "\"light0_direction\""),
                    ("uColor", "[0.9, 0.5, 0.2]"),
                    ("uBands", "4.0"),
                ],
            ),
    );
    add(
        "shader-rim",
        point.to_string()
            + orange
            + &sphere("")
            + &program(
                "rim.vert",
                "rim.frag",
                &[("position", "position"), ("normal", "normal")],
                &[
                    ("mvp", "\"model_view_projection\""),
                    ("model", "\"model\""),
                    ("nworld", "\"world_normal_matrix\""),
                    ("eye", "\"camera_position\""),
                    ("base", "[0.2, 0.3, 0.6]"),
                    ("rim_color", "[1.0, 0.8, 0.3]"),
                    ("rim_power", "3.0"),
                ],
            ),
    );
    let plane = |extra: &str| format!("[[objects]]\nmesh = \"sh-plane.glb\"\n{extra}");
    add(
        "shader-checker",
        point.to_string()
            + &plane("rotation_axis = [1.0, 0.0, 0.0]\nrotation_degrees = 50.0\n")
            + &program(
                "checker.vert",
                "checker.frag",
                &[("pos", "position")],
                &[
                    ("mvp", "\"model_view_projection\""),
                    ("freq", "2.5"),
                    ("colors", "[[0.9, 0.9, 0.85], [0.1, 0.2, 0.5]]"),
                ],
            ),
    );
    // derivatives on a perspective (non-affine) varying: fwidth, dFdx and
    // dFdyFine, each record run in its 2×2 quad
    for (name, frag, degrees, freq) in [
        ("shader-aa-checker", "aa-checker.frag", "65.0", "8.0"),
        ("shader-grid-lines", "grid.frag", "40.0", "5.0"),
    ] {
        add(
            name,
            point.to_string()
                + &plane(&format!(
                    "rotation_axis = [1.0, 0.0, 0.0]\nrotation_degrees = {degrees}\n"
                ))
                + &program(
                    "checker.vert",
                    frag,
                    &[("pos", "position")],
                    &[
                        ("mvp", "\"model_view_projection\""),
                        ("freq", freq),
                        ("colors", "[[0.9, 0.9, 0.85], [0.1, 0.2, 0.5]]"),
                    ],
                ),
        );
    }
    add(
        "shader-discard",
        point.to_string()
            + orange
            + &plane("rotation_axis = [1.0, 0.0, 0.0]\nrotation_degrees = 80.0\n")
            + &sphere("translation = [0.0, 0.0, -1.5]\n")
            + &program(
                "discard.vert",
                "discard.frag",
                &[("aPos", "position")],
                &[("uMVP", "\"model_view_projection\""), ("uInvert", "false")],
            ),
    );
    add(
        "shader-flat-varying",
        point.to_string()
            + orange
            + &sphere("rotation_axis = [0.0, 1.0, 0.0]\nrotation_degrees = 30.0\n")
            + &program(
                "flat.vert",
                "flat.frag",
                &[("p", "position"), ("n", "normal")],
                &[
                    ("mvp", "\"model_view_projection\""),
                    ("nm", "\"normal_matrix\""),
                ],
            ),
    );
    let lights3 = format!(
        "{point}[[lights]]\ntype = \"point\"\nposition = [-3.0, 0.5, 2.0]\ndiffuse = [0.1, 0.3, 0.8]\n\
         {directional}[[lights]]\ntype = \"point\"\nposition = [0.0, -3.0, 1.0]\ndiffuse = [0.5, 0.1, 0.1]\n"
    );
    add(
        "shader-light-loop",
        lights3
            + orange
            + &sphere("")
            + &program(
                "loop.vert",
                "loop.frag",
                &[("position", "position"), ("normal", "normal")],
                &[
                    ("model", "\"model\""),
                    ("view_projection", "\"view_projection\""),
                    ("world_normal_matrix", "\"world_normal_matrix\""),
                    ("count", "\"num_lights\""),
                    ("positions", "\"light_positions\""),
                    ("diffuse", "\"light_diffuse\""),
                    ("types", "\"light_types\""),
                    ("kd", "\"material_kd\""),
                    ("ia", "\"ambient\""),
                ],
            ),
    );
    // a sampler2D bound by a texture table (the oracle's form), GL LINEAR
    // at level 0, mirrored along t: uv from the plane's model x, z,
    // reaching [-0.4, 1.4] for the wraps
    std::fs::write(dir.join("shaders/texture.vert"), TEXTURE_VERT).unwrap();
    std::fs::write(dir.join("shaders/texture.frag"), TEXTURE_FRAG).unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/textures/checker.png"),
        dir.join("shader-checker.png"),
    )
    .unwrap();
    add(
        "shader-texture",
        point.to_string()
            + &plane("rotation_axis = [1.0, 0.0, 0.0]\nrotation_degrees = 60.0\n")
            + &program(
                "texture.vert",
                "texture.frag",
                &[("aPos", "position"), ("aNormal", "normal")],
                &[
                    ("uMVP", "\"model_view_projection\""),
                    ("uN", "\"world_normal_matrix\""),
                    ("uL", "[0.0, 0.6, 0.8]"),
                    (
                        "uTex",
                        "{ texture = \"shader-checker.png\", srgb = true, wrap_s = \"repeat\", wrap_t = \"mirrored_repeat\" }",
                    ),
                ],
            ),
    );
    // the same sampler fed by the mesh's own TEXCOORD_0 through a `uv0`
    // attribute, scaled past [0, 1] for the wraps
    std::fs::write(dir.join("shaders/texture-uv0.vert"), TEXTURE_UV0_VERT).unwrap();
    add(
        "shader-texture-uv0",
        point.to_string()
            + &plane("rotation_axis = [1.0, 0.0, 0.0]\nrotation_degrees = 60.0\n")
            + &program(
                "texture-uv0.vert",
                "texture.frag",
                &[("aPos", "position"), ("aNormal", "normal"), ("aUV", "uv0")],
                &[
                    ("uMVP", "\"model_view_projection\""),
                    ("uN", "\"world_normal_matrix\""),
                    ("uL", "[0.0, 0.6, 0.8]"),
                    (
                        "uTex",
                        "{ texture = \"shader-checker.png\", srgb = true, wrap_s = \"repeat\", wrap_t = \"mirrored_repeat\" }",
                    ),
                ],
            ),
    );
    out
}

const TEXTURE_UV0_VERT: &str = "attribute vec3 aPos;\nattribute vec3 aNormal;\nattribute vec2 aUV;\n\
    uniform mat4 uMVP;\nuniform mat3 uN;\nvarying vec2 vUV;\nvarying vec3 vN;\nvoid main() {\n\
    vUV = aUV * 1.8 - 0.4;\n    vN = uN * aNormal;\n    gl_Position = uMVP * vec4(aPos, 1.0);\n}\n";

const TEXTURE_VERT: &str = "attribute vec3 aPos;\nattribute vec3 aNormal;\nuniform mat4 uMVP;\n\
    uniform mat3 uN;\nvarying vec2 vUV;\nvarying vec3 vN;\nvoid main() {\n\
    vUV = aPos.xz * 0.75 + 0.5;\n    vN = uN * aNormal;\n    gl_Position = uMVP * vec4(aPos, 1.0);\n}\n";
const TEXTURE_FRAG: &str = "precision mediump float;\nuniform sampler2D uTex;\nuniform vec3 uL;\n\
    varying vec2 vUV;\nvarying vec3 vN;\nvoid main() {\n    vec3 c = texture2D(uTex, vUV).rgb;\n\
    gl_FragColor = vec4(c * (0.3 + 0.7 * max(dot(normalize(vN), uL), 0.0)), 1.0);\n}\n";

#[test]
fn scene_programs_match_opengl_running_the_same_source() {
    let py = super::python();
    let renderer = match super::probe(&py) {
        Ok(r) => r,
        Err(why) => {
            assert!(
                !super::required(),
                "GLINT_REQUIRE_GL=1 but no OpenGL oracle: {why}"
            );
            println!("gl_oracle shaders: SKIPPED: {why}");
            return;
        }
    };
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gl-oracle-shaders");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut manifest = Vec::new();
    let mut names = Vec::new();
    for (name, body) in cases(&dir) {
        let toml = dir.join(format!("{name}.toml"));
        std::fs::write(&toml, body).unwrap();
        let mut against = Vec::new();
        for backend in super::BACKENDS {
            let exr = dir.join(format!("{name}-{backend}.exr"));
            super::run_glint(&toml, backend, "phong", None, &exr);
            against.push(exr);
        }
        manifest.push(serde_json::json!({ "scene": toml, "against": against }));
        names.push(name);
    }
    let manifest_path = dir.join("manifest.json");
    std::fs::write(
        &manifest_path,
        serde_json::to_vec_pretty(&manifest).unwrap(),
    )
    .unwrap();
    let out = std::process::Command::new(&py)
        .arg(super::oracle_script())
        .args(["batch", "--tolerance", &super::TOLERANCE.to_string()])
        .args(["--max-differing", &super::MAX_DIFFERING.to_string()])
        .arg(&manifest_path)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let results: Vec<serde_json::Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(
        results.len(),
        2 * names.len(),
        "the oracle answered {} checks: {}",
        results.len(),
        String::from_utf8_lossy(&out.stderr)
    );
    println!(
        "gl_oracle shaders ({renderer}): case, backend, max interior difference, interior pixels shown"
    );
    let mut failures = Vec::new();
    for (k, r) in results.iter().enumerate() {
        let (name, backend) = (&names[k / 2], super::BACKENDS[k % 2]);
        let imax = r["interior_max"].as_f64().unwrap_or(f64::NAN);
        let shown = r["interior_shown"].as_u64().unwrap_or(0);
        println!("  {name:<26} {backend:<9} {imax:.2e} {shown}");
        if !r["pass"].as_bool().unwrap_or(false) || shown < super::MIN_INTERIOR_SHOWN {
            failures.push(format!("{name} {backend}: {r}"));
        }
    }
    assert!(
        failures.is_empty(),
        "files in {}:\n{}",
        dir.display(),
        failures.join("\n")
    );
}
