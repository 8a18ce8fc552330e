//! `glint bench` and its meshes: a `--quick` sweep writes a well-formed
//! CSV, the Markdown table and the SVG plots, and `--from-csv` redraws
//! them from the CSV (the figures themselves are
//! timings and are not checked against numbers); the noise-displaced mesh
//! is deterministic, closed and as large as documented; `--stats` reports
//! a peak resident size that holds the render's own data.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use glint::scene::MeshData;
use glint::workload::{self as meshes, AMPLITUDE, SEED, frequency_for, irregular_sphere};

/// The CSV header `glint bench` writes, column by column (as the README
/// documents it).
const CSV_HEADER: &str = "kind,mesh,triangles,backend,width,height,repeats,status,\
build_ms,render_ms,msamples_per_s,trace_mrays_per_s,accel_bytes,geometry_bytes,bytes_per_triangle";

fn glint() -> Command {
    Command::new(env!("CARGO_BIN_EXE_glint"))
}

/// A fresh folder under the target directory for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("bench-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Splits one CSV line into fields (RFC 4180 quoting).
fn csv_fields(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                fields.last_mut().unwrap().push('"');
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(String::new()),
            (c, _) => fields.last_mut().unwrap().push(c),
        }
    }
    fields
}

#[test]
fn quick_sweep_writes_csv_table_and_plots() {
    let dir = temp_dir("quick");
    let out = dir.join("bench");
    let o = glint()
        .args(["bench", "--quick", "--quiet", "--threads", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "glint bench --quick failed: {stderr}");
    assert!(
        stderr.is_empty(),
        "--quiet prints nothing on stderr: {stderr}"
    );

    let text = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert_eq!(header, CSV_HEADER);
    let names: Vec<String> = csv_fields(header);
    let col = |name: &str| names.iter().position(|n| n == name).unwrap();
    let rows: Vec<Vec<String>> = lines.map(csv_fields).collect();
    // 1280, 2560 and 5120 triangles (20·4^n and 40·4^n up to 6000; 5120
    // is over 0.8·6000, so 6000 itself is not added), both kinds, both
    // backends.
    let sizes: [usize; 3] = [1280, 2560, 5120];
    assert_eq!(rows.len(), sizes.len() * 2 * 2, "{text}");
    let mut seen = HashMap::new();
    for r in &rows {
        assert_eq!(r.len(), names.len(), "{r:?}");
        let kind = r[col("kind")].as_str();
        let backend = r[col("backend")].as_str();
        let tris: usize = r[col("triangles")].parse().unwrap();
        assert!(["smooth", "irregular"].contains(&kind), "{r:?}");
        assert!(["raytrace", "raster"].contains(&backend), "{r:?}");
        assert_eq!(r[col("width")], "64");
        assert_eq!(r[col("height")], "64");
        assert_eq!(r[col("repeats")], "1");
        *seen
            .entry((kind.to_string(), backend.to_string()))
            .or_insert(0) += 1;
        // The generator's documented counts.
        let nominal = sizes
            .iter()
            .copied()
            .min_by_key(|&s| s.abs_diff(tris))
            .unwrap();
        assert!(tris.abs_diff(nominal) * 10 < nominal, "{tris} vs {nominal}");
        let status = r[col("status")].as_str();
        let mut figures = vec!["build_ms", "render_ms", "msamples_per_s", "accel_bytes"];
        figures.extend(["geometry_bytes", "bytes_per_triangle"]);
        if backend == "raytrace" {
            assert_eq!(status, "ok", "the ray tracer always renders: {r:?}");
            figures.push("trace_mrays_per_s");
        } else if status != "ok" {
            // The rasterizer may not have landed: a clear reason, no numbers.
            assert!(status.starts_with("unavailable: "), "{r:?}");
            assert!(status.len() > "unavailable: ".len());
            for f in &figures {
                assert!(r[col(f)].is_empty(), "{f} of {r:?}");
            }
            continue;
        }
        for f in &figures {
            let v: f64 = r[col(f)].parse().unwrap_or_else(|_| panic!("{f} of {r:?}"));
            assert!(v.is_finite() && v > 0.0, "{f} = {v} in {r:?}");
        }
        // The bytes per triangle are the two byte counts over the triangles.
        let bytes: f64 = r[col("accel_bytes")].parse::<f64>().unwrap()
            + r[col("geometry_bytes")].parse::<f64>().unwrap();
        let per: f64 = r[col("bytes_per_triangle")].parse().unwrap();
        assert!((per - bytes / tris as f64).abs() < 0.01, "{r:?}");
        // The world-space geometry alone is at least 12 + 12 + 4 bytes per
        // triangle (corner indices, face normal, material).
        assert!(r[col("geometry_bytes")].parse::<f64>().unwrap() >= 28.0 * tris as f64);
    }
    assert_eq!(seen.len(), 4, "{seen:?}");
    assert!(seen.values().all(|&n| n == 3), "{seen:?}");

    for name in [
        "sweep.svg",
        "build_ms.svg",
        "mrays_per_s.svg",
        "render_ms.svg",
        "bytes_per_triangle.svg",
    ] {
        let svg = std::fs::read_to_string(out.join(name)).unwrap();
        assert!(svg.starts_with("<svg"), "{name}");
        assert!(svg.trim_end().ends_with("</svg>"), "{name}");
        assert!(svg.contains("triangles"), "{name} has its x axis title");
        assert!(svg.contains("ray tracer, smooth"), "{name} has a legend");
        assert!(svg.contains("<polyline"), "{name} has lines");
    }

    let all_stdout = String::from_utf8_lossy(&o.stdout);
    // The sweep's table, then the builder comparison's.
    let (stdout, builder_part) = all_stdout
        .split_once("BVH builders on every mesh")
        .expect("the builder comparison follows the sweep's table");
    assert!(builder_part.contains("| triangles | kind | builder | build ms"));
    assert!(
        stdout.contains("| triangles | kind | RT build ms"),
        "{stdout}"
    );
    // One table line per mesh: 3 sizes × 2 kinds.
    let table_rows = stdout
        .lines()
        .filter(|l| l.starts_with("| ") && l.chars().nth(2).unwrap().is_ascii_digit())
        .count();
    assert_eq!(table_rows, 6, "{stdout}");
    let md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    assert!(md.contains("Machine: "));

    // The builder comparison: every builder on every mesh of the sweep,
    // on the same triangle counts as the render rows.
    let btext = std::fs::read_to_string(out.join("builders.csv")).unwrap();
    let mut blines = btext.lines();
    let bheader = csv_fields(blines.next().unwrap());
    let bcol = |name: &str| bheader.iter().position(|n| n == name).unwrap();
    let brows: Vec<Vec<String>> = blines.map(csv_fields).collect();
    let builders = [
        "binned-sah",
        "obvhs-fastest",
        "obvhs-fast",
        "obvhs-medium",
        "obvhs-slow",
    ];
    assert_eq!(brows.len(), 6 * builders.len(), "{btext}");
    for r in &brows {
        assert!(builders.contains(&r[bcol("builder")].as_str()), "{r:?}");
        let tris: usize = r[bcol("triangles")].parse().unwrap();
        assert!(
            rows.iter()
                .any(|s| s[col("kind")] == r[bcol("kind")]
                    && s[col("triangles")] == tris.to_string()),
            "builder row on a mesh the sweep did not render: {r:?}"
        );
        for f in [
            "build_ms",
            "sah",
            "nodes",
            "bytes_per_triangle",
            "camera_mrays_per_s",
        ] {
            let v: f64 = r[bcol(f)].parse().unwrap();
            assert!(v.is_finite() && v > 0.0, "{f} = {v} in {r:?}");
        }
        // An 8-wide tree over n triangles has at least n/8/8 nodes (eight
        // triangles per leaf slot at most is glint's leaf limit, checked
        // loosely) and at most n.
        let nodes: usize = r[bcol("nodes")].parse().unwrap();
        assert!(nodes >= 1 && nodes <= tris, "{r:?}");
        // The triangle table alone is 40 bytes per triangle.
        assert!(r[bcol("bytes_per_triangle")].parse::<f64>().unwrap() >= 40.0);
    }
    // glint's own tree's SAH cost, recomputed through the library on the
    // same mesh, is the figure the file reports.
    let mesh = glint::workload::BenchMesh::new(glint::workload::MeshKind::Irregular, 1280);
    let scene = glint::workload::bench_scene(mesh.data, 64, 64);
    let g = glint::geometry::Geometry::from_scene(&scene);
    let sah = glint::raytrace::Bvh::build(&g, glint::raytrace::BuildQuality::BinnedSah)
        .stats()
        .sah;
    let reported: f64 = brows
        .iter()
        .find(|r| {
            r[bcol("kind")] == "irregular"
                && r[bcol("triangles")] == "1280"
                && r[bcol("builder")] == "binned-sah"
        })
        .unwrap()[bcol("sah")]
    .parse()
    .unwrap();
    assert!((reported - sah).abs() < 1e-3, "{reported} vs {sah}");
    let svg = std::fs::read_to_string(out.join("builders.svg")).unwrap();
    assert!(
        svg.contains("obvhs-medium") && svg.contains("<polyline"),
        "builders.svg"
    );
    let stdout_text = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout_text.contains("| triangles | kind | builder | build ms"),
        "{stdout_text}"
    );

    // The same table and plots again from the CSV, without measuring.
    let again = dir.join("again");
    let o = glint()
        .args(["bench", "--quiet", "--from-csv"])
        .arg(out.join("sweep.csv"))
        .arg("--out")
        .arg(&again)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let redrawn = String::from_utf8_lossy(&o.stdout);
    let table = |s: &str| {
        s.lines()
            .filter(|l| l.starts_with('|'))
            .map(str::to_string)
            .collect::<Vec<_>>()
    };
    assert_eq!(table(&redrawn), table(stdout));
    assert!(again.join("sweep.svg").is_file() && again.join("render_ms.svg").is_file());
    assert!(
        !again.join("sweep.csv").exists(),
        "--from-csv measures nothing"
    );
}

/// `--mesh`: a user's file, decimated below its own count and instanced
/// above it, in its own folder, with its own rows; builders as asked.
#[test]
fn mesh_sweep_decimates_and_instances_a_file() {
    let dir = temp_dir("mesh");
    let data = glint::primitives::icosphere(3.0, 4); // 5120 triangles
    let glb = dir.join("ball.glb");
    glint::scene::glb::write_glb(&glb, &[glint::scene::glb::GlbMesh::new(&data)]).unwrap();
    let out = dir.join("bench");
    let o = glint()
        .args(["bench", "--quick", "--quiet", "--max-triangles", "12000"])
        .args(["--builders", "binned-sah,obvhs-fast", "--mesh"])
        .arg(&glb)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("ball.glb").join("sweep.csv")).unwrap();
    let rows: Vec<Vec<String>> = text.lines().skip(1).map(csv_fields).collect();
    // Sizes 1280, 2560, 5120, 10240 (the sweep's up to 12000) and the
    // file's own 5120, each on both backends.
    assert_eq!(rows.len(), 4 * 2, "{text}");
    let tris: Vec<usize> = rows.iter().map(|r| r[2].parse().unwrap()).collect();
    assert!(rows.iter().all(|r| r[0] == "file"), "{text}");
    let name_of = |t: usize| {
        rows.iter()
            .find(|r| r[2] == t.to_string())
            .map(|r| r[1].clone())
    };
    assert_eq!(name_of(5120).as_deref(), Some("ball.glb as is"));
    assert_eq!(name_of(10240).as_deref(), Some("ball.glb x2 instanced"));
    let small: Vec<usize> = tris.iter().copied().filter(|&t| t < 5120).collect();
    assert!(
        !small.is_empty() && small.iter().all(|&t| t >= 900),
        "{tris:?}"
    );
    assert!(rows.iter().any(|r| r[1].contains("decimated to")), "{text}");
    let btext = std::fs::read_to_string(out.join("ball.glb").join("builders.csv")).unwrap();
    assert_eq!(btext.lines().count(), 1 + 4 * 2, "{btext}");
    assert!(
        !btext.contains("obvhs-medium"),
        "only the builders asked for"
    );
}

#[test]
fn bench_refuses_bad_options_in_one_line() {
    for args in [
        &["--max-triangles", "0"][..],
        &["--repeats", "0"],
        &["--width", "0"],
        &["--builders", "fastest-ever"],
        &["--mesh", "/nonexistent/x.glb"],
    ] {
        let dir = temp_dir("bad");
        let o = glint()
            .arg("bench")
            .args(args)
            .arg("--out")
            .arg(dir.join("b"))
            .output()
            .unwrap();
        assert!(!o.status.success(), "{args:?}");
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.starts_with("glint: error: "), "{stderr}");
        assert!(!dir.join("b").exists(), "nothing written for {args:?}");
    }
}

fn bytes(m: &MeshData) -> Vec<u8> {
    let mut b = Vec::new();
    for p in &m.positions {
        for c in p.to_array() {
            b.extend(c.to_bits().to_le_bytes());
        }
    }
    for t in &m.triangles {
        for v in t {
            b.extend(v.to_le_bytes());
        }
    }
    b
}

#[test]
fn noisy_mesh_is_deterministic_and_seeded() {
    let a = glint::primitives::noisy_icosphere(1.0, 13, AMPLITUDE, 7);
    let b = glint::primitives::noisy_icosphere(1.0, 13, AMPLITUDE, 7);
    assert_eq!(bytes(&a), bytes(&b));
    let c = glint::primitives::noisy_icosphere(1.0, 13, AMPLITUDE, 8);
    assert_eq!(a.triangles, c.triangles, "the seed moves vertices only");
    let moved = a
        .positions
        .iter()
        .zip(&c.positions)
        .filter(|(p, q)| p != q)
        .count();
    assert!(moved * 2 > a.positions.len(), "another seed, another shape");
}

#[test]
fn noisy_mesh_counts_are_as_documented() {
    for f in [1u32, 2, 3, 4, 7, 16] {
        let m = glint::primitives::noisy_icosphere(2.0, f, 0.1, SEED);
        assert_eq!(m.triangles.len(), 20 * (f * f) as usize, "f = {f}");
        assert_eq!(m.positions.len(), 10 * (f * f) as usize + 2, "f = {f}");
        assert!(m.normals.is_none());
    }
    // At the icosphere sizes the irregular mesh has exactly as many.
    for n in 3..=6u32 {
        let t = 20 * 4usize.pow(n);
        assert_eq!(frequency_for(t), 1 << n);
        assert_eq!(irregular_sphere(t).1.triangles.len(), t);
        assert_eq!(meshes::smooth_sphere(t).1.triangles.len(), t);
    }
    // Between them, within a few percent.
    for t in [2560usize, 10_240, 40_960, 4_000_000] {
        let (name, m) = meshes::smooth_sphere(t);
        let got = m.triangles.len();
        assert!(got.abs_diff(t) * 50 < t, "{name}: {got} for {t}");
        // The geodesic frequency is the one whose 20·f² is nearest.
        let f = frequency_for(t) as usize;
        let off = |f: usize| (20 * f * f).abs_diff(t);
        assert!(
            off(f) <= off(f - 1) && off(f) <= off(f + 1),
            "f = {f} for {t}"
        );
        assert!(off(f) * 10 < t, "f = {f} for {t}");
    }
}

#[test]
fn noisy_mesh_is_closed_outward_and_within_its_amplitude() {
    let amplitude = 0.2;
    let m = glint::primitives::noisy_icosphere(1.5, 9, amplitude, 3);
    // Every directed edge once, and its reverse once: each edge is shared
    // by exactly two triangles that agree on orientation.
    let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
    for &[a, b, c] in &m.triangles {
        assert!(a != b && b != c && c != a, "degenerate index triple");
        for (p, q) in [(a, b), (b, c), (c, a)] {
            *directed.entry((p, q)).or_insert(0) += 1;
        }
    }
    for (&(p, q), &n) in &directed {
        assert_eq!(n, 1, "edge {p}->{q} used {n} times");
        assert_eq!(directed.get(&(q, p)), Some(&1), "edge {p}-{q} is open");
    }
    // Euler: V - E + F = 2 for a sphere.
    let (v, e, f) = (m.positions.len(), directed.len() / 2, m.triangles.len());
    assert_eq!(v as i64 - e as i64 + f as i64, 2);
    // Every vertex is used, radii stay within the amplitude, the faces
    // face outward.
    let mut used = vec![false; v];
    for t in &m.triangles {
        for &i in t {
            used[i as usize] = true;
        }
    }
    assert!(used.iter().all(|&u| u));
    for p in &m.positions {
        let r = p.length() / 1.5;
        assert!(
            r >= 1.0 - amplitude - 1e-5 && r <= 1.0 + amplitude + 1e-5,
            "{r}"
        );
    }
    let mut radii: Vec<f32> = m.positions.iter().map(|p| p.length()).collect();
    radii.sort_by(f32::total_cmp);
    assert!(
        radii[radii.len() - 1] - radii[0] > 0.05,
        "the noise displaces"
    );
    for &[a, b, c] in &m.triangles {
        let (pa, pb, pc) = (
            m.positions[a as usize],
            m.positions[b as usize],
            m.positions[c as usize],
        );
        let ng = (pb - pa).cross(pc - pa);
        assert!(ng.dot(pa + pb + pc) > 0.0, "a face points inward");
    }
}

#[test]
fn stats_peak_rss_holds_the_renders_own_data() {
    // A 327,680-triangle icosphere: its BVH and geometry alone are tens of
    // MiB, so a peak resident size in the wrong unit (kB as MiB, or bytes)
    // fails one side or the other.
    let dir = temp_dir("rss");
    let scene = dir.join("big.toml");
    std::fs::write(
        &scene,
        "[render]\nwidth = 32\nheight = 32\n\n[materials.m]\nkd = [0.5, 0.5, 0.5]\n\n\
         [[objects]]\nprimitive = \"icosphere\"\nsubdivisions = 7\nmaterial = \"m\"\n",
    )
    .unwrap();
    let o = glint()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(dir.join("big.png"))
        .args(["--stats", "--quiet"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let v: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap()).unwrap();
    assert_eq!(v["triangles"], 327_680);
    let data_mib = (v["accel_bytes"].as_f64().unwrap() + v["geometry_bytes"].as_f64().unwrap())
        / (1024.0 * 1024.0);
    let peak = v["peak_rss_mb"].as_f64().unwrap();
    assert!(data_mib > 20.0, "{data_mib}");
    assert!(
        peak >= data_mib,
        "peak {peak} MiB below the {data_mib} MiB it held"
    );
    assert!(
        peak < 20.0 * data_mib + 200.0,
        "peak {peak} MiB is implausible"
    );
}
