//! Helpers of the texture known-answer tests.

use glint::texture::{ColorSpace, Filter, Lookup, MagFilter, Sampler, Texture, Wrap};

pub const EPS: f32 = 1e-6;

/// A `w × h` texture whose red byte at (i, j) is `red(i, j)` (g = b = 0, a = 255).
pub fn red_texture(w: u32, h: u32, red: impl Fn(u32, u32) -> u8) -> Texture {
    let mut rgba = Vec::new();
    for j in 0..h {
        for i in 0..w {
            rgba.extend([red(i, j), 0, 0, 255]);
        }
    }
    Texture::from_rgba8("test", w, h, rgba).unwrap()
}

pub fn lookup(
    space: ColorSpace,
    wrap_s: Wrap,
    wrap_t: Wrap,
    mag: MagFilter,
    filter: Filter,
) -> Lookup {
    Lookup {
        space,
        sampler: Sampler {
            wrap_s,
            wrap_t,
            mag_filter: mag,
        },
        filter,
    }
}

pub fn nearest(wrap_s: Wrap, wrap_t: Wrap) -> Lookup {
    lookup(
        ColorSpace::Linear,
        wrap_s,
        wrap_t,
        MagFilter::Nearest,
        Filter::Bilinear,
    )
}

pub fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= EPS
}
