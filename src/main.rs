//! The `glint` command line. Doc comments here are the `--help` text.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use cli::Outcome;
use cli::job::BackendChoice;

/// glint: a CPU ray tracer and reference rasterizer for the Phong
/// illumination lecture.
///
/// With no command, `glint` renders the embedded default scene (the
/// lecture's low-poly sphere in flat, Gouraud and Phong shading, side by
/// side) into out/default.png, and each model alone into
/// out/default-<model>.png, in the current folder.
#[derive(Parser, Debug)]
#[command(
    name = "glint",
    version,
    about,
    long_about,
    after_help = "Exit status: 0 success; 1 bad input, a refused limit or a failed read or write \
(one line on stderr says why); 2 bad usage (an unknown flag or value); 3 a comparison that \
failed (glint compare, glint render --backend both); 101 an internal error (a bug: please \
report it); 128 + N when stopped by signal N (130 for Ctrl-C), after removing unfinished \
output files."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene (.toml) or a glTF model (.glb / .gltf) to PNG or EXR.
    Render(cli::render::RenderArgs),
    /// Assemble the region/tile images of one render (EXR, or PNG with
    /// glint's region chunk) into the whole image.
    Merge(cli::merge::MergeArgs),
    /// Measure BVH build and render cost against mesh size, both backends:
    /// writes sweep.csv, sweep.md and SVG plots, prints a Markdown table.
    Bench(cli::bench::BenchArgs),
    /// Compare two images (.png or .exr): max abs, mean abs, RMSE, PSNR,
    /// the share of pixels over a tolerance and, when both EXRs carry
    /// triangle ids, interior and edge pixels; FLIP with --metric flip.
    /// Exit status 0 when they agree within the bounds, 3 when not, 1 on
    /// an error.
    Compare(cli::compare::CompareArgs),
    /// Render the gallery scenes (built into glint, or every .toml of
    /// --scenes DIR) with both backends into an HTML page.
    Gallery(cli::gallery::GalleryArgs),
}

fn main() -> ExitCode {
    // A panic is a bug in glint, never the user's fault: say so on one
    // line (no backtrace dump); the exit status is then 101. The write
    // may fail (stderr closed): it must not panic again.
    std::panic::set_hook(Box::new(|info| {
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".into());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        cli::out::last_words(&format!(
            "glint: internal error: {what}{at} (a bug in glint: please report it with the input)"
        ));
    }));
    cli::signals::install();
    let cli = Cli::parse();
    let result = match cli.command {
        None => cli::default::run().map(|()| Outcome::Done),
        Some(Command::Render(args)) if args.job.backend == Some(BackendChoice::Both) => {
            cli::both::run(&args)
        }
        Some(Command::Render(args)) => cli::render::run(&args).map(|()| Outcome::Done),
        Some(Command::Merge(args)) => cli::merge::run(&args).map(|()| Outcome::Done),
        Some(Command::Gallery(args)) => cli::gallery::run(&args).map(|()| Outcome::Done),
        Some(Command::Bench(args)) => cli::bench::run(&args).map(|()| Outcome::Done),
        Some(Command::Compare(args)) => cli::compare::run(&args),
    };
    match result {
        Ok(outcome) => outcome.exit_code(),
        Err(e) => {
            cli::out::last_words(&format!("glint: error: {e}"));
            ExitCode::from(cli::EXIT_BAD_INPUT)
        }
    }
}
