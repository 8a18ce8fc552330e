//! The AVX2 and AVX-512 versions, in `std::arch` intrinsics. Every
//! comparison mirrors [`PreTri::intersect`]'s, NaN cases included.

use std::arch::x86_64::*;

use glam::Vec3;

use super::cull::ChildCull;
use super::lanes::{Children, Lanes, insert};
pub use super::x86_packed::avx512_mt_packed;
use super::{LANES, Packet};
use crate::raytrace::tri::PreTri;
use crate::raytrace::wide::WIDTH;

/// The Möller–Trumbore arithmetic of [`PreTri::intersect`] on the
/// lanes `l0..` of a packet, in one instruction set's intrinsics: the
/// same operations in the same order at either width, so both kernels
/// give the plain path's bits. Gives (det, b1, b2, t).
macro_rules! mt_arith {
    ($p:ident, $l0:ident, $tri:ident, $s:ident, $q:ident, $e2q:ident,
     $load:ident, $set1:ident, $mul:ident, $add:ident, $sub:ident, $div:ident) => {{
        let dx = $load($p.dx.as_ptr().add($l0));
        let dy = $load($p.dy.as_ptr().add($l0));
        let dz = $load($p.dz.as_ptr().add($l0));
        let (e1, e2) = ($tri.e1, $tri.e2);
        let m = $mul;
        let px = $sub(m(dy, $set1(e2.z)), m($set1(e2.y), dz));
        let py = $sub(m(dz, $set1(e2.x)), m($set1(e2.z), dx));
        let pz = $sub(m(dx, $set1(e2.y)), m($set1(e2.x), dy));
        let det = $add(
            $add(m($set1(e1.x), px), m($set1(e1.y), py)),
            m($set1(e1.z), pz),
        );
        let inv = $div($set1(1.0), det);
        let b1 = m(
            $add(
                $add(m($set1($s.x), px), m($set1($s.y), py)),
                m($set1($s.z), pz),
            ),
            inv,
        );
        let b2 = m(
            $add(
                $add(m(dx, $set1($q.x)), m(dy, $set1($q.y))),
                m(dz, $set1($q.z)),
            ),
            inv,
        );
        let t = m($set1($e2q), inv);
        (det, b1, b2, t)
    }};
}

pub struct Avx2;
pub struct Avx512;

impl Lanes for Avx2 {
    const N: usize = 8;
    #[inline(always)]
    fn mt(
        p: &mut Packet,
        l0: usize,
        bits: u64,
        tri: &PreTri,
        s: Vec3,
        q: Vec3,
        e2q: f32,
        id: u32,
        tmin: f32,
    ) {
        // SAFETY: only reached from `trace_avx2`, on a CPU with AVX2;
        // `l0 + 8 <= 64` and the arrays are 64-byte aligned.
        unsafe { avx2_mt(p, l0, bits, tri, s, q, e2q, id, tmin) }
    }
    #[inline(always)]
    fn ge_mask(t: &[f32; LANES], x: f32) -> u64 {
        // SAFETY: as above.
        unsafe { avx2_ge_mask(t, x) }
    }
    #[inline(always)]
    fn max_t(t: &[f32; LANES]) -> f32 {
        // SAFETY: as above.
        unsafe { avx2_max_t(t) }
    }
    #[inline(always)]
    fn children(c: &ChildCull, child: &[u32; WIDTH], m: u64, far: f32) -> (Children, usize) {
        // SAFETY: as above.
        let (masks, live) = unsafe { super::cull::avx2_child_masks(c, child, m, far) };
        sorted_children(c, masks, live)
    }
}

impl Lanes for Avx512 {
    const N: usize = 16;
    #[inline(always)]
    fn mt(
        p: &mut Packet,
        l0: usize,
        bits: u64,
        tri: &PreTri,
        s: Vec3,
        q: Vec3,
        e2q: f32,
        id: u32,
        tmin: f32,
    ) {
        // SAFETY: only reached from `trace_avx512`, on a CPU with
        // AVX-512; `l0 + 16 <= 64` and the arrays are 64-byte aligned.
        unsafe { avx512_mt(p, l0, bits, tri, s, q, e2q, id, tmin) }
    }
    #[inline(always)]
    fn ge_mask(t: &[f32; LANES], x: f32) -> u64 {
        // SAFETY: as above.
        unsafe { avx512_ge_mask(t, x) }
    }
    #[inline(always)]
    fn max_t(t: &[f32; LANES]) -> f32 {
        // SAFETY: as above.
        unsafe { avx512_max_t(t) }
    }
    #[inline(always)]
    fn mt_packed(p: &mut Packet, m: u64, tris: &[PreTri], o: Vec3, tmin: f32) -> bool {
        if m.count_ones() > 16 {
            return false;
        }
        // SAFETY: as above; `m` has at most 16 lanes.
        unsafe { avx512_mt_packed(p, m, tris, o, tmin) };
        true
    }
    #[inline(always)]
    fn children(c: &ChildCull, child: &[u32; WIDTH], m: u64, far: f32) -> (Children, usize) {
        // SAFETY: as above.
        let (masks, live) = unsafe { super::cull::avx512_child_masks(c, child, m, far) };
        sorted_children(c, masks, live)
    }
}

/// The children of `live` (bits by slot) with their lanes `masks`, in
/// the visiting order of [`Lanes::children`].
#[inline(always)]
fn sorted_children(c: &ChildCull, masks: [u64; WIDTH], mut live: u32) -> (Children, usize) {
    let mut list = [(0.0f32, 0usize, 0u64); WIDTH];
    let mut n = 0;
    while live != 0 {
        let i = live.trailing_zeros() as usize;
        live &= live - 1;
        insert(&mut list, &mut n, (c.depth[i], i, masks[i]));
    }
    (list, n)
}

/// [`Lanes::mt`] for the 8 lanes `l0..l0 + 8` in AVX2: the Möller–Trumbore
/// test of `tri` on those lanes set in `bits`, keeping each lane's closest
/// hit.
///
/// # Safety
/// The CPU must support AVX2 and FMA ([`super::Simd::Avx2`]`.available()`),
/// and `l0` must be a multiple of 8 with `l0 + 8 <= LANES` (the loads and
/// stores are aligned, 8-lane accesses into the packet's arrays).
#[inline]
#[target_feature(enable = "avx2,fma")]
#[allow(clippy::too_many_arguments)]
pub unsafe fn avx2_mt(
    p: &mut Packet,
    l0: usize,
    bits: u64,
    tri: &PreTri,
    s: Vec3,
    q: Vec3,
    e2q: f32,
    id: u32,
    tmin: f32,
) {
    unsafe {
        let (det, b1, b2, t) = mt_arith!(
            p,
            l0,
            tri,
            s,
            q,
            e2q,
            _mm256_load_ps,
            _mm256_set1_ps,
            _mm256_mul_ps,
            _mm256_add_ps,
            _mm256_sub_ps,
            _mm256_div_ps
        );
        let zero = _mm256_setzero_ps();
        let one = _mm256_set1_ps(1.0);
        let lane_bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
        let on = _mm256_cmpeq_epi32(
            _mm256_and_si256(_mm256_set1_epi32(((bits & 0xFF) as i32) & 0xFF), lane_bits),
            lane_bits,
        );
        let mut ok = _mm256_and_ps(
            _mm256_castsi256_ps(on),
            _mm256_cmp_ps::<_CMP_NEQ_UQ>(det, zero),
        );
        ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_GE_OQ>(b1, zero));
        ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_LE_OQ>(b1, one));
        ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_NLT_UQ>(b2, zero));
        ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_NGT_UQ>(_mm256_add_ps(b1, b2), one));
        ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_GE_OQ>(t, _mm256_set1_ps(tmin)));
        // No early return where no lane passes: that branch, taken or not
        // by the data, stalled each test on its division (the blends
        // below keep a lane that did not pass as it was).
        let tb = _mm256_load_ps(p.t.as_ptr().add(l0));
        let ib = _mm256_load_si256(p.tri.as_ptr().add(l0) as *const __m256i);
        // id < ib, unsigned: flip the sign bits and compare signed.
        let flip = _mm256_set1_epi32(i32::MIN);
        let id_lt = _mm256_cmpgt_epi32(
            _mm256_xor_si256(ib, flip),
            _mm256_xor_si256(_mm256_set1_epi32(id as i32), flip),
        );
        let tie = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_EQ_OQ>(t, tb),
            _mm256_castsi256_ps(id_lt),
        );
        let better = _mm256_and_ps(ok, _mm256_or_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(t, tb), tie));
        // Whole stores of the blends (`opaque`: not masked stores).
        let tb = opaque(_mm256_blendv_ps(tb, t, better));
        _mm256_store_ps(p.t.as_mut_ptr().add(l0), tb);
        let ids = _mm256_castps_si256(opaque(_mm256_blendv_ps(
            _mm256_castsi256_ps(ib),
            _mm256_castsi256_ps(_mm256_set1_epi32(id as i32)),
            better,
        )));
        _mm256_store_si256(p.tri.as_mut_ptr().add(l0) as *mut __m256i, ids);
        let pb1 = p.b1.as_mut_ptr().add(l0);
        _mm256_store_ps(
            pb1,
            opaque(_mm256_blendv_ps(_mm256_load_ps(pb1), b1, better)),
        );
        let pb2 = p.b2.as_mut_ptr().add(l0);
        _mm256_store_ps(
            pb2,
            opaque(_mm256_blendv_ps(_mm256_load_ps(pb2), b2, better)),
        );
    }
}

/// `v`, hidden from the optimiser: a store of a blend with what the
/// address held stays a whole store (LLVM would make it a masked store,
/// `vmaskmovps`, which AMD's cores run many times slower).
///
/// # Safety
/// The CPU must support AVX.
#[inline]
#[target_feature(enable = "avx")]
pub(crate) unsafe fn opaque(mut v: __m256) -> __m256 {
    // SAFETY: an empty instruction; the value stays in its register.
    unsafe {
        std::arch::asm!("/* {0} */", inout(ymm_reg) v, options(pure, nomem, nostack, preserves_flags));
    }
    v
}

/// The lanes whose `t` is at least `x`, as a 64-bit mask, in AVX2.
///
/// # Safety
/// The CPU must support AVX2 ([`super::Simd::Avx2`]`.available()`).
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn avx2_ge_mask(t: &[f32; LANES], x: f32) -> u64 {
    unsafe {
        let xv = _mm256_set1_ps(x);
        let mut m = 0u64;
        for c in 0..8 {
            let v = _mm256_loadu_ps(t.as_ptr().add(8 * c));
            m |= (_mm256_movemask_ps(_mm256_cmp_ps::<_CMP_GE_OQ>(v, xv)) as u64 & 0xFF) << (8 * c);
        }
        m
    }
}

/// The largest `t` of all 64 lanes, in AVX2.
///
/// # Safety
/// The CPU must support AVX2 ([`super::Simd::Avx2`]`.available()`).
#[inline]
#[target_feature(enable = "avx2")]
pub unsafe fn avx2_max_t(t: &[f32; LANES]) -> f32 {
    unsafe {
        let mut v = _mm256_loadu_ps(t.as_ptr());
        for c in 1..8 {
            v = _mm256_max_ps(v, _mm256_loadu_ps(t.as_ptr().add(8 * c)));
        }
        let h = _mm_max_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps::<1>(v));
        let h = _mm_max_ps(h, _mm_movehl_ps(h, h));
        let h = _mm_max_ss(h, _mm_shuffle_ps::<1>(h, h));
        _mm_cvtss_f32(h)
    }
}

/// [`Lanes::mt`] for the 16 lanes `l0..l0 + 16` in AVX-512: the
/// Möller–Trumbore test of `tri` on those lanes set in `bits`, keeping each
/// lane's closest hit.
///
/// # Safety
/// The CPU must support AVX-512 F/VL/BW/DQ
/// ([`super::Simd::Avx512`]`.available()`), and `l0` must be a multiple of
/// 16 with `l0 + 16 <= LANES` (the loads and stores are aligned, 16-lane
/// accesses into the packet's arrays).
#[inline]
#[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
#[allow(clippy::too_many_arguments)]
pub unsafe fn avx512_mt(
    p: &mut Packet,
    l0: usize,
    bits: u64,
    tri: &PreTri,
    s: Vec3,
    q: Vec3,
    e2q: f32,
    id: u32,
    tmin: f32,
) {
    unsafe {
        let (det, b1, b2, t) = mt_arith!(
            p,
            l0,
            tri,
            s,
            q,
            e2q,
            _mm512_load_ps,
            _mm512_set1_ps,
            _mm512_mul_ps,
            _mm512_add_ps,
            _mm512_sub_ps,
            _mm512_div_ps
        );
        let zero = _mm512_setzero_ps();
        let one = _mm512_set1_ps(1.0);
        let mut ok: __mmask16 = (bits & 0xFFFF) as u16;
        ok = _mm512_mask_cmp_ps_mask::<_CMP_NEQ_UQ>(ok, det, zero);
        ok = _mm512_mask_cmp_ps_mask::<_CMP_GE_OQ>(ok, b1, zero);
        ok = _mm512_mask_cmp_ps_mask::<_CMP_LE_OQ>(ok, b1, one);
        ok = _mm512_mask_cmp_ps_mask::<_CMP_NLT_UQ>(ok, b2, zero);
        ok = _mm512_mask_cmp_ps_mask::<_CMP_NGT_UQ>(ok, _mm512_add_ps(b1, b2), one);
        ok = _mm512_mask_cmp_ps_mask::<_CMP_GE_OQ>(ok, t, _mm512_set1_ps(tmin));
        if ok == 0 {
            return;
        }
        let tb = _mm512_load_ps(p.t.as_ptr().add(l0));
        let ib = _mm512_load_si512(p.tri.as_ptr().add(l0) as *const __m512i);
        let idv = _mm512_set1_epi32(id as i32);
        let lt = _mm512_mask_cmp_ps_mask::<_CMP_LT_OQ>(ok, t, tb);
        let eq = _mm512_mask_cmp_ps_mask::<_CMP_EQ_OQ>(ok, t, tb);
        let tie = _mm512_mask_cmplt_epu32_mask(eq, idv, ib);
        let better = lt | tie;
        _mm512_mask_store_ps(p.t.as_mut_ptr().add(l0), better, t);
        _mm512_mask_store_epi32(p.tri.as_mut_ptr().add(l0) as *mut i32, better, idv);
        _mm512_mask_store_ps(p.b1.as_mut_ptr().add(l0), better, b1);
        _mm512_mask_store_ps(p.b2.as_mut_ptr().add(l0), better, b2);
    }
}

/// The lanes whose `t` is at least `x`, as a 64-bit mask, in AVX-512.
///
/// # Safety
/// The CPU must support AVX-512 F/VL/BW/DQ
/// ([`super::Simd::Avx512`]`.available()`).
#[inline]
#[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
pub unsafe fn avx512_ge_mask(t: &[f32; LANES], x: f32) -> u64 {
    unsafe {
        let xv = _mm512_set1_ps(x);
        let mut m = 0u64;
        for c in 0..4 {
            let v = _mm512_loadu_ps(t.as_ptr().add(16 * c));
            m |= (_mm512_cmp_ps_mask::<_CMP_GE_OQ>(v, xv) as u64) << (16 * c);
        }
        m
    }
}

/// The largest `t` of all 64 lanes, in AVX-512.
///
/// # Safety
/// The CPU must support AVX-512 F/VL/BW/DQ
/// ([`super::Simd::Avx512`]`.available()`).
#[inline]
#[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
pub unsafe fn avx512_max_t(t: &[f32; LANES]) -> f32 {
    unsafe {
        let a = _mm512_max_ps(
            _mm512_loadu_ps(t.as_ptr()),
            _mm512_loadu_ps(t.as_ptr().add(16)),
        );
        let b = _mm512_max_ps(
            _mm512_loadu_ps(t.as_ptr().add(32)),
            _mm512_loadu_ps(t.as_ptr().add(48)),
        );
        _mm512_reduce_max_ps(_mm512_max_ps(a, b))
    }
}
