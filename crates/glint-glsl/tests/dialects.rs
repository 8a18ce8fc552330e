//! One small program in each dialect gives identical results.
#![allow(
    clippy::needless_range_loop,
    clippy::type_complexity,
    invalid_from_utf8
)]

mod common;
use common::*;
use glint_glsl::Value;

const ES100_VS: &str = "attribute vec3 pos;\nattribute vec2 uv;\nvarying vec2 vUv;\nvarying float vH;\nuniform mat4 uM;\nvoid main(void) {\n  vUv = uv * 2.0;\n  vH = pos.y;\n  gl_Position = uM * vec4(pos, 1.0);\n}\n";
const ES100_FS: &str = "#ifdef GL_ES\nprecision highp float;\n#endif\nvarying vec2 vUv;\nvarying float vH;\nuniform vec3 uA, uB;\nvoid main() {\n  float t = fract(vUv.x) * step(0.5, fract(vUv.y));\n  gl_FragColor = vec4(mix(uA, uB, t) * vH, 1.0);\n}\n";

fn es300(vs: bool) -> String {
    if vs {
        "#version 300 es\nin vec3 pos;\nin vec2 uv;\nout vec2 vUv;\nout float vH;\nuniform mat4 uM;\nvoid main(void) {\n  vUv = uv * 2.0;\n  vH = pos.y;\n  gl_Position = uM * vec4(pos, 1.0);\n}\n".into()
    } else {
        "#version 300 es\nprecision highp float;\nin vec2 vUv;\nin float vH;\nuniform vec3 uA, uB;\nout vec4 color;\nvoid main() {\n  float t = fract(vUv.x) * step(0.5, fract(vUv.y));\n  color = vec4(mix(uA, uB, t) * vH, 1.0);\n}\n".into()
    }
}

fn desktop(version: &str, vs: bool) -> String {
    let s = es300(vs)
        .replace("#version 300 es", &format!("#version {version}"))
        .replace("precision highp float;", "");
    if vs {
        s.replace("in vec3 pos;", "layout(location = 0) in vec3 pos;")
    } else {
        s.replace("out vec4 color;", "layout(location = 0) out vec4 color;")
    }
}

fn run(vs: &str, fs: &str) -> (Vec<[f32; 4]>, Vec<f32>) {
    let p = compile(vs, fs);
    let m = Value::Mat(vec![
        vec![2.0, 0.0, 0.0, 0.0],
        vec![0.0, 3.0, 0.0, 0.0],
        vec![0.0, 0.0, 1.0, 0.0],
        vec![0.1, 0.2, 0.3, 1.0],
    ]);
    let u = uniforms(&[
        ("uM", m),
        ("uA", v3([1.0, 0.5, 0.25])),
        ("uB", v3([0.0, 1.0, 2.0])),
    ]);
    let b = p.bind(&u).unwrap();
    let pos: Vec<f32> = (0..30).map(|i| (i as f32 * 0.37).sin()).collect();
    let uv: Vec<f32> = (0..20).map(|i| i as f32 * 0.173).collect();
    let streams: Vec<&[f32]> = p
        .reflection()
        .attributes
        .iter()
        .map(|a| if a.name == "pos" { &pos[..] } else { &uv[..] })
        .collect();
    let vo = p.run_vertex(&b, &streams, 10).unwrap();
    let lanes: Vec<Vec<f32>> = (0..10)
        .map(|i| vo.varyings[i * 3..i * 3 + 3].to_vec())
        .collect();
    let (col, _) = run_frag(&p, &u, &lanes);
    let mut flat: Vec<f32> = vo.position.iter().flatten().copied().collect();
    flat.extend(&vo.varyings);
    (col, flat)
}

#[test]
fn all_dialects_agree() {
    let reference = run(ES100_VS, ES100_FS);
    // sanity: the result depends on the inputs (not all equal)
    assert!(reference.0.windows(2).any(|w| w[0] != w[1]));
    let versions = [
        (es300(true), es300(false), "300 es"),
        (desktop("330", true), desktop("330", false), "330"),
        (desktop("450", true), desktop("450", false), "450"),
        (
            desktop("460 core", true),
            desktop("460 core", false),
            "460 core",
        ),
    ];
    for (vs, fs, name) in versions {
        assert_eq!(run(&vs, &fs), reference, "dialect {name}");
    }
    let v100 = format!("#version 100\n{ES100_VS}").replacen("\n", " ", 0);
    assert_eq!(
        run(&v100, &format!("#version 100\n{ES100_FS}")),
        reference,
        "#version 100"
    );
}

#[test]
fn dialect_keywords_are_checked() {
    let e = compile_err(
        &es300(true).replace("in vec3 pos;", "attribute vec3 pos;"),
        &es300(false),
    );
    assert_eq!(
        e,
        "t.vert:2:1: `attribute` is GLSL ES 1.00 only (use in/out with #version 300 es)"
    );
    let e = compile_err(
        ES100_VS,
        &ES100_FS.replace("varying vec2 vUv;", "in vec2 vUv;"),
    );
    assert!(
        e.starts_with("t.frag:4:1: `in` needs #version 300 es"),
        "{e}"
    );
    let e = compile_err("#version 120\nvoid main(){}", ES100_FS);
    assert_eq!(
        e,
        "t.vert:1:1: unsupported: `#version 120` (supported: 100, 300 es, 330 and later)"
    );
}
