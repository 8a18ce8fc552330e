//! The must-show figures measured alternately: each round renders the
//! shaded image once, traces both shadow-packet sets once, then runs
//! Embree once (`embree-bench --reps 1`), so both sides meet the same
//! stretch of a shared host; medians over the rounds.

use super::measure::{Reference, Setup, embree, occluded_packets};
use super::*;
use glint::render::{Engine, render_engine};

/// `rounds` rounds with `b`'s tree: glint's figures (`duel_*`) and
/// Embree's (`duel.*`).
pub fn run(
    s: &Setup,
    b: &Builder,
    r: &Reference,
    exe: &Path,
    rounds: usize,
) -> Res<(Figures, BTreeMap<String, String>)> {
    let (scene, g) = (&s.scene, &s.g);
    let bvh = b.build(g);
    let st = &scene.render.settings();
    let region = Region::full(st.width, st.height);
    let rays = region.pixel_count() as f64;
    let counts = r.packets.each_ref().map(|set| {
        set.iter()
            .map(|p| p.active.count_ones() as f64)
            .sum::<f64>()
    });
    let mut ms: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    for _ in 0..rounds.max(1) {
        let engine = Engine::RayTrace {
            bvh: Some(&bvh),
            traversal: Traversal::default(),
        };
        let out = render_engine(scene, g, st, Some(region), &NoProgress, engine)?;
        ms.entry("render")
            .or_default()
            .push(out.stats.render.as_secs_f64() * 1e3);
        for (name, set) in ["point", "area"].iter().zip(&r.packets) {
            let t = Instant::now();
            std::hint::black_box(occluded_packets(&bvh, set));
            ms.entry(name)
                .or_default()
                .push(t.elapsed().as_secs_f64() * 1e3);
        }
        let e = embree(exe, s.a, 1)?;
        for k in [
            "intersect16_coherent_ms",
            "occluded1_point_ms",
            "occluded1_area_ms",
        ] {
            let v: f64 = e
                .get(k)
                .and_then(|v| v.parse().ok())
                .ok_or(format!("{}: no {k}", exe.display()))?;
            ms.entry(k).or_default().push(v);
        }
    }
    let mut med = |k: &str| median(ms.remove(k).unwrap_or_default());
    let mut f = Figures::new();
    f.insert("duel_render_mrays".into(), rays / (med("render") * 1e3));
    f.insert(
        "duel_shadow_packet_point_mrays".into(),
        counts[0] / (med("point") * 1e3),
    );
    f.insert(
        "duel_shadow_packet_area_mrays".into(),
        counts[1] / (med("area") * 1e3),
    );
    let mut e = BTreeMap::new();
    let mrays = |n: f64, ms: f64| format!("{:.3}", n / (ms * 1e3));
    e.insert(
        "duel.intersect16_coherent_mrays".into(),
        mrays(rays, med("intersect16_coherent_ms")),
    );
    e.insert(
        "duel.occluded1_point_mrays".into(),
        mrays(counts[0], med("occluded1_point_ms")),
    );
    e.insert(
        "duel.occluded1_area_mrays".into(),
        mrays(counts[1], med("occluded1_area_ms")),
    );
    Ok((f, e))
}
