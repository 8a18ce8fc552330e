//! Each backend's mipmapped level of detail (textures.md, "mipmapped";
//! docs/conventions.md, "Texture rules"), rendered, against the rule
//! worked out here in f64 from first principles:
//! - the rasterizer: GL's coarse 2×2 quad (llvmpipe's rule for an
//!   implicit-LOD lookup, `tools/gl-oracle/lod_probe.py`): window quads
//!   aligned on even columns and on even rows counted up from the bottom
//!   edge; ∂uv/∂x from the quad's bottom-left pixel centre to its right
//!   neighbour, ∂uv/∂y to the pixel above it, the same for all four pixels
//!   and all samples of a pixel;
//! - the ray tracer: forward differences at the sample's own position.
//!
//! λ = log2(max(|∂uv/∂x|, |∂uv/∂y|)·size) (GL's ρ, exact log2). The scene
//! is a floor seen in perspective whose UV is affine in world x and z, so
//! the UV at any film position is the camera ray's crossing of the floor
//! (computed here from `common::ref_ray`); each pixel is the texel
//! `Texture::sample_lod(uv, λ)` (ambient 1, Ka = 1, no lights: the texture
//! lookup itself is checked by tests/texture_mips.rs). The test also
//! checks that the two rules differ on this scene, so it tells them apart.

mod common;

use std::sync::Arc;

use glam::{DVec2, DVec3, Vec2, Vec3};
use glint::camera::SamplePattern;
use glint::film::NO_TRIANGLE;
use glint::prelude::*;
use glint::scene::{MaterialInputs, SceneTexture, TextureRef, TomlInputs};
use glint::settings::{PixelSamples, TextureFilter};
use glint::texture::{ColorSpace, ImageKind, Sampler, Texture};

use common::ref_ray;

/// Texels per side of the (square) texture.
const SIZE: u32 = 64;
/// UV per world unit on the floor.
const UV_PER_UNIT: f64 = 0.25;
/// Agreement of a rendered pixel with the reference (f32 vs f64 UVs).
const TOL: f32 = 2e-4;

fn scene() -> Scene {
    let mut scene = Scene::default();
    scene.camera.position = Vec3::new(0.0, 1.0, 3.0);
    scene.camera.target = Vec3::new(0.0, 0.0, -2.0);
    scene.camera.up = Vec3::Y;
    scene.camera.fov_y = 50.0;
    scene.ambient = Vec3::ONE;
    scene.lights.clear();
    // texels from a 64-bit LCG (Knuth's MMIX constants), top byte
    let mut state: u64 = 0x5eed_1234;
    let rgba = (0..SIZE * SIZE)
        .flat_map(|_| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let v = (state >> 56) as u8;
            [v, v.wrapping_mul(3), 255 - v, 255]
        })
        .collect();
    let texture = Texture::from_rgba8("noise", SIZE, SIZE, rgba).unwrap();
    scene.textures.push(SceneTexture {
        texture: Arc::new(texture),
        srgb: true,
        linear: false,
        format: ImageKind::Png,
    });
    let material = Material {
        name: "floor".into(),
        ka: Vec3::ONE,
        kd: Vec3::ZERO,
        ks: Vec3::ZERO,
        shininess: 1.0,
    };
    let inputs = MaterialInputs::Toml(Box::new(TomlInputs {
        kd_texture: Some(TextureRef::plain(0)),
        ..TomlInputs::default()
    }));
    let m = scene.add_material_with(material, inputs);
    let corners = [(-20.0, -40.0), (-20.0, 2.0), (20.0, 2.0), (20.0, -40.0)];
    let floor = MeshData {
        positions: corners.map(|(x, z)| Vec3::new(x, 0.0, z)).to_vec(),
        normals: Some(vec![Vec3::Y; 4]),
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        uvs: vec![
            corners
                .map(|(x, z)| uv_of_point(x as f64, z as f64))
                .to_vec(),
        ],
        ..MeshData::default()
    };
    scene.meshes.push(Mesh::new("floor", floor, m));
    scene
}

fn uv_of_point(x: f64, z: f64) -> Vec2 {
    Vec2::new((x * UV_PER_UNIT) as f32, (z * UV_PER_UNIT) as f32)
}

/// The floor's UV where the camera ray through film position (sx, sy)
/// crosses the plane y = 0.
fn uv_at(scene: &Scene, w: u32, h: u32, sx: f64, sy: f64) -> DVec2 {
    let (o, dir): (DVec3, DVec3) = ref_ray(&scene.camera, w, h, sx, sy);
    let t = -o.y / dir.y;
    let p = o + dir * t;
    DVec2::new(p.x, p.z) * UV_PER_UNIT
}

fn lambda(dx: DVec2, dy: DVec2) -> f32 {
    let s = SIZE as f64;
    ((dx * s).length().max((dy * s).length())).log2() as f32
}

/// λ of GL's coarse quad for pixel (x, y) of a `w`×`h` film.
fn quad_lambda(scene: &Scene, w: u32, h: u32, x: u32, y: u32) -> f32 {
    let yw = h - 1 - y;
    let (bx, by) = ((x & !1) as f64 + 0.5, (h - 1 - (yw & !1)) as f64 + 0.5);
    let base = uv_at(scene, w, h, bx, by);
    let right = uv_at(scene, w, h, bx + 1.0, by);
    let up = uv_at(scene, w, h, bx, by - 1.0);
    lambda(right - base, base - up)
}

/// λ of forward differences at film position (sx, sy).
fn forward_lambda(scene: &Scene, w: u32, h: u32, sx: f64, sy: f64) -> f32 {
    let here = uv_at(scene, w, h, sx, sy);
    let right = uv_at(scene, w, h, sx + 1.0, sy);
    let down = uv_at(scene, w, h, sx, sy + 1.0);
    lambda(right - here, down - here)
}

fn texel(scene: &Scene, uv: DVec2, lambda: f32) -> Vec3 {
    let t = &scene.textures[0].texture;
    t.sample_lod(uv.as_vec2(), lambda, ColorSpace::Srgb, Sampler::default())
        .truncate()
}

fn settings(backend: Backend, w: u32, h: u32, spp: u32) -> RenderSettings {
    RenderSettings {
        width: w,
        height: h,
        spp,
        backend,
        shading: ShadingModel::Phong,
        texture_filter: TextureFilter::Mipmapped,
        raster_samples: PixelSamples::RayTracer,
        ..RenderSettings::default()
    }
}

/// Renders with `s` and checks every floor pixel against `want` (`None`:
/// not checked); returns how many floor pixels there were.
fn check(
    name: &str,
    scene: &Scene,
    s: &RenderSettings,
    want: impl Fn(u32, u32) -> Option<Vec3>,
) -> usize {
    let image = glint::render(scene, s).unwrap().image;
    let mut floor = 0;
    for y in 0..s.height {
        for x in 0..s.width {
            if image.triangle[(y * s.width + x) as usize] == NO_TRIANGLE {
                continue;
            }
            floor += 1;
            let Some(w) = want(x, y) else { continue };
            let got = image.pixel(x, y);
            assert!(
                (got - w).abs().max_element() <= TOL,
                "{name}: pixel ({x}, {y}) is {got}, want {w}"
            );
        }
    }
    floor
}

#[test]
fn raster_takes_gl_quads_and_the_ray_tracer_its_own_footprint() {
    let scene = scene();
    scene.build_mips(TextureFilter::Mipmapped);
    // an even and an odd height (the odd one's top quads reach above it)
    for (w, h) in [(64, 48), (63, 47)] {
        let centre = |x: u32, y: u32| (x as f64 + 0.5, y as f64 + 0.5);
        let quad = |x: u32, y: u32| {
            let (sx, sy) = centre(x, y);
            texel(
                &scene,
                uv_at(&scene, w, h, sx, sy),
                quad_lambda(&scene, w, h, x, y),
            )
        };
        let forward = |x: u32, y: u32| {
            let (sx, sy) = centre(x, y);
            let l = forward_lambda(&scene, w, h, sx, sy);
            texel(&scene, uv_at(&scene, w, h, sx, sy), l)
        };
        let floor = check(
            "raster",
            &scene,
            &settings(Backend::Raster, w, h, 1),
            |x, y| Some(quad(x, y)),
        );
        check(
            "ray tracer",
            &scene,
            &settings(Backend::RayTrace, w, h, 1),
            |x, y| Some(forward(x, y)),
        );
        // the rules differ: at many floor pixels by far more than TOL
        let differ = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| (quad(x, y) - forward(x, y)).abs().max_element() > 20.0 * TOL)
            .count();
        println!(
            "{w}×{h}: {floor} floor pixels, the rules differ by > {} at {differ}",
            20.0 * TOL
        );
        assert!(floor > (w * h / 3) as usize, "{floor}");
        assert!(
            differ > floor / 4,
            "the two rules differ at only {differ} of {floor} pixels"
        );
    }
}

#[test]
fn raster_samples_share_their_pixels_quad_lod() {
    // With spp > 1 each sample reads the texture at its own position, the
    // level of detail that of the pixel's quad at the pixel centres (GL:
    // derivatives at the centres, whatever the MSAA sample positions).
    let scene = scene();
    scene.build_mips(TextureFilter::Mipmapped);
    let (w, h, spp) = (32, 24, 4);
    let s = settings(Backend::Raster, w, h, spp);
    let film = scene.camera.film(w, h);
    let pattern = SamplePattern::new(spp, s.seed);
    // the rule at each sample's own position instead differs at `moved`
    let moved = std::cell::Cell::new(0);
    let checked = check("raster 4 spp", &scene, &s, |x, y| {
        let l = quad_lambda(&scene, w, h, x, y);
        let (mut sum, mut own) = (Vec3::ZERO, Vec3::ZERO);
        for i in 0..spp {
            let at = film.sample(x, y, i, pattern);
            let (sx, sy) = (at.sx as f64, at.sy as f64);
            let uv = uv_at(&scene, w, h, sx, sy);
            // a pixel some of whose samples see past the floor's far edge
            // is not checked
            if uv.y < -40.0 * UV_PER_UNIT {
                return None;
            }
            sum += texel(&scene, uv, l);
            own += texel(&scene, uv, forward_lambda(&scene, w, h, sx, sy));
        }
        if (sum - own).abs().max_element() / spp as f32 > 20.0 * TOL {
            moved.set(moved.get() + 1);
        }
        Some(sum / spp as f32)
    });
    println!(
        "4 spp: {checked} floor pixels, per-sample LODs would differ at {}",
        moved.get()
    );
    assert!(moved.get() > checked / 4, "{} of {checked}", moved.get());
}

/// The rule this file checks the rasterizer against is the one the OpenGL
/// at hand takes: `tools/gl-oracle/lod_probe.py` reads GL's λ back per
/// pixel and exits 0 only when the coarse quad from the bottom-left pixel
/// is the closest of its candidate rules (3: no GL, a skip unless
/// `GLINT_REQUIRE_GL=1`).
#[test]
fn opengl_takes_the_quad_rule_the_rasterizer_follows() {
    let py = common::oracle::python();
    let script = common::oracle::manifest_dir().join("tools/gl-oracle/lod_probe.py");
    let out = std::process::Command::new(&py)
        .arg(&script)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", py.display()));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    if out.status.code() == Some(3) {
        assert!(
            !common::oracle::required(),
            "GLINT_REQUIRE_GL=1 but lod_probe.py found no OpenGL: {stderr}"
        );
        println!("SKIPPED: no OpenGL for lod_probe.py ({})", stderr.trim());
        return;
    }
    println!("{stdout}");
    assert!(
        out.status.success(),
        "GL's implicit LOD is not the coarse bottom-left quad rule:\n{stdout}{stderr}"
    );
    assert!(stdout.contains("closest: coarseBL"), "{stdout}");
}
