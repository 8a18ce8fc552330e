//! A direction given in f64 (a scene's values), normalized without
//! overflow or underflow and returned in f32.

use glam::Vec3;

/// `v` normalized in f64, or `None` for the zero vector.
pub(super) fn normalize_f64(v: [f64; 3]) -> Option<Vec3> {
    // Scale first so that squaring cannot overflow or underflow.
    let m = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if m == 0.0 || !m.is_finite() {
        return None;
    }
    let s = [v[0] / m, v[1] / m, v[2] / m];
    let len = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    Some(Vec3::new(
        (s[0] / len) as f32,
        (s[1] / len) as f32,
        (s[2] / len) as f32,
    ))
}
