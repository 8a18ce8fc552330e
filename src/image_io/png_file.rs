//! PNG: 8-bit RGB by the output encoding rule; a region carries its place
//! in the whole image in an iTXt chunk [`REGION_KEYWORD`].
//!
//! The chunk's text is `key=value` lines: `x0`, `x1`, `y0`, `y1` (the
//! region in whole-image pixels, ends exclusive), `width`, `height` (the
//! whole image), `srgb` (whether the bytes are sRGB-encoded), then the
//! render's settings (those of an EXR's `glint` attribute). It sits right
//! after IHDR; the pixel data is the bytes `image` encodes, so a whole
//! image (which has no chunk) is the same file as before.
//!
//! With `--srgb` (bytes through the sRGB curve) the file carries an sRGB
//! chunk (intent perceptual) right after IHDR, so viewers know the bytes'
//! encoding; without it there is no colour-space chunk at all (the bytes
//! are the linear values ×255, docs/conventions.md, "Output encoding";
//! viewers will show them as if sRGB, i.e. darker).

use std::fs::File;
use std::io::{BufReader, BufWriter, Seek, SeekFrom, Write};
use std::path::Path;

use glam::Vec3;

use super::{AovSet, Format, Header, ReadImage, WriteOptions, check_size, parse_settings};
use crate::error::{Error, Result};
use crate::film::{Image, Region};

/// Keyword of the iTXt chunk that places a region PNG in its image.
pub const REGION_KEYWORD: &str = "glint:region";

/// The keys of the chunk that say where the region is.
const PLACE_KEYS: &[&str] = &["x0", "x1", "y0", "y1", "width", "height"];

pub(super) fn write(
    w: &mut BufWriter<File>,
    image: &Image,
    options: &WriteOptions,
) -> std::result::Result<(), String> {
    use image::ImageEncoder;
    let bytes = image.to_rgb8(options.srgb);
    let mut encoded = Vec::new();
    image::codecs::png::PngEncoder::new(&mut encoded)
        .write_image(
            &bytes,
            image.region.width(),
            image.region.height(),
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| format!("PNG encoding failed: {e}"))?;
    // Signature (8) + IHDR (4 length + 4 type + 13 data + 4 CRC).
    let after_ihdr = 8 + 25;
    let mut chunks = if options.srgb {
        srgb_chunk()
    } else {
        Vec::new()
    };
    let r = image.region;
    if r != Region::full(image.width, image.height) {
        let mut text = format!(
            "x0={}\nx1={}\ny0={}\ny1={}\nwidth={}\nheight={}\nsrgb={}",
            r.x0, r.x1, r.y0, r.y1, image.width, image.height, options.srgb
        );
        let settings = super::settings_text(&options.metadata);
        if !settings.is_empty() {
            text.push('\n');
            text.push_str(&settings);
        }
        chunks.extend(region_chunk(&text)?);
    }
    encoded.splice(after_ihdr..after_ihdr, chunks);
    w.write_all(&encoded)
        .map_err(|e| format!("cannot write: {e}"))
}

/// The whole sRGB chunk (length, type, data, CRC): the bytes are
/// sRGB-encoded, rendering intent 0 (perceptual). A viewer then needs no
/// gAMA or cHRM chunk (the PNG specification, 11.3.3.5).
fn srgb_chunk() -> Vec<u8> {
    let mut chunk = vec![0, 0, 0, 1];
    chunk.extend_from_slice(b"sRGB\0");
    let crc = crc32(&chunk[4..]);
    chunk.extend_from_slice(&crc.to_be_bytes());
    chunk
}

/// CRC-32 (ISO 3309, as PNG uses it) of `bytes`, bitwise.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// The whole iTXt chunk (length, type, data, CRC) holding `text`.
fn region_chunk(text: &str) -> std::result::Result<Vec<u8>, String> {
    use ::png::text_metadata::{EncodableTextChunk, ITXtChunk};
    let mut chunk = Vec::new();
    ITXtChunk::new(REGION_KEYWORD, text)
        .encode(&mut chunk)
        .map_err(|e| format!("cannot encode the region chunk: {e}"))?;
    Ok(chunk)
}

fn bad(path: &Path, m: impl Into<String>) -> Error {
    Error::input(path, None, "", m)
}

/// The PNG's header: its size and, when it has the region chunk, where it
/// belongs. Reads the chunks before the image data only.
pub(super) fn header(path: &Path, file: &File) -> Result<Header> {
    let mut reader = BufReader::new(file);
    reader
        .seek(SeekFrom::Start(0))
        .map_err(|e| Error::io(path, "cannot read the image", e))?;
    let decoder = ::png::Decoder::new(reader);
    let png = decoder
        .read_info()
        .map_err(|e| bad(path, format!("cannot read the PNG: {e}")))?;
    let info = png.info();
    let (w, h) = (info.width, info.height);
    check_size(path, "PNG", w as u64, h as u64)?;
    let samples = info.color_type.samples() as u64;
    let depth = if info.bit_depth == ::png::BitDepth::Sixteen {
        2
    } else {
        1
    };
    let mut out = Header {
        format: Format::Png,
        width: w,
        height: h,
        region: Region::full(w, h),
        metadata: Vec::new(),
        channels: AovSet::default(),
        placed: false,
        // The decoded buffer, and its 8-bit RGB conversion.
        decoded_bytes_per_pixel: samples.max(3) * depth + 3,
    };
    let Some(chunk) = info.utf8_text.iter().find(|c| c.keyword == REGION_KEYWORD) else {
        return Ok(out);
    };
    let text = chunk.get_text().map_err(|e| {
        bad(
            path,
            format!("the {REGION_KEYWORD} chunk is unreadable: {e}"),
        )
    })?;
    let all = parse_settings(&text);
    let get = |k: &str| -> Result<u32> {
        let v = all.iter().find(|(key, _)| key == k).map(|(_, v)| v);
        v.and_then(|v| v.trim().parse::<u32>().ok()).ok_or_else(|| {
            bad(
                path,
                format!("the {REGION_KEYWORD} chunk has no valid {k} (text {text:?})"),
            )
        })
    };
    let region = Region {
        x0: get("x0")?,
        x1: get("x1")?,
        y0: get("y0")?,
        y1: get("y1")?,
    };
    let (width, height) = (get("width")?, get("height")?);
    check_size(
        path,
        "whole image its region chunk names",
        width as u64,
        height as u64,
    )?;
    if !region.fits(width, height) || (region.width(), region.height()) != (w, h) {
        return Err(bad(
            path,
            format!(
                "the {REGION_KEYWORD} chunk places the {w}×{h} image at x {}..{}, y {}..{} of a {width}×{height} image: it does not fit",
                region.x0, region.x1, region.y0, region.y1
            ),
        ));
    }
    out.width = width;
    out.height = height;
    out.region = region;
    out.placed = true;
    out.metadata = all
        .into_iter()
        .filter(|(k, _)| !PLACE_KEYS.contains(&k.as_str()))
        .collect();
    Ok(out)
}

/// Decodes the pixels of a PNG whose header was read and checked.
pub(super) fn read(path: &Path, file: File, header: Header) -> Result<ReadImage> {
    let mut reader = BufReader::new(file);
    reader
        .seek(SeekFrom::Start(0))
        .map_err(|e| Error::io(path, "cannot read the image", e))?;
    let mut decoder = image::ImageReader::with_format(reader, image::ImageFormat::Png);
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(crate::limits::MAX_SIDE);
    limits.max_image_height = Some(crate::limits::MAX_SIDE);
    limits.max_alloc = Some(header.read_bytes().max(1 << 20));
    decoder.limits(limits);
    let img = decoder
        .decode()
        .map_err(|e| bad(path, format!("cannot read the PNG: {e}")))?
        .to_rgb8();
    let r = header.region;
    let mut out = Image::new(header.width, header.height, r, Vec3::ZERO, false);
    for (p, px) in out.rgb.iter_mut().zip(img.pixels()) {
        *p = Vec3::new(px[0] as f32, px[1] as f32, px[2] as f32) / 255.0;
    }
    Ok(ReadImage {
        image: out,
        metadata: header.metadata,
        channels: AovSet::default(),
        format: Format::Png,
    })
}
