//! Known answers for texture sampling (`spec/textures.md`, "Texture
//! coordinates and sampling"), each expected value worked out by hand in
//! the comments, never produced by the code under test: wrap modes outside
//! [0, 1], sRGB decode, bilinear weights, NEAREST at texel boundaries and
//! KHR_texture_transform.

mod common;

use glam::Vec2;
use glint::texture::sampler::{bilinear_taps, nearest_tap};
use glint::texture::{
    ColorSpace, Filter, Lookup, MagFilter, Sampler, Texture, TextureTransform, Wrap,
};

use common::texture::*;

#[test]
fn wrap_modes_outside_the_unit_square() {
    // 4×1, texel i holds red byte 10·(i+1): 10, 20, 30, 40.
    let t = red_texture(4, 1, |i, _| 10 * (i as u8 + 1));
    let red_at = |u: f32, wrap: Wrap| -> u8 {
        let c = t.sample(Vec2::new(u, 0.5), None, &nearest(wrap, Wrap::Repeat));
        (c.x * 255.0).round() as u8
    };
    // u → i = floor(4u); REPEAT i mod 4; CLAMP clamp(i, 0, 3);
    // MIRRORED 3 − mirror((i mod 8) − 4):
    //  u = −0.1 → i = −1: repeat 3, clamp 0, mirrored (7−4=3 → 3−3) 0
    //  u = 1.3  → i = 5:  repeat 1, clamp 3, mirrored (5−4=1 → 3−1) 2
    //  u = −1.2 → i = −5: repeat 3, clamp 0, mirrored (3−4=−1 → mirror 0 → 3) 3
    //  u = 2.6  → i = 10: repeat 2, clamp 3, mirrored (2−4=−2 → mirror 1 → 2) 2
    let texel = |i: usize| 10 * (i as u8 + 1);
    for (u, rep, clamp, mir) in [
        (-0.1, 3, 0, 0),
        (1.3, 1, 3, 2),
        (-1.2, 3, 0, 3),
        (2.6, 2, 3, 2),
    ] {
        assert_eq!(red_at(u, Wrap::Repeat), texel(rep), "repeat at u = {u}");
        assert_eq!(
            red_at(u, Wrap::ClampToEdge),
            texel(clamp),
            "clamp at u = {u}"
        );
        assert_eq!(
            red_at(u, Wrap::MirroredRepeat),
            texel(mir),
            "mirrored at u = {u}"
        );
    }
    // Integer indices directly: mirrored repeat over 4 texels runs
    // … 3 2 1 0 | 0 1 2 3 | 3 2 1 0 | 0 …
    let mirrored: Vec<usize> = (-5..10).map(|i| Wrap::MirroredRepeat.apply(i, 4)).collect();
    assert_eq!(mirrored, [3, 3, 2, 1, 0, 0, 1, 2, 3, 3, 2, 1, 0, 0, 1]);

    // Bilinear at u = 0: x = −0.5, i0 = −1, fx = 0.5. REPEAT mixes texels
    // 3 and 0: (40 + 10)/2 = 25; CLAMP and MIRRORED both read texel 0 twice: 10.
    for (wrap, want) in [
        (Wrap::Repeat, 25.0),
        (Wrap::ClampToEdge, 10.0),
        (Wrap::MirroredRepeat, 10.0),
    ] {
        let l = lookup(
            ColorSpace::Linear,
            wrap,
            Wrap::Repeat,
            MagFilter::Linear,
            Filter::Bilinear,
        );
        let c = t.sample(Vec2::new(0.0, 0.5), None, &l);
        assert!(close(c.x, want / 255.0), "{wrap:?}: {}", c.x * 255.0);
    }

    // Per-axis: 2×2 with texel (i, j) = 10 + 20j + 5i; wrap_s REPEAT,
    // wrap_t CLAMP. uv = (−0.25, 1.75): i = floor(−0.5) = −1 → 1;
    // j = floor(3.5) = 3 → clamp 1: texel (1, 1) = 35.
    let t2 = red_texture(2, 2, |i, j| 10 + 20 * j as u8 + 5 * i as u8);
    let c = t2.sample(
        Vec2::new(-0.25, 1.75),
        None,
        &nearest(Wrap::Repeat, Wrap::ClampToEdge),
    );
    assert!(close(c.x, 35.0 / 255.0));
    // Swapped: wrap_s CLAMP → i = 0; wrap_t REPEAT → 3 mod 2 = 1: texel (0, 1) = 30.
    let c = t2.sample(
        Vec2::new(-0.25, 1.75),
        None,
        &nearest(Wrap::ClampToEdge, Wrap::Repeat),
    );
    assert!(close(c.x, 30.0 / 255.0));
}

#[test]
fn srgb_decode_of_known_bytes() {
    // The exact formula in f64 (by hand / a calculator):
    // 1/255 ≤ 0.04045 → (1/255)/12.92 = 3.035269835488375e-4,
    // 10/255 → 3.035269835488375e-3, 128/255 → ((0.50196+0.055)/1.055)^2.4
    // = 0.21586050011389926.
    let known = [
        (0u8, 0.0f64),
        (1, 3.035269835488375e-4),
        (10, 3.035269835488375e-3),
        (128, 0.21586050011389926),
        (255, 1.0),
    ];
    let t = Texture::from_rgba8(
        "srgb",
        5,
        1,
        known.iter().flat_map(|&(b, _)| [b, b, b, b]).collect(),
    )
    .unwrap();
    for (i, &(b, want)) in known.iter().enumerate() {
        let s = t.texel(i as u32, 0, ColorSpace::Srgb).unwrap();
        assert_eq!(s.x, want as f32, "sRGB byte {b}");
        assert_eq!(s.w, b as f32 / 255.0, "alpha stays linear");
        let l = t.texel(i as u32, 0, ColorSpace::Linear).unwrap();
        assert_eq!(l.x, b as f32 / 255.0, "linear byte {b}");
    }
    // One image, two uses: the same texel decodes both ways.
    let lk = |space| Lookup {
        space,
        sampler: Sampler::default(),
        filter: Filter::Bilinear,
    };
    let uv = Vec2::new(0.7, 0.5); // texel 3 centre (x = 3.5 − 0.5 = 3.0)
    assert_eq!(
        t.sample(uv, None, &lk(ColorSpace::Srgb)).x,
        0.21586050011389926f64 as f32
    );
    assert_eq!(t.sample(uv, None, &lk(ColorSpace::Linear)).x, 128.0 / 255.0);
}

#[test]
fn bilinear_weights_at_a_hand_computed_point() {
    // 4×4, uv = (0.3, 0.6): x = 1.2 − 0.5 = 0.7 → i0 = 0, fx = 0.7;
    // y = 2.4 − 0.5 = 1.9 → j0 = 1, fy = 0.9. Taps (0,1), (1,1), (0,2), (1,2)
    // = indices 4, 5, 8, 9 with weights 0.3·0.1, 0.7·0.1, 0.3·0.9, 0.7·0.9.
    let taps = bilinear_taps(Vec2::new(0.3, 0.6), 4, 4, Sampler::default());
    assert_eq!(taps.index, [4, 5, 8, 9]);
    for (got, want) in taps.weight.iter().zip([0.03, 0.07, 0.27, 0.63]) {
        assert!((got - want).abs() < 1e-6, "{:?}", taps.weight);
    }
    // The value: red(i, j) = 10·i + 40·j → 0.03·40 + 0.07·50 + 0.27·80 + 0.63·90 = 83.
    let t = red_texture(4, 4, |i, j| (10 * i + 40 * j) as u8);
    let l = lookup(
        ColorSpace::Linear,
        Wrap::Repeat,
        Wrap::Repeat,
        MagFilter::Linear,
        Filter::Bilinear,
    );
    let c = t.sample(Vec2::new(0.3, 0.6), None, &l);
    assert!((c.x * 255.0 - 83.0).abs() < 1e-4, "{}", c.x * 255.0);
    assert!(close(c.w, 1.0));
    // At a texel centre the lookup is that texel exactly: (2.5/4, 1.5/4) → texel (2, 1) = 60.
    assert_eq!(t.sample(Vec2::new(0.625, 0.375), None, &l).x, 60.0 / 255.0);
}

#[test]
fn nearest_at_texel_boundaries() {
    // 4 texels: u·4 = 1 exactly is texel 1; just below is texel 0.
    let s = Sampler::default();
    let clamp = Sampler {
        wrap_s: Wrap::ClampToEdge,
        ..s
    };
    let below = f32::from_bits(0.25f32.to_bits() - 1);
    for (u, sampler, want) in [
        (0.0, s, 0),
        (below, s, 0),
        (0.25, s, 1),
        (0.5, s, 2),
        (0.999_999, s, 3),
        (1.0, s, 0),     // floor(4) = 4 → REPEAT 0
        (1.0, clamp, 3), // → CLAMP 3
        (-1e-7, s, 3),   // floor(−4e−7) = −1 → REPEAT 3
    ] {
        assert_eq!(
            nearest_tap(Vec2::new(u, 0.0), 4, 1, sampler),
            want,
            "u = {u}"
        );
    }
    // Rows likewise: v = 0.5 on 2 rows is row 1 (index 1·3 + i on a 3×2 level).
    assert_eq!(nearest_tap(Vec2::new(0.0, 0.5), 3, 2, s), 3);
    // NEAREST is used in bilinear mode and at magnification in mipmapped mode.
    let t = red_texture(4, 1, |i, _| 50 * i as u8);
    for filter in [Filter::Bilinear, Filter::Mipmapped] {
        let l = lookup(
            ColorSpace::Linear,
            Wrap::Repeat,
            Wrap::Repeat,
            MagFilter::Nearest,
            filter,
        );
        let c = t.sample(
            Vec2::new(0.26, 0.5),
            Some((Vec2::new(0.01, 0.0), Vec2::ZERO)),
            &l,
        );
        assert_eq!(c.x, 50.0 / 255.0, "{filter}");
    }
}

#[test]
fn texture_transform_rotation_scale_offset() {
    // r = 90°: u' = sx·0·u + sy·1·v + ox = v, v' = −sx·u + sy·0·v + oy = −u.
    let rot = TextureTransform::new(Vec2::ZERO, std::f32::consts::FRAC_PI_2, Vec2::ONE);
    let p = rot.apply(Vec2::new(0.25, 0.75));
    assert!((p - Vec2::new(0.75, -0.25)).length() < EPS, "{p}");
    // Scale (2, 3), offset (0.1, 0.2), no rotation: (0.25·2 + 0.1, 0.5·3 + 0.2) = (0.6, 1.7).
    let so = TextureTransform::new(Vec2::new(0.1, 0.2), 0.0, Vec2::new(2.0, 3.0));
    let p = so.apply(Vec2::new(0.25, 0.5));
    assert!((p - Vec2::new(0.6, 1.7)).length() < EPS, "{p}");
    // All three: scale (2, 3), r = 90°, offset (0.5, 1), uv = (0.25, 0.5):
    // u' = 3·0.5 + 0.5 = 2.0, v' = −2·0.25 + 1 = 0.5.
    let all = TextureTransform::new(
        Vec2::new(0.5, 1.0),
        std::f32::consts::FRAC_PI_2,
        Vec2::new(2.0, 3.0),
    );
    let p = all.apply(Vec2::new(0.25, 0.5));
    assert!((p - Vec2::new(2.0, 0.5)).length() < EPS, "{p}");
    // Derivatives: no offset. d = (1, 0) → (0, −2); d = (0, 1) → (3, 0).
    assert!((all.apply_vector(Vec2::X) - Vec2::new(0.0, -2.0)).length() < EPS);
    assert!((all.apply_vector(Vec2::Y) - Vec2::new(3.0, 0.0)).length() < EPS);
    assert!(TextureTransform::default().is_identity());
    assert_eq!(
        TextureTransform::default().apply(Vec2::new(0.3, 0.7)),
        Vec2::new(0.3, 0.7)
    );
}
