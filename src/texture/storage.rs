//! [`Texture`]: one decoded image kept compactly (RGBA, 8 or 16 bits per
//! channel, as decoded), turned into linear f32 per texel at fetch time
//! (`spec/textures.md`: "Decoding happens per texel before filtering"),
//! plus its lazily built mip chains, one per [`ColorSpace`].
//!
//! Texel (i, j) is column i, row j from the top of the image as stored,
//! which is where glTF's UV (0, 0) sits.

use super::color_space::{ColorSpace, decode16, linear8_table, table8};
use super::error::{TextureError, TextureErrorKind};
use super::mip::{self, MipChain};
use glam::Vec4;
use std::sync::OnceLock;

/// Channel depth of the stored texels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BitDepth {
    /// 8 bits per channel (4 bytes per texel).
    Eight,
    /// 16 bits per channel (8 bytes per texel).
    Sixteen,
}

/// Stored texels, RGBA interleaved, row-major from the top row.
#[derive(Clone)]
pub(super) enum Texels {
    Rgba8(Vec<u8>),
    Rgba16(Vec<u16>),
}

/// One image, ready to sample (see [`Texture::sample`]).
///
/// Cheap to share behind an `Arc`; sampling takes `&self` and is
/// thread-safe (the mip chains are built once, on first use, under a
/// `OnceLock`, with the same result whichever thread builds them).
#[derive(Clone)]
pub struct Texture {
    pub(super) name: String,
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) texels: Texels,
    /// Levels 1.. of the mip chain, per colour space (index: `ColorSpace::index`).
    pub(super) mips: [OnceLock<MipChain>; 2],
}

impl std::fmt::Debug for Texture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Texture")
            .field("name", &self.name)
            .field("width", &self.width)
            .field("height", &self.height)
            .field("bit_depth", &self.bit_depth())
            .field("heap_bytes", &self.heap_bytes())
            .finish()
    }
}

impl Texture {
    /// The largest side accepted (`spec/textures.md`, "Images").
    pub const MAX_SIDE: u32 = 16384;

    /// A texture from 8-bit RGBA texels (`4·width·height` bytes, rows from
    /// the top). Refuses a side of 0 or above [`Texture::MAX_SIDE`] and a
    /// wrong length.
    pub fn from_rgba8(
        name: &str,
        width: u32,
        height: u32,
        rgba: Vec<u8>,
    ) -> Result<Self, TextureError> {
        check_size(name, width, height, rgba.len())?;
        Ok(Self::new(name, width, height, Texels::Rgba8(rgba)))
    }

    /// A texture from 16-bit RGBA texels (`4·width·height` values).
    pub fn from_rgba16(
        name: &str,
        width: u32,
        height: u32,
        rgba: Vec<u16>,
    ) -> Result<Self, TextureError> {
        check_size(name, width, height, rgba.len())?;
        Ok(Self::new(name, width, height, Texels::Rgba16(rgba)))
    }

    fn new(name: &str, width: u32, height: u32, texels: Texels) -> Self {
        Texture {
            name: name.to_string(),
            width,
            height,
            texels,
            mips: [OnceLock::new(), OnceLock::new()],
        }
    }

    /// The name given at load (for messages).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Width of level 0 in texels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height of level 0 in texels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Channel depth of the stored texels.
    pub fn bit_depth(&self) -> BitDepth {
        match self.texels {
            Texels::Rgba8(_) => BitDepth::Eight,
            Texels::Rgba16(_) => BitDepth::Sixteen,
        }
    }

    /// Level-0 texel (i, j) decoded in `space` (rgb by `space`, alpha
    /// always linear); `None` outside the image. No wrapping.
    pub fn texel(&self, i: u32, j: u32, space: ColorSpace) -> Option<Vec4> {
        (i < self.width && j < self.height)
            .then(|| self.fetch(j as usize * self.width as usize + i as usize, space))
    }

    /// Level-0 texel at row-major `index`, decoded (the per-texel decode
    /// of the spec). `index` must be below `width·height`.
    #[inline]
    pub(super) fn fetch(&self, index: usize, space: ColorSpace) -> Vec4 {
        let k = 4 * index;
        match &self.texels {
            Texels::Rgba8(t) => {
                let p = &t[k..k + 4];
                let (rgb, alpha) = (table8(space), linear8_table());
                Vec4::new(
                    rgb[p[0] as usize],
                    rgb[p[1] as usize],
                    rgb[p[2] as usize],
                    alpha[p[3] as usize],
                )
            }
            Texels::Rgba16(t) => {
                let p = &t[k..k + 4];
                Vec4::new(
                    decode16(p[0], space),
                    decode16(p[1], space),
                    decode16(p[2], space),
                    decode16(p[3], ColorSpace::Linear),
                )
            }
        }
    }

    /// Number of mip levels, level 0 included: `floor(log2(max(W, H))) + 1`.
    pub fn level_count(&self) -> u32 {
        mip::level_count(self.width, self.height)
    }

    /// The mip chain for `space`, built on first use.
    pub(super) fn mips(&self, space: ColorSpace) -> &MipChain {
        self.mips[space.index()]
            .get_or_init(|| MipChain::build(self.width, self.height, |k| self.fetch(k, space)))
    }

    /// Builds the mip chain for `space` now (it is otherwise built on the
    /// first mipmapped lookup in that space). Call it at load for every
    /// (texture, space) pair a material uses, so that [`Texture::heap_bytes`]
    /// is final before the memory check and no render thread waits.
    pub fn build_mips(&self, space: ColorSpace) {
        let _ = self.mips(space);
    }

    /// Bytes one colour space's mip chain takes (levels 1.., f32 RGBA),
    /// whether built or not: for a memory estimate before building.
    pub fn mip_chain_bytes(&self) -> u64 {
        mip::chain_bytes(self.width, self.height)
    }

    /// Heap bytes held now: the stored texels plus every mip chain built
    /// so far. This is what the memory check counts.
    pub fn heap_bytes(&self) -> u64 {
        let texels = match &self.texels {
            Texels::Rgba8(t) => t.len() as u64,
            Texels::Rgba16(t) => 2 * t.len() as u64,
        };
        let mips: u64 = self
            .mips
            .iter()
            .filter_map(OnceLock::get)
            .map(MipChain::heap_bytes)
            .sum();
        texels + mips + self.name.len() as u64
    }
}

/// Checks the size rules and that `got` is 4 values per texel.
fn check_size(name: &str, width: u32, height: u32, got: usize) -> Result<(), TextureError> {
    let max = Texture::MAX_SIDE;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(TextureError::new(
            name,
            TextureErrorKind::BadSize { width, height, max },
        ));
    }
    let want = 4 * width as usize * height as usize;
    if got != want {
        return Err(TextureError::new(
            name,
            TextureErrorKind::TexelCount {
                width,
                height,
                got,
                want,
            },
        ));
    }
    Ok(())
}
