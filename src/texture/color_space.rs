//! How a stored texel value becomes a linear number: the exact sRGB
//! transfer function or plain UNORM, chosen per texture *use*
//! (`spec/textures.md`, "Texture coordinates and sampling": decoding
//! happens per texel, before filtering).
//!
//! - [`ColorSpace::Srgb`] (base colour, emissive, specular colour):
//!   `c ≤ 0.04045 → c / 12.92`, else `((c + 0.055) / 1.055)^2.4`, with
//!   `c = byte / 255` (or `/ 65535`), evaluated in f64 and rounded once to
//!   f32. 8-bit values go through a 256-entry table computed from that
//!   formula; 16-bit values through the formula itself.
//! - [`ColorSpace::Linear`] (everything else): `byte / 255`, `word / 65535`
//!   (an f32 division, as a GL float texture upload would hold it).
//!
//! Alpha is never sRGB-decoded: it is always `byte / 255`.

use std::sync::LazyLock;

/// Which decoding a texture use asks for. One image may be used both ways
/// (e.g. as base colour in one material and as a mask in another): the
/// choice is made at every lookup, not at load.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ColorSpace {
    /// sRGB-encoded colour: base colour, emissive, specular colour.
    Srgb,
    /// Plain UNORM data: normal, metallic-roughness, occlusion, specular
    /// strength, and every alpha channel.
    Linear,
}

impl ColorSpace {
    /// Both spaces, in the order used to index per-space caches.
    pub const ALL: [ColorSpace; 2] = [ColorSpace::Srgb, ColorSpace::Linear];

    /// 0 for sRGB, 1 for linear: the index of per-space caches.
    pub(crate) fn index(self) -> usize {
        match self {
            ColorSpace::Srgb => 0,
            ColorSpace::Linear => 1,
        }
    }
}

/// The exact sRGB electro-optical transfer function on an encoded value
/// `c` in [0, 1], in f64 (IEC 61966-2-1, the formula GL's sRGB textures
/// implement).
#[must_use]
pub fn srgb_to_linear_f64(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

static SRGB8: LazyLock<[f32; 256]> =
    LazyLock::new(|| std::array::from_fn(|b| srgb_to_linear_f64(b as f64 / 255.0) as f32));

static LINEAR8: LazyLock<[f32; 256]> = LazyLock::new(|| std::array::from_fn(|b| b as f32 / 255.0));

/// The 256-entry sRGB table: `SRGB8[b] = srgb_to_linear_f64(b / 255)` as f32.
#[must_use]
pub fn srgb8_table() -> &'static [f32; 256] {
    &SRGB8
}

/// The 256-entry UNORM table: `b as f32 / 255.0`.
#[must_use]
pub fn linear8_table() -> &'static [f32; 256] {
    &LINEAR8
}

/// The 256-entry table of `space` (what [`decode8`] reads).
#[inline]
#[must_use]
pub fn table8(space: ColorSpace) -> &'static [f32; 256] {
    match space {
        ColorSpace::Srgb => &SRGB8,
        ColorSpace::Linear => &LINEAR8,
    }
}

/// One 8-bit colour channel decoded in `space`.
#[inline]
#[must_use]
pub fn decode8(byte: u8, space: ColorSpace) -> f32 {
    match space {
        ColorSpace::Srgb => SRGB8[byte as usize],
        ColorSpace::Linear => LINEAR8[byte as usize],
    }
}

/// One 16-bit colour channel decoded in `space` (the formula, no table).
#[inline]
#[must_use]
pub fn decode16(word: u16, space: ColorSpace) -> f32 {
    match space {
        ColorSpace::Srgb => srgb_to_linear_f64(word as f64 / 65535.0) as f32,
        ColorSpace::Linear => word as f32 / 65535.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_match_the_formula_and_the_ends_are_exact() {
        for b in 0..=255u8 {
            let want = srgb_to_linear_f64(b as f64 / 255.0) as f32;
            assert_eq!(decode8(b, ColorSpace::Srgb), want);
            assert_eq!(decode8(b, ColorSpace::Linear), b as f32 / 255.0);
        }
        assert_eq!(decode8(0, ColorSpace::Srgb), 0.0);
        assert_eq!(decode8(255, ColorSpace::Srgb), 1.0);
        assert_eq!(decode16(65535, ColorSpace::Srgb), 1.0);
        assert_eq!(decode16(0, ColorSpace::Linear), 0.0);
        // 16-bit and 8-bit agree where the values coincide (257·b).
        for b in [1u8, 10, 128, 200] {
            let w = b as u16 * 257;
            assert!((decode16(w, ColorSpace::Srgb) - decode8(b, ColorSpace::Srgb)).abs() < 1e-7);
        }
    }
}
