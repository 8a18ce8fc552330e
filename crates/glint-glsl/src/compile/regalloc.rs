//! After compilation: copy propagation and register allocation.
//!
//! 1. A `Copy d ← a` whose `d` is written nowhere else, where `a` is not
//!    written between the copy and `d`'s last use (a use inside a loop
//!    that does not contain the copy counts to that loop's end), only
//!    renames: every read of `d` becomes a read of `a` and the copy goes.
//!    This removes the copies that loads of uniforms, inputs and
//!    variables written once would otherwise cost.
//! 2. Live ranges are [first access, last access]; a range that reaches
//!    into or out of a loop is widened to cover the whole loop (a value
//!    set before the loop must survive the back edge, and a variable
//!    written in some iteration, e.g. a function result stored by an early
//!    `return`, must survive the iterations other lanes still run). Linear scan maps them onto
//!    physical registers; ranges are inclusive, so an instruction's
//!    destination never shares a register with its operands. Pinned
//!    registers (constants, uniforms, inputs, outputs) come first.

use super::{Cx, Io, UniformSlot};
use crate::code::{Code, Inst, Reg};
use crate::error::ShaderError;
use crate::limits;

#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Acc {
    Read,
    Write,
    /// A partial (masked or indexed) write: reads the old value too.
    Update,
}

/// Visits every register operand of instruction `i`.
pub(super) fn operands(
    inst: &mut Inst,
    ext: &mut [u32],
    cands: &mut [Reg],
    mut f: impl FnMut(&mut Reg, Acc),
) {
    use Acc::*;
    match inst {
        Inst::Alu { d, a, b, c, .. } => {
            f(a, Read);
            f(b, Read);
            f(c, Read);
            f(d, Write);
        }
        Inst::AluN { n, args, .. } => {
            // every member at this one position: reads first, then writes
            let m = &mut ext[*args as usize..*args as usize + 4 * *n as usize];
            for w in m.chunks_exact_mut(4) {
                for r in &mut w[1..] {
                    f(r, Read);
                }
            }
            for w in m.chunks_exact_mut(4) {
                f(&mut w[0], Write);
            }
        }
        Inst::Sum { d, args, n, prods } => {
            let k = crate::fused::sum_operands(*n, *prods);
            for r in &mut ext[*args as usize..*args as usize + k] {
                f(r, Read);
            }
            f(d, Write);
        }
        Inst::Normalize { args, n } => {
            let (a, n) = (*args as usize, *n as usize);
            for r in &mut ext[a..a + n] {
                f(r, Read);
            }
            for r in &mut ext[a + n..a + 2 * n] {
                f(r, Write);
            }
        }
        Inst::Copy { d, a } | Inst::Deriv { d, a, .. } => {
            f(a, Read);
            f(d, Write);
        }
        Inst::Store { d, a } => {
            f(a, Read);
            f(d, Update);
        }
        Inst::DynLoad { d, idx, start, n } => {
            f(idx, Read);
            cands[*start as usize..(*start + *n) as usize]
                .iter_mut()
                .for_each(|r| f(r, Read));
            f(d, Write);
        }
        Inst::DynStore { src, idx, start, n } => {
            f(idx, Read);
            f(src, Read);
            cands[*start as usize..(*start + *n) as usize]
                .iter_mut()
                .for_each(|r| f(r, Update));
        }
        Inst::IfBegin { cond, .. } | Inst::BreakIf { cond, .. } => f(cond, Read),
        Inst::Sample { args } => {
            let e = &mut ext[*args as usize..*args as usize + 12];
            for k in [1, 2, 4, 5, 6, 7] {
                f(&mut e[k], Read);
            }
            for k in 8..12 {
                f(&mut e[k], Write);
            }
        }
        Inst::Fetch { args } => {
            let e = &mut ext[*args as usize..*args as usize + 8];
            for r in &mut e[1..4] {
                f(r, Read);
            }
            for r in &mut e[4..8] {
                f(r, Write);
            }
        }
        Inst::TexSize { args } => {
            let e = &mut ext[*args as usize..*args as usize + 4];
            f(&mut e[1], Read);
            f(&mut e[2], Write);
            f(&mut e[3], Write);
        }
        Inst::Visibility { args, .. } => {
            let e = &mut ext[*args as usize..*args as usize + 7];
            for r in &mut e[..6] {
                f(r, Read);
            }
            f(&mut e[6], Write);
        }
        Inst::Live { args, n } => {
            for r in &mut ext[*args as usize..(*args + *n) as usize] {
                f(r, Read);
            }
        }
        _ => {}
    }
}

pub(super) const NOP: Inst = Inst::FuncBegin { slot: u32::MAX };

pub(crate) fn finish(
    cx: &mut Cx,
    inputs: &mut [Io],
    outputs: &mut [Io],
    uniforms: &mut [UniformSlot],
) -> Result<Code, ShaderError> {
    // the prologue first, then the per-batch code (its jumps shifted)
    let pre_len = cx.pre.len();
    let mut code = std::mem::take(&mut cx.pre);
    let shift = |pc: &mut u32| *pc += pre_len as u32;
    for mut inst in std::mem::take(&mut cx.code) {
        match &mut inst {
            Inst::IfBegin { else_pc, .. } => shift(else_pc),
            Inst::Else { end_pc, .. } => shift(end_pc),
            Inst::LoopHead { exit_pc, .. } => shift(exit_pc),
            Inst::LoopBack { head_pc, .. } => shift(head_pc),
            _ => {}
        }
        code.push(inst);
    }
    let mut ext = std::mem::take(&mut cx.ext);
    let mut cands = std::mem::take(&mut cx.cands);
    let n = cx.nregs as usize;
    let loops: Vec<(usize, usize)> = cx
        .loops
        .iter()
        .map(|&(b, e)| (b + pre_len, e + pre_len))
        .collect();
    // where each register is read and written
    let mut reads: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut writes: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (pc, inst) in code.iter_mut().enumerate() {
        operands(inst, &mut ext, &mut cands, |r, acc| {
            let r = *r as usize;
            if acc != Acc::Write {
                reads[r].push(pc as u32);
            }
            if acc != Acc::Read {
                writes[r].push(pc as u32);
            }
        });
    }
    // 1. copy propagation
    let mut rename: Vec<Reg> = (0..n as u32).collect();
    for pc in 0..code.len() {
        let Inst::Copy { d, a } = code[pc] else {
            continue;
        };
        let a = find(&rename, a);
        if cx.pinned[d as usize] || writes[d as usize].len() != 1 || d == a {
            continue;
        }
        let mut end = reads[d as usize].iter().copied().max().unwrap_or(pc as u32);
        for &u in &reads[d as usize] {
            for &(b, e) in &loops {
                if (b as u32..=e as u32).contains(&u) && !(b..=e).contains(&pc) {
                    end = end.max(e as u32);
                }
            }
        }
        let clobbered = writes[a as usize]
            .iter()
            .any(|&w| w > pc as u32 && w <= end);
        if clobbered {
            continue;
        }
        rename[d as usize] = a;
        let moved = std::mem::take(&mut reads[d as usize]);
        reads[a as usize].extend(moved);
        code[pc] = NOP;
    }
    for inst in code.iter_mut() {
        operands(inst, &mut ext, &mut cands, |r, acc| {
            if acc == Acc::Read {
                *r = find(&rename, *r);
            }
        });
    }
    // 2. live ranges
    let mut first = vec![u32::MAX; n];
    let mut last = vec![0u32; n];
    for (pc, inst) in code.iter_mut().enumerate() {
        if matches!(inst, Inst::FuncBegin { slot: u32::MAX }) {
            continue;
        }
        operands(inst, &mut ext, &mut cands, |r, _| {
            let r = *r as usize;
            first[r] = first[r].min(pc as u32);
            last[r] = last[r].max(pc as u32);
        });
    }
    // a prologue value read per batch must survive every batch
    for r in 0..n {
        if (first[r] as usize) < pre_len && last[r] as usize >= pre_len {
            last[r] = code.len() as u32;
        }
    }
    let mut changed = true;
    while changed {
        changed = false;
        for &(b, e) in &loops {
            let (b, e) = (b as u32, e as u32);
            for r in 0..n {
                let overlaps = first[r] <= e && last[r] >= b;
                let inside = first[r] >= b && last[r] <= e;
                if overlaps && !inside && (first[r] > b || last[r] < e) {
                    first[r] = first[r].min(b);
                    last[r] = last[r].max(e);
                    changed = true;
                }
            }
        }
    }
    // pinned registers first, in order; then linear scan
    let mut phys = vec![u32::MAX; n];
    let mut next = 0u32;
    for r in 0..n {
        if cx.pinned[r] {
            phys[r] = next;
            next += 1;
        }
    }
    let mut order: Vec<usize> = (0..n)
        .filter(|&r| !cx.pinned[r] && first[r] != u32::MAX)
        .collect();
    order.sort_by_key(|&r| first[r]);
    let mut active: Vec<(u32, u32)> = Vec::new(); // (last, phys)
    let mut free: Vec<u32> = Vec::new();
    for r in order {
        active.retain(|&(l, p)| {
            if l < first[r] {
                free.push(p);
                false
            } else {
                true
            }
        });
        let p = free.pop().unwrap_or_else(|| {
            next += 1;
            next - 1
        });
        phys[r] = p;
        active.push((last[r], p));
    }
    if next as usize > limits::MAX_REGISTERS {
        return Err(cx.fail(
            naga::Span::default(),
            format!(
                "program needs {next} registers (limit {})",
                limits::MAX_REGISTERS
            ),
        ));
    }
    let map = |r: Reg| phys[r as usize];
    for inst in code.iter_mut() {
        operands(inst, &mut ext, &mut cands, |r, _| *r = map(*r));
    }
    for io in inputs.iter_mut() {
        io.regs.iter_mut().for_each(|r| *r = map(*r));
    }
    for u in uniforms.iter_mut() {
        u.regs.iter_mut().for_each(|r| *r = map(*r));
    }
    let consts = cx.konst.iter().map(|(&r, &w)| (map(r), w)).collect();
    // 3. drop the removed copies and `Live` (whose operands are the
    // outputs' registers, now renamed and mapped), remapping jump targets
    let is_dropped = |i: &Inst| matches!(i, Inst::FuncBegin { slot: u32::MAX } | Inst::Live { .. });
    let mut new_pc = Vec::with_capacity(code.len() + 1);
    let mut kept = 0u32;
    let mut pre_kept = 0;
    for (pc, inst) in code.iter().enumerate() {
        new_pc.push(kept);
        if pc == pre_len {
            pre_kept = kept as usize;
        }
        if !is_dropped(inst) {
            kept += 1;
        }
    }
    if pre_len == code.len() {
        pre_kept = kept as usize;
    }
    new_pc.push(kept);
    let fix = |pc: &mut u32| *pc = new_pc[*pc as usize];
    let mut out = Vec::with_capacity(kept as usize);
    for mut inst in code {
        match &mut inst {
            Inst::Live { args, .. } => {
                let mut at = *args as usize;
                for o in outputs.iter_mut() {
                    for r in o.regs.iter_mut() {
                        *r = ext[at];
                        at += 1;
                    }
                }
                continue;
            }
            Inst::FuncBegin { slot: u32::MAX } => continue,
            Inst::IfBegin { else_pc, .. } => fix(else_pc),
            Inst::Else { end_pc, .. } => fix(end_pc),
            Inst::LoopHead { exit_pc, .. } => fix(exit_pc),
            Inst::LoopBack { head_pc, .. } => fix(head_pc),
            _ => {}
        }
        out.push(inst);
    }
    Ok(Code {
        insts: out,
        pre_len: pre_kept,
        cands,
        ext,
        nregs: next as usize,
        nslots: cx.max_slots as usize,
        consts,
        sites: cx.sites.clone(),
    })
}

fn find(rename: &[Reg], mut r: Reg) -> Reg {
    while rename[r as usize] != r {
        r = rename[r as usize];
    }
    r
}
