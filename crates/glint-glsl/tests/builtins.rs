//! Every built-in against a scalar Rust reference at a spread of inputs
//! (lane l: a = (l − 32) / 8.5, b = l / 21 + 0.1, c = (63 − l) / 40).
#![allow(
    clippy::needless_range_loop,
    clippy::type_complexity,
    invalid_from_utf8
)]

mod common;
use common::*;

fn inputs(l: usize) -> (f32, f32, f32) {
    (
        (l as f32 - 32.0) / 8.5,
        l as f32 / 21.0 + 0.1,
        (63 - l) as f32 / 40.0,
    )
}

/// `expr` in GLSL over float a, b, c against `reference`; NaN matches NaN.
fn check(expr: &str, reference: impl Fn(f32, f32, f32) -> f32, tol: f32) {
    let p = frag_program(
        &["a", "b", "c"],
        &format!("void main() {{ color = vec4({expr}, 0.0, 0.0, 1.0); }}"),
    );
    let lanes: Vec<Vec<f32>> = (0..64)
        .map(|l| {
            let (a, b, c) = inputs(l);
            vec![a, b, c]
        })
        .collect();
    let (col, _) = run_frag(&p, &Default::default(), &lanes);
    for (l, got) in col.iter().enumerate() {
        let (a, b, c) = inputs(l);
        let want = reference(a, b, c);
        let ok = (got[0].is_nan() && want.is_nan()) || got[0] == want || close(got[0], want, tol);
        assert!(
            ok,
            "{expr} at a={a} b={b} c={c}: got {}, want {want}",
            got[0]
        );
    }
}

fn glsl_min(x: f32, y: f32) -> f32 {
    if y < x { y } else { x }
}
fn glsl_max(x: f32, y: f32) -> f32 {
    if x < y { y } else { x }
}

#[test]
fn scalar_functions_match_rust_f32_exactly() {
    let exact: Vec<(&str, fn(f32, f32, f32) -> f32)> = vec![
        ("abs(a)", |a, _, _| a.abs()),
        ("sign(a)", |a, _, _| {
            if a > 0.0 {
                1.0
            } else if a < 0.0 {
                -1.0
            } else {
                0.0
            }
        }),
        ("floor(a)", |a, _, _| a.floor()),
        ("ceil(a)", |a, _, _| a.ceil()),
        ("fract(a)", |a, _, _| a - a.floor()),
        ("trunc(a)", |a, _, _| a.trunc()),
        ("round(a)", |a, _, _| a.round_ties_even()),
        ("mod(a, b)", |a, b, _| a - b * (a / b).floor()),
        ("min(a, b)", |a, b, _| glsl_min(a, b)),
        ("max(a, b)", |a, b, _| glsl_max(a, b)),
        ("clamp(a, -1.0, c)", |a, _, c| {
            glsl_min(glsl_max(a, -1.0), c)
        }),
        ("mix(a, b, c)", |a, b, c| a * (1.0 - c) + b * c),
        ("step(b, a)", |a, b, _| if a < b { 0.0 } else { 1.0 }),
        ("smoothstep(-1.0, 2.0, a)", |a, _, _| {
            let t = glsl_min(glsl_max((a + 1.0) / 3.0, 0.0), 1.0);
            t * t * (3.0 - 2.0 * t)
        }),
        ("sqrt(b)", |_, b, _| b.sqrt()),
        ("inversesqrt(b)", |_, b, _| 1.0 / b.sqrt()),
        ("pow(b, a)", |a, b, _| b.powf(a)),
        ("exp(a)", |a, _, _| a.exp()),
        ("exp2(a)", |a, _, _| a.exp2()),
        ("log(b)", |_, b, _| b.ln()),
        ("log2(b)", |_, b, _| b.log2()),
        ("sin(a)", |a, _, _| a.sin()),
        ("cos(a)", |a, _, _| a.cos()),
        ("tan(a)", |a, _, _| a.tan()),
        ("asin(c)", |_, _, c| c.asin()),
        ("acos(c)", |_, _, c| c.acos()),
        ("atan(a)", |a, _, _| a.atan()),
        ("atan(a, c - 0.8)", |a, _, c| a.atan2(c - 0.8)),
        ("sinh(a)", |a, _, _| a.sinh()),
        ("tanh(a)", |a, _, _| a.tanh()),
        ("radians(a)", |a, _, _| {
            a * (std::f64::consts::PI / 180.0) as f32
        }),
        ("degrees(a)", |a, _, _| {
            a * (180.0 / std::f64::consts::PI) as f32
        }),
        ("length(a)", |a, _, _| a.abs()),
        ("distance(a, b)", |a, b, _| (a - b).abs()),
        ("a / b + a * c - b", |a, b, c| a / b + a * c - b),
        ("float(int(a * 3.0))", |a, _, _| ((a * 3.0) as i32) as f32),
        (
            "float(int(a * 7.0) / 3) + float(int(a * 7.0) % 3) * 0.1",
            |a, _, _| {
                let i = (a * 7.0) as i32;
                (i / 3) as f32 + (i % 3) as f32 * 0.1
            },
        ),
        ("float(abs(int(a * 2.0)) + max(int(a), 1))", |a, _, _| {
            (((a * 2.0) as i32).abs() + (a as i32).max(1)) as f32
        }),
        ("a > b ? 1.0 : (a == b ? 0.5 : 0.0)", |a, b, _| {
            if a > b {
                1.0
            } else if a == b {
                0.5
            } else {
                0.0
            }
        }),
    ];
    for (e, f) in exact {
        check(e, f, 0.0);
    }
}

type V3 = [f32; 3];
fn vdot(x: V3, y: V3) -> f32 {
    x[0] * y[0] + x[1] * y[1] + x[2] * y[2]
}
fn vecs(a: f32, b: f32, c: f32) -> (V3, V3) {
    ([a, b, c], [c - 0.5, a * 0.5, b])
}

#[test]
fn vector_functions_match_glsl_definitions() {
    let pre = "vec3(a, b, c), vec3(c - 0.5, a * 0.5, b)";
    let cases: Vec<(String, Box<dyn Fn(f32, f32, f32) -> f32>)> = vec![
        (
            format!("dot({pre})"),
            Box::new(|a, b, c| {
                let (x, y) = vecs(a, b, c);
                vdot(x, y)
            }),
        ),
        (
            "length(vec3(a, b, c))".into(),
            Box::new(|a, b, c| vdot([a, b, c], [a, b, c]).sqrt()),
        ),
        (
            "normalize(vec3(a, b, c)).y".into(),
            Box::new(|a, b, c| b / vdot([a, b, c], [a, b, c]).sqrt()),
        ),
        (
            format!("cross({pre}).x + 10.0 * cross({pre}).z"),
            Box::new(|a, b, c| {
                let (x, y) = vecs(a, b, c);
                (x[1] * y[2] - y[1] * x[2]) + 10.0 * (x[0] * y[1] - y[0] * x[1])
            }),
        ),
        (
            format!("reflect({pre}).z"),
            Box::new(|a, b, c| {
                let (i, n) = vecs(a, b, c);
                i[2] - (2.0 * vdot(n, i)) * n[2]
            }),
        ),
        (
            "refract(normalize(vec3(a, -1.0, 0.0)), vec3(0.0, 1.0, 0.0), c * 2.0).x".into(),
            Box::new(|a, _, c| {
                let l = vdot([a, -1.0, 0.0], [a, -1.0, 0.0]).sqrt();
                let i = [a / l, -1.0 / l, 0.0];
                let n = [0.0, 1.0, 0.0];
                let eta = c * 2.0;
                let d = vdot(n, i);
                let k = 1.0 - eta * eta * (1.0 - d * d);
                if k < 0.0 {
                    0.0
                } else {
                    eta * i[0] - (eta * d + k.sqrt()) * n[0]
                }
            }),
        ),
        (
            "faceforward(vec3(1.0), vec3(a, b, 0.0), vec3(1.0, 0.0, 0.0)).x".into(),
            Box::new(|a, _, _| if a < 0.0 { 1.0 } else { -1.0 }),
        ),
        (
            format!("distance({pre})"),
            Box::new(|a, b, c| {
                let (x, y) = vecs(a, b, c);
                let d = [x[0] - y[0], x[1] - y[1], x[2] - y[2]];
                vdot(d, d).sqrt()
            }),
        ),
        (
            "float(all(lessThan(vec2(a, b), vec2(c)))) + 2.0 * float(any(equal(vec2(a), vec2(b))))"
                .into(),
            Box::new(|a, b, c| {
                (if a < c && b < c { 1.0 } else { 0.0 }) + 2.0 * if a == b { 1.0 } else { 0.0 }
            }),
        ),
        (
            "(mat2(a, b, c, 1.0) * vec2(2.0, 3.0)).y".into(),
            Box::new(|_, b, _| b * 2.0 + 1.0 * 3.0),
        ),
        (
            "(vec2(2.0, 3.0) * mat2(a, b, c, 1.0)).y".into(),
            Box::new(|_, _, c| 2.0 * c + 3.0 * 1.0),
        ),
    ];
    for (e, f) in cases {
        check(&e, f, 0.0);
    }
}

#[test]
fn derivatives_of_a_linear_function_give_its_slope() {
    // gl_FragCoord of the helper: lane l at (l % 8 + .5, l / 8 + .5); rows of 8
    // are not quads, so build the quad layout explicitly
    let p = frag_program(
        &[],
        "void main() { float f = 3.0 * gl_FragCoord.x - 2.0 * gl_FragCoord.y + 1.0; color = vec4(dFdx(f), dFdy(f), fwidth(f), dFdxCoarse(f * f)); }",
    );
    assert!(p.reflection().features.derivatives && p.reflection().features.frag_coord);
    let mut fc = [[0.0f32; glint_glsl::LANES]; 4];
    for q in 0..16 {
        let (qx, qy) = ((q % 4) as f32 * 2.0, (q / 4) as f32 * 2.0);
        for i in 0..4 {
            fc[0][q * 4 + i] = qx + (i % 2) as f32 + 0.5;
            fc[1][q * 4 + i] = qy + (i / 2) as f32 + 0.5;
            fc[3][q * 4 + i] = 1.0;
        }
    }
    let b = p.bind(&Default::default()).unwrap();
    let batch = glint_glsl::FragmentBatch {
        lanes: u64::MAX,
        helpers: 0,
        varyings: &[],
        frag_coord: &fc,
        front_facing: 0,
        quads: true,
    };
    let mut out = glint_glsl::FragmentOutput::default();
    p.run_fragment(&b, &batch, &mut glint_glsl::NoHost, &mut out)
        .unwrap();
    for l in 0..64 {
        assert_eq!(
            (out.color[0][l], out.color[1][l], out.color[2][l]),
            (3.0, -2.0, 5.0),
            "lane {l}"
        );
        // coarse d/dx of f² over the quad's top row: f(x+1)² − f(x)²
        let q = l / 4 * 4;
        let f = |k: usize| 3.0 * fc[0][k] - 2.0 * fc[1][k] + 1.0;
        assert_eq!(
            out.color[3][l],
            f(q + 1) * f(q + 1) - f(q) * f(q),
            "lane {l}"
        );
    }
    // a batch without quads refuses a shader that needs derivatives
    let batch = glint_glsl::FragmentBatch {
        quads: false,
        ..batch
    };
    let e = p
        .run_fragment(&b, &batch, &mut glint_glsl::NoHost, &mut out)
        .unwrap_err();
    assert!(e.to_string().contains("dFdx"), "{e}");
}
