//! The acceleration structure: an obvhs BVH2 over every triangle, with the
//! triangles stored in BVH leaf order in a precomputed form for the
//! Möller–Trumbore test.

use std::time::{Duration, Instant};

use glam::{Vec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::builder::build_bvh2_from_tris;
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;

use super::wide::{self, WideNode};
use crate::geometry::Geometry;

/// A triangle ready for intersection: one corner, the two edges from it
/// and its global id (in what would otherwise be padding), 48 bytes.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(16))]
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

/// Which obvhs builder preset to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BuildQuality {
    /// `BvhBuildParams::fastest_build()`.
    Fastest,
    /// `BvhBuildParams::fast_build()`.
    Fast,
    /// `BvhBuildParams::medium_build()` (the default).
    #[default]
    Medium,
    /// `BvhBuildParams::slow_build()`.
    Slow,
}

impl BuildQuality {
    /// The obvhs preset.
    pub fn params(self) -> BvhBuildParams {
        match self {
            BuildQuality::Fastest => BvhBuildParams::fastest_build(),
            BuildQuality::Fast => BvhBuildParams::fast_build(),
            BuildQuality::Medium => BvhBuildParams::medium_build(),
            BuildQuality::Slow => BvhBuildParams::slow_build(),
        }
    }
}

/// A BVH over a scene's triangles.
pub struct Bvh {
    /// The obvhs tree; leaves index `tris` directly.
    pub tree: Bvh2,
    /// Triangles in leaf order, each with its global id.
    pub tris: Vec<PreTri>,
    /// The same tree collapsed to 8-wide nodes (node 0 is the root), for
    /// the packet path; empty for an empty scene.
    pub wide: Vec<WideNode>,
    /// Time spent building (tree, triangle table and wide tree).
    pub build_time: Duration,
}

impl Bvh {
    /// Builds the BVH over every triangle of `geometry`.
    pub fn build(geometry: &Geometry, quality: BuildQuality) -> Bvh {
        let start = Instant::now();
        let tris: Vec<Triangle> = (0..geometry.triangle_count())
            .map(|t| {
                let [a, b, c] = geometry.corners(t);
                Triangle {
                    v0: a.into(),
                    v1: b.into(),
                    v2: c.into(),
                }
            })
            .collect();
        let mut core = Duration::ZERO;
        let mut tree = if tris.is_empty() {
            Bvh2::default()
        } else {
            build_bvh2_from_tris(&tris, quality.params(), &mut core)
        };
        drop(tris);
        // Reorder the triangles into leaf order so that leaves index them
        // directly, and map back to global ids.
        let ids = std::mem::take(&mut tree.primitive_indices);
        let pre = ids.iter().map(|&id| PreTri::of(geometry, id)).collect();
        drop(ids);
        // Leaves now index `tris` directly; the tree's own map is not needed.
        tree.primitive_indices = Vec::new();
        pad_boxes(&mut tree);
        let wide = wide::collapse(&tree);
        Bvh {
            tree,
            tris: pre,
            wide,
            build_time: start.elapsed(),
        }
    }

    /// The closest hit of `o + t·d` with `tmin <= t <= tmax`. Ties in `t`
    /// go to the lower global triangle id, so the answer does not depend
    /// on traversal order.
    pub fn closest(&self, o: Vec3, d: Vec3, tmin: f32, tmax: f32) -> Option<RayHitInfo> {
        let ray = Ray::new(Vec3A::from(o), Vec3A::from(d), tmin, tmax);
        let mut best: Option<RayHitInfo> = None;
        let mut hit = RayHit::none();
        let mut stack = Vec::with_capacity(64);
        let mut leaf = |node: &obvhs::bvh2::node::Bvh2Node, ray: &mut Ray, _: &mut RayHit| {
            for k in node.first_index..node.first_index + node.prim_count {
                let tri = &self.tris[k as usize];
                if let Some((t, b1, b2)) = tri.intersect(o, d, ray.tmin, ray.tmax) {
                    let id = tri.id;
                    let better = match best {
                        None => true,
                        Some(b) => t < b.t || (t == b.t && id < b.tri),
                    };
                    if better {
                        best = Some(RayHitInfo { tri: id, t, b1, b2 });
                        // Keep nodes at exactly t reachable for the tie rule.
                        ray.tmax = next_up(t);
                    }
                }
            }
            true
        };
        self.tree
            .ray_traverse_dynamic(&mut stack, ray, &mut hit, &mut leaf);
        best
    }

    /// True when anything lies on `o + t·d` with `tmin <= t <= tmax`.
    pub fn any_hit(&self, o: Vec3, d: Vec3, tmin: f32, tmax: f32) -> bool {
        let ray = Ray::new(Vec3A::from(o), Vec3A::from(d), tmin, tmax);
        !self.tree.ray_traverse_miss(ray, |ray, k| {
            match self.tris[k].intersect(o, d, ray.tmin, ray.tmax) {
                Some((t, _, _)) => t,
                None => f32::INFINITY,
            }
        })
    }

    /// The same closest hit by testing every triangle: the oracle for tests.
    pub fn brute_force(
        geometry: &Geometry,
        o: Vec3,
        d: Vec3,
        tmin: f32,
        tmax: f32,
    ) -> Option<RayHitInfo> {
        let mut best: Option<RayHitInfo> = None;
        for t in 0..geometry.triangle_count() {
            let found = PreTri::new(geometry.corners(t)).intersect(o, d, tmin, tmax);
            if let Some((th, b1, b2)) = found
                && best.is_none_or(|b| th < b.t)
            {
                best = Some(RayHitInfo {
                    tri: t as u32,
                    t: th,
                    b1,
                    b2,
                });
            }
        }
        best
    }

    /// Heap bytes of the tree and triangle table.
    pub fn heap_bytes(&self) -> usize {
        self.tree.nodes.capacity() * std::mem::size_of::<obvhs::bvh2::node::Bvh2Node>()
            + self.tree.primitive_indices.capacity() * 4
            + self.tris.capacity() * std::mem::size_of::<PreTri>()
            + self.wide.capacity() * std::mem::size_of::<WideNode>()
    }

    /// Heap bytes of what the packet path reads: the wide tree and the
    /// triangle table (not the obvhs tree).
    pub fn packet_bytes(&self) -> usize {
        self.tris.capacity() * std::mem::size_of::<PreTri>()
            + self.wide.capacity() * std::mem::size_of::<WideNode>()
    }
}

/// Grows every node's box by a margin far above the rounding of a slab
/// test, so that a ray that Möller–Trumbore finds on a triangle's edge
/// lying in a face of the box is not culled by that rounding (obvhs'
/// boxes are exactly tight). Only makes the culling more conservative.
fn pad_boxes(tree: &mut Bvh2) {
    for n in &mut tree.nodes {
        let (lo, hi) = (n.aabb.min, n.aabb.max);
        let pad = (hi - lo).max_element() * 1e-5 + lo.abs().max(hi.abs()).max_element() * 4e-6;
        n.aabb.min = lo - Vec3A::splat(pad);
        n.aabb.max = hi + Vec3A::splat(pad);
    }
}

/// The next float above a finite positive `x`.
#[inline]
fn next_up(x: f32) -> f32 {
    if x.is_finite() && x >= 0.0 {
        f32::from_bits(x.to_bits() + 1)
    } else {
        x
    }
}
