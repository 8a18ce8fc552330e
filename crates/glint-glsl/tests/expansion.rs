//! Sources that naga's front end would take minutes, gigabytes or the whole
//! stack over once its preprocessor has expanded them are refused first,
//! in one line at the user's position; ordinary macros still expand (their
//! values checked by running the program).
#![allow(clippy::needless_range_loop)]

mod common;
use common::*;
use std::time::Instant;

const FS_OK: &str = "void main() { gl_FragColor = vec4(1.0); }";

/// A vertex shader whose `main` computes `expr` into gl_Position.x.
fn vs_with(defines: &str, expr: &str) -> String {
    format!(
        "attribute vec4 p;\n{defines}void main() {{\n  float a = {expr};\n  gl_Position = vec4(a, p.yzw);\n}}\n"
    )
}

/// Compiles, asserting it is refused quickly with `needle` in one line.
fn refused(vs: &str, needle: &str) -> String {
    let t = Instant::now();
    let e = compile_err(vs, FS_OK);
    let took = t.elapsed();
    assert!(!e.contains('\n'), "one line: {e}");
    assert!(e.contains(needle), "{e}");
    // not a timing assertion on speed, a guard against the minutes naga
    // takes: the refusal comes before naga parses
    assert!(took.as_secs() < 30, "{took:?}");
    e
}

#[test]
fn a_function_too_long_for_nagas_front_end_is_refused_where_it_starts() {
    let sum = vec!["1.0"; 200_000].join("+");
    let e = refused(
        &vs_with("", &sum),
        "longer than 16384 tokens after macro expansion",
    );
    assert!(e.starts_with("t.vert:2:1: "), "{e}");
    // the same additions in functions of 4000 tokens each compile
    let part = vec!["1.0"; 2_000].join("+");
    let fns: String = (0..4)
        .map(|i| format!("float f{i}() {{ return {part}; }}\n"))
        .collect();
    compile(&vs_with(&fns, "f0() + f1() + f2() + f3()"), FS_OK);
}

#[test]
fn macro_bombs_are_refused_before_naga_expands_them() {
    // 2^30 tokens through thirty object-like macros
    let mut d = String::new();
    for i in 0..30 {
        d += &format!("#define M{i} (M{} + M{})\n", i + 1, i + 1);
    }
    d += "#define M30 1.0\n";
    let e = refused(&vs_with(&d, "M0"), "after macro expansion");
    assert!(e.starts_with("t.vert:33:1: "), "{e}");
    // the same through a function-like macro nested in its own arguments
    let d = format!("#define F(x) {}\n", vec!["x"; 16].join(" + "));
    let nested = format!("{}1.0{}", "F(".repeat(12), ")".repeat(12));
    refused(&vs_with(&d, &nested), "longer than 16384 tokens");
    // and through parameters used in a macro's body
    let d = "#define G(x) (x + x + x + x)\n#define H(x) G(G(G(G(x))))\n#define K(x) H(H(H(x)))\n";
    refused(&vs_with(d, "K(1.0)"), "longer than 16384 tokens");
    // an #if condition is expanded too
    let mut d = String::new();
    for i in 0..30 {
        d += &format!("#define C{i} (C{} + C{})\n", i + 1, i + 1);
    }
    d += "#define C30 1\n#if C0 > 0\n#endif\n";
    refused(&vs_with(&d, "1.0"), "this condition is longer than");
}

#[test]
fn many_declarations_each_under_the_cap_are_bounded_in_all() {
    // 300 globals each 16,000 tokens long through one macro: 4.8M tokens
    let d = format!("#define BIG ({})\n", vec!["1.0"; 8_000].join("+"));
    let globals: String = (0..300)
        .map(|i| format!("const float g{i} = BIG;\n"))
        .collect();
    let e = refused(
        &vs_with(&format!("{d}{globals}"), "g0"),
        "the source is longer than 4194304 tokens",
    );
    assert!(e.contains("at this declaration"), "{e}");
    // a few of them are fine
    let globals: String = (0..3)
        .map(|i| format!("const float g{i} = BIG;\n"))
        .collect();
    compile(&vs_with(&format!("{d}{globals}"), "g0 + g1 + g2"), FS_OK);
}

#[test]
fn brackets_that_macros_open_are_bounded() {
    // `#define O (` used 200,000 times overflowed naga's stack (an abort)
    let d = "#define O (\n#define C )\n";
    let expr = format!("{}1.0{}", "O ".repeat(200_000), " C".repeat(200_000));
    let e = refused(
        &vs_with(d, &expr),
        "the body of macro `O` has unbalanced brackets",
    );
    assert!(e.starts_with("t.vert:2:1: "), "{e}");
    // balanced bodies nested past the bound
    let d = format!("#define W(x) {}x{}\n", "(".repeat(40), ")".repeat(40));
    let nested = format!("{}1.0{}", "W(".repeat(8), ")".repeat(8));
    refused(&vs_with(&d, &nested), "nests brackets deeper than 256");
}

#[test]
fn macros_the_bound_cannot_follow_are_named() {
    let e = refused(
        &vs_with("#define A B\n#define B A\n", "A"),
        "refers to itself",
    );
    assert!(e.contains("`A` → `B` → `A`"), "{e}");
    refused(
        &vs_with("#define F(x) x\n#define A F\n", "A(1.0)"),
        "names function-like macro `F` without its argument list",
    );
    refused(
        &vs_with("#define F(x) x\n#undef F\n#define F 2.0\n", "F"),
        "defined both with and without parameters",
    );
}

#[test]
fn ordinary_macros_still_expand() {
    let fs = "#version 300 es\nprecision highp float;\nin float x;\nout vec4 color;\n\
              #define PI 3.14159265\n#define TWO_PI (2.0 * PI)\n\
              #define SAT(v) clamp((v), 0.0, 1.0)\n#define MIX3(a, b, t) mix(a, b, SAT(t))\n\
              #if defined(PI) && 1 + 1 == 2\n#define SCALE 0.5\n#else\n#define SCALE 7.0\n#endif\n\
              void main() {\n  float s = SAT(SAT(x * 4.0 - 1.0));\n  \
              color = vec4(s, MIX3(0.0, TWO_PI, x) * SCALE, 0.0, 1.0);\n}\n";
    let vs =
        "#version 300 es\nin vec4 p;\nout float x;\nvoid main() { gl_Position = p; x = p.x; }\n";
    let p = compile(vs, fs);
    let lanes: Vec<Vec<f32>> = [0.0f32, 0.25, 0.5, 1.0].iter().map(|&x| vec![x]).collect();
    let (c, _) = run_frag(&p, &uniforms(&[]), &lanes);
    for (l, x) in [0.0f32, 0.25, 0.5, 1.0].into_iter().enumerate() {
        let s = (x * 4.0 - 1.0).clamp(0.0, 1.0);
        // 3.14159265 in the source is f32's PI
        let g = 2.0 * std::f32::consts::PI * x.clamp(0.0, 1.0) * 0.5;
        assert!(close(c[l][0], s, 1e-6), "lane {l}: {:?}", c[l]);
        assert!(close(c[l][1], g, 1e-6), "lane {l}: {:?}", c[l]);
    }
}
