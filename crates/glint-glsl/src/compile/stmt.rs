//! Statements and control flow: naga `Statement`s → instructions, with
//! the mask slots described in [`crate::code`]; function inlining; texture
//! and glint built-in calls.

use super::expr::{self, Fx, regs, value};
use super::{Construct, Cx, Place, Val, type_size};
use crate::GlintBuiltin;
use crate::code::{Inst, Site};
use crate::error::ShaderError;
use crate::kernels::Alu;
use naga::{Block, Expression as E, Handle, Span, Statement as S};
use std::collections::HashMap;

/// Inlines `f` at the current position; returns its result value.
pub(crate) fn inline_function(
    cx: &mut Cx,
    f: &naga::Function,
    info: &naga::valid::FunctionInfo,
    args: Vec<Val>,
    _unused: Option<()>,
) -> Result<Option<Val>, ShaderError> {
    // slot: lanes at entry (restored at the end); slot + 1: not yet returned
    let slot = cx.open(2)?;
    let begin = cx.emit(Inst::FuncBegin { slot })?;
    let exits = cx.exits;
    let caller = cx.frame();
    let result = match &f.result {
        Some(r) => {
            let regs = cx.regs(type_size(cx.m, &cx.m.types[r.ty].inner))?;
            cx.set_home(&regs, caller);
            Some(regs)
        }
        None => None,
    };
    cx.constructs.push(Construct::Func {
        slot,
        result: result.clone(),
        diverged: false,
    });
    let mut fx = Fx {
        f,
        info,
        args,
        locals: HashMap::new(),
        memo: vec![None; f.expressions.len()],
    };
    for (h, lv) in f.local_variables.iter() {
        let n = type_size(cx.m, &cx.m.types[lv.ty].inner);
        if n > crate::limits::MAX_VARIABLE_COMPONENTS {
            let span = f.local_variables.get_span(h);
            return Err(cx.fail(
                span,
                format!(
                    "local `{}` is too large",
                    lv.name.clone().unwrap_or_default()
                ),
            ));
        }
        let vars = cx.regs(n)?;
        cx.set_home(&vars, caller + 1);
        let init = match lv.init {
            Some(e) => regs(cx, &mut fx, e)?,
            None => vec![cx.konst(0); n],
        };
        for (&d, &a) in vars.iter().zip(&init) {
            if cx.opts.promote_variables {
                cx.write_var(d, a)?;
            } else {
                cx.emit(Inst::Copy { d, a })?;
            }
        }
        fx.locals.insert(h, Val::Place(Place::whole(vars)));
    }
    block(cx, &mut fx, &f.body, true)?;
    if cx.exits == exits && cx.opts.promote_variables {
        // no lane leaves early: the mask at the end is the mask at the start
        cx.code[begin] = super::regalloc::NOP;
    } else {
        cx.emit(Inst::FuncEnd { slot })?;
    }
    cx.constructs.pop();
    cx.depth -= 2;
    cx.end_frame(caller + 1);
    // a rebound result is read from its value's registers
    let result = result.map(|r| {
        r.iter()
            .map(|h| cx.vals.remove(h).unwrap_or(*h))
            .collect::<Vec<_>>()
    });
    Ok(result.map(Val::Regs))
}

/// Compiles a block; returns true when it ends in an exit (the rest of the
/// enclosing block is then unreachable for these lanes).
fn block(cx: &mut Cx, fx: &mut Fx, b: &Block, tail: bool) -> Result<bool, ShaderError> {
    let n = b.len();
    for (i, (st, span)) in b.span_iter().enumerate() {
        if statement(cx, fx, st, *span, tail && i + 1 == n)? {
            return Ok(true);
        }
    }
    Ok(false)
}

fn statement(
    cx: &mut Cx,
    fx: &mut Fx,
    st: &S,
    span: Span,
    tail: bool,
) -> Result<bool, ShaderError> {
    match st {
        S::Emit(range) => {
            for h in range.clone() {
                value(cx, fx, h)?;
            }
        }
        S::Block(b) => return block(cx, fx, b, tail),
        S::If {
            condition,
            accept,
            reject,
        } => {
            let c = regs(cx, fx, *condition)?[0];
            if let Some(&k) = cx.konst.get(&c) {
                return block(cx, fx, if k != 0 { accept } else { reject }, tail);
            }
            cx.materialize_all()?;
            let slot = cx.open(2)?;
            cx.constructs.push(Construct::If);
            let begin = cx.emit(Inst::IfBegin {
                cond: c,
                slot,
                else_pc: 0,
            })?;
            block(cx, fx, accept, false)?;
            let else_at = if reject.is_empty() {
                None
            } else {
                let e = cx.emit(Inst::Else { slot, end_pc: 0 })?;
                block(cx, fx, reject, false)?;
                Some(e)
            };
            let end = cx.emit(Inst::IfEnd { slot })? as u32;
            cx.code[begin] = Inst::IfBegin {
                cond: c,
                slot,
                else_pc: else_at.map_or(end, |e| e as u32),
            };
            if let Some(e) = else_at {
                cx.code[e] = Inst::Else { slot, end_pc: end };
            }
            cx.constructs.pop();
            cx.depth -= 2;
        }
        S::Loop {
            body,
            continuing,
            break_if,
        } => {
            cx.materialize_all()?;
            let slot = cx.open(3)?;
            cx.constructs.push(Construct::Loop { slot });
            let begin = cx.emit(Inst::LoopBegin { slot })?;
            let head = cx.emit(Inst::LoopHead { slot, exit_pc: 0 })?;
            block(cx, fx, body, false)?;
            cx.emit(Inst::Continuing { slot })?;
            block(cx, fx, continuing, false)?;
            if let Some(b) = break_if {
                let cond = regs(cx, fx, *b)?[0];
                cx.emit(Inst::BreakIf { cond, slot })?;
            }
            let (line, col) = cx.p.pos_of_span(span).unwrap_or((0, 0));
            let site = cx.sites.len() as u32;
            cx.sites.push(Site { line, col });
            let back = cx.emit(Inst::LoopBack {
                head_pc: head as u32,
                site,
            })?;
            let exit = cx.emit(Inst::LoopExit { slot })?;
            cx.code[head] = Inst::LoopHead {
                slot,
                exit_pc: exit as u32,
            };
            cx.loops.push((begin, back));
            cx.constructs.pop();
            cx.depth -= 3;
        }
        S::Switch { selector, cases } => switch(cx, fx, *selector, cases)?,
        S::Break => {
            let slot = cx.constructs.iter().rev().find_map(|c| match c {
                Construct::Loop { slot } | Construct::Switch { slot } => Some(*slot),
                _ => None,
            });
            let slot = slot.ok_or_else(|| cx.fail(span, "break outside a loop"))?;
            cx.emit(Inst::Exit {
                from: slot + 1,
                to: cx.top(),
            })?;
            return Ok(true);
        }
        S::Continue => {
            let slot = cx.constructs.iter().rev().find_map(|c| match c {
                Construct::Loop { slot } => Some(*slot),
                _ => None,
            });
            let slot = slot.ok_or_else(|| cx.fail(span, "continue outside a loop"))?;
            cx.emit(Inst::Exit {
                from: slot + 2,
                to: cx.top(),
            })?;
            return Ok(true);
        }
        S::Return { value: v } => {
            let (slot, result) = cx
                .constructs
                .iter()
                .rev()
                .find_map(|c| match c {
                    Construct::Func { slot, result, .. } => Some((*slot, result.clone())),
                    _ => None,
                })
                .ok_or_else(|| cx.fail(span, "return outside a function"))?;
            if let (Some(v), Some(res)) = (v, result) {
                let vals = regs(cx, fx, *v)?;
                for (&d, &a) in res.iter().zip(&vals) {
                    cx.write_var(d, a)?;
                }
            }
            let at_function_level = matches!(cx.constructs.last(), Some(Construct::Func { .. }));
            if !(tail && at_function_level) {
                cx.emit(Inst::Exit {
                    from: slot + 1,
                    to: cx.top(),
                })?;
                cx.mark_diverged();
            }
            return Ok(true);
        }
        S::Kill => {
            cx.used.discard = true;
            cx.emit(Inst::Kill { to: cx.top() })?;
            return Ok(true);
        }
        S::Store { pointer, value: v } => {
            refuse_uniform_write(cx, fx, *pointer, span)?;
            let p = expr::place(cx, fx, *pointer)?;
            let vals = regs(cx, fx, *v)?;
            expr::store(cx, &p, &vals)?;
        }
        S::Call {
            function,
            arguments,
            result,
        } => call(cx, fx, *function, arguments, *result, span)?,
        S::ControlBarrier(_) | S::MemoryBarrier(_) => {
            return Err(cx.fail(span, "unsupported: barrier"));
        }
        S::ImageStore { .. } => return Err(cx.fail(span, "unsupported: imageStore")),
        S::Atomic { .. } | S::ImageAtomic { .. } => {
            return Err(cx.fail(span, "unsupported: atomic operations"));
        }
        other => {
            let name = format!("{other:?}");
            let name = name.split([' ', '(', '{']).next().unwrap_or("statement");
            return Err(cx.fail(span, format!("unsupported: {name}")));
        }
    }
    Ok(false)
}

/// A `switch` is a loop body that runs once: `break` leaves it, cases
/// are ifs on (selector matches or an earlier case fell through).
fn switch(
    cx: &mut Cx,
    fx: &mut Fx,
    selector: Handle<E>,
    cases: &[naga::SwitchCase],
) -> Result<(), ShaderError> {
    let sel = regs(cx, fx, selector)?[0];
    cx.materialize_all()?;
    let slot = cx.open(3)?;
    cx.constructs.push(Construct::Switch { slot });
    cx.emit(Inst::LoopBegin { slot })?;
    let matched = cx.reg()?;
    let f = cx.konst(0);
    cx.emit(Inst::Copy { d: matched, a: f })?;
    let case_word = |v: &naga::SwitchValue| match v {
        naga::SwitchValue::I32(x) => Some(*x as u32),
        naga::SwitchValue::U32(x) => Some(*x),
        naga::SwitchValue::Default => None,
    };
    let mut any = cx.konst(0);
    for c in cases {
        if let Some(w) = case_word(&c.value) {
            let k = cx.konst(w);
            let eq = cx.alu(Alu::IEq, &[sel, k])?;
            any = cx.alu(Alu::Or, &[any, eq])?;
        }
    }
    let t = cx.konst(u32::MAX);
    for c in cases {
        let hit = match case_word(&c.value) {
            Some(w) => {
                let k = cx.konst(w);
                cx.alu(Alu::IEq, &[sel, k])?
            }
            None => cx.alu(Alu::Not, &[any])?,
        };
        let cond = cx.alu(Alu::Or, &[hit, matched])?;
        let if_slot = cx.open(2)?;
        cx.constructs.push(Construct::If);
        let begin = cx.emit(Inst::IfBegin {
            cond,
            slot: if_slot,
            else_pc: 0,
        })?;
        cx.emit(Inst::Store { d: matched, a: t })?;
        let exited = block(cx, fx, &c.body, false)?;
        if !c.fall_through && !exited {
            cx.emit(Inst::Exit {
                from: slot + 1,
                to: cx.top(),
            })?;
        }
        let end = cx.emit(Inst::IfEnd { slot: if_slot })? as u32;
        cx.code[begin] = Inst::IfBegin {
            cond,
            slot: if_slot,
            else_pc: end,
        };
        cx.constructs.pop();
        cx.depth -= 2;
    }
    cx.emit(Inst::LoopExit { slot })?;
    cx.constructs.pop();
    cx.depth -= 3;
    Ok(())
}

fn call(
    cx: &mut Cx,
    fx: &mut Fx,
    function: Handle<naga::Function>,
    arguments: &[Handle<E>],
    result: Option<Handle<E>>,
    span: Span,
) -> Result<(), ShaderError> {
    let p = cx.p;
    let callee = &p.module.functions[function];
    let name = callee.name.clone().unwrap_or_default();
    if let Some(b) = GlintBuiltin::from_name(&name) {
        let mut ops = Vec::new();
        for &a in arguments {
            ops.extend(regs(cx, fx, a)?);
        }
        let out = cx.reg()?;
        let args = cx.ext.len() as u32;
        cx.ext.extend(ops);
        cx.ext.push(out);
        cx.emit(Inst::Visibility {
            args,
            dir: b == GlintBuiltin::VisibilityDir,
        })?;
        if !cx.used.builtins.contains(&b) {
            cx.used.builtins.push(b);
        }
        if let Some(r) = result {
            fx.memo[r.index()] = Some(Val::Regs(vec![out]));
        }
        return Ok(());
    }
    if cx.calls.contains(&function) {
        return Err(cx.fail(
            span,
            format!("unsupported: recursion (`{name}` calls itself)"),
        ));
    }
    if cx.calls.len() >= crate::limits::MAX_CONTROL_DEPTH {
        return Err(cx.fail(span, "calls nested too deeply"));
    }
    let mut args = Vec::new();
    for &a in arguments {
        refuse_uniform_write(cx, fx, a, span)?;
        args.push(value(cx, fx, a)?);
    }
    cx.calls.push(function);
    let r = inline_function(cx, callee, &p.info[function], args, None)?;
    cx.calls.pop();
    if let Some(res) = result {
        fx.memo[res.index()] = r;
    }
    Ok(())
}

/// GLSL uniforms are read-only (the rewrite made them plain globals).
fn refuse_uniform_write(
    cx: &Cx,
    fx: &Fx,
    pointer: Handle<E>,
    span: Span,
) -> Result<(), ShaderError> {
    if let Some(g) = expr::root_global(fx.f, pointer) {
        if cx.uniform_globals.contains(&g) {
            let name = cx.m.global_variables[g].name.clone().unwrap_or_default();
            return Err(cx.fail(span, format!("cannot assign to uniform `{name}`")));
        }
    }
    Ok(())
}
