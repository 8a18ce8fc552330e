//! What the commands print about a render: the one-line summary, the
//! `--stats` figures, the warnings (deduplicated and capped) and the
//! verdict of a comparison.
//!
//! Throughput has one vocabulary (README, "Throughput"): **camera rays**
//! (the ray tracer's rays from the camera, one per pixel sample),
//! **shadow rays** (toward light samples), **rays** = camera + shadow rays
//! and **Mrays/s** their millions per second of render time (the ray
//! tracer only); **fragments** (samples the rasterizer shades) and
//! **samples** (pixel samples of the image, both backends) with
//! **Msamples/s**. The rasterizer has no rays.

use std::collections::HashSet;
use std::path::Path;

use serde_json::{Value, json};

use glint::compare::Comparison;
use glint::progress::Reporter;
use glint::{Backend, RenderSettings, Rendered, Result};

use super::out;

/// Peak resident memory of this process in MiB (Linux; 0 elsewhere).
pub fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<f64>().ok())
        })
        .map(|kb| kb / 1024.0)
        .unwrap_or(0.0)
}

/// Pixel samples of a render: the region's pixels times the samples each
/// backend takes per pixel.
pub fn samples(settings: &RenderSettings, r: &Rendered) -> u64 {
    let per_pixel = match settings.backend {
        Backend::RayTrace => settings.spp.max(1),
        Backend::Raster => settings.raster_samples.count(settings.spp),
    };
    r.image.region.pixel_count() as u64 * per_pixel as u64
}

fn per_second(n: u64, r: &Rendered) -> f64 {
    n as f64 / r.stats.render.as_secs_f64().max(1e-9) / 1e6
}

/// `glint: <label>: N triangles, build …, render …, <throughput> -> <out>`:
/// camera and shadow rays and Mrays/s for the ray tracer, samples,
/// fragments and Msamples/s for the rasterizer.
pub fn summary(label: &str, settings: &RenderSettings, r: &Rendered, out: &Path) -> String {
    let s = &r.stats;
    let throughput = match settings.backend {
        Backend::RayTrace => format!(
            "{} camera rays + {} shadow rays, {:.2} Mrays/s",
            s.camera_rays,
            s.shadow_rays,
            per_second(s.camera_rays + s.shadow_rays, r)
        ),
        Backend::Raster => {
            let n = samples(settings, r);
            format!(
                "{n} samples, {} fragments, {:.2} Msamples/s",
                s.fragments,
                per_second(n, r)
            )
        }
    };
    format!(
        "glint: {label}: {} triangles, build {:.1} ms, render {:.1} ms, {throughput} -> {}",
        s.triangles,
        s.build.as_secs_f64() * 1e3,
        s.render.as_secs_f64() * 1e3,
        out.display()
    )
}

/// The `--stats` figures of one render: its settings and figures, the
/// time since the command started and the process's peak memory.
#[derive(Debug, Clone)]
pub struct Stats<'a> {
    /// The settings it rendered with.
    pub settings: &'a RenderSettings,
    /// The render.
    pub rendered: &'a Rendered,
    /// Milliseconds from the command's start until the image was written.
    pub total_ms: f64,
    /// [`peak_rss_mb`] at that time.
    pub peak_rss_mb: f64,
}

impl Stats<'_> {
    /// The JSON object (field names as documented in the README, in the
    /// throughput vocabulary above: `mrays_per_s` is null for the
    /// rasterizer, `mfragments_per_s` null for the ray tracer).
    pub fn to_json(&self) -> Value {
        let (settings, r) = (self.settings, self.rendered);
        let s = &r.stats;
        let rt = settings.backend == Backend::RayTrace;
        let n = samples(settings, r);
        let mut v = json!({
            "triangles": s.triangles,
            "width": settings.width,
            "height": settings.height,
            "spp": settings.spp,
            "backend": settings.backend.to_string(),
            "shading": settings.shading.to_string(),
            "prepare_ms": s.prepare.as_secs_f64() * 1e3,
            "build_ms": s.build.as_secs_f64() * 1e3,
            "render_ms": s.render.as_secs_f64() * 1e3,
            "total_ms": self.total_ms,
            "samples": n,
            "camera_rays": s.camera_rays,
            "shadow_rays": s.shadow_rays,
            "fragments": s.fragments,
            "msamples_per_s": per_second(n, r),
            "mrays_per_s": rt.then(|| per_second(s.camera_rays + s.shadow_rays, r)),
            "mfragments_per_s": (!rt).then(|| per_second(s.fragments, r)),
            "accel_bytes": s.accel_bytes,
            "geometry_bytes": s.geometry_bytes,
            "peak_rss_mb": self.peak_rss_mb,
        });
        // The render's time split into tracing camera rays, tracing
        // shadow rays and shading (with film), as shares of render_ms.
        if let (Some([c, sh, rest]), Some(o)) = (s.split.wall_ms(s.render), v.as_object_mut()) {
            o.insert("camera_rays_ms".into(), json!(c));
            o.insert("shadow_rays_ms".into(), json!(sh));
            o.insert("shading_ms".into(), json!(rest));
            if s.shadow_rays > 0 && sh > 0.0 {
                o.insert(
                    "shadow_mrays_per_s".into(),
                    json!(s.shadow_rays as f64 / (sh * 1e3)),
                );
            }
            o.insert(
                "camera_mrays_per_s".into(),
                json!(s.camera_rays as f64 / (c * 1e3).max(1e-9)),
            );
        }
        v
    }
}

/// Most warnings a command shows; the others are counted in one line.
pub const MAX_WARNINGS_SHOWN: usize = 100;

/// Prints `warnings` as `glint: warning: …` lines on stderr: each distinct
/// warning once, at most [`MAX_WARNINGS_SHOWN`], then one line counting the
/// rest. Linear in the number of warnings. A failed write is an error.
pub fn show_warnings(reporter: &Reporter, warnings: &[String]) -> Result<()> {
    let mut seen: HashSet<&str> = HashSet::with_capacity(warnings.len().min(1 << 16));
    let mut shown = 0usize;
    let mut hidden = 0usize;
    for w in warnings {
        if !seen.insert(w.as_str()) {
            continue;
        }
        if shown < MAX_WARNINGS_SHOWN {
            reporter.say(&format!("glint: warning: {w}"));
            shown += 1;
        } else {
            hidden += 1;
        }
    }
    if hidden > 0 {
        reporter.say(&format!(
            "glint: warning: … and {hidden} more distinct warnings not shown ({} in all)",
            warnings.len()
        ));
    }
    check_reporter(reporter)
}

/// The reporter's first failed write, as an error.
pub fn check_reporter(reporter: &Reporter) -> Result<()> {
    match reporter.write_error() {
        Some(e) => Err(glint::Error::Invalid(e)),
        None => Ok(()),
    }
}

/// The documented rule for values that are not finite: glint renders them
/// (an overflow of a light too bright or too close to a surface, a NaN
/// from degenerate input), and says so: one warning with their count and
/// the first pixel. An EXR keeps them as they are; a PNG writes a NaN as
/// 0 and ±∞ clamped like any value.
pub fn non_finite_warning(r: &Rendered, what: &str) -> Option<String> {
    let img = &r.image;
    if img.all_finite() {
        return None;
    }
    let first = img.rgb.iter().position(|c| !c.is_finite())?;
    let count = img.rgb.iter().filter(|c| !c.is_finite()).count();
    let w = img.region.width() as usize;
    let (x, y) = (
        img.region.x0 as usize + first % w,
        img.region.y0 as usize + first / w,
    );
    Some(format!(
        "{what}: {count} pixels are not finite numbers (infinite or NaN; the first at pixel ({x}, {y}), value {}): a light too bright or touching a surface? An EXR keeps them; a PNG writes NaN as 0",
        img.rgb[first]
    ))
}

/// The `comparison` object of `--backend both --stats`.
pub fn comparison_json(c: &Comparison) -> Value {
    json!({
        "max_abs": c.max_abs,
        "mean_abs": c.mean_abs,
        "rmse": c.rmse,
        "psnr": c.psnr,
        "share_over": c.share_over(),
        "tolerance": c.tolerance,
        "interior_max": c.ids.map(|f| f.interior_max),
        "share_differing": c.share_differing(),
    })
}

/// Prints `result PASS` or `result FAIL: why` (unless `quiet`); true for
/// a pass.
pub fn print_verdict(c: &Comparison, max_share: f64, quiet: bool) -> Result<bool> {
    let (line, pass) = match c.verdict(max_share) {
        Ok(()) => ("  result      PASS".to_string(), true),
        Err(why) => (format!("  result      FAIL: {why}"), false),
    };
    if !quiet {
        out::line(&line)?;
    }
    Ok(pass)
}
