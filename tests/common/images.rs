//! The one image assertion of the tests, [`assert_images_close`]: it
//! states how two images must agree ([`Agreement`]) and, when they do not,
//! leaves the evidence under `out/test-failures/<name>/`:
//!
//! - `actual.exr`, `expected.exr`: the linear float images, with their
//!   triangle ids (`TriangleID`) and whatever AOVs they carry;
//! - `actual.png`, `expected.png`: the same, 8-bit, to look at;
//! - `diff.png`: glint's false-colour difference ([`compare::diff_image`]:
//!   black equal, blue under the tolerance, green to red over it, magenta
//!   not finite).
//!
//! A passing check removes what an earlier failure of the same name left.

use std::path::PathBuf;

use glint::compare::{self, Comparison};
use glint::film::Image;
use glint::image_io::{self, AovSet, WriteOptions};

/// How two images must agree.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Agreement {
    /// The same bits: colours, triangle ids and AOVs.
    Identical,
    /// Every channel of every pixel within this absolute difference, and
    /// every value finite.
    Everywhere(f64),
    /// The comparison rule of docs/conventions.md: interior pixels (a 3×3
    /// neighbourhood on one triangle in both) within `tolerance`; pixels
    /// whose triangles differ fewer than `max_share` of the image, and all
    /// on triangle edges.
    Interior {
        /// Bound on an interior pixel's largest channel difference.
        tolerance: f64,
        /// Bound (exclusive) on the share of pixels that see different
        /// triangles.
        max_share: f64,
    },
}

impl Agreement {
    /// The tolerance the difference image is coloured by.
    fn tolerance(self) -> f64 {
        match self {
            Agreement::Identical => 0.0,
            Agreement::Everywhere(t) => t,
            Agreement::Interior { tolerance, .. } => tolerance,
        }
    }

    /// Why `actual` and `expected` do not agree, or `None` when they do.
    fn failure(self, actual: &Image, expected: &Image, c: &Comparison) -> Option<String> {
        match self {
            Agreement::Identical => (actual != expected).then(|| {
                format!(
                    "the images differ: max abs {:.3e} at {:?}, {} pixels over 0, triangles {}, AOVs {}",
                    c.max_abs,
                    c.max_at,
                    c.over,
                    if actual.triangle == expected.triangle {
                        "equal"
                    } else {
                        "differ"
                    },
                    if actual.aovs == expected.aovs {
                        "equal"
                    } else {
                        "differ"
                    }
                )
            }),
            Agreement::Everywhere(t) => (c.max_abs > t || c.not_finite > 0).then(|| {
                format!(
                    "max abs {:.3e} at {:?} over the tolerance {t:e} ({} pixels over, {} not finite)",
                    c.max_abs, c.max_at, c.over, c.not_finite
                )
            }),
            Agreement::Interior {
                tolerance,
                max_share,
            } => {
                let f = c.ids.expect("images carry triangle ids");
                let mut why = Vec::new();
                if f.interior_max > tolerance || f.interior_over > 0 {
                    why.push(format!(
                        "{} interior pixels differ by more than {tolerance:e} (max {:.3e} at {:?})",
                        f.interior_over, f.interior_max, f.interior_max_at
                    ));
                }
                let share = c.share_differing().unwrap_or(0.0);
                if share >= max_share {
                    why.push(format!(
                        "{:.3}% of the pixels see different triangles (bound {}%)",
                        share * 100.0,
                        max_share * 100.0
                    ));
                }
                if f.differing_off_edge > 0 {
                    why.push(format!(
                        "{} pixels see different triangles away from any edge",
                        f.differing_off_edge
                    ));
                }
                (!why.is_empty()).then(|| why.join("; "))
            }
        }
    }
}

/// Where the images of the failing check `name` go:
/// `out/test-failures/<name>/` in the repository.
pub fn failure_dir(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("out/test-failures")
        .join(name)
}

/// Writes `actual.{exr,png}`, `expected.{exr,png}` and `diff.png` (coloured
/// by `tolerance`) into [`failure_dir`]`(name)` and returns it. Best
/// effort: a file that cannot be written (say, images of different sizes
/// have no difference) is left out.
pub fn write_failure_images(
    name: &str,
    actual: &Image,
    expected: &Image,
    tolerance: f64,
) -> PathBuf {
    let dir = failure_dir(name);
    let _ = std::fs::create_dir_all(&dir);
    for (stem, image) in [("actual", actual), ("expected", expected)] {
        let exr = WriteOptions {
            aovs: AovSet {
                depth: image.aovs.is_some(),
                normal: image.aovs.is_some(),
                albedo: image.aovs.is_some(),
                triangle: true,
            },
            ..WriteOptions::default()
        };
        let _ = image_io::write(&dir.join(format!("{stem}.exr")), image, &exr);
        let _ = image_io::write(
            &dir.join(format!("{stem}.png")),
            image,
            &WriteOptions::default(),
        );
    }
    if let Ok(d) = compare::diff_image(actual, expected, tolerance) {
        let _ = image_io::write(&dir.join("diff.png"), &d, &WriteOptions::default());
    }
    dir
}

/// Asserts that `actual` agrees with `expected` as `agreement` says, and
/// returns their comparison (with triangle ids, at the agreement's
/// tolerance) for the caller's report. On failure it writes the images
/// ([`write_failure_images`]) and panics naming `name`, why, and where
/// the images are. `name` may hold `/` (e.g. `crosscheck/still-phong`).
#[track_caller]
pub fn assert_images_close(
    name: &str,
    actual: &Image,
    expected: &Image,
    agreement: Agreement,
) -> Comparison {
    let tolerance = agreement.tolerance();
    let c = match compare::compare(actual, expected, tolerance, true) {
        Ok(c) => c,
        Err(e) => {
            let dir = write_failure_images(name, actual, expected, tolerance);
            panic!(
                "{name}: the images cannot be compared: {e}; images in {}",
                dir.display()
            );
        }
    };
    match agreement.failure(actual, expected, &c) {
        None => {
            let _ = std::fs::remove_dir_all(failure_dir(name));
            c
        }
        Some(why) => {
            let dir = write_failure_images(name, actual, expected, tolerance);
            panic!("{name}: {why}; images in {}", dir.display());
        }
    }
}

/// The pixels of `region` (inside `image`'s) as an image of their own:
/// what a render of that region alone must equal.
pub fn crop(image: &Image, region: glint::film::Region) -> Image {
    let mut out = Image::new(
        image.width,
        image.height,
        region,
        glam::Vec3::ZERO,
        image.aovs.is_some(),
    );
    for y in region.y0..region.y1 {
        for x in region.x0..region.x1 {
            let (i, j) = (out.index(x, y), image.index(x, y));
            out.rgb[i] = image.rgb[j];
            out.triangle[i] = image.triangle[j];
            if let (Some(o), Some(a)) = (out.aovs.as_mut(), image.aovs.as_ref()) {
                o.depth[i] = a.depth[j];
                o.normal[i] = a.normal[j];
                o.albedo[i] = a.albedo[j];
            }
        }
    }
    out
}
