//! The texture keys of a `[materials.NAME]` table (textures.md, "In TOML
//! scenes"): `kd_texture`, `ks_texture`, `normal_texture`, `emissive`,
//! `emissive_texture` and `alpha_cutoff`.
//!
//! ```toml
//! [materials.crate]
//! kd = [1.0, 1.0, 1.0]
//! kd_texture = "textures/checker.png"   # sRGB: Kd = kd·rgb, Ka = ka·rgb, alpha
//! normal_texture = "textures/bumps.png" # linear, tangent space, scale 1
//! ks_texture = "textures/gloss.png"     # linear: Ks = ks·rgb (ks defaults to [1, 1, 1])
//! emissive_texture = "textures/glow.png" # sRGB: E = emissive·rgb (emissive defaults to [1, 1, 1])
//! emissive = [0.5, 0.5, 0.5]            # default [0, 0, 0] without a texture
//! alpha_cutoff = 0.5                    # MASK on kd_texture's alpha, in [0, 1]
//! ```
//!
//! Each texture is a PNG or JPEG file, its path relative to the scene
//! file, read as a regular file of at most
//! [`crate::limits::MAX_TEXTURE_FILE_BYTES`] bytes, sampled on TEXCOORD_0
//! with REPEAT and the render's filter. An image used by two materials, or
//! by one as sRGB and another as linear, is decoded once.

use std::path::Path;

use glam::Vec3;

use super::reader::Tbl;
use crate::error::Result;
use crate::limits::MAX_TEXTURE_FILE_BYTES;
use crate::scene::EmbeddedFiles;
use crate::scene::Material;
use crate::scene::material_inputs::{MaterialInputs, Slot, TextureRef, TomlInputs};
use crate::scene::read::read_scene_input;
use crate::scene::texture_table::{ImageKey, TextureTable};
use crate::texture::ImageKind;
use crate::texture::decode::{Sniffed, sniff};

/// The keys this file reads.
pub(super) const TEXTURE_KEYS: &[&str] = &[
    "kd_texture",
    "ks_texture",
    "normal_texture",
    "emissive",
    "emissive_texture",
    "alpha_cutoff",
];

/// The texture keys of material table `t`, whose constant terms `m` has
/// been read already (`ks` defaults to [1, 1, 1] under a `ks_texture`:
/// `ks_given` says whether the table sets it). A table without any of
/// the keys gives [`MaterialInputs::Constant`].
pub(super) fn read_textures(
    t: &Tbl,
    m: &mut Material,
    ks_given: bool,
    table: &mut TextureTable,
) -> Result<MaterialInputs> {
    if TEXTURE_KEYS.iter().all(|k| t.get(k).is_none()) {
        return Ok(MaterialInputs::Constant);
    }
    let mut image = |key: &str, slot: Slot| -> Result<Option<TextureRef>> {
        let Some(file) = t.string(key)? else {
            return Ok(None);
        };
        let path = super::reader::resolve(t.cx.file, file);
        let name = path.display().to_string();
        let added = table
            .get_or_decode(
                ImageKey::file(&path),
                &name,
                None,
                slot.color_space(),
                || read_image(t.cx.options.embedded, &path),
            )
            .map_err(|why| t.err(key, format!("\"{file}\": {why}")))?;
        Ok(Some(TextureRef::plain(added.id)))
    };
    let inputs = TomlInputs {
        kd_texture: image("kd_texture", Slot::Kd)?,
        ks_texture: image("ks_texture", Slot::Ks)?,
        normal_texture: image("normal_texture", Slot::Normal)?,
        emissive_texture: image("emissive_texture", Slot::Emissive)?,
        emissive: Vec3::ZERO,
        alpha_cutoff: None,
    };
    let emissive = t.intensity("emissive")?;
    let alpha_cutoff = match t.number("alpha_cutoff")? {
        Some(c) if !(0.0..=1.0).contains(&c) => {
            return Err(t.err("alpha_cutoff", format!("must be in [0, 1], found {c}")));
        }
        Some(c) => {
            if inputs.kd_texture.is_none() {
                t.warn(
                    "alpha_cutoff",
                    "has no effect without a kd_texture (whose alpha it cuts)",
                );
            }
            Some(c)
        }
        None => None,
    };
    if inputs.ks_texture.is_some() && !ks_given {
        m.ks = Vec3::ONE;
    }
    let default_emissive = match inputs.emissive_texture {
        Some(_) => Vec3::ONE,
        None => Vec3::ZERO,
    };
    Ok(MaterialInputs::Toml(Box::new(TomlInputs {
        emissive: emissive.unwrap_or(default_emissive),
        alpha_cutoff,
        ..inputs
    })))
}

/// The bytes of a texture file: a regular file, not empty, at most
/// [`MAX_TEXTURE_FILE_BYTES`] bytes, not WebP (glTF's EXT_texture_webp
/// images decode; a scene's own textures are PNG or JPEG).
pub(super) fn read_image(
    embedded: EmbeddedFiles,
    path: &Path,
) -> std::result::Result<Vec<u8>, String> {
    let bytes = read_scene_input(embedded, path, MAX_TEXTURE_FILE_BYTES, "image file").map_err(
        |e| match e {
            crate::error::Error::Input { message, .. } => message,
            other => other.to_string(),
        },
    )?;
    if sniff(&bytes) == Sniffed::Raster(ImageKind::WebP) {
        return Err("is a WebP image: a scene's textures are PNG or JPEG files".into());
    }
    Ok(bytes)
}
