//! Built-in meshes, so that scenes need no binary files: every one is
//! centred on the origin, counter-clockwise from outside, with analytic
//! unit normals and texture coordinates (TEXCOORD_0, glTF's convention:
//! (0, 0) is the image's top-left corner, v runs down). Each maps the
//! image upright and unmirrored as seen from outside:
//!
//! - **sphere**: u = φ/2π along the longitude φ (0 at +z, turning toward
//!   +x), v = θ/π from the north pole (+y, v = 0) down. The seam column
//!   (u = 1) and each pole's vertex per segment (u at the middle of the
//!   segment) are extra copies.
//! - **icosphere**: the same spherical mapping, u = atan2(x, z)/2π in
//!   [0, 1), v = acos(y)/π. A triangle that straddles the seam (its
//!   corners' u spread over more than 1/2) gets copies of its corners
//!   with u < 1/2 at u + 1, and a corner on a pole (x = z = 0) a copy at
//!   the mean u of the triangle's other two corners.
//! - **plane**: u = x/size + 1/2, v = z/size + 1/2: seen from above, the
//!   image's top toward −z.
//! - **cube**: each face shows the whole image, [0, 1]². Side faces seen
//!   from outside with +y up; the top face seen from above with its top
//!   toward −z, the bottom face seen from below with its top toward +z.
//! - **torus**: u = i/segments around the ring (0 at +x, turning toward
//!   −z), v = 1 − j/sides around the tube (the outer equator at v = 0 and
//!   1, v falling over the top): the seam row and column are extra copies.
//!
//! Seam copies are appended after the original vertices and the triangles
//! keep their order, corners and winding.
//!
//! | scene key `primitive` | function | size keys |
//! |---|---|---|
//! | `"sphere"` | [`uv_sphere`] | `radius`, `segments`, `rings` |
//! | `"icosphere"` | [`icosphere`] | `radius`, `subdivisions` |
//! | `"plane"` | [`plane`] | `size`, `subdivisions` |
//! | `"cube"` | [`cube`] | `size` |
//! | `"torus"` | [`torus`] | `radius`, `tube_radius`, `segments`, `sides` |

use std::collections::HashMap;
use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};

use super::primitive_uvs::{cube_face_axes, spherical_uvs};
use crate::scene::MeshData;

/// A latitude-longitude sphere: `segments` ≥ 3 around the Y axis, `rings`
/// ≥ 2 from pole to pole, one vertex at each pole. Low counts give the
/// lecture's faceted sphere.
pub fn uv_sphere(radius: f32, segments: u32, rings: u32) -> MeshData {
    let (seg, rings) = (segments.max(3), rings.max(2));
    let mut positions = vec![Vec3::Y];
    let mut uvs = vec![Vec2::new(0.5 / seg as f32, 0.0)];
    for i in 1..rings {
        let theta = PI * i as f32 / rings as f32;
        for j in 0..seg {
            let phi = TAU * j as f32 / seg as f32;
            positions.push(Vec3::new(
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            ));
            uvs.push(Vec2::new(j as f32 / seg as f32, i as f32 / rings as f32));
        }
    }
    positions.push(Vec3::NEG_Y);
    uvs.push(Vec2::new(0.5 / seg as f32, 1.0));
    let bottom = positions.len() as u32 - 1;
    // Seam copies (u = 1) of each ring's first vertex, then a copy of each
    // pole per segment after the first.
    let seam = positions.len() as u32;
    for i in 1..rings {
        let k = (1 + (i - 1) * seg) as usize;
        positions.push(positions[k]);
        uvs.push(Vec2::new(1.0, i as f32 / rings as f32));
    }
    let poles = positions.len() as u32;
    for (pole, v) in [(0u32, 0.0f32), (bottom, 1.0)] {
        for j in 1..seg {
            positions.push(positions[pole as usize]);
            uvs.push(Vec2::new((j as f32 + 0.5) / seg as f32, v));
        }
    }
    let ring = |i: u32, j: u32| match j {
        j if j == seg => seam + i - 1,
        j => 1 + (i - 1) * seg + j,
    };
    let top = |j: u32| if j == 0 { 0 } else { poles + j - 1 };
    let low = |j: u32| {
        if j == 0 {
            bottom
        } else {
            poles + seg - 1 + j - 1
        }
    };
    let mut triangles = Vec::new();
    for j in 0..seg {
        triangles.push([top(j), ring(1, j), ring(1, j + 1)]);
    }
    for i in 1..rings - 1 {
        for j in 0..seg {
            let (a, b) = (ring(i, j), ring(i, j + 1));
            let (c, d) = (ring(i + 1, j), ring(i + 1, j + 1));
            triangles.push([a, c, d]);
            triangles.push([a, d, b]);
        }
    }
    for j in 0..seg {
        triangles.push([low(j), ring(rings - 1, j + 1), ring(rings - 1, j)]);
    }
    let mut m = scaled_unit_sphere(positions, triangles, radius);
    m.uvs = vec![uvs];
    m
}

fn scaled_unit_sphere(unit: Vec<Vec3>, triangles: Vec<[u32; 3]>, radius: f32) -> MeshData {
    MeshData {
        positions: unit.iter().map(|&p| p * radius).collect(),
        normals: Some(unit),
        triangles,
        ..MeshData::default()
    }
}

/// An icosahedron subdivided `subdivisions` times (each step splits every
/// triangle in four), projected onto the sphere: 20·4^n triangles.
pub fn icosphere(radius: f32, subdivisions: u32) -> MeshData {
    let (mut positions, mut triangles) = unit_icosphere(subdivisions);
    let uvs = spherical_uvs(&mut positions, &mut triangles);
    let mut m = scaled_unit_sphere(positions, triangles, radius);
    m.uvs = vec![uvs];
    m
}

/// The icosphere's unit vertices and triangles, each vertex shared by all
/// its triangles (no seam copies).
fn unit_icosphere(subdivisions: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut triangles: Vec<[u32; 3]> = vec![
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
    for _ in 0..subdivisions.min(12) {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut midpoint = |a: u32, b: u32, pos: &mut Vec<Vec3>| {
            let key = (a.min(b), a.max(b));
            *mid.entry(key).or_insert_with(|| {
                pos.push(((pos[a as usize] + pos[b as usize]) * 0.5).normalize());
                pos.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(triangles.len() * 4);
        for &[a, b, c] in &triangles {
            let ab = midpoint(a, b, &mut positions);
            let bc = midpoint(b, c, &mut positions);
            let ca = midpoint(c, a, &mut positions);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = next;
    }
    (positions, triangles)
}

/// A square of side `size` in the XZ plane facing +Y, split into
/// `subdivisions` × `subdivisions` quads of two triangles.
pub fn plane(size: f32, subdivisions: u32) -> MeshData {
    let n = subdivisions.max(1);
    let mut positions = Vec::new();
    let mut uvs = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            let x = size * (j as f32 / n as f32 - 0.5);
            let z = size * (i as f32 / n as f32 - 0.5);
            positions.push(Vec3::new(x, 0.0, z));
            uvs.push(Vec2::new(j as f32 / n as f32, i as f32 / n as f32));
        }
    }
    let at = |i: u32, j: u32| i * (n + 1) + j;
    let mut triangles = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    MeshData {
        normals: Some(vec![Vec3::Y; positions.len()]),
        positions,
        triangles,
        uvs: vec![uvs],
        ..MeshData::default()
    }
}

/// An axis-aligned cube of edge `size`: 6 faces of 4 vertices each, with
/// the face normal at every vertex.
pub fn cube(size: f32) -> MeshData {
    let h = size * 0.5;
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut uvs = Vec::new();
    let mut triangles = Vec::new();
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let mut n = Vec3::ZERO;
            n[axis] = sign;
            // Two tangents with u × v = n.
            let mut u = Vec3::ZERO;
            u[(axis + 1) % 3] = 1.0;
            let mut v = Vec3::ZERO;
            v[(axis + 2) % 3] = sign;
            let base = positions.len() as u32;
            let (right, down) = cube_face_axes(n);
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let unit = n + u * a + v * b;
                positions.push(unit * h);
                normals.push(n);
                uvs.push((Vec2::new(unit.dot(right), unit.dot(down)) + 1.0) * 0.5);
            }
            triangles.push([base, base + 1, base + 2]);
            triangles.push([base, base + 2, base + 3]);
        }
    }
    MeshData {
        positions,
        normals: Some(normals),
        triangles,
        uvs: vec![uvs],
        ..MeshData::default()
    }
}

/// A torus around the Y axis: the tube's centre circle has `radius`, the
/// tube `tube_radius`; `segments` around the axis, `sides` around the tube.
pub fn torus(radius: f32, tube_radius: f32, segments: u32, sides: u32) -> MeshData {
    let (seg, sides) = (segments.max(3), sides.max(3));
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut uvs = Vec::new();
    let uv = |i: u32, j: u32| Vec2::new(i as f32 / seg as f32, 1.0 - j as f32 / sides as f32);
    for i in 0..seg {
        let u = TAU * i as f32 / seg as f32;
        let centre = Vec3::new(u.cos(), 0.0, -u.sin());
        for j in 0..sides {
            let v = TAU * j as f32 / sides as f32;
            let n = centre * v.cos() + Vec3::Y * v.sin();
            positions.push(centre * radius + n * tube_radius);
            normals.push(n);
            uvs.push(uv(i, j));
        }
    }
    // Seam copies: the ring i = segments (of i = 0), then the column
    // j = sides (of j = 0) for i = 0..=segments.
    let ring_seam = positions.len() as u32;
    for j in 0..sides {
        positions.push(positions[j as usize]);
        normals.push(normals[j as usize]);
        uvs.push(uv(seg, j));
    }
    let tube_seam = positions.len() as u32;
    for i in 0..=seg {
        let k = ((i % seg) * sides) as usize;
        positions.push(positions[k]);
        normals.push(normals[k]);
        uvs.push(uv(i, sides));
    }
    let at = |i: u32, j: u32| match (i, j) {
        (i, j) if j == sides => tube_seam + i,
        (i, j) if i == seg => ring_seam + j,
        (i, j) => i * sides + j,
    };
    let mut triangles = Vec::new();
    for i in 0..seg {
        for j in 0..sides {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    MeshData {
        positions,
        normals: Some(normals),
        triangles,
        uvs: vec![uvs],
        ..MeshData::default()
    }
}

/// The 12 corners and 20 counter-clockwise faces of the unit icosahedron.
fn icosahedron() -> (Vec<Vec3>, Vec<[u32; 3]>) {
    unit_icosphere(0)
}

/// A geodesic sphere with every icosahedron face split into
/// `frequency`² triangles (20·frequency² in all, frequency ≥ 1), each
/// vertex pushed along its direction by smooth 3D value noise: the vertex
/// at unit direction u lies at `radius · (1 + amplitude · n(u))` with n in
/// [-1, 1]. The same arguments always give the same mesh. Vertex normals
/// are left to be derived (area-weighted) from the displaced surface.
///
/// This is the irregular benchmark mesh: its triangles vary in size and
/// orientation, unlike [`icosphere`]'s.
pub fn noisy_icosphere(radius: f32, frequency: u32, amplitude: f32, seed: u64) -> MeshData {
    let n = frequency.max(1);
    let (corners, faces) = icosahedron();
    let mut dirs: Vec<Vec3> = corners.clone();
    // The n - 1 inner points of each edge, from its lower corner up.
    let mut edge_start: HashMap<(u32, u32), u32> = HashMap::new();
    for &[a, b, c] in &faces {
        for (u, v) in [(a, b), (b, c), (c, a)] {
            let key = (u.min(v), u.max(v));
            edge_start.entry(key).or_insert_with(|| {
                let start = dirs.len() as u32;
                let (p, q) = (corners[key.0 as usize], corners[key.1 as usize]);
                for s in 1..n {
                    let w = s as f32 / n as f32;
                    dirs.push((p * (1.0 - w) + q * w).normalize());
                }
                start
            });
        }
    }
    // Vertex of edge u→v at step s (0 < s < n) from u.
    let on_edge = |u: u32, v: u32, s: u32| -> u32 {
        let start = edge_start[&(u.min(v), u.max(v))];
        if u < v {
            start + s - 1
        } else {
            start + n - s - 1
        }
    };
    let mut triangles = Vec::with_capacity(20 * n as usize * n as usize);
    let mut grid = vec![0u32; ((n + 1) * (n + 1)) as usize];
    for &[a, b, c] in &faces {
        let (pa, pb, pc) = (
            corners[a as usize],
            corners[b as usize],
            corners[c as usize],
        );
        // Point (i, j) = a + i/n·(b - a) + j/n·(c - a), i + j ≤ n.
        for i in 0..=n {
            for j in 0..=n - i {
                let k = n - i - j;
                let id = if i == 0 && j == 0 {
                    a
                } else if i == n {
                    b
                } else if j == n {
                    c
                } else if j == 0 {
                    on_edge(a, b, i)
                } else if i == 0 {
                    on_edge(a, c, j)
                } else if k == 0 {
                    on_edge(b, c, j)
                } else {
                    let inv = 1.0 / n as f32;
                    let p = pa * (k as f32 * inv) + pb * (i as f32 * inv) + pc * (j as f32 * inv);
                    dirs.push(p.normalize());
                    dirs.len() as u32 - 1
                };
                grid[(i * (n + 1) + j) as usize] = id;
            }
        }
        let at = |i: u32, j: u32| grid[(i * (n + 1) + j) as usize];
        for i in 0..n {
            for j in 0..n - i {
                triangles.push([at(i, j), at(i + 1, j), at(i, j + 1)]);
                if i + j + 1 < n {
                    triangles.push([at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]);
                }
            }
        }
    }
    let positions = dirs
        .iter()
        .map(|&u| u * (radius * (1.0 + amplitude * fractal_noise(u * 2.0, seed))))
        .collect();
    MeshData {
        positions,
        normals: None,
        triangles,
        ..MeshData::default()
    }
}

/// The smallest [`noisy_icosphere`] frequency giving at least `triangles`
/// triangles.
pub fn frequency_for(triangles: usize) -> u32 {
    let mut n = ((triangles as f64 / 20.0).sqrt().floor() as u32).max(1);
    while 20 * (n as usize) * (n as usize) < triangles {
        n += 1;
    }
    n
}

/// Four octaves of value noise, in [-1, 1].
fn fractal_noise(p: Vec3, seed: u64) -> f32 {
    let (mut sum, mut amp, mut norm, mut f) = (0.0, 1.0, 0.0, 1.0);
    for octave in 0..4u64 {
        sum += amp * value_noise(p * f, seed.wrapping_add(octave));
        norm += amp;
        amp *= 0.5;
        f *= 2.03;
    }
    sum / norm
}

/// Trilinear (smoothstep-weighted) interpolation of hashed lattice values
/// in [-1, 1].
fn value_noise(p: Vec3, seed: u64) -> f32 {
    let cell = p.floor();
    let f = p - cell;
    let w = f * f * (Vec3::splat(3.0) - 2.0 * f);
    let (x, y, z) = (cell.x as i64, cell.y as i64, cell.z as i64);
    let lattice = |dx: i64, dy: i64, dz: i64| -> f32 {
        let mut h = seed ^ 0x9E37_79B9_7F4A_7C15;
        for v in [x + dx, y + dy, z + dz] {
            h = (h ^ v as u64).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            h ^= h >> 31;
        }
        (h >> 40) as f32 / (1u64 << 23) as f32 - 1.0
    };
    let lerp = |a: f32, b: f32, t: f32| a + (b - a) * t;
    let x0 = lerp(lattice(0, 0, 0), lattice(1, 0, 0), w.x);
    let x1 = lerp(lattice(0, 1, 0), lattice(1, 1, 0), w.x);
    let x2 = lerp(lattice(0, 0, 1), lattice(1, 0, 1), w.x);
    let x3 = lerp(lattice(0, 1, 1), lattice(1, 1, 1), w.x);
    lerp(lerp(x0, x1, w.y), lerp(x2, x3, w.y), w.z)
}

#[cfg(test)]
mod uv_tests {
    use super::super::primitive_uvs::without_uvs;
    use super::*;

    #[test]
    fn without_uvs_welds_the_copies_and_keeps_every_triangle_in_place() {
        for m in [
            icosphere(1.0, 2),
            uv_sphere(1.0, 8, 5),
            torus(1.0, 0.3, 6, 4),
        ] {
            let w = without_uvs(m.clone());
            let distinct: std::collections::HashSet<_> = m
                .positions
                .iter()
                .map(|p| p.to_array().map(f32::to_bits))
                .collect();
            assert_eq!(w.positions.len(), distinct.len());
            assert_eq!(w.positions[..], m.positions[..w.positions.len()]);
            assert!(w.uvs.is_empty());
            for (a, b) in w.triangles.iter().zip(&m.triangles) {
                for k in 0..3 {
                    assert_eq!(w.positions[a[k] as usize], m.positions[b[k] as usize]);
                }
            }
        }
    }
}
