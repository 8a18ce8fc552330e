//! The Phong equation in lanes ([`PhongLanes`]) against the scalar
//! equation ([`Lighting::eval`]) record by record, and the highlight's
//! power ([`spec_pow`]) against f64's `powf`.
//!
//! The lanes must give every record the same bits as the scalar equation
//! gives it alone (the shading pass relies on it: a pixel's bytes do not
//! depend on which lane or batch its samples fall in), under every light
//! kind, with and without attenuation, with grid and jittered area
//! points, with and without shadows. The scalar equation is the oracle
//! here; the power is checked against f64 `powf` rounded to f32 (an
//! independent computation), and the equation's known answers
//! (tests/known_answers.rs, the GL oracle) check the sum itself.

use glam::Vec3;
use glint::camera::Viewer;
use glint::sampling;
use glint::scene::Light;
use glint::settings::AreaSampling;
use glint::shading::phong::spec_pow;
use glint::shading::{
    Lanes3, Lighting, NoShadows, Occluder, PhongLanes, QueryLanes, SampleKey, Surface,
};
use glint::texture::PhongTerms;

/// Blocks a query when a hash of its bits says so (about one in three):
/// a deterministic occluder whose answer depends on every argument, so
/// lanes that asked other queries than the scalar equation would get
/// other answers.
struct Hashed;

impl Occluder for Hashed {
    fn occluded(&self, p: Vec3, ng: Vec3, dir: Vec3, max_t: f32) -> bool {
        let mut h = 0u64;
        for x in [p.x, p.y, p.z, ng.x, ng.y, ng.z, dir.x, dir.y, dir.z, max_t] {
            h = sampling::mix64(h ^ x.to_bits() as u64);
        }
        h.is_multiple_of(3)
    }
}

/// Counts the queries asked: the default `occluded_lanes` must ask the
/// lanes of its mask and no other (that they are the right queries is
/// what [`Hashed`] checks).
struct Counting(std::cell::Cell<u64>);

impl Occluder for Counting {
    fn occluded(&self, _: Vec3, _: Vec3, _: Vec3, _: f32) -> bool {
        self.0.set(self.0.get() + 1);
        false
    }
}

fn unit(h: u64, k: u64) -> f32 {
    sampling::unit_f32(sampling::hash(7, h, k, 0))
}

/// Surface `i` of a batch: points on a bumpy patch, normals tilted every
/// way (some facing away from the lights), materials with and without a
/// highlight, shininess from 1 to 300.
fn surface(i: u64, viewer: Viewer) -> Surface {
    let p = Vec3::new(
        unit(i, 0) * 4.0 - 2.0,
        unit(i, 1) - 0.5,
        unit(i, 2) * 4.0 - 2.0,
    );
    let n = Vec3::new(unit(i, 3) - 0.5, unit(i, 4) + 0.1, unit(i, 5) - 0.5).normalize();
    let ng = (n + Vec3::new(0.0, 0.2, 0.0)).normalize();
    let ks = if i.is_multiple_of(5) {
        Vec3::ZERO
    } else {
        Vec3::new(0.5, 0.4, unit(i, 6))
    };
    let mut s = Surface::ZERO;
    s.point.p = p;
    s.point.n = n;
    s.point.ng = ng;
    s.point.v = viewer.toward(p);
    s.terms = PhongTerms {
        ka: Vec3::new(0.2, unit(i, 7), 0.1),
        kd: Vec3::new(unit(i, 8), 0.5, 0.25),
        ks,
        shininess: [1.0, 7.5, 40.0, 300.0][(i % 4) as usize],
        emission: Vec3::ZERO,
        alpha: 1.0,
    };
    s
}

fn lights() -> Vec<Light> {
    let mut attenuated = Light::point(Vec3::new(-1.0, 2.5, 1.0), Vec3::new(0.9, 0.7, 0.5));
    attenuated.attenuation = Some([1.0, 0.3, 0.05]);
    vec![
        Light::point(Vec3::new(2.0, 3.0, 4.0), Vec3::splat(0.6)),
        attenuated,
        Light::directional(Vec3::new(0.3, 0.6, -1.0).normalize(), Vec3::splat(0.3)),
        Light::spot(
            Vec3::new(0.0, 3.0, 0.0),
            Vec3::new(0.5, 0.0, 0.2),
            20.0,
            45.0,
            Vec3::ONE,
        ),
        Light::area(
            Vec3::new(-2.0, 4.0, 2.0),
            Vec3::X * 1.5,
            Vec3::Z * 1.5,
            16,
            Vec3::splat(0.8),
        ),
        Light::area(
            Vec3::new(1.0, 2.0, -1.0),
            Vec3::X,
            Vec3::Y * 0.5,
            6,
            Vec3::splat(0.5),
        ),
    ]
}

/// Every record of 3 batches, lanes against the scalar equation, bit for
/// bit, with `occ` (the lanes' `shadows` flag set when `shadows`).
fn lanes_match_scalar<O: Occluder>(occ: &O, shadows: bool, sampling: AreaSampling) {
    let lights = lights();
    for viewer in [Viewer::At(Vec3::new(0.0, 2.0, 5.0)), Viewer::Along(Vec3::Z)] {
        let l = Lighting {
            lights: &lights,
            ambient: Vec3::new(0.08, 0.08, 0.1),
            viewer,
            sampling,
            seed: 11,
        };
        let mut lanes = PhongLanes::default();
        for batch in 0..3u64 {
            // Every seventh lane a miss (not loaded, not asked).
            let mask = (0..64).filter(|i| i % 7 != 3).fold(0u64, |m, i| m | 1 << i);
            let records: Vec<(Surface, SampleKey)> = (0..64)
                .map(|i| {
                    let s = surface(batch * 64 + i, viewer);
                    (s, SampleKey::pixel(batch * 64 + i, (i % 4) as u32, 4))
                })
                .collect();
            for (i, (s, key)) in records.iter().enumerate() {
                if mask >> i & 1 == 1 {
                    lanes.load(i, s, *key);
                }
            }
            lanes.eval(&l, mask, shadows, occ);
            for (i, (s, key)) in records.iter().enumerate() {
                if mask >> i & 1 == 0 {
                    continue;
                }
                let want = match shadows {
                    true => l.eval(&s.terms, &s.point, *key, occ),
                    false => l.eval(&s.terms, &s.point, *key, &NoShadows),
                };
                let got = lanes.colour(i);
                assert_eq!(
                    got.to_array().map(f32::to_bits),
                    want.to_array().map(f32::to_bits),
                    "{sampling:?}, shadows {shadows}, batch {batch} lane {i}: {got} != {want}"
                );
            }
        }
    }
}

#[test]
fn lanes_are_the_scalar_equation_bit_for_bit_without_shadows() {
    lanes_match_scalar(&NoShadows, false, AreaSampling::Grid);
    lanes_match_scalar(&NoShadows, false, AreaSampling::Jittered);
}

#[test]
fn lanes_are_the_scalar_equation_bit_for_bit_with_shadows() {
    lanes_match_scalar(&Hashed, true, AreaSampling::Jittered);
    lanes_match_scalar(&Hashed, true, AreaSampling::Grid);
}

#[test]
fn default_lanes_query_asks_only_the_masked_lanes() {
    let (p, ng, dir) = (Lanes3::ZERO, Lanes3::ZERO, Lanes3::ZERO);
    let max_t = [1.0; 64];
    let occ = Counting(std::cell::Cell::new(0));
    let q = QueryLanes {
        p: &p,
        ng: &ng,
        dir: &dir,
        max_t: &max_t,
    };
    assert_eq!(occ.occluded_lanes(&q, 0b1011 << 40), 0);
    assert_eq!(occ.0.get(), 3);
}

/// The f32 nearest x^s, from f64's powf.
fn reference(x: f32, s: f32) -> f32 {
    (x as f64).powf(s as f64) as f32
}

#[test]
fn spec_pow_is_powf_to_the_last_bit_almost_always() {
    let (mut n, mut off) = (0u32, 0u32);
    for s in [1.0f32, 2.0, 5.0, 12.0, 40.0, 128.0, 300.0, 1000.0, 0.5, 3.7] {
        for i in 1..=20_000u32 {
            // x over (0, 1], densest near 1 (where highlights are).
            let x = 1.0 - (i as f32 / 20_000.0).powi(3);
            let x = if x <= 0.0 { 1e-6 } else { x };
            let (got, want) = (spec_pow(x, s), reference(x, s));
            n += 1;
            if got != want {
                off += 1;
                // Never more than one unit in the last place.
                let ulps = (got.to_bits() as i64 - want.to_bits() as i64).abs();
                assert!(ulps <= 1, "{x}^{s}: {got} vs {want} ({ulps} ulps)");
            }
        }
    }
    assert!(off * 10_000 <= n, "{off} of {n} differ in the last bit");
}

#[test]
fn spec_pow_edges() {
    // x = 1 and s = 0: exactly 1; tiny and subnormal x; x a little over 1.
    assert_eq!(spec_pow(1.0, 40.0), 1.0);
    assert_eq!(spec_pow(0.3, 0.0), 1.0);
    assert_eq!(spec_pow(1e-30, 40.0), 0.0);
    let sub = f32::MIN_POSITIVE / 8.0;
    let (got, want) = (spec_pow(sub, 0.5), reference(sub, 0.5));
    assert!((got - want).abs() <= want * 1.2e-7, "{got} vs {want}");
    let over = 1.0 + f32::EPSILON;
    assert_eq!(spec_pow(over, 1000.0), reference(over, 1000.0));
    // Exact powers: 0.5^s.
    for s in [1.0f32, 2.0, 10.0, 64.0] {
        assert_eq!(spec_pow(0.5, s), 0.5f32.powi(s as i32), "0.5^{s}");
    }
    assert_eq!(spec_pow(0.25, 0.5), 0.5);
}
