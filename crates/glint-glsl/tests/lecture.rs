//! The lecture's four shaders, copied verbatim into scenes/shaders/, run
//! on hand-chosen inputs and compared with the lecture's equations
//! evaluated here in f32 (same operation order as GLSL's definitions).
#![allow(
    clippy::needless_range_loop,
    clippy::type_complexity,
    invalid_from_utf8
)]

mod common;
use common::*;
use glint_glsl::{Interpolation, NoHost, Program, Value};

fn mat4_cols(m: [[f32; 4]; 4]) -> Value {
    Value::Mat(m.iter().map(|c| c.to_vec()).collect())
}
fn mat3_cols(m: [[f32; 3]; 3]) -> Value {
    Value::Mat(m.iter().map(|c| c.to_vec()).collect())
}
fn mv3(m: &[[f32; 3]; 3], v: [f32; 3]) -> [f32; 3] {
    std::array::from_fn(|r| m[0][r] * v[0] + m[1][r] * v[1] + m[2][r] * v[2])
}
fn mv4(m: &[[f32; 4]; 4], v: [f32; 4]) -> [f32; 4] {
    std::array::from_fn(|r| m[0][r] * v[0] + m[1][r] * v[1] + m[2][r] * v[2] + m[3][r] * v[3])
}
fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn normalize(a: [f32; 3]) -> [f32; 3] {
    let l = dot(a, a).sqrt();
    a.map(|x| x / l)
}

// a rotation about z by 30° plus a translation (model-view), a projection
const MV: [[f32; 4]; 4] = [
    [0.8660254, 0.5, 0.0, 0.0],
    [-0.5, 0.8660254, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.3, -0.2, -5.0, 1.0],
];
const P: [[f32; 4]; 4] = [
    [1.2, 0.0, 0.0, 0.0],
    [0.0, 1.6, 0.0, 0.0],
    [0.0, 0.0, -1.002, -1.0],
    [0.0, 0.0, -0.2002, 0.0],
];
const NM: [[f32; 3]; 3] = [
    [0.8660254, 0.5, 0.0],
    [-0.5, 0.8660254, 0.0],
    [0.0, 0.0, 1.0],
];

#[test]
fn gouraud_pair_matches_the_equation() {
    let p = Program::compile(shader("gouraud.vert"), shader("gouraud.frag"))
        .unwrap_or_else(|e| panic!("{e}"));
    let r = p.reflection();
    assert_eq!(
        r.attributes
            .iter()
            .map(|a| a.name.as_str())
            .collect::<Vec<_>>(),
        ["aVertexPosition", "aVertexNormal"]
    );
    assert_eq!(r.varyings.len(), 1);
    assert_eq!(r.varyings[0].interpolation, Interpolation::Smooth);
    let l = normalize([0.0, 1.0, 0.5]);
    let (ia, ip, ka, kd) = ([0.3f32; 3], [0.5f32; 3], [1.0, 0.3, 0.0], [1.0, 0.3, 0.0]);
    let u = uniforms(&[
        ("uMVMatrix", mat4_cols(MV)),
        ("uPMatrix", mat4_cols(P)),
        ("uNMatrix", mat3_cols(NM)),
        ("L", v3(l)),
        ("Ia", v3(ia)),
        ("Ip", v3(ip)),
        ("Ka", v3(ka)),
        ("Kd", v3(kd)),
    ]);
    let bound = p.bind(&u).unwrap();
    let pos = [[0.0f32, 0.0, 0.0], [1.0, 2.0, -1.0], [-0.5, 0.25, 3.0]];
    let nrm = [[0.0f32, 0.0, 2.0], [0.3, 0.9, 0.1], [0.0, -1.0, 0.0]];
    let ps: Vec<f32> = pos.iter().flatten().copied().collect();
    let ns: Vec<f32> = nrm.iter().flatten().copied().collect();
    let out = p.run_vertex(&bound, &[&ps, &ns], 3).unwrap();
    for i in 0..3 {
        let eye = mv4(&MV, [pos[i][0], pos[i][1], pos[i][2], 1.0]);
        let clip = mv4(&P, eye);
        for c in 0..4 {
            assert!(
                close(out.position[i][c], clip[c], 1e-6),
                "vertex {i} gl_Position[{c}]"
            );
        }
        let n = mv3(&NM, normalize(nrm[i]));
        let d = dot(n, l).max(0.0);
        for c in 0..3 {
            let want = ka[c] * ia[c] + kd[c] * ip[c] * d;
            assert!(
                close(out.varyings[i * 3 + c], want, 1e-6),
                "vertex {i} colour {c}: {} vs {want}",
                out.varyings[i * 3 + c]
            );
        }
    }
    // the fragment shader passes the colour through with alpha 1
    let (col, discarded) = run_frag(&p, &u, &[vec![0.25, 0.5, 0.75]]);
    assert_eq!(col[0], [0.25, 0.5, 0.75, 1.0]);
    assert_eq!(discarded, 0);
}

#[test]
fn phong_pair_matches_the_equation() {
    let p = Program::compile(shader("phong.vert"), shader("phong.frag"))
        .unwrap_or_else(|e| panic!("{e}"));
    let r = p.reflection();
    let names: Vec<&str> = r.varyings.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(
        names,
        ["vertNormalEye", "vertPositionEye", "lightSourcePositionEye"]
    );
    assert_eq!(r.varying_components, 11);
    let light = [2.0f32, 3.0, 1.0];
    let (ia, is, id) = ([0.2f32, 0.2, 0.2], [0.9f32, 0.8, 0.7], [0.6f32, 0.6, 0.5]);
    let (ka, ks, kd, s) = (
        [1.0f32, 0.3, 0.0],
        [0.5f32, 0.5, 0.5],
        [0.8f32, 0.4, 0.1],
        25.0f32,
    );
    let u = uniforms(&[
        ("uMVMMatrix", mat4_cols(MV)),
        ("uPMMatrix", mat4_cols(P)),
        ("uNMatrix", mat3_cols(NM)),
        ("uLightSourcePosition", v3(light)),
        ("Ia", v3(ia)),
        ("Is", v3(is)),
        ("Id", v3(id)),
        ("Ka", v3(ka)),
        ("Ks", v3(ks)),
        ("Kd", v3(kd)),
        ("s", Value::Float(s)),
    ]);
    let bound = p.bind(&u).unwrap();
    let pos = [0.5f32, -0.25, 0.0];
    let nrm = [0.1f32, 0.2, 1.0];
    let out = p.run_vertex(&bound, &[&pos, &nrm], 1).unwrap();
    let eye = mv4(&MV, [pos[0], pos[1], pos[2], 1.0]);
    let leye = mv4(&MV, [light[0], light[1], light[2], 1.0]);
    let neye = mv3(&NM, normalize(nrm));
    let want: Vec<f32> = neye.iter().chain(&eye).chain(&leye).copied().collect();
    for (c, (&g, &w)) in out.varyings.iter().zip(&want).enumerate() {
        assert!(close(g, w, 1e-6), "varying component {c}: {g} vs {w}");
    }
    // fragment: known eye-space vectors (here: the vertex outputs themselves,
    // plus a second lane with hand-picked ones)
    let lane2 = vec![0.0, 0.0, 1.0, 0.1, 0.2, -3.0, 1.0, 1.0, 2.0, -1.0, 1.0];
    let (col, _) = run_frag(&p, &u, &[want.clone(), lane2.clone()]);
    for (lane, v) in [want, lane2].iter().enumerate() {
        let (nv, pv, lv) = ([v[0], v[1], v[2]], [v[3], v[4], v[5]], [v[7], v[8], v[9]]);
        let l = normalize([lv[0] - pv[0], lv[1] - pv[1], lv[2] - pv[2]]);
        let n = normalize(nv);
        let dnl = dot(n, l).max(0.0);
        let vv = normalize(pv.map(|x| -x));
        let nl = l.map(|x| -x);
        let t = 2.0 * dot(n, nl);
        let rr: [f32; 3] = std::array::from_fn(|c| nl[c] - t * n[c]);
        let drv = dot(rr, vv).max(0.0).powf(s);
        for c in 0..3 {
            let w = ka[c] * ia[c] + kd[c] * id[c] * dnl + ks[c] * is[c] * drv;
            assert!(
                close(col[lane][c], w, 1e-6),
                "lane {lane} channel {c}: {} vs {w}",
                col[lane][c]
            );
        }
        assert_eq!(col[lane][3], 1.0);
    }
    let _ = NoHost;
}
