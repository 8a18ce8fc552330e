//! KHR_texture_transform, written out as `spec/textures.md` decides (the
//! extension's GLSL listing and its JSON example disagree on the sign;
//! implementations follow the example). With scale (sx, sy), rotation r
//! (radians) and offset (ox, oy):
//!
//! ```text
//! u' =  sx·cos(r)·u + sy·sin(r)·v + ox
//! v' = −sx·sin(r)·u + sy·cos(r)·v + oy
//! ```
//!
//! Derivatives transform by the same linear part, without the offset
//! ([`TextureTransform::apply_vector`]). The transform's own `texCoord`
//! (which overrides the texture reference's set) is the loader's business.

use glam::Vec2;

/// One texture reference's KHR_texture_transform; the default is the identity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextureTransform {
    offset: Vec2,
    rotation: f32,
    scale: Vec2,
    /// The linear part's columns: `uv' = col_u·u + col_v·v + offset`.
    col_u: Vec2,
    col_v: Vec2,
}

impl Default for TextureTransform {
    fn default() -> Self {
        TextureTransform::new(Vec2::ZERO, 0.0, Vec2::ONE)
    }
}

impl TextureTransform {
    /// The transform with glTF's `offset`, `rotation` (radians) and `scale`.
    #[must_use]
    pub fn new(offset: Vec2, rotation: f32, scale: Vec2) -> Self {
        let (sin, cos) = rotation.sin_cos();
        TextureTransform {
            offset,
            rotation,
            scale,
            col_u: Vec2::new(scale.x * cos, -scale.x * sin),
            col_v: Vec2::new(scale.y * sin, scale.y * cos),
        }
    }

    /// glTF's `offset`.
    pub fn offset(&self) -> Vec2 {
        self.offset
    }

    /// glTF's `rotation` in radians.
    pub fn rotation(&self) -> f32 {
        self.rotation
    }

    /// glTF's `scale`.
    pub fn scale(&self) -> Vec2 {
        self.scale
    }

    /// Whether this is exactly the identity (the lookup may skip it).
    pub fn is_identity(&self) -> bool {
        self.offset == Vec2::ZERO && self.rotation == 0.0 && self.scale == Vec2::ONE
    }

    /// The transformed coordinates `(u', v')` of `uv`.
    #[inline]
    #[must_use]
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        self.col_u * uv.x + self.col_v * uv.y + self.offset
    }

    /// A UV difference or derivative through the linear part only.
    #[inline]
    #[must_use]
    pub fn apply_vector(&self, d: Vec2) -> Vec2 {
        self.col_u * d.x + self.col_v * d.y
    }
}
