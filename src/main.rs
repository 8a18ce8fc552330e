//! The `glint` command line. Doc comments here are the `--help` text.

mod cli;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use cli::job::BackendChoice;

/// glint: a CPU ray tracer and reference rasterizer for the Phong
/// illumination lecture. With no command, renders the embedded default
/// scene (a low-poly sphere, flat / Gouraud / Phong side by side) into out/.
#[derive(Parser, Debug)]
#[command(name = "glint", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene (.toml) or a glTF model (.glb / .gltf) to PNG or EXR.
    Render(cli::render::RenderArgs),
    /// Assemble region/tile EXRs of one render into the whole image.
    Merge(cli::merge::MergeArgs),
    /// Measure BVH build and render cost against mesh size, both backends:
    /// writes sweep.csv, sweep.md and SVG plots, prints a Markdown table.
    Bench(cli::bench::BenchArgs),
    /// Compare two images (.png or .exr): max abs, mean abs, RMSE, PSNR,
    /// the share of pixels over a tolerance and, when both EXRs carry
    /// triangle ids, interior and edge pixels. Exit status 0 when they
    /// agree within the bounds, 1 when not, 2 on an error.
    Compare(cli::compare::CompareArgs),
    /// Render every scene of scenes/ with both backends into an HTML page.
    Gallery(cli::gallery::GalleryArgs),
}

fn main() -> ExitCode {
    // A panic is a bug in glint, never the user's fault: say so on one
    // line (no backtrace dump), and exit non-zero as a panic does.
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
        eprintln!(
            "glint: internal error: {what}{at} (a bug in glint: please report it with the input)"
        );
    }));
    let cli = Cli::parse();
    let result = match cli.command {
        None => cli::default::run(),
        Some(Command::Render(args)) if args.job.backend == Some(BackendChoice::Both) => {
            cli::both::run(&args)
        }
        Some(Command::Render(args)) => cli::render::run(&args),
        Some(Command::Merge(args)) => cli::merge::run(&args),
        Some(Command::Gallery(args)) => cli::gallery::run(&args),
        Some(Command::Bench(args)) => cli::bench::run(&args),
        Some(Command::Compare(args)) => return cli::compare::main(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("glint: error: {e}");
            ExitCode::FAILURE
        }
    }
}
