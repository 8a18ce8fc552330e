//! The tests' image assertion ([`common::assert_images_close`]) can fail,
//! and when it does it leaves actual, expected and difference images under
//! `out/test-failures/<name>/`; when it passes it leaves nothing.

mod common;

use std::panic::catch_unwind;

use common::{Agreement, assert_images_close, failure_dir};
use glint::film::{Image, Region};
use glint::image_io;
use glint::prelude::*;

/// An 8×6 image of grey, triangle 1 on the left half and 2 on the right.
fn grey() -> Image {
    let mut img = Image::new(8, 6, Region::full(8, 6), Vec3::splat(0.5), false);
    for y in 0..6 {
        for x in 0..8 {
            let i = img.index(x, y);
            img.triangle[i] = if x < 4 { 1 } else { 2 };
        }
    }
    img
}

fn fails(name: &str, a: &Image, b: &Image, agreement: Agreement) -> String {
    let err = catch_unwind(|| {
        assert_images_close(name, a, b, agreement);
    })
    .expect_err("the assertion must fail");
    err.downcast_ref::<String>().cloned().unwrap_or_default()
}

#[test]
fn a_differing_pair_leaves_actual_expected_and_difference_images() {
    let name = "image_assertions/differing";
    let a = grey();
    let mut b = grey();
    let at = b.index(1, 2);
    b.rgb[at] = Vec3::new(0.9, 0.5, 0.5);
    let why = fails(name, &a, &b, Agreement::Everywhere(1e-3));
    assert!(why.contains("max abs 4.000e-1 at (1, 2)"), "{why}");
    let dir = failure_dir(name);
    assert!(why.contains(&dir.display().to_string()), "{why}");
    for f in [
        "actual.exr",
        "actual.png",
        "expected.exr",
        "expected.png",
        "diff.png",
    ] {
        assert!(dir.join(f).is_file(), "{f} was not written");
    }
    // The files hold the images: actual and expected as given, the
    // difference lit at the one differing pixel only.
    let actual = image_io::read(&dir.join("actual.exr")).unwrap().image;
    assert_eq!((&actual.rgb, &actual.triangle), (&a.rgb, &a.triangle));
    let expected = image_io::read(&dir.join("expected.exr")).unwrap().image;
    assert_eq!(expected.rgb, b.rgb);
    let diff = image_io::read(&dir.join("diff.png")).unwrap().image;
    for (i, c) in diff.rgb.iter().enumerate() {
        assert_eq!(*c != Vec3::ZERO, i == at, "diff pixel {i}: {c}");
    }
    // The same pair passes a looser bound, and the passing check clears
    // the failure's files.
    assert_images_close(name, &a, &b, Agreement::Everywhere(0.5));
    assert!(!dir.exists(), "a passing check leaves no files");
}

#[test]
fn identical_means_every_bit_and_interior_follows_the_comparison_rule() {
    let a = grey();
    assert_images_close(
        "image_assertions/same",
        &a,
        &a.clone(),
        Agreement::Identical,
    );
    let mut b = grey();
    let at = b.index(6, 3);
    b.rgb[at].x = f32::from_bits(b.rgb[at].x.to_bits() + 1);
    let why = fails("image_assertions/one-ulp", &a, &b, Agreement::Identical);
    assert!(why.contains("the images differ"), "{why}");
    // (The deliberate failures' images are not evidence of anything.)
    std::fs::remove_dir_all(failure_dir("image_assertions/one-ulp")).unwrap();
    // A triangle that differs off an edge fails the comparison rule even
    // with equal colours; a colour difference on an edge does not.
    let rule = Agreement::Interior {
        tolerance: 1e-4,
        max_share: 0.5,
    };
    let mut c = grey();
    for y in 2..5 {
        for x in 5..8 {
            let i = c.index(x, y);
            c.triangle[i] = 1;
        }
    }
    let why = fails("image_assertions/off-edge", &a, &c, rule);
    assert!(why.contains("away from any edge"), "{why}");
    std::fs::remove_dir_all(failure_dir("image_assertions/off-edge")).unwrap();
    let mut e = grey();
    let i = e.index(4, 3);
    e.rgb[i] = Vec3::ONE;
    assert_images_close("image_assertions/edge", &a, &e, rule);
}
