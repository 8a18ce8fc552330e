//! GLSL types as the engine sees them, and their flat layout.
//!
//! Every value is a list of scalar components, one register each: a vector
//! is its components in order, a matrix its columns one after another
//! (column-major, `m[c][r]` at `c * rows + r`), an array its elements, a
//! struct its members. [`GlslType::components`] is that length.

use crate::limits;
use std::fmt;

/// The kind of one scalar component. Registers are 32 bits: `Float` is an
/// f32, `Int` an i32, `Uint` a u32, `Bool` all ones (true) or zero.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ScalarKind {
    Float,
    Int,
    Uint,
    Bool,
}

/// A GLSL type of a uniform, attribute, varying or value.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GlslType {
    Scalar(ScalarKind),
    /// `vecN`, `ivecN`, `uvecN`, `bvecN`: kind and size 2..=4.
    Vector(ScalarKind, u8),
    /// `matC` / `matCxR` (float), `columns` columns of `rows` rows.
    Matrix {
        columns: u8,
        rows: u8,
    },
    /// `T[n]`.
    Array(Box<GlslType>, u32),
    /// A user struct: its name and its members in order.
    Struct {
        name: String,
        members: Vec<(String, GlslType)>,
    },
    /// `sampler2D` (bound to a texture unit).
    Sampler2D,
}

impl GlslType {
    /// Number of scalar components (registers); a sampler counts 0.
    pub fn components(&self) -> usize {
        match self {
            GlslType::Scalar(_) => 1,
            GlslType::Vector(_, n) => *n as usize,
            GlslType::Matrix { columns, rows } => (*columns * *rows) as usize,
            GlslType::Array(t, n) => t.components() * *n as usize,
            GlslType::Struct { members, .. } => members.iter().map(|(_, t)| t.components()).sum(),
            GlslType::Sampler2D => 0,
        }
    }

    /// The scalar kind of every component, in layout order.
    pub fn component_kinds(&self) -> Vec<ScalarKind> {
        let mut out = Vec::with_capacity(self.components());
        self.push_kinds(&mut out);
        out
    }

    fn push_kinds(&self, out: &mut Vec<ScalarKind>) {
        match self {
            GlslType::Scalar(k) => out.push(*k),
            GlslType::Vector(k, n) => out.extend(std::iter::repeat_n(*k, *n as usize)),
            GlslType::Matrix { .. } => {
                out.extend(std::iter::repeat_n(ScalarKind::Float, self.components()))
            }
            GlslType::Array(t, n) => (0..*n).for_each(|_| t.push_kinds(out)),
            GlslType::Struct { members, .. } => members.iter().for_each(|(_, t)| t.push_kinds(out)),
            GlslType::Sampler2D => {}
        }
    }

    /// Converts naga's type; refuses by name what the engine does not run.
    pub(crate) fn from_naga(
        module: &naga::Module,
        ty: naga::Handle<naga::Type>,
    ) -> Result<GlslType, String> {
        use naga::TypeInner as T;
        let t = match &module.types[ty].inner {
            T::Scalar(s) => GlslType::Scalar(kind(*s)?),
            T::Vector { size, scalar } => GlslType::Vector(kind(*scalar)?, *size as u8),
            T::Matrix {
                columns,
                rows,
                scalar,
            } => {
                if kind(*scalar)? != ScalarKind::Float {
                    return Err("unsupported: non-float matrix".into());
                }
                GlslType::Matrix {
                    columns: *columns as u8,
                    rows: *rows as u8,
                }
            }
            T::Array { base, size, .. } => {
                let n = match size {
                    naga::ArraySize::Constant(n) => n.get(),
                    _ => return Err("unsupported: runtime-sized array".into()),
                };
                if n as usize > limits::MAX_ARRAY_LEN {
                    return Err(format!(
                        "array of {n} elements exceeds the limit {}",
                        limits::MAX_ARRAY_LEN
                    ));
                }
                GlslType::Array(Box::new(GlslType::from_naga(module, *base)?), n)
            }
            T::Struct { members, .. } => GlslType::Struct {
                name: module.types[ty].name.clone().unwrap_or_default(),
                members: members
                    .iter()
                    .map(|m| {
                        Ok((
                            m.name.clone().unwrap_or_default(),
                            GlslType::from_naga(module, m.ty)?,
                        ))
                    })
                    .collect::<Result<_, String>>()?,
            },
            T::Image {
                dim: naga::ImageDimension::D2,
                arrayed: false,
                class: naga::ImageClass::Sampled { multi: false, .. },
            } => GlslType::Sampler2D,
            other => return Err(format!("unsupported: type {other:?}")),
        };
        if t.components() > limits::MAX_VARIABLE_COMPONENTS {
            return Err(format!(
                "a {t} has {} components (limit {})",
                t.components(),
                limits::MAX_VARIABLE_COMPONENTS
            ));
        }
        Ok(t)
    }
}

fn kind(s: naga::Scalar) -> Result<ScalarKind, String> {
    use naga::ScalarKind as K;
    match (s.kind, s.width) {
        (K::Float, 4) | (K::AbstractFloat, _) => Ok(ScalarKind::Float),
        (K::Sint, 4) | (K::AbstractInt, _) => Ok(ScalarKind::Int),
        (K::Uint, 4) => Ok(ScalarKind::Uint),
        (K::Bool, _) => Ok(ScalarKind::Bool),
        (k, w) => Err(format!("unsupported: {}-bit {k:?}", w * 8)),
    }
}

impl fmt::Display for GlslType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let prefix = |k: &ScalarKind| match k {
            ScalarKind::Float => "",
            ScalarKind::Int => "i",
            ScalarKind::Uint => "u",
            ScalarKind::Bool => "b",
        };
        match self {
            GlslType::Scalar(ScalarKind::Float) => write!(f, "float"),
            GlslType::Scalar(ScalarKind::Int) => write!(f, "int"),
            GlslType::Scalar(ScalarKind::Uint) => write!(f, "uint"),
            GlslType::Scalar(ScalarKind::Bool) => write!(f, "bool"),
            GlslType::Vector(k, n) => write!(f, "{}vec{n}", prefix(k)),
            GlslType::Matrix { columns, rows } if columns == rows => write!(f, "mat{columns}"),
            GlslType::Matrix { columns, rows } => write!(f, "mat{columns}x{rows}"),
            GlslType::Array(t, n) => write!(f, "{t}[{n}]"),
            GlslType::Struct { name, .. } => write!(f, "{name}"),
            GlslType::Sampler2D => write!(f, "sampler2D"),
        }
    }
}
