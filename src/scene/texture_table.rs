//! A scene's decoded images ([`SceneTexture`]) and the table the loaders
//! fill ([`TextureTable`]): every image decoded once, however many
//! materials use it and in how many colour spaces, under one byte budget
//! for the whole scene.
//!
//! # What counts toward the budget
//! Each image's stored texels (`W·H·4` bytes, or `·8` for 16-bit), checked
//! on the image header before a texel is decoded (`texture::decode_image`
//! with the remaining budget), plus one mip chain per colour space the
//! materials read it in (`Texture::mip_chain_bytes`, about 1.33 times an
//! RGBA8 level 0 as f32), as if the filter were `mipmapped`, the default,
//! since the command line may still choose it. [`super::Scene::texture_bytes`]
//! gives the exact figure for a render's filter.
//!
//! # Sharing
//! An image is the same when its key is: a file by its canonical path; an
//! image inside a glTF file (a bufferView or a `data:` URI) by the model's
//! canonical path and the image's index.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::settings::TextureFilter;
use crate::texture::{ColorSpace, DecodeLimits, Filter, ImageKind, Texture, decode_image};

use super::material_inputs::TextureId;

/// A scene's texture budget: `max`, lowered to the memory available now
/// ([`crate::limits::available_memory`]).
pub fn default_budget(max: u64) -> u64 {
    crate::limits::available_memory().map_or(max, |free| free.min(max))
}

/// The texture filter mode of a render as the texture module names it.
pub fn texture_filter(filter: TextureFilter) -> Filter {
    match filter {
        TextureFilter::Mipmapped => Filter::Mipmapped,
        TextureFilter::Bilinear => Filter::Bilinear,
    }
}

/// One decoded image of a scene and the colour spaces it is read in.
#[derive(Debug, Clone)]
pub struct SceneTexture {
    /// The texels (shared: cloning a scene does not copy them).
    pub texture: Arc<Texture>,
    /// Read as sRGB by some material slot.
    pub srgb: bool,
    /// Read as linear by some material slot.
    pub linear: bool,
    /// The image's format.
    pub format: ImageKind,
}

impl PartialEq for SceneTexture {
    /// The same texture object, or the same name, size, depth and texels.
    fn eq(&self, other: &Self) -> bool {
        let (a, b) = (&self.texture, &other.texture);
        let same_texels = || {
            (0..a.height()).all(|j| {
                (0..a.width())
                    .all(|i| a.texel(i, j, ColorSpace::Linear) == b.texel(i, j, ColorSpace::Linear))
            })
        };
        (self.srgb, self.linear, self.format) == (other.srgb, other.linear, other.format)
            && (Arc::ptr_eq(a, b)
                || (a.name() == b.name()
                    && (a.width(), a.height(), a.bit_depth())
                        == (b.width(), b.height(), b.bit_depth())
                    && same_texels()))
    }
}

impl SceneTexture {
    /// The colour spaces the texture is read in.
    pub fn spaces(&self) -> Vec<ColorSpace> {
        let mut out = Vec::new();
        if self.srgb {
            out.push(ColorSpace::Srgb);
        }
        if self.linear {
            out.push(ColorSpace::Linear);
        }
        out
    }

    /// Bytes held in a render with `filter`: the texels, plus one mip
    /// chain per colour space for `mipmapped` (built or not).
    pub fn bytes(&self, filter: TextureFilter) -> u64 {
        let chains = match filter {
            TextureFilter::Mipmapped => self.spaces().len() as u64,
            TextureFilter::Bilinear => 0,
        };
        self.texel_bytes() + chains * self.texture.mip_chain_bytes()
    }

    /// The stored texels' bytes (level 0).
    fn texel_bytes(&self) -> u64 {
        let per = match self.texture.bit_depth() {
            crate::texture::BitDepth::Eight => 4,
            crate::texture::BitDepth::Sixteen => 8,
        };
        self.texture.width() as u64 * self.texture.height() as u64 * per
    }

    /// Builds the mip chain of every colour space the texture is read in.
    pub fn build_mips(&self) {
        for space in self.spaces() {
            self.texture.build_mips(space);
        }
    }
}

/// What makes two images the same (see the module docs).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum ImageKey {
    /// An image file, by its canonical path.
    File(PathBuf),
    /// Image `index` inside the glTF file at `model` (canonical path).
    Embedded {
        /// The model's canonical path.
        model: PathBuf,
        /// The glTF image index.
        index: usize,
    },
}

impl ImageKey {
    /// The key of the file at `path` (its canonical path where it has one).
    pub fn file(path: &Path) -> Self {
        ImageKey::File(path.canonicalize().unwrap_or_else(|_| path.to_path_buf()))
    }

    /// The key of image `index` embedded in the model at `model`.
    pub fn embedded(model: &Path, index: usize) -> Self {
        ImageKey::Embedded {
            model: model.canonicalize().unwrap_or_else(|_| model.to_path_buf()),
            index,
        }
    }
}

/// The images of one scene while it loads, with its byte budget.
#[derive(Debug)]
pub struct TextureTable {
    textures: Vec<SceneTexture>,
    keys: HashMap<ImageKey, TextureId>,
    budget: u64,
    used: u64,
}

/// A decoded image and the warning its decoding raised.
pub struct Added {
    /// Its index in the table.
    pub id: TextureId,
    /// A one-line warning (a glTF `mimeType` that disagrees with the bytes).
    pub warning: Option<String>,
}

impl TextureTable {
    /// An empty table that holds at most `budget` bytes.
    pub fn new(budget: u64) -> Self {
        TextureTable {
            textures: Vec::new(),
            keys: HashMap::new(),
            budget,
            used: 0,
        }
    }

    /// Bytes counted so far (see the module docs).
    pub fn used(&self) -> u64 {
        self.used
    }

    /// The image of `key` read in `space`: decoded from `bytes()` the
    /// first time (named `name` in messages, glTF `mime_type` if any), the
    /// known entry after. Errors are one sentence for the caller to place
    /// (file and item): a decoding error, or the budget exceeded.
    pub fn get_or_decode<B: AsRef<[u8]>>(
        &mut self,
        key: ImageKey,
        name: &str,
        mime_type: Option<&str>,
        space: ColorSpace,
        bytes: impl FnOnce() -> Result<B, String>,
    ) -> Result<Added, String> {
        if let Some(&id) = self.keys.get(&key) {
            self.add_space(id, space)?;
            return Ok(Added { id, warning: None });
        }
        let bytes = bytes()?;
        let limits = DecodeLimits {
            max_bytes: self.budget.saturating_sub(self.used),
        };
        let decoded =
            decode_image(bytes.as_ref(), name, mime_type, &limits).map_err(|e| match e.kind {
                crate::texture::TextureErrorKind::OverBudget { .. } => format!(
                    "{} (the scene's textures may hold {} bytes; {} are taken)",
                    e.kind, self.budget, self.used
                ),
                kind => kind.to_string(),
            })?;
        let entry = SceneTexture {
            texture: Arc::new(decoded.texture),
            srgb: false,
            linear: false,
            format: decoded.format,
        };
        self.used += entry.texel_bytes();
        let id = self.textures.len();
        self.textures.push(entry);
        self.keys.insert(key, id);
        self.add_space(id, space)?;
        Ok(Added {
            id,
            warning: decoded.warning,
        })
    }

    /// Records that texture `id` is read in `space`, counting its mip chain.
    fn add_space(&mut self, id: TextureId, space: ColorSpace) -> Result<(), String> {
        let t = &mut self.textures[id];
        let flag = match space {
            ColorSpace::Srgb => &mut t.srgb,
            ColorSpace::Linear => &mut t.linear,
        };
        if *flag {
            return Ok(());
        }
        *flag = true;
        let chain = t.texture.mip_chain_bytes();
        self.used += chain;
        if self.used > self.budget {
            let (w, h) = (t.texture.width(), t.texture.height());
            return Err(format!(
                "{w}×{h} texels with their mip chains bring the scene's textures to {} bytes, over the budget of {} bytes",
                self.used, self.budget
            ));
        }
        Ok(())
    }

    /// The decoded images, in the order they were added.
    pub fn into_textures(self) -> Vec<SceneTexture> {
        self.textures
    }

    /// The number of images so far.
    pub fn len(&self) -> usize {
        self.textures.len()
    }

    /// Whether the table is empty.
    pub fn is_empty(&self) -> bool {
        self.textures.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png(w: u32, h: u32) -> Vec<u8> {
        let mut out = Vec::new();
        let img = image::RgbaImage::from_pixel(w, h, image::Rgba([10, 20, 30, 255]));
        img.write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
            .unwrap();
        out
    }

    #[test]
    fn one_image_in_two_spaces_is_decoded_once_and_counts_two_chains() {
        let mut t = TextureTable::new(1 << 20);
        let key = ImageKey::File("/x/a.png".into());
        let mut reads = 0;
        let a = t
            .get_or_decode(key.clone(), "a.png", None, ColorSpace::Srgb, || {
                reads += 1;
                Ok::<_, String>(png(4, 4))
            })
            .unwrap();
        let b = t
            .get_or_decode(key, "a.png", None, ColorSpace::Linear, || {
                reads += 1;
                Ok::<_, String>(png(4, 4))
            })
            .unwrap();
        assert_eq!((a.id, b.id, reads), (0, 0, 1));
        // 4×4 RGBA8 = 64 bytes; chain: 2×2 and 1×1 f32 RGBA = 80 bytes each.
        assert_eq!(t.texture_bytes_for_test(), (64, 80));
        assert_eq!(t.used(), 64 + 2 * 80);
        let tex = t.into_textures();
        assert_eq!(tex[0].bytes(TextureFilter::Mipmapped), 64 + 160);
        assert_eq!(tex[0].bytes(TextureFilter::Bilinear), 64);
    }

    #[test]
    fn the_budget_is_checked_before_decoding_and_for_chains() {
        let mut t = TextureTable::new(100);
        let e = t
            .get_or_decode(
                ImageKey::File("b".into()),
                "b.png",
                None,
                ColorSpace::Srgb,
                || Ok::<_, String>(png(8, 8)),
            )
            .err()
            .unwrap();
        assert!(e.contains("over the budget of 100 bytes"), "{e}");
        // 64 bytes of texels fit, their 80-byte chain does not.
        let e = t
            .get_or_decode(
                ImageKey::File("c".into()),
                "c.png",
                None,
                ColorSpace::Srgb,
                || Ok::<_, String>(png(4, 4)),
            )
            .err()
            .unwrap();
        assert!(e.contains("144 bytes, over the budget of 100"), "{e}");
    }

    impl TextureTable {
        fn texture_bytes_for_test(&self) -> (u64, u64) {
            let t = &self.textures[0];
            (t.texel_bytes(), t.texture.mip_chain_bytes())
        }
    }
}
