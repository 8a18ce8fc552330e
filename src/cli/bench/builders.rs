//! The builder comparison of `glint bench`: on every mesh of the sweep,
//! each BVH builder glint has (its own binned-SAH 8-wide builder and the
//! obvhs PLOC presets followed by the collapse to 8 wide) is built and
//! traced on the same rays, so a faster build that makes a worse tree
//! shows up beside it.
//!
//! Per builder and mesh: build time (median of the runs), the final
//! tree's SAH cost ([`glint::raytrace::wide::cost`], C_node = C_tri = 1),
//! its nodes, the heap bytes of tree and triangle table per triangle,
//! and two trace-only rates over all threads, through the public
//! single-ray calls so every builder's tree is traced the same way:
//! camera rays ([`Bvh::closest`] through every pixel centre) and shadow
//! rays ([`Bvh::any_hit`] from every camera hit toward the scene's first
//! light, leaving the surface along its face normal as the renderer's
//! shadow test does).

use std::fmt::Write as _;
use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;

use glint::geometry::Geometry;
use glint::raytrace::{BuildQuality, Bvh};
use glint::scene::{LightKind, Scene};
use glint::workload::MeshKind;

use super::measure::{CameraRays, median};

/// One builder on one mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct BuilderRow {
    /// The mesh's kind.
    pub kind: MeshKind,
    /// The generator or file, and how it was sized.
    pub mesh: String,
    /// Triangles of the mesh.
    pub triangles: usize,
    /// Which builder.
    pub builder: BuildQuality,
    /// Median build time, ms.
    pub build_ms: f64,
    /// SAH cost of the final 8-wide tree.
    pub sah: f64,
    /// Wide nodes of the final tree.
    pub nodes: usize,
    /// Heap bytes of tree and triangle table per triangle.
    pub bytes_per_triangle: f64,
    /// Camera rays per second, millions (median).
    pub camera_mrays_per_s: f64,
    /// Shadow rays per second, millions (median).
    pub shadow_mrays_per_s: f64,
    /// Shadow rays traced per run (the camera rays that hit).
    pub shadow_rays: usize,
}

/// Where shadow rays go: the first light's position (point or spot), or
/// far along its direction (directional), or straight up without lights.
fn light_target(scene: &Scene) -> (Vec3, bool) {
    match scene.lights.first().map(|l| &l.kind) {
        Some(LightKind::Point { position } | LightKind::Spot { position, .. }) => (*position, true),
        Some(LightKind::Directional { direction }) => (*direction, false),
        Some(LightKind::Area { center, .. }) => (*center, true),
        None => (Vec3::Y, false),
    }
}

/// The shadow ray from `p` (face normal `ng`) toward the light, as the
/// renderer's shadow test makes it: origin off the surface on the light's
/// side by an offset that grows with the coordinates, end short of the
/// light by twice that.
fn shadow_ray(p: Vec3, ng: Vec3, light: Vec3, positional: bool) -> (Vec3, Vec3, f32) {
    let (dir, max_t) = if positional {
        let to = light - p;
        let len = to.length();
        (to / len.max(f32::MIN_POSITIVE), len)
    } else {
        (light, f32::INFINITY)
    };
    let eps = 1e-4 * (1.0 + p.abs().max_element());
    let side = if ng.dot(dir) >= 0.0 { 1.0 } else { -1.0 };
    let tmax = if max_t.is_finite() {
        max_t - 2.0 * eps
    } else {
        f32::MAX
    };
    (p + ng * (eps * side), dir, tmax)
}

/// Measures every builder of `builders` on `scene`'s geometry, `repeats`
/// runs each; `done` is called after each run.
pub fn measure_builders(
    scene: &Scene,
    kind: MeshKind,
    mesh: &str,
    builders: &[BuildQuality],
    repeats: u32,
    done: &dyn Fn(),
) -> Vec<BuilderRow> {
    let geometry = Geometry::from_scene(scene);
    let tris = geometry.triangle_count();
    let rays = CameraRays::of(scene);
    let (light, positional) = light_target(scene);
    let mut rows = Vec::new();
    for &builder in builders {
        let mut build = Vec::new();
        let mut bvh = None;
        for _ in 0..repeats.max(1) {
            drop(bvh.take());
            let start = Instant::now();
            let b = Bvh::build(&geometry, builder);
            build.push(start.elapsed().as_secs_f64() * 1e3);
            bvh = Some(b);
            done();
        }
        let bvh = bvh.expect("at least one build");
        let stats = bvh.stats();
        // The shadow rays' starts: every camera hit, found once.
        let starts: Vec<(Vec3, Vec3, f32)> = rays
            .directions
            .par_iter()
            .filter_map(|&d| {
                let h = bvh.closest(rays.origin, d, rays.near, rays.far)?;
                let [a, b, c] = geometry.corners(h.tri as usize);
                let ng = (b - a).cross(c - a).normalize_or_zero();
                Some(shadow_ray(rays.origin + d * h.t, ng, light, positional))
            })
            .filter(|s| s.2 > 0.0)
            .collect();
        let mut camera = Vec::new();
        let mut shadow = Vec::new();
        for _ in 0..repeats.max(1) {
            let start = Instant::now();
            let hits: usize = rays
                .directions
                .par_iter()
                .filter(|&&d| bvh.closest(rays.origin, d, rays.near, rays.far).is_some())
                .count();
            std::hint::black_box(hits);
            camera.push(rate(rays.directions.len(), start));
            let start = Instant::now();
            let blocked: usize = starts
                .par_iter()
                .filter(|&&(o, dir, tmax)| bvh.any_hit(o, dir, 0.0, tmax))
                .count();
            std::hint::black_box(blocked);
            shadow.push(rate(starts.len(), start));
            done();
        }
        rows.push(BuilderRow {
            kind,
            mesh: mesh.to_string(),
            triangles: tris,
            builder,
            build_ms: median(&mut build),
            sah: stats.sah,
            nodes: stats.nodes,
            bytes_per_triangle: bvh.heap_bytes() as f64 / tris.max(1) as f64,
            camera_mrays_per_s: median(&mut camera),
            shadow_mrays_per_s: median(&mut shadow),
            shadow_rays: starts.len(),
        });
    }
    rows
}

fn rate(rays: usize, since: Instant) -> f64 {
    rays as f64 / since.elapsed().as_secs_f64().max(1e-12) / 1e6
}

/// The CSV of builder rows (one header line).
pub const CSV_HEADER: &str = "kind,mesh,triangles,builder,build_ms,sah,nodes,bytes_per_triangle,camera_mrays_per_s,shadow_mrays_per_s,shadow_rays";

/// The builder rows as CSV.
pub fn csv(rows: &[BuilderRow]) -> String {
    let mut out = format!("{CSV_HEADER}\n");
    for r in rows {
        let _ = writeln!(
            out,
            "{},\"{}\",{},{},{:.2},{:.3},{},{:.1},{:.3},{:.3},{}",
            r.kind,
            r.mesh.replace('"', "'"),
            r.triangles,
            r.builder.name(),
            r.build_ms,
            r.sah,
            r.nodes,
            r.bytes_per_triangle,
            r.camera_mrays_per_s,
            r.shadow_mrays_per_s,
            r.shadow_rays
        );
    }
    out
}

/// The builder rows as a Markdown table, with each tree's SAH cost and
/// build time relative to glint's own builder on the same mesh.
pub fn markdown_table(rows: &[BuilderRow]) -> String {
    let mut out = String::from(
        "| triangles | kind | builder | build ms | × binned-sah | SAH cost | SAH vs binned-sah | nodes | bytes/triangle | camera Mrays/s | shadow Mrays/s |\n\
         |---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let own = rows.iter().find(|o| {
            o.kind == r.kind && o.triangles == r.triangles && o.builder == BuildQuality::BinnedSah
        });
        let (time_ratio, sah_ratio) = match own {
            Some(o) => (
                format!("{:.2}", r.build_ms / o.build_ms.max(1e-9)),
                format!("{:+.1} %", (r.sah / o.sah.max(1e-12) - 1.0) * 100.0),
            ),
            None => ("–".into(), "–".into()),
        };
        let _ = writeln!(
            out,
            "| {} | {} | {} | {:.1} | {time_ratio} | {:.2} | {sah_ratio} | {} | {:.1} | {:.2} | {:.2} |",
            r.triangles,
            r.kind,
            r.builder.name(),
            r.build_ms,
            r.sah,
            r.nodes,
            r.bytes_per_triangle,
            r.camera_mrays_per_s,
            r.shadow_mrays_per_s
        );
    }
    out
}

/// `binned-sah,obvhs-medium,…` (or `all`) as builders, in the order given.
pub fn parse_builders(list: &str) -> Result<Vec<BuildQuality>, String> {
    if list.trim() == "all" {
        return Ok(BuildQuality::ALL.to_vec());
    }
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim) {
        let b = BuildQuality::ALL
            .into_iter()
            .find(|b| b.name() == name)
            .ok_or_else(|| {
                format!(
                    "--builders: unknown builder \"{name}\" (known: all, {})",
                    BuildQuality::ALL.map(|b| b.name()).join(", ")
                )
            })?;
        if !out.contains(&b) {
            out.push(b);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builders_parse_by_name() {
        assert_eq!(
            parse_builders("obvhs-medium, binned-sah,obvhs-medium").unwrap(),
            vec![BuildQuality::Medium, BuildQuality::BinnedSah]
        );
        assert_eq!(parse_builders("all").unwrap().len(), 5);
        let e = parse_builders("sah9").unwrap_err();
        assert!(e.contains("sah9") && e.contains("obvhs-slow"), "{e}");
    }
}
