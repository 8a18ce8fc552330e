//! The BVH paths against brute force, and the packet path against the
//! plain one: same triangle, same `t` bits, whatever the builder, the
//! kernel, the thread count or the region; glint's builder on degenerate
//! input (bounded work) and across thread counts (the same tree).

mod common;

use common::{Agreement, assert_images_close, crop};
use glint::camera::Camera;
use glint::film::Region;
use glint::geometry::Geometry;
use glint::primitives::{noisy_icosphere, plane};
use glint::progress::NoProgress;
use glint::raytrace::wide::compact::CompactTree;
use glint::raytrace::{self, BuildQuality, Bvh, RayHitInfo, Simd, Traversal};
use glint::render::{Engine, render_engine};
use glint::sampling;
use glint::scene::{Light, Material, Mesh, MeshData, Scene};
use glint::{Mat4, RenderSettings, ShadingModel, Vec3};

/// A noisy sphere, a plane crossing it and a duplicate of part of the
/// plane (exact ties in `t`, to be resolved to the lower id).
fn scene() -> Scene {
    let mut s = Scene::default();
    let m =
        s.add_material(Material::lecture(Vec3::new(0.7, 0.5, 0.3)).with_specular(Vec3::ONE, 20.0));
    let m2 = s.add_material(Material::lecture(Vec3::new(0.2, 0.6, 0.9)));
    s.meshes
        .push(Mesh::new("ball", noisy_icosphere(1.2, 14, 0.15, 3), m));
    let tilt = Mat4::from_rotation_x(0.6) * Mat4::from_translation(Vec3::new(0.0, -0.2, 0.0));
    s.meshes
        .push(Mesh::new("floor", plane(4.0, 9), m2).with_transform(tilt));
    // The same plane again, later in the id order: every hit on it ties.
    s.meshes
        .push(Mesh::new("floor again", plane(4.0, 9), m).with_transform(tilt));
    s.lights
        .push(Light::point(Vec3::new(2.0, 3.0, 4.0), Vec3::splat(0.8)));
    s.lights.push(Light::area(
        Vec3::new(-2.0, 3.0, 1.0),
        Vec3::new(0.5, 0.0, 0.0),
        Vec3::new(0.0, 0.0, 0.5),
        4,
        Vec3::splat(0.3),
    ));
    s.ambient = Vec3::splat(0.2);
    s
}

fn same(a: Option<RayHitInfo>, b: Option<RayHitInfo>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => {
            a.tri == b.tri && a.t.to_bits() == b.t.to_bits() && a.b1.to_bits() == b.b1.to_bits()
        }
        _ => false,
    }
}

/// glint's builder and the obvhs one it replaced.
const BUILDERS: [BuildQuality; 2] = [BuildQuality::BinnedSah, BuildQuality::Medium];

fn kernels() -> Vec<Simd> {
    [Simd::Portable, Simd::Avx2, Simd::Avx512]
        .into_iter()
        .filter(|s| s.available())
        .collect()
}

#[test]
fn closest_matches_brute_force_on_random_rays() {
    let s = scene();
    let g = Geometry::from_scene(&s);
    for q in BUILDERS {
        closest_and_any_hit_match_brute_force(&g, q);
    }
}

fn closest_and_any_hit_match_brute_force(g: &Geometry, q: BuildQuality) {
    let bvh = Bvh::build(g, q);
    let compact = CompactTree::from_wide(&bvh.wide, &bvh.tris);
    assert_eq!(compact.ids.len(), bvh.tris.len());
    let mut hits = 0;
    for i in 0..3000u64 {
        let u = |d| sampling::unit_f32(sampling::hash(9, i, 0, d)) * 2.0 - 1.0;
        let o = Vec3::new(u(0), u(1), u(2)) * 3.0;
        let d = Vec3::new(u(3), u(4), u(5));
        let d = if i % 3 == 0 { -o + d * 0.3 } else { d };
        let a = bvh.closest(o, d, 1e-3, 100.0);
        let b = Bvh::brute_force(g, o, d, 1e-3, 100.0);
        assert!(same(a, b), "{q:?} ray {i}: {a:?} vs {b:?}");
        let c = compact.closest(g, o, d, 1e-3, 100.0);
        assert!(same(c, b), "{q:?} compact ray {i}: {c:?} vs {b:?}");
        assert_eq!(compact.any_hit(g, o, d, 1e-3, 100.0), b.is_some());
        hits += a.is_some() as u32;
        assert_eq!(
            bvh.any_hit(o, d, 1e-3, 100.0),
            b.is_some(),
            "{q:?} any_hit of ray {i}"
        );
        // A segment ending just before or just after the hit (shadow rays).
        if let Some(h) = b {
            assert!(!bvh.any_hit(o, d, 1e-3, h.t * 0.999), "{q:?} ray {i} short");
            assert!(bvh.any_hit(o, d, 1e-3, h.t * 1.001), "{q:?} ray {i} long");
        }
    }
    assert!(hits > 1000, "{q:?}: only {hits} rays hit");
}

/// Every camera ray of a few cameras, including one inside the sphere
/// (boxes around and behind the eye) and one grazing the plane.
#[test]
fn packets_match_plain_and_brute_force_on_camera_rays() {
    let s = scene();
    let g = Geometry::from_scene(&s);
    for q in BUILDERS {
        camera_rays_agree(&g, q);
    }
}

fn camera_rays_agree(g: &Geometry, q: BuildQuality) {
    let bvh = Bvh::build(g, q);
    let cameras = [
        Camera::default(),
        Camera {
            position: Vec3::new(0.1, 0.05, 0.2),
            target: Vec3::new(1.0, 0.3, -1.0),
            fov_y: 100.0,
            near: 0.01,
            ..Camera::default()
        },
        Camera {
            position: Vec3::new(3.0, 0.2, 2.0),
            target: Vec3::new(0.0, -0.4, 0.0),
            fov_y: 30.0,
            near: 2.5,
            far: 6.0,
            ..Camera::default()
        },
    ];
    let (w, h) = (75u32, 53u32);
    for (ci, cam) in cameras.iter().enumerate() {
        let region = Region::full(w, h);
        let plain = raytrace::primary_hits(&bvh, cam, w, h, region, Traversal::Plain);
        let film = cam.film(w, h);
        let mut hits = 0;
        for (i, &p) in plain.iter().enumerate() {
            let (x, y) = ((i as u32 % w) as f32 + 0.5, (i as u32 / w) as f32 + 0.5);
            let r = film.ray(x, y);
            let b = Bvh::brute_force(g, r.origin, r.dir, film.near(), film.far());
            assert!(
                same(p, b),
                "{q:?} camera {ci} pixel {i}: {p:?} vs brute force {b:?}"
            );
            hits += p.is_some() as u32;
        }
        assert!(hits > 200, "camera {ci}: only {hits} hits");
        for simd in kernels() {
            let fast = raytrace::primary_hits(&bvh, cam, w, h, region, Traversal::Packets(simd));
            for (i, (&p, &f)) in plain.iter().zip(&fast).enumerate() {
                assert!(
                    same(p, f),
                    "{q:?} camera {ci} {simd:?} pixel {i}: {p:?} vs {f:?}"
                );
            }
        }
    }
}

#[test]
fn ties_go_to_the_lower_triangle_id() {
    // Two copies of one triangle: every ray through it must see copy 0,
    // and a third copy in front must win whatever its id.
    let tri = |z: f32| MeshData {
        positions: vec![
            Vec3::new(-1.0, -1.0, z),
            Vec3::new(1.0, -1.0, z),
            Vec3::new(0.0, 1.0, z),
        ],
        normals: None,
        triangles: vec![[0, 1, 2]],
        ..MeshData::default()
    };
    let mut s = Scene::default();
    let m = s.add_material(Material::default());
    for z in [0.0, 0.0, 0.0, 0.5] {
        s.meshes.push(Mesh::new("t", tri(z), m));
    }
    let cam = Camera::default();
    let region = Region::full(16, 16);
    for q in BUILDERS {
        let g = Geometry::from_scene(&s);
        let bvh = Bvh::build(&g, q);
        for t in [Traversal::Plain]
            .into_iter()
            .chain(kernels().into_iter().map(Traversal::Packets))
        {
            let hits = raytrace::primary_hits(&bvh, &cam, 16, 16, region, t);
            assert!(hits.iter().flatten().count() > 20);
            for h in hits.iter().flatten() {
                assert_eq!(h.tri, 3, "{q:?} {t:?}: {h:?}");
            }
        }
    }
    // Without the front copy: the lowest of the three coincident ones.
    s.meshes.pop();
    for q in BUILDERS {
        let g = Geometry::from_scene(&s);
        let bvh = Bvh::build(&g, q);
        for t in [Traversal::Plain]
            .into_iter()
            .chain(kernels().into_iter().map(Traversal::Packets))
        {
            for h in raytrace::primary_hits(&bvh, &cam, 16, 16, region, t)
                .iter()
                .flatten()
            {
                assert_eq!(h.tri, 0, "{q:?} {t:?}: {h:?}");
            }
        }
    }
}

fn settings(spp: u32, shadows: bool, aovs: bool) -> RenderSettings {
    RenderSettings {
        width: 61,
        height: 45,
        spp,
        shadows,
        aovs,
        seed: 5,
        shading: ShadingModel::Phong,
        background: Vec3::new(0.1, 0.0, 0.2),
        ..RenderSettings::default()
    }
}

fn render(
    s: &Scene,
    bvh: &Bvh,
    g: &Geometry,
    st: &RenderSettings,
    r: Region,
    t: Traversal,
    threads: usize,
) -> glint::Rendered {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| {
            let engine = Engine::RayTrace {
                bvh: Some(bvh),
                traversal: t,
            };
            render_engine(s, g, st, Some(r), &NoProgress, engine).unwrap()
        })
}

#[test]
fn images_agree_across_paths_threads_regions_and_spp() {
    let s = scene();
    let g = Geometry::from_scene(&s);
    let bvh = Bvh::build(&g, BuildQuality::default());
    for (spp, shadows, aovs) in [(1, false, false), (4, true, true), (3, false, true)] {
        let st = settings(spp, shadows, aovs);
        let full = Region::full(st.width, st.height);
        let plain = render(&s, &bvh, &g, &st, full, Traversal::Plain, 1);
        assert!(
            plain
                .image
                .triangle
                .iter()
                .filter(|&&t| t != u32::MAX)
                .count()
                > 500
        );
        if shadows {
            assert!(plain.stats.shadow_rays > 0);
        }
        for simd in kernels() {
            for threads in [1, 2] {
                let fast = render(&s, &bvh, &g, &st, full, Traversal::Packets(simd), threads);
                let name = format!("bvh/packets-spp{spp}-{}-{threads}threads", simd.name());
                assert_images_close(&name, &fast.image, &plain.image, Agreement::Identical);
                assert_eq!(fast.stats.shadow_rays, plain.stats.shadow_rays);
            }
        }
        // A region not aligned to packets or bands.
        let r = Region {
            x0: 13,
            x1: 50,
            y0: 7,
            y1: 40,
        };
        for t in [Traversal::Plain, Traversal::default()] {
            let part = render(&s, &bvh, &g, &st, r, t, 2);
            let name = format!("bvh/region-spp{spp}-{}", t.name());
            let whole = crop(&plain.image, r);
            assert_images_close(&name, &part.image, &whole, Agreement::Identical);
        }
    }
}

#[test]
fn the_default_render_uses_packets_and_agrees_with_brute_force_ids() {
    let s = scene();
    let st = settings(1, false, false);
    let out = glint::render(&s, &st).unwrap();
    let g = Geometry::from_scene(&s);
    let film = s.camera.film(st.width, st.height);
    for y in 0..st.height {
        for x in 0..st.width {
            let r = film.ray(x as f32 + 0.5, y as f32 + 0.5);
            let b = Bvh::brute_force(&g, r.origin, r.dir, film.near(), film.far());
            assert_eq!(
                out.image.triangle[out.image.index(x, y)],
                b.map_or(u32::MAX, |h| h.tri)
            );
        }
    }
}

#[test]
fn empty_and_tiny_scenes() {
    let mut s = Scene::default();
    let g = Geometry::from_scene(&s);
    for q in BUILDERS {
        let bvh = Bvh::build(&g, q);
        for t in [Traversal::Plain, Traversal::default()] {
            let h = raytrace::primary_hits(&bvh, &s.camera, 9, 9, Region::full(9, 9), t);
            assert!(h.iter().all(Option::is_none));
        }
        assert!(!bvh.any_hit(Vec3::ZERO, Vec3::X, 0.0, 10.0));
    }
    let m = s.add_material(Material::default());
    s.meshes.push(
        Mesh::new("t", plane(1.0, 1).clone(), m).with_transform(Mat4::from_rotation_x(1.5707964)),
    );
    let g = Geometry::from_scene(&s);
    let bvh = Bvh::build(&g, BuildQuality::default());
    let plain = raytrace::primary_hits(&bvh, &s.camera, 9, 9, Region::full(9, 9), Traversal::Plain);
    assert!(plain.iter().flatten().count() > 0);
    for simd in kernels() {
        let fast = raytrace::primary_hits(
            &bvh,
            &s.camera,
            9,
            9,
            Region::full(9, 9),
            Traversal::Packets(simd),
        );
        assert!(plain.iter().zip(&fast).all(|(&a, &b)| same(a, b)));
    }
}

/// `copies` copies of `mesh` at the same place, as one scene.
fn copies(mesh: MeshData, copies: usize) -> Geometry {
    let mut s = Scene::default();
    let m = s.add_material(Material::default());
    let n = mesh.positions.len() as u32;
    let mut all = MeshData {
        positions: Vec::new(),
        normals: None,
        triangles: Vec::new(),
        ..MeshData::default()
    };
    for c in 0..copies as u32 {
        all.positions.extend_from_slice(&mesh.positions);
        all.triangles
            .extend(mesh.triangles.iter().map(|t| t.map(|v| v + c * n)));
    }
    s.meshes.push(Mesh::new("copies", all, m));
    Geometry::from_scene(&s)
}

/// Issue 15: coincident triangles made the obvhs build quadratic (20,000
/// copies took 14–24 s). glint's builder halves ranges whose centroids
/// coincide, so its work stays within a small multiple of n·log2(n); the
/// bound is on counted work and tree size, not on time.
#[test]
fn coincident_triangles_build_in_n_log_n() {
    let tri = MeshData {
        positions: vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        normals: None,
        triangles: vec![[0, 1, 2]],
        ..MeshData::default()
    };
    let cube = glint::primitives::cube(1.0);
    for (name, g) in [
        ("65536 triangles", copies(tri, 65_536)),
        ("10000 cubes", copies(cube, 10_000)),
    ] {
        let n = g.triangle_count();
        let bvh = Bvh::build(&g, BuildQuality::BinnedSah);
        let k = bvh.report.counters.expect("glint's builder counts");
        let log_n = (n as f64).log2().ceil() as u64;
        assert!(
            k.work <= 4 * n as u64 * log_n,
            "{name}: work {} over 4·n·log2(n) = {}",
            k.work,
            4 * n as u64 * log_n
        );
        assert!(
            k.max_depth as u64 <= log_n + 8,
            "{name}: depth {}",
            k.max_depth
        );
        let st = bvh.stats();
        assert_eq!(st.leaf_tris, n, "{name}: every triangle in one leaf");
        assert!(st.nodes <= n / 4, "{name}: {} nodes", st.nodes);
        assert!(k.halvings > 0, "{name}: the fallback was not taken");
        // Still correct: the lowest id of the front-most copies.
        for (o, d) in [
            (Vec3::new(0.1, 0.0, 3.0), Vec3::new(0.0, 0.0, -1.0)),
            (Vec3::new(0.2, -0.1, -3.0), Vec3::new(0.01, 0.02, 1.0)),
            (Vec3::new(3.0, 0.1, 0.2), Vec3::new(-1.0, 0.0, 0.0)),
        ] {
            let a = bvh.closest(o, d, 0.0, 100.0);
            let b = Bvh::brute_force(&g, o, d, 0.0, 100.0);
            assert!(same(a, b), "{name}: {a:?} vs {b:?}");
            let compact = CompactTree::from_wide(&bvh.wide, &bvh.tris);
            let c = compact.closest(&g, o, d, 0.0, 100.0);
            assert!(same(c, b), "{name} compact: {c:?} vs {b:?}");
            assert_eq!(bvh.any_hit(o, d, 0.0, 100.0), b.is_some());
        }
    }
}

/// The bytes of a wide tree and its triangle order, for comparisons.
fn tree_bytes(bvh: &Bvh) -> (Vec<u32>, Vec<u32>) {
    let mut v = Vec::new();
    for n in &bvh.wide {
        for a in [&n.min_x, &n.min_y, &n.min_z, &n.max_x, &n.max_y, &n.max_z] {
            v.extend(a.iter().map(|x| x.to_bits()));
        }
        v.extend_from_slice(&n.child);
        v.extend_from_slice(&n.count);
    }
    (v, bvh.tris.iter().map(|t| t.id).collect())
}

/// A mesh large enough for the parallel paths (parallel bounds, the
/// parallel partition of the root's range, subtrees), built on 1, 2 and
/// 3 threads: the same tree.
#[test]
fn the_tree_is_the_same_for_any_thread_count() {
    let mut s = Scene::default();
    let m = s.add_material(Material::default());
    s.meshes.push(Mesh::new(
        "ball",
        noisy_icosphere(1.0, glint::primitives::frequency_for(150_000), 0.1, 7),
        m,
    ));
    let g = Geometry::from_scene(&s);
    assert!(g.triangle_count() > 140_000);
    let build = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| Bvh::build(&g, BuildQuality::BinnedSah))
    };
    let one = build(1);
    let reference = tree_bytes(&one);
    assert_eq!(one.stats().leaf_tris, g.triangle_count());
    for threads in [2, 3] {
        let other = build(threads);
        assert!(
            tree_bytes(&other) == reference,
            "{threads} threads built another tree"
        );
        assert_eq!(other.report.counters, one.report.counters);
    }
}
