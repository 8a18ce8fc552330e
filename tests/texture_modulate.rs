//! Flat and Gouraud shading with textures against values computed here by
//! hand from spec/textures.md's rule for them (GL_MODULATE with a separate
//! specular), in both backends, the ray tracer with and without shadows.
//!
//! The scene is a quad exactly filling the view of a camera looking down
//! −z at it (as in `texture_render.rs`), so pixel (i, j)'s centre sees the
//! quad at the fraction `f = ((i + ½)/W, (j + ½)/H)` of its width and
//! height, at UV `f` (a plane parallel to the film maps affinely onto it).
//! One directional light along +z: N = L = +z on the quad, so N·L = 1,
//! R = +z and R·V = V.z.

use std::sync::Arc;

use glam::{Vec2, Vec3};
use glint::prelude::*;
use glint::scene::{
    GltfInputs, MaterialInputs, PhongOverrides, SceneTexture, TextureRef, TomlInputs,
};
use glint::settings::TextureFilter;
use glint::texture::{ImageKind, MagFilter, Sampler, Texture};

const W: u32 = 48;
const H: u32 = 8;
const DIST: f32 = 4.0;
const FOV: f32 = 30.0;

/// The quad's corners TL, BL, BR, TR at depth 0, filling the view.
fn corners() -> [Vec3; 4] {
    let hy = DIST * (FOV.to_radians() / 2.0).tan();
    let hx = hy * W as f32 / H as f32;
    [(-hx, hy), (-hx, -hy), (hx, -hy), (hx, hy)].map(|(x, y)| Vec3::new(x, y, 0.0))
}

fn srgb(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// 2 × 2 NEAREST sRGB texels, row-major from the top-left.
const TEXELS: [[u8; 3]; 4] = [[255, 255, 255], [0, 0, 0], [200, 100, 50], [30, 160, 90]];

/// The decoded texel at UV `f` (NEAREST: texel (floor(2u), floor(2v))).
fn texel(f: Vec2) -> Vec3 {
    let b = TEXELS[(f.y * 2.0) as usize * 2 + (f.x * 2.0) as usize];
    Vec3::from(b.map(|b| srgb(b as f32 / 255.0)))
}

/// COLOR_0 of the quad's corners TL, BL, BR, TR.
const VCS: [[f32; 3]; 4] = [
    [1.0, 0.5, 0.25],
    [0.5, 1.0, 0.5],
    [0.25, 0.5, 1.0],
    [1.0, 1.0, 1.0],
];

const IA: Vec3 = Vec3::new(0.2, 0.3, 0.4);
const ID: Vec3 = Vec3::new(0.5, 0.6, 0.7);
const IS: Vec3 = Vec3::new(0.9, 0.8, 1.0);

/// The quad with the texture on a TOML (`gltf` false) or glTF material.
fn scene(gltf: bool) -> Scene {
    let mut scene = Scene::default();
    scene.camera.position = Vec3::new(0.0, 0.0, DIST);
    scene.camera.target = Vec3::ZERO;
    scene.camera.up = Vec3::Y;
    scene.camera.fov_y = FOV;
    scene.ambient = IA;
    scene.lights = vec![Light {
        specular: IS,
        ..Light::directional(Vec3::Z, ID)
    }];
    let rgba = TEXELS
        .iter()
        .flat_map(|b| [b[0], b[1], b[2], 255])
        .collect();
    scene.textures.push(SceneTexture {
        texture: Arc::new(Texture::from_rgba8("texels", 2, 2, rgba).unwrap()),
        srgb: true,
        linear: false,
        format: ImageKind::Png,
    });
    let r = TextureRef {
        sampler: Sampler {
            mag_filter: MagFilter::Nearest,
            ..Sampler::default()
        },
        ..TextureRef::plain(0)
    };
    let (constant, inputs) = match gltf {
        false => (
            Material {
                name: "toml".into(),
                ka: TOML_KA,
                kd: TOML_KD,
                ks: TOML_KS,
                shininess: 8.0,
            },
            MaterialInputs::Toml(Box::new(TomlInputs {
                kd_texture: Some(r),
                ..TomlInputs::default()
            })),
        ),
        true => (
            // What the loader stores: the terms at texel and COLOR_0 one.
            Material {
                name: "gltf".into(),
                ka: EXTRAS_KA,
                kd: FACTOR,
                ks: Vec3::splat(0.04),
                shininess: 1.0,
            },
            MaterialInputs::Gltf(Box::new(GltfInputs {
                base_color_factor: FACTOR.extend(1.0),
                base_color_texture: Some(r),
                metallic_factor: 0.0,
                overrides: PhongOverrides {
                    ka: Some(EXTRAS_KA),
                    ..PhongOverrides::default()
                },
                ..GltfInputs::default()
            })),
        ),
    };
    let m = scene.add_material_with(constant, inputs);
    let mesh = MeshData {
        positions: corners().to_vec(),
        normals: Some(vec![Vec3::Z; 4]),
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        uvs: vec![vec![Vec2::ZERO, Vec2::Y, Vec2::ONE, Vec2::X]],
        colors: Some(VCS.map(|c| Vec3::from(c).extend(1.0)).to_vec()),
        ..MeshData::default()
    };
    scene.meshes.push(Mesh::new("quad", mesh, m));
    scene
}

const TOML_KA: Vec3 = Vec3::new(0.5, 0.4, 0.3);
const TOML_KD: Vec3 = Vec3::new(0.6, 0.7, 0.8);
const TOML_KS: Vec3 = Vec3::splat(0.3);
const FACTOR: Vec3 = Vec3::new(0.9, 0.8, 0.7);
const EXTRAS_KA: Vec3 = Vec3::new(0.05, 0.1, 0.15);

/// (the AD the texel multiplies, the rest) lit at `p` with COLOR_0 `vc`.
/// TOML: Ka and Kd multiplied, COLOR_0 ignored. glTF: c = factor·vc,
/// metallic 0 and roughness 1, so Kd = c, Ks = F0 = 0.04 and
/// s = clamp(2/1 − 2, 1, 1000) = 1; Ka set by extras, so not multiplied.
fn lit(gltf: bool, p: Vec3, vc: Vec3) -> (Vec3, Vec3) {
    let rv = (Vec3::new(0.0, 0.0, DIST) - p).normalize().z;
    match gltf {
        false => (TOML_KA * IA + TOML_KD * ID, TOML_KS * IS * rv.powf(8.0)),
        true => (FACTOR * vc * ID, EXTRAS_KA * IA + 0.04 * IS * rv),
    }
}

/// The pixel (i, j) by textures.md: tex·AD + S, AD and S lit at the face's
/// centroid with its corners' mean COLOR_0 (flat) or at its corners,
/// blended by the pixel's barycentrics (Gouraud); `tex` the texel at a UV.
fn want(gltf: bool, model: ShadingModel, tex: fn(Vec2) -> Vec3, (i, j): (u32, u32)) -> Vec3 {
    let f = Vec2::new((i as f32 + 0.5) / W as f32, (j as f32 + 0.5) / H as f32);
    // (TL, BL, BR) below the TL–BR diagonal, (TL, BR, TR) above it; the
    // barycentrics are affine in f. No pixel centre lies on the diagonal.
    let (k, b) = match f.y > f.x {
        true => ([0, 1, 2], [1.0 - f.y, f.y - f.x, f.x]),
        false => ([0, 2, 3], [1.0 - f.x, f.y, f.x - f.y]),
    };
    let (p, vc) = (corners(), VCS.map(Vec3::from));
    let (ad, rest) = match model {
        ShadingModel::Flat => lit(
            gltf,
            k.iter().map(|&c| p[c]).sum::<Vec3>() / 3.0,
            k.iter().map(|&c| vc[c]).sum::<Vec3>() / 3.0,
        ),
        _ => (0..3).fold((Vec3::ZERO, Vec3::ZERO), |(ad, rest), n| {
            let (a, r) = lit(gltf, p[k[n]], vc[k[n]]);
            (ad + a * b[n], rest + r * b[n])
        }),
    };
    tex(f) * ad + rest
}

/// Renders `scene` in `model` and checks every pixel against `want`.
fn check(scene: &Scene, model: ShadingModel, want: impl Fn((u32, u32)) -> Vec3) {
    for (backend, shadows) in [
        (Backend::RayTrace, false),
        (Backend::RayTrace, true),
        (Backend::Raster, false),
    ] {
        let settings = RenderSettings {
            width: W,
            height: H,
            backend,
            shading: model,
            shadows,
            texture_filter: TextureFilter::Bilinear,
            ..RenderSettings::default()
        };
        let out = glint::render(scene, &settings).unwrap();
        for (i, j) in (0..H).flat_map(|j| (0..W).map(move |i| (i, j))) {
            let (got, w) = (out.image.pixel(i, j), want((i, j)));
            assert!(
                (got - w).abs().max_element() <= 2e-5,
                "{model:?} {backend:?} shadows {shadows}: pixel ({i}, {j}) is {got}, want {w}"
            );
        }
    }
}

#[test]
fn flat_and_gouraud_multiply_ad_by_the_texel_and_add_s() {
    // The hand values differ by texel, by triangle (flat) and along the
    // quad (Gouraud), so the check tells the models and the rule apart.
    let flat = |ij| want(false, ShadingModel::Flat, texel, ij);
    let gouraud = |ij| want(true, ShadingModel::Gouraud, texel, ij);
    assert!((flat((3, 0)) - flat((3, 7))).abs().min_element() > 0.05);
    assert!((gouraud((0, 0)) - gouraud((20, 0))).abs().max_element() > 0.01);
    for gltf in [false, true] {
        let scene = scene(gltf);
        for model in [ShadingModel::Flat, ShadingModel::Gouraud] {
            check(&scene, model, |ij| want(gltf, model, texel, ij));
        }
    }
}

/// Without the texture the same quad is the untextured equation AD + S in
/// both models, COLOR_0 still read (glTF: c = factor·vc).
#[test]
fn without_the_texture_flat_and_gouraud_light_ad_plus_s() {
    for gltf in [false, true] {
        let mut scene = scene(gltf);
        match &mut scene.material_inputs[0] {
            MaterialInputs::Toml(t) => t.kd_texture = None,
            MaterialInputs::Gltf(g) => g.base_color_texture = None,
            MaterialInputs::Constant => unreachable!("scene() gives inputs"),
        }
        for model in [ShadingModel::Flat, ShadingModel::Gouraud] {
            check(&scene, model, |ij| want(gltf, model, |_| Vec3::ONE, ij));
        }
    }
}
