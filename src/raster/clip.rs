//! Clipping in homogeneous clip space (Sutherland–Hodgman), as GL does it
//! before the perspective divide.
//!
//! A clip-space point (x, y, z, w) is inside the view volume when
//! `-w <= x, y, z <= w`; the six planes are the near and far planes and the
//! four sides. A triangle that crosses a plane is cut along it, so that a
//! triangle crossing the near plane is clipped (never dropped, never
//! wrapped through infinity by the divide). Every vertex of the clipped
//! polygon carries its barycentric coordinates with respect to the
//! ORIGINAL triangle, so interpolation is unchanged by clipping.
//!
//! Two triangles that share an edge must cut it at the same point, bit for
//! bit, or the fill rule could leave a crack or cover a pixel twice along
//! the cut. The intersection is therefore always computed from the inside
//! end toward the outside end, whichever way the polygon runs along the
//! edge, so it depends only on the two end points.

use glam::{DVec3, DVec4, Vec4};

/// A vertex of a clipped polygon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipVertex {
    /// Clip-space position.
    pub pos: DVec4,
    /// Barycentric coordinates with respect to the original triangle's
    /// corners 0, 1, 2.
    pub bary: DVec3,
}

/// Most vertices a triangle can have after six planes (one more per plane).
pub const MAX_VERTICES: usize = 9;

/// Number of clip planes.
pub const PLANES: usize = 6;

/// Outcode bit set when a coordinate is not a finite number: such a
/// vertex can never be drawn, and a triangle using it is dropped.
pub const NOT_FINITE: u8 = 1 << 6;

/// A convex polygon of at most [`MAX_VERTICES`] vertices.
#[derive(Debug, Clone, Copy)]
pub struct Polygon {
    vertices: [ClipVertex; MAX_VERTICES],
    len: usize,
}

impl Polygon {
    /// The triangle `corners` with barycentrics (1,0,0), (0,1,0), (0,0,1).
    pub fn triangle(corners: [DVec4; 3]) -> Self {
        let zero = ClipVertex {
            pos: DVec4::ZERO,
            bary: DVec3::ZERO,
        };
        let mut vertices = [zero; MAX_VERTICES];
        let bary = [DVec3::X, DVec3::Y, DVec3::Z];
        for k in 0..3 {
            vertices[k] = ClipVertex {
                pos: corners[k],
                bary: bary[k],
            };
        }
        Polygon { vertices, len: 3 }
    }

    /// The vertices, in order.
    pub fn vertices(&self) -> &[ClipVertex] {
        &self.vertices[..self.len]
    }

    fn push(&mut self, v: ClipVertex) {
        self.vertices[self.len] = v;
        self.len += 1;
    }
}

/// Signed distance of `p` to clip plane `plane`: inside where `>= 0`.
/// Planes: 0 near, 1 far, 2 left, 3 right, 4 bottom, 5 top.
#[inline]
pub fn plane_distance(plane: usize, p: DVec4) -> f64 {
    match plane {
        0 => p.w + p.z,
        1 => p.w - p.z,
        2 => p.w + p.x,
        3 => p.w - p.x,
        4 => p.w + p.y,
        _ => p.w - p.y,
    }
}

/// The planes `p` lies outside of, one bit per plane (bit `k` for plane
/// `k` of [`plane_distance`]), plus [`NOT_FINITE`].
///
/// The f32 differences here have the same signs as the f64 distances
/// [`plane_distance`] computes from the same values (a correctly rounded
/// difference keeps the sign of the exact one), so this test and the
/// clipper agree on which side every vertex lies.
#[inline]
pub fn outcode(p: Vec4) -> u8 {
    if !p.is_finite() {
        return NOT_FINITE;
    }
    ((p.w + p.z < 0.0) as u8)
        | ((p.w - p.z < 0.0) as u8) << 1
        | ((p.w + p.x < 0.0) as u8) << 2
        | ((p.w - p.x < 0.0) as u8) << 3
        | ((p.w + p.y < 0.0) as u8) << 4
        | ((p.w - p.y < 0.0) as u8) << 5
}

/// Where the edge from `a` to `b` (distances `da`, `db` of opposite signs)
/// crosses the plane, computed from the inside end.
#[inline]
fn intersect(a: &ClipVertex, b: &ClipVertex, da: f64, db: f64) -> ClipVertex {
    let (inside, outside, d_in, d_out) = if da >= 0.0 {
        (a, b, da, db)
    } else {
        (b, a, db, da)
    };
    let t = d_in / (d_in - d_out);
    ClipVertex {
        pos: inside.pos + (outside.pos - inside.pos) * t,
        bary: inside.bary + (outside.bary - inside.bary) * t,
    }
}

/// Clips `poly` against one plane.
fn clip_plane(poly: &Polygon, plane: usize) -> Polygon {
    let mut out = Polygon {
        vertices: poly.vertices,
        len: 0,
    };
    let v = poly.vertices();
    for i in 0..v.len() {
        let a = &v[i];
        let b = &v[(i + 1) % v.len()];
        let da = plane_distance(plane, a.pos);
        let db = plane_distance(plane, b.pos);
        if da >= 0.0 {
            out.push(*a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            out.push(intersect(a, b, da, db));
        }
    }
    out
}

/// Clips a triangle against the planes set in `planes` (a union of
/// outcode bits; planes no vertex lies outside of are skipped, which
/// changes nothing). Returns the clipped polygon, which has fewer than 3
/// vertices when nothing is left.
pub fn clip_triangle(corners: [DVec4; 3], planes: u8) -> Polygon {
    let mut poly = Polygon::triangle(corners);
    for plane in 0..PLANES {
        if planes & (1 << plane) != 0 {
            poly = clip_plane(&poly, plane);
            if poly.len < 3 {
                break;
            }
        }
    }
    poly
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inside_all(p: DVec4, slack: f64) -> bool {
        (0..PLANES).all(|k| plane_distance(k, p) >= -slack)
    }

    #[test]
    fn inside_triangle_is_unchanged() {
        let c = [
            DVec4::new(-0.5, -0.5, 0.0, 1.0),
            DVec4::new(0.5, -0.5, 0.0, 1.0),
            DVec4::new(0.0, 0.5, 0.0, 1.0),
        ];
        let p = clip_triangle(c, 0x3f);
        assert_eq!(p.vertices().len(), 3);
        for (k, v) in p.vertices().iter().enumerate() {
            assert_eq!(v.pos, c[k]);
        }
    }

    #[test]
    fn near_plane_cut_keeps_positions_and_barycentrics_consistent() {
        // One corner behind the eye (w < 0): the divide would wrap it.
        let c = [
            DVec4::new(0.0, 0.0, -2.0, -1.0),
            DVec4::new(0.5, 0.0, 0.5, 2.0),
            DVec4::new(0.0, 0.5, 0.5, 2.0),
        ];
        assert_ne!(outcode(c[0].as_vec4()) & 1, 0);
        let p = clip_triangle(c, outcode(c[0].as_vec4()));
        assert_eq!(p.vertices().len(), 4);
        for v in p.vertices() {
            assert!(inside_all(v.pos, 1e-12), "{v:?}");
            assert!(v.pos.w > 0.0);
            // The position is the barycentric blend of the original corners.
            let blend = c[0] * v.bary.x + c[1] * v.bary.y + c[2] * v.bary.z;
            assert!((blend - v.pos).abs().max_element() < 1e-12);
            assert!((v.bary.element_sum() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn shared_edge_is_cut_at_the_same_point_both_ways() {
        let a = DVec4::new(0.3, 0.1, 0.2, 1.0);
        let b = DVec4::new(2.7, 0.4, 0.9, 1.3);
        let one = clip_triangle([a, b, DVec4::new(0.0, 0.9, 0.0, 1.0)], 1 << 3);
        let two = clip_triangle([b, a, DVec4::new(0.1, -0.9, 0.0, 1.0)], 1 << 3);
        let cut = |p: &Polygon| {
            p.vertices()
                .iter()
                .map(|v| v.pos)
                .filter(|q| plane_distance(3, *q).abs() < 1e-12)
                .collect::<Vec<_>>()
        };
        let (c1, c2) = (cut(&one), cut(&two));
        assert!(!c1.is_empty());
        // The cut of the shared edge a-b appears in both, bit-identical.
        assert!(c1.iter().any(|p| c2.contains(p)), "{c1:?} {c2:?}");
    }

    #[test]
    fn outside_triangle_vanishes() {
        let c = [
            DVec4::new(2.0, 0.0, 0.0, 1.0),
            DVec4::new(3.0, 0.0, 0.0, 1.0),
            DVec4::new(2.5, 1.0, 0.0, 1.0),
        ];
        assert!(clip_triangle(c, 1 << 3).vertices().len() < 3);
    }

    #[test]
    fn outcode_flags_every_plane_and_non_finite() {
        assert_eq!(outcode(Vec4::new(0.0, 0.0, 0.0, 1.0)), 0);
        assert_eq!(outcode(Vec4::new(0.0, 0.0, -2.0, 1.0)), 1);
        assert_eq!(outcode(Vec4::new(0.0, 0.0, 2.0, 1.0)), 2);
        assert_eq!(outcode(Vec4::new(-2.0, 0.0, 0.0, 1.0)), 4);
        assert_eq!(outcode(Vec4::new(2.0, 0.0, 0.0, 1.0)), 8);
        assert_eq!(outcode(Vec4::new(0.0, -2.0, 0.0, 1.0)), 16);
        assert_eq!(outcode(Vec4::new(0.0, 2.0, 0.0, 1.0)), 32);
        assert_eq!(outcode(Vec4::new(f32::NAN, 0.0, 0.0, 1.0)), NOT_FINITE);
    }
}
