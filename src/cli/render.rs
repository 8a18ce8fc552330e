//! `glint render SCENE ...` with one backend (`--backend both` is
//! [`super::both`]).

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use glint::image_io::{self, WriteOptions};
use glint::render::render_region;
use glint::{RenderSettings, Result};

use super::job::{Job, JobArgs};
use super::out;
use super::report::{
    Stats, check_reporter, non_finite_warning, peak_rss_mb, show_warnings, summary,
};

/// Options of `glint render`; command-line values override the scene's
/// `[render]` table.
#[derive(Args, Debug, Clone, Default)]
pub struct RenderArgs {
    /// What to render, how and where to.
    #[command(flatten)]
    pub job: JobArgs,
    /// Encode PNG with the sRGB curve (default: plain bytes, no gamma).
    #[arg(long)]
    pub srgb: bool,
    /// Print one JSON object of figures as the last line on stdout.
    #[arg(long)]
    pub stats: bool,
}

impl RenderArgs {
    /// The scene file as given.
    pub fn scene(&self) -> &PathBuf {
        &self.job.scene
    }
}

/// `glint render SCENE ...` with one backend: everything checkable
/// checked and the output reserved ([`Job::reserve`]) before the render.
pub fn run(args: &RenderArgs) -> Result<()> {
    let start = Instant::now();
    let job = Job::prepare(&args.job)?;
    let Job {
        reporter,
        aovs,
        settings,
        region,
        output,
        ..
    } = &job;
    let mut reserved = job.reserve(&[(output.clone(), *aovs)], 1)?;
    // Triangle ids only where the output holds them (an EXR's channel).
    let ids = RenderSettings {
        triangle_ids: aovs.triangle,
        ..settings.clone()
    };
    let rendered = render_region(&job.scene, &ids, *region, reporter)?;
    check_reporter(reporter)?;
    let mut warnings = rendered.warnings.clone();
    warnings.extend(non_finite_warning(&rendered, &output.display().to_string()));
    show_warnings(reporter, &warnings)?;
    let write = WriteOptions {
        srgb: args.srgb,
        aovs: *aovs,
        metadata: job.metadata(settings, args.scene(), &rendered),
    };
    image_io::write_to(reserved.remove(0), &rendered.image, &write)?;
    let total_ms = start.elapsed().as_secs_f64() * 1e3;
    if !args.job.quiet {
        out::err_line(&summary(
            &args.scene().display().to_string(),
            settings,
            &rendered,
            output,
        ))?;
    }
    if args.stats {
        let stats = Stats {
            settings,
            rendered: &rendered,
            total_ms,
            peak_rss_mb: peak_rss_mb(),
        };
        out::line(&stats.to_json().to_string())?;
    }
    Ok(())
}
