//! Micro-benchmark: the lecture's Phong program on one thread.
//!
//! `cargo run --release -p glint-glsl --example glsl_bench [-- --each]`
//!
//! Prints ns per fragment for the fragment shader over 1M lanes in
//! 64-lane batches, and ns per vertex for the vertex shader over 500k
//! vertices, for the optimized program (`Options::default()`) and the
//! straightforward one (`Options::straightforward()`: one instruction per
//! scalar operation, every variable access a copy, no hoisting, baseline
//! kernels), next to a hand-written scalar Rust Phong on the same inputs.
//! `--each` adds one variant per option turned off. Variants run in
//! interleaved rounds (the machine is shared and noisy); the figure is the
//! median round. Checksums show every variant computes the same bits.

#![allow(clippy::needless_range_loop)]

use glint_glsl::{
    AttributeData, FragmentBatch, FragmentOutput, LANES, NoHost, Options, Program, Source, Stage,
    Value, VertexOutputSoa,
};
use std::collections::HashMap;
use std::hint::black_box;
use std::time::Instant;

const PHONG_VS: &str = include_str!("../../../scenes/shaders/phong.vert");
const PHONG_FS: &str = include_str!("../../../scenes/shaders/phong.frag");
const ROUNDS: usize = 7;
const FRAGMENTS: usize = 1 << 20;
const VERTICES: usize = 500_000;

fn v3(x: [f32; 3]) -> Value {
    Value::Vec(x.to_vec())
}

const IA: [f32; 3] = [0.2; 3];
const IS: [f32; 3] = [0.9, 0.8, 0.7];
const ID: [f32; 3] = [0.6, 0.6, 0.5];
const KA: [f32; 3] = [1.0, 0.3, 0.0];
const KS: [f32; 3] = [0.5; 3];
const KD: [f32; 3] = [0.8, 0.4, 0.1];
const S: f32 = 25.0;

fn uniforms() -> HashMap<String, Value> {
    let mat4 = |s: f32| {
        Value::Mat(
            (0..4)
                .map(|c| {
                    (0..4)
                        .map(|r| match (c, r) {
                            _ if c == r => s,
                            (3, 2) => -5.0,
                            (1, 0) => 0.25,
                            _ => 0.0,
                        })
                        .collect()
                })
                .collect(),
        )
    };
    let mat3 = Value::Mat(
        (0..3)
            .map(|c| (0..3).map(|r| if c == r { 1.0 } else { 0.1 }).collect())
            .collect(),
    );
    [
        ("uMVMMatrix", mat4(1.0)),
        ("uPMMatrix", mat4(1.5)),
        ("uNMatrix", mat3),
        ("uLightSourcePosition", v3([2.0, 3.0, 1.0])),
        ("Ia", v3(IA)),
        ("Is", v3(IS)),
        ("Id", v3(ID)),
        ("Ka", v3(KA)),
        ("Ks", v3(KS)),
        ("Kd", v3(KD)),
        ("s", Value::Float(S)),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect()
}

/// 16 distinct batches of fragment inputs (11 varying components), cycled.
fn fragment_inputs() -> Vec<Vec<[f32; LANES]>> {
    (0..16)
        .map(|b| {
            let mut batch = vec![[0.0f32; LANES]; 11];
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
                for c in 0..11 {
                    batch[c][l] = vals[c];
                }
            }
            batch
        })
        .collect()
}

/// ns/fragment and a checksum of every output bit pattern.
fn run_fragments(
    p: &Program,
    u: &HashMap<String, Value>,
    inputs: &[Vec<[f32; LANES]>],
) -> (f64, u64) {
    let bound = p.bind(u).unwrap();
    let mut runner = p.fragment_runner(&bound);
    let fc = [[0.5f32; LANES]; 4];
    let mut out = FragmentOutput::default();
    let mut sum = 0u64;
    let n = FRAGMENTS / LANES;
    let t = Instant::now();
    for i in 0..n {
        let batch = FragmentBatch {
            lanes: u64::MAX,
            helpers: 0,
            varyings: &inputs[i % inputs.len()],
            frag_coord: &fc,
            front_facing: u64::MAX,
            quads: true,
        };
        runner.run_fragment(&batch, &mut NoHost, &mut out).unwrap();
        sum = sum.wrapping_add(out.color[0][i % LANES].to_bits() as u64);
    }
    (t.elapsed().as_nanos() as f64 / FRAGMENTS as f64, sum)
}

/// The same equation, hand-written scalar Rust over the same inputs.
fn run_scalar(inputs: &[Vec<[f32; LANES]>]) -> (f64, u64) {
    let norm = |v: [f32; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / l, v[1] / l, v[2] / l]
    };
    let dot = |a: [f32; 3], b: [f32; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let mut rgb = [[0.0f32; 3]; LANES];
    let mut sum = 0u64;
    let n = FRAGMENTS / LANES;
    let t = Instant::now();
    for i in 0..n {
        let v = black_box(&inputs[i % inputs.len()]);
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
            let spec = dot(r, vv).max(0.0).powf(S);
            for c in 0..3 {
                rgb[l][c] = KA[c] * IA[c] + KD[c] * ID[c] * dnl + KS[c] * IS[c] * spec;
            }
        }
        sum = sum.wrapping_add(black_box(&rgb)[i % LANES][0].to_bits() as u64);
    }
    (t.elapsed().as_nanos() as f64 / FRAGMENTS as f64, sum)
}

struct Vertices {
    interleaved: [Vec<f32>; 2],
    planar: [Vec<Vec<f32>>; 2],
}

fn vertex_inputs() -> Vertices {
    let pos: Vec<f32> = (0..VERTICES * 3)
        .map(|i| (i as f32 * 0.001).sin())
        .collect();
    let nrm: Vec<f32> = (0..VERTICES * 3)
        .map(|i| (i as f32 * 0.002).cos())
        .collect();
    let planar = |s: &[f32]| -> Vec<Vec<f32>> {
        (0..3)
            .map(|c| s.iter().skip(c).step_by(3).copied().collect())
            .collect()
    };
    Vertices {
        planar: [planar(&pos), planar(&nrm)],
        interleaved: [pos, nrm],
    }
}

fn checksum(values: impl Iterator<Item = f32>) -> u64 {
    values.fold(0u64, |s, x| {
        s.wrapping_mul(31).wrapping_add(x.to_bits() as u64)
    })
}

/// `run_vertex` (vertex after vertex, allocating): ns/vertex, checksum.
fn run_vertex_aos(p: &Program, u: &HashMap<String, Value>, v: &Vertices) -> (f64, u64) {
    let bound = p.bind(u).unwrap();
    let t = Instant::now();
    let out = p
        .vertex_runner(&bound)
        .run_vertex(&[&v.interleaved[0], &v.interleaved[1]], VERTICES)
        .unwrap();
    let ns = t.elapsed().as_nanos() as f64 / VERTICES as f64;
    let stride = p.reflection().varying_components;
    let mut vals = Vec::new();
    for vtx in 0..VERTICES {
        vals.extend_from_slice(&out.varyings[vtx * stride..(vtx + 1) * stride]);
        vals.extend_from_slice(&out.position[vtx]);
    }
    (ns, checksum(vals.into_iter()))
}

/// `run_vertex_soa` (planar in and out, into a reused output).
fn run_vertex_soa(
    p: &Program,
    u: &HashMap<String, Value>,
    v: &Vertices,
    out: &mut VertexOutputSoa,
) -> (f64, u64) {
    let bound = p.bind(u).unwrap();
    let pos: Vec<&[f32]> = v.planar[0].iter().map(|c| &c[..]).collect();
    let nrm: Vec<&[f32]> = v.planar[1].iter().map(|c| &c[..]).collect();
    let attrs = [AttributeData::Planar(&pos), AttributeData::Planar(&nrm)];
    let t = Instant::now();
    p.vertex_runner(&bound)
        .run_vertex_soa(&attrs, 0, out.as_mut(), &mut NoHost)
        .unwrap();
    let ns = t.elapsed().as_nanos() as f64 / VERTICES as f64;
    let mut vals = Vec::new();
    for vtx in 0..VERTICES {
        vals.extend(out.varyings.iter().map(|c| c[vtx]));
        vals.extend(out.position.iter().map(|c| c[vtx]));
    }
    (ns, checksum(vals.into_iter()))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let each = std::env::args().any(|a| a == "--each");
    let mut variants: Vec<(&str, Options)> = vec![
        ("optimized", Options::default()),
        ("straightforward", Options::straightforward()),
    ];
    if each {
        let d = Options::default();
        variants.extend([
            (
                "no promote_variables",
                Options {
                    promote_variables: false,
                    ..d
                },
            ),
            (
                "no hoist_uniforms",
                Options {
                    hoist_uniforms: false,
                    ..d
                },
            ),
            ("no fuse", Options { fuse: false, ..d }),
            (
                "no wide_kernels",
                Options {
                    wide_kernels: false,
                    ..d
                },
            ),
        ]);
    }
    let programs: Vec<Program> = variants
        .iter()
        .map(|(_, o)| {
            Program::compile_with(
                Source::new("phong.vert", PHONG_VS),
                Source::new("phong.frag", PHONG_FS),
                *o,
            )
            .unwrap_or_else(|e| panic!("{e}"))
        })
        .collect();
    let u = uniforms();
    let frag_in = fragment_inputs();
    let vtx_in = vertex_inputs();
    let comps = programs[0].reflection().varying_components;
    let mut soa_out = VertexOutputSoa::new(comps, VERTICES);
    let nv = variants.len();
    let (mut frag, mut scalar) = (vec![Vec::new(); nv], Vec::new());
    let (mut soa, mut aos) = (vec![Vec::new(); nv], vec![Vec::new(); nv]);
    let (mut frag_ck, mut soa_ck, mut aos_ck) = (vec![0; nv], vec![0; nv], vec![0; nv]);
    let mut scalar_ck = 0;
    for _ in 0..ROUNDS {
        for (i, p) in programs.iter().enumerate() {
            let (ns, ck) = run_fragments(p, &u, &frag_in);
            frag[i].push(ns);
            frag_ck[i] = ck;
            let (ns, ck) = run_vertex_soa(p, &u, &vtx_in, &mut soa_out);
            soa[i].push(ns);
            soa_ck[i] = ck;
            let (ns, ck) = run_vertex_aos(p, &u, &vtx_in);
            aos[i].push(ns);
            aos_ck[i] = ck;
        }
        let (ns, ck) = run_scalar(&frag_in);
        scalar.push(ns);
        scalar_ck = ck;
    }
    let kernels = programs[0].kernel_set();
    println!(
        "glint-glsl, the lecture's Phong program, 1 thread, median of {ROUNDS} interleaved rounds \
         (kernels: {kernels} when wide_kernels is on)"
    );
    println!("phong.frag, {FRAGMENTS} fragments in {LANES}-lane batches:");
    let scalar_ns = median(scalar);
    for (i, (name, _)) in variants.iter().enumerate() {
        let (per_batch, prologue) = programs[i].instruction_counts(Stage::Fragment);
        let ns = median(std::mem::take(&mut frag[i]));
        println!(
            "  {name:<22} {ns:7.2} ns/fragment  ({:.2}x scalar; {per_batch} instructions per batch + {prologue} per bind; checksum {:016x})",
            ns / scalar_ns,
            frag_ck[i]
        );
    }
    println!(
        "  {:<22} {scalar_ns:7.2} ns/fragment  (checksum {scalar_ck:016x})",
        "hand-written scalar"
    );
    println!("phong.vert, {VERTICES} vertices:");
    for (i, (name, _)) in variants.iter().enumerate() {
        let (per_batch, prologue) = programs[i].instruction_counts(Stage::Vertex);
        println!(
            "  {name:<22} run_vertex_soa {:7.2} ns/vertex (checksum {:016x}), run_vertex {:7.2} ns/vertex (checksum {:016x}); {per_batch} instructions per batch + {prologue} per bind",
            median(std::mem::take(&mut soa[i])),
            soa_ck[i],
            median(std::mem::take(&mut aos[i])),
            aos_ck[i],
        );
    }
}
