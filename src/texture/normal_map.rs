//! Tangent-space normal mapping as a pure function (`spec/textures.md`,
//! "Normal maps (phong only)"):
//!
//! - `N` the interpolated normal, normalized;
//! - `T` the interpolated tangent made orthogonal to N (Gram–Schmidt:
//!   `T − N·(N·T)`) and normalized;
//! - `B = cross(N, T) · sign(w)` (w < 0 gives −1, anything else +1);
//! - with `t` the sampled rgb (linear UNORM, not sRGB-decoded),
//!   `n = (2t − 1) · (scale, scale, 1)`;
//! - the shading normal is `normalize(n.x·T + n.y·B + n.z·N)`.
//!
//! Degenerate input never yields NaN (decided): a tangent parallel to N
//! (or zero) is replaced by [`glam::Vec3::any_orthonormal_vector`] of N,
//! and a zero result (e.g. `t = (0.5, 0.5, 0.5)`) returns N.

use glam::Vec3;

/// The shading normal for normal-map texel `rgb` at a point with
/// interpolated normal `n`, tangent `t` and handedness `w`, with the
/// material's `normalTexture.scale`. `n` must be non-zero.
#[must_use]
pub fn perturb_normal(n: Vec3, t: Vec3, w: f32, rgb: Vec3, scale: f32) -> Vec3 {
    let n = n.normalize_or_zero();
    if n == Vec3::ZERO {
        return n;
    }
    let t = (t - n * n.dot(t))
        .try_normalize()
        .unwrap_or_else(|| n.any_orthonormal_vector());
    let sign = if w < 0.0 { -1.0 } else { 1.0 };
    let b = n.cross(t) * sign;
    let m = (2.0 * rgb - Vec3::ONE) * Vec3::new(scale, scale, 1.0);
    (t * m.x + b * m.y + n * m.z).try_normalize().unwrap_or(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_texel_keeps_the_normal_and_degenerate_frames_stay_finite() {
        let n = Vec3::new(0.0, 0.0, 2.0);
        let flat = Vec3::new(0.5, 0.5, 1.0);
        assert!((perturb_normal(n, Vec3::X, 1.0, flat, 1.0) - Vec3::Z).length() < 1e-6);
        // Tangent parallel to N, zero tangent, grey texel: finite unit results.
        for (t, rgb) in [(Vec3::Z, Vec3::new(0.9, 0.2, 0.7)), (Vec3::ZERO, flat)] {
            let s = perturb_normal(n, t, 1.0, rgb, 1.0);
            assert!((s.length() - 1.0).abs() < 1e-6, "{s}");
        }
        assert_eq!(
            perturb_normal(n, Vec3::X, 1.0, Vec3::splat(0.5), 1.0),
            Vec3::Z
        );
    }
}
