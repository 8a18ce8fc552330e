//! The film: a rendered region of an image in linear float RGB, with the
//! triangle id of every pixel and, on request, the depth, normal and albedo
//! AOVs.

use glam::Vec3;

/// Triangle id of a pixel that shows the background.
pub const NO_TRIANGLE: u32 = u32::MAX;

/// A rectangle of pixels `[x0, x1) × [y0, y1)` of a `width` × `height` image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Region {
    /// First column.
    pub x0: u32,
    /// One past the last column.
    pub x1: u32,
    /// First row (from the top).
    pub y0: u32,
    /// One past the last row.
    pub y1: u32,
}

impl Region {
    /// The whole `width` × `height` image.
    pub fn full(width: u32, height: u32) -> Self {
        Region {
            x0: 0,
            x1: width,
            y0: 0,
            y1: height,
        }
    }
    /// Columns in the region.
    pub fn width(&self) -> u32 {
        self.x1 - self.x0
    }
    /// Rows in the region.
    pub fn height(&self) -> u32 {
        self.y1 - self.y0
    }
    /// Pixels in the region.
    pub fn pixel_count(&self) -> usize {
        self.width() as usize * self.height() as usize
    }
    /// True when the region is non-empty and inside a `width` × `height` image.
    pub fn fits(&self, width: u32, height: u32) -> bool {
        self.x0 < self.x1 && self.y0 < self.y1 && self.x1 <= width && self.y1 <= height
    }
}

/// Per-pixel extra outputs (arbitrary output variables).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Aovs {
    /// Eye-space depth (-z_eye) of sample 0; +∞ on the background.
    pub depth: Vec<f32>,
    /// Mean unit shading normal of the samples that hit (world space).
    pub normal: Vec<Vec3>,
    /// Mean diffuse reflectivity Kd of the samples (0 on the background).
    pub albedo: Vec<Vec3>,
}

/// A rendered region.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    /// Width of the whole image (the EXR display window).
    pub width: u32,
    /// Height of the whole image.
    pub height: u32,
    /// The pixels held here (the EXR data window).
    pub region: Region,
    /// Linear RGB, unclamped, row-major over the region.
    pub rgb: Vec<Vec3>,
    /// Triangle seen by sample 0 of each pixel ([`NO_TRIANGLE`] for none);
    /// empty when the render was asked not to keep them
    /// ([`RenderSettings::triangle_ids`](crate::RenderSettings::triangle_ids)).
    pub triangle: Vec<u32>,
    /// Depth, normal and albedo, when asked for.
    pub aovs: Option<Aovs>,
}

impl Image {
    /// A region of zeros, for a backend that writes every pixel of it
    /// (no pass over the memory before the render: its pages are first
    /// touched by the threads that write them). Without `triangles`, it
    /// keeps no triangle ids (an empty [`Image::triangle`]).
    pub fn to_overwrite(
        width: u32,
        height: u32,
        region: Region,
        aovs: bool,
        triangles: bool,
    ) -> Self {
        let n = region.pixel_count();
        Image {
            width,
            height,
            region,
            rgb: crate::huge::zeroed_vec(n),
            triangle: match triangles {
                true => crate::huge::zeroed_vec(n),
                false => Vec::new(),
            },
            aovs: aovs.then(|| Aovs {
                depth: crate::huge::zeroed_vec(n),
                normal: crate::huge::zeroed_vec(n),
                albedo: crate::huge::zeroed_vec(n),
            }),
        }
    }

    /// A region filled with `background` and no triangles.
    pub fn new(width: u32, height: u32, region: Region, background: Vec3, aovs: bool) -> Self {
        let n = region.pixel_count();
        Image {
            width,
            height,
            region,
            rgb: filled(background, n),
            triangle: filled(NO_TRIANGLE, n),
            aovs: aovs.then(|| Aovs {
                depth: filled(f32::INFINITY, n),
                normal: filled(Vec3::ZERO, n),
                albedo: filled(Vec3::ZERO, n),
            }),
        }
    }

    /// Index into the region's arrays of whole-image pixel (x, y).
    #[inline]
    pub fn index(&self, x: u32, y: u32) -> usize {
        (y - self.region.y0) as usize * self.region.width() as usize + (x - self.region.x0) as usize
    }

    /// Scales the colour (not the AOVs) by 2^`stops`, the exposure of
    /// [`crate::RenderSettings::exposure`]; 0 leaves every value as it is.
    pub fn expose(&mut self, stops: f32) {
        if stops == 0.0 {
            return;
        }
        let factor = (stops as f64).exp2() as f32;
        for c in &mut self.rgb {
            *c *= factor;
        }
    }

    /// The colour of whole-image pixel (x, y), which must lie in the region.
    pub fn pixel(&self, x: u32, y: u32) -> Vec3 {
        self.rgb[self.index(x, y)]
    }

    /// The 8-bit encoding of one linear value (docs/conventions.md, "Output
    /// encoding"):
    /// floor(clamp(v, 0, 1)·255 + 0.5), optionally sRGB-encoded first.
    ///
    /// After the clamp, v·255 + 0.5 lies in [0.5, 255.5] (or is NaN), so
    /// the floor is the truncation of the `as u8` conversion (NaN to 0):
    /// the same bytes, in a form that compiles to SIMD conversions rather
    /// than a call to `floorf` per value.
    #[inline(always)]
    pub fn encode(v: f32, srgb: bool) -> u8 {
        let v = v.clamp(0.0, 1.0); // NaN stays NaN and becomes 0 below
        let v = if srgb { linear_to_srgb(v) } else { v };
        (v * 255.0 + 0.5) as u8
    }

    /// The region as 8-bit RGB by [`Image::encode`].
    pub fn to_rgb8(&self, srgb: bool) -> Vec<u8> {
        let values: &[f32] = bytemuck::cast_slice(&self.rgb);
        let mut out = vec![0u8; values.len()];
        #[cfg(target_arch = "x86_64")]
        if !srgb && std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            unsafe { encode_linear_avx2(values, &mut out) };
            return out;
        }
        encode_each(values, &mut out, srgb);
        out
    }

    /// True when every colour value is finite (no NaN or infinity).
    pub fn all_finite(&self) -> bool {
        let values: &[f32] = bytemuck::cast_slice(&self.rgb);
        // Runs without a short circuit inside: they compile to SIMD.
        let finite = |v: &[f32]| v.iter().fold(true, |a, v| a & v.is_finite());
        let mut runs = values.chunks_exact(64);
        runs.all(finite) && finite(runs.remainder())
    }
}

/// [`Image::encode`] of every value of `values` into `out` (as long).
#[inline(always)]
fn encode_each(values: &[f32], out: &mut [u8], srgb: bool) {
    (out.iter_mut().zip(values)).for_each(|(o, &v)| *o = Image::encode(v, srgb));
}

/// [`Image::encode`] without sRGB of every value, 32 at a time in AVX2:
/// q = v·255 + 0.5 clamped to [0, 255] (`max` with 0 first, which turns
/// NaN into 0) and truncated, then saturating packs (exact: every value
/// is already in 0..=255) back into order. Multiplying before clamping
/// gives the same bytes as `encode`'s clamp first: below 0, q < 0.5;
/// above 1, q > 255.5.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn encode_linear_avx2(values: &[f32], out: &mut [u8]) {
    use std::arch::x86_64::*;
    let (scale, half) = (_mm256_set1_ps(255.0), _mm256_set1_ps(0.5));
    let (zero, top) = (_mm256_setzero_ps(), _mm256_set1_ps(255.0));
    // The packs interleave 128-bit halves: dwords 0, 4, 1, 5, … restore order.
    let order = _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7);
    let mut chunks = values.chunks_exact(32);
    let mut outs = out.chunks_exact_mut(32);
    for (v, o) in (&mut chunks).zip(&mut outs) {
        let mut q = [_mm256_setzero_si256(); 4];
        for (k, q) in q.iter_mut().enumerate() {
            // SAFETY: 8 values at 8·k of a 32-value chunk.
            let x = unsafe { _mm256_loadu_ps(v.as_ptr().add(8 * k)) };
            let x = _mm256_add_ps(_mm256_mul_ps(x, scale), half);
            *q = _mm256_cvttps_epi32(_mm256_min_ps(_mm256_max_ps(x, zero), top));
        }
        let [a, b, c, d] = q;
        let bytes = _mm256_packus_epi16(_mm256_packs_epi32(a, b), _mm256_packs_epi32(c, d));
        let bytes = _mm256_permutevar8x32_epi32(bytes, order);
        // SAFETY: 32 bytes of a 32-byte chunk.
        unsafe { _mm256_storeu_si256(o.as_mut_ptr().cast(), bytes) };
    }
    encode_each(chunks.remainder(), outs.into_remainder(), false);
}

/// Mutable views of a band of consecutive rows of an image: what one
/// worker of a backend fills.
pub struct FilmBand<'a> {
    /// Colours of the band's pixels, row-major.
    pub rgb: &'a mut [Vec3],
    /// Triangle ids of the band's pixels (empty when the image keeps
    /// none).
    pub triangle: &'a mut [u32],
    /// Depth, normal and albedo of the band's pixels, when the image has them.
    pub aovs: Option<AovBand<'a>>,
}

/// The AOVs of a [`FilmBand`].
pub struct AovBand<'a> {
    /// Eye depth.
    pub depth: &'a mut [f32],
    /// Unit shading normal.
    pub normal: &'a mut [Vec3],
    /// Kd.
    pub albedo: &'a mut [Vec3],
}

impl Image {
    /// Splits the image into bands of `rows` whole rows (the last may be
    /// shorter), for workers to fill in parallel.
    pub fn bands(&mut self, rows: u32) -> Vec<FilmBand<'_>> {
        let n = rows.max(1) as usize * self.region.width() as usize;
        let mut aovs: Vec<Option<AovBand>> = match self.aovs.as_mut() {
            Some(a) => a
                .depth
                .chunks_mut(n)
                .zip(a.normal.chunks_mut(n))
                .zip(a.albedo.chunks_mut(n))
                .map(|((depth, normal), albedo)| {
                    Some(AovBand {
                        depth,
                        normal,
                        albedo,
                    })
                })
                .collect(),
            None => Vec::new(),
        };
        let rgb = self.rgb.chunks_mut(n);
        aovs.resize_with(rgb.len(), || None);
        // Without triangle ids, every band gets an empty slice of them.
        let mut triangles: Vec<&mut [u32]> = self.triangle.chunks_mut(n).collect();
        triangles.resize_with(rgb.len(), Default::default);
        rgb.zip(triangles)
            .zip(aovs)
            .map(|((rgb, triangle), aovs)| FilmBand {
                rgb,
                triangle,
                aovs,
            })
            .collect()
    }
}

/// One pixel's samples so far, summed the same way by both backends: the
/// colours with equal weights (a box filter), the triangle and depth of
/// sample 0, the AOVs' normals and albedos.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelSum {
    colour: Vec3,
    normal: Vec3,
    albedo: Vec3,
    triangle: u32,
    depth: f32,
}

impl PixelSum {
    /// No samples yet.
    pub const EMPTY: PixelSum = PixelSum {
        colour: Vec3::ZERO,
        normal: Vec3::ZERO,
        albedo: Vec3::ZERO,
        triangle: NO_TRIANGLE,
        depth: f32::INFINITY,
    };

    /// A sample that sees nothing.
    #[inline]
    pub fn add_background(&mut self, background: Vec3) {
        self.colour += background;
    }

    /// Sample number `sample` of the pixel, which sees `triangle` at eye
    /// depth `depth` with colour `colour` (and, for the AOVs, the shading
    /// normal and Kd).
    #[inline]
    pub fn add(
        &mut self,
        sample: u32,
        colour: Vec3,
        triangle: u32,
        depth: f32,
        aov: Option<(Vec3, Vec3)>,
    ) {
        self.colour += colour;
        if sample == 0 {
            self.triangle = triangle;
            self.depth = depth;
        }
        if let Some((normal, albedo)) = aov {
            self.normal += normal;
            self.albedo += albedo;
        }
    }
}

impl FilmBand<'_> {
    /// Writes pixel `i` of the band from the sum of its `spp` samples.
    #[inline]
    pub fn write(&mut self, i: usize, sum: &PixelSum, spp: u32) {
        let inv = 1.0 / spp as f32;
        self.rgb[i] = if spp == 1 {
            sum.colour
        } else {
            sum.colour * inv
        };
        if let Some(t) = self.triangle.get_mut(i) {
            *t = sum.triangle;
        }
        if let Some(a) = self.aovs.as_mut() {
            a.depth[i] = sum.depth;
            a.normal[i] = sum.normal.normalize_or_zero();
            a.albedo[i] = sum.albedo * inv;
        }
    }

    /// [`FilmBand::write`] of pixels `i..i + sums.len()` from `sums`, in
    /// order (a run of one row).
    #[inline]
    pub fn write_run(&mut self, i: usize, sums: &[PixelSum], spp: u32) {
        let n = sums.len();
        let rgb = &mut self.rgb[i..i + n];
        match spp {
            1 => (rgb.iter_mut().zip(sums)).for_each(|(c, s)| *c = s.colour),
            _ => {
                let inv = 1.0 / spp as f32;
                (rgb.iter_mut().zip(sums)).for_each(|(c, s)| *c = s.colour * inv);
            }
        }
        if !self.triangle.is_empty() {
            let tri = &mut self.triangle[i..i + n];
            (tri.iter_mut().zip(sums)).for_each(|(t, s)| *t = s.triangle);
        }
        if self.aovs.is_some() {
            for (k, s) in sums.iter().enumerate() {
                self.write(i + k, s, spp);
            }
        }
    }
}

/// `n` copies of `value`, written by all threads (a large image's first
/// touch of its pages is then shared out too).
fn filled<T: Copy + Send + Sync>(value: T, n: usize) -> Vec<T> {
    use rayon::prelude::*;
    let mut v = Vec::with_capacity(n);
    v.par_extend(rayon::iter::repeat_n(value, n));
    v
}

/// The sRGB transfer curve (IEC 61966-2-1).
pub fn linear_to_srgb(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encoding_rounds_half_up_and_clamps() {
        assert_eq!(Image::encode(0.0, false), 0);
        assert_eq!(Image::encode(1.0, false), 255);
        assert_eq!(Image::encode(2.0, false), 255);
        assert_eq!(Image::encode(-1.0, false), 0);
        assert_eq!(Image::encode(f32::NAN, false), 0);
        // 0.5·255 + 0.5 = 128.0 exactly.
        assert_eq!(Image::encode(0.5, false), 128);
        // 0.3·255 = 76.5 (in f32 a hair above): 77.
        assert_eq!(Image::encode(0.3, false), 77);
        assert_eq!(Image::encode(0.5, true), 188);
    }

    #[test]
    fn region_index_is_row_major() {
        let r = Region {
            x0: 2,
            x1: 5,
            y0: 1,
            y1: 3,
        };
        let img = Image::new(10, 10, r, Vec3::ZERO, false);
        assert_eq!(img.index(2, 1), 0);
        assert_eq!(img.index(4, 1), 2);
        assert_eq!(img.index(2, 2), 3);
        assert_eq!(img.rgb.len(), 6);
    }
}
