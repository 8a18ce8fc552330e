//! The `glint` binary: the default render, determinism across thread
//! counts, `--stats`, and one-line errors on bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn glint() -> Command {
    Command::new(env!("CARGO_BIN_EXE_glint"))
}

fn run(cmd: &mut Command) -> Output {
    cmd.output().expect("the glint binary runs")
}

/// A fresh folder under the target directory for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const SCENE: &str = r#"
[render]
width = 48
height = 36
shading = "phong"
spp = 4

[camera]
position = [0.0, 1.0, 4.0]

[ambient]
intensity = [0.2, 0.2, 0.2]

[[lights]]
type = "area"
center = [2.0, 3.0, 2.0]
edge_u = [1.0, 0.0, 0.0]
edge_v = [0.0, 0.0, 1.0]
samples = 8

[materials.red]
kd = [0.9, 0.1, 0.1]
ks = [0.5, 0.5, 0.5]
shininess = 20

[[objects]]
primitive = "icosphere"
subdivisions = 2
material = "red"

[[objects]]
primitive = "plane"
size = 6.0
translation = [0.0, -1.0, 0.0]
"#;

#[test]
fn no_arguments_renders_the_default_scene_into_out() {
    let dir = temp_dir("default");
    let out = run(glint().current_dir(&dir));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("out/default.png"), "says where: {stdout}");
    let img = image::open(dir.join("out/default.png")).unwrap();
    assert_eq!((img.width(), img.height()), (3 * 360, 360));
    for model in ["flat", "gouraud", "phong"] {
        assert!(dir.join(format!("out/default-{model}.png")).is_file());
    }
}

#[test]
fn same_bytes_with_one_and_two_threads() {
    let dir = temp_dir("threads");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    for ext in ["png", "exr"] {
        let mut bytes = Vec::new();
        for threads in ["1", "2"] {
            let out = dir.join(format!("t{threads}.{ext}"));
            let mut cmd = glint();
            cmd.arg("render").arg(&scene).arg("-o").arg(&out);
            cmd.args(["--threads", threads, "--quiet", "--shadows"]);
            if ext == "exr" {
                cmd.args(["--aov", "depth,normal,albedo,triangle"]);
            }
            let o = run(&mut cmd);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            bytes.push(std::fs::read(&out).unwrap());
        }
        assert!(bytes[0] == bytes[1], "{ext}: 1 and 2 threads differ");
    }
    // A different seed changes the area-light and pixel samples.
    let out = dir.join("seed.png");
    let o = run(glint().arg("render").arg(&scene).arg("-o").arg(&out).args([
        "--seed",
        "7",
        "--quiet",
        "--shadows",
    ]));
    assert!(o.status.success());
    assert_ne!(
        std::fs::read(&out).unwrap(),
        std::fs::read(dir.join("t1.png")).unwrap()
    );
}

#[test]
fn stats_prints_one_json_object_last_on_stdout() {
    let dir = temp_dir("stats");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let o = run(glint()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(dir.join("x.png"))
        .args([
            "--stats", "--quiet", "--width", "32", "--height", "16", "--spp", "2",
        ]));
    assert!(o.status.success());
    let stdout = String::from_utf8_lossy(&o.stdout);
    let last = stdout.lines().last().unwrap();
    let v: serde_json::Value = serde_json::from_str(last).unwrap();
    assert_eq!(v["width"], 32);
    assert_eq!(v["height"], 16);
    assert_eq!(v["spp"], 2);
    assert_eq!(v["triangles"], 320 + 2);
    for key in ["build_ms", "render_ms", "total_ms", "peak_rss_mb"] {
        assert!(v[key].as_f64().unwrap() >= 0.0, "{key}");
    }
    assert!(o.stderr.is_empty(), "--quiet prints nothing on stderr");
    let img = image::open(dir.join("x.png")).unwrap();
    assert_eq!((img.width(), img.height()), (32, 16));
}

/// Runs glint on `scene_text` and returns its stderr, checking it failed
/// cleanly: non-zero exit, one line, no panic, no output file.
fn refuses(name: &str, scene_text: &str) -> String {
    let dir = temp_dir(name);
    let scene = dir.join("bad.toml");
    std::fs::write(&scene, scene_text).unwrap();
    refuses_file(&dir, &scene)
}

fn refuses_file(dir: &Path, scene: &Path) -> String {
    let out = dir.join("out.png");
    let o = run(glint().arg("render").arg(scene).arg("-o").arg(&out));
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "must fail: {stderr}");
    assert!(!stderr.contains("panicked"), "no panic: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
    assert!(stderr.starts_with("glint: error: "), "{stderr}");
    assert!(!out.exists(), "no output file");
    stderr
}

#[test]
fn a_missing_file_is_named() {
    let dir = temp_dir("missing");
    let e = refuses_file(&dir, &dir.join("nowhere.toml"));
    assert!(
        e.contains("nowhere.toml") && e.contains("cannot read"),
        "{e}"
    );
}

#[test]
fn a_toml_syntax_error_gives_file_and_line() {
    let e = refuses("syntax", "[camera]\nposition = [0, 0, 4]\nfov_y = = 3\n");
    assert!(e.contains("bad.toml:3:") && e.contains("syntax"), "{e}");
}

#[test]
fn an_unknown_key_gives_file_line_and_key() {
    let e = refuses("unknown", "[camera]\nposition = [0, 0, 4]\nfov = 30\n");
    assert!(e.contains("bad.toml:3: camera.fov: unknown key"), "{e}");
}

#[test]
fn a_wrong_type_gives_file_line_and_key() {
    let e = refuses(
        "type",
        "[[lights]]\ntype = \"point\"\nposition = [1, 2, 3]\ndiffuse = \"white\"\n",
    );
    assert!(
        e.contains("bad.toml:4: lights[0].diffuse: expected an array of 3 numbers"),
        "{e}"
    );
}

#[test]
fn a_bad_value_gives_file_line_and_key() {
    let e = refuses("value", "[render]\nshading = \"toon\"\n");
    assert!(
        e.contains("bad.toml:2: render.shading: unknown shading model \"toon\""),
        "{e}"
    );
    let e = refuses("fov", "[camera]\n\nfov_y = 180\n");
    assert!(e.contains("bad.toml:3: camera.fov_y"), "{e}");
    let e = refuses(
        "material",
        "[[objects]]\nprimitive = \"cube\"\nmaterial = \"gold\"\n",
    );
    assert!(
        e.contains("bad.toml:3: objects[0].material: no material named \"gold\""),
        "{e}"
    );
}

#[test]
fn a_file_that_is_not_gltf_is_refused() {
    let dir = temp_dir("notgltf");
    let model = dir.join("model.glb");
    std::fs::write(&model, b"this is not a glTF file at all").unwrap();
    let e = refuses_file(&dir, &model);
    assert!(e.contains("model.glb"), "{e}");
}

#[test]
fn the_output_may_not_overwrite_the_input() {
    // Only a link can make an image name point at the scene file.
    let dir = temp_dir("overwrite");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let link = dir.join("image.png");
    std::os::unix::fs::symlink(&scene, &link).unwrap();
    let o = run(glint().arg("render").arg(&scene).arg("-o").arg(&link));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(e.contains("would overwrite the input"), "{e}");
    assert_eq!(std::fs::read_to_string(&scene).unwrap(), SCENE);
}
