//! The measurements, the ray file and the side-by-side table.

use std::collections::BTreeMap;
use std::io::{BufWriter, Write};
use std::process::Command;
use std::sync::atomic::Ordering;

use rayon::prelude::*;

use super::*;
use glint::raytrace::wide::compact::{CompactTree, QNode};
use glint::raytrace::wide::occlude::OccludeScratch;
use glint::render::{Engine, render_engine};

/// Builds once with `b` and prints the memory figures of this fresh
/// process: peak RSS (VmHWM) and the heap peak during the build.
fn build_only(b: &Builder, g: &Geometry) -> Res<()> {
    let n = g.triangle_count().max(1) as f64;
    let before = NOW.load(Ordering::Relaxed);
    let (_, rss_before) = rss(false);
    PEAK.store(before, Ordering::Relaxed);
    let cpu = cpu_ns();
    let bvh = b.build(g);
    let cpu = (cpu_ns() - cpu) as f64 * 1e-6;
    let peak = PEAK.load(Ordering::Relaxed);
    let (hwm, _) = rss(false);
    println!("build_only.builder {}", b.name);
    println!("build_only.triangles {}", g.triangle_count());
    println!(
        "build_only.build_ms {:.1}",
        bvh.build_time.as_secs_f64() * 1e3
    );
    println!("build_only.build_cpu_ms {cpu:.1}");
    for (name, d) in &bvh.report.phases {
        println!(
            "build_only.phase_ms.{} {:.1}",
            name.replace(' ', "_"),
            d.as_secs_f64() * 1e3
        );
    }
    let st = bvh.stats();
    println!(
        "build_only.tree sah {:.3} nodes {} leaves {} tris/leaf {:.2} children/node {:.2} depth {}",
        st.sah,
        st.nodes,
        st.leaves,
        st.leaf_tris as f64 / st.leaves.max(1) as f64,
        st.mean_children,
        st.depth
    );
    if let Some(k) = bvh.report.counters {
        println!("build_only.counters {k:?}");
    }
    println!("build_only.rss_before_build_bytes {rss_before}");
    println!("build_only.peak_rss_bytes {hwm}");
    println!("build_only.peak_rss_bytes_per_tri {:.1}", hwm as f64 / n);
    println!("build_only.heap_before_build_bytes {before}");
    println!("build_only.heap_peak_bytes {peak}");
    println!("build_only.heap_peak_bytes_per_tri {:.1}", peak as f64 / n);
    println!(
        "build_only.build_scratch_peak_bytes_per_tri {:.1}",
        (peak - before) as f64 / n
    );
    println!(
        "build_only.at_rest_bytes_per_tri {:.1}",
        (bvh.heap_bytes() + g.heap_bytes()) as f64 / n
    );
    println!(
        "build_only.heap_now_bytes_per_tri {:.1}",
        NOW.load(Ordering::Relaxed) as f64 / n
    );
    Ok(())
}

fn same(a: &[Option<RayHitInfo>], b: &[Option<RayHitInfo>]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| match (x, y) {
            (None, None) => true,
            (Some(x), Some(y)) => {
                x.tri == y.tri
                    && x.t.to_bits() == y.t.to_bits()
                    && x.b1.to_bits() == y.b1.to_bits()
                    && x.b2.to_bits() == y.b2.to_bits()
            }
            _ => false,
        })
}

/// Shadow rays occluded, with `bvh.any_hit`, in parallel.
fn occluded(bvh: &Bvh, rays: &[ShadowRay]) -> usize {
    rays.par_chunks(4096)
        .map(|c| {
            c.iter()
                .filter(|r| bvh.any_hit(r.o, r.d, 0.0, r.tmax))
                .count()
        })
        .sum()
}

/// Shadow rays occluded, packets through `bvh.occluded_packet`, in
/// parallel.
pub fn occluded_packets(bvh: &Bvh, packets: &[ShadowPacket]) -> usize {
    packets
        .par_chunks(64)
        .map_init(OccludeScratch::default, |scratch, c| {
            c.iter()
                .map(|p| bvh.occluded_packet(p, 0.0, scratch).count_ones() as usize)
                .sum::<usize>()
        })
        .sum()
}

/// The shared inputs of every builder's measurements.
pub struct Setup<'a> {
    pub(super) a: &'a Args,
    pub(super) scene: Scene,
    pub(super) g: Geometry,
    area: AreaLight,
    light: Vec3,
}

/// What the first builder's hits give the others (all must agree).
pub struct Reference {
    hits: Vec<Option<RayHitInfo>>,
    pub shadows: [Vec<ShadowRay>; 2],
    /// The same rays in packets ([`packet_sets`]).
    pub packets: [Vec<ShadowPacket>; 2],
}

fn measure(s: &Setup, b: &Builder, reference: &mut Option<Reference>) -> Res<Figures> {
    let (a, g, scene) = (s.a, &s.g, &s.scene);
    let n = g.triangle_count().max(1) as f64;
    let mut f = Figures::new();
    let mut build_ms = Vec::new();
    let mut phases: BTreeMap<&'static str, Vec<f64>> = BTreeMap::new();
    let mut bvh = None;
    let mut scratch = 0usize;
    let mut live_peak = 0usize;
    let mut build_cpu = Vec::new();
    for _ in 0..a.reps {
        drop(bvh.take());
        let before = NOW.load(Ordering::Relaxed);
        PEAK.store(before, Ordering::Relaxed);
        let cpu = cpu_ns();
        let built = b.build(g);
        build_cpu.push((cpu_ns() - cpu) as f64 * 1e-6);
        let peak = PEAK.load(Ordering::Relaxed);
        scratch = scratch.max(peak - before);
        live_peak = live_peak.max(peak);
        build_ms.push(built.build_time.as_secs_f64() * 1e3);
        for (name, d) in &built.report.phases {
            phases.entry(name).or_default().push(d.as_secs_f64() * 1e3);
        }
        bvh = Some(built);
    }
    let bvh = bvh.expect("reps >= 1");
    f.insert("build_ms".into(), median(build_ms));
    f.insert("build_cpu_ms".into(), median(build_cpu));
    for (name, v) in phases {
        f.insert(format!("phase_ms.{}", name.replace(' ', "_")), median(v));
    }
    let st = bvh.stats();
    f.insert("sah".into(), st.sah);
    f.insert("nodes".into(), st.nodes as f64);
    f.insert("leaves".into(), st.leaves as f64);
    f.insert("mean_children".into(), st.mean_children);
    f.insert("depth".into(), st.depth as f64);
    f.insert(
        "tris_per_leaf".into(),
        st.leaf_tris as f64 / st.leaves.max(1) as f64,
    );
    if let Some(k) = bvh.report.counters {
        f.insert("work_per_tri".into(), k.work as f64 / n);
        f.insert("halvings".into(), k.halvings as f64);
    }
    let node_bytes = bvh.wide.capacity() * size_of::<raytrace::wide::WideNode>();
    f.insert("node_bytes_per_tri".into(), node_bytes as f64 / n);
    f.insert(
        "tri_table_bytes_per_tri".into(),
        (bvh.heap_bytes() - node_bytes) as f64 / n,
    );
    f.insert("accel_bytes_per_tri".into(), bvh.heap_bytes() as f64 / n);
    f.insert("geometry_bytes_per_tri".into(), g.heap_bytes() as f64 / n);
    f.insert(
        "at_rest_bytes_per_tri".into(),
        (bvh.heap_bytes() + g.heap_bytes()) as f64 / n,
    );
    f.insert(
        "build_scratch_peak_bytes_per_tri".into(),
        scratch as f64 / n,
    );
    f.insert(
        "heap_peak_all_live_bytes_per_tri".into(),
        live_peak as f64 / n,
    );

    let st = &scene.render.settings();
    let (w, h) = (st.width, st.height);
    let region = Region::full(w, h);
    let rays = (w as u64 * h as u64) as f64;
    let cam = &scene.camera;
    let (plain_ms, plain_cpu, plain) = timed(a.reps, || {
        raytrace::primary_hits(&bvh, cam, w, h, region, Traversal::Plain)
    });
    let (packet_ms, packet_cpu, packets) = timed(a.reps, || {
        raytrace::primary_hits(&bvh, cam, w, h, region, Traversal::default())
    });
    f.insert("plain_cpu_ms".into(), plain_cpu);
    f.insert("packet_cpu_ms".into(), packet_cpu);
    if !same(&plain, &packets) {
        return Err(format!("{}: plain and packet hits differ", b.name).into());
    }
    f.insert("plain_ms".into(), plain_ms);
    f.insert("plain_mrays".into(), rays / (plain_ms * 1e3));
    f.insert("packet_ms".into(), packet_ms);
    f.insert("packet_mrays".into(), rays / (packet_ms * 1e3));
    f.insert(
        "primary_hits".into(),
        plain.iter().filter(|h| h.is_some()).count() as f64,
    );
    let mut render = Vec::new();
    let mut render_cpu_v = Vec::new();
    for _ in 0..a.reps {
        let c = cpu_ns();
        let engine = Engine::RayTrace {
            bvh: Some(&bvh),
            traversal: Traversal::default(),
        };
        let out = render_engine(scene, g, st, Some(region), &NoProgress, engine)?;
        render_cpu_v.push((cpu_ns() - c) as f64 * 1e-6);
        render.push(out.stats.render.as_secs_f64() * 1e3);
    }
    let render_ms = median(render);
    f.insert("render_ms".into(), render_ms);
    f.insert("render_mrays".into(), rays / (render_ms * 1e3));
    f.insert("render_cpu_ms".into(), median(render_cpu_v));
    f.insert("time_to_image_ms".into(), f["build_ms"] + render_ms);

    let r = match reference {
        Some(r) => {
            if !same(&r.hits, &plain) {
                return Err(format!("{}: hits differ from the first builder's", b.name).into());
            }
            r
        }
        None => {
            let pts = hit_points(g, &plain);
            let shadows = shadow_sets(&pts, s.light, &s.area, st.seed);
            let packets = packet_sets(&pts, w, s.light, &s.area, st.seed);
            write_rays(&a.rays, s, &plain, &pts)?;
            reference.insert(Reference {
                hits: plain,
                shadows,
                packets,
            })
        }
    };
    for (name, set) in ["point", "area"].iter().zip(&r.shadows) {
        let (ms, cpu, occ) = timed(a.reps, || occluded(&bvh, set));
        f.insert(format!("shadow_{name}_cpu_ms"), cpu);
        f.insert(format!("shadow_{name}_rays"), set.len() as f64);
        f.insert(format!("shadow_{name}_occluded"), occ as f64);
        f.insert(format!("shadow_{name}_ms"), ms);
        f.insert(
            format!("shadow_{name}_mrays"),
            set.len() as f64 / (ms * 1e3),
        );
    }
    for (name, set) in ["point", "area"].iter().zip(&r.packets) {
        let rays: u32 = set.iter().map(|p| p.active.count_ones()).sum();
        let (ms, cpu, occ) = timed(a.reps, || occluded_packets(&bvh, set));
        if occ as f64 != f[&format!("shadow_{name}_occluded")]
            || rays as f64 != f[&format!("shadow_{name}_rays")]
        {
            return Err(format!("packets occlude {occ} of {rays} {name}-light rays").into());
        }
        f.insert(format!("shadow_packet_{name}_cpu_ms"), cpu);
        f.insert(format!("shadow_packet_{name}_ms"), ms);
        f.insert(
            format!("shadow_packet_{name}_mrays"),
            rays as f64 / (ms * 1e3),
        );
    }
    compact(s, &bvh, r, &mut f)?;
    Ok(f)
}
/// The compact form of the same tree (quantized nodes, 4-byte triangle
/// ids reading the geometry): its bytes and its single-ray rates, with
/// the same hits checked.
fn compact(s: &Setup, bvh: &Bvh, r: &Reference, f: &mut Figures) -> Res<()> {
    let (a, g) = (s.a, &s.g);
    let n = g.triangle_count().max(1) as f64;
    let (ms, _, c) = timed(1, || CompactTree::from_wide(&bvh.wide, &bvh.tris));
    f.insert("compact_convert_ms".into(), ms);
    f.insert(
        "compact_node_bytes_per_tri".into(),
        (c.nodes.capacity() * size_of::<QNode>()) as f64 / n,
    );
    f.insert(
        "compact_accel_bytes_per_tri".into(),
        c.heap_bytes() as f64 / n,
    );
    f.insert(
        "compact_at_rest_bytes_per_tri".into(),
        (c.heap_bytes() + g.heap_bytes()) as f64 / n,
    );
    let st = &s.scene.render.settings();
    let film = s.scene.camera.film(st.width, st.height);
    let w = st.width as usize;
    let (ms, _, hits) = timed(a.reps, || {
        (0..r.hits.len())
            .into_par_iter()
            .with_min_len(4096)
            .map(|i| {
                let r = film.ray((i % w) as f32 + 0.5, (i / w) as f32 + 0.5);
                c.closest(g, r.origin, r.dir, film.near(), film.far())
            })
            .collect::<Vec<_>>()
    });
    if !same(&hits, &r.hits) {
        return Err("the compact tree's hits differ".into());
    }
    f.insert(
        "compact_plain_mrays".into(),
        r.hits.len() as f64 / (ms * 1e3),
    );
    for (name, set) in ["point", "area"].iter().zip(&r.shadows) {
        let (ms, _, occ) = timed(a.reps, || {
            set.par_chunks(4096)
                .map(|ch| {
                    ch.iter()
                        .filter(|x| c.any_hit(g, x.o, x.d, 0.0, x.tmax))
                        .count()
                })
                .sum::<usize>()
        });
        if occ as f64 != f[&format!("shadow_{name}_occluded")] {
            return Err(format!("the compact tree occludes {occ} {name}-light rays").into());
        }
        f.insert(
            format!("compact_shadow_{name}_mrays"),
            set.len() as f64 / (ms * 1e3),
        );
    }
    Ok(())
}

/// The ray file for tools/embree-bench (format in its README.md).
fn write_rays(path: &Path, s: &Setup, hits: &[Option<RayHitInfo>], pts: &[HitPoint]) -> Res<()> {
    let st = &s.scene.render.settings();
    let film = s.scene.camera.film(st.width, st.height);
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let mut w = BufWriter::new(std::fs::File::create(path)?);
    let u32s = |w: &mut BufWriter<_>, v: &[u32]| -> std::io::Result<()> {
        v.iter().try_for_each(|x| w.write_all(&x.to_le_bytes()))
    };
    let f32s = |w: &mut BufWriter<_>, v: &[f32]| -> std::io::Result<()> {
        v.iter().try_for_each(|x| w.write_all(&x.to_le_bytes()))
    };
    w.write_all(b"GLNTRAYS")?;
    let g = &s.g;
    u32s(
        &mut w,
        &[
            1,
            g.positions.len() as u32,
            g.triangle_count() as u32,
            st.width,
            st.height,
            pts.len() as u32,
        ],
    )?;
    let o = film.ray(0.5, 0.5).origin;
    f32s(&mut w, &[o.x, o.y, o.z, film.near(), film.far()])?;
    f32s(&mut w, &s.light.to_array())?;
    let ar = &s.area;
    for v in [ar.center, ar.edge_u, ar.edge_v] {
        f32s(&mut w, &v.to_array())?;
    }
    u32s(&mut w, &[ar.samples])?;
    w.write_all(&st.seed.to_le_bytes())?;
    w.write_all(&((1u64 << 32) + ar.index as u64).to_le_bytes())?;
    for p in &g.positions {
        f32s(&mut w, &p.to_array())?;
    }
    for t in &g.triangles {
        u32s(&mut w, t)?;
    }
    for y in 0..st.height {
        for x in 0..st.width {
            let d = film.direction(x as f32 + 0.5, y as f32 + 0.5);
            f32s(&mut w, &d.to_array())?;
        }
    }
    let ids: Vec<u32> = hits.iter().map(|h| h.map_or(u32::MAX, |h| h.tri)).collect();
    u32s(&mut w, &ids)?;
    for h in pts {
        u32s(&mut w, &[h.pixel])?;
        f32s(&mut w, &h.p.to_array())?;
        f32s(&mut w, &h.ng.to_array())?;
    }
    w.flush()?;
    Ok(())
}

/// Runs the Embree harness on the ray file; its "key value" lines.
/// Embree's lines of one `embree-bench` run of `reps` repetitions.
pub fn embree(exe: &Path, a: &Args, reps: usize) -> Res<BTreeMap<String, String>> {
    let out = Command::new(exe)
        .arg(&a.rays)
        .args([
            "--reps",
            &reps.to_string(),
            "--threads",
            &a.threads.to_string(),
        ])
        .output()
        .map_err(|e| format!("{}: {e}", exe.display()))?;
    if !out.status.success() {
        return Err(format!(
            "{} failed: {}",
            exe.display(),
            String::from_utf8_lossy(&out.stderr)
        )
        .into());
    }
    Ok(String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| {
            let (k, v) = l.split_once(' ')?;
            Some((k.to_string(), v.trim().to_string()))
        })
        .collect())
}

pub fn run(a: &Args) -> Res<()> {
    let t0 = Instant::now();
    let scene = load_scene(a)?;
    let g = Geometry::from_scene(&scene);
    eprintln!(
        "{} triangles, {} threads, loaded in {:.0} ms",
        g.triangle_count(),
        a.threads,
        t0.elapsed().as_secs_f64() * 1e3
    );
    if let Some(b) = &a.build_only {
        return build_only(b, &g);
    }
    let light = scene
        .lights
        .iter()
        .find_map(|l| match l.kind {
            LightKind::Point { position } => Some(position),
            _ => None,
        })
        .ok_or("the scene has no point light")?;
    let area = area_light(&a.area_from)?;
    let setup = Setup {
        a,
        scene,
        g,
        area,
        light,
    };
    let mut reference = None;
    let mut cols = Vec::new();
    for b in &a.builders {
        eprintln!("measuring {}", b.name);
        let f = measure(&setup, b, &mut reference)?;
        for (k, v) in &f {
            println!("glint.{}.{k} {v:.4}", b.name);
        }
        cols.push((b.name.clone(), f));
    }
    let r = reference.expect("at least one builder");
    for (name, set) in ["point", "area"].iter().zip(&r.shadows) {
        println!("glint.shadow_{name}_rayset_hash {:016x}", ray_hash(set));
    }
    let embree = match &a.embree {
        Some(exe) => {
            eprintln!("running {}", exe.display());
            let mut e = embree(exe, a, a.reps)?;
            // The must-show rows again, glint and Embree alternately.
            eprintln!("glint and Embree alternately, {} rounds", a.reps);
            let (gf, ef) = super::duel::run(&setup, &a.builders[0], &r, exe, a.reps)?;
            for (k, v) in &gf {
                println!("glint.{}.{k} {v:.4}", a.builders[0].name);
            }
            cols[0].1.extend(gf);
            e.extend(ef);
            for (k, v) in &e {
                println!("embree.{k} {v}");
            }
            Some(e)
        }
        None => None,
    };
    super::table::print(&setup.g, &cols, embree.as_ref(), &r);
    std::io::stdout().flush()?;
    Ok(())
}
