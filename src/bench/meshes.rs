//! Deterministic procedural meshes for the benchmarks, from about a
//! thousand to several million triangles, in two kinds:
//!
//! - **smooth**: [`primitives::icosphere`] at its 20·4^n sizes, a
//!   latitude-longitude [`primitives::uv_sphere`] in between;
//! - **irregular**: [`noisy_geodesic_sphere`], a geodesic sphere (every
//!   icosahedron face cut into f² triangles, 20·f² in all, any f) whose
//!   vertices are pushed along the sphere's normal by seeded value noise.
//!
//! Both are spheres of radius [`RADIUS`] centred on the origin, so that one
//! camera frames every size the same way: the default camera (at distance
//! 4, 45° field of view) sees the sphere fill most of a square image. Nothing here depends on the clock, the
//! thread count or a random-number crate: the same arguments give the same
//! bytes.

use std::collections::HashMap;

use glam::Vec3;
use rayon::prelude::*;

use crate::primitives;
use crate::sampling::{hash, unit_f32};
use crate::scene::MeshData;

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
pub const AMPLITUDE: f32 = 0.15;

/// Seed of the irregular meshes' noise in the sweep and the benchmarks.
pub const SEED: u64 = 0x6c69_6e74;

/// Octaves of the displacement noise (lattice frequencies 2, 4, .. 32).
const OCTAVES: u32 = 5;

/// Lattice frequency of the first octave.
const BASE_FREQUENCY: f32 = 2.0;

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

/// The irregular sphere of radius [`RADIUS`] with about `target` triangles: the
/// [`noisy_geodesic_sphere`] of frequency [`frequency_for`]`(target)`,
/// amplitude [`AMPLITUDE`] and seed [`SEED`]. For `target` = 20·4^n it has
/// exactly as many triangles as the icosphere of level n.
pub fn irregular_sphere(target: usize) -> (String, MeshData) {
    let f = frequency_for(target);
    (
        format!("noisy_geodesic r={RADIUS} f={f} amplitude={AMPLITUDE} seed={SEED}"),
        noisy_geodesic_sphere(RADIUS, f, AMPLITUDE, SEED),
    )
}

/// The twelve corners of the unit icosahedron.
fn icosahedron_corners() -> [Vec3; 12] {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    [
        Vec3::new(-1.0, t, 0.0),
        Vec3::new(1.0, t, 0.0),
        Vec3::new(-1.0, -t, 0.0),
        Vec3::new(1.0, -t, 0.0),
        Vec3::new(0.0, -1.0, t),
        Vec3::new(0.0, 1.0, t),
        Vec3::new(0.0, -1.0, -t),
        Vec3::new(0.0, 1.0, -t),
        Vec3::new(t, 0.0, -1.0),
        Vec3::new(t, 0.0, 1.0),
        Vec3::new(-t, 0.0, -1.0),
        Vec3::new(-t, 0.0, 1.0),
    ]
    .map(Vec3::normalize)
}

/// The icosahedron's faces, counter-clockwise from outside.
const ICOSAHEDRON_FACES: [[u32; 3]; 20] = [
    [0, 11, 5],
    [0, 5, 1],
    [0, 1, 7],
    [0, 7, 10],
    [0, 10, 11],
    [1, 5, 9],
    [5, 11, 4],
    [11, 10, 2],
    [10, 7, 6],
    [7, 1, 8],
    [3, 9, 4],
    [3, 4, 2],
    [3, 2, 6],
    [3, 6, 8],
    [3, 8, 9],
    [4, 9, 5],
    [2, 4, 11],
    [6, 2, 10],
    [8, 6, 7],
    [9, 8, 1],
];

/// A geodesic sphere of `frequency` f ≥ 1, displaced along its normal by
/// value noise: every icosahedron face is cut into an f × f triangular
/// lattice (20·f² triangles, 10·f² + 2 vertices, every edge shared by
/// exactly two triangles, counter-clockwise from outside), each lattice
/// point is projected onto the unit sphere at direction u and placed at
/// `radius · (1 + amplitude · noise(u))`, where `noise` in [-1, 1] is
/// fractal value noise (trilinear, smoothstep-weighted, 5 octaves) of a
/// lattice hashed with `seed`. Vertices on a shared icosahedron edge are
/// made once from integer lattice weights, so neighbouring faces share
/// them bit for bit. Normals are left to the loader's area-weighted rule.
pub fn noisy_geodesic_sphere(radius: f32, frequency: u32, amplitude: f32, seed: u64) -> MeshData {
    let f = frequency.max(1);
    let corners = icosahedron_corners();
    // Each undirected icosahedron edge, numbered in first-seen order.
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    for face in &ICOSAHEDRON_FACES {
        for e in 0..3 {
            let (a, b) = (face[e], face[(e + 1) % 3]);
            let n = edges.len() as u32;
            edges.entry((a.min(b), a.max(b))).or_insert(n);
        }
    }
    debug_assert_eq!(edges.len(), 30);
    let per_edge = f - 1;
    let edge_base = 12;
    let interior_base = edge_base + 30 * per_edge;
    let per_face = if f >= 3 { (f - 1) * (f - 2) / 2 } else { 0 };
    let vertex_count = interior_base + 20 * per_face;
    debug_assert_eq!(vertex_count as u64, 10 * f as u64 * f as u64 + 2);

    // Directions from integer weights over the corners, once per vertex.
    let mut dirs = vec![Vec3::ZERO; vertex_count as usize];
    dirs[..12].copy_from_slice(&corners);
    for (&(a, b), &e) in &edges {
        for s in 1..f {
            let p = corners[a as usize] * (f - s) as f32 + corners[b as usize] * s as f32;
            dirs[(edge_base + e * per_edge + s - 1) as usize] = p.normalize();
        }
    }
    // The index of lattice point (i, j) of face `fi` = weights
    // (f - i - j, i, j) on its corners (A, B, C).
    let index = |fi: usize, i: u32, j: u32| -> u32 {
        let face = ICOSAHEDRON_FACES[fi];
        let w = [f - i - j, i, j];
        let nonzero = w.iter().filter(|&&x| x > 0).count();
        match nonzero {
            1 => face[w.iter().position(|&x| x > 0).unwrap()],
            2 => {
                let zero = w.iter().position(|&x| x == 0).unwrap();
                let (p, q) = ((zero + 1) % 3, (zero + 2) % 3);
                let (lo, hi) = if face[p] < face[q] { (p, q) } else { (q, p) };
                let e = edges[&(face[lo], face[hi])];
                // Steps from the lower corner toward the higher one.
                edge_base + e * per_edge + w[hi] - 1
            }
            _ => {
                // Interior points (i ≥ 1, j ≥ 1, i + j ≤ f - 1), row by row.
                let before: u32 = (1..i).map(|r| f - 1 - r).sum();
                interior_base + fi as u32 * per_face + before + (j - 1)
            }
        }
    };
    for (fi, face) in ICOSAHEDRON_FACES.iter().enumerate() {
        let [a, b, c] = face.map(|k| corners[k as usize]);
        for i in 1..f {
            for j in 1..f - i {
                let p = a * (f - i - j) as f32 + b * i as f32 + c * j as f32;
                dirs[index(fi, i, j) as usize] = p.normalize();
            }
        }
    }
    let mut triangles = Vec::with_capacity(20 * f as usize * f as usize);
    for fi in 0..20 {
        for i in 0..f {
            for j in 0..f - i {
                let (v00, v10, v01) = (index(fi, i, j), index(fi, i + 1, j), index(fi, i, j + 1));
                triangles.push([v00, v10, v01]);
                if i + j + 1 < f {
                    triangles.push([v10, index(fi, i + 1, j + 1), v01]);
                }
            }
        }
    }
    let positions = dirs
        .par_iter()
        .map(|&u| u * (radius * (1.0 + amplitude * fractal_noise(u, seed))))
        .collect();
    MeshData {
        positions,
        normals: None,
        triangles,
    }
}

/// Fractal value noise in [-1, 1]: octaves of [`value_noise`] at
/// frequencies 2, 4, .. with weights 1, 1/2, .., normalized.
pub fn fractal_noise(p: Vec3, seed: u64) -> f32 {
    let (mut sum, mut norm, mut freq, mut weight) = (0.0, 0.0, BASE_FREQUENCY, 1.0);
    for octave in 0..OCTAVES {
        sum += weight * value_noise(p * freq, seed.wrapping_add(octave as u64));
        norm += weight;
        freq *= 2.0;
        weight *= 0.5;
    }
    sum / norm
}

/// Value noise in [-1, 1]: a hashed value at every integer lattice point,
/// blended trilinearly with smoothstep weights.
pub fn value_noise(p: Vec3, seed: u64) -> f32 {
    let cell = p.floor();
    let t = p - cell;
    let s = t * t * (Vec3::splat(3.0) - 2.0 * t);
    let (x0, y0, z0) = (cell.x as i64, cell.y as i64, cell.z as i64);
    let lattice = |dx: i64, dy: i64, dz: i64| -> f32 {
        let h = hash(seed, (x0 + dx) as u64, (y0 + dy) as u64, (z0 + dz) as u64);
        2.0 * unit_f32(h) - 1.0
    };
    let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
    let x00 = lerp(lattice(0, 0, 0), lattice(1, 0, 0), s.x);
    let x10 = lerp(lattice(0, 1, 0), lattice(1, 1, 0), s.x);
    let x01 = lerp(lattice(0, 0, 1), lattice(1, 0, 1), s.x);
    let x11 = lerp(lattice(0, 1, 1), lattice(1, 1, 1), s.x);
    lerp(lerp(x00, x10, s.y), lerp(x01, x11, s.y), s.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frequency_two_has_documented_counts() {
        let m = noisy_geodesic_sphere(1.0, 2, 0.0, 1);
        assert_eq!(m.triangles.len(), 80);
        assert_eq!(m.positions.len(), 42);
        // With no displacement every vertex is on the unit sphere.
        for p in &m.positions {
            assert!((p.length() - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn noise_is_bounded() {
        for k in 0..2000 {
            let p = Vec3::new(k as f32 * 0.37, k as f32 * -0.11, (k % 17) as f32 * 0.29);
            let n = fractal_noise(p, 9);
            assert!((-1.0..=1.0).contains(&n), "{n}");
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
