//! Known answers for spot lights and the orthographic camera
//! (scene-format.md, "Added keys"): the cone factor at hand-computed
//! angles, an orthographic camera's ray and raster projection of known
//! points, whole images of both backends against values computed by hand
//! and against the f64 reference (tests/common), and the scene file's
//! errors for bad keys.

mod common;

use common::*;
use glam::{DVec3, Vec3, Vec4};
use glint::camera::Projection;
use glint::prelude::*;
use glint::primitives;
use glint::shading::lights::spot_factor;

const BACKENDS: [Backend; 2] = [Backend::RayTrace, Backend::Raster];

fn render_with(scene: &Scene, mut s: RenderSettings, backend: Backend) -> Image {
    s.backend = backend;
    glint::render(scene, &s).expect("render").image
}

fn cosd(deg: f64) -> f32 {
    deg.to_radians().cos() as f32
}

#[test]
fn spot_factor_on_the_axis_inside_between_and_outside_the_cones() {
    // inner 20°, outer 30°, axis straight down.
    let (ci, co) = (cosd(20.0), cosd(30.0));
    let axis = Vec3::NEG_Y;
    let at = |deg: f64| {
        let r = (deg as f32).to_radians();
        // A point at angle `deg` from the axis, 3 units from the light.
        spot_factor(axis, ci, co, Vec3::new(r.sin(), -r.cos(), 0.0) * 3.0)
    };
    assert_eq!(at(0.0), 1.0, "on the axis");
    assert_eq!(at(10.0), 1.0, "inside the inner cone");
    assert_eq!(at(19.9), 1.0, "just inside the inner cone");
    // By hand: t = (cos 25° − cos 30°) / (cos 20° − cos 30°)
    //            = (0.906307787 − 0.866025404) / (0.939692621 − 0.866025404)
    //            = 0.040282383 / 0.073667217 = 0.546815597; t² = 0.299007297.
    assert!(
        (at(25.0) as f64 - 0.299_007_297).abs() < 2e-6,
        "{}",
        at(25.0)
    );
    assert_eq!(at(30.5), 0.0, "just outside the outer cone");
    assert_eq!(at(60.0), 0.0, "outside the outer cone");
    assert_eq!(at(180.0), 0.0, "behind the light");
    // inner = outer: the denominator is max(0.001, 0) = 0.001, so the
    // factor falls from 1 to 0 within cos θ ∈ [cos outer, cos outer + 0.001].
    let c = cosd(15.0);
    let edge = |cos_theta: f32| {
        let s = (1.0 - cos_theta * cos_theta).sqrt();
        spot_factor(axis, c, c, Vec3::new(s, -cos_theta, 0.0))
    };
    assert_eq!(edge(c + 0.0011), 1.0);
    assert!(
        (edge(c + 0.0005) - 0.25).abs() < 2e-3,
        "{}",
        edge(c + 0.0005)
    );
    assert_eq!(edge(c - 0.0001), 0.0);
}

/// An orthographic camera at height 5 straight above the origin, looking
/// down with −Z up on screen, `height` world units of view.
fn top_ortho(height: f32) -> Camera {
    Camera {
        position: Vec3::new(0.0, 5.0, 0.0),
        target: Vec3::ZERO,
        up: Vec3::NEG_Z,
        projection: Projection::Orthographic { height },
        ..Camera::default()
    }
}

#[test]
fn spot_light_over_a_plane_seen_orthographically_matches_the_hand_formula() {
    // The plane y = 0 (N = +Y), Kd = 0.5, no ambient or specular, a spot
    // 2 above the origin shining down (inner 20°, outer 30°), Id = 1.
    // Under the orthographic camera pixel (i, j) of a 41×41 image with
    // ortho_height 4 sees the world point
    //   x = 2·((2i + 1)/41 − 1),  z = −2·(1 − (2j + 1)/41)
    // (right = +X, up on screen = −Z), where, with r = |(x, z)|,
    //   N·L = cos θ = 2 / sqrt(r² + 4)
    // and the colour is 0.5 · t(cos θ)² · N·L.
    let mut scene = Scene::default();
    let m = scene.add_material(Material {
        name: "grey".into(),
        ka: Vec3::ZERO,
        kd: Vec3::splat(0.5),
        ks: Vec3::ZERO,
        shininess: 1.0,
    });
    scene
        .meshes
        .push(Mesh::new("plane", primitives::plane(20.0, 4), m));
    scene.camera = top_ortho(4.0);
    scene.lights.push(Light::spot(
        Vec3::new(0.0, 2.0, 0.0),
        Vec3::ZERO,
        20.0,
        30.0,
        Vec3::ONE,
    ));
    let (ci, co) = (20f64.to_radians().cos(), 30f64.to_radians().cos());
    let n = 41u32;
    let want_at = |i: u32, j: u32| {
        let x = 2.0 * ((2 * i + 1) as f64 / n as f64 - 1.0);
        let z = -2.0 * (1.0 - (2 * j + 1) as f64 / n as f64);
        let cos_theta = 2.0 / (x * x + z * z + 4.0).sqrt();
        let t = ((cos_theta - co) / (ci - co).max(0.001)).clamp(0.0, 1.0);
        DVec3::splat(0.5 * t * t * cos_theta)
    };
    let mut lit = 0;
    for backend in BACKENDS {
        let img = render_with(&scene, settings(n, n, ShadingModel::Phong), backend);
        let mut want = img.clone();
        for j in 0..n {
            for i in 0..n {
                want.rgb[img.index(i, j)] = want_at(i, j).as_vec3();
            }
        }
        let name = format!("spot_ortho/spot-plane-{backend:?}");
        assert_images_close(&name, &img, &want, Agreement::Everywhere(1e-5));
        // The centre pixel sits on the axis: 0.5 · 1 · 1.
        assert!((img.pixel(20, 20) - Vec3::splat(0.5)).abs().max_element() < 1e-6);
        lit = img.rgb.iter().filter(|c| c.x > 0.0).count();
    }
    // The outer cone meets the plane in a circle of radius 2·tan 30° =
    // 1.155, about 1.155² π / (4/41)² = 440 pixels; the corners are dark.
    assert!((380..500).contains(&lit), "{lit} lit pixels");
}

#[test]
fn orthographic_ray_of_a_known_pixel() {
    // At (0, 0, 5) looking at the origin, ortho_height 2, a 200×100 film:
    // the view is 4 × 2 world units. Pixel (150, 25) has its centre at
    // film (150.5, 25.5), NDC (2·150.5/200 − 1, 1 − 2·25.5/100) =
    // (0.505, 0.49), so its ray starts at (0.505·2, 0.49·1, 5) =
    // (1.01, 0.49, 5) and runs along −Z.
    let cam = Camera {
        position: Vec3::new(0.0, 0.0, 5.0),
        projection: Projection::Orthographic { height: 2.0 },
        ..Camera::default()
    };
    let film = cam.film(200, 100);
    let (sx, sy) = glint::camera::FilmMap::pixel_centre(150, 25);
    let ray = film.ray(sx, sy);
    assert!(
        (ray.origin - Vec3::new(1.01, 0.49, 5.0)).length() < 1e-6,
        "{ray:?}"
    );
    assert_eq!(ray.dir, Vec3::NEG_Z);
    // Every ray is parallel; t is the eye depth.
    assert_eq!(film.ray(0.5, 99.5).dir, Vec3::NEG_Z);
    assert!((ray.at(3.0).z - 2.0).abs() < 1e-6);
    assert_eq!(film.shared_origin(), None);
}

#[test]
fn orthographic_raster_projection_of_a_known_point() {
    // The camera of the test above, near 0.1, far 100. The world point
    // (1.01, 0.49, 2) has eye coordinates (1.01, 0.49, −3): glOrtho gives
    // NDC (1.01/2, 0.49/1, (2·3 − 100.1)/99.9) and w = 1, so film
    // position (150.5, 25.5) and window depth (3 − 0.1)/(100 − 0.1).
    let cam = Camera {
        position: Vec3::new(0.0, 0.0, 5.0),
        projection: Projection::Orthographic { height: 2.0 },
        ..Camera::default()
    };
    let film = cam.film(200, 100);
    let clip = film.clip_from_world() * Vec4::new(1.01, 0.49, 2.0, 1.0);
    assert!((clip.w - 1.0).abs() < 1e-7, "{clip}");
    let (win, inv_w) = film.window_from_clip(clip.as_dvec4());
    assert!(
        (win.x - 150.5).abs() < 1e-4 && (win.y - 25.5).abs() < 1e-4,
        "{win}"
    );
    assert!((win.z - 2.9 / 99.9).abs() < 1e-6, "{win}");
    assert!((inv_w - 1.0).abs() < 1e-7);
    assert_eq!(film.eye_depth(win.z, 1.0).round(), 3.0);
    let fc = film.frag_coord(150.5, 25.5, 3.0);
    assert!(
        (fc[2] as f64 - 2.9 / 99.9).abs() < 1e-6 && fc[3] == 1.0,
        "{fc:?}"
    );
}

#[test]
fn both_backends_cover_exactly_the_pixels_of_a_known_rectangle_orthographically() {
    // The rectangle x ∈ [0.5, 1], y ∈ [0, 0.5] at z = 0 facing +Z, under
    // the camera above (a pixel is 0.02 world units wide and high). Pixel
    // centres sit at x = (i + 0.5)·0.02 − 2 and y = 1 − (j + 0.5)·0.02, so
    // the rectangle covers exactly columns 125..=149 and rows 25..=49; the
    // eye depth is 5 everywhere.
    let mut scene = Scene::default();
    let m = scene.add_material(Material::lecture(Vec3::ONE));
    let rect = MeshData {
        positions: vec![
            Vec3::new(0.5, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 0.5, 0.0),
            Vec3::new(0.5, 0.5, 0.0),
        ],
        normals: None,
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        ..MeshData::default()
    };
    scene.meshes.push(Mesh::new("rect", rect, m));
    scene.ambient = Vec3::ONE;
    scene.camera = Camera {
        position: Vec3::new(0.0, 0.0, 5.0),
        projection: Projection::Orthographic { height: 2.0 },
        ..Camera::default()
    };
    for backend in BACKENDS {
        let mut s = settings(200, 100, ShadingModel::Phong);
        s.aovs = true;
        let img = render_with(&scene, s, backend);
        let depth = &img.aovs.as_ref().unwrap().depth;
        for j in 0..100 {
            for i in 0..200 {
                let k = img.index(i, j);
                let inside = (125..150).contains(&i) && (25..50).contains(&j);
                let hit = img.triangle[k] != glint::film::NO_TRIANGLE;
                assert_eq!(hit, inside, "{backend:?} pixel ({i}, {j})");
                if inside {
                    assert!(
                        (depth[k] - 5.0).abs() < 1e-4,
                        "{backend:?}: depth {}",
                        depth[k]
                    );
                }
            }
        }
    }
}

/// A scene for the f64 reference: a floor, a ball and a cube, a spot and
/// a point light, under `camera`.
fn spot_scene(camera: Camera) -> Scene {
    let mut scene = Scene::default();
    let floor = scene.add_material(Material {
        ka: Vec3::splat(0.5),
        ..Material::lecture(Vec3::splat(0.7)).with_specular(Vec3::splat(0.3), 10.0)
    });
    let red = scene.add_material(
        Material::lecture(Vec3::new(0.85, 0.2, 0.15)).with_specular(Vec3::splat(0.6), 30.0),
    );
    scene
        .meshes
        .push(Mesh::new("floor", primitives::plane(8.0, 6), floor));
    scene.meshes.push(
        Mesh::new("ball", primitives::uv_sphere(0.8, 16, 10), red)
            .with_transform(Mat4::from_translation(Vec3::new(-0.6, 0.8, 0.2))),
    );
    scene.meshes.push(
        Mesh::new("cube", primitives::cube(0.9), red)
            .with_transform(Mat4::from_translation(Vec3::new(1.1, 0.45, -0.5))),
    );
    scene.ambient = Vec3::splat(0.1);
    scene.lights.push(Light::spot(
        Vec3::new(1.0, 4.0, 2.0),
        Vec3::new(0.0, 0.0, 0.0),
        15.0,
        28.0,
        Vec3::new(0.9, 0.85, 0.7),
    ));
    scene.lights.push(Light::spot(
        Vec3::new(-3.0, 2.5, 1.0),
        Vec3::new(-0.6, 0.8, 0.2),
        0.0,
        20.0,
        Vec3::new(0.2, 0.3, 0.9),
    ));
    scene.camera = camera;
    scene
}

#[test]
fn spot_and_orthographic_scenes_match_the_f64_reference_in_both_backends() {
    let persp = Camera {
        position: Vec3::new(0.5, 3.0, 6.0),
        target: Vec3::new(0.0, 0.5, 0.0),
        fov_y: 40.0,
        ..Camera::default()
    };
    let ortho = Camera {
        projection: Projection::Orthographic { height: 5.0 },
        near: 1.0,
        far: 20.0,
        ..persp
    };
    let (w, h) = (96, 72);
    for (tag, camera) in [("perspective", persp), ("orthographic", ortho)] {
        let scene = spot_scene(camera);
        let meshes = ref_meshes(&scene);
        let lights = ref_lights(&scene, 1);
        for model in ShadingModel::ALL {
            for backend in BACKENDS {
                let img = render_with(&scene, settings(w, h, model), backend);
                let mut want = img.clone();
                let mut shown = 0;
                for y in 0..h {
                    for x in 0..w {
                        let k = img.index(x, y);
                        let t = img.triangle[k];
                        want.rgb[k] = if t == glint::film::NO_TRIANGLE {
                            Vec3::ZERO
                        } else {
                            shown += 1;
                            ref_pixel(&scene, &meshes, &lights, w, h, x, y, t, model).as_vec3()
                        };
                    }
                }
                assert!(
                    shown > (w * h) as usize / 2,
                    "{tag}: {shown} pixels on triangles"
                );
                let name = format!("spot_ortho/reference-{tag}-{model}-{backend:?}");
                assert_images_close(&name, &img, &want, Agreement::Everywhere(2e-5));
            }
        }
    }
}

fn load_err(name: &str, body: &str) -> String {
    let dir = std::env::temp_dir().join(format!("glint-spot-ortho-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, body).unwrap();
    match glint::scene::toml::load(&path, Default::default()) {
        Ok(_) => panic!("{name}: loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_spot_and_projection_keys_are_errors_naming_the_file_and_key() {
    let spot = |extra: &str| {
        format!(
            "[[lights]]\ntype = \"spot\"\nposition = [0.0, 3.0, 0.0]\ntarget = [0.0, 0.0, 0.0]\n{extra}"
        )
    };
    let cases = [
        (spot("inner_cone_deg = 10.0\n"), "outer_cone_deg"),
        (spot("outer_cone_deg = 10.0\n"), "inner_cone_deg"),
        (
            spot("inner_cone_deg = 10.0\nouter_cone_deg = 95.0\n"),
            "lights[0].outer_cone_deg",
        ),
        (
            spot("inner_cone_deg = 10.0\nouter_cone_deg = 0.0\n"),
            "lights[0].outer_cone_deg",
        ),
        (
            spot("inner_cone_deg = 40.0\nouter_cone_deg = 30.0\n"),
            "lights[0].inner_cone_deg",
        ),
        (
            spot("inner_cone_deg = -1.0\nouter_cone_deg = 30.0\n"),
            "lights[0].inner_cone_deg",
        ),
        (
            "[[lights]]\ntype = \"spot\"\nposition = [0.0, 3.0, 0.0]\ntarget = [0.0, 3.0, 0.0]\n\
             inner_cone_deg = 1.0\nouter_cone_deg = 2.0\n"
                .to_string(),
            "lights[0].target",
        ),
        (
            spot("inner_cone_deg = 1.0\nouter_cone_deg = 2.0\ndirection = [0.0, 1.0, 0.0]\n"),
            "direction",
        ),
        (
            "[camera]\nprojection = \"orthographic\"\n".to_string(),
            "camera.projection",
        ),
        (
            "[camera]\northo_height = 2.0\n".to_string(),
            "camera.ortho_height",
        ),
        (
            "[camera]\nprojection = \"orthographic\"\northo_height = 0.0\n".to_string(),
            "camera.ortho_height",
        ),
        (
            "[camera]\nprojection = \"fisheye\"\n".to_string(),
            "camera.projection",
        ),
    ];
    for (k, (body, key)) in cases.iter().enumerate() {
        let name = format!("bad-{k}.toml");
        let e = load_err(&name, body);
        assert!(
            e.contains(&name) && e.contains(key),
            "{e:?} should name {name} and {key}"
        );
        assert!(!e.contains('\n'), "one line: {e:?}");
    }
}

#[test]
fn orthographic_fov_y_is_ignored_with_a_warning() {
    let dir = std::env::temp_dir().join(format!("glint-spot-ortho-w-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("fov.toml");
    std::fs::write(
        &path,
        "[camera]\nprojection = \"orthographic\"\northo_height = 3.0\nfov_y = 30.0\n",
    )
    .unwrap();
    let loaded = glint::scene::toml::load(&path, Default::default()).unwrap();
    assert_eq!(
        loaded.scene.camera.projection,
        Projection::Orthographic { height: 3.0 }
    );
    let w = loaded.warnings.join("\n");
    assert!(w.contains("fov.toml") && w.contains("camera.fov_y"), "{w}");
}
