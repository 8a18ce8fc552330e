//! OpenEXR: linear f32 RGB, the AOV channels, the data window for a
//! region and the display window for the whole image, and the `glint`
//! attribute with the settings (UTF-8 text).

use std::collections::HashMap;
use std::fs::File;
use std::io::{BufReader, BufWriter, Seek, SeekFrom, Write};
use std::path::Path;

use exr::prelude::{self as x, AttributeValue, ReadChannels, ReadLayers, SmallVec, Text};
use glam::Vec3;

use super::{AovSet, Format, Header, METADATA_ATTRIBUTE, ReadImage, WriteOptions, check_size};
use crate::error::{Error, Result};
use crate::film::{Aovs, Image, Region};

/// Most channels glint reads from one EXR layer.
const MAX_CHANNELS: usize = 64;

fn f32_channel(name: &str, values: Vec<f32>) -> x::AnyChannel<x::FlatSamples> {
    x::AnyChannel::new(name, x::FlatSamples::F32(values))
}

/// Header text as UTF-8 bytes (OpenEXR's strings are bytes; its own
/// library reads them as UTF-8).
fn utf8_text(s: &str) -> Text {
    Text::from_bytes_unchecked(SmallVec::from_slice(s.as_bytes()))
}

/// Header text read back: UTF-8, or Latin-1 as exr writes it.
fn text_string(t: &Text) -> String {
    match std::str::from_utf8(t.bytes()) {
        Ok(s) => s.to_string(),
        Err(_) => t.bytes().iter().map(|&b| b as char).collect(),
    }
}

pub(super) fn write(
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
        if image.triangle.len() != rgb.len() {
            return Err("the render kept no triangle ids (render with them kept)".into());
        }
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
        let text = super::settings_text(&options.metadata);
        other.insert(
            Text::from(METADATA_ATTRIBUTE),
            AttributeValue::Text(utf8_text(&text)),
        );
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

fn bad(path: &Path, m: impl Into<String>) -> Error {
    Error::input(path, None, "", m)
}

fn rewound(path: &Path, file: &File) -> Result<BufReader<File>> {
    let mut f = file
        .try_clone()
        .map_err(|e| Error::io(path, "cannot read the image", e))?;
    f.seek(SeekFrom::Start(0))
        .map_err(|e| Error::io(path, "cannot read the image", e))?;
    Ok(BufReader::new(f))
}

/// The EXR's headers, checked: every layer's data window and the display
/// window within the image limits, the first layer's data window inside
/// the display window, at most [`MAX_CHANNELS`] channels.
pub(super) fn header(path: &Path, file: &File) -> Result<Header> {
    let meta = exr::meta::MetaData::read_from_buffered(rewound(path, file)?, false)
        .map_err(|e| bad(path, format!("cannot read the EXR header: {e}")))?;
    let Some(first) = meta.headers.first() else {
        return Err(bad(path, "the EXR has no layer"));
    };
    for (k, h) in meta.headers.iter().enumerate() {
        let what = if k == 0 {
            "data window".to_string()
        } else {
            format!("data window of layer {k}")
        };
        check_size(
            path,
            &what,
            h.layer_size.x() as u64,
            h.layer_size.y() as u64,
        )?;
        if h.channels.list.len() > MAX_CHANNELS {
            return Err(bad(
                path,
                format!(
                    "layer {k} has {} channels, over glint's limit of {MAX_CHANNELS}",
                    h.channels.list.len()
                ),
            ));
        }
        if h.deep {
            return Err(bad(path, "deep EXR data is not supported"));
        }
    }
    let disp = first.shared_attributes.display_window;
    check_size(
        path,
        "display window",
        disp.size.x() as u64,
        disp.size.y() as u64,
    )?;
    let pos = first.own_attributes.layer_position;
    let x0 = pos.x() as i64 - disp.position.x() as i64;
    let y0 = pos.y() as i64 - disp.position.y() as i64;
    let (w, h) = (disp.size.x() as u32, disp.size.y() as u32);
    let size = first.layer_size;
    if x0 < 0 || y0 < 0 {
        return Err(bad(
            path,
            "the data window starts outside the display window",
        ));
    }
    let region = Region {
        x0: x0 as u32,
        x1: (x0 as u64 + size.x() as u64).min(u32::MAX as u64) as u32,
        y0: y0 as u32,
        y1: (y0 as u64 + size.y() as u64).min(u32::MAX as u64) as u32,
    };
    if x0 > u32::MAX as i64 || y0 > u32::MAX as i64 || !region.fits(w, h) {
        return Err(bad(path, "the data window lies outside the display window"));
    }
    let names: Vec<String> = first
        .channels
        .list
        .iter()
        .map(|c| text_string(&c.name))
        .collect();
    let has = |n: &str| names.iter().any(|c| c == n);
    let channels = AovSet {
        depth: has("Z"),
        normal: has("N.X") && has("N.Y") && has("N.Z"),
        albedo: has("Albedo.R") && has("Albedo.G") && has("Albedo.B"),
        triangle: has("TriangleID"),
    };
    let metadata = match first
        .own_attributes
        .other
        .get(&Text::from(METADATA_ATTRIBUTE))
    {
        Some(AttributeValue::Text(t)) => super::parse_settings(&text_string(t)),
        _ => Vec::new(),
    };
    Ok(Header {
        format: Format::Exr,
        width: w,
        height: h,
        region,
        metadata,
        channels,
        placed: true,
        // The decoded samples, and each channel's f32 copy.
        decoded_bytes_per_pixel: first.channels.bytes_per_pixel as u64
            + 4 * first.channels.list.len() as u64,
    })
}

/// Decodes the pixels of an EXR whose header was read and checked.
pub(super) fn read(path: &Path, file: File, header: Header) -> Result<ReadImage> {
    let img = x::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_buffered(rewound(path, &file)?)
        .map_err(|e| bad(path, format!("cannot read the EXR: {e}")))?;
    let layer = &img.layer_data;
    let region = header.region;
    if (layer.size.x() as u32, layer.size.y() as u32) != (region.width(), region.height()) {
        return Err(bad(
            path,
            "the EXR's first valid layer is not the layer its header describes",
        ));
    }
    let count = region.pixel_count();
    let find = |name: &str| {
        layer
            .channel_data
            .list
            .iter()
            .find(|c| text_string(&c.name) == name)
            .map(|c| c.sample_data.values_as_f32().collect::<Vec<f32>>())
            .filter(|v| v.len() == count)
    };
    let (Some(r), Some(g), Some(b)) = (find("R"), find("G"), find("B")) else {
        return Err(bad(path, "the EXR has no R, G and B channels"));
    };
    let mut out = Image::new(header.width, header.height, region, Vec3::ZERO, false);
    for (i, p) in out.rgb.iter_mut().enumerate() {
        *p = Vec3::new(r[i], g[i], b[i]);
    }
    let mut channels = AovSet::default();
    let ids = layer
        .channel_data
        .list
        .iter()
        .find(|c| text_string(&c.name) == "TriangleID");
    if let Some(x::FlatSamples::U32(ids)) = ids.map(|c| &c.sample_data)
        && ids.len() == count
    {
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
        Some(AttributeValue::Text(t)) => super::parse_settings(&text_string(t)),
        _ => Vec::new(),
    };
    Ok(ReadImage {
        image: out,
        metadata,
        channels,
        format: Format::Exr,
    })
}
