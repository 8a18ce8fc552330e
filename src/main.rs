//! The `glint` command line. Doc comments here are the `--help` text.

mod cli;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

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
    Render(RenderArgs),
    /// Assemble region/tile EXRs of one render into the whole image.
    Merge(MergeArgs),
    /// Measure BVH build and render cost against mesh size, both backends:
    /// writes sweep.csv, sweep.md and SVG plots, prints a Markdown table.
    Bench(BenchArgs),
    /// Compare two images (.png or .exr): max abs, mean abs, RMSE, PSNR,
    /// the share of pixels over a tolerance and, when both EXRs carry
    /// triangle ids, interior and edge pixels. Exit status 0 when they
    /// agree within the bounds, 1 when not, 2 on an error.
    Compare(cli::compare::CompareArgs),
    /// Render every scene of scenes/ with both backends into an HTML page.
    Gallery(cli::gallery::GalleryArgs),
}

/// Options of `glint bench`.
#[derive(Args, Debug, Clone)]
pub struct BenchArgs {
    /// Folder for sweep.csv, sweep.md and the plots.
    #[arg(long, default_value = "out/bench")]
    pub out: PathBuf,
    /// Largest mesh in triangles (default 4000000; 6000 with --quick).
    #[arg(long, value_name = "N")]
    pub max_triangles: Option<usize>,
    /// A small sweep of seconds: up to 6000 triangles at 64×64, one run
    /// per measurement.
    #[arg(long)]
    pub quick: bool,
    /// Image width (default 1024; 64 with --quick).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height (default 1024; 64 with --quick).
    #[arg(long)]
    pub height: Option<u32>,
    /// Runs of each measurement, of which the median is kept (default 3;
    /// 1 with --quick).
    #[arg(long)]
    pub repeats: Option<u32>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress and no per-mesh lines; the table still goes to stdout.
    #[arg(short, long)]
    pub quiet: bool,
    /// Measure nothing: redraw the plots, sweep.md and the table from the
    /// sweep.csv of an earlier run.
    #[arg(long, value_name = "CSV", conflicts_with_all = ["max_triangles", "quick", "width", "height", "repeats", "threads"])]
    pub from_csv: Option<PathBuf>,
}

/// Options of `glint merge`.
#[derive(Args, Debug, Clone)]
pub struct MergeArgs {
    /// The tile EXRs (any order).
    #[arg(required = true)]
    pub tiles: Vec<PathBuf>,
    /// The whole image (.exr keeps every channel; .png the colour).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Encode a PNG output with the sRGB curve.
    #[arg(long)]
    pub srgb: bool,
}

/// Options of `glint render`; command-line values override the scene's
/// `[render]` table.
#[derive(Args, Debug, Clone, Default)]
pub struct RenderArgs {
    /// The scene file (.toml) or glTF model (.glb, .gltf).
    pub scene: PathBuf,
    /// Output image; the extension picks the format (.png or .exr).
    /// Default: out/<scene name>.png.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Which renderer: raytrace (default), raster, or both (writes
    /// <out>-raytrace.<ext>, <out>-raster.<ext> and <out>-diff.png and
    /// prints their comparison; at spp > 1 the rasterizer then takes the
    /// ray tracer's samples instead of one per pixel).
    #[arg(long, value_parser = ["raytrace", "raster", "both"])]
    pub backend: Option<String>,
    /// Shading model: flat, gouraud or phong.
    #[arg(long, value_parser = ["flat", "gouraud", "phong"])]
    pub shading: Option<String>,
    /// Image width in pixels.
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels.
    #[arg(long)]
    pub height: Option<u32>,
    /// Ray tracer samples per pixel (1 = the pixel centre).
    #[arg(long)]
    pub spp: Option<u32>,
    /// Seed of every random number (area-light and pixel samples).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Cast shadow rays (ray tracer).
    #[arg(long, overrides_with = "no_shadows")]
    pub shadows: bool,
    /// Do not cast shadow rays, whatever the scene says.
    #[arg(long)]
    pub no_shadows: bool,
    /// Ray tracer area lights: auto (grid without shadows, jittered with),
    /// grid (the rasterizer's n×n cell centres) or jittered.
    #[arg(long, value_parser = ["auto", "grid", "jittered"])]
    pub area_sampling: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress, no summary; errors only.
    #[arg(short, long)]
    pub quiet: bool,
    /// Encode PNG with the sRGB curve (default: the contract's plain bytes).
    #[arg(long)]
    pub srgb: bool,
    /// EXR AOV channels, comma-separated: depth (Z), normal (N.X/N.Y/N.Z),
    /// albedo (Albedo.R/G/B), triangle (TriangleID).
    #[arg(long, value_name = "LIST")]
    pub aov: Option<String>,
    /// Print one JSON object of figures as the last line on stdout.
    #[arg(long)]
    pub stats: bool,
    /// Let glTF buffers be read from outside the model's folder.
    #[arg(long)]
    pub allow_outside_files: bool,
    /// Render only pixels x0..x1, y0..y1 (x1, y1 exclusive) into an EXR
    /// whose data window is the region.
    #[arg(long, value_name = "X0,X1,Y0,Y1", conflicts_with_all = ["crop_window", "tile"])]
    pub pixel_bounds: Option<String>,
    /// Render only a window given as fractions of the image (as pbrt).
    #[arg(long, value_name = "X0,X1,Y0,Y1", conflicts_with = "tile")]
    pub crop_window: Option<String>,
    /// Render tile I of N (I from 0): the band of rows floor(I·H/N) ..
    /// floor((I+1)·H/N), for array jobs (--tile $SLURM_ARRAY_TASK_ID/N).
    #[arg(long, value_name = "I/N")]
    pub tile: Option<String>,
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
        None => cli::render::run_default(),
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
