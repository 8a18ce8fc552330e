//! Built-in meshes, so that scenes need no binary files: every one is
//! centred on the origin, counter-clockwise from outside, with analytic
//! unit normals.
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

use glam::Vec3;

use crate::scene::MeshData;

/// A latitude-longitude sphere: `segments` ≥ 3 around the Y axis, `rings`
/// ≥ 2 from pole to pole, one vertex at each pole. Low counts give the
/// lecture's faceted sphere.
pub fn uv_sphere(radius: f32, segments: u32, rings: u32) -> MeshData {
    let (seg, rings) = (segments.max(3), rings.max(2));
    let mut positions = vec![Vec3::Y];
    for i in 1..rings {
        let theta = PI * i as f32 / rings as f32;
        for j in 0..seg {
            let phi = TAU * j as f32 / seg as f32;
            positions.push(Vec3::new(
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            ));
        }
    }
    positions.push(Vec3::NEG_Y);
    let bottom = positions.len() as u32 - 1;
    let ring = |i: u32, j: u32| 1 + (i - 1) * seg + j % seg;
    let mut triangles = Vec::new();
    for j in 0..seg {
        triangles.push([0, ring(1, j), ring(1, j + 1)]);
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
        triangles.push([bottom, ring(rings - 1, j + 1), ring(rings - 1, j)]);
    }
    scaled_unit_sphere(positions, triangles, radius)
}

fn scaled_unit_sphere(unit: Vec<Vec3>, triangles: Vec<[u32; 3]>, radius: f32) -> MeshData {
    MeshData {
        positions: unit.iter().map(|&p| p * radius).collect(),
        normals: Some(unit),
        triangles,
    }
}

/// An icosahedron subdivided `subdivisions` times (each step splits every
/// triangle in four), projected onto the sphere: 20·4^n triangles.
pub fn icosphere(radius: f32, subdivisions: u32) -> MeshData {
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
    scaled_unit_sphere(positions, triangles, radius)
}

/// A square of side `size` in the XZ plane facing +Y, split into
/// `subdivisions` × `subdivisions` quads of two triangles.
pub fn plane(size: f32, subdivisions: u32) -> MeshData {
    let n = subdivisions.max(1);
    let mut positions = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            let x = size * (j as f32 / n as f32 - 0.5);
            let z = size * (i as f32 / n as f32 - 0.5);
            positions.push(Vec3::new(x, 0.0, z));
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
    }
}

/// An axis-aligned cube of edge `size`: 6 faces of 4 vertices each, with
/// the face normal at every vertex.
pub fn cube(size: f32) -> MeshData {
    let h = size * 0.5;
    let mut positions = Vec::new();
    let mut normals = Vec::new();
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
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                positions.push((n + u * a + v * b) * h);
                normals.push(n);
            }
            triangles.push([base, base + 1, base + 2]);
            triangles.push([base, base + 2, base + 3]);
        }
    }
    MeshData {
        positions,
        normals: Some(normals),
        triangles,
    }
}

/// A torus around the Y axis: the tube's centre circle has `radius`, the
/// tube `tube_radius`; `segments` around the axis, `sides` around the tube.
pub fn torus(radius: f32, tube_radius: f32, segments: u32, sides: u32) -> MeshData {
    let (seg, sides) = (segments.max(3), sides.max(3));
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for i in 0..seg {
        let u = TAU * i as f32 / seg as f32;
        let centre = Vec3::new(u.cos(), 0.0, -u.sin());
        for j in 0..sides {
            let v = TAU * j as f32 / sides as f32;
            let n = centre * v.cos() + Vec3::Y * v.sin();
            positions.push(centre * radius + n * tube_radius);
            normals.push(n);
        }
    }
    let at = |i: u32, j: u32| (i % seg) * sides + j % sides;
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
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle's geometric normal agrees with its corners' normals
    /// (counter-clockwise from outside) and no triangle is degenerate.
    fn check(name: &str, m: &MeshData) {
        let normals = m.normals.as_ref().unwrap();
        assert_eq!(normals.len(), m.positions.len());
        for (k, &[a, b, c]) in m.triangles.iter().enumerate() {
            let (pa, pb, pc) = (
                m.positions[a as usize],
                m.positions[b as usize],
                m.positions[c as usize],
            );
            let ng = (pb - pa).cross(pc - pa);
            assert!(ng.length() > 1e-9, "{name}: triangle {k} is degenerate");
            let avg = normals[a as usize] + normals[b as usize] + normals[c as usize];
            assert!(ng.dot(avg) > 0.0, "{name}: triangle {k} is clockwise");
        }
        for n in normals {
            assert!((n.length() - 1.0).abs() < 1e-5, "{name}: normal not unit");
        }
    }

    #[test]
    fn primitives_are_outward_and_counter_clockwise() {
        check("uv_sphere", &uv_sphere(1.5, 8, 5));
        check("icosphere", &icosphere(1.0, 2));
        check("plane", &plane(2.0, 3));
        check("cube", &cube(2.0));
        check("torus", &torus(1.0, 0.25, 12, 8));
    }

    #[test]
    fn counts_are_as_documented() {
        assert_eq!(icosphere(1.0, 0).triangles.len(), 20);
        assert_eq!(icosphere(1.0, 3).triangles.len(), 20 * 64);
        assert_eq!(icosphere(1.0, 3).positions.len(), 10 * 64 + 2);
        assert_eq!(uv_sphere(1.0, 8, 4).triangles.len(), 2 * 8 * 3);
        assert_eq!(plane(1.0, 4).triangles.len(), 32);
        assert_eq!(cube(1.0).triangles.len(), 12);
        assert_eq!(torus(1.0, 0.2, 10, 6).triangles.len(), 120);
    }

    #[test]
    fn spheres_lie_on_their_radius() {
        for m in [uv_sphere(2.0, 7, 5), icosphere(2.0, 2)] {
            for p in &m.positions {
                assert!((p.length() - 2.0).abs() < 1e-5);
            }
        }
    }
}
