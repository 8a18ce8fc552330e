//! GLSL built-in functions (naga `MathFunction`s) lowered to scalar
//! instructions, with GLSL's definitions and a fixed evaluation order:
//! `dot(x, y) = ((x0·y0 + x1·y1) + x2·y2) + x3·y3`, `length(x) = sqrt(dot(x, x))`,
//! `normalize(x) = x / length(x)`, `distance = length(p0 − p1)`,
//! `reflect(I, N) = I − (2·dot(N, I))·N`, `refract` as in GLSL §8.5,
//! `faceforward(N, I, Nref) = dot(Nref, I) < 0 ? N : −N`,
//! `(M·v)_r = Σ_c M[c][r]·v[c]` (c ascending), `(v·M)_c = dot(v, M[c])`,
//! `cross` as `(a1·b2 − b1·a2, a2·b0 − b2·a0, a0·b1 − b0·a1)`,
//! `determinant` by cofactor expansion along the first column, `inverse`
//! as adjugate / determinant.

use super::expr::{Fx, inner, regs};
use super::{Cx, scalar_kind};
use crate::code::{Inst, Reg};
use crate::error::ShaderError;
use crate::kernels::Alu;
use crate::types::ScalarKind;
use naga::{Expression as E, Handle, MathFunction as M, TypeInner as T};

type R = Result<Vec<Reg>, ShaderError>;

pub(crate) fn math(
    cx: &mut Cx,
    fx: &mut Fx,
    h: Handle<E>,
    fun: M,
    args: [Option<Handle<E>>; 4],
) -> R {
    let span = fx.span(h);
    let mut a: Vec<Vec<Reg>> = Vec::new();
    for x in args.iter().flatten() {
        a.push(regs(cx, fx, *x)?);
    }
    let kind = args[0]
        .map(|x| scalar_kind(inner(cx, fx, x)).unwrap_or(ScalarKind::Float))
        .unwrap_or(ScalarKind::Float);
    let t0 = args[0].map(|x| inner(cx, fx, x).clone());
    let n = a[0].len();
    let map1 =
        |cx: &mut Cx, op: Alu, x: &[Reg]| -> R { x.iter().map(|&r| cx.alu(op, &[r])).collect() };
    let bc = |v: &Vec<Reg>, i: usize| if v.len() == 1 { v[0] } else { v[i] };
    let map2 = |cx: &mut Cx, op: Alu, x: &Vec<Reg>, y: &Vec<Reg>| -> R {
        (0..x.len().max(y.len()))
            .map(|i| cx.alu(op, &[bc(x, i), bc(y, i)]))
            .collect()
    };
    let map3 = |cx: &mut Cx, op: Alu, x: &Vec<Reg>, y: &Vec<Reg>, z: &Vec<Reg>| -> R {
        (0..x.len().max(y.len()).max(z.len()))
            .map(|i| cx.alu(op, &[bc(x, i), bc(y, i), bc(z, i)]))
            .collect()
    };
    use ScalarKind::*;
    let pick = |f: Alu, i: Alu, u: Alu| match kind {
        Float => f,
        Int => i,
        _ => u,
    };
    Ok(match fun {
        M::Abs => map1(cx, if kind == Float { Alu::FAbs } else { Alu::IAbs }, &a[0])?,
        M::Sign => map1(
            cx,
            if kind == Float {
                Alu::FSign
            } else {
                Alu::ISign
            },
            &a[0],
        )?,
        M::Min => map2(cx, pick(Alu::FMin, Alu::IMin, Alu::UMin), &a[0], &a[1])?,
        M::Max => map2(cx, pick(Alu::FMax, Alu::IMax, Alu::UMax), &a[0], &a[1])?,
        M::Clamp => map3(
            cx,
            pick(Alu::FClamp, Alu::IClamp, Alu::UClamp),
            &a[0],
            &a[1],
            &a[2],
        )?,
        M::Saturate => {
            let (z, o) = (vec![cx.kf(0.0)], vec![cx.kf(1.0)]);
            map3(cx, Alu::FClamp, &a[0], &z, &o)?
        }
        M::Cos => map1(cx, Alu::FCos, &a[0])?,
        M::Sin => map1(cx, Alu::FSin, &a[0])?,
        M::Tan => map1(cx, Alu::FTan, &a[0])?,
        M::Cosh => map1(cx, Alu::FCosh, &a[0])?,
        M::Sinh => map1(cx, Alu::FSinh, &a[0])?,
        M::Tanh => map1(cx, Alu::FTanh, &a[0])?,
        M::Acos => map1(cx, Alu::FAcos, &a[0])?,
        M::Asin => map1(cx, Alu::FAsin, &a[0])?,
        M::Atan => map1(cx, Alu::FAtan, &a[0])?,
        M::Atan2 => map2(cx, Alu::FAtan2, &a[0], &a[1])?,
        M::Asinh => map1(cx, Alu::FAsinh, &a[0])?,
        M::Acosh => map1(cx, Alu::FAcosh, &a[0])?,
        M::Atanh => map1(cx, Alu::FAtanh, &a[0])?,
        M::Radians => map1(cx, Alu::FRadians, &a[0])?,
        M::Degrees => map1(cx, Alu::FDegrees, &a[0])?,
        M::Ceil => map1(cx, Alu::FCeil, &a[0])?,
        M::Floor => map1(cx, Alu::FFloor, &a[0])?,
        M::Round => map1(cx, Alu::FRound, &a[0])?,
        M::Fract => map1(cx, Alu::FFract, &a[0])?,
        M::Trunc => map1(cx, Alu::FTrunc, &a[0])?,
        M::Exp => map1(cx, Alu::FExp, &a[0])?,
        M::Exp2 => map1(cx, Alu::FExp2, &a[0])?,
        M::Log => map1(cx, Alu::FLog, &a[0])?,
        M::Log2 => map1(cx, Alu::FLog2, &a[0])?,
        M::Pow => map2(cx, Alu::FPow, &a[0], &a[1])?,
        M::Sqrt => map1(cx, Alu::FSqrt, &a[0])?,
        M::InverseSqrt => map1(cx, Alu::FInvSqrt, &a[0])?,
        M::Fma => map3(cx, Alu::FFma, &a[0], &a[1], &a[2])?,
        M::Step => map2(cx, Alu::FStep, &a[0], &a[1])?,
        M::SmoothStep => map3(cx, Alu::FSmoothStep, &a[0], &a[1], &a[2])?,
        M::Mix => {
            let sel_is_bool = args[2].is_some_and(|x| scalar_kind(inner(cx, fx, x)) == Some(Bool));
            if sel_is_bool {
                // mix(x, y, b) = b ? y : x
                map3(cx, Alu::Select, &a[2], &a[1], &a[0])?
            } else {
                map3(cx, Alu::FMix, &a[0], &a[1], &a[2])?
            }
        }
        M::Dot => vec![dot(cx, &a[0], &a[1], kind)?],
        M::Length => vec![length(cx, &a[0])?],
        M::Distance => {
            let d = map2(cx, Alu::FSub, &a[0], &a[1])?;
            vec![length(cx, &d)?]
        }
        M::Normalize
            if cx.opts.fuse
                && (2..=4).contains(&n)
                && !a[0].iter().all(|r| cx.konst.contains_key(r)) =>
        {
            let outs = cx.regs(n)?;
            let args = cx.ext.len() as u32;
            cx.ext.extend(&a[0]);
            cx.ext.extend(&outs);
            let inst = Inst::Normalize { args, n: n as u8 };
            cx.emit_value(inst, &a[0], &outs)?;
            outs
        }
        M::Normalize => {
            let l = length(cx, &a[0])?;
            a[0].iter()
                .map(|&x| cx.alu(Alu::FDiv, &[x, l]))
                .collect::<R>()?
        }
        M::Cross => {
            let (x, y) = (&a[0], &a[1]);
            let mut out = Vec::new();
            for (i, j) in [(1, 2), (2, 0), (0, 1)] {
                let p = cx.alu(Alu::FMul, &[x[i], y[j]])?;
                let q = cx.alu(Alu::FMul, &[y[i], x[j]])?;
                out.push(cx.alu(Alu::FSub, &[p, q])?);
            }
            out
        }
        M::Reflect => {
            let (i, nn) = (&a[0], &a[1]);
            let d = dot(cx, nn, i, Float)?;
            let two = cx.kf(2.0);
            let t = cx.alu(Alu::FMul, &[two, d])?;
            let mut out = Vec::new();
            for c in 0..n {
                let s = cx.alu(Alu::FMul, &[t, nn[c]])?;
                out.push(cx.alu(Alu::FSub, &[i[c], s])?);
            }
            out
        }
        M::Refract => {
            let (i, nn, eta) = (&a[0], &a[1], a[2][0]);
            let d = dot(cx, nn, i, Float)?;
            let one = cx.kf(1.0);
            let d2 = cx.alu(Alu::FMul, &[d, d])?;
            let om = cx.alu(Alu::FSub, &[one, d2])?;
            let e2 = cx.alu(Alu::FMul, &[eta, eta])?;
            let e2om = cx.alu(Alu::FMul, &[e2, om])?;
            let k = cx.alu(Alu::FSub, &[one, e2om])?;
            let zero = cx.kf(0.0);
            let neg = cx.alu(Alu::FLt, &[k, zero])?;
            let sk = cx.alu(Alu::FSqrt, &[k])?;
            let ed = cx.alu(Alu::FMul, &[eta, d])?;
            let f = cx.alu(Alu::FAdd, &[ed, sk])?;
            let mut out = Vec::new();
            for c in 0..n {
                let ei = cx.alu(Alu::FMul, &[eta, i[c]])?;
                let fnn = cx.alu(Alu::FMul, &[f, nn[c]])?;
                let r = cx.alu(Alu::FSub, &[ei, fnn])?;
                out.push(cx.alu(Alu::Select, &[neg, zero, r])?);
            }
            out
        }
        M::FaceForward => {
            let d = dot(cx, &a[2], &a[1], Float)?;
            let zero = cx.kf(0.0);
            let lt = cx.alu(Alu::FLt, &[d, zero])?;
            let mut out = Vec::new();
            for &x in &a[0] {
                let neg = cx.alu(Alu::FNeg, &[x])?;
                out.push(cx.alu(Alu::Select, &[lt, x, neg])?);
            }
            out
        }
        M::Outer => {
            let mut out = Vec::new();
            for &y in &a[1] {
                for &x in &a[0] {
                    out.push(cx.alu(Alu::FMul, &[x, y])?);
                }
            }
            out
        }
        M::Transpose => match t0 {
            Some(T::Matrix { columns, rows, .. }) => {
                let (c, r) = (columns as usize, rows as usize);
                (0..r)
                    .flat_map(|i| (0..c).map(move |j| (i, j)))
                    .map(|(i, j)| a[0][j * r + i])
                    .collect()
            }
            _ => return Err(cx.fail(span, "transpose of a non-matrix")),
        },
        M::Determinant => {
            let m = square(cx, &a[0], n, span)?;
            vec![det(cx, &m)?]
        }
        M::Inverse => {
            let m = square(cx, &a[0], n, span)?;
            inverse(cx, &m)?
        }
        other => {
            return Err(cx.fail(
                span,
                format!("unsupported: {}", format!("{other:?}").to_lowercase()),
            ));
        }
    })
}

pub(crate) fn dot(cx: &mut Cx, x: &[Reg], y: &[Reg], kind: ScalarKind) -> Result<Reg, ShaderError> {
    let (mul, add) = if kind == ScalarKind::Float {
        (Alu::FMul, Alu::FAdd)
    } else {
        (Alu::IMul, Alu::IAdd)
    };
    let mut acc = cx.alu(mul, &[x[0], y[0]])?;
    for i in 1..x.len() {
        let p = cx.alu(mul, &[x[i], y[i]])?;
        acc = cx.alu(add, &[acc, p])?;
    }
    Ok(acc)
}

fn length(cx: &mut Cx, x: &[Reg]) -> Result<Reg, ShaderError> {
    if x.len() == 1 {
        return cx.alu(Alu::FAbs, &[x[0]]);
    }
    let d = dot(cx, x, x, ScalarKind::Float)?;
    cx.alu(Alu::FSqrt, &[d])
}

/// `M·v` for a matrix of `c` columns × `r` rows (column-major registers).
pub(crate) fn mat_vec(cx: &mut Cx, m: &[Reg], c: usize, r: usize, v: &[Reg]) -> R {
    let mut out = Vec::with_capacity(r);
    for row in 0..r {
        let mut acc = cx.alu(Alu::FMul, &[m[row], v[0]])?;
        for col in 1..c {
            let p = cx.alu(Alu::FMul, &[m[col * r + row], v[col]])?;
            acc = cx.alu(Alu::FAdd, &[acc, p])?;
        }
        out.push(acc);
    }
    Ok(out)
}

/// `v·M` for a matrix of `c` columns × `r` rows: one dot per column.
pub(crate) fn vec_mat(cx: &mut Cx, v: &[Reg], m: &[Reg], c: usize, r: usize) -> R {
    (0..c)
        .map(|col| dot(cx, v, &m[col * r..(col + 1) * r], ScalarKind::Float))
        .collect()
}

/// Rows of a square matrix: `m[row][col]`.
fn square(cx: &Cx, regs: &[Reg], n: usize, span: naga::Span) -> Result<Vec<Vec<Reg>>, ShaderError> {
    let k = (n as f64).sqrt() as usize;
    if k * k != n || !(2..=4).contains(&k) {
        return Err(cx.fail(span, "determinant/inverse of a non-square matrix"));
    }
    Ok((0..k)
        .map(|row| (0..k).map(|col| regs[col * k + row]).collect())
        .collect())
}

fn minor(m: &[Vec<Reg>], skip_row: usize, skip_col: usize) -> Vec<Vec<Reg>> {
    m.iter()
        .enumerate()
        .filter(|(r, _)| *r != skip_row)
        .map(|(_, row)| {
            row.iter()
                .enumerate()
                .filter(|(c, _)| *c != skip_col)
                .map(|(_, &x)| x)
                .collect()
        })
        .collect()
}

/// Determinant by cofactor expansion along the first column.
fn det(cx: &mut Cx, m: &[Vec<Reg>]) -> Result<Reg, ShaderError> {
    if m.len() == 2 {
        let p = cx.alu(Alu::FMul, &[m[0][0], m[1][1]])?;
        let q = cx.alu(Alu::FMul, &[m[1][0], m[0][1]])?;
        return cx.alu(Alu::FSub, &[p, q]);
    }
    let mut acc: Option<Reg> = None;
    for row in 0..m.len() {
        let sub = det(cx, &minor(m, row, 0))?;
        let term = cx.alu(Alu::FMul, &[m[row][0], sub])?;
        acc = Some(match acc {
            None => term,
            Some(a) if row % 2 == 1 => cx.alu(Alu::FSub, &[a, term])?,
            Some(a) => cx.alu(Alu::FAdd, &[a, term])?,
        });
    }
    Ok(acc.unwrap_or_else(|| cx.kf(0.0)))
}

/// Adjugate / determinant, as column-major registers.
fn inverse(cx: &mut Cx, m: &[Vec<Reg>]) -> R {
    let k = m.len();
    let d = det(cx, m)?;
    let mut out = vec![0; k * k];
    for row in 0..k {
        for col in 0..k {
            // inverse[row][col] = cofactor(col, row) / det
            let sub = minor(m, col, row);
            let c = if sub.len() == 1 {
                sub[0][0]
            } else {
                det(cx, &sub)?
            };
            let signed = if (row + col) % 2 == 1 {
                cx.alu(Alu::FNeg, &[c])?
            } else {
                c
            };
            out[col * k + row] = cx.alu(Alu::FDiv, &[signed, d])?;
        }
    }
    Ok(out)
}
