//! Uniform values and their type check.
//!
//! [`crate::Program::bind`] takes name → [`Value`] and returns a [`Bound`]:
//! every active uniform must be given, with a value of its type (a float
//! uniform also takes an integer literal, as TOML writes `3`); an array
//! takes up to its length of elements (the rest are zero); a struct takes
//! every member by name; a `sampler2D` takes a texture unit. Names the
//! program does not read are warnings, not errors.

use crate::code::Reg;
use crate::error::BindError;
use crate::types::{GlslType, ScalarKind};

/// A uniform's value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Float(f32),
    Int(i32),
    Uint(u32),
    Bool(bool),
    /// `vecN`.
    Vec(Vec<f32>),
    /// `ivecN`.
    IVec(Vec<i32>),
    /// `uvecN`.
    UVec(Vec<u32>),
    /// `bvecN`.
    BVec(Vec<bool>),
    /// `matN` / `matCxR`: the columns (column-major).
    Mat(Vec<Vec<f32>>),
    /// `T[n]`: up to n elements.
    Array(Vec<Value>),
    /// A struct: every member by name.
    Struct(Vec<(String, Value)>),
    /// `sampler2D`: a texture unit.
    Sampler(u32),
}

impl Value {
    fn describe(&self) -> String {
        match self {
            Value::Float(_) => "float".into(),
            Value::Int(_) => "int".into(),
            Value::Uint(_) => "uint".into(),
            Value::Bool(_) => "bool".into(),
            Value::Vec(v) => format!("vec{}", v.len()),
            Value::IVec(v) => format!("ivec{}", v.len()),
            Value::UVec(v) => format!("uvec{}", v.len()),
            Value::BVec(v) => format!("bvec{}", v.len()),
            Value::Mat(c) => format!("{} columns of {}", c.len(), c.first().map_or(0, Vec::len)),
            Value::Array(a) => format!("an array of {}", a.len()),
            Value::Struct(_) => "a struct".into(),
            Value::Sampler(_) => "a texture unit".into(),
        }
    }
}

/// Uniform values laid out for both stages, ready to run.
#[derive(Clone, Debug, Default)]
pub struct Bound {
    pub(crate) stages: [StageWords; 2],
    /// Bound names the program does not read, and names it does not declare.
    pub warnings: Vec<String>,
}

#[derive(Clone, Debug, Default)]
pub(crate) struct StageWords {
    /// (register, word) pairs to write before running.
    pub words: Vec<(Reg, u32)>,
    /// Texture unit per sampler index.
    pub units: Vec<u32>,
}

/// The words of `v` as a `ty`, in layout order.
pub(crate) fn flatten(ty: &GlslType, v: &Value) -> Result<Vec<u32>, String> {
    let mismatch = || Err(format!("expected {ty}, got {}", v.describe()));
    let fw = |x: f32| x.to_bits();
    let bw = |b: bool| if b { u32::MAX } else { 0 };
    Ok(match (ty, v) {
        (GlslType::Scalar(ScalarKind::Float), Value::Float(x)) => vec![fw(*x)],
        (GlslType::Scalar(ScalarKind::Float), Value::Int(i)) => vec![fw(*i as f32)],
        (GlslType::Scalar(ScalarKind::Int), Value::Int(i)) => vec![*i as u32],
        (GlslType::Scalar(ScalarKind::Uint), Value::Uint(u)) => vec![*u],
        (GlslType::Scalar(ScalarKind::Uint), Value::Int(i)) if *i >= 0 => vec![*i as u32],
        (GlslType::Scalar(ScalarKind::Bool), Value::Bool(b)) => vec![bw(*b)],
        (GlslType::Vector(ScalarKind::Float, n), Value::Vec(x)) if x.len() == *n as usize => {
            x.iter().map(|&x| fw(x)).collect()
        }
        (GlslType::Vector(ScalarKind::Int, n), Value::IVec(x)) if x.len() == *n as usize => {
            x.iter().map(|&x| x as u32).collect()
        }
        (GlslType::Vector(ScalarKind::Uint, n), Value::UVec(x)) if x.len() == *n as usize => {
            x.clone()
        }
        (GlslType::Vector(ScalarKind::Bool, n), Value::BVec(x)) if x.len() == *n as usize => {
            x.iter().map(|&b| bw(b)).collect()
        }
        (GlslType::Matrix { columns, rows }, Value::Mat(cols))
            if cols.len() == *columns as usize
                && cols.iter().all(|c| c.len() == *rows as usize) =>
        {
            cols.iter().flatten().map(|&x| fw(x)).collect()
        }
        (GlslType::Array(t, n), Value::Array(items)) => {
            if items.len() > *n as usize {
                return Err(format!("expected {ty}, got {} elements", items.len()));
            }
            let mut out = Vec::with_capacity(ty.components());
            for (i, it) in items.iter().enumerate() {
                out.extend(flatten(t, it).map_err(|e| format!("element {i}: {e}"))?);
            }
            out.resize(ty.components(), 0);
            out
        }
        (GlslType::Struct { members, .. }, Value::Struct(given)) => {
            let mut out = Vec::new();
            for (name, t) in members {
                let Some((_, mv)) = given.iter().find(|(n, _)| n == name) else {
                    return Err(format!("member `{name}` ({t}) is missing"));
                };
                out.extend(flatten(t, mv).map_err(|e| format!("member `{name}`: {e}"))?);
            }
            if let Some((extra, _)) = given
                .iter()
                .find(|(n, _)| !members.iter().any(|(m, _)| m == n))
            {
                return Err(format!("{ty} has no member `{extra}`"));
            }
            out
        }
        (GlslType::Sampler2D, Value::Sampler(u)) => vec![*u],
        (GlslType::Sampler2D, Value::Int(i)) if *i >= 0 => vec![*i as u32],
        _ => return mismatch(),
    })
}

pub(crate) fn err(uniform: &str, message: impl Into<String>) -> BindError {
    BindError {
        uniform: uniform.to_string(),
        message: message.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flattens_and_refuses() {
        let m3 = GlslType::Matrix {
            columns: 3,
            rows: 3,
        };
        let cols = vec![
            vec![1.0, 2.0, 3.0],
            vec![4.0, 5.0, 6.0],
            vec![7.0, 8.0, 9.0],
        ];
        let w = flatten(&m3, &Value::Mat(cols)).unwrap();
        assert_eq!(f32::from_bits(w[3]), 4.0);
        let v3 = GlslType::Vector(ScalarKind::Float, 3);
        assert_eq!(
            flatten(&v3, &Value::Float(1.0)).unwrap_err(),
            "expected vec3, got float"
        );
        let arr = GlslType::Array(Box::new(v3), 4);
        let w = flatten(&arr, &Value::Array(vec![Value::Vec(vec![1.0, 2.0, 3.0])])).unwrap();
        assert_eq!(w.len(), 12);
        assert_eq!(w[3], 0);
    }
}
