//! `glint gallery`: every scene on the page with its images, the page
//! loads every image in headless Chromium, and the README's pictures are
//! what the current code renders.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn manifest() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn sources(html: &str) -> Vec<String> {
    html.split("<img src=\"")
        .skip(1)
        .map(|s| s[..s.find('"').unwrap()].to_string())
        .collect()
}

/// Runs the gallery once for every test here (they share its output).
fn gallery() -> PathBuf {
    static ONCE: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    ONCE.get_or_init(|| {
        let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("gallery");
        let _ = std::fs::remove_dir_all(&out);
        let o = Command::new(env!("CARGO_BIN_EXE_glint"))
            .current_dir(manifest())
            .args(["gallery", "--quiet", "--out"])
            .arg(&out)
            .arg("--docs")
            .arg(out.join("docs"))
            .output()
            .expect("glint runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    })
    .clone()
}

#[test]
fn every_scene_is_on_the_page_with_all_its_images() {
    let out = gallery();
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let scenes: Vec<String> = std::fs::read_dir(manifest().join("scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    assert!(scenes.len() >= 12, "{scenes:?}");
    for s in &scenes {
        assert!(
            html.contains(&format!("<section id=\"{s}\">")),
            "{s} is on the page"
        );
        for backend in ["raytrace", "raster", "diff"] {
            let shown = ["flat", "gouraud", "phong"]
                .iter()
                .any(|m| html.contains(&format!("<img src=\"{s}-{m}-{backend}.png\"")));
            assert!(shown, "{s}: no {backend} image");
        }
    }
    let srcs = sources(&html);
    assert!(srcs.len() >= 3 * scenes.len());
    for src in &srcs {
        assert!(
            !src.contains("://") && !src.starts_with('/'),
            "relative: {src}"
        );
        let img = image::open(out.join(src)).unwrap_or_else(|e| panic!("{src}: {e}"));
        assert!(img.width() > 0 && img.height() > 0);
    }
    // The lecture's figures, by their captions.
    for needle in [
        "Flat, Gouraud and Phong",
        "star",
        "misses a highlight",
        "s = 1, 25, 50, 100",
        "first WebGL example",
        "second WebGL example",
        "Ambient, + diffuse, + specular",
        "Coloured lights",
        "Coloured materials",
        "point source",
        "parallel source",
        "fluorescent tube",
        "offline still",
    ] {
        assert!(html.contains(needle), "the page shows {needle:?}");
    }
}

#[test]
fn the_readme_pictures_are_what_the_code_renders() {
    let out = gallery();
    let readme = std::fs::read_to_string(manifest().join("README.md")).unwrap();
    // The gallery's pictures: `](docs/<scene>.png)` (docs/bench/ holds
    // the benchmark's plots, made by `glint bench`).
    let pictures: Vec<&str> = readme
        .split("](docs/")
        .skip(1)
        .map(|s| &s[..s.find(')').unwrap()])
        .filter(|p| p.ends_with(".png") && !p.contains('/'))
        .collect();
    assert!(pictures.len() >= 4, "{pictures:?}");
    for p in pictures {
        let (committed_path, fresh_path) =
            (manifest().join("docs").join(p), out.join("docs").join(p));
        let committed = std::fs::read(&committed_path).unwrap_or_else(|e| panic!("docs/{p}: {e}"));
        let fresh = std::fs::read(&fresh_path)
            .unwrap_or_else(|e| panic!("the gallery made no docs/{p}: {e}"));
        if committed != fresh {
            // The fresh picture as `actual`, the committed one as `expected`.
            let read = |path: &Path| glint::image_io::read(path).map(|r| r.image);
            let images = match (read(&fresh_path), read(&committed_path)) {
                (Ok(a), Ok(b)) => {
                    let name = format!("gallery/{}", p.trim_end_matches(".png"));
                    common::write_failure_images(&name, &a, &b, 1.0 / 255.0)
                        .display()
                        .to_string()
                }
                (a, b) => format!("none ({:?} / {:?})", a.err(), b.err()),
            };
            panic!(
                "docs/{p} is stale: regenerate with `cargo run --release -- gallery --docs docs` \
                 (images in {images})"
            );
        }
    }
}

#[test]
fn the_page_loads_every_image_in_headless_chromium() {
    let required = std::env::var("GLINT_REQUIRE_CHROMIUM").is_ok_and(|v| v == "1");
    let chromium = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        });
    let Some(chromium) = chromium else {
        assert!(
            !required,
            "GLINT_REQUIRE_CHROMIUM=1 but no chromium is installed"
        );
        eprintln!("skipped: no chromium (CI installs Debian's chromium and requires it)");
        return;
    };
    let out = gallery();
    let profile = Path::new(env!("CARGO_TARGET_TMPDIR")).join("chromium-profile");
    let flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
    ];
    let url = format!("file://{}", out.join("index.html").display());
    let dom = Command::new(chromium)
        .args(flags)
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(["--virtual-time-budget=10000", "--dump-dom"])
        .arg(&url)
        .output()
        .expect("chromium runs");
    let dom = String::from_utf8_lossy(&dom.stdout);
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let n = sources(&html).len();
    assert!(
        dom.contains(&format!("all {n} images loaded")),
        "the page's own check: {}",
        dom.split("id=\"image-check\"")
            .nth(1)
            .map(|s| &s[..s.len().min(300)])
            .unwrap_or("(missing)")
    );
    // A screenshot for people to look at.
    let shot = out.join("screenshot.png");
    let o = Command::new(chromium)
        .args(flags)
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(["--window-size=1400,2400", "--virtual-time-budget=10000"])
        .arg(format!("--screenshot={}", shot.display()))
        .arg(&url)
        .output()
        .expect("chromium runs");
    assert!(o.status.success());
    let img = image::open(&shot).expect("a screenshot PNG");
    assert_eq!((img.width(), img.height()), (1400, 2400));
}
