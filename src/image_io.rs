//! Writing and reading images: PNG as docs/conventions.md ("Output
//! encoding") says (no gamma unless asked),
//! OpenEXR with linear float RGB and optional AOV channels. The format
//! follows the file's extension. Every file is written to a temporary file
//! in the target folder and renamed, so a failed or interrupted write never
//! leaves a partial image and never destroys an existing one.

use std::collections::HashMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use exr::prelude::{self as x, AttributeValue, ReadChannels, ReadLayers, SmallVec, Text};
use glam::Vec3;

use crate::error::{Error, Result};
use crate::film::{Aovs, Image, Region};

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

/// Writes `image` to `path` in the format its extension names.
pub fn write(path: &Path, image: &Image, options: &WriteOptions) -> Result<()> {
    let format = Format::of(path)?;
    if format == Format::Png && (options.aovs.needs_aovs() || options.aovs.triangle) {
        return Err(Error::Invalid(format!(
            "{}: AOVs need an .exr output; a PNG holds only the colour",
            path.display()
        )));
    }
    write_atomically(path, |file| match format {
        Format::Png => write_png(file, image, options.srgb),
        Format::Exr => write_exr(file, image, options),
    })
}

static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Runs `fill` on a temporary file beside `path`, then renames it over
/// `path`. On any failure the temporary file is removed and `path` is
/// untouched. A missing folder is created.
pub fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> std::result::Result<(), String>,
) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if path.is_dir() {
        return Err(Error::Invalid(format!(
            "{}: is a folder, not an image file name",
            path.display()
        )));
    }
    std::fs::create_dir_all(&dir)
        .map_err(|e| Error::io(&dir, "cannot create the output folder", e))?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "image".into());
    let tmp = dir.join(format!(
        ".{name}.{}-{}.tmp",
        std::process::id(),
        TEMP_COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let result = (|| {
        let file =
            File::create(&tmp).map_err(|e| Error::io(&tmp, "cannot create a temporary file", e))?;
        let mut w = BufWriter::new(file);
        fill(&mut w).map_err(|m| Error::Invalid(format!("{}: {m}", path.display())))?;
        let file = w
            .into_inner()
            .map_err(|e| Error::io(&tmp, "cannot write", e.into_error()))?;
        file.sync_all()
            .map_err(|e| Error::io(&tmp, "cannot write", e))?;
        std::fs::rename(&tmp, path)
            .map_err(|e| Error::io(path, "cannot move the finished file into place", e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

fn write_png(
    w: &mut BufWriter<File>,
    image: &Image,
    srgb: bool,
) -> std::result::Result<(), String> {
    use image::ImageEncoder;
    let bytes = image.to_rgb8(srgb);
    image::codecs::png::PngEncoder::new(w)
        .write_image(
            &bytes,
            image.region.width(),
            image.region.height(),
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| format!("PNG encoding failed: {e}"))?;
    Ok(())
}

fn f32_channel(name: &str, values: Vec<f32>) -> x::AnyChannel<x::FlatSamples> {
    x::AnyChannel::new(name, x::FlatSamples::F32(values))
}

fn write_exr(
    w: &mut BufWriter<File>,
    image: &Image,
    options: &WriteOptions,
) -> std::result::Result<(), String> {
    let r = image.region;
    let rgb = &image.rgb;
    let comp = |f: fn(&Vec3) -> f32, v: &[Vec3]| v.iter().map(f).collect::<Vec<f32>>();
    let mut list: SmallVec<[x::AnyChannel<x::FlatSamples>; 4]> = SmallVec::new();
    list.push(f32_channel("R", comp(|c| c.x, rgb)));
    list.push(f32_channel("G", comp(|c| c.y, rgb)));
    list.push(f32_channel("B", comp(|c| c.z, rgb)));
    let a = &options.aovs;
    if a.needs_aovs() {
        let Some(aov) = image.aovs.as_ref() else {
            return Err("the render has no AOVs (render with them enabled)".into());
        };
        if a.depth {
            list.push(f32_channel("Z", aov.depth.clone()));
        }
        if a.normal {
            list.push(f32_channel("N.X", comp(|c| c.x, &aov.normal)));
            list.push(f32_channel("N.Y", comp(|c| c.y, &aov.normal)));
            list.push(f32_channel("N.Z", comp(|c| c.z, &aov.normal)));
        }
        if a.albedo {
            list.push(f32_channel("Albedo.R", comp(|c| c.x, &aov.albedo)));
            list.push(f32_channel("Albedo.G", comp(|c| c.y, &aov.albedo)));
            list.push(f32_channel("Albedo.B", comp(|c| c.z, &aov.albedo)));
        }
    }
    if a.triangle {
        list.push(x::AnyChannel::new(
            "TriangleID",
            x::FlatSamples::U32(image.triangle.clone()),
        ));
    }
    let mut attrs = x::LayerAttributes {
        layer_position: x::Vec2(r.x0 as i32, r.y0 as i32),
        software_name: Some(Text::from("glint")),
        ..x::LayerAttributes::default()
    };
    // One attribute holds every setting: exr writes its attribute map in
    // hash order, so several attributes would change order between runs.
    let mut other = HashMap::new();
    if !options.metadata.is_empty() {
        let text: Vec<String> = options
            .metadata
            .iter()
            .map(|(k, v)| format!("{k}={}", v.replace('\n', " ")))
            .collect();
        let text = text.join("\n");
        let val = Text::new_or_none(&text)
            .ok_or_else(|| format!("metadata {text:?} is not plain text"))?;
        other.insert(Text::from(METADATA_ATTRIBUTE), AttributeValue::Text(val));
    }
    attrs.other = other;
    let layer = x::Layer::new(
        (r.width() as usize, r.height() as usize),
        attrs,
        // Increasing line order: chunks are written in order, so the bytes
        // do not depend on which compression thread finishes first.
        x::Encoding {
            line_order: x::LineOrder::Increasing,
            ..x::Encoding::SMALL_LOSSLESS
        },
        x::AnyChannels::sort(list),
    );
    let display = x::IntegerBounds::new((0, 0), (image.width as usize, image.height as usize));
    let img = x::Image::new(x::ImageAttributes::new(display), layer);
    use x::WritableImage;
    let mut cursor = std::io::Cursor::new(Vec::new());
    img.write()
        .to_buffered(&mut cursor)
        .map_err(|e| format!("EXR encoding failed: {e}"))?;
    w.write_all(cursor.get_ref())
        .map_err(|e| format!("write failed: {e}"))
}

/// An image read back from disk, with its header's text attributes.
#[derive(Debug, Clone)]
pub struct ReadImage {
    /// The pixels (PNG values are byte / 255).
    pub image: Image,
    /// The settings of the EXR header's `glint` attribute (empty for PNG).
    pub metadata: Settings,
    /// Which AOV channels the file holds.
    pub channels: AovSet,
}

/// Reads a PNG or EXR written by glint (or any RGB PNG / EXR).
pub fn read(path: &Path) -> Result<ReadImage> {
    match Format::of(path)? {
        Format::Png => read_png(path),
        Format::Exr => read_exr(path),
    }
}

fn read_png(path: &Path) -> Result<ReadImage> {
    let img = image::open(path)
        .map_err(|e| Error::input(path, None, "", format!("cannot read the PNG: {e}")))?
        .to_rgb8();
    let (w, h) = img.dimensions();
    let mut out = Image::new(w, h, Region::full(w, h), Vec3::ZERO, false);
    for (p, px) in out.rgb.iter_mut().zip(img.pixels()) {
        *p = Vec3::new(px[0] as f32, px[1] as f32, px[2] as f32) / 255.0;
    }
    Ok(ReadImage {
        image: out,
        metadata: Vec::new(),
        channels: AovSet::default(),
    })
}

fn read_exr(path: &Path) -> Result<ReadImage> {
    let bad = |m: String| Error::input(path, None, "", m);
    let img = x::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| bad(format!("cannot read the EXR: {e}")))?;
    let disp = img.attributes.display_window;
    let layer = &img.layer_data;
    let pos = layer.attributes.layer_position;
    let size = layer.size;
    let (dx, dy) = (disp.position.x(), disp.position.y());
    let x0 = pos.x() - dx;
    let y0 = pos.y() - dy;
    if x0 < 0 || y0 < 0 {
        return Err(bad(
            "the data window starts outside the display window".into()
        ));
    }
    let region = Region {
        x0: x0 as u32,
        x1: x0 as u32 + size.x() as u32,
        y0: y0 as u32,
        y1: y0 as u32 + size.y() as u32,
    };
    let (w, h) = (disp.size.x() as u32, disp.size.y() as u32);
    if !region.fits(w, h) {
        return Err(bad("the data window lies outside the display window".into()));
    }
    let find = |name: &str| {
        layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == name)
            .map(|c| c.sample_data.values_as_f32().collect::<Vec<f32>>())
    };
    let (Some(r), Some(g), Some(b)) = (find("R"), find("G"), find("B")) else {
        return Err(bad("the EXR has no R, G and B channels".into()));
    };
    let mut out = Image::new(w, h, region, Vec3::ZERO, false);
    for (i, p) in out.rgb.iter_mut().enumerate() {
        *p = Vec3::new(r[i], g[i], b[i]);
    }
    let mut channels = AovSet::default();
    let ids = layer
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == "TriangleID");
    if let Some(x::FlatSamples::U32(ids)) = ids.map(|c| &c.sample_data) {
        out.triangle = ids.clone();
        channels.triangle = true;
    }
    let z = find("Z");
    let n = (find("N.X"), find("N.Y"), find("N.Z"));
    let al = (find("Albedo.R"), find("Albedo.G"), find("Albedo.B"));
    channels.depth = z.is_some();
    channels.normal = n.0.is_some() && n.1.is_some() && n.2.is_some();
    channels.albedo = al.0.is_some() && al.1.is_some() && al.2.is_some();
    if z.is_some() || n.0.is_some() || al.0.is_some() {
        let count = region.pixel_count();
        type Xyz = (Option<Vec<f32>>, Option<Vec<f32>>, Option<Vec<f32>>);
        let v3 = |t: Xyz| match t {
            (Some(a), Some(b), Some(c)) => {
                (0..count).map(|i| Vec3::new(a[i], b[i], c[i])).collect()
            }
            _ => vec![Vec3::ZERO; count],
        };
        out.aovs = Some(Aovs {
            depth: z.unwrap_or_else(|| vec![f32::INFINITY; count]),
            normal: v3(n),
            albedo: v3(al),
        });
    }
    let metadata = match layer.attributes.other.get(&Text::from(METADATA_ATTRIBUTE)) {
        Some(AttributeValue::Text(t)) => t
            .to_string()
            .lines()
            .filter_map(|l| l.split_once('='))
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect(),
        _ => Vec::new(),
    };
    Ok(ReadImage {
        image: out,
        metadata,
        channels,
    })
}
