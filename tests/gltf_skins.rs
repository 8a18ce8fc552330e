//! glTF skins and morph targets at the rest pose (issue 11): small GLBs
//! built here whose posed vertices are worked out by hand in the
//! comments; a skinned quad rendered by both backends against the same
//! quad given at its posed positions; and the refusals.

mod compressed;

use std::fs;
use std::path::{Path, PathBuf};

use glint::scene::gltf::{self, GltfModel, GltfOptions};
use glint::{Backend, Mat4, Vec3};
use serde_json::{Value, json};

const FLOAT: u32 = 5126;
const U8: u32 = 5121;
const I16: u32 = 5122;

/// A glTF document under construction with one binary buffer.
struct Model {
    json: Value,
    bin: Vec<u8>,
}

impl Model {
    fn new() -> Model {
        Model {
            json: json!({"asset": {"version": "2.0"}, "bufferViews": [], "accessors": [],
                "meshes": [], "nodes": [], "scene": 0, "scenes": [{"nodes": []}]}),
            bin: Vec::new(),
        }
    }

    fn push(&mut self, key: &str, v: Value) -> usize {
        if self.json.get(key).is_none() {
            self.json[key] = json!([]);
        }
        let a = self.json[key].as_array_mut().unwrap();
        a.push(v);
        a.len() - 1
    }

    fn view(&mut self, bytes: &[u8]) -> usize {
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.bin.resize(self.bin.len().div_ceil(4) * 4, 0);
        self.push(
            "bufferViews",
            json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len()}),
        )
    }

    /// An accessor of `ty` over `values` stored as FLOAT.
    fn floats(&mut self, values: &[f32], ty: &str, per: usize) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|f| f.to_le_bytes()).collect();
        let v = self.view(&bytes);
        self.push(
            "accessors",
            json!({"bufferView": v, "componentType": FLOAT, "count": values.len() / per, "type": ty}),
        )
    }

    fn vec3s(&mut self, p: &[[f32; 3]]) -> usize {
        let flat: Vec<f32> = p.iter().flatten().copied().collect();
        self.floats(&flat, "VEC3", 3)
    }

    fn joints_u8(&mut self, j: &[[u8; 4]]) -> usize {
        let bytes: Vec<u8> = j.iter().flatten().copied().collect();
        let v = self.view(&bytes);
        self.push(
            "accessors",
            json!({"bufferView": v, "componentType": U8, "count": j.len(), "type": "VEC4"}),
        )
    }

    fn root(&mut self, node: usize) {
        self.json["scenes"][0]["nodes"]
            .as_array_mut()
            .unwrap()
            .push(json!(node));
    }

    fn glb(&self) -> Vec<u8> {
        let mut j = self.json.clone();
        j["buffers"] = json!([{"byteLength": self.bin.len()}]);
        let mut js = serde_json::to_vec(&j).unwrap();
        js.resize(js.len().div_ceil(4) * 4, b' ');
        let total = 12 + 8 + js.len() + 8 + self.bin.len();
        let mut out = Vec::new();
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(js.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&js);
        out.extend_from_slice(&(self.bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&self.bin);
        out
    }
}

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("gltf-skins")
        .join(name);
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn try_load(name: &str, m: &Model) -> Result<GltfModel, String> {
    let d = dir(name);
    let p = d.join("m.glb");
    fs::write(&p, m.glb()).unwrap();
    gltf::load(&p, &GltfOptions::default()).map_err(|e| e.to_string())
}

fn load(name: &str, m: &Model) -> GltfModel {
    try_load(name, m).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[track_caller]
fn refused(name: &str, m: &Model, parts: &[&str]) {
    let e = match try_load(name, m) {
        Ok(_) => panic!("{name}: loaded"),
        Err(e) => e,
    };
    assert!(!e.contains('\n'), "{name}: not one line: {e}");
    for p in parts.iter().chain(&["m.glb"]) {
        assert!(e.contains(p), "{name}: {e:?} does not name {p:?}");
    }
}

#[track_caller]
fn near(a: Vec3, b: Vec3) {
    assert!((a - b).abs().max_element() < 1e-5, "{a} is not {b}");
}

#[track_caller]
fn same_direction(a: Vec3, b: Vec3) {
    near(a.normalize(), b.normalize());
}

// ---------------------------------------------------------------------------
// Morph targets.

const BASE: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

/// A triangle with normals (0, 0, 1) and two targets: target 0 moves
/// POSITION by D0 and NORMAL by (1, 0, 0) at vertex 0; target 1 is a
/// sparse accessor without a bufferView (zeros) moving vertex 2 by
/// (0, 4, 0), its NORMAL given as SHORT normalized (16384 = 16384/32767).
fn morph_model(mesh_weights: Option<Value>, node_weights: Option<Value>) -> Model {
    let mut m = Model::new();
    let p = m.vec3s(&BASE);
    let n = m.vec3s(&[[0.0, 0.0, 1.0]; 3]);
    let d0 = m.vec3s(&[[0.0, 0.0, 2.0], [2.0, 0.0, 0.0], [0.0, 0.0, 0.0]]);
    let n0 = m.vec3s(&[[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]);
    let idx = m.view(&[2]);
    // 4.0f32 is 0x4080_0000: the sparse value (0, 4, 0).
    let val = m.view(&[0, 0, 0, 0, 0, 0, 0x80, 0x40, 0, 0, 0, 0]);
    let d1 = m.push(
        "accessors",
        json!({"componentType": FLOAT, "count": 3, "type": "VEC3",
            "sparse": {"count": 1, "indices": {"bufferView": idx, "componentType": U8},
                "values": {"bufferView": val}}}),
    );
    let nv = m.view(&[0, 0, 0, 64, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]);
    let n1 = m.push(
        "accessors",
        json!({"bufferView": nv, "componentType": I16, "normalized": true, "count": 3, "type": "VEC3"}),
    );
    let mut mesh = json!({"primitives": [{"attributes": {"POSITION": p, "NORMAL": n},
        "targets": [{"POSITION": d0, "NORMAL": n0}, {"POSITION": d1, "NORMAL": n1}]}]});
    if let Some(w) = mesh_weights {
        mesh["weights"] = w;
    }
    let mesh = m.push("meshes", mesh);
    let mut node = json!({"mesh": mesh, "translation": [5.0, 0.0, 0.0]});
    if let Some(w) = node_weights {
        node["weights"] = w;
    }
    let node = m.push("nodes", node);
    m.root(node);
    m
}

#[test]
fn morph_targets_at_their_default_weights() {
    // mesh.weights [0.5, 0]: base + 0.5·D0 = (0,0,1), (2,0,0), (0,1,0);
    // normals (0,0,1) + 0.5·(1,0,0) at vertex 0. The node's transform stays.
    let g = load(
        "morph-mesh-weights",
        &morph_model(Some(json!([0.5, 0.0])), None),
    );
    let mesh = &g.meshes[0];
    assert_eq!(
        mesh.transform,
        Mat4::from_translation(Vec3::new(5.0, 0.0, 0.0))
    );
    let want = [[0.0, 0.0, 1.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]].map(Vec3::from);
    assert_eq!(mesh.data.positions, want);
    let normals = mesh.data.normals.as_ref().unwrap();
    assert_eq!(normals[0], Vec3::new(0.5, 0.0, 1.0));
    assert_eq!(normals[1], Vec3::Z);

    // node.weights [0.25, 1] override: base + 0.25·D0 + D1 (sparse: vertex
    // 2 moves by (0, 4, 0), 0x4080 0000 = 4.0): (0,0,0.5), (1.5,0,0),
    // (0,5,0); vertex 0's normal (0.25, 16384/32767, 1).
    let g = load(
        "morph-node-weights",
        &morph_model(Some(json!([0.5, 0.0])), Some(json!([0.25, 1.0]))),
    );
    let d = &g.meshes[0].data;
    let want = [[0.0, 0.0, 0.5], [1.5, 0.0, 0.0], [0.0, 5.0, 0.0]].map(Vec3::from);
    assert_eq!(d.positions, want);
    let n0 = d.normals.as_ref().unwrap()[0];
    assert_eq!(n0, Vec3::new(0.25, 16384.0 / 32767.0, 1.0));
    assert!(g.warnings.is_empty(), "{:?}", g.warnings);
}

#[test]
fn zero_weights_read_no_target_accessor() {
    // Target 0's bufferView is moved past the end of the buffer: reading
    // it would be refused. With weights zero (given or absent) the base
    // shape loads as is.
    for (name, w) in [("absent", None), ("zeros", Some(json!([0.0, 0.0])))] {
        let mut m = morph_model(w, None);
        m.json["bufferViews"][2]["byteOffset"] = json!(1 << 20);
        let g = load(&format!("morph-zero-{name}"), &m);
        assert_eq!(g.meshes[0].data.positions, BASE.map(Vec3::from));
    }
    let mut m = morph_model(Some(json!([1.0, 0.0])), None);
    m.json["bufferViews"][2]["byteOffset"] = json!(1 << 20);
    refused("morph-read", &m, &["bufferViews[2]"]);
}

#[test]
fn morph_refusals_name_the_item() {
    refused(
        "weights-count",
        &morph_model(Some(json!([0.5])), None),
        &["meshes[0].weights", "1 weights", "2 morph targets"],
    );
    refused(
        "node-weights-count",
        &morph_model(None, Some(json!([0.5, 0.5, 0.5]))),
        &["nodes[0].weights", "3 weights"],
    );
    refused(
        "weights-infinite",
        &morph_model(None, Some(json!([1e39, 0.0]))),
        &["nodes[0].weights", "not finite"],
    );
    let mut m = morph_model(Some(json!([1.0, 0.0])), None);
    m.json["accessors"][2]["count"] = json!(2u64 << 30);
    refused(
        "target-count",
        &m,
        &[
            "targets[0].POSITION",
            "accessors[2]",
            "2147483648",
            "POSITION",
        ],
    );
    let mut m = morph_model(Some(json!([1.0, 0.0])), None);
    m.json["accessors"][2]["componentType"] = json!(U8);
    refused(
        "target-format",
        &m,
        &["accessors[2]", "targets[0].POSITION", "BYTE"],
    );
}

// ---------------------------------------------------------------------------
// Skins.

/// Joint 0 (nodes[1]) at T(1,2,3); joint 1 (nodes[2], its child) at
/// T(0,1,0)·Rz(90°)·S(2,1,1). IBM0 = T(0,0,−3), IBM1 = T(0,−1,0). So
/// J0·p = p + (1,2,0) and J1·p = T(1,3,3)·Rz90·S·(p − (0,1,0)) =
/// (2 − y, 2x + 3, z + 3). The mesh node (nodes[0]) has a translation of
/// 100 and a scale of 3 that glTF says to ignore; the joints are not in
/// the scene.
fn skinned_triangle() -> Model {
    let mut m = Model::new();
    let p = m.vec3s(&BASE);
    let n = m.vec3s(&[[0.0, 0.0, 1.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0]]);
    let j = m.joints_u8(&[[0, 1, 0, 0], [0, 1, 0, 0], [0, 1, 0, 0]]);
    let w = m.floats(
        &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.5, 0.0, 0.0],
        "VEC4",
        4,
    );
    let ibm0 = Mat4::from_translation(Vec3::new(0.0, 0.0, -3.0));
    let ibm1 = Mat4::from_translation(Vec3::new(0.0, -1.0, 0.0));
    let mut mats = ibm0.to_cols_array().to_vec();
    mats.extend(ibm1.to_cols_array());
    let ibm = m.floats(&mats, "MAT4", 16);
    let mesh = m.push(
        "meshes",
        json!({"primitives": [{"attributes": {"POSITION": p, "NORMAL": n, "JOINTS_0": j, "WEIGHTS_0": w}}]}),
    );
    let s = std::f32::consts::FRAC_1_SQRT_2;
    m.push(
        "nodes",
        json!({"mesh": mesh, "skin": 0, "translation": [100.0, 0.0, 0.0], "scale": [3.0, 3.0, 3.0]}),
    );
    m.push(
        "nodes",
        json!({"translation": [1.0, 2.0, 3.0], "children": [2]}),
    );
    m.push(
        "nodes",
        json!({"translation": [0.0, 1.0, 0.0], "rotation": [0.0, 0.0, s, s], "scale": [2.0, 1.0, 1.0]}),
    );
    m.push(
        "skins",
        json!({"joints": [1, 2], "inverseBindMatrices": ibm}),
    );
    m.root(0);
    m
}

#[test]
fn a_two_joint_skin_at_its_rest_pose() {
    let g = load("skin", &skinned_triangle());
    assert!(g.warnings.is_empty(), "{:?}", g.warnings);
    let mesh = &g.meshes[0];
    // The node's own transform is ignored: the vertices are in world space.
    assert_eq!(mesh.transform, Mat4::IDENTITY);
    let p = &mesh.data.positions;
    // v0 (0,0,0), weights 1/0: J0 → (1,2,0).
    near(p[0], Vec3::new(1.0, 2.0, 0.0));
    // v1 (1,0,0), weights 0/1: J1 → (2, 5, 3).
    near(p[1], Vec3::new(2.0, 5.0, 3.0));
    // v2 (0,1,0), 0.5/0.5: J0 → (1,3,0), J1 → (1,3,3); the mean (1,3,1.5).
    near(p[2], Vec3::new(1.0, 3.0, 1.5));
    let n = mesh.data.normals.as_ref().unwrap();
    // v0: J0's 3×3 is I: (0,0,1).
    same_direction(n[0], Vec3::Z);
    // v1: (Rz90·S)^−T = Rz90·S⁻¹: (1,1,0) → S⁻¹ (0.5,1,0) → Rz90 (−1,0.5,0)
    // (M itself would give (−1,2,0)).
    same_direction(n[1], Vec3::new(-1.0, 0.5, 0.0));
    // v2: M's xy block A = ½(I + Rz90·S) = [[0.5, −0.5], [1, 0.5]], det
    // 0.75, A^−T = [[0.5, −1], [0.5, 0.5]]/0.75: (1,0) → (0.5, 0.5)/0.75
    // (M itself would give (0.5, 1)).
    same_direction(n[2], Vec3::new(1.0, 1.0, 0.0));
}

#[test]
fn skins_without_inverse_bind_matrices_and_refusals() {
    // Without IBMs: J0·p = p + (1,2,3); v0 → (1,2,3).
    let mut m = skinned_triangle();
    m.json["skins"][0]
        .as_object_mut()
        .unwrap()
        .remove("inverseBindMatrices");
    let g = load("skin-no-ibm", &m);
    near(g.meshes[0].data.positions[0], Vec3::new(1.0, 2.0, 3.0));

    let mut m = skinned_triangle();
    m.json["skins"][0]["joints"] = json!([1]);
    refused(
        "joint-range",
        &m,
        &["accessors[2]", "element 0", "joint 1", "1 joints"],
    );

    let mut m = skinned_triangle();
    m.json["accessors"][4]["count"] = json!(1);
    refused(
        "ibm-short",
        &m,
        &[
            "skins[0].inverseBindMatrices",
            "accessors[4]",
            "1 matrices for 2 joints",
        ],
    );

    let mut m = skinned_triangle();
    m.json["nodes"][2]["children"] = json!([1]);
    refused("joint-cycle", &m, &["nodes[", "cycle"]);

    let mut m = skinned_triangle();
    let o = m.json["meshes"][0]["primitives"][0]["attributes"]
        .as_object_mut()
        .unwrap();
    o.remove("WEIGHTS_0");
    refused("no-weights", &m, &["meshes[0].primitives[0]", "WEIGHTS_0"]);

    // All weights zero: M = 0 puts every vertex at the origin (three.js
    // draws it so); the normals have no transform and stay as stored.
    let mut m = skinned_triangle();
    let zeros = m.floats(&[0.0; 12], "VEC4", 4);
    m.json["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = json!(zeros);
    let g = load("zero-weights", &m);
    let d = &g.meshes[0].data;
    assert!(
        d.positions.iter().all(|p| *p == Vec3::ZERO),
        "{:?}",
        d.positions
    );
    let stored = [Vec3::Z, Vec3::new(1.0, 1.0, 0.0), Vec3::X];
    assert_eq!(d.normals.as_deref(), Some(&stored[..]));
    assert!(
        g.warnings
            .iter()
            .any(|w| w.contains("meshes[0].primitives[0]")
                && w.contains("3 vertices have a singular skinning matrix")),
        "{:?}",
        g.warnings
    );
    // Joint 0 flattens z (scale 0, then its translation z = 3): M is
    // singular; a normal with a z part becomes the flattened shape's, +z,
    // by M's cofactors; one without (in the flattened plane) has none to
    // give and stays as stored.
    let mut m = skinned_triangle();
    m.json["nodes"][1]["scale"] = json!([1.0, 1.0, 0.0]);
    let w = m.floats(
        &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        "VEC4",
        4,
    );
    m.json["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = json!(w);
    let g = load("flat-joint", &m);
    let d = &g.meshes[0].data;
    let normals = d.normals.as_ref().unwrap();
    assert_eq!(normals[0].normalize(), Vec3::Z);
    assert_eq!(normals[1..], stored[1..]);
    assert!(d.positions.iter().all(|p| p.z == 3.0), "{:?}", d.positions);

    let mut m = skinned_triangle();
    let nan = m.floats(&[f32::NAN; 12], "VEC4", 4);
    m.json["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = json!(nan);
    refused(
        "nan-weights",
        &m,
        &[&format!("accessors[{nan}]"), "WEIGHTS_0", "not finite"],
    );

    let mut m = skinned_triangle();
    m.json["skins"][0]["joints"] = json!(vec![1; (1 << 16) + 1]);
    refused("many-joints", &m, &["skins[0].joints", "65537 joints"]);
}

// ---------------------------------------------------------------------------
// The whole path, rendered.

/// A quad in the z = 0 plane, corners (±1, ±1), with normals +z, skinned
/// by two joints given as matrices (exact: 0, ±1 entries): joint 0 the
/// identity, joint 1 a quarter turn about x, (x, y, z) → (x, −z, y),
/// then a shift of (0, 0, 1). The left corners follow joint 0, the right
/// ones joint 1 (right top: 0.5/0.5). Posed: (−1,1,0), (−1,−1,0) stay;
/// (1,−1,0) → (1, 0, −1+1) = (1, 0, 0); (1,1,0): ½·(1,1,0) + ½·(1,0,2) =
/// (1, 0.5, 1). Normals: joint 0's +z; joint 1 turns +z to (0, −1, 0);
/// the blend's 3×3 ½(I + Rx) has inverse transpose ∝ [[1,0,0],[0,1,−1],
/// [0,1,1]]ᵀ... applied to +z: (0, −1, 1)/… (direction (0, −1, 1)).
fn skinned_quad() -> Model {
    let mut m = Model::new();
    let corners = [
        [-1.0, 1.0, 0.0],
        [-1.0, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
    ];
    let p = m.vec3s(&corners);
    let n = m.vec3s(&[[0.0, 0.0, 1.0]; 4]);
    let j = m.joints_u8(&[[0, 1, 0, 0]; 4]);
    let w = m.floats(
        &[
            1., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 0., 0.5, 0.5, 0., 0.,
        ],
        "VEC4",
        4,
    );
    let idx: Vec<u8> = [0u16, 1, 2, 0, 2, 3]
        .iter()
        .flat_map(|i| i.to_le_bytes())
        .collect();
    let iv = m.view(&idx);
    let ia = m.push(
        "accessors",
        json!({"bufferView": iv, "componentType": 5123, "count": 6, "type": "SCALAR"}),
    );
    let mesh = m.push(
        "meshes",
        json!({"primitives": [{"attributes": {"POSITION": p, "NORMAL": n, "JOINTS_0": j, "WEIGHTS_0": w}, "indices": ia}]}),
    );
    m.push(
        "nodes",
        json!({"mesh": mesh, "skin": 0, "scale": [0.25, 0.25, 0.25]}),
    );
    m.push("nodes", json!({}));
    // Column major: x → (1,0,0), y → (0,0,1), z → (0,−1,0), t = (0,0,1).
    m.push(
        "nodes",
        json!({"matrix": [1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 0, 1, 1]}),
    );
    m.push("skins", json!({"joints": [1, 2]}));
    m.root(0);
    m.root(1);
    m
}

/// The posed quad, given directly.
fn posed_quad() -> Model {
    let mut m = Model::new();
    let p = m.vec3s(&[
        [-1.0, 1.0, 0.0],
        [-1.0, -1.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 0.5, 1.0],
    ]);
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let n = m.vec3s(&[
        [0.0, 0.0, 1.0],
        [0.0, 0.0, 1.0],
        [0.0, -1.0, 0.0],
        [0.0, -s, s],
    ]);
    let idx: Vec<u8> = [0u16, 1, 2, 0, 2, 3]
        .iter()
        .flat_map(|i| i.to_le_bytes())
        .collect();
    let iv = m.view(&idx);
    let ia = m.push(
        "accessors",
        json!({"bufferView": iv, "componentType": 5123, "count": 6, "type": "SCALAR"}),
    );
    let mesh = m.push(
        "meshes",
        json!({"primitives": [{"attributes": {"POSITION": p, "NORMAL": n}, "indices": ia}]}),
    );
    m.push("nodes", json!({"mesh": mesh}));
    m.root(0);
    m
}

#[test]
fn a_skinned_quad_renders_like_the_posed_quad_in_both_backends() {
    let d = dir("render");
    fs::write(d.join("skinned.glb"), skinned_quad().glb()).unwrap();
    fs::write(d.join("posed.glb"), posed_quad().glb()).unwrap();
    let scene = |mesh: &str| {
        format!(
            "[camera]\nposition = [0.6, 0.8, 4.0]\ntarget = [0.0, 0.2, 0.3]\n\
             [[lights]]\ntype = \"point\"\nposition = [1.0, 2.0, 5.0]\n\
             [[objects]]\nmesh = \"{mesh}\"\ntranslation = [0.0, 0.1, 0.0]\n"
        )
    };
    let load = |name: &str, mesh: &str| {
        let p = d.join(name);
        fs::write(&p, scene(mesh)).unwrap();
        glint::scene::load(&p, Default::default()).unwrap().scene
    };
    let a = load("a.toml", "skinned.glb");
    let b = load("b.toml", "posed.glb");
    for backend in [Backend::RayTrace, Backend::Raster] {
        for shading in [glint::ShadingModel::Flat, glint::ShadingModel::Phong] {
            let s = glint::RenderSettings {
                width: 64,
                height: 48,
                backend,
                shading,
                ..a.render.settings()
            };
            let ia = glint::render(&a, &s).unwrap().image;
            let ib = glint::render(&b, &s).unwrap().image;
            let lit = ia.rgb.iter().filter(|c| c.max_element() > 0.05).count();
            assert!(lit > 300, "{backend:?}: the quad covers {lit} pixels");
            let worst = ia
                .rgb
                .iter()
                .zip(&ib.rgb)
                .map(|(x, y)| (*x - *y).abs().max_element())
                .fold(0.0f32, f32::max);
            assert!(
                worst < 1e-4,
                "{backend:?} {shading:?}: pixels differ by {worst}"
            );
        }
    }
}

// ---------------------------------------------------------------------------
// Draco.

#[test]
fn a_skinned_draco_primitive_whose_stream_holds_its_joints_is_drawn_unposed() {
    // The knot's Draco primitive with JOINTS_0/WEIGHTS_0 mapped into its
    // stream (which glint's decoder does not give) and a skin whose joint
    // would move it: it stays as today, placed by its node, with a warning.
    let path = compressed::data("knot-draco.glb");
    let plain = compressed::load(&path);
    let mut g = compressed::Glb::read(&path);
    let n = g.json["accessors"][2]["count"].clone();
    let acc = g.json["accessors"].as_array_mut().unwrap();
    acc.push(json!({"componentType": U8, "count": n, "type": "VEC4"}));
    acc.push(json!({"componentType": FLOAT, "count": n, "type": "VEC4"}));
    let prim = &mut g.json["meshes"][0]["primitives"][0];
    prim["attributes"]["JOINTS_0"] = json!(3);
    prim["attributes"]["WEIGHTS_0"] = json!(4);
    let ext = &mut prim["extensions"]["KHR_draco_mesh_compression"]["attributes"];
    ext["JOINTS_0"] = json!(7);
    ext["WEIGHTS_0"] = json!(8);
    g.json["nodes"][0]["skin"] = json!(0);
    g.json["nodes"][0]["translation"] = json!([0.0, 0.0, 7.0]);
    g.json["nodes"]
        .as_array_mut()
        .unwrap()
        .push(json!({"translation": [50.0, 0.0, 0.0]}));
    g.json["skins"] = json!([{"joints": [1]}]);
    let d = dir("draco-skin");
    let p = d.join("m.glb");
    fs::write(&p, g.bytes()).unwrap();
    let m = gltf::load(&p, &GltfOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        m.meshes[0].transform,
        Mat4::from_translation(Vec3::new(0.0, 0.0, 7.0))
    );
    assert_eq!(m.meshes[0].data.positions, plain.meshes[0].data.positions);
    assert!(
        m.warnings.iter().any(|w| w.contains("m.glb")
            && w.contains("meshes[0] (\"knot\").primitives[0]")
            && w.contains("Draco stream")
            && w.contains("unposed")),
        "{:?}",
        m.warnings
    );
}
