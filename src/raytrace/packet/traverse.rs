//! The packet traversal: a stack of wide nodes, each child box culled for
//! the whole packet by its lane mask and nearest depth, children pushed
//! far first, leaves tested by the lane kernel the CPU runs (a leaf's
//! lanes packed into one vector where they are few but spread over
//! several blocks, [`Lanes::mt_packed`]).

use super::cull::project_children;
use super::lanes::{Lanes, Portable};
#[cfg(target_arch = "x86_64")]
use super::x86;
use super::{CullProjection, Entry, LANES, Packet, Scratch, Simd};
use crate::raytrace::bvh::Bvh;
use crate::raytrace::wide::WideNode;

/// Finds the closest hit of every active lane of `packet`, camera rays
/// from `proj`'s eye with `t` in `[tmin, packet.t[lane]]`.
pub fn trace(
    bvh: &Bvh,
    proj: &CullProjection,
    tmin: f32,
    packet: &mut Packet,
    scratch: &mut Scratch,
    simd: Simd,
) {
    if bvh.wide.is_empty() || packet.active == 0 {
        return;
    }
    #[cfg(target_arch = "x86_64")]
    match simd {
        // SAFETY: the CPU was checked to have these features.
        Simd::Avx512 if simd.available() => unsafe {
            return trace_avx512(bvh, proj, tmin, packet, scratch);
        },
        // SAFETY: as above.
        Simd::Avx2 if simd.available() => unsafe {
            return trace_avx2(bvh, proj, tmin, packet, scratch);
        },
        _ => {}
    }
    let _ = simd;
    trace_impl::<Portable>(bvh, proj, tmin, packet, scratch);
}

/// [`trace_impl`] with the AVX-512 lanes.
///
/// # Safety
/// The CPU must support the enabled features ([`Simd::Avx512`]`.available()`).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq,avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
unsafe fn trace_avx512(
    bvh: &Bvh,
    proj: &CullProjection,
    tmin: f32,
    p: &mut Packet,
    s: &mut Scratch,
) {
    trace_impl::<x86::Avx512>(bvh, proj, tmin, p, s);
}

/// [`trace_impl`] with the AVX2 lanes.
///
/// # Safety
/// The CPU must support the enabled features ([`Simd::Avx2`]`.available()`).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
unsafe fn trace_avx2(bvh: &Bvh, proj: &CullProjection, tmin: f32, p: &mut Packet, s: &mut Scratch) {
    trace_impl::<x86::Avx2>(bvh, proj, tmin, p, s);
}

#[inline(always)]
fn trace_impl<K: Lanes>(
    bvh: &Bvh,
    pr: &CullProjection,
    tmin: f32,
    p: &mut Packet,
    scratch: &mut Scratch,
) {
    let nodes = &bvh.wide[..];
    let stack = &mut scratch.stack;
    stack.clear();
    stack.push(Entry {
        node: 0,
        count: 0,
        mask: p.active,
        depth: f32::NEG_INFINITY,
    });
    let (x0, y0) = (p.x0 as f32, p.y0 as f32);
    let o = pr.origin;
    let mut far = K::max_t(&p.t);
    while let Some(e) = stack.pop() {
        if e.depth > far {
            continue;
        }
        let m = e.mask & K::ge_mask(&p.t, e.depth);
        if m == 0 {
            continue;
        }
        if e.count > 0 {
            // The blocks of N lanes with a ray that reaches this leaf.
            let lane_bits = u64::MAX >> (64 - K::N);
            let mut blocks = [0usize; 8];
            let mut nb = 0;
            for b in 0..LANES / K::N {
                blocks[nb] = b * K::N;
                nb += usize::from((m >> (b * K::N)) & lane_bits != 0);
            }
            let leaf = &bvh.tris[e.node as usize..(e.node + e.count) as usize];
            // Lanes from several blocks, few enough for one vector: packed.
            if nb > 1 && K::mt_packed(p, m, leaf, o, tmin) {
                far = K::max_t(&p.t);
                continue;
            }
            for tri in leaf {
                let s = o - tri.v0;
                let q = s.cross(tri.e1);
                let e2q = tri.e2.dot(q);
                for &l0 in &blocks[..nb] {
                    K::mt(p, l0, (m >> l0) & lane_bits, tri, s, q, e2q, tri.id, tmin);
                }
            }
            far = K::max_t(&p.t);
            continue;
        }
        let node = &nodes[e.node as usize];
        let cull = project_children(node, pr, x0, y0);
        let (list, n) = K::children(&cull, &node.child, m, far);
        for &(d, i, mm) in &list[..n] {
            let (child, count) = (node.child[i], node.count[i]);
            // Start fetching what the entry will read when it is popped.
            if count > 0 {
                prefetch(&bvh.tris[child as usize]);
                prefetch(&bvh.tris[(child + count - 1) as usize]);
            } else {
                let at = &nodes[child as usize] as *const WideNode as *const u8;
                prefetch_bytes(at);
                // SAFETY: a node is 256 bytes; these stay inside it.
                unsafe {
                    prefetch_bytes(at.add(64));
                    prefetch_bytes(at.add(128));
                    prefetch_bytes(at.add(192));
                }
            }
            stack.push(Entry {
                node: child,
                count,
                mask: mm,
                depth: d,
            });
        }
    }
}

/// Hints the CPU to bring `x`'s cache line in.
#[inline(always)]
pub(crate) fn prefetch<T>(x: &T) {
    prefetch_bytes((x as *const T).cast());
}

/// Hints the CPU to bring the cache line at `p` in (any address).
#[inline(always)]
fn prefetch_bytes(p: *const u8) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: prefetching has no effect on memory, any address is allowed.
    unsafe {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        _mm_prefetch::<_MM_HINT_T0>(p.cast());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}
