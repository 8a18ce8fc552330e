//! The illumination equation, once.
//!
//! ```text
//! I = Ka·Ia + Σ_lights ( Kd·Id·max(N·L, 0) + Ks·Is·[N·L > 0]·max(R·V, 0)^s )
//! ```
//! per colour channel, with N, L, V unit vectors, L toward the light, V
//! toward the eye and R = reflect(-L, N) = 2(N·L)N - L. The factor
//! `[N·L > 0]` is glint's choice (docs/conventions.md, "Illumination"): no highlight from a light behind the
//! surface. The arithmetic is the GLSL one, in f32, in this order.

use glam::Vec3;

use crate::texture::PhongTerms;

/// The ambient term Ka·Ia.
#[inline]
pub fn ambient(m: &PhongTerms, ia: Vec3) -> Vec3 {
    m.ka * ia
}

/// GLSL `reflect(i, n)` = i - 2·dot(n, i)·n.
#[inline]
pub fn reflect(i: Vec3, n: Vec3) -> Vec3 {
    i - 2.0 * n.dot(i) * n
}

/// One light's diffuse plus specular term for unit `n`, `l`, `v` and the
/// light's intensities `id`, `is`.
#[inline]
pub fn direct(m: &PhongTerms, n: Vec3, l: Vec3, v: Vec3, id: Vec3, is: Vec3) -> Vec3 {
    let n_dot_l = n.dot(l);
    let diffuse = m.kd * id * n_dot_l.max(0.0);
    if n_dot_l > 0.0 && m.ks != Vec3::ZERO {
        let r = reflect(-l, n);
        let r_dot_v = r.dot(v);
        // max(R·V, 0)^s is 0 for R·V <= 0 (s > 0): skipping the pow then,
        // or when Ks = 0, leaves the sum unchanged.
        if r_dot_v > 0.0 {
            return diffuse + m.ks * is * spec_pow(r_dot_v, m.shininess);
        }
    }
    diffuse
}

/// 1/(2k + 1), k = 0..=8: the atanh series of [`spec_pow`]'s log2.
const ODD: [f64; 9] = {
    let mut c = [0.0; 9];
    let mut k = 0;
    while k < 9 {
        c[k] = 1.0 / (2 * k + 1) as f64;
        k += 1;
    }
    c
};

/// 1/k!, k = 0..=12: the exponential series of [`spec_pow`]'s 2^f.
const INV_FACTORIAL: [f64; 13] = {
    let mut c = [1.0; 13];
    let mut k = 1;
    while k < 13 {
        c[k] = c[k - 1] / k as f64;
        k += 1;
    }
    c
};

/// x^s for the highlight, x = R·V in (0, 1] (a little over 1 by
/// rounding) and s ≥ 0: 2^(s·log2 x), evaluated in f64 to about 1e-13
/// relative, so the f32 result is x.powf(s) correctly rounded but in
/// (about) one case in 10⁷, where f32's own `powf` may differ from it
/// in the last bit (docs/conventions.md "Illumination"). Branch-free
/// (selects only), so that [lanes](super::lanes) evaluate it in SIMD
/// with the same operations, hence the same bits, as one record alone.
/// Any other x gives some finite or NaN value: callers use it only
/// where R·V > 0.
#[inline(always)]
pub fn spec_pow(x: f32, s: f32) -> f32 {
    // x = 2^e · m, m in [√½, √2): subnormal x scaled up by 2^24 first.
    let tiny = x < f32::MIN_POSITIVE;
    let x = if tiny { x * 16_777_216.0 } else { x };
    let bits = x.to_bits();
    let e = (bits >> 23) as i32 - if tiny { 127 + 24 } else { 127 };
    let m = f32::from_bits(bits & 0x007f_ffff | 0x3f80_0000);
    let big = m > std::f32::consts::SQRT_2;
    let (m, e) = if big { (m * 0.5, e + 1) } else { (m, e) };
    // log2 m = (2/ln 2)·atanh(t), t = (m − 1)/(m + 1), |t| ≤ 0.172: the
    // odd series to t^17 (the rest is below 1e-15 of it).
    let m = m as f64;
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    let mut series = ODD[8];
    for k in (0..8).rev() {
        series = series * t2 + ODD[k];
    }
    let log2x = e as f64 + t * series * (2.0 / std::f64::consts::LN_2);
    // 2^y = 2^n · e^(f·ln 2), n = round(y), |f| ≤ ½; beyond ±200 the f32
    // result is 0 or ∞ anyway. Adding 1.5·2^52 rounds y to the integer n
    // and leaves n in the low bits, from which 2^n is made.
    // max before min, not clamp: a NaN (x ≤ 0, never used) becomes −200.
    #[allow(clippy::manual_clamp)]
    let y = (s as f64 * log2x).max(-200.0).min(200.0);
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let shifted = y + ROUND;
    let z = (y - (shifted - ROUND)) * std::f64::consts::LN_2;
    // e^z, |z| ≤ 0.347, by Taylor's series to z^12 (the rest < 2e-16).
    let mut exp = INV_FACTORIAL[12];
    for k in (0..12).rev() {
        exp = exp * z + INV_FACTORIAL[k];
    }
    let two_n = f64::from_bits(shifted.to_bits().wrapping_add(1023) << 52);
    (exp * two_n) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mat() -> PhongTerms {
        PhongTerms {
            ka: Vec3::new(1.0, 0.3, 0.0),
            kd: Vec3::new(0.5, 0.25, 0.125),
            ks: Vec3::splat(1.0),
            shininess: 10.0,
            emission: Vec3::ZERO,
            alpha: 1.0,
        }
    }

    #[test]
    fn reflect_mirrors_about_normal() {
        let l = Vec3::new(1.0, 1.0, 0.0).normalize();
        let r = reflect(-l, Vec3::Y);
        assert!((r - Vec3::new(-1.0, 1.0, 0.0).normalize()).length() < 1e-6);
    }

    #[test]
    fn diffuse_is_cosine_weighted() {
        let l = Vec3::new(0.0, 0.6, 0.8);
        // View far from the mirror direction: R = (0, 0.6, -0.8)... take V
        // such that R·V < 0 so only the diffuse remains.
        let v = Vec3::new(0.0, 0.0, 1.0);
        let c = direct(&mat(), Vec3::Y, l, v, Vec3::ONE, Vec3::ONE);
        assert!(
            (c - Vec3::new(0.5, 0.25, 0.125) * 0.6).length() < 1e-6,
            "{c}"
        );
    }

    #[test]
    fn highlight_at_mirror_direction_is_full_ks() {
        let l = Vec3::new(0.0, 0.6, 0.8);
        let v = Vec3::new(0.0, 0.6, -0.8); // the mirror of L about +Y
        let c = direct(&mat(), Vec3::Y, l, v, Vec3::ONE, Vec3::splat(0.5));
        let expected = Vec3::new(0.5, 0.25, 0.125) * 0.6 + Vec3::splat(0.5);
        assert!((c - expected).length() < 1e-6, "{c}");
    }

    #[test]
    fn light_behind_gives_nothing_even_at_mirror() {
        let l = Vec3::new(0.0, -0.6, 0.8);
        let v = reflect(-l, Vec3::Y);
        assert_eq!(
            direct(&mat(), Vec3::Y, l, v, Vec3::ONE, Vec3::ONE),
            Vec3::ZERO
        );
    }
}
