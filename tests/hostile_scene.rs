//! The inventory of bad scene files and command lines: each is refused
//! with one line on stderr that names the culprit (file, line, key), a
//! non-zero exit, no panic and no output file — or, for what is only
//! suspicious, rendered with a warning.

use std::path::{Path, PathBuf};
use std::process::Command;

fn temp_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("hostile-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

struct Outcome {
    ok: bool,
    stderr: String,
    output_exists: bool,
}

fn render_file(dir: &Path, scene: &Path, extra: &[&str]) -> Outcome {
    let out = dir.join("out.png");
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .arg("render")
        .arg(scene)
        .arg("-o")
        .arg(&out)
        .args(extra)
        .output()
        .expect("glint runs");
    Outcome {
        ok: o.status.success(),
        stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
        output_exists: out.exists(),
    }
}

fn render_text(name: &str, text: &str, extra: &[&str]) -> Outcome {
    let dir = temp_dir(name);
    let scene = dir.join("bad.toml");
    std::fs::write(&scene, text).unwrap();
    render_file(&dir, &scene, extra)
}

fn assert_refused(case: &str, o: &Outcome, expected: &[&str]) {
    assert!(!o.ok, "{case}: must fail, stderr: {}", o.stderr);
    assert!(
        !o.stderr.contains("panicked"),
        "{case}: panic: {}",
        o.stderr
    );
    assert_eq!(
        o.stderr.trim_end().lines().count(),
        1,
        "{case}: one line: {}",
        o.stderr
    );
    assert!(!o.output_exists, "{case}: no output file");
    for e in expected {
        assert!(
            o.stderr.contains(e),
            "{case}: expected {e:?} in: {}",
            o.stderr
        );
    }
}

/// (case, scene text, what the message must contain)
const REFUSED: &[(&str, &str, &[&str])] = &[
    (
        "syntax error",
        "[camera]\nfov_y = = 3\n",
        &["bad.toml:2:", "TOML syntax error"],
    ),
    (
        "unknown key",
        "[render]\nwidht = 3\n",
        &["bad.toml:2:", "render.widht", "unknown key"],
    ),
    (
        "unknown table",
        "[lighting]\n",
        &["bad.toml:1:", "lighting", "unknown key"],
    ),
    (
        "wrong type",
        "[render]\nwidth = \"wide\"\n",
        &["bad.toml:2:", "render.width", "expected an integer"],
    ),
    (
        "wrong type in array",
        "[ambient]\nintensity = [0.1, \"x\", 0.3]\n",
        &["bad.toml:2:", "ambient.intensity", "element 1"],
    ),
    (
        "bad shading",
        "[render]\nshading = \"toon\"\n",
        &["bad.toml:2:", "render.shading", "\"toon\""],
    ),
    (
        "bad light type",
        "[[lights]]\ntype = \"spot\"\n",
        &["bad.toml:2:", "lights[0].type", "\"spot\""],
    ),
    (
        "bad primitive",
        "[[objects]]\nprimitive = \"teapot\"\n",
        &["bad.toml:2:", "objects[0].primitive", "\"teapot\""],
    ),
    (
        "nan number",
        "[camera]\nfov_y = nan\n",
        &["bad.toml:2:", "camera.fov_y", "finite"],
    ),
    (
        "infinite number",
        "[camera]\nposition = [inf, 0, 4]\n",
        &["bad.toml:2:", "camera.position", "finite"],
    ),
    (
        "zero direction",
        "[[lights]]\ntype = \"directional\"\ndirection = [0, 0, 0]\n",
        &["bad.toml:3:", "lights[0].direction", "non-zero"],
    ),
    (
        "zero up",
        "[camera]\nup = [0, 0, 0]\n",
        &["bad.toml:2:", "camera.up", "non-zero"],
    ),
    (
        "up parallel to view",
        "[camera]\nposition = [0, 0, 4]\nup = [0, 0, 2]\n",
        &["bad.toml:3:", "camera.up", "parallel"],
    ),
    (
        "target at the eye",
        "[camera]\nposition = [1, 1, 1]\ntarget = [1, 1, 1]\n",
        &["bad.toml:3:", "camera.target"],
    ),
    (
        "zero shininess",
        "[materials.m]\nshininess = 0\n",
        &["bad.toml:2:", "materials.m.shininess", "greater than 0"],
    ),
    (
        "negative shininess",
        "[materials.m]\nshininess = -4.0\n",
        &["bad.toml:2:", "materials.m.shininess"],
    ),
    (
        "zero-area area light",
        "[[lights]]\ntype = \"area\"\ncenter = [0, 3, 0]\nedge_u = [1, 0, 0]\nedge_v = [2, 0, 0]\n",
        &["lights[0].edge_v", "zero area"],
    ),
    (
        "zero samples",
        "[[lights]]\ntype = \"area\"\ncenter = [0, 3, 0]\nedge_u = [1, 0, 0]\nedge_v = [0, 0, 1]\nsamples = 0\n",
        &["bad.toml:6:", "lights[0].samples", "out of range"],
    ),
    (
        "fov 0",
        "[camera]\nfov_y = 0\n",
        &["bad.toml:2:", "camera.fov_y", "between 0 and 180"],
    ),
    (
        "fov 180",
        "[camera]\nfov_y = 180\n",
        &["camera.fov_y", "between 0 and 180"],
    ),
    (
        "near >= far",
        "[camera]\nnear = 10\nfar = 5\n",
        &["bad.toml:3:", "camera.far", "greater than near"],
    ),
    (
        "near 0",
        "[camera]\nnear = 0\n",
        &["bad.toml:2:", "camera.near"],
    ),
    (
        "width 0",
        "[render]\nwidth = 0\n",
        &["bad.toml:2:", "render.width", "out of range"],
    ),
    (
        "absurd width",
        "[render]\nwidth = 10000000\n",
        &["bad.toml:2:", "render.width", "out of range"],
    ),
    (
        "too many pixels",
        "[render]\nwidth = 20000\nheight = 20000\n",
        &["render.height", "limit", "2^28"],
    ),
    (
        "missing material",
        "[[objects]]\nprimitive = \"cube\"\nmaterial = \"gold\"\n",
        &["bad.toml:3:", "objects[0].material", "\"gold\""],
    ),
    (
        "neither mesh nor primitive",
        "[[objects]]\nname = \"x\"\n",
        &["bad.toml:1:", "objects[0]", "needs mesh"],
    ),
    (
        "both mesh and primitive",
        "[[objects]]\nmesh = \"a.glb\"\nprimitive = \"cube\"\n",
        &["objects[0].primitive", "not both"],
    ),
    (
        "light without type",
        "[[lights]]\nposition = [0, 1, 0]\n",
        &["bad.toml:1:", "lights[0]", "needs a type"],
    ),
    (
        "directional without direction",
        "[[lights]]\ntype = \"directional\"\n",
        &["lights[0]", "needs a direction"],
    ),
    (
        "zero scale",
        "[[objects]]\nprimitive = \"cube\"\nscale = [1, 0, 1]\n",
        &["bad.toml:3:", "objects[0].scale", "zero"],
    ),
    (
        "too many triangles",
        "[[objects]]\nprimitive = \"torus\"\nsegments = 65536\nsides = 65536\n",
        &["objects[0].sides", "triangles", "limit"],
    ),
    (
        "negative seed",
        "[render]\nseed = -1\n",
        &["bad.toml:2:", "render.seed"],
    ),
    (
        "key of the wrong light",
        "[[lights]]\ntype = \"directional\"\ndirection = [0, 1, 0]\nsamples = 4\n",
        &["bad.toml:4:", "lights[0].samples", "unknown key"],
    ),
    (
        "missing glTF file",
        "[[objects]]\nmesh = \"nowhere.glb\"\n",
        &["nowhere.glb"],
    ),
];

#[test]
fn every_bad_scene_is_refused_naming_its_culprit() {
    for (k, (case, text, expected)) in REFUSED.iter().enumerate() {
        let o = render_text(&format!("case{k}"), text, &[]);
        assert_refused(case, &o, expected);
    }
}

#[test]
fn bad_files_are_refused() {
    let dir = temp_dir("files");
    let missing = dir.join("missing.toml");
    assert_refused(
        "missing",
        &render_file(&dir, &missing, &[]),
        &["missing.toml", "cannot read"],
    );
    let folder = dir.join("folder.toml");
    std::fs::create_dir_all(&folder).unwrap();
    assert_refused(
        "folder",
        &render_file(&dir, &folder, &[]),
        &["folder.toml", "is a folder"],
    );
    let empty = dir.join("empty.toml");
    std::fs::write(&empty, "").unwrap();
    assert_refused(
        "empty",
        &render_file(&dir, &empty, &[]),
        &["empty.toml", "empty"],
    );
    let binary = dir.join("binary.toml");
    std::fs::write(&binary, [0u8, 159, 146, 150, 255, 0, 1]).unwrap();
    assert_refused(
        "binary",
        &render_file(&dir, &binary, &[]),
        &["binary.toml", "UTF-8"],
    );
    let other = dir.join("scene.txt");
    std::fs::write(&other, "[render]\n").unwrap();
    assert_refused(
        "extension",
        &render_file(&dir, &other, &[]),
        &["scene.txt", "unknown scene type"],
    );
    // A device is not a regular file (and reading /dev/zero would never end).
    let device = dir.join("zero.toml");
    std::os::unix::fs::symlink("/dev/zero", &device).unwrap();
    assert_refused(
        "device",
        &render_file(&dir, &device, &[]),
        &["zero.toml", "not a regular file"],
    );
}

#[test]
fn bad_command_lines_are_refused() {
    let text =
        "[[objects]]\nprimitive = \"cube\"\n[[lights]]\ntype = \"point\"\nposition = [0, 0, 5]\n";
    let cases: &[(&str, &[&str], &[&str])] = &[
        ("width 0", &["--width", "0"], &["--width 0", "out of range", "1..=65536"]),
        ("spp 0", &["--spp", "0"], &["--spp 0", "out of range"]),
        ("threads 0", &["--threads", "0"], &["--threads"]),
        ("bad aov", &["--aov", "depth,motion"], &["\"motion\""]),
        ("tile index", &["--tile", "3/3"], &["--tile 3/3"]),
        (
            "pixel bounds",
            &["--pixel-bounds", "0,1000,0,10"],
            &["--pixel-bounds"],
        ),
    ];
    for (k, (case, extra, expected)) in cases.iter().enumerate() {
        let o = render_text(&format!("cli{k}"), text, extra);
        assert_refused(case, &o, expected);
    }
    let dir = temp_dir("ext");
    let scene = dir.join("s.toml");
    std::fs::write(&scene, text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .arg("render")
        .arg(&scene)
        .args(["-o", dir.join("x.jpg").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains(".png or .exr"));
    assert!(!dir.join("x.jpg").exists());
}

#[test]
fn suspicious_scenes_render_with_a_warning() {
    let cases: &[(&str, &str, &str)] = &[
        (
            "kd above 1",
            "[materials.m]\nkd = [1.5, 0, 0]\n[[objects]]\nprimitive = \"cube\"\nmaterial = \"m\"\n[[lights]]\ntype = \"point\"\nposition = [0, 0, 5]\n",
            "bad.toml:2: materials.m.kd",
        ),
        (
            "negative intensity",
            "[[lights]]\ntype = \"point\"\nposition = [0, 0, 5]\ndiffuse = [-1, 0, 0]\n[[objects]]\nprimitive = \"cube\"\n",
            "lights[0].diffuse",
        ),
        (
            "no objects",
            "[[lights]]\ntype = \"point\"\nposition = [0, 0, 5]\n",
            "no objects",
        ),
        (
            "no lights",
            "[[objects]]\nprimitive = \"cube\"\n",
            "no lights",
        ),
    ];
    for (k, (case, text, expected)) in cases.iter().enumerate() {
        let o = render_text(&format!("warn{k}"), text, &[]);
        assert!(o.ok, "{case}: {}", o.stderr);
        assert!(o.output_exists, "{case}: rendered");
        assert!(
            o.stderr.contains("warning") && o.stderr.contains(expected),
            "{case}: {}",
            o.stderr
        );
    }
}

#[test]
fn a_missing_output_folder_is_created() {
    let dir = temp_dir("outdir");
    let scene = dir.join("s.toml");
    std::fs::write(&scene, "[[objects]]\nprimitive = \"cube\"\n").unwrap();
    let out = dir.join("deep/er/x.png");
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.is_file());
    // No temporary file is left beside it.
    let names: Vec<_> = std::fs::read_dir(out.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
}

#[test]
fn a_scene_too_big_for_the_memory_is_refused_before_it_is_built() {
    let dir = temp_dir("memory");
    let scene = dir.join("big.toml");
    std::fs::write(
        &scene,
        "[[objects]]\nprimitive = \"icosphere\"\nsubdivisions = 8\n[[lights]]\ntype = \"point\"\nposition = [0, 0, 5]\n",
    )
    .unwrap();
    let out = dir.join("out.png");
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .env("GLINT_MAX_MEMORY", "64M")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        stderr.contains("1310720 triangles") && stderr.contains("GiB of memory is available"),
        "{stderr}"
    );
    assert!(!out.exists());
}
