//! The gallery's OpenGL column: finds the GL oracle
//! (`tools/gl-oracle/oracle.py`, a Python moderngl program), writes a
//! scene program's scene for it with the scene format's keys only (a
//! `primitive` object becomes a .glb of the same triangles, the shader
//! files are copied beside it), and runs its `check` against glint's
//! EXRs (with triangle ids), so that the numbers are the contract's.

use std::path::{Component, Path, PathBuf};
use std::process::Command;

use glint::primitives;
use glint::scene::glb::{GlbMesh, write_glb};
use glint::scene::{EMBEDDED_ROOT, MeshData};

use super::scenes;

/// The environment variable naming the oracle's Python.
pub const PYTHON_ENV: &str = "GLINT_GL_PYTHON";
/// The environment variable naming `oracle.py` (default: the one of the
/// source tree glint was built from, when it is still there).
pub const ORACLE_ENV: &str = "GLINT_GL_ORACLE";

/// How to enable the OpenGL column, for the page.
pub const HOW: &str = "set GLINT_GL_PYTHON (or pass --gl-python) to a Python with the oracle's \
packages (pip install -r tools/gl-oracle/requirements.txt: moderngl, numpy, OpenEXR) and, \
outside the source tree, GLINT_GL_ORACLE (or --gl-oracle) to tools/gl-oracle/oracle.py";

/// A runnable oracle.
pub struct Oracle {
    pub python: PathBuf,
    pub script: PathBuf,
    /// The GL renderer it reports (e.g. "llvmpipe").
    pub renderer: String,
}

/// The oracle, or why there is none (for the page).
pub fn find(python: Option<&Path>, script: Option<&Path>) -> Result<Oracle, String> {
    let python = python
        .map(Path::to_path_buf)
        .or_else(|| std::env::var_os(PYTHON_ENV).map(PathBuf::from))
        .ok_or_else(|| format!("no OpenGL oracle was asked for ({PYTHON_ENV} is not set)"))?;
    let script = script
        .map(Path::to_path_buf)
        .or_else(|| std::env::var_os(ORACLE_ENV).map(PathBuf::from))
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/gl-oracle/oracle.py"));
    if !script.is_file() {
        return Err(format!(
            "the oracle script {} is not there",
            script.display()
        ));
    }
    let out = Command::new(&python)
        .arg(&script)
        .arg("probe")
        .output()
        .map_err(|e| format!("cannot run {}: {e}", python.display()))?;
    if !out.status.success() {
        let why = String::from_utf8_lossy(&out.stderr);
        let line = why.lines().last().unwrap_or("").trim().to_string();
        return Err(format!(
            "{} {} probe failed: {line}",
            python.display(),
            script.display()
        ));
    }
    let renderer = String::from_utf8_lossy(&out.stdout).trim().to_string();
    Ok(Oracle {
        python,
        script,
        renderer,
    })
}

/// The oracle's figures of one glint image against its own.
pub struct Figures {
    pub interior_max: f64,
    pub interior_mean: f64,
    pub interior: u64,
    pub pass: bool,
    pub why: String,
}

impl Oracle {
    /// Renders `scene` (written by [`write_scene`]) to `save` and compares
    /// each of `against`; one [`Figures`] per image, or the oracle's
    /// message.
    pub fn check(
        &self,
        scene: &Path,
        against: &[PathBuf],
        save: &Path,
    ) -> Result<Vec<Figures>, String> {
        let out = Command::new(&self.python)
            .arg(&self.script)
            .arg("check")
            .arg(scene)
            .arg("--against")
            .args(against)
            .arg("--save")
            .arg(save)
            .arg("--json")
            .output()
            .map_err(|e| format!("cannot run the oracle: {e}"))?;
        let stdout = String::from_utf8_lossy(&out.stdout);
        let mut figures = Vec::new();
        for line in stdout.lines().filter(|l| l.starts_with('{')) {
            let v: serde_json::Value =
                serde_json::from_str(line).map_err(|e| format!("oracle output: {e}"))?;
            let f = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
            figures.push(Figures {
                interior_max: f("interior_max"),
                interior_mean: f("interior_mean"),
                interior: v["interior"].as_u64().unwrap_or(0),
                pass: v["pass"].as_bool().unwrap_or(false),
                why: v["why"]
                    .as_array()
                    .map(|w| {
                        w.iter()
                            .filter_map(|s| s.as_str())
                            .collect::<Vec<_>>()
                            .join("; ")
                    })
                    .or_else(|| v["why"].as_str().map(str::to_string))
                    .unwrap_or_default(),
            });
        }
        if figures.len() != against.len() {
            let err = String::from_utf8_lossy(&out.stderr);
            let line = err.lines().last().unwrap_or("no output").trim();
            return Err(line.to_string());
        }
        Ok(figures)
    }
}

/// The bytes of `rel` relative to the scene `scene` (a built-in one is
/// looked up among the embedded files).
fn source_bytes(scene: &Path, rel: &str) -> Result<Vec<u8>, String> {
    let path = scene.parent().unwrap_or(Path::new("")).join(rel);
    if path.starts_with(EMBEDDED_ROOT) {
        // Normalise `a/../b` the way a file system would.
        let mut parts: Vec<String> = Vec::new();
        for c in path.strip_prefix(EMBEDDED_ROOT).unwrap().components() {
            match c {
                Component::ParentDir => {
                    parts.pop();
                }
                Component::Normal(s) => parts.push(s.to_string_lossy().into_owned()),
                _ => {}
            }
        }
        let name = parts.join("/");
        return scenes::FILES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, b)| b.to_vec())
            .ok_or_else(|| format!("{}: not built in", path.display()));
    }
    std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))
}

fn num(t: &toml_edit::Table, key: &str) -> Option<f64> {
    let v = t.get(key)?.as_value()?;
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

fn count(t: &toml_edit::Table, key: &str, default: u32) -> u32 {
    t.get(key)
        .and_then(|v| v.as_integer())
        .map_or(default, |i| i.clamp(0, 1 << 16) as u32)
}

/// The mesh a `primitive` object stands for (the loader's defaults).
fn primitive_mesh(t: &toml_edit::Table) -> Result<MeshData, String> {
    let radius = num(t, "radius").unwrap_or(1.0) as f32;
    let size = num(t, "size").unwrap_or(2.0) as f32;
    Ok(match t["primitive"].as_str().unwrap_or("") {
        "sphere" => primitives::uv_sphere(
            radius,
            count(t, "segments", 32).max(3),
            count(t, "rings", 16).max(2),
        ),
        "icosphere" => primitives::icosphere(radius, count(t, "subdivisions", 3)),
        "plane" => primitives::plane(size, count(t, "subdivisions", 1).max(1)),
        "cube" => primitives::cube(size),
        "torus" => primitives::torus(
            radius,
            num(t, "tube_radius").unwrap_or(0.25) as f32,
            count(t, "segments", 48).max(3),
            count(t, "sides", 24).max(3),
        ),
        other => return Err(format!("primitive {other:?} is not known")),
    })
}

const PRIMITIVE_KEYS: &[&str] = &[
    "primitive",
    "name",
    "radius",
    "segments",
    "rings",
    "subdivisions",
    "size",
    "tube_radius",
    "sides",
];

/// Writes the scene `scene` (its text `text`) into `dir` for the oracle:
/// `dir/scene.toml`, its shader files and meshes beside it. Returns the
/// scene's path.
pub fn write_scene(scene: &Path, text: &str, dir: &Path) -> Result<PathBuf, String> {
    let mut doc: toml_edit::DocumentMut = text.parse().map_err(|e| format!("not TOML: {e}"))?;
    doc.remove("gallery");
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let write = |name: &str, bytes: &[u8]| {
        std::fs::write(dir.join(name), bytes).map_err(|e| format!("{}: {e}", dir.display()))
    };
    if let Some(objects) = doc
        .get_mut("objects")
        .and_then(|o| o.as_array_of_tables_mut())
    {
        for (i, t) in objects.iter_mut().enumerate() {
            let file = format!("mesh-{i}.glb");
            if t.contains_key("primitive") {
                let mesh = primitive_mesh(t)?;
                write_glb(&dir.join(&file), &[GlbMesh::new(&mesh)]).map_err(|e| e.to_string())?;
                for k in PRIMITIVE_KEYS {
                    t.remove(k);
                }
            } else if let Some(mesh) = t.get("mesh").and_then(|m| m.as_str()) {
                if !mesh.ends_with(".glb") {
                    return Err(format!("mesh {mesh}: only .glb meshes are copied"));
                }
                write(&file, &source_bytes(scene, mesh)?)?;
            }
            t.insert("mesh", toml_edit::value(file));
        }
    }
    if let Some(shader) = doc.get_mut("shader").and_then(|s| s.as_table_mut()) {
        for key in ["vertex", "fragment"] {
            let Some(rel) = shader.get(key).and_then(|v| v.as_str()).map(str::to_string) else {
                continue;
            };
            let name = format!(
                "{key}-{}",
                Path::new(&rel)
                    .file_name()
                    .unwrap_or_default()
                    .to_string_lossy()
            );
            write(&name, &source_bytes(scene, &rel)?)?;
            shader.insert(key, toml_edit::value(name));
        }
    }
    let mut text = String::new();
    emit(&mut text, "", doc.as_table())?;
    write("scene.toml", text.as_bytes())?;
    Ok(dir.join("scene.toml"))
}

fn value(v: &toml_edit::Value) -> Result<String, String> {
    use toml_edit::Value as V;
    Ok(match v {
        V::Float(f) => format!("{:?}", f.value()),
        V::Integer(i) => i.value().to_string(),
        V::Boolean(b) => b.value().to_string(),
        V::String(s) => serde_json::to_string(s.value()).map_err(|e| e.to_string())?,
        V::Array(a) => {
            let items: Result<Vec<String>, String> = a.iter().map(value).collect();
            format!("[{}]", items?.join(", "))
        }
        V::InlineTable(t) => {
            let items: Result<Vec<String>, String> = t
                .iter()
                .map(|(k, v)| Ok(format!("{} = {}", key(k), value(v)?)))
                .collect();
            format!("{{ {} }}", items?.join(", "))
        }
        V::Datetime(d) => d.value().to_string(),
    })
}

fn key(k: &str) -> String {
    if !k.is_empty()
        && k.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        k.to_string()
    } else {
        serde_json::to_string(k).unwrap_or_default()
    }
}

/// The table `t` (named `name`, "" for the root) as TOML text: its values,
/// then its sub-tables and arrays of tables.
fn emit(out: &mut String, name: &str, t: &toml_edit::Table) -> Result<(), String> {
    use toml_edit::Item;
    for (k, item) in t.iter() {
        if let Item::Value(v) = item {
            out.push_str(&format!("{} = {}\n", key(k), value(v)?));
        }
    }
    let join = |k: &str| {
        if name.is_empty() {
            key(k)
        } else {
            format!("{name}.{}", key(k))
        }
    };
    for (k, item) in t.iter() {
        match item {
            Item::Table(sub) => {
                out.push_str(&format!("\n[{}]\n", join(k)));
                emit(out, &join(k), sub)?;
            }
            Item::ArrayOfTables(a) => {
                for sub in a.iter() {
                    out.push_str(&format!("\n[[{}]]\n", join(k)));
                    emit(out, &join(k), sub)?;
                }
            }
            _ => {}
        }
    }
    Ok(())
}
