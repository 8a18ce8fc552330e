//! A stage's global variables: loose uniforms and uniform block members
//! in pinned registers bound from outside, samplers, and private
//! variables (stage inputs and outputs, user globals) zero- or
//! constant-initialized.

use super::{Cx, Place, UniformSlot, Val, expr};
use crate::error::ShaderError;
use crate::reflect::{BlockMember, UniformBlock};
use crate::types::GlslType;
use naga::{Handle, Span};

/// Registers every global of the module; returns the uniforms and blocks.
pub(super) fn globals(cx: &mut Cx) -> Result<(Vec<UniformSlot>, Vec<UniformBlock>), ShaderError> {
    let (p, m) = (cx.p, cx.m);
    let mut uniforms = Vec::new();
    let mut blocks = Vec::new();
    let mut private_inits = Vec::new();
    for (h, g) in m.global_variables.iter() {
        let span = m.global_variables.get_span(h);
        let name = g.name.clone().unwrap_or_default();
        if let naga::TypeInner::Sampler { comparison: false } = m.types[g.ty].inner {
            // the rewrite's `glint_s_*` half of a sampler2D
            cx.globals.insert(h, Val::Sampler);
            continue;
        }
        let ty =
            GlslType::from_naga(m, g.ty).map_err(|e| cx.fail(span, format!("`{name}`: {e}")))?;
        let val = match g.space {
            naga::AddressSpace::Private if p.rw.uniforms.contains(&name) => {
                let regs = cx.uniform_regs(ty.components())?;
                uniforms.push(UniformSlot {
                    name: name.clone(),
                    ty,
                    regs: regs.clone(),
                    active: false,
                    key: name.clone(),
                });
                cx.uniform_globals.insert(h);
                Val::Place(Place::whole(regs))
            }
            naga::AddressSpace::Uniform => {
                // a uniform block: one uniform per member, all of them
                // active when the block is read (GL backs a block with one
                // buffer holding every member)
                let regs = cx.uniform_regs(ty.components())?;
                let key = global_key(m, h);
                let block = block_info(m, g, &ty);
                let mut at = 0;
                for mem in &block.members {
                    let n = mem.ty.components();
                    uniforms.push(UniformSlot {
                        name: mem.name.clone(),
                        ty: mem.ty.clone(),
                        regs: regs[at..at + n].to_vec(),
                        active: false,
                        key: key.clone(),
                    });
                    at += n;
                }
                blocks.push(block);
                Val::Place(Place::whole(regs))
            }
            naga::AddressSpace::Private | naga::AddressSpace::Function => {
                let regs = cx.regs(ty.components())?;
                cx.set_home(&regs, 0);
                private_inits.push((regs.clone(), g.init));
                Val::Place(Place::whole(regs))
            }
            naga::AddressSpace::Handle => match ty {
                GlslType::Sampler2D => {
                    let i = cx
                        .samplers
                        .iter()
                        .position(|s| *s == name)
                        .unwrap_or(usize::MAX);
                    if i == usize::MAX {
                        return Err(cx.fail(
                            span,
                            format!("unsupported: texture `{name}` not declared as sampler2D"),
                        ));
                    }
                    Val::Image(i as u32)
                }
                _ => Val::Sampler,
            },
            other => {
                return Err(cx.fail(
                    span,
                    format!("unsupported: `{name}` in address space {other:?}"),
                ));
            }
        };
        cx.globals.insert(h, val);
    }
    for (regs, init) in private_inits {
        let words = match init {
            Some(e) => expr::const_words(cx, e).map_err(|msg| cx.fail(Span::default(), msg))?,
            None => vec![0; regs.len()],
        };
        for (r, w) in regs.into_iter().zip(words) {
            let k = cx.konst(w);
            cx.write_var(r, k)?;
        }
    }
    Ok((uniforms, blocks))
}

/// The key under which reads of global `g` are recorded (its name; a
/// uniform block without an instance name has none).
pub(crate) fn global_key(m: &naga::Module, g: Handle<naga::GlobalVariable>) -> String {
    match &m.global_variables[g].name {
        Some(n) => n.clone(),
        None => format!("#global{}", g.index()),
    }
}

/// A uniform block's reflection: names as GL gives them, std140 offsets
/// as naga laid them out.
fn block_info(m: &naga::Module, g: &naga::GlobalVariable, ty: &GlslType) -> UniformBlock {
    let name = m.types[g.ty].name.clone().unwrap_or_default();
    let (members, size) = match (&m.types[g.ty].inner, ty) {
        (naga::TypeInner::Struct { members, span }, GlslType::Struct { members: tys, .. }) => (
            members
                .iter()
                .zip(tys)
                .map(|(nm, (mname, mty))| BlockMember {
                    name: match &g.name {
                        Some(_) => format!("{name}.{mname}"),
                        None => mname.clone(),
                    },
                    ty: mty.clone(),
                    offset: nm.offset,
                })
                .collect(),
            *span,
        ),
        _ => (Vec::new(), 0),
    };
    UniformBlock {
        name,
        instance: g.name.clone(),
        size,
        members,
    }
}
