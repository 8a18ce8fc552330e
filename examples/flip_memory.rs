//! Peak memory and time of one LDR-FLIP comparison (glint::flip), the
//! figure behind `glint::flip::BYTES_PER_PIXEL`.
//!
//! ```text
//! cargo run --release --example flip_memory -- [--size 2048]
//! ```
//!
//! Two size×size images (a gradient, and it with ±2.5 % noise) are made and
//! encoded to 8 bits first; then the peak resident memory (VmHWM of
//! /proc/self/status, Linux) is read before and after `flip_rgb8`, and the
//! growth is printed per pixel with the time and the FLIP mean.

use std::time::Instant;

fn vm_hwm_kib() -> u64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or(0)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut size = 2048u32;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--size" => size = args.next().ok_or("--size N")?.parse()?,
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    let n = size as usize * size as usize;
    let mut reference = Vec::with_capacity(n * 3);
    let mut test = Vec::with_capacity(n * 3);
    let mut state = 0x1234_5678_u32;
    for y in 0..size {
        for x in 0..size {
            for c in 0..3u32 {
                let v = 0.2 + 0.6 * (x + y + c * size / 3) as f32 / (2 * size) as f32;
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                let noise = (state as f32 / u32::MAX as f32 * 2.0 - 1.0) * 0.025;
                reference.push(glint::film::Image::encode(v, true));
                test.push(glint::film::Image::encode(v * (1.0 + noise), true));
            }
        }
    }
    let before = vm_hwm_kib();
    let start = Instant::now();
    let f = glint::flip::flip_rgb8(&reference, &test, size, size, 67.0, false)?;
    let ms = start.elapsed().as_secs_f64() * 1e3;
    let after = vm_hwm_kib();
    let per_pixel = (after.saturating_sub(before)) as f64 * 1024.0 / n as f64;
    println!(
        "flip {size}×{size}: {ms:.0} ms, peak memory +{} MiB = {per_pixel:.1} bytes/pixel, mean {:.4}",
        (after - before) / 1024,
        f.mean
    );
    Ok(())
}
