//! glint outside its repository (issue 16): exit codes scripts can trust,
//! `--set` overrides with the file's checks, limits applied alike from the
//! file, `--set` and the flags, region PNGs that say where they belong, one
//! throughput vocabulary, `compare --metric flip`, the help text, the
//! README's first commands, and the gallery from any folder.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn glint(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_glint"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("glint runs")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("outside-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const SCENE: &str = r#"
[render]
width = 40
height = 30

[camera]
position = [0.0, 1.0, 4.0]

[ambient]
intensity = [0.2, 0.2, 0.2]

[[lights]]
type = "point"
position = [2.0, 3.0, 4.0]
diffuse = [0.8, 0.8, 0.8]

[materials.red]
kd = [0.9, 0.1, 0.1]
ks = [0.5, 0.5, 0.5]

[[objects]]
primitive = "icosphere"
subdivisions = 2
material = "red"
"#;

fn scene(dir: &Path) -> &'static str {
    std::fs::write(dir.join("s.toml"), SCENE).unwrap();
    "s.toml"
}

#[test]
fn exit_codes_0_1_2_3() {
    let d = temp_dir("exit");
    let s = scene(&d);
    assert_eq!(
        glint(&d, &["render", s, "-o", "a.png", "-q"]).status.code(),
        Some(0)
    );
    assert_eq!(
        glint(&d, &["render", s, "-o", "b.png", "-q", "--shading", "flat"])
            .status
            .code(),
        Some(0)
    );
    // 1: bad input (a scene error, a missing file, a refused limit).
    let o = glint(&d, &["render", "missing.toml", "-o", "x.png"]);
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    assert_eq!(
        glint(&d, &["render", s, "--width", "100000"]).status.code(),
        Some(1)
    );
    assert_eq!(
        glint(&d, &["compare", "a.png", "nowhere.png"])
            .status
            .code(),
        Some(1)
    );
    // 2: bad usage (clap).
    assert_eq!(
        glint(&d, &["render", s, "--no-such-flag"]).status.code(),
        Some(2)
    );
    assert_eq!(
        glint(&d, &["render", s, "--backend", "gl"]).status.code(),
        Some(2)
    );
    assert_eq!(glint(&d, &["frobnicate"]).status.code(), Some(2));
    // 0 and 3: a comparison that passes and one that fails.
    assert_eq!(
        glint(&d, &["compare", "a.png", "a.png"]).status.code(),
        Some(0)
    );
    let o = glint(&d, &["compare", "a.png", "b.png"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("FAIL"));
    assert_eq!(o.status.code(), Some(3));
    // --backend both: PASS is 0; FAIL (shadows the rasterizer lacks) is 3.
    let o = glint(
        &d,
        &["render", s, "--backend", "both", "-o", "both.png", "-q"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    std::fs::write(
        d.join("shadow.toml"),
        "[render]\nwidth = 40\nheight = 30\nshadows = true\n[camera]\nposition = [0, 3, 4]\n[[lights]]\ntype = \"point\"\nposition = [0, 4, 0]\n[[objects]]\nprimitive = \"cube\"\nscale = [0.5, 0.5, 0.5]\n[[objects]]\nprimitive = \"plane\"\nsize = 8\ntranslation = [0, -0.5, 0]\n",
    )
    .unwrap();
    let o = glint(
        &d,
        &["render", "shadow.toml", "--backend", "both", "-o", "sh.png"],
    );
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("result      FAIL"), "{out}");
    assert_eq!(o.status.code(), Some(3), "never 0 after FAIL");
    // --quiet prints no verdict, but the status still says it.
    let o = glint(
        &d,
        &[
            "render",
            "shadow.toml",
            "--backend",
            "both",
            "-o",
            "sh.png",
            "-q",
        ],
    );
    assert_eq!(o.status.code(), Some(3));
}

#[test]
fn set_overrides_with_the_file_s_checks_and_precedence() {
    let d = temp_dir("set");
    let s = scene(&d);
    let stats = |args: &[&str]| -> serde_json::Value {
        let mut a = vec!["render", s, "-o", "x.png", "-q", "--stats"];
        a.extend_from_slice(args);
        let o = glint(&d, &a);
        assert!(o.status.success(), "{}", err(&o));
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        serde_json::from_str(text.lines().last().unwrap()).unwrap()
    };
    let v = stats(&["--set", "render.spp=3", "--set", "render.width=20"]);
    assert_eq!(
        (v["spp"].as_u64(), v["width"].as_u64()),
        (Some(3), Some(20))
    );
    // file < --set < dedicated flags.
    let v = stats(&["--set", "render.spp=3", "--spp", "2"]);
    assert_eq!(v["spp"].as_u64(), Some(2));
    let v = stats(&["--set", "render.shading=flat"]);
    assert_eq!(v["shading"], "flat");
    // Values change the image: a red light, a narrower field of view.
    let base = std::fs::read(d.join("x.png")).unwrap();
    for set in [
        "lights[0].diffuse=[1,0,0]",
        "camera.fov_y=30",
        "materials.red.kd=[0,1,0]",
    ] {
        let o = glint(
            &d,
            &[
                "render",
                s,
                "-o",
                "y.png",
                "-q",
                "--set",
                set,
                "--shading",
                "flat",
            ],
        );
        assert!(o.status.success(), "{set}: {}", err(&o));
        assert_ne!(
            std::fs::read(d.join("y.png")).unwrap(),
            base,
            "{set} changes the image"
        );
    }
    // The same messages as the file, naming --set.
    for (set, expect) in [
        (
            "render.spp=0",
            "--set render.spp=0: render.spp: 0 is out of range: it must be in 1..=65536",
        ),
        (
            "render.width=100000",
            "render.width: 100000 is out of range: it must be in 1..=65536",
        ),
        (
            "lights[0].diffuse=\"red\"",
            "lights[0].diffuse: expected an array of 3 numbers, found the string \"red\"",
        ),
        (
            "camera.fov_y=180",
            "camera.fov_y: must lie strictly between 0 and 180 degrees",
        ),
        ("render.spp=[1,", "the value is not a TOML value"),
        ("render.sp=4", "render.sp: unknown key"),
        (
            "lights[7].diffuse=[1,0,0]",
            "lights[7].diffuse: names nothing this scene reads",
        ),
        ("nowhere.x=1", "nowhere: unknown key"),
    ] {
        let o = glint(&d, &["render", s, "-o", "z.png", "--set", set]);
        let e = err(&o);
        assert_eq!(o.status.code(), Some(1), "{set}: {e}");
        assert!(e.contains(expect), "{set}: {e}");
        assert_eq!(e.trim_end().lines().count(), 1, "{e}");
        assert!(!d.join("z.png").exists());
    }
    // The file's own message for the same value, for comparison.
    std::fs::write(d.join("bad.toml"), "[render]\nspp = 0\n").unwrap();
    let e = err(&glint(&d, &["render", "bad.toml", "-o", "z.png"]));
    assert!(
        e.contains("bad.toml:2: render.spp: 0 is out of range: it must be in 1..=65536"),
        "{e}"
    );
    // A glTF model takes render.* values.
    let o = glint(&d, &["render", "x.png", "-o", "z.png"]);
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn limits_apply_alike_from_file_set_and_flags() {
    let d = temp_dir("limits");
    let s = scene(&d);
    std::fs::write(d.join("wide.toml"), "[render]\nwidth = 100000\n").unwrap();
    let file = err(&glint(&d, &["render", "wide.toml", "-o", "x.png"]));
    let set = err(&glint(
        &d,
        &["render", s, "--set", "render.width=100000", "-o", "x.png"],
    ));
    let flag = err(&glint(
        &d,
        &["render", s, "--width", "100000", "-o", "x.png"],
    ));
    for e in [&file, &set, &flag] {
        assert!(
            e.contains("100000 is out of range: it must be in 1..=65536"),
            "{e}"
        );
    }
    assert!(file.contains("wide.toml:2: render.width"));
    assert!(set.contains("--set render.width=100000"));
    assert!(flag.contains("--width 100000"));
    for args in [["--spp", "65537"], ["--set", "render.spp=65537"]] {
        let e = err(&glint(&d, &["render", s, args[0], args[1], "-o", "x.png"]));
        assert!(
            e.contains("65537 is out of range: it must be in 1..=65536"),
            "{e}"
        );
    }
    for args in [
        vec!["--width", "20000", "--height", "20000"],
        vec![
            "--set",
            "render.width=20000",
            "--set",
            "render.height=20000",
        ],
    ] {
        let mut a = vec!["render", s, "-o", "x.png"];
        a.extend(args);
        let e = err(&glint(&d, &a));
        assert!(
            e.contains("limit of 268435456") && e.contains("2^28"),
            "{e}"
        );
    }
}

#[test]
fn region_pngs_carry_their_place_and_merge_to_the_whole_bytes() {
    let d = temp_dir("pngtiles");
    let s = scene(&d);
    let o = glint(&d, &["render", s, "-o", "whole.png", "-q"]);
    assert!(o.status.success());
    let mut tiles = Vec::new();
    for i in 0..3 {
        let t = format!("t{i}.png");
        let o = glint(
            &d,
            &["render", s, "--tile", &format!("{i}/3"), "-o", &t, "-q"],
        );
        assert!(o.status.success(), "{}", err(&o));
        tiles.push(t);
    }
    // The chunk, read by png's own decoder.
    let f = std::fs::File::open(d.join("t1.png")).unwrap();
    let reader = png::Decoder::new(std::io::BufReader::new(f))
        .read_info()
        .unwrap();
    let chunk = reader
        .info()
        .utf8_text
        .iter()
        .find(|c| c.keyword == "glint:region")
        .expect("the region chunk")
        .get_text()
        .unwrap();
    assert!(
        chunk.starts_with("x0=0\nx1=40\ny0=10\ny1=20\nwidth=40\nheight=30\nsrgb=false"),
        "{chunk}"
    );
    assert!(
        chunk.contains("scene=s.toml") && chunk.contains("tile=1/3"),
        "{chunk}"
    );
    let mut args = vec!["merge"];
    args.extend(tiles.iter().map(String::as_str));
    args.extend(["-o", "merged.png"]);
    let o = glint(&d, &args);
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(
        std::fs::read(d.join("merged.png")).unwrap(),
        std::fs::read(d.join("whole.png")).unwrap(),
        "merged PNG tiles are the whole render's bytes"
    );
    // A whole PNG says nothing about where it belongs: refused.
    let o = glint(&d, &["merge", "whole.png", "-o", "m2.png"]);
    let e = err(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        e.contains("whole.png") && e.contains("glint:region") && e.contains(".exr"),
        "{e}"
    );
    // PNG tiles merge only into a PNG, and not with --srgb.
    let mut a = vec!["merge"];
    a.extend(tiles.iter().map(String::as_str));
    a.extend(["-o", "m.exr"]);
    assert!(err(&glint(&d, &a)).contains("merge them into a .png"));
    // A tile from another render is refused by its settings.
    let o = glint(
        &d,
        &[
            "render",
            s,
            "--tile",
            "2/3",
            "--seed",
            "4",
            "-o",
            "other.png",
            "-q",
        ],
    );
    assert!(o.status.success());
    let e = err(&glint(
        &d,
        &["merge", "t0.png", "t1.png", "other.png", "-o", "m3.png"],
    ));
    assert!(
        e.contains("not tiles of the same render") && e.contains("seed = 0 vs 4"),
        "{e}"
    );
}

#[test]
fn stats_use_one_throughput_vocabulary() {
    let d = temp_dir("stats");
    let s = scene(&d);
    let run = |backend: &str| -> (serde_json::Value, String) {
        let o = glint(
            &d,
            &[
                "render",
                s,
                "-o",
                "x.png",
                "--stats",
                "--backend",
                backend,
                "--spp",
                "2",
                "--shadows",
            ],
        );
        assert!(o.status.success(), "{}", err(&o));
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        (
            serde_json::from_str(text.lines().last().unwrap()).unwrap(),
            err(&o),
        )
    };
    let (rt, line) = run("raytrace");
    assert_eq!(rt["camera_rays"].as_u64(), Some(40 * 30 * 2));
    assert_eq!(rt["samples"].as_u64(), Some(40 * 30 * 2));
    assert!(rt["shadow_rays"].as_u64().unwrap() > 0);
    assert_eq!(rt["fragments"].as_u64(), Some(0));
    assert!(rt["mrays_per_s"].as_f64().unwrap() > 0.0);
    assert!(rt["mfragments_per_s"].is_null());
    assert!(rt.get("primary_rays").is_none(), "renamed");
    assert!(
        line.contains("camera rays +") && line.contains("shadow rays") && line.contains("Mrays/s"),
        "{line}"
    );
    let (ra, stderr) = run("raster");
    // The summary line, not the warnings (which may say "no shadow rays").
    let line = stderr
        .lines()
        .find(|l| l.contains(" triangles, build "))
        .unwrap_or_else(|| panic!("no summary line: {stderr}"));
    assert!(ra["mrays_per_s"].is_null(), "the rasterizer has no rays");
    assert_eq!(ra["camera_rays"].as_u64(), Some(0));
    assert!(ra["fragments"].as_u64().unwrap() > 0);
    assert_eq!(ra["samples"].as_u64(), Some(40 * 30));
    assert!(ra["mfragments_per_s"].as_f64().unwrap() > 0.0);
    assert!(
        !line.contains("rays"),
        "the raster summary names no rays: {line}"
    );
    assert!(
        line.contains("fragments") && line.contains("Msamples/s"),
        "{line}"
    );
}

#[test]
fn compare_metric_flip() {
    let d = temp_dir("flip");
    let s = scene(&d);
    assert!(
        glint(&d, &["render", s, "-o", "a.exr", "-q"])
            .status
            .success()
    );
    assert!(
        glint(&d, &["render", s, "-o", "b.exr", "-q", "--shading", "flat"])
            .status
            .success()
    );
    let o = glint(&d, &["compare", "a.exr", "a.exr", "--metric", "flip"]);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert_eq!(o.status.code(), Some(0), "{out}");
    assert!(
        out.contains("  FLIP        mean 0.0000, median 0.0000, max 0.0000"),
        "{out}"
    );
    let o = glint(
        &d,
        &[
            "compare",
            "a.exr",
            "b.exr",
            "--metric",
            "flip",
            "--flip-map",
            "map.png",
        ],
    );
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let mean: f64 = out
        .lines()
        .find_map(|l| l.strip_prefix("  FLIP        mean "))
        .and_then(|r| r.split(',').next())
        .and_then(|m| m.parse().ok())
        .unwrap_or_else(|| panic!("{out}"));
    assert!(mean > 0.0 && mean < 1.0, "{out}");
    assert!(out.contains("(LDR-FLIP, sRGB, 67 px/degree)"), "{out}");
    let map = image::open(d.join("map.png")).unwrap();
    assert_eq!((map.width(), map.height()), (40, 30));
}

#[test]
fn help_says_what_bare_glint_does_and_the_readme_starts_with_it() {
    let d = temp_dir("help");
    let o = glint(&d, &["--help"]);
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    assert!(
        help.contains("With no command, `glint` renders the embedded default"),
        "{help}"
    );
    assert!(help.contains("out/default.png"), "{help}");
    assert!(
        help.contains("Exit status: 0 success; 1 bad input"),
        "{help}"
    );
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let first = readme
        .split("```sh\n")
        .nth(1)
        .unwrap()
        .split("```")
        .next()
        .unwrap();
    let commands: Vec<&str> = first
        .lines()
        .map(|l| l.split('#').next().unwrap().trim())
        .collect();
    assert_eq!(
        commands,
        ["cargo run --release", "cargo test --release"],
        "the README's first block"
    );
    assert!(
        readme.find("```sh").unwrap() < readme.find("## ").unwrap(),
        "shown before any section"
    );
}

/// The gallery from an empty folder is tests/gallery.rs (it runs there,
/// with the binary's own scenes and meshes); a `--scenes` folder that is
/// not there is an error.
#[test]
fn a_missing_scenes_folder_is_an_error() {
    let d = temp_dir("gallery");
    let o = glint(
        &d,
        &["gallery", "--quiet", "--out", "g", "--scenes", "nowhere"],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(err(&o).contains("nowhere"), "{}", err(&o));
}

/// `cargo install --path . --root <tmp>` gives a whole glint: from an
/// empty folder it renders the default scene and the gallery. Slow (a
/// release build into the install root, reusing target/): run with
/// `cargo test --release --test outside -- --ignored installed`.
#[test]
#[ignore]
fn an_installed_binary_is_whole() {
    let root = temp_dir("install-root");
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let o = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .current_dir(manifest)
        .args(["install", "--path", ".", "--locked", "--offline", "--root"])
        .arg(&root)
        .arg("--target-dir")
        .arg(manifest.join("target"))
        .output()
        .unwrap();
    assert!(o.status.success(), "cargo install: {}", err(&o));
    let bin = root.join("bin/glint");
    let empty = temp_dir("install-run");
    let o = Command::new(&bin).current_dir(&empty).output().unwrap();
    assert!(o.status.success(), "{}", err(&o));
    assert!(empty.join("out/default.png").is_file());
    let o = Command::new(&bin)
        .current_dir(&empty)
        .args(["gallery", "--quiet", "--out", "gallery"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", err(&o));
    let html = std::fs::read_to_string(empty.join("gallery/index.html")).unwrap();
    for scene in ["still", "shading-models", "light-area", "webgl-point"] {
        assert!(
            html.contains(&format!("<section id=\"{scene}\">")),
            "{scene}"
        );
    }
}
