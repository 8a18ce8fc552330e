//! Known answers for the texture arithmetic of `spec/textures.md`, each
//! expected value worked out by hand in the comments (never produced by the
//! code under test): wrap modes outside [0, 1], sRGB decode, bilinear
//! weights, NEAREST at texel boundaries, KHR_texture_transform, mip levels,
//! trilinear, level of detail, normal-map tilt and the PBR→Phong terms.

use glam::{Vec2, Vec3, Vec4};
use glint::texture::pbr_to_phong::{
    f0_from_ior, metallic_roughness, occlusion, shininess_from_roughness, specular_reflectance,
};
use glint::texture::sampler::{bilinear_taps, nearest_tap};
use glint::texture::{
    ColorSpace, Filter, Lookup, MagFilter, PbrInputs, Sampler, Texture, TextureTransform, Wrap,
    lod_from_derivatives, pbr_to_phong, perturb_normal,
};

const EPS: f32 = 1e-6;

/// A `w × h` texture whose red byte at (i, j) is `red(i, j)` (g = b = 0, a = 255).
fn red_texture(w: u32, h: u32, red: impl Fn(u32, u32) -> u8) -> Texture {
    let mut rgba = Vec::new();
    for j in 0..h {
        for i in 0..w {
            rgba.extend([red(i, j), 0, 0, 255]);
        }
    }
    Texture::from_rgba8("test", w, h, rgba).unwrap()
}

fn lookup(space: ColorSpace, wrap_s: Wrap, wrap_t: Wrap, mag: MagFilter, filter: Filter) -> Lookup {
    Lookup {
        space,
        sampler: Sampler {
            wrap_s,
            wrap_t,
            mag_filter: mag,
        },
        filter,
    }
}

fn nearest(wrap_s: Wrap, wrap_t: Wrap) -> Lookup {
    lookup(ColorSpace::Linear, wrap_s, wrap_t, MagFilter::Nearest, Filter::Bilinear)
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= EPS
}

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
        assert_eq!(red_at(u, Wrap::ClampToEdge), texel(clamp), "clamp at u = {u}");
        assert_eq!(red_at(u, Wrap::MirroredRepeat), texel(mir), "mirrored at u = {u}");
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
        let l = lookup(ColorSpace::Linear, wrap, Wrap::Repeat, MagFilter::Linear, Filter::Bilinear);
        let c = t.sample(Vec2::new(0.0, 0.5), None, &l);
        assert!(close(c.x, want / 255.0), "{wrap:?}: {}", c.x * 255.0);
    }

    // Per-axis: 2×2 with texel (i, j) = 10 + 20j + 5i; wrap_s REPEAT,
    // wrap_t CLAMP. uv = (−0.25, 1.75): i = floor(−0.5) = −1 → 1;
    // j = floor(3.5) = 3 → clamp 1: texel (1, 1) = 35.
    let t2 = red_texture(2, 2, |i, j| 10 + 20 * j as u8 + 5 * i as u8);
    let c = t2.sample(Vec2::new(-0.25, 1.75), None, &nearest(Wrap::Repeat, Wrap::ClampToEdge));
    assert!(close(c.x, 35.0 / 255.0));
    // Swapped: wrap_s CLAMP → i = 0; wrap_t REPEAT → 3 mod 2 = 1: texel (0, 1) = 30.
    let c = t2.sample(Vec2::new(-0.25, 1.75), None, &nearest(Wrap::ClampToEdge, Wrap::Repeat));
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
    assert_eq!(t.sample(uv, None, &lk(ColorSpace::Srgb)).x, 0.21586050011389926f64 as f32);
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
    let l = lookup(ColorSpace::Linear, Wrap::Repeat, Wrap::Repeat, MagFilter::Linear, Filter::Bilinear);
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
        (1.0, s, 0),         // floor(4) = 4 → REPEAT 0
        (1.0, clamp, 3),     // → CLAMP 3
        (-1e-7, s, 3),       // floor(−4e−7) = −1 → REPEAT 3
    ] {
        assert_eq!(nearest_tap(Vec2::new(u, 0.0), 4, 1, sampler), want, "u = {u}");
    }
    // Rows likewise: v = 0.5 on 2 rows is row 1 (index 1·3 + i on a 3×2 level).
    assert_eq!(nearest_tap(Vec2::new(0.0, 0.5), 3, 2, s), 3);
    // NEAREST is used in bilinear mode and at magnification in mipmapped mode.
    let t = red_texture(4, 1, |i, _| 50 * i as u8);
    for filter in [Filter::Bilinear, Filter::Mipmapped] {
        let l = lookup(ColorSpace::Linear, Wrap::Repeat, Wrap::Repeat, MagFilter::Nearest, filter);
        let c = t.sample(Vec2::new(0.26, 0.5), Some((Vec2::new(0.01, 0.0), Vec2::ZERO)), &l);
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
    let all = TextureTransform::new(Vec2::new(0.5, 1.0), std::f32::consts::FRAC_PI_2, Vec2::new(2.0, 3.0));
    let p = all.apply(Vec2::new(0.25, 0.5));
    assert!((p - Vec2::new(2.0, 0.5)).length() < EPS, "{p}");
    // Derivatives: no offset. d = (1, 0) → (0, −2); d = (0, 1) → (3, 0).
    assert!((all.apply_vector(Vec2::X) - Vec2::new(0.0, -2.0)).length() < EPS);
    assert!((all.apply_vector(Vec2::Y) - Vec2::new(3.0, 0.0)).length() < EPS);
    assert!(TextureTransform::default().is_identity());
    assert_eq!(TextureTransform::default().apply(Vec2::new(0.3, 0.7)), Vec2::new(0.3, 0.7));
}

/// The 4×4 texture of the mip tests: red(i, j) = 10·(i + 4j), bytes 0..150.
fn mip_texture() -> Texture {
    red_texture(4, 4, |i, j| (10 * (i + 4 * j)) as u8)
}

fn mipmapped(wrap: Wrap) -> Lookup {
    lookup(ColorSpace::Linear, wrap, wrap, MagFilter::Linear, Filter::Mipmapped)
}

#[test]
fn mip_chain_of_a_4x4_texture() {
    // Level 1 (2×2), in units of 1/255:
    //  (0,0) = (0 + 10 + 40 + 50)/4 = 25     (1,0) = (20 + 30 + 60 + 70)/4 = 45
    //  (0,1) = (80 + 90 + 120 + 130)/4 = 105 (1,1) = (100 + 110 + 140 + 150)/4 = 125
    // Level 2 (1×1) = (25 + 45 + 105 + 125)/4 = 75.
    let t = mip_texture();
    assert_eq!(t.level_count(), 3);
    let s = Sampler::default();
    let at = |u: f32, v: f32, lambda: f32| t.sample_lod(Vec2::new(u, v), lambda, ColorSpace::Linear, s).x * 255.0;
    // Level-1 texel centres are at ((i + 0.5)/2, (j + 0.5)/2).
    for (u, v, want) in [(0.25, 0.25, 25.0), (0.75, 0.25, 45.0), (0.25, 0.75, 105.0), (0.75, 0.75, 125.0)] {
        assert!((at(u, v, 1.0) - want).abs() < 1e-4, "level 1 at ({u}, {v}) = {}", at(u, v, 1.0));
    }
    for (u, v) in [(0.1, 0.9), (0.5, 0.5), (3.3, -2.0)] {
        assert!((at(u, v, 2.0) - 75.0).abs() < 1e-4);
        assert!((at(u, v, 7.0) - 75.0).abs() < 1e-4, "λ above the top level clamps");
    }
    // Heap bytes: 64 texel bytes + name, then + (4 + 1)·16 bytes per
    // colour space once built (the lookups above built the linear chain).
    assert_eq!(t.heap_bytes(), 64 + 4 + 80);
    let t = mip_texture();
    let base = t.heap_bytes();
    assert_eq!(base, 64 + 4);
    assert_eq!(t.mip_chain_bytes(), 80);
    t.build_mips(ColorSpace::Srgb);
    assert_eq!(t.heap_bytes(), base + 80);
    t.build_mips(ColorSpace::Linear);
    assert_eq!(t.heap_bytes(), base + 160);
}

#[test]
fn mips_average_decoded_values_and_odd_sizes_drop_the_last_column() {
    // 2×2 sRGB checker of 0 and 255: level 1 is the mean of the decoded
    // values, (0 + 1 + 1 + 0)/4 = 0.5, not decode(127.5) ≈ 0.212.
    let t = Texture::from_rgba8("checker", 2, 2, [0u8, 255, 255, 0].iter().flat_map(|&b| [b, b, b, 255]).collect()).unwrap();
    let c = t.sample_lod(Vec2::splat(0.5), 1.0, ColorSpace::Srgb, Sampler::default());
    assert_eq!(c, Vec4::new(0.5, 0.5, 0.5, 1.0));

    // 5×3, red(i, j) = i + 10j. Level 1 is 2×1: (0,0) = (0+1+10+11)/4 = 5.5,
    // (1,0) = (2+3+12+13)/4 = 7.5 (column 4 and row 2 unused).
    // Level 2 is 1×1 from a 2×1 level: (5.5 + 7.5 + 5.5 + 7.5)/4 = 6.5.
    let t = red_texture(5, 3, |i, j| (i + 10 * j) as u8);
    assert_eq!(t.level_count(), 3);
    let s = Sampler::default();
    let at = |u: f32, lambda: f32| t.sample_lod(Vec2::new(u, 0.5), lambda, ColorSpace::Linear, s).x * 255.0;
    assert!((at(0.25, 1.0) - 5.5).abs() < 1e-4, "{}", at(0.25, 1.0));
    assert!((at(0.75, 1.0) - 7.5).abs() < 1e-4);
    assert!((at(0.5, 2.0) - 6.5).abs() < 1e-4);
}

#[test]
fn trilinear_at_lod_half_is_the_mean_of_two_bilinear_lookups() {
    // uv = (0.375, 0.125) on the 4×4 texture.
    // Level 0: x = 1.5 − 0.5 = 1, y = 0.5 − 0.5 = 0: texel (1, 0) = 10.
    // Level 1 (2×2: 25 45 / 105 125): x = 0.75 − 0.5 = 0.25 (i0 = 0, fx = 0.25),
    // y = 0.25 − 0.5 = −0.25 (j0 = −1, fy = 0.75).
    //  REPEAT: row −1 → 1: 0.1875·105 + 0.0625·125 + 0.5625·25 + 0.1875·45 = 50.
    //  CLAMP:  row −1 → 0: 0.75·25 + 0.25·45 = 30.
    // λ = 0.5: (10 + 50)/2 = 30 (REPEAT), (10 + 30)/2 = 20 (CLAMP).
    let t = mip_texture();
    let uv = Vec2::new(0.375, 0.125);
    for (wrap, level1, want) in [(Wrap::Repeat, 50.0, 30.0), (Wrap::ClampToEdge, 30.0, 20.0)] {
        let s = mipmapped(wrap).sampler;
        let l0 = t.sample_lod(uv, 0.0, ColorSpace::Linear, s);
        let l1 = t.sample_lod(uv, 1.0, ColorSpace::Linear, s);
        let tri = t.sample_lod(uv, 0.5, ColorSpace::Linear, s);
        assert!((l0.x * 255.0 - 10.0).abs() < 1e-4);
        assert!((l1.x * 255.0 - level1).abs() < 1e-4, "{wrap:?}: {}", l1.x * 255.0);
        assert!((tri.x * 255.0 - want).abs() < 1e-4, "{wrap:?}: {}", tri.x * 255.0);
        assert!((tri - (l0 + l1) * 0.5).length() < EPS);
        // Through derivatives: ρ = √2 texels per pixel → λ = 0.5.
        let d = Some((Vec2::new(1.0 / 4.0, 1.0 / 4.0), Vec2::ZERO));
        let via = t.sample(uv, d, &mipmapped(wrap));
        assert!((via - tri).length() < 1e-5, "{via} vs {tri}");
    }
}

#[test]
fn lod_from_known_derivatives() {
    // ρ = max(|(dx.u·W, dx.v·H)|, |(dy.u·W, dy.v·H)|), λ = log2 ρ.
    // 256²: one texel per pixel → ρ = 1 → λ = 0.
    assert_eq!(lod_from_derivatives(256, 256, Vec2::new(1.0 / 256.0, 0.0), Vec2::new(0.0, 1.0 / 256.0)), 0.0);
    // 4 texels along x, 2 along y → ρ = 4 → λ = 2 (the larger one wins).
    assert_eq!(lod_from_derivatives(256, 256, Vec2::new(4.0 / 256.0, 0.0), Vec2::new(0.0, 2.0 / 256.0)), 2.0);
    // 512×128: dx = (1/512, 1/128) is (1, 1) texels → ρ = √2 → λ = 0.5.
    let l = lod_from_derivatives(512, 128, Vec2::new(1.0 / 512.0, 1.0 / 128.0), Vec2::ZERO);
    assert!((l - 0.5).abs() < EPS, "{l}");
    // Half a texel per pixel → λ = −1 (magnification, level 0).
    assert_eq!(lod_from_derivatives(64, 64, Vec2::new(0.5 / 64.0, 0.0), Vec2::ZERO), -1.0);
    assert_eq!(lod_from_derivatives(64, 64, Vec2::ZERO, Vec2::ZERO), f32::NEG_INFINITY);
    // Magnification and no derivatives both read level 0 bilinear.
    let t = mip_texture();
    let uv = Vec2::new(0.375, 0.125);
    let l0 = t.sample_lod(uv, 0.0, ColorSpace::Linear, Sampler::default());
    let tiny = Some((Vec2::new(1e-4, 0.0), Vec2::ZERO));
    assert_eq!(t.sample(uv, tiny, &mipmapped(Wrap::Repeat)), l0);
    assert_eq!(t.sample(uv, None, &mipmapped(Wrap::Repeat)), l0);
    assert_eq!(t.sample_lod(uv, f32::NAN, ColorSpace::Linear, Sampler::default()), l0);
}

#[test]
fn lanes_equal_scalar_lookups() {
    let t = mip_texture();
    let uvs = [Vec2::new(0.1, 0.2), Vec2::new(-0.7, 1.3), Vec2::new(0.5, 0.5), Vec2::new(2.2, -0.4)];
    let d = [(Vec2::new(0.3, 0.0), Vec2::new(0.0, 0.1)); 4];
    for l in [mipmapped(Wrap::MirroredRepeat), Lookup { filter: Filter::Bilinear, ..mipmapped(Wrap::Repeat) }] {
        let lanes = t.sample_lanes(&uvs, Some(&d), &l);
        for k in 0..4 {
            assert_eq!(lanes[k], t.sample(uvs[k], Some(d[k]), &l));
        }
    }
}

#[test]
fn normal_map_tilts_the_normal_by_a_known_angle() {
    // t = (0.5 + 0.5 sin θ, 0.5, 0.5 + 0.5 cos θ) → n = (sin θ, 0, cos θ)
    // in (T, B, N): the normal tilts by θ toward T.
    let (n, t) = (Vec3::Z, Vec3::X);
    for deg in [10.0f32, 30.0, 60.0] {
        let th = deg.to_radians();
        let rgb = Vec3::new(0.5 + 0.5 * th.sin(), 0.5, 0.5 + 0.5 * th.cos());
        let s = perturb_normal(n, t, 1.0, rgb, 1.0);
        assert!((s.dot(n).clamp(-1.0, 1.0).acos().to_degrees() - deg).abs() < 1e-3);
        assert!((s - Vec3::new(th.sin(), 0.0, th.cos())).length() < 1e-5, "{s}");
        // Green with w = −1: B = cross(N, T)·(−1) = −y, so the tilt is toward −y.
        let g = Vec3::new(0.5, 0.5 + 0.5 * th.sin(), 0.5 + 0.5 * th.cos());
        let s = perturb_normal(n, t, -1.0, g, 1.0);
        assert!((s - Vec3::new(0.0, -th.sin(), th.cos())).length() < 1e-5, "{s}");
    }
    // scale 2 on t = (0.75, 0.5, 1): n = (0.5·2, 0, 1) → 45°.
    let s = perturb_normal(n, t, 1.0, Vec3::new(0.75, 0.5, 1.0), 2.0);
    assert!((s - Vec3::new(1.0, 0.0, 1.0).normalize()).length() < 1e-6);
    // Gram–Schmidt: T = (1, 0, 1) against N = z becomes x; N is normalized.
    let rgb = Vec3::new(0.5 + 0.5 * 0.6, 0.5, 0.5 + 0.5 * 0.8);
    let s = perturb_normal(Vec3::new(0.0, 0.0, 3.0), Vec3::new(1.0, 0.0, 1.0), 1.0, rgb, 1.0);
    assert!((s - Vec3::new(0.6, 0.0, 0.8)).length() < 1e-6, "{s}");
}

#[test]
fn pbr_to_phong_at_known_inputs() {
    // s = clamp(2/α² − 2, 1, 1000), α = r²: r = 0.5 → α² = 1/16 → 30;
    // r = 0 → 1000; r = 1 → 0 → 1; r = 0.7 → α² = 0.2401 → 6.329862…
    assert_eq!(shininess_from_roughness(0.5), 30.0);
    assert_eq!(shininess_from_roughness(0.0), 1000.0);
    assert_eq!(shininess_from_roughness(1.0), 1.0);
    assert!((shininess_from_roughness(0.7) - 6.329_862_6).abs() < 1e-4);
    assert_eq!(shininess_from_roughness(0.1), 1000.0, "2/1e-4 − 2 clamps to 1000");

    let c = Vec3::new(0.8, 0.4, 0.2);
    let base = PbrInputs {
        base_color: c,
        alpha: 0.7,
        metallic: 0.0,
        roughness: 0.5,
        occlusion: 1.0,
        emission: Vec3::new(0.1, 0.2, 0.3),
        specular: Vec3::splat(0.04),
    };
    // m = 0: Kd = c, Ks = F, Ka = c.
    let p = pbr_to_phong(&base);
    assert_eq!((p.kd, p.ks, p.ka, p.shininess, p.alpha), (c, Vec3::splat(0.04), c, 30.0, 0.7));
    assert_eq!(p.emission, base.emission);
    // m = 1: Kd = 0, Ks = c; ao = 0.5: Ka = c/2 (metals keep their colour in Ka).
    let p = pbr_to_phong(&PbrInputs { metallic: 1.0, occlusion: 0.5, ..base });
    assert_eq!((p.kd, p.ks, p.ka), (Vec3::ZERO, c, c * 0.5));
    // m = 0.25: Kd = 0.75c = (0.6, 0.3, 0.15); Ks = 0.04·0.75 + 0.25c = (0.23, 0.13, 0.08).
    let p = pbr_to_phong(&PbrInputs { metallic: 0.25, ..base });
    assert!((p.kd - Vec3::new(0.6, 0.3, 0.15)).length() < EPS);
    assert!((p.ks - Vec3::new(0.23, 0.13, 0.08)).length() < EPS);

    // The input helpers: F0 of IOR 1.5 is (0.5/2.5)² = 0.04; IOR 2 → (1/3)².
    assert!((f0_from_ior(1.5) - 0.04).abs() < 1e-7);
    assert!((f0_from_ior(2.0) - 1.0 / 9.0).abs() < 1e-7);
    // KHR_materials_specular: min(0.04·(30, 10, 1)·1, 1)·0.5·0.8 = (1, 0.4, 0.04)·0.4.
    let f = specular_reflectance(0.04, Vec3::new(30.0, 10.0, 1.0), Vec3::ONE, 0.5, 0.8);
    assert!((f - Vec3::new(0.4, 0.16, 0.016)).length() < 1e-6, "{f}");
    // ao = 1 + 0.5·(0.2 − 1) = 0.6; metallic-roughness reads b and g.
    assert!((occlusion(0.5, 0.2) - 0.6).abs() < 1e-7);
    assert_eq!(metallic_roughness(0.5, 0.8, Vec3::new(0.9, 0.25, 1.0)), (0.5, 0.2));
}
