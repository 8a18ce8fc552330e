//! The triangle in the form the intersection tests read ([`PreTri`]:
//! one corner and two edges, Möller–Trumbore) and the closest hit it
//! gives ([`RayHitInfo`]). Every traversal (single rays, packets, the
//! compact tree) calls [`PreTri::intersect`] or repeats its arithmetic.

use glam::Vec3;

use crate::geometry::Geometry;

/// A triangle ready for intersection: one corner, the two edges from it
/// and its global id, 40 bytes. (No alignment beyond its floats': traversal
/// reads a triangle's fields as scalars to broadcast them over a packet's
/// lanes, so 16-byte alignment would only add 8 bytes of padding per
/// triangle, a sixth of the table, and leave as many triangles straddling
/// two cache lines as 40-byte ones.)
#[derive(Debug, Clone, Copy)]
#[repr(C)]
pub struct PreTri {
    /// Corner 0.
    pub v0: Vec3,
    /// Corner 1 - corner 0.
    pub e1: Vec3,
    /// Corner 2 - corner 0.
    pub e2: Vec3,
    /// Global triangle index ([`Geometry::triangles`]).
    pub id: u32,
}

const _: () = assert!(std::mem::size_of::<PreTri>() == 40);

/// The closest hit along a ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHitInfo {
    /// Global triangle index.
    pub tri: u32,
    /// Ray parameter of the hit.
    pub t: f32,
    /// Barycentric weight of corner 1.
    pub b1: f32,
    /// Barycentric weight of corner 2.
    pub b2: f32,
}

impl PreTri {
    /// Builds the precomputed form of a triangle (with id 0).
    pub fn new([a, b, c]: [Vec3; 3]) -> Self {
        PreTri {
            v0: a,
            e1: b - a,
            e2: c - a,
            id: 0,
        }
    }

    /// The precomputed form of triangle `id` of `geometry`.
    pub fn of(geometry: &Geometry, id: u32) -> Self {
        PreTri {
            id,
            ..PreTri::new(geometry.corners(id as usize))
        }
    }

    /// Möller–Trumbore: (t, b1, b2) when the ray `o + t·d` crosses the
    /// triangle (edges and corners included) with `tmin <= t <= tmax`.
    #[inline(always)]
    pub fn intersect(&self, o: Vec3, d: Vec3, tmin: f32, tmax: f32) -> Option<(f32, f32, f32)> {
        // The packet kernel (`packet::mt_lanes`) repeats these operations
        // in this order, so that both give the same bits.
        let p = d.cross(self.e2);
        let det = self.e1.dot(p);
        if det == 0.0 {
            return None;
        }
        let inv = 1.0 / det;
        let s = o - self.v0;
        let b1 = s.dot(p) * inv;
        if !(0.0..=1.0).contains(&b1) {
            return None;
        }
        let q = s.cross(self.e1);
        let b2 = d.dot(q) * inv;
        if b2 < 0.0 || b1 + b2 > 1.0 {
            return None;
        }
        let t = self.e2.dot(q) * inv;
        (t >= tmin && t <= tmax).then_some((t, b1, b2))
    }
}
