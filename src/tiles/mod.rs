//! Farm-ready stills: the regions a render can be split into, and the
//! merge of region images back into the whole.
//!
//! A region is computed exactly as in a whole render (every random number
//! depends only on seed, pixel and sample), so merged tiles are the same
//! bits as the whole image.
//!
//! Tiling (`--tile I/N`, I counted from 0): tile I is the band of rows
//! `floor(I·H/N) .. floor((I+1)·H/N)` over the full width. Any N from 1 to
//! H gives N non-empty bands that cover the image exactly once.
//!
//! Crop window (`--crop-window x0,x1,y0,y1`, fractions of the image, as in
//! pbrt): pixel bounds `ceil(x0·W) .. ceil(x1·W)`, `ceil(y0·H) .. ceil(y1·H)`.
//!
//! Merging ([`merge`]) is planned from the tiles' headers alone: same
//! render, every tile placed, the image covered exactly once; then the
//! tiles are read one at a time into the whole image.

mod merge;

pub use merge::{MergePlan, TileFile, TileHeader, assemble, merge, plan, same_scene};

use crate::error::{Error, Result};
use crate::film::Region;

/// Metadata keys that differ between the tiles of one render and are
/// dropped from the merged image.
pub const PER_TILE_KEYS: &[&str] = &["render_ms", "tile", "region"];

/// Tile `index` of `count` bands of a `width` × `height` image.
pub fn tile_region(index: u32, count: u32, width: u32, height: u32) -> Result<Region> {
    if count == 0 || index >= count {
        return Err(Error::Invalid(format!(
            "--tile {index}/{count}: the index must be in 0..{count} (counted from 0)"
        )));
    }
    if count > height {
        return Err(Error::Invalid(format!(
            "--tile {index}/{count}: {count} tiles is more than the image's {height} rows"
        )));
    }
    let row = |i: u32| (i as u64 * height as u64 / count as u64) as u32;
    Ok(Region {
        x0: 0,
        x1: width,
        y0: row(index),
        y1: row(index + 1),
    })
}

/// Parses `I/N`.
pub fn parse_tile(s: &str) -> Result<(u32, u32)> {
    let bad = || Error::Invalid(format!("--tile {s}: expected I/N, e.g. 3/8"));
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    Ok((
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    ))
}

fn four<T: std::str::FromStr>(flag: &str, s: &str) -> Result<[T; 4]> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let bad = || {
        Error::Invalid(format!(
            "{flag} {s}: expected four comma-separated numbers x0,x1,y0,y1"
        ))
    };
    if parts.len() != 4 {
        return Err(bad());
    }
    let mut out = Vec::with_capacity(4);
    for p in parts {
        out.push(p.parse::<T>().map_err(|_| bad())?);
    }
    out.try_into().map_err(|_| bad())
}

/// Parses `--pixel-bounds x0,x1,y0,y1` (x1 and y1 exclusive).
pub fn parse_pixel_bounds(s: &str, width: u32, height: u32) -> Result<Region> {
    let [x0, x1, y0, y1] = four::<u32>("--pixel-bounds", s)?;
    let r = Region { x0, x1, y0, y1 };
    if !r.fits(width, height) {
        return Err(Error::Invalid(format!(
            "--pixel-bounds {s}: must satisfy x0 < x1 <= {width} and y0 < y1 <= {height}"
        )));
    }
    Ok(r)
}

/// Parses `--crop-window x0,x1,y0,y1` (fractions in [0, 1]).
pub fn parse_crop_window(s: &str, width: u32, height: u32) -> Result<Region> {
    let [x0, x1, y0, y1] = four::<f64>("--crop-window", s)?;
    let ok = |a: f64, b: f64| (0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b) && a < b;
    if !ok(x0, x1) || !ok(y0, y1) {
        return Err(Error::Invalid(format!(
            "--crop-window {s}: each pair must satisfy 0 <= start < end <= 1"
        )));
    }
    let px = |f: f64, n: u32| ((f * n as f64).ceil() as u32).min(n);
    let r = Region {
        x0: px(x0, width),
        x1: px(x1, width),
        y0: px(y0, height),
        y1: px(y1, height),
    };
    if !r.fits(width, height) {
        return Err(Error::Invalid(format!(
            "--crop-window {s}: covers no whole pixel of the {width}×{height} image"
        )));
    }
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_cover_every_row_once() {
        for (n, h) in [(7u32, 100u32), (1, 5), (5, 5), (3, 1000), (16, 17)] {
            let mut next = 0;
            for i in 0..n {
                let r = tile_region(i, n, 10, h).unwrap();
                assert_eq!(r.y0, next);
                assert!(r.y1 > r.y0);
                next = r.y1;
            }
            assert_eq!(next, h);
        }
        assert!(tile_region(7, 7, 10, 100).is_err());
        assert!(tile_region(0, 0, 10, 100).is_err());
        assert!(tile_region(0, 11, 10, 10).is_err());
    }

    #[test]
    fn crop_window_rounds_up_as_pbrt() {
        let r = parse_crop_window("0.25,0.5,0,1", 10, 4).unwrap();
        assert_eq!((r.x0, r.x1, r.y0, r.y1), (3, 5, 0, 4));
        assert!(parse_crop_window("0.5,0.5,0,1", 10, 4).is_err());
        assert!(parse_crop_window("0,1.5,0,1", 10, 4).is_err());
        assert!(parse_crop_window("0.01,0.02,0,1", 10, 4).is_err());
    }

    #[test]
    fn pixel_bounds_must_fit() {
        assert!(parse_pixel_bounds("0,10,0,4", 10, 4).is_ok());
        assert!(parse_pixel_bounds("0,11,0,4", 10, 4).is_err());
        assert!(parse_pixel_bounds("3,3,0,4", 10, 4).is_err());
        assert!(parse_pixel_bounds("1,2,3", 10, 4).is_err());
        assert_eq!(parse_tile("3/8").unwrap(), (3, 8));
        assert!(parse_tile("3").is_err());
    }
}
