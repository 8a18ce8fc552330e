//! `--stats`' camera-ray count (`RenderStats::camera_rays`) on scenes
//! whose count is known by hand: one ray per sample, plus one each time a
//! ray goes on past a MASK cut-out or a BLEND layer (README,
//! "Throughput"), in both traversals, with and without shadows.
//!
//! Quads facing +z fill the view of a camera looking down −z, so every
//! camera ray crosses every quad.

use glam::{Vec3, Vec4};
use glint::geometry::Geometry;
use glint::prelude::*;
use glint::progress::NoProgress;
use glint::raytrace::{MAX_BLEND_LAYERS, Traversal};
use glint::render::{Engine, render_engine};
use glint::scene::{AlphaMode, GltfInputs, MaterialInputs, PhongOverrides};
use glint::settings::TextureFilter;

const W: u32 = 20;
const H: u32 = 12;
const SPP: u32 = 2;
const DIST: f32 = 4.0;
const FOV: f32 = 30.0;

/// A quad at depth `z` facing +z, covering the view with a margin.
fn quad(z: f32) -> MeshData {
    let hy = DIST * (FOV.to_radians() / 2.0).tan() * 1.5 * (DIST - z) / DIST;
    let hx = hy * W as f32 / H as f32;
    MeshData {
        positions: vec![
            Vec3::new(-hx, hy, z),
            Vec3::new(-hx, -hy, z),
            Vec3::new(hx, -hy, z),
            Vec3::new(hx, hy, z),
        ],
        normals: Some(vec![Vec3::Z; 4]),
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        ..MeshData::default()
    }
}

/// A glTF material of `alpha` in `mode` (Ka = 0.5, Kd = Ks = 0).
fn material(scene: &mut Scene, alpha: f32, mode: AlphaMode) -> usize {
    let ka = Vec3::splat(0.5);
    let inputs = GltfInputs {
        base_color_factor: Vec4::new(1.0, 1.0, 1.0, alpha),
        alpha_mode: mode,
        overrides: PhongOverrides {
            ka: Some(ka),
            kd: Some(Vec3::ZERO),
            ks: Some(Vec3::ZERO),
            shininess: None,
        },
        ..GltfInputs::default()
    };
    let constant = Material {
        name: "m".into(),
        ka,
        kd: Vec3::ZERO,
        ks: Vec3::ZERO,
        shininess: 1.0,
    };
    scene.add_material_with(constant, MaterialInputs::Gltf(Box::new(inputs)))
}

/// Quads front to back at z = 0, −0.05, …, of the materials `layers`,
/// then (with `opaque`) an opaque quad behind them all.
fn scene(layers: &[(f32, AlphaMode)], opaque: bool) -> Scene {
    let mut scene = Scene::default();
    scene.camera.position = Vec3::new(0.0, 0.0, DIST);
    scene.camera.target = Vec3::ZERO;
    scene.camera.up = Vec3::Y;
    scene.camera.fov_y = FOV;
    scene.ambient = Vec3::ONE;
    scene.lights = vec![Light::point(Vec3::new(0.0, 0.0, 3.0), Vec3::splat(0.5))];
    for (k, &(alpha, mode)) in layers.iter().enumerate() {
        let m = material(&mut scene, alpha, mode);
        scene
            .meshes
            .push(Mesh::new(format!("layer {k}"), quad(-0.05 * k as f32), m));
    }
    if opaque {
        let m = material(&mut scene, 1.0, AlphaMode::Opaque);
        scene.meshes.push(Mesh::new("back", quad(-3.0), m));
    }
    scene
}

/// The camera rays the ray tracer reports for `scene`, the same in both
/// traversals and with or without shadows.
fn camera_rays(scene: &Scene) -> u64 {
    let g = Geometry::from_scene(scene);
    let mut counts = Vec::new();
    for traversal in [Traversal::Plain, Traversal::default()] {
        for shadows in [false, true] {
            let settings = RenderSettings {
                width: W,
                height: H,
                spp: SPP,
                shadows,
                texture_filter: TextureFilter::Bilinear,
                ..RenderSettings::default()
            };
            let engine = Engine::RayTrace {
                bvh: None,
                traversal,
            };
            let out = render_engine(scene, &g, &settings, None, &NoProgress, engine).unwrap();
            counts.push(out.stats.camera_rays);
        }
    }
    assert!(counts.iter().all(|&c| c == counts[0]), "{counts:?}");
    counts[0]
}

const SAMPLES: u64 = (W * H * SPP) as u64;

#[test]
fn opaque_scenes_count_one_camera_ray_per_sample() {
    assert_eq!(camera_rays(&scene(&[], true)), SAMPLES);
    assert_eq!(
        camera_rays(&scene(&[(1.0, AlphaMode::Opaque)], true)),
        SAMPLES
    );
    // A MASK point that is not cut out stops the ray as an opaque one.
    let kept = scene(&[(0.9, AlphaMode::Mask { cutoff: 0.5 })], true);
    assert_eq!(camera_rays(&kept), SAMPLES);
}

/// Each cut-out passed is one more traversal of the same ray.
#[test]
fn rays_continued_past_cut_outs_count() {
    let cut = (0.0, AlphaMode::Mask { cutoff: 0.5 });
    assert_eq!(camera_rays(&scene(&[cut], true)), 2 * SAMPLES);
    assert_eq!(camera_rays(&scene(&[cut, cut, cut], true)), 4 * SAMPLES);
    // Past the last one there is nothing: still one traversal per cut-out.
    assert_eq!(camera_rays(&scene(&[cut, cut], false)), 3 * SAMPLES);
}

/// Each BLEND layer is one more traversal; a BLEND point of alpha 0 is
/// passed like a cut-out, and a ray that reaches MAX_BLEND_LAYERS stops
/// there (its last layer is not continued).
#[test]
fn rays_continued_past_blend_layers_count() {
    let half = (0.5, AlphaMode::Blend);
    let cut = (0.0, AlphaMode::Mask { cutoff: 0.5 });
    assert_eq!(camera_rays(&scene(&[half], true)), 2 * SAMPLES);
    assert_eq!(
        camera_rays(&scene(&[half, cut, half, (0.0, AlphaMode::Blend)], true)),
        5 * SAMPLES
    );
    assert_eq!(camera_rays(&scene(&[half; 5], false)), 6 * SAMPLES);
    let many = vec![half; MAX_BLEND_LAYERS + 8];
    assert_eq!(
        camera_rays(&scene(&many, true)),
        MAX_BLEND_LAYERS as u64 * SAMPLES
    );
}

/// The rasterizer traces no rays.
#[test]
fn the_rasterizer_counts_no_camera_rays() {
    let s = scene(&[(0.5, AlphaMode::Blend)], true);
    let settings = RenderSettings {
        width: W,
        height: H,
        backend: Backend::Raster,
        texture_filter: TextureFilter::Bilinear,
        ..RenderSettings::default()
    };
    let out = glint::render(&s, &settings).unwrap();
    assert_eq!(out.stats.camera_rays, 0);
    assert!(out.stats.fragments > 0);
}
