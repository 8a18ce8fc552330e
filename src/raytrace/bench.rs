//! The primary-ray benchmark scene: an irregular (noise-displaced)
//! geodesic sphere filling most of a square view, one Phong material, one
//! point light, no shadows, 1 spp.

use glam::Vec3;

use crate::primitives::{frequency_for, noisy_icosphere};
use crate::render::RenderSettings;
use crate::scene::{Light, Material, Mesh, Scene};
use crate::shading::ShadingModel;

/// Radius of the benchmark sphere (the default camera at distance 4 with
/// a 45° field of view sees ±1.66 at the centre's depth).
pub const RADIUS: f32 = 1.35;
/// Relative amplitude of the noise displacement.
pub const AMPLITUDE: f32 = 0.12;

/// The benchmark scene with at least `triangles` triangles
/// (20·n² for the smallest such n), rendered `size` × `size`.
pub fn scene(triangles: usize, size: u32, seed: u64) -> Scene {
    let mesh = noisy_icosphere(RADIUS, frequency_for(triangles), AMPLITUDE, seed);
    let mut scene = Scene::default();
    let m = scene.add_material(
        Material::lecture(Vec3::new(0.8, 0.45, 0.2)).with_specular(Vec3::splat(0.5), 40.0),
    );
    scene.meshes.push(Mesh::new("noisy sphere", mesh, m));
    scene
        .lights
        .push(Light::point(Vec3::new(3.0, 4.0, 5.0), Vec3::splat(0.8)));
    scene.ambient = Vec3::splat(0.15);
    scene.settings = RenderSettings {
        width: size,
        height: size,
        shading: ShadingModel::Phong,
        spp: 1,
        shadows: false,
        ..RenderSettings::default()
    };
    scene
}
