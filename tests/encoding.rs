//! The 8-bit output encoding (`Image::to_rgb8`, docs/conventions.md
//! "Output encoding") against the rule as written, with the floor taken,
//! for every kind of f32: both signs, NaNs, infinities, subnormals, and
//! the values on either side of every byte's rounding edge, with and
//! without the sRGB curve.

use glam::Vec3;
use glint::film::{Image, Region, linear_to_srgb};

#[test]
fn encoding_is_the_floor_rule_for_every_kind_of_value() {
    // The rule as conventions.md states it, with the floor taken.
    let rule = |v: f32, srgb: bool| {
        let v = v.clamp(0.0, 1.0);
        let v = if srgb { linear_to_srgb(v) } else { v };
        let q = (v * 255.0 + 0.5).floor();
        if q.is_nan() { 0 } else { q as u8 }
    };
    // Every 4099th bit pattern (both signs, NaNs, infinities,
    // subnormals) and every value near each byte's rounding edge.
    let edges = (0..=255u32).flat_map(|b| {
        let e = (b as f32 + 0.5) / 255.0;
        [e.next_down(), e, e.next_up()]
    });
    let values = (0..=u32::MAX)
        .step_by(4099)
        .map(f32::from_bits)
        .chain(edges);
    let img_of = |v: Vec<f32>| {
        let n = v.len() as u32;
        let mut img = Image::new(n, 1, Region::full(n, 1), Vec3::ZERO, false);
        for (c, &x) in img.rgb.iter_mut().zip(&v) {
            *c = Vec3::new(x, -x, x * 0.5);
        }
        img
    };
    let values: Vec<f32> = values.collect();
    let img = img_of(values.clone());
    for srgb in [false, true] {
        let want: Vec<u8> = values
            .iter()
            .flat_map(|&x| [rule(x, srgb), rule(-x, srgb), rule(x * 0.5, srgb)])
            .collect();
        assert_eq!(img.to_rgb8(srgb), want, "srgb {srgb}");
    }
}
