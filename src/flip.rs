//! FLIP, a perceptual difference between two images, by NVIDIA's reference
//! code (the `nv-flip` crate): the metric that pbrt's `imgtool diff` reports
//! beside the per-pixel figures of [`crate::compare`].
//!
//! ## What the numbers mean
//! FLIP (Andersson et al., "FLIP: A Difference Evaluator for Alternating
//! Images", 2020) models what a viewer notices when flipping between the
//! two images on a screen at a given viewing distance. Both images are
//! filtered by the eye's contrast sensitivity, compared in a perceptual
//! colour space (HyAB distance in CIELAB, with the Hunt effect), and the
//! colour difference is amplified where edges or points differ. Each pixel
//! gets an error in [0, 1]: 0 is no visible difference; the scale's top, 1,
//! is set by the difference between pure green and pure blue. The figures are
//! statistics of that per-pixel map:
//! - **mean**, the single number the FLIP authors recommend;
//! - **min**, **max**;
//! - the **median**, and the **weighted quartiles** of NVIDIA's tool, whose
//!   histogram weights every pixel by its error, so they tell where most of
//!   the visible error lies.
//!
//! Some marks (the flat fields by the hand formula of `tests/flip.rs`,
//! the noise measured): identical images 0; a flat grey made 1 % brighter
//! 0 where that stays within one 8-bit step; a flat grey made 10 % brighter
//! 0.07 (dark grey, linear 0.05) to 0.12 (mid grey, 0.5); ±2.5 % noise on a
//! smooth image 0.02 to 0.03; black against white 0.97; pure green against
//! pure blue 1.
//!
//! ## LDR only
//! This is **LDR-FLIP**: it compares two 8-bit images as they are shown on
//! a display, so values over 1 clip to white and differences in them are
//! not seen. It is not HDR-FLIP (which tone-maps a range of exposures and
//! which `nv-flip` does not expose); an HDR render compared here is
//! compared as its clipped display image.
//!
//! ## Which 8-bit values
//! Linear colours become display code values as glint's PNG writer makes
//! them ([`Image::encode`]), by one [`Encoding`] per image: an EXR holds
//! linear light, shown through the sRGB curve ([`Encoding::Srgb`]); a PNG's
//! bytes are already what the screen shows ([`Encoding::Plain`]: a glint
//! PNG written without `--srgb` shows its linear values straight, as the
//! lecture's WebGL does). [`FlipOptions::for_files`] picks them by the file
//! names. Values that are not finite encode as the PNG writer encodes them
//! (NaN as 0, +∞ as 255).
//!
//! ## Limits
//! The images must have the same size, and at most [`MAX_PIXELS`] pixels:
//! FLIP keeps about six float RGB images of that size at once (see
//! [`BYTES_PER_PIXEL`]), and takes about 1.3 µs a pixel on one core (its
//! C++ is built without OpenMP). Both are checked before anything is
//! allocated, so a bad pair gives an error, never `nv-flip`'s panic.

use std::path::Path;

use glam::Vec3;

use crate::error::{Error, Result};
use crate::film::{Image, Region};

/// The largest image FLIP is run on: 4096 × 4096 pixels.
pub const MAX_PIXELS: u64 = 4096 * 4096;

/// Peak memory of one comparison per pixel, as measured on this machine
/// (`cargo run --release --example flip_memory`: 76 bytes at 512² and at
/// 2048²), plus the two 8-bit copies: [`MAX_PIXELS`] keeps a comparison
/// under about 1.3 GiB.
pub const BYTES_PER_PIXEL: u64 = 82;

/// How an image's linear values become the code values a display shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// Through the sRGB curve (linear light, as in an EXR).
    Srgb,
    /// Straight: floor(clamp(v, 0, 1)·255 + 0.5), the PNG bytes of
    /// docs/conventions.md ("Output encoding"; a PNG read back gives its
    /// own bytes again).
    Plain,
}

impl Encoding {
    /// A `.png` is shown as its bytes; anything else (EXR) through sRGB.
    pub fn for_file(path: &Path) -> Self {
        let png = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("png"));
        if png { Encoding::Plain } else { Encoding::Srgb }
    }

    fn name(self) -> &'static str {
        match self {
            Encoding::Srgb => "sRGB",
            Encoding::Plain => "plain",
        }
    }
}

/// How to run a comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlipOptions {
    /// Display encoding of the reference image.
    pub reference: Encoding,
    /// Display encoding of the test image.
    pub test: Encoding,
    /// Pixels per degree of visual angle: 67 (FLIP's default) is a 0.7 m
    /// wide 4K monitor seen from 0.7 m. Smaller values see less detail.
    pub pixels_per_degree: f32,
    /// Keep the per-pixel error map ([`Flip::error`], [`Flip::error_image`]).
    pub error_map: bool,
}

impl Default for FlipOptions {
    /// Both images linear light shown through sRGB, FLIP's viewing
    /// distance, no error map.
    fn default() -> Self {
        FlipOptions {
            reference: Encoding::Srgb,
            test: Encoding::Srgb,
            pixels_per_degree: nv_flip::DEFAULT_PIXELS_PER_DEGREE,
            error_map: false,
        }
    }
}

impl FlipOptions {
    /// The encodings of two files by their names ([`Encoding::for_file`]),
    /// the default viewing distance, and an error map when `error_map`.
    pub fn for_files(reference: &Path, test: &Path, error_map: bool) -> Self {
        FlipOptions {
            reference: Encoding::for_file(reference),
            test: Encoding::for_file(test),
            error_map,
            ..FlipOptions::default()
        }
    }
}

/// The figures of one FLIP comparison (each in [0, 1]).
#[derive(Debug, Clone, PartialEq)]
pub struct Flip {
    /// Columns and rows compared.
    pub width: u32,
    /// Rows compared.
    pub height: u32,
    /// Mean per-pixel error: FLIP's one number.
    pub mean: f64,
    /// Smallest per-pixel error.
    pub min: f64,
    /// Largest per-pixel error.
    pub max: f64,
    /// Median of the per-pixel errors.
    pub median: f64,
    /// First, second (median) and third quartile of the error-weighted
    /// histogram, as NVIDIA's FLIP tool prints them.
    pub weighted_quartiles: [f64; 3],
    /// The options it was run with.
    pub options: FlipOptions,
    /// Per-pixel errors, row-major, when [`FlipOptions::error_map`].
    pub error: Option<Vec<f32>>,
}

impl Flip {
    /// One line for `glint compare`, in the layout of
    /// [`crate::compare::Comparison::report`] (with its newline).
    pub fn report(&self) -> String {
        let [q1, q2, q3] = self.weighted_quartiles;
        let o = &self.options;
        let enc = if o.reference == o.test {
            o.reference.name().to_string()
        } else {
            format!("{} vs {}", o.reference.name(), o.test.name())
        };
        format!(
            "  FLIP        mean {:.4}, median {:.4}, max {:.4}; weighted quartiles {q1:.4} {q2:.4} {q3:.4} (LDR-FLIP, {enc}, {} px/degree)\n",
            self.mean, self.median, self.max, o.pixels_per_degree
        )
    }

    /// The error map in FLIP's magma colours, as an image whose plain
    /// 8-bit encoding ([`Image::encode`] without sRGB, glint's default PNG)
    /// gives the colour map's bytes exactly. `None` without an error map
    /// (or one that is not `width·height` long).
    pub fn error_image(&self) -> Option<Image> {
        let error = self.error.as_ref()?;
        if error.len() != self.width as usize * self.height as usize {
            return None;
        }
        let map = nv_flip::FlipImageFloat::with_data(self.width, self.height, error);
        let bytes = map.apply_color_lut(&nv_flip::magma_lut()).to_vec();
        let mut img = Image::new(
            self.width,
            self.height,
            Region::full(self.width, self.height),
            Vec3::ZERO,
            false,
        );
        for (p, c) in img.rgb.iter_mut().zip(bytes.chunks_exact(3)) {
            *p = Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32) / 255.0;
        }
        Some(img)
    }
}

/// Checks a size before anything of that size is allocated.
fn check_size(width: u32, height: u32) -> Result<()> {
    let pixels = width as u64 * height as u64;
    if pixels == 0 {
        return Err(Error::Invalid(format!(
            "FLIP: the images are {width}×{height}: nothing to compare"
        )));
    }
    if pixels > MAX_PIXELS {
        return Err(Error::Invalid(format!(
            "FLIP: the images are {width}×{height} = {pixels} pixels, over the limit of \
             {MAX_PIXELS} (4096×4096; FLIP would need about {} MiB)",
            (pixels * BYTES_PER_PIXEL) >> 20
        )));
    }
    Ok(())
}

/// LDR-FLIP of two images with the same frame (size and region), each
/// shown by its [`Encoding`]. Errors, never panics, on different sizes,
/// an empty or over-large region ([`MAX_PIXELS`]), or a viewing distance
/// that is not a positive number.
pub fn flip(reference: &Image, test: &Image, options: &FlipOptions) -> Result<Flip> {
    for (name, img) in [("reference", reference), ("test", test)] {
        let r = img.region;
        if r.x1 < r.x0
            || r.y1 < r.y0
            || img.rgb.len() as u64 != (r.x1 - r.x0) as u64 * (r.y1 - r.y0) as u64
        {
            return Err(Error::Invalid(format!(
                "FLIP: the {name} image's region {r:?} does not hold its {} pixels",
                img.rgb.len()
            )));
        }
    }
    let (a, b) = (reference.region, test.region);
    if (reference.width, reference.height, a) != (test.width, test.height, b) {
        return Err(Error::Invalid(format!(
            "FLIP: the images differ in size: {}×{} (pixels x {}..{}, y {}..{}) vs {}×{} (pixels x {}..{}, y {}..{})",
            reference.width,
            reference.height,
            a.x0,
            a.x1,
            a.y0,
            a.y1,
            test.width,
            test.height,
            b.x0,
            b.x1,
            b.y0,
            b.y1
        )));
    }
    check_size(a.width(), a.height())?;
    let encode = |img: &Image, e: Encoding| img.to_rgb8(e == Encoding::Srgb);
    let mut f = flip_rgb8(
        &encode(reference, options.reference),
        &encode(test, options.test),
        a.width(),
        a.height(),
        options.pixels_per_degree,
        options.error_map,
    )?;
    f.options = *options;
    Ok(f)
}

/// LDR-FLIP of two 8-bit display images (RGB, row-major, `width·height·3`
/// bytes each), as a PNG holds them. The [`Flip::options`] of the result
/// say [`Encoding::Plain`].
pub fn flip_rgb8(
    reference: &[u8],
    test: &[u8],
    width: u32,
    height: u32,
    pixels_per_degree: f32,
    error_map: bool,
) -> Result<Flip> {
    check_size(width, height)?;
    let bytes = width as usize * height as usize * 3;
    if reference.len() != bytes || test.len() != bytes {
        return Err(Error::Invalid(format!(
            "FLIP: {width}×{height} RGB needs {bytes} bytes an image, not {} and {}",
            reference.len(),
            test.len()
        )));
    }
    if !(pixels_per_degree.is_finite() && pixels_per_degree > 0.0) {
        return Err(Error::Invalid(format!(
            "FLIP: {pixels_per_degree} pixels per degree must be a positive number"
        )));
    }
    let r = nv_flip::FlipImageRgb8::with_data(width, height, reference);
    let t = nv_flip::FlipImageRgb8::with_data(width, height, test);
    let map = nv_flip::flip(r, t, pixels_per_degree);
    let errors = map.to_vec();
    // Mean, min and max from the map itself: FLIP's pool starts its
    // maximum at the smallest normal float, so identical images would
    // report a max of 1.2e-38.
    let (mut min, mut max, mut sum) = (f64::INFINITY, 0.0_f64, 0.0_f64);
    for &e in &errors {
        let e = e as f64;
        (min, max, sum) = (min.min(e), max.max(e), sum + e);
    }
    let mut pool = nv_flip::FlipPool::from_image(&map);
    let weighted_quartiles = [0.25, 0.5, 0.75].map(|p| pool.get_percentile(p, true) as f64);
    let options = FlipOptions {
        reference: Encoding::Plain,
        test: Encoding::Plain,
        pixels_per_degree,
        error_map,
    };
    Ok(Flip {
        width,
        height,
        mean: sum / errors.len() as f64,
        min,
        max,
        median: pool.get_percentile(0.5, false) as f64,
        weighted_quartiles,
        options,
        error: error_map.then_some(errors),
    })
}
