//! Textures: decoding, storage, sampling, tangents and the per-texel
//! material arithmetic of `spec/textures.md` (the shading contract's
//! second part). The rules in the repository's own words are in
//! `docs/textures.md`; each file's docs state the part it implements.
//!
//! | file | what | spec section |
//! | --- | --- | --- |
//! | [`decode`] | bytes → [`Texture`]: PNG, JPEG, WebP, limits, KTX2 refused | Images |
//! | [`color_space`] | sRGB / UNORM decode per texel | Texture coordinates and sampling |
//! | [`storage`] | [`Texture`]: compact RGBA8/RGBA16 texels, heap bytes | Images |
//! | [`sampler`] | wrap modes, NEAREST, bilinear taps, [`Lookup`] | Texture coordinates and sampling |
//! | [`mip`] | mip chains by 2×2 box filter of decoded values | mipmapped mode |
//! | [`lookup`] | [`Texture::sample`], λ from derivatives, trilinear | bilinear / mipmapped mode |
//! | [`transform`] | KHR_texture_transform | Texture coordinates and sampling |
//! | [`tangents`] | MikkTSpace tangents with vertex splitting | Normal maps |
//! | [`normal_map`] | shading normal from a normal-map texel | Normal maps |
//! | [`mod@pbr_to_phong`] | glTF factors and texels → Ka, Kd, Ks, s, E, alpha | What a material supplies |
//!
//! This module imports nothing else of the crate: scene loaders build
//! [`Texture`]s, materials hold them (e.g. `Arc<Texture>` plus a
//! [`Lookup`]-to-be, `texCoord` set and [`TextureTransform`] per slot), and
//! the shading core samples them.
//!
//! ```
//! use glint::texture::{ColorSpace, Filter, Lookup, Sampler, Texture, TextureTransform};
//! use glam::Vec2;
//!
//! // 2×1: a black and a white texel.
//! let tex = Texture::from_rgba8("demo", 2, 1, vec![0, 0, 0, 255, 255, 255, 255, 255])?;
//! let lookup = Lookup { space: ColorSpace::Srgb, sampler: Sampler::default(), filter: Filter::Bilinear };
//! let uv = TextureTransform::default().apply(Vec2::new(0.5, 0.5));
//! let c = tex.sample(uv, None, &lookup);
//! assert!((c.x - 0.5).abs() < 1e-6); // halfway between the texel centres, in linear
//! # Ok::<(), glint::texture::TextureError>(())
//! ```

pub mod color_space;
pub mod decode;
pub mod error;
pub mod lookup;
pub mod mip;
pub mod normal_map;
pub mod pbr_to_phong;
pub mod sampler;
pub mod storage;
pub mod tangents;
pub mod transform;

pub use color_space::ColorSpace;
pub use decode::{DecodeLimits, DecodedImage, ImageKind, decode_image};
pub use error::{TextureError, TextureErrorKind};
pub use lookup::lod_from_derivatives;
pub use normal_map::perturb_normal;
pub use pbr_to_phong::{PbrInputs, PhongTerms, pbr_to_phong};
pub use sampler::{BilinearTaps, Filter, Lookup, MagFilter, Sampler, Wrap};
pub use storage::{BitDepth, Texture};
pub use tangents::{GeneratedTangents, TangentError, generate_tangents};
pub use transform::TextureTransform;
