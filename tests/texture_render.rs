//! Textured materials rendered by both backends, against values computed
//! here by hand from spec/textures.md: sRGB decode, each wrap mode,
//! NEAREST and bilinear magnification, KHR_texture_transform, an alpha
//! MASK cut-out (camera rays, fragments and shadow rays), and a normal map
//! tilting the shading normal by a known angle.
//!
//! Every scene is a quad that exactly fills the view of a camera looking
//! down −z at it, so pixel (i, j)'s centre sees the quad's UV
//! `uv0 + (uv1 − uv0)·((i + ½)/W, (j + ½)/H)` (a plane parallel to the
//! film maps affinely onto it). Light: ambient 1 and Ka = 1, Kd = Ks = 0
//! unless a test says otherwise, so a pixel is the decoded texel.

use std::sync::Arc;

use glam::{Vec2, Vec3, Vec4};
use glint::prelude::*;
use glint::scene::{MaterialInputs, SceneTexture, TextureRef, TomlInputs};
use glint::settings::TextureFilter;
use glint::texture::{ImageKind, MagFilter, Sampler, Texture, TextureTransform, Wrap};

const W: u32 = 48;
const H: u32 = 8;
const DIST: f32 = 4.0;
const FOV: f32 = 30.0;

/// Half extents of the view at the quad's depth.
fn half() -> (f32, f32) {
    let hy = DIST * (FOV.to_radians() / 2.0).tan();
    (hy * W as f32 / H as f32, hy)
}

/// A quad at depth `z` filling the view at distance DIST (larger behind),
/// with UVs from `uv0` (top-left) to `uv1` (bottom-right), facing +z.
fn quad(z: f32, uv0: Vec2, uv1: Vec2) -> MeshData {
    let (hx, hy) = half();
    let s = (DIST - z) / DIST;
    let (hx, hy) = (hx * s, hy * s);
    MeshData {
        positions: vec![
            Vec3::new(-hx, hy, z),
            Vec3::new(-hx, -hy, z),
            Vec3::new(hx, -hy, z),
            Vec3::new(hx, hy, z),
        ],
        normals: Some(vec![Vec3::Z; 4]),
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        uvs: vec![vec![
            uv0,
            Vec2::new(uv0.x, uv1.y),
            uv1,
            Vec2::new(uv1.x, uv0.y),
        ]],
        tangents: Some(vec![Vec4::new(1.0, 0.0, 0.0, 1.0); 4]),
        ..MeshData::default()
    }
}

fn base_scene() -> Scene {
    let mut scene = Scene::default();
    scene.camera.position = Vec3::new(0.0, 0.0, DIST);
    scene.camera.target = Vec3::ZERO;
    scene.camera.up = Vec3::Y;
    scene.camera.fov_y = FOV;
    scene.ambient = Vec3::ONE;
    scene.lights.clear();
    scene
}

fn add_texture(scene: &mut Scene, w: u32, h: u32, rgba: Vec<u8>, srgb: bool) -> usize {
    let texture = Texture::from_rgba8("test", w, h, rgba).unwrap();
    scene.textures.push(SceneTexture {
        texture: Arc::new(texture),
        srgb,
        linear: !srgb,
        format: ImageKind::Png,
    });
    scene.textures.len() - 1
}

fn ambient_material() -> Material {
    Material {
        name: "tex".into(),
        ka: Vec3::ONE,
        kd: Vec3::ZERO,
        ks: Vec3::ZERO,
        shininess: 1.0,
    }
}

fn kd_textured(r: TextureRef, cutoff: Option<f32>) -> MaterialInputs {
    MaterialInputs::Toml(Box::new(TomlInputs {
        kd_texture: Some(r),
        alpha_cutoff: cutoff,
        ..TomlInputs::default()
    }))
}

fn settings(backend: Backend, filter: TextureFilter) -> RenderSettings {
    RenderSettings {
        width: W,
        height: H,
        backend,
        texture_filter: filter,
        ..RenderSettings::default()
    }
}

/// The UV pixel (i, j)'s centre sees on a quad from uv0 to uv1.
fn uv_of(i: u32, j: u32, uv0: Vec2, uv1: Vec2) -> Vec2 {
    let f = Vec2::new((i as f32 + 0.5) / W as f32, (j as f32 + 0.5) / H as f32);
    uv0 + (uv1 - uv0) * f
}

/// Renders with both backends and checks every pixel against `want`.
#[track_caller]
fn check(
    name: &str,
    scene: &Scene,
    filter: TextureFilter,
    tol: f32,
    want: impl Fn(u32, u32) -> Vec3,
) {
    for backend in [Backend::RayTrace, Backend::Raster] {
        let out = glint::render(scene, &settings(backend, filter)).unwrap();
        for j in 0..H {
            for i in 0..W {
                let (got, w) = (out.image.pixel(i, j), want(i, j));
                assert!(
                    (got - w).abs().max_element() <= tol,
                    "{name} ({backend:?}): pixel ({i}, {j}) is {got}, want {w}"
                );
            }
        }
    }
}

/// GL's wrap of integer texel index `i` for a side of `n` texels.
fn wrap(mode: Wrap, i: i64, n: i64) -> i64 {
    match mode {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::ClampToEdge => i.clamp(0, n - 1),
        Wrap::MirroredRepeat => {
            let m = i.rem_euclid(2 * n);
            if m < n { m } else { 2 * n - 1 - m }
        }
    }
}

fn srgb(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

#[test]
fn srgb_texels_are_decoded_by_the_transfer_function() {
    let mut scene = base_scene();
    let t = add_texture(&mut scene, 1, 1, vec![128, 64, 10, 255], true);
    let m = scene.add_material_with(ambient_material(), kd_textured(TextureRef::plain(t), None));
    scene
        .meshes
        .push(Mesh::new("q", quad(0.0, Vec2::ZERO, Vec2::ONE), m));
    let want = Vec3::new(srgb(128.0 / 255.0), srgb(64.0 / 255.0), srgb(10.0 / 255.0));
    // 128 → 0.21586, 64 → 0.05127, 10 → 0.003035.
    assert!((want.x - 0.215_861).abs() < 1e-5);
    check("srgb", &scene, TextureFilter::Bilinear, 1e-5, |_, _| want);
}

#[test]
fn each_wrap_mode_with_nearest_picks_the_gl_texel() {
    // Four texels 0, 85, 170, 255 along u over UV −1.5..2.5: every
    // repetition of the image and its mirror is crossed.
    let bytes = [0u8, 85, 170, 255];
    let (uv0, uv1) = (Vec2::new(-1.5, 0.0), Vec2::new(2.5, 1.0));
    for mode in [Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat] {
        let mut scene = base_scene();
        let rgba = bytes.iter().flat_map(|&b| [b, b, b, 255]).collect();
        let t = add_texture(&mut scene, 4, 1, rgba, false);
        let sampler = Sampler {
            wrap_s: mode,
            wrap_t: Wrap::Repeat,
            mag_filter: MagFilter::Nearest,
        };
        let r = TextureRef {
            sampler,
            ..TextureRef::plain(t)
        };
        // A linear texture through a TOML kd_texture would be sRGB-decoded:
        // bytes 0..255 in steps of 85 decoded as sRGB, as the slot says.
        let m = scene.add_material_with(ambient_material(), kd_textured(r, None));
        scene.meshes.push(Mesh::new("q", quad(0.0, uv0, uv1), m));
        check(
            &format!("{mode:?}"),
            &scene,
            TextureFilter::Bilinear,
            1e-5,
            |i, j| {
                let u = uv_of(i, j, uv0, uv1).x;
                let k = wrap(mode, (u * 4.0).floor() as i64, 4);
                Vec3::splat(srgb(bytes[k as usize] as f32 / 255.0))
            },
        );
    }
}

#[test]
fn bilinear_weights_the_four_texels_around_the_point() {
    // Two texels, black and white, REPEAT: x = u·2 − ½ between them.
    let (uv0, uv1) = (Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0));
    let mut scene = base_scene();
    let t = add_texture(
        &mut scene,
        2,
        1,
        vec![0, 0, 0, 255, 255, 255, 255, 255],
        true,
    );
    let m = scene.add_material_with(ambient_material(), kd_textured(TextureRef::plain(t), None));
    scene.meshes.push(Mesh::new("q", quad(0.0, uv0, uv1), m));
    check("bilinear", &scene, TextureFilter::Bilinear, 2e-5, |i, j| {
        let x = uv_of(i, j, uv0, uv1).x * 2.0 - 0.5;
        let f = x - x.floor();
        let (a, b) = (
            wrap(Wrap::Repeat, x.floor() as i64, 2),
            wrap(Wrap::Repeat, x.floor() as i64 + 1, 2),
        );
        let v = [0.0, 1.0];
        Vec3::splat(v[a as usize] * (1.0 - f) + v[b as usize] * f)
    });
}

#[test]
fn the_texture_transform_follows_the_spec_formula() {
    let (uv0, uv1) = (Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0));
    let (offset, rotation, scale) = (Vec2::new(0.3, -0.2), 0.4f32, Vec2::new(2.0, 3.0));
    let bytes = [0u8, 60, 120, 180, 240, 255, 30, 90];
    let mut scene = base_scene();
    // 4 × 2 texels, NEAREST, REPEAT.
    let rgba = bytes.iter().flat_map(|&b| [b, b, b, 255]).collect();
    let t = add_texture(&mut scene, 4, 2, rgba, true);
    let sampler = Sampler {
        mag_filter: MagFilter::Nearest,
        ..Sampler::default()
    };
    let r = TextureRef {
        sampler,
        transform: TextureTransform::new(offset, rotation, scale),
        ..TextureRef::plain(t)
    };
    let m = scene.add_material_with(ambient_material(), kd_textured(r, None));
    scene.meshes.push(Mesh::new("q", quad(0.0, uv0, uv1), m));
    let mut near_edges = 0;
    for backend in [Backend::RayTrace, Backend::Raster] {
        let out = glint::render(&scene, &settings(backend, TextureFilter::Bilinear)).unwrap();
        for j in 0..H {
            for i in 0..W {
                let uv = uv_of(i, j, uv0, uv1);
                let (c, s) = (rotation.cos(), rotation.sin());
                let u = scale.x * c * uv.x + scale.y * s * uv.y + offset.x;
                let v = -scale.x * s * uv.x + scale.y * c * uv.y + offset.y;
                let (x, y) = (u * 4.0, v * 2.0);
                // Within 1e-3 texel of a boundary: counted, not compared.
                if (x - x.round()).abs() < 1e-3 || (y - y.round()).abs() < 1e-3 {
                    near_edges += 1;
                    continue;
                }
                let k = wrap(Wrap::Repeat, y.floor() as i64, 2) * 4
                    + wrap(Wrap::Repeat, x.floor() as i64, 4);
                let want = srgb(bytes[k as usize] as f32 / 255.0);
                let got = out.image.pixel(i, j);
                assert!(
                    (got.x - want).abs() < 1e-5,
                    "{backend:?} ({i}, {j}): {got} vs {want}"
                );
            }
        }
    }
    assert!(near_edges < 8, "{near_edges}");
}

/// A MASK quad (left half alpha 0, right half 1) in front of a plain
/// quad: the left half shows what is behind, in both backends.
#[test]
fn a_mask_cut_out_shows_what_is_behind() {
    let mut scene = base_scene();
    let t = add_texture(&mut scene, 2, 1, vec![255, 0, 0, 0, 255, 0, 0, 255], true);
    let sampler = Sampler {
        mag_filter: MagFilter::Nearest,
        ..Sampler::default()
    };
    let r = TextureRef {
        sampler,
        ..TextureRef::plain(t)
    };
    let front = scene.add_material_with(ambient_material(), kd_textured(r, Some(0.5)));
    let back = scene.add_material(Material {
        ka: Vec3::new(0.0, 0.0, 0.5),
        ..ambient_material()
    });
    scene
        .meshes
        .push(Mesh::new("front", quad(0.0, Vec2::ZERO, Vec2::ONE), front));
    scene
        .meshes
        .push(Mesh::new("back", quad(-1.0, Vec2::ZERO, Vec2::ONE), back));
    check("mask", &scene, TextureFilter::Bilinear, 1e-6, |i, _| {
        if i < W / 2 {
            Vec3::new(0.0, 0.0, 0.5)
        } else {
            Vec3::new(1.0, 0.0, 0.0)
        }
    });
}

/// A shadow through a cut-out: a directional light along +z, a MASK quad
/// behind the camera (out of view) whose left half is cut out, over a
/// floor quad lit by Kd = 1: the left half of the floor is lit (1), the
/// right half in shadow (0). Ray tracer (the rasterizer casts no shadows).
#[test]
fn a_shadow_passes_through_a_cut_out() {
    let mut scene = base_scene();
    scene.ambient = Vec3::ZERO;
    scene.lights = vec![Light::directional(Vec3::Z, Vec3::ONE)];
    let t = add_texture(
        &mut scene,
        2,
        1,
        vec![255, 255, 255, 0, 255, 255, 255, 255],
        true,
    );
    let sampler = Sampler {
        mag_filter: MagFilter::Nearest,
        ..Sampler::default()
    };
    let r = TextureRef {
        sampler,
        ..TextureRef::plain(t)
    };
    let blocker = scene.add_material_with(ambient_material(), kd_textured(r, Some(0.5)));
    let floor = scene.add_material(Material {
        ka: Vec3::ZERO,
        kd: Vec3::ONE,
        ..ambient_material()
    });
    scene
        .meshes
        .push(Mesh::new("floor", quad(0.0, Vec2::ZERO, Vec2::ONE), floor));
    // Behind the eye (z > DIST), the same footprint as the floor.
    let mut b = quad(0.0, Vec2::ZERO, Vec2::ONE);
    for p in &mut b.positions {
        p.z = DIST + 1.0;
    }
    scene.meshes.push(Mesh::new("blocker", b, blocker));
    let s = RenderSettings {
        shadows: true,
        ..settings(Backend::RayTrace, TextureFilter::Bilinear)
    };
    let out = glint::render(&scene, &s).unwrap();
    for j in 0..H {
        for i in 0..W {
            let want = if i < W / 2 { 1.0 } else { 0.0 };
            let got = out.image.pixel(i, j);
            assert!((got.x - want).abs() < 1e-6, "({i}, {j}): {got}");
        }
    }
    // Without the cut-out the whole floor is in shadow.
    if let MaterialInputs::Toml(t) = &mut scene.material_inputs[blocker] {
        t.alpha_cutoff = None;
    }
    let out = glint::render(&scene, &s).unwrap();
    assert_eq!(out.image.pixel(2, 2), Vec3::ZERO);
}

/// A constant normal-map texel (r, g, b) tilts the shading normal of a
/// plane facing the camera (T = +x, N = +z) to normalize(2·rgb − 1): with
/// a directional light at L, diffuse Kd = 1, every pixel is N'·L.
#[test]
fn a_normal_map_tilts_the_shading_normal_by_its_angle() {
    let (r, g, b) = (218u8, 128u8, 218u8);
    let n = (Vec3::new(r as f32, g as f32, b as f32) / 255.0 * 2.0 - Vec3::ONE).normalize();
    // The tilt about y: atan(nx / nz) = 45° (r = b), to 8-bit precision.
    let tilt = n.x.atan2(n.z).to_degrees();
    assert!((tilt - 45.0).abs() < 0.01, "{tilt}");
    for l in [
        Vec3::Z,
        Vec3::new(1.0, 0.0, 1.0).normalize(),
        Vec3::new(-0.3, 0.2, 1.0).normalize(),
    ] {
        let mut scene = base_scene();
        scene.ambient = Vec3::ZERO;
        scene.lights = vec![Light::directional(l, Vec3::ONE)];
        let t = add_texture(&mut scene, 1, 1, vec![r, g, b, 255], false);
        let inputs = MaterialInputs::Toml(Box::new(TomlInputs {
            normal_texture: Some(TextureRef::plain(t)),
            ..TomlInputs::default()
        }));
        let mat = Material {
            ka: Vec3::ZERO,
            kd: Vec3::ONE,
            ..ambient_material()
        };
        let m = scene.add_material_with(mat, inputs);
        scene
            .meshes
            .push(Mesh::new("q", quad(0.0, Vec2::ZERO, Vec2::ONE), m));
        let want = Vec3::splat(n.dot(l).max(0.0));
        check(
            "normal map",
            &scene,
            TextureFilter::Bilinear,
            1e-5,
            |_, _| want,
        );
    }
}
