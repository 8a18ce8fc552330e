//! The AVX-512 test of a leaf whose few lanes straddle blocks: those
//! lanes compressed into one vector ([`avx512_mt_packed`]).

use std::arch::x86_64::*;

use glam::Vec3;

use super::{LANES, Packet};
use crate::raytrace::tri::PreTri;

/// [`Lanes::mt_packed`](super::lanes::Lanes::mt_packed) in AVX-512: the (at most 16) lanes of `m`, from
/// whichever 16-lane blocks, compressed into one vector of rays and best
/// hits, tested against each triangle of `tris` in order with
/// [`avx512_mt`](super::x86::avx512_mt)'s operations and choice, and the lanes that found a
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

/// The AVX-512 test's operations (`mt_arith!` in `x86.rs`) on packed direction vectors.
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
