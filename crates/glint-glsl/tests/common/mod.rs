//! Helpers shared by the integration tests.
#![allow(dead_code)]

use glint_glsl::{FragmentBatch, FragmentOutput, LANES, NoHost, Program, Source, Value};
use std::collections::HashMap;

pub fn shader(name: &str) -> Source {
    let path = format!("{}/../../scenes/shaders/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    Source::new(name, text)
}

pub fn compile(vs: &str, fs: &str) -> Program {
    Program::compile(Source::new("t.vert", vs), Source::new("t.frag", fs))
        .unwrap_or_else(|e| panic!("{e}"))
}

pub fn compile_err(vs: &str, fs: &str) -> String {
    match Program::compile(Source::new("t.vert", vs), Source::new("t.frag", fs)) {
        Ok(_) => panic!("expected a compile error"),
        Err(e) => e.to_string(),
    }
}

pub fn uniforms(pairs: &[(&str, Value)]) -> HashMap<String, Value> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect()
}

pub fn v3(x: [f32; 3]) -> Value {
    Value::Vec(x.to_vec())
}

/// A pass-through vertex shader declaring the given varyings (ES 1.00).
pub const PASS_VS: &str = "attribute vec4 p;\nvoid main() { gl_Position = p; }\n";

/// Runs the fragment stage: `varyings[lane]` is that lane's varying
/// components; returns rgba and the discard mask.
pub fn run_frag(
    p: &Program,
    u: &HashMap<String, Value>,
    varyings: &[Vec<f32>],
) -> (Vec<[f32; 4]>, u64) {
    let comps = p.reflection().varying_components;
    let n = varyings.len();
    assert!(n <= LANES);
    let mut v = vec![[0.0f32; LANES]; comps];
    for (l, vals) in varyings.iter().enumerate() {
        for (c, x) in vals.iter().enumerate() {
            v[c][l] = *x;
        }
    }
    let mut fc = [[0.0f32; LANES]; 4];
    for l in 0..LANES {
        fc[0][l] = (l % 8) as f32 + 0.5;
        fc[1][l] = (l / 8) as f32 + 0.5;
        fc[3][l] = 1.0;
    }
    let lanes = if n == LANES {
        u64::MAX
    } else {
        (1u64 << n) - 1
    };
    let batch = FragmentBatch {
        lanes,
        helpers: 0,
        varyings: &v,
        frag_coord: &fc,
        front_facing: u64::MAX,
        quads: true,
    };
    let bound = p.bind(u).unwrap_or_else(|e| panic!("{e}"));
    let mut out = FragmentOutput::default();
    p.run_fragment(&bound, &batch, &mut NoHost, &mut out)
        .unwrap_or_else(|e| panic!("{e}"));
    (
        (0..n)
            .map(|l| {
                [
                    out.color[0][l],
                    out.color[1][l],
                    out.color[2][l],
                    out.color[3][l],
                ]
            })
            .collect(),
        out.discarded,
    )
}

pub fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

/// A GLSL 300 es program whose vertex shader writes float varyings
/// `names` (zero) and whose fragment shader is `fs` (after the header).
pub fn frag_program(names: &[&str], fs: &str) -> Program {
    let decls: String = names.iter().map(|n| format!("out float {n};\n")).collect();
    let writes: String = names.iter().map(|n| format!("{n} = 0.0; ")).collect();
    let vs =
        format!("#version 300 es\nin vec4 p;\n{decls}void main() {{ gl_Position = p; {writes}}}\n");
    let fdecls: String = names.iter().map(|n| format!("in float {n}; ")).collect();
    let fs = format!("#version 300 es\nprecision highp float; {fdecls}out vec4 color;\n{fs}");
    compile(&vs, &fs)
}

/// Runs a one-float-varying fragment program over 64 lanes with
/// `x = lane / 64`, returning the red channel per lane.
pub fn red_per_lane(p: &Program, u: &HashMap<String, Value>) -> (Vec<f32>, u64) {
    let lanes: Vec<Vec<f32>> = (0..LANES).map(|l| vec![l as f32 / 64.0]).collect();
    let (c, d) = run_frag(p, u, &lanes);
    (c.iter().map(|c| c[0]).collect(), d)
}
