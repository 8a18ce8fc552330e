//! Known answers for the mipmapped mode (`spec/textures.md`, "mipmapped
//! mode"), worked out by hand in the comments: the levels of a 4×4 chain,
//! means of decoded values, odd sizes, trilinear at λ = 0.5 and the level
//! of detail from known derivatives; and lanes against scalar lookups.

mod common;

use glam::{Vec2, Vec4};
use glint::texture::{
    ColorSpace, Filter, Lookup, MagFilter, Sampler, Texture, Wrap, lod_from_derivatives,
};

use common::texture::*;

/// The 4×4 texture of the mip tests: red(i, j) = 10·(i + 4j), bytes 0..150.
fn mip_texture() -> Texture {
    red_texture(4, 4, |i, j| (10 * (i + 4 * j)) as u8)
}

fn mipmapped(wrap: Wrap) -> Lookup {
    lookup(
        ColorSpace::Linear,
        wrap,
        wrap,
        MagFilter::Linear,
        Filter::Mipmapped,
    )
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
    let at = |u: f32, v: f32, lambda: f32| {
        t.sample_lod(Vec2::new(u, v), lambda, ColorSpace::Linear, s)
            .x
            * 255.0
    };
    // Level-1 texel centres are at ((i + 0.5)/2, (j + 0.5)/2).
    for (u, v, want) in [
        (0.25, 0.25, 25.0),
        (0.75, 0.25, 45.0),
        (0.25, 0.75, 105.0),
        (0.75, 0.75, 125.0),
    ] {
        assert!(
            (at(u, v, 1.0) - want).abs() < 1e-4,
            "level 1 at ({u}, {v}) = {}",
            at(u, v, 1.0)
        );
    }
    for (u, v) in [(0.1, 0.9), (0.5, 0.5), (3.3, -2.0)] {
        assert!((at(u, v, 2.0) - 75.0).abs() < 1e-4);
        assert!(
            (at(u, v, 7.0) - 75.0).abs() < 1e-4,
            "λ above the top level clamps"
        );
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
    let t = Texture::from_rgba8(
        "checker",
        2,
        2,
        [0u8, 255, 255, 0]
            .iter()
            .flat_map(|&b| [b, b, b, 255])
            .collect(),
    )
    .unwrap();
    let c = t.sample_lod(Vec2::splat(0.5), 1.0, ColorSpace::Srgb, Sampler::default());
    assert_eq!(c, Vec4::new(0.5, 0.5, 0.5, 1.0));

    // 5×3, red(i, j) = i + 10j. Level 1 is 2×1: (0,0) = (0+1+10+11)/4 = 5.5,
    // (1,0) = (2+3+12+13)/4 = 7.5 (column 4 and row 2 unused).
    // Level 2 is 1×1 from a 2×1 level: (5.5 + 7.5 + 5.5 + 7.5)/4 = 6.5.
    let t = red_texture(5, 3, |i, j| (i + 10 * j) as u8);
    assert_eq!(t.level_count(), 3);
    let s = Sampler::default();
    let at = |u: f32, lambda: f32| {
        t.sample_lod(Vec2::new(u, 0.5), lambda, ColorSpace::Linear, s)
            .x
            * 255.0
    };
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
    // λ = 0.25 weights level 0 by 0.75: 0.75·10 + 0.25·50 = 20 (REPEAT),
    // 0.75·10 + 0.25·30 = 15 (CLAMP).
    for (wrap, level1, want, quarter) in [
        (Wrap::Repeat, 50.0, 30.0, 20.0),
        (Wrap::ClampToEdge, 30.0, 20.0, 15.0),
    ] {
        let s = mipmapped(wrap).sampler;
        let l0 = t.sample_lod(uv, 0.0, ColorSpace::Linear, s);
        let l1 = t.sample_lod(uv, 1.0, ColorSpace::Linear, s);
        let tri = t.sample_lod(uv, 0.5, ColorSpace::Linear, s);
        assert!((l0.x * 255.0 - 10.0).abs() < 1e-4);
        assert!(
            (l1.x * 255.0 - level1).abs() < 1e-4,
            "{wrap:?}: {}",
            l1.x * 255.0
        );
        assert!(
            (tri.x * 255.0 - want).abs() < 1e-4,
            "{wrap:?}: {}",
            tri.x * 255.0
        );
        assert!((tri - (l0 + l1) * 0.5).length() < EPS);
        let q = t.sample_lod(uv, 0.25, ColorSpace::Linear, s);
        assert!(
            (q.x * 255.0 - quarter).abs() < 1e-4,
            "{wrap:?} at λ = 0.25: {}",
            q.x * 255.0
        );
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
    assert_eq!(
        lod_from_derivatives(
            256,
            256,
            Vec2::new(1.0 / 256.0, 0.0),
            Vec2::new(0.0, 1.0 / 256.0)
        ),
        0.0
    );
    // 4 texels along x, 2 along y → ρ = 4 → λ = 2 (the larger one wins).
    assert_eq!(
        lod_from_derivatives(
            256,
            256,
            Vec2::new(4.0 / 256.0, 0.0),
            Vec2::new(0.0, 2.0 / 256.0)
        ),
        2.0
    );
    // 512×128: dx = (1/512, 1/128) is (1, 1) texels → ρ = √2 → λ = 0.5.
    let l = lod_from_derivatives(512, 128, Vec2::new(1.0 / 512.0, 1.0 / 128.0), Vec2::ZERO);
    assert!((l - 0.5).abs() < EPS, "{l}");
    // Half a texel per pixel → λ = −1 (magnification, level 0).
    assert_eq!(
        lod_from_derivatives(64, 64, Vec2::new(0.5 / 64.0, 0.0), Vec2::ZERO),
        -1.0
    );
    assert_eq!(
        lod_from_derivatives(64, 64, Vec2::ZERO, Vec2::ZERO),
        f32::NEG_INFINITY
    );
    // Magnification and no derivatives both read level 0 bilinear.
    let t = mip_texture();
    let uv = Vec2::new(0.375, 0.125);
    let l0 = t.sample_lod(uv, 0.0, ColorSpace::Linear, Sampler::default());
    let tiny = Some((Vec2::new(1e-4, 0.0), Vec2::ZERO));
    assert_eq!(t.sample(uv, tiny, &mipmapped(Wrap::Repeat)), l0);
    assert_eq!(t.sample(uv, None, &mipmapped(Wrap::Repeat)), l0);
    assert_eq!(
        t.sample_lod(uv, f32::NAN, ColorSpace::Linear, Sampler::default()),
        l0
    );
}

#[test]
fn lanes_equal_scalar_lookups() {
    let t = mip_texture();
    let uvs = [
        Vec2::new(0.1, 0.2),
        Vec2::new(-0.7, 1.3),
        Vec2::new(0.5, 0.5),
        Vec2::new(2.2, -0.4),
    ];
    let d = [(Vec2::new(0.3, 0.0), Vec2::new(0.0, 0.1)); 4];
    for l in [
        mipmapped(Wrap::MirroredRepeat),
        Lookup {
            filter: Filter::Bilinear,
            ..mipmapped(Wrap::Repeat)
        },
    ] {
        let lanes = t.sample_lanes(&uvs, Some(&d), &l);
        for k in 0..4 {
            assert_eq!(lanes[k], t.sample(uvs[k], Some(d[k]), &l));
        }
    }
}
