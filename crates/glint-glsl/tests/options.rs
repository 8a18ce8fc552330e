//! The optimized paths give the same bits as the straightforward ones:
//! a corpus of shaders (control flow that defeats variable promotion,
//! uniform expressions inside loops and branches, chains that must not
//! fuse across a store, derivatives, discards, indexing, calls) runs under
//! all 16 combinations of [`Options`], several batches through one reused
//! runner (partial batches, divergent lanes), and must match
//! `Options::straightforward()` bit for bit — colours, discard masks,
//! vertex outputs in both layouts.
#![allow(clippy::needless_range_loop)]

mod common;
use common::*;
use glint_glsl::{
    AttributeData, FragmentBatch, FragmentOutput, LANES, NoHost, Options, Program, Source, Value,
    VertexOutputSoa,
};
use std::collections::HashMap;

fn all_options() -> Vec<Options> {
    (0..16u8)
        .map(|m| Options {
            promote_variables: m & 1 != 0,
            hoist_uniforms: m & 2 != 0,
            fuse: m & 4 != 0,
            wide_kernels: m & 8 != 0,
        })
        .collect()
}

const VS: &str = "#version 300 es\nin vec4 p;\nin vec3 q;\nuniform mat4 uM;\nuniform float k;\nout float x;\nout vec3 n;\n\
                  void main() { vec4 w = uM * vec4(p.xyz, 1.0); gl_Position = w; x = p.x * k + q.y;\n\
                  n = normalize(q + vec3(0.5)) * (uM * uM)[1].xyz; if (p.w > 0.5) { n.x = -n.x; return; } x = x * 2.0; }\n";

/// Fragment bodies (after `in float x; in vec3 n; out vec4 c;` and the
/// uniforms below).
const CASES: &[&str] = &[
    // the lecture's Phong shape
    "void main() { vec3 L = normalize(lp - n * x); vec3 N = normalize(n); float d = max(dot(N, L), 0.0);\n\
     vec3 R = reflect(-L, N); float s = pow(max(dot(R, normalize(-n)), 0.0), sh);\n\
     c = vec4(ka * ia + kd * id * d + ks * is * s, 1.0); }",
    // a variable set before a branch, changed in it, read after
    "void main() { float a = x * 2.0; vec3 v = n; if (x > 0.3) { a = a + 1.0; v.y = a; } else { v = v * a; }\n\
     c = vec4(a, v); }",
    // early return from a function that writes an out parameter and a global
    "float g;\nfloat f(float t, out float o) { o = t * 3.0; if (t > 0.5) { g = 7.0; return 1.0; } g = t; o = o + 1.0; return t * t; }\n\
     void main() { g = 0.5; float o; float r = f(x, o); c = vec4(r, o, g, 1.0); }",
    // a global written by a function called inside a branch
    "vec4 acc;\nvoid put(float v) { acc.x += v; acc.y = v; }\n\
     void main() { acc = vec4(1.0); if (x < 0.6) { put(x); put(2.0 * x); } acc.z = acc.x * acc.y; c = acc; }",
    // loops: carried variables, break, continue, a call with a local inside
    "float h(float t) { float l = t * t; return l + 1.0; }\n\
     void main() { float s = 0.0; float t = x; for (int i = 0; i < 8; i++) { if (i == 2) continue; t = t * 0.5 + h(t);\n\
     if (t > 3.0 + x) break; s += t * float(i); } c = vec4(s, t, 0.0, 1.0); }",
    // discard, then more writes
    "void main() { c = vec4(x); if (x > 0.7) discard; c.y = x * x; if (x < 0.1) { c = vec4(0.25); discard; } c.z = 3.0; }",
    // dynamic indexing after promoted writes; uniform arrays by uniform and varying index
    "void main() { float a[4]; a[0] = x; a[1] = 2.0; a[2] = n.x; a[3] = 4.0; int j = int(x * 4.0); a[j] = a[j] + 10.0;\n\
     float b = a[(j + 1) - (j + 1) / 4 * 4]; c = vec4(b, a[0], w[ni] * 2.0, w[int(x * 3.0)]); }",
    // swaps and parallel-copy patterns
    "void main() { float p = x; float q = n.y; float t = p; p = q; q = t; vec3 v = n; v.xz = v.zx; v.y = p * q;\n\
     c = vec4(p, q, v.x + v.z, v.y); }",
    // uniform-only expressions inside branches and loops (hoisted), inverse of a uniform
    "void main() { float s = 0.0; for (int i = 0; i < ni; i++) { s += ka.x * kd.y + float(i) * x; }\n\
     mat3 mi = inverse(um); vec3 m = mi * n; if (x > 0.5) { m += ks * is; }\n\
     c = vec4(s, m); }",
    // a product whose operand is stored to before the sum reads it
    "void main() { vec3 p = n; float a = p.x * p.y; p.x = 5.0; float b = a + p.x * x; float d = p.x * p.y - x;\n\
     float e = x - p.y * p.z; c = vec4(b, d, e, a); }",
    // switch with fall-through; int and bool arithmetic
    "void main() { int k = int(x * 5.0); float r = 0.0; switch (k) { case 0: r = 1.0; break; case 1: r = 2.0; case 2: r += 10.0; break; default: r = -1.0; }\n\
     bool b = k > 2 && x < 0.9; c = vec4(r, b ? 1.0 : 0.0, float(k / 2), float(k % 3)); }",
    // derivatives of promoted values and fused sums
    "void main() { float f = x * gl_FragCoord.x + n.y * gl_FragCoord.y; vec2 g = vec2(dFdx(f), dFdy(f)); c = vec4(g, fwidth(f * f), dFdxCoarse(f)); }",
    // structs, inout, nested calls
    "struct S { vec3 a; float b; };\nvoid bump(inout S s, float t) { s.a += vec3(t); s.b *= 2.0; }\n\
     S make(float t) { S s; s.a = n * t; s.b = t; bump(s, 0.5); return s; }\n\
     void main() { S s = make(x); if (s.b > 0.4) { bump(s, 1.0); } c = vec4(s.a, s.b); }",
    // while loops with a function that returns from inside a loop
    "float first(float t) { for (int i = 0; i < 10; i++) { if (float(i) * 0.1 > t) { return float(i); } } return -1.0; }\n\
     void main() { float v = x + 0.01; int m = 0; while (v < 4.0) { v = v * 2.0 + 0.1; m++; } c = vec4(first(x), v, float(m), 1.0); }",
];

const UNIFORMS_DECL: &str = "uniform vec3 lp, ka, kd, ks, ia, id, is; uniform float sh; uniform float w[4]; uniform int ni; uniform mat3 um;\n";

fn uniform_values() -> HashMap<String, Value> {
    let mut u = uniforms(&[
        ("lp", v3([2.0, 3.0, 1.0])),
        ("ka", v3([1.0, 0.3, 0.0])),
        ("kd", v3([0.8, 0.4, 0.1])),
        ("ks", v3([0.5, 0.5, 0.5])),
        ("ia", v3([0.2, 0.2, 0.2])),
        ("id", v3([0.6, 0.6, 0.5])),
        ("is", v3([0.9, 0.8, 0.7])),
        ("sh", Value::Float(25.0)),
        ("ni", Value::Int(3)),
        ("k", Value::Float(1.25)),
    ]);
    u.insert(
        "w".into(),
        Value::Array((0..4).map(|i| Value::Float(i as f32 * 1.5 - 1.0)).collect()),
    );
    u.insert(
        "um".into(),
        Value::Mat(vec![
            vec![2.0, 0.5, 0.0],
            vec![0.0, 1.0, 0.25],
            vec![1.0, 0.0, 3.0],
        ]),
    );
    u.insert(
        "uM".into(),
        Value::Mat(
            (0..4)
                .map(|c| {
                    (0..4)
                        .map(|r| if c == r { 1.5 } else { 0.1 * (c + r) as f32 })
                        .collect()
                })
                .collect(),
        ),
    );
    u
}

/// Three batches: full, partial with helpers, and a different spread.
fn batches() -> Vec<(u64, u64, Vec<[f32; LANES]>)> {
    (0..3)
        .map(|b| {
            let mut v = vec![[0.0f32; LANES]; 4];
            for l in 0..LANES {
                let t = (b * LANES + l) as f32;
                v[0][l] = (l as f32 / 64.0 + b as f32 * 0.13) % 1.0;
                v[1][l] = (t * 0.37).sin();
                v[2][l] = (t * 0.11).cos() + 0.2;
                v[3][l] = 0.5 - (t * 0.05).sin();
            }
            let lanes = match b {
                1 => u64::MAX >> 5,
                _ => u64::MAX,
            };
            (lanes, if b == 1 { 0xf0 } else { 0 }, v)
        })
        .collect()
}

fn quad_coords() -> [[f32; LANES]; 4] {
    let mut fc = [[0.0f32; LANES]; 4];
    for q in 0..16 {
        for i in 0..4 {
            fc[0][q * 4 + i] = (q % 4 * 2 + i % 2) as f32 + 0.5;
            fc[1][q * 4 + i] = (q / 4 * 2 + i / 2) as f32 + 0.5;
            fc[3][q * 4 + i] = 1.0;
        }
    }
    fc
}

/// Every batch's colour bits and discard mask, through one runner.
fn run_fragments(p: &Program, u: &HashMap<String, Value>) -> Vec<([[u32; LANES]; 4], u64)> {
    let bound = p.bind(u).unwrap_or_else(|e| panic!("{e}"));
    let mut runner = p.fragment_runner(&bound);
    let fc = quad_coords();
    let r = p.reflection();
    let mut out = Vec::new();
    for (lanes, helpers, v) in batches() {
        // lay the inputs out as the reflection wants (x, then n)
        let mut var = vec![[0.0f32; LANES]; r.varying_components];
        for vy in &r.varyings {
            let src = if vy.name == "x" { 0 } else { 1 };
            for c in 0..vy.ty.components() {
                var[vy.offset + c] = v[src + c];
            }
        }
        let batch = FragmentBatch {
            lanes,
            helpers,
            varyings: &var,
            frag_coord: &fc,
            front_facing: 0x5555_5555_5555_5555,
            quads: true,
        };
        let mut o = FragmentOutput::default();
        runner
            .run_fragment(&batch, &mut NoHost, &mut o)
            .unwrap_or_else(|e| panic!("{e}"));
        // only executing, non-discarded lanes carry defined colours
        let keep = lanes & !o.discarded;
        let bits = o.color.map(|ch| {
            let mut w = ch.map(f32::to_bits);
            for l in 0..LANES {
                if keep >> l & 1 == 0 {
                    w[l] = 0;
                }
            }
            w
        });
        out.push((bits, o.discarded & lanes));
    }
    out
}

/// Vertex outputs of 150 vertices (three batches) in both layouts, as bits.
fn run_vertices(p: &Program, u: &HashMap<String, Value>) -> Vec<u32> {
    let bound = p.bind(u).unwrap_or_else(|e| panic!("{e}"));
    let n = 150;
    let pos: Vec<f32> = (0..n * 4).map(|i| (i as f32 * 0.173).sin()).collect();
    let q: Vec<f32> = (0..n * 3).map(|i| (i as f32 * 0.31).cos()).collect();
    let aos = p.run_vertex(&bound, &[&pos, &q], n).unwrap();
    let qs: Vec<Vec<f32>> = (0..3)
        .map(|c| q.iter().skip(c).step_by(3).copied().collect())
        .collect();
    let qr: Vec<&[f32]> = qs.iter().map(|c| &c[..]).collect();
    let attrs = [
        AttributeData::Strided {
            data: &pos,
            stride: 4,
        },
        AttributeData::Planar(&qr),
    ];
    let mut soa = VertexOutputSoa::new(p.reflection().varying_components, n);
    let (a, b) = soa.as_mut().split_at(70);
    let mut runner = p.vertex_runner(&bound);
    runner.run_vertex_soa(&attrs, 0, a, &mut NoHost).unwrap();
    runner.run_vertex_soa(&attrs, 70, b, &mut NoHost).unwrap();
    let stride = p.reflection().varying_components;
    let mut bits = Vec::new();
    for v in 0..n {
        for c in 0..stride {
            assert_eq!(
                aos.varyings[v * stride + c].to_bits(),
                soa.varyings[c][v].to_bits()
            );
            bits.push(soa.varyings[c][v].to_bits());
        }
        for c in 0..4 {
            assert_eq!(aos.position[v][c].to_bits(), soa.position[c][v].to_bits());
            bits.push(soa.position[c][v].to_bits());
        }
    }
    bits
}

#[test]
fn every_option_combination_gives_the_straightforward_bits() {
    let u = uniform_values();
    for (i, body) in CASES.iter().enumerate() {
        let fs = format!(
            "#version 300 es\nprecision highp float;\nin float x;\nin vec3 n;\nout vec4 c;\n{UNIFORMS_DECL}{body}\n"
        );
        let mut reference = None;
        for opts in std::iter::once(Options::straightforward()).chain(all_options()) {
            let p =
                Program::compile_with(Source::new("t.vert", VS), Source::new("t.frag", &fs), opts)
                    .unwrap_or_else(|e| panic!("case {i}: {e}\n{fs}"));
            let mut u = u.clone();
            u.retain(|k, _| p.reflection().uniform(k).is_some());
            let got = (run_fragments(&p, &u), run_vertices(&p, &u));
            match &reference {
                None => reference = Some(got),
                Some(r) => {
                    for (b, (x, y)) in r.0.iter().zip(&got.0).enumerate() {
                        assert_eq!(x.1, y.1, "case {i} {opts:?} batch {b}: discard masks\n{fs}");
                        for ch in 0..4 {
                            for l in 0..LANES {
                                assert_eq!(
                                    x.0[ch][l],
                                    y.0[ch][l],
                                    "case {i} {opts:?} batch {b} channel {ch} lane {l}\n{fs}\n{}",
                                    p.listing(glint_glsl::Stage::Fragment)
                                );
                            }
                        }
                    }
                    assert!(r.1 == got.1, "case {i} {opts:?}: vertex outputs differ");
                }
            }
        }
    }
}

#[test]
fn the_optimizations_shrink_the_lecture_programs() {
    // what the switches buy, in instructions per batch (a regression guard)
    let p = |o| Program::compile_with(shader("phong.vert"), shader("phong.frag"), o).unwrap();
    let (opt, plain) = (p(Options::default()), p(Options::straightforward()));
    for stage in [glint_glsl::Stage::Vertex, glint_glsl::Stage::Fragment] {
        let (a, pre) = opt.instruction_counts(stage);
        let (b, none) = plain.instruction_counts(stage);
        assert_eq!(none, 0);
        assert!(pre > 0, "{stage:?}: nothing hoisted");
        assert!(a * 4 < b, "{stage:?}: {a} vs {b} instructions per batch");
    }
}

#[test]
fn programs_are_shared_and_runners_sent_between_threads() {
    fn shared<T: Send + Sync>() {}
    fn sent<T: Send>() {}
    shared::<Program>();
    shared::<glint_glsl::Bound>();
    sent::<glint_glsl::Runner<'static>>();
    sent::<glint_glsl::VertexSoaMut<'static>>();
}
