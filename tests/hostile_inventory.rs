//! The second round of hostile input (issue 15), one test per class: each
//! case of `tests/hostile/cases.rs` is refused with its message (or, for
//! what must work, works), and meets the harness's rule (no hang, signal,
//! abort, panic or changed input) under a 2 GiB address-space limit and a
//! 60 s time limit. Every case failed on main before this round.

mod hostile;

use std::path::Path;
use std::process::Command;

#[test]
fn class_1_files_that_are_not_files() {
    hostile::run_class("hostile-1", Some(1));
}

#[test]
fn class_2_sizes_declared_by_the_input() {
    hostile::run_class("hostile-2", Some(2));
}

#[test]
fn class_3_budgets_in_total() {
    hostile::run_class("hostile-3", Some(3));
}

#[test]
fn class_4_degenerate_geometry() {
    hostile::run_class("hostile-4", Some(4));
}

/// Class 4's scenes, loaded as the CLI loads them, build trees within the
/// bounds of an O(n log n) build: counted work at most 4·n·log2(n), binary
/// depth at most log2(n) + 8, at most n/4 wide nodes, every triangle in
/// exactly one leaf, and the closest hit still the brute-force one. A
/// quadratic builder (the obvhs build that took 14–24 s on 20,000 copies)
/// fails the work bound; no wall clock is read.
#[test]
fn degenerate_scenes_build_bounded_trees() {
    use glint::Vec3;
    use glint::geometry::Geometry;
    use glint::raytrace::{BuildQuality, Bvh};
    use glint::scene::toml::LoadOptions;
    let dir = hostile::case_dir("hostile-4-tree", "scenes");
    let scenes = [
        hostile::write(
            &dir,
            "t20000.glb",
            hostile::degenerate::coincident_glb(20_000),
        ),
        hostile::write(
            &dir,
            "t65536.glb",
            hostile::degenerate::coincident_glb(65_536),
        ),
        hostile::write(
            &dir,
            "cubes.toml",
            hostile::degenerate::identical_cubes(20_000),
        ),
    ];
    for path in &scenes {
        let name = path.file_name().unwrap().to_string_lossy();
        let loaded = glint::scene::load(path, LoadOptions::default()).unwrap();
        let g = Geometry::from_scene(&loaded.scene);
        let n = g.triangle_count();
        let bvh = Bvh::build(&g, BuildQuality::BinnedSah);
        let k = bvh.report.counters.expect("glint's builder counts");
        let log_n = (n as f64).log2().ceil() as u64;
        assert!(
            k.work <= 4 * n as u64 * log_n,
            "{name}: work {} over 4·n·log2(n) = {}",
            k.work,
            4 * n as u64 * log_n
        );
        assert!(
            k.max_depth as u64 <= log_n + 8,
            "{name}: depth {}",
            k.max_depth
        );
        assert!(
            k.halvings > 0,
            "{name}: the coincident-centroid fallback was not taken"
        );
        let st = bvh.stats();
        assert_eq!(st.leaf_tris, n, "{name}: every triangle in one leaf");
        assert!(
            st.nodes <= n / 4,
            "{name}: {} nodes for {n} triangles",
            st.nodes
        );
        for (o, d) in [
            (Vec3::new(0.2, 0.2, 3.0), Vec3::new(0.0, 0.0, -1.0)),
            (Vec3::new(0.1, 0.3, -3.0), Vec3::new(0.01, 0.0, 1.0)),
        ] {
            let a = bvh.closest(o, d, 0.0, 100.0);
            let b = Bvh::brute_force(&g, o, d, 0.0, 100.0);
            assert_eq!(a, b, "{name}: ray from {o}");
            assert!(b.is_some(), "{name}: the ray from {o} misses");
        }
    }
}

#[test]
fn class_5_writes_that_fail() {
    hostile::run_class("hostile-5", Some(5));
}

#[test]
fn class_6_inputs_never_overwritten() {
    hostile::run_class("hostile-6", Some(6));
}

#[test]
fn class_7_refusals_before_the_work() {
    hostile::run_class("hostile-7", Some(7));
}

#[test]
fn class_8_non_finite_results() {
    hostile::run_class("hostile-8", Some(8));
}

#[test]
fn class_9_promises_kept() {
    hostile::run_class("hostile-9", Some(9));
}

#[test]
fn class_10_hostile_shaders() {
    hostile::run_class("hostile-10", Some(10));
}

#[test]
fn class_11_hostile_textures() {
    hostile::run_class("hostile-11", Some(11));
}

#[test]
fn class_12_hostile_skins_and_morph_targets() {
    hostile::run_class("hostile-12", Some(12));
}

/// The scene's triangle budget counts primitives and glTF models together,
/// before any triangle is generated (a small budget shows the message).
#[test]
fn the_triangle_budget_is_for_the_whole_scene() {
    use glint::scene::toml::{LoadOptions, load};
    let dir = hostile::case_dir("hostile-budget", "total");
    hostile::write(&dir, "t.bin", {
        let v: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
            .iter()
            .flat_map(|f| f.to_le_bytes())
            .collect();
        v
    });
    hostile::write(
        &dir,
        "m.gltf",
        r#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],
"bufferViews":[{"buffer":0,"byteLength":36}],"buffers":[{"uri":"t.bin","byteLength":36}]}"#,
    );
    let options = || LoadOptions {
        max_primitive_triangles: 30,
        ..LoadOptions::default()
    };
    // Two cubes (12 each) and the model's triangle fit 30; a third cube does not.
    let scene = |cubes: usize| {
        let s = "[[objects]]\nprimitive = \"cube\"\n".repeat(cubes)
            + "[[objects]]\nmesh = \"m.gltf\"\n";
        hostile::write(&dir, "s.toml", s)
    };
    assert!(load(&scene(2), options()).is_ok());
    let e = load(&scene(3), options()).unwrap_err().to_string();
    assert!(
        e.contains("objects[2].size")
            && e.contains("primitives to 36 triangles, over the limit of 30"),
        "{e}"
    );
    // 24 of primitives, and the model brings it over.
    let s = hostile::write(
        &dir,
        "s.toml",
        "[[objects]]\nprimitive = \"plane\"\nsubdivisions = 3\n[[objects]]\nprimitive = \"cube\"\n[[objects]]\nmesh = \"m.gltf\"\n",
    );
    let e = load(&s, options()).unwrap_err().to_string();
    assert!(
        e.contains("objects[2].mesh") && e.contains("bring the scene to 31"),
        "{e}"
    );
}

/// A non-ASCII scene path goes into the EXR header as UTF-8, and
/// OpenEXR's own library reads it back (skipped without its Python module
/// unless GLINT_REQUIRE_GL=1, as CI sets).
#[test]
fn a_non_ascii_scene_path_is_readable_by_openexr() {
    let dir = hostile::case_dir("hostile-openexr", "utf8");
    let name = "场景 é.toml";
    hostile::write(&dir, name, hostile::SMALL);
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .current_dir(&dir)
        .args(["render", name, "--tile", "1/2", "-o", "t.exr", "--quiet"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = glint::image_io::read(&dir.join("t.exr")).unwrap();
    assert!(
        read.metadata
            .contains(&("scene".to_string(), name.to_string())),
        "{:?}",
        read.metadata
    );
    let python = std::env::var_os("GLINT_GL_PYTHON")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("target/gl-oracle-venv/bin/python")
        });
    let script = "import OpenEXR, sys\nf = OpenEXR.InputFile(sys.argv[1])\nh = f.header()\nv = h['glint']\nv = v.decode('utf-8') if isinstance(v, bytes) else v\nprint(v)\n";
    let out = Command::new(&python)
        .args(["-c", script])
        .arg(dir.join("t.exr"))
        .output();
    match out {
        Ok(o) if o.status.success() => {
            let text = String::from_utf8(o.stdout).unwrap();
            assert!(
                text.contains(&format!("scene={name}")),
                "OpenEXR read: {text}"
            );
            assert!(text.contains("tile=1/2"), "{text}");
        }
        other => {
            let why = match other {
                Ok(o) => String::from_utf8_lossy(&o.stderr).into_owned(),
                Err(e) => e.to_string(),
            };
            assert!(
                std::env::var("GLINT_REQUIRE_GL").as_deref() != Ok("1"),
                "OpenEXR's Python module is required: {why}"
            );
            eprintln!("skipped: no OpenEXR Python module ({why})");
        }
    }
}

/// The progress line comes every interval even inside one long band of
/// work (GLINT_PROGRESS_INTERVAL shortens it for the test).
#[test]
fn progress_lines_come_within_a_long_band() {
    let dir = hostile::case_dir("hostile-progress", "band");
    hostile::write(
        &dir,
        "s.toml",
        "[render]\nwidth = 64\nheight = 8\nspp = 4096\nshadows = true\n[[objects]]\nprimitive = \"sphere\"\n[[lights]]\ntype = \"area\"\ncenter = [0, 3, 2]\nedge_u = [1, 0, 0]\nedge_v = [0, 0, 1]\nsamples = 16\n",
    );
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .current_dir(&dir)
        .args(["render", "s.toml", "-o", "x.png", "--threads", "1"])
        .env("GLINT_PROGRESS_INTERVAL", "0.2")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let lines = err
        .lines()
        .filter(|l| l.starts_with("ray tracing:"))
        .count();
    assert!(lines >= 2, "{lines} progress lines: {err}");
}

/// SIGINT during a render removes the temporary output file and exits 130.
#[test]
fn sigint_removes_the_unfinished_output() {
    let dir = hostile::case_dir("hostile-sigint", "render");
    hostile::write(
        &dir,
        "s.toml",
        "[render]\nwidth = 512\nheight = 512\nspp = 1024\n[[objects]]\nprimitive = \"sphere\"\n[[lights]]\ntype = \"point\"\nposition = [0, 3, 3]\n",
    );
    let child = Command::new(env!("CARGO_BIN_EXE_glint"))
        .current_dir(&dir)
        .args(["render", "s.toml", "-o", "out/x.exr", "--quiet"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let tmp = || {
        std::fs::read_dir(dir.join("out"))
            .map(|r| {
                r.flatten()
                    .any(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            })
            .unwrap_or(false)
    };
    let start = std::time::Instant::now();
    while !tmp() && start.elapsed() < std::time::Duration::from_secs(30) {
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    assert!(tmp(), "the temporary file is made before the render");
    // SAFETY: kill(2) on our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let o = child.wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("stopped by SIGINT"));
    assert!(!tmp(), "no temporary file left");
    assert!(!dir.join("out/x.exr").exists());
}
