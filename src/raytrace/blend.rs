//! Rays through alphaMode BLEND surfaces (docs/conventions.md "Alpha,
//! sides"): a camera ray collects the BLEND surfaces it crosses, front to
//! back, up to the first surface that hides the rest (or the background),
//! as layers the shading pass composites ([`crate::vis`]); a shadow ray's
//! light is dimmed by (1 − a) per BLEND surface it crosses. MASK cut-outs
//! are passed as in [`super::cut_outs`].
//!
//! Bounds on the work per ray: at most [`MAX_BLEND_LAYERS`] BLEND layers,
//! and at most [`MAX_CUT_OUTS`] cut-out points passed besides. A camera
//! ray that reaches either bound stops there and sees the background with
//! what transmittance is left; a shadow ray that does is taken as blocked.

use glam::Vec3;

use super::bvh::Bvh;
use super::cut_outs::{MAX_CUT_OUTS, next_up};
use crate::camera::FilmMap;
use crate::geometry::Geometry;
use crate::pass::{BATCH, Batch};
use crate::shading::{Coverage, Texturing};
use crate::vis::SampleHit;

/// BLEND layers a camera ray collects, and a shadow ray passes, at most
/// (with the record behind them, a sample's run fits in one batch).
pub const MAX_BLEND_LAYERS: usize = 32;

const _: () = assert!(MAX_BLEND_LAYERS < BATCH);

/// One sample's layers: BLEND records with their alphas, nearest first,
/// then the record that ends the ray (alpha 1).
pub(super) struct Layers {
    hits: [SampleHit; MAX_BLEND_LAYERS + 1],
    alphas: [f32; MAX_BLEND_LAYERS + 1],
    len: usize,
}

impl Default for Layers {
    fn default() -> Self {
        Layers {
            hits: [SampleHit::NONE; MAX_BLEND_LAYERS + 1],
            alphas: [1.0; MAX_BLEND_LAYERS + 1],
            len: 0,
        }
    }
}

impl Layers {
    fn push(&mut self, hit: SampleHit, alpha: f32) {
        self.hits[self.len] = hit;
        self.alphas[self.len] = alpha;
        self.len += 1;
    }

    /// Records held.
    pub(super) fn len(&self) -> usize {
        self.len
    }

    /// Pushes the layers into `batch` as pixel sum `slot`'s records.
    pub(super) fn push_into(&self, batch: &mut Batch, slot: u32) {
        for (hit, &a) in self.hits[..self.len].iter().zip(&self.alphas) {
            batch.push_layer(slot, *hit, a);
        }
    }
}

/// The layers along the camera ray of `hit` (its first hit, or a miss),
/// into `out`; each continuation of the ray past a layer or a cut-out is
/// counted in `continued`.
pub(super) fn layers(
    bvh: &Bvh,
    (tx, g, film): (&Texturing, &Geometry, &FilmMap),
    mut hit: SampleHit,
    out: &mut Layers,
    continued: &mut u64,
) {
    out.len = 0;
    let ray = film.ray(hit.at.sx, hit.at.sy);
    let mut passed = 0;
    while hit.is_hit() {
        match tx.coverage(g, hit.tri as usize, hit.b1, hit.b2, Some(&hit.at)) {
            Coverage::Solid => break,
            Coverage::Blend(a) => {
                out.push(hit, a);
                if out.len == MAX_BLEND_LAYERS {
                    hit = SampleHit::miss(hit.at);
                    break;
                }
            }
            Coverage::CutOut => {
                passed += 1;
                if passed == MAX_CUT_OUTS {
                    hit = SampleHit::miss(hit.at);
                    break;
                }
            }
        }
        *continued += 1;
        hit = match bvh.closest(ray.origin, ray.dir, next_up(hit.depth), film.far()) {
            Some(h) => SampleHit::on(hit.at, h.tri, h.b1, h.b2, h.t),
            None => SampleHit::miss(hit.at),
        };
    }
    out.push(hit, 1.0);
}

/// The fraction of light that passes along the ray from `o` along `dir`
/// within `(0, tmax)`: 0 at a point that is neither cut out nor BLEND,
/// else the product of (1 − a) over the BLEND points crossed.
pub(super) fn transmittance(
    bvh: &Bvh,
    (tx, g): (&Texturing, &Geometry),
    o: Vec3,
    dir: Vec3,
    tmax: f32,
) -> f32 {
    let (mut tmin, mut t) = (0.0, 1.0f32);
    let (mut layers, mut passed) = (0, 0);
    while let Some(h) = bvh.closest(o, dir, tmin, tmax) {
        match tx.coverage(g, h.tri as usize, h.b1, h.b2, None) {
            Coverage::Solid => return 0.0,
            Coverage::Blend(a) => {
                t *= 1.0 - a;
                layers += 1;
                if layers == MAX_BLEND_LAYERS {
                    return 0.0;
                }
            }
            Coverage::CutOut => {
                passed += 1;
                if passed == MAX_CUT_OUTS {
                    return 0.0;
                }
            }
        }
        tmin = next_up(h.t);
    }
    t
}
