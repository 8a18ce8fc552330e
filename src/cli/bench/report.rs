//! The sweep's figures as text: the CSV file (one row per mesh ×
//! backend), a Markdown table (one row per mesh, both backends side by
//! side) and the scaling summary.

use std::fmt::Write as _;
use std::path::Path;

use glint::error::{Error, Result};
use glint::settings::Backend;
use glint::workload::MeshKind;

use super::row::{Measured, Row};

/// The CSV header, in column order.
pub const CSV_HEADER: &str = "kind,mesh,triangles,backend,width,height,repeats,status,\
build_ms,render_ms,msamples_per_s,trace_mrays_per_s,accel_bytes,geometry_bytes,bytes_per_triangle";

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The sweep as CSV text: [`CSV_HEADER`], then one line per row. A row
/// whose backend could not render has status `unavailable: <why>` and
/// empty figures; `trace_mrays_per_s` is empty for the rasterizer.
pub fn csv(rows: &[Row]) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for r in rows {
        let head = format!(
            "{},{},{},{},{},{},{}",
            r.kind,
            field(&r.mesh),
            r.triangles,
            r.backend,
            r.width,
            r.height,
            r.repeats
        );
        let tail = match &r.result {
            Ok(m) => format!(
                "ok,{:.3},{:.3},{:.4},{},{},{},{:.2}",
                m.build_ms,
                m.render_ms,
                m.msamples_per_s,
                m.trace_mrays_per_s
                    .map(|t| format!("{t:.4}"))
                    .unwrap_or_default(),
                m.accel_bytes,
                m.geometry_bytes,
                m.bytes_per_triangle(r.triangles)
            ),
            Err(e) => format!("{},,,,,,,", field(&format!("unavailable: {e}"))),
        };
        let _ = writeln!(out, "{head},{tail}");
    }
    out
}

/// Splits one CSV line into fields (the quoting [`csv`] writes).
fn split_line(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                fields.last_mut().expect("one field at least").push('"');
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(String::new()),
            (c, _) => fields.last_mut().expect("one field at least").push(c),
        }
    }
    fields
}

/// Reads back what [`csv`] wrote (for `glint bench --from-csv`);
/// `file` names the input in error messages.
pub fn parse_csv(text: &str, file: &Path) -> Result<Vec<Row>> {
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, h)) if h.trim_end() == CSV_HEADER => {}
        _ => {
            return Err(Error::input(
                file,
                Some(1),
                "header",
                format!("expected the header \"{CSV_HEADER}\""),
            ));
        }
    }
    let mut rows = Vec::new();
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let f = split_line(line.trim_end_matches('\r'));
        let at = |item: &str, message: String| Error::input(file, Some(i + 1), item, message);
        if f.len() != 15 {
            return Err(at("row", format!("{} fields, expected 15", f.len())));
        }
        fn num<T: std::str::FromStr>(
            f: &[String],
            k: usize,
            name: &str,
            at: &dyn Fn(&str, String) -> Error,
        ) -> Result<T> {
            f[k].parse()
                .map_err(|_| at(name, format!("\"{}\" is not a number", f[k])))
        }
        let kind = match f[0].as_str() {
            "smooth" => MeshKind::Smooth,
            "irregular" => MeshKind::Irregular,
            "file" => MeshKind::File,
            k => return Err(at("kind", format!("unknown mesh kind \"{k}\""))),
        };
        let backend: Backend = f[3].parse().map_err(|e: String| at("backend", e))?;
        let result = if f[7] == "ok" {
            Ok(Measured {
                build_ms: num(&f, 8, "build_ms", &at)?,
                render_ms: num(&f, 9, "render_ms", &at)?,
                msamples_per_s: num(&f, 10, "msamples_per_s", &at)?,
                trace_mrays_per_s: if f[11].is_empty() {
                    None
                } else {
                    Some(num(&f, 11, "trace_mrays_per_s", &at)?)
                },
                accel_bytes: num(&f, 12, "accel_bytes", &at)?,
                geometry_bytes: num(&f, 13, "geometry_bytes", &at)?,
            })
        } else if let Some(why) = f[7].strip_prefix("unavailable: ") {
            Err(why.to_string())
        } else {
            return Err(at("status", format!("unknown status \"{}\"", f[7])));
        };
        rows.push(Row {
            kind,
            mesh: f[1].clone(),
            triangles: num(&f, 2, "triangles", &at)?,
            backend,
            width: num(&f, 4, "width", &at)?,
            height: num(&f, 5, "height", &at)?,
            repeats: num(&f, 6, "repeats", &at)?,
            result,
        });
    }
    Ok(rows)
}

/// Writes `text` to `path`, creating its folder.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "cannot create the folder", e))?;
    }
    std::fs::write(path, text).map_err(|e| Error::io(path, "cannot write", e))
}

/// One line about a finished mesh × backend, for the log.
pub fn log_line(
    kind: MeshKind,
    triangles: usize,
    backend: Backend,
    r: &std::result::Result<Measured, String>,
) -> String {
    match r {
        Ok(m) => format!(
            "bench: {kind} {triangles} triangles, {backend}: build {:.1} ms, render {:.1} ms, \
             {:.2} M samples/s{}, {:.1} bytes/triangle",
            m.build_ms,
            m.render_ms,
            m.msamples_per_s,
            m.trace_mrays_per_s
                .map(|t| format!(", trace only {t:.2} Mrays/s"))
                .unwrap_or_default(),
            m.bytes_per_triangle(triangles)
        ),
        Err(e) => format!("bench: {kind} {triangles} triangles, {backend} unavailable: {e}"),
    }
}

/// The row of `backend` for the mesh (`kind`, `triangles`).
fn find(rows: &[Row], kind: MeshKind, triangles: usize, backend: Backend) -> Option<&Row> {
    rows.iter()
        .find(|r| r.kind == kind && r.triangles == triangles && r.backend == backend)
}

/// The meshes of the sweep in order: (triangles, kind), smallest first.
fn meshes(rows: &[Row]) -> Vec<(usize, MeshKind)> {
    let mut m: Vec<(usize, MeshKind)> = rows.iter().map(|r| (r.triangles, r.kind)).collect();
    m.sort();
    m.dedup();
    m
}

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map(|v| format!("{v:.digits$}"))
        .unwrap_or_else(|| "n/a".into())
}

/// The sweep as a Markdown table, one line per mesh: ray tracer build,
/// render and rate, trace-only rate, rasterizer set-up and render, and
/// the ray tracer's bytes per triangle (BVH and geometry). Backends that
/// could not render show `n/a`, with the reason under the table.
pub fn markdown_table(rows: &[Row]) -> String {
    let mut out = String::new();
    out.push_str(
        "| triangles | kind | RT build ms | RT render ms | RT Mrays/s | trace-only Mrays/s \
         | raster set-up ms | raster render ms | RT bytes/triangle |\n",
    );
    out.push_str("|---:|---|---:|---:|---:|---:|---:|---:|---:|\n");
    let mut reasons: Vec<String> = Vec::new();
    for (tris, kind) in meshes(rows) {
        let rt = find(rows, kind, tris, Backend::RayTrace);
        let ra = find(rows, kind, tris, Backend::Raster);
        let ok = |r: Option<&Row>| r.and_then(|r| r.result.as_ref().ok()).cloned();
        for r in [rt, ra].into_iter().flatten() {
            if let Err(e) = &r.result {
                let why = format!("{} unavailable: {e}", r.backend);
                if !reasons.contains(&why) {
                    reasons.push(why);
                }
            }
        }
        let (rt, ra) = (ok(rt), ok(ra));
        let _ = writeln!(
            out,
            "| {tris} | {kind} | {} | {} | {} | {} | {} | {} | {} |",
            cell(rt.as_ref().map(|m| m.build_ms), 1),
            cell(rt.as_ref().map(|m| m.render_ms), 1),
            cell(rt.as_ref().map(|m| m.msamples_per_s), 2),
            cell(rt.as_ref().and_then(|m| m.trace_mrays_per_s), 2),
            cell(ra.as_ref().map(|m| m.build_ms), 1),
            cell(ra.as_ref().map(|m| m.render_ms), 1),
            cell(rt.as_ref().map(|m| m.bytes_per_triangle(tris)), 1),
        );
    }
    out.push_str(COLUMNS);
    for why in reasons {
        let _ = writeln!(out, "\nn/a: {why}");
    }
    out
}

/// What the table's columns mean, printed under it.
const COLUMNS: &str = "\nRT = ray tracer. Build: the ray tracer's BVH build (with whatever \
tables its traversal needs); set-up: the rasterizer's vertex stage and binning. Render: everything \
after the build until the image is in memory (rays, shading, film). RT Mrays/s: rays \
(here camera rays only: the sweep casts no shadow rays) of the whole render per second \
(width·height / render time, shading included). Trace-only: the single-ray `Bvh::closest` \
on the same camera rays, all threads, no shading. The rasterizer has no rays; its rate is \
`msamples_per_s` in sweep.csv (pixel samples per second). \
Bytes/triangle: heap bytes of the BVH and the world-space geometry over the triangles.\n";

/// How render time grows from the mesh nearest to 10,000 triangles to the
/// largest, per kind and backend, and the memory per triangle of the
/// largest meshes. The goal is at most 3× from 10k to 4M triangles.
pub fn scaling_summary(rows: &[Row]) -> String {
    let mut out =
        String::from("Scaling (goal: render time at most 3x from ~10k to ~4M triangles):\n");
    for kind in MeshKind::EVERY {
        let sizes: Vec<usize> = meshes(rows)
            .into_iter()
            .filter(|&(_, k)| k == kind)
            .map(|(t, _)| t)
            .collect();
        let (Some(&small), Some(&large)) = (
            sizes
                .iter()
                .min_by(|a, b| log_distance(**a, 10_000).total_cmp(&log_distance(**b, 10_000))),
            sizes.last(),
        ) else {
            continue;
        };
        for backend in [Backend::RayTrace, Backend::Raster] {
            let pair = (
                find(rows, kind, small, backend).and_then(|r| r.result.as_ref().ok()),
                find(rows, kind, large, backend).and_then(|r| r.result.as_ref().ok()),
            );
            match pair {
                (Some(a), Some(b)) if small != large => {
                    let _ = writeln!(
                        out,
                        "{kind}, {backend}: render time {:.1} ms at {small} triangles -> {:.1} ms \
                         at {large} triangles: {:.2}x for {:.0}x the triangles",
                        a.render_ms,
                        b.render_ms,
                        b.render_ms / a.render_ms,
                        large as f64 / small as f64
                    );
                }
                (Some(_), Some(_)) => {}
                _ => {
                    let _ = writeln!(out, "{kind}, {backend}: no scaling figure (unavailable)");
                }
            }
        }
        if let Some(m) =
            find(rows, kind, large, Backend::RayTrace).and_then(|r| r.result.as_ref().ok())
        {
            let t = large.max(1) as f64;
            let _ = writeln!(
                out,
                "{kind}, raytrace memory at {large} triangles: BVH {:.1} + geometry {:.1} = {:.1} bytes/triangle",
                m.accel_bytes as f64 / t,
                m.geometry_bytes as f64 / t,
                m.bytes_per_triangle(large)
            );
        }
    }
    out
}

fn log_distance(a: usize, b: usize) -> f64 {
    ((a.max(1) as f64).ln() - (b as f64).ln()).abs()
}

/// The machine the figures come from: CPU model (Linux), cores, the
/// worker threads used and the 1-minute load average.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    // The machine may be shared: say how busy it was when the sweep began.
    let load = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_string))
        .map(|l| format!(", load average {l} at the start"))
        .unwrap_or_default();
    format!(
        "{cpu}, {cores} cores available, {} worker threads, {} {}{load}",
        rayon::current_num_threads(),
        std::env::consts::OS,
        std::env::consts::ARCH
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(kind: MeshKind, triangles: usize, backend: Backend, ok: bool) -> Row {
        Row {
            kind,
            mesh: "icosphere r=1.35 n=3".into(),
            triangles,
            backend,
            width: 64,
            height: 48,
            repeats: 3,
            result: if ok {
                Ok(Measured {
                    build_ms: 1.25,
                    render_ms: 10.5,
                    msamples_per_s: 0.2926,
                    trace_mrays_per_s: (backend == Backend::RayTrace).then_some(3.5),
                    accel_bytes: 1000,
                    geometry_bytes: 2000,
                })
            } else {
                Err("not here, \"yet\"".into())
            },
        }
    }

    #[test]
    fn csv_reads_back_what_it_wrote() {
        let rows = vec![
            row(MeshKind::Smooth, 1280, Backend::RayTrace, true),
            row(MeshKind::Smooth, 1280, Backend::Raster, false),
            row(MeshKind::Irregular, 1280, Backend::Raster, true),
        ];
        let text = csv(&rows);
        assert!(
            text.contains("\"unavailable: not here, \"\"yet\"\"\""),
            "{text}"
        );
        let back = parse_csv(&text, Path::new("x.csv")).unwrap();
        assert_eq!(back, rows);
        // 3000 bytes over 1280 triangles.
        assert!(text.lines().nth(1).unwrap().ends_with(",2.34"), "{text}");
    }

    #[test]
    fn bad_csv_names_the_line_and_field() {
        let p = Path::new("s.csv");
        let e = parse_csv("kind,mesh\n", p).unwrap_err().to_string();
        assert!(e.starts_with("s.csv:1: header"), "{e}");
        let good = csv(&[row(MeshKind::Smooth, 1280, Backend::RayTrace, true)]);
        let bad = good.replace(",1280,", ",many,");
        let e = parse_csv(&bad, p).unwrap_err().to_string();
        assert!(e.starts_with("s.csv:2: triangles"), "{e}");
    }

    #[test]
    fn table_and_summary() {
        let mut rows = Vec::new();
        for (t, ms) in [(10_240, 10.0), (4_000_000, 25.0)] {
            for backend in [Backend::RayTrace, Backend::Raster] {
                let mut r = row(MeshKind::Smooth, t, backend, backend == Backend::RayTrace);
                if let Ok(m) = r.result.as_mut() {
                    m.render_ms = ms;
                }
                rows.push(r);
            }
        }
        let table = markdown_table(&rows);
        assert_eq!(
            table
                .lines()
                .filter(|l| l.starts_with("| 4000000 |"))
                .count(),
            1
        );
        assert!(
            table.contains("n/a: raster unavailable: not here"),
            "{table}"
        );
        let s = scaling_summary(&rows);
        assert!(
            s.contains("10.0 ms at 10240 triangles -> 25.0 ms at 4000000 triangles: 2.50x"),
            "{s}"
        );
        assert!(
            s.contains("smooth, raster: no scaling figure (unavailable)"),
            "{s}"
        );
    }
}
