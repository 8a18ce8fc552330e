//! What a material reads per texel or per vertex, beyond its constant
//! Phong terms ([`super::Material`]): textures.md's inputs of a glTF
//! material, and the texture keys of a TOML material.
//!
//! # The design
//! A material is two records with one index ([`super::MaterialId`]):
//! - [`super::Material`] (`Scene::materials`): the constant Phong terms,
//!   which is all an untextured TOML material has, and for a glTF
//!   material its terms with every texture and vertex colour at 1 (so a
//!   backend that reads only these renders the factors);
//! - [`MaterialInputs`] (`Scene::material_inputs`, read through
//!   [`super::Scene::inputs`]): `Constant` for the first kind, else the
//!   glTF inputs or the TOML texture keys, every texture a [`TextureRef`]
//!   into `Scene::textures`.
//!
//! The shading stage evaluates the pair at a shading point with
//! [`MaterialInputs::terms`] (phong: every slot sampled, the terms through
//! `texture::pbr_to_phong`) or [`MaterialInputs::vertex_terms`] (flat and
//! Gouraud: the untextured factors, textures.md's GL_MODULATE rule), giving
//! it the vertex colour and a closure that samples a slot
//! ([`super::material_terms`]). The slot says the colour space
//! ([`Slot::color_space`]); the [`TextureRef`] says the TEXCOORD set, the
//! sampler and the KHR_texture_transform.
//!
//! (The two records are kept apart because `Material` is read field by
//! field by the current backends and their tests; the pair can become one
//! type when the shading stage is rebuilt around it.)

use glam::{Vec3, Vec4};

use crate::texture::{ColorSpace, Filter, Lookup, Sampler, TextureTransform};

/// Index into `Scene::textures`.
pub type TextureId = usize;

/// One texture reference of a material: which image, read on which
/// TEXCOORD set, through which sampler and texture transform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextureRef {
    /// The image (`Scene::textures[texture]`).
    pub texture: TextureId,
    /// The TEXCOORD set the coordinates come from: the reference's
    /// `texCoord`, or its KHR_texture_transform's `texCoord` where given.
    pub tex_coord: u32,
    /// Wrap modes and magnification filter (REPEAT and LINEAR by default).
    pub sampler: Sampler,
    /// KHR_texture_transform (the identity without one): applied to the
    /// TEXCOORD values before the lookup.
    pub transform: TextureTransform,
}

impl TextureRef {
    /// A reference to `texture` on TEXCOORD_0 with the default sampler and
    /// no transform (how TOML materials read their textures).
    pub fn plain(texture: TextureId) -> Self {
        TextureRef {
            texture,
            tex_coord: 0,
            sampler: Sampler::default(),
            transform: TextureTransform::default(),
        }
    }

    /// The lookup for this reference in `slot` under the render's filter.
    pub fn lookup(&self, slot: Slot, filter: Filter) -> Lookup {
        Lookup {
            space: slot.color_space(),
            sampler: self.sampler,
            filter,
        }
    }
}

/// The texture slots of both kinds of material, each with its colour space
/// and its key in the file ([`Slot::key`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Slot {
    /// glTF baseColorTexture (sRGB): rgb times the base colour, a the alpha.
    BaseColor,
    /// glTF metallicRoughnessTexture (linear): b metallic, g roughness.
    MetallicRoughness,
    /// glTF occlusionTexture (linear): r.
    Occlusion,
    /// glTF emissiveTexture, TOML `emissive_texture` (sRGB).
    Emissive,
    /// glTF normalTexture, TOML `normal_texture` (linear, tangent space).
    Normal,
    /// KHR_materials_specular specularTexture (linear): a.
    Specular,
    /// KHR_materials_specular specularColorTexture (sRGB).
    SpecularColor,
    /// TOML `kd_texture` (sRGB): rgb times Kd and Ka, a the alpha.
    Kd,
    /// TOML `ks_texture` (linear): rgb times Ks.
    Ks,
}

impl Slot {
    /// The slot's name in a glTF material or a TOML table.
    pub fn key(self) -> &'static str {
        match self {
            Slot::BaseColor => "pbrMetallicRoughness.baseColorTexture",
            Slot::MetallicRoughness => "pbrMetallicRoughness.metallicRoughnessTexture",
            Slot::Occlusion => "occlusionTexture",
            Slot::Emissive => "emissiveTexture",
            Slot::Normal => "normalTexture",
            Slot::Specular => "extensions.KHR_materials_specular.specularTexture",
            Slot::SpecularColor => "extensions.KHR_materials_specular.specularColorTexture",
            Slot::Kd => "kd_texture",
            Slot::Ks => "ks_texture",
        }
    }

    /// How the slot's texels are decoded (textures.md: base colour,
    /// emissive and specular colour are sRGB, all others linear).
    pub fn color_space(self) -> ColorSpace {
        match self {
            Slot::BaseColor | Slot::Emissive | Slot::SpecularColor | Slot::Kd => ColorSpace::Srgb,
            Slot::MetallicRoughness
            | Slot::Occlusion
            | Slot::Normal
            | Slot::Specular
            | Slot::Ks => ColorSpace::Linear,
        }
    }
}

/// glTF `alphaMode` with its cutoff.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum AlphaMode {
    /// Alpha is ignored (glTF's default).
    #[default]
    Opaque,
    /// A point whose alpha is below `cutoff` is not there.
    Mask {
        /// glTF `alphaCutoff` (default 0.5), TOML `alpha_cutoff`.
        cutoff: f32,
    },
    /// Composited front to back (ray tracer); drawn as MASK at 0.5 by the
    /// rasterizer (textures.md, "Alpha, sides").
    Blend,
}

/// The Phong terms a glTF material's `extras` sets exactly: each replaces
/// the mapped term, textures included (textures.md). An extras `kd`
/// without `ka` leaves Ka at the mapping's `c·ao`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PhongOverrides {
    /// extras `ka`.
    pub ka: Option<Vec3>,
    /// extras `kd`.
    pub kd: Option<Vec3>,
    /// extras `ks`.
    pub ks: Option<Vec3>,
    /// extras `shininess`.
    pub shininess: Option<f32>,
}

/// KHR_materials_specular.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpecularInputs {
    /// specularFactor (default 1).
    pub factor: f32,
    /// specularTexture (its alpha scales the factor).
    pub texture: Option<TextureRef>,
    /// specularColorFactor (default [1, 1, 1]).
    pub color_factor: Vec3,
    /// specularColorTexture (sRGB).
    pub color_texture: Option<TextureRef>,
}

/// A glTF metallic-roughness material: every input of textures.md
/// ("What a material supplies, per shading point"), factors at their glTF
/// defaults where absent (metallic and roughness factors clamped to
/// [0, 1], base colour to [0, 1] with a warning).
#[derive(Debug, Clone, PartialEq)]
pub struct GltfInputs {
    /// baseColorFactor (rgba).
    pub base_color_factor: Vec4,
    /// baseColorTexture (sRGB).
    pub base_color_texture: Option<TextureRef>,
    /// metallicFactor.
    pub metallic_factor: f32,
    /// roughnessFactor.
    pub roughness_factor: f32,
    /// metallicRoughnessTexture (b metallic, g roughness).
    pub metallic_roughness_texture: Option<TextureRef>,
    /// occlusionTexture (r).
    pub occlusion_texture: Option<TextureRef>,
    /// occlusionTexture.strength (default 1).
    pub occlusion_strength: f32,
    /// emissiveFactor.
    pub emissive_factor: Vec3,
    /// KHR_materials_emissive_strength (default 1).
    pub emissive_strength: f32,
    /// emissiveTexture (sRGB).
    pub emissive_texture: Option<TextureRef>,
    /// normalTexture.
    pub normal_texture: Option<TextureRef>,
    /// normalTexture.scale (default 1).
    pub normal_scale: f32,
    /// KHR_materials_ior (default 1.5).
    pub ior: f32,
    /// KHR_materials_specular, where the material has it.
    pub specular: Option<SpecularInputs>,
    /// alphaMode and alphaCutoff.
    pub alpha_mode: AlphaMode,
    /// doubleSided.
    pub double_sided: bool,
    /// The Phong terms its `extras` sets exactly.
    pub overrides: PhongOverrides,
}

impl Default for GltfInputs {
    /// glTF's defaults: white, fully metallic and rough, no textures.
    fn default() -> Self {
        GltfInputs {
            base_color_factor: Vec4::ONE,
            base_color_texture: None,
            metallic_factor: 1.0,
            roughness_factor: 1.0,
            metallic_roughness_texture: None,
            occlusion_texture: None,
            occlusion_strength: 1.0,
            emissive_factor: Vec3::ZERO,
            emissive_strength: 1.0,
            emissive_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            ior: 1.5,
            specular: None,
            alpha_mode: AlphaMode::Opaque,
            double_sided: false,
            overrides: PhongOverrides::default(),
        }
    }
}

/// A TOML material's texture keys (textures.md, "In TOML scenes"); its
/// `ka`, `kd`, `ks` and `shininess` are the [`super::Material`]'s.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TomlInputs {
    /// `kd_texture` (sRGB): Kd = kd·rgb, Ka = ka·rgb, its alpha the
    /// surface's.
    pub kd_texture: Option<TextureRef>,
    /// `ks_texture` (linear): Ks = ks·rgb.
    pub ks_texture: Option<TextureRef>,
    /// `normal_texture` (linear, scale 1).
    pub normal_texture: Option<TextureRef>,
    /// `emissive` (default 0, or [1, 1, 1] with an `emissive_texture`).
    pub emissive: Vec3,
    /// `emissive_texture` (sRGB): E = emissive·rgb.
    pub emissive_texture: Option<TextureRef>,
    /// `alpha_cutoff`: MASK on kd_texture's alpha.
    pub alpha_cutoff: Option<f32>,
}

/// The vertex attributes a material reads beyond positions and normals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AttributeNeeds {
    /// TEXCOORD sets 0 to `uv_sets − 1` (0: none).
    pub uv_sets: u32,
    /// COLOR_0.
    pub colors: bool,
    /// TANGENT, or TEXCOORD_0 (and so `uv_sets ≥ 1`) to compute it.
    pub tangents: bool,
}

impl AttributeNeeds {
    /// What either `self` or `o` reads.
    pub fn union(self, o: AttributeNeeds) -> AttributeNeeds {
        AttributeNeeds {
            uv_sets: self.uv_sets.max(o.uv_sets),
            colors: self.colors || o.colors,
            tangents: self.tangents || o.tangents,
        }
    }
}

/// What a material reads per texel or vertex (see the module docs).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum MaterialInputs {
    /// Only the constant terms of its [`super::Material`]: no texture, no
    /// vertex colour, no emission, opaque, single-sided. TOML materials
    /// without texture keys, the default material (also of glTF primitives
    /// without a material, whose COLOR_0 is ignored), programs' materials.
    #[default]
    Constant,
    /// A glTF material; COLOR_0 multiplies its base colour and alpha.
    Gltf(Box<GltfInputs>),
    /// A TOML material with texture keys; COLOR_0 is ignored.
    Toml(Box<TomlInputs>),
}

impl MaterialInputs {
    /// Every texture reference with its slot, in a fixed order.
    pub fn textures(&self) -> Vec<(Slot, TextureRef)> {
        let list: Vec<(Slot, Option<TextureRef>)> = match self {
            MaterialInputs::Constant => Vec::new(),
            MaterialInputs::Gltf(g) => {
                let (spec, spec_colour) = g
                    .specular
                    .map_or((None, None), |s| (s.texture, s.color_texture));
                vec![
                    (Slot::BaseColor, g.base_color_texture),
                    (Slot::MetallicRoughness, g.metallic_roughness_texture),
                    (Slot::Occlusion, g.occlusion_texture),
                    (Slot::Emissive, g.emissive_texture),
                    (Slot::Normal, g.normal_texture),
                    (Slot::Specular, spec),
                    (Slot::SpecularColor, spec_colour),
                ]
            }
            MaterialInputs::Toml(t) => vec![
                (Slot::Kd, t.kd_texture),
                (Slot::Ks, t.ks_texture),
                (Slot::Normal, t.normal_texture),
                (Slot::Emissive, t.emissive_texture),
            ],
        };
        list.into_iter()
            .filter_map(|(s, r)| r.map(|r| (s, r)))
            .collect()
    }

    /// The normal map, if any.
    pub fn normal_texture(&self) -> Option<TextureRef> {
        match self {
            MaterialInputs::Constant => None,
            MaterialInputs::Gltf(g) => g.normal_texture,
            MaterialInputs::Toml(t) => t.normal_texture,
        }
    }

    /// The alpha mode: a TOML `alpha_cutoff` is MASK.
    pub fn alpha_mode(&self) -> AlphaMode {
        match self {
            MaterialInputs::Constant => AlphaMode::Opaque,
            MaterialInputs::Gltf(g) => g.alpha_mode,
            MaterialInputs::Toml(t) => t
                .alpha_cutoff
                .map_or(AlphaMode::Opaque, |cutoff| AlphaMode::Mask { cutoff }),
        }
    }

    /// glTF `doubleSided` (false for every other material).
    pub fn double_sided(&self) -> bool {
        matches!(self, MaterialInputs::Gltf(g) if g.double_sided)
    }

    /// Whether COLOR_0 takes part (glTF materials only).
    pub fn reads_vertex_colors(&self) -> bool {
        matches!(self, MaterialInputs::Gltf(_))
    }

    /// The vertex attributes the material reads.
    pub fn attribute_needs(&self) -> AttributeNeeds {
        let tangents = self.normal_texture().is_some();
        let highest = self.highest_tex_coord().map_or(0, |s| s.saturating_add(1));
        AttributeNeeds {
            uv_sets: highest.max(tangents as u32),
            colors: self.reads_vertex_colors(),
            tangents,
        }
    }

    /// The highest TEXCOORD set a texture reads, `None` without textures.
    pub fn highest_tex_coord(&self) -> Option<u32> {
        self.textures().iter().map(|(_, r)| r.tex_coord).max()
    }

    /// The same inputs with every [`TextureRef::texture`] moved by `f`
    /// (when tables are merged).
    pub fn map_textures(&mut self, f: impl Fn(TextureId) -> TextureId) {
        let fix = |r: &mut Option<TextureRef>| {
            if let Some(r) = r {
                r.texture = f(r.texture);
            }
        };
        match self {
            MaterialInputs::Constant => {}
            MaterialInputs::Gltf(g) => {
                fix(&mut g.base_color_texture);
                fix(&mut g.metallic_roughness_texture);
                fix(&mut g.occlusion_texture);
                fix(&mut g.emissive_texture);
                fix(&mut g.normal_texture);
                if let Some(s) = &mut g.specular {
                    fix(&mut s.texture);
                    fix(&mut s.color_texture);
                }
            }
            MaterialInputs::Toml(t) => {
                fix(&mut t.kd_texture);
                fix(&mut t.ks_texture);
                fix(&mut t.normal_texture);
                fix(&mut t.emissive_texture);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_say_their_colour_space() {
        use ColorSpace::{Linear, Srgb};
        let expect = [
            (Slot::BaseColor, Srgb),
            (Slot::MetallicRoughness, Linear),
            (Slot::Occlusion, Linear),
            (Slot::Emissive, Srgb),
            (Slot::Normal, Linear),
            (Slot::Specular, Linear),
            (Slot::SpecularColor, Srgb),
            (Slot::Kd, Srgb),
            (Slot::Ks, Linear),
        ];
        for (slot, space) in expect {
            assert_eq!(slot.color_space(), space, "{slot:?}");
        }
    }

    #[test]
    fn texture_lists_and_alpha_modes() {
        let r = |t, set| TextureRef {
            tex_coord: set,
            ..TextureRef::plain(t)
        };
        let g = MaterialInputs::Gltf(Box::new(GltfInputs {
            base_color_texture: Some(r(0, 0)),
            normal_texture: Some(r(1, 2)),
            specular: Some(SpecularInputs {
                factor: 1.0,
                texture: None,
                color_factor: Vec3::ONE,
                color_texture: Some(r(0, 1)),
            }),
            alpha_mode: AlphaMode::Mask { cutoff: 0.3 },
            ..GltfInputs::default()
        }));
        let slots: Vec<Slot> = g.textures().iter().map(|(s, _)| *s).collect();
        assert_eq!(slots, [Slot::BaseColor, Slot::Normal, Slot::SpecularColor]);
        assert_eq!(g.highest_tex_coord(), Some(2));
        assert_eq!(g.alpha_mode(), AlphaMode::Mask { cutoff: 0.3 });
        assert!(g.reads_vertex_colors());
        let mut t = MaterialInputs::Toml(Box::new(TomlInputs {
            kd_texture: Some(r(4, 0)),
            alpha_cutoff: Some(0.5),
            ..TomlInputs::default()
        }));
        assert_eq!(t.alpha_mode(), AlphaMode::Mask { cutoff: 0.5 });
        assert!(!t.reads_vertex_colors() && !t.double_sided());
        t.map_textures(|k| k + 10);
        assert_eq!(t.textures()[0].1.texture, 14);
        assert_eq!(MaterialInputs::Constant.highest_tex_coord(), None);
    }
}
