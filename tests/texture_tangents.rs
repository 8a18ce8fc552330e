//! MikkTSpace tangents (`glint::texture::tangents`): the glTF handedness
//! (w negated for v-down UVs), vertex splitting at a mirrored-UV seam, and
//! the perpendicular fallback for degenerate UVs. Expected frames are
//! worked out by hand from the UV layout.

use glam::{Vec2, Vec3, Vec4};
use glint::texture::{TangentError, generate_tangents};

/// The unit quad in the xy plane, normal +z, corners 0 (0,0), 1 (1,0), 2 (1,1), 3 (0,1).
fn quad() -> (Vec<Vec3>, Vec<Vec3>, Vec<[u32; 3]>) {
    let p = vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
    (p, vec![Vec3::Z; 4], vec![[0, 1, 2], [0, 2, 3]])
}

fn close(a: Vec4, b: Vec4) -> bool {
    (a - b).length() < 1e-6
}

#[test]
fn quad_with_u_x_v_y_gets_t_plus_x_and_w_minus_one() {
    // u = x, v = y. T follows increasing u: +x. The reference MikkTSpace
    // returns w = +1 for these UVs (bitangent along increasing v = +y), but
    // glTF's v runs down the image, so the normal map's "up" (green) is
    // toward decreasing v = −y: glTF wants B = cross(N, T)·w = y·w = −y,
    // w = −1. The crate's w is negated.
    let (p, n, tris) = quad();
    let uv: Vec<Vec2> = p.iter().map(|q| q.truncate()).collect();
    let g = generate_tangents(&p, &n, &uv, &tris).unwrap();
    assert_eq!(g.remap, [0, 1, 2, 3], "no split");
    assert_eq!(g.triangles, tris);
    assert_eq!(g.fallback_corners, 0);
    for t in &g.tangents {
        assert!(close(*t, Vec4::new(1.0, 0.0, 0.0, -1.0)), "{t}");
    }
    // v = 1 − y (v up the model) flips the handedness to w = +1.
    let uv: Vec<Vec2> = p.iter().map(|q| Vec2::new(q.x, 1.0 - q.y)).collect();
    let g = generate_tangents(&p, &n, &uv, &tris).unwrap();
    for t in &g.tangents {
        assert!(close(*t, Vec4::new(1.0, 0.0, 0.0, 1.0)), "{t}");
    }
}

#[test]
fn mirrored_uv_seam_splits_the_shared_vertices() {
    // Two quads side by side, x in [0, 2], sharing the edge x = 1
    // (vertices 1 and 4). u = x on the left, u = 2 − x on the right
    // (mirrored), v = y everywhere: the shared vertices have the same
    // position, normal and UV, but the left corners get T = +x (w = −1, as
    // above) and the right ones T = −x with the opposite handedness (w = +1).
    //   3 --- 4 --- 5
    //   |     |     |
    //   0 --- 1 --- 2
    let p: Vec<Vec3> = [(0., 0.), (1., 0.), (2., 0.), (0., 1.), (1., 1.), (2., 1.)]
        .iter()
        .map(|&(x, y)| Vec3::new(x, y, 0.0))
        .collect();
    let uv: Vec<Vec2> = p
        .iter()
        .map(|q| Vec2::new(if q.x <= 1.0 { q.x } else { 2.0 - q.x }, q.y))
        .collect();
    let n = vec![Vec3::Z; 6];
    let tris = vec![[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4]];
    let g = generate_tangents(&p, &n, &uv, &tris).unwrap();

    assert_eq!(g.tangents.len(), 8, "vertices 1 and 4 are split once each");
    assert_eq!(&g.remap[..6], &[0, 1, 2, 3, 4, 5]);
    let mut copies = g.remap[6..].to_vec();
    copies.sort();
    assert_eq!(copies, [1, 4]);
    let left = Vec4::new(1.0, 0.0, 0.0, -1.0);
    let right = Vec4::new(-1.0, 0.0, 0.0, 1.0);
    for (k, tri) in g.triangles.iter().enumerate() {
        let want = if k < 2 { left } else { right };
        for &v in tri {
            let t = g.tangents[v as usize];
            assert!(close(t, want), "triangle {k} vertex {v}: {t}");
        }
        // Same corners as the input, through the remap.
        let back: Vec<u32> = tri.iter().map(|&v| g.remap[v as usize]).collect();
        assert_eq!(back, tris[k]);
    }
}

#[test]
fn degenerate_uvs_get_a_deterministic_perpendicular_fallback() {
    // One triangle whose UVs are all equal: no tangent can be computed.
    let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
    let n = vec![Vec3::new(1.0, 2.0, 3.0).normalize(); 3];
    let uv = vec![Vec2::splat(0.5); 3];
    let tris = vec![[0, 1, 2]];
    let g = generate_tangents(&p, &n, &uv, &tris).unwrap();
    assert_eq!(g.fallback_corners, 3);
    assert_eq!(g.tangents.len(), 3);
    for t in &g.tangents {
        assert!((t.truncate().length() - 1.0).abs() < 1e-6, "{t}");
        assert!(
            t.truncate().dot(n[0]).abs() < 1e-6,
            "perpendicular to N: {t}"
        );
        assert_eq!(t.w, 1.0);
    }
    assert_eq!(
        generate_tangents(&p, &n, &uv, &tris).unwrap(),
        g,
        "deterministic"
    );

    // A zero-UV-area triangle welded to a good quad borrows the good
    // tangent at the shared vertex instead of splitting it.
    let (mut p, mut n, mut tris) = quad();
    let mut uv: Vec<Vec2> = p.iter().map(|q| q.truncate()).collect();
    p.push(Vec3::new(2.0, 0.5, 0.0));
    n.push(Vec3::Z);
    uv.push(Vec2::new(1.0, 0.0)); // collinear with vertices 1 and 2's UVs
    tris.push([1, 4, 2]);
    let g = generate_tangents(&p, &n, &uv, &tris).unwrap();
    assert_eq!(g.tangents.len(), 5, "no split");
    assert_eq!(
        g.fallback_corners, 1,
        "only the unwelded corner (vertex 4) falls back"
    );
    for t in &g.tangents {
        assert!(
            (t.truncate().length() - 1.0).abs() < 1e-6 && t.truncate().dot(Vec3::Z).abs() < 1e-6
        );
    }
    for &v in &[1usize, 2] {
        assert!(
            close(g.tangents[v], Vec4::new(1.0, 0.0, 0.0, -1.0)),
            "{}",
            g.tangents[v]
        );
    }
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let (p, n, _) = quad();
    let uv = vec![Vec2::ZERO; 4];
    let e = generate_tangents(&p, &n, &uv, &[[0, 1, 9]]).unwrap_err();
    assert_eq!(
        e,
        TangentError::Index {
            triangle: 0,
            index: 9,
            count: 4
        }
    );
    assert!(e.to_string().contains("vertex 9"));
    let e = generate_tangents(&p, &n[..3], &uv, &[]).unwrap_err();
    assert!(matches!(e, TangentError::Lengths { normals: 3, .. }));
    let g = generate_tangents(&[], &[], &[], &[]).unwrap();
    assert!(g.tangents.is_empty() && g.triangles.is_empty());
    // NaN normals and positions: finite unit tangents anyway.
    let nan = vec![Vec3::NAN; 3];
    let g = generate_tangents(&nan, &nan, &[Vec2::NAN; 3], &[[0, 1, 2]]).unwrap();
    assert!(
        g.tangents
            .iter()
            .all(|t| t.is_finite() && (t.truncate().length() - 1.0).abs() < 1e-6)
    );
}
