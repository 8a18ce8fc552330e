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
        // From an empty folder: the scenes and meshes are the binary's own.
        let empty = Path::new(env!("CARGO_TARGET_TMPDIR")).join("gallery-cwd");
        let _ = std::fs::remove_dir_all(&empty);
        std::fs::create_dir_all(&empty).unwrap();
        // No oracle: the scene programs' OpenGL column says how to get one.
        let o = Command::new(env!("CARGO_BIN_EXE_glint"))
            .current_dir(&empty)
            .env_remove("GLINT_GL_PYTHON")
            .env_remove("GLINT_GL_ORACLE")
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
    assert!(
        html.contains("&lt;built-in&gt;/still.toml"),
        "the built-in scenes, run from an empty folder"
    );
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

/// The scene programs of `scenes/shaders/`: their stems.
fn programs() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(manifest().join("scenes/shaders"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The page's part for the program `stem`.
fn program_part<'a>(html: &'a str, stem: &str) -> &'a str {
    let start = html
        .find(&format!("<div class=\"program\" id=\"program-{stem}\">"))
        .unwrap_or_else(|| panic!("the program {stem} is not on the page"));
    let rest = &html[start..];
    &rest[..rest[1..]
        .find("<div class=\"program\"")
        .map_or(rest.len(), |e| e + 1)]
}

#[test]
fn the_scene_programs_section_shows_glint_and_says_how_to_get_opengl() {
    let out = gallery();
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(
        html.contains("<section id=\"programs\">"),
        "no programs section"
    );
    let stems = programs();
    for must in ["lecture-phong", "toon", "checker"] {
        assert!(
            stems.iter().any(|s| s == must),
            "scenes/shaders/{must}.toml: {stems:?}"
        );
    }
    for stem in &stems {
        let part = program_part(&html, stem);
        let src = format!("program-{stem}-raytrace.png");
        assert!(
            part.contains(&format!("<img src=\"{src}\"")),
            "{stem}: no ray-traced image"
        );
        let img = image::open(out.join(&src)).unwrap_or_else(|e| panic!("{src}: {e}"));
        assert!(img.width() > 0);
        // Not a blank picture: the program drew something.
        let rgb = img.to_rgb8();
        let first = *rgb.get_pixel(0, 0);
        assert!(rgb.pixels().any(|p| *p != first), "{src} is one colour");
        if stem != "phong-shadows" {
            let src = format!("program-{stem}-raster.png");
            assert!(
                part.contains(&format!("<img src=\"{src}\"")),
                "{stem}: no raster image"
            );
            image::open(out.join(&src)).unwrap_or_else(|e| panic!("{src}: {e}"));
        } else {
            assert!(part.contains("the rasterizer refuses it"), "{part}");
        }
        assert!(
            !part.contains("-opengl.png"),
            "{stem}: an OpenGL image without the oracle"
        );
        assert!(
            part.contains("<b>OpenGL</b>: needs the OpenGL oracle"),
            "{part}"
        );
    }
    let status = &html[html
        .find("id=\"opengl-status\"")
        .expect("the OpenGL status line")..];
    let status = &status[..status.find("</p>").unwrap()];
    for needle in [
        "needs the GL oracle",
        "GLINT_GL_PYTHON",
        "--gl-python",
        "requirements.txt",
    ] {
        assert!(
            status.contains(needle),
            "the status names {needle:?}: {status}"
        );
    }
}

/// With the oracle (GLINT_GL_PYTHON, or the repository's venv), the
/// section shows OpenGL's image and the difference of each program, and
/// the figures are within the contract's tolerance.
#[test]
fn the_scene_programs_section_shows_opengl_with_the_oracle() {
    let required = std::env::var("GLINT_REQUIRE_GL").is_ok_and(|v| v == "1");
    let py = std::env::var_os("GLINT_GL_PYTHON")
        .map(PathBuf::from)
        .or_else(|| {
            Some(manifest().join("target/gl-oracle-venv/bin/python")).filter(|p| p.exists())
        });
    let Some(py) = py else {
        assert!(
            !required,
            "GLINT_REQUIRE_GL=1 but GLINT_GL_PYTHON is not set"
        );
        eprintln!("skipped: no GL oracle Python (set GLINT_GL_PYTHON)");
        return;
    };
    let tmp = Path::new(env!("CARGO_TARGET_TMPDIR")).join("gallery-gl");
    let _ = std::fs::remove_dir_all(&tmp);
    let scenes = tmp.join("scenes");
    std::fs::create_dir_all(scenes.join("shaders")).unwrap();
    // One quick top-level scene, and every program.
    std::fs::copy(
        manifest().join("scenes/webgl-point.toml"),
        scenes.join("webgl-point.toml"),
    )
    .unwrap();
    for e in std::fs::read_dir(manifest().join("scenes/shaders")).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, scenes.join("shaders").join(p.file_name().unwrap())).unwrap();
    }
    let out = tmp.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .args(["gallery", "--quiet", "--scenes"])
        .arg(&scenes)
        .arg("--out")
        .arg(&out)
        .arg("--gl-python")
        .arg(&py)
        .arg("--gl-oracle")
        .arg(manifest().join("tools/gl-oracle/oracle.py"))
        .output()
        .expect("glint runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    if html.contains("needs the GL oracle") {
        assert!(
            !required,
            "GLINT_REQUIRE_GL=1 but the oracle does not run: {html}"
        );
        eprintln!("skipped: the GL oracle does not run here");
        return;
    }
    for stem in programs().iter().filter(|s| *s != "phong-shadows") {
        let part = program_part(&html, stem);
        for what in ["raytrace", "raster", "opengl", "diff"] {
            let src = format!("program-{stem}-{what}.png");
            assert!(
                part.contains(&format!("<img src=\"{src}\"")),
                "{stem}: no {what} image: {part}"
            );
            image::open(out.join(&src)).unwrap_or_else(|e| panic!("{src}: {e}"));
        }
        for who in ["ray", "raster"] {
            let line = &part[part
                .find(&format!("{who} − OpenGL: interior max"))
                .unwrap_or_else(|| panic!("{stem}: no {who} figures: {part}"))..];
            let line = &line[..line.find("<br>").or(line.find("</figcaption>")).unwrap()];
            assert!(line.contains("matches OpenGL"), "{stem}: {line}");
        }
    }
    // The shadowed program: OpenGL has no glint_visibility, and says so.
    let part = program_part(&html, "phong-shadows");
    assert!(
        part.contains("<b>OpenGL</b>: OpenGL could not render it"),
        "{part}"
    );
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
