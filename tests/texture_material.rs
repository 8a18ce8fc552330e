//! Known answers for the per-texel material arithmetic (`spec/textures.md`,
//! "Normal maps" and "What a material supplies"), worked out by hand in the
//! comments: a normal map that tilts the normal by a known angle, and the
//! PBR→Phong terms at known inputs.

mod common;

use glam::Vec3;
use glint::texture::pbr_to_phong::{
    f0_from_ior, metallic_roughness, occlusion, shininess_from_roughness, specular_reflectance,
};
use glint::texture::{PbrInputs, pbr_to_phong, perturb_normal};

use common::texture::*;

#[test]
fn normal_map_tilts_the_normal_by_a_known_angle() {
    // t = (0.5 + 0.5 sin θ, 0.5, 0.5 + 0.5 cos θ) → n = (sin θ, 0, cos θ)
    // in (T, B, N): the normal tilts by θ toward T.
    let (n, t) = (Vec3::Z, Vec3::X);
    for deg in [10.0f32, 30.0, 60.0] {
        let th = deg.to_radians();
        let rgb = Vec3::new(0.5 + 0.5 * th.sin(), 0.5, 0.5 + 0.5 * th.cos());
        let s = perturb_normal(n, t, 1.0, rgb, 1.0);
        assert!((s.dot(n).clamp(-1.0, 1.0).acos().to_degrees() - deg).abs() < 1e-3);
        assert!(
            (s - Vec3::new(th.sin(), 0.0, th.cos())).length() < 1e-5,
            "{s}"
        );
        // Green with w = −1: B = cross(N, T)·(−1) = −y, so the tilt is toward −y.
        let g = Vec3::new(0.5, 0.5 + 0.5 * th.sin(), 0.5 + 0.5 * th.cos());
        let s = perturb_normal(n, t, -1.0, g, 1.0);
        assert!(
            (s - Vec3::new(0.0, -th.sin(), th.cos())).length() < 1e-5,
            "{s}"
        );
    }
    // scale 2 on t = (0.75, 0.5, 1): n = (0.5·2, 0, 1) → 45°.
    let s = perturb_normal(n, t, 1.0, Vec3::new(0.75, 0.5, 1.0), 2.0);
    assert!((s - Vec3::new(1.0, 0.0, 1.0).normalize()).length() < 1e-6);
    // Gram–Schmidt: T = (1, 0, 1) against N = z becomes x; N is normalized.
    let rgb = Vec3::new(0.5 + 0.5 * 0.6, 0.5, 0.5 + 0.5 * 0.8);
    let s = perturb_normal(
        Vec3::new(0.0, 0.0, 3.0),
        Vec3::new(1.0, 0.0, 1.0),
        1.0,
        rgb,
        1.0,
    );
    assert!((s - Vec3::new(0.6, 0.0, 0.8)).length() < 1e-6, "{s}");
}

#[test]
fn pbr_to_phong_at_known_inputs() {
    // s = clamp(2/α² − 2, 1, 1000), α = r²: r = 0.5 → α² = 1/16 → 30;
    // r = 0 → 1000; r = 1 → 0 → 1; r = 0.7 → α² = 0.2401 → 6.329862…
    assert_eq!(shininess_from_roughness(0.5), 30.0);
    assert_eq!(shininess_from_roughness(0.0), 1000.0);
    assert_eq!(shininess_from_roughness(1.0), 1.0);
    assert!((shininess_from_roughness(0.7) - 6.329_862_6).abs() < 1e-4);
    assert_eq!(
        shininess_from_roughness(0.1),
        1000.0,
        "2/1e-4 − 2 clamps to 1000"
    );

    let c = Vec3::new(0.8, 0.4, 0.2);
    let base = PbrInputs {
        base_color: c,
        alpha: 0.7,
        metallic: 0.0,
        roughness: 0.5,
        occlusion: 1.0,
        emission: Vec3::new(0.1, 0.2, 0.3),
        specular: Vec3::splat(0.04),
    };
    // m = 0: Kd = c, Ks = F, Ka = c.
    let p = pbr_to_phong(&base);
    assert_eq!(
        (p.kd, p.ks, p.ka, p.shininess, p.alpha),
        (c, Vec3::splat(0.04), c, 30.0, 0.7)
    );
    assert_eq!(p.emission, base.emission);
    // m = 1: Kd = 0, Ks = c; ao = 0.5: Ka = c/2 (metals keep their colour in Ka).
    let p = pbr_to_phong(&PbrInputs {
        metallic: 1.0,
        occlusion: 0.5,
        ..base
    });
    assert_eq!((p.kd, p.ks, p.ka), (Vec3::ZERO, c, c * 0.5));
    // m = 0.25: Kd = 0.75c = (0.6, 0.3, 0.15); Ks = 0.04·0.75 + 0.25c = (0.23, 0.13, 0.08).
    let p = pbr_to_phong(&PbrInputs {
        metallic: 0.25,
        ..base
    });
    assert!((p.kd - Vec3::new(0.6, 0.3, 0.15)).length() < EPS);
    assert!((p.ks - Vec3::new(0.23, 0.13, 0.08)).length() < EPS);

    // The input helpers: F0 of IOR 1.5 is (0.5/2.5)² = 0.04; IOR 2 → (1/3)².
    assert!((f0_from_ior(1.5) - 0.04).abs() < 1e-7);
    assert!((f0_from_ior(2.0) - 1.0 / 9.0).abs() < 1e-7);
    // KHR_materials_specular: min(0.04·(30, 10, 1)·1, 1)·0.5·0.8 = (1, 0.4, 0.04)·0.4.
    let f = specular_reflectance(0.04, Vec3::new(30.0, 10.0, 1.0), Vec3::ONE, 0.5, 0.8);
    assert!((f - Vec3::new(0.4, 0.16, 0.016)).length() < 1e-6, "{f}");
    // ao = 1 + 0.5·(0.2 − 1) = 0.6; metallic-roughness reads b and g.
    assert!((occlusion(0.5, 0.2) - 0.6).abs() < 1e-7);
    assert_eq!(
        metallic_roughness(0.5, 0.8, Vec3::new(0.9, 0.25, 1.0)),
        (0.5, 0.2)
    );
}
