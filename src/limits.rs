//! The named limits: sizes and counts glint refuses before it allocates,
//! the memory estimate of a render (triangles and image buffers), the
//! memory available (including the process's address-space limit) and the
//! cost estimate of a render. A leaf: it imports nothing of the crate.
//! docs/conventions.md ("Limits") and the README's limits table list them
//! for users.

/// Largest image side in pixels (scene files: `width`, `height` in
/// 1..=65536).
pub const MAX_SIDE: u32 = 1 << 16;

/// Largest image glint renders: 2^28 pixels (16384 × 16384), checked
/// before anything is allocated.
pub const MAX_PIXELS: u64 = 1 << 28;

/// Largest `spp` accepted.
pub const MAX_SPP: u32 = 1 << 16;

/// Largest `samples` of an area light.
pub const MAX_LIGHT_SAMPLES: u32 = 1 << 16;

/// Largest scene glint renders: 2^25 (33.5M) triangles, about 11 GB at
/// the peak of the BVH build, checked before the geometry is prepared
/// (and scenes that would not fit the memory available are refused too).
/// Also the cap on a glTF model's instanced triangles and vertices and on
/// the triangles a scene file's primitives may generate.
pub const MAX_SCENE_TRIANGLES: usize = 1 << 25;

/// Most triangles the rasterizer's visibility-buffer ids can name: 2^29
/// (its set-up chunks of 8192 triangles times 2^16 prims per chunk; the
/// raster backend checks the two agree). Above [`MAX_SCENE_TRIANGLES`],
/// so a scene glint accepts always fits.
pub const MAX_RASTER_TRIANGLES: usize = 1 << 29;

/// Peak memory of a render per triangle, in bytes, for the memory check
/// before anything is built: measured 310 (a 10M-triangle scene peaked at
/// 3.1 GB, during the BVH build; the BVH and geometry then hold 107).
pub const PEAK_BYTES_PER_TRIANGLE: u64 = 320;

/// Most `[[objects]]` of a scene file (each is a mesh or a glTF model).
pub const MAX_OBJECTS: usize = 1 << 16;

/// Most meshes in one scene, glTF primitives and their instances included
/// (each costs a transform and bookkeeping whatever its size).
pub const MAX_MESHES: usize = 1 << 20;

/// Most lights in one scene.
pub const MAX_LIGHTS: usize = 1 << 16;

/// Largest magnitude of a light intensity, the ambient intensity or the
/// background, per channel: far above any physical unit glint is given
/// (a glTF sun is 1e5 lux), far enough below f32's 3.4e38 that sums and
/// products of intensities, reflectivities and attenuation stay finite.
pub const MAX_INTENSITY: f32 = 1e15;

/// Largest magnitude of a reflectivity `ka`, `kd`, `ks` (a value outside
/// [0, 1] is only a warning; one past this is refused).
pub const MAX_COEFFICIENT: f32 = 1e6;

/// A light with attenuation 1 / (c + l·d + q·d²) and a constant term
/// c > 0 is at most 1/c times as bright as its intensity: that peak, too,
/// must stay within [`MAX_INTENSITY`] (with c = 0 the factor grows without
/// bound only at the light itself; the final image check catches that).
/// So with at most [`MAX_LIGHTS`] lights and reflectivities within
/// [`MAX_COEFFICIENT`], a pixel stays below 1.4e26, far from f32's limit.
pub fn peak_intensity(intensity: f32, constant: Option<f32>) -> f32 {
    match constant {
        Some(c) if c > 0.0 => intensity.abs() / c,
        _ => intensity.abs(),
    }
}

/// Most worker threads (`--threads`): also at most [`THREADS_PER_CORE`]
/// times the cores.
pub const MAX_THREADS: usize = 256;

/// `--threads` may ask for at most this many threads per core.
pub const THREADS_PER_CORE: usize = 4;

/// The largest `--threads` on this machine: min([`MAX_THREADS`],
/// [`THREADS_PER_CORE`] × cores).
pub fn max_threads() -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    (THREADS_PER_CORE * cores).clamp(1, MAX_THREADS)
}

/// Bytes per pixel of an image in memory: the colour (3 × f32) and the
/// triangle id (u32).
pub const IMAGE_BYTES_PER_PIXEL: u64 = 16;

/// Bytes per pixel of the depth, normal and albedo AOVs (7 × f32).
pub const AOV_BYTES_PER_PIXEL: u64 = 28;

/// Bytes per pixel a backend needs beside the image while it renders (the
/// rasterizer's per-pixel sample counts).
pub const SCRATCH_BYTES_PER_PIXEL: u64 = 4;

/// Bytes per pixel of the image while a render runs: [`IMAGE_BYTES_PER_PIXEL`]
/// + [`SCRATCH_BYTES_PER_PIXEL`], + [`AOV_BYTES_PER_PIXEL`] with AOVs.
pub fn film_bytes_per_pixel(aovs: bool) -> u64 {
    IMAGE_BYTES_PER_PIXEL + SCRATCH_BYTES_PER_PIXEL + if aovs { AOV_BYTES_PER_PIXEL } else { 0 }
}

/// Bytes per pixel of writing an image: a PNG's 8-bit copy and its
/// compressed stream (8); an EXR's channel copies and its encoded file, both
/// held in memory (2 × the channels' bytes: 12 for RGB, 4 for triangle ids,
/// 28 for the AOVs). Measured at 4096²: PNG 19.4 bytes per pixel in all,
/// EXR 29.6, with every AOV 92 (against 24, 40 and 132 by this estimate
/// with the film).
pub fn output_bytes_per_pixel(exr: bool, aovs: bool, ids: bool) -> u64 {
    if !exr {
        return 8;
    }
    2 * (12 + if ids { 4 } else { 0 } + if aovs { AOV_BYTES_PER_PIXEL } else { 0 })
}

/// Estimated peak memory of rendering `triangles` into `pixels` pixels:
/// [`PEAK_BYTES_PER_TRIANGLE`] per triangle plus [`film_bytes_per_pixel`]
/// per pixel (the output's encoding is the caller's to add:
/// [`output_bytes_per_pixel`]).
pub fn render_bytes(triangles: u64, pixels: u64, aovs: bool) -> u64 {
    triangles
        .saturating_mul(PEAK_BYTES_PER_TRIANGLE)
        .saturating_add(pixels.saturating_mul(film_bytes_per_pixel(aovs)))
}

/// `Err` with a message when `need` bytes (for `what`) exceed the memory
/// available ([`available_memory`]).
pub fn check_memory(need: u64, what: &str) -> Result<(), String> {
    match available_memory() {
        Some(free) if need > free => Err(format!(
            "{what} needs about {} of memory, but only {} is available",
            show_bytes(need),
            show_bytes(free)
        )),
        _ => Ok(()),
    }
}

/// `1.5 GiB`, `300.0 MiB`, `12 KiB`.
pub fn show_bytes(b: u64) -> String {
    let f = b as f64;
    if b >= 1 << 30 {
        format!("{:.1} GiB", f / (1u64 << 30) as f64)
    } else if b >= 1 << 20 {
        format!("{:.1} MiB", f / (1u64 << 20) as f64)
    } else {
        format!("{} KiB", b.div_ceil(1024))
    }
}

/// The cost of a render in "light samples": every pixel sample is one
/// camera ray (or fragment) plus one evaluation per point light,
/// directional light and area-light sample:
/// pixels × spp × (1 + Σ lights' samples), doubled with shadows (each
/// evaluation then traces a shadow ray).
pub fn render_cost(pixels: u64, spp: u64, light_samples: u64, shadows: bool) -> u64 {
    let per_sample = 1u64.saturating_add(light_samples);
    let per_sample = if shadows {
        per_sample.saturating_mul(2)
    } else {
        per_sample
    };
    pixels.saturating_mul(spp).saturating_mul(per_sample)
}

/// Largest [`render_cost`] started without `--force`: 2^40 (about a day of
/// two cores at the measured 10 million light samples per second).
pub const MAX_RENDER_COST: u64 = 1 << 40;

/// Light samples per second per thread, for the time estimate printed
/// before a long render (measured: `scenes/light-area.toml`, 480×320, 4
/// spp, 32 shadowed samples: 40.6 M in 2.2 s on 2 threads).
pub const COST_PER_SECOND_PER_THREAD: f64 = 9e6;

/// Largest image file read (PNG or EXR): 16 GiB (a 2^28-pixel EXR with
/// every AOV, uncompressed, is 11.8 GB).
pub const MAX_IMAGE_FILE_BYTES: u64 = 1 << 34;

/// Largest scene file read: 16 MiB.
pub const MAX_SCENE_BYTES: u64 = 16 << 20;

/// Largest glTF file (.glb or .gltf) read: 2 GiB.
pub const MAX_MODEL_BYTES: u64 = 1 << 31;

/// Largest `count` of a glTF accessor without a bufferView (all zeros),
/// which costs memory without costing file size.
pub const MAX_UNBACKED_COUNT: u64 = 1 << 22;

/// Most bytes a scene's decoded textures may take: 8 GiB of texels and
/// mip chains (`scene::texture_table`), lowered to the memory available
/// when a scene is loaded.
pub const MAX_TEXTURE_BYTES: u64 = 1 << 33;

/// Largest image file a texture is read from: 1 GiB (the largest image
/// glint decodes, 16384² RGBA16, is 2 GiB of texels; its files are
/// compressed).
pub const MAX_TEXTURE_FILE_BYTES: u64 = 1 << 30;

/// Memory a render may use: `MemAvailable` of /proc/meminfo, lowered to
/// the cgroup's remaining limit where one is set, to the room left under
/// the process's address-space and data limits (`ulimit -v`, `prlimit
/// --as`: the limit less the address space in use, less a reserve of
/// [`ADDRESS_SPACE_RESERVE`] for thread stacks and allocator arenas), and
/// to the environment variable `GLINT_MAX_MEMORY` (bytes, or with a K, M
/// or G suffix) where given. `None` when none of them is known.
pub fn available_memory() -> Option<u64> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok();
    let system = meminfo.as_deref().and_then(|m| {
        m.lines()
            .find(|l| l.starts_with("MemAvailable:"))?
            .split_whitespace()
            .nth(1)?
            .parse::<u64>()
            .ok()
            .map(|kb| kb * 1024)
    });
    let read = |f: &str| {
        std::fs::read_to_string(format!("/sys/fs/cgroup/{f}"))
            .ok()
            .and_then(|s| s.trim().parse::<u64>().ok())
    };
    let cgroup = match (read("memory.max"), read("memory.current")) {
        (Some(max), Some(current)) => Some(max.saturating_sub(current)),
        _ => None,
    };
    let user = std::env::var("GLINT_MAX_MEMORY")
        .ok()
        .and_then(|v| parse_bytes(&v));
    [system, cgroup, address_space_room(), user]
        .into_iter()
        .flatten()
        .min()
}

/// Address space kept free under an address-space limit: rayon's thread
/// stacks (2 MiB each) and glibc's per-thread malloc arenas (64 MiB of
/// address space each) come after the check.
pub const ADDRESS_SPACE_RESERVE: u64 = 512 << 20;

/// The soft RLIMIT_AS / RLIMIT_DATA of this process less its address space
/// in use (`VmSize`) and [`ADDRESS_SPACE_RESERVE`]; `None` when unlimited.
fn address_space_room() -> Option<u64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let soft = |name: &str| {
        limits
            .lines()
            .find(|l| l.starts_with(name))?
            .get(name.len()..)?
            .split_whitespace()
            .next()?
            .parse::<u64>()
            .ok()
    };
    let limit = [soft("Max address space"), soft("Max data size")]
        .into_iter()
        .flatten()
        .min()?;
    let used = std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmSize:"))?
                .split_whitespace()
                .nth(1)?
                .parse::<u64>()
                .ok()
        })
        .map_or(0, |kb| kb * 1024);
    Some(
        limit
            .saturating_sub(used)
            .saturating_sub(ADDRESS_SPACE_RESERVE),
    )
}

/// `123`, `64K`, `512M`, `2G` (powers of 1024) as bytes.
fn parse_bytes(s: &str) -> Option<u64> {
    let s = s.trim();
    let (digits, shift) = match s.chars().last()? {
        'k' | 'K' => (&s[..s.len() - 1], 10),
        'm' | 'M' => (&s[..s.len() - 1], 20),
        'g' | 'G' => (&s[..s.len() - 1], 30),
        _ => (s, 0),
    };
    digits.trim().parse::<u64>().ok()?.checked_mul(1 << shift)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn byte_sizes_parse() {
        assert_eq!(parse_bytes("123"), Some(123));
        assert_eq!(parse_bytes("64K"), Some(64 << 10));
        assert_eq!(parse_bytes("2g"), Some(2 << 30));
        assert_eq!(parse_bytes("x"), None);
        assert_eq!(show_bytes(3 << 30), "3.0 GiB");
        assert_eq!(show_bytes(1536 << 10), "1.5 MiB");
    }

    #[test]
    fn estimates_by_hand() {
        // 10 triangles, 100 pixels with AOVs: 3200 + 100 · 48.
        assert_eq!(render_bytes(10, 100, true), 3200 + 4800);
        assert_eq!(output_bytes_per_pixel(true, true, true), 2 * 44);
        assert_eq!(output_bytes_per_pixel(false, true, true), 8);
        // 100 pixels, 4 spp, 3 light samples, shadows: 100·4·(1+3)·2.
        assert_eq!(render_cost(100, 4, 3, true), 3200);
        assert_eq!(render_cost(u64::MAX, 2, 1, false), u64::MAX);
        assert!(max_threads() >= 1 && max_threads() <= MAX_THREADS);
    }
}
