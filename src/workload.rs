//! The benchmark workloads: deterministic procedural meshes from about a
//! thousand to several million triangles, and the scene around them that
//! `glint bench`, `cargo bench`, the examples and the tests render. The
//! meshes come in two kinds:
//!
//! - **smooth**: [`primitives::icosphere`] at its 20·4^n sizes, a
//!   latitude-longitude [`primitives::uv_sphere`] in between;
//! - **irregular**: [`primitives::noisy_icosphere`], a geodesic sphere (every
//!   icosahedron face cut into f² triangles, 20·f² in all, any f) whose
//!   vertices are pushed along the sphere's normal by seeded value noise.
//!
//! Both are spheres of radius [`RADIUS`] centred on the origin, so that one
//! camera frames every size the same way: the default camera (at distance
//! 4, 45° field of view) sees the sphere fill most of a square image. Nothing here depends on the clock, the
//! thread count or a random-number crate: the same arguments give the same
//! bytes.

use crate::camera::FilmMap;
use glam::Vec3;

use crate::scene::primitives;
use crate::scene::{Light, Material, Mesh, MeshData, Scene};
use crate::settings::{SceneRender, ShadingModel};

/// Which kind of mesh a benchmark runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MeshKind {
    /// An icosphere or uv-sphere: regular, evenly sized triangles.
    Smooth,
    /// A noise-displaced geodesic sphere.
    Irregular,
}

impl MeshKind {
    /// Both kinds, smooth first.
    pub const ALL: [MeshKind; 2] = [MeshKind::Smooth, MeshKind::Irregular];

    /// The name used in CSV files and tables.
    pub fn name(self) -> &'static str {
        match self {
            MeshKind::Smooth => "smooth",
            MeshKind::Irregular => "irregular",
        }
    }
}

impl std::fmt::Display for MeshKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Radius of every benchmark sphere.
pub const RADIUS: f32 = 1.35;

/// Relative height of the irregular meshes' bumps: radii lie in
/// [RADIUS·(1 - AMPLITUDE), RADIUS·(1 + AMPLITUDE)].
pub const AMPLITUDE: f32 = 0.12;

/// Seed of the irregular meshes' noise in the sweep and the benchmarks.
pub const SEED: u64 = 0x6c69_6e74;

/// A generated mesh and how it was made.
#[derive(Debug, Clone)]
pub struct BenchMesh {
    /// Smooth or irregular.
    pub kind: MeshKind,
    /// The generator and its arguments, e.g. `icosphere r=1.35 n=5` (no
    /// commas).
    pub name: String,
    /// The triangles.
    pub data: MeshData,
}

impl BenchMesh {
    /// The mesh of `kind` with about `target` triangles (see
    /// [`smooth_sphere`] and [`irregular_sphere`] for how close).
    pub fn new(kind: MeshKind, target: usize) -> BenchMesh {
        let (name, data) = match kind {
            MeshKind::Smooth => smooth_sphere(target),
            MeshKind::Irregular => irregular_sphere(target),
        };
        BenchMesh { kind, name, data }
    }

    /// Number of triangles.
    pub fn triangles(&self) -> usize {
        self.data.triangle_count()
    }
}

/// `Some(n)` when `triangles` is exactly an icosphere's 20·4^n.
pub fn icosphere_level(triangles: usize) -> Option<u32> {
    (0..=12).find(|&n| 20usize << (2 * n) == triangles)
}

/// The smooth sphere of radius [`RADIUS`] with about `target` triangles: the icosphere
/// when `target` is exactly 20·4^n, otherwise the uv-sphere of `rings`
/// rings and 2·`rings` segments (4·rings·(rings - 1) triangles) nearest to
/// `target`.
pub fn smooth_sphere(target: usize) -> (String, MeshData) {
    if let Some(n) = icosphere_level(target) {
        return (
            format!("icosphere r={RADIUS} n={n}"),
            primitives::icosphere(RADIUS, n),
        );
    }
    let rings = (((1.0 + (1.0 + target as f64).sqrt()) / 2.0).round() as u32).max(2);
    let segments = 2 * rings;
    (
        format!("uv_sphere r={RADIUS} {segments}x{rings}"),
        primitives::uv_sphere(RADIUS, segments, rings),
    )
}

/// The geodesic frequency whose 20·f² triangles are nearest to `target`.
pub fn frequency_for(target: usize) -> u32 {
    ((target as f64 / 20.0).sqrt().round() as u32).max(1)
}

/// The irregular sphere of radius [`RADIUS`] with about `target` triangles:
/// [`primitives::noisy_icosphere`] of frequency [`frequency_for`]`(target)`,
/// amplitude [`AMPLITUDE`] and seed [`SEED`]. For `target` = 20·4^n it has
/// exactly as many triangles as the icosphere of level n.
pub fn irregular_sphere(target: usize) -> (String, MeshData) {
    let f = frequency_for(target);
    (
        format!("noisy_icosphere r={RADIUS} f={f} amplitude={AMPLITUDE} seed={SEED}"),
        primitives::noisy_icosphere(RADIUS, f, AMPLITUDE, SEED),
    )
}

/// The primary-ray benchmark scene of the performance work: the irregular
/// (noise-displaced) sphere with at least `triangles` triangles
/// ([`crate::scene::primitives::frequency_for`]), `size` × `size`, in [`bench_scene`].
pub fn primary_ray_scene(triangles: usize, size: u32, seed: u64) -> Scene {
    let f = crate::scene::primitives::frequency_for(triangles);
    let mesh = crate::scene::primitives::noisy_icosphere(RADIUS, f, AMPLITUDE, seed);
    bench_scene(mesh, size, size)
}

/// The benchmark scene around `data`: the default camera, a lecture
/// material with a highlight, one point light, Phong, 1 spp, no shadows.
pub fn bench_scene(data: MeshData, width: u32, height: u32) -> Scene {
    let mut scene = Scene::default();
    let m = scene.add_material(
        Material::lecture(Vec3::new(0.9, 0.45, 0.2)).with_specular(Vec3::splat(0.6), 40.0),
    );
    scene.meshes.push(Mesh::new("sphere", data, m));
    scene
        .lights
        .push(Light::point(Vec3::new(2.0, 3.0, 4.0), Vec3::splat(0.8)));
    scene.ambient = Vec3::splat(0.2);
    scene.render = SceneRender {
        width: Some(width),
        height: Some(height),
        shading: Some(ShadingModel::Phong),
        spp: Some(1),
        shadows: Some(false),
        ..SceneRender::default()
    };
    scene
}

/// The camera's primary-ray directions through every pixel centre of the
/// scene's image, row by row.
pub fn primary_directions(scene: &Scene) -> Vec<Vec3> {
    let s = scene.render.settings();
    let (w, h) = (s.width, s.height);
    let film = scene.camera.film(w, h);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let (sx, sy) = FilmMap::pixel_centre(x, y);
            film.direction(sx, sy)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frequency_two_has_documented_counts() {
        let m = primitives::noisy_icosphere(1.0, 2, 0.0, 1);
        assert_eq!(m.triangles.len(), 80);
        assert_eq!(m.positions.len(), 42);
        // With no displacement every vertex is on the unit sphere.
        for p in &m.positions {
            assert!((p.length() - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn smooth_sizes() {
        assert_eq!(icosphere_level(20 * 4usize.pow(5)), Some(5));
        assert_eq!(icosphere_level(20 * 4usize.pow(5) + 1), None);
        let (name, m) = smooth_sphere(20 * 4usize.pow(3));
        assert_eq!(
            (name.as_str(), m.triangles.len()),
            ("icosphere r=1.35 n=3", 1280)
        );
        let (name, m) = smooth_sphere(2560);
        assert_eq!(name, "uv_sphere r=1.35 52x26");
        assert_eq!(m.triangles.len(), 4 * 26 * 25);
    }
}
