//! The ray tracer's [`Occluder`]: shadow queries answered by the BVH, one
//! at a time ([`Bvh::any_hit`]) or a batch's queries toward one light
//! point together as a packet ([`Bvh::occluded_packet`]); both give the
//! same answers, bit for bit ([`wide::occlude`](super::wide::occlude)).
//! It counts the rays and the time spent tracing them. Where materials
//! cut points out (alpha MASK), every query goes alone and passes the
//! cut-out points ([`blocked_past_cut_outs`]); where some material is
//! BLEND, every query goes alone and finds the light's transmittance
//! ([`transmittance`]), (1 − a) per BLEND point crossed.

use std::cell::{Cell, RefCell};
use std::time::Duration;

use glam::Vec3;

use super::blend::transmittance;
use super::bvh::Bvh;
use super::cut_outs::blocked_past_cut_outs;
use super::wide::occlude::{OccludeScratch, ShadowPacket};
use crate::camera::FilmMap;
use crate::geometry::Geometry;
use crate::shading::occluder::LANES;
use crate::shading::{Occluder, QueryLanes, ShadowQuery, Texturing};
use crate::ticks;
use crate::vis::SampleHit;

/// Shadow queries answered by the BVH, counting the rays cast and the
/// time spent on them.
pub(super) struct BvhShadows<'a> {
    bvh: &'a Bvh,
    rays: Cell<u64>,
    /// Ticks spent tracing them ([`ticks`]), inside `span`.
    ticks: Cell<u64>,
    span: ticks::Span,
    /// Camera rays continued past a `discard` ([`Occluder::beyond`]).
    continued: Cell<u64>,
    work: RefCell<(Box<ShadowPacket>, OccludeScratch)>,
    cut_outs: Option<(&'a Texturing<'a>, &'a Geometry)>,
    /// `cut_outs` where some material is BLEND: queries find the
    /// transmittance, one at a time.
    blend: Option<(&'a Texturing<'a>, &'a Geometry)>,
    /// Whether shadow queries are answered (else nothing is occluded).
    cast: bool,
    /// The camera, for continuing a ray past a scene program's `discard`.
    film: &'a FilmMap,
}

impl<'a> BvhShadows<'a> {
    /// With `cut_outs`, a point a material cuts out does not block: the
    /// ray continues past it.
    /// Without `cast`, nothing is occluded (a scene program that only
    /// needs [`Occluder::beyond`]).
    pub(super) fn new(
        bvh: &'a Bvh,
        cut_outs: Option<(&'a Texturing<'a>, &'a Geometry)>,
        cast: bool,
        film: &'a FilmMap,
    ) -> Self {
        BvhShadows {
            cut_outs,
            blend: cut_outs.filter(|(t, _)| t.has_blend()),
            cast,
            film,
            bvh,
            rays: Cell::new(0),
            continued: Cell::new(0),
            ticks: Cell::new(0),
            span: ticks::Span::start(),
            work: RefCell::new((Box::default(), OccludeScratch::default())),
        }
    }

    /// Shadow rays cast so far, the time spent tracing them, and the
    /// camera rays continued past a `discard`.
    pub(super) fn figures(&self) -> (u64, Duration, u64) {
        let time = self.span.elapsed_and_share(self.ticks.get()).1;
        (self.rays.get(), time, self.continued.get())
    }

    /// Adds the ticks since `start` to the tracing time.
    #[inline(always)]
    fn traced_since(&self, start: u64) {
        let t = ticks::now().wrapping_sub(start);
        self.ticks.set(self.ticks.get() + t);
    }
}

/// The ray of a query: it leaves the surface on the light's side, by an
/// offset that grows with the magnitude of the coordinates, and stops
/// short of the light point by as much. None when nothing is left of it.
#[inline]
fn offset_ray(p: Vec3, ng: Vec3, dir: Vec3, max_t: f32) -> Option<(Vec3, f32)> {
    let scale = 1.0 + p.abs().max_element();
    let eps = 1e-4 * scale;
    let side = if ng.dot(dir) >= 0.0 { 1.0 } else { -1.0 };
    let o = p + ng * (eps * side);
    let tmax = if max_t.is_finite() {
        max_t - 2.0 * eps
    } else {
        f32::MAX
    };
    (tmax > 0.0).then_some((o, tmax))
}

/// [`offset_ray`] of every lane of `q` into `packet` (its lanes' rays;
/// `tmax` ≤ 0 where nothing is left of one), in SIMD.
fn offset_rays(q: &QueryLanes, packet: &mut ShadowPacket) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        return unsafe { offset_rays_avx2(q, packet) };
    }
    offset_rays_any(q, packet)
}

/// [`offset_rays`] built for AVX2 (the same operations, the same bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn offset_rays_avx2(q: &QueryLanes, packet: &mut ShadowPacket) {
    offset_rays_any(q, packet)
}

#[inline(always)]
fn offset_rays_any(q: &QueryLanes, packet: &mut ShadowPacket) {
    for i in 0..LANES {
        let (p, ng, dir, max_t) = (q.p.get(i), q.ng.get(i), q.dir.get(i), q.max_t[i]);
        let scale = 1.0 + p.abs().max_element();
        let eps = 1e-4 * scale;
        let side = if ng.dot(dir) >= 0.0 { 1.0 } else { -1.0 };
        let o = p + ng * (eps * side);
        packet.tmax[i] = if max_t.is_finite() {
            max_t - 2.0 * eps
        } else {
            f32::MAX
        };
        packet.ox[i] = o.x;
        packet.oy[i] = o.y;
        packet.oz[i] = o.z;
        packet.dx[i] = dir.x;
        packet.dy[i] = dir.y;
        packet.dz[i] = dir.z;
    }
}

impl Occluder for BvhShadows<'_> {
    #[inline]
    fn occluded(&self, p: Vec3, ng: Vec3, dir: Vec3, max_t: f32) -> bool {
        if !self.cast {
            return false;
        }
        if self.blend.is_some() {
            return self.transmittance(p, ng, dir, max_t) == 0.0;
        }
        self.rays.set(self.rays.get() + 1);
        let start = ticks::now();
        let hit = offset_ray(p, ng, dir, max_t).is_some_and(|(o, tmax)| match self.cut_outs {
            None => self.bvh.any_hit(o, dir, 0.0, tmax),
            Some(cut) => blocked_past_cut_outs(self.bvh, cut, o, dir, tmax),
        });
        self.traced_since(start);
        hit
    }

    /// Through BLEND surfaces, the product of their (1 − a); else 1 or 0.
    #[inline]
    fn transmittance(&self, p: Vec3, ng: Vec3, dir: Vec3, max_t: f32) -> f32 {
        let Some(blend) = self.blend.filter(|_| self.cast) else {
            return if self.occluded(p, ng, dir, max_t) {
                0.0
            } else {
                1.0
            };
        };
        self.rays.set(self.rays.get() + 1);
        let start = ticks::now();
        let pass = offset_ray(p, ng, dir, max_t).map_or(1.0, |(o, tmax)| {
            transmittance(self.bvh, blend, o, dir, tmax)
        });
        self.traced_since(start);
        pass
    }

    fn batches(&self) -> bool {
        self.cast && self.cut_outs.is_none()
    }

    /// The camera ray of `hit`'s sample, continued from just past it (by
    /// 1e-5 of its depth, at least 1e-5).
    fn beyond(&self, hit: &SampleHit) -> SampleHit {
        let ray = self.film.ray(hit.at.sx, hit.at.sy);
        let tmin = hit.depth + 1e-5 * hit.depth.max(1.0);
        self.continued.set(self.continued.get() + 1);
        match self.bvh.closest(ray.origin, ray.dir, tmin, self.film.far()) {
            Some(h) => SampleHit::on(hit.at, h.tri, h.b1, h.b2, h.t),
            None => SampleHit::miss(hit.at),
        }
    }

    fn occluded_all(&self, qs: &[ShadowQuery], lanes: u64) -> u64 {
        let start = ticks::now();
        let mut work = self.work.borrow_mut();
        let (packet, scratch) = &mut *work;
        packet.clear();
        let mut asked = 0;
        for (i, q) in qs.iter().enumerate().take(64) {
            if lanes >> i & 1 == 0 {
                continue;
            }
            asked += 1;
            if let Some((o, tmax)) = offset_ray(q.p, q.ng, q.dir, q.max_t) {
                packet.set(i, o, q.dir, tmax);
            }
        }
        let hit = self.bvh.occluded_packet(packet, 0.0, scratch);
        self.rays.set(self.rays.get() + asked);
        self.traced_since(start);
        hit
    }

    /// [`offset_ray`] in lanes (the same operations per lane), straight
    /// into the packet.
    fn occluded_lanes(&self, q: &QueryLanes, lanes: u64) -> u64 {
        let start = ticks::now();
        let mut work = self.work.borrow_mut();
        let (packet, scratch) = &mut *work;
        offset_rays(q, packet);
        let mut valid = 0u64;
        for (i, &t) in packet.tmax.iter().enumerate() {
            valid |= ((t > 0.0) as u64) << i;
        }
        packet.active = valid & lanes;
        let hit = self.bvh.occluded_packet(packet, 0.0, scratch);
        self.rays.set(self.rays.get() + lanes.count_ones() as u64);
        self.traced_since(start);
        hit
    }
}
