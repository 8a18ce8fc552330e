//! Bad shaders give one line `file:line:col: message` at the user's
//! position; unsupported features are named; budgets and bindings fail
//! clearly. Also a small hostile set.
#![allow(
    clippy::needless_range_loop,
    clippy::type_complexity,
    invalid_from_utf8
)]

mod common;
use common::*;
use glint_glsl::{FragmentBatch, FragmentOutput, LANES, NoHost, Program, Source, Value};

const VS: &str = "attribute vec4 p;\nvarying float x;\nvoid main() { gl_Position = p; x = p.x; }\n";

fn fs_err(fs: &str) -> String {
    let e = compile_err(VS, fs);
    assert!(!e.contains('\n'), "one line: {e}");
    e
}

#[test]
fn syntax_type_and_undeclared_errors_point_at_the_user_source() {
    // ES 1.00: the rewrite changes lines 1-3 (varying, uniform list, gl_FragColor)
    let fs = "precision mediump float;\nuniform vec3 Ia, Is, Id;\nvarying float x;\nvoid main() {\n  float a = x +;\n  gl_FragColor = vec4(a);\n}\n";
    let e = fs_err(fs);
    assert!(e.starts_with("t.frag:5:16: "), "{e}");
    let fs = "precision mediump float;\nuniform vec3 Ia, Is, Id;\nvarying float x;\nvoid main() {\n  vec3 v = 1.0 + Ia;\n  float q = undeclaredThing * 2.0;\n  gl_FragColor = vec4(v, q);\n}\n";
    let e = fs_err(fs);
    assert!(
        e.starts_with("t.frag:6:13: ") && e.contains("undeclaredThing"),
        "{e}"
    );
    let fs = "precision mediump float;\nuniform vec3 Ia, Is, Id;\nvarying float x;\nvoid main() {\n  vec3 v = x;\n  gl_FragColor = vec4(v, 1.0);\n}\n";
    let e = fs_err(fs);
    assert!(e.starts_with("t.frag:5:"), "type error at line 5: {e}");
}

#[test]
fn unsupported_features_are_named() {
    let cases = [
        (
            "uniform sampler3D vol;\nvarying float x;\nvoid main() { gl_FragColor = vec4(x); }\n",
            "t.frag:1:9: unsupported: sampler3D",
        ),
        (
            "uniform samplerCube env;\nvarying float x;\nvoid main() { gl_FragColor = vec4(x); }\n",
            "t.frag:1:9: unsupported: samplerCube",
        ),
        (
            "uniform sampler2D t[2];\nvarying float x;\nvoid main() { gl_FragColor = vec4(x); }\n",
            "t.frag:1:20: unsupported: array of sampler2D",
        ),
        (
            "varying float x;\nvoid main() { gl_FragDepth = x; gl_FragColor = vec4(x); }\n",
            "t.frag:2:15: unsupported: gl_FragDepth",
        ),
        (
            "varying float x;\nfloat f(float a) { return a > 0.0 ? f(a - 1.0) : 0.0; }\nvoid main() { gl_FragColor = vec4(f(x)); }\n",
            "t.frag:2:37: unsupported: recursion (`f` is called inside its own definition; GLSL forbids recursion)",
        ),
        (
            "varying float x;\nfloat f(float a);\nfloat f(float a) { if (a > 0.0) return f(a - 1.0); return 0.0; }\nvoid main() { gl_FragColor = vec4(f(x)); }\n",
            "t.frag: ",
        ),
        (
            "varying float x;\nfloat f(float a);\nfloat f(float a) { if (a > 0.0) return f(a - 1.0); return 0.0; }\nvoid main() { gl_FragColor = vec4(f(x)); }\n",
            "unsupported: recursion (`f` calls itself)",
        ),
        (
            "varying float x;\nuniform B { float k; };\nvoid main() { gl_FragColor = vec4(x); }\n",
            "t.frag:2:1: uniform blocks need #version 300 es or later",
        ),
        (
            "varying float x;\nvoid main() { gl_FragColor = vec4(textureSize(x)); }\n",
            "t.frag:2",
        ),
        (
            "#extension GL_EXT_frag_depth : enable\nvarying float x;\nvoid main() { gl_FragColor = vec4(x); }\n",
            "t.frag:1:1: unsupported: extension GL_EXT_frag_depth",
        ),
        (
            "varying float x;\nuniform float u;\nvoid main() { u = 1.0; gl_FragColor = vec4(x); }\n",
            "cannot assign to uniform `u`",
        ),
    ];
    for (fs, want) in cases {
        let e = fs_err(fs);
        assert!(e.contains(want), "{fs}\n got: {e}\nwant: {want}");
    }
    let e = compile_err(
        "#version 450\nlayout(std430, binding = 0) buffer B { float v[]; };\nvoid main() { gl_Position = vec4(v[0]); }\n",
        "void main() { gl_FragColor = vec4(1.0); }",
    );
    assert!(
        e.starts_with("t.vert:2:1: unsupported: shader storage buffer"),
        "{e}"
    );
}

#[test]
fn endless_loop_stops_at_the_budget() {
    let fs = "precision highp float;\nvarying float x;\nvoid main() {\n  float a = x;\n  for (int i = 0; i >= 0; i += 0) { a += 1.0; }\n  gl_FragColor = vec4(a);\n}\n";
    let mut p = compile(VS, fs);
    p.set_budget(100_000);
    let bound = p.bind(&Default::default()).unwrap();
    let v = vec![[0.0f32; LANES]; 1];
    let fc = [[0.0f32; LANES]; 4];
    let batch = FragmentBatch {
        lanes: u64::MAX,
        helpers: 0,
        varyings: &v,
        frag_coord: &fc,
        front_facing: 0,
        quads: true,
    };
    let e = p
        .run_fragment(&bound, &batch, &mut NoHost, &mut FragmentOutput::default())
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "t.frag:5:3: loop did not finish within 100000 instructions"
    );
}

#[test]
fn bindings_are_checked_by_name_and_type() {
    let fs = "precision mediump float;\nuniform vec3 Ka;\nuniform float unused;\nvarying float x;\nvoid main() { gl_FragColor = vec4(Ka * x, 1.0); }\n";
    let p = compile(VS, fs);
    let e = p.bind(&Default::default()).unwrap_err();
    assert_eq!(e.to_string(), "uniform `Ka`: not bound (expected vec3)");
    let e = p.bind(&uniforms(&[("Ka", Value::Float(1.0))])).unwrap_err();
    assert_eq!(e.to_string(), "uniform `Ka`: expected vec3, got float");
    let b = p
        .bind(&uniforms(&[
            ("Ka", v3([1.0, 2.0, 3.0])),
            ("unused", Value::Float(2.0)),
            ("typo", Value::Float(0.0)),
        ]))
        .unwrap();
    assert_eq!(
        b.warnings,
        [
            "uniform `unused` is bound but not used by the program",
            "uniform `typo` is not declared by the program"
        ]
    );
    let r = p.reflection();
    assert_eq!(
        r.inactive_uniforms()
            .map(|u| u.name.as_str())
            .collect::<Vec<_>>(),
        ["unused"]
    );
}

#[test]
fn hostile_sources_fail_cleanly() {
    let ok_fs = "void main() { gl_FragColor = vec4(1.0); }";
    let e = compile_err("", ok_fs);
    assert_eq!(e, "t.vert: empty shader source");
    // 1 MB of nested parentheses: refused before naga recurses
    let deep = format!(
        "void main() {{ gl_Position = vec4{}1.0{}; }}",
        "(".repeat(500_000),
        ")".repeat(500_000)
    );
    let e = compile_err(&deep, ok_fs);
    assert!(e.contains("nested deeper than"), "{e}");
    let e = compile_err(
        &format!(
            "void main() {{ float a = {}1.0; gl_Position = vec4(a); }}",
            "-".repeat(100_000)
        ),
        ok_fs,
    );
    assert!(e.contains("operators in a row"), "{e}");
    // a huge array: refused before anything is allocated
    let e = compile_err(
        "float big[100000000];\nvoid main() { gl_Position = vec4(big[0]); }",
        ok_fs,
    );
    assert_eq!(
        e,
        "t.vert:1:11: array size 100000000 exceeds the limit 4096"
    );
    let e = compile_err("void main() { gl_Position = vec4(1.0); }\0", ok_fs);
    assert_eq!(e, "t.vert:1:41: invalid character U+0000 in GLSL source");
    // invalid UTF-8 cannot reach the engine: `Source` holds a `String`
    let bytes = b"void main() {}\xff";
    assert!(std::str::from_utf8(bytes).is_err());
    let p = Program::compile(
        Source::new("a.vert", "void main() { gl_Position = vec4(0.0); }"),
        Source::new("b.frag", "#version 300 es\nvoid main() {"),
    );
    assert!(p.is_err());
}

/// Found by the hostile inventory (tests/hostile/shaders.rs): naga's words
/// for recursion, a missing `main` and a vertex shader without
/// gl_Position named neither.
#[test]
fn recursion_no_main_and_no_gl_position_say_so() {
    let fs = "precision mediump float;\nfloat f(float x) { return f(x - 1.0) + 1.0; }\nvoid main() {\n  gl_FragColor = vec4(f(1.0));\n}\n";
    let e = fs_err(fs);
    assert!(
        e.starts_with("t.frag:2:") && e.contains("recursion") && e.contains("`f`"),
        "{e}"
    );
    // A call of an undeclared function is still that.
    let fs = "precision mediump float;\nvoid main() {\n  gl_FragColor = vec4(nothere(1.0));\n}\n";
    let e = fs_err(fs);
    assert!(e.contains("nothere") && !e.contains("recursion"), "{e}");
    let fs = "precision mediump float;\nvoid mane() {\n  gl_FragColor = vec4(1.0);\n}\n";
    let e = fs_err(fs);
    assert!(e.starts_with("t.frag") && e.contains("void main()"), "{e}");
    let vs = "attribute vec4 p;\nvarying float x;\nvoid main() { x = p.x; }\n";
    let fs =
        "precision mediump float;\nvarying float x;\nvoid main() { gl_FragColor = vec4(x); }\n";
    let e = compile_err(vs, fs);
    assert!(
        e.starts_with("t.vert") && e.contains("never writes gl_Position"),
        "{e}"
    );
}
