//! The quantities glint supplies to a program's uniforms, by their
//! scene-file names (docs/conventions.md, "Scene-supplied programs").

use glint_glsl::{GlslType, ScalarKind};

/// A per-light quantity (`lightN_…`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LightQuantity {
    Position,
    PositionEye,
    PositionModel,
    Direction,
    DirectionEye,
    Diffuse,
    Specular,
    Type,
}

/// An array over all lights (`light_…`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LightArray {
    Positions,
    PositionsEye,
    Directions,
    DirectionsEye,
    Diffuse,
    Specular,
    Types,
}

/// A value glint supplies to a uniform, by its scene-file name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    Model,
    View,
    Projection,
    ModelView,
    ModelViewProjection,
    ViewProjection,
    /// Eye → world (glint's addition: world-space points for the
    /// ray tracer's built-ins from eye-space varyings).
    ViewInverse,
    NormalMatrix,
    WorldNormalMatrix,
    CameraPosition,
    CameraPositionModel,
    Ambient,
    NumLights,
    ViewportSize,
    /// `lightN_…` of light N (file order).
    Light(usize, LightQuantity),
    Lights(LightArray),
    MaterialKa,
    MaterialKd,
    MaterialKs,
    MaterialShininess,
    MaterialEmissive,
}

const NAMED: [(Quantity, &str); 26] = [
    (Quantity::Model, "model"),
    (Quantity::View, "view"),
    (Quantity::Projection, "projection"),
    (Quantity::ModelView, "model_view"),
    (Quantity::ModelViewProjection, "model_view_projection"),
    (Quantity::ViewProjection, "view_projection"),
    (Quantity::ViewInverse, "view_inverse"),
    (Quantity::NormalMatrix, "normal_matrix"),
    (Quantity::WorldNormalMatrix, "world_normal_matrix"),
    (Quantity::CameraPosition, "camera_position"),
    (Quantity::CameraPositionModel, "camera_position_model"),
    (Quantity::Ambient, "ambient"),
    (Quantity::NumLights, "num_lights"),
    (Quantity::ViewportSize, "viewport_size"),
    (Quantity::Lights(LightArray::Positions), "light_positions"),
    (
        Quantity::Lights(LightArray::PositionsEye),
        "light_positions_eye",
    ),
    (Quantity::Lights(LightArray::Directions), "light_directions"),
    (
        Quantity::Lights(LightArray::DirectionsEye),
        "light_directions_eye",
    ),
    (Quantity::Lights(LightArray::Diffuse), "light_diffuse"),
    (Quantity::Lights(LightArray::Specular), "light_specular"),
    (Quantity::Lights(LightArray::Types), "light_types"),
    (Quantity::MaterialKa, "material_ka"),
    (Quantity::MaterialKd, "material_kd"),
    (Quantity::MaterialKs, "material_ks"),
    (Quantity::MaterialShininess, "material_shininess"),
    (Quantity::MaterialEmissive, "material_emissive"),
];

const PER_LIGHT: [(LightQuantity, &str); 8] = [
    (LightQuantity::Position, "position"),
    (LightQuantity::PositionEye, "position_eye"),
    (LightQuantity::PositionModel, "position_model"),
    (LightQuantity::Direction, "direction"),
    (LightQuantity::DirectionEye, "direction_eye"),
    (LightQuantity::Diffuse, "diffuse"),
    (LightQuantity::Specular, "specular"),
    (LightQuantity::Type, "type"),
];

impl Quantity {
    /// The quantity called `name` (`model_view`, `light0_position_model`).
    pub fn from_name(name: &str) -> Option<Self> {
        if let Some((q, _)) = NAMED.iter().find(|(_, n)| *n == name) {
            return Some(*q);
        }
        let rest = name.strip_prefix("light")?;
        let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
        let (n, tail) = rest.split_at(digits);
        let tail = tail.strip_prefix('_')?;
        if n.is_empty() || (n.len() > 1 && n.starts_with('0')) || n.len() > 6 {
            return None;
        }
        let (lq, _) = PER_LIGHT.iter().find(|(_, t)| *t == tail)?;
        Some(Quantity::Light(n.parse().ok()?, *lq))
    }

    /// The GLSL type the quantity has; `None` for the light arrays, whose
    /// length is the uniform's (their element type is [`Quantity::element`]).
    pub fn glsl_type(self) -> Option<GlslType> {
        let vec3 = GlslType::Vector(ScalarKind::Float, 3);
        let mat = |n| GlslType::Matrix {
            columns: n,
            rows: n,
        };
        Some(match self {
            Quantity::Model
            | Quantity::View
            | Quantity::Projection
            | Quantity::ModelView
            | Quantity::ModelViewProjection
            | Quantity::ViewProjection
            | Quantity::ViewInverse => mat(4),
            Quantity::NormalMatrix | Quantity::WorldNormalMatrix => mat(3),
            Quantity::NumLights | Quantity::Light(_, LightQuantity::Type) => {
                GlslType::Scalar(ScalarKind::Int)
            }
            Quantity::ViewportSize => GlslType::Vector(ScalarKind::Float, 2),
            Quantity::MaterialShininess => GlslType::Scalar(ScalarKind::Float),
            Quantity::Lights(_) => return None,
            _ => vec3,
        })
    }

    /// The element type of a light array.
    pub fn element(array: LightArray) -> GlslType {
        match array {
            LightArray::Types => GlslType::Scalar(ScalarKind::Int),
            _ => GlslType::Vector(ScalarKind::Float, 3),
        }
    }

    /// Whether the quantity fits a uniform of type `ty`.
    pub fn fits(self, ty: &GlslType) -> bool {
        match (self, ty) {
            (Quantity::Lights(a), GlslType::Array(e, _)) => **e == Self::element(a),
            (Quantity::Lights(_), _) => false,
            _ => self.glsl_type().as_ref() == Some(ty),
        }
    }
}

impl Quantity {
    /// The element type of a light array quantity (the type of any other).
    pub(super) fn element_of(q: Quantity) -> GlslType {
        match q {
            Quantity::Lights(a) => Self::element(a),
            _ => q.glsl_type().expect("not an array"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantity_names_round_trip_and_light_indices_parse() {
        for (q, n) in NAMED {
            assert_eq!(Quantity::from_name(n), Some(q), "{n}");
        }
        assert_eq!(
            Quantity::from_name("light0_position_model"),
            Some(Quantity::Light(0, LightQuantity::PositionModel))
        );
        assert_eq!(
            Quantity::from_name("light12_type"),
            Some(Quantity::Light(12, LightQuantity::Type))
        );
        for bad in [
            "light_position",
            "light01_diffuse",
            "lightx_diffuse",
            "light0",
            "modelview",
        ] {
            assert_eq!(Quantity::from_name(bad), None, "{bad}");
        }
    }
}
