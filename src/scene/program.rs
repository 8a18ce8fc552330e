//! A scene's own GLSL program (the `[shader]` table of
//! docs/conventions.md, "Scene-supplied programs"): plain data, the
//! quantity names glint supplies, and the check of the bindings against
//! what the program declares.
//!
//! The loader ([`crate::scene::toml`]) reads the table into a
//! [`ShaderProgram`] and calls [`ShaderProgram::check`] before anything is
//! rendered: every active attribute and uniform must be bound (an error
//! naming it), a quantity or literal must fit the uniform's type, and a
//! binding the program does not read is a warning. The backends
//! ([`crate::glsl`]) compile it again and compute the quantities per draw.

use glint_glsl::{GlslType, Program, ScalarKind, Source, Value};

/// A shader stage's file: its path (for messages) and its text.
#[derive(Debug, Clone, PartialEq)]
pub struct ShaderFile {
    /// The path as messages name it.
    pub path: String,
    /// The GLSL source.
    pub text: String,
}

/// Where a vertex attribute's values come from (model space).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AttributeSource {
    /// The mesh's positions (3 components).
    Position,
    /// The mesh's normals, or the area-weighted ones normalized (3).
    Normal,
    /// TEXCOORD_0 (2).
    Uv0,
    /// TEXCOORD_1 (2).
    Uv1,
    /// TANGENT (4).
    Tangent,
    /// COLOR_0, default (1, 1, 1, 1) (4).
    Color,
}

impl AttributeSource {
    /// Every source, with its scene-file name.
    pub const ALL: [(AttributeSource, &'static str); 6] = [
        (AttributeSource::Position, "position"),
        (AttributeSource::Normal, "normal"),
        (AttributeSource::Uv0, "uv0"),
        (AttributeSource::Uv1, "uv1"),
        (AttributeSource::Tangent, "tangent"),
        (AttributeSource::Color, "color"),
    ];

    /// The source called `name` in a scene file.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().find(|(_, n)| *n == name).map(|(s, _)| *s)
    }

    /// Its scene-file name.
    pub fn name(self) -> &'static str {
        Self::ALL.iter().find(|(s, _)| *s == self).unwrap().1
    }

    /// Why glint's meshes cannot feed it today, if they cannot.
    pub fn unavailable(self) -> Option<&'static str> {
        match self {
            AttributeSource::Position | AttributeSource::Normal | AttributeSource::Color => None,
            AttributeSource::Uv0 | AttributeSource::Uv1 | AttributeSource::Tangent => Some(
                "glint's meshes carry no texture coordinates or tangents yet (only position, normal and color)",
            ),
        }
    }
}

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

/// A literal uniform value as the scene file writes it.
#[derive(Debug, Clone, PartialEq)]
pub enum Literal {
    Int(i64),
    Float(f64),
    Bool(bool),
    Array(Vec<Literal>),
}

impl Literal {
    fn describe(&self) -> String {
        match self {
            Literal::Int(i) => format!("the integer {i}"),
            Literal::Float(f) => format!("the number {f}"),
            Literal::Bool(b) => format!("the boolean {b}"),
            Literal::Array(a) => format!("an array of {} items", a.len()),
        }
    }

    /// The value for a uniform of type `ty` (floats are rounded to f32):
    /// numbers and bools for scalars, arrays of N for vecN, N arrays of R
    /// (the columns) for matNxR, up to the length for arrays.
    pub fn to_value(&self, ty: &GlslType) -> Result<Value, String> {
        let bad = || Err(format!("expected {ty}, got {}", self.describe()));
        let items = |n: usize| -> Result<&[Literal], String> {
            match self {
                Literal::Array(a) if a.len() == n => Ok(a),
                _ => Err(format!(
                    "expected {ty} ({n} items), got {}",
                    self.describe()
                )),
            }
        };
        let scalar = |k: ScalarKind, l: &Literal| -> Result<Value, String> {
            l.to_value(&GlslType::Scalar(k))
        };
        Ok(match ty {
            GlslType::Scalar(k) => match (k, self) {
                (ScalarKind::Float, Literal::Float(x)) => Value::Float(*x as f32),
                (ScalarKind::Float, Literal::Int(i)) => Value::Float(*i as f32),
                (ScalarKind::Int, Literal::Int(i)) => match i32::try_from(*i) {
                    Ok(v) => Value::Int(v),
                    Err(_) => return Err(format!("{i} does not fit an int")),
                },
                (ScalarKind::Uint, Literal::Int(i)) => match u32::try_from(*i) {
                    Ok(v) => Value::Uint(v),
                    Err(_) => return Err(format!("{i} does not fit a uint")),
                },
                (ScalarKind::Bool, Literal::Bool(b)) => Value::Bool(*b),
                _ => return bad(),
            },
            GlslType::Vector(k, n) => {
                let vals: Vec<Value> = items(*n as usize)?
                    .iter()
                    .map(|l| scalar(*k, l))
                    .collect::<Result<_, _>>()?;
                let f = |v: &Value| match v {
                    Value::Float(x) => *x,
                    _ => 0.0,
                };
                match k {
                    ScalarKind::Float => Value::Vec(vals.iter().map(f).collect()),
                    ScalarKind::Int => Value::IVec(
                        vals.iter()
                            .map(|v| if let Value::Int(i) = v { *i } else { 0 })
                            .collect(),
                    ),
                    ScalarKind::Uint => Value::UVec(
                        vals.iter()
                            .map(|v| if let Value::Uint(i) = v { *i } else { 0 })
                            .collect(),
                    ),
                    ScalarKind::Bool => Value::BVec(
                        vals.iter()
                            .map(|v| matches!(v, Value::Bool(true)))
                            .collect(),
                    ),
                }
            }
            GlslType::Matrix { columns, rows } => {
                let column = GlslType::Vector(ScalarKind::Float, *rows);
                let cols = items(*columns as usize)?
                    .iter()
                    .map(|c| match c.to_value(&column)? {
                        Value::Vec(v) => Ok(v),
                        _ => unreachable!("a float vector literal is a Vec"),
                    })
                    .collect::<Result<_, String>>()?;
                Value::Mat(cols)
            }
            GlslType::Array(e, n) => match self {
                Literal::Array(a) if a.len() <= *n as usize => Value::Array(
                    a.iter()
                        .enumerate()
                        .map(|(i, l)| l.to_value(e).map_err(|m| format!("item {i}: {m}")))
                        .collect::<Result<_, _>>()?,
                ),
                _ => {
                    return Err(format!(
                        "expected {ty} (up to {n} items), got {}",
                        self.describe()
                    ));
                }
            },
            GlslType::Struct { .. } => {
                return Err(format!("{ty} is a struct: a scene cannot bind structs"));
            }
            GlslType::Sampler2D => {
                return Err("sampler2D uniforms cannot be bound yet: glint's shader \
                            backend has no texture binding"
                    .into());
            }
        })
    }
}

/// What a uniform is bound to.
#[derive(Debug, Clone, PartialEq)]
pub enum UniformSource {
    Quantity(Quantity),
    Literal(Literal),
}

/// A scene's own vertex + fragment program and its bindings.
#[derive(Debug, Clone, PartialEq)]
pub struct ShaderProgram {
    pub vertex: ShaderFile,
    pub fragment: ShaderFile,
    /// Attribute name → source, in file order.
    pub attributes: Vec<(String, AttributeSource)>,
    /// Uniform name → source, in file order.
    pub uniforms: Vec<(String, UniformSource)>,
}

/// A binding problem found by [`ShaderProgram::check`]: the `[shader]`
/// key it concerns (`attributes.aPos`, `uniforms.Ka`, or `vertex` for the
/// program itself) and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct BindingProblem {
    pub key: String,
    pub message: String,
}

impl ShaderProgram {
    /// Compiles both stages (an error is `file:line:col: message`).
    pub fn compile(&self) -> Result<Program, String> {
        let src = |f: &ShaderFile| Source::new(f.path.clone(), f.text.clone());
        Program::compile(src(&self.vertex), src(&self.fragment)).map_err(|e| e.to_string())
    }

    /// The uniform binding named `name`.
    pub fn uniform(&self, name: &str) -> Option<&UniformSource> {
        self.uniforms
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, s)| s)
    }

    /// The attribute binding named `name`.
    pub fn attribute(&self, name: &str) -> Option<AttributeSource> {
        self.attributes
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, s)| *s)
    }

    /// Checks the bindings against `program` (this one, compiled) for a
    /// scene with `lights` lights: `Err` with the first problem, else the
    /// warnings (keys bound to nothing the program reads).
    pub fn check(
        &self,
        program: &Program,
        lights: usize,
    ) -> Result<Vec<BindingProblem>, BindingProblem> {
        let refl = program.reflection();
        let problem = |key: String, message: String| BindingProblem { key, message };
        let mut warnings = Vec::new();
        for a in &refl.attributes {
            let key = format!("attributes.{}", a.name);
            match self.attribute(&a.name) {
                None if a.active => {
                    return Err(problem(
                        key,
                        format!(
                            "attribute `{}` ({}) is not bound: add `{} = \"position\"` (or normal, uv0, uv1, tangent, color)",
                            a.name, a.ty, a.name
                        ),
                    ));
                }
                None => {}
                Some(src) => {
                    let ok = matches!(&a.ty, GlslType::Scalar(ScalarKind::Float))
                        || matches!(&a.ty, GlslType::Vector(ScalarKind::Float, _));
                    if !ok {
                        return Err(problem(
                            key,
                            format!(
                                "attribute `{}` is a {}: only float and vecN attributes are fed",
                                a.name, a.ty
                            ),
                        ));
                    }
                    if let (true, Some(why)) = (a.active, src.unavailable()) {
                        return Err(problem(
                            key,
                            format!("`{}` cannot be fed: {why}", src.name()),
                        ));
                    }
                    if !a.active {
                        warnings.push(problem(
                            key,
                            format!(
                                "attribute `{}` is bound but not used by the program",
                                a.name
                            ),
                        ));
                    }
                }
            }
        }
        for (name, _) in &self.attributes {
            if !refl.attributes.iter().any(|a| &a.name == name) {
                warnings.push(problem(
                    format!("attributes.{name}"),
                    format!("the program declares no attribute `{name}`"),
                ));
            }
        }
        for u in &refl.uniforms {
            let key = format!("uniforms.{}", u.name);
            match self.uniform(&u.name) {
                None if u.active => {
                    return Err(problem(
                        key,
                        format!(
                            "uniform `{}` ({}) is not bound: give a quantity name or a literal",
                            u.name, u.ty
                        ),
                    ));
                }
                None => {}
                Some(src) => {
                    match src {
                        UniformSource::Quantity(q) => {
                            if !q.fits(&u.ty) {
                                let has = match q.glsl_type() {
                                    Some(t) => t.to_string(),
                                    None => format!("an array of {}", Quantity::element_of(*q)),
                                };
                                return Err(problem(
                                    key,
                                    format!(
                                        "uniform `{}` is a {}, but the quantity is a {has}",
                                        u.name, u.ty
                                    ),
                                ));
                            }
                            if let Quantity::Light(n, _) = q {
                                if *n >= lights {
                                    return Err(problem(
                                        key,
                                        format!(
                                            "light {n} does not exist: the scene has {lights} lights"
                                        ),
                                    ));
                                }
                            }
                        }
                        UniformSource::Literal(l) => {
                            l.to_value(&u.ty).map_err(|m| {
                                problem(key.clone(), format!("uniform `{}`: {m}", u.name))
                            })?;
                        }
                    }
                    if !u.active {
                        warnings.push(problem(
                            key,
                            format!("uniform `{}` is bound but not used by the program", u.name),
                        ));
                    }
                }
            }
        }
        for (name, _) in &self.uniforms {
            if refl.uniform(name).is_none() {
                warnings.push(problem(
                    format!("uniforms.{name}"),
                    format!("the program declares no uniform `{name}`"),
                ));
            }
        }
        Ok(warnings)
    }
}

impl Quantity {
    /// The element type of a light array quantity (the type of any other).
    fn element_of(q: Quantity) -> GlslType {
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

    #[test]
    fn literals_take_the_uniforms_type() {
        let f = |x| Literal::Float(x);
        let v3 = GlslType::Vector(ScalarKind::Float, 3);
        let arr = Literal::Array(vec![f(0.9), f(0.2), Literal::Int(1)]);
        assert_eq!(arr.to_value(&v3), Ok(Value::Vec(vec![0.9, 0.2, 1.0])));
        let m2 = GlslType::Matrix {
            columns: 2,
            rows: 2,
        };
        let cols = Literal::Array(vec![
            Literal::Array(vec![f(1.0), f(2.0)]),
            Literal::Array(vec![f(3.0), f(4.0)]),
        ]);
        assert_eq!(
            cols.to_value(&m2),
            Ok(Value::Mat(vec![vec![1.0, 2.0], vec![3.0, 4.0]]))
        );
        assert!(f(1.0).to_value(&v3).is_err());
        assert!(
            Literal::Bool(true)
                .to_value(&GlslType::Scalar(ScalarKind::Float))
                .is_err()
        );
        assert_eq!(
            Literal::Int(3).to_value(&GlslType::Scalar(ScalarKind::Float)),
            Ok(Value::Float(3.0))
        );
    }
}
