//! The flat program: instructions over registers, with structured
//! control flow expressed as mask operations and jumps.
//!
//! A register holds one 32-bit scalar for each of the [`LANES`] lanes.
//! Arithmetic ([`Inst::Alu`]) writes every lane; only [`Inst::Store`] and
//! [`Inst::DynStore`] (writes to variables) honour the execution mask.
//! That is sound because a temporary is only read under the mask it was
//! computed under (naga's expressions are scoped to their block).
//!
//! Control flow keeps lane masks in *slots*, one per construct level,
//! assigned at compile time:
//! - a function (the entry point, each inlined call) has one slot: the
//!   lanes that have not returned;
//! - an `if` has two: the lanes at entry, and those for the `else`;
//! - a loop (and a `switch`, which is a loop that runs once) has three:
//!   lanes at entry, lanes still looping, lanes in this iteration.
//!
//! `break`, `continue`, `return` and `discard` are [`Inst::Exit`]: the
//! current lanes leave every slot from the target construct's inward, so
//! they reappear only where that construct ends.

use crate::exec::LANES;
use crate::kernels::Alu;

/// A register index.
pub(crate) type Reg = u32;

/// One instruction. `pc` fields are instruction indices; `slot` fields
/// index the mask slots (see the module docs).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Inst {
    Alu {
        op: Alu,
        d: Reg,
        a: Reg,
        b: Reg,
        c: Reg,
    },
    /// `n` (2..=4) `Alu`s of one operation, in order: member `k` is
    /// `ext[args + 4k..args + 4k + 4]` = `[d, a, b, c]`.
    AluN {
        op: Alu,
        n: u8,
        args: u32,
    },
    /// `d = t0 + t1 + … + t(n−1)` left to right, term `i` a product of
    /// two operands when bit `i` of `prods` is set, else one operand; the
    /// operands at `ext[args..]` in term order (see [`crate::fused`]).
    Sum {
        d: Reg,
        args: u32,
        n: u8,
        prods: u8,
    },
    /// `normalize` of `n` components: inputs `ext[args..args + n]`,
    /// outputs `ext[args + n..args + 2n]`.
    Normalize {
        args: u32,
        n: u8,
    },
    /// `d = a` in every lane.
    Copy {
        d: Reg,
        a: Reg,
    },
    /// `d = a` in the current lanes.
    Store {
        d: Reg,
        a: Reg,
    },
    /// `d = regs[cands[start + clamp(idx)]]` per lane (`n` candidates).
    DynLoad {
        d: Reg,
        idx: Reg,
        start: u32,
        n: u32,
    },
    /// `regs[cands[start + clamp(idx)]] = src` in the current lanes.
    DynStore {
        src: Reg,
        idx: Reg,
        start: u32,
        n: u32,
    },
    /// Quad difference of `a` along x (`y == false`) or y, fine or coarse.
    Deriv {
        d: Reg,
        a: Reg,
        y: bool,
        fine: bool,
    },
    IfBegin {
        cond: Reg,
        slot: u32,
        else_pc: u32,
    },
    Else {
        slot: u32,
        end_pc: u32,
    },
    IfEnd {
        slot: u32,
    },
    LoopBegin {
        slot: u32,
    },
    LoopHead {
        slot: u32,
        exit_pc: u32,
    },
    Continuing {
        slot: u32,
    },
    BreakIf {
        cond: Reg,
        slot: u32,
    },
    LoopBack {
        head_pc: u32,
        site: u32,
    },
    LoopExit {
        slot: u32,
    },
    FuncBegin {
        slot: u32,
    },
    FuncEnd {
        slot: u32,
    },
    /// The current lanes leave slots `from..=to`.
    Exit {
        from: u32,
        to: u32,
    },
    /// `discard`: the current lanes leave slots `0..=to` for good.
    Kill {
        to: u32,
    },
    /// Texture sample; operands at `ext[args..]` (see `exec`).
    Sample {
        args: u32,
    },
    /// `texelFetch`; operands at `ext[args..]` (see `compile/texture.rs`).
    Fetch {
        args: u32,
    },
    /// `textureSize`; operands at `ext[args..]`.
    TexSize {
        args: u32,
    },
    /// A glint visibility built-in; operands at `ext[args..]`.
    Visibility {
        args: u32,
        dir: bool,
    },
    /// Compile time only: the stage outputs `ext[args..args + n]` are read
    /// at the end (removed by register allocation).
    Live {
        args: u32,
        n: u32,
    },
}

/// Where a loop is, for the budget error.
#[derive(Clone, Debug)]
pub(crate) struct Site {
    pub line: u32,
    pub col: u32,
}

/// One compiled stage's flat program.
#[derive(Clone, Debug, Default)]
pub(crate) struct Code {
    /// The prologue (`insts[..pre_len]`, run once per bind: the hoisted
    /// uniform-only instructions), then the program run per batch.
    pub insts: Vec<Inst>,
    pub pre_len: usize,
    pub cands: Vec<Reg>,
    pub ext: Vec<u32>,
    pub nregs: usize,
    pub nslots: usize,
    /// Constant registers and their words, filled once per machine.
    pub consts: Vec<(Reg, u32)>,
    pub sites: Vec<Site>,
}

impl Code {
    /// Checks what the executor's unchecked register access relies on:
    /// every register index in range, and no arithmetic destination equal
    /// to one of its operands.
    pub fn check(&self) -> Result<(), String> {
        let n = self.nregs as u32;
        let ok = |r: Reg| {
            if r < n {
                Ok(())
            } else {
                Err(format!("register {r} out of range"))
            }
        };
        for (pc, inst) in self.insts.iter().enumerate() {
            match *inst {
                Inst::Alu { d, a, b, c, .. } => {
                    [d, a, b, c].into_iter().try_for_each(ok)?;
                    if d == a || d == b || d == c {
                        return Err(format!("instruction {pc}: destination aliases an operand"));
                    }
                }
                Inst::Copy { d, a } | Inst::Store { d, a } | Inst::Deriv { d, a, .. } => {
                    ok(d)?;
                    ok(a)?;
                    if d == a && matches!(inst, Inst::Deriv { .. }) {
                        return Err(format!("instruction {pc}: destination aliases an operand"));
                    }
                }
                Inst::DynLoad {
                    d,
                    idx,
                    start,
                    n: len,
                }
                | Inst::DynStore {
                    src: d,
                    idx,
                    start,
                    n: len,
                } => {
                    ok(d)?;
                    ok(idx)?;
                    let c = self
                        .cands
                        .get(start as usize..(start + len) as usize)
                        .ok_or("candidates out of range")?;
                    c.iter().copied().try_for_each(ok)?;
                    if len == 0
                        || (matches!(inst, Inst::DynLoad { .. }) && (c.contains(&d) || d == idx))
                    {
                        return Err(format!("instruction {pc}: bad dynamic access"));
                    }
                }
                Inst::AluN { n, args, .. } => {
                    let m = self
                        .ext
                        .get(args as usize..args as usize + 4 * n as usize)
                        .filter(|_| (2..=4).contains(&n))
                        .ok_or("alu group operands out of range")?;
                    for w in m.chunks_exact(4) {
                        w.iter().copied().try_for_each(ok)?;
                        if w[1..].contains(&w[0]) {
                            return Err(format!(
                                "instruction {pc}: destination aliases an operand"
                            ));
                        }
                    }
                }
                Inst::Sum { d, args, n, prods } => {
                    if !crate::fused::sum_shape_ok(n, prods) {
                        return Err(format!("instruction {pc}: bad sum shape"));
                    }
                    let k = crate::fused::sum_operands(n, prods);
                    let ops = self
                        .ext
                        .get(args as usize..args as usize + k)
                        .ok_or("sum operands out of range")?;
                    ok(d)?;
                    ops.iter().copied().try_for_each(ok)?;
                    if ops.contains(&d) {
                        return Err(format!("instruction {pc}: destination aliases an operand"));
                    }
                }
                Inst::Normalize { args, n } => {
                    if !(2..=4).contains(&n) {
                        return Err(format!("instruction {pc}: bad normalize size"));
                    }
                    let n = n as usize;
                    let r = self
                        .ext
                        .get(args as usize..args as usize + 2 * n)
                        .ok_or("normalize operands out of range")?;
                    r.iter().copied().try_for_each(ok)?;
                    let (ins, outs) = r.split_at(n);
                    for (i, o) in outs.iter().enumerate() {
                        if ins.contains(o) || outs[..i].contains(o) {
                            return Err(format!("instruction {pc}: normalize outputs alias"));
                        }
                    }
                }
                Inst::IfBegin { cond, .. } | Inst::BreakIf { cond, .. } => ok(cond)?,
                _ => {}
            }
        }
        Ok(())
    }
}

/// Lanes of f32 viewed as register words.
pub(crate) fn as_u32(r: &[f32; LANES]) -> &[u32; LANES] {
    // SAFETY: same size and alignment, and every bit pattern is a valid u32.
    unsafe { &*(r as *const [f32; LANES] as *const [u32; LANES]) }
}

/// Registers for `LANES` lanes: words, viewed as f32 where needed.
pub(crate) fn as_f32(r: &[u32; LANES]) -> &[f32; LANES] {
    // SAFETY: same size and alignment, and every bit pattern is a valid f32.
    unsafe { &*(r as *const [u32; LANES] as *const [f32; LANES]) }
}
