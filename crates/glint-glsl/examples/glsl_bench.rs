//! Micro-benchmark: the lecture's Phong program on one thread.
//!
//! `cargo run --release -p glint-glsl --bin glsl_bench`
//! Prints ns per fragment for the fragment shader over 1M lanes in
//! 64-lane batches, next to a hand-written scalar Rust Phong on the same
//! inputs (same run), and ns per vertex for the vertex shader over 500k
//! vertices.

#![allow(clippy::needless_range_loop)]

use glint_glsl::{FragmentBatch, FragmentOutput, LANES, NoHost, Program, Source, Value};
use std::collections::HashMap;
use std::hint::black_box;
use std::time::Instant;

const PHONG_VS: &str = include_str!("../../../scenes/shaders/phong.vert");
const PHONG_FS: &str = include_str!("../../../scenes/shaders/phong.frag");

fn v3(x: [f32; 3]) -> Value {
    Value::Vec(x.to_vec())
}

fn main() {
    let p = Program::compile(
        Source::new("phong.vert", PHONG_VS),
        Source::new("phong.frag", PHONG_FS),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mat4 = |s: f32| {
        Value::Mat(
            (0..4)
                .map(|c| {
                    (0..4)
                        .map(|r| {
                            if c == r {
                                s
                            } else if c == 3 && r == 2 {
                                -5.0
                            } else {
                                0.0
                            }
                        })
                        .collect()
                })
                .collect(),
        )
    };
    let mat3 = Value::Mat(
        (0..3)
            .map(|c| (0..3).map(|r| if c == r { 1.0 } else { 0.0 }).collect())
            .collect(),
    );
    let (ia, is, id, ka, ks, kd, s) = (
        [0.2f32; 3],
        [0.9f32, 0.8, 0.7],
        [0.6f32, 0.6, 0.5],
        [1.0f32, 0.3, 0.0],
        [0.5f32; 3],
        [0.8f32, 0.4, 0.1],
        25.0f32,
    );
    let u: HashMap<String, Value> = [
        ("uMVMMatrix", mat4(1.0)),
        ("uPMMatrix", mat4(1.5)),
        ("uNMatrix", mat3),
        ("uLightSourcePosition", v3([2.0, 3.0, 1.0])),
        ("Ia", v3(ia)),
        ("Is", v3(is)),
        ("Id", v3(id)),
        ("Ka", v3(ka)),
        ("Ks", v3(ks)),
        ("Kd", v3(kd)),
        ("s", Value::Float(s)),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    let bound = p.bind(&u).unwrap();

    // 16 distinct batches of inputs, cycled: 11 varying components per lane
    let pools = 16;
    let comps = p.reflection().varying_components;
    let mut batches = vec![vec![[0.0f32; LANES]; comps]; pools];
    for (b, batch) in batches.iter_mut().enumerate() {
        for l in 0..LANES {
            let t = (b * LANES + l) as f32 * 0.013;
            let vals = [
                t.sin(),
                t.cos(),
                1.0,
                0.1 * t.cos(),
                0.2 * t.sin(),
                -3.0,
                1.0,
                2.0,
                3.0,
                -4.0,
                1.0,
            ];
            for c in 0..comps {
                batch[c][l] = vals[c];
            }
        }
    }
    let fc = [[0.5f32; LANES]; 4];
    let mut out = FragmentOutput::default();
    let mut runner = p.fragment_runner(&bound);
    let n_batches = (1 << 20) / LANES;
    let mut sum = 0.0f32;
    let t0 = Instant::now();
    for i in 0..n_batches {
        let v = &batches[i % pools];
        let batch = FragmentBatch {
            lanes: u64::MAX,
            helpers: 0,
            varyings: v,
            frag_coord: &fc,
            front_facing: u64::MAX,
            quads: true,
        };
        runner.run_fragment(&batch, &mut NoHost, &mut out).unwrap();
        sum += out.color[0][i % LANES];
    }
    let shader_ns = t0.elapsed().as_nanos() as f64 / (n_batches * LANES) as f64;

    // the same equation, hand-written scalar Rust over the same inputs
    let norm = |v: [f32; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / l, v[1] / l, v[2] / l]
    };
    let dot = |a: [f32; 3], b: [f32; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let mut rgb = [[0.0f32; 3]; LANES];
    let mut sum2 = 0.0f32;
    let t1 = Instant::now();
    for i in 0..n_batches {
        let v = black_box(&batches[i % pools]);
        for l in 0..LANES {
            let n = norm([v[0][l], v[1][l], v[2][l]]);
            let pe = [v[3][l], v[4][l], v[5][l]];
            let le = [v[7][l], v[8][l], v[9][l]];
            let lv = norm([le[0] - pe[0], le[1] - pe[1], le[2] - pe[2]]);
            let dnl = dot(n, lv).max(0.0);
            let vv = norm([-pe[0], -pe[1], -pe[2]]);
            let nl = [-lv[0], -lv[1], -lv[2]];
            let t = 2.0 * dot(n, nl);
            let r = [nl[0] - t * n[0], nl[1] - t * n[1], nl[2] - t * n[2]];
            let spec = dot(r, vv).max(0.0).powf(s);
            for c in 0..3 {
                rgb[l][c] = ka[c] * ia[c] + kd[c] * id[c] * dnl + ks[c] * is[c] * spec;
            }
        }
        sum2 += black_box(&rgb)[i % LANES][0];
    }
    let scalar_ns = t1.elapsed().as_nanos() as f64 / (n_batches * LANES) as f64;
    println!(
        "phong.frag, {} fragments in {LANES}-lane batches, 1 thread:",
        n_batches * LANES
    );
    println!("  glint-glsl executor   {shader_ns:7.2} ns/fragment");
    println!(
        "  hand-written scalar   {scalar_ns:7.2} ns/fragment   (ratio {:.2}x; checksums {sum:.3} / {sum2:.3})",
        shader_ns / scalar_ns
    );

    // vertex shader over 500k vertices
    let nv = 500_000;
    let pos: Vec<f32> = (0..nv * 3).map(|i| (i as f32 * 0.001).sin()).collect();
    let nrm: Vec<f32> = (0..nv * 3).map(|i| (i as f32 * 0.002).cos()).collect();
    let t2 = Instant::now();
    let vo = p
        .vertex_runner(&bound)
        .run_vertex(&[&pos, &nrm], nv)
        .unwrap();
    let vertex_ns = t2.elapsed().as_nanos() as f64 / nv as f64;
    println!(
        "phong.vert, {nv} vertices: {vertex_ns:7.2} ns/vertex (checksum {:.3})",
        vo.varyings[7]
    );
}
