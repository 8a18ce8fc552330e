//! The shader backend (a scene's own GLSL program, `[shader]`) against
//! independent answers: the built-in shading models for the lecture's own
//! programs (copied verbatim into `scenes/shaders/`), hand-computed values
//! for `gl_FragCoord`, `noperspective`, `flat` and `gl_FrontFacing`, the
//! other backend for `discard`, and the errors a bad program or binding
//! must give. OpenGL itself runs the same programs in `tests/gl_oracle.rs`.

mod common;

use std::path::{Path, PathBuf};

use common::{Agreement, assert_images_close};
use glint::film::{Image, NO_TRIANGLE};
use glint::scene::toml::LoadOptions;
use glint::scene::{Loaded, load};
use glint::{Backend, RenderSettings, ShadingModel};

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/shaders")
}

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("shader_backend")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn settings(backend: Backend, w: u32, h: u32, spp: u32) -> RenderSettings {
    RenderSettings {
        width: w,
        height: h,
        spp,
        backend,
        shading: ShadingModel::Phong,
        shadows: false,
        ..RenderSettings::default()
    }
}

fn render(loaded: &Loaded, s: &RenderSettings) -> Image {
    glint::render(&loaded.scene, s)
        .unwrap_or_else(|e| panic!("render failed: {e}"))
        .image
}

const BACKENDS: [Backend; 2] = [Backend::RayTrace, Backend::Raster];

#[test]
fn the_lectures_programs_equal_the_built_in_models() {
    // Gouraud: a directional light, Ks = 0. Phong: the point light at the
    // eye, so N·L > 0 wherever the camera sees the sphere and the
    // lecture's missing [N·L > 0] factor does not matter.
    for (file, model) in [
        ("lecture-gouraud.toml", ShadingModel::Gouraud),
        ("lecture-phong.toml", ShadingModel::Phong),
    ] {
        let loaded = load(&scenes().join(file), LoadOptions::default()).unwrap();
        assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
        let mut builtin = loaded.scene.clone();
        builtin.program = None;
        for backend in BACKENDS {
            for spp in [1, 4] {
                if backend == Backend::Raster && spp > 1 {
                    continue;
                }
                let s = settings(backend, 160, 160, spp);
                let user = render(&loaded, &s);
                let want = glint::render(
                    &builtin,
                    &RenderSettings {
                        shading: model,
                        ..s
                    },
                )
                .unwrap()
                .image;
                let c = assert_images_close(
                    &format!("shader_backend/{file}-{backend:?}-{spp}"),
                    &user,
                    &want,
                    Agreement::Interior {
                        tolerance: 1e-5,
                        max_share: 0.002,
                    },
                );
                println!("{file} {backend:?} spp {spp}: max {:.2e}", c.max_abs);
                let shown = user.triangle.iter().filter(|&&t| t != NO_TRIANGLE).count();
                assert!(shown > 5000, "{file}: only {shown} pixels on the sphere");
            }
        }
    }
}

#[test]
fn phong_plus_one_line_gets_ray_traced_shadows() {
    let path = scenes().join("phong-shadows.toml");
    let loaded = load(&path, LoadOptions::default()).unwrap();
    let s = settings(Backend::RayTrace, 160, 120, 1);
    let user = render(&loaded, &s);
    let mut builtin = loaded.scene.clone();
    builtin.program = None;
    let want = glint::render(
        &builtin,
        &RenderSettings {
            shadows: true,
            ..s.clone()
        },
    )
    .unwrap()
    .image;
    // Points facing away from the light are in their own shadow in both,
    // so the missing [N·L > 0] factor matters only at the terminator and
    // at the shadow's edge, where the two shadow rays start from points
    // 1e-7 apart.
    let mut off = 0;
    let mut shadowed = 0;
    for (i, (a, b)) in user.rgb.iter().zip(&want.rgb).enumerate() {
        if (*a - *b).abs().max_element() > 1e-5 {
            off += 1;
        }
        // the floor under the ball: in shadow, ambient only (0.6 · 0.2)
        if user.triangle[i] != NO_TRIANGLE && (a.x - 0.12).abs() < 1e-6 {
            shadowed += 1;
        }
    }
    assert!(off * 200 < user.rgb.len(), "{off} pixels differ");
    assert!(shadowed > 100, "only {shadowed} pixels in shadow");
    // The rasterizer refuses the built-in, naming it and the backend to use.
    let e = glint::render(&loaded.scene, &settings(Backend::Raster, 16, 16, 1)).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("glint_visibility") && msg.contains("raytrace"),
        "{msg}"
    );
}

/// Writes `shaders` (name, text) and a scene whose body is `body` (a
/// `[shader]` table and whatever else) with a camera, into a fresh folder.
fn scene_with(name: &str, shaders: &[(&str, &str)], body: &str) -> PathBuf {
    let dir = tmp(name);
    for (n, text) in shaders {
        std::fs::write(dir.join(n), text).unwrap();
    }
    let toml = dir.join("scene.toml");
    let head = "[camera]\nposition = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 40.0\n\
                [[lights]]\ntype = \"point\"\nposition = [0.0, 2.0, 4.0]\ndiffuse = [0.5, 0.5, 0.5]\n";
    std::fs::write(&toml, format!("{head}{body}")).unwrap();
    toml
}

const PASS_VS: &str = "#version 330\nin vec3 p;\nuniform mat4 mvp;\nnoperspective out float ndc_x;\n\
    out float smooth_x;\nflat out vec3 last;\nvoid main() {\n    gl_Position = mvp * vec4(p, 1.0);\n\
    ndc_x = gl_Position.x / gl_Position.w;\n    smooth_x = gl_Position.x / gl_Position.w;\n\
    last = p;\n}\n";

#[test]
fn frag_coord_noperspective_flat_and_front_facing_by_hand() {
    // A plane tilted away (so perspective matters), seen by both backends.
    let fs = "#version 330\nnoperspective in float ndc_x;\nin float smooth_x;\nflat in vec3 last;\n\
        uniform vec2 size;\nuniform int what;\nout vec4 o;\nvoid main() {\n\
        if (what == 0) o = vec4(gl_FragCoord.xy / size, gl_FragCoord.z, 1.0);\n\
        else if (what == 1) o = vec4(ndc_x, smooth_x, gl_FrontFacing ? 1.0 : 0.0, 1.0);\n\
        else o = vec4(last, 1.0);\n}\n";
    for what in 0..3 {
        let body = format!(
            "[[objects]]\nprimitive = \"plane\"\nsize = 2.0\nsubdivisions = 2\n\
             rotation_axis = [1.0, 0.0, 0.0]\nrotation_degrees = 60.0\n\
             [shader]\nvertex = \"v.vert\"\nfragment = \"f.frag\"\n[shader.attributes]\np = \"position\"\n\
             [shader.uniforms]\nmvp = \"model_view_projection\"\nsize = \"viewport_size\"\nwhat = {what}\n"
        );
        let path = scene_with("by-hand", &[("v.vert", PASS_VS), ("f.frag", fs)], &body);
        let loaded = load(&path, LoadOptions::default()).unwrap();
        let scene = &loaded.scene;
        let (w, h) = (64u32, 48u32);
        for backend in BACKENDS {
            let img = render(&loaded, &settings(backend, w, h, 1));
            let mut seen = 0;
            let mut curved = 0.0f32;
            for y in 0..h {
                for x in 0..w {
                    let i = (y * w + x) as usize;
                    let t = img.triangle[i];
                    if t == NO_TRIANGLE {
                        continue;
                    }
                    seen += 1;
                    let c = img.rgb[i];
                    let (sx, sy) = (x as f32 + 0.5, y as f32 + 0.5);
                    match what {
                        0 => {
                            assert_eq!(c.x, sx / w as f32, "{backend:?} ({x}, {y})");
                            assert_eq!(c.y, (h as f32 - sy) / h as f32, "{backend:?}");
                            assert!(c.z > 0.0 && c.z < 1.0);
                        }
                        1 => {
                            let ndc = 2.0 * sx / w as f32 - 1.0;
                            assert!((c.x - ndc).abs() < 2e-5, "{backend:?} ({x}, {y}): {}", c.x);
                            curved = curved.max((c.y - ndc).abs());
                            // the plane's +y side (its normal) faces the camera
                            assert_eq!(c.z, 1.0, "{backend:?} front facing");
                        }
                        _ => {
                            let mesh = &scene.meshes[0].data;
                            let last = mesh.positions[mesh.triangles[t as usize][2] as usize];
                            assert_eq!(c, last, "{backend:?} flat = the provoking (last) vertex");
                        }
                    }
                }
            }
            assert!(seen > 500, "{seen}");
            if what == 1 {
                // smooth is perspective-correct: not linear in screen space
                assert!(curved > 1e-3, "{backend:?}: smooth looks linear ({curved})");
            }
        }
    }
}

#[test]
fn discard_lets_the_sample_see_behind_in_both_backends() {
    let vs = "attribute vec3 aPos;\nuniform mat4 uMVP;\nvarying vec2 vXZ;\nvoid main() {\n\
        vXZ = aPos.xz;\n    gl_Position = uMVP * vec4(aPos, 1.0);\n}\n";
    let fs = std::fs::read_to_string(scenes().join("discard.frag")).unwrap();
    // A plane facing the camera with round holes, a big sphere behind it.
    let body = "[[objects]]\nprimitive = \"plane\"\nsize = 3.0\nsubdivisions = 6\n\
        rotation_axis = [1.0, 0.0, 0.0]\nrotation_degrees = 90.0\n\
        [[objects]]\nprimitive = \"icosphere\"\nradius = 1.0\nsubdivisions = 3\ntranslation = [0.0, 0.0, -2.0]\n\
        [shader]\nvertex = \"v.vert\"\nfragment = \"f.frag\"\n[shader.attributes]\naPos = \"position\"\n\
        [shader.uniforms]\nuMVP = \"model_view_projection\"\nuInvert = false\n";
    let path = scene_with("discard", &[("v.vert", vs), ("f.frag", &fs)], body);
    let loaded = load(&path, LoadOptions::default()).unwrap();
    let plane_tris = loaded.scene.meshes[0].data.triangles.len() as u32;
    let s = |b| settings(b, 120, 120, 1);
    let rt = render(&loaded, &s(Backend::RayTrace));
    let ra = render(&loaded, &s(Backend::Raster));
    let behind = rt
        .triangle
        .iter()
        .filter(|&&t| t != NO_TRIANGLE && t >= plane_tris)
        .count();
    let front = rt.triangle.iter().filter(|&&t| t < plane_tris).count();
    assert!(
        behind > 300 && front > 3000,
        "behind {behind}, front {front}"
    );
    assert_images_close(
        "shader_backend/discard",
        &rt,
        &ra,
        Agreement::Interior {
            tolerance: 1e-5,
            max_share: 0.01,
        },
    );
}

fn load_err(name: &str, shaders: &[(&str, &str)], body: &str) -> String {
    let path = scene_with(name, shaders, body);
    match load(&path, LoadOptions::default()) {
        Ok(_) => panic!("{name}: loaded"),
        Err(e) => e.to_string(),
    }
}

const LECTURE_BINDINGS: &str = "[[objects]]\nprimitive = \"sphere\"\n[shader]\nvertex = \"gouraud.vert\"\n\
    fragment = \"gouraud.frag\"\n[shader.attributes]\naVertexPosition = \"position\"\naVertexNormal = \"normal\"\n\
    [shader.uniforms]\nuMVMatrix = \"model_view\"\nuPMatrix = \"projection\"\nuNMatrix = \"normal_matrix\"\n\
    L = \"light0_direction_eye\"\nIa = \"ambient\"\nIp = \"light0_diffuse\"\nKa = \"material_ka\"\n";

#[test]
fn bad_bindings_and_programs_are_named() {
    let vs = std::fs::read_to_string(scenes().join("gouraud.vert")).unwrap();
    let fs = std::fs::read_to_string(scenes().join("gouraud.frag")).unwrap();
    let files = [("gouraud.vert", &vs[..]), ("gouraud.frag", &fs[..])];
    // Kd is not bound
    let e = load_err("missing", &files, LECTURE_BINDINGS);
    assert!(e.contains("Kd") && e.contains("not bound"), "{e}");
    // a quantity of the wrong type, naming file, line and key
    let body = format!("{LECTURE_BINDINGS}Kd = \"model\"\n");
    let e = load_err("wrong-type", &files, &body);
    assert!(
        e.contains("scene.toml:") && e.contains("uniforms.Kd") && e.contains("mat4"),
        "{e}"
    );
    // an unknown quantity, a light that does not exist, a literal that does not fit
    for (extra, want) in [
        ("Kd = \"material_colour\"", "unknown quantity"),
        ("Kd = \"light3_diffuse\"", "light 3 does not exist"),
        ("Kd = [1.0, 2.0]", "expected vec3"),
    ] {
        let e = load_err("bad", &files, &format!("{LECTURE_BINDINGS}{extra}\n"));
        assert!(
            e.contains(want) && e.contains("uniforms.Kd"),
            "{extra}: {e}"
        );
    }
    // unused bindings are warnings
    let path = scene_with(
        "unused",
        &files,
        &format!(
            "{LECTURE_BINDINGS}Kd = \"material_kd\"\nuExtra = 1.0\n[shader.attributes.more]\n"
        ),
    );
    let e = load(&path, LoadOptions::default());
    assert!(e.is_err(), "a table where a source name belongs is refused");
    let path = scene_with(
        "unused",
        &files,
        &format!("{LECTURE_BINDINGS}Kd = \"material_kd\"\nuExtra = 1.0\n"),
    );
    let loaded = load(&path, LoadOptions::default()).unwrap();
    assert!(
        loaded.warnings.iter().any(|w| w.contains("uExtra")),
        "{:?}",
        loaded.warnings
    );
    // an attribute bound to a set the mesh does not carry (the built-in
    // sphere has one TEXCOORD set): refused at load, naming binding and mesh
    let body = LECTURE_BINDINGS.replace("aVertexNormal = \"normal\"", "aVertexNormal = \"uv1\"");
    let e = load_err("uv1", &files, &format!("{body}Kd = \"material_kd\"\n"));
    assert!(
        e.contains("attributes.aVertexNormal") && e.contains("uv1") && e.contains("TEXCOORD_1"),
        "{e}"
    );
    // a set it does carry (TEXCOORD_0, tangents from MikkTSpace) loads
    for src in ["uv0", "tangent", "color"] {
        let body = LECTURE_BINDINGS.replace(
            "aVertexNormal = \"normal\"",
            &format!("aVertexNormal = \"{src}\""),
        );
        let path = scene_with(src, &files, &format!("{body}Kd = \"material_kd\"\n"));
        let loaded = load(&path, LoadOptions::default());
        assert!(loaded.is_ok(), "{src}: {:?}", loaded.err());
    }
    // a syntax error is the shader's own file:line:col
    let broken = fs.replace(
        "gl_FragColor = vec4(shadedColor, 1.0);",
        "gl_FragColor = vec4(shadedColor 1.0);",
    );
    let e = load_err(
        "syntax",
        &[("gouraud.vert", &vs), ("gouraud.frag", &broken)],
        &format!("{LECTURE_BINDINGS}Kd = \"material_kd\"\n"),
    );
    assert!(e.contains("gouraud.frag:6:"), "{e}");
}

#[test]
fn a_loop_that_does_not_end_stops_the_render_and_writes_nothing() {
    let vs = "#version 330\nin vec3 p;\nuniform mat4 mvp;\nvoid main() { gl_Position = mvp * vec4(p, 1.0); }\n";
    let fs = "#version 330\nuniform float k;\nout vec4 o;\nvoid main() {\n    float x = 0.0;\n\
        while (x >= 0.0) { x += k; }\n    o = vec4(x);\n}\n";
    let body = "[[objects]]\nprimitive = \"sphere\"\n[shader]\nvertex = \"v.vert\"\nfragment = \"f.frag\"\n\
        [shader.attributes]\np = \"position\"\n[shader.uniforms]\nmvp = \"model_view_projection\"\nk = 1.0\n";
    let path = scene_with("budget", &[("v.vert", vs), ("f.frag", fs)], body);
    let out = path.with_file_name("out.png");
    for backend in ["raytrace", "raster"] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_glint"))
            .arg("render")
            .arg(&path)
            .args([
                "--backend",
                backend,
                "--width",
                "32",
                "--height",
                "32",
                "-o",
            ])
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{backend}: {err}");
        assert!(
            err.contains("f.frag:6:") && err.contains("did not finish"),
            "{err}"
        );
        assert!(!out.exists(), "{backend}: an image was written");
    }
}
