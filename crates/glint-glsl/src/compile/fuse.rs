//! Fusion: chains of scalar instructions become one fused instruction
//! that does the same operations in the same order ([`crate::fused`]).
//!
//! - `s = t0 + t1`, `s + t2`, … where each addend is a product `x * y`
//!   (an `FMul` read only there) or any value, and each partial sum is
//!   read only by the next addition, becomes one `Sum` of up to 4 terms
//!   (with at least one product): `dot`, the rows of a matrix × vector,
//!   `a * b + c`;
//! - `x - a * b` and `a * b - x` become the ternary `FSubMul` / `FMulSub`;
//! - then runs of up to 4 consecutive instructions of one operation (the
//!   components of a vector operation) become one `AluN`, executed member
//!   after member with one dispatch.
//!
//! The fused instruction reads the operands where the last instruction
//! of the chain was, so fusion requires that nothing writes an operand
//! in between and that no control flow (which could skip or repeat part
//! of the chain) lies in between. Registers here are still virtual:
//! every instruction result is written once; only variables' home
//! registers are written more often (stores, copies).

use super::regalloc::{Acc, NOP, operands};
use crate::code::{Inst, Reg};
use crate::kernels::Alu;
use std::collections::HashMap;

/// One addend: `regs[0] * regs[1]` (a product) or `regs[0]`, originally
/// read at instruction `at`.
#[derive(Clone, Copy, Debug)]
struct Term {
    regs: [Reg; 2],
    prod: bool,
    at: usize,
}

/// A partial sum computed at some instruction: its terms and the
/// instructions folded into it.
#[derive(Clone, Debug)]
struct Chain {
    terms: Vec<Term>,
    folded: Vec<usize>,
}

const MAX_TERMS: usize = 4;

/// Fuses within each stream (the prologue and the per-batch code).
/// `reads[r]` must count every read of `r` in both streams and the outputs.
pub(crate) fn fuse(
    streams: [&mut Vec<Inst>; 2],
    ext: &mut Vec<u32>,
    cands: &mut [Reg],
    nregs: usize,
) {
    let mut reads = vec![0u32; nregs];
    for s in streams.iter() {
        for inst in s.iter() {
            if let Inst::Alu { op, a, b, c, .. } = *inst {
                // operands past the arity repeat the first one
                for &r in &[a, b, c][..op.arity()] {
                    reads[r as usize] += 1;
                }
                continue;
            }
            let mut i = *inst;
            operands(&mut i, ext, cands, |r, acc| {
                if acc != Acc::Write {
                    reads[*r as usize] += 1;
                }
            });
        }
    }
    for s in streams {
        fuse_stream(s, ext, cands, &reads);
        group(s, ext);
    }
}

/// Runs of consecutive `Alu`s of one operation (NOPs between them are
/// fine: they are dropped later) become `AluN`s.
fn group(code: &mut [Inst], ext: &mut Vec<u32>) {
    let mut pc = 0;
    while pc < code.len() {
        let Inst::Alu { op, .. } = code[pc] else {
            pc += 1;
            continue;
        };
        let mut members = vec![pc];
        let mut next = pc + 1;
        while next < code.len() && members.len() < 4 {
            match code[next] {
                Inst::FuncBegin { slot: u32::MAX } => next += 1,
                Inst::Alu { op: o, .. } if o == op => {
                    members.push(next);
                    next += 1;
                }
                _ => break,
            }
        }
        if members.len() >= 2 {
            let args = ext.len() as u32;
            for &m in &members {
                if let Inst::Alu { d, a, b, c, .. } = code[m] {
                    ext.extend([d, a, b, c]);
                }
                code[m] = NOP;
            }
            code[pc] = Inst::AluN {
                op,
                n: members.len() as u8,
                args,
            };
        }
        pc = next;
    }
}

fn is_barrier(i: &Inst) -> bool {
    matches!(
        i,
        Inst::IfBegin { .. }
            | Inst::Else { .. }
            | Inst::IfEnd { .. }
            | Inst::LoopBegin { .. }
            | Inst::LoopHead { .. }
            | Inst::Continuing { .. }
            | Inst::BreakIf { .. }
            | Inst::LoopBack { .. }
            | Inst::LoopExit { .. }
    )
}

fn fuse_stream(code: &mut [Inst], ext: &mut Vec<u32>, cands: &mut [Reg], reads: &[u32]) {
    // writes per register and barriers, by position
    let mut writes: HashMap<Reg, Vec<usize>> = HashMap::new();
    let mut barriers_before = Vec::with_capacity(code.len() + 1);
    let mut nb = 0;
    for (pc, inst) in code.iter().enumerate() {
        barriers_before.push(nb);
        if is_barrier(inst) {
            nb += 1;
        }
        let mut i = *inst;
        operands(&mut i, ext, cands, |r, acc| {
            if acc != Acc::Read {
                writes.entry(*r).or_default().push(pc);
            }
        });
    }
    barriers_before.push(nb);
    // an operand read at `from` may be read instead at `to`
    let movable = |r: Reg, from: usize, to: usize| {
        barriers_before[to] == barriers_before[from + 1]
            && writes
                .get(&r)
                .is_none_or(|w| !w.iter().any(|&w| w > from && w < to))
    };
    let term_ok = |t: &Term, to: usize| {
        movable(t.regs[0], t.at, to) && (!t.prod || movable(t.regs[1], t.at, to))
    };
    let single_write = |r: Reg| writes.get(&r).is_some_and(|w| w.len() == 1);
    // products read once: register → (pc, x, y)
    let mut muls: HashMap<Reg, (usize, Reg, Reg)> = HashMap::new();
    let mut chains: HashMap<Reg, (usize, Chain)> = HashMap::new();
    let mut consumed: Vec<usize> = Vec::new();
    let mut ternary: Vec<(usize, Inst, usize)> = Vec::new();
    for pc in 0..code.len() {
        let Inst::Alu { op, d, a, b, .. } = code[pc] else {
            continue;
        };
        let product = |r: Reg, muls: &HashMap<Reg, (usize, Reg, Reg)>| {
            muls.get(&r).copied().and_then(|(at, x, y)| {
                let t = Term {
                    regs: [x, y],
                    prod: true,
                    at,
                };
                (reads[r as usize] == 1 && term_ok(&t, pc)).then_some((t, at))
            })
        };
        match op {
            Alu::FMul if single_write(d) => {
                muls.insert(d, (pc, a, b));
            }
            Alu::FAdd if single_write(d) => {
                let plain = |r: Reg| Term {
                    regs: [r, r],
                    prod: false,
                    at: pc,
                };
                let mut chain = Chain {
                    terms: Vec::new(),
                    folded: Vec::new(),
                };
                let left = chains.get(&a).filter(|(_, c)| {
                    reads[a as usize] == 1
                        && c.terms.len() < MAX_TERMS
                        && c.terms.iter().all(|t| term_ok(t, pc))
                });
                if let Some((at, c)) = left {
                    chain.terms.extend(&c.terms);
                    chain.folded.extend(&c.folded);
                    chain.folded.push(*at);
                    consumed.push(*at);
                } else if let Some((t, at)) = product(a, &muls) {
                    chain.terms.push(t);
                    chain.folded.push(at);
                } else {
                    chain.terms.push(plain(a));
                }
                match product(b, &muls) {
                    Some((t, at)) => {
                        chain.terms.push(t);
                        chain.folded.push(at);
                    }
                    None => chain.terms.push(plain(b)),
                }
                chains.insert(d, (pc, chain));
            }
            Alu::FSub => {
                if let Some((t, at)) = product(b, &muls) {
                    let [x, y] = t.regs;
                    let i = Inst::Alu {
                        op: Alu::FSubMul,
                        d,
                        a,
                        b: x,
                        c: y,
                    };
                    ternary.push((pc, i, at));
                } else if let Some((t, at)) = product(a, &muls) {
                    let [x, y] = t.regs;
                    let i = Inst::Alu {
                        op: Alu::FMulSub,
                        d,
                        a: x,
                        b: y,
                        c: b,
                    };
                    ternary.push((pc, i, at));
                }
            }
            _ => {}
        }
    }
    for (pc, inst, folded) in ternary {
        code[pc] = inst;
        code[folded] = NOP;
    }
    let mut chains: Vec<(Reg, (usize, Chain))> = chains.into_iter().collect();
    chains.sort_by_key(|(_, (pc, _))| *pc);
    for (d, (pc, chain)) in chains {
        if consumed.contains(&pc) || !chain.terms.iter().any(|t| t.prod) {
            continue;
        }
        let args = ext.len() as u32;
        let mut prods = 0u8;
        for (i, t) in chain.terms.iter().enumerate() {
            if t.prod {
                prods |= 1 << i;
                ext.extend(t.regs);
            } else {
                ext.push(t.regs[0]);
            }
        }
        code[pc] = Inst::Sum {
            d,
            args,
            n: chain.terms.len() as u8,
            prods,
        };
        for f in chain.folded {
            code[f] = NOP;
        }
    }
}
