//! Each light's contribution at a surface point: the directions L the
//! equation needs, the area light's point samples, the spot light's cone
//! factor ([`spot_factor`]), attenuation and, for the ray tracer, shadow
//! visibility. A spot light is a point light whose Id and Is are scaled by
//! its cone factor at the point; its shadows are a point light's.
//!
//! The area light's response is the mean of the point-light response over
//! points on its rectangle (docs/conventions.md, "Lights"): each of `k` points
//! carries Id/k and Is/k. The rasterizer takes the n×n grid of cell centres
//! ([`AreaSampling::Grid`]); the ray tracer takes `samples` stratified,
//! jittered points ([`AreaSampling::Jittered`]) whose jitter is a hash of
//! the seed and a key (pixel sample, vertex or face). The sampling given
//! here is resolved ([`AreaSampling::resolve`]); `Auto` reads as `Grid`.

use glam::Vec3;

#[cfg(test)]
use super::occluder::NoShadows;
use super::occluder::{Occluder, ShadowQuery};
use super::phong::direct;
use crate::sampling;
use crate::scene::{Light, LightKind};
use crate::settings::AreaSampling;
use crate::texture::PhongTerms;

/// Which stream of random numbers a shading point draws from; the key and
/// the stream together make its area-light points independent of every
/// other shading point's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SampleKey {
    /// Index of the pixel sample, vertex or face.
    pub key: u64,
    /// Which kind of key: keeps pixel 5 and vertex 5 apart.
    pub stream: u64,
}

impl SampleKey {
    /// Key of sample `sample` of global pixel `pixel` (row-major over the
    /// whole image) at `spp` samples per pixel.
    pub fn pixel(pixel: u64, sample: u32, spp: u32) -> Self {
        SampleKey {
            key: pixel * spp as u64 + sample as u64,
            stream: 1 << 32,
        }
    }
    /// Key of a vertex (Gouraud evaluations).
    pub fn vertex(v: u32) -> Self {
        SampleKey {
            key: v as u64,
            stream: 2 << 32,
        }
    }
    /// Key of a face (flat evaluations).
    pub fn face(f: u32) -> Self {
        SampleKey {
            key: f as u64,
            stream: 3 << 32,
        }
    }
}

/// The unit direction and distance from `p` to `q`: the one computation
/// of both the shading and the shadow queries, so they agree bit for bit.
#[inline(always)]
fn toward(p: Vec3, q: Vec3) -> (Vec3, f32) {
    let to = q - p;
    let d = to.length();
    (to / d, d)
}

/// Shadow queries light `li` makes at a point: 1 for a point or
/// directional light, its point count for an area light.
pub fn shadow_query_count(light: &Light, mode: AreaSampling) -> usize {
    match light.kind {
        LightKind::Area { samples, .. } => area_sample_count(samples, mode) as usize,
        _ => 1,
    }
}

/// The shadow queries of light `li` at `p` (geometric normal `ng`) for
/// `key`, to `out` in the order [`light_response`] and
/// [`visible_fraction`] ask them, with the same arguments.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn shadow_queries(
    light: &Light,
    li: usize,
    p: Vec3,
    ng: Vec3,
    mode: AreaSampling,
    seed: u64,
    key: SampleKey,
    out: &mut impl FnMut(ShadowQuery),
) {
    let query = |q: Vec3| {
        let (dir, max_t) = toward(p, q);
        ShadowQuery { p, ng, dir, max_t }
    };
    match light.kind {
        LightKind::Directional { direction } => out(ShadowQuery {
            p,
            ng,
            dir: direction,
            max_t: f32::INFINITY,
        }),
        // A spot light's query is made outside its cone too, so every hit
        // makes the same number (the cone's factor is applied with the
        // answer).
        LightKind::Point { position } | LightKind::Spot { position, .. } => out(query(position)),
        LightKind::Area { .. } => {
            for q in area_points(light, li, mode, seed, key) {
                out(query(q));
            }
        }
    }
}

/// A surface point to be lit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// World-space position.
    pub p: Vec3,
    /// Unit shading normal (face, vertex or interpolated).
    pub n: Vec3,
    /// Unit geometric normal, for offsetting shadow rays.
    pub ng: Vec3,
    /// Unit vector toward the eye.
    pub v: Vec3,
}

impl SurfacePoint {
    /// True when the geometric normal faces the viewer (`ng·V ≥ 0`): the
    /// side test of glTF's `doubleSided` (docs/conventions.md, "Texture
    /// rules").
    #[inline]
    pub fn faces_viewer(&self) -> bool {
        self.ng.dot(self.v) >= 0.0
    }
}

/// Number of point samples an area light is split into.
#[inline]
pub fn area_sample_count(samples: u32, mode: AreaSampling) -> u32 {
    match mode {
        AreaSampling::Grid | AreaSampling::Auto => {
            let n = (samples.max(1) as f64).sqrt().ceil() as u32;
            n * n
        }
        AreaSampling::Jittered => samples.max(1),
    }
}

/// KHR_lights_punctual's cone factor of a spot light with unit `axis`
/// and cone cosines `cos_inner` ≥ `cos_outer`, for the point at
/// `from_light` (any length, non-zero) from the light: t² with
/// t = clamp((cos θ − cos outer) / max(0.001, cos inner − cos outer), 0, 1)
/// and cos θ = axis · normalize(`from_light`). 1 inside the inner cone, 0
/// outside the outer one.
#[inline]
pub fn spot_factor(axis: Vec3, cos_inner: f32, cos_outer: f32, from_light: Vec3) -> f32 {
    let cos_theta = axis.dot(from_light.normalize_or_zero());
    let t = ((cos_theta - cos_outer) / (cos_inner - cos_outer).max(0.001)).clamp(0.0, 1.0);
    t * t
}

#[inline]
fn attenuate(light: &Light, d: f32) -> f32 {
    match light.attenuation {
        None => 1.0,
        Some([c, l, q]) => 1.0 / (c + l * d + q * d * d),
    }
}

/// The response of light `li` at `s` with material `m`: its diffuse plus
/// specular terms, each point sample weighted by visibility under `occ`.
/// `seed` is the render's, for jittered area-light points.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn light_response<O: Occluder>(
    light: &Light,
    li: usize,
    m: &PhongTerms,
    s: &SurfacePoint,
    mode: AreaSampling,
    seed: u64,
    key: SampleKey,
    occ: &O,
) -> Vec3 {
    match light.kind {
        LightKind::Directional { direction } => {
            let pass = occ.transmittance(s.p, s.ng, direction, f32::INFINITY);
            if pass == 0.0 {
                return Vec3::ZERO;
            }
            let c = direct(m, s.n, direction, s.v, light.diffuse, light.specular);
            if pass == 1.0 { c } else { c * pass }
        }
        LightKind::Point { position } => point_response(light, m, s, position, 1.0, occ),
        LightKind::Spot {
            position,
            axis,
            cos_inner,
            cos_outer,
        } => {
            // The cone's factor first: outside the outer cone there is no
            // light, so no shadow ray either.
            let f = spot_factor(axis, cos_inner, cos_outer, s.p - position);
            if f == 0.0 {
                return Vec3::ZERO;
            }
            point_response(light, m, s, position, f, occ)
        }
        LightKind::Area { .. } => {
            let points = area_points(light, li, mode, seed, key);
            let w = 1.0 / points.len() as f32;
            let mut sum = Vec3::ZERO;
            for q in points {
                sum += point_response(light, m, s, q, w, occ);
            }
            sum
        }
    }
}

/// The points an area light is split into for the shading point `key`
/// (none for other lights).
#[inline]
fn area_points(
    light: &Light,
    li: usize,
    mode: AreaSampling,
    seed: u64,
    key: SampleKey,
) -> impl ExactSizeIterator<Item = Vec3> {
    let (corner, edge_u, edge_v, count) = match light.kind {
        LightKind::Area {
            center,
            edge_u,
            edge_v,
            samples,
        } => (
            center - 0.5 * edge_u - 0.5 * edge_v,
            edge_u,
            edge_v,
            area_sample_count(samples, mode),
        ),
        _ => (Vec3::ZERO, Vec3::ZERO, Vec3::ZERO, 0),
    };
    // Per light and shading point, hoisted out of the loop over points:
    // the grid side, the strata and the hash of (seed, key).
    let grid = (count as f64).sqrt() as u32;
    let inv = 1.0 / grid as f32;
    let strata = sampling::strata(count);
    let prefix = sampling::hash_prefix(seed, key.key);
    let dim = key.stream + li as u64;
    (0..count).map(move |j| {
        // The `j`-th of `count` positions in [0, 1)²: the grid's cell
        // centres, or stratified jittered points.
        let (u, v) = match mode {
            AreaSampling::Grid | AreaSampling::Auto => (
                ((j % grid) as f32 + 0.5) * inv,
                ((j / grid) as f32 + 0.5) * inv,
            ),
            AreaSampling::Jittered => sampling::stratified_from(strata, j, prefix, dim),
        };
        corner + edge_u * u + edge_v * v
    })
}

#[inline]
fn point_response<O: Occluder>(
    light: &Light,
    m: &PhongTerms,
    s: &SurfacePoint,
    q: Vec3,
    weight: f32,
    occ: &O,
) -> Vec3 {
    let (l, d) = toward(s.p, q);
    let pass = occ.transmittance(s.p, s.ng, l, d);
    if pass == 0.0 {
        return Vec3::ZERO;
    }
    // Fully lit: the weight as it is (the same bits as without BLEND).
    let weight = if pass == 1.0 { weight } else { weight * pass };
    point_term(light, m, s, l, d, weight)
}

/// A light point's diffuse plus specular term at `s`, toward unit `l` at
/// distance `d`, carrying `weight` of the light.
#[inline]
fn point_term(
    light: &Light,
    m: &PhongTerms,
    s: &SurfacePoint,
    l: Vec3,
    d: f32,
    weight: f32,
) -> Vec3 {
    let k = weight * attenuate(light, d);
    if k == 1.0 {
        direct(m, s.n, l, s.v, light.diffuse, light.specular)
    } else {
        direct(m, s.n, l, s.v, light.diffuse * k, light.specular * k)
    }
}

/// The fraction of light `li` that reaches `p` unblocked (1 or 0 for a
/// point or directional light, the share of visible samples for an area
/// light; BLEND surfaces on the way pass (1 − a) of it). Flat and Gouraud shading light a face or vertex once and take
/// shadows per pixel by this factor.
#[allow(clippy::too_many_arguments)]
pub fn visible_fraction<O: Occluder>(
    light: &Light,
    li: usize,
    p: Vec3,
    ng: Vec3,
    mode: AreaSampling,
    seed: u64,
    key: SampleKey,
    occ: &O,
) -> f32 {
    let reach = |q: Vec3| {
        let (l, d) = toward(p, q);
        occ.transmittance(p, ng, l, d)
    };
    match light.kind {
        LightKind::Directional { direction } => occ.transmittance(p, ng, direction, f32::INFINITY),
        LightKind::Point { position } | LightKind::Spot { position, .. } => reach(position),
        LightKind::Area { .. } => {
            let points = area_points(light, li, mode, seed, key);
            let count = points.len();
            // A sum of 0s and 1s is the count of visible points, exactly.
            points.map(reach).sum::<f32>() / count as f32
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lambert() -> PhongTerms {
        PhongTerms {
            ka: Vec3::ZERO,
            kd: Vec3::ONE,
            ks: Vec3::ZERO,
            shininess: 1.0,
            emission: Vec3::ZERO,
            alpha: 1.0,
        }
    }

    #[test]
    fn grid_counts_round_up_to_squares() {
        assert_eq!(area_sample_count(16, AreaSampling::Grid), 16);
        assert_eq!(area_sample_count(10, AreaSampling::Grid), 16);
        assert_eq!(area_sample_count(1, AreaSampling::Grid), 1);
        assert_eq!(area_sample_count(10, AreaSampling::Jittered), 10);
    }

    #[test]
    fn tiny_area_light_equals_point_light() {
        let s = SurfacePoint {
            p: Vec3::ZERO,
            n: Vec3::Y,
            ng: Vec3::Y,
            v: Vec3::Z,
        };
        let pos = Vec3::new(1.0, 2.0, 0.5);
        let point = Light::point(pos, Vec3::splat(0.7));
        let area = Light::area(pos, Vec3::X * 1e-4, Vec3::Z * 1e-4, 9, Vec3::splat(0.7));
        let key = SampleKey::pixel(0, 0, 1);
        let a = light_response(
            &point,
            0,
            &lambert(),
            &s,
            AreaSampling::Grid,
            0,
            key,
            &NoShadows,
        );
        let b = light_response(
            &area,
            0,
            &lambert(),
            &s,
            AreaSampling::Grid,
            0,
            key,
            &NoShadows,
        );
        assert!((a - b).abs().max_element() < 1e-5, "{a} {b}");
        // Lambert under a point light: kd·id·cosθ.
        let expected = 0.7 * pos.normalize().y;
        assert!((a.x - expected).abs() < 1e-6);
    }

    #[test]
    fn area_light_integral_converges() {
        // A 2×2 light at height 1 over a Lambertian point: the mean of
        // cosθ over the square has the closed form below.
        let s = SurfacePoint {
            p: Vec3::ZERO,
            n: Vec3::Y,
            ng: Vec3::Y,
            v: Vec3::Y,
        };
        let light = Light::area(Vec3::Y, Vec3::X * 2.0, Vec3::Z * 2.0, 1 << 16, Vec3::ONE);
        let grid = light_response(
            &light,
            0,
            &lambert(),
            &s,
            AreaSampling::Grid,
            0,
            SampleKey::pixel(0, 0, 1),
            &NoShadows,
        );
        // Reference: the mean of cosθ = 1/sqrt(x² + z² + 1) over the
        // square, by a fine midpoint rule in f64.
        let mut exact = 0.0f64;
        let n = 2000;
        for i in 0..n {
            for k in 0..n {
                let x = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
                let z = -1.0 + 2.0 * (k as f64 + 0.5) / n as f64;
                exact += 1.0 / (x * x + z * z + 1.0).sqrt();
            }
        }
        exact /= (n * n) as f64;
        assert!(
            (grid.x as f64 - exact).abs() < 1e-4,
            "{} vs {exact}",
            grid.x
        );
    }
}
