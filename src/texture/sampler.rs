//! Sampler state and the texel arithmetic of one filtered lookup, exactly
//! as `spec/textures.md` ("Texture coordinates and sampling") words it:
//!
//! - UV (0, 0) is the top-left corner of the stored image; texel space is
//!   `x = u·W − 0.5`, `y = v·H − 0.5` (f32).
//! - Bilinear: the texels `i0 = floor(x)`, `i1 = i0 + 1` (and rows likewise),
//!   weights `fx = x − floor(x)`, `fy = y − floor(y)` in f32, combined as
//!   `t00·((1−fx)(1−fy)) + t10·(fx(1−fy)) + t01·((1−fx)fy) + t11·(fx·fy)`.
//! - NEAREST magnification: texel `(floor(u·W), floor(v·H))`.
//! - Wrap per axis on the **integer** texel index, with OpenGL's
//!   definitions (GL 4.6 §8.14.2): REPEAT `i mod W`; CLAMP_TO_EDGE
//!   `clamp(i, 0, W−1)`; MIRRORED_REPEAT `(W−1) − mirror((i mod 2W) − W)`
//!   with `mirror(a) = a` for `a ≥ 0`, else `−(1 + a)`.
//!
//! A coordinate whose texel-space value is not finite (NaN, ±∞, or
//! `u·W` overflowing) is read as `u = 0` (decided: an upstream bug must
//! not turn a pixel into NaN or panic).

use super::color_space::ColorSpace;
use glam::Vec2;

/// How texel indices outside the image are brought back (glTF `wrapS`/`wrapT`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Wrap {
    /// GL_REPEAT (10497), glTF's default.
    #[default]
    Repeat,
    /// GL_CLAMP_TO_EDGE (33071).
    ClampToEdge,
    /// GL_MIRRORED_REPEAT (33648).
    MirroredRepeat,
}

impl Wrap {
    /// The wrap mode of a glTF/GL enum value, `None` for anything else.
    #[must_use]
    pub fn from_gl(code: u32) -> Option<Wrap> {
        match code {
            10497 => Some(Wrap::Repeat),
            33071 => Some(Wrap::ClampToEdge),
            33648 => Some(Wrap::MirroredRepeat),
            _ => None,
        }
    }

    /// Brings integer texel index `i` into `0..size` (`size ≥ 1`).
    #[inline]
    #[must_use]
    pub fn apply(self, i: i64, size: u32) -> usize {
        let n = size as i64;
        if (0..n).contains(&i) {
            return i as usize; // every mode is the identity inside the image
        }
        let wrapped = match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::ClampToEdge => i.clamp(0, n - 1),
            Wrap::MirroredRepeat => {
                let a = i.rem_euclid(2 * n) - n;
                let mirror = if a >= 0 { a } else { -(1 + a) };
                (n - 1) - mirror
            }
        };
        wrapped as usize
    }
}

/// The magnification filter of a glTF sampler.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum MagFilter {
    /// GL_LINEAR (9729) or absent: bilinear.
    #[default]
    Linear,
    /// GL_NEAREST (9728): the texel `(floor(u·W), floor(v·H))`.
    Nearest,
}

impl MagFilter {
    /// The filter of a glTF `magFilter` value, `None` for anything else.
    #[must_use]
    pub fn from_gl(code: u32) -> Option<MagFilter> {
        match code {
            9729 => Some(MagFilter::Linear),
            9728 => Some(MagFilter::Nearest),
            _ => None,
        }
    }
}

/// A glTF sampler as far as the spec uses it (`minFilter` is not used:
/// `bilinear` mode ignores it and `mipmapped` mode is always trilinear).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Sampler {
    /// Wrap along u (columns).
    pub wrap_s: Wrap,
    /// Wrap along v (rows).
    pub wrap_t: Wrap,
    /// Magnification filter.
    pub mag_filter: MagFilter,
}

/// The render-wide filter mode (`[render] texture_filter`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Filter {
    /// Level 0 only, bilinear (or NEAREST per sampler): the cross-check mode.
    Bilinear,
    /// Trilinear over the mip chain, the level of detail from UV
    /// derivatives: the default for stills.
    #[default]
    Mipmapped,
}

impl Filter {
    /// Both modes.
    pub const ALL: [Filter; 2] = [Filter::Bilinear, Filter::Mipmapped];

    /// The scene-file name (`"bilinear"`, `"mipmapped"`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Filter::Bilinear => "bilinear",
            Filter::Mipmapped => "mipmapped",
        }
    }

    /// The mode named `name` in a scene file or on the command line.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Filter> {
        Filter::ALL.into_iter().find(|f| f.name() == name)
    }
}

impl std::fmt::Display for Filter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Everything one lookup needs besides the coordinates: made once per
/// material texture slot (its colour space and sampler) and render (filter).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Lookup {
    /// How the stored values are decoded (by the slot: sRGB for base
    /// colour, emissive, specular colour; linear for the rest).
    pub space: ColorSpace,
    /// Wrap modes and magnification filter of the texture's sampler.
    pub sampler: Sampler,
    /// The render's filter mode.
    pub filter: Filter,
}

/// The four texels of a bilinear lookup (row-major indices into a
/// `width × height` level) and their weights, in the order
/// (i0, j0), (i1, j0), (i0, j1), (i1, j1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BilinearTaps {
    /// Row-major texel indices, already wrapped.
    pub index: [usize; 4],
    /// Weights `(1−fx)(1−fy)`, `fx(1−fy)`, `(1−fx)fy`, `fx·fy`.
    pub weight: [f32; 4],
}

/// `u·size − shift`, or `−shift` (u read as 0) where that is not finite
/// (NaN, ±∞, or an overflowing product).
#[inline]
fn texel_coord(u: f32, size: u32, shift: f32) -> f32 {
    let x = u * size as f32 - shift;
    if x.is_finite() { x } else { -shift }
}

/// Splits texel-space coordinate `x` into its floor (as an index,
/// saturating) and `fx = x − floor(x)`.
#[inline]
fn split(x: f32) -> (i64, f32) {
    let fl = floor(x);
    (fl as i64, x - fl)
}

/// `x.floor()`, without the libm call that baseline x86-64 (no SSE4.1)
/// makes for it: below 2^23 in magnitude, truncation and a correction are
/// exact; beyond, every f32 is an integer already.
#[inline]
fn floor(x: f32) -> f32 {
    const EXACT: f32 = 8_388_608.0; // 2^23
    if x.abs() < EXACT {
        let t = x as i32 as f32;
        if t > x { t - 1.0 } else { t }
    } else {
        x
    }
}

/// The bilinear taps at `uv` on a `width × height` level.
#[inline]
#[must_use]
pub fn bilinear_taps(uv: Vec2, width: u32, height: u32, sampler: Sampler) -> BilinearTaps {
    let x = texel_coord(uv.x, width, 0.5);
    let y = texel_coord(uv.y, height, 0.5);
    let (i0, fx) = split(x);
    let (j0, fy) = split(y);
    let (c0, c1) = (
        sampler.wrap_s.apply(i0, width),
        sampler.wrap_s.apply(i0.saturating_add(1), width),
    );
    let (r0, r1) = (
        sampler.wrap_t.apply(j0, height),
        sampler.wrap_t.apply(j0.saturating_add(1), height),
    );
    let w = width as usize;
    BilinearTaps {
        index: [r0 * w + c0, r0 * w + c1, r1 * w + c0, r1 * w + c1],
        weight: [
            (1.0 - fx) * (1.0 - fy),
            fx * (1.0 - fy),
            (1.0 - fx) * fy,
            fx * fy,
        ],
    }
}

/// The NEAREST texel at `uv` on a `width × height` level (row-major index).
#[inline]
#[must_use]
pub fn nearest_tap(uv: Vec2, width: u32, height: u32, sampler: Sampler) -> usize {
    let i = floor(texel_coord(uv.x, width, 0.0)) as i64;
    let j = floor(texel_coord(uv.y, height, 0.0)) as i64;
    sampler.wrap_t.apply(j, height) * width as usize + sampler.wrap_s.apply(i, width)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gl_codes_round_trip() {
        assert_eq!(Wrap::from_gl(10497), Some(Wrap::Repeat));
        assert_eq!(Wrap::from_gl(33071), Some(Wrap::ClampToEdge));
        assert_eq!(Wrap::from_gl(33648), Some(Wrap::MirroredRepeat));
        assert_eq!(Wrap::from_gl(9728), None);
        assert_eq!(MagFilter::from_gl(9728), Some(MagFilter::Nearest));
        assert_eq!(MagFilter::from_gl(9729), Some(MagFilter::Linear));
        assert_eq!(MagFilter::from_gl(9987), None);
        assert_eq!(Filter::from_name("bilinear"), Some(Filter::Bilinear));
        assert_eq!(Filter::from_name("trilinear"), None);
    }

    #[test]
    fn fast_floor_equals_floor() {
        let mut probes = vec![
            -0.0,
            0.0,
            -0.5,
            0.5,
            -1.0,
            1.0,
            -1e-30,
            8_388_607.5,
            -8_388_607.5,
            8_388_608.0,
        ];
        probes.extend([f32::MAX, f32::MIN, f32::INFINITY, f32::NEG_INFINITY]);
        let mut x = 1e-3f32;
        while x < 3.0e7 {
            probes.extend([x, -x]);
            x *= 1.001;
        }
        for k in -4000..4000 {
            probes.push(k as f32 * 0.001);
            probes.push(f32::from_bits((k as f32).to_bits().wrapping_add(1)));
        }
        for p in probes {
            assert_eq!(floor(p), p.floor(), "{p}");
        }
    }

    #[test]
    fn extreme_indices_neither_panic_nor_leave_the_image() {
        for wrap in [Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat] {
            for i in [i64::MIN, i64::MIN + 1, -1, 0, 1, i64::MAX - 1, i64::MAX] {
                for size in [1, 2, 3, 16384] {
                    assert!(wrap.apply(i, size) < size as usize);
                }
            }
        }
        let s = Sampler::default();
        for u in [
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            1e30,
            -1e30,
            f32::MAX,
        ] {
            let t = bilinear_taps(Vec2::new(u, u), 3, 5, s);
            assert!(t.index.iter().all(|&k| k < 15));
            assert!(t.weight.iter().all(|w| w.is_finite()));
            assert!(nearest_tap(Vec2::new(u, 0.5), 3, 5, s) < 15);
        }
    }
}
