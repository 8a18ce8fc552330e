//! Rays that continue past points a material cuts out (alpha MASK,
//! docs/conventions.md "Alpha, sides"): camera rays find the first point
//! behind a cut-out that is not cut out; shadow rays are blocked only by
//! points that are not cut out.

use glam::Vec3;

use super::bvh::Bvh;
use crate::geometry::Geometry;
use crate::pass::Job;
use crate::shading::Texturing;
use crate::vis::SampleHit;

/// Cut-out surfaces a ray passes before it is taken as stopped (a bound
/// on the work per ray, far above any real asset's layers of foliage).
pub(super) const MAX_CUT_OUTS: usize = 256;

/// The next float above `t` (t ≥ 0): where a ray continues past a hit at t.
#[inline]
pub(super) fn next_up(t: f32) -> f32 {
    f32::from_bits(t.max(0.0).to_bits() + 1)
}

/// `hit` (of the camera ray through its film position), or, where its
/// material cuts the point out, the first point behind it that is not cut
/// out (or a miss): the ray continues, each continuation counted in
/// `continued`.
#[inline]
pub(super) fn see_through(
    bvh: &Bvh,
    job: &Job,
    mut hit: SampleHit,
    continued: &mut u64,
) -> SampleHit {
    let Some(tx) = job
        .pass()
        .shader()
        .texturing
        .as_ref()
        .filter(|t| t.has_cut_outs())
    else {
        return hit;
    };
    let (g, film) = (job.geometry(), job.film());
    let ray = film.ray(hit.at.sx, hit.at.sy);
    for _ in 0..MAX_CUT_OUTS {
        if !hit.is_hit() || !tx.cut_out(g, hit.tri as usize, hit.b1, hit.b2, Some(&hit.at)) {
            return hit;
        }
        *continued += 1;
        hit = match bvh.closest(ray.origin, ray.dir, next_up(hit.depth), film.far()) {
            Some(h) => SampleHit::on(hit.at, h.tri, h.b1, h.b2, h.t),
            None => SampleHit::miss(hit.at),
        };
    }
    SampleHit::miss(hit.at)
}

/// Whether a point that is not cut out lies on the ray from `o` along
/// `dir` within `(0, tmax)`.
pub(super) fn blocked_past_cut_outs(
    bvh: &Bvh,
    (tx, g): (&Texturing, &Geometry),
    o: Vec3,
    dir: Vec3,
    tmax: f32,
) -> bool {
    let mut tmin = 0.0;
    for _ in 0..MAX_CUT_OUTS {
        match bvh.closest(o, dir, tmin, tmax) {
            None => return false,
            Some(h) if tx.cut_out(g, h.tri as usize, h.b1, h.b2, None) => tmin = next_up(h.t),
            Some(_) => return true,
        }
    }
    true
}
