//! Image bytes to a [`Texture`] (`spec/textures.md`, "Images"): PNG, JPEG
//! and WebP through the `image` crate; KTX2 (KHR_texture_basisu) refused by
//! name.
//!
//! Rules:
//! - The format is sniffed from the magic bytes. A glTF `mimeType` that
//!   disagrees is reported in [`DecodedImage::warning`] and the bytes win
//!   (as browsers, hence three.js, do). `image/ktx2` is refused even if the
//!   bytes look like something else.
//! - Before any texel is decoded, the header's size is checked: each side
//!   1..=16384, and the stored texels (`W·H·4` bytes, or `·8` for 16-bit)
//!   within the caller's byte budget. The decoder's own transient buffers
//!   are capped at twice the budget through `image::Limits::max_alloc`.
//! - Texels become RGBA with GL's channel rules: grey `(g, g, g, 1)`, grey +
//!   alpha `(g, g, g, a)`, RGB `(r, g, b, 1)`; palette PNGs expand (tRNS
//!   becomes alpha); CMYK JPEGs arrive as RGB from the decoder. 8-bit
//!   sources stay 8-bit, 16-bit sources 16-bit. ICC profiles, gamma chunks
//!   and EXIF orientation are ignored (glTF: texels as stored).
//! - Truncated or corrupt bytes give one [`TextureErrorKind::Corrupt`]
//!   error. The JPEG decoder fills a truncated scan with grey instead of
//!   failing, so a JPEG must also reach its end-of-image marker.
//! - KTX2: refused with a message naming KHR_texture_basisu and what the
//!   container holds. ETC1S/BasisLZ, the common KHR_texture_basisu
//!   payload, cannot be transcoded with the available crates
//!   (`basis-universal` 0.3 exposes no KTX2 or ETC1S low-level path);
//!   UASTC transcoding is possible but not implemented. The loader should
//!   fall back to the texture's plain `source` where the asset has one.

use super::error::{TextureError, TextureErrorKind};
use super::storage::Texture;
use image::{DynamicImage, ImageDecoder, ImageFormat, ImageReader};
use std::io::Cursor;

/// The formats that decode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ImageKind {
    /// PNG (glTF core).
    Png,
    /// JPEG (glTF core).
    Jpeg,
    /// WebP (EXT_texture_webp).
    WebP,
}

impl ImageKind {
    /// The name used in messages.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ImageKind::Png => "PNG",
            ImageKind::Jpeg => "JPEG",
            ImageKind::WebP => "WebP",
        }
    }

    fn image_format(self) -> ImageFormat {
        match self {
            ImageKind::Png => ImageFormat::Png,
            ImageKind::Jpeg => ImageFormat::Jpeg,
            ImageKind::WebP => ImageFormat::WebP,
        }
    }
}

/// What the first bytes (or a glTF `mimeType`) say an image is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sniffed {
    /// A format that decodes.
    Raster(ImageKind),
    /// A KTX2 container (KHR_texture_basisu).
    Ktx2,
    /// Anything else.
    Unknown,
}

const KTX2_MAGIC: [u8; 12] = [
    0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A,
];

/// The format of `bytes` by its magic number.
#[must_use]
pub fn sniff(bytes: &[u8]) -> Sniffed {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        Sniffed::Raster(ImageKind::Png)
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        Sniffed::Raster(ImageKind::Jpeg)
    } else if bytes.len() >= 12 && bytes.starts_with(b"RIFF") && &bytes[8..12] == b"WEBP" {
        Sniffed::Raster(ImageKind::WebP)
    } else if bytes.starts_with(&KTX2_MAGIC) {
        Sniffed::Ktx2
    } else {
        Sniffed::Unknown
    }
}

/// The format a glTF `mimeType` names.
#[must_use]
pub fn from_mime_type(mime: &str) -> Sniffed {
    match mime.trim().to_ascii_lowercase().as_str() {
        "image/png" => Sniffed::Raster(ImageKind::Png),
        "image/jpeg" | "image/jpg" => Sniffed::Raster(ImageKind::Jpeg),
        "image/webp" => Sniffed::Raster(ImageKind::WebP),
        "image/ktx2" => Sniffed::Ktx2,
        _ => Sniffed::Unknown,
    }
}

/// Caller-given limits of one decode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DecodeLimits {
    /// Largest allowed size of the stored texels in bytes (what
    /// [`Texture::heap_bytes`] will report before any mip chain): the
    /// caller's remaining memory budget.
    pub max_bytes: u64,
}

/// A decoded image and what the loader should tell the user.
#[derive(Debug)]
pub struct DecodedImage {
    /// The texels.
    pub texture: Texture,
    /// The format the bytes had.
    pub format: ImageKind,
    /// A one-line warning (a `mimeType` that disagrees with the bytes).
    pub warning: Option<String>,
}

/// Decodes one image. `name` appears in every message (a file name or
/// `images[3]`); `mime_type` is the glTF `mimeType`, if any.
pub fn decode_image(
    bytes: &[u8],
    name: &str,
    mime_type: Option<&str>,
    limits: &DecodeLimits,
) -> Result<DecodedImage, TextureError> {
    let err = |kind| TextureError::new(name, kind);
    let declared = mime_type.map(from_mime_type);
    let sniffed = sniff(bytes);
    if sniffed == Sniffed::Ktx2 || declared == Some(Sniffed::Ktx2) {
        return Err(err(TextureErrorKind::Unsupported(ktx2_refusal(bytes))));
    }
    let Sniffed::Raster(format) = sniffed else {
        return Err(err(TextureErrorKind::Unsupported(unknown_format(
            bytes, mime_type,
        ))));
    };
    let warning = match (declared, mime_type) {
        (Some(d), Some(m)) if d != sniffed => Some(format!(
            "{name}: mimeType \"{m}\" but the bytes are {}; decoded as {}",
            format.name(),
            format.name()
        )),
        _ => None,
    };
    let texture = decode_raster(bytes, name, format, limits)?;
    Ok(DecodedImage {
        texture,
        format,
        warning,
    })
}

fn decode_raster(
    bytes: &[u8],
    name: &str,
    format: ImageKind,
    limits: &DecodeLimits,
) -> Result<Texture, TextureError> {
    let err = |kind| TextureError::new(name, kind);
    let corrupt = |e: image::ImageError| match e {
        image::ImageError::Unsupported(u) => err(TextureErrorKind::Unsupported(format!(
            "{} feature not supported: {u}",
            format.name()
        ))),
        image::ImageError::Limits(l) => err(TextureErrorKind::Unsupported(format!(
            "the {} decoder needs more memory than twice the budget of {} bytes: {l}",
            format.name(),
            limits.max_bytes
        ))),
        other => err(TextureErrorKind::Corrupt {
            format: format.name(),
            detail: other.to_string(),
        }),
    };
    let mut reader = ImageReader::with_format(Cursor::new(bytes), format.image_format());
    let mut image_limits = image::Limits::no_limits();
    image_limits.max_alloc = Some(limits.max_bytes.saturating_mul(2).max(1 << 16));
    reader.limits(image_limits);
    let decoder = reader.into_decoder().map_err(corrupt)?;

    let (width, height) = decoder.dimensions();
    let max = Texture::MAX_SIDE;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(err(TextureErrorKind::BadSize { width, height, max }));
    }
    let color = decoder.color_type();
    let bytes_per_channel = color.bytes_per_pixel() / color.channel_count();
    let stored_channel = if bytes_per_channel == 1 { 1 } else { 2 };
    let stored = width as u64 * height as u64 * 4 * stored_channel;
    if stored > limits.max_bytes {
        return Err(err(TextureErrorKind::OverBudget {
            width,
            height,
            bytes: stored,
            budget: limits.max_bytes,
        }));
    }
    if bytes_per_channel > 2 {
        return Err(err(TextureErrorKind::Unsupported(format!(
            "{} with floating-point texels ({color:?})",
            format.name()
        ))));
    }
    if format == ImageKind::Jpeg {
        check_jpeg_end(bytes).map_err(|detail| {
            err(TextureErrorKind::Corrupt {
                format: "JPEG",
                detail,
            })
        })?;
    }
    let image = DynamicImage::from_decoder(decoder).map_err(corrupt)?;
    if bytes_per_channel == 1 {
        Texture::from_rgba8(name, width, height, image.into_rgba8().into_raw())
    } else {
        Texture::from_rgba16(name, width, height, image.into_rgba16().into_raw())
    }
}

/// A JPEG must hold an end-of-image marker after its first scan: the
/// markers are walked by their lengths up to the first start-of-scan
/// (skipping APPn segments, which may hold thumbnails with their own
/// markers), then entropy-coded data (where 0xFF is always followed by 0
/// or a marker) is searched for 0xFFD9.
fn check_jpeg_end(bytes: &[u8]) -> Result<(), String> {
    let mut at = 2; // after SOI
    loop {
        // Fill bytes (0xFF runs) may precede a marker.
        while bytes.get(at) == Some(&0xFF) && bytes.get(at + 1) == Some(&0xFF) {
            at += 1;
        }
        match (bytes.get(at), bytes.get(at + 1)) {
            (Some(0xFF), Some(&m)) => {
                let len = match (bytes.get(at + 2), bytes.get(at + 3)) {
                    (Some(&hi), Some(&lo)) => u16::from_be_bytes([hi, lo]) as usize,
                    _ => return Err("truncated inside a marker segment".into()),
                };
                at += 2 + len;
                if m == 0xDA {
                    break;
                }
                if m == 0xD9 {
                    return Err("end-of-image marker before any scan".into());
                }
            }
            _ => return Err(format!("no marker at byte {at} before the first scan")),
        }
    }
    let scan = bytes.get(at..).unwrap_or(&[]);
    if scan.windows(2).any(|w| w == [0xFF, 0xD9]) {
        Ok(())
    } else {
        Err("the file ends before its end-of-image marker (truncated)".into())
    }
}

fn ktx2_refusal(bytes: &[u8]) -> String {
    let what = match ktx2::Reader::new(bytes) {
        Ok(r) => {
            let h = r.header();
            let model = match r.color_model() {
                Some(m) => format!("{m:?}"),
                None => "unknown colour model".into(),
            };
            let scheme = match h.supercompression_scheme {
                Some(s) => format!("{s:?}"),
                None => "no supercompression".into(),
            };
            format!("{}×{} {model}, {scheme}", h.pixel_width, h.pixel_height)
        }
        Err(e) => format!("unreadable KTX2 header: {e}"),
    };
    format!(
        "KTX2 image ({what}) needs KHR_texture_basisu, which glint does not support: \
         Basis ETC1S/BasisLZ cannot be transcoded with the available crates and UASTC is not \
         implemented; use the texture's PNG/JPEG fallback source or convert the image"
    )
}

fn unknown_format(bytes: &[u8], mime_type: Option<&str>) -> String {
    let what = if bytes.is_empty() {
        "empty image data".to_string()
    } else {
        match image::guess_format(bytes) {
            Ok(f) => format!("a {f:?} image"),
            Err(_) => "not a recognised image format".to_string(),
        }
    };
    let declared = mime_type.map_or(String::new(), |m| format!(" (mimeType \"{m}\")"));
    format!("{what}{declared}: glint decodes PNG, JPEG and WebP only")
}
