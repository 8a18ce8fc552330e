//! The GL oracle's plumbing for the tests that run it (`tests/gl_oracle.rs`,
//! `tests/gl_oracle_textured.rs`): where its Python and script are, whether
//! it can run (and whether it must: `GLINT_REQUIRE_GL=1`), how to run its
//! case generator, and the `glint render` call whose EXR it reads.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

/// The backends every oracle check runs.
pub const BACKENDS: [&str; 2] = ["raytrace", "raster"];

pub fn manifest_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn oracle_script() -> PathBuf {
    manifest_dir().join("tools/gl-oracle/oracle.py")
}

/// `$GLINT_GL_PYTHON`, else `target/gl-oracle-venv/bin/python` when it
/// exists, else `python3`.
pub fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("GLINT_GL_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = manifest_dir().join("target/gl-oracle-venv/bin/python");
    if venv.exists() {
        return venv;
    }
    PathBuf::from("python3")
}

/// `GLINT_REQUIRE_GL=1`: a missing oracle is a failure, not a skip.
pub fn required() -> bool {
    std::env::var("GLINT_REQUIRE_GL").is_ok_and(|v| v == "1")
}

/// The GL renderer's name, or why there is none.
pub fn probe(py: &Path) -> Result<String, String> {
    let out = Command::new(py)
        .arg(oracle_script())
        .arg("probe")
        .output()
        .map_err(|e| format!("cannot run {}: {e}", py.display()))?;
    if out.status.success() {
        Ok(String::from_utf8_lossy(&out.stdout).trim().to_string())
    } else {
        Err(String::from_utf8_lossy(&out.stderr).trim().to_string())
    }
}

/// The GL renderer, or `None` after printing why the test `test` is
/// skipped (a panic instead under `GLINT_REQUIRE_GL=1`).
pub fn renderer_or_skip(py: &Path, test: &str) -> Option<String> {
    match probe(py) {
        Ok(r) => Some(r),
        Err(why) => {
            let why = format!(
                "no OpenGL oracle ({}: {why}). Install it with `python3 -m venv \
                 target/gl-oracle-venv && target/gl-oracle-venv/bin/pip install -r \
                 tools/gl-oracle/requirements.txt` (and Mesa's EGL: apt-get install libegl1 \
                 libgl1 libegl-mesa0 libgl1-mesa-dri), or set GLINT_GL_PYTHON",
                py.display()
            );
            assert!(!required(), "GLINT_REQUIRE_GL=1 but {why}");
            println!("{test}: SKIPPED: {why}");
            eprintln!("{test}: SKIPPED: {why}");
            None
        }
    }
}

/// Runs the oracle's case generator (`tools/gl-oracle/make_cases.py`) into
/// `out_dir`; returns its manifest's `cases` array.
pub fn make_cases(py: &Path, out_dir: &Path) -> Vec<Value> {
    let out = Command::new(py)
        .arg(manifest_dir().join("tools/gl-oracle/make_cases.py"))
        .arg(out_dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "make_cases.py failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let manifest: Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("cases.json")).unwrap()).unwrap();
    manifest["cases"].as_array().unwrap().clone()
}

/// `glint render toml --backend B --shading M --spp 1 --no-shadows --aov
/// triangle --threads 1 -o out` (with `extra` arguments), asserting success.
pub fn run_glint_with(
    toml: &Path,
    backend: &str,
    model: &str,
    size: Option<(u32, u32)>,
    extra: &[&str],
    out: &Path,
) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_glint"));
    cmd.arg("render")
        .arg(toml)
        .args(["--backend", backend, "--shading", model, "--spp", "1"])
        .args(["--no-shadows", "--aov", "triangle", "--threads", "1", "-q"])
        .args(extra)
        .arg("-o")
        .arg(out);
    if let Some((w, h)) = size {
        cmd.args(["--width", &w.to_string(), "--height", &h.to_string()]);
    }
    let o = cmd.output().unwrap();
    assert!(
        o.status.success(),
        "glint render {} --backend {backend} --shading {model} {extra:?} failed: {}",
        toml.display(),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// [`run_glint_with`] without extra arguments.
pub fn run_glint(toml: &Path, backend: &str, model: &str, size: Option<(u32, u32)>, out: &Path) {
    run_glint_with(toml, backend, model, size, &[], out);
}

/// Runs `oracle.py batch` on the jobs in `manifest` (written to
/// `manifest_path`) with `args`; returns one JSON result per comparison,
/// asserting that there are `expected` of them.
pub fn batch(
    py: &Path,
    manifest: &[Value],
    manifest_path: &Path,
    args: &[&str],
    expected: usize,
) -> Vec<Value> {
    std::fs::write(manifest_path, serde_json::to_vec_pretty(manifest).unwrap()).unwrap();
    let out = Command::new(py)
        .arg(oracle_script())
        .arg("batch")
        .args(args)
        .arg(manifest_path)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let results: Vec<Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(
        out.status.code().is_some_and(|c| c <= 1),
        "the oracle failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        results.len(),
        expected,
        "the oracle answered {} of {expected} checks: {}",
        results.len(),
        String::from_utf8_lossy(&out.stderr)
    );
    results
}
