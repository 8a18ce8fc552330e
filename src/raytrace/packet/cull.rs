//! Culling masks: a wide node's child boxes projected by interval
//! arithmetic onto the packet's 8×8 pixels, as film rectangles, 64-bit
//! lane masks and nearest eye depths. Conservative: boxes are padded by a
//! sixteenth of a pixel and by relative rounding margins.

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

use super::projection::CullProjection;
#[cfg(target_arch = "x86_64")]
use crate::raytrace::wide::EMPTY;
use crate::raytrace::wide::{WIDTH, WideNode};

/// Pixels of an 8×8 packet in columns `c0..=c1` and rows `r0..=r1`
/// (already clamped to 0..=7, non-empty).
#[inline(always)]
pub(super) fn rect_mask(c0: i32, c1: i32, r0: i32, r1: i32) -> u64 {
    let cols = (((1u32 << (c1 + 1)) - (1u32 << c0)) & 0xFF) as u64;
    let hi = if r1 >= 7 {
        u64::MAX
    } else {
        (1u64 << (8 * (r1 + 1))) - 1
    };
    let lo = (1u64 << (8 * r0)) - 1;
    (cols * 0x0101_0101_0101_0101) & hi & !lo
}

/// The packet-local film rectangle and nearest depth of each child box.
pub(super) struct ChildCull {
    pub(super) c0: [i32; WIDTH],
    pub(super) c1: [i32; WIDTH],
    pub(super) r0: [i32; WIDTH],
    pub(super) r1: [i32; WIDTH],
    pub(super) depth: [f32; WIDTH],
}

#[inline(always)]
pub(super) fn project_children(n: &WideNode, pr: &CullProjection, x0: f32, y0: f32) -> ChildCull {
    let mut out = ChildCull {
        c0: [0; WIDTH],
        c1: [0; WIDTH],
        r0: [0; WIDTH],
        r1: [0; WIDTH],
        depth: [0.0; WIDTH],
    };
    let o = pr.origin;
    for i in 0..WIDTH {
        let cx = (n.min_x[i] + n.max_x[i]) * 0.5 - o.x;
        let cy = (n.min_y[i] + n.max_y[i]) * 0.5 - o.y;
        let cz = (n.min_z[i] + n.max_z[i]) * 0.5 - o.z;
        let hx = (n.max_x[i] - n.min_x[i]) * 0.5;
        let hy = (n.max_y[i] - n.min_y[i]) * 0.5;
        let hz = (n.max_z[i] - n.min_z[i]) * 0.5;
        // Margin for the rounding of everything above and below.
        let eps = 1e-5 * (cx.abs() + cy.abs() + cz.abs() + hx + hy + hz);
        let xc = cx * pr.right.x + cy * pr.right.y + cz * pr.right.z;
        let xh = hx * pr.abs_right.x + hy * pr.abs_right.y + hz * pr.abs_right.z + eps;
        let yc = cx * pr.up.x + cy * pr.up.y + cz * pr.up.z;
        let yh = hx * pr.abs_up.x + hy * pr.abs_up.y + hz * pr.abs_up.z + eps;
        let zc = cx * pr.forward.x + cy * pr.forward.y + cz * pr.forward.z;
        let zh = hx * pr.abs_forward.x + hy * pr.abs_forward.y + hz * pr.abs_forward.z + eps;
        let (xlo, xhi, ylo, yhi) = (xc - xh, xc + xh, yc - yh, yc + yh);
        let (zlo, zhi) = (zc - zh, zc + zh);
        let front = zlo > 0.0;
        let (izlo, izhi) = (1.0 / zlo, 1.0 / zhi);
        let exlo = (xlo * izlo).min(xlo * izhi);
        let exhi = (xhi * izlo).max(xhi * izhi);
        let eylo = (ylo * izlo).min(ylo * izhi);
        let eyhi = (yhi * izlo).max(yhi * izhi);
        let sxlo = exlo * pr.ax + pr.bx - x0;
        let sxhi = exhi * pr.ax + pr.bx - x0;
        let sylo = pr.by - eyhi * pr.ay - y0;
        let syhi = pr.by - eylo * pr.ay - y0;
        let padx = 0.0625 + 1e-5 * (sxlo.abs() + sxhi.abs() + x0);
        let pady = 0.0625 + 1e-5 * (sylo.abs() + syhi.abs() + y0);
        // Clamp in float first: the values may be huge or NaN (an empty
        // slot), and NaN clamps to the low end here and is rejected below.
        let c0 = (sxlo - padx).floor().clamp(-1.0, 8.0);
        let c1 = (sxhi + padx).floor().clamp(-1.0, 8.0);
        let r0 = (sylo - pady).floor().clamp(-1.0, 8.0);
        let r1 = (syhi + pady).floor().clamp(-1.0, 8.0);
        let seen = zhi >= pr.near_cull;
        let (c0, c1, r0, r1) = if front {
            (c0, c1, r0, r1)
        } else {
            (0.0, 7.0, 0.0, 7.0)
        };
        let nan = c0.is_nan() | c1.is_nan() | r0.is_nan() | r1.is_nan();
        let none = !seen | (c0 > 7.0) | (c1 < 0.0) | (r0 > 7.0) | (r1 < 0.0) | nan;
        // Plain truncating conversions of values known to lie in [0, 8]
        // (`as` would add saturation and NaN fix-ups to each).
        let (c0, c1, r0, r1) = if none {
            (8.0, 0.0, 0.0, 0.0)
        } else {
            (c0.max(0.0), c1.min(7.0), r0.max(0.0), r1.min(7.0))
        };
        // SAFETY: each value is finite and in [0, 8].
        unsafe {
            out.c0[i] = c0.to_int_unchecked::<i32>();
            out.c1[i] = c1.to_int_unchecked::<i32>();
            out.r0[i] = r0.to_int_unchecked::<i32>();
            out.r1[i] = r1.to_int_unchecked::<i32>();
        }
        out.depth[i] = zlo - 1e-4 * zlo.abs();
    }
    out
}

#[cfg(target_arch = "x86_64")]
/// The lanes of `m` that may reach each child of a node, and the children
/// with any lane as bits ([`Lanes::children`](super::lanes::Lanes::children)'s
/// tests), in AVX-512: the eight children at once (one
/// 64-bit lane each): the rectangle masks of [`rect_mask`]
/// by variable shifts (a shift by 64 gives 0, so a rectangle reaching
/// row 7 needs no special case), the same three tests of which children
/// count.
///
/// # Safety
/// The CPU must support AVX-512 F/VL/BW/DQ.
#[inline]
#[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
pub(super) unsafe fn avx512_child_masks(
    c: &ChildCull,
    child: &[u32; WIDTH],
    m: u64,
    far: f32,
) -> ([u64; WIDTH], u32) {
    const _: () = assert!(WIDTH == 8);
    unsafe {
        let ld = |a: &[i32; WIDTH]| _mm256_loadu_si256(a.as_ptr() as *const __m256i);
        let c0_32 = ld(&c.c0);
        let wide = _mm512_cvtepi32_epi64;
        let (c0, c1, r0, r1) = (
            wide(c0_32),
            wide(ld(&c.c1)),
            wide(ld(&c.r0)),
            wide(ld(&c.r1)),
        );
        let one = _mm512_set1_epi64(1);
        let bit = |n: __m512i| _mm512_sllv_epi64(one, n);
        let cols = _mm512_and_si512(
            _mm512_sub_epi64(bit(_mm512_add_epi64(c1, one)), bit(c0)),
            _mm512_set1_epi64(0xFF),
        );
        let rows = _mm512_mullo_epi64(cols, _mm512_set1_epi64(0x0101_0101_0101_0101));
        let hi = _mm512_sub_epi64(bit(_mm512_slli_epi64::<3>(_mm512_add_epi64(r1, one))), one);
        let lo = _mm512_sub_epi64(bit(_mm512_slli_epi64::<3>(r0)), one);
        let rect = _mm512_andnot_si512(lo, _mm512_and_si512(rows, hi));
        let slots = _mm256_loadu_si256(child.as_ptr() as *const __m256i);
        let mut k = _mm256_cmpneq_epi32_mask(slots, _mm256_set1_epi32(EMPTY as i32));
        k = _mm256_mask_cmple_epi32_mask(k, c0_32, _mm256_set1_epi32(7));
        let depth = _mm256_loadu_ps(c.depth.as_ptr());
        k = _mm256_mask_cmp_ps_mask::<_CMP_NGT_UQ>(k, depth, _mm256_set1_ps(far));
        let masks = _mm512_maskz_and_epi64(k, rect, _mm512_set1_epi64(m as i64));
        let live = _mm512_test_epi64_mask(masks, masks);
        let mut out = [0u64; WIDTH];
        _mm512_storeu_si512(out.as_mut_ptr() as *mut __m512i, masks);
        (out, live as u32)
    }
}

/// [`avx512_child_masks`] in AVX2: the same masks and live bits, four
/// children (one 64-bit lane each) to a vector. The byte of columns is
/// copied to every row by a byte shuffle (AVX2 has no 64-bit multiply);
/// a shift by 64 gives 0 here too.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn avx2_child_masks(
    c: &ChildCull,
    child: &[u32; WIDTH],
    m: u64,
    far: f32,
) -> ([u64; WIDTH], u32) {
    const _: () = assert!(WIDTH == 8);
    // SAFETY (of every intrinsic below): the caller's CPU has AVX2; the
    // loads and stores are unaligned, of whole arrays.
    unsafe {
        let ld = |a: &[i32; WIDTH]| _mm256_loadu_si256(a.as_ptr() as *const __m256i);
        let (c0, c1, r0, r1) = (ld(&c.c0), ld(&c.c1), ld(&c.r0), ld(&c.r1));
        // The children that count, as all-ones 32-bit lanes.
        let slots = _mm256_loadu_si256(child.as_ptr() as *const __m256i);
        let empty = _mm256_cmpeq_epi32(slots, _mm256_set1_epi32(EMPTY as i32));
        let off = _mm256_cmpgt_epi32(c0, _mm256_set1_epi32(7));
        let depth = _mm256_loadu_ps(c.depth.as_ptr());
        let beyond = _mm256_castps_si256(_mm256_cmp_ps::<_CMP_GT_OQ>(depth, _mm256_set1_ps(far)));
        let keep = _mm256_andnot_si256(
            _mm256_or_si256(_mm256_or_si256(empty, off), beyond),
            _mm256_set1_epi32(-1),
        );
        let one = _mm256_set1_epi64x(1);
        let all = _mm256_set1_epi64x(m as i64);
        let spread = _mm256_setr_epi8(
            0, 0, 0, 0, 0, 0, 0, 0, 8, 8, 8, 8, 8, 8, 8, 8, 0, 0, 0, 0, 0, 0, 0, 0, 8, 8, 8, 8, 8,
            8, 8, 8,
        );
        let mut out = [0u64; WIDTH];
        let mut live = 0u32;
        for half in 0..2 {
            // Children 4·half .. 4·half + 4, widened to 64 bits.
            let wide = |x: __m256i| match half {
                0 => _mm256_cvtepi32_epi64(_mm256_castsi256_si128(x)),
                _ => _mm256_cvtepi32_epi64(_mm256_extracti128_si256::<1>(x)),
            };
            let (c0, c1, r0, r1, keep) = (wide(c0), wide(c1), wide(r0), wide(r1), wide(keep));
            let bit = |n: __m256i| _mm256_sllv_epi64(one, n);
            let cols = _mm256_and_si256(
                _mm256_sub_epi64(bit(_mm256_add_epi64(c1, one)), bit(c0)),
                _mm256_set1_epi64x(0xFF),
            );
            let rows = _mm256_shuffle_epi8(cols, spread);
            let hi = _mm256_sub_epi64(bit(_mm256_slli_epi64::<3>(_mm256_add_epi64(r1, one))), one);
            let lo = _mm256_sub_epi64(bit(_mm256_slli_epi64::<3>(r0)), one);
            let rect = _mm256_andnot_si256(lo, _mm256_and_si256(rows, hi));
            let masks = _mm256_and_si256(_mm256_and_si256(rect, all), keep);
            _mm256_storeu_si256(out.as_mut_ptr().add(4 * half) as *mut __m256i, masks);
            let zero = _mm256_cmpeq_epi64(masks, _mm256_setzero_si256());
            let nonzero = !_mm256_movemask_pd(_mm256_castsi256_pd(zero)) as u32 & 0xF;
            live |= nonzero << (4 * half);
        }
        (out, live)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rect_masks_cover_exactly_the_rectangle() {
        for c0 in 0..8 {
            for c1 in c0..8 {
                for r0 in 0..8 {
                    for r1 in r0..8 {
                        let m = rect_mask(c0, c1, r0, r1);
                        for lane in 0..64 {
                            let (r, c) = (lane / 8, lane % 8);
                            let inside = (c0..=c1).contains(&c) && (r0..=r1).contains(&r);
                            assert_eq!((m >> lane) & 1 == 1, inside, "{c0} {c1} {r0} {r1} {lane}");
                        }
                    }
                }
            }
        }
    }
}
