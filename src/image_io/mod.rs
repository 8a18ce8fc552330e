//! Writing and reading images: PNG as docs/conventions.md ("Output
//! encoding") says (no gamma unless asked), OpenEXR with linear float RGB
//! and optional AOV channels. The format follows the file's extension.
//!
//! Writing: every file is written to a temporary file in the target folder
//! and renamed ([`crate::output`]), so a failed or interrupted write never
//! leaves a partial image and never destroys an existing one;
//! [`check_output`] refuses what cannot be written (AOVs in a PNG, a bad
//! name) before the work. A region is written with its place in the whole
//! image: an EXR's data and display windows, a PNG's `glint:region` text
//! chunk ([`png`]).
//!
//! Reading ([`read`], [`read_header`]): the file is opened by
//! [`crate::input::open`] (a regular file, its size bounded), its magic
//! bytes are checked, then its header alone is read and its sizes checked
//! against the limits and the memory available before a pixel is decoded.
//!
//! Header text (the EXR `glint` attribute, the PNG chunk) is UTF-8, so a
//! scene path in any script is recorded as it is; newlines in a value are
//! written as spaces.

mod exr_file;
mod png_file;

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use crate::error::{Error, Result};
use crate::film::Image;
use crate::input;
use crate::limits::{MAX_IMAGE_FILE_BYTES, MAX_PIXELS, MAX_SIDE, check_memory};
use crate::output::OutputFile;
pub use png_file::REGION_KEYWORD;

/// Output file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// 8-bit RGB PNG.
    Png,
    /// OpenEXR, 32-bit float.
    Exr,
}

impl Format {
    /// The format named by `path`'s extension.
    pub fn of(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("exr") => Ok(Format::Exr),
            _ => Err(Error::Invalid(format!(
                "{}: cannot tell the image format: the file name must end in .png or .exr",
                path.display()
            ))),
        }
    }
}

/// Which AOVs go into an EXR.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AovSet {
    /// `Z`: eye-space depth.
    pub depth: bool,
    /// `N.X`, `N.Y`, `N.Z`: world-space shading normal.
    pub normal: bool,
    /// `Albedo.R`, `Albedo.G`, `Albedo.B`: diffuse reflectivity.
    pub albedo: bool,
    /// `TriangleID`: the triangle of sample 0 (u32, 4294967295 for none).
    pub triangle: bool,
}

impl AovSet {
    /// True when depth, normal or albedo are wanted (they must be computed).
    pub fn needs_aovs(&self) -> bool {
        self.depth || self.normal || self.albedo
    }

    /// Parses a comma-separated list: `depth`, `normal`, `albedo`, `triangle`.
    pub fn parse(list: &str) -> Result<AovSet, String> {
        let mut set = AovSet::default();
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            match name {
                "depth" | "z" | "Z" => set.depth = true,
                "normal" | "N" => set.normal = true,
                "albedo" => set.albedo = true,
                "triangle" | "id" => set.triangle = true,
                other => {
                    return Err(format!(
                        "unknown AOV \"{other}\" (expected depth, normal, albedo or triangle)"
                    ));
                }
            }
        }
        Ok(set)
    }
}

/// The EXR header attribute that holds glint's settings, one `key=value`
/// per line.
pub const METADATA_ATTRIBUTE: &str = "glint";

/// Render settings as `key=value` pairs, in order.
pub type Settings = Vec<(String, String)>;

/// How to write an image.
#[derive(Debug, Clone, Default)]
pub struct WriteOptions {
    /// PNG: encode with the sRGB curve (off: the plain 8-bit bytes of
    /// docs/conventions.md, "Output encoding").
    pub srgb: bool,
    /// EXR: which AOV channels to add.
    pub aovs: AovSet,
    /// EXR: `key=value` settings for the header's `glint` attribute.
    pub metadata: Settings,
}

/// Checks, before any work, that an image can be written to `path` with
/// `options`: the format by the extension, no AOVs in a PNG. Returns the
/// format.
pub fn check_output(path: &Path, options: &WriteOptions) -> Result<Format> {
    let format = Format::of(path)?;
    if format == Format::Png && (options.aovs.needs_aovs() || options.aovs.triangle) {
        return Err(Error::Invalid(format!(
            "{}: AOVs need an .exr output; a PNG holds only the colour",
            path.display()
        )));
    }
    Ok(format)
}

/// Writes `image` to `path` in the format its extension names.
pub fn write(path: &Path, image: &Image, options: &WriteOptions) -> Result<()> {
    check_output(path, options)?;
    write_to(OutputFile::create(path)?, image, options)
}

/// Writes `image` into an output made beforehand ([`OutputFile::create`],
/// after [`check_output`]).
pub fn write_to(out: OutputFile, image: &Image, options: &WriteOptions) -> Result<()> {
    let format = check_output(out.target(), options)?;
    out.commit(|file| match format {
        Format::Png => png_file::write(file, image, options),
        Format::Exr => exr_file::write(file, image, options),
    })
}

/// Runs `fill` on a temporary file beside `path`, then renames it over
/// `path`. On any failure the temporary file is removed and `path` is
/// untouched. A missing folder is created.
pub fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::result::Result<(), String>,
) -> Result<()> {
    OutputFile::create(path)?.commit(fill)
}

/// The settings as header text: `key=value` lines, newlines in values
/// written as spaces.
pub fn settings_text(settings: &Settings) -> String {
    let lines: Vec<String> = settings
        .iter()
        .map(|(k, v)| format!("{k}={}", v.replace(['\n', '\r'], " ")))
        .collect();
    lines.join("\n")
}

/// The `key=value` lines of header text.
pub fn parse_settings(text: &str) -> Settings {
    text.lines()
        .filter_map(|l| l.split_once('='))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// An image read back from disk, with its header's text attributes.
#[derive(Debug, Clone)]
pub struct ReadImage {
    /// The pixels (PNG values are byte / 255).
    pub image: Image,
    /// The settings of the EXR header's `glint` attribute or the PNG's
    /// `glint:region` chunk (empty when there is none).
    pub metadata: Settings,
    /// Which AOV channels the file holds.
    pub channels: AovSet,
    /// The file's format.
    pub format: Format,
}

/// What an image file's header says, read before any pixel is decoded.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// The file's format.
    pub format: Format,
    /// Width of the whole image (EXR display window; PNG region chunk, or
    /// the PNG's own width).
    pub width: u32,
    /// Height of the whole image.
    pub height: u32,
    /// The pixels the file holds, in whole-image coordinates.
    pub region: crate::film::Region,
    /// The settings of the header (see [`ReadImage::metadata`]).
    pub metadata: Settings,
    /// Which AOV channels the file holds.
    pub channels: AovSet,
    /// A PNG carries a `glint:region` chunk (always true for an EXR,
    /// whose windows say where its pixels belong).
    pub placed: bool,
    /// Bytes per pixel of the decoded channels as the decoder holds them.
    pub decoded_bytes_per_pixel: u64,
}

impl Header {
    /// Memory needed to read this file into an [`Image`]: the decoder's
    /// buffers, the image and a copy in flight.
    pub fn read_bytes(&self) -> u64 {
        let px = self.region.pixel_count() as u64;
        let aov = if self.channels.needs_aovs() { 28 } else { 0 };
        px * (self.decoded_bytes_per_pixel + 2 * (16 + aov))
    }
}

/// Refuses image sizes over the limits: each side at most [`MAX_SIDE`],
/// at most [`MAX_PIXELS`] in all.
fn check_size(path: &Path, what: &str, w: u64, h: u64) -> Result<()> {
    if w == 0 || h == 0 || w > MAX_SIDE as u64 || h > MAX_SIDE as u64 || w * h > MAX_PIXELS {
        return Err(Error::input(
            path,
            None,
            "",
            format!(
                "the {what} is {w}×{h} pixels: glint reads images of 1..={MAX_SIDE} pixels a side and at most {MAX_PIXELS} (2^28) in all"
            ),
        ));
    }
    Ok(())
}

/// The magic bytes of the two formats.
const PNG_MAGIC: &[u8] = b"\x89PNG\r\n\x1a\n";
const EXR_MAGIC: &[u8] = &[0x76, 0x2f, 0x31, 0x01];

/// Opens an image file and checks its magic against its extension.
fn open_image(path: &Path) -> Result<(Format, input::Opened)> {
    let format = Format::of(path)?;
    let opened = input::open(path, MAX_IMAGE_FILE_BYTES, "image")?;
    let head = input::head(&opened, 8).map_err(|e| Error::io(path, "cannot read the image", e))?;
    let (magic, name) = match format {
        Format::Png => (PNG_MAGIC, "PNG"),
        Format::Exr => (EXR_MAGIC, "OpenEXR"),
    };
    if !head.starts_with(magic) {
        let other = if head.starts_with(PNG_MAGIC) {
            " (it is a PNG)"
        } else if head.starts_with(EXR_MAGIC) {
            " (it is an OpenEXR file)"
        } else {
            ""
        };
        return Err(Error::input(
            path,
            None,
            "",
            format!("not a {name} file: its first bytes are not the {name} signature{other}"),
        ));
    }
    Ok((format, opened))
}

/// Reads only the header of a PNG or EXR file: sizes, region, settings,
/// channels (checked against the limits).
pub fn read_header(path: &Path) -> Result<Header> {
    let (format, opened) = open_image(path)?;
    match format {
        Format::Png => png_file::header(path, &opened.file),
        Format::Exr => exr_file::header(path, &opened.file),
    }
}

/// Reads a PNG or EXR written by glint (or any RGB PNG / EXR): the header
/// first, its sizes checked against the limits and the memory available,
/// then the pixels.
pub fn read(path: &Path) -> Result<ReadImage> {
    let (format, opened) = open_image(path)?;
    let header = match format {
        Format::Png => png_file::header(path, &opened.file)?,
        Format::Exr => exr_file::header(path, &opened.file)?,
    };
    check_memory(header.read_bytes(), "reading the image")
        .map_err(|m| Error::input(path, None, "", m))?;
    match format {
        Format::Png => png_file::read(path, opened.file, header),
        Format::Exr => exr_file::read(path, opened.file, header),
    }
}
