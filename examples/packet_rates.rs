//! The packet rows of `bvh_vs_embree` alone, for profiling and A/B runs:
//! camera packets (trace only) and shadow packets toward the point light
//! and toward 16 stratified points of scenes/still.toml's area light, on
//! the primary-ray benchmark's camera and a mesh:
//!
//! ```text
//! cargo run --release --example packet_rates -- SCENE.toml MESH.glb \
//!     [THREADS (2)] [REPS (5)] [ROWS: camera,point,area]
//! ```
//!
//! Prints each row's median Mrays/s and the hit and occlusion counts
//! (which any change to the traversal must keep). The shadow rays are
//! `bvh_vs_embree`'s (the renderer's operations).

use std::collections::BTreeMap;
use std::time::Instant;

use glint::Vec3;
use glint::film::Region;
use glint::geometry::Geometry;
use glint::raytrace::wide::build::Options;
use glint::raytrace::wide::occlude::{OccludeScratch, ShadowPacket};
use glint::raytrace::{self, Bvh, RayHitInfo, Traversal};
use glint::sampling;
use glint::scene::{LightKind, toml::LoadOptions};
use rayon::prelude::*;

type Res<T> = Result<T, Box<dyn std::error::Error + Send + Sync>>;

fn main() {
    if let Err(e) = run() {
        eprintln!("packet_rates: {e}");
        std::process::exit(1);
    }
}

fn run() -> Res<()> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() < 2 {
        return Err("usage: packet_rates SCENE.toml MESH.glb [THREADS] [REPS] [ROWS]".into());
    }
    let threads: usize = a.get(2).map_or(Ok(2), |s| s.parse())?;
    let reps: usize = a.get(3).map_or(Ok(5), |s| s.parse())?;
    let rows = a.get(4).map_or("camera,point,area", String::as_str);
    let mut scene = glint::scene::load(a[0].as_ref(), LoadOptions::default())?.scene;
    let model = glint::scene::load(a[1].as_ref(), LoadOptions::default())?.scene;
    let material = scene.meshes.first().map_or(0, |m| m.material);
    scene.meshes = model.meshes;
    for m in &mut scene.meshes {
        m.material = material;
    }
    let g = Geometry::from_scene(&scene);
    let light = scene
        .lights
        .iter()
        .find_map(|l| match l.kind {
            LightKind::Point { position } => Some(position),
            _ => None,
        })
        .ok_or("the scene has no point light")?;
    let still = glint::scene::load("scenes/still.toml".as_ref(), LoadOptions::default())?.scene;
    let (index, (center, edge_u, edge_v, samples)) = still
        .lights
        .iter()
        .enumerate()
        .find_map(|(i, l)| match l.kind {
            LightKind::Area {
                center,
                edge_u,
                edge_v,
                samples,
            } => Some((i, (center, edge_u, edge_v, samples))),
            _ => None,
        })
        .ok_or("scenes/still.toml: no area light")?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| -> Res<()> {
        let bvh = Bvh::build_binned(&g, &Options::default());
        let st = scene.render.settings();
        let (w, h) = (st.width, st.height);
        let region = Region::full(w, h);
        let trace =
            || raytrace::primary_hits(&bvh, &scene.camera, w, h, region, Traversal::default());
        let hits = trace();
        let n_hits = hits.iter().filter(|h| h.is_some()).count();
        if rows.contains("camera") {
            let (ms, cpu) = timed(reps, || {
                let _ = trace();
            });
            let rays = w as f64 * h as f64;
            println!(
                "camera packets:       {:8.3} Mrays/s, {:8.3} per CPU-s  ({n_hits} hits)",
                rays / (ms * 1e3),
                rays / (cpu * 1e3)
            );
        }
        let pts = hit_points(&g, &hits);
        let corner = center - 0.5 * edge_u - 0.5 * edge_v;
        let count = samples.max(1);
        let dim = (1u64 << 32) + index as u64;
        let mut blocks: BTreeMap<u32, Vec<&HitPoint>> = BTreeMap::new();
        for p in &pts {
            let (x, y) = (p.pixel % w, p.pixel / w);
            blocks
                .entry(y / 8 * w.div_ceil(8) + x / 8)
                .or_default()
                .push(p);
        }
        let pack = |hs: &[&HitPoint], q: &dyn Fn(&HitPoint) -> Vec3| {
            let mut p = ShadowPacket::default();
            for (lane, h) in hs.iter().enumerate() {
                if let Some((o, d, tmax)) = shadow_ray(h.p, h.ng, q(h)) {
                    p.set(lane, o, d, tmax);
                }
            }
            p
        };
        for name in ["point", "area"] {
            if !rows.contains(name) {
                continue;
            }
            let mut set = Vec::new();
            for hs in blocks.values() {
                if name == "point" {
                    set.push(pack(hs, &|_| light));
                    continue;
                }
                for j in 0..count {
                    set.push(pack(hs, &|h| {
                        let (u, v) = sampling::stratified(
                            sampling::strata(count),
                            j,
                            st.seed,
                            h.pixel as u64,
                            dim,
                        );
                        corner + edge_u * u + edge_v * v
                    }));
                }
            }
            let rays: u64 = set.iter().map(|p| p.active.count_ones() as u64).sum();
            let occ = || -> u64 {
                set.par_chunks(64)
                    .map_init(OccludeScratch::default, |s, c| {
                        c.iter()
                            .map(|p| bvh.occluded_packet(p, 0.0, s).count_ones() as u64)
                            .sum::<u64>()
                    })
                    .sum()
            };
            let occluded = occ();
            let (ms, cpu) = timed(reps, || {
                let _ = occ();
            });
            println!(
                "shadow packets {name:5}: {:8.3} Mrays/s, {:8.3} per CPU-s  ({occluded} of {rays} occluded)",
                rays as f64 / (ms * 1e3),
                rays as f64 / (cpu * 1e3)
            );
        }
        Ok(())
    })
}

/// The median wall milliseconds of `reps` runs of `f`, and the median
/// on-CPU milliseconds of all threads (which waiting for a core on a
/// shared machine does not count).
fn timed(reps: usize, mut f: impl FnMut()) -> (f64, f64) {
    let (mut ms, mut cpu): (Vec<f64>, Vec<f64>) = (0..reps.max(1))
        .map(|_| {
            let (t, c) = (Instant::now(), cpu_ns());
            f();
            (
                t.elapsed().as_secs_f64() * 1e3,
                (cpu_ns() - c) as f64 * 1e-6,
            )
        })
        .unzip();
    ms.sort_by(f64::total_cmp);
    cpu.sort_by(f64::total_cmp);
    (ms[ms.len() / 2], cpu[cpu.len() / 2])
}

/// On-CPU nanoseconds of all this process's threads so far (Linux
/// schedstat).
fn cpu_ns() -> u64 {
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return 0;
    };
    dir.filter_map(|e| e.ok())
        .filter_map(|e| std::fs::read_to_string(e.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<u64>().ok())
        .sum()
}

struct HitPoint {
    pixel: u32,
    p: Vec3,
    ng: Vec3,
}

fn hit_points(g: &Geometry, hits: &[Option<RayHitInfo>]) -> Vec<HitPoint> {
    hits.iter()
        .enumerate()
        .filter_map(|(i, h)| {
            let h = (*h)?;
            let t = h.tri as usize;
            Some(HitPoint {
                pixel: i as u32,
                p: g.blend(&g.positions, t, h.b1, h.b2),
                ng: g.face_normals[t],
            })
        })
        .collect()
}

/// `bvh_vs_embree`'s shadow ray from `p` to `q` (the renderer's).
fn shadow_ray(p: Vec3, ng: Vec3, q: Vec3) -> Option<(Vec3, Vec3, f32)> {
    let to = q - p;
    let d = to.length();
    let l = to / d;
    let eps = 1e-4 * (1.0 + p.abs().max_element());
    let side = if ng.dot(l) >= 0.0 { 1.0 } else { -1.0 };
    let o = p + ng * (eps * side);
    let tmax = d - 2.0 * eps;
    (tmax > 0.0).then_some((o, l, tmax))
}
