//! The node test of [`occluded`](super::occluded) in AVX2 and AVX-512:
//! lanes of the packet against each child box at once, with the
//! single-ray slab test's arithmetic per lane.

// Child loops index several per-child arrays by one child number.
#![allow(clippy::needless_range_loop)]

use std::arch::x86_64::*;

use super::{CHUNK, LANES, ShadowPacket};
use crate::raytrace::tri::PreTri;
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

/// The Möller–Trumbore test of [`mt8`](super::mt8) on one vector of
/// lanes, in one instruction set's intrinsics: the same operations in the
/// same order per lane. Gives (det, b1, b2, t).
macro_rules! shadow_mt {
    ($tri:ident, ($ox:ident, $oy:ident, $oz:ident), ($dx:ident, $dy:ident, $dz:ident),
     $set1:ident, $mul:ident, $add:ident, $sub:ident, $div:ident) => {{
        let (v0, e1, e2) = ($tri.v0, $tri.e1, $tri.e2);
        let m = $mul;
        // p = d × e2, det = e1 · p (glam's order).
        let px = $sub(m($dy, $set1(e2.z)), m($set1(e2.y), $dz));
        let py = $sub(m($dz, $set1(e2.x)), m($set1(e2.z), $dx));
        let pz = $sub(m($dx, $set1(e2.y)), m($set1(e2.x), $dy));
        let det = $add(
            $add(m($set1(e1.x), px), m($set1(e1.y), py)),
            m($set1(e1.z), pz),
        );
        let inv = $div($set1(1.0), det);
        // s = o - v0, b1 = (s · p) / det.
        let sx = $sub($ox, $set1(v0.x));
        let sy = $sub($oy, $set1(v0.y));
        let sz = $sub($oz, $set1(v0.z));
        let b1 = m($add($add(m(sx, px), m(sy, py)), m(sz, pz)), inv);
        // q = s × e1, b2 = (d · q) / det, t = (e2 · q) / det.
        let qx = $sub(m(sy, $set1(e1.z)), m($set1(e1.y), sz));
        let qy = $sub(m(sz, $set1(e1.x)), m($set1(e1.z), sx));
        let qz = $sub(m(sx, $set1(e1.y)), m($set1(e1.x), sy));
        let b2 = m($add($add(m($dx, qx), m($dy, qy)), m($dz, qz)), inv);
        let t = m(
            $add(
                $add(m($set1(e2.x), qx), m($set1(e2.y), qy)),
                m($set1(e2.z), qz),
            ),
            inv,
        );
        (det, b1, b2, t)
    }};
}

/// The lanes of `open` whose ray crosses some triangle of `tris` with
/// `tmin <= t <= tmax`, sixteen lanes at a time in AVX-512: per lane and
/// triangle exactly [`mt8`](super::mt8)'s answer (so
/// [`PreTri::intersect`](crate::raytrace::tri::PreTri::intersect)'s). A
/// block of lanes keeps its rays in registers over the triangles and
/// stops once all its lanes are occluded.
///
/// # Safety
/// The CPU must support AVX-512 F.
#[inline]
#[target_feature(enable = "avx512f,avx2,fma")]
pub(super) unsafe fn leaf_avx512(p: &ShadowPacket, tris: &[PreTri], open: u64, tmin: f32) -> u64 {
    let mut hit = 0u64;
    // SAFETY: every load reads 16 floats at `l0 <= LANES - 16`.
    unsafe {
        let (zero, one) = (_mm512_setzero_ps(), _mm512_set1_ps(1.0));
        let tminv = _mm512_set1_ps(tmin);
        for c in 0..LANES / 16 {
            let l0 = c * 16;
            let want = ((open >> l0) & 0xFFFF) as u16;
            if want == 0 {
                continue;
            }
            let ox = _mm512_loadu_ps(p.ox.as_ptr().add(l0));
            let oy = _mm512_loadu_ps(p.oy.as_ptr().add(l0));
            let oz = _mm512_loadu_ps(p.oz.as_ptr().add(l0));
            let dx = _mm512_loadu_ps(p.dx.as_ptr().add(l0));
            let dy = _mm512_loadu_ps(p.dy.as_ptr().add(l0));
            let dz = _mm512_loadu_ps(p.dz.as_ptr().add(l0));
            let tmax = _mm512_loadu_ps(p.tmax.as_ptr().add(l0));
            let mut left = want;
            for tri in tris {
                let (det, b1, b2, t) = shadow_mt!(
                    tri,
                    (ox, oy, oz),
                    (dx, dy, dz),
                    _mm512_set1_ps,
                    _mm512_mul_ps,
                    _mm512_add_ps,
                    _mm512_sub_ps,
                    _mm512_div_ps
                );
                let mut ok = _mm512_mask_cmp_ps_mask::<_CMP_NEQ_UQ>(left, det, zero);
                ok = _mm512_mask_cmp_ps_mask::<_CMP_GE_OQ>(ok, b1, zero);
                ok = _mm512_mask_cmp_ps_mask::<_CMP_LE_OQ>(ok, b1, one);
                ok = _mm512_mask_cmp_ps_mask::<_CMP_NLT_UQ>(ok, b2, zero);
                ok = _mm512_mask_cmp_ps_mask::<_CMP_NGT_UQ>(ok, _mm512_add_ps(b1, b2), one);
                ok = _mm512_mask_cmp_ps_mask::<_CMP_GE_OQ>(ok, t, tminv);
                ok = _mm512_mask_cmp_ps_mask::<_CMP_LE_OQ>(ok, t, tmax);
                left &= !ok;
                if left == 0 {
                    break;
                }
            }
            hit |= ((want & !left) as u64) << l0;
        }
    }
    hit
}

/// [`leaf_avx512`] eight lanes at a time, in AVX2.
///
/// # Safety
/// The CPU must support AVX2.
#[inline]
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn leaf_avx2(p: &ShadowPacket, tris: &[PreTri], open: u64, tmin: f32) -> u64 {
    let mut hit = 0u64;
    // SAFETY: every load reads 8 floats at `l0 <= LANES - 8`.
    unsafe {
        let (zero, one) = (_mm256_setzero_ps(), _mm256_set1_ps(1.0));
        let tminv = _mm256_set1_ps(tmin);
        let lane_bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
        for c in 0..LANES / CHUNK {
            let l0 = c * CHUNK;
            let want = ((open >> l0) & 0xFF) as i32;
            if want == 0 {
                continue;
            }
            let ox = _mm256_loadu_ps(p.ox.as_ptr().add(l0));
            let oy = _mm256_loadu_ps(p.oy.as_ptr().add(l0));
            let oz = _mm256_loadu_ps(p.oz.as_ptr().add(l0));
            let dx = _mm256_loadu_ps(p.dx.as_ptr().add(l0));
            let dy = _mm256_loadu_ps(p.dy.as_ptr().add(l0));
            let dz = _mm256_loadu_ps(p.dz.as_ptr().add(l0));
            let tmax = _mm256_loadu_ps(p.tmax.as_ptr().add(l0));
            let mut left = want;
            for tri in tris {
                let (det, b1, b2, t) = shadow_mt!(
                    tri,
                    (ox, oy, oz),
                    (dx, dy, dz),
                    _mm256_set1_ps,
                    _mm256_mul_ps,
                    _mm256_add_ps,
                    _mm256_sub_ps,
                    _mm256_div_ps
                );
                let on = _mm256_cmpeq_epi32(
                    _mm256_and_si256(_mm256_set1_epi32(left), lane_bits),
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
                ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_GE_OQ>(t, tminv));
                ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_LE_OQ>(t, tmax));
                left &= !_mm256_movemask_ps(ok);
                if left == 0 {
                    break;
                }
            }
            hit |= ((want & !left) as u64) << l0;
        }
    }
    hit
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::super::{ShadowPacket, mt8};
    use super::*;
    use crate::sampling::mix64;

    #[test]
    fn leaf_kernels_give_mt8_answers() {
        if !ray::has_avx2() {
            return;
        }
        let mut k = 11u64;
        let mut r = || {
            k += 1;
            (mix64(k) >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
        };
        let (mut hits, mut total) = (0u32, 0u32);
        for round in 0..300u64 {
            let tris: Vec<PreTri> = (0..1 + (r().abs() * 6.0) as usize)
                .map(|_| {
                    let c = Vec3::new(r(), r(), r()) * 0.5;
                    PreTri::new([
                        c,
                        c + Vec3::new(r(), r(), r()) * 0.4,
                        c + Vec3::new(r(), r(), r()) * 0.4,
                    ])
                })
                .collect();
            let mut p = ShadowPacket::default();
            for l in 0..LANES {
                let o = Vec3::new(r(), r(), r()) * 3.0;
                let d = (Vec3::new(r(), r(), r()) * 0.3 - o).normalize();
                p.set(l, o, d, (r() + 1.0) * 3.0);
            }
            let open = mix64(round ^ 0x5555) | (1 << 63);
            let mut want = 0u64;
            for tri in &tris {
                for c in 0..LANES / CHUNK {
                    want |=
                        mt8(&p, c * CHUNK, (open >> (c * CHUNK)) & 0xFF, tri, 0.0) << (c * CHUNK);
                }
            }
            // SAFETY: checked above.
            assert_eq!(unsafe { leaf_avx2(&p, &tris, open, 0.0) }, want);
            if is_x86_feature_detected!("avx512f") {
                // SAFETY: checked.
                assert_eq!(unsafe { leaf_avx512(&p, &tris, open, 0.0) }, want);
            }
            hits += want.count_ones();
            total += open.count_ones();
        }
        // Both answers occur often enough for the test to mean something.
        assert!(
            hits > total / 50 && hits < total * 9 / 10,
            "{hits} of {total}"
        );
    }
}
