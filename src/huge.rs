//! Vectors for large arrays (the BVH builder's primitives, nodes and
//! triangle table: tens to hundreds of MiB; an image's pixels) backed by
//! transparent huge pages where the system offers them on request
//! (Linux's `madvise(MADV_HUGEPAGE)`): their memory is new, so every
//! 4 KiB page of it would otherwise cost a page fault when first written
//! (a process that loads 4M triangles and builds once takes about 100K
//! fewer; a 1024² image about 3K). A hint only: the contents, the size
//! and the layout are those of any vector.

/// Advised only from this size on (smaller ones hold no whole huge page
/// worth the hint).
const MIN_BYTES: usize = 4 << 20;

/// An empty vector with room for `n` elements, its memory advised to be
/// backed by huge pages.
pub fn vec_with_capacity<T>(n: usize) -> Vec<T> {
    let v: Vec<T> = Vec::with_capacity(n);
    advise(v.as_ptr().cast(), v.capacity() * size_of::<T>());
    v
}

/// `n` zeroed elements (all-zero bits must be a value of `T`), their
/// memory advised to be backed by huge pages before anything touches it
/// (a large zeroed allocation is fresh pages of the system's, zero
/// already: nothing is written until the vector's user writes it).
pub fn zeroed_vec<T: bytemuck::Zeroable + Clone>(n: usize) -> Vec<T> {
    let v: Vec<T> = bytemuck::zeroed_vec(n);
    advise(v.as_ptr().cast(), v.capacity() * size_of::<T>());
    v
}

/// Advises the whole pages of `bytes` bytes from `ptr` to be huge pages.
fn advise(ptr: *const u8, bytes: usize) {
    #[cfg(target_os = "linux")]
    if bytes >= MIN_BYTES {
        const PAGE: usize = 4096;
        let start = (ptr as usize).next_multiple_of(PAGE);
        let end = (ptr as usize + bytes) / PAGE * PAGE;
        if end > start {
            // SAFETY: the range lies inside one live allocation, and
            // MADV_HUGEPAGE changes how its pages are backed, never what
            // they hold. Failure (no THP in this kernel) is harmless.
            unsafe {
                libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (ptr, bytes);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Advised or not (below and above `MIN_BYTES`), the vector has the
    /// room asked for and keeps what is written.
    #[test]
    fn advised_vectors_hold_their_contents() {
        for n in [0usize, 10, (MIN_BYTES / 8) * 3 + 5] {
            let mut v: Vec<u64> = vec_with_capacity(n);
            assert!(v.is_empty() && v.capacity() >= n, "{n}");
            v.extend((0..n as u64).map(|i| i.wrapping_mul(0x9E37_79B9_7F4A_7C15)));
            assert!(
                v.iter()
                    .enumerate()
                    .all(|(i, &x)| x == (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
            );
        }
    }

    /// Advised or not, a zeroed vector has `n` elements, all zero.
    #[test]
    fn zeroed_vectors_are_zero() {
        for n in [0usize, 10, (MIN_BYTES / 4) * 3 + 5] {
            let v: Vec<u32> = zeroed_vec(n);
            assert_eq!(v.len(), n);
            assert!(v.iter().all(|&x| x == 0), "{n}");
        }
    }
}
