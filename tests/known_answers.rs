//! Known-answer tests of the ray tracer: pixels of simple scenes against
//! values computed by hand from the shading contract (within 1e-5), and
//! whole images against an independent f64 implementation of the
//! contract (tests/common).

mod common;

use common::*;
use glam::{DVec3, Vec3};
use glint::prelude::*;
use glint::primitives;

const ALL: [ShadingModel; 3] = ShadingModel::ALL;

fn render(scene: &Scene, s: &RenderSettings) -> glint::film::Image {
    glint::render(scene, s).expect("render").image
}

/// `img` with every pixel that shows a triangle replaced by `colour(x, y,
/// triangle)` and every other pixel by the background (black): the
/// expected image of a hand-computed answer.
fn expected_image(
    img: &glint::film::Image,
    colour: impl Fn(u32, u32, u32) -> DVec3,
) -> glint::film::Image {
    let mut out = img.clone();
    let r = img.region;
    for y in r.y0..r.y1 {
        for x in r.x0..r.x1 {
            let i = img.index(x, y);
            let t = img.triangle[i];
            out.rgb[i] = if t == glint::film::NO_TRIANGLE {
                Vec3::ZERO
            } else {
                colour(x, y, t).as_vec3()
            };
        }
    }
    out
}

/// Camera straight above the origin looking down, -Z up on screen.
fn top_camera(height: f32) -> Camera {
    Camera {
        position: Vec3::new(0.0, height, 0.0),
        target: Vec3::ZERO,
        up: Vec3::NEG_Z,
        ..Camera::default()
    }
}

fn plane_scene(material: Material) -> Scene {
    let mut scene = Scene::default();
    let m = scene.add_material(material);
    scene
        .meshes
        .push(Mesh::new("plane", primitives::plane(20.0, 4), m));
    scene
}

#[test]
fn plane_under_directional_light_is_ka_ia_plus_kd_id_n_dot_l_everywhere() {
    // The lecture's first WebGL example's numbers on a plane facing +Y.
    let mut scene = plane_scene(orange());
    scene.camera = Camera {
        position: Vec3::new(0.0, 3.0, 3.0),
        ..Camera::default()
    };
    scene.ambient = Vec3::splat(0.3);
    scene.lights.push(Light::directional(
        Vec3::new(0.0, 1.0, 0.5),
        Vec3::splat(0.5),
    ));
    // N·L = 1/sqrt(1.25) = 0.894427191.
    let expected = DVec3::new(0.747_213_595_5, 0.224_164_078_6, 0.0);
    for model in ALL {
        let img = render(&scene, &settings(33, 25, model));
        let want = expected_image(&img, |_, _, _| expected);
        let name = format!("known_answers/plane-directional-{model}");
        assert_images_close(&name, &img, &want, Agreement::Everywhere(1e-5));
        let hits = img
            .triangle
            .iter()
            .filter(|&&t| t != glint::film::NO_TRIANGLE)
            .count();
        assert!(
            hits > 33 * 25 / 2,
            "{model}: the plane fills the lower image"
        );
    }
}

/// A sphere with a vertex exactly where the central ray hits it: rings
/// = 12 puts a ring on the equator, phi = 0 puts a vertex at +Z.
fn sphere_scene(material: Material) -> Scene {
    let mut scene = Scene::default();
    let m = scene.add_material(material);
    scene
        .meshes
        .push(Mesh::new("sphere", primitives::uv_sphere(1.0, 24, 12), m));
    scene
}

#[test]
fn lecture_first_example_gouraud_sphere_centre() {
    // L = (0, 1, 0.5), Ia = 0.3, Ip = 0.5, Ka = Kd = (1, 0.3, 0), no specular.
    let mut scene = sphere_scene(orange());
    scene.ambient = Vec3::splat(0.3);
    scene.lights.push(Light::directional(
        Vec3::new(0.0, 1.0, 0.5),
        Vec3::splat(0.5),
    ));
    let img = render(&scene, &settings(65, 65, ShadingModel::Gouraud));
    // At (0, 0, 1), N = +Z: N·L = 0.5/sqrt(1.25) = 0.4472136.
    let expected = DVec3::new(0.523_606_797_7, 0.157_082_039_3, 0.0);
    let c = img.pixel(32, 32);
    assert!(max_diff(c, expected) < 1e-5, "{c} vs {expected}");
}

#[test]
fn sphere_centre_under_point_light_behind_the_eye_is_ka_ia_plus_kd_id_plus_ks_is() {
    let material = Material {
        name: "m".into(),
        ka: Vec3::new(0.2, 0.1, 0.05),
        kd: Vec3::new(0.5, 0.4, 0.3),
        ks: Vec3::splat(0.3),
        shininess: 20.0,
    };
    let mut scene = sphere_scene(material);
    scene.ambient = Vec3::splat(0.5);
    scene.lights.push(Light {
        specular: Vec3::splat(0.4),
        ..Light::point(Vec3::new(0.0, 0.0, 5.0), Vec3::splat(0.6))
    });
    // N = L = V = R = +Z at the centre: 0.5·Ka + 0.6·Kd + 0.4·Ks.
    let expected = DVec3::new(0.52, 0.41, 0.325);
    for model in [ShadingModel::Gouraud, ShadingModel::Phong] {
        let c = render(&scene, &settings(65, 65, model)).pixel(32, 32);
        assert!(max_diff(c, expected) < 1e-5, "{model}: {c} vs {expected}");
    }
}

#[test]
fn light_behind_the_surface_leaves_only_ambient_for_every_light_type() {
    let material = Material {
        name: "m".into(),
        ka: Vec3::new(0.6, 0.5, 0.4),
        kd: Vec3::splat(0.9),
        ks: Vec3::splat(1.0),
        shininess: 5.0,
    };
    let below = [
        Light::directional(Vec3::new(0.0, -1.0, 0.3), Vec3::ONE),
        Light::point(Vec3::new(0.0, -2.0, 0.0), Vec3::ONE),
        Light::area(
            Vec3::new(0.0, -3.0, 0.0),
            Vec3::X * 2.0,
            Vec3::Z * 2.0,
            16,
            Vec3::ONE,
        ),
        // Shining up at the plane from below, its whole view in the cone.
        Light::spot(Vec3::new(0.0, -2.0, 0.0), Vec3::ZERO, 80.0, 89.0, Vec3::ONE),
    ];
    // Ka·Ia = (0.6·0.25, 0.5·0.5, 0.4·1.0).
    let expected = DVec3::new(0.15, 0.25, 0.4);
    for light in below {
        let mut scene = plane_scene(material.clone());
        scene.camera = top_camera(3.0);
        scene.ambient = Vec3::new(0.25, 0.5, 1.0);
        scene.lights.push(light.clone());
        for model in ALL {
            let img = render(&scene, &settings(21, 21, model));
            // Every pixel, the plane fills the view.
            let mut want = img.clone();
            want.rgb.fill(expected.as_vec3());
            let kind = match light.kind {
                glint::scene::LightKind::Directional { .. } => "directional",
                glint::scene::LightKind::Point { .. } => "point",
                glint::scene::LightKind::Area { .. } => "area",
                glint::scene::LightKind::Spot { .. } => "spot",
            };
            let name = format!("known_answers/light-behind-{kind}-{model}");
            assert_images_close(&name, &img, &want, Agreement::Everywhere(1e-6));
        }
    }
}

#[test]
fn highlight_sits_at_the_mirror_direction() {
    // Camera at (0, 1, 2) and light at (0, 1, -2) mirror each other about
    // the plane's normal at the origin, which the central ray hits.
    let material = Material {
        name: "m".into(),
        ka: Vec3::ZERO,
        kd: Vec3::splat(0.5),
        ks: Vec3::splat(0.5),
        shininess: 30.0,
    };
    let mut scene = Scene::default();
    let m = scene.add_material(material);
    scene
        .meshes
        .push(Mesh::new("plane", primitives::plane(8.0, 1), m));
    scene.camera = Camera {
        position: Vec3::new(0.0, 1.0, 2.0),
        ..Camera::default()
    };
    scene
        .lights
        .push(Light::point(Vec3::new(0.0, 1.0, -2.0), Vec3::ONE));
    // N·L = 1/sqrt(5); R·V = 1: 0.5/sqrt(5) + 0.5.
    let expected = 0.5 / 5f64.sqrt() + 0.5;
    let phong = render(&scene, &settings(41, 41, ShadingModel::Phong));
    let c = phong.pixel(20, 20);
    assert!((c.x as f64 - expected).abs() < 1e-5, "{c} vs {expected}");
    let brightest = (0..phong.rgb.len())
        .max_by(|&a, &b| phong.rgb[a].x.total_cmp(&phong.rgb[b].x))
        .unwrap();
    assert_eq!(
        brightest,
        phong.index(20, 20),
        "the highlight is at the centre"
    );
    // Gouraud lights only the two triangles' corners, far from the mirror
    // point: it misses the highlight (the lecture's complaint).
    let gouraud = render(&scene, &settings(41, 41, ShadingModel::Gouraud));
    assert!(
        gouraud.pixel(20, 20).x < c.x - 0.3,
        "Gouraud {} vs Phong {}",
        gouraud.pixel(20, 20),
        c
    );
}

#[test]
fn several_lights_add_up_and_attenuation_divides() {
    let material = Material {
        name: "m".into(),
        ka: Vec3::ZERO,
        kd: Vec3::splat(0.5),
        ks: Vec3::ZERO,
        shininess: 1.0,
    };
    let mut scene = plane_scene(material);
    scene.camera = top_camera(3.0);
    scene
        .lights
        .push(Light::directional(Vec3::Y, Vec3::splat(0.2)));
    scene
        .lights
        .push(Light::point(Vec3::new(3.0, 4.0, 0.0), Vec3::splat(0.5)));
    // At the origin: 0.5·0.2·1 + 0.5·0.5·0.8.
    let c = render(&scene, &settings(21, 21, ShadingModel::Phong)).pixel(10, 10);
    assert!(max_diff(c, DVec3::splat(0.3)) < 1e-5, "{c}");
    // 1/(1 + 0.04·5²) = 0.5 halves the point light: 0.1 + 0.1.
    scene.lights[1].attenuation = Some([1.0, 0.0, 0.04]);
    let c = render(&scene, &settings(21, 21, ShadingModel::Phong)).pixel(10, 10);
    assert!(max_diff(c, DVec3::splat(0.2)) < 1e-5, "{c}");
}

#[test]
fn flat_gives_one_colour_per_triangle_equal_to_the_centroid_evaluation() {
    let material = Material {
        name: "m".into(),
        ka: Vec3::new(1.0, 0.3, 0.0),
        kd: Vec3::new(1.0, 0.3, 0.0),
        ks: Vec3::splat(0.6),
        shininess: 8.0,
    };
    let mut scene = Scene::default();
    let m = scene.add_material(material);
    scene
        .meshes
        .push(Mesh::new("ball", primitives::uv_sphere(1.0, 8, 6), m));
    scene.ambient = Vec3::splat(0.2);
    scene
        .lights
        .push(Light::point(Vec3::new(2.0, 3.0, 4.0), Vec3::splat(0.7)));
    scene.lights.push(Light::directional(
        Vec3::new(-1.0, 0.5, 1.0),
        Vec3::splat(0.3),
    ));
    let (w, h) = (64, 48);
    let img = render(&scene, &settings(w, h, ShadingModel::Flat));
    let meshes = ref_meshes(&scene);
    let lights = ref_lights(&scene, 1);
    let want = expected_image(&img, |x, y, t| {
        ref_pixel(&scene, &meshes, &lights, w, h, x, y, t, ShadingModel::Flat)
    });
    assert_images_close(
        "known_answers/flat-centroid",
        &img,
        &want,
        Agreement::Everywhere(1e-5),
    );
    let mut colour_of = std::collections::HashMap::new();
    let mut seen = 0;
    for (&t, &c) in img.triangle.iter().zip(&img.rgb) {
        if t == glint::film::NO_TRIANGLE {
            continue;
        }
        seen += 1;
        let first = *colour_of.entry(t).or_insert(c);
        assert_eq!(first, c, "triangle {t} has two colours");
    }
    assert!(
        colour_of.len() > 20 && seen > 500,
        "{} triangles seen",
        colour_of.len()
    );
}

/// Every pixel of a transformed sphere (non-uniform scale, rotation,
/// translation) under a point and a directional light, in every model,
/// against the f64 reference.
#[test]
fn whole_images_match_the_f64_reference_in_every_model() {
    let material = Material {
        name: "m".into(),
        ka: Vec3::new(0.9, 0.6, 0.3),
        kd: Vec3::new(0.7, 0.5, 0.2),
        ks: Vec3::new(0.5, 0.5, 0.6),
        shininess: 16.0,
    };
    let mut scene = Scene::default();
    let m = scene.add_material(material);
    let transform = Mat4::from_scale_rotation_translation(
        Vec3::new(1.5, 0.8, 1.0),
        glam::Quat::from_axis_angle(Vec3::new(1.0, 1.0, 0.0).normalize(), 0.5),
        Vec3::new(0.2, -0.1, 0.0),
    );
    scene
        .meshes
        .push(Mesh::new("ellipsoid", primitives::icosphere(1.0, 2), m).with_transform(transform));
    scene.ambient = Vec3::splat(0.15);
    scene.lights.push(Light {
        specular: Vec3::new(0.9, 0.8, 0.7),
        ..Light::point(Vec3::new(2.0, 3.0, 4.0), Vec3::new(0.6, 0.6, 0.5))
    });
    scene.lights.push(Light::directional(
        Vec3::new(-1.0, 0.2, 0.6),
        Vec3::splat(0.35),
    ));
    scene.camera.position = Vec3::new(0.5, 0.8, 5.0);
    let (w, h) = (80, 60);
    let meshes = ref_meshes(&scene);
    let lights = ref_lights(&scene, 1);
    for model in ALL {
        let img = render(&scene, &settings(w, h, model));
        let want = expected_image(&img, |x, y, t| {
            ref_pixel(&scene, &meshes, &lights, w, h, x, y, t, model)
        });
        let name = format!("known_answers/f64-reference-{model}");
        let c = assert_images_close(&name, &img, &want, Agreement::Everywhere(1e-5));
        let hits = img
            .triangle
            .iter()
            .filter(|&&t| t != glint::film::NO_TRIANGLE)
            .count();
        assert!(hits > 500, "{model}: {hits} hits");
        eprintln!(
            "{model}: worst difference from the f64 reference {:e} over {hits} pixels",
            c.max_abs
        );
    }
}

#[test]
fn area_light_converges_to_its_integral() {
    // A 2×2 area light one unit above a Lambertian plane: at the point
    // below its centre the response is the mean of cosθ over the square.
    let material = Material {
        name: "m".into(),
        ka: Vec3::ZERO,
        kd: Vec3::ONE,
        ks: Vec3::ZERO,
        shininess: 1.0,
    };
    let mut scene = plane_scene(material);
    scene.camera = top_camera(3.0);
    scene.lights.push(Light::area(
        Vec3::Y,
        Vec3::X * 2.0,
        Vec3::Z * 2.0,
        4096,
        Vec3::ONE,
    ));
    let n = 1000;
    let mut exact = 0.0f64;
    for i in 0..n {
        for k in 0..n {
            let x = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
            let z = -1.0 + 2.0 * (k as f64 + 0.5) / n as f64;
            exact += 1.0 / (x * x + z * z + 1.0).sqrt();
        }
    }
    exact /= (n * n) as f64;
    let c = render(&scene, &settings(21, 21, ShadingModel::Phong)).pixel(10, 10);
    assert!((c.x as f64 - exact).abs() < 1e-3, "{} vs {exact}", c.x);
}

fn shadow_scene(light: Light) -> Scene {
    let material = Material {
        name: "m".into(),
        ka: Vec3::splat(0.5),
        kd: Vec3::splat(0.8),
        ks: Vec3::ZERO,
        shininess: 1.0,
    };
    let mut scene = Scene::default();
    let m = scene.add_material(material);
    scene
        .meshes
        .push(Mesh::new("floor", primitives::plane(10.0, 2), m));
    scene.meshes.push(
        Mesh::new("ball", primitives::icosphere(1.0, 3), m)
            .with_transform(Mat4::from_translation(Vec3::new(0.0, 2.0, 0.0))),
    );
    scene.camera = Camera {
        position: Vec3::new(0.0, 8.0, 6.0),
        ..Camera::default()
    };
    scene.ambient = Vec3::splat(0.2);
    scene.lights.push(light);
    scene
}

#[test]
fn shadows_leave_ambient_in_the_umbra_and_soften_under_an_area_light() {
    let ambient = DVec3::splat(0.1); // 0.5·0.2
    let lights = [
        Light::directional(Vec3::Y, Vec3::splat(0.5)),
        Light::point(Vec3::new(0.0, 6.0, 0.0), Vec3::splat(0.5)),
        Light::area(
            Vec3::new(0.0, 6.0, 0.0),
            Vec3::X * 3.0,
            Vec3::Z * 3.0,
            64,
            Vec3::splat(0.5),
        ),
    ];
    for light in lights {
        let is_area = matches!(light.kind, glint::scene::LightKind::Area { .. });
        let scene = shadow_scene(light);
        for model in ALL {
            // The same area-light estimator with and without shadows.
            let mut s = RenderSettings {
                area_sampling: glint::AreaSampling::Jittered,
                ..settings(41, 31, model)
            };
            let lit = render(&scene, &s);
            s.shadows = true;
            let shadowed = render(&scene, &s);
            // The central ray sees the origin, straight under the ball.
            let c = shadowed.pixel(20, 15);
            assert_eq!(
                shadowed.triangle[shadowed.index(20, 15)],
                lit.triangle[lit.index(20, 15)]
            );
            assert!(max_diff(c, ambient) < 1e-6, "{model}: umbra {c}");
            assert!(lit.pixel(20, 15).x > 0.4, "{model}: lit without shadows");
            // Far corners of the floor are unshadowed: the same as without shadows.
            for (x, y) in [(0, 30), (40, 30)] {
                let (a, b) = (lit.pixel(x, y), shadowed.pixel(x, y));
                assert!(
                    (a - b).abs().max_element() < 1e-6,
                    "{model}: ({x},{y}) {a} vs {b}"
                );
            }
            // Penumbra: only the area light leaves pixels partly lit.
            let partial = shadowed
                .rgb
                .iter()
                .zip(&lit.rgb)
                .filter(|(s, l)| s.x > 0.1 + 1e-3 && s.x < l.x - 1e-3)
                .count();
            if is_area {
                assert!(
                    partial > 10,
                    "{model}: an area light gives a penumbra ({partial})"
                );
            } else if model == ShadingModel::Phong {
                assert_eq!(
                    partial, 0,
                    "{model}: point and directional shadows are hard"
                );
            }
        }
    }
}

#[test]
fn aovs_give_eye_depth_normal_and_albedo() {
    let mut scene = plane_scene(orange());
    scene.camera = top_camera(3.0);
    scene.lights.push(Light::directional(Vec3::Y, Vec3::ONE));
    let mut s = settings(21, 21, ShadingModel::Phong);
    s.aovs = true;
    let img = render(&scene, &s);
    let a = img.aovs.as_ref().unwrap();
    let i = img.index(10, 10);
    assert!((a.depth[i] - 3.0).abs() < 1e-5, "{}", a.depth[i]);
    assert!((a.normal[i] - Vec3::Y).length() < 1e-6);
    assert_eq!(a.albedo[i], Vec3::new(1.0, 0.3, 0.0));
    // Eye depth, not distance: off-centre pixels of a plane facing the
    // camera have the same depth.
    assert!((a.depth[img.index(0, 0)] - 3.0).abs() < 1e-5);
}

#[test]
fn supersampling_averages_a_box_filter() {
    // A uniformly lit plane filling the view: every sample has one value,
    // so the mean equals it.
    let mut scene = plane_scene(orange());
    scene.camera = top_camera(3.0);
    scene.ambient = Vec3::splat(0.3);
    scene.lights.push(Light::directional(
        Vec3::new(0.0, 1.0, 0.5),
        Vec3::splat(0.5),
    ));
    let one = render(&scene, &settings(15, 15, ShadingModel::Phong));
    let mut s = settings(15, 15, ShadingModel::Phong);
    s.spp = 16;
    let many = render(&scene, &s);
    for (a, b) in one.rgb.iter().zip(&many.rgb) {
        assert!((*a - *b).abs().max_element() < 1e-6, "{a} vs {b}");
    }
    // On a silhouette the samples mix object (red 1 under ambient 1) and
    // the black background; at 1 spp every pixel is one or the other.
    let mut scene = sphere_scene(orange());
    scene.ambient = Vec3::ONE;
    let mut s = settings(33, 33, ShadingModel::Flat);
    let strictly_between = |img: &glint::film::Image| {
        img.rgb
            .iter()
            .filter(|c| c.x > 1e-6 && c.x < 1.0 - 1e-6)
            .count()
    };
    assert_eq!(strictly_between(&render(&scene, &s)), 0);
    s.spp = 16;
    assert!(
        strictly_between(&render(&scene, &s)) > 20,
        "anti-aliased edges"
    );
}

#[test]
fn every_pixel_seen_or_not_is_written_in_a_region_with_aovs() {
    // The ray tracer writes each pixel of its region, so its image is not
    // filled with the background first: a miss must still come out as the
    // background, with no triangle and infinite depth, on both backends,
    // at 1 and 4 spp, for a region whose edges cut packets.
    let mut scene = sphere_scene(orange());
    scene.ambient = Vec3::splat(0.5);
    let background = Vec3::new(0.25, 0.5, 0.75);
    let region = Region {
        x0: 3,
        x1: 38,
        y0: 5,
        y1: 30,
    };
    for backend in [Backend::RayTrace, Backend::Raster] {
        for spp in [1, 4] {
            let mut s = settings(41, 33, ShadingModel::Phong);
            (s.backend, s.spp, s.background, s.aovs) = (backend, spp, background, true);
            let img = glint::render_region(&scene, &s, Some(region), &glint::progress::NoProgress)
                .expect("render")
                .image;
            let a = img.aovs.as_ref().expect("aovs");
            let (mut seen, mut missed) = (0, 0);
            for (i, &t) in img.triangle.iter().enumerate() {
                // No sample of the pixel saw the sphere: no normal summed.
                if a.normal[i] == Vec3::ZERO {
                    missed += 1;
                    let at = format!("{backend:?} {spp} spp, pixel {i}");
                    assert_eq!(img.rgb[i], background, "{at}");
                    assert_eq!(t, glint::film::NO_TRIANGLE, "{at}");
                    assert_eq!(a.depth[i], f32::INFINITY, "{at}");
                    assert_eq!(a.albedo[i], Vec3::ZERO, "{at}");
                } else {
                    seen += 1;
                    assert!(img.rgb[i].x > background.x, "pixel {i}: {}", img.rgb[i]);
                }
            }
            assert!(seen > 100 && missed > 100, "{seen} seen, {missed} missed");
        }
    }
}

#[test]
fn a_render_without_triangle_ids_has_the_same_colours_and_no_ids() {
    // `triangle_ids: false` (what `glint render` asks for when no output
    // holds them) leaves the ray tracer's image without ids and changes
    // no colour bit, at 1 and 4 spp, without and with AOVs (whose sums
    // take the other film path), in a region whose edges cut packets.
    let scene = sphere_scene(orange());
    let region = Region {
        x0: 3,
        x1: 38,
        y0: 5,
        y1: 30,
    };
    for (spp, aovs) in [(1, false), (4, false), (1, true), (4, true)] {
        let mut s = settings(41, 33, ShadingModel::Phong);
        (s.spp, s.aovs, s.background) = (spp, aovs, Vec3::new(0.25, 0.5, 0.75));
        let kept = glint::render_region(&scene, &s, Some(region), &glint::progress::NoProgress)
            .expect("render")
            .image;
        s.triangle_ids = false;
        let none = glint::render_region(&scene, &s, Some(region), &glint::progress::NoProgress)
            .expect("render")
            .image;
        let bits = |v: &[Vec3]| {
            v.iter()
                .map(|c| c.to_array().map(f32::to_bits))
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&none.rgb), bits(&kept.rgb), "{spp} spp, AOVs {aovs}");
        assert!(none.triangle.is_empty(), "{spp} spp, AOVs {aovs}");
        assert_eq!(kept.triangle.len(), kept.rgb.len());
        assert!(kept.triangle.iter().any(|&t| t != glint::film::NO_TRIANGLE));
    }
}
