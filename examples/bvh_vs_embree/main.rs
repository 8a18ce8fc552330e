//! glint's BVH builders against each other and against Embree 3, on the
//! primary-ray benchmark's mesh, camera and light (benches/primary-rays.toml)
//! and the area light of scenes/still.toml:
//!
//! ```text
//! cargo run --release --example write_noisy_glb -- out/noisy-1m.glb 1000000
//! tools/embree-bench/build.sh
//! cargo run --release --example bvh_vs_embree -- --mesh out/noisy-1m.glb \
//!     [--threads 2] [--reps 5] [--builders binned-sah,obvhs-medium] \
//!     [--rays out/rays.bin] [--embree tools/embree-bench/embree-bench]
//! cargo run --release --example bvh_vs_embree -- --mesh out/noisy-1m.glb --build-only binned-sah
//! ```
//! (`benches/vs_embree.sh` runs all of it in one go.)
//!
//! For each builder it prints, each the median of `--reps`: build ms and
//! its phases, the tree's SAH cost and shape, bytes per triangle at rest
//! (heap accounting of the tree, the triangle table and the world
//! geometry) and at the build's peak (a counting allocator), the
//! trace-only rates of single rays (`Bvh::closest`) and packets over the
//! 1024² camera rays, the shaded render (`render_engine` with the built
//! BVH, 1 spp) and the shadow rays (`Bvh::any_hit`) from every hit to the point light and to
//! 16 stratified points of the area light. All builders must give the
//! same hits (checked). It then writes the ray file (mesh, camera rays,
//! glint's hits and hit points, lights; tools/embree-bench/README.md),
//! runs the Embree harness on it and prints both side by side. Shadow
//! rays are the renderer's (`BvhShadows`): both sides compute them from
//! the same hit points with the same float operations, and print a hash
//! of every ray's bits to show it. Then it measures the must-show rows
//! again alternately ("alternately:" rows, [`duel`]): `--reps` rounds of
//! one shaded render, one pass of each shadow-packet set and one
//! `embree-bench --reps 1`, medians of each, so that both sides meet the
//! same stretch of a shared host.
//!
//! `--build-only NAME` builds once and prints the process's peak RSS and
//! the build's heap peak, for a fresh-process memory figure.
//! A builder name is `binned-sah`, `obvhs-fastest`, `obvhs-fast`,
//! `obvhs-medium`, `obvhs-slow`, or `binned-sah:c_node=2,max_leaf=8,…`
//! (the fields of `glint::raytrace::wide::build::Options`).

use std::alloc::{GlobalAlloc, Layout, System};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use glint::Vec3;
use glint::film::Region;
use glint::geometry::Geometry;
use glint::progress::NoProgress;
use glint::raytrace::wide::build::Options;
use glint::raytrace::wide::occlude::ShadowPacket;
use glint::raytrace::{self, BuildQuality, Bvh, RayHitInfo, Traversal};
use glint::sampling;
use glint::scene::{LightKind, Scene, toml::LoadOptions};

type Res<T> = Result<T, Box<dyn std::error::Error + Send + Sync>>;

/// Counts heap bytes in use and their peak.
struct Counting;
static NOW: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator, only counting.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(l) };
        if !p.is_null() {
            let n = NOW.fetch_add(l.size(), Ordering::Relaxed) + l.size();
            PEAK.fetch_max(n, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) };
        NOW.fetch_sub(l.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        let q = unsafe { System.realloc(p, l, new) };
        if !q.is_null() {
            if new > l.size() {
                let n = NOW.fetch_add(new - l.size(), Ordering::Relaxed) + new - l.size();
                PEAK.fetch_max(n, Ordering::Relaxed);
            } else {
                NOW.fetch_sub(l.size() - new, Ordering::Relaxed);
            }
        }
        q
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Peak and current RSS in bytes (Linux), after resetting the peak when
/// `reset`.
fn rss(reset: bool) -> (usize, usize) {
    if reset {
        let _ = std::fs::write("/proc/self/clear_refs", "5");
    }
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |k: &str| {
        s.lines()
            .find(|l| l.starts_with(k))
            .and_then(|l| l.split_whitespace().nth(1)?.parse::<usize>().ok())
            .map_or(0, |kb| kb * 1024)
    };
    (field("VmHWM:"), field("VmRSS:"))
}

/// On-CPU nanoseconds of all this process's threads so far (Linux
/// schedstat): unlike wall time, it does not count waiting for a core on
/// a shared machine.
fn cpu_ns() -> u64 {
    let Ok(dir) = std::fs::read_dir("/proc/self/task") else {
        return 0;
    };
    dir.filter_map(|e| e.ok())
        .filter_map(|e| std::fs::read_to_string(e.path().join("schedstat")).ok())
        .filter_map(|s| s.split_whitespace().next()?.parse::<u64>().ok())
        .sum()
}

/// A builder as named on the command line.
#[derive(Debug, Clone)]
struct Builder {
    name: String,
    quality: BuildQuality,
    options: Options,
}

impl Builder {
    fn parse(s: &str) -> Res<Builder> {
        let (base, opts) = s.split_once(':').unwrap_or((s, ""));
        let quality = BuildQuality::ALL
            .into_iter()
            .find(|q| q.name() == base)
            .ok_or(format!("unknown builder {base}"))?;
        let mut options = Options::default();
        for kv in opts.split(',').filter(|kv| !kv.is_empty()) {
            let (k, v) = kv
                .split_once('=')
                .ok_or(format!("{kv}: expected key=value"))?;
            match k {
                "c_split" => options.c_split = v.parse()?,
                "c_node" => options.c_node = v.parse()?,
                "max_leaf" => options.max_leaf = v.parse()?,
                "max_sah_depth" => options.max_sah_depth = v.parse()?,
                _ => return Err(format!("unknown builder option {k}").into()),
            }
        }
        if !opts.is_empty() && quality != BuildQuality::BinnedSah {
            return Err(format!("{base} takes no options").into());
        }
        Ok(Builder {
            name: s.to_string(),
            quality,
            options,
        })
    }

    fn build(&self, g: &Geometry) -> Bvh {
        match self.quality {
            BuildQuality::BinnedSah => Bvh::build_binned(g, &self.options),
            q => Bvh::build(g, q),
        }
    }
}

struct Args {
    scene: PathBuf,
    mesh: Option<PathBuf>,
    area_from: PathBuf,
    threads: usize,
    reps: usize,
    builders: Vec<Builder>,
    rays: PathBuf,
    embree: Option<PathBuf>,
    build_only: Option<Builder>,
}

fn args() -> Res<Args> {
    let mut a = Args {
        scene: "benches/primary-rays.toml".into(),
        mesh: None,
        area_from: "scenes/still.toml".into(),
        threads: 2,
        reps: 5,
        builders: vec![
            Builder::parse("binned-sah")?,
            Builder::parse("obvhs-medium")?,
        ],
        rays: "out/rays.bin".into(),
        embree: None,
        build_only: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(k) = it.next() {
        let mut val = || it.next().ok_or(format!("{k} needs a value"));
        match k.as_str() {
            "--scene" => a.scene = val()?.into(),
            "--mesh" => a.mesh = Some(val()?.into()),
            "--area-light-from" => a.area_from = val()?.into(),
            "--threads" => a.threads = val()?.parse()?,
            "--reps" => a.reps = val()?.parse::<usize>()?.max(1),
            "--builders" => {
                a.builders = val()?
                    .split(';')
                    .flat_map(split_builders)
                    .map(|s| Builder::parse(&s))
                    .collect::<Res<_>>()?
            }
            "--rays" => a.rays = val()?.into(),
            "--embree" => a.embree = Some(val()?.into()),
            "--build-only" => a.build_only = Some(Builder::parse(&val()?)?),
            _ => return Err(format!("unknown argument {k}").into()),
        }
    }
    Ok(a)
}

/// Splits a builder list at the commas that start a new builder name
/// (options also use commas: `binned-sah:c_node=2,max_leaf=4,obvhs-fast`).
fn split_builders(s: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for part in s.split(',') {
        let starts = BuildQuality::ALL
            .iter()
            .any(|q| part == q.name() || part.starts_with(&format!("{}:", q.name())));
        match out.last_mut() {
            Some(last) if !starts => {
                last.push(',');
                last.push_str(part);
            }
            _ => out.push(part.to_string()),
        }
    }
    out
}

/// The scene of `--scene`, its meshes replaced by `--mesh`'s.
fn load_scene(a: &Args) -> Res<Scene> {
    let mut scene = glint::scene::load(&a.scene, LoadOptions::default())?.scene;
    if let Some(mesh) = &a.mesh {
        let material = scene.meshes.first().map_or(0, |m| m.material);
        let model = glint::scene::load(mesh, LoadOptions::default())?.scene;
        scene.meshes = model.meshes;
        for m in &mut scene.meshes {
            m.material = material;
        }
    }
    Ok(scene)
}

/// The area light's corner, edges, sample count and its index there.
struct AreaLight {
    center: Vec3,
    edge_u: Vec3,
    edge_v: Vec3,
    samples: u32,
    index: usize,
}

fn area_light(path: &Path) -> Res<AreaLight> {
    let s = glint::scene::load(path, LoadOptions::default())?.scene;
    s.lights
        .iter()
        .enumerate()
        .find_map(|(index, l)| match l.kind {
            LightKind::Area {
                center,
                edge_u,
                edge_v,
                samples,
            } => Some(AreaLight {
                center,
                edge_u,
                edge_v,
                samples,
                index,
            }),
            _ => None,
        })
        .ok_or_else(|| format!("{}: no area light", path.display()).into())
}

/// A shadow ray: origin, unit direction, tmax (tmin is 0).
#[derive(Clone, Copy)]
struct ShadowRay {
    o: Vec3,
    d: Vec3,
    tmax: f32,
}

/// The renderer's shadow ray from `p` (geometric normal `ng`) to the light
/// point `q`: `lights::point_response` and `raytrace::BvhShadows`, the same
/// operations in the same order. None when it is not cast.
fn shadow_ray(p: Vec3, ng: Vec3, q: Vec3) -> Option<ShadowRay> {
    let to = q - p;
    let d = to.length();
    let l = to / d;
    let scale = 1.0 + p.abs().max_element();
    let eps = 1e-4 * scale;
    let side = if ng.dot(l) >= 0.0 { 1.0 } else { -1.0 };
    let o = p + ng * (eps * side);
    let tmax = d - 2.0 * eps;
    (tmax > 0.0).then_some(ShadowRay { o, d: l, tmax })
}

/// The order-dependent hash of a ray set that tools/embree-bench prints too.
fn ray_hash(rays: &[ShadowRay]) -> u64 {
    let b = |x: f32| x.to_bits() as u64;
    rays.iter().fold(0u64, |mut h, r| {
        h = sampling::mix64(h ^ (b(r.o.x) | b(r.o.y) << 32));
        h = sampling::mix64(h ^ (b(r.o.z) | b(r.d.x) << 32));
        h = sampling::mix64(h ^ (b(r.d.y) | b(r.d.z) << 32));
        sampling::mix64(h ^ b(r.tmax))
    })
}

/// A surface point seen by a camera ray.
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

/// The two shadow-ray sets: every hit to the point light; every hit to
/// `samples` stratified points of the area light (key: the pixel).
fn shadow_sets(pts: &[HitPoint], light: Vec3, area: &AreaLight, seed: u64) -> [Vec<ShadowRay>; 2] {
    let point = pts
        .iter()
        .filter_map(|h| shadow_ray(h.p, h.ng, light))
        .collect();
    let corner = area.center - 0.5 * area.edge_u - 0.5 * area.edge_v;
    let count = area.samples.max(1);
    let dim = (1u64 << 32) + area.index as u64;
    let mut rays = Vec::with_capacity(pts.len() * count as usize);
    for h in pts {
        for j in 0..count {
            let (u, v) =
                sampling::stratified(sampling::strata(count), j, seed, h.pixel as u64, dim);
            let q = corner + area.edge_u * u + area.edge_v * v;
            rays.extend(shadow_ray(h.p, h.ng, q));
        }
    }
    [point, rays]
}

/// The same two ray sets as packets, the way the renderer groups them:
/// the hits of each 8×8 pixel block toward one light point (the point
/// light, then each of the area light's points in turn).
fn packet_sets(
    pts: &[HitPoint],
    width: u32,
    light: Vec3,
    area: &AreaLight,
    seed: u64,
) -> [Vec<ShadowPacket>; 2] {
    let blocks_x = width.div_ceil(8);
    let mut blocks: BTreeMap<u32, Vec<&HitPoint>> = BTreeMap::new();
    for h in pts {
        let (x, y) = (h.pixel % width, h.pixel / width);
        blocks.entry(y / 8 * blocks_x + x / 8).or_default().push(h);
    }
    let corner = area.center - 0.5 * area.edge_u - 0.5 * area.edge_v;
    let count = area.samples.max(1);
    let dim = (1u64 << 32) + area.index as u64;
    let pack = |hs: &[&HitPoint], q: &dyn Fn(&HitPoint) -> Vec3| {
        let mut p = ShadowPacket::default();
        for (lane, h) in hs.iter().enumerate() {
            if let Some(r) = shadow_ray(h.p, h.ng, q(h)) {
                p.set(lane, r.o, r.d, r.tmax);
            }
        }
        p
    };
    let mut point = Vec::new();
    let mut area_packets = Vec::new();
    for hs in blocks.values() {
        point.push(pack(hs, &|_| light));
        for j in 0..count {
            area_packets.push(pack(hs, &|h| {
                let (u, v) =
                    sampling::stratified(sampling::strata(count), j, seed, h.pixel as u64, dim);
                corner + area.edge_u * u + area.edge_v * v
            }));
        }
    }
    [point, area_packets]
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Median wall ms and median CPU ms (all threads) of `reps` runs of `f`,
/// and the last result.
fn timed<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, f64, T) {
    let mut ms = Vec::new();
    let mut cpu = Vec::new();
    let mut last = None;
    for _ in 0..reps {
        let c = cpu_ns();
        let t = Instant::now();
        let out = f();
        ms.push(t.elapsed().as_secs_f64() * 1e3);
        cpu.push((cpu_ns() - c) as f64 * 1e-6);
        last = Some(out);
    }
    (median(ms), median(cpu), last.expect("reps >= 1"))
}

/// The measured figures of one builder, by key.
type Figures = BTreeMap<String, f64>;

mod duel;
mod measure;
mod table;

fn main() -> Res<()> {
    let a = args()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads)
        .build()?;
    pool.install(|| measure::run(&a))
}
