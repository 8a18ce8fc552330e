//! The acceleration structure: an 8-wide BVH over every triangle ([`wide`]),
//! with the triangles stored in leaf order in a precomputed form for the
//! Möller–Trumbore test.
//!
//! The tree comes from glint's own binned-SAH builder ([`build`], the
//! default) or from an obvhs PLOC BVH2 collapsed to 8-wide (kept to
//! compare against); either way only the wide tree and the triangle table
//! are kept, and every traversal (single rays, packets) reads them.

use std::time::{Duration, Instant};

use glam::Vec3;
use obvhs::BvhBuildParams;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::builder::build_bvh2_from_tris;
use obvhs::triangle::Triangle;
use rayon::prelude::*;

pub use super::tri::{PreTri, RayHitInfo};
use super::wide::bins::{Aabb, Prim};
use super::wide::{self, WideNode, build};
use crate::geometry::Geometry;
use crate::huge;

/// Which builder makes the tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BuildQuality {
    /// glint's own binned-SAH builder, straight to 8-wide nodes, with
    /// [`build::Options::default`] (the default: fastest build, O(n log n)
    /// on any input, the same tree for any thread count).
    #[default]
    BinnedSah,
    /// obvhs PLOC, `BvhBuildParams::fastest_build()`, then the collapse.
    Fastest,
    /// obvhs PLOC, `BvhBuildParams::fast_build()`, then the collapse.
    Fast,
    /// obvhs PLOC, `BvhBuildParams::medium_build()`, then the collapse.
    Medium,
    /// obvhs PLOC, `BvhBuildParams::slow_build()`, then the collapse.
    Slow,
}

impl BuildQuality {
    /// Every builder, glint's first.
    pub const ALL: [BuildQuality; 5] = [
        BuildQuality::BinnedSah,
        BuildQuality::Fastest,
        BuildQuality::Fast,
        BuildQuality::Medium,
        BuildQuality::Slow,
    ];

    /// The obvhs preset, for the obvhs builders.
    pub fn obvhs_params(self) -> Option<BvhBuildParams> {
        match self {
            BuildQuality::BinnedSah => None,
            BuildQuality::Fastest => Some(BvhBuildParams::fastest_build()),
            BuildQuality::Fast => Some(BvhBuildParams::fast_build()),
            BuildQuality::Medium => Some(BvhBuildParams::medium_build()),
            BuildQuality::Slow => Some(BvhBuildParams::slow_build()),
        }
    }

    /// A short name for reports: `binned-sah`, `obvhs-medium`, ….
    pub fn name(self) -> &'static str {
        match self {
            BuildQuality::BinnedSah => "binned-sah",
            BuildQuality::Fastest => "obvhs-fastest",
            BuildQuality::Fast => "obvhs-fast",
            BuildQuality::Medium => "obvhs-medium",
            BuildQuality::Slow => "obvhs-slow",
        }
    }
}

/// Where a build spent its time, and the builder's counters.
#[derive(Debug, Clone, Default)]
pub struct BuildReport {
    /// Which builder.
    pub quality: BuildQuality,
    /// Each phase in order, with its wall time.
    pub phases: Vec<(&'static str, Duration)>,
    /// glint's builder only: its work counters.
    pub counters: Option<build::Counters>,
}

/// A BVH over a scene's triangles: the 8-wide tree and the triangle table
/// its leaves index. Nothing else is kept after the build.
pub struct Bvh {
    /// Triangles in leaf order, each with its global id.
    pub tris: Vec<PreTri>,
    /// The wide tree (node 0 is the root); empty for an empty scene.
    pub wide: Vec<WideNode>,
    /// Time spent building (everything from the geometry to this value).
    pub build_time: Duration,
    /// The build's phases and counters.
    pub report: BuildReport,
}

/// Times phases of a build.
struct Phases {
    last: Instant,
    list: Vec<(&'static str, Duration)>,
}

impl Phases {
    fn new() -> Phases {
        Phases {
            last: Instant::now(),
            list: Vec::new(),
        }
    }
    fn done(&mut self, name: &'static str) {
        let now = Instant::now();
        self.list.push((name, now - self.last));
        self.last = now;
    }
}

impl Bvh {
    /// Builds the BVH over every triangle of `geometry`.
    pub fn build(geometry: &Geometry, quality: BuildQuality) -> Bvh {
        match quality.obvhs_params() {
            None => Bvh::build_binned(geometry, &build::Options::default()),
            Some(params) => Bvh::build_obvhs(geometry, quality, params),
        }
    }

    /// Builds with glint's binned-SAH builder and the given options.
    pub fn build_binned(geometry: &Geometry, options: &build::Options) -> Bvh {
        let start = Instant::now();
        let mut ph = Phases::new();
        let n = geometry.triangle_count();
        let mut prims: Vec<Prim> = huge::vec_with_capacity(n);
        prims.par_extend(
            (0..n)
                .into_par_iter()
                .map(|t| Prim::new(t as u32, geometry.corners(t))),
        );
        ph.done("boxes");
        let built = build::build(prims, options);
        ph.done("tree");
        let mut tris = huge::vec_with_capacity(built.order.len());
        tris.par_extend(built.order.par_iter().map(|&id| PreTri::of(geometry, id)));
        drop(built.order);
        ph.done("triangle table");
        Bvh {
            tris,
            wide: built.nodes,
            build_time: start.elapsed(),
            report: BuildReport {
                quality: BuildQuality::BinnedSah,
                phases: ph.list,
                counters: Some(built.counters),
            },
        }
    }

    /// Builds an obvhs BVH2 with `params`, collapses it to the wide tree
    /// and drops it.
    fn build_obvhs(geometry: &Geometry, quality: BuildQuality, params: BvhBuildParams) -> Bvh {
        let start = Instant::now();
        let mut ph = Phases::new();
        let tris: Vec<Triangle> = (0..geometry.triangle_count())
            .into_par_iter()
            .map(|t| {
                let [a, b, c] = geometry.corners(t);
                Triangle {
                    v0: a.into(),
                    v1: b.into(),
                    v2: c.into(),
                }
            })
            .collect();
        ph.done("obvhs triangles");
        let mut core = Duration::ZERO;
        let mut tree = if tris.is_empty() {
            Bvh2::default()
        } else {
            build_bvh2_from_tris(&tris, params, &mut core)
        };
        drop(tris);
        ph.done("obvhs build");
        // Reorder the triangles into leaf order so that leaves index them
        // directly, and map back to global ids.
        let ids = std::mem::take(&mut tree.primitive_indices);
        let pre = ids.par_iter().map(|&id| PreTri::of(geometry, id)).collect();
        drop(ids);
        ph.done("triangle table");
        pad_boxes(&mut tree);
        let wide = wide::collapse(&tree);
        drop(tree);
        ph.done("collapse");
        Bvh {
            tris: pre,
            wide,
            build_time: start.elapsed(),
            report: BuildReport {
                quality,
                phases: ph.list,
                counters: None,
            },
        }
    }

    /// The closest hit of `o + t·d` with `tmin <= t <= tmax`. Ties in `t`
    /// go to the lower global triangle id, so the answer does not depend
    /// on traversal order.
    pub fn closest(&self, o: Vec3, d: Vec3, tmin: f32, tmax: f32) -> Option<RayHitInfo> {
        wide::ray::closest(&self.wide, &self.tris, o, d, tmin, tmax)
    }

    /// True when anything lies on `o + t·d` with `tmin <= t <= tmax`.
    pub fn any_hit(&self, o: Vec3, d: Vec3, tmin: f32, tmax: f32) -> bool {
        wide::ray::any_hit(&self.wide, &self.tris, o, d, tmin, tmax)
    }

    /// The lanes of the shadow-ray packet `p` that meet a triangle with
    /// `tmin <= t <= tmax[lane]`: per lane exactly [`Bvh::any_hit`]'s
    /// answer ([`wide::occlude`]).
    pub fn occluded_packet(
        &self,
        p: &wide::occlude::ShadowPacket,
        tmin: f32,
        scratch: &mut wide::occlude::OccludeScratch,
    ) -> u64 {
        wide::occlude::occluded(&self.wide, &self.tris, p, tmin, scratch)
    }

    /// The wide tree's SAH cost and shape.
    pub fn stats(&self) -> wide::cost::TreeStats {
        wide::cost::stats(&self.wide)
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
        self.packet_bytes()
    }

    /// Heap bytes of what the packet path reads: the wide tree and the
    /// triangle table (all there is).
    pub fn packet_bytes(&self) -> usize {
        self.tris.capacity() * std::mem::size_of::<PreTri>()
            + self.wide.capacity() * std::mem::size_of::<WideNode>()
    }
}

/// Pads every node's box ([`wide::pad_box`]; obvhs' boxes are exactly
/// tight).
fn pad_boxes(tree: &mut Bvh2) {
    tree.nodes.par_iter_mut().for_each(|n| {
        let b = wide::pad_box(Aabb {
            lo: n.aabb.min,
            hi: n.aabb.max,
        });
        n.aabb.min = b.lo;
        n.aabb.max = b.hi;
    });
}
