//! What the criterion benchmarks share: the mesh sizes, the image size,
//! the scenes (built once, outside every timed closure) and criterion's
//! settings.
//!
//! Environment:
//! - `GLINT_BENCH_MAX_TRIANGLES` (default 100000): the largest mesh. The
//!   sizes are the icosphere sizes 20·4^n from 5,120 up to it; for the big
//!   meshes run e.g. `GLINT_BENCH_MAX_TRIANGLES=6000000 cargo bench`
//!   (up to 5.2M triangles; tens of minutes and a few GB).
//! - `GLINT_BENCH_RES` (default 256): the side of the square image of the
//!   ray and render benchmarks.
#![allow(dead_code)]

use std::time::Duration;

use criterion::Criterion;
use glint::geometry::Geometry;
use glint::scene::Scene;
use glint::workload::{BenchMesh, MeshKind, bench_scene};

fn env_number(name: &str, default: usize) -> usize {
    match std::env::var(name) {
        Ok(v) => v.trim().parse().unwrap_or_else(|_| {
            panic!("{name}={v:?} is not a whole number");
        }),
        Err(_) => default,
    }
}

/// The largest mesh in triangles.
pub fn max_triangles() -> usize {
    env_number("GLINT_BENCH_MAX_TRIANGLES", 100_000)
}

/// The side of the square image.
pub fn resolution() -> u32 {
    env_number("GLINT_BENCH_RES", 256).clamp(1, 16384) as u32
}

/// The mesh sizes: 20·4^n triangles, n = 4, 5, .., up to [`max_triangles`].
pub fn sizes() -> Vec<usize> {
    (4..=11u32)
        .map(|n| 20usize << (2 * n))
        .filter(|&s| s <= max_triangles())
        .collect()
}

/// One benchmark input: a mesh in the benchmark scene and its geometry.
pub struct Input {
    pub kind: MeshKind,
    pub triangles: usize,
    pub scene: Scene,
    pub geometry: Geometry,
}

impl Input {
    /// "smooth/5120": the benchmark id's parameter.
    pub fn id(&self) -> String {
        format!("{}/{}", self.kind, self.triangles)
    }
}

/// Every mesh kind at every size, smallest first.
pub fn inputs() -> Vec<Input> {
    let res = resolution();
    let mut out = Vec::new();
    for size in sizes() {
        for kind in MeshKind::ALL {
            let mesh = BenchMesh::new(kind, size);
            let triangles = mesh.triangles();
            let scene = bench_scene(mesh.data, res, res);
            let geometry = Geometry::from_scene(&scene);
            out.push(Input {
                kind,
                triangles,
                scene,
                geometry,
            });
        }
    }
    out
}

/// Few samples and short runs: the machine is shared and the inputs large.
pub fn config() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .configure_from_args()
}
