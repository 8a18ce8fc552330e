//! glint::flip (LDR-FLIP by nv-flip) against answers known without it:
//! - identical images give 0;
//! - on flat colour fields FLIP's spatial filters and feature terms do
//!   nothing, so its error is the colour term alone, which an f64 copy of
//!   the paper's colour pipeline (sRGB decode, CIELAB, Hunt, HyAB, the 0.7
//!   power and the (0.4, 0.95) remapping) gives by hand here; pure green vs
//!   pure blue is 1 by FLIP's definition;
//! - noise of ±2.5 % gives a mean in the band measured when nv-flip was
//!   tried (0.0218 in ../shared/notes/crate-facts-2.md), and more noise more;
//! - the two display encodings give the same answer on the same bytes;
//! - bad sizes are errors, not nv-flip's panics.

use glint::Vec3;
use glint::film::{Image, Region};
use glint::flip::{self, Encoding, FlipOptions};
use glint::image_io::{self, WriteOptions};

fn image(w: u32, h: u32, f: impl Fn(u32, u32) -> Vec3) -> Image {
    let mut img = Image::new(w, h, Region::full(w, h), Vec3::ZERO, false);
    for y in 0..h {
        for x in 0..w {
            img.rgb[(y * w + x) as usize] = f(x, y);
        }
    }
    img
}

/// A smooth test image: a colour gradient with a soft disc.
fn smooth(x: u32, y: u32, w: u32, h: u32) -> Vec3 {
    let (u, v) = (x as f32 / w as f32, y as f32 / h as f32);
    let d = ((u - 0.5).powi(2) + (v - 0.5).powi(2)).sqrt();
    let disc = (1.0 - d * 3.0).clamp(0.0, 1.0);
    Vec3::new(0.2 + 0.5 * u, 0.3 + 0.4 * v, 0.25) + Vec3::splat(0.3 * disc)
}

/// A deterministic value in [-1, 1] per pixel and channel.
fn hash(x: u32, y: u32, c: u32) -> f32 {
    let mut h =
        x.wrapping_mul(0x9E37_79B9) ^ y.wrapping_mul(0x85EB_CA6B) ^ c.wrapping_mul(0xC2B2_AE35);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7FEB_352D);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846C_A68B);
    h ^= h >> 16;
    (h as f64 / u32::MAX as f64 * 2.0 - 1.0) as f32
}

fn noisy(amount: f32, w: u32, h: u32) -> Image {
    image(w, h, |x, y| {
        let c = smooth(x, y, w, h);
        Vec3::new(
            c.x * (1.0 + amount * hash(x, y, 0)),
            c.y * (1.0 + amount * hash(x, y, 1)),
            c.z * (1.0 + amount * hash(x, y, 2)),
        )
    })
}

// ---- FLIP's colour pipeline on a flat field, by hand in f64 ----

fn srgb_decode(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear sRGB (D65) to XYZ.
const M: [[f64; 3]; 3] = [
    [0.412_456_4, 0.357_576_1, 0.180_437_5],
    [0.212_672_9, 0.715_152_2, 0.072_175_0],
    [0.019_333_9, 0.119_192_0, 0.950_304_1],
];

fn xyz(rgb: [f64; 3]) -> [f64; 3] {
    M.map(|row| row[0] * rgb[0] + row[1] * rgb[1] + row[2] * rgb[2])
}

/// CIELAB against the white of linear RGB (1, 1, 1), then the Hunt
/// adjustment a, b -> 0.01·L·a, 0.01·L·b.
fn lab_hunt(rgb: [f64; 3]) -> [f64; 3] {
    let white = xyz([1.0; 3]);
    let p = xyz(rgb);
    let d = 6.0_f64 / 29.0;
    let f = |t: f64| {
        if t > d * d * d {
            t.cbrt()
        } else {
            t / (3.0 * d * d) + 4.0 / 29.0
        }
    };
    let (fx, fy, fz) = (f(p[0] / white[0]), f(p[1] / white[1]), f(p[2] / white[2]));
    let l = 116.0 * fy - 16.0;
    let (a, b) = (500.0 * (fx - fy), 200.0 * (fy - fz));
    [l, 0.01 * l * a, 0.01 * l * b]
}

fn hyab(p: [f64; 3], q: [f64; 3]) -> f64 {
    (p[0] - q[0]).abs() + (p[1] - q[1]).hypot(p[2] - q[2])
}

/// FLIP of two flat fields given as 8-bit sRGB code values.
fn flat_field_flip(a: [u8; 3], b: [u8; 3]) -> f64 {
    let lin = |c: [u8; 3]| c.map(|v| srgb_decode(v as f64 / 255.0));
    let (qc, pc, pt) = (0.7, 0.4, 0.95);
    let cmax = hyab(lab_hunt([0.0, 1.0, 0.0]), lab_hunt([0.0, 0.0, 1.0])).powf(qc);
    let e = hyab(lab_hunt(lin(a)), lab_hunt(lin(b))).powf(qc);
    if e < pc * cmax {
        e * pt / (pc * cmax)
    } else {
        pt + (e - pc * cmax) / (cmax - pc * cmax) * (1.0 - pt)
    }
}

fn flat(w: u32, h: u32, code: [u8; 3]) -> Vec<u8> {
    code.iter()
        .copied()
        .cycle()
        .take((w * h * 3) as usize)
        .collect()
}

#[test]
fn identical_images_give_zero() {
    let a = noisy(0.05, 96, 64);
    let f = flip::flip(&a, &a.clone(), &FlipOptions::default()).unwrap();
    assert_eq!((f.mean, f.max, f.median), (0.0, 0.0, 0.0), "{f:?}");
    assert_eq!(f.weighted_quartiles, [0.0; 3]);
    assert!(
        f.report()
            .starts_with("  FLIP        mean 0.0000, median 0.0000, max 0.0000;"),
        "{}",
        f.report()
    );
}

#[test]
fn flat_fields_give_the_colour_term_computed_by_hand() {
    let pairs: [([u8; 3], [u8; 3]); 6] = [
        ([0, 255, 0], [0, 0, 255]),         // FLIP's unit: exactly 1
        ([0, 0, 0], [255, 255, 255]),       // black vs white
        ([128, 128, 128], [140, 140, 140]), // a grey step
        ([200, 60, 40], [210, 80, 40]),     // a red shifted towards orange
        ([30, 40, 50], [31, 40, 50]),       // one code value
        ([90, 160, 210], [60, 200, 120]),   // unrelated colours
    ];
    let (w, h) = (24, 20);
    for (a, b) in pairs {
        let f = flip::flip_rgb8(&flat(w, h, a), &flat(w, h, b), w, h, 67.0, true).unwrap();
        let want = flat_field_flip(a, b);
        assert!(
            (f.mean - want).abs() < 1e-3
                && (f.max - want).abs() < 1e-3
                && (f.min - want).abs() < 1e-3,
            "{a:?} vs {b:?}: FLIP mean {} (min {}, max {}), by hand {want}",
            f.mean,
            f.min,
            f.max
        );
        assert!(
            f.error
                .as_ref()
                .unwrap()
                .iter()
                .all(|&e| (e as f64 - want).abs() < 1e-3)
        );
    }
    assert!((flat_field_flip([0, 255, 0], [0, 0, 255]) - 1.0).abs() < 1e-12);
}

#[test]
fn noise_gives_a_mean_in_the_measured_band_and_more_noise_more() {
    let (w, h) = (256, 256);
    let reference = noisy(0.0, w, h);
    let mean = |amount: f32| {
        flip::flip(&reference, &noisy(amount, w, h), &FlipOptions::default())
            .unwrap()
            .mean
    };
    let (m1, m2, m5) = (mean(0.01), mean(0.025), mean(0.05));
    assert!((0.01..0.04).contains(&m2), "±2.5 % noise: mean {m2}");
    assert!(
        m1 < m2 && m2 < m5,
        "means {m1} {m2} {m5} do not grow with the noise"
    );
}

#[test]
fn plain_and_srgb_encodings_agree_on_the_same_bytes() {
    let (w, h) = (40, 30);
    let code = |x: u32, y: u32, c: u32| ((x * 5 + y * 3 + c * 70) % 256) as u8;
    // Plain: the value is the code value; sRGB: the linear value whose sRGB
    // encoding is that code value.
    let plain = |shift: u32| {
        image(w, h, |x, y| {
            Vec3::from_array([0, 1, 2].map(|c| code(x + shift, y, c) as f32 / 255.0))
        })
    };
    let linear = |shift: u32| {
        image(w, h, |x, y| {
            Vec3::from_array(
                [0, 1, 2].map(|c| srgb_decode(code(x + shift, y, c) as f64 / 255.0) as f32),
            )
        })
    };
    assert_eq!(plain(0).to_rgb8(false), linear(0).to_rgb8(true));
    let opts = |e| FlipOptions {
        reference: e,
        test: e,
        ..FlipOptions::default()
    };
    let p = flip::flip(&plain(0), &plain(3), &opts(Encoding::Plain)).unwrap();
    let s = flip::flip(&linear(0), &linear(3), &opts(Encoding::Srgb)).unwrap();
    assert!(p.mean > 0.01, "{p:?}");
    assert_eq!((p.mean, p.max, p.median), (s.mean, s.max, s.median));
    // The wrong encoding for a PNG's bytes is a different answer.
    let wrong = flip::flip(&plain(0), &plain(3), &opts(Encoding::Srgb)).unwrap();
    assert_ne!(wrong.mean, p.mean);
    assert_eq!(Encoding::for_file("a/b.PNG".as_ref()), Encoding::Plain);
    assert_eq!(Encoding::for_file("b.exr".as_ref()), Encoding::Srgb);
}

#[test]
fn error_image_is_the_magma_map_and_writes_as_png() {
    let (w, h) = (32, 24);
    let a = noisy(0.0, w, h);
    // A bright square in the test image: errors there, none far away.
    let b = image(w, h, |x, y| {
        if (8..16).contains(&x) && (8..16).contains(&y) {
            Vec3::ONE
        } else {
            a.pixel(x, y)
        }
    });
    let opts = FlipOptions {
        error_map: true,
        ..FlipOptions::default()
    };
    let f = flip::flip(&a, &b, &opts).unwrap();
    let err = f.error.as_ref().unwrap();
    assert_eq!(err.len(), (w * h) as usize);
    assert!(err[(12 * w + 12) as usize] > 0.5 && err[(23 * w + 31) as usize] == 0.0);
    let img = f.error_image().unwrap();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let png = dir.join("flip-error.png");
    image_io::write(&png, &img, &WriteOptions::default()).unwrap();
    let back = image_io::read(&png).unwrap().image.to_rgb8(false);
    assert_eq!(back, img.to_rgb8(false));
    // Error 0 is magma's darkest colour, the square's large errors bright.
    let at = |x: u32, y: u32| &back[((y * w + x) * 3) as usize..][..3];
    let zero = at(31, 23);
    assert!(zero.iter().map(|&c| c as u32).sum::<u32>() < 20, "{zero:?}");
    assert!(
        at(12, 12).iter().map(|&c| c as u32).sum::<u32>() > 300,
        "{:?}",
        at(12, 12)
    );
    assert!(
        flip::flip(&a, &b, &FlipOptions::default())
            .unwrap()
            .error_image()
            .is_none()
    );
}

#[test]
fn bad_sizes_are_errors_not_panics() {
    let a = noisy(0.0, 10, 10);
    let b = noisy(0.0, 10, 11);
    let e = flip::flip(&a, &b, &FlipOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("differ in size") && e.contains("10×10") && e.contains("10×11"),
        "{e}"
    );
    // Same image size, different regions.
    let mut c = Image::new(
        10,
        10,
        Region {
            x0: 0,
            x1: 10,
            y0: 0,
            y1: 5,
        },
        Vec3::ZERO,
        false,
    );
    let e = flip::flip(&a, &c, &FlipOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("differ in size"), "{e}");
    // A region that does not hold its pixels.
    c.rgb.pop();
    let e = flip::flip(&c, &c.clone(), &FlipOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("does not hold"), "{e}");
    // Over the limit: refused from the size alone (no buffer is passed).
    let e = flip::flip_rgb8(&[], &[], 5000, 5000, 67.0, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("over the limit"), "{e}");
    let e = flip::flip_rgb8(&[], &[], 0, 7, 67.0, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("nothing to compare"), "{e}");
    let e = flip::flip_rgb8(&[0; 12], &[0; 9], 2, 2, 67.0, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("needs 12 bytes"), "{e}");
    let e = flip::flip_rgb8(&[0; 12], &[0; 12], 2, 2, 0.0, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("pixels per degree"), "{e}");
    // The smallest image works.
    let one = flip::flip_rgb8(&[10, 20, 30], &[10, 20, 30], 1, 1, 67.0, false).unwrap();
    assert_eq!(one.mean, 0.0);
}
