//! GLSL derivatives (`dFdx`, `dFdy`, `fwidth`, `Fine`/`Coarse`) in both
//! backends against values computed by hand: quantities whose window-space
//! derivatives are known exactly (`gl_FragCoord`, a product of its x and
//! y, a `noperspective` NDC x, world x and y under an orthographic camera),
//! at 1 and 4 samples per pixel. OpenGL itself runs derivative programs on
//! perspective varyings in `tests/gl_oracle.rs` (`shaders.rs`).

use std::path::{Path, PathBuf};

use glint::film::{Image, NO_TRIANGLE};
use glint::scene::load;
use glint::scene::toml::LoadOptions;
use glint::{Backend, RenderSettings, ShadingModel};

const BACKENDS: [Backend; 2] = [Backend::RayTrace, Backend::Raster];

fn scene_with(name: &str, camera: &str, vs: &str, fs: &str, body: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("shader_derivatives")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("v.vert"), vs).unwrap();
    std::fs::write(dir.join("f.frag"), fs).unwrap();
    let toml = dir.join("scene.toml");
    let shader = "[shader]\nvertex = \"v.vert\"\nfragment = \"f.frag\"\n\
        [shader.attributes]\np = \"position\"\n[shader.uniforms]\nmvp = \"model_view_projection\"\n";
    std::fs::write(&toml, format!("{camera}{body}{shader}")).unwrap();
    toml
}

fn render(path: &Path, backend: Backend, w: u32, h: u32, spp: u32) -> Image {
    let loaded = load(path, LoadOptions::default()).unwrap();
    let s = RenderSettings {
        width: w,
        height: h,
        spp,
        backend,
        shading: ShadingModel::Phong,
        shadows: false,
        ..RenderSettings::default()
    };
    glint::render(&loaded.scene, &s)
        .unwrap_or_else(|e| panic!("render failed: {e}"))
        .image
}

/// Calls `check(x, y, rgb)` on every pixel that sees the object (and,
/// above 1 spp, whose neighbours all do: its samples all see it); at least
/// `min` of them.
fn each_hit(img: &Image, spp: u32, min: usize, mut check: impl FnMut(u32, u32, [f32; 3])) {
    let (w, h) = (img.width, img.height);
    let sees = |x: i64, y: i64| {
        (0..w as i64).contains(&x)
            && (0..h as i64).contains(&y)
            && img.triangle[(y * w as i64 + x) as usize] != NO_TRIANGLE
    };
    let mut seen = 0;
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let (xi, yi) = (x as i64, y as i64);
            let inside = spp == 1 || (-1..=1).all(|dy| (-1..=1).all(|dx| sees(xi + dx, yi + dy)));
            if img.triangle[i] != NO_TRIANGLE && inside {
                seen += 1;
                let c = img.rgb[i];
                check(x, y, [c.x, c.y, c.z]);
            }
        }
    }
    assert!(seen >= min, "{seen} pixels see the object");
}

const PERSPECTIVE: &str =
    "[camera]\nposition = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 40.0\n";
const TILTED_PLANE: &str = "[[objects]]\nprimitive = \"plane\"\nsize = 2.0\nsubdivisions = 2\n\
    rotation_axis = [1.0, 0.0, 0.0]\nrotation_degrees = 60.0\n";
const VS: &str = "#version 330\nin vec3 p;\nuniform mat4 mvp;\nnoperspective out float ndc_x;\n\
    out vec3 world;\nvoid main() {\n    gl_Position = mvp * vec4(p, 1.0);\n\
    ndc_x = gl_Position.x / gl_Position.w;\n    world = p;\n}\n";

fn frag(body: &str) -> String {
    format!(
        "#version 450\nnoperspective in float ndc_x;\nin vec3 world;\nout vec4 o;\n\
         void main() {{\n    vec4 fc = gl_FragCoord;\n{body}\n}}\n"
    )
}

#[test]
fn frag_coord_has_unit_derivatives_at_any_spp() {
    let fs = frag(
        "    o = vec4(dFdx(fc.x), dFdy(fc.y), fwidth(fc.x) + fwidth(fc.y), 1.0) * 0.25\n\
         + vec4(abs(dFdx(fc.y)) + abs(dFdy(fc.x)), 0.0, 0.0, 0.0);",
    );
    let path = scene_with("frag-coord", PERSPECTIVE, VS, &fs, TILTED_PLANE);
    for spp in [1, 4] {
        for backend in BACKENDS {
            let img = render(&path, backend, 64, 48, spp);
            each_hit(&img, spp, 500, |x, y, c| {
                let want = [0.25, 0.25, 0.5];
                if spp == 1 {
                    assert_eq!(c, want, "{backend:?} ({x}, {y})");
                }
                // a jittered sample's neighbour sx + 1 may round in f32
                for k in 0..3 {
                    assert!(
                        (c[k] - want[k]).abs() < 1e-5,
                        "{backend:?} spp {spp} ({x}, {y}): {c:?}"
                    );
                }
            });
        }
    }
}

#[test]
fn fine_and_coarse_differences_of_a_product_by_hand() {
    // p = x·y in window coordinates: dFdx p = (x + 1)·y − x·y = y of the
    // lane's own quad row (fine) or of the quad's bottom row (coarse);
    // dFdy p likewise the column's x. Quarter-integers: exact in f32.
    let fs = frag(
        "    float p = fc.x * fc.y;\n\
         o = vec4(dFdx(p) + 1000.0 * dFdxCoarse(p), dFdy(p) + 1000.0 * dFdyCoarse(p),\n\
         fwidthFine(p) - fwidth(p) + 1000.0 * fwidthCoarse(p), 1.0);",
    );
    let path = scene_with("product", PERSPECTIVE, VS, &fs, TILTED_PLANE);
    // an odd height: window rows pair as (0, 1), (2, 3), …, film row 0 is
    // window row h − 1 = 46, the bottom of its quad (46, 47)
    let (w, h) = (64u32, 47u32);
    for backend in BACKENDS {
        let img = render(&path, backend, w, h, 1);
        each_hit(&img, 1, 500, |x, y, c| {
            let (xw, yw) = (x, h - 1 - y);
            let (fx, fy) = (xw as f32 + 0.5, yw as f32 + 0.5);
            let (cx, cy) = ((xw & !1) as f32 + 0.5, (yw & !1) as f32 + 0.5);
            let want = [fy + 1000.0 * cy, fx + 1000.0 * cx, 1000.0 * (cx + cy)];
            assert_eq!(c, want, "{backend:?} ({x}, {y})");
        });
    }
}

#[test]
fn noperspective_ndc_changes_by_two_over_the_width_per_pixel() {
    let fs =
        frag("    o = vec4(dFdx(ndc_x) * 32.0, dFdy(ndc_x) + 0.5, fwidthFine(ndc_x) * 16.0, 1.0);");
    let path = scene_with("noperspective", PERSPECTIVE, VS, &fs, TILTED_PLANE);
    for spp in [1, 4] {
        for backend in BACKENDS {
            let img = render(&path, backend, 64, 48, spp);
            each_hit(&img, spp, 500, |x, y, c| {
                let want = [1.0, 0.5, 0.5];
                for k in 0..3 {
                    assert!(
                        (c[k] - want[k]).abs() < 2e-4,
                        "{backend:?} spp {spp} ({x}, {y}): {c:?}"
                    );
                }
            });
        }
    }
}

#[test]
fn orthographic_world_position_has_constant_derivatives() {
    // ortho_height 4.8 over 48 rows, 6.4 over 64 columns: 0.1 world units
    // per pixel along x and along y (up the window); the plane (model
    // x, z) turned 90° about x has model z = −(world y) and model y = 0
    let ortho = "[camera]\nprojection = \"orthographic\"\northo_height = 4.8\n\
        position = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\n";
    let plane = "[[objects]]\nprimitive = \"plane\"\nsize = 4.0\nsubdivisions = 3\n\
        rotation_axis = [1.0, 0.0, 0.0]\nrotation_degrees = 90.0\n";
    let fs = frag(
        "    o = vec4(dFdx(world.x) * 5.0, -dFdy(world.z) * 5.0 + dFdx(world.z),\n\
         fwidth(world.x + world.z) * 2.5 + fwidth(world.y), 1.0);",
    );
    let path = scene_with("ortho", ortho, VS, &fs, plane);
    for backend in BACKENDS {
        let img = render(&path, backend, 64, 48, 1);
        each_hit(&img, 1, 1500, |x, y, c| {
            for k in 0..3 {
                assert!((c[k] - 0.5).abs() < 1e-4, "{backend:?} ({x}, {y}): {c:?}");
            }
        });
    }
}
