//! Language features beyond the lecture's shaders: `matrixCompMult` and
//! uniform blocks, against hand-computed values, optimized and
//! straightforward.
#![allow(clippy::needless_range_loop)]

mod common;
use common::*;
use glint_glsl::{GlslType, Options, Program, ScalarKind, Source, Value};

#[test]
fn matrix_comp_mult_multiplies_componentwise() {
    let fs = "uniform mat3 a; uniform mat2x3 b; uniform mat2x3 b2;\n\
              void main() { mat3 m = matrixCompMult(a, mat3(x, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0));\n\
              mat2x3 n = matrixCompMult(b, b2);\n\
              color = vec4(m[0][0], m[1][2] + m[2][1], n[1][2], n[0][0]); }";
    let a: Vec<Vec<f32>> = (0..3)
        .map(|c| (0..3).map(|r| (c * 3 + r) as f32 * 0.5 + 0.25).collect())
        .collect();
    let b = vec![vec![1.0, 2.0, 3.0], vec![4.0, 5.0, 6.0]];
    let b2 = vec![vec![-1.0, 0.5, 2.0], vec![3.0, 0.25, -2.0]];
    let u = uniforms(&[
        ("a", Value::Mat(a.clone())),
        ("b", Value::Mat(b.clone())),
        ("b2", Value::Mat(b2.clone())),
    ]);
    let p = frag_program(&["x"], fs);
    let (col, _) = red_per_lane(&p, &u);
    let lanes: Vec<Vec<f32>> = (0..64).map(|l| vec![l as f32 / 64.0]).collect();
    let (all, _) = run_frag(&p, &u, &lanes);
    for l in 0..64 {
        let x = l as f32 / 64.0;
        assert_eq!(col[l], a[0][0] * x);
        assert_eq!(all[l][1], a[1][2] * 6.0 + a[2][1] * 8.0);
        assert_eq!(all[l][2], b[1][2] * b2[1][2]);
        assert_eq!(all[l][3], b[0][0] * b2[0][0]);
    }
    // ES 1.00 has it too
    let p = compile(
        "attribute vec4 p;\nvarying float x;\nvoid main() { gl_Position = p; x = p.x; }\n",
        "precision mediump float;\nvarying float x;\nvoid main() { mat2 m = matrixCompMult(mat2(x, 1.0, 2.0, 3.0), mat2(2.0)); gl_FragColor = vec4(m[0], m[1]); }\n",
    );
    let (c, _) = run_frag(&p, &Default::default(), &[vec![1.5]]);
    assert_eq!(c[0], [3.0, 0.0, 0.0, 6.0]);
}

const BLOCK_VS: &str = "#version 300 es\nin vec4 p;\nuniform Xf { mat4 mvp; float scale; };\nout float x;\nvoid main() { gl_Position = mvp * p; x = p.x * scale; }\n";
const BLOCK_FS: &str = "#version 300 es\nprecision highp float;\nin float x;\nlayout(std140) uniform Material { vec3 ka; float s; vec2 uvScale; float w[2]; } mat;\nuniform Xf { mat4 mvp; float scale; };\nout vec4 c;\nvoid main() { c = vec4(mat.ka * (x + mat.s), mat.uvScale.y + mat.w[1] + scale); }\n";

fn block_uniforms() -> std::collections::HashMap<String, Value> {
    let mvp: Vec<Vec<f32>> = (0..4)
        .map(|c| (0..4).map(|r| if c == r { 2.0 } else { 0.0 }).collect())
        .collect();
    uniforms(&[
        ("mvp", Value::Mat(mvp)),
        ("scale", Value::Float(3.0)),
        ("Material.ka", v3([1.0, 2.0, 4.0])),
        ("Material.s", Value::Float(0.5)),
        ("Material.uvScale", Value::Vec(vec![7.0, 8.0])),
        (
            "Material.w",
            Value::Array(vec![Value::Float(10.0), Value::Float(20.0)]),
        ),
    ])
}

#[test]
fn uniform_blocks_bind_members_by_name() {
    for opts in [Options::default(), Options::straightforward()] {
        let p = Program::compile_with(
            Source::new("t.vert", BLOCK_VS),
            Source::new("t.frag", BLOCK_FS),
            opts,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let r = p.reflection();
        // std140: vec3 at 0, float in its padding at 12, vec2 at 16, float[2]
        // with a 16-byte stride at 32; 64 bytes in all
        let m = r.blocks.iter().find(|b| b.name == "Material").unwrap();
        assert_eq!(m.instance.as_deref(), Some("mat"));
        let layout: Vec<(&str, u32)> = m
            .members
            .iter()
            .map(|x| (x.name.as_str(), x.offset))
            .collect();
        assert_eq!(
            layout,
            [
                ("Material.ka", 0),
                ("Material.s", 12),
                ("Material.uvScale", 16),
                ("Material.w", 32)
            ]
        );
        assert_eq!(m.size, 64);
        let xf = r.blocks.iter().find(|b| b.name == "Xf").unwrap();
        assert_eq!(xf.instance, None);
        assert_eq!(xf.members[1].name, "scale");
        assert_eq!(xf.members[1].ty, GlslType::Scalar(ScalarKind::Float));
        assert!(r.uniform("Material.uvScale").is_some_and(|u| u.active));
        let u = block_uniforms();
        let b = p.bind(&u).unwrap_or_else(|e| panic!("{e}"));
        let pos = [0.5f32, 1.0, 0.0, 1.0, -1.0, 0.25, 0.5, 1.0];
        let vo = p.run_vertex(&b, &[&pos], 2).unwrap();
        assert_eq!(vo.position, [[1.0, 2.0, 0.0, 2.0], [-2.0, 0.5, 1.0, 2.0]]);
        assert_eq!(vo.varyings, [1.5, -3.0]);
        let (col, _) = run_frag(&p, &u, &[vec![1.5], vec![-3.0]]);
        assert_eq!(col[0], [2.0, 4.0, 8.0, 8.0 + 20.0 + 3.0]);
        assert_eq!(col[1], [-2.5, -5.0, -10.0, 31.0]);
        // a block that is read needs every member
        let mut missing = u.clone();
        missing.remove("Material.uvScale");
        let e = p.bind(&missing).unwrap_err();
        assert_eq!(
            e.to_string(),
            "uniform `Material.uvScale`: not bound (expected vec2)"
        );
    }
}

#[test]
fn uniform_block_refusals() {
    let fs = |decl: &str| {
        format!(
            "#version 300 es\nprecision highp float;\nin float x;\nout vec4 c;\n{decl}\nvoid main() {{ c = vec4(x); }}\n"
        )
    };
    let vs =
        "#version 300 es\nin vec4 p;\nout float x;\nvoid main() { gl_Position = p; x = p.x; }\n";
    for (decl, want) in [
        (
            "layout(row_major) uniform B { mat4 m; };",
            "t.frag:5:1: unsupported: `row_major` uniform block layout (std140 is)",
        ),
        (
            "uniform B { float k; } b[2];",
            "t.frag:5:24: unsupported: arrays of uniform blocks",
        ),
    ] {
        assert_eq!(compile_err(vs, &fs(decl)), want);
    }
    let e = compile_err(
        "attribute vec4 p;\nvarying float x;\nvoid main() { gl_Position = p; x = p.x; }\n",
        "varying float x;\nuniform B { float k; };\nvoid main() { gl_FragColor = vec4(x); }\n",
    );
    assert_eq!(
        e,
        "t.frag:2:1: uniform blocks need #version 300 es or later"
    );
}

#[test]
fn matrix_and_array_varyings_are_split_and_merged_back() {
    let vs = "#version 300 es\nin vec4 p;\nout mat3 m;\nflat out float a[3];\nout vec2 b[2];\n\
              void main() { gl_Position = p; m = mat3(p.x, 2.0, 3.0, 4.0, p.y, 6.0, 7.0, 8.0, 9.0); a[0] = 1.0; a[1] = p.z; a[2] = 3.0;\n\
              b[0] = p.xy; if (p.w > 0.5) { b[1] = vec2(-1.0); return; } b[1] = vec2(5.0, 6.0); }\n";
    let fs = "#version 300 es\nprecision highp float;\nin mat3 m;\nflat in float a[3];\nin vec2 b[2];\nout vec4 c;\n\
              void main() { vec3 v = m * vec3(1.0, 10.0, 100.0); c = vec4(v.x, a[1] + a[2], b[1].y, b[0].x); }\n";
    for opts in [Options::default(), Options::straightforward()] {
        let p = Program::compile_with(Source::new("t.vert", vs), Source::new("t.frag", fs), opts)
            .unwrap_or_else(|e| panic!("{e}"));
        let r = p.reflection();
        let shape: Vec<(&str, String, usize, glint_glsl::Interpolation)> = r
            .varyings
            .iter()
            .map(|v| (v.name.as_str(), v.ty.to_string(), v.offset, v.interpolation))
            .collect();
        use glint_glsl::Interpolation::*;
        assert_eq!(
            shape,
            [
                ("m", "mat3".to_string(), 0, Smooth),
                ("a", "float[3]".to_string(), 9, Flat),
                ("b", "vec2[2]".to_string(), 12, Smooth)
            ]
        );
        assert_eq!(r.varying_components, 16);
        let b = p.bind(&Default::default()).unwrap();
        let pos = [0.5f32, 0.25, 7.0, 0.0, -1.0, -2.0, -3.0, 1.0];
        let vo = p.run_vertex(&b, &[&pos], 2).unwrap();
        let v0: Vec<f32> = vec![
            0.5, 2.0, 3.0, 4.0, 0.25, 6.0, 7.0, 8.0, 9.0, 1.0, 7.0, 3.0, 0.5, 0.25, 5.0, 6.0,
        ];
        let v1: Vec<f32> = vec![
            -1.0, 2.0, 3.0, 4.0, -2.0, 6.0, 7.0, 8.0, 9.0, 1.0, -3.0, 3.0, -1.0, -2.0, -1.0, -1.0,
        ];
        assert_eq!(&vo.varyings[..16], &v0[..]);
        assert_eq!(
            &vo.varyings[16..],
            &v1[..],
            "the copies run after an early return"
        );
        let (col, _) = run_frag(&p, &Default::default(), &[v0.clone(), v1.clone()]);
        // (m · (1, 10, 100)).x = m[0][0] + 10 m[1][0] + 100 m[2][0]
        assert_eq!(col[0], [0.5 + 40.0 + 700.0, 7.0 + 3.0, 6.0, 0.5]);
        assert_eq!(col[1], [-1.0 + 40.0 + 700.0, -3.0 + 3.0, -1.0, -1.0]);
    }
    // WebGL 1 spells them `varying`
    let p = compile(
        "attribute vec4 p;\nvarying mat2 m;\nvoid main() { gl_Position = p; m = mat2(p.x, p.y, 3.0, 4.0); }\n",
        "precision mediump float;\nvarying mat2 m;\nvoid main() { gl_FragColor = vec4(m[0], m[1]); }\n",
    );
    let (c, _) = run_frag(&p, &Default::default(), &[vec![1.0, 2.0, 3.0, 4.0]]);
    assert_eq!(c[0], [1.0, 2.0, 3.0, 4.0]);
    // mismatched types name the varying
    let e = compile_err(
        "#version 300 es\nin vec4 p;\nout mat2 m;\nvoid main() { gl_Position = p; m = mat2(1.0); }\n",
        "#version 300 es\nprecision highp float;\nin mat3 m;\nout vec4 c;\nvoid main() { c = vec4(m[0], 1.0); }\n",
    );
    assert!(
        e.ends_with("varying `m` is mat3 here but mat2 in the vertex shader"),
        "{e}"
    );
}
