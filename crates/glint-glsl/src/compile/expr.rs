//! Expressions: naga `Expression`s → register lists and instructions.

use super::{Cx, Place, Val, math, scalar_kind, type_size};
use crate::code::{Inst, Reg};
use crate::error::ShaderError;
use crate::kernels::Alu;
use crate::types::ScalarKind;
use naga::{BinaryOperator as B, Expression as E, Handle, Span, TypeInner as T};
use std::collections::HashMap;

/// One inlined function instance.
pub(crate) struct Fx<'f> {
    pub f: &'f naga::Function,
    pub info: &'f naga::valid::FunctionInfo,
    pub args: Vec<Val>,
    pub locals: HashMap<Handle<naga::LocalVariable>, Val>,
    pub memo: Vec<Option<Val>>,
}

impl Fx<'_> {
    pub fn span(&self, h: Handle<E>) -> Span {
        self.f.expressions.get_span(h)
    }
}

pub(crate) fn inner<'a>(cx: &Cx<'a>, fx: &'a Fx<'_>, h: Handle<E>) -> &'a T {
    fx.info[h].ty.inner_with(&cx.m.types)
}

/// The value of expression `h` (compiled on first use).
pub(crate) fn value(cx: &mut Cx, fx: &mut Fx, h: Handle<E>) -> Result<Val, ShaderError> {
    if let Some(v) = &fx.memo[h.index()] {
        return Ok(v.clone());
    }
    let v = compile_expr(cx, fx, h)?;
    fx.memo[h.index()] = Some(v.clone());
    Ok(v)
}

/// The registers of a value expression.
pub(crate) fn regs(cx: &mut Cx, fx: &mut Fx, h: Handle<E>) -> Result<Vec<Reg>, ShaderError> {
    match value(cx, fx, h)? {
        Val::Regs(r) => Ok(r),
        _ => Err(cx.fail(fx.span(h), "internal error: expected a value")),
    }
}

pub(crate) fn place(cx: &mut Cx, fx: &mut Fx, h: Handle<E>) -> Result<Place, ShaderError> {
    match value(cx, fx, h)? {
        Val::Place(p) => Ok(p),
        _ => Err(cx.fail(fx.span(h), "internal error: expected a pointer")),
    }
}

/// Element layout of an indexable type: (stride, count).
fn elements(m: &naga::Module, t: &T) -> Option<(u32, u32)> {
    Some(match t {
        T::Vector { size, .. } => (1, *size as u32),
        T::Matrix { columns, rows, .. } => (*rows as u32, *columns as u32),
        T::Array {
            base,
            size: naga::ArraySize::Constant(n),
            ..
        } => (type_size(m, &m.types[*base].inner) as u32, n.get()),
        T::Pointer { base, .. } => return elements(m, &m.types[*base].inner),
        T::ValuePointer { size: Some(s), .. } => (1, *s as u32),
        _ => return None,
    })
}

/// (offset, length) of member/element `i` of type `t`.
fn member(m: &naga::Module, t: &T, i: u32) -> Option<(u32, u32)> {
    if let T::Struct { members, .. } = t {
        let off = members
            .iter()
            .take(i as usize)
            .map(|mm| type_size(m, &m.types[mm.ty].inner) as u32)
            .sum();
        return Some((
            off,
            type_size(m, &m.types[members.get(i as usize)?.ty].inner) as u32,
        ));
    }
    if let T::Pointer { base, .. } = t {
        return member(m, &m.types[*base].inner, i);
    }
    let (stride, n) = elements(m, t)?;
    (i < n).then_some((i * stride, stride))
}

fn compile_expr(cx: &mut Cx, fx: &mut Fx, h: Handle<E>) -> Result<Val, ShaderError> {
    let span = fx.span(h);
    let e = fx.f.expressions[h].clone();
    Ok(match e {
        E::Literal(l) => Val::Regs(vec![cx.konst(literal_word(l))]),
        E::Constant(c) => {
            let words = const_words(cx, cx.m.constants[c].init).map_err(|m| cx.fail(span, m))?;
            Val::Regs(words.into_iter().map(|w| cx.konst(w)).collect())
        }
        E::ZeroValue(ty) => Val::Regs(vec![cx.konst(0); type_size(cx.m, &cx.m.types[ty].inner)]),
        E::Compose { components, .. } => {
            let mut out = Vec::new();
            for c in components {
                out.extend(regs(cx, fx, c)?);
            }
            Val::Regs(out)
        }
        E::Splat { size, value: v } => {
            let r = regs(cx, fx, v)?;
            Val::Regs(vec![r[0]; size as usize])
        }
        E::Swizzle {
            size,
            vector,
            pattern,
        } => {
            let r = regs(cx, fx, vector)?;
            Val::Regs(
                pattern[..size as usize]
                    .iter()
                    .map(|&c| r[c as usize])
                    .collect(),
            )
        }
        E::AccessIndex { base, index } => access_static(cx, fx, h, base, index)?,
        E::Access { base, index } => {
            let ir = regs(cx, fx, index)?[0];
            match cx.konst.get(&ir) {
                Some(&k) => access_static(cx, fx, h, base, k)?,
                None => access_dynamic(cx, fx, h, base, ir)?,
            }
        }
        E::FunctionArgument(i) => fx.args[i as usize].clone(),
        E::GlobalVariable(g) => cx
            .globals
            .get(&g)
            .cloned()
            .ok_or_else(|| cx.fail(span, "unknown global"))?,
        E::LocalVariable(l) => fx
            .locals
            .get(&l)
            .cloned()
            .ok_or_else(|| cx.fail(span, "unknown local"))?,
        E::Load { pointer } => {
            if let Some(g) = root_global(fx.f, pointer) {
                cx.used
                    .read_globals
                    .insert(super::globals::global_key(cx.m, g));
            }
            let p = place(cx, fx, pointer)?;
            Val::Regs(load(cx, &p)?)
        }
        E::Unary { op, expr } => {
            let k = scalar_kind(inner(cx, fx, expr)).unwrap_or(ScalarKind::Float);
            let alu = match (op, k) {
                (naga::UnaryOperator::Negate, ScalarKind::Float) => Alu::FNeg,
                (naga::UnaryOperator::Negate, _) => Alu::INeg,
                _ => Alu::Not,
            };
            let r = regs(cx, fx, expr)?;
            Val::Regs(
                r.into_iter()
                    .map(|x| cx.alu(alu, &[x]))
                    .collect::<Result<_, _>>()?,
            )
        }
        E::Binary { op, left, right } => Val::Regs(binary(cx, fx, h, op, left, right)?),
        E::Select {
            condition,
            accept,
            reject,
        } => {
            let (c, a, b) = (
                regs(cx, fx, condition)?,
                regs(cx, fx, accept)?,
                regs(cx, fx, reject)?,
            );
            let out =
                (0..a.len()).map(|i| cx.alu(Alu::Select, &[c[i.min(c.len() - 1)], a[i], b[i]]));
            Val::Regs(out.collect::<Result<_, _>>()?)
        }
        E::Derivative { axis, ctrl, expr } => {
            cx.used.derivatives = true;
            let r = regs(cx, fx, expr)?;
            let fine = ctrl != naga::DerivativeControl::Coarse;
            let mut out = Vec::new();
            for x in r {
                let d = |cx: &mut Cx, y: bool| -> Result<Reg, ShaderError> {
                    let d = cx.reg()?;
                    cx.emit(Inst::Deriv { d, a: x, y, fine })?;
                    Ok(d)
                };
                out.push(match axis {
                    naga::DerivativeAxis::X => d(cx, false)?,
                    naga::DerivativeAxis::Y => d(cx, true)?,
                    naga::DerivativeAxis::Width => {
                        let (dx, dy) = (d(cx, false)?, d(cx, true)?);
                        let (ax, ay) = (cx.alu(Alu::FAbs, &[dx])?, cx.alu(Alu::FAbs, &[dy])?);
                        cx.alu(Alu::FAdd, &[ax, ay])?
                    }
                });
            }
            Val::Regs(out)
        }
        E::Relational { fun, argument } => {
            let r = regs(cx, fx, argument)?;
            use naga::RelationalFunction as R;
            Val::Regs(match fun {
                R::All | R::Any => {
                    let op = if fun == R::All { Alu::And } else { Alu::Or };
                    let mut acc = r[0];
                    for &x in &r[1..] {
                        acc = cx.alu(op, &[acc, x])?;
                    }
                    vec![acc]
                }
                R::IsNan => r
                    .into_iter()
                    .map(|x| cx.alu(Alu::FIsNan, &[x]))
                    .collect::<Result<_, _>>()?,
                R::IsInf => r
                    .into_iter()
                    .map(|x| cx.alu(Alu::FIsInf, &[x]))
                    .collect::<Result<_, _>>()?,
            })
        }
        E::Math {
            fun,
            arg,
            arg1,
            arg2,
            arg3,
        } => Val::Regs(math::math(cx, fx, h, fun, [Some(arg), arg1, arg2, arg3])?),
        E::As { expr, target } => {
            let from = scalar_kind(inner(cx, fx, expr)).unwrap_or(ScalarKind::Float);
            let to = scalar_kind(&T::Scalar(target)).unwrap_or(ScalarKind::Float);
            let op = convert_op(from, to);
            let r = regs(cx, fx, expr)?;
            Val::Regs(match op {
                Some(op) => r
                    .into_iter()
                    .map(|x| cx.alu(op, &[x]))
                    .collect::<Result<_, _>>()?,
                None => r,
            })
        }
        E::Bitcast { expr, .. } => value(cx, fx, expr)?,
        E::CallResult(_) => {
            return Err(cx.fail(span, "internal error: call result before its call"));
        }
        E::ImageSample { .. } => Val::Regs(super::texture::sample(cx, fx, h)?),
        E::ImageLoad { .. } => Val::Regs(super::texture::fetch(cx, fx, h)?),
        E::ImageQuery { .. } => Val::Regs(super::texture::size(cx, fx, h)?),
        E::ArrayLength(_) => return Err(cx.fail(span, "unsupported: runtime array length")),
        other => return Err(cx.fail(span, format!("unsupported: {}", expr_name(&other)))),
    })
}

fn expr_name(e: &E) -> String {
    let s = format!("{e:?}");
    s.split([' ', '(', '{'])
        .next()
        .unwrap_or("expression")
        .to_string()
}

/// The global a pointer expression chain starts from.
pub(crate) fn root_global(
    f: &naga::Function,
    mut h: Handle<E>,
) -> Option<Handle<naga::GlobalVariable>> {
    loop {
        match f.expressions[h] {
            E::GlobalVariable(g) => return Some(g),
            E::Access { base, .. } | E::AccessIndex { base, .. } => h = base,
            _ => return None,
        }
    }
}

fn access_static(
    cx: &mut Cx,
    fx: &mut Fx,
    h: Handle<E>,
    base: Handle<E>,
    index: u32,
) -> Result<Val, ShaderError> {
    let span = fx.span(h);
    let bt = inner(cx, fx, base).clone();
    let (off, len) = member(cx.m, &bt, index)
        .ok_or_else(|| cx.fail(span, format!("index {index} out of range")))?;
    Ok(match value(cx, fx, base)? {
        Val::Regs(r) => Val::Regs(r[off as usize..(off + len) as usize].to_vec()),
        Val::Place(p) => Val::Place(Place {
            offsets: p.offsets.iter().map(|o| o + off).collect(),
            len,
            ..p
        }),
        _ => return Err(cx.fail(span, "unsupported: indexing an opaque value")),
    })
}

fn access_dynamic(
    cx: &mut Cx,
    fx: &mut Fx,
    h: Handle<E>,
    base: Handle<E>,
    idx: Reg,
) -> Result<Val, ShaderError> {
    let span = fx.span(h);
    let bt = inner(cx, fx, base).clone();
    let (stride, n) =
        elements(cx.m, &bt).ok_or_else(|| cx.fail(span, "unsupported: dynamic index here"))?;
    let bv = value(cx, fx, base)?;
    let (p, is_value) = match bv {
        Val::Regs(r) => (Place::whole(r), true),
        Val::Place(p) => (p, false),
        _ => return Err(cx.fail(span, "unsupported: array of samplers")),
    };
    let nk = cx.konst(n - 1);
    let zero = cx.konst(0);
    let clamped = cx.alu(Alu::IClamp, &[idx, zero, nk])?;
    let combined = match p.idx {
        None => clamped,
        Some(old) => {
            let nn = cx.konst(n);
            let scaled = cx.alu(Alu::IMul, &[old, nn])?;
            cx.alu(Alu::IAdd, &[scaled, clamped])?
        }
    };
    let offsets: Vec<u32> = p
        .offsets
        .iter()
        .flat_map(|&o| (0..n).map(move |k| o + k * stride))
        .collect();
    if offsets.len() > crate::limits::MAX_VARIABLE_COMPONENTS {
        return Err(cx.fail(span, "dynamic indexing too wide"));
    }
    let place = Place {
        root: p.root.clone(),
        offsets,
        idx: Some(combined),
        len: stride,
    };
    Ok(if is_value {
        Val::Regs(load(cx, &place)?)
    } else {
        Val::Place(place)
    })
}

/// Reads a place: the registers of its current value (a copy where the
/// variable may change later, see `vars`).
pub(crate) fn load(cx: &mut Cx, p: &Place) -> Result<Vec<Reg>, ShaderError> {
    let mut out = Vec::with_capacity(p.len as usize);
    for c in 0..p.len {
        match p.idx {
            None => {
                let r = p.root[(p.offsets[0] + c) as usize];
                out.push(cx.copy(r)?);
            }
            Some(idx) => {
                let start = cx.cands.len() as u32;
                let cands: Vec<Reg> = p.offsets.iter().map(|o| p.root[(o + c) as usize]).collect();
                for &r in &cands {
                    cx.materialize(r)?;
                }
                let mut ins = cands.clone();
                ins.push(idx);
                cx.cands.extend(cands);
                let d = cx.reg()?;
                let inst = Inst::DynLoad {
                    d,
                    idx,
                    start,
                    n: p.offsets.len() as u32,
                };
                cx.emit_value(inst, &ins, &[d])?;
                out.push(d);
            }
        }
    }
    Ok(out)
}

/// Writes `vals` to a place in the current lanes.
pub(crate) fn store(cx: &mut Cx, p: &Place, vals: &[Reg]) -> Result<(), ShaderError> {
    for c in 0..p.len {
        let src = vals[c as usize];
        match p.idx {
            None => cx.write_var(p.root[(p.offsets[0] + c) as usize], src)?,
            Some(idx) => {
                let start = cx.cands.len() as u32;
                let cands: Vec<Reg> = p.offsets.iter().map(|o| p.root[(o + c) as usize]).collect();
                for &r in &cands {
                    cx.materialize(r)?;
                }
                cx.cands.extend(cands);
                cx.emit(Inst::DynStore {
                    src,
                    idx,
                    start,
                    n: p.offsets.len() as u32,
                })?;
            }
        }
    }
    Ok(())
}

fn convert_op(from: ScalarKind, to: ScalarKind) -> Option<Alu> {
    use ScalarKind::*;
    match (from, to) {
        (Float, Int) => Some(Alu::F2I),
        (Float, Uint) => Some(Alu::F2U),
        (Int, Float) => Some(Alu::I2F),
        (Uint, Float) => Some(Alu::U2F),
        (Bool, Float) => Some(Alu::B2F),
        (Bool, Int | Uint) => Some(Alu::B2I),
        (Float, Bool) => Some(Alu::F2B),
        (Int | Uint, Bool) => Some(Alu::I2B),
        _ => None,
    }
}

fn binary(
    cx: &mut Cx,
    fx: &mut Fx,
    h: Handle<E>,
    op: B,
    left: Handle<E>,
    right: Handle<E>,
) -> Result<Vec<Reg>, ShaderError> {
    let (lt, rt) = (inner(cx, fx, left).clone(), inner(cx, fx, right).clone());
    let (a, b) = (regs(cx, fx, left)?, regs(cx, fx, right)?);
    if op == B::Multiply {
        match (&lt, &rt) {
            (T::Matrix { columns, rows, .. }, T::Vector { .. }) => {
                return math::mat_vec(cx, &a, *columns as usize, *rows as usize, &b);
            }
            (T::Vector { .. }, T::Matrix { columns, rows, .. }) => {
                return math::vec_mat(cx, &a, &b, *columns as usize, *rows as usize);
            }
            (
                T::Matrix {
                    columns: c1,
                    rows: r1,
                    ..
                },
                T::Matrix { columns: c2, .. },
            ) => {
                let (c1, r1, c2) = (*c1 as usize, *r1 as usize, *c2 as usize);
                let mut out = Vec::new();
                for c in 0..c2 {
                    out.extend(math::mat_vec(cx, &a, c1, r1, &b[c * c1..(c + 1) * c1])?);
                }
                return Ok(out);
            }
            _ => {}
        }
    }
    let k = scalar_kind(&lt).unwrap_or(ScalarKind::Float);
    use ScalarKind::*;
    let alu = match (op, k) {
        (B::Add, Float) => Alu::FAdd,
        (B::Subtract, Float) => Alu::FSub,
        (B::Multiply, Float) => Alu::FMul,
        (B::Divide, Float) => Alu::FDiv,
        (B::Modulo, Float) => Alu::FRem,
        (B::Add, _) => Alu::IAdd,
        (B::Subtract, _) => Alu::ISub,
        (B::Multiply, _) => Alu::IMul,
        (B::Divide, Int) => Alu::IDiv,
        (B::Divide, _) => Alu::UDiv,
        (B::Modulo, Int) => Alu::IRem,
        (B::Modulo, _) => Alu::URem,
        (B::Equal, Float) => Alu::FEq,
        (B::NotEqual, Float) => Alu::FNe,
        (B::Less, Float) => Alu::FLt,
        (B::LessEqual, Float) => Alu::FLe,
        (B::Greater, Float) => Alu::FGt,
        (B::GreaterEqual, Float) => Alu::FGe,
        (B::Equal, _) => Alu::IEq,
        (B::NotEqual, _) => Alu::INe,
        (B::Less, Int) => Alu::ILt,
        (B::LessEqual, Int) => Alu::ILe,
        (B::Greater, Int) => Alu::IGt,
        (B::GreaterEqual, Int) => Alu::IGe,
        (B::Less, _) => Alu::ULt,
        (B::LessEqual, _) => Alu::ULe,
        (B::Greater, _) => Alu::UGt,
        (B::GreaterEqual, _) => Alu::UGe,
        (B::And | B::LogicalAnd, _) => Alu::And,
        (B::InclusiveOr | B::LogicalOr, _) => Alu::Or,
        (B::ExclusiveOr, _) => Alu::Xor,
        (B::ShiftLeft, _) => Alu::Shl,
        (B::ShiftRight, Int) => Alu::ShrI,
        (B::ShiftRight, _) => Alu::ShrU,
    };
    let n = a.len().max(b.len());
    if !(a.len() == n || a.len() == 1) || !(b.len() == n || b.len() == 1) {
        return Err(cx.fail(fx.span(h), "internal error: operand shapes"));
    }
    (0..n)
        .map(|i| {
            cx.alu(
                alu,
                &[
                    a[if a.len() == 1 { 0 } else { i }],
                    b[if b.len() == 1 { 0 } else { i }],
                ],
            )
        })
        .collect()
}

/// The word of a literal (abstract literals become f32 / i32).
pub(crate) fn literal_word(l: naga::Literal) -> u32 {
    use naga::Literal as L;
    match l {
        L::F32(x) => x.to_bits(),
        L::F64(x) | L::AbstractFloat(x) => (x as f32).to_bits(),
        L::U32(x) => x,
        L::I32(x) => x as u32,
        L::I64(x) | L::AbstractInt(x) => x as i32 as u32,
        L::U64(x) => x as u32,
        L::Bool(b) => {
            if b {
                u32::MAX
            } else {
                0
            }
        }
        L::F16(x) => f32::from(x).to_bits(),
        L::U16(x) => u32::from(x),
        L::I16(x) => x as i32 as u32,
    }
}

/// The words of a module-level constant expression.
pub(crate) fn const_words(cx: &Cx, h: Handle<E>) -> Result<Vec<u32>, String> {
    Ok(match &cx.m.global_expressions[h] {
        E::Literal(l) => vec![literal_word(*l)],
        E::Constant(c) => const_words(cx, cx.m.constants[*c].init)?,
        E::ZeroValue(ty) => vec![0; type_size(cx.m, &cx.m.types[*ty].inner)],
        E::Compose { components, .. } => {
            let mut out = Vec::new();
            for &c in components {
                out.extend(const_words(cx, c)?);
            }
            out
        }
        E::Splat { size, value } => vec![const_words(cx, *value)?[0]; *size as usize],
        other => {
            return Err(format!(
                "unsupported: constant expression {}",
                expr_name(other)
            ));
        }
    })
}
