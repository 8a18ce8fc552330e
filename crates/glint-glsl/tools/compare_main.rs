//! Old against new glint-glsl in one binary (see compare_main.sh): the
//! lecture's Phong program, 1 thread, median of interleaved rounds.
//! Both crates get the same inputs; the checksums show they agree.

use std::collections::HashMap;
use std::time::Instant;

const VS: &str = include_str!("phong.vert");
const FS: &str = include_str!("phong.frag");
const LANES: usize = 64;
const FRAGMENTS: usize = 1 << 20;
const VERTICES: usize = 500_000;
const ROUNDS: usize = 7;

fn mat(cols: usize, s: f32) -> Vec<Vec<f32>> {
    (0..cols)
        .map(|c| {
            (0..cols)
                .map(|r| match (c, r) {
                    _ if c == r => s,
                    (3, 2) => -5.0,
                    (1, 0) => 0.25,
                    _ => 0.1 * (cols == 3) as u8 as f32,
                })
                .collect()
        })
        .collect()
}

fn uniform_list() -> Vec<(&'static str, Vec<Vec<f32>>)> {
    vec![
        ("uMVMMatrix", mat(4, 1.0)),
        ("uPMMatrix", mat(4, 1.5)),
        ("uNMatrix", mat(3, 1.0)),
        ("uLightSourcePosition", vec![vec![2.0, 3.0, 1.0]]),
        ("Ia", vec![vec![0.2; 3]]),
        ("Is", vec![vec![0.9, 0.8, 0.7]]),
        ("Id", vec![vec![0.6, 0.6, 0.5]]),
        ("Ka", vec![vec![1.0, 0.3, 0.0]]),
        ("Ks", vec![vec![0.5; 3]]),
        ("Kd", vec![vec![0.8, 0.4, 0.1]]),
        ("s", vec![vec![25.0]]),
    ]
}

macro_rules! value_map {
    ($krate:ident) => {{
        let mut m = HashMap::new();
        for (k, v) in uniform_list() {
            let val = if v.len() > 1 {
                $krate::Value::Mat(v)
            } else if v[0].len() == 1 {
                $krate::Value::Float(v[0][0])
            } else {
                $krate::Value::Vec(v[0].clone())
            };
            m.insert(k.to_string(), val);
        }
        m
    }};
}

fn fragment_inputs() -> Vec<Vec<[f32; LANES]>> {
    (0..16)
        .map(|b| {
            let mut batch = vec![[0.0f32; LANES]; 11];
            for l in 0..LANES {
                let t = (b * LANES + l) as f32 * 0.013;
                let vals = [t.sin(), t.cos(), 1.0, 0.1 * t.cos(), 0.2 * t.sin(), -3.0, 1.0, 2.0, 3.0, -4.0, 1.0];
                for (c, v) in vals.iter().enumerate() {
                    batch[c][l] = *v;
                }
            }
            batch
        })
        .collect()
}

macro_rules! frag_run {
    ($krate:ident, $p:expr, $inputs:expr) => {{
        let u = value_map!($krate);
        let bound = $p.bind(&u).unwrap();
        let mut runner = $p.fragment_runner(&bound);
        let fc = [[0.5f32; LANES]; 4];
        let mut out = $krate::FragmentOutput::default();
        let mut sum = 0u64;
        let t = Instant::now();
        for i in 0..FRAGMENTS / LANES {
            let batch = $krate::FragmentBatch {
                lanes: u64::MAX,
                helpers: 0,
                varyings: &$inputs[i % $inputs.len()],
                frag_coord: &fc,
                front_facing: u64::MAX,
                quads: true,
            };
            runner.run_fragment(&batch, &mut $krate::NoHost, &mut out).unwrap();
            for ch in 0..4 {
                sum = sum.wrapping_mul(31).wrapping_add(out.color[ch][i % LANES].to_bits() as u64);
            }
        }
        (t.elapsed().as_nanos() as f64 / FRAGMENTS as f64, sum)
    }};
}

macro_rules! vert_run {
    ($krate:ident, $p:expr, $pos:expr, $nrm:expr) => {{
        let u = value_map!($krate);
        let bound = $p.bind(&u).unwrap();
        let t = Instant::now();
        let out = $p.vertex_runner(&bound).run_vertex(&[&$pos[..], &$nrm[..]], VERTICES).unwrap();
        let ns = t.elapsed().as_nanos() as f64 / VERTICES as f64;
        let sum = out
            .varyings
            .iter()
            .chain(out.position.iter().flatten())
            .fold(0u64, |s, x| s.wrapping_mul(31).wrapping_add(x.to_bits() as u64));
        (ns, sum)
    }};
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let po = old::Program::compile(old::Source::new("phong.vert", VS), old::Source::new("phong.frag", FS)).unwrap();
    let pn = new::Program::compile(new::Source::new("phong.vert", VS), new::Source::new("phong.frag", FS)).unwrap();
    let inputs = fragment_inputs();
    let pos: Vec<f32> = (0..VERTICES * 3).map(|i| (i as f32 * 0.001).sin()).collect();
    let nrm: Vec<f32> = (0..VERTICES * 3).map(|i| (i as f32 * 0.002).cos()).collect();
    let planar = |s: &[f32]| -> Vec<Vec<f32>> { (0..3).map(|c| s.iter().skip(c).step_by(3).copied().collect()).collect() };
    let (ppos, pnrm) = (planar(&pos), planar(&nrm));
    let pr: Vec<&[f32]> = ppos.iter().map(|c| &c[..]).collect();
    let nr: Vec<&[f32]> = pnrm.iter().map(|c| &c[..]).collect();
    let mut soa_out = new::VertexOutputSoa::new(pn.reflection().varying_components, VERTICES);
    let mut t: [Vec<f64>; 5] = Default::default();
    let mut ck = [0u64; 5];
    for _ in 0..ROUNDS {
        let r = frag_run!(old, po, inputs);
        t[0].push(r.0);
        ck[0] = r.1;
        let r = frag_run!(new, pn, inputs);
        t[1].push(r.0);
        ck[1] = r.1;
        let r = vert_run!(old, po, pos, nrm);
        t[2].push(r.0);
        ck[2] = r.1;
        let r = vert_run!(new, pn, pos, nrm);
        t[3].push(r.0);
        ck[3] = r.1;
        let u = value_map!(new);
        let bound = pn.bind(&u).unwrap();
        let attrs = [new::AttributeData::Planar(&pr), new::AttributeData::Planar(&nr)];
        let t0 = Instant::now();
        pn.vertex_runner(&bound).run_vertex_soa(&attrs, 0, soa_out.as_mut(), &mut new::NoHost).unwrap();
        t[4].push(t0.elapsed().as_nanos() as f64 / VERTICES as f64);
        let mut sum = 0u64;
        for c in soa_out.varyings.iter().chain(&soa_out.position) {
            for x in c {
                sum = sum.wrapping_add(x.to_bits() as u64);
            }
        }
        ck[4] = sum;
    }
    let m: Vec<f64> = t.into_iter().map(median).collect();
    println!("the lecture's Phong program, 1 thread, median of {ROUNDS} interleaved rounds");
    println!("phong.frag, {FRAGMENTS} fragments in 64-lane batches:");
    println!("  old  {:7.2} ns/fragment (checksum {:016x})", m[0], ck[0]);
    println!("  new  {:7.2} ns/fragment (checksum {:016x})   {:.2}x faster", m[1], ck[1], m[0] / m[1]);
    println!("phong.vert, {VERTICES} vertices:");
    println!("  old  run_vertex      {:7.2} ns/vertex (checksum {:016x})", m[2], ck[2]);
    println!("  new  run_vertex      {:7.2} ns/vertex (checksum {:016x})   {:.2}x faster", m[3], ck[3], m[2] / m[3]);
    println!("  new  run_vertex_soa  {:7.2} ns/vertex (planar in/out, reused output)   {:.2}x faster", m[4], m[2] / m[4]);
}
