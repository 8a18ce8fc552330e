//! The lane loops, compiled twice: for the baseline target and, on
//! x86-64, with AVX2 enabled (chosen at run time when the CPU has it and
//! [`crate::Options::wide_kernels`] is on).
//!
//! Both sets inline the same code ([`Alu::run`], [`crate::fused`]); only
//! the vector width differs. Every operation is IEEE-exact per lane
//! (add, mul, div, sqrt, compares, conversions, and Rust's scalar
//! `mul_add`, which is a correctly rounded FMA either way; there is no
//! contraction of separate multiplies and adds), and transcendentals are
//! the same libm calls, so the two sets give the same bits.

use crate::exec::LANES;
use crate::fused;
use crate::kernels::Alu;

type W = [u32; LANES];

/// One set of lane loops.
pub(crate) struct KernelSet {
    pub name: &'static str,
    /// Safety: the set must be [`select`]ed (its CPU features present).
    pub alu: unsafe fn(Alu, &mut W, &W, &W, &W),
    /// Safety also: as [`Alu::run_n`].
    pub alu_n: unsafe fn(Alu, &[[*mut W; 4]]),
    pub sum: unsafe fn(u8, u8, &mut W, &[&W; 8]),
    /// Safety also: the outputs are valid, distinct and alias no input.
    pub normalize: unsafe fn(u8, &[&W; 4], &[*mut W; 4]),
}

mod base {
    use super::*;
    pub unsafe fn alu(op: Alu, d: &mut W, a: &W, b: &W, c: &W) {
        op.run(d, a, b, c)
    }
    pub unsafe fn alu_n(op: Alu, members: &[[*mut W; 4]]) {
        unsafe { op.run_n(members) }
    }
    pub unsafe fn sum(n: u8, p: u8, d: &mut W, ops: &[&W; 8]) {
        fused::sum(n, p, d, ops)
    }
    pub unsafe fn normalize(n: u8, x: &[&W; 4], out: &[*mut W; 4]) {
        unsafe { fused::normalize(n, x, out) }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::*;
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn alu(op: Alu, d: &mut W, a: &W, b: &W, c: &W) {
        op.run(d, a, b, c)
    }
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn alu_n(op: Alu, members: &[[*mut W; 4]]) {
        unsafe { op.run_n(members) }
    }
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn sum(n: u8, p: u8, d: &mut W, ops: &[&W; 8]) {
        fused::sum(n, p, d, ops)
    }
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn normalize(n: u8, x: &[&W; 4], out: &[*mut W; 4]) {
        unsafe { fused::normalize(n, x, out) }
    }
}

static BASE: KernelSet = KernelSet {
    name: "baseline",
    alu: base::alu,
    alu_n: base::alu_n,
    sum: base::sum,
    normalize: base::normalize,
};

#[cfg(target_arch = "x86_64")]
static AVX2: KernelSet = KernelSet {
    name: "avx2",
    alu: avx2::alu,
    alu_n: avx2::alu_n,
    sum: avx2::sum,
    normalize: avx2::normalize,
};

/// The widest set this CPU runs, or the baseline when `wide` is false.
pub(crate) fn select(wide: bool) -> &'static KernelSet {
    #[cfg(target_arch = "x86_64")]
    if wide
        && std::arch::is_x86_feature_detected!("avx2")
        && std::arch::is_x86_feature_detected!("fma")
    {
        return &AVX2;
    }
    let _ = wide;
    &BASE
}
