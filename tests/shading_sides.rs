//! Flat and Gouraud where the lighting of a face or vertex depends on more
//! than the vertex: a `doubleSided` face seen from its back (textures.md
//! "Alpha, sides") lit and shadowed from that side, and a Gouraud vertex
//! shared by triangles of different materials (each lit with its own, as
//! GL lights each draw's vertices). Every expected pixel is computed here
//! by hand, in both backends. (W = 2·H: no pixel centre lies on a quad's
//! diagonal.)

use glam::{Vec2, Vec3};
use glint::geometry::Geometry;
use glint::prelude::*;
use glint::progress::NoProgress;
use glint::raster::Rasterizer;
use glint::raytrace::Traversal;
use glint::render::{Engine, render_engine};
use glint::scene::{GltfInputs, MaterialInputs};
use glint::settings::TextureFilter;

const W: u32 = 48;
const H: u32 = 24;
const DIST: f32 = 4.0;
const FOV: f32 = 30.0;

/// The half extents of the view at distance DIST.
fn half() -> (f32, f32) {
    let hy = DIST * (FOV.to_radians() / 2.0).tan();
    (hy * W as f32 / H as f32, hy)
}

/// A quad at depth 0 facing +z (counter-clockwise seen from +z), `k`
/// times the view's extents at distance DIST.
fn quad(k: f32) -> MeshData {
    let (hx, hy) = half();
    let (hx, hy) = (hx * k, hy * k);
    MeshData {
        positions: vec![
            Vec3::new(-hx, hy, 0.0),
            Vec3::new(-hx, -hy, 0.0),
            Vec3::new(hx, -hy, 0.0),
            Vec3::new(hx, hy, 0.0),
        ],
        normals: Some(vec![Vec3::Z; 4]),
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        ..MeshData::default()
    }
}

fn camera(scene: &mut Scene, z: f32) {
    scene.camera.position = Vec3::new(0.0, 0.0, z);
    scene.camera.target = Vec3::ZERO;
    scene.camera.up = Vec3::Y;
    scene.camera.fov_y = FOV;
}

/// Every engine: both traversals of the ray tracer, both rasterizers.
fn engines() -> [(&'static str, Engine<'static>); 4] {
    [
        (
            "ray tracer, plain",
            Engine::RayTrace {
                bvh: None,
                traversal: Traversal::Plain,
            },
        ),
        ("ray tracer, packets", Engine::of(Backend::RayTrace)),
        ("raster, tiled", Engine::Raster(Rasterizer::Tiled)),
        ("raster, reference", Engine::Raster(Rasterizer::Reference)),
    ]
}

const IA: Vec3 = Vec3::new(0.1, 0.2, 0.3);
const BACK: Vec3 = Vec3::new(0.5, 0.6, 0.7);
const FRONT: Vec3 = Vec3::new(0.9, 0.2, 0.4);
const FACTOR: Vec3 = Vec3::new(0.8, 0.5, 0.3);

/// The quad, `doubleSided`, seen from behind (camera at −z): a directional
/// light on the camera's side (toward −z, diffuse BACK) and one on the
/// front side (toward +z, diffuse FRONT), both without specular; an
/// opaque square at z = −10, behind the camera, shadows |x|, |y| < 0.5 of
/// the quad from the back light.
fn back_scene() -> Scene {
    let mut scene = Scene::default();
    camera(&mut scene, -DIST);
    scene.ambient = IA;
    scene.lights = vec![
        Light {
            specular: Vec3::ZERO,
            ..Light::directional(-Vec3::Z, BACK)
        },
        Light {
            specular: Vec3::ZERO,
            ..Light::directional(Vec3::Z, FRONT)
        },
    ];
    let inputs = GltfInputs {
        base_color_factor: FACTOR.extend(1.0),
        metallic_factor: 0.0,
        double_sided: true,
        ..GltfInputs::default()
    };
    // The loader's constant terms: c, c, F0 = 0.04, s = 1 (roughness 1).
    let constant = Material {
        name: "two-sided".into(),
        ka: FACTOR,
        kd: FACTOR,
        ks: Vec3::splat(0.04),
        shininess: 1.0,
    };
    let m = scene.add_material_with(constant, MaterialInputs::Gltf(Box::new(inputs)));
    scene.meshes.push(Mesh::new("quad", quad(1.5), m));
    let blocker = scene.add_material(Material::lecture(Vec3::ONE));
    let mut square = quad(1.0);
    let (hx, hy) = half();
    for p in &mut square.positions {
        *p = Vec3::new(p.x * 0.5 / hx, p.y * 0.5 / hy, -10.0);
    }
    scene.meshes.push(Mesh::new("blocker", square, blocker));
    scene
}

/// A face turned away lights with its normal negated: N = −z, so the back
/// light gives N·L = 1 and the front one nothing; Ks·Is is 0. Every model
/// gives Ka·Ia + Kd·BACK where the back light is seen (with shadows: no
/// self-shadowing of the face turned away) and Ka·Ia in the blocker's
/// shadow; the normal AOV is −z. The rasterizer has no shadows.
#[test]
fn a_double_sided_face_seen_from_behind_lights_and_shadows_from_that_side() {
    let scene = back_scene();
    let g = Geometry::from_scene(&scene);
    let lit = FACTOR * IA + FACTOR * BACK;
    let dark = FACTOR * IA;
    let film = scene.camera.film(W, H);
    let mut shadowed = 0;
    for model in ShadingModel::ALL {
        for (name, engine) in engines() {
            let raster = matches!(engine, Engine::Raster(_));
            let settings = RenderSettings {
                width: W,
                height: H,
                shading: model,
                shadows: true,
                aovs: true,
                texture_filter: TextureFilter::Bilinear,
                ..RenderSettings::default()
            };
            let out = render_engine(&scene, &g, &settings, None, &NoProgress, engine).unwrap();
            let aovs = out.image.aovs.as_ref().unwrap();
            for (i, j) in (0..H).flat_map(|j| (0..W).map(move |i| (i, j))) {
                let ray = film.ray(i as f32 + 0.5, j as f32 + 0.5);
                let p = ray.origin + ray.dir * (-ray.origin.z / ray.dir.z);
                let inside = p.x.abs().max(p.y.abs());
                if (inside - 0.5).abs() < 0.1 {
                    continue; // the shadow's edge
                }
                let want = match inside < 0.5 && !raster {
                    true => dark,
                    false => lit,
                };
                shadowed += usize::from(inside < 0.5 && !raster);
                let got = out.image.pixel(i, j);
                assert!(
                    (got - want).abs().max_element() <= 2e-5,
                    "{model:?} {name}: pixel ({i}, {j}) at {p} is {got}, want {want}"
                );
                let n = aovs.normal[(j * W + i) as usize];
                assert!(
                    (n + Vec3::Z).abs().max_element() <= 1e-6,
                    "{model:?} {name}: normal AOV ({i}, {j}) is {n}"
                );
            }
        }
    }
    assert!(shadowed > 3 * 2 * 20, "{shadowed} shadowed pixels checked");
}

/// A directional light along +z over a quad facing +z, seen from +z:
/// N·L = 1 at every vertex, R = +z and R·V = V.z.
const ID: Vec3 = Vec3::new(0.6, 0.5, 0.4);
const IS: Vec3 = Vec3::new(0.7, 0.8, 0.9);

fn material(name: &str, kd: Vec3, ks: f32, shininess: f32) -> Material {
    Material {
        name: name.into(),
        ka: kd * 0.5,
        kd,
        ks: Vec3::splat(ks),
        shininess,
    }
}

/// Gouraud's vertex colour of `m` at `p`.
fn vertex_colour(m: &Material, p: Vec3) -> Vec3 {
    let rv = (Vec3::new(0.0, 0.0, DIST) - p).normalize().z;
    m.ka * IA + m.kd * ID + m.ks * IS * rv.powf(m.shininess)
}

/// One quad whose two triangles share the diagonal's vertices TL and BR
/// but have different materials (a [`Geometry`] made here: a scene's
/// meshes never share vertices). GL draws the two materials as two draws
/// over the same vertex buffer, so each triangle blends its corners lit
/// with its own material. Before, the shared vertices took the last
/// triangle's material, and the first triangle blended the second's
/// colours at two of its corners.
#[test]
fn gouraud_lights_a_vertex_shared_across_materials_once_per_material() {
    let mut scene = Scene::default();
    camera(&mut scene, DIST);
    scene.ambient = IA;
    scene.lights = vec![Light {
        specular: IS,
        ..Light::directional(Vec3::Z, ID)
    }];
    let mats = [
        material("red", Vec3::new(0.9, 0.2, 0.1), 0.5, 4.0),
        material("blue", Vec3::new(0.1, 0.3, 0.8), 0.2, 16.0),
    ];
    let a = scene.add_material(mats[0].clone());
    let b = scene.add_material(mats[1].clone());
    scene.meshes.push(Mesh::new("quad", quad(1.0), a));
    let mut g = Geometry::from_scene(&scene);
    g.materials = vec![a as u32, b as u32];
    let p = quad(1.0).positions;
    let want = |(i, j): (u32, u32)| {
        let f = Vec2::new((i as f32 + 0.5) / W as f32, (j as f32 + 0.5) / H as f32);
        // (TL, BL, BR) below the TL–BR diagonal, (TL, BR, TR) above it.
        let (m, k, w) = match f.y > f.x {
            true => (0, [0, 1, 2], [1.0 - f.y, f.y - f.x, f.x]),
            false => (1, [0, 2, 3], [1.0 - f.x, f.y, f.x - f.y]),
        };
        (0..3)
            .map(|n| vertex_colour(&mats[m], p[k[n]]) * w[n])
            .sum::<Vec3>()
    };
    // The two materials' colours at a shared vertex differ widely.
    assert!((vertex_colour(&mats[0], p[0]) - vertex_colour(&mats[1], p[0])).max_element() > 0.3);
    for shadows in [false, true] {
        for (name, engine) in engines() {
            let settings = RenderSettings {
                width: W,
                height: H,
                shading: ShadingModel::Gouraud,
                shadows,
                ..RenderSettings::default()
            };
            let out = render_engine(&scene, &g, &settings, None, &NoProgress, engine).unwrap();
            for (i, j) in (0..H).flat_map(|j| (0..W).map(move |i| (i, j))) {
                let (got, w) = (out.image.pixel(i, j), want((i, j)));
                assert!(
                    (got - w).abs().max_element() <= 2e-5,
                    "{name}, shadows {shadows}: pixel ({i}, {j}) is {got}, want {w}"
                );
            }
        }
    }
}

/// The same through the glTF loader: two primitives with different
/// materials over the same accessors are two meshes with their own
/// vertices, each lit with its own material (here one triangle each).
#[test]
fn two_gltf_primitives_over_one_accessor_light_by_their_own_materials() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("shading-sides");
    std::fs::create_dir_all(&dir).unwrap();
    let (hx, hy) = half();
    let p = quad(1.0).positions;
    let mut bin: Vec<u8> = p
        .iter()
        .flat_map(|v| v.to_array())
        .flat_map(f32::to_le_bytes)
        .collect();
    bin.extend(
        [0.0f32, 0.0, 1.0]
            .repeat(4)
            .iter()
            .flat_map(|f| f.to_le_bytes()),
    );
    bin.extend([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()));
    std::fs::write(dir.join("q.bin"), &bin).unwrap();
    let material = |rgb: Vec3| {
        serde_json::json!({"pbrMetallicRoughness": {"baseColorFactor": [rgb.x, rgb.y, rgb.z, 1.0],
            "metallicFactor": 0.0, "roughnessFactor": 1.0}})
    };
    let (red, blue) = (Vec3::new(0.9, 0.2, 0.1), Vec3::new(0.1, 0.3, 0.8));
    let gltf = serde_json::json!({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [
            {"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0},
            {"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 3, "material": 1}]}],
        "materials": [material(red), material(blue)],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [-hx, -hy, 0.0], "max": [hx, hy, 0.0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5123, "count": 3, "type": "SCALAR"},
            {"bufferView": 2, "byteOffset": 6, "componentType": 5123, "count": 3, "type": "SCALAR"}],
        "bufferViews": [
            {"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 48},
            {"buffer": 0, "byteOffset": 96, "byteLength": 12}],
        "buffers": [{"uri": "q.bin", "byteLength": bin.len()}]
    });
    std::fs::write(dir.join("q.gltf"), gltf.to_string()).unwrap();
    let loaded = glint::scene::load(
        &dir.join("q.gltf"),
        glint::scene::toml::LoadOptions::default(),
    )
    .unwrap();
    let mut scene = loaded.scene;
    camera(&mut scene, DIST);
    scene.ambient = IA;
    scene.lights = vec![Light {
        specular: IS,
        ..Light::directional(Vec3::Z, ID)
    }];
    assert_eq!(scene.meshes.len(), 2);
    // glTF's terms with metallic 0, roughness 1: Ka = Kd = c, Ks = 0.04, s = 1.
    let lit = |c: Vec3, p: Vec3| {
        let rv = (Vec3::new(0.0, 0.0, DIST) - p).normalize().z;
        c * IA + c * ID + 0.04 * IS * rv
    };
    let g = Geometry::from_scene(&scene);
    for (name, engine) in engines() {
        let settings = RenderSettings {
            width: W,
            height: H,
            shading: ShadingModel::Gouraud,
            ..RenderSettings::default()
        };
        let out = render_engine(&scene, &g, &settings, None, &NoProgress, engine).unwrap();
        for (i, j) in (0..H).flat_map(|j| (0..W).map(move |i| (i, j))) {
            let f = Vec2::new((i as f32 + 0.5) / W as f32, (j as f32 + 0.5) / H as f32);
            let (c, k, w) = match f.y > f.x {
                true => (red, [0, 1, 2], [1.0 - f.y, f.y - f.x, f.x]),
                false => (blue, [0, 2, 3], [1.0 - f.x, f.y, f.x - f.y]),
            };
            let want: Vec3 = (0..3).map(|n| lit(c, p[k[n]]) * w[n]).sum();
            let got = out.image.pixel(i, j);
            assert!(
                (got - want).abs().max_element() <= 2e-5,
                "{name}: pixel ({i}, {j}) is {got}, want {want}"
            );
        }
    }
}
