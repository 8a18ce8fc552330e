//! Deterministic randomness and stratification.
//!
//! Every random number is a pure function of (seed, a key such as the pixel
//! or vertex index, the sample index, a dimension), so a render gives the
//! same bytes whatever the thread count or the order work is done in, and a
//! region of the image is computed exactly as in the whole render.

/// A 64-bit finalizer (splitmix64's): a bijection that mixes every input
/// bit into every output bit.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Hashes a tuple of integers to 64 well-mixed bits.
#[inline]
pub fn hash(seed: u64, key: u64, index: u64, dim: u64) -> u64 {
    hash_from(hash_prefix(seed, key), index, dim)
}

/// The part of [`hash`] that depends on `seed` and `key` only, for
/// hashing many indices of one key: `hash(seed, key, i, d) ==
/// hash_from(hash_prefix(seed, key), i, d)`.
#[inline]
pub fn hash_prefix(seed: u64, key: u64) -> u64 {
    mix64(mix64(seed ^ 0x9e37_79b9_7f4a_7c15) ^ key)
}

/// [`hash`] from its [`hash_prefix`].
#[inline]
pub fn hash_from(prefix: u64, index: u64, dim: u64) -> u64 {
    let h = mix64(prefix ^ index.wrapping_mul(0x2545_f491_4f6c_dd1d));
    mix64(h ^ dim.wrapping_mul(0x5851_f42d_4c95_7f2d))
}

/// A uniform float in [0, 1) from the top 24 bits of `h`.
#[inline]
pub fn unit_f32(h: u64) -> f32 {
    (h >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
}

/// Two independent uniform floats in [0, 1).
#[inline]
pub fn unit2(seed: u64, key: u64, index: u64, dim: u64) -> (f32, f32) {
    unit2_of(hash(seed, key, index, dim))
}

/// The two floats of [`unit2`] from its hash.
#[inline]
fn unit2_of(h: u64) -> (f32, f32) {
    (
        unit_f32(h),
        (h as u32 >> 8) as f32 * (1.0 / (1u32 << 24) as f32),
    )
}

/// A grid of `nx` × `ny` = `n` strata for `n` samples: `nx` is the largest
/// divisor of `n` not above sqrt(n), so perfect squares give square grids
/// and every count is stratified at least along one axis.
pub fn strata(n: u32) -> (u32, u32) {
    let n = n.max(1);
    let mut nx = (n as f64).sqrt() as u32;
    while nx > 1 && !n.is_multiple_of(nx) {
        nx -= 1;
    }
    let nx = nx.max(1);
    (nx, n / nx)
}

/// The `k`-th of `n` stratified points in [0, 1)², jittered by the hash of
/// (`seed`, `key`, `k`, `dim`).
#[inline]
pub fn stratified(n: (u32, u32), k: u32, seed: u64, key: u64, dim: u64) -> (f32, f32) {
    stratified_from(n, k, hash_prefix(seed, key), dim)
}

/// [`stratified`] from the [`hash_prefix`] of (`seed`, `key`).
#[inline]
pub fn stratified_from(n: (u32, u32), k: u32, prefix: u64, dim: u64) -> (f32, f32) {
    let (nx, ny) = n;
    let (jx, jy) = unit2_of(hash_from(prefix, k as u64, dim));
    let cx = (k % nx) as f32;
    let cy = (k / nx) as f32;
    // min keeps a jitter of 1 - 2^-24 from rounding up to the next cell.
    (
        ((cx + jx) / nx as f32).min(1.0 - f32::EPSILON),
        ((cy + jy) / ny as f32).min(1.0 - f32::EPSILON),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_prefix_splits_hash() {
        for (seed, key, i, d) in [(0, 0, 0, 0), (7, 123, 5, 1 << 32), (u64::MAX, 9, 77, 3)] {
            let p = hash_prefix(seed, key);
            assert_eq!(hash(seed, key, i, d), hash_from(p, i, d));
            assert_eq!(
                stratified((4, 4), i as u32 % 16, seed, key, d),
                stratified_from((4, 4), i as u32 % 16, p, d)
            );
        }
        // The mixing is seed-, key-, index- and dim-dependent.
        assert_ne!(hash(1, 2, 3, 4), hash(1, 2, 3, 5));
        assert_ne!(hash(1, 2, 3, 4), hash(1, 3, 3, 4));
    }

    #[test]
    fn strata_factorise() {
        assert_eq!(strata(16), (4, 4));
        assert_eq!(strata(12), (3, 4));
        assert_eq!(strata(7), (1, 7));
        assert_eq!(strata(1), (1, 1));
        assert_eq!(strata(0), (1, 1));
    }

    #[test]
    fn stratified_points_fill_their_cells() {
        let n = strata(12);
        for k in 0..12 {
            let (u, v) = stratified(n, k, 7, 3, 1);
            assert_eq!((u * 3.0) as u32, k % 3, "{u}");
            assert_eq!((v * 4.0) as u32, k / 3, "{v}");
        }
    }

    #[test]
    fn uniform_mean_is_half() {
        let mut sum = 0.0f64;
        let n = 100_000;
        for i in 0..n {
            sum += unit_f32(hash(1, 2, i, 0)) as f64;
        }
        let mean = sum / n as f64;
        assert!((mean - 0.5).abs() < 0.005, "{mean}");
    }

    #[test]
    fn hash_depends_on_every_argument() {
        let base = hash(1, 2, 3, 4);
        assert_ne!(base, hash(0, 2, 3, 4));
        assert_ne!(base, hash(1, 0, 3, 4));
        assert_ne!(base, hash(1, 2, 0, 4));
        assert_ne!(base, hash(1, 2, 3, 0));
    }
}
