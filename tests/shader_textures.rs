//! `sampler2D` uniforms bound to texture tables (`uTex = { texture =
//! "t.png", srgb, wrap_s, wrap_t, filter }`) in both backends against
//! values computed by hand: a 2×2 image sampled over a full-screen plane
//! under an orthographic camera, each pixel's UV its centre over the film
//! (scaled and shifted past [0, 1] to reach the wraps), GL LINEAR level 0
//! and NEAREST written out below from the GL rules, sRGB decode by the
//! formula, and `texelFetch` / `textureSize`. OpenGL itself runs a
//! texture program in `tests/gl_oracle/shaders.rs`.

use std::path::{Path, PathBuf};

use glint::film::{Image, NO_TRIANGLE};
use glint::scene::load;
use glint::scene::toml::LoadOptions;
use glint::{Backend, RenderSettings, ShadingModel};
use image::{ExtendedColorType, ImageEncoder};

const BACKENDS: [Backend; 2] = [Backend::RayTrace, Backend::Raster];
const SIZE: u32 = 12;

/// The 2×2 image, row 0 on top: RGBA bytes.
const TEXELS: [[u8; 4]; 4] = [
    [0, 255, 30, 255],
    [255, 128, 30, 255],
    [51, 0, 200, 255],
    [204, 64, 200, 255],
];

const VS: &str = "#version 330\nin vec3 p;\nuniform mat4 mvp;\nuniform vec2 scale;\n\
    uniform vec2 offset;\nout vec2 uv;\nvoid main() {\n    gl_Position = mvp * vec4(p, 1.0);\n\
    uv = (vec2(p.x, p.z) * 0.5 + 0.5) * scale + offset;\n}\n";

/// A scene whose plane fills an orthographic film, the program `fs` with
/// `uTex` bound to `table` (the PNG is `t.png` beside the scene).
fn scene(name: &str, fs: &str, table: &str, scale: [f32; 2], offset: [f32; 2]) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("shader_textures")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(TEXELS.as_flattened(), 2, 2, ExtendedColorType::Rgba8)
        .unwrap();
    std::fs::write(dir.join("t.png"), png).unwrap();
    std::fs::write(dir.join("v.vert"), VS).unwrap();
    std::fs::write(dir.join("f.frag"), fs).unwrap();
    let toml = dir.join("scene.toml");
    let body = format!(
        "[camera]\nposition = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\n\
         projection = \"orthographic\"\northo_height = 2.0\n\
         [[objects]]\nprimitive = \"plane\"\nsize = 2.0\n\
         rotation_axis = [1.0, 0.0, 0.0]\nrotation_degrees = 90.0\n\
         [shader]\nvertex = \"v.vert\"\nfragment = \"f.frag\"\n\
         [shader.attributes]\np = \"position\"\n[shader.uniforms]\n\
         mvp = \"model_view_projection\"\nscale = [{}, {}]\noffset = [{}, {}]\nuTex = {table}\n",
        scale[0], scale[1], offset[0], offset[1]
    );
    std::fs::write(&toml, body).unwrap();
    toml
}

fn render(path: &Path, backend: Backend) -> Image {
    let loaded = load(path, LoadOptions::default()).unwrap();
    let s = RenderSettings {
        width: SIZE,
        height: SIZE,
        spp: 1,
        backend,
        shading: ShadingModel::Phong,
        shadows: false,
        ..RenderSettings::default()
    };
    glint::render(&loaded.scene, &s)
        .unwrap_or_else(|e| panic!("render failed: {e}"))
        .image
}

#[derive(Clone, Copy)]
enum Wrap {
    Repeat,
    Mirrored,
    Clamp,
}

/// GL's wrap of integer texel index `i` for a size of 2.
fn wrap(i: i64, w: Wrap) -> usize {
    let n = 2;
    (match w {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::Clamp => i.clamp(0, n - 1),
        Wrap::Mirrored => {
            let m = i.rem_euclid(2 * n);
            if m < n { m } else { 2 * n - 1 - m }
        }
    }) as usize
}

/// Channel `c` of texel (i, j), by byte/255 or the sRGB formula.
fn texel(i: usize, j: usize, c: usize, srgb: bool) -> f64 {
    let x = TEXELS[j * 2 + i][c] as f64 / 255.0;
    if !srgb || c == 3 {
        x
    } else if x <= 0.04045 {
        x / 12.92
    } else {
        ((x + 0.055) / 1.055).powf(2.4)
    }
}

/// GL LINEAR at level 0 (or NEAREST): texel space u·W − ½, the four
/// neighbours weighted by the fractions.
fn expected(u: f64, v: f64, ws: Wrap, wt: Wrap, srgb: bool, nearest: bool) -> [f64; 3] {
    std::array::from_fn(|c| {
        if nearest {
            let (i, j) = ((u * 2.0).floor() as i64, (v * 2.0).floor() as i64);
            return texel(wrap(i, ws), wrap(j, wt), c, srgb);
        }
        let (x, y) = (u * 2.0 - 0.5, v * 2.0 - 0.5);
        let (i0, j0) = (x.floor() as i64, y.floor() as i64);
        let (a, b) = (x - x.floor(), y - y.floor());
        let t = |di: i64, dj: i64| texel(wrap(i0 + di, ws), wrap(j0 + dj, wt), c, srgb);
        (1.0 - a) * (1.0 - b) * t(0, 0)
            + a * (1.0 - b) * t(1, 0)
            + (1.0 - a) * b * t(0, 1)
            + a * b * t(1, 1)
    })
}

fn each_pixel(img: &Image, mut check: impl FnMut(u32, u32, [f32; 3])) {
    for y in 0..img.height {
        for x in 0..img.width {
            let i = (y * img.width + x) as usize;
            assert_ne!(img.triangle[i], NO_TRIANGLE, "({x}, {y}) misses the plane");
            let c = img.rgb[i];
            check(x, y, [c.x, c.y, c.z]);
        }
    }
}

const SAMPLE_FS: &str = "#version 330\nin vec2 uv;\nuniform sampler2D uTex;\nout vec4 o;\n\
    void main() {\n    o = vec4(texture(uTex, uv).rgb, 1.0);\n}\n";

#[test]
fn texture_lookups_match_gl_linear_and_nearest_by_hand() {
    // (name, table, scale, offset, wraps, srgb, nearest)
    let cases = [
        (
            "linear-repeat",
            "{ texture = \"t.png\" }",
            [1.0, 1.0],
            [0.0, 0.0],
            (Wrap::Repeat, Wrap::Repeat),
            false,
            false,
        ),
        (
            "srgb-mirror-clamp",
            "{ texture = \"t.png\", srgb = true, wrap_s = \"mirrored_repeat\", wrap_t = \"clamp_to_edge\" }",
            [3.0, 2.5],
            [-1.0, -0.75],
            (Wrap::Mirrored, Wrap::Clamp),
            true,
            false,
        ),
        (
            "nearest-repeat",
            "{ texture = \"t.png\", filter = \"nearest\", wrap_t = \"repeat\" }",
            [2.0, 1.5],
            [-0.5, 0.25],
            (Wrap::Repeat, Wrap::Repeat),
            false,
            true,
        ),
    ];
    for (name, table, scale, offset, (ws, wt), srgb, nearest) in cases {
        let path = scene(name, SAMPLE_FS, table, scale, offset);
        for backend in BACKENDS {
            let img = render(&path, backend);
            let mut differing = 0;
            each_pixel(&img, |x, y, c| {
                // uv at the pixel centre, row 0 on top (v grows downward)
                let u = (x as f64 + 0.5) / SIZE as f64 * scale[0] as f64 + offset[0] as f64;
                let v = (y as f64 + 0.5) / SIZE as f64 * scale[1] as f64 + offset[1] as f64;
                let want = expected(u, v, ws, wt, srgb, nearest);
                for k in 0..3 {
                    if (c[k] as f64 - want[k]).abs() > 1e-5 {
                        differing += 1;
                        eprintln!(
                            "{name} {backend:?} ({x}, {y}) uv ({u}, {v}): {c:?} against {want:?}"
                        );
                    }
                }
            });
            assert_eq!(differing, 0, "{name} {backend:?}");
        }
    }
}

#[test]
fn texel_fetch_and_texture_size_read_level_zero() {
    // texel (floor(2u), floor(2v)) by texelFetch, outside the image 0, and
    // the size in blue (2·2 / 8 = 0.5)
    let fs = "#version 330\nin vec2 uv;\nuniform sampler2D uTex;\nout vec4 o;\n\
        void main() {\n    ivec2 s = textureSize(uTex, 0);\n\
        vec4 t = texelFetch(uTex, ivec2(floor(uv * vec2(s))), 0);\n\
        o = vec4(t.r, t.g, float(s.x * s.y) / 8.0, 1.0);\n}\n";
    let path = scene(
        "fetch",
        fs,
        "{ texture = \"t.png\" }",
        [1.5, 1.0],
        [0.0, 0.0],
    );
    for backend in BACKENDS {
        let img = render(&path, backend);
        each_pixel(&img, |x, y, c| {
            let u = (x as f64 + 0.5) / SIZE as f64 * 1.5;
            let v = (y as f64 + 0.5) / SIZE as f64;
            let (i, j) = ((u * 2.0).floor() as usize, (v * 2.0).floor() as usize);
            let want = if i < 2 {
                [texel(i, j, 0, false), texel(i, j, 1, false), 0.5]
            } else {
                [0.0, 0.0, 0.5]
            };
            for k in 0..3 {
                assert!(
                    (c[k] as f64 - want[k]).abs() < 1e-6,
                    "{backend:?} ({x}, {y}): {c:?} against {want:?}"
                );
            }
        });
    }
}
