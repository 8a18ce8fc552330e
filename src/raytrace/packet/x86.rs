//! The AVX2 and AVX-512 versions, in `std::arch` intrinsics. Every
//! comparison mirrors [`PreTri::intersect`]'s, NaN cases included.

use std::arch::x86_64::*;

use glam::Vec3;

use super::cull::ChildCull;
use super::lanes::{Children, Lanes, insert};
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
        _mm256_store_ps(pb1, opaque(_mm256_blendv_ps(_mm256_load_ps(pb1), b1, better)));
        let pb2 = p.b2.as_mut_ptr().add(l0);
        _mm256_store_ps(pb2, opaque(_mm256_blendv_ps(_mm256_load_ps(pb2), b2, better)));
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

/// [`Lanes::mt_packed`] in AVX-512: the (at most 16) lanes of `m`, from
/// whichever 16-lane blocks, compressed into one vector of rays and best
/// hits, tested against each triangle of `tris` in order with
/// [`avx512_mt`]'s operations and choice, and the lanes that found a
/// closer hit expanded back into the packet. Each lane meets the same
/// triangles in the same order as block by block, so it ends with the
/// same bits; a leaf whose lanes straddle blocks costs one test per
/// triangle instead of one per block.
///
/// # Safety
/// The CPU must support AVX-512 F/VL/BW/DQ and BMI2, and `m` must have
/// at most 16 lanes set.
#[inline]
#[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq,bmi2")]
pub unsafe fn avx512_mt_packed(p: &mut Packet, m: u64, tris: &[PreTri], o: Vec3, tmin: f32) {
    unsafe {
        let z = _mm512_setzero_ps();
        let (mut dx, mut dy, mut dz, mut tb) = (z, z, z, z);
        let mut ib = _mm512_setzero_si512();
        // Block b's lanes go to the packed positions k .. k + popcount.
        let mut k = 0u32;
        for b in 0..LANES / 16 {
            let bits = ((m >> (16 * b)) & 0xFFFF) as u16;
            if bits == 0 {
                continue;
            }
            let at = (((1u32 << bits.count_ones()) - 1) << k) as u16;
            let l0 = 16 * b;
            let pack = |v: __m512, src: *const f32| {
                _mm512_mask_expand_ps(v, at, _mm512_maskz_compress_ps(bits, _mm512_load_ps(src)))
            };
            dx = pack(dx, p.dx.as_ptr().add(l0));
            dy = pack(dy, p.dy.as_ptr().add(l0));
            dz = pack(dz, p.dz.as_ptr().add(l0));
            tb = pack(tb, p.t.as_ptr().add(l0));
            let ids = _mm512_load_si512(p.tri.as_ptr().add(l0) as *const __m512i);
            ib = _mm512_mask_expand_epi32(ib, at, _mm512_maskz_compress_epi32(bits, ids));
            k += bits.count_ones();
        }
        let valid = ((1u32 << k) - 1) as u16;
        let (zero, one, tminv) = (
            _mm512_setzero_ps(),
            _mm512_set1_ps(1.0),
            _mm512_set1_ps(tmin),
        );
        let (mut bb1, mut bb2) = (z, z);
        let mut changed: u16 = 0;
        for tri in tris {
            let s = o - tri.v0;
            let q = s.cross(tri.e1);
            let e2q = tri.e2.dot(q);
            let (det, b1, b2, t) = packed_arith(dx, dy, dz, tri, s, q, e2q);
            let mut ok = _mm512_mask_cmp_ps_mask::<_CMP_NEQ_UQ>(valid, det, zero);
            ok = _mm512_mask_cmp_ps_mask::<_CMP_GE_OQ>(ok, b1, zero);
            ok = _mm512_mask_cmp_ps_mask::<_CMP_LE_OQ>(ok, b1, one);
            ok = _mm512_mask_cmp_ps_mask::<_CMP_NLT_UQ>(ok, b2, zero);
            ok = _mm512_mask_cmp_ps_mask::<_CMP_NGT_UQ>(ok, _mm512_add_ps(b1, b2), one);
            ok = _mm512_mask_cmp_ps_mask::<_CMP_GE_OQ>(ok, t, tminv);
            if ok == 0 {
                continue;
            }
            let idv = _mm512_set1_epi32(tri.id as i32);
            let lt = _mm512_mask_cmp_ps_mask::<_CMP_LT_OQ>(ok, t, tb);
            let eq = _mm512_mask_cmp_ps_mask::<_CMP_EQ_OQ>(ok, t, tb);
            let better = lt | _mm512_mask_cmplt_epu32_mask(eq, idv, ib);
            tb = _mm512_mask_mov_ps(tb, better, t);
            ib = _mm512_mask_mov_epi32(ib, better, idv);
            bb1 = _mm512_mask_mov_ps(bb1, better, b1);
            bb2 = _mm512_mask_mov_ps(bb2, better, b2);
            changed |= better;
        }
        if changed == 0 {
            return;
        }
        let mut k = 0u32;
        for b in 0..LANES / 16 {
            let bits = ((m >> (16 * b)) & 0xFFFF) as u16;
            if bits == 0 {
                continue;
            }
            let n = bits.count_ones();
            let at = (((1u32 << n) - 1) << k) as u16;
            // The block's lanes that changed, in block positions.
            let write = _pdep_u32((changed as u32 >> k) & ((1u32 << n) - 1), bits as u32) as u16;
            k += n;
            if write == 0 {
                continue;
            }
            let l0 = 16 * b;
            let back = |v: __m512| _mm512_maskz_expand_ps(bits, _mm512_maskz_compress_ps(at, v));
            _mm512_mask_store_ps(p.t.as_mut_ptr().add(l0), write, back(tb));
            _mm512_mask_store_ps(p.b1.as_mut_ptr().add(l0), write, back(bb1));
            _mm512_mask_store_ps(p.b2.as_mut_ptr().add(l0), write, back(bb2));
            let ids = _mm512_maskz_expand_epi32(bits, _mm512_maskz_compress_epi32(at, ib));
            _mm512_mask_store_epi32(p.tri.as_mut_ptr().add(l0) as *mut i32, write, ids);
        }
    }
}

/// [`mt_arith!`]'s operations on packed direction vectors.
#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn packed_arith(
    dx: __m512,
    dy: __m512,
    dz: __m512,
    tri: &PreTri,
    s: Vec3,
    q: Vec3,
    e2q: f32,
) -> (__m512, __m512, __m512, __m512) {
    let (e1, e2) = (tri.e1, tri.e2);
    let (m, set1) = (_mm512_mul_ps, _mm512_set1_ps);
    let (add, sub) = (_mm512_add_ps, _mm512_sub_ps);
    let px = sub(m(dy, set1(e2.z)), m(set1(e2.y), dz));
    let py = sub(m(dz, set1(e2.x)), m(set1(e2.z), dx));
    let pz = sub(m(dx, set1(e2.y)), m(set1(e2.x), dy));
    let det = add(add(m(set1(e1.x), px), m(set1(e1.y), py)), m(set1(e1.z), pz));
    let inv = _mm512_div_ps(set1(1.0), det);
    let b1 = m(
        add(add(m(set1(s.x), px), m(set1(s.y), py)), m(set1(s.z), pz)),
        inv,
    );
    let b2 = m(
        add(add(m(dx, set1(q.x)), m(dy, set1(q.y))), m(dz, set1(q.z))),
        inv,
    );
    let t = m(set1(e2q), inv);
    (det, b1, b2, t)
}
