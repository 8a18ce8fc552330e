//! A mutation fuzzer (stable Rust) for the inputs of `merge` and
//! `compare`: EXR and PNG files as glint writes them (whole images, tiles
//! with every AOV, region PNGs with their chunk), mutated (bit flips,
//! boundary values over 32-bit words, cuts, splices) and read back by
//! `image_io::read_header`, `image_io::read`, `tiles::plan` (with the good
//! tiles beside the bad one) and `compare::compare`. Nothing may panic;
//! sizes the header declares are refused before they are allocated (the
//! run holds `GLINT_MAX_MEMORY` to 256 MiB, so a header that slips past
//! the checks fails the memory check instead of allocating gigabytes).
//!
//! The suite runs a bounded pass; the long run:
//! `GLINT_FUZZ_SECONDS=600 cargo test --release --test fuzz_images -- --ignored --nocapture`

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use glint::Vec3;
use glint::film::{Aovs, Image, Region};
use glint::image_io::{self, AovSet, WriteOptions};
use glint::tiles::{self, TileHeader};

#[path = "common/rng.rs"]
mod rng;
use rng::Rng;

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-images");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn image(w: u32, h: u32, region: Region, aovs: bool) -> Image {
    let mut img = Image::new(w, h, region, Vec3::ZERO, aovs);
    for (k, p) in img.rgb.iter_mut().enumerate() {
        *p = Vec3::new(k as f32 * 0.01, 0.5, 1.0 - k as f32 * 0.003);
    }
    for (k, t) in img.triangle.iter_mut().enumerate() {
        *t = (k / 3) as u32;
    }
    if let Some(a) = img.aovs.as_mut() {
        *a = Aovs {
            depth: (0..a.depth.len()).map(|k| k as f32).collect(),
            normal: vec![Vec3::Y; a.normal.len()],
            albedo: vec![Vec3::splat(0.8); a.albedo.len()],
        };
    }
    img
}

/// (file name, bytes) of the seeds, and the good tiles of one 12×9 render.
fn seeds() -> (Vec<(String, Vec<u8>)>, Vec<PathBuf>) {
    let d = dir();
    let meta = vec![
        ("scene".to_string(), "s.toml".to_string()),
        ("spp".to_string(), "1".to_string()),
    ];
    let all = AovSet {
        depth: true,
        normal: true,
        albedo: true,
        triangle: true,
    };
    let mut files = Vec::new();
    let mut good = Vec::new();
    for (k, (y0, y1)) in [(0u32, 3u32), (3, 6), (6, 9)].into_iter().enumerate() {
        let r = Region {
            x0: 0,
            x1: 12,
            y0,
            y1,
        };
        for ext in ["exr", "png"] {
            let p = d.join(format!("seed-tile{k}.{ext}"));
            let aovs = if ext == "exr" { all } else { AovSet::default() };
            let mut m = meta.clone();
            m.push(("tile".into(), format!("{k}/3")));
            image_io::write(
                &p,
                &image(12, 9, r, ext == "exr"),
                &WriteOptions {
                    srgb: false,
                    aovs,
                    metadata: m,
                },
            )
            .unwrap();
            if ext == "exr" && k > 0 {
                good.push(p.clone());
            }
            files.push(p);
        }
    }
    for ext in ["exr", "png"] {
        let p = d.join(format!("seed-whole.{ext}"));
        image_io::write(
            &p,
            &image(7, 5, Region::full(7, 5), false),
            &WriteOptions::default(),
        )
        .unwrap();
        files.push(p);
    }
    let seeds = files
        .iter()
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(p).unwrap(),
            )
        })
        .collect();
    (seeds, good)
}

fn mutate(rng: &mut Rng, input: &[u8], other: &[u8]) -> Vec<u8> {
    const WORDS: &[u32] = &[
        0,
        1,
        2,
        0x7fff_ffff,
        0x8000_0000,
        0xffff_ffff,
        65535,
        65536,
        65537,
        1 << 28,
        16384,
    ];
    let mut v = input.to_vec();
    for _ in 0..1 + rng.below(4) {
        if v.is_empty() {
            break;
        }
        match rng.below(6) {
            0 => {
                let i = rng.below(v.len());
                v[i] ^= 1 << rng.below(8);
            }
            1 | 2 => {
                // A boundary value over a 32-bit word, big or little endian
                // (EXR is little endian, PNG big endian).
                let w = WORDS[rng.below(WORDS.len())];
                let bytes = if rng.below(2) == 0 {
                    w.to_le_bytes()
                } else {
                    w.to_be_bytes()
                };
                let i = rng.below(v.len().saturating_sub(3).max(1));
                for (k, b) in bytes.iter().enumerate() {
                    if let Some(x) = v.get_mut(i + k) {
                        *x = *b;
                    }
                }
            }
            3 => v.truncate(rng.below(v.len())),
            4 => {
                let at = rng.below(v.len());
                let from = rng.below(other.len());
                let n = rng.below(64).min(other.len() - from);
                v.splice(at..at, other[from..from + n].iter().copied());
            }
            _ => {
                let i = rng.below(v.len());
                v[i] = rng.next() as u8;
            }
        }
    }
    v
}

/// Reads one mutated file every way merge and compare do; true when it
/// read. Panics propagate to the caller's catch_unwind.
fn exercise(path: &Path, good: &[PathBuf]) -> bool {
    let Ok(header) = image_io::read_header(path) else {
        return false;
    };
    let mut headers = vec![TileHeader {
        path: path.to_path_buf(),
        header,
    }];
    for g in good {
        headers.push(TileHeader {
            path: g.clone(),
            header: image_io::read_header(g).unwrap(),
        });
    }
    let _ = tiles::plan(&headers);
    let Ok(read) = image_io::read(path) else {
        return false;
    };
    let same = image(
        read.image.width,
        read.image.height,
        read.image.region,
        false,
    );
    let _ = glint::compare::compare(&read.image, &same, 1e-3, true);
    let _ = glint::compare::diff_image(&read.image, &same, 1e-3);
    true
}

fn run(budget: Duration, max_inputs: usize, seed: u64) -> (usize, usize) {
    let (seeds, good) = seeds();
    let d = dir();
    let mut rng = Rng(seed);
    let start = Instant::now();
    let (mut inputs, mut read) = (0, 0);
    while inputs < max_inputs && start.elapsed() < budget {
        let (name, base) = &seeds[rng.below(seeds.len())];
        let other = &seeds[rng.below(seeds.len())].1;
        let bytes = mutate(&mut rng, base, other);
        let ext = Path::new(name)
            .extension()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let path = d.join(format!("input.{ext}"));
        std::fs::write(&path, &bytes).unwrap();
        inputs += 1;
        match catch_unwind(AssertUnwindSafe(|| exercise(&path, &good))) {
            Ok(true) => read += 1,
            Ok(false) => {}
            Err(_) => {
                let keep = d.join(format!("crash-{seed}-{inputs}.{ext}"));
                std::fs::write(&keep, &bytes).unwrap();
                panic!(
                    "reading panicked on input {inputs} (seed {seed}), kept as {}",
                    keep.display()
                );
            }
        }
    }
    (inputs, read)
}

fn limit_memory() {
    // SAFETY: set before any other thread of this test binary reads the
    // environment (the binary's tests run one after the other here: the
    // bounded one, or the ignored long one alone).
    unsafe { std::env::set_var("GLINT_MAX_MEMORY", "256M") };
}

#[test]
fn merge_and_compare_inputs_survive_mutation() {
    limit_memory();
    let (inputs, read) = run(Duration::from_secs(15), 20_000, 7);
    eprintln!("fuzz: {inputs} EXR and PNG inputs, {read} read");
    assert!(
        inputs >= 500,
        "the bounded run is too short ({inputs} inputs)"
    );
    assert!(read > 20, "mutations keep some images readable ({read})");
}

/// `GLINT_FUZZ_SECONDS=600 cargo test --release --test fuzz_images -- --ignored --nocapture`
#[test]
#[ignore]
fn images_long_fuzz() {
    limit_memory();
    let secs = std::env::var("GLINT_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(120);
    let seed = std::env::var("GLINT_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(11);
    let (inputs, read) = run(Duration::from_secs(secs), usize::MAX, seed);
    eprintln!("fuzz: {inputs} inputs, {read} read");
}
