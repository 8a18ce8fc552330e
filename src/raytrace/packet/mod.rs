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
//! path's Möller–Trumbore arithmetic ([`PreTri::intersect`](super::bvh::PreTri::intersect)), the same
//! operations in the same order, eight or sixteen rays at a time, and the
//! same rule (nearest `t`, ties to the lower triangle id) picks the hit.
//! Hence the same triangle and bit-identical `t`, `b1`, `b2`.
//!
//! The kernel is written once over fixed-size lane arrays and compiled
//! three times: for AVX-512 (16 lanes per triangle test), AVX2 (8 lanes)
//! and the portable baseline (8 lanes, whatever the compiler makes of
//! them), chosen at run time by [`Simd::detect`].
//!
//! Files: `simd` (which kernel this CPU runs), `projection` (the
//! camera and film as the culling sees them), `cull` (a node's child
//! boxes projected to lane masks), `traverse` (the packet traversal),
//! `lanes` (the lane-parallel pieces, portable) and `x86` (the AVX2 and
//! AVX-512 versions of those pieces).

mod cull;
#[cfg(test)]
mod kernel_tests;
mod lanes;
mod projection;
mod simd;
mod traverse;
#[cfg(target_arch = "x86_64")]
mod x86;
#[cfg(target_arch = "x86_64")]
mod x86_packed;

use glam::Vec3;

use super::bvh::RayHitInfo;
use crate::camera::{FilmMap, Lens};
pub use projection::CullProjection;
pub use simd::Simd;
pub(crate) use traverse::prefetch;
pub use traverse::trace;

/// Side of a packet in pixels.
pub const SIDE: usize = 8;
/// Rays in a packet.
pub const LANES: usize = SIDE * SIDE;
/// Triangle id of a lane without a hit.
pub const NO_HIT: u32 = u32::MAX;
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

    /// [`Packet::set_ray`] of lanes `8j .. 8j + w` (row `j`, `w` ≤ 8)
    /// of a packet just [`reset`](Packet::reset), toward the film
    /// positions `(sx[i], sy[i])` through `film` ([`FilmMap::direction`]),
    /// the row's eight at once.
    #[inline(always)]
    pub fn set_row(
        &mut self,
        film: &FilmMap,
        j: usize,
        w: usize,
        (sx, sy): (&[f32; SIDE], &[f32; SIDE]),
        tmax: f32,
    ) {
        let row = j * SIDE..(j + 1) * SIDE;
        let [dx, dy, dz] = directions(film, sx, sy);
        self.dx[row.clone()].copy_from_slice(&dx);
        self.dy[row.clone()].copy_from_slice(&dy);
        self.dz[row.clone()].copy_from_slice(&dz);
        self.b1[row.clone()].fill(0.0);
        self.b2[row.clone()].fill(0.0);
        self.t[row.start..row.start + w].fill(tmax);
        self.active |= ((1u64 << w) - 1) << row.start;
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

/// [`FilmMap::direction`] of eight film positions `(sx[i], sy[i])` at
/// once, as x, y and z lanes (the same operations).
#[inline(always)]
fn directions(film: &FilmMap, sx: &[f32; SIDE], sy: &[f32; SIDE]) -> [[f32; SIDE]; 3] {
    let f = film.frame();
    let (r, u, f) = (f.right, f.up, f.forward);
    let Lens::Perspective { scale_x, scale_y } = film.lens() else {
        return [[f.x; SIDE], [f.y; SIDE], [f.z; SIDE]];
    };
    let (mut ex, mut ey) = ([0.0; SIDE], [0.0; SIDE]);
    for i in 0..SIDE {
        let (x, y) = film.ndc(sx[i], sy[i]);
        (ex[i], ey[i]) = (x * scale_x, y * scale_y);
    }
    // right·ex + up·ey + forward, a component at a time (plain loops
    // over the lanes: they compile to one vector operation each).
    let mut d = [[0.0; SIDE]; 3];
    for (d, (r, u, f)) in d
        .iter_mut()
        .zip([(r.x, u.x, f.x), (r.y, u.y, f.y), (r.z, u.z, f.z)])
    {
        for i in 0..SIDE {
            d[i] = r * ex[i] + u * ey[i] + f;
        }
    }
    d
}

/// Reusable per-thread traversal stack.
#[derive(Debug, Default)]
pub struct Scratch {
    pub(super) stack: Vec<Entry>,
}

/// A node or leaf waiting on the traversal stack.
#[derive(Debug, Clone, Copy)]
pub(super) struct Entry {
    /// Wide node index, or first triangle of a leaf.
    pub(super) node: u32,
    /// Triangles of a leaf, 0 for an inner node.
    pub(super) count: u32,
    /// Lanes that may reach it.
    pub(super) mask: u64,
    /// Lanes whose best `t` is below this cannot hit anything in it.
    pub(super) depth: f32,
}

#[cfg(test)]
mod tests {
    use super::lanes::{Lanes, Portable};
    use super::*;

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

    /// The packed leaf test (AVX-512) against the plain block-by-block
    /// one: random rays, triangles and lane masks of at most 16 lanes
    /// over several blocks; the packets must end with the same bits.
    #[test]
    fn packed_leaf_matches_block_by_block() {
        #[cfg(target_arch = "x86_64")]
        if Simd::Avx512.available() {
            use crate::raytrace::tri::PreTri;
            use crate::sampling::mix64;
            let mut k = 5u64;
            let mut r = || {
                k += 1;
                (mix64(k) >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
            };
            let o = Vec3::new(0.1, -0.2, 3.0);
            let mut hits = 0;
            for round in 0..400 {
                let mut a = Packet::default();
                a.reset(0, 0);
                for lane in 0..LANES {
                    let d = Vec3::new(r() * 0.3, r() * 0.3, -1.0).normalize();
                    a.set_ray(lane, d, 10.0);
                }
                // Some lanes already hold a hit (ties included).
                for lane in (round % 5..LANES).step_by(7) {
                    (a.t[lane], a.tri[lane]) = (3.0 + r().abs(), 3);
                }
                let tris: Vec<PreTri> = (0..1 + round % 8)
                    .map(|i| {
                        let c = Vec3::new(r() * 0.8, r() * 0.8, r() * 0.5);
                        let mut t = PreTri::new([
                            c,
                            c + Vec3::new(r(), r(), r()),
                            c + Vec3::new(r(), r(), r()),
                        ]);
                        t.id = (i * 3) as u32;
                        t
                    })
                    .collect();
                let (mut m, mut j) = (0u64, round as u64 * 1000);
                while m.count_ones() < 1 + (round % 16) as u32 {
                    m |= 1 << (mix64(j) % 64);
                    j += 1;
                }
                let mut b = a.clone();
                // SAFETY: checked above; `m` has at most 16 lanes.
                unsafe { x86::avx512_mt_packed(&mut a, m, &tris, o, 0.0) };
                for tri in &tris {
                    let s = o - tri.v0;
                    let q = s.cross(tri.e1);
                    for l0 in (0..LANES).step_by(16) {
                        // SAFETY: as above.
                        unsafe {
                            x86::avx512_mt(
                                &mut b,
                                l0,
                                (m >> l0) & 0xFFFF,
                                tri,
                                s,
                                q,
                                tri.e2.dot(q),
                                tri.id,
                                0.0,
                            )
                        };
                    }
                }
                for lane in 0..LANES {
                    let bits = |p: &Packet| {
                        (
                            p.t[lane].to_bits(),
                            p.tri[lane],
                            p.b1[lane].to_bits(),
                            p.b2[lane].to_bits(),
                        )
                    };
                    assert_eq!(bits(&a), bits(&b), "round {round} lane {lane}");
                    hits += usize::from(a.tri[lane] != NO_HIT && a.tri[lane] != 3);
                }
            }
            // Enough lanes hit something for the comparison to mean much.
            assert!(hits > 200, "{hits}");
        }
    }
}
