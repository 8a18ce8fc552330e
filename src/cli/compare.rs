//! `glint compare A B`: two image files compared by the comparison rule.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use glint::compare;
use glint::image_io::{self, WriteOptions};
use glint::{Error, Result};

use super::report::print_verdict;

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
