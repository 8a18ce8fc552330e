//! glTF textures: a material's texture references ([`TextureRef`], with
//! the sampler and KHR_texture_transform), the image each texture shows
//! (EXT_texture_webp preferred, KHR_texture_basisu refused by name unless
//! the texture has a plain `source` too), and the image bytes (a
//! bufferView, a `data:` URI, or a file under the folder rules of
//! buffers), decoded into the scene's [`TextureTable`].
//!
//! Loading runs in two passes: before the buffers are read, every texture
//! reference is parsed with the glTF *texture* index in
//! [`TextureRef::texture`], and the images they show are found (so that
//! their bufferViews are loaded); after, each image is decoded once and
//! the references are re-pointed at the table ([`decode_images`]).
//!
//! What glTF lets a renderer ignore is ignored with a warning (minFilter:
//! not used by either filter mode; KHR_texture_basisu where a plain
//! source exists); what would make a texture wrong or missing is an error
//! naming the file and item (a texture, image or sampler index out of
//! range, found by validation or here; a texture without any image glint
//! decodes; an image without data; a broken KHR_texture_transform).

use std::borrow::Cow;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::Path;

use glam::Vec2;
use gltf::json;
use gltf::json::validation::Checked;
use serde_json::{Map, Value};

use super::Cx;
use super::accessor::{self, Buffers};
use super::container;
use super::uri::{self, Reach, Source};
use crate::error::Result;
use crate::limits::MAX_TEXTURE_FILE_BYTES;
use crate::scene::material_inputs::{Slot, TextureId, TextureRef};
use crate::scene::texture_table::{ImageKey, TextureTable};
use crate::texture::{ColorSpace, MagFilter, Sampler, TextureTransform, Wrap};

const TRANSFORM: &str = "KHR_texture_transform";
const WEBP: &str = "EXT_texture_webp";
const BASISU: &str = "KHR_texture_basisu";
/// Texture extensions whose images glint cannot decode.
const UNDECODED: &[&str] = &[BASISU, "EXT_texture_avif", "MSFT_texture_dds"];

/// One texture reference of a material, as the JSON has it.
pub(super) struct InfoRef<'a> {
    pub slot: Slot,
    /// `materials[0].pbrMetallicRoughness.baseColorTexture`.
    pub item: String,
    pub index: usize,
    pub tex_coord: u32,
    pub extensions: Option<&'a Map<String, Value>>,
}

/// Every texture reference of `materials[m]`.
pub(super) fn infos(root: &json::Root, m: usize) -> Vec<InfoRef<'_>> {
    let mat = &root.materials[m];
    let at = |path: &str| format!("materials[{m}].{path}");
    fn info(
        slot: Slot,
        item: String,
        i: &Option<json::texture::Info>,
    ) -> Option<(Slot, String, &json::texture::Info)> {
        i.as_ref().map(|i| (slot, item, i))
    }
    let pbr = &mat.pbr_metallic_roughness;
    let mut plain = vec![
        info(
            Slot::BaseColor,
            at("pbrMetallicRoughness.baseColorTexture"),
            &pbr.base_color_texture,
        ),
        info(
            Slot::MetallicRoughness,
            at("pbrMetallicRoughness.metallicRoughnessTexture"),
            &pbr.metallic_roughness_texture,
        ),
        info(Slot::Emissive, at("emissiveTexture"), &mat.emissive_texture),
    ];
    if let Some(s) = mat.extensions.as_ref().and_then(|e| e.specular.as_ref()) {
        plain.push(info(
            Slot::Specular,
            at("extensions.KHR_materials_specular.specularTexture"),
            &s.specular_texture,
        ));
        plain.push(info(
            Slot::SpecularColor,
            at("extensions.KHR_materials_specular.specularColorTexture"),
            &s.specular_color_texture,
        ));
    }
    let mut out: Vec<InfoRef> = plain
        .into_iter()
        .flatten()
        .map(|(slot, item, i)| InfoRef {
            slot,
            item,
            index: i.index.value(),
            tex_coord: i.tex_coord,
            extensions: i.extensions.as_ref().map(|e| &e.others),
        })
        .collect();
    if let Some(n) = &mat.normal_texture {
        out.push(InfoRef {
            slot: Slot::Normal,
            item: at("normalTexture"),
            index: n.index.value(),
            tex_coord: n.tex_coord,
            extensions: n.extensions.as_ref().map(|e| &e.others),
        });
    }
    if let Some(o) = &mat.occlusion_texture {
        out.push(InfoRef {
            slot: Slot::Occlusion,
            item: at("occlusionTexture"),
            index: o.index.value(),
            tex_coord: o.tex_coord,
            extensions: o.extensions.as_ref().map(|e| &e.others),
        });
    }
    out
}

/// The reference `info` names, with the glTF texture index in `texture`.
pub(super) fn reference(cx: &Cx, root: &json::Root, info: &InfoRef) -> Result<TextureRef> {
    let (transform, set) = match info.extensions.and_then(|e| e.get(TRANSFORM)) {
        Some(v) => read_transform(cx, &format!("{}.extensions.{TRANSFORM}", info.item), v)?,
        None => (TextureTransform::default(), None),
    };
    Ok(TextureRef {
        texture: info.index,
        tex_coord: set.unwrap_or(info.tex_coord),
        sampler: sampler_of(root, info.index),
        transform,
    })
}

/// The sampler of `textures[t]` (glTF's defaults: REPEAT, LINEAR).
fn sampler_of(root: &json::Root, t: usize) -> Sampler {
    let Some(s) = root.textures[t].sampler.map(|s| &root.samplers[s.value()]) else {
        return Sampler::default();
    };
    let wrap = |w: &Checked<json::texture::WrappingMode>| match w {
        Checked::Valid(w) => Wrap::from_gl(w.as_gl_enum()).unwrap_or_default(),
        Checked::Invalid => Wrap::default(), // refused by validation
    };
    let mag = match &s.mag_filter {
        Some(Checked::Valid(m)) => MagFilter::from_gl(m.as_gl_enum()).unwrap_or_default(),
        _ => MagFilter::default(),
    };
    Sampler {
        wrap_s: wrap(&s.wrap_s),
        wrap_t: wrap(&s.wrap_t),
        mag_filter: mag,
    }
}

/// KHR_texture_transform's `offset`, `rotation`, `scale` and `texCoord`.
fn read_transform(cx: &Cx, at: &str, v: &Value) -> Result<(TextureTransform, Option<u32>)> {
    let Some(map) = v.as_object() else {
        return Err(cx.err(at, format!("expected an object, found {v}")));
    };
    let pair = |key: &str, default: Vec2| -> Result<Vec2> {
        let Some(v) = map.get(key) else {
            return Ok(default);
        };
        let n: Option<Vec<f32>> = v
            .as_array()
            .filter(|a| a.len() == 2)
            .and_then(|a| a.iter().map(|x| x.as_f64().map(|f| f as f32)).collect());
        match n {
            Some(n) if n.iter().all(|x| x.is_finite()) => Ok(Vec2::new(n[0], n[1])),
            _ => Err(cx.err(
                format!("{at}.{key}"),
                format!("expected an array of 2 finite numbers, found {v}"),
            )),
        }
    };
    let offset = pair("offset", Vec2::ZERO)?;
    let scale = pair("scale", Vec2::ONE)?;
    let rotation = match map.get("rotation") {
        None => 0.0,
        Some(v) => match v.as_f64().map(|f| f as f32) {
            Some(r) if r.is_finite() => r,
            _ => {
                return Err(cx.err(
                    format!("{at}.rotation"),
                    format!("expected a finite number, found {v}"),
                ));
            }
        },
    };
    let set = match map.get("texCoord") {
        None => None,
        Some(v) => match v.as_u64() {
            Some(n) if n <= u32::MAX as u64 => Some(n as u32),
            _ => {
                return Err(cx.err(
                    format!("{at}.texCoord"),
                    format!("expected a TEXCOORD set number, found {v}"),
                ));
            }
        },
    };
    Ok((TextureTransform::new(offset, rotation, scale), set))
}

/// The image `textures[t]` shows: its EXT_texture_webp source, else its
/// `source`; a texture whose only image is KTX2 (KHR_texture_basisu),
/// AVIF or DDS is refused by the extension's name. `warn_fallback` is set
/// when such an extension was passed over for the plain source.
pub(super) fn source_of(
    cx: &Cx,
    root: &json::Root,
    t: usize,
    warn_fallback: &mut BTreeSet<&'static str>,
) -> Result<usize> {
    let tex = &root.textures[t];
    let item = format!("textures[{t}]");
    let ext = tex.extensions.as_ref().map(|e| &e.others);
    let ext_source = |name: &str| -> Result<Option<usize>> {
        let Some(v) = ext.and_then(|o| o.get(name)) else {
            return Ok(None);
        };
        let at = format!("{item}.extensions.{name}.source");
        match v.get("source").map(|s| (s, s.as_u64())) {
            Some((_, Some(i))) if (i as usize) < root.images.len() => Ok(Some(i as usize)),
            Some((_, Some(i))) => Err(cx.err(
                at,
                format!(
                    "refers to images[{i}], but the model has {} images",
                    root.images.len()
                ),
            )),
            Some((s, None)) => Err(cx.err(at, format!("{s} is not an image index"))),
            None => Err(cx.err(at, "is missing")),
        }
    };
    if let Some(i) = ext_source(WEBP)? {
        return Ok(i);
    }
    let plain = (tex.source.value() != u32::MAX as usize).then(|| tex.source.value());
    for &name in UNDECODED {
        if ext.is_some_and(|o| o.contains_key(name)) {
            ext_source(name)?;
            if plain.is_none() {
                let why = if name == BASISU {
                    "glint cannot transcode KTX2/Basis Universal images"
                } else {
                    "glint decodes PNG, JPEG and WebP only"
                };
                return Err(cx.err(
                    item,
                    format!(
                        "its only image is a {name} one and {why}; re-export the model with PNG or JPEG textures (or a fallback source)"
                    ),
                ));
            }
            warn_fallback.insert(name);
        }
    }
    plain.ok_or_else(|| cx.err(item, "has no image (no source)"))
}

/// The bufferView image `i` is stored in, if any.
pub(super) fn image_view(root: &json::Root, i: usize) -> Option<usize> {
    root.images[i].buffer_view.map(|v| v.value())
}

/// The glTF images the used materials' references show, each with the
/// colour spaces it is read in, and the source image of each texture.
#[derive(Default)]
pub(super) struct Plan {
    /// glTF image index -> the colour spaces it is read in.
    pub images: BTreeMap<usize, Vec<ColorSpace>>,
    /// glTF texture index -> its image.
    pub sources: HashMap<usize, usize>,
}

impl Plan {
    /// Records that texture `t`, showing image `image`, is read in `space`.
    pub fn add(&mut self, t: usize, image: usize, space: ColorSpace) {
        self.sources.insert(t, image);
        let spaces = self.images.entry(image).or_default();
        if !spaces.contains(&space) {
            spaces.push(space);
        }
    }
}

/// Decodes every image of `plan` into `table`, returning the table id of
/// each glTF texture index.
pub(super) fn decode_images(
    cx: &mut Cx,
    root: &json::Root,
    buffers: &Buffers,
    plan: &Plan,
    table: &mut TextureTable,
    allow_outside: bool,
) -> Result<HashMap<usize, TextureId>> {
    let mut ids = HashMap::new();
    for (&i, spaces) in &plan.images {
        let item = image_item(root, i);
        let img = &root.images[i];
        let key = match &img.uri {
            Some(u) if !u.trim_start().to_ascii_lowercase().starts_with("data:") => {
                let dir = cx.file.parent().unwrap_or(Path::new("."));
                match uri::resolve(u, dir) {
                    Ok((Source::File(p), _)) => ImageKey::file(&p),
                    _ => ImageKey::embedded(cx.file, i),
                }
            }
            _ => ImageKey::embedded(cx.file, i),
        };
        let name = format!("{}: {item}", cx.file.display());
        let mime = img.mime_type.as_ref().map(|m| m.0.as_str());
        for &space in spaces {
            let mut unread = None;
            let added = table
                .get_or_decode(key.clone(), &name, mime, space, || {
                    image_bytes(cx, root, buffers, i, allow_outside).map_err(|e| {
                        let m = e.to_string();
                        unread = Some(e);
                        m
                    })
                })
                .map_err(|m| unread.take().unwrap_or_else(|| cx.err(&item, m)))?;
            if let Some(w) = added.warning {
                cx.warnings.push(w);
            }
            ids.insert(i, added.id);
        }
    }
    Ok(plan
        .sources
        .iter()
        .map(|(&t, image)| (t, ids[image]))
        .collect())
}

/// `images[3]`, with the image's name when it has one.
fn image_item(root: &json::Root, i: usize) -> String {
    match &root.images[i].name {
        Some(n) => format!("images[{i}] (\"{n}\")"),
        None => format!("images[{i}]"),
    }
}

/// The encoded bytes of image `i`: its bufferView, `data:` URI or file.
fn image_bytes<'b>(
    cx: &Cx,
    root: &json::Root,
    buffers: &'b Buffers,
    i: usize,
    allow_outside: bool,
) -> Result<Cow<'b, [u8]>> {
    let item = image_item(root, i);
    let img = &root.images[i];
    match (&img.uri, img.buffer_view) {
        (Some(_), Some(_)) => Err(cx.err(
            item,
            "has both a uri and a bufferView (glTF allows one of them)",
        )),
        (None, None) => Err(cx.err(item, "has neither a uri nor a bufferView")),
        (None, Some(v)) => Ok(Cow::Borrowed(accessor::view_bytes(
            cx,
            root,
            buffers,
            v.value(),
        )?)),
        (Some(u), None) => {
            let dir = cx.file.parent().unwrap_or(Path::new("."));
            let shown = container::shorten(u);
            let (source, reach) =
                uri::resolve(u, dir).map_err(|m| cx.err(&item, format!("URI \"{shown}\": {m}")))?;
            if let (Reach::Outside(why), false) = (&reach, allow_outside) {
                return Err(cx.err(
                    &item,
                    format!(
                        "URI \"{shown}\" is {why}: glint reads only files inside the model's folder unless given --allow-outside-files"
                    ),
                ));
            }
            match source {
                Source::Data(d) => Ok(Cow::Owned(d)),
                Source::File(path) => {
                    if !allow_outside {
                        container::check_no_symlink_escape(cx, &item, &shown, dir, &path)?;
                    }
                    crate::scene::read::read_input_file(&path, MAX_TEXTURE_FILE_BYTES, "image file")
                        .map(Cow::Owned)
                        .map_err(|e| cx.err(&item, format!("URI \"{shown}\": {e}")))
                }
            }
        }
    }
}
