//! Mip chains for the `mipmapped` filter (`spec/textures.md`, "mipmapped
//! mode"): 2×2 box filtering of the **decoded** (linear) values, so a
//! chain exists per [`ColorSpace`] a texture is used in.
//!
//! Sizes follow GL: level `l` is `max(1, W >> l) × max(1, H >> l)`, down
//! to 1×1, so there are `floor(log2(max(W, H))) + 1` levels.
//!
//! Filter (decided; what Mesa's software `glGenerateMipmap` does):
//! texel (i, j) of level `l + 1` is the mean of texels `(2i, 2i+1) ×
//! (2j, 2j+1)` of level `l`, computed in f32 as
//! `((t(2i,2j) + t(2i+1,2j)) + (t(2i,2j+1) + t(2i+1,2j+1))) · 0.25`.
//! Where a side is odd, its last column (row) does not contribute; where
//! a side is already 1, that one texel is used twice (a 1-D mean). The
//! GL spec leaves the filter to the implementation; GPUs agree with this on
//! power-of-two sizes and differ slightly on odd ones.
//!
//! Levels 1.. are stored as f32 RGBA (16 bytes per texel, about a third
//! of level 0's texel count); level 0 is the texture's own compact texels.

#[cfg(doc)]
use super::color_space::ColorSpace;
use glam::Vec4;

/// Number of levels of a `width × height` chain, level 0 included.
#[must_use]
pub fn level_count(width: u32, height: u32) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

/// Size of level `level` of a `width × height` texture.
#[must_use]
pub fn level_size(width: u32, height: u32, level: u32) -> (u32, u32) {
    let shrink = |s: u32| s.checked_shr(level).unwrap_or(0).max(1);
    (shrink(width), shrink(height))
}

/// Bytes of levels 1.. (f32 RGBA) of a `width × height` chain.
#[must_use]
pub fn chain_bytes(width: u32, height: u32) -> u64 {
    (1..level_count(width, height))
        .map(|l| {
            let (w, h) = level_size(width, height, l);
            w as u64 * h as u64 * std::mem::size_of::<Vec4>() as u64
        })
        .sum()
}

/// One level above 0: decoded linear RGBA, row-major from the top.
#[derive(Clone)]
pub(crate) struct MipLevel {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<Vec4>,
}

/// Levels 1..=max of one texture in one colour space (`levels[0]` is level 1).
#[derive(Clone)]
pub(crate) struct MipChain {
    pub levels: Vec<MipLevel>,
}

impl MipChain {
    /// Builds levels 1.. of a `width × height` level 0 whose decoded
    /// texels `level0` gives by row-major index.
    pub fn build(width: u32, height: u32, level0: impl Fn(usize) -> Vec4) -> MipChain {
        let mut levels: Vec<MipLevel> = Vec::new();
        for _ in 1..level_count(width, height) {
            let next = match levels.last() {
                None => downsample(width, height, &level0),
                Some(prev) => downsample(prev.width, prev.height, |k| prev.texels[k]),
            };
            levels.push(next);
        }
        MipChain { levels }
    }

    pub fn heap_bytes(&self) -> u64 {
        self.levels
            .iter()
            .map(|l| (l.texels.capacity() * std::mem::size_of::<Vec4>()) as u64)
            .sum()
    }
}

/// One 2×2 box step from a `w × h` level read through `src` (row-major index).
fn downsample(w: u32, h: u32, src: impl Fn(usize) -> Vec4) -> MipLevel {
    let (dw, dh) = ((w / 2).max(1), (h / 2).max(1));
    // Source columns/rows of destination texel i: 2i and 2i+1, or i twice
    // where the side is already 1.
    let pair = |i: u32, side: u32| -> (usize, usize) {
        if side == 1 {
            (0, 0)
        } else {
            (2 * i as usize, 2 * i as usize + 1)
        }
    };
    let mut texels = Vec::with_capacity(dw as usize * dh as usize);
    for j in 0..dh {
        let (r0, r1) = pair(j, h);
        for i in 0..dw {
            let (c0, c1) = pair(i, w);
            let at = |c: usize, r: usize| src(r * w as usize + c);
            let top = at(c0, r0) + at(c1, r0);
            let bottom = at(c0, r1) + at(c1, r1);
            texels.push((top + bottom) * 0.25);
        }
    }
    MipLevel {
        width: dw,
        height: dh,
        texels,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_follow_gl() {
        assert_eq!(level_count(1, 1), 1);
        assert_eq!(level_count(4, 4), 3);
        assert_eq!(level_count(5, 3), 3);
        assert_eq!(level_count(2048, 1), 12);
        assert_eq!(level_size(5, 3, 1), (2, 1));
        assert_eq!(level_size(5, 3, 2), (1, 1));
        assert_eq!(level_size(4, 4, 40), (1, 1));
        assert_eq!(chain_bytes(4, 4), (4 + 1) * 16);
    }

    #[test]
    fn odd_sides_drop_the_last_column_and_a_side_of_one_repeats() {
        // 3×1 row: values 0, 1, 8 -> level 1 is 1×1 = mean(0, 1) (8 dropped).
        let row = [0.0, 1.0, 8.0];
        let l = downsample(3, 1, |k| Vec4::splat(row[k]));
        assert_eq!((l.width, l.height), (1, 1));
        assert_eq!(l.texels[0], Vec4::splat(0.5));
    }
}
