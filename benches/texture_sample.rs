//! Texture lookups per second on a 2048² RGBA8 texture (`cargo bench
//! --bench texture_sample`): bilinear (sRGB and linear decode), NEAREST,
//! and trilinear at λ ≈ 1.5 (two levels), over 4096 lookups per
//! iteration in two access patterns: `coherent` (a 64×64 pixel tile,
//! about two texels per pixel step, as a render walks a surface) and
//! `random` (uniform UVs over the whole texture: every lookup a cache miss).
//! Criterion's throughput is lookups per second. The mip chain is built
//! before timing (its build time is measured separately, once per run).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec2;
use glint::texture::{ColorSpace, Filter, Lookup, MagFilter, Sampler, Texture};
use std::hint::black_box;
use std::time::{Duration, Instant};

const SIDE: u32 = 2048;
const LANES: usize = 4096;

fn texture() -> Texture {
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let rgba: Vec<u8> = (0..SIDE as usize * SIDE as usize * 4)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state as u8
        })
        .collect();
    Texture::from_rgba8("bench", SIDE, SIDE, rgba).expect("valid size")
}

/// (uv, (∂uv/∂x, ∂uv/∂y)) per lookup.
fn patterns() -> Vec<(&'static str, Vec<Vec2>, (Vec2, Vec2))> {
    // λ = log2(ρ) with ρ = 2√2 texels per pixel ≈ 1.5: levels 1 and 2.
    let step = 2.0 / SIDE as f32;
    let duv = (Vec2::new(step, step), Vec2::new(-step, step));
    let coherent = (0..LANES)
        .map(|k| Vec2::new(0.3 + (k % 64) as f32 * step, 0.4 + (k / 64) as f32 * step))
        .collect();
    let mut s = 12345u32;
    let mut next = || {
        s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (s >> 8) as f32 / (1u32 << 24) as f32
    };
    let random = (0..LANES).map(|_| Vec2::new(next(), next())).collect();
    vec![("coherent", coherent, duv), ("random", random, duv)]
}

fn lookups(c: &mut Criterion) {
    let tex = texture();
    let start = Instant::now();
    tex.build_mips(ColorSpace::Srgb);
    eprintln!(
        "mip chain of {SIDE}² (sRGB, {} levels, {} bytes): built in {:.1} ms",
        tex.level_count(),
        tex.mip_chain_bytes(),
        start.elapsed().as_secs_f64() * 1e3
    );
    let modes = [
        (
            "bilinear_srgb",
            ColorSpace::Srgb,
            MagFilter::Linear,
            Filter::Bilinear,
        ),
        (
            "bilinear_linear",
            ColorSpace::Linear,
            MagFilter::Linear,
            Filter::Bilinear,
        ),
        (
            "nearest",
            ColorSpace::Srgb,
            MagFilter::Nearest,
            Filter::Bilinear,
        ),
        (
            "trilinear_srgb",
            ColorSpace::Srgb,
            MagFilter::Linear,
            Filter::Mipmapped,
        ),
    ];
    for (pattern, uvs, duv) in patterns() {
        let mut group = c.benchmark_group(format!("texture_sample/{pattern}"));
        group.throughput(Throughput::Elements(LANES as u64));
        for (name, space, mag, filter) in modes {
            let lookup = Lookup {
                space,
                sampler: Sampler {
                    mag_filter: mag,
                    ..Sampler::default()
                },
                filter,
            };
            group.bench_function(name, |b| {
                b.iter(|| {
                    let mut sum = glam::Vec4::ZERO;
                    for &uv in &uvs {
                        sum += tex.sample(black_box(uv), Some(duv), &lookup);
                    }
                    sum
                })
            });
        }
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .configure_from_args();
    targets = lookups
}
criterion_main!(benches);
