//! The executor: runs a flat program (the `code` module) over one batch of
//! [`LANES`] lanes.
//!
//! Lane model: a batch is 64 lanes (an 8×8 ray packet, or 16 pixel
//! quads). Each register holds one 32-bit scalar for every lane, so one
//! instruction is one tight loop over 64 words, and the cost of
//! dispatching it is paid once per batch. `cur` is the set of lanes
//! executing the current instruction (a 64-bit mask); lanes leave and
//! rejoin it as control flow diverges and merges. For derivatives, lanes
//! `4q..4q+3` form quad `q`: (x, y), (x+1, y), (x, y+1), (x+1, y+1).
//!
//! Budget: every executed instruction counts 1 (for the whole batch); a
//! loop's back edge checks the count against the budget and stops the run
//! with `Trap::Budget` when it is exceeded. Only loops can run long
//! (there is no recursion), so this bounds every run.

use crate::code::{Code, Inst, Reg, as_f32};
use crate::host::Host;
use crate::hostcall;
use crate::kernelset::KernelSet;

/// Lanes per batch.
pub const LANES: usize = 64;

/// Why a run stopped early.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Trap {
    /// The loop at `code.sites[site]` exceeded the budget.
    Budget { site: u32 },
    /// The host refused the call at `code.sites[site]`.
    Host {
        site: u32,
        what: &'static str,
        message: String,
    },
}

/// A register file and mask slots for one compiled stage; reused across
/// batches (constants are written once).
pub(crate) struct Machine {
    pub regs: Vec<[u32; LANES]>,
    slots: Vec<u64>,
    kernels: &'static KernelSet,
}

/// Per-run settings.
pub(crate) struct RunEnv<'h> {
    pub host: &'h mut dyn Host,
    pub budget: u64,
    /// Whether quads hold real neighbours (implicit-LOD derivatives).
    pub quads: bool,
    /// Texture unit per sampler index.
    pub units: &'h [u32],
}

impl Machine {
    pub fn new(code: &Code, wide: bool) -> Machine {
        let mut regs = vec![[0u32; LANES]; code.nregs];
        for &(r, v) in &code.consts {
            regs[r as usize] = [v; LANES];
        }
        Machine {
            regs,
            slots: vec![0; code.nslots.max(1)],
            kernels: crate::kernelset::select(wide),
        }
    }

    /// Runs the prologue (hoisted uniform expressions) over all lanes;
    /// once, after the uniforms are written.
    pub fn run_prologue(&mut self, code: &Code, env: &mut RunEnv<'_>) -> Result<(), Trap> {
        self.run_range(code, 0, code.pre_len, u64::MAX, env)
            .map(|_| ())
    }

    /// Runs the per-batch program for the lanes in `entry`; returns the
    /// discarded lanes.
    pub fn run(&mut self, code: &Code, entry: u64, env: &mut RunEnv<'_>) -> Result<u64, Trap> {
        self.run_range(code, code.pre_len, code.insts.len(), entry, env)
    }

    fn run_range(
        &mut self,
        code: &Code,
        start: usize,
        end: usize,
        entry: u64,
        env: &mut RunEnv<'_>,
    ) -> Result<u64, Trap> {
        debug_assert!(self.regs.len() == code.nregs);
        let insts = &code.insts[..end];
        let mut cur = entry;
        let mut discarded = 0u64;
        let mut executed = 0u64;
        let mut pc = start;
        let slots = &mut self.slots[..];
        while pc < insts.len() {
            let inst = insts[pc];
            pc += 1;
            executed += 1;
            match inst {
                Inst::Alu { op, d, a, b, c } => {
                    let (d, a, b, c) = dabc(&mut self.regs, d, a, b, c);
                    // SAFETY: the kernel set was selected for this CPU
                    unsafe { (self.kernels.alu)(op, d, a, b, c) };
                }
                Inst::AluN { op, n, args } => {
                    let e = &code.ext[args as usize..args as usize + 4 * n as usize];
                    let nregs = self.regs.len();
                    assert!(e.iter().all(|&r| (r as usize) < nregs));
                    let p = self.regs.as_mut_ptr();
                    let mut members = [[p; 4]; 4];
                    for (m, w) in members.iter_mut().zip(e.chunks_exact(4)) {
                        // SAFETY: in bounds (asserted)
                        *m = std::array::from_fn(|i| unsafe { p.add(w[i] as usize) });
                    }
                    // SAFETY: the kernel set was selected for this CPU; the
                    // pointers are in bounds and each member's destination
                    // differs from its operands (`Code::check`)
                    unsafe { (self.kernels.alu_n)(op, &members[..n as usize]) };
                }
                Inst::Sum { d, args, n, prods } => {
                    let k = crate::fused::sum_operands(n, prods);
                    let ops = &code.ext[args as usize..args as usize + k];
                    let (d, refs) = d_and_operands(&mut self.regs, d, ops);
                    // SAFETY: the kernel set was selected for this CPU
                    unsafe { (self.kernels.sum)(n, prods, d, &refs) };
                }
                Inst::Normalize { args, n } => {
                    let (a, k) = (args as usize, n as usize);
                    let e = &code.ext[a..a + 2 * k];
                    let nregs = self.regs.len();
                    assert!(e.iter().all(|&r| (r as usize) < nregs));
                    let p = self.regs.as_mut_ptr();
                    // SAFETY: every index is in bounds (asserted); the
                    // outputs are distinct and alias no input (`Code::check`)
                    unsafe {
                        let ins: [&[u32; LANES]; 4] =
                            std::array::from_fn(|i| &*p.add(e[i.min(k - 1)] as usize));
                        let outs: [*mut [u32; LANES]; 4] =
                            std::array::from_fn(|i| p.add(e[k + i.min(k - 1)] as usize));
                        (self.kernels.normalize)(n, &ins, &outs);
                    }
                }
                Inst::Copy { d, a } => {
                    if d != a {
                        let (d, a, _, _) = dabc(&mut self.regs, d, a, a, a);
                        *d = *a;
                    }
                }
                Inst::Store { d, a } => {
                    if d != a {
                        let (d, a, _, _) = dabc(&mut self.regs, d, a, a, a);
                        store(d, a, cur, entry);
                    }
                }
                Inst::DynLoad { d, idx, start, n } => {
                    let cands = &code.cands[start as usize..(start + n) as usize];
                    let mut out = [0u32; LANES];
                    let ix = &self.regs[idx as usize];
                    for l in 0..LANES {
                        let k = (ix[l] as i32).clamp(0, n as i32 - 1) as usize;
                        out[l] = self.regs[cands[k] as usize][l];
                    }
                    self.regs[d as usize] = out;
                }
                Inst::DynStore { src, idx, start, n } => {
                    let cands = &code.cands[start as usize..(start + n) as usize];
                    let v = self.regs[src as usize];
                    let ix = self.regs[idx as usize];
                    for l in 0..LANES {
                        if cur >> l & 1 != 0 {
                            let k = (ix[l] as i32).clamp(0, n as i32 - 1) as usize;
                            self.regs[cands[k] as usize][l] = v[l];
                        }
                    }
                }
                Inst::Deriv { d, a, y, fine } => {
                    let v = self.regs[a as usize];
                    self.regs[d as usize] = derivative(&v, y, fine);
                }
                Inst::IfBegin {
                    cond,
                    slot,
                    else_pc,
                } => {
                    let s = slot as usize;
                    let t = cur & lanes_of(&self.regs[cond as usize]);
                    slots[s] = cur;
                    slots[s + 1] = cur & !t;
                    cur = t;
                    if t == 0 {
                        pc = else_pc as usize;
                    }
                }
                Inst::Else { slot, end_pc } => {
                    cur = slots[slot as usize + 1];
                    if cur == 0 {
                        pc = end_pc as usize;
                    }
                }
                Inst::IfEnd { slot } | Inst::LoopExit { slot } | Inst::FuncEnd { slot } => {
                    cur = slots[slot as usize]
                }
                Inst::LoopBegin { slot } => {
                    slots[slot as usize] = cur;
                    slots[slot as usize + 1] = cur;
                }
                Inst::LoopHead { slot, exit_pc } => {
                    let s = slot as usize;
                    slots[s + 2] = slots[s + 1];
                    cur = slots[s + 1];
                    if cur == 0 {
                        pc = exit_pc as usize;
                    }
                }
                Inst::Continuing { slot } => cur = slots[slot as usize + 1],
                Inst::BreakIf { cond, slot } => {
                    slots[slot as usize + 1] &= !(cur & lanes_of(&self.regs[cond as usize]))
                }
                Inst::LoopBack { head_pc, site, .. } => {
                    if executed > env.budget {
                        return Err(Trap::Budget { site });
                    }
                    pc = head_pc as usize;
                }
                Inst::FuncBegin { slot } => {
                    slots[slot as usize] = cur;
                    slots[slot as usize + 1] = cur;
                }
                Inst::Exit { from, to } => {
                    for s in &mut slots[from as usize..=to as usize] {
                        *s &= !cur;
                    }
                    cur = 0;
                }
                Inst::Kill { to } => {
                    for s in &mut slots[..=to as usize] {
                        *s &= !cur;
                    }
                    discarded |= cur;
                    cur = 0;
                }
                Inst::Sample { args } => {
                    hostcall::sample(&mut self.regs, code, args as usize, cur, env)
                }
                Inst::Fetch { args } => {
                    hostcall::fetch(&mut self.regs, code, args as usize, cur, env)?
                }
                Inst::TexSize { args } => {
                    hostcall::tex_size(&mut self.regs, code, args as usize, cur, env)?
                }
                Inst::Visibility { args, dir } => {
                    let e = &code.ext[args as usize..args as usize + 7];
                    let r = |i: usize| as_f32(&self.regs[e[i] as usize]);
                    let mut out = [1.0f32; LANES];
                    if cur != 0 {
                        let (p, q) = ([r(0), r(1), r(2)], [r(3), r(4), r(5)]);
                        if dir {
                            env.host.visibility_dir(cur, p, q, &mut out);
                        } else {
                            env.host.visibility(cur, p, q, &mut out);
                        }
                    }
                    self.regs[e[6] as usize] = out.map(f32::to_bits);
                }
                Inst::Live { .. } => {}
            }
        }
        Ok(discarded)
    }
}

/// Lanes whose bool word is true.
#[inline]
fn lanes_of(r: &[u32; LANES]) -> u64 {
    let mut m = 0u64;
    for (l, &w) in r.iter().enumerate() {
        m |= u64::from(w != 0) << l;
    }
    m
}

/// Masked copy; a full mask (`cur == entry`) copies everything.
#[inline]
fn store(d: &mut [u32; LANES], a: &[u32; LANES], cur: u64, entry: u64) {
    if cur == entry {
        *d = *a;
    } else {
        for l in 0..LANES {
            if cur >> l & 1 != 0 {
                d[l] = a[l];
            }
        }
    }
}

/// Quad differences as f32 (see the module docs for the lane order).
/// Fine: each row (x) or column (y) of the quad has its own difference;
/// coarse: the top row / left column's difference for the whole quad.
pub(crate) fn derivative(v: &[u32; LANES], y: bool, fine: bool) -> [u32; LANES] {
    let f = |l: usize| f32::from_bits(v[l]);
    let mut out = [0u32; LANES];
    for q in (0..LANES).step_by(4) {
        for i in 0..4 {
            let (row, col) = if fine { (i / 2, i % 2) } else { (0, 0) };
            let diff = if y {
                f(q + 2 + col) - f(q + col)
            } else {
                f(q + 2 * row + 1) - f(q + 2 * row)
            };
            out[q + i] = diff.to_bits();
        }
    }
    out
}

/// The destination and up to 8 operands of a `Sum` (unused slots repeat
/// the last operand).
#[inline(always)]
fn d_and_operands<'a>(
    regs: &'a mut [[u32; LANES]],
    d: Reg,
    ops: &[Reg],
) -> (&'a mut [u32; LANES], [&'a [u32; LANES]; 8]) {
    let n = regs.len();
    assert!((d as usize) < n && !ops.is_empty() && ops.len() <= 8);
    assert!(ops.iter().all(|&o| (o as usize) < n && o != d));
    let p = regs.as_mut_ptr();
    // SAFETY: every index is in bounds and no operand is `d` (asserted
    // above; `Code::check` proves it at compile time), so the mutable
    // reference does not alias the shared ones.
    unsafe {
        let refs = std::array::from_fn(|i| &*p.add(ops[i.min(ops.len() - 1)] as usize));
        (&mut *p.add(d as usize), refs)
    }
}

type Quad<'a> = (
    &'a mut [u32; LANES],
    &'a [u32; LANES],
    &'a [u32; LANES],
    &'a [u32; LANES],
);

/// The destination and operands of an ALU instruction.
#[inline(always)]
fn dabc(regs: &mut [[u32; LANES]], d: Reg, a: Reg, b: Reg, c: Reg) -> Quad<'_> {
    let (d, a, b, c) = (d as usize, a as usize, b as usize, c as usize);
    assert!(
        d < regs.len()
            && a < regs.len()
            && b < regs.len()
            && c < regs.len()
            && d != a
            && d != b
            && d != c
    );
    let p = regs.as_mut_ptr();
    // SAFETY: all four indices are in bounds and `d` differs from the
    // operands (asserted above; `Code::check` proves it for every
    // instruction at compile time), so the mutable reference is unique.
    unsafe { (&mut *p.add(d), &*p.add(a), &*p.add(b), &*p.add(c)) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fine_and_coarse_quads() {
        // value = 3x + 5y over one quad at (0,0): lanes (0,0),(1,0),(0,1),(1,1)
        let mut v = [0u32; LANES];
        for q in (0..LANES).step_by(4) {
            for i in 0..4 {
                let (x, y) = ((i % 2) as f32, (i / 2) as f32);
                v[q + i] = (3.0 * x + 5.0 * y + (x * y) * 7.0).to_bits();
            }
        }
        let dx = derivative(&v, false, true).map(f32::from_bits);
        let dy = derivative(&v, true, true).map(f32::from_bits);
        assert_eq!(&dx[..4], &[3.0, 3.0, 10.0, 10.0]);
        assert_eq!(&dy[..4], &[5.0, 12.0, 5.0, 12.0]);
        let cx = derivative(&v, false, false).map(f32::from_bits);
        assert_eq!(&cx[..4], &[3.0; 4]);
    }
}
