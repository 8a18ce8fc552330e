//! Comparing two images pixel by pixel, by the comparison rule of
//! docs/conventions.md ("Comparison rule").
//!
//! Colour figures are over the linear float values of every channel: the
//! largest absolute difference, the mean absolute difference, the RMSE,
//! the PSNR against a peak of 1 (the displayable range), and the share of
//! pixels whose largest channel difference is over a tolerance. Values
//! that are not finite (NaN, ±∞) in either image make their pixel count as
//! over the tolerance and are left out of the means.
//!
//! When both images carry triangle ids ([`crate::film::Image::triangle`],
//! the EXR `TriangleID` channel), pixels are also classified:
//! - a pixel is on an **edge** when its 3×3 neighbourhood (clipped to the
//!   image) shows more than one id in either image, the background
//!   counting as an id of its own;
//! - it is **interior** when it is on no edge and both images show the same
//!   triangle there: these must agree in colour;
//! - pixels where the two images show different triangles are counted;
//!   those that are not on an edge point at a real disagreement (depth
//!   order, a missing triangle), not at a fill-rule difference.
//!
//! [`render_both`] renders one scene with both backends and compares them:
//! the one routine behind `glint render --backend both`, `glint gallery`
//! and the cross-check tests.

mod both;

use glam::Vec3;

use crate::error::{Error, Result};
use crate::film::{Image, Region};
pub use both::{BothResult, MAX_SHARE, TOLERANCE, render_both};

/// The triangle-id figures of a comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdFigures {
    /// Pixels whose neighbourhood shows one and the same triangle in both.
    pub interior: usize,
    /// Largest channel difference over the interior pixels.
    pub interior_max: f64,
    /// Where it is (whole-image column, row).
    pub interior_max_at: (u32, u32),
    /// Interior pixels over the tolerance.
    pub interior_over: usize,
    /// Pixels on a triangle edge in either image.
    pub edge: usize,
    /// Pixels where the two images show different triangles.
    pub differing: usize,
    /// Of those, the pixels that are on no edge.
    pub differing_off_edge: usize,
}

/// The figures of one comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Pixels compared.
    pub pixels: usize,
    /// Largest absolute channel difference.
    pub max_abs: f64,
    /// Where it is (whole-image column, row).
    pub max_at: (u32, u32),
    /// Mean absolute channel difference.
    pub mean_abs: f64,
    /// Root mean square of the channel differences.
    pub rmse: f64,
    /// 10·log10(1 / MSE) in dB; infinite when the images are equal.
    pub psnr: f64,
    /// The tolerance the counts below use.
    pub tolerance: f64,
    /// Pixels whose largest channel difference is over the tolerance.
    pub over: usize,
    /// Pixels holding a value that is not finite in either image.
    pub not_finite: usize,
    /// Triangle-id figures, when both images carry ids.
    pub ids: Option<IdFigures>,
}

impl Comparison {
    /// The share of pixels over the tolerance, in [0, 1].
    pub fn share_over(&self) -> f64 {
        self.over as f64 / self.pixels.max(1) as f64
    }

    /// The share of pixels whose triangles differ, when ids are known.
    pub fn share_differing(&self) -> Option<f64> {
        self.ids
            .map(|f| f.differing as f64 / self.pixels.max(1) as f64)
    }

    /// The verdict with a bound on the shares: the share of pixels over
    /// the tolerance must not exceed `max_share`; with triangle ids, also
    /// no interior pixel may be over the tolerance, the share of pixels
    /// that see different triangles must not exceed `max_share`, and all
    /// of those must lie on edges (docs/conventions.md, "Comparison rule").
    /// `Err` says why.
    pub fn verdict(&self, max_share: f64) -> std::result::Result<(), String> {
        let mut why = Vec::new();
        if self.share_over() > max_share {
            why.push(format!(
                "{:.3}% of the pixels are over the tolerance (bound {:.3}%)",
                self.share_over() * 100.0,
                max_share * 100.0
            ));
        }
        if let Some(f) = self.ids {
            if f.interior_over > 0 {
                why.push(format!(
                    "{} interior pixels are over the tolerance (max {:.3e})",
                    f.interior_over, f.interior_max
                ));
            }
            let share = f.differing as f64 / self.pixels.max(1) as f64;
            if share > max_share {
                why.push(format!(
                    "{:.3}% of the pixels see different triangles (bound {:.3}%)",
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
        }
        if why.is_empty() {
            Ok(())
        } else {
            Err(why.join("; "))
        }
    }

    /// A few lines for people.
    pub fn report(&self) -> String {
        let mut s = String::new();
        let (x, y) = self.max_at;
        s += &format!("  max abs     {:.6e} at pixel ({x}, {y})\n", self.max_abs);
        s += &format!("  mean abs    {:.6e}\n", self.mean_abs);
        s += &format!("  RMSE        {:.6e}\n", self.rmse);
        s += &format!("  PSNR        {:.2} dB\n", self.psnr);
        s += &format!(
            "  over {:.1e}  {} of {} pixels ({:.4}%)\n",
            self.tolerance,
            self.over,
            self.pixels,
            self.share_over() * 100.0
        );
        if self.not_finite > 0 {
            s += &format!("  not finite  {} pixels\n", self.not_finite);
        }
        match self.ids {
            Some(f) => {
                let (x, y) = f.interior_max_at;
                s += &format!(
                    "  interior    {} pixels, max abs {:.6e} at pixel ({x}, {y}), {} over the tolerance\n",
                    f.interior, f.interior_max, f.interior_over
                );
                s += &format!(
                    "  triangles   differ at {} pixels ({:.4}%), {} of them away from edges; {} edge pixels\n",
                    f.differing,
                    f.differing as f64 / self.pixels.max(1) as f64 * 100.0,
                    f.differing_off_edge,
                    f.edge
                );
            }
            None => {
                s +=
                    "  triangles   no ids in both images: interior and edge pixels not told apart\n"
            }
        }
        s
    }
}

fn check_same_frame(a: &Image, b: &Image) -> Result<()> {
    if a.width != b.width || a.height != b.height || a.region != b.region {
        let r = |i: &Image| {
            let g = i.region;
            format!(
                "{}×{} (pixels x {}..{}, y {}..{})",
                i.width, i.height, g.x0, g.x1, g.y0, g.y1
            )
        };
        return Err(Error::Invalid(format!(
            "the images differ in size: {} vs {}",
            r(a),
            r(b)
        )));
    }
    Ok(())
}

/// For every pixel of `region`: does its 3×3 neighbourhood (clipped to the
/// region) hold more than one id? `ids` is row-major over the region.
pub fn edge_mask(ids: &[u32], region: Region) -> Vec<bool> {
    let (w, h) = (region.width() as usize, region.height() as usize);
    let mut out = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            let id = ids[y * w + x];
            let mut edge = false;
            for ny in y.saturating_sub(1)..(y + 2).min(h) {
                for nx in x.saturating_sub(1)..(x + 2).min(w) {
                    edge |= ids[ny * w + nx] != id;
                }
            }
            out[y * w + x] = edge;
        }
    }
    out
}

/// Largest absolute channel difference of two colours; `None` when a
/// value of either is not finite.
#[inline]
fn pixel_diff(a: Vec3, b: Vec3) -> Option<Vec3> {
    (a.is_finite() && b.is_finite()).then(|| (a - b).abs())
}

/// Compares `a` with `b` (same size and region). With `use_ids` (and
/// both images keeping them), the images' triangle ids classify interior
/// and edge pixels.
pub fn compare(a: &Image, b: &Image, tolerance: f64, use_ids: bool) -> Result<Comparison> {
    check_same_frame(a, b)?;
    let r = a.region;
    let w = r.width() as usize;
    let at = |k: usize| (r.x0 + (k % w) as u32, r.y0 + (k / w) as u32);
    let mut c = Comparison {
        pixels: r.pixel_count(),
        max_abs: 0.0,
        max_at: (r.x0, r.y0),
        mean_abs: 0.0,
        rmse: 0.0,
        psnr: f64::INFINITY,
        tolerance,
        over: 0,
        not_finite: 0,
        ids: None,
    };
    let mut sum = 0.0f64;
    let mut sum_sq = 0.0f64;
    let mut values = 0usize;
    let mut diffs = Vec::with_capacity(c.pixels);
    for (k, (&pa, &pb)) in a.rgb.iter().zip(&b.rgb).enumerate() {
        let Some(d) = pixel_diff(pa, pb) else {
            c.not_finite += 1;
            c.over += 1;
            diffs.push(f64::INFINITY);
            continue;
        };
        let d = d.as_dvec3();
        sum += d.element_sum();
        sum_sq += d.length_squared();
        values += 3;
        let m = d.max_element();
        if m > c.max_abs {
            c.max_abs = m;
            c.max_at = at(k);
        }
        if m > tolerance {
            c.over += 1;
        }
        diffs.push(m);
    }
    if values > 0 {
        c.mean_abs = sum / values as f64;
        let mse = sum_sq / values as f64;
        c.rmse = mse.sqrt();
        c.psnr = if mse > 0.0 {
            10.0 * (1.0 / mse).log10()
        } else {
            f64::INFINITY
        };
    }
    // Ids are used only where both images kept them.
    let kept = |i: &Image| i.triangle.len() == c.pixels;
    if use_ids && kept(a) && kept(b) {
        let ea = edge_mask(&a.triangle, r);
        let eb = edge_mask(&b.triangle, r);
        let mut f = IdFigures {
            interior: 0,
            interior_max: 0.0,
            interior_max_at: (r.x0, r.y0),
            interior_over: 0,
            edge: 0,
            differing: 0,
            differing_off_edge: 0,
        };
        for k in 0..c.pixels {
            let edge = ea[k] || eb[k];
            let same = a.triangle[k] == b.triangle[k];
            f.edge += edge as usize;
            if !same {
                f.differing += 1;
                f.differing_off_edge += !edge as usize;
            } else if !edge {
                f.interior += 1;
                let d = diffs[k];
                if d > f.interior_max || d.is_nan() {
                    f.interior_max = d;
                    f.interior_max_at = at(k);
                }
                f.interior_over += (d > tolerance || !d.is_finite()) as usize;
            }
        }
        c.ids = Some(f);
    }
    Ok(c)
}

/// The false-colour difference image of `a` and `b` for `tolerance`, by
/// each pixel's largest channel difference d:
/// black where d = 0; dark to mid blue for 0 < d <= tolerance (log scale
/// from tolerance/1000); green, yellow, red for tolerance < d < 1 (log
/// scale); white for d >= 1; magenta where a value is not finite.
pub fn diff_image(a: &Image, b: &Image, tolerance: f64) -> Result<Image> {
    check_same_frame(a, b)?;
    let mut out = Image::new(a.width, a.height, a.region, Vec3::ZERO, false);
    let tol = tolerance.max(1e-12);
    for (o, (&pa, &pb)) in out.rgb.iter_mut().zip(a.rgb.iter().zip(&b.rgb)) {
        *o = match pixel_diff(pa, pb) {
            None => Vec3::new(1.0, 0.0, 1.0),
            Some(d) => false_colour(d.max_element() as f64, tol),
        };
    }
    Ok(out)
}

fn false_colour(d: f64, tol: f64) -> Vec3 {
    if d <= 0.0 {
        return Vec3::ZERO;
    }
    if d >= 1.0 {
        return Vec3::ONE;
    }
    if d <= tol {
        // log10(d / tol) in [-3, 0] -> blue 0.15 .. 0.6
        let t = ((d / tol).log10() / 3.0 + 1.0).clamp(0.0, 1.0) as f32;
        return Vec3::new(0.0, 0.0, 0.15 + 0.45 * t);
    }
    // log10(d) from log10(tol) to 0 -> t in (0, 1): green -> yellow -> red
    let t = if tol < 1.0 {
        (1.0 - d.log10() / tol.log10()).clamp(0.0, 1.0) as f32
    } else {
        1.0
    };
    if t < 0.5 {
        Vec3::new(2.0 * t, 1.0, 0.0)
    } else {
        Vec3::new(1.0, 2.0 * (1.0 - t), 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::film::NO_TRIANGLE;

    fn image(w: u32, h: u32, f: impl Fn(u32, u32) -> (Vec3, u32)) -> Image {
        let mut img = Image::new(w, h, Region::full(w, h), Vec3::ZERO, false);
        for y in 0..h {
            for x in 0..w {
                let k = img.index(x, y);
                let (c, id) = f(x, y);
                img.rgb[k] = c;
                img.triangle[k] = id;
            }
        }
        img
    }

    #[test]
    fn figures_by_hand() {
        // 2×2: one pixel differs by 0.5 in red, one by 0.1 in all channels.
        let a = image(2, 2, |_, _| (Vec3::splat(0.5), 0));
        let b = image(2, 2, |x, y| match (x, y) {
            (1, 0) => (Vec3::new(1.0, 0.5, 0.5), 0),
            (0, 1) => (Vec3::splat(0.6), 0),
            _ => (Vec3::splat(0.5), 0),
        });
        let c = compare(&a, &b, 0.2, false).unwrap();
        assert!((c.max_abs - 0.5).abs() < 1e-7);
        assert_eq!(c.max_at, (1, 0));
        // 12 values: 0.5 + 3·0.1 = 0.8 in sum.
        assert!((c.mean_abs - 0.8 / 12.0).abs() < 1e-7);
        let mse = (0.25 + 3.0 * 0.01) / 12.0;
        assert!((c.rmse - f64::sqrt(mse)).abs() < 1e-7);
        assert!((c.psnr - 10.0 * (1.0 / mse).log10()).abs() < 1e-4);
        assert_eq!(c.over, 1);
        assert_eq!(c.share_over(), 0.25);
        assert!(c.verdict(0.25).is_ok());
        assert!(c.verdict(0.2).is_err());
        assert!(compare(&a, &a, 0.0, false).unwrap().psnr.is_infinite());
    }

    #[test]
    fn edges_and_interior_by_ids() {
        // Left half triangle 1, right half triangle 2 (columns 0..4 | 4..8),
        // 8×5. B moves the boundary one column right and differs in colour
        // by 1e-3 in its interior.
        let a = image(8, 5, |x, _| (Vec3::ZERO, if x < 4 { 1 } else { 2 }));
        let b = image(8, 5, |x, _| {
            (
                Vec3::splat(if x == 0 { 1e-3 } else { 0.0 }),
                if x < 5 { 1 } else { 2 },
            )
        });
        let c = compare(&a, &b, 1e-4, true).unwrap();
        let f = c.ids.unwrap();
        // Column 4 differs (5 pixels), all on the edge.
        assert_eq!(f.differing, 5);
        assert_eq!(f.differing_off_edge, 0);
        // Edge columns: 3, 4 in A; 4, 5 in B -> 3, 4, 5.
        assert_eq!(f.edge, 15);
        // Interior: columns 0, 1, 2, 6, 7.
        assert_eq!(f.interior, 25);
        assert!((f.interior_max - 1e-3).abs() < 1e-9);
        assert_eq!(f.interior_over, 5);
        assert!(c.verdict(0.5).is_err());
    }

    #[test]
    fn a_different_triangle_away_from_edges_is_flagged() {
        let a = image(5, 5, |_, _| (Vec3::ZERO, 7));
        let b = image(5, 5, |_, _| (Vec3::ZERO, NO_TRIANGLE));
        let f = compare(&a, &b, 1e-4, true).unwrap().ids.unwrap();
        assert_eq!(f.differing, 25);
        assert_eq!(f.differing_off_edge, 25);
        assert_eq!(f.interior, 0);
    }

    #[test]
    fn edge_mask_counts_the_background_as_an_id() {
        let ids = [NO_TRIANGLE, NO_TRIANGLE, NO_TRIANGLE, 3];
        let m = edge_mask(&ids, Region::full(4, 1));
        assert_eq!(m, vec![false, false, true, true]);
    }

    #[test]
    fn not_finite_values_count_as_over() {
        let a = image(2, 1, |_, _| (Vec3::ZERO, 0));
        let b = image(2, 1, |x, _| {
            (Vec3::splat(if x == 0 { f32::NAN } else { 0.0 }), 0)
        });
        let c = compare(&a, &b, 1e-3, true).unwrap();
        assert_eq!((c.not_finite, c.over), (1, 1));
        assert_eq!(c.max_abs, 0.0);
        let d = diff_image(&a, &b, 1e-3).unwrap();
        assert_eq!(d.rgb[0], Vec3::new(1.0, 0.0, 1.0));
        assert_eq!(d.rgb[1], Vec3::ZERO);
    }

    #[test]
    fn false_colours_order() {
        let t = 1e-3;
        assert_eq!(false_colour(0.0, t), Vec3::ZERO);
        assert!(false_colour(1e-4, t).z > false_colour(1e-5, t).z);
        assert_eq!(false_colour(1e-3, t), Vec3::new(0.0, 0.0, 0.6));
        assert_eq!(false_colour(2.0, t), Vec3::ONE);
        // Over the tolerance: from green toward red.
        let lo = false_colour(2e-3, t);
        let hi = false_colour(0.5, t);
        assert!(lo.y > 0.9 && lo.x < 0.5);
        assert!(hi.x > 0.9 && hi.y < 0.5);
    }

    #[test]
    fn size_mismatch_is_an_error() {
        let a = image(2, 2, |_, _| (Vec3::ZERO, 0));
        let b = image(3, 2, |_, _| (Vec3::ZERO, 0));
        let e = compare(&a, &b, 1e-3, false).unwrap_err().to_string();
        assert!(e.contains("2×2") && e.contains("3×2"), "{e}");
    }
}
