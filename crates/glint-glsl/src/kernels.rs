//! The scalar operations of the flat program, defined once.
//!
//! Each operation works on 32-bit register words: `f(x)` reads an f32,
//! `i(x)` an i32, a bool is all ones (true) or zero. The one table below
//! generates both the compile-time evaluator used for constant folding
//! ([`Alu::eval`]) and the lane loops of the executor ([`Alu::run`]), so a
//! folded constant and a computed value cannot disagree.
//!
//! Definitions follow the GLSL 4.60 specification §8 where it gives one:
//! `min(x, y) = y < x ? y : x`, `max(x, y) = x < y ? y : x`,
//! `clamp = min(max(x, lo), hi)`, `mix = x·(1−a) + y·a`, `step = x < edge ? 0 : 1`,
//! `smoothstep` with `t = clamp((x−e0)/(e1−e0), 0, 1)`, `t·t·(3−2t)`,
//! `fract = x − floor(x)`, `inversesqrt = 1/sqrt(x)`, `sign(0) = 0`.
//! Transcendentals are Rust's f32 functions (`powf`, `exp`, `exp2`, `ln`,
//! `log2`, `sin`, …), so a shader and a Rust reference that call the same
//! functions agree exactly. `round` rounds half to even. Integer division
//! and remainder by zero give 0 (GLSL leaves them undefined); integer
//! arithmetic wraps; float→int conversion saturates (NaN → 0).

use crate::exec::LANES;

#[inline(always)]
fn f(x: u32) -> f32 {
    f32::from_bits(x)
}
#[inline(always)]
fn i(x: u32) -> i32 {
    x as i32
}
#[inline(always)]
fn fb(x: f32) -> u32 {
    x.to_bits()
}
#[inline(always)]
fn ib(x: i32) -> u32 {
    x as u32
}
#[inline(always)]
fn bb(x: bool) -> u32 {
    if x { u32::MAX } else { 0 }
}
#[inline(always)]
fn fmin(x: f32, y: f32) -> f32 {
    if y < x { y } else { x }
}
#[inline(always)]
fn fmax(x: f32, y: f32) -> f32 {
    if x < y { y } else { x }
}
#[inline(always)]
fn fsign(x: f32) -> f32 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}
#[inline(always)]
fn smooth(e0: f32, e1: f32, x: f32) -> f32 {
    let t = fmin(fmax((x - e0) / (e1 - e0), 0.0), 1.0);
    t * t * (3.0 - 2.0 * t)
}

macro_rules! alu_table {
    (
        unary: [$($u:ident($ua:ident) = $ue:expr),* $(,)?]
        binary: [$($b:ident($ba:ident, $bb:ident) = $be:expr),* $(,)?]
        ternary: [$($t:ident($ta:ident, $tb:ident, $tc:ident) = $te:expr),* $(,)?]
    ) => {
        /// One scalar operation (see the module docs for definitions).
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub(crate) enum Alu { $($u,)* $($b,)* $($t,)* }

        impl Alu {
            /// Number of operands.
            pub fn arity(self) -> usize {
                match self { $(Alu::$u => 1,)* $(Alu::$b => 2,)* $(Alu::$t => 3,)* }
            }

            /// The operation on one lane's words (operands past the arity are ignored).
            #[allow(unused_variables)]
            pub fn eval(self, a: u32, b: u32, c: u32) -> u32 {
                match self {
                    $(Alu::$u => { let $ua = a; $ue })*
                    $(Alu::$b => { let ($ba, $bb) = (a, b); $be })*
                    $(Alu::$t => { let ($ta, $tb, $tc) = (a, b, c); $te })*
                }
            }

            /// The operation over all lanes: `d[l] = op(a[l], b[l], c[l])`
            /// (inlined into each kernel set of [`crate::kernelset`]).
            #[inline(always)]
            pub fn run(self, d: &mut [u32; LANES], a: &[u32; LANES], b: &[u32; LANES], c: &[u32; LANES]) {
                match self {
                    $(Alu::$u => for l in 0..LANES { let $ua = a[l]; d[l] = $ue; },)*
                    $(Alu::$b => for l in 0..LANES { let ($ba, $bb) = (a[l], b[l]); d[l] = $be; },)*
                    $(Alu::$t => for l in 0..LANES { let ($ta, $tb, $tc) = (a[l], b[l], c[l]); d[l] = $te; },)*
                }
            }

            /// [`Alu::run`] for each member `[d, a, b, c]` in order, with
            /// one dispatch on the operation for all of them.
            ///
            /// # Safety
            /// Every pointer must be valid, and each member's `d` must
            /// differ from its own `a`, `b` and `c`.
            #[inline(always)]
            pub unsafe fn run_n(self, members: &[[*mut [u32; LANES]; 4]]) {
                // SAFETY (each arm): the caller's contract; the references
                // live for one member only
                match self {
                    $(Alu::$u => for m in members {
                        let (d, a) = unsafe { (&mut *m[0], &*m[1]) };
                        for l in 0..LANES { let $ua = a[l]; d[l] = $ue; }
                    },)*
                    $(Alu::$b => for m in members {
                        let (d, a, b) = unsafe { (&mut *m[0], &*m[1], &*m[2]) };
                        for l in 0..LANES { let ($ba, $bb) = (a[l], b[l]); d[l] = $be; }
                    },)*
                    $(Alu::$t => for m in members {
                        let (d, a, b, c) = unsafe { (&mut *m[0], &*m[1], &*m[2], &*m[3]) };
                        for l in 0..LANES { let ($ta, $tb, $tc) = (a[l], b[l], c[l]); d[l] = $te; }
                    },)*
                }
            }
        }
    };
}

alu_table! {
    unary: [
        FNeg(x) = fb(-f(x)),
        FAbs(x) = fb(f(x).abs()),
        FSign(x) = fb(fsign(f(x))),
        FFloor(x) = fb(f(x).floor()),
        FCeil(x) = fb(f(x).ceil()),
        FFract(x) = fb(f(x) - f(x).floor()),
        FRound(x) = fb(f(x).round_ties_even()),
        FTrunc(x) = fb(f(x).trunc()),
        FSqrt(x) = fb(f(x).sqrt()),
        FInvSqrt(x) = fb(1.0 / f(x).sqrt()),
        FExp(x) = fb(f(x).exp()),
        FExp2(x) = fb(f(x).exp2()),
        FLog(x) = fb(f(x).ln()),
        FLog2(x) = fb(f(x).log2()),
        FSin(x) = fb(f(x).sin()),
        FCos(x) = fb(f(x).cos()),
        FTan(x) = fb(f(x).tan()),
        FAsin(x) = fb(f(x).asin()),
        FAcos(x) = fb(f(x).acos()),
        FAtan(x) = fb(f(x).atan()),
        FSinh(x) = fb(f(x).sinh()),
        FCosh(x) = fb(f(x).cosh()),
        FTanh(x) = fb(f(x).tanh()),
        FAsinh(x) = fb(f(x).asinh()),
        FAcosh(x) = fb(f(x).acosh()),
        FAtanh(x) = fb(f(x).atanh()),
        FRadians(x) = fb(f(x) * (std::f64::consts::PI / 180.0) as f32),
        FDegrees(x) = fb(f(x) * (180.0 / std::f64::consts::PI) as f32),
        FIsNan(x) = bb(f(x).is_nan()),
        FIsInf(x) = bb(f(x).is_infinite()),
        INeg(x) = ib(i(x).wrapping_neg()),
        IAbs(x) = ib(i(x).wrapping_abs()),
        ISign(x) = ib(i(x).signum()),
        Not(x) = !x,
        F2I(x) = ib(f(x) as i32),
        F2U(x) = f(x) as u32,
        I2F(x) = fb(i(x) as f32),
        U2F(x) = fb(x as f32),
        B2F(x) = fb(if x != 0 { 1.0 } else { 0.0 }),
        B2I(x) = u32::from(x != 0),
        F2B(x) = bb(f(x) != 0.0),
        I2B(x) = bb(x != 0),
    ]
    binary: [
        FAdd(x, y) = fb(f(x) + f(y)),
        FSub(x, y) = fb(f(x) - f(y)),
        FMul(x, y) = fb(f(x) * f(y)),
        FDiv(x, y) = fb(f(x) / f(y)),
        FRem(x, y) = fb(f(x) % f(y)),
        FMin(x, y) = fb(fmin(f(x), f(y))),
        FMax(x, y) = fb(fmax(f(x), f(y))),
        FPow(x, y) = fb(f(x).powf(f(y))),
        FAtan2(y, x) = fb(f(y).atan2(f(x))),
        FStep(edge, x) = fb(if f(x) < f(edge) { 0.0 } else { 1.0 }),
        FEq(x, y) = bb(f(x) == f(y)),
        FNe(x, y) = bb(f(x) != f(y)),
        FLt(x, y) = bb(f(x) < f(y)),
        FLe(x, y) = bb(f(x) <= f(y)),
        FGt(x, y) = bb(f(x) > f(y)),
        FGe(x, y) = bb(f(x) >= f(y)),
        IAdd(x, y) = x.wrapping_add(y),
        ISub(x, y) = x.wrapping_sub(y),
        IMul(x, y) = x.wrapping_mul(y),
        IDiv(x, y) = if y == 0 { 0 } else { ib(i(x).wrapping_div(i(y))) },
        IRem(x, y) = if y == 0 { 0 } else { ib(i(x).wrapping_rem(i(y))) },
        UDiv(x, y) = x.checked_div(y).unwrap_or(0),
        URem(x, y) = x.checked_rem(y).unwrap_or(0),
        IMin(x, y) = ib(i(x).min(i(y))),
        IMax(x, y) = ib(i(x).max(i(y))),
        UMin(x, y) = x.min(y),
        UMax(x, y) = x.max(y),
        IEq(x, y) = bb(x == y),
        INe(x, y) = bb(x != y),
        ILt(x, y) = bb(i(x) < i(y)),
        ILe(x, y) = bb(i(x) <= i(y)),
        IGt(x, y) = bb(i(x) > i(y)),
        IGe(x, y) = bb(i(x) >= i(y)),
        ULt(x, y) = bb(x < y),
        ULe(x, y) = bb(x <= y),
        UGt(x, y) = bb(x > y),
        UGe(x, y) = bb(x >= y),
        And(x, y) = x & y,
        Or(x, y) = x | y,
        Xor(x, y) = x ^ y,
        Shl(x, y) = x.wrapping_shl(y),
        ShrI(x, y) = ib(i(x).wrapping_shr(y)),
        ShrU(x, y) = x.wrapping_shr(y),
    ]
    ternary: [
        FClamp(x, lo, hi) = fb(fmin(fmax(f(x), f(lo)), f(hi))),
        FMix(x, y, a) = fb(f(x) * (1.0 - f(a)) + f(y) * f(a)),
        FSmoothStep(e0, e1, x) = fb(smooth(f(e0), f(e1), f(x))),
        FFma(x, y, z) = fb(f(x).mul_add(f(y), f(z))),
        // fused by the compiler from a product and a difference (two roundings)
        FSubMul(x, a, b) = fb(f(x) - f(a) * f(b)),
        FMulSub(a, b, x) = fb(f(a) * f(b) - f(x)),
        IClamp(x, lo, hi) = ib(i(x).max(i(lo)).min(i(hi))),
        UClamp(x, lo, hi) = x.max(lo).min(hi),
        Select(cond, yes, no) = (yes & cond) | (no & !cond),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eval_matches_run() {
        let a: [u32; LANES] = std::array::from_fn(|l| (l as f32 * 0.37 - 5.0).to_bits());
        let b: [u32; LANES] = std::array::from_fn(|l| (l as f32 * -0.21 + 2.5).to_bits());
        let c: [u32; LANES] = std::array::from_fn(|l| (l as f32 * 0.05).to_bits());
        for op in [
            Alu::FPow,
            Alu::FMix,
            Alu::FAtan2,
            Alu::FSmoothStep,
            Alu::IDiv,
            Alu::FFract,
        ] {
            let mut d = [0u32; LANES];
            op.run(&mut d, &a, &b, &c);
            for l in 0..LANES {
                assert_eq!(d[l], op.eval(a[l], b[l], c[l]), "{op:?} lane {l}");
            }
        }
    }

    #[test]
    fn glsl_definitions() {
        let e = |op: Alu, x: f32, y: f32, z: f32| {
            f32::from_bits(op.eval(x.to_bits(), y.to_bits(), z.to_bits()))
        };
        assert_eq!(e(Alu::FStep, 0.5, 0.5, 0.0), 1.0);
        assert_eq!(e(Alu::FStep, 0.5, 0.4, 0.0), 0.0);
        assert_eq!(e(Alu::FFract, -1.25, 0.0, 0.0), 0.75);
        assert_eq!(e(Alu::FSign, -0.0, 0.0, 0.0), 0.0);
        assert_eq!(e(Alu::FMix, 2.0, 4.0, 0.25), 2.5);
        assert_eq!(e(Alu::FSmoothStep, 0.0, 1.0, 0.5), 0.5);
        assert_eq!(Alu::IDiv.eval(7, 0, 0), 0);
        assert_eq!(Alu::IDiv.eval((-7i32) as u32, 2, 0) as i32, -3);
        assert_eq!(
            Alu::IDiv.eval(i32::MIN as u32, (-1i32) as u32, 0) as i32,
            i32::MIN
        );
    }
}
