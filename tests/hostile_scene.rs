//! The inventory of bad scene files and command lines: each is refused
//! with one line on stderr that names the culprit (file, line, key), a
//! non-zero exit, no panic and no output file — or, for what is only
//! suspicious, rendered with a warning.

mod hostile;

use std::path::{Path, PathBuf};
use std::process::Command;

use hostile::round1::REFUSED;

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
        (
            "width 0",
            &["--width", "0"],
            &["--width 0", "out of range", "1..=65536"],
        ),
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
