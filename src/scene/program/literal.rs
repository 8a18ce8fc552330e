//! Literal uniform values as a scene file writes them, and their
//! conversion to the uniform's type.

use glint_glsl::{GlslType, ScalarKind, Value};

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
                return Err("a sampler2D is bound to a texture table \
                            { texture = \"file.png\" }, not a literal"
                    .into());
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
