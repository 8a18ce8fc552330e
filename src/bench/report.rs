//! The sweep's figures as text: the CSV file (one row per mesh ×
//! backend), a Markdown table (one row per mesh, both backends side by
//! side) and the scaling summary.

use std::fmt::Write as _;
use std::path::Path;

use super::{Measured, MeshKind, Row};
use crate::error::{Error, Result};
use crate::render::Backend;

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

/// Writes [`csv`] to `path`, creating its folder.
pub fn write_csv(path: &Path, rows: &[Row]) -> Result<()> {
    write_text(path, &csv(rows))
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
after the build until the image is in memory (rays, shading, film). RT Mrays/s: primary \
rays of the whole render per second (width·height / render time, shading included). \
Trace-only: the single-ray `Bvh::closest` on the same rays, all threads, no shading. \
Bytes/triangle: heap bytes of the BVH and the world-space geometry over the triangles.\n";

/// How render time grows from the mesh nearest to 10,000 triangles to the
/// largest, per kind and backend, and the memory per triangle of the
/// largest meshes. The goal is at most 3× from 10k to 4M triangles.
pub fn scaling_summary(rows: &[Row]) -> String {
    let mut out =
        String::from("Scaling (goal: render time at most 3x from ~10k to ~4M triangles):\n");
    for kind in MeshKind::ALL {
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
