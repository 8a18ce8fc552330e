//! `glint compare A B`: two image files compared by the comparison rule,
//! and by FLIP with `--metric flip`.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use glint::compare;
use glint::flip::{self, FlipOptions};
use glint::image_io::{self, WriteOptions};
use glint::limits::check_memory;
use glint::output::OutputFile;
use glint::{Error, Result, input};

use super::Outcome;
use super::out;
use super::report::print_verdict;

/// A figure `compare` can add to the per-pixel ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Metric {
    /// FLIP, the perceptual metric (LDR-FLIP of the display images).
    Flip,
}

/// Options of `glint compare`.
#[derive(Args, Debug, Clone)]
pub struct CompareArgs {
    /// First image (.png or .exr): the reference.
    pub a: PathBuf,
    /// Second image (.png or .exr), of the same size: the test image.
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
    /// Add a figure: `flip` prints FLIP's mean, median, max and weighted
    /// quartiles (images up to 4096×4096; the verdict stays the per-pixel
    /// rule's).
    #[arg(long, value_enum, value_name = "METRIC")]
    pub metric: Vec<Metric>,
    /// With --metric flip: write FLIP's per-pixel error map (magma
    /// colours) here (.png or .exr).
    #[arg(long, value_name = "FILE", requires = "metric")]
    pub flip_map: Option<PathBuf>,
}

/// `glint compare`: [`Outcome::Done`] when the images agree within the
/// bounds (exit status 0), [`Outcome::Different`] when they do not (3);
/// an error (1) when they cannot be compared.
pub fn run(args: &CompareArgs) -> Result<Outcome> {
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
    let use_flip = args.metric.contains(&Metric::Flip);
    let outputs: Vec<&PathBuf> = args.diff.iter().chain(&args.flip_map).collect();
    for o in &outputs {
        image_io::check_output(o, &WriteOptions::default())?;
    }
    // Headers first: sizes checked against each other, the limits and the
    // memory before either image is decoded.
    let (ha, hb) = (
        image_io::read_header(&args.a)?,
        image_io::read_header(&args.b)?,
    );
    if (ha.width, ha.height, ha.region) != (hb.width, hb.height, hb.region) {
        let r = |h: &image_io::Header| {
            let g = h.region;
            format!(
                "{}×{} (pixels x {}..{}, y {}..{})",
                h.width, h.height, g.x0, g.x1, g.y0, g.y1
            )
        };
        return Err(Error::Invalid(format!(
            "{} vs {}: the images differ in size: {} vs {}",
            args.a.display(),
            args.b.display(),
            r(&ha),
            r(&hb)
        )));
    }
    let pixels = ha.region.pixel_count() as u64;
    if use_flip && pixels > flip::MAX_PIXELS {
        return Err(Error::Invalid(format!(
            "{} vs {}: FLIP: the images are {}×{} = {pixels} pixels, over the limit of {} (4096×4096)",
            args.a.display(),
            args.b.display(),
            ha.region.width(),
            ha.region.height(),
            flip::MAX_PIXELS
        )));
    }
    let need = ha.read_bytes()
        + hb.read_bytes()
        + pixels * (10 + 16 * outputs.len() as u64)
        + if use_flip {
            pixels * flip::BYTES_PER_PIXEL
        } else {
            0
        };
    check_memory(need, "comparing the images").map_err(Error::Invalid)?;
    for o in &outputs {
        input::refuse_overwriting(o)?;
    }
    let mut reserved: Vec<OutputFile> = outputs
        .iter()
        .map(|o| OutputFile::create(o))
        .collect::<Result<_>>()?;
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
    out::line(&format!(
        "glint compare: {} vs {} ({}×{}, {} pixels)",
        args.a.display(),
        args.b.display(),
        a.region.width(),
        a.region.height(),
        c.pixels
    ))?;
    out::text(&c.report())?;
    if use_flip {
        let options = FlipOptions::for_files(&args.a, &args.b, args.flip_map.is_some());
        let f = flip::flip(&a, &b, &options)?;
        out::text(&f.report())?;
        if let Some(map) = &args.flip_map {
            let img = f
                .error_image()
                .ok_or_else(|| Error::Invalid("FLIP returned no error map".into()))?;
            let file = reserved.pop().expect("reserved above");
            image_io::write_to(file, &img, &WriteOptions::default())?;
            out::line(&format!("  FLIP map    {}", map.display()))?;
        }
    }
    if let Some(d) = &args.diff {
        let img = compare::diff_image(&a, &b, args.tolerance)?;
        image_io::write_to(reserved.remove(0), &img, &WriteOptions::default())?;
        out::line(&format!("  diff image  {}", d.display()))?;
    }
    Ok(if print_verdict(&c, args.max_share, false)? {
        Outcome::Done
    } else {
        Outcome::Different
    })
}
