//! Each light's contribution at a surface point: the directions L the
//! equation needs, the area light's point samples, attenuation and, for the
//! ray tracer, shadow visibility.
//!
//! The area light's response is the mean of the point-light response over
//! points on its rectangle (docs/conventions.md, "Lights"): each of `k` points
//! carries Id/k and Is/k. The rasterizer takes the n×n grid of cell centres
//! ([`AreaSampling::Grid`]); the ray tracer takes `samples` stratified,
//! jittered points ([`AreaSampling::Jittered`]) whose jitter is a hash of
//! the seed and a key (pixel sample, vertex or face). The sampling given
//! here is resolved ([`AreaSampling::resolve`]); `Auto` reads as `Grid`.

use glam::Vec3;

use super::phong::direct;
use crate::sampling;
use crate::scene::{Light, LightKind};
use crate::settings::AreaSampling;
use crate::texture::PhongTerms;
use crate::vis::SampleHit;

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

/// Answers shadow queries: is the segment from a surface point toward a
/// light blocked?
pub trait Occluder {
    /// True when something lies between `p` (on a surface with geometric
    /// normal `ng`) and `p + dir·max_t`. A directional light passes
    /// `max_t = ∞`.
    fn occluded(&self, p: Vec3, ng: Vec3, dir: Vec3, max_t: f32) -> bool;

    /// What the sample of `hit` sees beyond it, for a scene program's
    /// `discard` ([`crate::glsl`]): the ray tracer continues the ray, the
    /// rasterizer takes the next fragment behind. By default, nothing
    /// (the background).
    fn beyond(&self, hit: &SampleHit) -> SampleHit {
        SampleHit::miss(hit.at)
    }
}

/// No shadows: nothing is ever occluded.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoShadows;

impl Occluder for NoShadows {
    #[inline(always)]
    fn occluded(&self, _: Vec3, _: Vec3, _: Vec3, _: f32) -> bool {
        false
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

/// The `j`-th of `count` sample positions in [0, 1)² on light `li`'s
/// rectangle.
#[inline]
fn area_uv(
    mode: AreaSampling,
    seed: u64,
    count: u32,
    j: u32,
    li: usize,
    key: SampleKey,
) -> (f32, f32) {
    match mode {
        AreaSampling::Grid | AreaSampling::Auto => {
            let n = (count as f64).sqrt() as u32;
            let inv = 1.0 / n as f32;
            (((j % n) as f32 + 0.5) * inv, ((j / n) as f32 + 0.5) * inv)
        }
        AreaSampling::Jittered => sampling::stratified(
            sampling::strata(count),
            j,
            seed,
            key.key,
            key.stream + li as u64,
        ),
    }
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
            if occ.occluded(s.p, s.ng, direction, f32::INFINITY) {
                return Vec3::ZERO;
            }
            direct(m, s.n, direction, s.v, light.diffuse, light.specular)
        }
        LightKind::Point { position } => point_response(light, m, s, position, 1.0, occ),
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
    (0..count).map(move |j| {
        let (u, v) = area_uv(mode, seed, count, j, li, key);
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
    let to = q - s.p;
    let d = to.length();
    let l = to / d;
    if occ.occluded(s.p, s.ng, l, d) {
        return Vec3::ZERO;
    }
    let k = weight * attenuate(light, d);
    if k == 1.0 {
        direct(m, s.n, l, s.v, light.diffuse, light.specular)
    } else {
        direct(m, s.n, l, s.v, light.diffuse * k, light.specular * k)
    }
}

/// The fraction of light `li` that reaches `p` unblocked (1 or 0 for a
/// point or directional light, the share of visible samples for an area
/// light). Flat and Gouraud shading light a face or vertex once and take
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
        let to = q - p;
        let d = to.length();
        !occ.occluded(p, ng, to / d, d)
    };
    match light.kind {
        LightKind::Directional { direction } => {
            (!occ.occluded(p, ng, direction, f32::INFINITY)) as u32 as f32
        }
        LightKind::Point { position } => reach(position) as u32 as f32,
        LightKind::Area { .. } => {
            let points = area_points(light, li, mode, seed, key);
            let count = points.len();
            points.filter(|&q| reach(q)).count() as f32 / count as f32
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
