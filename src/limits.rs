//! The named limits: sizes and counts glint refuses before it allocates,
//! and the memory estimate of a render. A leaf: it imports nothing of the
//! crate. docs/conventions.md ("Limits") lists them for users.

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
/// the cgroup's remaining limit where one is set, and to the environment
/// variable `GLINT_MAX_MEMORY` (bytes, or with a K, M or G suffix) where
/// given. `None` when none of them is known.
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
    [system, cgroup, user].into_iter().flatten().min()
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
