//! The Phong equation over a batch of records at once, in lanes: each
//! quantity of the equation is an array of [`N`] values, one per record,
//! and every step is a loop over the array that the compiler turns into
//! SIMD (SSE2, or AVX2 where the CPU has it: [`PhongLanes::eval`]).
//!
//! The steps are [`phong::direct`](super::phong::direct)'s and
//! [`lights`](super::lights)' own f32 operations, in the same order, with
//! the same [`phong::spec_pow`](super::phong::spec_pow): a record's colour
//! is the same bits as [`Lighting::eval`](super::Lighting::eval) gives it
//! alone, whichever lane it sits in. Light points are made per lane
//! (jittered area points are per shading point, docs/conventions.md
//! "Lights"); the per-light constants (corner, edges, strata, the seed's
//! hash) are made once per light and batch. Shadow queries toward one
//! light point go to the occluder together, as lanes
//! ([`Occluder::occluded_lanes`]).

use glam::Vec3;

use super::lights::{SampleKey, area_sample_count, spot_factor};
use super::occluder::{LANES as N, Lanes3, Occluder, QueryLanes};
use super::phong::spec_pow;
use super::{Lighting, Surface};
use crate::sampling;
use crate::scene::{Light, LightKind};
use crate::settings::AreaSampling;

/// One batch's records as lanes, and the lighting's scratch; kept by the
/// batch so that nothing is allocated per record or per batch.
#[derive(Debug, Clone)]
pub struct PhongLanes {
    pub(super) p: Lanes3,
    pub(super) n: Lanes3,
    pub(super) ng: Lanes3,
    pub(super) v: Lanes3,
    pub(super) ka: Lanes3,
    pub(super) kd: Lanes3,
    pub(super) ks: Lanes3,
    pub(super) shininess: [f32; N],
    /// Whether Ks ≠ 0 (the specular term is skipped where it is 0).
    pub(super) glossy: [bool; N],
    /// Each lane's area-light key.
    pub(super) keys: [u64; N],
    /// Each lane's hash prefix of (seed, key), for jittered area points.
    prefix: [u64; N],
    /// Each lane's share of the current light point (its cone factor or
    /// 1/point count) before attenuation.
    share: [f32; N],
    /// Whether the current point reaches each lane (unblocked, inside
    /// the cone).
    lit: [bool; N],
    /// The colour sum so far.
    c: Lanes3,
    /// The current light's sum over its points.
    sum: Lanes3,
    /// The current light point's direction and distance, per lane.
    dir: Lanes3,
    dist: [f32; N],
    /// The current point's weight per lane (its share of the light times
    /// attenuation and cone factor), 0 where no light arrives.
    k: [f32; N],
    /// The current point's term per lane.
    term: Lanes3,
    /// R·V per lane, whether the lane has a highlight, and its power.
    r_dot_v: [f32; N],
    spec: [bool; N],
    pow: [f32; N],
}

/// Lanes whose highlight powers are taken together or skipped together.
const RUN: usize = 8;

impl Default for PhongLanes {
    fn default() -> Self {
        PhongLanes {
            p: Lanes3::ZERO,
            n: Lanes3::ZERO,
            ng: Lanes3::ZERO,
            v: Lanes3::ZERO,
            ka: Lanes3::ZERO,
            kd: Lanes3::ZERO,
            ks: Lanes3::ZERO,
            shininess: [1.0; N],
            glossy: [false; N],
            keys: [0; N],
            prefix: [0; N],
            share: [1.0; N],
            lit: [false; N],
            c: Lanes3::ZERO,
            sum: Lanes3::ZERO,
            dir: Lanes3::ZERO,
            dist: [1.0; N],
            k: [0.0; N],
            term: Lanes3::ZERO,
            r_dot_v: [0.0; N],
            spec: [false; N],
            pow: [0.0; N],
        }
    }
}

/// Whether the CPU runs the AVX2 build of [`PhongLanes::eval`].
pub(super) fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

impl PhongLanes {
    /// Loads record `i`'s surface and area-light key (lanes past the
    /// batch's records, and misses, keep whatever they held: their
    /// results are not read).
    #[inline(always)]
    pub fn load(&mut self, i: usize, s: &Surface, key: SampleKey) {
        let (pt, m) = (&s.point, &s.terms);
        self.p.set(i, pt.p);
        self.n.set(i, pt.n);
        self.ng.set(i, pt.ng);
        self.v.set(i, pt.v);
        self.ka.set(i, m.ka);
        self.kd.set(i, m.kd);
        self.ks.set(i, m.ks);
        self.shininess[i] = m.shininess;
        self.glossy[i] = m.ks != Vec3::ZERO;
        self.keys[i] = key.key;
    }

    /// Every lane's colour after [`PhongLanes::eval`] (lanes that were
    /// not evaluated hold whatever they held).
    #[inline(always)]
    pub fn colours(&self) -> &Lanes3 {
        &self.c
    }

    /// Lane `i`'s colour after [`PhongLanes::eval`].
    #[inline(always)]
    pub fn colour(&self, i: usize) -> Vec3 {
        self.c.get(i)
    }

    /// The whole equation in every lane: Ka·Ia plus every light, each
    /// light point's term where `occ` finds it unblocked (with `shadows`;
    /// else every point is lit). Bit `i` of `lanes` marks the records
    /// (whose shadow queries are asked); keys are pixel samples'.
    pub fn eval<O: Occluder>(&mut self, l: &Lighting, lanes: u64, shadows: bool, occ: &O) {
        #[cfg(target_arch = "x86_64")]
        if has_avx2() {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.eval_avx2(l, lanes, shadows, occ) };
        }
        self.eval_any(l, lanes, shadows, occ)
    }

    /// [`PhongLanes::eval`] built for AVX2 (the same operations: Rust
    /// fuses no multiply-add, so the same bits).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn eval_avx2<O: Occluder>(&mut self, l: &Lighting, lanes: u64, shadows: bool, occ: &O) {
        self.eval_any(l, lanes, shadows, occ)
    }

    #[inline(always)]
    fn eval_any<O: Occluder>(&mut self, l: &Lighting, lanes: u64, shadows: bool, occ: &O) {
        let ia = l.ambient;
        for i in 0..N {
            self.c.x[i] = self.ka.x[i] * ia.x;
            self.c.y[i] = self.ka.y[i] * ia.y;
            self.c.z[i] = self.ka.z[i] * ia.z;
        }
        let stream = SampleKey::pixel(0, 0, 1).stream;
        for (li, light) in l.lights.iter().enumerate() {
            self.light(light, l, stream + li as u64, lanes, shadows, occ);
        }
    }

    /// Adds `light`'s response to every lane; `dim` is its hash dimension
    /// (the key stream plus the light's index).
    #[inline(always)]
    fn light<O: Occluder>(
        &mut self,
        light: &Light,
        l: &Lighting,
        dim: u64,
        lanes: u64,
        shadows: bool,
        occ: &O,
    ) {
        match light.kind {
            LightKind::Directional { direction } => {
                for i in 0..N {
                    self.dir.set(i, direction);
                    self.dist[i] = f32::INFINITY;
                    // Id and Is as they are (·1 is exact).
                    self.k[i] = 1.0;
                }
                self.ask(lanes, shadows, occ);
                self.term(light);
                self.add_term(true);
            }
            LightKind::Point { position } => {
                self.toward_one(position);
                self.ask(lanes, shadows, occ);
                self.share = [1.0; N];
                self.weigh(light);
                self.term(light);
                self.add_term(true);
            }
            LightKind::Spot {
                position,
                axis,
                cos_inner,
                cos_outer,
            } => {
                self.toward_one(position);
                self.ask(lanes, shadows, occ);
                for i in 0..N {
                    let f = spot_factor(axis, cos_inner, cos_outer, self.p.get(i) - position);
                    self.share[i] = f;
                    self.lit[i] &= f != 0.0;
                }
                self.weigh(light);
                self.term(light);
                self.add_term(true);
            }
            LightKind::Area {
                center,
                edge_u,
                edge_v,
                samples,
            } => self.area(
                light,
                l,
                (center, edge_u, edge_v, samples),
                dim,
                lanes,
                shadows,
                occ,
            ),
        }
    }

    /// An area light: the sum over its points, each carrying 1/count of
    /// it (the grid's cell centres, or each lane's jittered points).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn area<O: Occluder>(
        &mut self,
        light: &Light,
        l: &Lighting,
        (center, edge_u, edge_v, samples): (Vec3, Vec3, Vec3, u32),
        dim: u64,
        lanes: u64,
        shadows: bool,
        occ: &O,
    ) {
        let count = area_sample_count(samples, l.sampling);
        let w = 1.0 / count as f32;
        let corner = center - 0.5 * edge_u - 0.5 * edge_v;
        let grid = (count as f64).sqrt() as u32;
        let inv = 1.0 / grid as f32;
        let strata = sampling::strata(count);
        let jittered = l.sampling == AreaSampling::Jittered;
        if jittered {
            for i in 0..N {
                self.prefix[i] = sampling::hash_prefix(l.seed, self.keys[i]);
            }
        }
        self.sum = Lanes3::ZERO;
        self.share = [w; N];
        for j in 0..count {
            if jittered {
                for i in 0..N {
                    let (u, v) = sampling::stratified_from(strata, j, self.prefix[i], dim);
                    self.toward_lane(i, corner + edge_u * u + edge_v * v);
                }
            } else {
                let u = ((j % grid) as f32 + 0.5) * inv;
                let v = ((j / grid) as f32 + 0.5) * inv;
                self.toward_one(corner + edge_u * u + edge_v * v);
            }
            self.ask(lanes, shadows, occ);
            self.weigh(light);
            self.term(light);
            self.add_term(false);
        }
        for i in 0..N {
            self.c.x[i] += self.sum.x[i];
            self.c.y[i] += self.sum.y[i];
            self.c.z[i] += self.sum.z[i];
        }
    }

    /// Every lane's direction and distance toward the point `q`.
    #[inline(always)]
    fn toward_one(&mut self, q: Vec3) {
        for i in 0..N {
            self.toward_lane(i, q);
        }
    }

    /// Lane `i`'s unit direction and distance toward `q`: `lights`'
    /// `toward`, the same operations.
    #[inline(always)]
    fn toward_lane(&mut self, i: usize, q: Vec3) {
        let (tx, ty, tz) = (q.x - self.p.x[i], q.y - self.p.y[i], q.z - self.p.z[i]);
        let d = (tx * tx + ty * ty + tz * tz).sqrt();
        self.dir.x[i] = tx / d;
        self.dir.y[i] = ty / d;
        self.dir.z[i] = tz / d;
        self.dist[i] = d;
    }

    /// Which lanes the current point reaches: all without shadows, else
    /// the occluder's answer for the records.
    #[inline(always)]
    fn ask<O: Occluder>(&mut self, lanes: u64, shadows: bool, occ: &O) {
        let blocked = match shadows {
            true => occ.occluded_lanes(
                &QueryLanes {
                    p: &self.p,
                    ng: &self.ng,
                    dir: &self.dir,
                    max_t: &self.dist,
                },
                lanes,
            ),
            false => 0,
        };
        for i in 0..N {
            self.lit[i] = blocked >> i & 1 == 0;
        }
    }

    /// Each lane's weight k = share · attenuation(d) (point_term's).
    #[inline(always)]
    fn weigh(&mut self, light: &Light) {
        match light.attenuation {
            None => {
                for i in 0..N {
                    self.k[i] = self.share[i] * 1.0;
                }
            }
            Some([c, l, q]) => {
                for i in 0..N {
                    let d = self.dist[i];
                    self.k[i] = self.share[i] * (1.0 / (c + l * d + q * d * d));
                }
            }
        }
    }

    /// The current point's diffuse plus specular term per lane
    /// ([`phong::direct`](super::phong::direct) with Id·k and Is·k), 0
    /// where it does not reach. The power is taken only for the runs of 8
    /// lanes where some lane has a highlight.
    #[inline(always)]
    fn term(&mut self, light: &Light) {
        let (id, is) = (light.diffuse, light.specular);
        for i in 0..N {
            let (nx, ny, nz) = (self.n.x[i], self.n.y[i], self.n.z[i]);
            let (lx, ly, lz) = (self.dir.x[i], self.dir.y[i], self.dir.z[i]);
            let k = self.k[i];
            let n_dot_l = nx * lx + ny * ly + nz * lz;
            let lambert = n_dot_l.max(0.0);
            self.term.x[i] = self.kd.x[i] * (id.x * k) * lambert;
            self.term.y[i] = self.kd.y[i] * (id.y * k) * lambert;
            self.term.z[i] = self.kd.z[i] * (id.z * k) * lambert;
            // R = reflect(−L, N) = −L − 2(N·(−L))N.
            let (ix, iy, iz) = (-lx, -ly, -lz);
            let twice = 2.0 * (nx * ix + ny * iy + nz * iz);
            let (rx, ry, rz) = (ix - twice * nx, iy - twice * ny, iz - twice * nz);
            let r_dot_v = rx * self.v.x[i] + ry * self.v.y[i] + rz * self.v.z[i];
            self.r_dot_v[i] = r_dot_v;
            // `&`, not `&&`: no branch per lane, so the loop is SIMD.
            self.spec[i] = self.glossy[i] & (n_dot_l > 0.0) & (r_dot_v > 0.0) & self.lit[i];
        }
        for run in 0..N / RUN {
            let lanes = run * RUN..(run + 1) * RUN;
            if self.spec[lanes.clone()].iter().any(|&s| s) {
                for i in lanes {
                    self.pow[i] = spec_pow(self.r_dot_v[i], self.shininess[i]);
                }
            }
        }
        for i in 0..N {
            let (k, pw) = (self.k[i], self.pow[i]);
            let (dx, dy, dz) = (self.term.x[i], self.term.y[i], self.term.z[i]);
            let (mut tx, mut ty, mut tz) = (dx, dy, dz);
            if self.spec[i] {
                tx = dx + self.ks.x[i] * (is.x * k) * pw;
                ty = dy + self.ks.y[i] * (is.y * k) * pw;
                tz = dz + self.ks.z[i] * (is.z * k) * pw;
            }
            let lit = self.lit[i];
            self.term.x[i] = if lit { tx } else { 0.0 };
            self.term.y[i] = if lit { ty } else { 0.0 };
            self.term.z[i] = if lit { tz } else { 0.0 };
        }
    }

    /// Adds the current term to the colour (`direct`) or to the light's
    /// sum over its points.
    #[inline(always)]
    fn add_term(&mut self, direct: bool) {
        let to = if direct { &mut self.c } else { &mut self.sum };
        for i in 0..N {
            to.x[i] += self.term.x[i];
            to.y[i] += self.term.y[i];
            to.z[i] += self.term.z[i];
        }
    }
}
