//! `glint compare A B` and `glint render SCENE --backend both`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::Args;

use glint::PixelSamples;
use glint::Rendered;
use glint::compare::{self, Comparison};
use glint::image_io::{self, WriteOptions};
use glint::render::render_region;
use glint::{Backend, Error, Result};

use super::render::{Job, refuse_overwriting, stats_json, summary};
use crate::RenderArgs;

/// The tolerance of `render --backend both`: the contract's, for interior pixels.
const BOTH_TOLERANCE: f64 = 1e-3;

/// The contract's bound on the share of pixels that may differ.
const BOTH_MAX_SHARE: f64 = 0.01;

/// Options of `glint compare`.
#[derive(Args, Debug, Clone)]
pub struct CompareArgs {
    /// First image (.png or .exr).
    pub a: PathBuf,
    /// Second image (.png or .exr), of the same size.
    pub b: PathBuf,
    /// Write a false-colour difference image here (.png or .exr): black =
    /// equal, blue = under the tolerance (log scale down to 1/1000 of it),
    /// green -> yellow -> red = over the tolerance up to 1 (log scale),
    /// white = 1 or more, magenta = not a finite number.
    #[arg(long, value_name = "FILE")]
    pub diff: Option<PathBuf>,
    /// Largest absolute difference per channel that counts as equal.
    #[arg(long, default_value_t = 1e-3, value_name = "T")]
    pub tolerance: f64,
    /// Largest share (0..1) of pixels that may be over the tolerance; with
    /// triangle ids in both EXRs (`--aov triangle`), also the largest share
    /// of pixels that may show different triangles.
    #[arg(long, default_value_t = 0.01, value_name = "F")]
    pub max_share: f64,
}

/// `glint compare`: exit status 0 when the images agree within the
/// bounds, 1 when they do not, 2 on an error.
pub fn main(args: &CompareArgs) -> ExitCode {
    match run(args) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("glint: error: {e}");
            ExitCode::from(2)
        }
    }
}

/// Compares the two files; `Ok(false)` when they differ beyond the bounds.
pub fn run(args: &CompareArgs) -> Result<bool> {
    if !(args.tolerance.is_finite() && args.tolerance >= 0.0) {
        return Err(Error::Invalid(format!(
            "--tolerance {} must be a finite number >= 0",
            args.tolerance
        )));
    }
    if !(0.0..=1.0).contains(&args.max_share) {
        return Err(Error::Invalid(format!(
            "--max-share {} must lie in 0..1 (a share, not a percentage)",
            args.max_share
        )));
    }
    if let Some(d) = &args.diff {
        image_io::Format::of(d)?;
    }
    let a = image_io::read(&args.a)?.image;
    let b = image_io::read(&args.b)?.image;
    // A PNG, or an EXR without a TriangleID channel, reads back with every
    // id on the background: such an image carries no ids.
    let has_ids =
        |i: &glint::film::Image| i.triangle.iter().any(|&t| t != glint::film::NO_TRIANGLE);
    let use_ids = has_ids(&a) && has_ids(&b);
    let c = compare::compare(&a, &b, args.tolerance, use_ids).map_err(|e| {
        Error::Invalid(format!("{} vs {}: {e}", args.a.display(), args.b.display()))
    })?;
    println!(
        "glint compare: {} vs {} ({}×{}, {} pixels)",
        args.a.display(),
        args.b.display(),
        a.region.width(),
        a.region.height(),
        c.pixels
    );
    print!("{}", c.report());
    if let Some(d) = &args.diff {
        let img = compare::diff_image(&a, &b, args.tolerance)?;
        image_io::write(d, &img, &WriteOptions::default())?;
        println!("  diff image  {}", d.display());
    }
    Ok(print_verdict(&c, args.max_share))
}

fn print_verdict(c: &Comparison, max_share: f64) -> bool {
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
pub fn render_both(args: &RenderArgs) -> Result<()> {
    let start = Instant::now();
    let job = Job::prepare(args)?;
    let Job {
        reporter,
        aovs,
        settings: base,
        region,
        output,
        ..
    } = &job;
    let (aovs, region) = (*aovs, *region);
    let outputs = [
        with_suffix(output, &Backend::RayTrace.to_string(), None),
        with_suffix(output, &Backend::Raster.to_string(), None),
    ];
    let diff_path = with_suffix(output, "diff", Some("png"));
    for out in outputs.iter().chain([&diff_path]) {
        refuse_overwriting(&args.scene, out)?;
    }
    let mut rendered: Vec<Rendered> = Vec::new();
    let mut stats = serde_json::Map::new();
    for (backend, out) in [Backend::RayTrace, Backend::Raster]
        .into_iter()
        .zip(&outputs)
    {
        // The rasterizer takes the ray tracer's samples, so that the images
        // compare like for like when the scene asks for spp > 1.
        let settings = glint::RenderSettings {
            backend,
            raster_samples: PixelSamples::RayTracer,
            ..base.clone()
        };
        let r = render_region(&job.scene, &settings, region, reporter)?;
        for w in &r.warnings {
            reporter.say(&format!("glint: warning: {w}"));
        }
        let write = WriteOptions {
            srgb: args.srgb,
            aovs,
            metadata: job.metadata(&settings, &args.scene, &r),
        };
        image_io::write(out, &r.image, &write)?;
        if !args.quiet {
            eprintln!(
                "{}",
                summary(&format!("{} ({backend})", args.scene.display()), &r, out)
            );
        }
        let total_ms = start.elapsed().as_secs_f64() * 1e3;
        let json: serde_json::Value =
            serde_json::from_str(&stats_json(&settings, &r, total_ms)).unwrap_or_default();
        stats.insert(backend.to_string(), json);
        rendered.push(r);
    }
    let (rt, ra) = (&rendered[0].image, &rendered[1].image);
    let c = compare::compare(rt, ra, BOTH_TOLERANCE, true)?;
    image_io::write(
        &diff_path,
        &compare::diff_image(rt, ra, BOTH_TOLERANCE)?,
        &WriteOptions::default(),
    )?;
    if !args.quiet {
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
            .any(|l| matches!(l.kind, glint::scene::LightKind::Area { .. }));
        if area {
            println!(
                "  note        area lights: the ray tracer samples them, the rasterizer takes the grid; they agree only as samples grow"
            );
        }
        print_verdict(&c, BOTH_MAX_SHARE);
    }
    if args.stats {
        stats.insert(
            "comparison".into(),
            serde_json::json!({
                "max_abs": c.max_abs,
                "mean_abs": c.mean_abs,
                "rmse": c.rmse,
                "psnr": c.psnr,
                "share_over": c.share_over(),
                "tolerance": c.tolerance,
                "interior_max": c.ids.map(|f| f.interior_max),
                "share_differing": c.share_differing(),
            }),
        );
        println!("{}", serde_json::Value::Object(stats));
    }
    Ok(())
}
