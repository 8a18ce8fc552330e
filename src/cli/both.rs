//! `glint render SCENE --backend both`: [`glint::compare::render_both`],
//! then `<out>-raytrace.<ext>`, `<out>-raster.<ext>` and `<out>-diff.png`
//! written and the comparison printed.

use std::path::{Path, PathBuf};
use std::time::Instant;

use glint::compare::{self, BothResult, MAX_SHARE, TOLERANCE};
use glint::image_io::{self, WriteOptions};
use glint::scene::LightKind;
use glint::{Backend, Result};

use super::job::{Job, refuse_overwriting};
use super::render::RenderArgs;
use super::report::{Stats, comparison_json, peak_rss_mb, print_verdict, summary};

/// `out/x.exr` + `raster` -> `out/x-raster.exr`.
fn with_suffix(path: &Path, suffix: &str, ext: Option<&str>) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "render".into());
    let ext = ext
        .map(str::to_string)
        .or_else(|| path.extension().map(|e| e.to_string_lossy().into_owned()))
        .unwrap_or_else(|| "png".into());
    path.with_file_name(format!("{stem}-{suffix}.{ext}"))
}

/// `glint render SCENE --backend both`: renders with the ray tracer and
/// the rasterizer, writes `<out>-raytrace.<ext>`, `<out>-raster.<ext>` and
/// `<out>-diff.png`, and prints the comparison. At spp > 1 the rasterizer
/// takes the ray tracer's samples (not its usual one per pixel), so that
/// anti-aliased images compare like for like.
pub fn run(args: &RenderArgs) -> Result<()> {
    let start = Instant::now();
    let job = Job::prepare(&args.job)?;
    let Job {
        reporter,
        aovs,
        settings: base,
        region,
        output,
        ..
    } = &job;
    let outputs = [
        with_suffix(output, &Backend::RayTrace.to_string(), None),
        with_suffix(output, &Backend::Raster.to_string(), None),
    ];
    let diff_path = with_suffix(output, "diff", Some("png"));
    for out in outputs.iter().chain([&diff_path]) {
        refuse_overwriting(args.scene(), out)?;
    }
    let both = compare::render_both(&job.scene, base, *region, reporter, TOLERANCE)?;
    let BothResult {
        raytrace_settings,
        raytrace,
        raster_settings,
        raster,
        comparison: c,
    } = &both;
    let mut stats = serde_json::Map::new();
    for ((settings, r), out) in [(raytrace_settings, raytrace), (raster_settings, raster)]
        .into_iter()
        .zip(&outputs)
    {
        for w in &r.warnings {
            reporter.say(&format!("glint: warning: {w}"));
        }
        let write = WriteOptions {
            srgb: args.srgb,
            aovs: *aovs,
            metadata: job.metadata(settings, args.scene(), r),
        };
        image_io::write(out, &r.image, &write)?;
        let backend = settings.backend;
        if !args.job.quiet {
            eprintln!(
                "{}",
                summary(&format!("{} ({backend})", args.scene().display()), r, out)
            );
        }
        let figures = Stats {
            settings,
            rendered: r,
            total_ms: start.elapsed().as_secs_f64() * 1e3,
            peak_rss_mb: peak_rss_mb(),
        };
        stats.insert(backend.to_string(), figures.to_json());
    }
    let (rt, ra) = (&raytrace.image, &raster.image);
    image_io::write(
        &diff_path,
        &compare::diff_image(rt, ra, TOLERANCE)?,
        &WriteOptions::default(),
    )?;
    if !args.job.quiet {
        println!(
            "glint compare: {} vs {} ({} pixels)",
            outputs[0].display(),
            outputs[1].display(),
            c.pixels
        );
        print!("{}", c.report());
        println!("  diff image  {}", diff_path.display());
        if base.shadows {
            println!(
                "  note        the rasterizer casts no shadows: shadowed pixels differ (compare with --no-shadows)"
            );
        }
        let area = job
            .scene
            .lights
            .iter()
            .any(|l| matches!(l.kind, LightKind::Area { .. }));
        if area {
            println!(
                "  note        area lights: the ray tracer samples them, the rasterizer takes the grid; they agree only as samples grow"
            );
        }
        print_verdict(c, MAX_SHARE);
    }
    if args.stats {
        stats.insert("comparison".into(), comparison_json(c));
        println!("{}", serde_json::Value::Object(stats));
    }
    Ok(())
}
