//! The built-in primitives: outward counter-clockwise triangles with unit
//! normals, their documented counts, and the noisy benchmark sphere.

use std::collections::HashMap;

use glint::primitives::{cube, frequency_for, icosphere, noisy_icosphere, plane, torus, uv_sphere};
use glint::scene::MeshData;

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
    // 10·4ⁿ + 2 distinct positions; the seam and pole copies of the
    // texture coordinates repeat some of them.
    let distinct: std::collections::HashSet<[u32; 3]> = icosphere(1.0, 3)
        .positions
        .iter()
        .map(|p| p.to_array().map(f32::to_bits))
        .collect();
    assert_eq!(distinct.len(), 10 * 64 + 2);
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
#[test]
fn noisy_icosphere_is_closed_deterministic_and_displaced() {
    for n in [1u32, 2, 5] {
        let m = noisy_icosphere(1.0, n, 0.2, 7);
        assert_eq!(m.triangles.len(), 20 * (n * n) as usize);
        // A closed genus-0 mesh: V - E + F = 2 with E = 3F/2.
        assert_eq!(
            m.positions.len() as i64 - 30 * (n * n) as i64 + 20 * (n * n) as i64,
            2
        );
        // Every edge is shared by exactly two triangles, once each way.
        let mut edges = HashMap::new();
        for &[a, b, c] in &m.triangles {
            for e in [(a, b), (b, c), (c, a)] {
                *edges.entry(e).or_insert(0) += 1;
            }
        }
        for (&(a, b), &k) in &edges {
            assert_eq!(k, 1);
            assert_eq!(edges.get(&(b, a)), Some(&1));
        }
        for p in &m.positions {
            assert!((0.8 - 1e-5..=1.2 + 1e-5).contains(&p.length()));
        }
        // Outward: each face's normal points away from the centre.
        for &[a, b, c] in &m.triangles {
            let (pa, pb, pc) = (
                m.positions[a as usize],
                m.positions[b as usize],
                m.positions[c as usize],
            );
            assert!((pb - pa).cross(pc - pa).dot(pa + pb + pc) > 0.0);
        }
    }
    let a = noisy_icosphere(1.0, 6, 0.2, 7);
    assert_eq!(a.positions, noisy_icosphere(1.0, 6, 0.2, 7).positions);
    assert_ne!(a.positions, noisy_icosphere(1.0, 6, 0.2, 8).positions);
    let spread = a.positions.iter().map(|p| p.length());
    let (lo, hi) = spread.fold((f32::MAX, 0f32), |(l, h), r| (l.min(r), h.max(r)));
    assert!(hi - lo > 0.05, "noise too weak: {lo}..{hi}");
    assert_eq!(frequency_for(1_000_000), 224);
}

// ---------------------------------------------------------------------------
// Texture coordinates (the rules are in src/scene/primitives.rs's docs).

fn close(a: glam::Vec2, u: f32, v: f32) -> bool {
    (a.x - u).abs() < 1e-6 && (a.y - v).abs() < 1e-6
}

/// The vertex at `p` (with normal `n`, where given) and its coordinates.
fn uv_at(m: &MeshData, p: [f32; 3], n: Option<[f32; 3]>) -> glam::Vec2 {
    let p = glint::Vec3::from(p);
    let normals = m.normals.as_ref().unwrap();
    let k = (0..m.positions.len())
        .find(|&k| {
            (m.positions[k] - p).length() < 1e-5
                && n.is_none_or(|n| (normals[k] - glint::Vec3::from(n)).length() < 1e-5)
        })
        .unwrap_or_else(|| panic!("no vertex at {p}"));
    m.uvs[0][k]
}

/// Every triangle maps to a UV triangle of the orientation an unmirrored
/// image has (u right, v down: negative signed area for a triangle that
/// is counter-clockwise from outside), and no triangle spans more than
/// `max_span` of the image per axis (a triangle across a seam would).
fn check_uvs(name: &str, m: &MeshData, max_span: f32) {
    assert_eq!(m.uvs.len(), 1, "{name}: one set");
    assert_eq!(m.attribute_mismatch(), None, "{name}");
    for (k, &[a, b, c]) in m.triangles.iter().enumerate() {
        let (ta, tb, tc) = (
            m.uvs[0][a as usize],
            m.uvs[0][b as usize],
            m.uvs[0][c as usize],
        );
        let area = (tb - ta).perp_dot(tc - ta);
        assert!(area < 0.0, "{name}: triangle {k} maps to UV area {area}");
        let span = (tb - ta).abs().max(tc - ta).max((tc - tb).abs());
        assert!(
            span.x <= max_span && span.y <= max_span,
            "{name}: triangle {k} spans {span}"
        );
    }
}

#[test]
fn sphere_uvs_run_along_longitude_and_down_from_the_north_pole() {
    let m = uv_sphere(2.0, 4, 2);
    check_uvs("sphere", &m, 0.5);
    // u = φ/2π from +z toward +x, v = θ/π: the equator at v = 1/2.
    assert!(close(uv_at(&m, [0.0, 0.0, 2.0], None), 0.0, 0.5));
    assert!(close(uv_at(&m, [2.0, 0.0, 0.0], None), 0.25, 0.5));
    assert!(close(uv_at(&m, [-2.0, 0.0, 0.0], None), 0.75, 0.5));
    // The seam copy of +z at u = 1, and the poles once per segment at the
    // middle of their segment.
    let at_z: Vec<_> = (0..m.positions.len())
        .filter(|&k| (m.positions[k] - glint::Vec3::new(0.0, 0.0, 2.0)).length() < 1e-5)
        .map(|k| m.uvs[0][k])
        .collect();
    assert_eq!(at_z.len(), 2);
    assert!(close(at_z[1], 1.0, 0.5));
    let north: Vec<f32> = (0..m.positions.len())
        .filter(|&k| m.positions[k].y > 1.99)
        .map(|k| m.uvs[0][k].x)
        .collect();
    assert_eq!(north, [0.125, 0.375, 0.625, 0.875]);
    assert!(
        (0..m.positions.len())
            .filter(|&k| m.positions[k].y < -1.99)
            .all(|k| m.uvs[0][k].y == 1.0)
    );
    // The same triangles over the same corners as without coordinates:
    // 4 + 4 triangles, 6 distinct positions.
    assert_eq!(m.triangles.len(), 8);
}

#[test]
fn icosphere_uvs_are_spherical_with_seam_and_pole_copies() {
    let m = icosphere(1.0, 1);
    check_uvs("icosphere", &m, 0.5);
    // Vertex 0 is (−1, t, 0)/|·| with t the golden ratio: u = atan2(−1, 0)/2π
    // = −1/4 → 3/4; v = acos(t/√(1 + t²))/π = acos(0.850651)/π = 0.176208.
    assert!((m.uvs[0][0].x - 0.75).abs() < 1e-6);
    assert!((m.uvs[0][0].y - 0.176_208).abs() < 1e-5);
    // Every vertex off the poles: v = acos(y)/π and u = atan2(x, z)/2π up
    // to a whole turn (seam copies sit at u + 1).
    for (p, uv) in m.positions.iter().zip(&m.uvs[0]) {
        assert!((uv.y - p.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI).abs() < 1e-5);
        if p.x != 0.0 || p.z != 0.0 {
            let u = p.x.atan2(p.z) / std::f32::consts::TAU;
            let d = (uv.x - u).rem_euclid(1.0);
            assert!(!(1e-5..=1.0 - 1e-5).contains(&d), "{p}: u {} vs {u}", uv.x);
        }
    }
    // Subdivision 1 puts a vertex on each pole (the midpoint of two
    // icosahedron corners), copied per triangle.
    let poles = m.positions.iter().filter(|p| p.y > 0.999_999).count();
    assert!(poles > 1, "{poles}");
    // Copies are appended: the first 42 vertices are the shared ones.
    assert_eq!(
        &m.positions[..42],
        &icosphere_positions_without_copies()[..]
    );
}

fn icosphere_positions_without_copies() -> Vec<glint::Vec3> {
    // The 12 corners and 30 edge midpoints, as before coordinates existed:
    // the first 42 vertices of the mesh, which the shading tests rely on.
    let m = icosphere(1.0, 1);
    m.positions[..42].to_vec()
}

#[test]
fn plane_uvs_map_x_and_z_over_the_unit_square() {
    let m = plane(2.0, 2);
    check_uvs("plane", &m, 0.5);
    assert!(close(uv_at(&m, [-1.0, 0.0, -1.0], None), 0.0, 0.0));
    assert!(close(uv_at(&m, [1.0, 0.0, -1.0], None), 1.0, 0.0));
    assert!(close(uv_at(&m, [-1.0, 0.0, 1.0], None), 0.0, 1.0));
    assert!(close(uv_at(&m, [0.0, 0.0, 0.0], None), 0.5, 0.5));
    assert_eq!(m.positions.len(), 9, "no copies");
}

#[test]
fn cube_faces_each_show_the_whole_image_upright() {
    let m = cube(2.0);
    check_uvs("cube", &m, 1.0);
    // +x seen from outside: right is −z, down is −y.
    assert!(close(
        uv_at(&m, [1.0, -1.0, -1.0], Some([1.0, 0.0, 0.0])),
        1.0,
        1.0
    ));
    assert!(close(
        uv_at(&m, [1.0, 1.0, 1.0], Some([1.0, 0.0, 0.0])),
        0.0,
        0.0
    ));
    // +z: right +x, down −y; top (+y) from above: right +x, down +z;
    // bottom from below: right +x, down −z.
    assert!(close(
        uv_at(&m, [-1.0, 1.0, 1.0], Some([0.0, 0.0, 1.0])),
        0.0,
        0.0
    ));
    assert!(close(
        uv_at(&m, [-1.0, 1.0, -1.0], Some([0.0, 1.0, 0.0])),
        0.0,
        0.0
    ));
    assert!(close(
        uv_at(&m, [1.0, -1.0, 1.0], Some([0.0, -1.0, 0.0])),
        1.0,
        0.0
    ));
    assert!(close(
        uv_at(&m, [-1.0, -1.0, -1.0], Some([0.0, 0.0, -1.0])),
        1.0,
        1.0
    ));
    for uv in &m.uvs[0] {
        assert!([0.0, 1.0].contains(&uv.x) && [0.0, 1.0].contains(&uv.y));
    }
}

#[test]
fn torus_uvs_run_around_the_ring_and_the_tube() {
    let m = torus(1.0, 0.25, 4, 4);
    check_uvs("torus", &m, 0.25);
    // i = 0, j = 0: the outer equator at +x; j = 1 is the top of the tube.
    assert!(close(uv_at(&m, [1.25, 0.0, 0.0], None), 0.0, 1.0));
    assert!(close(uv_at(&m, [1.0, 0.25, 0.0], None), 0.0, 0.75));
    // i = 1: a quarter turn from +x toward −z.
    assert!(close(uv_at(&m, [0.0, 0.0, -1.25], None), 0.25, 1.0));
    assert!(close(uv_at(&m, [-0.75, 0.0, 0.0], None), 0.5, 0.5));
    // 16 grid vertices, 4 ring-seam and 5 tube-seam copies.
    assert_eq!(m.positions.len(), 16 + 4 + 5);
    assert_eq!(m.triangles.len(), 32);
}
