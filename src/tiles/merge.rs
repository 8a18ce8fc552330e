//! The merge of region images into the whole image, planned from their
//! headers: [`plan`] checks that the tiles come from the same render
//! (whole-image size, settings, channels, format), that each says where it
//! belongs (an EXR's windows, a PNG's `glint:region` chunk), and that they
//! cover the image exactly once (a bitmap of the image, 1 bit a pixel),
//! naming the tiles that overlap or the pixels that are missing. Nothing
//! of the whole image's size is allocated before that; [`assemble`] then
//! copies the tiles in, one at a time.

use std::path::{Path, PathBuf};

use super::{PER_TILE_KEYS, parse_tile};
use crate::error::{Error, Result};
use crate::film::{Image, Region};
use crate::image_io::{AovSet, Format, Header, ReadImage, Settings};

/// A tile's header, read for planning a merge.
#[derive(Debug, Clone)]
pub struct TileHeader {
    /// Where it came from (for messages).
    pub path: PathBuf,
    /// What its header says.
    pub header: Header,
}

/// A tile read for merging.
pub struct TileFile {
    /// Where it came from (for messages).
    pub path: PathBuf,
    /// Its pixels and settings.
    pub read: ReadImage,
}

/// What the merged image will be.
#[derive(Debug, Clone, PartialEq)]
pub struct MergePlan {
    /// Whole-image width.
    pub width: u32,
    /// Whole-image height.
    pub height: u32,
    /// The render's settings the tiles share (per-tile keys dropped).
    pub settings: Settings,
    /// The channels every tile holds.
    pub channels: AovSet,
    /// The tiles' format: PNG tiles hold 8-bit bytes and merge only into
    /// a PNG.
    pub format: Format,
}

fn setting<'a>(m: &'a [(String, String)], key: &str) -> Option<&'a str> {
    m.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
}

fn shared_settings(m: &[(String, String)]) -> Vec<(String, String)> {
    m.iter()
        .filter(|(k, _)| !PER_TILE_KEYS.contains(&k.as_str()))
        .cloned()
        .collect()
}

fn lexical(p: &str) -> PathBuf {
    crate::input::lexical_path(Path::new(p))
}

/// True when two recorded scene paths name the same scene: the same text,
/// the same path once `.` and `x/..` are taken out, or the same file (by
/// its canonical path, from the folder `merge` runs in).
pub fn same_scene(a: &str, b: &str) -> bool {
    if a == b || lexical(a) == lexical(b) {
        return true;
    }
    match (Path::new(a).canonicalize(), Path::new(b).canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

fn settings_agree(a: &Settings, b: &Settings) -> Vec<String> {
    let keys: std::collections::BTreeSet<&str> =
        a.iter().chain(b.iter()).map(|(k, _)| k.as_str()).collect();
    keys.into_iter()
        .filter(|&k| {
            let (x, y) = (setting(a, k), setting(b, k));
            match (k, x, y) {
                ("scene", Some(x), Some(y)) => !same_scene(x, y),
                _ => x != y,
            }
        })
        .map(|k| {
            format!(
                "{k} = {} vs {}",
                setting(a, k).unwrap_or("(none)"),
                setting(b, k).unwrap_or("(none)")
            )
        })
        .collect()
}

fn describe(r: Region) -> String {
    format!("x {}..{}, y {}..{}", r.x0, r.x1, r.y0, r.y1)
}

/// Plans the merge of `tiles` from their headers (see the module docs).
pub fn plan(tiles: &[TileHeader]) -> Result<MergePlan> {
    let first = tiles
        .first()
        .ok_or_else(|| Error::Invalid("merge needs at least one tile".into()))?;
    for t in tiles {
        if !t.header.placed {
            return Err(Error::Invalid(format!(
                "{}: this PNG does not say where it belongs in the image (it has no {} chunk): \
                 render tiles as .exr, whose data window places them, or as .png with a glint that writes the chunk",
                t.path.display(),
                crate::image_io::REGION_KEYWORD
            )));
        }
    }
    let h0 = &first.header;
    let (w, h) = (h0.width, h0.height);
    let settings = shared_settings(&h0.metadata);
    for t in &tiles[1..] {
        let hd = &t.header;
        if hd.format != h0.format {
            return Err(Error::Invalid(format!(
                "{} is {:?} and {} is {:?}: the tiles of one merge must be of one format",
                first.path.display(),
                h0.format,
                t.path.display(),
                hd.format
            )));
        }
        if (hd.width, hd.height) != (w, h) {
            return Err(Error::Invalid(format!(
                "{}: its whole image is {}×{}, but {} belongs to a {w}×{h} image: not the same render",
                t.path.display(),
                hd.width,
                hd.height,
                first.path.display()
            )));
        }
        let differs = settings_agree(&settings, &shared_settings(&hd.metadata));
        if !differs.is_empty() {
            return Err(Error::Invalid(format!(
                "{} and {} are not tiles of the same render: {}",
                first.path.display(),
                t.path.display(),
                differs.join(", ")
            )));
        }
        if hd.channels != h0.channels {
            return Err(Error::Invalid(format!(
                "{} and {} hold different channels (AOVs): render every tile with the same --aov",
                first.path.display(),
                t.path.display()
            )));
        }
    }
    check_coverage(tiles, w, h)?;
    Ok(MergePlan {
        width: w,
        height: h,
        settings,
        channels: h0.channels,
        format: h0.format,
    })
}

/// Every pixel of the `w`×`h` image in exactly one tile: marked in a
/// bitmap (at most 2^28 bits, 32 MiB); the first pixel marked twice names
/// the two tiles; unmarked pixels are reported by tile index or bounds.
fn check_coverage(tiles: &[TileHeader], w: u32, h: u32) -> Result<()> {
    let (wu, hu) = (w as usize, h as usize);
    let mut bits = vec![0u64; (wu * hu).div_ceil(64)];
    for (k, t) in tiles.iter().enumerate() {
        let r = t.header.region;
        for y in r.y0..r.y1 {
            for x in r.x0..r.x1 {
                let i = y as usize * wu + x as usize;
                let (word, bit) = (i / 64, 1u64 << (i % 64));
                if bits[word] & bit != 0 {
                    let prev = tiles[..k]
                        .iter()
                        .find(|p| {
                            let q = p.header.region;
                            (q.x0..q.x1).contains(&x) && (q.y0..q.y1).contains(&y)
                        })
                        .unwrap_or(t);
                    return Err(Error::Invalid(format!(
                        "{} and {} overlap (both hold pixel {x},{y}; regions {} and {})",
                        prev.path.display(),
                        t.path.display(),
                        describe(prev.header.region),
                        describe(r)
                    )));
                }
                bits[word] |= bit;
            }
        }
    }
    let covered: u64 = bits.iter().map(|b| b.count_ones() as u64).sum();
    let missing = (wu * hu) as u64 - covered;
    if missing == 0 {
        return Ok(());
    }
    // Tiles made with --tile I/N name the missing indices directly.
    let indices: Option<Vec<(u32, u32)>> = tiles
        .iter()
        .map(|t| setting(&t.header.metadata, "tile").and_then(|s| parse_tile(s).ok()))
        .collect();
    let count = indices
        .as_ref()
        .and_then(|ix| ix.first().map(|&(_, n)| n))
        .filter(|&n| indices.iter().flatten().all(|&(_, m)| m == n));
    if let (Some(ix), Some(n)) = (&indices, count) {
        let have: std::collections::HashSet<u32> = ix.iter().map(|&(i, _)| i).collect();
        let absent: Vec<String> = (0..n)
            .filter(|i| !have.contains(i))
            .take(20)
            .map(|i| format!("{i}/{n}"))
            .collect();
        if !absent.is_empty() {
            return Err(Error::Invalid(format!(
                "the tiles do not cover the image: missing tile {} ({missing} pixels)",
                absent.join(", ")
            )));
        }
    }
    let (mut x0, mut x1, mut y0, mut y1) = (u32::MAX, 0, u32::MAX, 0);
    for y in 0..h {
        for x in 0..w {
            let i = y as usize * wu + x as usize;
            if bits[i / 64] & (1u64 << (i % 64)) == 0 {
                x0 = x0.min(x);
                x1 = x1.max(x + 1);
                y0 = y0.min(y);
                y1 = y1.max(y + 1);
            }
        }
    }
    Err(Error::Invalid(format!(
        "the tiles do not cover the image: {missing} pixels are missing, within x {x0}..{x1}, y {y0}..{y1}"
    )))
}

/// The whole image of `plan`, with each tile copied in as `read` gives it
/// (the tiles of the plan, in its order).
pub fn assemble(
    plan: &MergePlan,
    tiles: impl IntoIterator<Item = Result<TileFile>>,
) -> Result<Image> {
    let (w, h) = (plan.width, plan.height);
    let with_aovs = plan.channels.needs_aovs();
    let mut out = Image::new(w, h, Region::full(w, h), glam::Vec3::ZERO, with_aovs);
    for t in tiles {
        let t = t?;
        let img = &t.read.image;
        let r = img.region;
        if (img.width, img.height) != (w, h) || !r.fits(w, h) {
            return Err(Error::Invalid(format!(
                "{}: changed since its header was read",
                t.path.display()
            )));
        }
        for y in r.y0..r.y1 {
            let src = img.index(r.x0, y);
            let dst = out.index(r.x0, y);
            let n = r.width() as usize;
            out.rgb[dst..dst + n].copy_from_slice(&img.rgb[src..src + n]);
            out.triangle[dst..dst + n].copy_from_slice(&img.triangle[src..src + n]);
            if let (Some(o), Some(i)) = (out.aovs.as_mut(), img.aovs.as_ref()) {
                o.depth[dst..dst + n].copy_from_slice(&i.depth[src..src + n]);
                o.normal[dst..dst + n].copy_from_slice(&i.normal[src..src + n]);
                o.albedo[dst..dst + n].copy_from_slice(&i.albedo[src..src + n]);
            }
        }
    }
    Ok(out)
}

/// The merge of tiles read already: [`plan`] from their headers, then
/// [`assemble`]. Returns the image, the render's shared settings and the
/// channels.
pub fn merge(tiles: &[TileFile]) -> Result<(Image, Settings, AovSet)> {
    let headers: Vec<TileHeader> = tiles
        .iter()
        .map(|t| TileHeader {
            path: t.path.clone(),
            header: Header {
                format: t.read.format,
                width: t.read.image.width,
                height: t.read.image.height,
                region: t.read.image.region,
                metadata: t.read.metadata.clone(),
                channels: t.read.channels,
                placed: true,
                decoded_bytes_per_pixel: 0,
            },
        })
        .collect();
    let p = plan(&headers)?;
    let image = assemble(
        &p,
        tiles.iter().map(|t| {
            Ok(TileFile {
                path: t.path.clone(),
                read: t.read.clone(),
            })
        }),
    )?;
    Ok((image, p.settings, p.channels))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_spellings() {
        assert!(same_scene("scenes/a.toml", "./scenes/a.toml"));
        assert!(same_scene("scenes/x/../a.toml", "scenes/a.toml"));
        assert!(!same_scene("scenes/a.toml", "scenes/b.toml"));
        assert!(!same_scene("../a.toml", "a.toml"));
    }
}
