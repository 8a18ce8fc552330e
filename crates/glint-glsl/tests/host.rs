//! The Host paths: texture sampling, `texelFetch`, `textureSize` and the
//! glint visibility built-ins, against mock hosts (a procedural texture
//! that records every request, a plane occluder), checking both what the
//! shader asks for (coordinates, levels and derivatives per lane, the
//! lane mask) and what it does with the answers. Every program runs
//! optimized and straightforward; the results must be bit-identical.
#![allow(
    clippy::needless_range_loop,
    clippy::type_complexity,
    clippy::large_enum_variant
)]

mod common;
use common::*;
use glint_glsl::host::Lanes;
use glint_glsl::{
    AttributeData, FetchRequest, FragmentBatch, FragmentOutput, Host, HostError, LANES, Lod,
    Options, Program, SampleRequest, Source, Value,
};

/// What a mock host was asked.
#[derive(Clone, Debug, PartialEq)]
enum Call {
    Sample {
        unit: u32,
        mask: u64,
        u: Lanes,
        v: Lanes,
        lod: LodSeen,
    },
    Fetch {
        unit: u32,
        mask: u64,
        x: [i32; LANES],
        y: [i32; LANES],
        lod: [i32; LANES],
    },
    Size {
        unit: u32,
        lod: i32,
    },
    Visibility {
        dir: bool,
        mask: u64,
    },
}

#[derive(Clone, Debug, PartialEq)]
enum LodSeen {
    Implicit(Option<[Lanes; 4]>),
    Bias(Lanes, Option<[Lanes; 4]>),
    Level(Lanes),
    Gradient([Lanes; 4]),
}

fn seen(l: &Lod<'_>) -> LodSeen {
    let d = |d: &Option<[&Lanes; 4]>| d.map(|d| d.map(|x| *x));
    match l {
        Lod::Implicit(x) => LodSeen::Implicit(d(x)),
        Lod::Bias(b, x) => LodSeen::Bias(**b, d(x)),
        Lod::Level(x) => LodSeen::Level(**x),
        Lod::Gradient(g) => LodSeen::Gradient(g.map(|x| *x)),
    }
}

/// A procedural texture: rgba = (u + 10·unit, v, lod summary, 1). The
/// level summary is the explicit level, the bias, or Σ of the four
/// derivatives (−1 when there are none). Texel (x, y) of level `lod` is
/// (x, y, lod, unit); level `lod` of unit `u` is (64 >> lod) × (32 >> lod).
/// A plane occluder: the square |x|, |y| < 1 at z = 0.
#[derive(Default)]
struct Mock {
    calls: Vec<Call>,
}

fn crosses_square(from: [f32; 3], dir: [f32; 3], t_max: f32) -> bool {
    if dir[2] == 0.0 {
        return false;
    }
    let t = -from[2] / dir[2];
    if !(t > 0.0 && t < t_max) {
        return false;
    }
    let (x, y) = (from[0] + t * dir[0], from[1] + t * dir[1]);
    x.abs() < 1.0 && y.abs() < 1.0
}

fn lanes3(v: [&Lanes; 3], l: usize) -> [f32; 3] {
    [v[0][l], v[1][l], v[2][l]]
}

impl Host for Mock {
    fn sample_texture(&mut self, req: &SampleRequest<'_>, out: &mut [Lanes; 4]) {
        self.calls.push(Call::Sample {
            unit: req.unit,
            mask: req.mask,
            u: *req.u,
            v: *req.v,
            lod: seen(&req.lod),
        });
        for l in 0..LANES {
            let summary = match &req.lod {
                Lod::Implicit(None) => -1.0,
                Lod::Implicit(Some(d)) => d[0][l] + d[1][l] + d[2][l] + d[3][l],
                Lod::Bias(b, _) => b[l],
                Lod::Level(x) => x[l],
                Lod::Gradient(g) => g[0][l] + g[1][l] + g[2][l] + g[3][l],
            };
            out[0][l] = req.u[l] + 10.0 * req.unit as f32;
            out[1][l] = req.v[l];
            out[2][l] = summary;
            out[3][l] = 1.0;
        }
    }
    fn visibility(&mut self, mask: u64, from: [&Lanes; 3], to: [&Lanes; 3], out: &mut Lanes) {
        self.calls.push(Call::Visibility { dir: false, mask });
        for l in 0..LANES {
            let (p, q) = (lanes3(from, l), lanes3(to, l));
            let d = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
            out[l] = if crosses_square(p, d, 1.0) { 0.0 } else { 1.0 };
        }
    }
    fn visibility_dir(&mut self, mask: u64, from: [&Lanes; 3], dir: [&Lanes; 3], out: &mut Lanes) {
        self.calls.push(Call::Visibility { dir: true, mask });
        for l in 0..LANES {
            let (p, d) = (lanes3(from, l), lanes3(dir, l));
            out[l] = if crosses_square(p, d, f32::INFINITY) {
                0.0
            } else {
                1.0
            };
        }
    }
    fn fetch_texel(
        &mut self,
        req: &FetchRequest<'_>,
        out: &mut [Lanes; 4],
    ) -> Result<(), HostError> {
        self.calls.push(Call::Fetch {
            unit: req.unit,
            mask: req.mask,
            x: *req.x,
            y: *req.y,
            lod: *req.lod,
        });
        for l in 0..LANES {
            out[0][l] = req.x[l] as f32;
            out[1][l] = req.y[l] as f32;
            out[2][l] = req.lod[l] as f32;
            out[3][l] = req.unit as f32;
        }
        Ok(())
    }
    fn texture_size(&mut self, unit: u32, lod: i32) -> Result<[i32; 2], HostError> {
        self.calls.push(Call::Size { unit, lod });
        if !(0..6).contains(&lod) {
            return Err(HostError(format!("no level {lod}")));
        }
        Ok([64 >> lod, 32 >> lod])
    }
}

/// A host with only the required methods (no texelFetch, no textureSize).
struct Minimal;
impl Host for Minimal {
    fn sample_texture(&mut self, _: &SampleRequest<'_>, out: &mut [Lanes; 4]) {
        *out = [[0.5; LANES]; 4];
    }
    fn visibility(&mut self, _: u64, _: [&Lanes; 3], _: [&Lanes; 3], out: &mut Lanes) {
        *out = [1.0; LANES];
    }
    fn visibility_dir(&mut self, _: u64, _: [&Lanes; 3], _: [&Lanes; 3], out: &mut Lanes) {
        *out = [1.0; LANES];
    }
}

const VS: &str =
    "#version 300 es\nin vec4 p;\nout float x;\nvoid main() { gl_Position = p; x = p.x; }\n";

/// gl_FragCoord for 16 real 2×2 quads (a 8×8 block) at pixel centres.
fn quad_coords() -> [[f32; LANES]; 4] {
    let mut fc = [[0.0f32; LANES]; 4];
    for q in 0..16 {
        let (qx, qy) = ((q % 4) as f32 * 2.0, (q / 4) as f32 * 2.0);
        for i in 0..4 {
            fc[0][q * 4 + i] = qx + (i % 2) as f32 + 0.5;
            fc[1][q * 4 + i] = qy + (i / 2) as f32 + 0.5;
            fc[3][q * 4 + i] = 1.0;
        }
    }
    fc
}

/// Runs `fs` (after a 300 es header declaring `in float x; out vec4 c;`)
/// over 64 lanes with x = lane / 64, quad coordinates, `lanes` executing;
/// both optimized and straightforward. Returns the colours and the calls
/// (checked equal between the two).
fn run(fs: &str, u: &[(&str, Value)], lanes: u64, quads: bool) -> ([[f32; LANES]; 4], Vec<Call>) {
    let fs = format!("#version 300 es\nprecision highp float;\nin float x;\nout vec4 c;\n{fs}");
    let mut results = Vec::new();
    for opts in [Options::default(), Options::straightforward()] {
        let p = Program::compile_with(Source::new("t.vert", VS), Source::new("t.frag", &fs), opts)
            .unwrap_or_else(|e| panic!("{e}\n{fs}"));
        assert!(p.reflection().features.texture || fs.contains("glint_"));
        let b = p.bind(&uniforms(u)).unwrap_or_else(|e| panic!("{e}"));
        let xs = [std::array::from_fn::<f32, LANES, _>(|l| l as f32 / 64.0)];
        let fc = quad_coords();
        let batch = FragmentBatch {
            lanes,
            helpers: 0,
            varyings: &xs,
            frag_coord: &fc,
            front_facing: u64::MAX,
            quads,
        };
        let mut host = Mock::default();
        let mut out = FragmentOutput::default();
        p.run_fragment(&b, &batch, &mut host, &mut out)
            .unwrap_or_else(|e| panic!("{e}"));
        results.push((out.color, host.calls));
    }
    let bits = |c: &[[f32; LANES]; 4]| c.map(|ch| ch.map(f32::to_bits));
    assert_eq!(
        bits(&results[0].0),
        bits(&results[1].0),
        "optimized vs straightforward\n{fs}"
    );
    assert_eq!(results[0].1, results[1].1, "host calls differ\n{fs}");
    results.swap_remove(0)
}

fn sampler(unit: u32) -> Value {
    Value::Sampler(unit)
}

#[test]
fn implicit_lod_gets_the_quad_derivatives_of_uv() {
    let fs = "uniform sampler2D t;\nvoid main() { vec2 uv = gl_FragCoord.xy * vec2(0.125, 0.25) + vec2(x, 0.0); c = texture(t, uv); }";
    let (col, calls) = run(fs, &[("t", sampler(2))], u64::MAX, true);
    let fc = quad_coords();
    let [
        Call::Sample {
            unit,
            mask,
            u,
            v,
            lod,
        },
    ] = &calls[..]
    else {
        panic!("one sample call expected: {calls:?}")
    };
    assert_eq!((*unit, *mask), (2, u64::MAX));
    let LodSeen::Implicit(Some(d)) = lod else {
        panic!("implicit lod with derivatives expected: {lod:?}")
    };
    for l in 0..LANES {
        let x = l as f32 / 64.0;
        assert_eq!(u[l], fc[0][l] * 0.125 + x, "u lane {l}");
        assert_eq!(v[l], fc[1][l] * 0.25, "v lane {l}");
        // fine derivatives per quad row/column (lanes 4q..4q+3: (x,y),(x+1,y),(x,y+1),(x+1,y+1))
        let q = l / 4 * 4;
        let (row, column) = ((l % 4) / 2, l % 2);
        let du_dx = u[q + 2 * row + 1] - u[q + 2 * row];
        let du_dy = u[q + 2 + column] - u[q + column];
        assert_eq!(
            [d[0][l], d[1][l], d[2][l], d[3][l]],
            [du_dx, 0.0, du_dy, 0.25]
        );
        assert_eq!(
            col_at(&col, l),
            [u[l] + 20.0, v[l], du_dx + du_dy + 0.25, 1.0]
        );
    }
    // without real quads there are no derivatives (the ray tracer's case)
    let (col, calls) = run(fs, &[("t", sampler(2))], u64::MAX, false);
    assert!(matches!(
        &calls[..],
        [Call::Sample {
            lod: LodSeen::Implicit(None),
            ..
        }]
    ));
    assert_eq!(col[2], [-1.0; LANES]);
}

fn col_at(c: &[[f32; LANES]; 4], l: usize) -> [f32; 4] {
    [c[0][l], c[1][l], c[2][l], c[3][l]]
}

#[test]
fn divergent_samples_ask_only_for_their_lanes() {
    let fs = "uniform sampler2D t;\nvoid main() { c = vec4(7.0); if (x > 0.5) { c = texture(t, vec2(x, 1.0 - x)); } }";
    let lanes = u64::MAX >> 3; // the last three lanes do not execute
    let (col, calls) = run(fs, &[("t", sampler(0))], lanes, true);
    let want: u64 = (0..LANES)
        .filter(|&l| l as f32 / 64.0 > 0.5)
        .fold(0, |m, l| m | 1 << l)
        & lanes;
    let [Call::Sample { mask, .. }] = &calls[..] else {
        panic!("{calls:?}")
    };
    assert_eq!(*mask, want);
    for l in 0..61 {
        let x = l as f32 / 64.0;
        let w = if x > 0.5 {
            [x, 1.0 - x, col[2][l], 1.0]
        } else {
            [7.0; 4]
        };
        assert_eq!(col_at(&col, l), w, "lane {l}");
    }
    // no lane takes the branch: the host is not called
    let fs = "uniform sampler2D t;\nvoid main() { c = vec4(7.0); if (x > 2.0) { c = texture(t, vec2(x)); } }";
    let (_, calls) = run(fs, &[("t", sampler(0))], u64::MAX, true);
    assert!(calls.is_empty(), "{calls:?}");
}

#[test]
fn bias_level_and_gradient_reach_the_host_per_lane() {
    let tu = [("t", sampler(1))];
    let (col, calls) = run(
        "uniform sampler2D t;\nvoid main() { c = texture(t, vec2(x), x * 3.0 - 1.0); }",
        &tu,
        u64::MAX,
        true,
    );
    let [
        Call::Sample {
            lod: LodSeen::Bias(b, Some(_)),
            ..
        },
    ] = &calls[..]
    else {
        panic!("{calls:?}")
    };
    for l in 0..LANES {
        let x = l as f32 / 64.0;
        assert_eq!(b[l], x * 3.0 - 1.0);
        assert_eq!(col[2][l], x * 3.0 - 1.0);
    }
    let (_, calls) = run(
        "uniform sampler2D t;\nvoid main() { c = textureLod(t, vec2(0.5), x * 8.0); }",
        &tu,
        u64::MAX,
        true,
    );
    let [
        Call::Sample {
            lod: LodSeen::Level(lv),
            u,
            ..
        },
    ] = &calls[..]
    else {
        panic!("{calls:?}")
    };
    assert!((0..LANES).all(|l| lv[l] == l as f32 / 64.0 * 8.0 && u[l] == 0.5));
    let (_, calls) = run(
        "uniform sampler2D t;\nvoid main() { c = textureGrad(t, vec2(x), vec2(x, 2.0), vec2(3.0, -x)); }",
        &tu,
        u64::MAX,
        true,
    );
    let [
        Call::Sample {
            lod: LodSeen::Gradient(g),
            ..
        },
    ] = &calls[..]
    else {
        panic!("{calls:?}")
    };
    for l in 0..LANES {
        let x = l as f32 / 64.0;
        assert_eq!([g[0][l], g[1][l], g[2][l], g[3][l]], [x, 2.0, 3.0, -x]);
    }
    // textureProj divides by q before the lookup
    let (_, calls) = run(
        "uniform sampler2D t;\nvoid main() { c = textureProj(t, vec3(x, 1.0, 2.0)); }",
        &tu,
        u64::MAX,
        true,
    );
    let [Call::Sample { u: pu, v: pv, .. }] = &calls[..] else {
        panic!("{calls:?}")
    };
    assert!((0..LANES).all(|l| pu[l] == (l as f32 / 64.0) / 2.0 && pv[l] == 0.5));
}

#[test]
fn two_samplers_use_their_bound_units() {
    let fs = "uniform sampler2D a;\nuniform sampler2D b;\nvoid main() { c = texture(a, vec2(x)) + texture(b, vec2(x)); }";
    let (col, calls) = run(fs, &[("a", sampler(3)), ("b", sampler(5))], u64::MAX, true);
    let units: Vec<u32> = calls
        .iter()
        .map(|c| match c {
            Call::Sample { unit, .. } => *unit,
            _ => panic!("{c:?}"),
        })
        .collect();
    assert_eq!(units, [3, 5]);
    for l in 0..LANES {
        let x = l as f32 / 64.0;
        assert_eq!(col[0][l], (x + 30.0) + (x + 50.0));
    }
}

#[test]
fn texel_fetch_and_texture_size() {
    let fs = "uniform sampler2D t;\nvoid main() { ivec2 s = textureSize(t, int(x * 3.0));\n  vec4 f = texelFetch(t, ivec2(int(x * 8.0), 3), 1);\n  c = vec4(float(s.x), float(s.y), f.x + f.y * 10.0 + f.z * 100.0, f.w); }";
    let (col, calls) = run(fs, &[("t", sampler(4))], u64::MAX, true);
    // textureSize: one call per distinct level, in lane order
    let sizes: Vec<&Call> = calls
        .iter()
        .filter(|c| matches!(c, Call::Size { .. }))
        .collect();
    assert_eq!(
        sizes,
        [
            &Call::Size { unit: 4, lod: 0 },
            &Call::Size { unit: 4, lod: 1 },
            &Call::Size { unit: 4, lod: 2 }
        ]
    );
    let Some(Call::Fetch {
        unit,
        mask,
        x,
        y,
        lod,
    }) = calls.iter().find(|c| matches!(c, Call::Fetch { .. }))
    else {
        panic!("{calls:?}")
    };
    assert_eq!((*unit, *mask), (4, u64::MAX));
    for l in 0..LANES {
        let xv = l as f32 / 64.0;
        let level = (xv * 3.0) as i32;
        assert_eq!((x[l], y[l], lod[l]), ((xv * 8.0) as i32, 3, 1));
        assert_eq!(
            col_at(&col, l),
            [
                (64 >> level) as f32,
                (32 >> level) as f32,
                (xv * 8.0).trunc() + 30.0 + 100.0,
                4.0
            ],
            "lane {l}"
        );
    }
}

#[test]
fn a_host_that_cannot_answer_stops_the_run_at_the_call() {
    for (fs, want) in [
        (
            "uniform sampler2D t;\nvoid main() {\n  c = texelFetch(t, ivec2(1, 2), 0); }",
            "t.frag:7:7: texelFetch: this backend does not provide texelFetch",
        ),
        (
            "uniform sampler2D t;\nvoid main() {\n  c = vec4(float(textureSize(t, 0).x)); }",
            "t.frag:7:18: textureSize: this backend does not provide textureSize",
        ),
    ] {
        let fs = format!("#version 300 es\nprecision highp float;\nin float x;\nout vec4 c;\n{fs}");
        let p = compile(VS, &fs);
        let b = p.bind(&uniforms(&[("t", sampler(0))])).unwrap();
        let (xs, fc) = ([[0.0f32; LANES]], quad_coords());
        let batch = FragmentBatch {
            lanes: u64::MAX,
            helpers: 0,
            varyings: &xs,
            frag_coord: &fc,
            front_facing: 0,
            quads: true,
        };
        let e = p
            .run_fragment(&b, &batch, &mut Minimal, &mut FragmentOutput::default())
            .unwrap_err();
        assert_eq!(e.to_string(), want);
    }
    // a level the mock refuses
    let fs = "#version 300 es\nprecision highp float;\nin float x;\nout vec4 c;\nuniform sampler2D t;\nvoid main() { c = vec4(float(textureSize(t, 9).x)); }";
    let p = compile(VS, fs);
    let b = p.bind(&uniforms(&[("t", sampler(0))])).unwrap();
    let (xs, fc) = ([[0.0f32; LANES]], quad_coords());
    let batch = FragmentBatch {
        lanes: 1,
        helpers: 0,
        varyings: &xs,
        frag_coord: &fc,
        front_facing: 0,
        quads: true,
    };
    let e = p
        .run_fragment(
            &b,
            &batch,
            &mut Mock::default(),
            &mut FragmentOutput::default(),
        )
        .unwrap_err();
    assert_eq!(e.to_string(), "t.frag:6:30: textureSize: no level 9");
}

#[test]
fn es100_texture2d_and_the_vertex_stage_sample_through_the_host() {
    // WebGL 1: texture2D with and without bias
    let vs = "attribute vec2 uv;\nvarying vec2 vUv;\nuniform sampler2D h;\nvarying float hgt;\nvoid main() { vUv = uv; hgt = texture2D(h, uv).x; gl_Position = vec4(uv, 0.0, 1.0); }\n";
    let fs = "precision mediump float;\nvarying vec2 vUv;\nvarying float hgt;\nuniform sampler2D t;\nvoid main() { gl_FragColor = texture2D(t, vUv) + texture2D(t, vUv, 2.0) * hgt; }\n";
    for opts in [Options::default(), Options::straightforward()] {
        let p = Program::compile_with(Source::new("t.vert", vs), Source::new("t.frag", fs), opts)
            .unwrap_or_else(|e| panic!("{e}"));
        let b = p
            .bind(&uniforms(&[("h", sampler(7)), ("t", sampler(1))]))
            .unwrap();
        // vertex stage: 70 vertices (a full batch and a partial one)
        let n = 70;
        let us: Vec<f32> = (0..n).map(|i| i as f32 * 0.01).collect();
        let vs_: Vec<f32> = (0..n).map(|i| 1.0 - i as f32 * 0.01).collect();
        let comps = [&us[..], &vs_[..]];
        let mut host = Mock::default();
        let out = p
            .run_vertex_soa(&b, &[AttributeData::Planar(&comps)], n, &mut host)
            .unwrap();
        let masks: Vec<(u64, &LodSeen)> = host
            .calls
            .iter()
            .map(|c| match c {
                Call::Sample {
                    unit: 7, mask, lod, ..
                } => (*mask, lod),
                _ => panic!("{c:?}"),
            })
            .collect();
        assert_eq!(masks.len(), 2);
        assert_eq!((masks[0].0, masks[1].0), (u64::MAX, (1 << 6) - 1));
        // implicit lod in a vertex shader is level 0
        assert!(matches!(masks[0].1, LodSeen::Level(l) if l.iter().all(|&x| x == 0.0)));
        let r = p.reflection();
        let hgt = r.varyings.iter().find(|v| v.name == "hgt").unwrap().offset;
        for i in 0..n {
            assert_eq!(out.varyings[hgt][i], us[i] + 70.0, "vertex {i}");
        }
        // fragment stage: implicit, then biased
        let mut v = vec![[0.0f32; LANES]; r.varying_components];
        let vuv = r.varyings.iter().find(|v| v.name == "vUv").unwrap().offset;
        for l in 0..LANES {
            v[vuv][l] = l as f32 * 0.015;
            v[vuv + 1][l] = 0.5;
            v[hgt][l] = 2.0;
        }
        let fc = quad_coords();
        let batch = FragmentBatch {
            lanes: u64::MAX,
            helpers: 0,
            varyings: &v,
            frag_coord: &fc,
            front_facing: 0,
            quads: true,
        };
        let mut host = Mock::default();
        let mut o = FragmentOutput::default();
        p.run_fragment(&b, &batch, &mut host, &mut o).unwrap();
        assert!(matches!(
            &host.calls[..],
            [
                Call::Sample {
                    lod: LodSeen::Implicit(Some(_)),
                    ..
                },
                Call::Sample {
                    lod: LodSeen::Bias(_, _),
                    ..
                }
            ]
        ));
        for l in 0..LANES {
            let uu = l as f32 * 0.015;
            assert_eq!(o.color[0][l], (uu + 10.0) + (uu + 10.0) * 2.0);
        }
    }
}

#[test]
fn visibility_built_ins_ask_the_host_and_use_its_answer() {
    // p sweeps x across the occluder at z = 1; the light is below it
    let fs = "void main() {\n  vec3 p = vec3(x * 4.0 - 2.0, 0.5, 1.0);\n  float a = glint_visibility(p, vec3(0.0, 0.0, -1.0));\n  float b = 2.0;\n  if (x < 0.5) { b = glint_visibility_dir(p, vec3(0.0, 0.0, -1.0)); }\n  c = vec4(a, b, 0.0, 1.0); }";
    let (col, calls) = run(fs, &[], u64::MAX, true);
    let half: u64 = (0..32).fold(0, |m, l| m | 1 << l);
    assert_eq!(
        calls,
        [
            Call::Visibility {
                dir: false,
                mask: u64::MAX
            },
            Call::Visibility {
                dir: true,
                mask: half
            }
        ]
    );
    for l in 0..LANES {
        let x = l as f32 / 64.0;
        let px = x * 4.0 - 2.0;
        // segment to (0, 0, −1): crosses z = 0 at t = 0.5, at (px / 2, 0.25)
        let seg_blocked = (px + 0.5 * (0.0 - px)).abs() < 1.0;
        let ray_blocked = px.abs() < 1.0;
        let b = if x < 0.5 {
            if ray_blocked { 0.0 } else { 1.0 }
        } else {
            2.0
        };
        assert_eq!(
            [col[0][l], col[1][l]],
            [if seg_blocked { 0.0 } else { 1.0 }, b],
            "lane {l}"
        );
    }
    let p = frag_program(
        &["x"],
        "void main() { color = vec4(glint_visibility(vec3(x), vec3(0.0))); }",
    );
    assert_eq!(
        p.reflection().features.glint_builtins,
        [glint_glsl::GlintBuiltin::Visibility]
    );
}
