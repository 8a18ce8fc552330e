//! glTF metallic-roughness inputs to the lecture's Phong terms, per texel,
//! as pure functions (`spec/textures.md`, "What a material supplies, per
//! shading point"). The later wiring only gathers the inputs: factors from
//! the material, filtered values from [`super::Texture::sample`] (in the
//! right [`super::ColorSpace`]), the vertex colour.
//!
//! The Phong terms (decided by the spec, per texel, not per material):
//! - `Kd = c · (1 − m)`
//! - `Ks = F · (1 − m) + c · m`
//! - `s = clamp(2/α² − 2, 1, 1000)` with `α = r²` (`s = 1000` where `r = 0`)
//! - `Ka = c · ao`
//! - `E` and alpha pass through.

use glam::Vec3;

/// Dielectric reflectance F0 of glTF's default IOR 1.5.
pub const DEFAULT_F0: f32 = 0.04;

/// The per-point inputs, every one already combined from factor, texture
/// and vertex colour (helpers below).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PbrInputs {
    /// Linear base colour `c`.
    pub base_color: Vec3,
    /// Alpha `a`.
    pub alpha: f32,
    /// Metallic `m` in [0, 1].
    pub metallic: f32,
    /// Roughness `r` in [0, 1].
    pub roughness: f32,
    /// Ambient occlusion `ao` (1 = none).
    pub occlusion: f32,
    /// Emission `E` (linear, strength applied).
    pub emission: Vec3,
    /// Dielectric specular reflectance `F` (per channel).
    pub specular: Vec3,
}

/// The Phong terms of one shading point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhongTerms {
    /// Ambient reflectance Ka.
    pub ka: Vec3,
    /// Diffuse reflectance Kd.
    pub kd: Vec3,
    /// Specular reflectance Ks.
    pub ks: Vec3,
    /// Shininess s in [1, 1000].
    pub shininess: f32,
    /// Emission E.
    pub emission: Vec3,
    /// Alpha.
    pub alpha: f32,
}

/// The spec's Phong terms of `p`.
#[must_use]
pub fn pbr_to_phong(p: &PbrInputs) -> PhongTerms {
    let c = p.base_color;
    let m = p.metallic;
    PhongTerms {
        ka: c * p.occlusion,
        kd: c * (1.0 - m),
        ks: p.specular * (1.0 - m) + c * m,
        shininess: shininess_from_roughness(p.roughness),
        emission: p.emission,
        alpha: p.alpha,
    }
}

/// `s = clamp(2/α² − 2, 1, 1000)` with `α = r²`; 1000 at `r = 0` (and for
/// NaN, decided: the sharpest highlight rather than NaN).
#[must_use]
pub fn shininess_from_roughness(r: f32) -> f32 {
    let alpha = r * r;
    let s = 2.0 / (alpha * alpha) - 2.0;
    if s.is_nan() {
        1000.0
    } else {
        s.clamp(1.0, 1000.0)
    }
}

/// `F0 = ((ior − 1)/(ior + 1))²` (KHR_materials_ior); 0.04 at glTF's
/// default 1.5.
#[must_use]
pub fn f0_from_ior(ior: f32) -> f32 {
    let q = (ior - 1.0) / (ior + 1.0);
    q * q
}

/// KHR_materials_specular:
/// `F = min(F0 · specularColorFactor · specularColorTexture.rgb, 1) ·
/// specularFactor · specularTexture.a` (component-wise `min`), with the
/// colour texture sRGB-decoded and the strength texture's alpha linear
/// (pass `Vec3::ONE` / `1.0` where a texture is absent). Without the
/// extension, `F = F0`.
#[must_use]
pub fn specular_reflectance(
    f0: f32,
    color_factor: Vec3,
    color_texel: Vec3,
    factor: f32,
    strength_texel_alpha: f32,
) -> Vec3 {
    (f0 * color_factor * color_texel).min(Vec3::ONE) * factor * strength_texel_alpha
}

/// `ao = 1 + strength · (occlusionTexture.r − 1)`.
#[must_use]
pub fn occlusion(strength: f32, texel_r: f32) -> f32 {
    1.0 + strength * (texel_r - 1.0)
}

/// Metallic and roughness: `(metallicFactor · tex.b, roughnessFactor · tex.g)`
/// from the metallic-roughness texel `(r, g, b)` (linear).
#[must_use]
pub fn metallic_roughness(metallic_factor: f32, roughness_factor: f32, texel: Vec3) -> (f32, f32) {
    (metallic_factor * texel.z, roughness_factor * texel.y)
}
