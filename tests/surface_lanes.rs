//! The shading pass's Phong stages in lanes (the surfaces made straight
//! into the lanes, eight records at a time: `PhongLanes::load_hits`)
//! against each record alone through the scalar path — `Shader::surface`
//! with every need, then `Shader::colour` — bit for bit, pixel sum by
//! pixel sum.
//!
//! The records cover what the lanes must get right: several materials
//! within one run of eight (and runs of one material), misses between
//! hits, barycentrics inside and outside their triangle, a blended normal
//! that cancels to zero (normalize-or-zero's other branch), a perspective
//! eye and an orthographic viewer, every light kind with grid and
//! jittered area points (the sample keys), and shadows from an occluder
//! that batches its queries and whose answer depends on every bit of
//! them. The scalar path is the oracle: the equation's own values are
//! checked by tests/known_answers.rs and the GL oracle.

use glam::Vec3;
use glint::camera::{Camera, Projection, SamplePattern};
use glint::film::PixelSum;
use glint::geometry::Geometry;
use glint::pass::{BATCH, Batch, ShadingPass};
use glint::sampling;
use glint::scene::{Light, Material, Mesh, MeshData, Scene, primitives};
use glint::settings::{AreaSampling, ShadingModel};
use glint::shading::{Lighting, Needs, NoShadows, Occluder, SampleKey, Shader, Surface};
use glint::vis::SampleHit;

/// Blocks a query when a hash of its bits says so (about one in three),
/// and answers a batch of them at once.
struct Hashed;

impl Occluder for Hashed {
    fn occluded(&self, p: Vec3, ng: Vec3, dir: Vec3, max_t: f32) -> bool {
        let mut h = 0u64;
        for x in [p.x, p.y, p.z, ng.x, ng.y, ng.z, dir.x, dir.y, dir.z, max_t] {
            h = sampling::mix64(h ^ x.to_bits() as u64);
        }
        h.is_multiple_of(3)
    }
    fn batches(&self) -> bool {
        true
    }
}

/// Three materials (one without a highlight) on an icosphere, a shifted
/// icosphere and a quad whose vertex normals cancel along an edge.
fn scene(camera: Camera) -> Scene {
    let mut s = Scene::default();
    let a = s.add_material(
        Material::lecture(Vec3::new(0.8, 0.4, 0.2)).with_specular(Vec3::splat(0.5), 40.0),
    );
    let b = s.add_material(Material::lecture(Vec3::new(0.1, 0.7, 0.3)));
    let c = s.add_material(
        Material::lecture(Vec3::new(0.3, 0.3, 0.9)).with_specular(Vec3::new(0.9, 0.2, 0.4), 7.5),
    );
    s.meshes
        .push(Mesh::new("ball", primitives::icosphere(1.0, 1), a));
    let mut other = Mesh::new("other", primitives::icosphere(0.5, 1), b);
    other.transform = glam::Mat4::from_translation(Vec3::new(1.2, 0.3, -0.5));
    s.meshes.push(other);
    let quad = MeshData {
        positions: vec![
            Vec3::new(-1.0, -1.0, 1.5),
            Vec3::new(1.0, -1.0, 1.5),
            Vec3::new(1.0, 1.0, 1.5),
            Vec3::new(-1.0, 1.0, 1.5),
        ],
        normals: Some(vec![Vec3::Z, -Vec3::Z, Vec3::Y, -Vec3::Y]),
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        ..MeshData::default()
    };
    s.meshes.push(Mesh::new("quad", quad, c));
    let mut attenuated = Light::point(Vec3::new(-1.0, 2.5, 1.0), Vec3::new(0.9, 0.7, 0.5));
    attenuated.attenuation = Some([1.0, 0.3, 0.05]);
    s.lights = vec![
        Light::point(Vec3::new(2.0, 3.0, 4.0), Vec3::splat(0.6)),
        attenuated,
        Light::directional(Vec3::new(0.3, 0.6, -1.0).normalize(), Vec3::splat(0.3)),
        Light::spot(
            Vec3::new(0.0, 3.0, 0.0),
            Vec3::new(0.5, 0.0, 0.2),
            20.0,
            45.0,
            Vec3::ONE,
        ),
        Light::area(
            Vec3::new(-2.0, 4.0, 2.0),
            Vec3::X * 1.5,
            Vec3::Z * 1.5,
            6,
            Vec3::splat(0.8),
        ),
    ];
    s.ambient = Vec3::splat(0.1);
    s.camera = camera;
    s
}

/// 9 batches' worth of records over a 24×24 film at 2 spp: hits on
/// hashed triangles with hashed barycentrics (some outside the triangle),
/// every seventh a miss; runs of 16 records on one triangle of the
/// quad's cancelling edge or of one material; in pixel-and-sample order.
fn records(
    g: &Geometry,
    film: &glint::camera::FilmMap,
    pattern: SamplePattern,
) -> Vec<(u32, SampleHit)> {
    let tris = g.triangle_count() as u64;
    let quad = tris as u32 - 2;
    let mut out = Vec::new();
    for y in 0..24u32 {
        for x in 0..24u32 {
            for k in 0..pattern.spp {
                let at = film.sample(x, y, k, pattern);
                let n = ((y * 24 + x) * pattern.spp + k) as u64;
                let h = sampling::mix64(n ^ 0x5eed);
                let unit = |s: u32| (h >> s & 0xffff) as f32 / 65536.0;
                let hit = if n % 7 == 3 {
                    SampleHit::miss(at)
                } else if (n / 16) % 9 == 4 {
                    // The quad's edge 0–1 at its midpoint: normals Z and −Z cancel.
                    SampleHit::on(at, quad, 0.5, 0.0, 2.0)
                } else if (n / 16) % 9 == 6 {
                    // A run on the first sphere (one material).
                    SampleHit::on(at, (h % 80) as u32, unit(16), unit(32) * 0.5, 2.5)
                } else {
                    let (b1, b2) = (unit(16) * 1.2 - 0.1, unit(32) * 1.2 - 0.1);
                    SampleHit::on(at, (h % tris) as u32, b1, b2, 1.0 + unit(48))
                };
                out.push((y * 24 + x, hit));
            }
        }
    }
    assert!(out.len() >= 9 * BATCH);
    out
}

fn lanes_match_scalar<O: Occluder>(camera: Camera, sampling: AreaSampling, shadows: bool, occ: &O) {
    let s = scene(camera);
    let g = Geometry::from_scene(&s);
    let film = s.camera.film(24, 24);
    let pattern = SamplePattern::new(2, 5);
    let lighting = Lighting {
        lights: &s.lights,
        ambient: s.ambient,
        viewer: s.camera.viewer(),
        sampling,
        seed: 5,
    };
    let shader = Shader::new(&g, &s.materials, lighting, ShadingModel::Phong, shadows);
    let background = Vec3::new(0.2, 0.1, 0.3);
    let recs = records(&g, &film, pattern);
    let mut want = vec![PixelSum::EMPTY; 24 * 24];
    let all = Needs {
        point: true,
        normal: true,
        view: true,
        terms: true,
    };
    let mut zero_normals = 0;
    for (slot, hit) in &recs {
        let sum = &mut want[*slot as usize];
        if !hit.is_hit() {
            sum.add_background(background);
            continue;
        }
        let mut surface = Surface::ZERO;
        shader.surface(hit, all, &mut surface);
        zero_normals += (surface.point.n == Vec3::ZERO) as u32;
        let key = SampleKey::pixel(film.pixel_number(hit.at.x, hit.at.y), hit.at.index, 2);
        let c = shader.colour(hit, &surface, key, occ);
        sum.add(hit.at.index, c, hit.tri, hit.depth, None);
    }
    assert!(zero_normals > 0, "no record's normal cancelled");
    let pass = ShadingPass::new(shader, film, pattern, background, false);
    let mut got = vec![PixelSum::EMPTY; 24 * 24];
    let mut batch = Batch::new();
    for (slot, hit) in &recs {
        batch.push(*slot, *hit);
        if batch.is_full() {
            pass.shade(&mut batch, occ, &mut got);
        }
    }
    pass.shade(&mut batch, occ, &mut got);
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(g, w, "pixel {i}: {sampling:?}, shadows {shadows}");
    }
}

fn perspective() -> Camera {
    Camera {
        position: Vec3::new(0.3, 0.5, 4.0),
        ..Camera::default()
    }
}

fn orthographic() -> Camera {
    Camera {
        position: Vec3::new(0.3, 0.5, 4.0),
        projection: Projection::Orthographic { height: 3.0 },
        ..Camera::default()
    }
}

#[test]
fn lanes_stages_are_each_record_alone_without_shadows() {
    for camera in [perspective(), orthographic()] {
        for sampling in [AreaSampling::Grid, AreaSampling::Jittered] {
            lanes_match_scalar(camera, sampling, false, &NoShadows);
        }
    }
}

#[test]
fn lanes_stages_are_each_record_alone_with_batched_shadows() {
    for camera in [perspective(), orthographic()] {
        for sampling in [AreaSampling::Grid, AreaSampling::Jittered] {
            lanes_match_scalar(camera, sampling, true, &Hashed);
        }
    }
}
