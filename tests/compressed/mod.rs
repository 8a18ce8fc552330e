//! Shared by the compressed-geometry tests: the test models, GLB
//! unpacking and repacking (to make hostile variants), and matching two
//! models' world-space triangles up to order.

#![allow(dead_code)] // each test file uses its part

use std::path::{Path, PathBuf};

use glint::scene::gltf::{self, GltfModel, GltfOptions};
use glint::{Mat4, Vec3};
use serde_json::Value;

/// tests/data/compressed/NAME.
pub fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/compressed")
        .join(name)
}

/// The uncompressed original of a test model (`knot` or `parts`).
pub fn original(model: &str) -> PathBuf {
    match model {
        "knot" => Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/meshes/knot.glb"),
        m => data(&format!("{m}.glb")),
    }
}

pub fn load(path: &Path) -> GltfModel {
    gltf::load(path, &GltfOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// A GLB taken apart: its JSON and its BIN chunk.
pub struct Glb {
    pub json: Value,
    pub bin: Vec<u8>,
}

impl Glb {
    pub fn read(path: &Path) -> Glb {
        let b = std::fs::read(path).unwrap();
        let le = |at: usize| u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]) as usize;
        let jl = le(12);
        let json = serde_json::from_slice(&b[20..20 + jl]).unwrap();
        let at = 20 + jl;
        let bin = if at + 8 <= b.len() {
            b[at + 8..at + 8 + le(at)].to_vec()
        } else {
            Vec::new()
        };
        Glb { json, bin }
    }

    pub fn bytes(&self) -> Vec<u8> {
        let mut j = serde_json::to_vec(&self.json).unwrap();
        j.resize(j.len().div_ceil(4) * 4, b' ');
        let mut b = self.bin.clone();
        b.resize(b.len().div_ceil(4) * 4, 0);
        let total = 12 + 8 + j.len() + 8 + b.len();
        let mut out = Vec::new();
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(j.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&j);
        out.extend_from_slice(&(b.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&b);
        out
    }

    /// The bytes of bufferView `v` (of the BIN chunk).
    pub fn view(&self, v: usize) -> Vec<u8> {
        let view = &self.json["bufferViews"][v];
        let off = view["byteOffset"].as_u64().unwrap_or(0) as usize;
        let len = view["byteLength"].as_u64().unwrap() as usize;
        self.bin[off..off + len].to_vec()
    }

    /// Appends `bytes` to the BIN chunk as a new bufferView; its index.
    pub fn push_view(&mut self, bytes: &[u8]) -> usize {
        self.bin.resize(self.bin.len().div_ceil(4) * 4, 0);
        let off = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.json["buffers"][0]["byteLength"] = serde_json::json!(self.bin.len());
        let views = self.json["bufferViews"].as_array_mut().unwrap();
        views.push(serde_json::json!({"buffer": 0, "byteOffset": off, "byteLength": bytes.len()}));
        views.len() - 1
    }
}

/// A world-space triangle: corners, corner normals (if any), and its
/// index in the model's triangle order (meshes in order).
#[derive(Debug, Clone)]
pub struct Tri {
    pub p: [Vec3; 3],
    pub n: Option<[Vec3; 3]>,
    pub id: usize,
}

/// Every triangle of the model in world space.
pub fn world_triangles(model: &GltfModel) -> Vec<Tri> {
    let mut out = Vec::new();
    for m in &model.meshes {
        let to_world = |p: Vec3| m.transform.transform_point3(p);
        let normal_matrix =
            Mat4::from_mat3(glam::Mat3::from_mat4(m.transform).inverse().transpose());
        for t in &m.data.triangles {
            let p = t.map(|i| to_world(m.data.positions[i as usize]));
            let n =
                m.data.normals.as_ref().map(|ns| {
                    t.map(|i| normal_matrix.transform_vector3(ns[i as usize]).normalize())
                });
            out.push(Tri {
                p,
                n,
                id: out.len(),
            });
        }
    }
    out
}

/// Whether the triangle has (nearly) no area: encoders drop these.
pub fn degenerate(t: &Tri) -> bool {
    let [a, b, c] = t.p;
    let scale = (b - a).length().max((c - a).length()).max((c - b).length());
    (b - a).cross(c - a).length() <= 1e-7 * scale * scale
}

/// The largest extent of the model's world bounding box.
pub fn extent(tris: &[Tri]) -> f32 {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for p in tris.iter().flat_map(|t| t.p) {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    (hi - lo).max_element()
}

/// What matching found.
#[derive(Debug)]
pub struct Matched {
    /// decoded triangle id -> original triangle id.
    pub to_original: std::collections::HashMap<usize, usize>,
    /// Largest corner distance between matched triangles.
    pub max_position_error: f32,
    /// Largest angle (radians) between matched corner normals.
    pub max_normal_angle: f32,
    /// Original triangles nothing matched (ids).
    pub unmatched: Vec<usize>,
}

/// Matches every triangle of `decoded` to a distinct triangle of
/// `original` whose corners, in the same cyclic order (the winding kept),
/// lie within `tol`; fails naming the first triangle without a partner.
/// Corners may be rotated: encoders reorder vertices and corners.
pub fn match_triangles(original: &[Tri], decoded: &[Tri], tol: f32) -> Result<Matched, String> {
    if original.len() != decoded.len() {
        return Err(format!(
            "{} triangles decoded, {} in the original",
            decoded.len(),
            original.len()
        ));
    }
    match_into(original, decoded, tol)
}

/// [`match_triangles`] that lets originals go unmatched (listed).
pub fn match_into(original: &[Tri], decoded: &[Tri], tol: f32) -> Result<Matched, String> {
    // A grid of centroids with cells wider than the tolerance.
    let cell = (tol * 8.0).max(1e-6);
    let key = |t: &Tri| {
        let c = (t.p[0] + t.p[1] + t.p[2]) / 3.0 / cell;
        (c.x.floor() as i64, c.y.floor() as i64, c.z.floor() as i64)
    };
    let mut grid: std::collections::HashMap<(i64, i64, i64), Vec<usize>> = Default::default();
    for (i, t) in original.iter().enumerate() {
        grid.entry(key(t)).or_default().push(i);
    }
    let mut used = vec![false; original.len()];
    let mut out = Matched {
        to_original: Default::default(),
        max_position_error: 0.0,
        max_normal_angle: 0.0,
        unmatched: Vec::new(),
    };
    for d in decoded {
        let (kx, ky, kz) = key(d);
        let mut best: Option<(usize, usize, f32)> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(list) = grid.get(&(kx + dx, ky + dy, kz + dz)) else {
                        continue;
                    };
                    for &o in list.iter().filter(|&&o| !used[o]) {
                        for r in 0..3 {
                            let err = (0..3)
                                .map(|k| d.p[k].distance(original[o].p[(k + r) % 3]))
                                .fold(0.0f32, f32::max);
                            if err <= tol && best.is_none_or(|b| err < b.2) {
                                best = Some((o, r, err));
                            }
                        }
                    }
                }
            }
        }
        let Some((o, r, err)) = best else {
            return Err(format!(
                "decoded triangle {} {:?} has no original within {tol}",
                d.id, d.p
            ));
        };
        used[o] = true;
        out.to_original.insert(d.id, original[o].id);
        out.max_position_error = out.max_position_error.max(err);
        if let (Some(dn), Some(on)) = (d.n, original[o].n) {
            for k in 0..3 {
                let a = dn[k].angle_between(on[(k + r) % 3]);
                out.max_normal_angle = out.max_normal_angle.max(a);
            }
        }
    }
    out.unmatched = (0..original.len())
        .filter(|&o| !used[o])
        .map(|o| original[o].id)
        .collect();
    Ok(out)
}
