//! Stage (a) of the shading pass in lanes, for Phong without textures:
//! the surfaces of a batch's hits made straight into [`PhongLanes`], eight
//! records at a time (one AVX2 register of f32 per quantity).
//!
//! Per run of eight lanes the triangles' corners, face normals and
//! barycentrics are gathered (each record reads its own triangle: by
//! 16-byte loads transposed into lanes where the CPU has AVX2,
//! [`Sources::gather_avx2`], else a scalar loop), then position, normal and view direction are blended,
//! renormalized and made for all eight with [`Shader::surface`]'s own f32
//! operations in the same order (glam's `interpolate` and
//! `normalize_or_zero`, [`Viewer::toward`]): each lane holds the same
//! bits as [`PhongLanes::load`] of the scalar surface, so the colours are
//! the same bits too. Where the eight records share a material (the
//! common case) its terms are copied once.

use super::lanes::has_avx2;
use super::occluder::LANES as N;
use super::{PhongLanes, Shader};
use crate::camera::Viewer;
use crate::geometry::Geometry;

/// A batch's hits as lanes: record `r`'s triangle and the barycentric
/// weights of its corners 1 and 2 at `[r]` (the lanes of the records to
/// load are named by a mask; the others are not read).
#[derive(Debug, Clone, Copy)]
pub struct HitLanes<'a> {
    pub tri: &'a [u32; N],
    pub b1: &'a [f32; N],
    pub b2: &'a [f32; N],
}

/// Lanes made together.
const W: usize = 8;

/// A run of [`W`] records' triangles, gathered: corner `k`'s position
/// and vertex normal, component `c`, at `[3k + c]`; the face normal and
/// the barycentrics of corners 1 and 2.
#[derive(Clone, Copy)]
struct Corners {
    p: [[f32; W]; 9],
    n: [[f32; W]; 9],
    ng: [[f32; W]; 3],
    b1: [f32; W],
    b2: [f32; W],
    material: [u32; W],
}

impl Corners {
    const ZERO: Corners = Corners {
        p: [[0.0; W]; 9],
        n: [[0.0; W]; 9],
        ng: [[0.0; W]; 3],
        b1: [0.0; W],
        b2: [0.0; W],
        material: [0; W],
    };
}

/// The geometry a run's corners are read from: the triangles, their
/// vertices' positions and normals (as many of each), face normals and
/// material ids.
#[derive(Clone, Copy)]
struct Sources<'a> {
    tris: &'a [[u32; 3]],
    positions: &'a [glam::Vec3],
    normals: &'a [glam::Vec3],
    face_normals: &'a [glam::Vec3],
    materials: &'a [u32],
}

impl<'a> Sources<'a> {
    fn of(g: &'a Geometry) -> Self {
        Sources {
            tris: &g.triangles,
            positions: &g.positions,
            // One bounds check per vertex for both arrays (one per position).
            normals: &g.normals[..g.positions.len()],
            face_normals: &g.face_normals,
            materials: &g.materials,
        }
    }

    /// Fills `cs` from the records of `mask` in run `base..base + W` of
    /// `hits`: each record's triangle's corners, face normal, material and
    /// barycentrics in its lane. Lanes without a record keep what they
    /// held, but for their barycentrics (not read).
    #[inline(always)]
    fn gather(&self, cs: &mut Corners, hits: HitLanes, base: usize, mask: u8) {
        cs.b1.copy_from_slice(&hits.b1[base..base + W]);
        cs.b2.copy_from_slice(&hits.b2[base..base + W]);
        for j in 0..W {
            if mask >> j & 1 == 0 {
                continue;
            }
            let t = hits.tri[base + j] as usize;
            for (k, v) in self.tris[t].into_iter().enumerate() {
                let (p, n) = (self.positions[v as usize], self.normals[v as usize]);
                (cs.p[3 * k][j], cs.p[3 * k + 1][j], cs.p[3 * k + 2][j]) = (p.x, p.y, p.z);
                (cs.n[3 * k][j], cs.n[3 * k + 1][j], cs.n[3 * k + 2][j]) = (n.x, n.y, n.z);
            }
            let ng = self.face_normals[t];
            (cs.ng[0][j], cs.ng[1][j], cs.ng[2][j]) = (ng.x, ng.y, ng.z);
            cs.material[j] = self.materials[t];
        }
    }

    /// [`Sources::gather`] in registers: each vertex or face normal is one
    /// 16-byte load (x, y, z and a value not used), and eight of them are
    /// transposed into x, y and z lanes; a lane without a record reads the
    /// first record's triangle. (AVX2's gather instructions would do the
    /// same in fewer instructions, but measured slower than scalar loads
    /// on this project's machine.)
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn gather_avx2(&self, cs: &mut Corners, hits: HitLanes, base: usize, mask: u8) {
        cs.b1.copy_from_slice(&hits.b1[base..base + W]);
        cs.b2.copy_from_slice(&hits.b2[base..base + W]);
        let run: &[u32; W] = hits.tri[base..base + W].try_into().unwrap();
        let first = run[mask.trailing_zeros() as usize];
        let mut t = [0usize; W];
        for j in 0..W {
            // No branch: a select per lane.
            t[j] = if mask >> j & 1 == 1 { run[j] } else { first } as usize;
        }
        if t.iter().all(|&x| x == t[0]) {
            // One triangle for the run (the common case where triangles
            // cover many pixels): its corners once, in every lane.
            return self.gather_one(cs, t[0]);
        }
        let corners = picked(self.tris, t);
        for k in 0..3 {
            let v = corners.map(|c| c[k] as usize);
            let [x, y, z] = transposed(loads3(self.positions, v));
            (cs.p[3 * k], cs.p[3 * k + 1], cs.p[3 * k + 2]) = (x, y, z);
            let [x, y, z] = transposed(loads3(self.normals, v));
            (cs.n[3 * k], cs.n[3 * k + 1], cs.n[3 * k + 2]) = (x, y, z);
        }
        cs.ng = transposed(loads3(self.face_normals, t));
        cs.material = picked(self.materials, t);
    }
}

impl Sources<'_> {
    /// [`Sources::gather`]'s corners, face normal and material of
    /// triangle `t` in every lane (the barycentrics are left as they are).
    #[inline(always)]
    fn gather_one(&self, cs: &mut Corners, t: usize) {
        for (k, v) in self.tris[t].into_iter().enumerate() {
            let (p, n) = (self.positions[v as usize], self.normals[v as usize]);
            for (c, (p, n)) in [(p.x, n.x), (p.y, n.y), (p.z, n.z)].into_iter().enumerate() {
                (cs.p[3 * k + c], cs.n[3 * k + c]) = ([p; W], [n; W]);
            }
        }
        let ng = self.face_normals[t];
        cs.ng = [[ng.x; W], [ng.y; W], [ng.z; W]];
        cs.material = [self.materials[t]; W];
    }
}

/// `a[i]` for each of the eight `i`, with one bounds check for all.
#[inline(always)]
fn picked<T: Copy>(a: &[T], i: [usize; W]) -> [T; W] {
    let last = i.iter().fold(0, |m, &i| m.max(i));
    assert!(last < a.len(), "index {last} out of {} elements", a.len());
    // SAFETY: every index is at most `last`, inside the slice.
    i.map(|i| unsafe { *a.get_unchecked(i) })
}

/// [`load3`] of `a[i]` for each of the eight `i`: with one bounds check
/// for all where none of them is the array's last element.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn loads3(a: &[glam::Vec3], i: [usize; W]) -> [std::arch::x86_64::__m128; W] {
    use std::arch::x86_64::*;
    let last = i.iter().fold(0, |m, &i| m.max(i));
    if last + 1 < a.len() {
        // SAFETY: a[i] and a[i + 1] are in the array for every i (at most
        // `last`): the 16 bytes from a[i] are too.
        i.map(|i| unsafe { _mm_loadu_ps(a.as_ptr().add(i).cast()) })
    } else {
        i.map(|i| load3(a, i))
    }
}

/// `a[i]` as (x, y, z, ·): one 16-byte load where a value follows it in
/// the array, else (the last) three.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn load3(a: &[glam::Vec3], i: usize) -> std::arch::x86_64::__m128 {
    use std::arch::x86_64::*;
    if i + 1 < a.len() {
        // SAFETY: a[i] and a[i + 1] are in the array: the 16 bytes from
        // a[i] (12 bytes each, packed f32) are too.
        unsafe { _mm_loadu_ps(a.as_ptr().add(i).cast()) }
    } else {
        let v = a[i];
        _mm_setr_ps(v.x, v.y, v.z, 0.0)
    }
}

/// Eight (x, y, z, ·) as the lanes of x, of y and of z.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn transposed(r: [std::arch::x86_64::__m128; W]) -> [[f32; W]; 3] {
    use std::arch::x86_64::*;
    // Lane j in the low half, lane j + 4 in the high half.
    let a = [0, 1, 2, 3].map(|j| _mm256_set_m128(r[j + 4], r[j]));
    let lo01 = _mm256_unpacklo_ps(a[0], a[1]); // x0 x1 y0 y1
    let hi01 = _mm256_unpackhi_ps(a[0], a[1]); // z0 z1 · ·
    let lo23 = _mm256_unpacklo_ps(a[2], a[3]); // x2 x3 y2 y3
    let hi23 = _mm256_unpackhi_ps(a[2], a[3]); // z2 z3 · ·
    let xyz = [
        _mm256_shuffle_ps::<0x44>(lo01, lo23),
        _mm256_shuffle_ps::<0xEE>(lo01, lo23),
        _mm256_shuffle_ps::<0x44>(hi01, hi23),
    ];
    let mut out = [[0.0; W]; 3];
    for (o, v) in out.iter_mut().zip(xyz) {
        // SAFETY: eight f32 into an array of eight.
        unsafe { _mm256_storeu_ps(o.as_mut_ptr(), v) };
    }
    out
}

/// glam's `normalize_or_zero` of (x, y, z): the same operations.
#[inline(always)]
fn unit_or_zero(x: f32, y: f32, z: f32) -> [f32; 3] {
    let rcp = 1.0 / (x * x + y * y + z * z).sqrt();
    // No short circuit: a select per component, in SIMD.
    // is_finite() & (rcp > 0), as two comparisons (is_finite is integer
    // work on the bits, which keeps the loop from being SIMD).
    let ok = (rcp > 0.0) & (rcp < f32::INFINITY);
    [x, y, z].map(|c| if ok { c * rcp } else { 0.0 })
}

impl PhongLanes {
    /// Loads the surface of each hit `r` of `hits` with bit `r` of `lanes`
    /// set into lane `r`, and `key(r)` as its area-light key (where
    /// some light reads keys: jittered area lights): what
    /// [`Shader::surface`] (Phong, no textures) and then
    /// [`PhongLanes::load`] give it, the same bits. Other lanes hold
    /// values that are not read.
    pub fn load_hits(
        &mut self,
        shader: &Shader,
        hits: HitLanes,
        lanes: u64,
        key: Option<impl Fn(usize) -> u64>,
    ) {
        #[cfg(target_arch = "x86_64")]
        if has_avx2() {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.load_hits_avx2(shader, hits, lanes, key) };
        }
        self.load_hits_any(shader, hits, lanes, key, false)
    }

    /// [`PhongLanes::load_hits`] built for AVX2 (the same operations, no
    /// fused multiply-adds: the same bits).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn load_hits_avx2(
        &mut self,
        shader: &Shader,
        hits: HitLanes,
        lanes: u64,
        key: Option<impl Fn(usize) -> u64>,
    ) {
        self.load_hits_any(shader, hits, lanes, key, true)
    }

    /// [`PhongLanes::load_hits`], the corners gathered by
    /// [`Sources::gather_avx2`] when `avx2` (the caller is built for it).
    #[inline(always)]
    fn load_hits_any(
        &mut self,
        shader: &Shader,
        hits: HitLanes,
        lanes: u64,
        key: Option<impl Fn(usize) -> u64>,
        avx2: bool,
    ) {
        let src = Sources::of(shader.geometry);
        // Lanes without a record keep the values of an earlier run: read
        // by nothing.
        let mut cs = Corners::ZERO;
        for run in 0..N / W {
            let base = run * W;
            let mask = (lanes >> base) as u8;
            if mask == 0 {
                continue;
            }
            match avx2 {
                // SAFETY: `avx2` only from `load_hits_avx2`, which runs
                // on a CPU with AVX2.
                #[cfg(target_arch = "x86_64")]
                true => unsafe { src.gather_avx2(&mut cs, hits, base, mask) },
                _ => src.gather(&mut cs, hits, base, mask),
            }
            if let Some(key) = &key {
                for j in 0..W {
                    if mask >> j & 1 == 1 {
                        self.keys[base + j] = key(base + j);
                    }
                }
            }
            self.blend_run(base, &cs, shader.lighting.viewer);
            self.terms_run(base, mask, &cs, shader);
        }
    }

    /// Position, shading and geometric normal and view direction of lanes
    /// `base..base + W` from their gathered corners.
    #[inline(always)]
    fn blend_run(&mut self, base: usize, cs: &Corners, viewer: Viewer) {
        // Made in arrays of W, then copied into the lanes (fixed-size
        // loops: SIMD without bounds checks).
        let (mut p, mut n) = ([[0.0; W]; 3], [[0.0; W]; 3]);
        for j in 0..W {
            let (b1, b2) = (cs.b1[j], cs.b2[j]);
            let b0 = 1.0 - b1 - b2;
            // interpolate(): a0·b0 + a1·b1 + a2·b2, per component.
            let blend =
                |a: &[[f32; W]; 9], c: usize| a[c][j] * b0 + a[3 + c][j] * b1 + a[6 + c][j] * b2;
            [p[0][j], p[1][j], p[2][j]] = [blend(&cs.p, 0), blend(&cs.p, 1), blend(&cs.p, 2)];
            [n[0][j], n[1][j], n[2][j]] =
                unit_or_zero(blend(&cs.n, 0), blend(&cs.n, 1), blend(&cs.n, 2));
        }
        let run = base..base + W;
        for (to, from) in [(&mut self.p, &p), (&mut self.n, &n), (&mut self.ng, &cs.ng)] {
            to.x[run.clone()].copy_from_slice(&from[0]);
            to.y[run.clone()].copy_from_slice(&from[1]);
            to.z[run.clone()].copy_from_slice(&from[2]);
        }
        match viewer {
            Viewer::At(eye) => {
                let run = |a: &[f32; N]| -> [f32; W] { a[base..base + W].try_into().unwrap() };
                let (px, py, pz) = (run(&self.p.x), run(&self.p.y), run(&self.p.z));
                let mut v = [[0.0; W]; 3];
                for j in 0..W {
                    let (x, y, z) = (eye.x - px[j], eye.y - py[j], eye.z - pz[j]);
                    [v[0][j], v[1][j], v[2][j]] = unit_or_zero(x, y, z);
                }
                self.v.x[base..base + W].copy_from_slice(&v[0]);
                self.v.y[base..base + W].copy_from_slice(&v[1]);
                self.v.z[base..base + W].copy_from_slice(&v[2]);
            }
            Viewer::Along(v) => {
                for i in base..base + W {
                    (self.v.x[i], self.v.y[i], self.v.z[i]) = (v.x, v.y, v.z);
                }
            }
        }
    }

    /// The material terms of lanes `base..base + W` (the records of
    /// `mask`): one material's terms for all eight where they share it.
    #[inline(always)]
    fn terms_run(&mut self, base: usize, mask: u8, cs: &Corners, shader: &Shader) {
        let first = cs.material[mask.trailing_zeros() as usize];
        let shared = (0..W).all(|j| mask >> j & 1 == 0 || cs.material[j] == first);
        let terms = &shader.terms;
        let mut put = |i: usize, m: u32| {
            let t = &terms[m as usize];
            self.ka.set(i, t.ka);
            self.kd.set(i, t.kd);
            self.ks.set(i, t.ks);
            self.shininess[i] = t.shininess;
            self.glossy[i] = t.ks != glam::Vec3::ZERO;
        };
        if !shared {
            return (0..W).for_each(|j| put(base + j, cs.material[j]));
        }
        let t = &terms[first as usize];
        let run = base..base + W;
        for (l, v) in [
            (&mut self.ka, t.ka),
            (&mut self.kd, t.kd),
            (&mut self.ks, t.ks),
        ] {
            l.x[run.clone()].fill(v.x);
            l.y[run.clone()].fill(v.y);
            l.z[run.clone()].fill(v.z);
        }
        self.shininess[run.clone()].fill(t.shininess);
        self.glossy[run].fill(t.ks != glam::Vec3::ZERO);
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn loads_transpose_into_lanes_up_to_the_last_vertex() {
        if !has_avx2() {
            return;
        }
        let a: Vec<Vec3> = (0..9)
            .map(|i| Vec3::new(i as f32, 10.0 + i as f32, -(i as f32)))
            .collect();
        // The last element (8) takes the three-value path.
        let picks = [8, 0, 3, 8, 7, 1, 5, 2];
        // SAFETY: the CPU has AVX2 (checked above).
        let [x, y, z] = unsafe { transposed(picks.map(|i| load3(&a, i))) };
        for (j, &i) in picks.iter().enumerate() {
            assert_eq!((x[j], y[j], z[j]), (a[i].x, a[i].y, a[i].z), "lane {j}");
        }
    }
}
