//! alphaMode BLEND (textures.md "Alpha, sides"): the ray tracer
//! composites the surfaces along a camera ray front to back,
//! C = Σ T_i·a_i·c_i + T_n·c_behind with T the product of (1 − a) in
//! front, and dims a shadow ray by (1 − a) per BLEND surface it crosses;
//! the rasterizer draws BLEND as MASK at 0.5 and says so.
//!
//! Every scene is quads facing +z in front of a camera looking down −z,
//! lit by ambient 1 (Ka is then the colour) unless a test says otherwise,
//! so each expected pixel is a sum computed here by hand.

use glam::{Vec3, Vec4};
use glint::geometry::Geometry;
use glint::prelude::*;
use glint::progress::NoProgress;
use glint::raytrace::{MAX_BLEND_LAYERS, Traversal};
use glint::render::{Engine, render_engine};
use glint::scene::{AlphaMode, GltfInputs, MaterialInputs, PhongOverrides};
use glint::settings::TextureFilter;

const W: u32 = 36;
const H: u32 = 20;
const DIST: f32 = 4.0;
const FOV: f32 = 30.0;
const RED: Vec3 = Vec3::new(1.0, 0.0, 0.0);
const GREEN: Vec3 = Vec3::new(0.0, 1.0, 0.0);
const BLUE: Vec3 = Vec3::new(0.0, 0.0, 1.0);

/// A quad at depth `z` (facing +z) covering the view from x = `x0`·(half
/// width) to the right edge, with margin, at distance DIST − z.
fn quad(z: f32, x0: f32) -> MeshData {
    let hy = DIST * (FOV.to_radians() / 2.0).tan() * 1.5;
    let hx = hy * W as f32 / H as f32;
    let s = (DIST - z) / DIST;
    let (l, r, hy) = (x0 * hx * s / 1.5, hx * s, hy * s);
    let l = if x0 <= -1.0 { -hx * s } else { l };
    MeshData {
        positions: vec![
            Vec3::new(l, hy, z),
            Vec3::new(l, -hy, z),
            Vec3::new(r, -hy, z),
            Vec3::new(r, hy, z),
        ],
        normals: Some(vec![Vec3::Z; 4]),
        triangles: vec![[0, 1, 2], [0, 2, 3]],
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

/// Phong terms Ka = `ka`, Kd = `kd`, Ks = 0.
fn terms(ka: Vec3, kd: Vec3) -> Material {
    Material {
        name: "layer".into(),
        ka,
        kd,
        ks: Vec3::ZERO,
        shininess: 1.0,
    }
}

/// A glTF material of alpha `alpha` in `mode` whose extras fix Ka = `ka`,
/// Kd = `kd`, Ks = 0 (so its Phong terms are exactly those).
fn gltf_material(scene: &mut Scene, ka: Vec3, kd: Vec3, alpha: f32, mode: AlphaMode) -> usize {
    let inputs = GltfInputs {
        base_color_factor: Vec4::new(1.0, 1.0, 1.0, alpha),
        alpha_mode: mode,
        overrides: PhongOverrides {
            ka: Some(ka),
            kd: Some(kd),
            ks: Some(Vec3::ZERO),
            shininess: None,
        },
        ..GltfInputs::default()
    };
    scene.add_material_with(terms(ka, kd), MaterialInputs::Gltf(Box::new(inputs)))
}

fn blend(scene: &mut Scene, ka: Vec3, alpha: f32) -> usize {
    gltf_material(scene, ka, Vec3::ZERO, alpha, AlphaMode::Blend)
}

/// Adds a quad of material `m` at depth `z` from `x0` (−1: the whole view).
fn add(scene: &mut Scene, name: &str, z: f32, x0: f32, m: usize) {
    scene.meshes.push(Mesh::new(name, quad(z, x0), m));
}

fn settings(backend: Backend) -> RenderSettings {
    RenderSettings {
        width: W,
        height: H,
        backend,
        texture_filter: TextureFilter::Bilinear,
        background: Vec3::ZERO,
        ..RenderSettings::default()
    }
}

fn ray_traced(scene: &Scene, s: &RenderSettings, traversal: Traversal) -> Rendered {
    ray_traced_on(scene, s, traversal, 2)
}

/// The ray tracer's render of `scene` with `traversal` on `threads` threads.
fn ray_traced_on(
    scene: &Scene,
    s: &RenderSettings,
    traversal: Traversal,
    threads: usize,
) -> Rendered {
    let g = Geometry::from_scene(scene);
    let engine = Engine::RayTrace {
        bvh: None,
        traversal,
    };
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| render_engine(scene, &g, s, None, &NoProgress, engine).unwrap())
}

/// Every pixel of `out` against `want(i, j)`.
#[track_caller]
fn check(name: &str, out: &Rendered, tol: f32, mut want: impl FnMut(u32, u32) -> Vec3) {
    for j in 0..H {
        for i in 0..W {
            let (got, want) = (out.image.pixel(i, j), want(i, j));
            assert!(
                (got - want).abs().max_element() <= tol,
                "{name}: pixel ({i}, {j}) is {got}, want {want}"
            );
        }
    }
}

/// Both traversals, at 1 and 3 spp, against `want`; the traversals agree
/// to the byte.
#[track_caller]
fn check_ray_traced(
    name: &str,
    scene: &Scene,
    s: &RenderSettings,
    want: impl Fn(u32, u32) -> Vec3,
) {
    for spp in [1, 3] {
        let s = RenderSettings { spp, ..s.clone() };
        let plain = ray_traced(scene, &s, Traversal::Plain);
        let packets = ray_traced(scene, &s, Traversal::default());
        assert_eq!(
            plain.image, packets.image,
            "{name}: traversals differ at {spp} spp"
        );
        check(&format!("{name}, {spp} spp"), &plain, 1e-6, &want);
        assert!(
            !plain.warnings.iter().any(|w| w.contains("BLEND")),
            "{name}: the ray tracer warns: {:?}",
            plain.warnings
        );
    }
}

/// A red quad of alpha a over an opaque green plane: (a, 1 − a, 0); the
/// rasterizer keeps the red where a ≥ 0.5 and cuts it out below, and warns.
#[test]
fn a_half_transparent_quad_over_an_opaque_plane_is_their_mix() {
    for a in [0.5f32, 0.25] {
        let mut scene = base_scene();
        let front = blend(&mut scene, RED, a);
        let back = scene.add_material(terms(GREEN, Vec3::ZERO));
        add(&mut scene, "front", 0.0, -1.0, front);
        add(&mut scene, "back", -1.0, -1.0, back);
        let want = Vec3::new(a, 1.0 - a, 0.0);
        check_ray_traced(
            "over green",
            &scene,
            &settings(Backend::RayTrace),
            |_, _| want,
        );
        let raster = glint::render(&scene, &settings(Backend::Raster)).unwrap();
        let masked = if a < 0.5 { GREEN } else { RED };
        check("raster", &raster, 1e-6, |_, _| masked);
        let w = raster.warnings.join("\n");
        for part in ["\"layer\"", "alphaMode BLEND", "raster", "MASK", "0.5"] {
            assert!(w.contains(part), "the raster warning lacks {part:?}: {w}");
        }
    }
}

/// Red a = 0.5 at z = 0, blue a = 0.25 at z = −0.5, opaque green at
/// z = −1: 0.5·red + 0.5·0.25·blue + 0.5·0.75·green, whatever order the
/// meshes are listed in; without the green plane the background takes
/// its share.
#[test]
fn two_blend_layers_composite_front_to_back() {
    let want = Vec3::new(0.5, 0.375, 0.125);
    for reversed in [false, true] {
        let mut scene = base_scene();
        let red = blend(&mut scene, RED, 0.5);
        let blue = blend(&mut scene, BLUE, 0.25);
        let green = scene.add_material(terms(GREEN, Vec3::ZERO));
        add(&mut scene, "red", 0.0, -1.0, red);
        add(&mut scene, "blue", -0.5, -1.0, blue);
        add(&mut scene, "green", -1.0, -1.0, green);
        if reversed {
            scene.meshes.reverse();
        }
        check_ray_traced("stacked", &scene, &settings(Backend::RayTrace), |_, _| want);
        scene.meshes.retain(|m| m.name != "green");
        let bg = Vec3::new(0.2, 0.4, 0.8);
        let s = RenderSettings {
            background: bg,
            ..settings(Backend::RayTrace)
        };
        let over_bg = Vec3::new(0.5, 0.0, 0.125) + 0.375 * bg;
        check_ray_traced("over the background", &scene, &s, |_, _| over_bg);
    }
}

/// A BLEND quad over the right half only: the left half is the plane
/// alone, so each sample's layers land in their own pixel.
#[test]
fn a_blend_quad_over_half_the_view_leaves_the_other_half_alone() {
    let mut scene = base_scene();
    let front = blend(&mut scene, RED, 0.75);
    let back = scene.add_material(terms(GREEN, Vec3::ZERO));
    add(&mut scene, "front", 0.0, 0.0, front);
    add(&mut scene, "back", -1.0, -1.0, back);
    let mix = Vec3::new(0.75, 0.25, 0.0);
    let s = settings(Backend::RayTrace);
    check(
        "half",
        &ray_traced(&scene, &s, Traversal::default()),
        1e-6,
        |i, _| if i < W / 2 { GREEN } else { mix },
    );
    // At 3 spp the pixels are the same (no pixel straddles x = 0).
    check_ray_traced(
        "half",
        &scene,
        &s,
        |i, _| if i < W / 2 { GREEN } else { mix },
    );
}

/// The AOVs of a composited sample are its nearest surface's: the BLEND
/// quad's triangle, depth and Kd.
#[test]
fn aovs_report_the_nearest_surface() {
    let mut scene = base_scene();
    let front = gltf_material(&mut scene, RED, Vec3::splat(0.25), 0.5, AlphaMode::Blend);
    let back = scene.add_material(terms(GREEN, Vec3::ONE));
    add(&mut scene, "front", 0.0, -1.0, front);
    add(&mut scene, "back", -1.0, -1.0, back);
    let s = RenderSettings {
        aovs: true,
        ..settings(Backend::RayTrace)
    };
    let out = ray_traced(&scene, &s, Traversal::default());
    let aovs = out.image.aovs.as_ref().unwrap();
    for j in 0..H {
        for i in 0..W {
            let k = out.image.index(i, j);
            assert!(
                out.image.triangle[k] < 2,
                "({i}, {j}): {}",
                out.image.triangle[k]
            );
            assert!(
                (aovs.depth[k] - DIST).abs() < 1e-4,
                "({i}, {j}): {}",
                aovs.depth[k]
            );
            assert!((aovs.albedo[k] - Vec3::splat(0.25)).abs().max_element() < 1e-6);
        }
    }
}

/// A directional light along +z over a floor of Kd = 1 (lit to 1),
/// through BLEND quads behind the camera (out of view) of alphas
/// `alphas`: each dims the light by (1 − a), in every shading model.
#[test]
fn a_shadow_through_blend_surfaces_is_dimmed_by_one_minus_alpha() {
    for (alphas, want) in [
        (vec![0.25f32], 0.75f32),
        (vec![0.25, 0.5], 0.375),
        (vec![0.25, 1.0], 0.0),
    ] {
        let mut scene = base_scene();
        scene.ambient = Vec3::ZERO;
        scene.lights = vec![Light::directional(Vec3::Z, Vec3::ONE)];
        let floor = scene.add_material(terms(Vec3::ZERO, Vec3::ONE));
        add(&mut scene, "floor", 0.0, -1.0, floor);
        for (k, &a) in alphas.iter().enumerate() {
            let m = blend(&mut scene, Vec3::ONE, a);
            let mut q = quad(0.0, -1.0);
            for p in &mut q.positions {
                p.z = DIST + 1.0 + k as f32;
            }
            scene.meshes.push(Mesh::new("blocker", q, m));
        }
        for shading in ShadingModel::ALL {
            let s = RenderSettings {
                shadows: true,
                shading,
                ..settings(Backend::RayTrace)
            };
            let out = ray_traced(&scene, &s, Traversal::default());
            check(&format!("{alphas:?}, {shading}"), &out, 1e-6, |_, _| {
                Vec3::splat(want)
            });
        }
    }
}

/// An area light through one BLEND quad of a = 0.4: every light point is
/// dimmed alike, so the image is 0.6 of the image without the quad.
#[test]
fn an_area_light_through_a_blend_surface_is_dimmed_alike() {
    let mut scene = base_scene();
    scene.ambient = Vec3::ZERO;
    scene.lights = vec![Light::area(
        Vec3::new(0.0, 0.0, DIST + 2.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        9,
        Vec3::ONE,
    )];
    let floor = scene.add_material(terms(Vec3::ZERO, Vec3::splat(0.8)));
    add(&mut scene, "floor", 0.0, -1.0, floor);
    let s = RenderSettings {
        shadows: true,
        ..settings(Backend::RayTrace)
    };
    let open = ray_traced(&scene, &s, Traversal::default());
    let m = blend(&mut scene, Vec3::ONE, 0.4);
    let mut q = quad(0.0, -1.0);
    for p in &mut q.positions {
        p.z = DIST + 1.0;
    }
    scene.meshes.push(Mesh::new("blocker", q, m));
    let dimmed = ray_traced(&scene, &s, Traversal::default());
    check("area", &dimmed, 1e-6, |i, j| 0.6 * open.image.pixel(i, j));
}

/// The same bytes on 1 and 3 threads, with layers, shadows through them
/// and 4 spp.
#[test]
fn blend_images_do_not_depend_on_the_thread_count() {
    let mut scene = base_scene();
    scene.ambient = Vec3::splat(0.2);
    scene.lights = vec![Light::point(Vec3::new(1.0, 2.0, 3.0), Vec3::splat(0.7))];
    let red = gltf_material(&mut scene, RED, Vec3::splat(0.6), 0.4, AlphaMode::Blend);
    let green = scene.add_material(terms(GREEN, Vec3::splat(0.9)));
    let mut tilted = quad(0.0, -0.3);
    for p in &mut tilted.positions {
        p.z += 0.3 * p.x;
    }
    scene.meshes.push(Mesh::new("tilted", tilted, red));
    add(&mut scene, "back", -1.0, -1.0, green);
    let s = RenderSettings {
        shadows: true,
        spp: 4,
        aovs: true,
        ..settings(Backend::RayTrace)
    };
    for t in [Traversal::Plain, Traversal::default()] {
        let one = ray_traced_on(&scene, &s, t, 1);
        let three = ray_traced_on(&scene, &s, t, 3);
        assert_eq!(one.image, three.image, "{}", t.name());
    }
}

/// Against an independent computation: a lit, tilted BLEND quad (point
/// light, diffuse and specular, no shadows) over a lit plane is, where it
/// is seen, a·(the quad drawn opaque) + (1 − a)·(the plane without the
/// quad), and the plane alone elsewhere.
#[test]
fn a_lit_blend_quad_is_the_mix_of_the_opaque_renders() {
    let a = 0.35;
    let mut scene = base_scene();
    scene.ambient = Vec3::splat(0.1);
    scene.lights = vec![Light::point(Vec3::new(-1.0, 1.5, 3.0), Vec3::splat(0.8))];
    let plane = scene.add_material(Material {
        ks: Vec3::splat(0.3),
        shininess: 20.0,
        ..terms(GREEN, Vec3::new(0.2, 0.7, 0.4))
    });
    let inputs = |mode| GltfInputs {
        base_color_factor: Vec4::new(1.0, 1.0, 1.0, a),
        alpha_mode: mode,
        overrides: PhongOverrides {
            ka: Some(RED),
            kd: Some(Vec3::new(0.8, 0.3, 0.1)),
            ks: Some(Vec3::splat(0.5)),
            shininess: Some(30.0),
        },
        ..GltfInputs::default()
    };
    let quad_terms = Material {
        ks: Vec3::splat(0.5),
        shininess: 30.0,
        ..terms(RED, Vec3::new(0.8, 0.3, 0.1))
    };
    let m = scene.add_material_with(
        quad_terms,
        MaterialInputs::Gltf(Box::new(inputs(AlphaMode::Blend))),
    );
    let mut tilted = quad(0.0, -0.4);
    for p in &mut tilted.positions {
        p.z += 0.4 * p.x - 0.2 * p.y;
    }
    scene.meshes.push(Mesh::new("tilted", tilted, m));
    add(&mut scene, "plane", -1.5, -1.0, plane);
    let s = settings(Backend::RayTrace);
    let got = ray_traced(&scene, &s, Traversal::default());
    let mut opaque = scene.clone();
    opaque.material_inputs[m] = MaterialInputs::Gltf(Box::new(inputs(AlphaMode::Opaque)));
    let front = ray_traced(&opaque, &s, Traversal::default());
    let mut bare = scene.clone();
    bare.meshes.retain(|m| m.name != "tilted");
    let back = ray_traced(&bare, &s, Traversal::default());
    let mut seen = 0;
    check("lit mix", &got, 1e-5, |i, j| {
        let k = front.image.index(i, j);
        let (f, b) = (front.image.pixel(i, j), back.image.pixel(i, j));
        if front.image.triangle[k] < 2 {
            seen += 1;
            a * f + (1.0 - a) * b
        } else {
            b
        }
    });
    assert!(
        seen > 100 && seen < (W * H) as usize - 100,
        "{seen} pixels see the quad"
    );
}

/// Thousands of stacked BLEND quads (a = 0.1) over an opaque plane: the
/// ray stops after MAX_BLEND_LAYERS layers and sees the background with
/// what is left, Σ_{i<N} 0.9^i·0.1·red + 0.9^N·blue (N = MAX_BLEND_LAYERS,
/// 32), in a bounded time; a shadow ray through them is blocked, and
/// through N − 1 of them dimmed by 0.9^(N − 1).
#[test]
fn thousands_of_blend_layers_stop_at_the_maximum() {
    assert_eq!(MAX_BLEND_LAYERS, 32, "the docs say 32");
    let n = MAX_BLEND_LAYERS as i32;
    let mut scene = base_scene();
    let red = blend(&mut scene, RED, 0.1);
    let green = scene.add_material(terms(GREEN, Vec3::ZERO));
    for k in 0..3000 {
        add(&mut scene, "layer", -(k as f32) * 1e-3, -1.0, red);
    }
    add(&mut scene, "back", -4.0, -1.0, green);
    let s = RenderSettings {
        background: BLUE,
        ..settings(Backend::RayTrace)
    };
    let want = Vec3::new(1.0 - 0.9f32.powi(n), 0.0, 0.9f32.powi(n));
    check_ray_traced("stack", &scene, &s, |_, _| want);

    for (layers, want) in [(3000, 0.0), (n - 1, 0.9f32.powi(n - 1))] {
        let mut scene = base_scene();
        scene.ambient = Vec3::ZERO;
        scene.lights = vec![Light::directional(Vec3::Z, Vec3::ONE)];
        let floor = scene.add_material(terms(Vec3::ZERO, Vec3::ONE));
        add(&mut scene, "floor", 0.0, -1.0, floor);
        let m = blend(&mut scene, Vec3::ONE, 0.1);
        for k in 0..layers {
            let mut q = quad(0.0, -1.0);
            for p in &mut q.positions {
                p.z = DIST + 1.0 + k as f32 * 1e-3;
            }
            scene.meshes.push(Mesh::new("blocker", q, m));
        }
        let s = RenderSettings {
            shadows: true,
            ..settings(Backend::RayTrace)
        };
        let out = ray_traced(&scene, &s, Traversal::default());
        check(&format!("{layers} blockers"), &out, 1e-5, |_, _| {
            Vec3::splat(want)
        });
    }
}
