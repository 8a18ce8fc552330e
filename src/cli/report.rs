//! What the commands print about a render: the one-line summary, the
//! `--stats` figures and the verdict of a comparison.

use std::path::Path;

use serde_json::{Value, json};

use glint::compare::Comparison;
use glint::{RenderSettings, Rendered};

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

/// `glint: <label>: N triangles, build …, render …, … Mrays/s -> <out>`.
pub fn summary(label: &str, r: &Rendered, out: &Path) -> String {
    let s = &r.stats;
    format!(
        "glint: {label}: {} triangles, build {:.1} ms, render {:.1} ms, {:.2} Mrays/s -> {}",
        s.triangles,
        s.build.as_secs_f64() * 1e3,
        s.render.as_secs_f64() * 1e3,
        s.rays_per_second() / 1e6,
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
    /// The JSON object (field names as documented in the README; the
    /// throughput fields keep their historical names `primary_rays`, which
    /// counts camera rays or raster fragments, and `mrays_per_s`).
    pub fn to_json(&self) -> Value {
        let (settings, s) = (self.settings, &self.rendered.stats);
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
            "primary_rays": s.samples_shaded(),
            "shadow_rays": s.shadow_rays,
            "mrays_per_s": s.rays_per_second() / 1e6,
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

/// Prints `result PASS` or `result FAIL: why`; true for a pass.
pub fn print_verdict(c: &Comparison, max_share: f64) -> bool {
    match c.verdict(max_share) {
        Ok(()) => {
            println!("  result      PASS");
            true
        }
        Err(why) => {
            println!("  result      FAIL: {why}");
            false
        }
    }
}
