//! `glint render SCENE --backend both`: [`glint::compare::render_both`],
//! then `<out>-raytrace.<ext>`, `<out>-raster.<ext>` and `<out>-diff.png`
//! written and the comparison printed.

use std::path::{Path, PathBuf};
use std::time::Instant;

use glint::compare::{self, BothResult, MAX_SHARE, TOLERANCE};
use glint::image_io::{self, AovSet, WriteOptions};
use glint::scene::LightKind;
use glint::{Backend, Result};

use super::Outcome;
use super::job::Job;
use super::out;
use super::render::RenderArgs;
use super::report::{
    Stats, check_reporter, comparison_json, non_finite_warning, peak_rss_mb, print_verdict,
    show_warnings, summary,
};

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
/// `<out>-diff.png`, and prints the comparison; [`Outcome::Different`]
/// (exit status 3) when it fails. At spp > 1 the rasterizer takes the ray
/// tracer's samples (not its usual one per pixel), so that anti-aliased
/// images compare like for like.
pub fn run(args: &RenderArgs) -> Result<Outcome> {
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
    let mut reserved = job.reserve(
        &[
            (outputs[0].clone(), *aovs),
            (outputs[1].clone(), *aovs),
            (diff_path.clone(), AovSet::default()),
        ],
        2,
    )?;
    let both = compare::render_both(&job.scene, base, *region, reporter, TOLERANCE)?;
    check_reporter(reporter)?;
    let BothResult {
        raytrace_settings,
        raytrace,
        raster_settings,
        raster,
        comparison: c,
    } = &both;
    let mut stats = serde_json::Map::new();
    let mut reserved_images = reserved.drain(..2).collect::<Vec<_>>().into_iter();
    for ((settings, r), out) in [(raytrace_settings, raytrace), (raster_settings, raster)]
        .into_iter()
        .zip(&outputs)
    {
        let mut warnings = r.warnings.clone();
        warnings.extend(non_finite_warning(r, &out.display().to_string()));
        show_warnings(reporter, &warnings)?;
        let write = WriteOptions {
            srgb: args.srgb,
            aovs: *aovs,
            metadata: job.metadata(settings, args.scene(), r),
        };
        let file = reserved_images.next().expect("reserved above");
        image_io::write_to(file, &r.image, &write)?;
        let backend = settings.backend;
        if !args.job.quiet {
            out::err_line(&summary(
                &format!("{} ({backend})", args.scene().display()),
                settings,
                r,
                out,
            ))?;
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
    image_io::write_to(
        reserved.remove(0),
        &compare::diff_image(rt, ra, TOLERANCE)?,
        &WriteOptions::default(),
    )?;
    let quiet = args.job.quiet;
    if !quiet {
        out::line(&format!(
            "glint compare: {} vs {} ({} pixels)",
            outputs[0].display(),
            outputs[1].display(),
            c.pixels
        ))?;
        out::text(&c.report())?;
        out::line(&format!("  diff image  {}", diff_path.display()))?;
        if base.shadows {
            out::line(
                "  note        the rasterizer casts no shadows: shadowed pixels differ (compare with --no-shadows)",
            )?;
        }
        let area = job
            .scene
            .lights
            .iter()
            .any(|l| matches!(l.kind, LightKind::Area { .. }));
        if area {
            out::line(
                "  note        area lights: the ray tracer samples them, the rasterizer takes the grid; they agree only as samples grow",
            )?;
        }
    }
    let pass = print_verdict(c, MAX_SHARE, quiet)?;
    if args.stats {
        stats.insert("comparison".into(), comparison_json(c));
        out::line(&serde_json::Value::Object(stats).to_string())?;
    }
    Ok(if pass {
        Outcome::Done
    } else {
        Outcome::Different
    })
}
