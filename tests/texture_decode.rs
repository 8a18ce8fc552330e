//! Image decoding (`glint::texture::decode`): every pixel layout becomes
//! RGBA by GL's channel rules (checked against the values written), the
//! size limits are checked from the header before decoding, KTX2 is
//! refused by name, and truncated or bit-flipped files give an error, never
//! a panic or silently wrong texels (a small deterministic fuzz).
//!
//! Fixtures the `image` crate cannot write (CMYK and progressive JPEG,
//! lossy WebP with alpha, palette PNG) are in tests/data/textures, made by
//! tools/make_texture_fixtures.py (Pillow), which documents their values.

use glam::Vec4;
use glint::texture::{
    BitDepth, ColorSpace, DecodeLimits, ImageKind, Texture, TextureErrorKind, decode_image,
};
use image::{ExtendedColorType, ImageEncoder};

const BUDGET: DecodeLimits = DecodeLimits { max_bytes: 1 << 30 };

fn png(data: &[u8], w: u32, h: u32, color: ExtendedColorType) -> Vec<u8> {
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(data, w, h, color)
        .expect("PNG encodes");
    out
}

fn png16(data: &[u16], w: u32, h: u32, color: ExtendedColorType) -> Vec<u8> {
    let bytes: Vec<u8> = data.iter().flat_map(|v| v.to_ne_bytes()).collect();
    png(&bytes, w, h, color)
}

fn jpeg(data: &[u8], w: u32, h: u32, color: ExtendedColorType) -> Vec<u8> {
    let mut out = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 90)
        .encode(data, w, h, color)
        .expect("JPEG encodes");
    out
}

fn webp_lossless(data: &[u8], w: u32, h: u32) -> Vec<u8> {
    let mut out = Vec::new();
    image::codecs::webp::WebPEncoder::new_lossless(&mut out)
        .encode(data, w, h, ExtendedColorType::Rgba8)
        .expect("WebP encodes");
    out
}

fn decode(bytes: &[u8]) -> Texture {
    decode_image(bytes, "test", None, &BUDGET)
        .expect("decodes")
        .texture
}

fn fixture(name: &str) -> Vec<u8> {
    let path = format!("{}/tests/data/textures/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Texel (i, j) as linear UNORM bytes (·255, rounded) for 8-bit textures.
fn bytes_at(t: &Texture, i: u32, j: u32) -> [u8; 4] {
    let v = t.texel(i, j, ColorSpace::Linear).expect("inside") * 255.0;
    v.round().to_array().map(|c| c as u8)
}

#[test]
fn png_layouts_become_rgba_by_gl_rules() {
    // grey -> (g, g, g, 1)
    let t = decode(&png(&[0, 77, 255, 10], 2, 2, ExtendedColorType::L8));
    assert_eq!(t.bit_depth(), BitDepth::Eight);
    assert_eq!((t.width(), t.height()), (2, 2));
    assert_eq!(bytes_at(&t, 1, 0), [77, 77, 77, 255]);
    assert_eq!(bytes_at(&t, 1, 1), [10, 10, 10, 255]);
    // grey + alpha -> (g, g, g, a)
    let t = decode(&png(&[9, 200, 50, 0], 2, 1, ExtendedColorType::La8));
    assert_eq!(bytes_at(&t, 0, 0), [9, 9, 9, 200]);
    assert_eq!(bytes_at(&t, 1, 0), [50, 50, 50, 0]);
    // RGB -> (r, g, b, 1); RGBA as is
    let t = decode(&png(&[1, 2, 3, 4, 5, 6], 2, 1, ExtendedColorType::Rgb8));
    assert_eq!(bytes_at(&t, 1, 0), [4, 5, 6, 255]);
    let t = decode(&png(&[1, 2, 3, 4], 1, 1, ExtendedColorType::Rgba8));
    assert_eq!(bytes_at(&t, 0, 0), [1, 2, 3, 4]);
    // Row order: row 0 is the top row of the file.
    let t = decode(&png(&[11, 22], 1, 2, ExtendedColorType::L8));
    assert_eq!(bytes_at(&t, 0, 0)[0], 11);
    assert_eq!(bytes_at(&t, 0, 1)[0], 22);
}

#[test]
fn sixteen_bit_pngs_stay_sixteen_bit() {
    let t = decode(&png16(&[0, 1, 65535, 40000], 4, 1, ExtendedColorType::L16));
    assert_eq!(t.bit_depth(), BitDepth::Sixteen);
    let want = |g: u16| {
        let v = g as f32 / 65535.0;
        Vec4::new(v, v, v, 1.0)
    };
    for (i, g) in [0u16, 1, 65535, 40000].into_iter().enumerate() {
        assert_eq!(t.texel(i as u32, 0, ColorSpace::Linear), Some(want(g)));
    }
    let t = decode(&png16(
        &[100, 200, 300, 30000],
        1,
        1,
        ExtendedColorType::Rgba16,
    ));
    let px = t.texel(0, 0, ColorSpace::Linear).unwrap();
    assert_eq!(px, Vec4::new(100.0, 200.0, 300.0, 30000.0) / 65535.0);
    assert_eq!(t.heap_bytes(), 8 + "test".len() as u64);
    // sRGB on 16-bit: the formula.
    let s = t.texel(0, 0, ColorSpace::Srgb).unwrap();
    assert_eq!(s.x, (100.0f64 / 65535.0 / 12.92) as f32);
    assert_eq!(s.w, 30000.0 / 65535.0, "alpha is never sRGB-decoded");
}

#[test]
fn palette_png_with_trns_expands_to_rgba() {
    let t = decode(&fixture("palette.png"));
    assert_eq!((t.width(), t.height()), (4, 2));
    for k in 0..8u32 {
        let a = if k == 3 { 0 } else { 255 };
        let want = [30 * k as u8, 255 - 30 * k as u8, 7, a];
        assert_eq!(bytes_at(&t, k % 4, k / 4), want, "index {k}");
    }
}

#[test]
fn jpeg_grey_rgb_cmyk_and_progressive_decode() {
    let t = decode(&jpeg(&[90; 64], 8, 8, ExtendedColorType::L8));
    let [r, g, b, a] = bytes_at(&t, 3, 3);
    assert!(r == g && g == b && (r as i32 - 90).abs() <= 2 && a == 255);

    // CMYK quadrants red, green, blue, white (lossy: within 6 levels).
    let t = decode(&fixture("cmyk.jpg"));
    let near = |got: [u8; 4], want: [u8; 3]| {
        (0..3).all(|c| (got[c] as i32 - want[c] as i32).abs() <= 6) && got[3] == 255
    };
    for (i, j, want) in [
        (1, 1, [255, 0, 0]),
        (6, 1, [0, 255, 0]),
        (1, 6, [0, 0, 255]),
        (6, 6, [255, 255, 255]),
    ] {
        let got = bytes_at(&t, i, j);
        assert!(
            near(got, want),
            "CMYK texel ({i},{j}) = {got:?}, want {want:?}"
        );
    }

    let t = decode(&fixture("progressive.jpg"));
    for (i, j, want) in [(2, 2, [200, 40, 40]), (13, 13, [128, 128, 128])] {
        let got = bytes_at(&t, i, j);
        assert!(near(got, want), "progressive ({i},{j}) = {got:?}");
    }
}

#[test]
fn webp_lossless_and_lossy_with_alpha_decode() {
    let data: Vec<u8> = (0..4 * 3 * 2).map(|k| (k * 37 % 256) as u8).collect();
    let d = decode_image(
        &webp_lossless(&data, 3, 2),
        "w",
        Some("image/webp"),
        &BUDGET,
    )
    .unwrap();
    assert_eq!(d.format, ImageKind::WebP);
    assert!(d.warning.is_none());
    for k in 0..6u32 {
        let want: [u8; 4] = data[4 * k as usize..4 * k as usize + 4].try_into().unwrap();
        assert_eq!(bytes_at(&d.texture, k % 3, k / 3), want);
    }
    let t = decode(&fixture("lossy_alpha.webp"));
    for x in [0u32, 5, 15] {
        let got = bytes_at(&t, x, 7);
        assert_eq!(got[3], 16 * x as u8, "alpha is lossless");
        assert!((got[0] as i32 - 60).abs() <= 4 && (got[2] as i32 - 180).abs() <= 4);
    }
}

#[test]
fn sizes_are_refused_from_the_header() {
    // One side above 16384, and the 100000×1 PNG.
    for (w, h) in [(16385u32, 1u32), (100_000, 1), (1, 16385)] {
        let bytes = png(&vec![0; (w * h) as usize], w, h, ExtendedColorType::L8);
        let e = decode_image(&bytes, "wide.png", None, &BUDGET).unwrap_err();
        assert_eq!(
            e.kind,
            TextureErrorKind::BadSize {
                width: w,
                height: h,
                max: 16384
            }
        );
        assert!(e.to_string().starts_with("wide.png: "), "{e}");
    }
    // 16384×1 is fine.
    let bytes = png(&[7; 16384], 16384, 1, ExtendedColorType::L8);
    assert_eq!(decode(&bytes).width(), 16384);

    // Budget: 64×64 RGBA8 = 16384 bytes.
    let bytes = png(&[1; 64 * 64], 64, 64, ExtendedColorType::L8);
    let tight = DecodeLimits { max_bytes: 16383 };
    let e = decode_image(&bytes, "b", None, &tight).unwrap_err();
    assert!(
        matches!(e.kind, TextureErrorKind::OverBudget { bytes: 16384, .. }),
        "{e}"
    );
    assert!(decode_image(&bytes, "b", None, &DecodeLimits { max_bytes: 16384 }).is_ok());

    // The check comes before decoding: a header that claims 16000×16000
    // (1 GB of texels) over a few bytes of data is refused by its size,
    // not by running out of data.
    let mut lie = png(&[0; 4], 2, 2, ExtendedColorType::L8);
    set_png_size(&mut lie, 16000, 16000);
    let e = decode_image(&lie, "lie.png", None, &DecodeLimits { max_bytes: 1 << 20 }).unwrap_err();
    assert!(matches!(e.kind, TextureErrorKind::OverBudget { .. }), "{e}");
}

/// Rewrites a PNG's IHDR size (and its CRC).
fn set_png_size(png: &mut [u8], w: u32, h: u32) {
    png[16..20].copy_from_slice(&w.to_be_bytes());
    png[20..24].copy_from_slice(&h.to_be_bytes());
    let crc = crc32(&png[12..29]);
    png[29..33].copy_from_slice(&crc.to_be_bytes());
}

fn crc32(data: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in data {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

#[test]
fn ktx2_and_unknown_formats_are_refused_by_name() {
    let mut ktx = vec![
        0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A,
    ];
    ktx.extend([0u8; 100]);
    let e = decode_image(&ktx, "images[2]", Some("image/ktx2"), &BUDGET).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("KHR_texture_basisu") && msg.contains("ETC1S"),
        "{msg}"
    );
    assert!(matches!(e.kind, TextureErrorKind::Unsupported(_)));
    // Declared KTX2 over PNG bytes: still refused by name.
    let p = png(&[0], 1, 1, ExtendedColorType::L8);
    let e = decode_image(&p, "x", Some("image/ktx2"), &BUDGET).unwrap_err();
    assert!(e.to_string().contains("KHR_texture_basisu"));

    let e = decode_image(b"GIF89a\x01\x00\x01\x00", "g", None, &BUDGET).unwrap_err();
    assert!(e.to_string().contains("Gif") && e.to_string().contains("PNG, JPEG and WebP"));
    let e = decode_image(&[], "empty", Some("image/png"), &BUDGET).unwrap_err();
    assert!(e.to_string().contains("empty image data"), "{e}");
}

#[test]
fn a_mime_type_that_disagrees_is_a_warning_and_the_bytes_win() {
    let p = png(&[5], 1, 1, ExtendedColorType::L8);
    let d = decode_image(&p, "images[0]", Some("image/jpeg"), &BUDGET).unwrap();
    assert_eq!(d.format, ImageKind::Png);
    let w = d.warning.expect("a warning");
    assert!(w.contains("image/jpeg") && w.contains("PNG"), "{w}");
    assert!(
        decode_image(&p, "i", Some("image/png"), &BUDGET)
            .unwrap()
            .warning
            .is_none()
    );
}

/// A tiny deterministic generator (xorshift64*).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

fn all_texels(t: &Texture) -> Vec<Vec4> {
    (0..t.height())
        .flat_map(|j| (0..t.width()).map(move |i| (i, j)))
        .map(|(i, j)| t.texel(i, j, ColorSpace::Linear).unwrap())
        .collect()
}

#[test]
fn truncations_and_bit_flips_error_or_decode_but_never_panic() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let noise: Vec<u8> = (0..16 * 16 * 4).map(|_| rng.next() as u8).collect();
    let rgb: Vec<u8> = noise
        .iter()
        .enumerate()
        .filter(|(k, _)| k % 4 != 3)
        .map(|(_, &v)| v)
        .collect();
    let files = [
        ("png", png(&noise, 16, 16, ExtendedColorType::Rgba8)),
        ("jpeg", jpeg(&rgb, 16, 16, ExtendedColorType::Rgb8)),
        ("webp", webp_lossless(&noise, 16, 16)),
        ("cmyk.jpg", fixture("cmyk.jpg")),
        ("progressive.jpg", fixture("progressive.jpg")),
        ("lossy_alpha.webp", fixture("lossy_alpha.webp")),
        ("palette.png", fixture("palette.png")),
    ];
    let limits = DecodeLimits { max_bytes: 1 << 24 };
    for (name, bytes) in &files {
        let full = all_texels(&decode(bytes));
        // Every truncation: an error, or (where only trailing metadata was
        // cut) exactly the full image's texels.
        for len in 0..bytes.len() {
            match decode_image(&bytes[..len], name, None, &limits) {
                Err(e) => assert!(e.to_string().starts_with(name), "{e}"),
                Ok(d) => assert_eq!(
                    all_texels(&d.texture),
                    full,
                    "{name} cut to {len} of {} bytes decoded to different texels",
                    bytes.len()
                ),
            }
        }
        // Random bit flips (1–4 per file): any outcome but a panic.
        for _ in 0..300 {
            let mut b = bytes.clone();
            for _ in 0..1 + rng.below(4) {
                let k = rng.below(b.len());
                b[k] ^= 1 << rng.below(8);
            }
            if let Ok(d) = decode_image(&b, name, None, &limits) {
                assert!(d.texture.width() <= 16384 && d.texture.heap_bytes() <= 1 << 24);
            }
        }
    }
}
