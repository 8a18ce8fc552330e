//! Control flow with divergent lanes, against a per-lane Rust reference.
//! Every test runs 64 lanes with `x = lane / 64`.
#![allow(
    clippy::needless_range_loop,
    clippy::type_complexity,
    invalid_from_utf8
)]

mod common;
use common::*;
use glint_glsl::Value;
use std::collections::HashMap;

fn check(fs: &str, u: &HashMap<String, Value>, reference: impl Fn(f32) -> f32) {
    let p = frag_program(&["x"], fs);
    let (got, _) = red_per_lane(&p, u);
    for (l, g) in got.iter().enumerate() {
        let x = l as f32 / 64.0;
        let w = reference(x);
        assert!(
            g == &w || close(*g, w, 1e-6),
            "lane {l} (x = {x}): got {g}, want {w}\n{fs}"
        );
    }
}

fn none() -> HashMap<String, Value> {
    HashMap::new()
}

#[test]
fn if_else_chains_diverge() {
    let fs = "void main() { float r; if (x > 0.5) { r = x * 2.0; } else if (x > 0.25) { r = -x; } else { r = 7.0; } color = vec4(r); }";
    check(fs, &none(), |x| {
        if x > 0.5 {
            x * 2.0
        } else if x > 0.25 {
            -x
        } else {
            7.0
        }
    });
    let fs = "void main() { float r = 1.0; if (x < 0.5) r = 2.0; color = vec4(r, 0, 0, 1); }";
    check(fs, &none(), |x| if x < 0.5 { 2.0 } else { 1.0 });
}

#[test]
fn for_loop_with_break_and_continue() {
    let fs = "void main() { float s = 0.0; for (int i = 0; i < 20; i++) { if (i % 2 == 1) continue; if (float(i) > x * 30.0) break; s += float(i); } color = vec4(s); }";
    check(fs, &none(), |x| {
        let mut s = 0.0f32;
        for i in 0..20 {
            if i % 2 == 1 {
                continue;
            }
            if i as f32 > x * 30.0 {
                break;
            }
            s += i as f32;
        }
        s
    });
}

#[test]
fn while_and_do_while() {
    let fs = "void main() { float v = x + 0.01; int n = 0; while (v < 10.0) { v = v * 2.0 + 0.1; n++; } color = vec4(float(n) + v * 0.001); }";
    check(fs, &none(), |x| {
        let (mut v, mut n) = (x + 0.01, 0);
        while v < 10.0 {
            v = v * 2.0 + 0.1;
            n += 1;
        }
        n as f32 + v * 0.001
    });
    let fs = "void main() { int k = 0; float v = x; do { v += 0.3; k++; } while (v < 1.0); color = vec4(float(k)); }";
    check(fs, &none(), |x| {
        let (mut k, mut v) = (0, x);
        loop {
            v += 0.3;
            k += 1;
            if v >= 1.0 {
                break;
            }
        }
        k as f32
    });
}

#[test]
fn nested_loops_break_the_inner_one() {
    let fs = "void main() { float s = 0.0; for (int i = 0; i < 5; i++) { for (int j = 0; j < 5; j++) { if (float(j) > x * 8.0) break; s += float(i * 10 + j); } } color = vec4(s); }";
    check(fs, &none(), |x| {
        let mut s = 0.0f32;
        for i in 0..5 {
            for j in 0..5 {
                if j as f32 > x * 8.0 {
                    break;
                }
                s += (i * 10 + j) as f32;
            }
        }
        s
    });
}

#[test]
fn early_return_and_discard() {
    let fs = "void main() { color = vec4(5.0); if (x < 0.3) { color = vec4(1.0); return; } color = vec4(2.0); }";
    check(fs, &none(), |x| if x < 0.3 { 1.0 } else { 2.0 });
    let p = frag_program(
        &["x"],
        "void main() { if (x > 0.75) discard; color = vec4(x); }",
    );
    let (got, discarded) = red_per_lane(&p, &none());
    for l in 0..64 {
        let x = l as f32 / 64.0;
        assert_eq!(discarded >> l & 1 == 1, x > 0.75, "lane {l}");
        if x <= 0.75 {
            assert_eq!(got[l], x);
        }
    }
    assert!(p.reflection().features.discard);
}

#[test]
fn functions_with_in_out_inout_and_early_return() {
    let fs = "void f(in float a, out float b, inout float c) { b = a * 2.0; c += a; a = 100.0; }\n\
              float g(float v) { for (int i = 0; i < 10; i++) { if (float(i) * 0.1 > v) return float(i); } return -1.0; }\n\
              void main() { float a = x, b = 0.0, c = 1.0; f(a, b, c); color = vec4(a + b * 10.0 + c * 100.0 + g(x) * 1000.0); }";
    check(fs, &none(), |x| {
        let (a, b, c) = (x, x * 2.0, 1.0 + x);
        let g = (0..10)
            .find(|&i| i as f32 * 0.1 > x)
            .map_or(-1.0, |i| i as f32);
        a + b * 10.0 + c * 100.0 + g * 1000.0
    });
}

#[test]
fn arrays_of_lights_in_a_loop_and_structs() {
    let fs = "uniform vec3 lp[4]; uniform float w[4]; uniform int n;\n\
              struct L { vec3 c; float k; }; uniform L lights[2];\n\
              void main() { vec3 acc = vec3(0.0); for (int i = 0; i < n; i++) { acc += w[i] * lp[i] * x; }\n\
              L loc = lights[int(x * 2.0)]; loc.k *= 2.0; float arr[3]; arr[0] = 1.0; arr[1] = 2.0; arr[2] = 3.0; int j = int(x * 3.0);\n\
              color = vec4(acc.x + acc.y * 10.0 + acc.z * 100.0, loc.c.y + loc.k, arr[j], 1.0); }";
    let lp = Value::Array(vec![
        v3([1.0, 2.0, 3.0]),
        v3([0.5, 0.25, 0.125]),
        v3([9.0, 9.0, 9.0]),
        v3([-1.0, 0.0, 1.0]),
    ]);
    let w = Value::Array(vec![
        Value::Float(1.0),
        Value::Float(2.0),
        Value::Float(4.0),
        Value::Float(8.0),
    ]);
    let light = |c: [f32; 3], k: f32| {
        Value::Struct(vec![("c".into(), v3(c)), ("k".into(), Value::Float(k))])
    };
    let lights = Value::Array(vec![
        light([0.0, 1.0, 0.0], 0.5),
        light([0.0, 3.0, 0.0], 1.5),
    ]);
    let u = uniforms(&[
        ("lp", lp),
        ("w", w),
        ("n", Value::Int(2)),
        ("lights", lights),
    ]);
    let p = frag_program(&["x"], fs);
    let lanes: Vec<Vec<f32>> = (0..64).map(|l| vec![l as f32 / 64.0]).collect();
    let (col, _) = run_frag(&p, &u, &lanes);
    for (l, c) in col.iter().enumerate() {
        let x = l as f32 / 64.0;
        let lpv = [[1.0f32, 2.0, 3.0], [0.5, 0.25, 0.125]];
        let wv = [1.0f32, 2.0];
        let mut acc = [0.0f32; 3];
        for i in 0..2 {
            for k in 0..3 {
                acc[k] += wv[i] * lpv[i][k] * x;
            }
        }
        let want0 = acc[0] + acc[1] * 10.0 + acc[2] * 100.0;
        assert!(close(c[0], want0, 1e-6), "lane {l}: {} vs {want0}", c[0]);
        let (cy, k) = if (x * 2.0) as i32 == 0 {
            (1.0, 0.5)
        } else {
            (3.0, 1.5)
        };
        assert_eq!(c[1], cy + k * 2.0, "lane {l}");
        assert_eq!(c[2], [1.0, 2.0, 3.0][(x * 3.0) as usize], "lane {l}");
    }
}

#[test]
fn switch_with_fallthrough_and_default() {
    let fs = "void main() { int k = int(x * 5.0); float r = 0.0; switch (k) { case 0: r = 1.0; break; case 1: r = 2.0; case 2: r += 10.0; break; default: r = -1.0; } color = vec4(r); }";
    check(fs, &none(), |x| match (x * 5.0) as i32 {
        0 => 1.0,
        1 => 12.0,
        2 => 10.0,
        _ => -1.0,
    });
}

#[test]
fn int_bool_and_ternary_semantics() {
    let fs = "void main() { int a = int(x * 64.0) - 32; int q = a / 5; int r = a % 5; bool b = (a > 3) && !(a == 10); bvec2 bv = bvec2(b, a < 0);\n\
              uint u = uint(a + 40) * 3u; float t = b ? 1.5 : -2.5; color = vec4(float(q) * 100.0 + float(r) + t * 1000.0 + (any(bv) ? 0.25 : 0.0) + float(u) * 10000.0); }";
    check(fs, &none(), |x| {
        let a = (x * 64.0) as i32 - 32;
        let b = a > 3 && a != 10;
        let bv = [b, a < 0];
        let u = ((a + 40) as u32) * 3;
        let t = if b { 1.5 } else { -2.5 };
        (a / 5) as f32 * 100.0
            + (a % 5) as f32
            + t * 1000.0
            + if bv.iter().any(|&v| v) { 0.25 } else { 0.0 }
            + u as f32 * 10000.0
    });
}

#[test]
fn matrices() {
    let fs = "uniform mat3 m; uniform mat2 m2; void main() { mat3 mi = inverse(m); vec3 v = vec3(x, 1.0, 2.0); vec3 a = m * v; vec3 b = v * m; mat3 mm = m * transpose(m);\n\
              vec3 back = mi * a; color = vec4(back.x, determinant(m) + determinant(m2), dot(b, vec3(1.0, 10.0, 100.0)) + mm[1][2] * 1000.0, 1.0); }";
    let m = [[2.0f32, 0.5, 0.0], [0.0, 1.0, 0.25], [1.0, 0.0, 3.0]]; // columns
    let u = uniforms(&[
        ("m", Value::Mat(m.iter().map(|c| c.to_vec()).collect())),
        ("m2", Value::Mat(vec![vec![1.0, 2.0], vec![3.0, 4.0]])),
    ]);
    let p = frag_program(&["x"], fs);
    let lanes: Vec<Vec<f32>> = (0..64).map(|l| vec![l as f32 / 64.0]).collect();
    let (col, _) = run_frag(&p, &u, &lanes);
    let det = m[0][0] * (m[1][1] * m[2][2] - m[2][1] * m[1][2])
        - m[1][0] * (m[0][1] * m[2][2] - m[2][1] * m[0][2])
        + m[2][0] * (m[0][1] * m[1][2] - m[1][1] * m[0][2]);
    for (l, c) in col.iter().enumerate() {
        let x = l as f32 / 64.0;
        assert!(
            close(c[0], x, 1e-5),
            "inverse round trip lane {l}: {}",
            c[0]
        );
        assert!(close(c[1], det + (1.0 * 4.0 - 3.0 * 2.0), 1e-6));
        let v = [x, 1.0, 2.0];
        let b: Vec<f32> = (0..3)
            .map(|col| v[0] * m[col][0] + v[1] * m[col][1] + v[2] * m[col][2])
            .collect();
        // (m mᵀ)[1][2] = Σ_k m[k][2] m[k][1]
        let mm12: f32 = (0..3).map(|k| m[k][2] * m[k][1]).sum();
        let want = b[0] + b[1] * 10.0 + b[2] * 100.0 + mm12 * 1000.0;
        assert!(close(c[2], want, 1e-6), "lane {l}: {} vs {want}", c[2]);
    }
}
