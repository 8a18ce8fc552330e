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
            return diffuse + m.ks * is * r_dot_v.powf(m.shininess);
        }
    }
    diffuse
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
