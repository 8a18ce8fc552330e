//! Vertex attribute formats: which component types each attribute may use
//! (glTF 2.0 and KHR_mesh_quantization) and their values as f32.
//!
//! An integer component `c` stored *normalized* means (glTF 2.0 §3.11):
//! BYTE max(c/127, −1), UNSIGNED_BYTE c/255, SHORT max(c/32767, −1),
//! UNSIGNED_SHORT c/65535; not normalized it means `c` itself. The
//! quantized position's scale and offset live in the node transform, as the
//! extension asks, so nothing else is undone here. Normals and tangents are
//! used as given (glint renormalizes shading normals after interpolation).
//!
//! | attribute    | types      | FLOAT | BYTE     | UNSIGNED_BYTE | SHORT    | UNSIGNED_SHORT |
//! | ------------ | ---------- | ----- | -------- | ------------- | -------- | -------------- |
//! | POSITION     | VEC3       | yes   | either   | either        | either   | either         |
//! | NORMAL       | VEC3       | yes   | norm.    | –             | norm.    | –              |
//! | TANGENT      | VEC4       | yes   | norm.    | –             | norm.    | –              |
//! | TEXCOORD_n   | VEC2       | yes   | either   | either        | either   | either         |
//! | COLOR_n      | VEC3, VEC4 | yes   | –        | norm.         | –        | norm.          |
//! | JOINTS_n     | VEC4       | –     | –        | plain         | –        | plain          |
//! | WEIGHTS_n    | VEC4       | yes   | –        | norm.         | –        | norm.          |
//! | target POSITION | VEC3    | yes   | either   | –             | either   | –              |
//! | target NORMAL, TANGENT | VEC3 | yes | norm.  | –             | norm.    | –              |
//!
//! ("either": normalized or not; the quantized forms are the extension's,
//! the UNSIGNED normalized texture coordinates and colours are core glTF,
//! as are JOINTS_n and WEIGHTS_n; "plain": not normalized; the morph
//! target rows are the extension's "Extending Morph Target Attributes"
//! table, target TANGENT being the VEC3 displacement of TANGENT.xyz.)
//! glint accepts these forms whether or not the file lists
//! KHR_mesh_quantization in `extensionsUsed`, as three.js does.

use glam::Vec3;
use gltf::json::accessor::{ComponentType, Type};

/// A vertex attribute by its role, for the format table above.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Attribute {
    Position,
    Normal,
    Tangent,
    TexCoord,
    Color,
    /// JOINTS_n: joint indices.
    Joints,
    /// WEIGHTS_n: joint weights.
    Weights,
    /// A morph target's POSITION displacement.
    TargetPosition,
    /// A morph target's NORMAL or TANGENT displacement.
    TargetDirection,
}

/// How an integer component is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Storage {
    /// Only as a normalized integer.
    Normalized,
    /// Normalized or not.
    Either,
    /// Only as a plain (not normalized) integer.
    Plain,
}

impl Attribute {
    /// The element types allowed.
    pub fn types(self) -> &'static [Type] {
        match self {
            Attribute::Position
            | Attribute::Normal
            | Attribute::TargetPosition
            | Attribute::TargetDirection => &[Type::Vec3],
            Attribute::Tangent | Attribute::Joints | Attribute::Weights => &[Type::Vec4],
            Attribute::TexCoord => &[Type::Vec2],
            Attribute::Color => &[Type::Vec3, Type::Vec4],
        }
    }

    /// How integer component type `c` may be stored, or `None` when it is
    /// not allowed (FLOAT is always allowed and not asked about).
    fn storage(self, c: ComponentType) -> Option<Storage> {
        use ComponentType::{I8, I16, U8, U16};
        match (self, c) {
            (Attribute::Position | Attribute::TexCoord, I8 | U8 | I16 | U16) => {
                Some(Storage::Either)
            }
            (Attribute::Normal | Attribute::Tangent, I8 | I16) => Some(Storage::Normalized),
            (Attribute::Color | Attribute::Weights, U8 | U16) => Some(Storage::Normalized),
            (Attribute::Joints, U8 | U16) => Some(Storage::Plain),
            (Attribute::TargetPosition, I8 | I16) => Some(Storage::Either),
            (Attribute::TargetDirection, I8 | I16) => Some(Storage::Normalized),
            _ => None,
        }
    }

    /// Whether components of type `c`, `normalized` or not, are allowed.
    pub fn allows(self, c: ComponentType, normalized: bool) -> bool {
        match (c, self.storage(c)) {
            (ComponentType::F32, _) => !normalized && self != Attribute::Joints,
            (_, Some(Storage::Either)) => true,
            (_, Some(Storage::Plain)) => !normalized,
            (_, Some(Storage::Normalized)) => normalized,
            (_, None) => false,
        }
    }

    /// The formats allowed, for messages ("FLOAT, normalized BYTE, ...").
    pub fn allowed_list(self) -> String {
        use ComponentType::{I8, I16, U8, U16};
        let mut out = match self {
            Attribute::Joints => Vec::new(),
            _ => vec!["FLOAT".to_string()],
        };
        for c in [I8, U8, I16, U16] {
            match self.storage(c) {
                Some(Storage::Either) => out.push(format!("{} (normalized or not)", name(c))),
                Some(Storage::Plain) => out.push(format!("{} (not normalized)", name(c))),
                Some(Storage::Normalized) => out.push(format!("normalized {}", name(c))),
                None => {}
            }
        }
        let types: Vec<&str> = self.types().iter().map(|&t| type_name(t)).collect();
        format!("{} {}", types.join(" or "), out.join(", "))
    }
}

/// The glTF name of a component type.
pub(super) fn name(c: ComponentType) -> &'static str {
    match c {
        ComponentType::I8 => "BYTE",
        ComponentType::U8 => "UNSIGNED_BYTE",
        ComponentType::I16 => "SHORT",
        ComponentType::U16 => "UNSIGNED_SHORT",
        ComponentType::U32 => "UNSIGNED_INT",
        ComponentType::F32 => "FLOAT",
    }
}

/// The glTF name of an element type.
pub(super) fn type_name(t: Type) -> &'static str {
    match t {
        Type::Scalar => "SCALAR",
        Type::Vec2 => "VEC2",
        Type::Vec3 => "VEC3",
        Type::Vec4 => "VEC4",
        Type::Mat2 => "MAT2",
        Type::Mat3 => "MAT3",
        Type::Mat4 => "MAT4",
    }
}

/// The value of stored component `raw` (an integer widened to f32, or a
/// float) of type `c`.
pub(super) fn dequantize(c: ComponentType, normalized: bool, raw: f32) -> f32 {
    if !normalized {
        return raw;
    }
    match c {
        ComponentType::I8 => (raw / 127.0).max(-1.0),
        ComponentType::U8 => raw / 255.0,
        ComponentType::I16 => (raw / 32767.0).max(-1.0),
        ComponentType::U16 => raw / 65535.0,
        ComponentType::U32 | ComponentType::F32 => raw,
    }
}

/// Component `k` of the element at byte `at`, as stored (not dequantized).
pub(super) fn raw_component(b: &[u8], at: usize, c: ComponentType, k: usize) -> f32 {
    let at = at + k * c.size();
    match c {
        ComponentType::I8 => b[at] as i8 as f32,
        ComponentType::U8 => b[at] as f32,
        ComponentType::I16 => i16::from_le_bytes([b[at], b[at + 1]]) as f32,
        ComponentType::U16 => u16::from_le_bytes([b[at], b[at + 1]]) as f32,
        ComponentType::U32 => u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]) as f32,
        ComponentType::F32 => f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]),
    }
}

/// An attribute's values as f32 (dequantized): `components` per vertex,
/// vertex-major. Plain accessors and decoded Draco streams both give this.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Channel {
    /// Components per vertex (2, 3 or 4).
    pub components: usize,
    /// `components`·vertices values.
    pub values: Vec<f32>,
}

impl Channel {
    /// The first non-finite value, as (vertex, component).
    pub fn first_non_finite(&self) -> Option<(usize, usize)> {
        let i = self.values.iter().position(|v| !v.is_finite())?;
        Some((i / self.components, i % self.components))
    }

    /// The values as 3-vectors (POSITION, NORMAL); `components` must be 3.
    pub fn vec3s(&self) -> Vec<Vec3> {
        debug_assert_eq!(self.components, 3);
        self.values
            .chunks_exact(3)
            .map(|v| Vec3::new(v[0], v[1], v[2]))
            .collect()
    }
}

// TEXCOORD_n, COLOR_n and TANGENT, from plain and Draco channels alike.
impl Channel {
    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.values.len().checked_div(self.components).unwrap_or(0)
    }

    /// The values as 2-vectors (TEXCOORD_n); `components` must be 2.
    pub fn vec2s(&self) -> Vec<[f32; 2]> {
        debug_assert_eq!(self.components, 2);
        self.values.chunks_exact(2).map(|v| [v[0], v[1]]).collect()
    }

    /// The values as 4-vectors: TANGENT as stored, COLOR_n with alpha 1
    /// when it has three components.
    pub fn vec4s(&self) -> Vec<[f32; 4]> {
        match self.components {
            3 => self
                .values
                .chunks_exact(3)
                .map(|v| [v[0], v[1], v[2], 1.0])
                .collect(),
            _ => self
                .values
                .chunks_exact(4)
                .map(|v| [v[0], v[1], v[2], v[3]])
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ComponentType::{F32, I8, I16, U8, U16, U32};

    #[test]
    fn normalized_integers_follow_the_gltf_formulas() {
        // Hand-computed from glTF 2.0 §3.11.
        assert_eq!(dequantize(I8, true, 127.0), 1.0);
        assert_eq!(dequantize(I8, true, -127.0), -1.0);
        assert_eq!(dequantize(I8, true, -128.0), -1.0);
        assert_eq!(dequantize(I8, true, 64.0), 64.0 / 127.0);
        assert_eq!(dequantize(U8, true, 255.0), 1.0);
        assert_eq!(dequantize(U8, true, 51.0), 0.2);
        assert_eq!(dequantize(I16, true, -32768.0), -1.0);
        assert_eq!(dequantize(I16, true, 16384.0), 16384.0 / 32767.0);
        assert_eq!(dequantize(U16, true, 65535.0), 1.0);
        assert_eq!(dequantize(U16, false, 65535.0), 65535.0);
        assert_eq!(dequantize(I8, false, -128.0), -128.0);
        assert_eq!(dequantize(F32, false, 0.25), 0.25);
    }

    #[test]
    fn raw_components_are_little_endian_and_signed() {
        let b = [0xff, 0x80, 0x01, 0x00, 0x00, 0x00, 0x80, 0x3f];
        assert_eq!(raw_component(&b, 0, I8, 0), -1.0);
        assert_eq!(raw_component(&b, 0, U8, 1), 128.0);
        assert_eq!(raw_component(&b, 0, I16, 0), -32513.0); // 0x80ff
        assert_eq!(raw_component(&b, 2, U16, 0), 1.0);
        assert_eq!(raw_component(&b, 4, F32, 0), 1.0);
        assert_eq!(raw_component(&b, 0, U32, 1), 1.0f32.to_bits() as f32);
    }

    #[test]
    fn the_extension_table() {
        use Attribute::*;
        // KHR_mesh_quantization's table, row by row.
        for c in [I8, U8, I16, U16] {
            assert!(Position.allows(c, true) && Position.allows(c, false));
            assert!(TexCoord.allows(c, true) && TexCoord.allows(c, false));
        }
        for a in [Normal, Tangent] {
            assert!(a.allows(I8, true) && a.allows(I16, true));
            assert!(!a.allows(I8, false) && !a.allows(I16, false));
            assert!(!a.allows(U8, true) && !a.allows(U16, true));
        }
        assert!(Color.allows(U8, true) && Color.allows(U16, true));
        assert!(!Color.allows(U8, false) && !Color.allows(I8, true));
        for a in [Position, Normal, Tangent, TexCoord, Color] {
            assert!(a.allows(F32, false) && !a.allows(F32, true));
            assert!(!a.allows(U32, false) && !a.allows(U32, true));
        }
        assert_eq!(
            Normal.allowed_list(),
            "VEC3 FLOAT, normalized BYTE, normalized SHORT"
        );
    }

    #[test]
    fn skin_and_morph_target_formats() {
        use Attribute::*;
        // glTF 2.0 §3.7.3.1 (JOINTS_n, WEIGHTS_n) and the extension's
        // morph target table.
        for c in [U8, U16] {
            assert!(Joints.allows(c, false) && !Joints.allows(c, true));
            assert!(Weights.allows(c, true) && !Weights.allows(c, false));
        }
        assert!(!Joints.allows(F32, false) && Weights.allows(F32, false));
        assert!(!Joints.allows(I8, false) && !Weights.allows(I16, true));
        for c in [I8, I16] {
            assert!(TargetPosition.allows(c, true) && TargetPosition.allows(c, false));
            assert!(TargetDirection.allows(c, true) && !TargetDirection.allows(c, false));
        }
        for c in [U8, U16, U32] {
            assert!(!TargetPosition.allows(c, false) && !TargetDirection.allows(c, true));
        }
        assert_eq!(
            Joints.allowed_list(),
            "VEC4 UNSIGNED_BYTE (not normalized), UNSIGNED_SHORT (not normalized)"
        );
        assert_eq!(
            TargetPosition.allowed_list(),
            "VEC3 FLOAT, BYTE (normalized or not), SHORT (normalized or not)"
        );
    }

    #[test]
    fn colours_get_alpha_one() {
        let c = Channel {
            components: 3,
            values: vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
        };
        assert_eq!(c.len(), 2);
        assert_eq!(c.vec4s(), vec![[0.1, 0.2, 0.3, 1.0], [0.4, 0.5, 0.6, 1.0]]);
        let uv = Channel {
            components: 2,
            values: vec![0.1, 0.2, 0.3, 0.4],
        };
        assert_eq!(uv.vec2s(), vec![[0.1, 0.2], [0.3, 0.4]]);
    }
}
