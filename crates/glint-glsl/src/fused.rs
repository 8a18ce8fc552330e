//! Kernels of the fused instructions ([`crate::code::Inst::Sum`] and
//! [`crate::code::Inst::Normalize`]): the same scalar operations in the
//! same order as the instructions they replace, done in one pass over
//! the lanes so intermediate values stay in machine registers.
//!
//! - `Sum` of `n` terms (2 ≤ n ≤ 4), term `i` a product `x·y` when bit
//!   `i` of `prods` is set, else one value: `((t0 + t1) + t2) + t3`, each
//!   product rounded before it is added (never an FMA);
//! - `Normalize` of `n` components (2 ≤ n ≤ 4): `len = sqrt(((x0·x0 + x1·x1)
//!   + x2·x2) + x3·x3)`, `out_i = x_i / len`, as `normalize` compiles
//!   unfused (see `compile/math.rs`).

use crate::exec::LANES;

type W = [u32; LANES];

#[inline(always)]
fn f(x: u32) -> f32 {
    f32::from_bits(x)
}

/// Number of operand registers of a `Sum`.
pub(crate) fn sum_operands(n: u8, prods: u8) -> usize {
    n as usize + (prods & ((1u8 << n) - 1)).count_ones() as usize
}

/// Whether the fused kernels exist for this shape.
pub(crate) fn sum_shape_ok(n: u8, prods: u8) -> bool {
    (2..=4).contains(&n) && prods & !((1u8 << n) - 1) == 0 && prods != 0
}

#[inline(always)]
fn sum_lanes<const N: usize, const P: u8>(d: &mut W, ops: &[&W; 8]) {
    for l in 0..LANES {
        let mut k = 0;
        let mut acc = 0.0f32;
        for i in 0..N {
            let t = if P >> i & 1 == 1 {
                let t = f(ops[k][l]) * f(ops[k + 1][l]);
                k += 2;
                t
            } else {
                let t = f(ops[k][l]);
                k += 1;
                t
            };
            acc = if i == 0 { t } else { acc + t };
        }
        d[l] = acc.to_bits();
    }
}

macro_rules! sum_dispatch {
    ($n:expr, $p:expr, $d:expr, $ops:expr; $($N:literal: [$($P:literal),*]),*) => {
        match ($n, $p) {
            $($(($N, $P) => sum_lanes::<$N, $P>($d, $ops),)*)*
            _ => unreachable!("Code::check accepts no other Sum shape"),
        }
    };
}

/// `Sum` over all lanes (`ops` holds the operands in term order).
#[inline(always)]
pub(crate) fn sum(n: u8, prods: u8, d: &mut W, ops: &[&W; 8]) {
    sum_dispatch!(n, prods, d, ops;
        2: [1, 2, 3],
        3: [1, 2, 3, 4, 5, 6, 7],
        4: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15])
}

/// Lanes per chunk of the multi-output kernels (one AVX2 vector).
const CHUNK: usize = 8;

/// # Safety
/// `out[..N]` must be valid, distinct, and not alias `x[..N]`.
#[inline(always)]
unsafe fn normalize_lanes<const N: usize>(x: &[&W; 4], out: &[*mut W; 4]) {
    for base in (0..LANES).step_by(CHUNK) {
        // all loads of a chunk come before its stores, so the outputs may
        // be written in place
        let mut v = [[0.0f32; CHUNK]; N];
        for i in 0..N {
            for l in 0..CHUNK {
                v[i][l] = f(x[i][base + l]);
            }
        }
        let mut len = [0.0f32; CHUNK];
        for l in 0..CHUNK {
            let mut dot = v[0][l] * v[0][l];
            for vi in v.iter().skip(1) {
                dot += vi[l] * vi[l];
            }
            len[l] = dot.sqrt();
        }
        for i in 0..N {
            // SAFETY: the caller's contract
            let o = unsafe { &mut *out[i] };
            for l in 0..CHUNK {
                o[base + l] = (v[i][l] / len[l]).to_bits();
            }
        }
    }
}

/// `Normalize` of `n` components over all lanes, into `out[..n]`.
///
/// # Safety
/// `out[..n]` must be valid, distinct, and not alias `x[..n]`.
#[inline(always)]
pub(crate) unsafe fn normalize(n: u8, x: &[&W; 4], out: &[*mut W; 4]) {
    // SAFETY: the caller's contract
    unsafe {
        match n {
            2 => normalize_lanes::<2>(x, out),
            3 => normalize_lanes::<3>(x, out),
            4 => normalize_lanes::<4>(x, out),
            _ => unreachable!("Code::check accepts no other Normalize size"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::Alu;

    fn lanes(seed: f32) -> W {
        std::array::from_fn(|l| ((l as f32 - 20.0) * seed + 0.37).to_bits())
    }

    #[test]
    fn every_sum_shape_is_the_unfused_chain() {
        let regs: Vec<W> = (0..8).map(|i| lanes(0.11 + i as f32 * 0.07)).collect();
        let ops: [&W; 8] = std::array::from_fn(|i| &regs[i]);
        for n in 2..=4u8 {
            for p in 1..(1u8 << n) {
                let mut d = [0; LANES];
                sum(n, p, &mut d, &ops);
                for l in 0..LANES {
                    let mut k = 0;
                    let mut acc = 0;
                    for i in 0..n {
                        let t = if p >> i & 1 == 1 {
                            k += 2;
                            Alu::FMul.eval(ops[k - 2][l], ops[k - 1][l], 0)
                        } else {
                            k += 1;
                            ops[k - 1][l]
                        };
                        acc = if i == 0 { t } else { Alu::FAdd.eval(acc, t, 0) };
                    }
                    assert_eq!(k, sum_operands(n, p));
                    assert_eq!(d[l], acc, "n {n} prods {p:b} lane {l}");
                }
            }
        }
    }

    #[test]
    fn normalize_is_the_unfused_sequence() {
        let regs: Vec<W> = (0..4).map(|i| lanes(0.3 - i as f32 * 0.13)).collect();
        let x: [&W; 4] = std::array::from_fn(|i| &regs[i]);
        for n in 2..=4u8 {
            let mut out = [[0; LANES]; 4];
            let [a, b, c, d] = &mut out;
            let ptrs = [a as *mut W, b as *mut W, c as *mut W, d as *mut W];
            // SAFETY: four distinct local arrays
            unsafe { normalize(n, &x, &ptrs) };
            for l in 0..LANES {
                let mut dot = Alu::FMul.eval(x[0][l], x[0][l], 0);
                for i in 1..n as usize {
                    let p = Alu::FMul.eval(x[i][l], x[i][l], 0);
                    dot = Alu::FAdd.eval(dot, p, 0);
                }
                let len = Alu::FSqrt.eval(dot, 0, 0);
                for i in 0..n as usize {
                    assert_eq!(out[i][l], Alu::FDiv.eval(x[i][l], len, 0));
                }
            }
        }
    }
}
