//! The ray tracer against the rasterizer, as the shading contract compares
//! two renderers: at 1 sample per pixel without shadows, interior pixels
//! (3×3 neighbourhood on one triangle in both) agree to 1e-4, and pixels
//! where the two see different triangles are under 1% of the image and all
//! lie on triangle edges (a textured scene in mipmapped mode: the same
//! visibility rule and an RMSE bound, as the two backends' texture levels
//! of detail differ by rule). Every scene in `scenes/` (found at test time) is
//! checked in every shading model, and so are a few scenes built here to
//! stress the pipeline. Area lights: the ray tracer's sampled estimate
//! converges to the rasterizer's dense grid.
//!
//! On a failure the two images (the ray tracer's as `actual`, the
//! rasterizer's as `expected`) and their difference are written under
//! `out/test-failures/crosscheck/<check>/` (`tests/common`).

mod common;

use std::path::PathBuf;

use common::{Agreement, assert_images_close, write_failure_images};
use glint::compare::{self, Comparison};
use glint::film::{Image, NO_TRIANGLE};
use glint::prelude::*;
use glint::primitives;
use glint::progress::NoProgress;
use glint::scene::LightKind;
use glint::scene::toml::LoadOptions;
use glint::settings::{AreaSampling, TextureFilter};

/// Interior pixels must agree this well.
const INTERIOR_TOLERANCE: f64 = 1e-4;
/// At most this share of the pixels may see different triangles.
const MAX_DIFFERING_SHARE: f64 = 0.01;
/// Textured scenes in mipmapped mode: RMSE bound over the whole image
/// (the backends' levels of detail differ by rule, textures.md).
const MIPMAPPED_RMSE: f64 = 2e-3;
/// Scenes bigger than this are rendered smaller (same aspect) to keep the
/// suite quick; the check holds at any size.
const MAX_PIXELS: u64 = 480 * 360;

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `scene` by the rasterizer, with `s` otherwise.
fn raster_image(scene: &Scene, s: &RenderSettings) -> Image {
    let s = RenderSettings {
        backend: Backend::Raster,
        ..s.clone()
    };
    glint::render(scene, &s).unwrap().image
}

/// Renders `scene` with both backends at 1 spp without shadows
/// ([`compare::render_both`], the routine `--backend both` and the gallery
/// use) and checks the contract's comparison. Returns the comparison for
/// the caller's report.
fn crosscheck(name: &str, scene: &Scene, base: &RenderSettings) -> Comparison {
    let settings = RenderSettings {
        spp: 1,
        shadows: false,
        ..base.clone()
    };
    let both = compare::render_both(scene, &settings, None, &NoProgress, INTERIOR_TOLERANCE)
        .unwrap_or_else(|e| panic!("{name}: render failed: {e}"));
    let (rt, ra, c) = (both.raytrace.image, both.raster.image, both.comparison);
    let f = c.ids.unwrap();
    let shown = rt.triangle.iter().filter(|&&t| t != NO_TRIANGLE).count();
    println!(
        "{name}: {}×{} {}: interior {} px max {:.3e} at {:?}; triangles differ at {} px ({:.3}%), {} off edges; max abs {:.3e}",
        settings.width,
        settings.height,
        settings.shading,
        f.interior,
        f.interior_max,
        f.interior_max_at,
        f.differing,
        c.share_differing().unwrap() * 100.0,
        f.differing_off_edge,
        c.max_abs
    );
    let check = format!("crosscheck/{}-{}", file_name(name), settings.shading);
    if shown == 0 {
        let dir = write_failure_images(&check, &rt, &ra, INTERIOR_TOLERANCE);
        panic!(
            "{name} ({}): the ray tracer sees no triangle at all; images in {}",
            settings.shading,
            dir.display()
        );
    }
    if !scene.textures.is_empty() && settings.texture_filter == TextureFilter::Mipmapped {
        // textures.md: the rasterizer's level of detail is GL's per 2×2
        // quad, the ray tracer's its own ray's footprint; the two agree
        // statistically, not per pixel. Visibility still by the rule above.
        println!("{name}: mipmapped, RMSE {:.3e}", c.rmse);
        let off = f.differing_off_edge;
        let share = c.share_differing().unwrap();
        if c.rmse > MIPMAPPED_RMSE || off > 0 || share >= MAX_DIFFERING_SHARE {
            let dir = write_failure_images(&check, &rt, &ra, INTERIOR_TOLERANCE);
            panic!(
                "{check}: mipmapped RMSE {:.3e} (bound {MIPMAPPED_RMSE:e}), triangles differ at {:.3}% ({off} off edges); images in {}",
                c.rmse,
                share * 100.0,
                dir.display()
            );
        }
        return c;
    }
    let rule = Agreement::Interior {
        tolerance: INTERIOR_TOLERANCE,
        max_share: MAX_DIFFERING_SHARE,
    };
    assert_images_close(&check, &rt, &ra, rule);
    c
}

/// `name` as a file name: letters, digits, `-` and `_`, the rest as `_`.
fn file_name(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn scene_files() -> Vec<PathBuf> {
    let dir = manifest().join("scenes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_file()
                && matches!(
                    p.extension().and_then(|e| e.to_str()),
                    Some("toml") | Some("glb") | Some("gltf")
                )
        })
        .collect();
    files.sort();
    files
}

fn shrink(mut s: RenderSettings) -> RenderSettings {
    let pixels = s.width as u64 * s.height as u64;
    if pixels > MAX_PIXELS {
        let k = (MAX_PIXELS as f64 / pixels as f64).sqrt();
        s.width = ((s.width as f64 * k) as u32).max(1);
        s.height = ((s.height as f64 * k) as u32).max(1);
    }
    s
}

/// The scene with every area light replaced by the contract's n×n grid of
/// point lights (n = ceil(sqrt(samples)), each with Id/n² and Is/n² at a
/// cell centre): what the rasterizer draws, made exact for the ray tracer.
fn area_lights_as_grids(scene: &Scene) -> Scene {
    let mut out = scene.clone();
    out.lights = Vec::new();
    for light in &scene.lights {
        let LightKind::Area {
            center,
            edge_u,
            edge_v,
            samples,
        } = light.kind
        else {
            out.lights.push(light.clone());
            continue;
        };
        let n = (samples.max(1) as f64).sqrt().ceil() as u32;
        let w = 1.0 / (n * n) as f32;
        let corner = center - 0.5 * edge_u - 0.5 * edge_v;
        for j in 0..n * n {
            let u = ((j % n) as f32 + 0.5) / n as f32;
            let v = ((j / n) as f32 + 0.5) / n as f32;
            out.lights.push(Light {
                kind: LightKind::Point {
                    position: corner + edge_u * u + edge_v * v,
                },
                diffuse: light.diffuse * w,
                specular: light.specular * w,
                attenuation: light.attenuation,
            });
        }
    }
    out
}

fn with_area_samples(scene: &Scene, samples: u32) -> Scene {
    let mut out = scene.clone();
    for light in &mut out.lights {
        if let LightKind::Area { samples: s, .. } = &mut light.kind {
            *s = samples;
        }
    }
    out
}

/// A scene's area lights: the ray tracer's RMSE against the rasterizer's
/// dense 48×48 grid falls at least twofold from 16 to 256 samples.
fn area_light_convergence(name: &str, scene: &Scene, base: &RenderSettings) {
    let s = RenderSettings {
        spp: 1,
        shadows: false,
        // The sampled estimate (without shadows the ray tracer would
        // otherwise take the grid itself).
        area_sampling: AreaSampling::Jittered,
        width: base.width.min(160),
        height: ((base.height as u64 * base.width.min(160) as u64) / base.width as u64).max(1)
            as u32,
        ..base.clone()
    };
    let grid = glint::render(
        &with_area_samples(scene, 48 * 48),
        &RenderSettings {
            backend: Backend::Raster,
            ..s.clone()
        },
    )
    .unwrap()
    .image;
    // Over interior pixels only: where the backends see different
    // triangles (silhouettes), the difference does not shrink with samples.
    let rmse = |n| {
        let rt = glint::render(&with_area_samples(scene, n), &s)
            .unwrap()
            .image;
        let edge_rt = compare::edge_mask(&rt.triangle, rt.region);
        let edge_grid = compare::edge_mask(&grid.triangle, grid.region);
        let (mut sum, mut count) = (0.0f64, 0usize);
        for i in 0..rt.rgb.len() {
            if edge_rt[i] || edge_grid[i] || rt.triangle[i] != grid.triangle[i] {
                continue;
            }
            let d = (rt.rgb[i] - grid.rgb[i]).as_dvec3();
            sum += d.length_squared() / 3.0;
            count += 1;
        }
        (sum / count.max(1) as f64).sqrt()
    };
    let (r16, r256) = (rmse(16), rmse(256));
    println!(
        "{name} {}: area light RMSE against the 48×48 grid: {r16:.3e} at 16 samples, {r256:.3e} at 256",
        s.shading
    );
    if r256 >= r16 / 2.0 {
        let rt = glint::render(&with_area_samples(scene, 256), &s)
            .unwrap()
            .image;
        let check = format!(
            "crosscheck/{}-{}-area-convergence",
            file_name(name),
            s.shading
        );
        let dir = write_failure_images(&check, &rt, &grid, 1e-3);
        panic!(
            "{name}: {r16} -> {r256}; the 256-sample image and the grid in {}",
            dir.display()
        );
    }
}

#[test]
fn every_scene_in_the_scenes_folder_in_every_shading_model() {
    let files = scene_files();
    assert!(!files.is_empty(), "no scenes in scenes/");
    for path in files {
        let loaded = glint::scene::load(&path, LoadOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let scene = &loaded.scene;
        // Without shadows the ray tracer takes area lights on the
        // rasterizer's n×n grid (area_sampling = "auto"), so the scene is
        // compared as it is, and again with each area light spelled out
        // as the contract's n×n point lights; the sampled (jittered)
        // estimate converges to the grid, checked apart.
        let has_area = scene
            .lights
            .iter()
            .any(|l| matches!(l.kind, LightKind::Area { .. }));
        let exact = area_lights_as_grids(scene);
        for model in ShadingModel::ALL {
            let settings = RenderSettings {
                shading: model,
                ..shrink(scene.render.settings())
            };
            crosscheck(&name, scene, &settings);
            if has_area {
                crosscheck(&format!("{name} (area as points)"), &exact, &settings);
            }
            if has_area {
                area_light_convergence(&name, scene, &settings);
            }
        }
    }
}

fn shiny(kd: Vec3) -> Material {
    Material {
        name: "shiny".into(),
        ka: kd * 0.5,
        kd,
        ks: Vec3::splat(0.6),
        shininess: 30.0,
    }
}

/// Three point lights and two directional ones, coloured differently.
fn many_lights() -> Vec<Light> {
    vec![
        Light::point(Vec3::new(3.0, 4.0, 5.0), Vec3::new(0.5, 0.4, 0.3)),
        Light::point(Vec3::new(-4.0, 1.0, 3.0), Vec3::new(0.2, 0.3, 0.5)),
        Light::point(Vec3::new(0.5, -3.0, 2.0), Vec3::new(0.3, 0.2, 0.2)),
        Light::directional(Vec3::new(-1.0, 2.0, 1.0), Vec3::new(0.2, 0.25, 0.2)),
        Light::directional(Vec3::new(1.0, -0.5, 0.8), Vec3::new(0.15, 0.1, 0.2)),
    ]
}

fn settings(width: u32, height: u32, shading: ShadingModel) -> RenderSettings {
    RenderSettings {
        width,
        height,
        shading,
        background: Vec3::new(0.05, 0.1, 0.15),
        ..RenderSettings::default()
    }
}

/// A sphere squashed along one axis and stretched along another, turned.
fn non_uniform_sphere() -> Scene {
    let mut scene = Scene::default();
    let m = scene.add_material(shiny(Vec3::new(0.9, 0.4, 0.1)));
    let t = Mat4::from_rotation_z(0.5) * Mat4::from_scale(Vec3::new(1.7, 0.6, 1.0));
    scene
        .meshes
        .push(Mesh::new("egg", primitives::uv_sphere(1.0, 20, 12), m).with_transform(t));
    scene.lights = many_lights();
    scene.ambient = Vec3::splat(0.15);
    scene
}

/// A torus and a sphere mirrored in x (negative determinant), side by side.
fn mirrored() -> Scene {
    let mut scene = Scene::default();
    let a = scene.add_material(shiny(Vec3::new(0.2, 0.7, 0.3)));
    let b = scene.add_material(shiny(Vec3::new(0.3, 0.3, 0.9)));
    let mirror = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
    scene.meshes.push(
        Mesh::new("torus", primitives::torus(0.9, 0.3, 24, 12), a).with_transform(
            Mat4::from_translation(Vec3::new(-0.8, 0.0, 0.0)) * mirror * Mat4::from_rotation_x(1.1),
        ),
    );
    scene.meshes.push(
        Mesh::new("ball", primitives::icosphere(0.7, 2), b)
            .with_transform(Mat4::from_translation(Vec3::new(1.3, 0.2, -0.5)) * mirror),
    );
    scene.lights = many_lights();
    scene.ambient = Vec3::splat(0.1);
    scene
}

/// The camera a little above a large floor (which crosses the near plane
/// and all four sides) and close to a sphere that fills much of the view.
fn close_camera() -> Scene {
    let mut scene = Scene::default();
    let floor = scene.add_material(shiny(Vec3::new(0.6, 0.6, 0.5)));
    let ball = scene.add_material(shiny(Vec3::new(0.8, 0.2, 0.3)));
    scene.meshes.push(
        Mesh::new("floor", primitives::plane(40.0, 10), floor)
            .with_transform(Mat4::from_translation(Vec3::new(0.0, -1.0, 0.0))),
    );
    scene
        .meshes
        .push(Mesh::new("ball", primitives::uv_sphere(1.0, 24, 16), ball));
    scene.camera = Camera {
        position: Vec3::new(0.3, -0.6, 1.6),
        target: Vec3::new(0.0, -0.3, 0.0),
        fov_y: 70.0,
        near: 0.05,
        far: 60.0,
        ..Camera::default()
    };
    scene.lights = many_lights();
    scene
        .lights
        .push(Light::point(Vec3::new(0.0, 2.0, 0.5), Vec3::splat(0.4)));
    scene.ambient = Vec3::splat(0.1);
    scene
}

#[test]
fn stress_scenes_in_every_shading_model() {
    let scenes: [(&str, Scene, (u32, u32)); 3] = [
        ("non-uniform-sphere", non_uniform_sphere(), (240, 180)),
        ("mirrored", mirrored(), (256, 160)),
        ("close-camera", close_camera(), (240, 200)),
    ];
    for (name, scene, (w, h)) in &scenes {
        for model in ShadingModel::ALL {
            crosscheck(name, scene, &settings(*w, *h, model));
        }
    }
}

#[test]
fn depth_normal_and_albedo_aovs_agree() {
    let scene = non_uniform_sphere();
    let s = RenderSettings {
        aovs: true,
        ..settings(240, 180, ShadingModel::Phong)
    };
    let rt = glint::render(&scene, &s).unwrap().image;
    let ra = raster_image(&scene, &s);
    let edges_rt = compare::edge_mask(&rt.triangle, rt.region);
    let edges_ra = compare::edge_mask(&ra.triangle, ra.region);
    let (a, b) = (rt.aovs.as_ref().unwrap(), ra.aovs.as_ref().unwrap());
    let mut checked = 0;
    let mut problems = Vec::new();
    for k in 0..rt.rgb.len() {
        if edges_rt[k]
            || edges_ra[k]
            || rt.triangle[k] != ra.triangle[k]
            || rt.triangle[k] == NO_TRIANGLE
        {
            continue;
        }
        checked += 1;
        let rel = (a.depth[k] - b.depth[k]).abs() / a.depth[k];
        if rel >= 1e-5 {
            problems.push(format!("pixel {k}: depth {} vs {}", a.depth[k], b.depth[k]));
        }
        if (a.normal[k] - b.normal[k]).length() >= 1e-4 {
            problems.push(format!(
                "pixel {k}: normal {} vs {}",
                a.normal[k], b.normal[k]
            ));
        }
        if a.albedo[k] != b.albedo[k] {
            problems.push(format!(
                "pixel {k}: albedo {} vs {}",
                a.albedo[k], b.albedo[k]
            ));
        }
    }
    if !problems.is_empty() || checked <= 1000 {
        let dir = write_failure_images("crosscheck/aovs", &rt, &ra, 1e-4);
        panic!(
            "{checked} interior pixels checked; {} problems, first {:?}; images (with AOVs) in {}",
            problems.len(),
            problems.first(),
            dir.display()
        );
    }
}

/// The area light's response at every pixel: the ray tracer's stratified
/// estimate at `samples` points against the rasterizer's dense 64×64 grid.
#[test]
fn area_light_estimate_converges_to_the_dense_grid() {
    let area = |samples| {
        Light::area(
            Vec3::new(1.0, 2.5, 2.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 0.5, -1.5),
            samples,
            Vec3::splat(0.9),
        )
    };
    let mut scene = Scene::default();
    let m = scene.add_material(shiny(Vec3::new(0.7, 0.5, 0.3)));
    scene
        .meshes
        .push(Mesh::new("ball", primitives::uv_sphere(1.0, 24, 16), m));
    scene.meshes.push(
        Mesh::new("floor", primitives::plane(6.0, 4), m)
            .with_transform(Mat4::from_translation(Vec3::new(0.0, -1.0, 0.0))),
    );
    scene.ambient = Vec3::splat(0.05);
    scene.camera.position = Vec3::new(0.0, 1.0, 4.0);
    let s = RenderSettings {
        area_sampling: AreaSampling::Jittered,
        ..settings(96, 72, ShadingModel::Phong)
    };

    scene.lights = vec![area(64 * 64)];
    let grid = raster_image(&scene, &s);
    let mut rmse = Vec::new();
    let counts = [4u32, 16, 64, 256];
    let mut last = None;
    for &n in &counts {
        scene.lights = vec![area(n)];
        let rt = glint::render(&scene, &s).unwrap().image;
        rmse.push(compare::compare(&rt, &grid, 1e-3, false).unwrap().rmse);
        last = Some(rt);
    }
    let write = || {
        let rt = last.as_ref().unwrap();
        write_failure_images("crosscheck/area-estimate", rt, &grid, 1e-3)
            .display()
            .to_string()
    };
    let ratios: Vec<f64> = rmse.windows(2).map(|w| w[0] / w[1]).collect();
    let figures: Vec<String> = counts
        .iter()
        .zip(&rmse)
        .map(|(n, r)| format!("{n}: {r:.3e}"))
        .collect();
    println!(
        "area light: RMSE against the 64×64 grid by samples {}; falls by {ratios:.2?} per 4× samples",
        figures.join(", ")
    );
    // 1/sqrt(samples) would fall by 2 per 4× samples; stratified sampling
    // of a smooth integrand falls faster (toward 4, i.e. 1/samples), and
    // the horizon and highlight edges pull it back toward 2.
    for (k, r) in ratios.iter().enumerate() {
        assert!(
            (1.6..=5.0).contains(r),
            "RMSE fell by {r:.2} from {} to {} samples: {rmse:?}; the 256-sample image and the grid in {}",
            counts[k],
            counts[k + 1],
            write()
        );
    }
    assert!(rmse[3] < 2e-3, "{rmse:?}; images in {}", write());
}

#[test]
fn the_crosscheck_can_fail() {
    // A scene where the backends must disagree: the rasterizer shows a
    // cube, the "ray tracer" image is empty. The comparison must flag the
    // triangles that differ away from edges.
    let mut scene = Scene::default();
    let m = scene.add_material(shiny(Vec3::ONE));
    scene.meshes.push(
        Mesh::new("cube", primitives::cube(1.5), m).with_transform(Mat4::from_rotation_y(0.4)),
    );
    let s = settings(80, 60, ShadingModel::Flat);
    let ra = raster_image(&scene, &s);
    let empty = Image::new(80, 60, ra.region, s.background, false);
    let f = compare::compare(&empty, &ra, INTERIOR_TOLERANCE, true)
        .unwrap()
        .ids
        .unwrap();
    assert!(f.differing_off_edge > 100, "{f:?}");
}

/// A fresh folder under the target directory for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("crosscheck-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn glint(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_glint"))
        .args(args)
        .output()
        .expect("the glint binary runs")
}

#[test]
fn render_both_and_compare_on_the_command_line() {
    let dir = temp_dir("cli");
    let scene = manifest().join("scenes/shading-models.toml");
    let out = dir.join("sm.exr");
    let o = glint(&[
        "render",
        scene.to_str().unwrap(),
        "--backend",
        "both",
        "--aov",
        "triangle",
        "--width",
        "120",
        "--height",
        "90",
        "-q",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (rt, ra, diff) = (
        dir.join("sm-raytrace.exr"),
        dir.join("sm-raster.exr"),
        dir.join("sm-diff.png"),
    );
    for f in [&rt, &ra, &diff] {
        assert!(f.is_file(), "{} is missing", f.display());
    }
    // Supersampled: the rasterizer takes the ray tracer's samples, and the
    // images still agree within the contract.
    let ss = dir.join("ss.png");
    let o = glint(&[
        "render",
        scene.to_str().unwrap(),
        "--backend",
        "both",
        "--spp",
        "4",
        "--width",
        "120",
        "--height",
        "90",
        "-o",
        ss.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("PASS"), "{text}");
    assert!(!String::from_utf8_lossy(&o.stderr).contains("ignored"));
    // Equal within the contract: exit 0, interior figures printed.
    let d2 = dir.join("d2.png");
    let o = glint(&[
        "compare",
        rt.to_str().unwrap(),
        ra.to_str().unwrap(),
        "--diff",
        d2.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{text}");
    assert!(text.contains("interior") && text.contains("PASS"), "{text}");
    assert!(d2.is_file());
    // A different image (Gouraud vs Phong): exit 3 with the reason.
    let gouraud = dir.join("g.exr");
    let o = glint(&[
        "render",
        scene.to_str().unwrap(),
        "--shading",
        "gouraud",
        "--aov",
        "triangle",
        "--width",
        "120",
        "--height",
        "90",
        "-q",
        "-o",
        gouraud.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let o = glint(&[
        "compare",
        rt.to_str().unwrap(),
        gouraud.to_str().unwrap(),
        "--tolerance",
        "1e-4",
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(3), "{text}");
    assert!(
        text.contains("FAIL") && text.contains("interior pixels are over the tolerance"),
        "{text}"
    );
    // Errors: exit 1 and a one-line message naming the culprit.
    let missing = dir.join("missing.exr");
    let o = glint(&["compare", rt.to_str().unwrap(), missing.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("missing.exr") && err.lines().count() == 1,
        "{err}"
    );
    let o = glint(&[
        "compare",
        rt.to_str().unwrap(),
        diff.to_str().unwrap(),
        "--max-share",
        "5",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--max-share"));
    let small = dir.join("small.png");
    let o = glint(&[
        "render",
        scene.to_str().unwrap(),
        "--width",
        "60",
        "--height",
        "45",
        "-q",
        "-o",
        small.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let o = glint(&["compare", small.to_str().unwrap(), diff.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("differ in size"), "{err}");
}

/// Textured scenes in the cross-check mode (textures.md: `bilinear`,
/// level 0), every shading model: every scene of `scenes/` that has a
/// texture (`textured.toml`, the BoxTextured asset, ...); the scenes' own
/// filter is checked by the test above.
#[test]
fn textured_scenes_agree_in_bilinear_mode() {
    let mut textured = Vec::new();
    for path in scene_files() {
        let loaded = glint::scene::load(&path, LoadOptions::default()).unwrap();
        let scene = &loaded.scene;
        if scene.textures.is_empty() {
            continue;
        }
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        for model in ShadingModel::ALL {
            let settings = RenderSettings {
                shading: model,
                texture_filter: TextureFilter::Bilinear,
                ..shrink(scene.render.settings())
            };
            crosscheck(&format!("{name} (bilinear)"), scene, &settings);
        }
        textured.push(name);
    }
    for needed in ["textured", "box-textured"] {
        assert!(
            textured.iter().any(|t| t == needed),
            "{needed}: {textured:?}"
        );
    }
}
