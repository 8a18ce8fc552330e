//! Issue 11's must-show: a mipmapped 1-spp render of a checkerboard plane
//! receding to the horizon (`scenes/aliasing/checker-horizon.toml`) has far less
//! aliasing than a bilinear one, in both backends.
//!
//! The measure: the RMSE over every pixel and channel (linear colour)
//! against a many-spp **bilinear** render, the pixel-area average of the
//! level-0 texture, made without the mipmapped code under test. Two such
//! references: the ray tracer's at 256 spp, and the rasterizer's at the
//! ray tracer's 64 sample positions (`PixelSamples::RayTracer`, a second
//! backend and sample set for the same average). Far from the camera
//! a pixel covers many checks: 1-spp bilinear picks one texel there
//! (moiré, error up to ±0.5 around the 0.5 grey), mipmapped averages them.

use std::path::PathBuf;

use glint::film::Image;
use glint::prelude::*;
use glint::scene::toml::LoadOptions;
use glint::settings::{PixelSamples, TextureFilter};

/// Mipmapped RMSE must be at most this share of bilinear's.
const MAX_RATIO: f64 = 0.5;

fn scene() -> Scene {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/aliasing/checker-horizon.toml");
    glint::scene::load(&path, LoadOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .scene
}

fn render(scene: &Scene, backend: Backend, filter: TextureFilter, spp: u32) -> Image {
    let s = RenderSettings {
        backend,
        texture_filter: filter,
        spp,
        raster_samples: PixelSamples::RayTracer,
        ..scene.render.settings()
    };
    glint::render(scene, &s).unwrap().image
}

/// Root mean square difference over every pixel and channel.
fn rmse(a: &Image, b: &Image) -> f64 {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let sum: f64 = a
        .rgb
        .iter()
        .zip(&b.rgb)
        .map(|(p, q)| {
            let d = (*p - *q).as_dvec3();
            d.dot(d)
        })
        .sum();
    (sum / (3 * a.rgb.len()) as f64).sqrt()
}

#[test]
fn mipmapped_aliases_far_less_than_bilinear_in_both_backends() {
    let scene = scene();
    let (w, h) = (
        scene.render.settings().width,
        scene.render.settings().height,
    );
    assert_eq!((w, h), (256, 160), "the scene's size changed");
    let refs = [
        (
            "ray tracer 256 spp bilinear",
            render(&scene, Backend::RayTrace, TextureFilter::Bilinear, 256),
        ),
        (
            "rasterizer 64 spp bilinear",
            render(&scene, Backend::Raster, TextureFilter::Bilinear, 64),
        ),
    ];
    // the two references are the same average up to sampling noise
    let between = rmse(&refs[0].1, &refs[1].1);
    println!("checker-horizon {w}×{h}: RMSE between the references {between:.4}");
    assert!(between < 0.01, "the references disagree: RMSE {between}");
    let mut failures = Vec::new();
    for backend in [Backend::RayTrace, Backend::Raster] {
        let bilinear = render(&scene, backend, TextureFilter::Bilinear, 1);
        let mipmapped = render(&scene, backend, TextureFilter::Mipmapped, 1);
        for (name, reference) in &refs {
            let (b, m) = (rmse(&bilinear, reference), rmse(&mipmapped, reference));
            println!(
                "{backend:?} 1 spp against the {name}: bilinear RMSE {b:.4}, mipmapped {m:.4} ({:.2}×)",
                m / b
            );
            if m.is_nan() || m > MAX_RATIO * b {
                failures.push(format!("{backend:?} vs {name}: {m} > {MAX_RATIO} × {b}"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
