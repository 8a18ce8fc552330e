//! Texture built-ins: `texture*()` sampling, `texelFetch` and
//! `textureSize`, each one host call per batch ([`crate::Host`]).
//!
//! Operand layouts in `ext` (read by `exec` and `regalloc`):
//! - `Sample`: unit, u, v, lod kind (0 implicit, 1 bias, 2 level, 3
//!   gradient), 4 lod operands, 4 outputs (rgba);
//! - `Fetch`: unit, x, y, lod, 4 outputs, site;
//! - `TexSize`: unit, lod, 2 outputs (width, height), site.

use super::expr::{Fx, regs, value};
use super::{Cx, Val};
use crate::Stage;
use crate::code::{Inst, Reg, Site};
use crate::error::ShaderError;
use naga::{Expression as E, Handle, Span};

/// `texture*()`: a host call returning rgba.
pub(crate) fn sample(cx: &mut Cx, fx: &mut Fx, h: Handle<E>) -> Result<Vec<Reg>, ShaderError> {
    let span = fx.span(h);
    let E::ImageSample {
        image,
        gather,
        coordinate,
        array_index,
        offset,
        level,
        depth_ref,
        ..
    } = fx.f.expressions[h].clone()
    else {
        unreachable!("sample() on a non-sample expression")
    };
    let refuse = |cx: &Cx, what: &str| Err(cx.fail(span, format!("unsupported: {what}")));
    if gather.is_some() {
        return refuse(cx, "textureGather");
    }
    if array_index.is_some() {
        return refuse(cx, "array textures");
    }
    if offset.is_some() {
        return refuse(cx, "texture offsets");
    }
    if depth_ref.is_some() {
        return refuse(cx, "shadow samplers");
    }
    let unit = image_unit(cx, fx, image, span)?;
    let uv = regs(cx, fx, coordinate)?;
    let zero = cx.kf(0.0);
    let (kind, extra) = match level {
        naga::SampleLevel::Auto if cx.stage == Stage::Vertex => (2, vec![zero]),
        naga::SampleLevel::Auto => (0, vec![]),
        naga::SampleLevel::Zero => (2, vec![zero]),
        naga::SampleLevel::Bias(b) => (1, regs(cx, fx, b)?),
        naga::SampleLevel::Exact(l) => (2, regs(cx, fx, l)?),
        naga::SampleLevel::Gradient { x, y } => {
            let (gx, gy) = (regs(cx, fx, x)?, regs(cx, fx, y)?);
            (3, vec![gx[0], gx[1], gy[0], gy[1]])
        }
    };
    let out = cx.regs(4)?;
    let args = cx.ext.len() as u32;
    cx.ext.extend([unit, uv[0], uv[1], kind]);
    for i in 0..4 {
        cx.ext.push(*extra.get(i).unwrap_or(&uv[0]));
    }
    cx.ext.extend(&out);
    cx.emit(Inst::Sample { args })?;
    Ok(out)
}

/// The sampler index of an image expression, marking the sampler used.
fn image_unit(cx: &mut Cx, fx: &mut Fx, image: Handle<E>, span: Span) -> Result<u32, ShaderError> {
    let unit = match value(cx, fx, image)? {
        Val::Image(i) => i,
        _ => return Err(cx.fail(span, "unsupported: this texture expression")),
    };
    cx.used.texture = true;
    let sampler_name = cx.samplers[unit as usize].clone();
    cx.used.read_globals.insert(sampler_name);
    Ok(unit)
}

/// A source position for a run-time error of the host call `name`. naga
/// gives image loads and queries no span, so this is the call's name
/// before its first positioned operand (`operand`).
fn site(cx: &mut Cx, fx: &Fx, name: &str, span: Span, operand: Handle<E>) -> u32 {
    let start = span
        .to_range()
        .or_else(|| fx.span(operand).to_range())
        .map(|r| r.start);
    let pos = start.map(|s| {
        let text = &cx.p.rw.text[..s.min(cx.p.rw.text.len())];
        cx.p.pos_of_new(text.rfind(name).unwrap_or(s))
    });
    let (line, col) = pos.unwrap_or((0, 0));
    cx.sites.push(Site { line, col });
    cx.sites.len() as u32 - 1
}

/// `texelFetch(s, ivec2 p, int lod)`: one host call, rgba.
pub(crate) fn fetch(cx: &mut Cx, fx: &mut Fx, h: Handle<E>) -> Result<Vec<Reg>, ShaderError> {
    let span = fx.span(h);
    let E::ImageLoad {
        image,
        coordinate,
        array_index,
        sample,
        level,
    } = fx.f.expressions[h].clone()
    else {
        unreachable!("fetch() on a non-load expression")
    };
    if array_index.is_some() || sample.is_some() {
        return Err(cx.fail(
            span,
            "unsupported: texelFetch on array or multisample textures",
        ));
    }
    let unit = image_unit(cx, fx, image, span)?;
    let p = regs(cx, fx, coordinate)?;
    let lod = match level {
        Some(l) => regs(cx, fx, l)?[0],
        None => cx.konst(0),
    };
    let out = cx.regs(4)?;
    let site = site(cx, fx, "texelFetch", span, coordinate);
    let args = cx.ext.len() as u32;
    cx.ext.extend([unit, p[0], p[1], lod]);
    cx.ext.extend(&out);
    cx.ext.push(site);
    cx.emit(Inst::Fetch { args })?;
    Ok(out)
}

/// `textureSize(s, int lod)`: one host call per distinct level, ivec2.
pub(crate) fn size(cx: &mut Cx, fx: &mut Fx, h: Handle<E>) -> Result<Vec<Reg>, ShaderError> {
    let span = fx.span(h);
    let E::ImageQuery { image, query } = fx.f.expressions[h].clone() else {
        unreachable!("size() on a non-query expression")
    };
    let level = match query {
        naga::ImageQuery::Size { level } => level,
        naga::ImageQuery::NumLevels => {
            return Err(cx.fail(span, "unsupported: textureQueryLevels"));
        }
        _ => return Err(cx.fail(span, "unsupported: this texture query")),
    };
    let unit = image_unit(cx, fx, image, span)?;
    let (lod, site) = match level {
        Some(l) => (regs(cx, fx, l)?[0], site(cx, fx, "textureSize", span, l)),
        None => (cx.konst(0), site(cx, fx, "textureSize", span, image)),
    };
    let out = cx.regs(2)?;
    let args = cx.ext.len() as u32;
    cx.ext.extend([unit, lod]);
    cx.ext.extend(&out);
    cx.ext.push(site);
    cx.emit(Inst::TexSize { args })?;
    Ok(out)
}
