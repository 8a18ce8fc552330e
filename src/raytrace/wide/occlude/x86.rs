//! The node test of [`occluded`](super::occluded) in AVX2 and AVX-512:
//! lanes of the packet against each child box at once, with the
//! single-ray slab test's arithmetic per lane.

// Child loops index several per-child arrays by one child number.
#![allow(clippy::needless_range_loop)]

use std::arch::x86_64::*;

use super::{CHUNK, LANES, ShadowPacket};
use crate::raytrace::wide::ray;
use crate::raytrace::wide::{EMPTY, WIDTH, WideNode};

/// The lanes of `m` that enter each child of `n`, eight lanes at a time:
/// per lane exactly [`slabs`]' arithmetic (the near plane picked by the
/// sign of 1/d, subtract, multiply, `max`/`min` as `a > b ? a : b` and
/// `a < b ? a : b`, which is what `vmaxps`/`vminps` compute), so the
/// same lanes as the single-ray test.
///
/// # Safety
/// The CPU must support AVX2.
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn children_avx2(
    n: &WideNode,
    p: &ShadowPacket,
    inv: &[[f32; LANES]; 3],
    m: u64,
    tmin: f32,
) -> [u64; WIDTH] {
    let mut out = [0u64; WIDTH];
    // SAFETY: every load reads 8 floats at `l0 <= LANES - 8`.
    unsafe {
        let zero = _mm256_setzero_ps();
        let tminv = _mm256_set1_ps(tmin);
        let robust = _mm256_set1_ps(ray::ROBUST);
        for c in 0..LANES / CHUNK {
            let l0 = c * CHUNK;
            let bits = ((m >> l0) & 0xFF) as u32;
            if bits == 0 {
                continue;
            }
            let ox = _mm256_loadu_ps(p.ox.as_ptr().add(l0));
            let oy = _mm256_loadu_ps(p.oy.as_ptr().add(l0));
            let oz = _mm256_loadu_ps(p.oz.as_ptr().add(l0));
            let ix = _mm256_loadu_ps(inv[0].as_ptr().add(l0));
            let iy = _mm256_loadu_ps(inv[1].as_ptr().add(l0));
            let iz = _mm256_loadu_ps(inv[2].as_ptr().add(l0));
            let tmax = _mm256_loadu_ps(p.tmax.as_ptr().add(l0));
            let negx = _mm256_cmp_ps::<_CMP_LT_OQ>(ix, zero);
            let negy = _mm256_cmp_ps::<_CMP_LT_OQ>(iy, zero);
            let negz = _mm256_cmp_ps::<_CMP_LT_OQ>(iz, zero);
            for i in 0..WIDTH {
                if n.child[i] == EMPTY {
                    continue;
                }
                let (lx, hx) = (_mm256_set1_ps(n.min_x[i]), _mm256_set1_ps(n.max_x[i]));
                let (ly, hy) = (_mm256_set1_ps(n.min_y[i]), _mm256_set1_ps(n.max_y[i]));
                let (lz, hz) = (_mm256_set1_ps(n.min_z[i]), _mm256_set1_ps(n.max_z[i]));
                let tnx = _mm256_mul_ps(_mm256_sub_ps(_mm256_blendv_ps(lx, hx, negx), ox), ix);
                let tny = _mm256_mul_ps(_mm256_sub_ps(_mm256_blendv_ps(ly, hy, negy), oy), iy);
                let tnz = _mm256_mul_ps(_mm256_sub_ps(_mm256_blendv_ps(lz, hz, negz), oz), iz);
                let tfx = _mm256_mul_ps(_mm256_sub_ps(_mm256_blendv_ps(hx, lx, negx), ox), ix);
                let tfy = _mm256_mul_ps(_mm256_sub_ps(_mm256_blendv_ps(hy, ly, negy), oy), iy);
                let tfz = _mm256_mul_ps(_mm256_sub_ps(_mm256_blendv_ps(hz, lz, negz), oz), iz);
                let t0 = _mm256_max_ps(_mm256_max_ps(tnx, tny), _mm256_max_ps(tnz, tminv));
                let t1 = _mm256_mul_ps(
                    _mm256_min_ps(_mm256_min_ps(tfx, tfy), _mm256_min_ps(tfz, tmax)),
                    robust,
                );
                let enter = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(t0, t1)) as u32;
                out[i] |= ((enter & bits) as u64) << l0;
            }
        }
    }
    out
}

/// [`children_avx2`] sixteen lanes at a time, in AVX-512 (masked blends
/// and compares; `vmaxps`/`vminps` as in AVX2).
///
/// # Safety
/// The CPU must support AVX-512 F.
#[inline]
#[target_feature(enable = "avx512f,avx2,fma")]
pub(super) unsafe fn children_avx512(
    n: &WideNode,
    p: &ShadowPacket,
    inv: &[[f32; LANES]; 3],
    m: u64,
    tmin: f32,
) -> [u64; WIDTH] {
    let mut out = [0u64; WIDTH];
    // SAFETY: every load reads 16 floats at `l0 <= LANES - 16`.
    unsafe {
        let zero = _mm512_setzero_ps();
        let tminv = _mm512_set1_ps(tmin);
        let robust = _mm512_set1_ps(ray::ROBUST);
        for c in 0..LANES / 16 {
            let l0 = c * 16;
            let bits = ((m >> l0) & 0xFFFF) as u16;
            if bits == 0 {
                continue;
            }
            let ox = _mm512_loadu_ps(p.ox.as_ptr().add(l0));
            let oy = _mm512_loadu_ps(p.oy.as_ptr().add(l0));
            let oz = _mm512_loadu_ps(p.oz.as_ptr().add(l0));
            let ix = _mm512_loadu_ps(inv[0].as_ptr().add(l0));
            let iy = _mm512_loadu_ps(inv[1].as_ptr().add(l0));
            let iz = _mm512_loadu_ps(inv[2].as_ptr().add(l0));
            let tmax = _mm512_loadu_ps(p.tmax.as_ptr().add(l0));
            let negx = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(ix, zero);
            let negy = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(iy, zero);
            let negz = _mm512_cmp_ps_mask::<_CMP_LT_OQ>(iz, zero);
            for i in 0..WIDTH {
                if n.child[i] == EMPTY {
                    continue;
                }
                let (lx, hx) = (_mm512_set1_ps(n.min_x[i]), _mm512_set1_ps(n.max_x[i]));
                let (ly, hy) = (_mm512_set1_ps(n.min_y[i]), _mm512_set1_ps(n.max_y[i]));
                let (lz, hz) = (_mm512_set1_ps(n.min_z[i]), _mm512_set1_ps(n.max_z[i]));
                // mask_blend(k, a, b) takes b where k is set.
                let tnx = _mm512_mul_ps(_mm512_sub_ps(_mm512_mask_blend_ps(negx, lx, hx), ox), ix);
                let tny = _mm512_mul_ps(_mm512_sub_ps(_mm512_mask_blend_ps(negy, ly, hy), oy), iy);
                let tnz = _mm512_mul_ps(_mm512_sub_ps(_mm512_mask_blend_ps(negz, lz, hz), oz), iz);
                let tfx = _mm512_mul_ps(_mm512_sub_ps(_mm512_mask_blend_ps(negx, hx, lx), ox), ix);
                let tfy = _mm512_mul_ps(_mm512_sub_ps(_mm512_mask_blend_ps(negy, hy, ly), oy), iy);
                let tfz = _mm512_mul_ps(_mm512_sub_ps(_mm512_mask_blend_ps(negz, hz, lz), oz), iz);
                let t0 = _mm512_max_ps(_mm512_max_ps(tnx, tny), _mm512_max_ps(tnz, tminv));
                let t1 = _mm512_mul_ps(
                    _mm512_min_ps(_mm512_min_ps(tfx, tfy), _mm512_min_ps(tfz, tmax)),
                    robust,
                );
                let enter = _mm512_mask_cmp_ps_mask::<_CMP_LE_OQ>(bits, t0, t1);
                out[i] |= (enter as u64) << l0;
            }
        }
    }
    out
}
