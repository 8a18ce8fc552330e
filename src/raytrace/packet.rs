//! The fast primary-ray path: 8×8 pixel packets of camera rays traced
//! together through the [wide BVH](super::wide).
//!
//! Camera rays share their origin, so a box is culled for a whole packet
//! by projecting it into the film: interval arithmetic gives the range of
//! film columns and rows its points can be seen at, which becomes a 64-bit
//! mask of the packet's pixels that can possibly reach the box, and its
//! nearest eye depth (a hit's `t` is its eye depth) culls it for every ray
//! that already has a closer hit. The culling is conservative (boxes are
//! padded by a sixteenth of a pixel and by relative rounding margins), so
//! it only saves work: each ray that reaches a leaf runs exactly the plain
//! path's Möller–Trumbore arithmetic ([`PreTri::intersect`]), the same
//! operations in the same order, eight or sixteen rays at a time, and the
//! same rule (nearest `t`, ties to the lower triangle id) picks the hit.
//! Hence the same triangle and bit-identical `t`, `b1`, `b2`.
//!
//! The kernel is written once over fixed-size lane arrays and compiled
//! three times: for AVX-512 (16 lanes per triangle test), AVX2 (8 lanes)
//! and the portable baseline (8 lanes, whatever the compiler makes of
//! them), chosen at run time by [`Simd::detect`].

use glam::Vec3;

use super::bvh::{Bvh, PreTri, RayHitInfo};
use super::wide::{EMPTY, WIDTH, WideNode};
use crate::camera::Camera;

/// Side of a packet in pixels.
pub const SIDE: usize = 8;
/// Rays in a packet.
pub const LANES: usize = SIDE * SIDE;
/// Triangle id of a lane without a hit.
pub const NO_HIT: u32 = u32::MAX;

/// Which compiled version of the packet kernel runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Simd {
    /// No instruction-set extension beyond the target's baseline.
    Portable,
    /// AVX2 + FMA (8 lanes).
    Avx2,
    /// AVX-512 F/VL/BW/DQ (16 lanes).
    Avx512,
}

impl Simd {
    /// The best version this CPU runs.
    pub fn detect() -> Simd {
        if Simd::Avx512.available() {
            Simd::Avx512
        } else if Simd::Avx2.available() {
            Simd::Avx2
        } else {
            Simd::Portable
        }
    }

    /// True when this CPU can run this version.
    pub fn available(self) -> bool {
        match self {
            Simd::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Simd::Avx2 => {
                is_x86_feature_detected!("avx2")
                    && is_x86_feature_detected!("fma")
                    && is_x86_feature_detected!("bmi1")
                    && is_x86_feature_detected!("bmi2")
            }
            #[cfg(target_arch = "x86_64")]
            Simd::Avx512 => {
                Simd::Avx2.available()
                    && is_x86_feature_detected!("avx512f")
                    && is_x86_feature_detected!("avx512vl")
                    && is_x86_feature_detected!("avx512bw")
                    && is_x86_feature_detected!("avx512dq")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The lower-case name (for reports).
    pub fn name(self) -> &'static str {
        match self {
            Simd::Portable => "portable",
            Simd::Avx2 => "avx2",
            Simd::Avx512 => "avx512",
        }
    }
}

/// What the culling needs to know of the camera and film.
#[derive(Debug, Clone, Copy)]
pub struct Projection {
    origin: Vec3,
    right: Vec3,
    up: Vec3,
    forward: Vec3,
    abs_right: Vec3,
    abs_up: Vec3,
    abs_forward: Vec3,
    /// Film column = ex · ax + bx, with ex = x_eye / depth.
    ax: f32,
    bx: f32,
    /// Film row = by - ey · ay, with ey = y_eye / depth.
    ay: f32,
    by: f32,
    /// Boxes wholly nearer than this (eye depth) hold no hit.
    near_cull: f32,
}

impl Projection {
    /// The projection of `camera`'s rays for a `width` × `height` film
    /// (the same one [`Camera::rays`] makes).
    pub fn new(camera: &Camera, width: u32, height: u32) -> Projection {
        let f = camera.frame();
        let aspect = width as f32 / height as f32;
        let tan_half = (camera.fov_y.to_radians() * 0.5).tan();
        let (sx, sy) = (tan_half * aspect, tan_half);
        Projection {
            origin: camera.position,
            right: f.right,
            up: f.up,
            forward: f.forward,
            abs_right: f.right.abs(),
            abs_up: f.up.abs(),
            abs_forward: f.forward.abs(),
            ax: width as f32 / (2.0 * sx),
            bx: width as f32 * 0.5,
            ay: height as f32 / (2.0 * sy),
            by: height as f32 * 0.5,
            near_cull: camera.near * (1.0 - 1e-3),
        }
    }
}

/// 64 camera rays of an 8×8 block of pixels (lane `r·8 + c` is pixel
/// (`x0 + c`, `y0 + r`)) and their closest hits so far. A lane's ray
/// must pass through its pixel's square (the film position lies in
/// `[x, x + 1] × [y, y + 1]`).
#[derive(Debug, Clone)]
#[repr(C, align(64))]
pub struct Packet {
    /// Direction x of each lane.
    pub dx: [f32; LANES],
    /// Direction y of each lane.
    pub dy: [f32; LANES],
    /// Direction z of each lane.
    pub dz: [f32; LANES],
    /// Hit distance, or the ray's `tmax` while there is none.
    pub t: [f32; LANES],
    /// Barycentric weight of corner 1 of the hit.
    pub b1: [f32; LANES],
    /// Barycentric weight of corner 2 of the hit.
    pub b2: [f32; LANES],
    /// Global triangle id of the hit, or [`NO_HIT`].
    pub tri: [u32; LANES],
    /// Lanes holding a ray.
    pub active: u64,
    /// Film column of lane 0's pixel.
    pub x0: u32,
    /// Film row of lane 0's pixel.
    pub y0: u32,
}

impl Default for Packet {
    fn default() -> Self {
        Packet {
            dx: [0.0; LANES],
            dy: [0.0; LANES],
            dz: [0.0; LANES],
            t: [f32::NEG_INFINITY; LANES],
            b1: [0.0; LANES],
            b2: [0.0; LANES],
            tri: [NO_HIT; LANES],
            active: 0,
            x0: 0,
            y0: 0,
        }
    }
}

impl Packet {
    /// Starts a packet at pixel (`x0`, `y0`) with no rays.
    pub fn reset(&mut self, x0: u32, y0: u32) {
        self.x0 = x0;
        self.y0 = y0;
        self.active = 0;
        // Lanes without a ray never pass a depth test.
        self.t = [f32::NEG_INFINITY; LANES];
        self.tri = [NO_HIT; LANES];
    }

    /// Sets lane `lane`'s ray direction and its `tmax`.
    #[inline]
    pub fn set_ray(&mut self, lane: usize, d: Vec3, tmax: f32) {
        self.dx[lane] = d.x;
        self.dy[lane] = d.y;
        self.dz[lane] = d.z;
        self.t[lane] = tmax;
        self.tri[lane] = NO_HIT;
        self.b1[lane] = 0.0;
        self.b2[lane] = 0.0;
        self.active |= 1 << lane;
    }

    /// Lane `lane`'s closest hit, if it has one.
    #[inline]
    pub fn hit(&self, lane: usize) -> Option<RayHitInfo> {
        (self.tri[lane] != NO_HIT).then(|| RayHitInfo {
            tri: self.tri[lane],
            t: self.t[lane],
            b1: self.b1[lane],
            b2: self.b2[lane],
        })
    }
}

/// Reusable per-thread traversal stack.
#[derive(Debug, Default)]
pub struct Scratch {
    stack: Vec<Entry>,
}

#[derive(Debug, Clone, Copy)]
struct Entry {
    /// Wide node index, or first triangle of a leaf.
    node: u32,
    /// Triangles of a leaf, 0 for an inner node.
    count: u32,
    /// Lanes that may reach it.
    mask: u64,
    /// Lanes whose best `t` is below this cannot hit anything in it.
    depth: f32,
}

/// Finds the closest hit of every active lane of `packet`, camera rays
/// from `proj`'s eye with `t` in `[tmin, packet.t[lane]]`.
pub fn trace(
    bvh: &Bvh,
    proj: &Projection,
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

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq,avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
unsafe fn trace_avx512(bvh: &Bvh, proj: &Projection, tmin: f32, p: &mut Packet, s: &mut Scratch) {
    trace_impl::<x86::Avx512>(bvh, proj, tmin, p, s);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
unsafe fn trace_avx2(bvh: &Bvh, proj: &Projection, tmin: f32, p: &mut Packet, s: &mut Scratch) {
    trace_impl::<x86::Avx2>(bvh, proj, tmin, p, s);
}

/// One instruction-set version of the lane-parallel pieces.
trait Lanes {
    /// Lanes per triangle test.
    const N: usize;
    /// [`mt_lanes`] for `N` lanes from `l0` (a multiple of `N`).
    #[allow(clippy::too_many_arguments)]
    fn mt(
        p: &mut Packet,
        l0: usize,
        bits: u64,
        tri: &PreTri,
        s: Vec3,
        q: Vec3,
        e2q: f32,
        id: u32,
        tmin: f32,
    );
    /// Lanes whose `t` is at least `x`.
    fn ge_mask(t: &[f32; LANES], x: f32) -> u64;
    /// The largest `t` of all lanes.
    fn max_t(t: &[f32; LANES]) -> f32;
}

/// The portable version: plain Rust over 8 lanes.
struct Portable;

impl Lanes for Portable {
    const N: usize = 8;
    #[inline(always)]
    fn mt(
        p: &mut Packet,
        l0: usize,
        bits: u64,
        tri: &PreTri,
        s: Vec3,
        q: Vec3,
        e2q: f32,
        id: u32,
        tmin: f32,
    ) {
        mt_lanes::<8>(p, l0, bits, tri, s, q, e2q, id, tmin);
    }
    #[inline(always)]
    fn ge_mask(t: &[f32; LANES], x: f32) -> u64 {
        let mut m = 0u64;
        for (i, &v) in t.iter().enumerate() {
            m |= ((v >= x) as u64) << i;
        }
        m
    }
    #[inline(always)]
    fn max_t(t: &[f32; LANES]) -> f32 {
        let mut best = [f32::NEG_INFINITY; 8];
        for c in t.chunks_exact(8) {
            for i in 0..8 {
                best[i] = if c[i] > best[i] { c[i] } else { best[i] };
            }
        }
        best.iter()
            .fold(f32::NEG_INFINITY, |a, &b| if b > a { b } else { a })
    }
}

/// Pixels of an 8×8 packet in columns `c0..=c1` and rows `r0..=r1`
/// (already clamped to 0..=7, non-empty).
#[inline(always)]
fn rect_mask(c0: i32, c1: i32, r0: i32, r1: i32) -> u64 {
    let cols = (((1u32 << (c1 + 1)) - (1u32 << c0)) & 0xFF) as u64;
    let hi = if r1 >= 7 {
        u64::MAX
    } else {
        (1u64 << (8 * (r1 + 1))) - 1
    };
    let lo = (1u64 << (8 * r0)) - 1;
    (cols * 0x0101_0101_0101_0101) & hi & !lo
}

/// The packet-local film rectangle and nearest depth of each child box.
struct ChildCull {
    c0: [i32; WIDTH],
    c1: [i32; WIDTH],
    r0: [i32; WIDTH],
    r1: [i32; WIDTH],
    depth: [f32; WIDTH],
}

#[inline(always)]
fn project_children(n: &WideNode, pr: &Projection, x0: f32, y0: f32) -> ChildCull {
    let mut out = ChildCull {
        c0: [0; WIDTH],
        c1: [0; WIDTH],
        r0: [0; WIDTH],
        r1: [0; WIDTH],
        depth: [0.0; WIDTH],
    };
    let o = pr.origin;
    for i in 0..WIDTH {
        let cx = (n.min_x[i] + n.max_x[i]) * 0.5 - o.x;
        let cy = (n.min_y[i] + n.max_y[i]) * 0.5 - o.y;
        let cz = (n.min_z[i] + n.max_z[i]) * 0.5 - o.z;
        let hx = (n.max_x[i] - n.min_x[i]) * 0.5;
        let hy = (n.max_y[i] - n.min_y[i]) * 0.5;
        let hz = (n.max_z[i] - n.min_z[i]) * 0.5;
        // Margin for the rounding of everything above and below.
        let eps = 1e-5 * (cx.abs() + cy.abs() + cz.abs() + hx + hy + hz);
        let xc = cx * pr.right.x + cy * pr.right.y + cz * pr.right.z;
        let xh = hx * pr.abs_right.x + hy * pr.abs_right.y + hz * pr.abs_right.z + eps;
        let yc = cx * pr.up.x + cy * pr.up.y + cz * pr.up.z;
        let yh = hx * pr.abs_up.x + hy * pr.abs_up.y + hz * pr.abs_up.z + eps;
        let zc = cx * pr.forward.x + cy * pr.forward.y + cz * pr.forward.z;
        let zh = hx * pr.abs_forward.x + hy * pr.abs_forward.y + hz * pr.abs_forward.z + eps;
        let (xlo, xhi, ylo, yhi) = (xc - xh, xc + xh, yc - yh, yc + yh);
        let (zlo, zhi) = (zc - zh, zc + zh);
        let front = zlo > 0.0;
        let (izlo, izhi) = (1.0 / zlo, 1.0 / zhi);
        let exlo = (xlo * izlo).min(xlo * izhi);
        let exhi = (xhi * izlo).max(xhi * izhi);
        let eylo = (ylo * izlo).min(ylo * izhi);
        let eyhi = (yhi * izlo).max(yhi * izhi);
        let sxlo = exlo * pr.ax + pr.bx - x0;
        let sxhi = exhi * pr.ax + pr.bx - x0;
        let sylo = pr.by - eyhi * pr.ay - y0;
        let syhi = pr.by - eylo * pr.ay - y0;
        let padx = 0.0625 + 1e-5 * (sxlo.abs() + sxhi.abs() + x0);
        let pady = 0.0625 + 1e-5 * (sylo.abs() + syhi.abs() + y0);
        // Clamp in float first: the values may be huge or NaN (an empty
        // slot), and NaN clamps to the low end here and is rejected below.
        let c0 = (sxlo - padx).floor().clamp(-1.0, 8.0);
        let c1 = (sxhi + padx).floor().clamp(-1.0, 8.0);
        let r0 = (sylo - pady).floor().clamp(-1.0, 8.0);
        let r1 = (syhi + pady).floor().clamp(-1.0, 8.0);
        let seen = zhi >= pr.near_cull;
        let (c0, c1, r0, r1) = if front {
            (c0, c1, r0, r1)
        } else {
            (0.0, 7.0, 0.0, 7.0)
        };
        let nan = c0.is_nan() | c1.is_nan() | r0.is_nan() | r1.is_nan();
        let none = !seen | (c0 > 7.0) | (c1 < 0.0) | (r0 > 7.0) | (r1 < 0.0) | nan;
        // Plain truncating conversions of values known to lie in [0, 8]
        // (`as` would add saturation and NaN fix-ups to each).
        let (c0, c1, r0, r1) = if none {
            (8.0, 0.0, 0.0, 0.0)
        } else {
            (c0.max(0.0), c1.min(7.0), r0.max(0.0), r1.min(7.0))
        };
        // SAFETY: each value is finite and in [0, 8].
        unsafe {
            out.c0[i] = c0.to_int_unchecked::<i32>();
            out.c1[i] = c1.to_int_unchecked::<i32>();
            out.r0[i] = r0.to_int_unchecked::<i32>();
            out.r1[i] = r1.to_int_unchecked::<i32>();
        }
        out.depth[i] = zlo - 1e-4 * zlo.abs();
    }
    out
}

/// The Möller–Trumbore test of one triangle against `N` consecutive lanes
/// from `l0` (those set in `bits`), keeping each lane's closest hit.
/// `s = o - v0`, `q = s × e1` and `e2q = e2 · q` are shared by all lanes.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn mt_lanes<const N: usize>(
    p: &mut Packet,
    l0: usize,
    bits: u64,
    tri: &PreTri,
    s: Vec3,
    q: Vec3,
    e2q: f32,
    id: u32,
    tmin: f32,
) {
    let (e1, e2) = (tri.e1, tri.e2);
    let dx: &[f32; N] = p.dx[l0..l0 + N].try_into().unwrap();
    let dy: &[f32; N] = p.dy[l0..l0 + N].try_into().unwrap();
    let dz: &[f32; N] = p.dz[l0..l0 + N].try_into().unwrap();
    let mut hit = [false; N];
    let mut th = [0.0f32; N];
    let mut u = [0.0f32; N];
    let mut v = [0.0f32; N];
    for l in 0..N {
        let (x, y, z) = (dx[l], dy[l], dz[l]);
        // p = d × e2, det = e1 · p: glam's operation order.
        let px = y * e2.z - e2.y * z;
        let py = z * e2.x - e2.z * x;
        let pz = x * e2.y - e2.x * y;
        let det = e1.x * px + e1.y * py + e1.z * pz;
        let inv = 1.0 / det;
        let b1 = (s.x * px + s.y * py + s.z * pz) * inv;
        let b2 = (x * q.x + y * q.y + z * q.z) * inv;
        let t = e2q * inv;
        let ok_b1 = (0.0..=1.0).contains(&b1);
        let ok_b2 = !((b2 < 0.0) | (b1 + b2 > 1.0));
        let on = (bits >> l) & 1 != 0;
        hit[l] = on & (det != 0.0) & ok_b1 & ok_b2 & (t >= tmin);
        th[l] = t;
        u[l] = b1;
        v[l] = b2;
    }
    let tb: &mut [f32; N] = (&mut p.t[l0..l0 + N]).try_into().unwrap();
    let mut better = [false; N];
    for l in 0..N {
        better[l] = hit[l] & ((th[l] < tb[l]) | ((th[l] == tb[l]) & (id < p.tri[l0 + l])));
        tb[l] = if better[l] { th[l] } else { tb[l] };
    }
    for l in 0..N {
        let i = l0 + l;
        p.tri[i] = if better[l] { id } else { p.tri[i] };
        p.b1[i] = if better[l] { u[l] } else { p.b1[i] };
        p.b2[i] = if better[l] { v[l] } else { p.b2[i] };
    }
}

#[inline(always)]
fn trace_impl<K: Lanes>(
    bvh: &Bvh,
    pr: &Projection,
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
            for tri in &bvh.tris[e.node as usize..(e.node + e.count) as usize] {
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
        let mut list = [(0.0f32, 0usize, 0u64); WIDTH];
        let mut n = 0;
        for i in 0..WIDTH {
            if node.child[i] == EMPTY || cull.c0[i] > 7 || cull.depth[i] > far {
                continue;
            }
            let mm = m & rect_mask(cull.c0[i], cull.c1[i], cull.r0[i], cull.r1[i]);
            if mm == 0 {
                continue;
            }
            // Insert, keeping the list sorted by depth, far first.
            let d = cull.depth[i];
            let mut j = n;
            while j > 0 && list[j - 1].0 < d {
                list[j] = list[j - 1];
                j -= 1;
            }
            list[j] = (d, i, mm);
            n += 1;
        }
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

#[cfg(target_arch = "x86_64")]
mod x86 {
    //! The AVX2 and AVX-512 versions, in `std::arch` intrinsics. Every
    //! comparison mirrors [`PreTri::intersect`]'s, NaN cases included.

    use std::arch::x86_64::*;

    use glam::Vec3;

    use super::{LANES, Lanes, Packet, PreTri};

    /// The Möller–Trumbore arithmetic of [`PreTri::intersect`] on the
    /// lanes `l0..` of a packet, in one instruction set's intrinsics: the
    /// same operations in the same order at either width, so both kernels
    /// give the plain path's bits. Gives (det, b1, b2, t).
    macro_rules! mt_arith {
        ($p:ident, $l0:ident, $tri:ident, $s:ident, $q:ident, $e2q:ident,
         $load:ident, $set1:ident, $mul:ident, $add:ident, $sub:ident, $div:ident) => {{
            let dx = $load($p.dx.as_ptr().add($l0));
            let dy = $load($p.dy.as_ptr().add($l0));
            let dz = $load($p.dz.as_ptr().add($l0));
            let (e1, e2) = ($tri.e1, $tri.e2);
            let m = $mul;
            let px = $sub(m(dy, $set1(e2.z)), m($set1(e2.y), dz));
            let py = $sub(m(dz, $set1(e2.x)), m($set1(e2.z), dx));
            let pz = $sub(m(dx, $set1(e2.y)), m($set1(e2.x), dy));
            let det = $add(
                $add(m($set1(e1.x), px), m($set1(e1.y), py)),
                m($set1(e1.z), pz),
            );
            let inv = $div($set1(1.0), det);
            let b1 = m(
                $add(
                    $add(m($set1($s.x), px), m($set1($s.y), py)),
                    m($set1($s.z), pz),
                ),
                inv,
            );
            let b2 = m(
                $add(
                    $add(m(dx, $set1($q.x)), m(dy, $set1($q.y))),
                    m(dz, $set1($q.z)),
                ),
                inv,
            );
            let t = m($set1($e2q), inv);
            (det, b1, b2, t)
        }};
    }

    pub struct Avx2;
    pub struct Avx512;

    impl Lanes for Avx2 {
        const N: usize = 8;
        #[inline(always)]
        fn mt(
            p: &mut Packet,
            l0: usize,
            bits: u64,
            tri: &PreTri,
            s: Vec3,
            q: Vec3,
            e2q: f32,
            id: u32,
            tmin: f32,
        ) {
            // SAFETY: only reached from `trace_avx2`, on a CPU with AVX2;
            // `l0 + 8 <= 64` and the arrays are 64-byte aligned.
            unsafe { avx2_mt(p, l0, bits, tri, s, q, e2q, id, tmin) }
        }
        #[inline(always)]
        fn ge_mask(t: &[f32; LANES], x: f32) -> u64 {
            // SAFETY: as above.
            unsafe { avx2_ge_mask(t, x) }
        }
        #[inline(always)]
        fn max_t(t: &[f32; LANES]) -> f32 {
            // SAFETY: as above.
            unsafe { avx2_max_t(t) }
        }
    }

    impl Lanes for Avx512 {
        const N: usize = 16;
        #[inline(always)]
        fn mt(
            p: &mut Packet,
            l0: usize,
            bits: u64,
            tri: &PreTri,
            s: Vec3,
            q: Vec3,
            e2q: f32,
            id: u32,
            tmin: f32,
        ) {
            // SAFETY: only reached from `trace_avx512`, on a CPU with
            // AVX-512; `l0 + 16 <= 64` and the arrays are 64-byte aligned.
            unsafe { avx512_mt(p, l0, bits, tri, s, q, e2q, id, tmin) }
        }
        #[inline(always)]
        fn ge_mask(t: &[f32; LANES], x: f32) -> u64 {
            // SAFETY: as above.
            unsafe { avx512_ge_mask(t, x) }
        }
        #[inline(always)]
        fn max_t(t: &[f32; LANES]) -> f32 {
            // SAFETY: as above.
            unsafe { avx512_max_t(t) }
        }
    }

    #[inline]
    #[target_feature(enable = "avx2,fma")]
    #[allow(clippy::too_many_arguments)]
    pub unsafe fn avx2_mt(
        p: &mut Packet,
        l0: usize,
        bits: u64,
        tri: &PreTri,
        s: Vec3,
        q: Vec3,
        e2q: f32,
        id: u32,
        tmin: f32,
    ) {
        unsafe {
            let (det, b1, b2, t) = mt_arith!(
                p,
                l0,
                tri,
                s,
                q,
                e2q,
                _mm256_load_ps,
                _mm256_set1_ps,
                _mm256_mul_ps,
                _mm256_add_ps,
                _mm256_sub_ps,
                _mm256_div_ps
            );
            let zero = _mm256_setzero_ps();
            let one = _mm256_set1_ps(1.0);
            let lane_bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
            let on = _mm256_cmpeq_epi32(
                _mm256_and_si256(_mm256_set1_epi32(((bits & 0xFF) as i32) & 0xFF), lane_bits),
                lane_bits,
            );
            let mut ok = _mm256_and_ps(
                _mm256_castsi256_ps(on),
                _mm256_cmp_ps::<_CMP_NEQ_UQ>(det, zero),
            );
            ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_GE_OQ>(b1, zero));
            ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_LE_OQ>(b1, one));
            ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_NLT_UQ>(b2, zero));
            ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_NGT_UQ>(_mm256_add_ps(b1, b2), one));
            ok = _mm256_and_ps(ok, _mm256_cmp_ps::<_CMP_GE_OQ>(t, _mm256_set1_ps(tmin)));
            if _mm256_movemask_ps(ok) == 0 {
                return;
            }
            let tb = _mm256_load_ps(p.t.as_ptr().add(l0));
            let ib = _mm256_load_si256(p.tri.as_ptr().add(l0) as *const __m256i);
            // id < ib, unsigned: flip the sign bits and compare signed.
            let flip = _mm256_set1_epi32(i32::MIN);
            let id_lt = _mm256_cmpgt_epi32(
                _mm256_xor_si256(ib, flip),
                _mm256_xor_si256(_mm256_set1_epi32(id as i32), flip),
            );
            let tie = _mm256_and_ps(
                _mm256_cmp_ps::<_CMP_EQ_OQ>(t, tb),
                _mm256_castsi256_ps(id_lt),
            );
            let better = _mm256_and_ps(ok, _mm256_or_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(t, tb), tie));
            _mm256_store_ps(p.t.as_mut_ptr().add(l0), _mm256_blendv_ps(tb, t, better));
            let ids = _mm256_castps_si256(_mm256_blendv_ps(
                _mm256_castsi256_ps(ib),
                _mm256_castsi256_ps(_mm256_set1_epi32(id as i32)),
                better,
            ));
            _mm256_store_si256(p.tri.as_mut_ptr().add(l0) as *mut __m256i, ids);
            let pb1 = p.b1.as_mut_ptr().add(l0);
            _mm256_store_ps(pb1, _mm256_blendv_ps(_mm256_load_ps(pb1), b1, better));
            let pb2 = p.b2.as_mut_ptr().add(l0);
            _mm256_store_ps(pb2, _mm256_blendv_ps(_mm256_load_ps(pb2), b2, better));
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub unsafe fn avx2_ge_mask(t: &[f32; LANES], x: f32) -> u64 {
        unsafe {
            let xv = _mm256_set1_ps(x);
            let mut m = 0u64;
            for c in 0..8 {
                let v = _mm256_loadu_ps(t.as_ptr().add(8 * c));
                m |= (_mm256_movemask_ps(_mm256_cmp_ps::<_CMP_GE_OQ>(v, xv)) as u64 & 0xFF)
                    << (8 * c);
            }
            m
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    pub unsafe fn avx2_max_t(t: &[f32; LANES]) -> f32 {
        unsafe {
            let mut v = _mm256_loadu_ps(t.as_ptr());
            for c in 1..8 {
                v = _mm256_max_ps(v, _mm256_loadu_ps(t.as_ptr().add(8 * c)));
            }
            let h = _mm_max_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps::<1>(v));
            let h = _mm_max_ps(h, _mm_movehl_ps(h, h));
            let h = _mm_max_ss(h, _mm_shuffle_ps::<1>(h, h));
            _mm_cvtss_f32(h)
        }
    }

    #[inline]
    #[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
    #[allow(clippy::too_many_arguments)]
    pub unsafe fn avx512_mt(
        p: &mut Packet,
        l0: usize,
        bits: u64,
        tri: &PreTri,
        s: Vec3,
        q: Vec3,
        e2q: f32,
        id: u32,
        tmin: f32,
    ) {
        unsafe {
            let (det, b1, b2, t) = mt_arith!(
                p,
                l0,
                tri,
                s,
                q,
                e2q,
                _mm512_load_ps,
                _mm512_set1_ps,
                _mm512_mul_ps,
                _mm512_add_ps,
                _mm512_sub_ps,
                _mm512_div_ps
            );
            let zero = _mm512_setzero_ps();
            let one = _mm512_set1_ps(1.0);
            let mut ok: __mmask16 = (bits & 0xFFFF) as u16;
            ok = _mm512_mask_cmp_ps_mask::<_CMP_NEQ_UQ>(ok, det, zero);
            ok = _mm512_mask_cmp_ps_mask::<_CMP_GE_OQ>(ok, b1, zero);
            ok = _mm512_mask_cmp_ps_mask::<_CMP_LE_OQ>(ok, b1, one);
            ok = _mm512_mask_cmp_ps_mask::<_CMP_NLT_UQ>(ok, b2, zero);
            ok = _mm512_mask_cmp_ps_mask::<_CMP_NGT_UQ>(ok, _mm512_add_ps(b1, b2), one);
            ok = _mm512_mask_cmp_ps_mask::<_CMP_GE_OQ>(ok, t, _mm512_set1_ps(tmin));
            if ok == 0 {
                return;
            }
            let tb = _mm512_load_ps(p.t.as_ptr().add(l0));
            let ib = _mm512_load_si512(p.tri.as_ptr().add(l0) as *const __m512i);
            let idv = _mm512_set1_epi32(id as i32);
            let lt = _mm512_mask_cmp_ps_mask::<_CMP_LT_OQ>(ok, t, tb);
            let eq = _mm512_mask_cmp_ps_mask::<_CMP_EQ_OQ>(ok, t, tb);
            let tie = _mm512_mask_cmplt_epu32_mask(eq, idv, ib);
            let better = lt | tie;
            _mm512_mask_store_ps(p.t.as_mut_ptr().add(l0), better, t);
            _mm512_mask_store_epi32(p.tri.as_mut_ptr().add(l0) as *mut i32, better, idv);
            _mm512_mask_store_ps(p.b1.as_mut_ptr().add(l0), better, b1);
            _mm512_mask_store_ps(p.b2.as_mut_ptr().add(l0), better, b2);
        }
    }

    #[inline]
    #[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
    pub unsafe fn avx512_ge_mask(t: &[f32; LANES], x: f32) -> u64 {
        unsafe {
            let xv = _mm512_set1_ps(x);
            let mut m = 0u64;
            for c in 0..4 {
                let v = _mm512_loadu_ps(t.as_ptr().add(16 * c));
                m |= (_mm512_cmp_ps_mask::<_CMP_GE_OQ>(v, xv) as u64) << (16 * c);
            }
            m
        }
    }

    #[inline]
    #[target_feature(enable = "avx512f,avx512vl,avx512bw,avx512dq")]
    pub unsafe fn avx512_max_t(t: &[f32; LANES]) -> f32 {
        unsafe {
            let a = _mm512_max_ps(
                _mm512_loadu_ps(t.as_ptr()),
                _mm512_loadu_ps(t.as_ptr().add(16)),
            );
            let b = _mm512_max_ps(
                _mm512_loadu_ps(t.as_ptr().add(32)),
                _mm512_loadu_ps(t.as_ptr().add(48)),
            );
            _mm512_reduce_max_ps(_mm512_max_ps(a, b))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rect_masks_cover_exactly_the_rectangle() {
        for c0 in 0..8 {
            for c1 in c0..8 {
                for r0 in 0..8 {
                    for r1 in r0..8 {
                        let m = rect_mask(c0, c1, r0, r1);
                        for lane in 0..64 {
                            let (r, c) = (lane / 8, lane % 8);
                            let inside = (c0..=c1).contains(&c) && (r0..=r1).contains(&r);
                            assert_eq!((m >> lane) & 1 == 1, inside, "{c0} {c1} {r0} {r1} {lane}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn lane_masks_by_depth() {
        let mut t = [1.0f32; LANES];
        t[3] = 5.0;
        t[63] = 7.0;
        assert_eq!(Portable::ge_mask(&t, 2.0), (1 << 3) | (1 << 63));
        assert_eq!(Portable::ge_mask(&t, 1.0), u64::MAX);
        assert_eq!(Portable::max_t(&t), 7.0);
        #[cfg(target_arch = "x86_64")]
        {
            if Simd::Avx2.available() {
                // SAFETY: checked.
                unsafe {
                    assert_eq!(x86::avx2_ge_mask(&t, 2.0), (1 << 3) | (1 << 63));
                    assert_eq!(x86::avx2_max_t(&t), 7.0);
                }
            }
            if Simd::Avx512.available() {
                // SAFETY: checked.
                unsafe {
                    assert_eq!(x86::avx512_ge_mask(&t, 2.0), (1 << 3) | (1 << 63));
                    assert_eq!(x86::avx512_max_t(&t), 7.0);
                }
            }
        }
    }
}
