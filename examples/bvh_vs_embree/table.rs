//! The side-by-side table: one column per glint builder, Embree's, and
//! the first builder against Embree.

use std::collections::BTreeMap;

use super::*;

/// Embree's figure for a row, from its lines and the triangle count.
type EmbreeFigure = fn(&BTreeMap<String, String>, f64) -> Option<f64>;

/// A table row: label, glint figure, Embree figure (computed from its
/// lines), and whether lower is better.
struct Row {
    label: &'static str,
    glint: &'static str,
    embree: Option<EmbreeFigure>,
    lower_is_better: bool,
}

fn num(e: &BTreeMap<String, String>, k: &str) -> Option<f64> {
    e.get(k)?.parse().ok()
}

fn rows() -> Vec<Row> {
    let r = |label, glint, embree, lower_is_better| Row {
        label,
        glint,
        embree,
        lower_is_better,
    };
    vec![
        r(
            "build ms (Embree: MEDIUM)",
            "build_ms",
            Some(|e, _| num(e, "build_ms.medium")),
            true,
        ),
        r(
            "  Embree LOW build ms",
            "-",
            Some(|e, _| num(e, "build_ms.low")),
            true,
        ),
        r(
            "  Embree HIGH build ms",
            "-",
            Some(|e, _| num(e, "build_ms.high")),
            true,
        ),
        r("SAH cost (C_node 1, C_tri 1)", "sah", None, true),
        r("wide nodes", "nodes", None, true),
        r("leaves", "leaves", None, true),
        r("triangles per leaf", "tris_per_leaf", None, true),
        r("children per node", "mean_children", None, false),
        r("depth (wide levels)", "depth", None, true),
        r("build work per triangle", "work_per_tri", None, true),
        r(
            "B/tri at rest: tree + tri table",
            "accel_bytes_per_tri",
            Some(|e, n| Some(num(e, "bvh_bytes.medium")? / n)),
            true,
        ),
        r("  of which nodes", "node_bytes_per_tri", None, true),
        r(
            "  of which triangle table",
            "tri_table_bytes_per_tri",
            None,
            true,
        ),
        r(
            "B/tri at rest: + world geometry",
            "at_rest_bytes_per_tri",
            None,
            true,
        ),
        r(
            "B/tri build scratch peak",
            "build_scratch_peak_bytes_per_tri",
            Some(|e, n| Some(num(e, "build_peak_bytes.medium")? / n)),
            true,
        ),
        r(
            "B/tri heap peak, all live",
            "heap_peak_all_live_bytes_per_tri",
            None,
            true,
        ),
        r(
            "primary single rays Mrays/s (rtcIntersect1)",
            "plain_mrays",
            Some(|e, _| num(e, "intersect1_mrays")),
            false,
        ),
        r(
            "primary packets Mrays/s (rtcIntersect16 coh.)",
            "packet_mrays",
            Some(|e, _| num(e, "intersect16_coherent_mrays")),
            false,
        ),
        r("render ms, shaded, packets", "render_ms", None, true),
        r(
            "render Mrays/s, shaded (Embree: Intersect16, trace only)",
            "render_mrays",
            Some(|e, _| num(e, "intersect16_coherent_mrays")),
            false,
        ),
        r(
            "  alternately: render Mrays/s vs Intersect16",
            "duel_render_mrays",
            Some(|e, _| num(e, "duel.intersect16_coherent_mrays")),
            false,
        ),
        r(
            "  alternately: shadow packets, point, vs Occluded1",
            "duel_shadow_packet_point_mrays",
            Some(|e, _| num(e, "duel.occluded1_point_mrays")),
            false,
        ),
        r(
            "  alternately: shadow packets, area 16, vs Occluded1",
            "duel_shadow_packet_area_mrays",
            Some(|e, _| num(e, "duel.occluded1_area_mrays")),
            false,
        ),
        r(
            "time to image ms (Embree: build + Intersect1)",
            "time_to_image_ms",
            Some(|e, _| Some(num(e, "build_ms.medium")? + num(e, "intersect1_ms")?)),
            true,
        ),
        r(
            "shadow rays, point light, Mrays/s",
            "shadow_point_mrays",
            Some(|e, _| num(e, "occluded1_point_mrays")),
            false,
        ),
        r(
            "shadow rays, area light 16, Mrays/s",
            "shadow_area_mrays",
            Some(|e, _| num(e, "occluded1_area_mrays")),
            false,
        ),
        r(
            "shadow packets, point light, Mrays/s",
            "shadow_packet_point_mrays",
            Some(|e, _| num(e, "occluded1_point_mrays")),
            false,
        ),
        r(
            "shadow packets, area light 16, Mrays/s",
            "shadow_packet_area_mrays",
            Some(|e, _| num(e, "occluded1_area_mrays")),
            false,
        ),
        r(
            "  point-light rays occluded",
            "shadow_point_occluded",
            Some(|e, _| num(e, "occluded1_point_occluded")),
            false,
        ),
        r(
            "  area-light rays occluded",
            "shadow_area_occluded",
            Some(|e, _| num(e, "occluded1_area_occluded")),
            false,
        ),
        r(
            "primary hits",
            "primary_hits",
            Some(|e, _| num(e, "primary_hits")),
            false,
        ),
    ]
}

fn fmt(v: Option<f64>) -> String {
    match v {
        None => "-".into(),
        Some(v) if v.abs() >= 1e5 => format!("{v:.0}"),
        Some(v) if v.abs() >= 100.0 => format!("{v:.1}"),
        Some(v) => format!("{v:.3}"),
    }
}

/// Prints the table.
pub fn print(
    g: &Geometry,
    cols: &[(String, Figures)],
    embree: Option<&BTreeMap<String, String>>,
    r: &measure::Reference,
) {
    let n = g.triangle_count() as f64;
    let wl = 46;
    let wc = cols.iter().map(|c| c.0.len()).max().unwrap_or(8).max(10) + 2;
    print!("\n{:<wl$}", format!("{} triangles", g.triangle_count()));
    for (name, _) in cols {
        print!("{name:>wc$}");
    }
    if embree.is_some() {
        print!("{:>12}{:>16}", "Embree 3", "glint/Embree");
    }
    println!();
    for row in rows() {
        print!("{:<wl$}", row.label);
        let mut first = None;
        for (i, (_, f)) in cols.iter().enumerate() {
            let v = f.get(row.glint).copied();
            if i == 0 {
                first = v;
            }
            print!("{:>wc$}", fmt(v));
        }
        if let Some(e) = embree {
            let ev = row.embree.and_then(|f| f(e, n));
            print!("{:>12}", fmt(ev));
            match (first, ev) {
                (Some(gv), Some(ev)) if ev != 0.0 => {
                    let better = if row.lower_is_better {
                        gv <= ev
                    } else {
                        gv >= ev
                    };
                    print!("{:>13.3} {}", gv / ev, if better { "ok" } else { "  " });
                }
                _ => print!("{:>16}", ""),
            }
        }
        println!();
    }
    if let Some(e) = embree {
        println!();
        println!(
            "primary: Embree hits the same triangle as glint at {} of {} pixels",
            e.get("primary_same_triangle_as_glint").map_or("?", |s| s),
            e.get("primary_rays").map_or("?", |s| s)
        );
        for (name, set) in ["point", "area"].iter().zip(&r.shadows) {
            let ours = format!("{:016x}", ray_hash(set));
            let theirs = e
                .get(&format!("occluded1_{name}_rayset_hash"))
                .map_or("?", |s| s);
            println!(
                "{name}-light shadow rays: {} rays, bits hash glint {ours}, Embree {theirs}: {}",
                set.len(),
                if ours == theirs {
                    "the same rays"
                } else {
                    "DIFFERENT RAYS"
                }
            );
        }
        println!(
            "Embree threads: config threads={}, at most {} OS threads, CPU/wall: build {}, Intersect1 {}, Occluded1 area {}",
            e.get("threads").map_or("?", |s| s),
            e.get("max_os_threads").map_or("?", |s| s),
            e.get("cpu_per_wall.build").map_or("?", |s| s),
            e.get("cpu_per_wall.intersect1").map_or("?", |s| s),
            e.get("cpu_per_wall.occluded1_area").map_or("?", |s| s),
        );
    }
}
