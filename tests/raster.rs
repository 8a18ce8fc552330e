//! The rasterizer on its own: the fill rule (meshes of triangles sharing
//! edges cover each pixel once), near-plane and side clipping (camera
//! inside a large triangle fan), the fast tiled path against the plain
//! reference, independence from the thread count and from the region, a
//! known-answer image, and the warnings for what it cannot do.

mod common;

use common::{Agreement, assert_images_close};
use glint::PixelSamples;
use glint::film::{Image, NO_TRIANGLE, Region};
use glint::geometry::Geometry;
use glint::prelude::*;
use glint::primitives;
use glint::progress::NoProgress;
use glint::raster::{self, Rasterizer};
use glint::render::{Engine, render_engine};
use glint::sampling::{hash, unit_f32};
use glint::scene::MeshData;

const BOTH: [Rasterizer; 2] = [Rasterizer::Reference, Rasterizer::Tiled];

/// `region` of `scene` (geometry `g`) by rasterizer `r` with `samples`.
fn raster_by(
    r: Rasterizer,
    scene: &Scene,
    g: &Geometry,
    s: &RenderSettings,
    region: Region,
    samples: PixelSamples,
) -> Rendered {
    let s = RenderSettings {
        raster_samples: samples,
        ..s.clone()
    };
    let engine = Engine::Raster(r);
    render_engine(scene, g, &s, Some(region), &NoProgress, engine).unwrap()
}

/// Camera at z = 1 looking down -z with a 90° field of view: on a
/// `size` × `size` image, world (x, y, 0) lands on window
/// ((x + 1)·size/2, (1 - y)·size/2).
fn flat_camera() -> Camera {
    Camera {
        position: Vec3::new(0.0, 0.0, 1.0),
        target: Vec3::ZERO,
        fov_y: 90.0,
        ..Camera::default()
    }
}

fn window_to_world(wx: f64, wy: f64, size: u32) -> Vec3 {
    let h = size as f64 / 2.0;
    Vec3::new((wx / h - 1.0) as f32, (1.0 - wy / h) as f32, 0.0)
}

fn random(seed: u64, k: u64) -> f64 {
    unit_f32(hash(seed, k, 0, 7)) as f64
}

/// An n×n grid of quads over the window rectangle [lo, hi]², each split
/// along a random diagonal, a random half of the triangles wound the other
/// way, interior vertices moved by `jitter(k) -> (dx, dy)` in pixels.
fn grid_mesh(
    n: u32,
    lo: f64,
    hi: f64,
    size: u32,
    seed: u64,
    jitter: impl Fn(u64) -> (f64, f64),
) -> MeshData {
    let mut positions = Vec::new();
    for r in 0..=n {
        for c in 0..=n {
            let mut wx = lo + (hi - lo) * c as f64 / n as f64;
            let mut wy = lo + (hi - lo) * r as f64 / n as f64;
            if r > 0 && r < n && c > 0 && c < n {
                let (dx, dy) = jitter((r * (n + 1) + c) as u64);
                wx += dx;
                wy += dy;
            }
            positions.push(window_to_world(wx, wy, size));
        }
    }
    let at = |r: u32, c: u32| r * (n + 1) + c;
    let mut triangles = Vec::new();
    for r in 0..n {
        for c in 0..n {
            let (a, b, cc, d) = (at(r, c), at(r, c + 1), at(r + 1, c + 1), at(r + 1, c));
            let k = (r * n + c) as u64;
            let pair = if random(seed, k) < 0.5 {
                [[a, b, cc], [a, cc, d]]
            } else {
                [[a, b, d], [b, cc, d]]
            };
            for (s, mut t) in pair.into_iter().enumerate() {
                if random(seed ^ 1, 2 * k + s as u64) < 0.5 {
                    t.swap(1, 2);
                }
                triangles.push(t);
            }
        }
    }
    MeshData {
        positions,
        normals: None,
        triangles,
    }
}

fn geometry_of(data: MeshData) -> Geometry {
    let mut scene = Scene::default();
    let m = scene.add_material(Material::default());
    scene.meshes.push(Mesh::new("mesh", data, m));
    Geometry::from_scene(&scene)
}

#[test]
fn fill_rule_covers_a_jittered_mesh_exactly_once() {
    // Outer boundary on pixel edges (x, y = 8 and 56): the pixels
    // 8..56 × 8..56 are inside. Interior vertices move up to 0.3 cell.
    let size = 64;
    let data = grid_mesh(16, 8.0, 56.0, size, 3, |k| {
        (
            0.9 * (random(11, k) - 0.5) * 2.0,
            0.9 * (random(12, k) - 0.5) * 2.0,
        )
    });
    let g = geometry_of(data);
    for r in BOTH {
        let counts = raster::coverage_counts(&g, &flat_camera(), size, size, r);
        for j in 0..size {
            for i in 0..size {
                let inside = (8..56).contains(&i) && (8..56).contains(&j);
                let n = counts[(j * size + i) as usize];
                assert_eq!(
                    n, inside as u32,
                    "{r:?}: pixel ({i}, {j}) covered {n} times"
                );
            }
        }
    }
}

#[test]
fn fill_rule_is_top_left_on_edges_and_vertices_through_pixel_centres() {
    // Every vertex on a pixel centre or half-way between two; many edges
    // run exactly through centres. Outer boundary through the centres of
    // columns/rows 8 and 56: top and left edges are in, bottom and right
    // are out, so again exactly 8..56 × 8..56.
    let size = 64;
    let data = grid_mesh(24, 8.5, 56.5, size, 5, |k| {
        let step = |v: f64| ((v * 3.0).floor() - 1.0) * 0.5;
        (step(random(21, k)), step(random(22, k)))
    });
    let g = geometry_of(data);
    for r in BOTH {
        let counts = raster::coverage_counts(&g, &flat_camera(), size, size, r);
        for j in 0..size {
            for i in 0..size {
                let inside = (8..56).contains(&i) && (8..56).contains(&j);
                let n = counts[(j * size + i) as usize];
                assert_eq!(
                    n, inside as u32,
                    "{r:?}: pixel ({i}, {j}) covered {n} times"
                );
            }
        }
    }
}

#[test]
fn fill_rule_holds_under_perspective() {
    // The jittered mesh tilted away from the camera: the silhouette is the
    // projected outer quadrilateral. Pixels farther than 1e-3 px from its
    // sides are covered exactly once inside and never outside.
    let size = 96u32;
    let mut data = grid_mesh(20, 10.0, 86.0, size, 9, |k| {
        (
            0.6 * (random(31, k) - 0.5) * 2.0,
            0.6 * (random(32, k) - 0.5) * 2.0,
        )
    });
    let tilt = Mat4::from_rotation_x(0.9) * Mat4::from_rotation_z(0.2);
    for p in &mut data.positions {
        *p = tilt.transform_point3(*p);
    }
    let cam = Camera {
        position: Vec3::new(0.0, 0.0, 1.6),
        ..flat_camera()
    };
    let corners = [(10.0, 10.0), (86.0, 10.0), (86.0, 86.0), (10.0, 86.0)].map(|(x, y)| {
        let p = tilt.transform_point3(window_to_world(x, y, size));
        let clip = cam.projection_matrix(1.0) * cam.view_matrix() * p.extend(1.0);
        let (nx, ny) = (clip.x as f64 / clip.w as f64, clip.y as f64 / clip.w as f64);
        (
            (nx + 1.0) * 0.5 * size as f64,
            (1.0 - ny) * 0.5 * size as f64,
        )
    });
    let g = geometry_of(data);
    for r in BOTH {
        let counts = raster::coverage_counts(&g, &cam, size, size, r);
        let mut inside_pixels = 0;
        for j in 0..size {
            for i in 0..size {
                let (px, py) = (i as f64 + 0.5, j as f64 + 0.5);
                // Signed distances to the four sides (same sign inside).
                let d: Vec<f64> = (0..4)
                    .map(|k| {
                        let (ax, ay) = corners[k];
                        let (bx, by) = corners[(k + 1) % 4];
                        let len = ((bx - ax).powi(2) + (by - ay).powi(2)).sqrt();
                        ((bx - ax) * (py - ay) - (by - ay) * (px - ax)) / len
                    })
                    .collect();
                if d.iter().any(|v| v.abs() < 1e-3) {
                    continue;
                }
                let inside = d.iter().all(|&v| v > 0.0) || d.iter().all(|&v| v < 0.0);
                inside_pixels += inside as u32;
                let n = counts[(j * size + i) as usize];
                assert_eq!(
                    n, inside as u32,
                    "{r:?}: pixel ({i}, {j}) covered {n} times"
                );
            }
        }
        assert!(inside_pixels > 1000, "{inside_pixels}");
    }
}

#[test]
fn closed_mesh_covers_every_pixel_an_even_number_of_times() {
    // Front and back layers of a closed surface: each pixel is covered 0
    // or 2 times, including along the silhouette, and also where the
    // sphere is cut by the sides of the view (the cut lies on the border).
    for (radius, size) in [(1.0f32, (97u32, 83u32)), (2.2, (90, 70))] {
        let mut scene = Scene::default();
        let m = scene.add_material(Material::default());
        scene.meshes.push(
            Mesh::new("ball", primitives::icosphere(radius, 3), m)
                .with_transform(Mat4::from_rotation_y(0.3) * Mat4::from_rotation_x(0.7)),
        );
        let g = Geometry::from_scene(&scene);
        let cam = Camera {
            position: Vec3::new(0.1, 0.2, 4.0),
            ..Camera::default()
        };
        for r in BOTH {
            let counts = raster::coverage_counts(&g, &cam, size.0, size.1, r);
            let twice = counts.iter().filter(|&&n| n == 2).count();
            assert!(counts.iter().all(|&n| n == 0 || n == 2), "{r:?}: {:?}", {
                let k = counts.iter().position(|&n| n != 0 && n != 2).unwrap();
                (k as u32 % size.0, k as u32 / size.0, counts[k])
            });
            assert!(twice > 1000, "{twice}");
        }
    }
}

/// A disc of `segments` triangles around the centre, radius 30, facing +y.
fn disc(segments: u32) -> MeshData {
    let mut positions = vec![Vec3::ZERO];
    for k in 0..segments {
        let a = std::f32::consts::TAU * k as f32 / segments as f32;
        positions.push(Vec3::new(30.0 * a.cos(), 0.0, -30.0 * a.sin()));
    }
    let triangles = (0..segments)
        .map(|k| [0, 1 + k, 1 + (k + 1) % segments])
        .collect();
    MeshData {
        positions,
        normals: None,
        triangles,
    }
}

/// The camera 0.4 above the disc's centre, looking ahead and down, its
/// near plane beyond the centre vertex: every triangle crosses the near
/// plane (some have corners behind the eye, w < 0) and most cross the
/// sides. With `near` = 0.2 the cut lies below the view; with 0.45 it
/// runs across the bottom of the image.
fn fan_scene(near: f32) -> Scene {
    let mut scene = Scene::default();
    let m = scene.add_material(Material {
        ks: Vec3::splat(0.5),
        shininess: 20.0,
        ..Material::lecture(Vec3::new(0.3, 0.6, 0.4))
    });
    scene.meshes.push(Mesh::new("disc", disc(24), m));
    scene.camera = Camera {
        position: Vec3::new(0.0, 0.4, 0.0),
        target: Vec3::new(0.3, -0.6, -3.0),
        fov_y: 75.0,
        near,
        far: 100.0,
        ..Camera::default()
    };
    scene.lights = vec![
        Light::point(Vec3::new(1.0, 2.0, -4.0), Vec3::splat(0.7)),
        Light::directional(Vec3::new(0.2, 1.0, 0.3), Vec3::splat(0.3)),
    ];
    scene.ambient = Vec3::splat(0.1);
    scene
}

#[test]
fn camera_inside_a_triangle_fan_is_clipped_not_wrapped() {
    for near in [0.2, 0.45] {
        fan(&fan_scene(near));
    }
}

fn fan(scene: &Scene) {
    let scene = scene.clone();
    let (w, h) = (160u32, 120u32);
    let g = Geometry::from_scene(&scene);
    // The centre vertex lies in front of the eye but nearer than `near`.
    let d = (Vec3::ZERO - scene.camera.position).dot(scene.camera.frame().forward);
    assert!(d > 0.0 && d < scene.camera.near, "{d}");
    for model in ShadingModel::ALL {
        let s = RenderSettings {
            width: w,
            height: h,
            shading: model,
            ..RenderSettings::default()
        };
        let rt = glint::render(&scene, &s).unwrap().image;
        let ra = glint::render(
            &scene,
            &RenderSettings {
                backend: Backend::Raster,
                ..s.clone()
            },
        )
        .unwrap()
        .image;
        let rule = Agreement::Interior {
            tolerance: 1e-4,
            max_share: 0.01,
        };
        let name = format!("raster/fan-vs-raytrace-{model}");
        let c = assert_images_close(&name, &rt, &ra, rule);
        println!("fan, {model}: {:?}", c.ids.unwrap());
        // The disc fills the lower part of the view; the sky stays empty.
        let seen = rt.triangle.iter().filter(|&&t| t != NO_TRIANGLE).count();
        assert!(
            seen > (w * h / 4) as usize && seen < (w * h * 9 / 10) as usize,
            "{seen}"
        );
    }
    // No cracks and no double coverage along the clipped shared edges:
    // wherever the ray tracer sees the disc with no background around,
    // the rasterizer covers the pixel exactly once.
    let rt = glint::render(
        &scene,
        &RenderSettings {
            width: w,
            height: h,
            ..RenderSettings::default()
        },
    )
    .unwrap()
    .image;
    for r in BOTH {
        let counts = raster::coverage_counts(&g, &scene.camera, w, h, r);
        assert!(
            counts.iter().all(|&n| n <= 1),
            "{r:?}: a pixel covered twice"
        );
        for j in 1..h - 1 {
            for i in 1..w - 1 {
                let around_disc = (j - 1..=j + 1).all(|y| {
                    (i - 1..=i + 1).all(|x| rt.triangle[(y * w + x) as usize] != NO_TRIANGLE)
                });
                if around_disc {
                    assert_eq!(
                        counts[(j * w + i) as usize],
                        1,
                        "{r:?}: crack at ({i}, {j})"
                    );
                }
            }
        }
    }
}

/// A scene of more than one chunk of triangles and more than one tile,
/// with a near-plane-crossing floor, in all three models.
fn big_scene() -> Scene {
    let mut scene = Scene::default();
    let a = scene.add_material(
        Material::lecture(Vec3::new(0.8, 0.4, 0.2)).with_specular(Vec3::splat(0.5), 40.0),
    );
    let b = scene.add_material(
        Material::lecture(Vec3::new(0.3, 0.5, 0.8)).with_specular(Vec3::splat(0.3), 10.0),
    );
    scene.meshes.push(
        Mesh::new("ball", primitives::icosphere(1.0, 5), a)
            .with_transform(Mat4::from_scale(Vec3::new(1.2, 0.8, 1.0))),
    );
    scene.meshes.push(
        Mesh::new("floor", primitives::plane(30.0, 6), b)
            .with_transform(Mat4::from_translation(Vec3::new(0.0, -0.8, 0.0))),
    );
    scene.camera = Camera {
        position: Vec3::new(0.5, -0.3, 3.0),
        target: Vec3::new(0.0, -0.2, 0.0),
        near: 0.3,
        ..Camera::default()
    };
    scene.lights = vec![
        Light::point(Vec3::new(3.0, 4.0, 5.0), Vec3::splat(0.7)),
        Light::area(
            Vec3::new(-2.0, 3.0, 1.0),
            Vec3::X,
            Vec3::Z,
            9,
            Vec3::splat(0.3),
        ),
    ];
    scene.ambient = Vec3::splat(0.1);
    scene
}

#[test]
fn tiled_rasterizer_equals_the_reference_bit_for_bit() {
    let scene = big_scene();
    let g = Geometry::from_scene(&scene);
    assert!(g.triangle_count() > glint::raster::tiled::CHUNK);
    for model in ShadingModel::ALL {
        let s = RenderSettings {
            width: 200,
            height: 150,
            shading: model,
            backend: Backend::Raster,
            aovs: true,
            ..RenderSettings::default()
        };
        let region = Region::full(s.width, s.height);
        let fast = raster_by(
            Rasterizer::Tiled,
            &scene,
            &g,
            &s,
            region,
            PixelSamples::Centre,
        );
        let plain = raster_by(
            Rasterizer::Reference,
            &scene,
            &g,
            &s,
            region,
            PixelSamples::Centre,
        );
        let name = format!("raster/tiled-vs-reference-{model}");
        assert_images_close(&name, &fast.image, &plain.image, Agreement::Identical);
        assert_eq!(fast.stats.fragments, plain.stats.fragments);
        assert!(fast.stats.fragments > 10_000);
    }
    let fan = fan_scene(0.45);
    let g = Geometry::from_scene(&fan);
    let s = RenderSettings {
        width: 150,
        height: 100,
        backend: Backend::Raster,
        ..RenderSettings::default()
    };
    let region = Region::full(150, 100);
    let fast = raster_by(
        Rasterizer::Tiled,
        &fan,
        &g,
        &s,
        region,
        PixelSamples::Centre,
    );
    let plain = raster_by(
        Rasterizer::Reference,
        &fan,
        &g,
        &s,
        region,
        PixelSamples::Centre,
    );
    assert_images_close(
        "raster/tiled-vs-reference-fan",
        &fast.image,
        &plain.image,
        Agreement::Identical,
    );
}

fn render_in_pool(threads: usize, scene: &Scene, s: &RenderSettings) -> Image {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| glint::render(scene, s).unwrap().image)
}

#[test]
fn thread_count_does_not_change_a_bit() {
    let scene = big_scene();
    for model in [ShadingModel::Gouraud, ShadingModel::Phong] {
        let s = RenderSettings {
            width: 300,
            height: 200,
            shading: model,
            backend: Backend::Raster,
            aovs: true,
            ..RenderSettings::default()
        };
        let one = render_in_pool(1, &scene, &s);
        let two = render_in_pool(2, &scene, &s);
        let three = render_in_pool(3, &scene, &s);
        let same = Agreement::Identical;
        assert_images_close(&format!("raster/threads-2-{model}"), &two, &one, same);
        assert_images_close(&format!("raster/threads-3-{model}"), &three, &one, same);
    }
}

#[test]
fn a_region_is_the_same_pixels_as_the_whole_image() {
    let scene = big_scene();
    let s = RenderSettings {
        width: 210,
        height: 140,
        backend: Backend::Raster,
        aovs: true,
        ..RenderSettings::default()
    };
    let full = glint::render(&scene, &s).unwrap().image;
    let g = Geometry::from_scene(&scene);
    let regions = [
        Region {
            x0: 70,
            x1: 150,
            y0: 33,
            y1: 101,
        },
        Region {
            x0: 0,
            x1: 1,
            y0: 139,
            y1: 140,
        },
        Region {
            x0: 3,
            x1: 210,
            y0: 0,
            y1: 65,
        },
    ];
    for region in regions {
        let part = glint::render_region(&scene, &s, Some(region), &glint::progress::NoProgress)
            .unwrap()
            .image;
        let plain = raster_by(
            Rasterizer::Reference,
            &scene,
            &g,
            &s,
            region,
            PixelSamples::Centre,
        )
        .image;
        let r = region;
        let name = format!("raster/region-{}-{}-{}-{}", r.x0, r.x1, r.y0, r.y1);
        assert_images_close(&name, &part, &plain, Agreement::Identical);
        for y in region.y0..region.y1 {
            for x in region.x0..region.x1 {
                let (a, b) = (full.index(x, y), part.index(x, y));
                assert_eq!(full.rgb[a], part.rgb[b], "({x}, {y})");
                assert_eq!(full.triangle[a], part.triangle[b], "({x}, {y})");
                let (fa, pa) = (full.aovs.as_ref().unwrap(), part.aovs.as_ref().unwrap());
                assert_eq!(fa.depth[a], pa.depth[b]);
                assert_eq!(fa.normal[a], pa.normal[b]);
            }
        }
    }
}

#[test]
fn lit_quad_is_ambient_plus_lambert_everywhere() {
    // A quad facing the camera, one directional light at 60° from its
    // normal: I = ka·ia + kd·id·cos 60° in every model, at every pixel.
    let mut scene = Scene::default();
    let m = scene.add_material(Material {
        name: "m".into(),
        ka: Vec3::new(0.2, 0.4, 0.6),
        kd: Vec3::new(0.9, 0.5, 0.1),
        ks: Vec3::ZERO,
        shininess: 8.0,
    });
    scene.meshes.push(
        Mesh::new("quad", primitives::plane(1.0, 3), m)
            .with_transform(Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2)),
    );
    let dir = Vec3::new(0.0, 3f32.sqrt(), 1.0);
    scene.lights = vec![Light::directional(dir, Vec3::new(0.8, 0.6, 0.4))];
    scene.ambient = Vec3::new(0.3, 0.2, 0.1);
    scene.camera = flat_camera();
    let expected = Vec3::new(0.2, 0.4, 0.6) * Vec3::new(0.3, 0.2, 0.1)
        + Vec3::new(0.9, 0.5, 0.1) * Vec3::new(0.8, 0.6, 0.4) * 0.5;
    for model in ShadingModel::ALL {
        let s = RenderSettings {
            width: 64,
            height: 64,
            shading: model,
            backend: Backend::Raster,
            ..RenderSettings::default()
        };
        let img = glint::render(&scene, &s).unwrap().image;
        // The quad spans window 16..48 in both directions.
        let mut n = 0;
        for y in 0..64 {
            for x in 0..64 {
                let inside = (16..48).contains(&x) && (16..48).contains(&y);
                let k = img.index(x, y);
                assert_eq!(img.triangle[k] != NO_TRIANGLE, inside, "{model} ({x}, {y})");
                if inside {
                    assert!(
                        (img.rgb[k] - expected).abs().max_element() < 1e-6,
                        "{model}: {} vs {expected}",
                        img.rgb[k]
                    );
                    n += 1;
                } else {
                    assert_eq!(img.rgb[k], Vec3::ZERO);
                }
            }
        }
        assert_eq!(n, 32 * 32);
    }
}

#[test]
fn shadows_are_refused_with_a_warning() {
    let scene = fan_scene(0.2);
    let s = RenderSettings {
        width: 40,
        height: 30,
        backend: Backend::Raster,
        shadows: true,
        ..RenderSettings::default()
    };
    let out = glint::render(&scene, &s).unwrap();
    assert_eq!(
        out.warnings,
        vec!["the raster backend has no shadow rays; shadows ignored".to_string()]
    );
    // The image is the plain unshadowed render.
    let plain = glint::render(
        &scene,
        &RenderSettings {
            shadows: false,
            ..s.clone()
        },
    )
    .unwrap();
    assert!(plain.warnings.is_empty());
    assert_images_close(
        "raster/shadows-ignored",
        &out.image,
        &plain.image,
        Agreement::Identical,
    );
}

#[test]
fn supersampling_matches_the_reference_and_the_ray_tracer() {
    // Point and directional lights only: an area light is sampled by the
    // ray tracer and gridded by the rasterizer.
    let mut scene = big_scene();
    scene.lights = vec![
        Light::point(Vec3::new(3.0, 4.0, 5.0), Vec3::splat(0.7)),
        Light::directional(Vec3::new(-1.0, 2.0, 0.5), Vec3::splat(0.3)),
    ];
    let g = Geometry::from_scene(&scene);
    for model in ShadingModel::ALL {
        let s = RenderSettings {
            width: 120,
            height: 90,
            shading: model,
            spp: 4,
            seed: 7,
            backend: Backend::Raster,
            aovs: true,
            ..RenderSettings::default()
        };
        let region = Region::full(s.width, s.height);
        let ss = PixelSamples::RayTracer;
        let fast = raster_by(Rasterizer::Tiled, &scene, &g, &s, region, ss);
        assert!(fast.warnings.is_empty(), "{:?}", fast.warnings);
        let plain = raster_by(Rasterizer::Reference, &scene, &g, &s, region, ss);
        let name = format!("raster/supersampled-tiled-vs-reference-{model}");
        assert_images_close(&name, &fast.image, &plain.image, Agreement::Identical);
        let pool = |n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
                .install(|| raster_by(Rasterizer::Tiled, &scene, &g, &s, region, ss).image)
        };
        let name = format!("raster/supersampled-threads-{model}");
        assert_images_close(&name, &pool(2), &pool(1), Agreement::Identical);
        // The same sample positions as the ray tracer: away from edges
        // the averaged pixels agree as closely as single samples do.
        let rt = glint::render(
            &scene,
            &RenderSettings {
                backend: Backend::RayTrace,
                ..s.clone()
            },
        )
        .unwrap()
        .image;
        let rule = Agreement::Interior {
            tolerance: 1e-4,
            max_share: 0.01,
        };
        let name = format!("raster/supersampled-vs-raytrace-{model}");
        let c = assert_images_close(&name, &fast.image, &rt, rule);
        println!(
            "spp 4, {model}: {:?}, share over 1e-4 {:.4}%",
            c.ids.unwrap(),
            c.share_over() * 100.0
        );
        assert!(c.share_over() < 0.01, "{model}: {}", c.share_over());
        // The backend itself samples pixel centres only, with a warning.
        let backend = glint::render(&scene, &s).unwrap();
        assert!(
            backend.warnings.iter().any(|w| w.contains("spp = 4")),
            "{:?}",
            backend.warnings
        );
        let one = glint::render(
            &scene,
            &RenderSettings {
                spp: 1,
                ..s.clone()
            },
        )
        .unwrap();
        let name = format!("raster/backend-ignores-spp-{model}");
        assert_images_close(&name, &backend.image, &one.image, Agreement::Identical);
        assert_ne!(one.image.rgb, fast.image.rgb);
    }
}

#[test]
fn empty_scene_and_stats() {
    let scene = Scene::default();
    let s = RenderSettings {
        width: 20,
        height: 10,
        background: Vec3::new(0.1, 0.2, 0.3),
        backend: Backend::Raster,
        ..RenderSettings::default()
    };
    let out = glint::render(&scene, &s).unwrap();
    assert!(out.image.rgb.iter().all(|&c| c == Vec3::new(0.1, 0.2, 0.3)));
    assert_eq!(out.stats.fragments, 0);
    let big = big_scene();
    let out = glint::render(
        &big,
        &RenderSettings {
            width: 100,
            height: 80,
            ..s
        },
    )
    .unwrap();
    let shown = out
        .image
        .triangle
        .iter()
        .filter(|&&t| t != NO_TRIANGLE)
        .count();
    assert_eq!(out.stats.fragments, shown as u64);
    assert_eq!(
        out.stats.triangles,
        Geometry::from_scene(&big).triangle_count()
    );
}
