//! Packets of shadow rays through the wide tree: any hit per lane, with
//! early exit per lane and for the whole packet.
//!
//! A packet holds up to [`LANES`] rays, each with its own origin,
//! direction and `tmax` (the shadow rays of a camera packet's hits toward
//! one light point: different origins, one end point). The packet walks
//! the tree once: at each node every lane still open runs the single-ray
//! slab test ([`ray::slabs`], the very same function and arithmetic), so
//! each child is entered with exactly the lanes whose single ray would
//! enter it. At a leaf, each triangle is tested against the open lanes
//! eight at a time by [`mt8`], the arithmetic of [`PreTri::intersect`]
//! written out per lane in the same order (in AVX2 and AVX-512, eight or
//! sixteen lanes held in registers over the leaf's triangles, the same
//! operations: `x86::leaf_avx2`, `x86::leaf_avx512`). Any-hit traversal never
//! shrinks a ray's `tmax`, so a lane reaches exactly the leaves its single
//! ray reaches and finds a hit there exactly when [`ray::any_hit`] does:
//! the answers are the single path's, bit for bit (tested against it and
//! against every triangle in `tests`). A lane leaves the packet when it
//! is found occluded; the walk stops when no lane is open.

// Lane loops index several per-lane arrays by one lane number, and the
// lane masks use non-short-circuit `&` on purpose (no branches).
#![allow(clippy::needless_range_loop, clippy::manual_range_contains)]

#[cfg(target_arch = "x86_64")]
mod x86;

use glam::Vec3;

use super::ray::{self, RayConsts, slabs};
use super::{WIDTH, WideNode};
use crate::raytrace::tri::PreTri;

/// Rays in a packet.
pub const LANES: usize = 64;

/// Lanes per triangle test.
const CHUNK: usize = 8;

/// Up to [`LANES`] shadow rays: lane `l` is `o + t·d`, `tmin <= t <=
/// tmax[l]`, when bit `l` of `active` is set.
#[derive(Debug, Clone)]
#[repr(C, align(64))]
pub struct ShadowPacket {
    /// Origin x of each lane.
    pub ox: [f32; LANES],
    /// Origin y of each lane.
    pub oy: [f32; LANES],
    /// Origin z of each lane.
    pub oz: [f32; LANES],
    /// Direction x of each lane.
    pub dx: [f32; LANES],
    /// Direction y of each lane.
    pub dy: [f32; LANES],
    /// Direction z of each lane.
    pub dz: [f32; LANES],
    /// Far end of each lane's segment.
    pub tmax: [f32; LANES],
    /// Lanes holding a ray.
    pub active: u64,
}

impl Default for ShadowPacket {
    fn default() -> Self {
        ShadowPacket {
            ox: [0.0; LANES],
            oy: [0.0; LANES],
            oz: [0.0; LANES],
            dx: [0.0; LANES],
            dy: [0.0; LANES],
            dz: [0.0; LANES],
            tmax: [0.0; LANES],
            active: 0,
        }
    }
}

impl ShadowPacket {
    /// Drops every ray.
    #[inline]
    pub fn clear(&mut self) {
        self.active = 0;
    }

    /// Sets lane `lane` to the ray `o + t·d` up to `tmax`.
    #[inline]
    pub fn set(&mut self, lane: usize, o: Vec3, d: Vec3, tmax: f32) {
        self.ox[lane] = o.x;
        self.oy[lane] = o.y;
        self.oz[lane] = o.z;
        self.dx[lane] = d.x;
        self.dy[lane] = d.y;
        self.dz[lane] = d.z;
        self.tmax[lane] = tmax;
        self.active |= 1 << lane;
    }

    /// Lane `lane`'s origin.
    #[inline]
    pub fn origin(&self, lane: usize) -> Vec3 {
        Vec3::new(self.ox[lane], self.oy[lane], self.oz[lane])
    }

    /// Lane `lane`'s direction.
    #[inline]
    pub fn dir(&self, lane: usize) -> Vec3 {
        Vec3::new(self.dx[lane], self.dy[lane], self.dz[lane])
    }
}

/// A node or leaf waiting, with the lanes that enter it.
#[derive(Debug, Clone, Copy)]
struct Entry {
    node: u32,
    count: u32,
    mask: u64,
}

/// Reusable per-thread working memory of [`occluded`].
pub struct OccludeScratch {
    stack: Vec<Entry>,
    consts: [RayConsts; LANES],
    /// 1 / direction of each lane, per axis (as [`RayConsts`] has it).
    inv: [[f32; LANES]; 3],
}

impl Default for OccludeScratch {
    fn default() -> Self {
        OccludeScratch {
            stack: Vec::with_capacity(256),
            consts: [RayConsts::new(Vec3::ZERO, Vec3::ONE); LANES],
            inv: [[0.0; LANES]; 3],
        }
    }
}

/// The lanes of `p` (active ones only) whose ray meets some triangle of
/// `tris` with `tmin <= t <= tmax[lane]`: for each lane, exactly
/// [`ray::any_hit`]'s answer.
pub fn occluded(
    nodes: &[WideNode],
    tris: &[PreTri],
    p: &ShadowPacket,
    tmin: f32,
    scratch: &mut OccludeScratch,
) -> u64 {
    if nodes.is_empty() || p.active == 0 {
        return 0;
    }
    #[cfg(target_arch = "x86_64")]
    {
        if has_avx512() {
            // SAFETY: the CPU has AVX-512 F, AVX2 and FMA.
            return unsafe { occluded_avx512(nodes, tris, p, tmin, scratch) };
        }
        if ray::has_avx2() {
            // SAFETY: the CPU has AVX2 and FMA.
            return unsafe { occluded_avx2(nodes, tris, p, tmin, scratch) };
        }
    }
    occluded_impl::<PORTABLE>(nodes, tris, p, tmin, scratch)
}

/// Which node test the traversal runs.
const PORTABLE: u8 = 0;
const AVX2: u8 = 1;
const AVX512: u8 = 2;

#[cfg(target_arch = "x86_64")]
fn has_avx512() -> bool {
    ray::has_avx2() && is_x86_feature_detected!("avx512f")
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
unsafe fn occluded_avx512(
    nodes: &[WideNode],
    tris: &[PreTri],
    p: &ShadowPacket,
    tmin: f32,
    scratch: &mut OccludeScratch,
) -> u64 {
    occluded_impl::<AVX512>(nodes, tris, p, tmin, scratch)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
unsafe fn occluded_avx2(
    nodes: &[WideNode],
    tris: &[PreTri],
    p: &ShadowPacket,
    tmin: f32,
    scratch: &mut OccludeScratch,
) -> u64 {
    occluded_impl::<AVX2>(nodes, tris, p, tmin, scratch)
}

/// The traversal; `KIND` picks the node test: lanes in SIMD
/// (`x86::children_avx2`, `x86::children_avx512`) or the per-lane
/// [`slabs`] (the same answers).
#[inline(always)]
fn occluded_impl<const KIND: u8>(
    nodes: &[WideNode],
    tris: &[PreTri],
    p: &ShadowPacket,
    tmin: f32,
    scratch: &mut OccludeScratch,
) -> u64 {
    let OccludeScratch { stack, consts, inv } = scratch;
    let mut lanes = p.active;
    while lanes != 0 {
        let l = lanes.trailing_zeros() as usize;
        lanes &= lanes - 1;
        if KIND != PORTABLE {
            inv[0][l] = 1.0 / p.dx[l];
            inv[1][l] = 1.0 / p.dy[l];
            inv[2][l] = 1.0 / p.dz[l];
        } else {
            consts[l] = RayConsts::new(p.origin(l), p.dir(l));
        }
    }
    let mut hit = 0u64;
    stack.clear();
    stack.push(Entry {
        node: 0,
        count: 0,
        mask: p.active,
    });
    while let Some(e) = stack.pop() {
        let m = e.mask & !hit;
        if m == 0 {
            continue;
        }
        if e.count > 0 {
            let leaf = &tris[e.node as usize..(e.node + e.count) as usize];
            #[cfg(target_arch = "x86_64")]
            if KIND != PORTABLE {
                // SAFETY: as for the node test below.
                hit |= unsafe {
                    if KIND == AVX512 {
                        x86::leaf_avx512(p, leaf, m, tmin)
                    } else {
                        x86::leaf_avx2(p, leaf, m, tmin)
                    }
                };
                if hit == p.active {
                    return hit;
                }
                continue;
            }
            for tri in leaf {
                let open = m & !hit;
                if open == 0 {
                    break;
                }
                for c in 0..LANES / CHUNK {
                    let l0 = c * CHUNK;
                    let bits = (open >> l0) & 0xFF;
                    if bits != 0 {
                        hit |= mt8(p, l0, bits, tri, tmin) << l0;
                    }
                }
            }
            if hit == p.active {
                return hit;
            }
            continue;
        }
        let n = &nodes[e.node as usize];
        #[cfg(target_arch = "x86_64")]
        if KIND != PORTABLE {
            // SAFETY: only instantiated from `occluded_avx2` and
            // `occluded_avx512`, on CPUs with those features.
            let child = unsafe {
                if KIND == AVX512 {
                    x86::children_avx512(n, p, inv, m, tmin)
                } else {
                    x86::children_avx2(n, p, inv, m, tmin)
                }
            };
            push_children(stack, n, &child);
            continue;
        }
        let mut child = [0u64; WIDTH];
        let mut lanes = m;
        while lanes != 0 {
            let l = lanes.trailing_zeros() as usize;
            lanes &= lanes - 1;
            let (_, mut cm) = slabs(n, &consts[l], tmin, p.tmax[l]);
            while cm != 0 {
                let i = cm.trailing_zeros() as usize;
                cm &= cm - 1;
                child[i] |= 1 << l;
            }
        }
        push_children(stack, n, &child);
    }
    hit
}

/// Pushes each child of `n` that some lane enters, with those lanes.
#[inline(always)]
fn push_children(stack: &mut Vec<Entry>, n: &WideNode, child: &[u64; WIDTH]) {
    for i in 0..WIDTH {
        if child[i] != 0 {
            stack.push(Entry {
                node: n.child[i],
                count: n.count[i],
                mask: child[i],
            });
        }
    }
}

/// The lanes `l0 .. l0 + 8` set in `bits` (bit 0 is lane `l0`) whose ray
/// crosses `tri` with `tmin <= t <= tmax`: [`PreTri::intersect`]'s
/// operations in its order, per lane, so the same answers.
#[inline(always)]
fn mt8(p: &ShadowPacket, l0: usize, bits: u64, tri: &PreTri, tmin: f32) -> u64 {
    let (v0, e1, e2) = (tri.v0, tri.e1, tri.e2);
    let a = |v: &[f32; LANES]| -> [f32; CHUNK] { v[l0..l0 + CHUNK].try_into().unwrap() };
    let (ox, oy, oz) = (a(&p.ox), a(&p.oy), a(&p.oz));
    let (dx, dy, dz) = (a(&p.dx), a(&p.dy), a(&p.dz));
    let tmax = a(&p.tmax);
    let mut ok = [false; CHUNK];
    for l in 0..CHUNK {
        let (x, y, z) = (dx[l], dy[l], dz[l]);
        // p = d × e2, det = e1 · p (glam's order).
        let px = y * e2.z - e2.y * z;
        let py = z * e2.x - e2.z * x;
        let pz = x * e2.y - e2.x * y;
        let det = e1.x * px + e1.y * py + e1.z * pz;
        let inv = 1.0 / det;
        // s = o - v0, b1 = (s · p) / det.
        let (sx, sy, sz) = (ox[l] - v0.x, oy[l] - v0.y, oz[l] - v0.z);
        let b1 = (sx * px + sy * py + sz * pz) * inv;
        // q = s × e1, b2 = (d · q) / det, t = (e2 · q) / det.
        let qx = sy * e1.z - e1.y * sz;
        let qy = sz * e1.x - e1.z * sx;
        let qz = sx * e1.y - e1.x * sy;
        let b2 = (x * qx + y * qy + z * qz) * inv;
        let t = (e2.x * qx + e2.y * qy + e2.z * qz) * inv;
        ok[l] = (det != 0.0)
            & (b1 >= 0.0)
            & (b1 <= 1.0)
            & !((b2 < 0.0) | (b1 + b2 > 1.0))
            & (t >= tmin)
            & (t <= tmax[l]);
    }
    let mut m = 0u64;
    for (l, &o) in ok.iter().enumerate() {
        m |= (o as u64) << l;
    }
    m & bits
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::mix64;

    /// A random number in [0, 1) from a counter.
    fn rnd(k: &mut u64) -> f32 {
        *k += 1;
        (mix64(*k) >> 40) as f32 / (1u64 << 24) as f32
    }

    #[test]
    fn simd_and_per_lane_node_tests_agree() {
        // A small grid of boxes as one node's children, probed by random
        // packets: the AVX2 node test against the per-lane slabs.
        #[cfg(target_arch = "x86_64")]
        if ray::has_avx2() {
            let mut k = 3u64;
            let mut n = WideNode::empty();
            for i in 0..WIDTH - 1 {
                let c = Vec3::new(rnd(&mut k), rnd(&mut k), rnd(&mut k)) * 2.0 - Vec3::ONE;
                let h = Vec3::splat(0.05 + rnd(&mut k) * 0.4);
                (n.min_x[i], n.min_y[i], n.min_z[i]) = (c.x - h.x, c.y - h.y, c.z - h.z);
                (n.max_x[i], n.max_y[i], n.max_z[i]) = (c.x + h.x, c.y + h.y, c.z + h.z);
                n.child[i] = i as u32;
            }
            let mut total = 0;
            for _ in 0..300 {
                let mut p = ShadowPacket::default();
                let mut inv = [[0.0f32; LANES]; 3];
                for l in 0..LANES {
                    let o =
                        Vec3::new(rnd(&mut k), rnd(&mut k), rnd(&mut k)) * 4.0 - Vec3::splat(2.0);
                    // Some directions with zero components (1/d infinite).
                    let mut d = Vec3::new(rnd(&mut k), rnd(&mut k), rnd(&mut k)) - Vec3::splat(0.5);
                    if l % 5 == 0 {
                        d.x = 0.0;
                    }
                    if l % 7 == 0 {
                        d.y = -0.0;
                    }
                    p.set(l, o, d.normalize(), rnd(&mut k) * 5.0);
                    (inv[0][l], inv[1][l], inv[2][l]) =
                        (1.0 / p.dx[l], 1.0 / p.dy[l], 1.0 / p.dz[l]);
                }
                let m = mix64(k) | 1;
                // SAFETY: checked above.
                let got = unsafe { x86::children_avx2(&n, &p, &inv, m, 0.0) };
                if has_avx512() {
                    // SAFETY: checked.
                    let wide = unsafe { x86::children_avx512(&n, &p, &inv, m, 0.0) };
                    assert_eq!(wide, got);
                }
                let mut want = [0u64; WIDTH];
                for l in 0..LANES {
                    if m >> l & 1 == 1 {
                        let (_, cm) =
                            slabs(&n, &RayConsts::new(p.origin(l), p.dir(l)), 0.0, p.tmax[l]);
                        for (i, w) in want.iter_mut().enumerate() {
                            *w |= ((cm >> i & 1) as u64) << l;
                        }
                    }
                }
                assert_eq!(got, want);
                total += got.iter().map(|g| g.count_ones()).sum::<u32>();
            }
            // Enough children hit for the comparison to mean something (402
            // of the 300 packets × 7 children × their lanes, measured).
            assert!(total > 200, "{total}");
        }
    }

    #[test]
    fn mt8_gives_intersect_answers() {
        let mut k = 7u64;
        let r3 = |k: &mut u64| Vec3::new(rnd(k), rnd(k), rnd(k)) * 2.0 - Vec3::ONE;
        let mut p = ShadowPacket::default();
        let (mut hits, mut total) = (0, 0);
        for _ in 0..4000 {
            let tri = PreTri::new([r3(&mut k), r3(&mut k), r3(&mut k)]);
            p.clear();
            for l in 0..CHUNK {
                let o = r3(&mut k) * 3.0;
                let d = (r3(&mut k) * 0.3 - o).normalize();
                p.set(l, o, d, rnd(&mut k) * 6.0);
            }
            let got = mt8(&p, 0, 0xFF, &tri, 0.0);
            for l in 0..CHUNK {
                let want = tri
                    .intersect(p.origin(l), p.dir(l), 0.0, p.tmax[l])
                    .is_some();
                assert_eq!((got >> l) & 1 == 1, want);
                hits += want as u32;
                total += 1;
            }
        }
        // Both answers occur often enough for the test to mean something.
        assert!(hits > total / 20 && hits < total / 2, "{hits} of {total}");
    }
}
