//! glTF loader and GLB writer: round trips, render equality with the
//! built-in primitives, every supported layout, hand-computed placements,
//! and every refusal with the culprit it must name.
//!
//! Fixtures are built here: glTF JSON with serde_json, GLBs packed by hand.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::fs;
use std::path::{Path, PathBuf};

use glint::camera::Camera;
use glint::scene::glb::{GlbMesh, glb_bytes, write_glb};
use glint::scene::gltf::{self, GltfModel, GltfOptions};
use glint::scene::{LightKind, Material, MeshData};
use glint::{Mat4, Vec3};
use serde_json::{Value, json};

// ---------------------------------------------------------------------------
// The largest single allocation of the current thread, to show that a
// hostile count is refused before its memory is asked for.

struct Tracking;

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Tracking {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.with(|l| l.set(l.get().max(layout.size())));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST.with(|l| l.set(l.get().max(new_size)));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Tracking = Tracking;

fn largest_allocation_during<T>(f: impl FnOnce() -> T) -> (T, usize) {
    LARGEST.with(|l| l.set(0));
    let out = f();
    (out, LARGEST.with(Cell::get))
}

// ---------------------------------------------------------------------------
// Fixture building.

const FLOAT: u32 = 5126;
const U8: u32 = 5121;
const U16: u32 = 5123;
const U32: u32 = 5125;

/// A glTF document under construction with one binary buffer.
struct Model {
    json: Value,
    bin: Vec<u8>,
}

impl Model {
    fn new() -> Self {
        Model {
            json: json!({"asset": {"version": "2.0"}, "bufferViews": [], "accessors": [], "meshes": [], "nodes": []}),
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

    fn view(&mut self, bytes: &[u8], stride: Option<usize>) -> usize {
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.bin.resize(self.bin.len().div_ceil(4) * 4, 0);
        let mut v = json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len()});
        if let Some(s) = stride {
            v["byteStride"] = json!(s);
        }
        self.push("bufferViews", v)
    }

    fn accessor(&mut self, view: usize, component: u32, count: usize, ty: &str) -> usize {
        self.push(
            "accessors",
            json!({"bufferView": view, "componentType": component, "count": count, "type": ty}),
        )
    }

    fn vec3s(&mut self, p: &[[f32; 3]]) -> usize {
        let bytes: Vec<u8> = p.iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
        let v = self.view(&bytes, None);
        let a = self.accessor(v, FLOAT, p.len(), "VEC3");
        let lo = (0..3)
            .map(|k| p.iter().map(|q| q[k]).fold(f32::INFINITY, f32::min))
            .collect::<Vec<_>>();
        let hi = (0..3)
            .map(|k| p.iter().map(|q| q[k]).fold(f32::NEG_INFINITY, f32::max))
            .collect::<Vec<_>>();
        if lo.iter().chain(&hi).all(|x| x.is_finite()) {
            self.json["accessors"][a]["min"] = json!(lo);
            self.json["accessors"][a]["max"] = json!(hi);
        }
        a
    }

    fn indices(&mut self, idx: &[u32], component: u32) -> usize {
        let bytes: Vec<u8> = match component {
            U8 => idx.iter().map(|&i| i as u8).collect(),
            U16 => idx.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect(),
            _ => idx.iter().flat_map(|&i| i.to_le_bytes()).collect(),
        };
        let v = self.view(&bytes, None);
        self.accessor(v, component, idx.len(), "SCALAR")
    }

    /// A mesh of one primitive and a node holding it, listed in scene 0.
    fn primitive(&mut self, primitive: Value) -> usize {
        let m = self.push("meshes", json!({"primitives": [primitive]}));
        let n = self.push("nodes", json!({"mesh": m}));
        self.root(n);
        n
    }

    fn root(&mut self, node: usize) {
        if self.json.get("scenes").is_none() {
            self.json["scenes"] = json!([{"nodes": []}]);
            self.json["scene"] = json!(0);
        }
        self.json["scenes"][0]["nodes"]
            .as_array_mut()
            .unwrap()
            .push(json!(node));
    }

    /// The triangle (0,0,0), (1,0,0), (0,1,0) (and more vertices if given).
    fn triangle(positions: &[[f32; 3]]) -> Model {
        let mut m = Model::new();
        let p = m.vec3s(positions);
        m.primitive(json!({"attributes": {"POSITION": p}}));
        m
    }

    fn finish(&self, uri: Option<&str>) -> Value {
        let mut j = self.json.clone();
        for key in ["bufferViews", "accessors", "meshes", "nodes"] {
            if j[key].as_array().is_some_and(Vec::is_empty) {
                j.as_object_mut().unwrap().remove(key);
            }
        }
        if !self.bin.is_empty() {
            j["buffers"] = json!([{"byteLength": self.bin.len()}]);
            if let Some(u) = uri {
                j["buffers"][0]["uri"] = json!(u);
            }
        }
        j
    }

    fn glb(&self) -> Vec<u8> {
        pack_glb(&serde_json::to_vec(&self.finish(None)).unwrap(), &self.bin)
    }

    fn gltf_embedded(&self) -> Vec<u8> {
        let uri = format!("data:application/octet-stream;base64,{}", base64(&self.bin));
        serde_json::to_vec(&self.finish(Some(&uri))).unwrap()
    }

    fn gltf_external(&self, uri: &str) -> Vec<u8> {
        serde_json::to_vec(&self.finish(Some(uri))).unwrap()
    }
}

fn pack_glb(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let mut j = json.to_vec();
    j.resize(j.len().div_ceil(4) * 4, b' ');
    let mut b = bin.to_vec();
    b.resize(b.len().div_ceil(4) * 4, 0);
    let total = 12 + 8 + j.len() + if b.is_empty() { 0 } else { 8 + b.len() };
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&j);
    if !b.is_empty() {
        out.extend_from_slice(&(b.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&b);
    }
    out
}

fn base64(data: &[u8]) -> String {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in data.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("gltf-tests")
        .join(name);
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, bytes).unwrap();
    p
}

const STRICT: GltfOptions = GltfOptions {
    allow_outside_files: false,
};
const LENIENT: GltfOptions = GltfOptions {
    allow_outside_files: true,
};

fn load(path: &Path) -> GltfModel {
    gltf::load(path, &STRICT).unwrap_or_else(|e| panic!("{e}"))
}

/// Loads `bytes` as `name` in a fresh folder and returns the error text.
fn refusal(test: &str, name: &str, bytes: &[u8]) -> String {
    let d = dir(test);
    let p = write(&d, name, bytes);
    match gltf::load(&p, &STRICT) {
        Ok(_) => panic!("{test}: loaded"),
        Err(e) => e.to_string(),
    }
}

#[track_caller]
fn assert_names(message: &str, parts: &[&str]) {
    // `GLINT_SHOW_MESSAGES=1 cargo test --test gltf -- --nocapture` lists them.
    if std::env::var_os("GLINT_SHOW_MESSAGES").is_some() {
        eprintln!("MESSAGE {message}");
    }
    for p in parts {
        assert!(
            message.contains(p),
            "message {message:?} does not name {p:?}"
        );
    }
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-5
}

const TRI: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

// ---------------------------------------------------------------------------
// Writer round trips and render equality.

fn orange() -> Material {
    Material {
        name: "orange".into(),
        ka: Vec3::new(0.9, 0.25, 0.05),
        kd: Vec3::new(1.0, 0.3, 0.1),
        ks: Vec3::new(0.7, 0.7, 0.65),
        shininess: 37.5,
    }
}

#[test]
fn writer_round_trip_is_exact() {
    let ball = glint::primitives::icosphere(1.3, 2);
    let mut bare = glint::primitives::torus(1.0, 0.3, 12, 8);
    bare.normals = None;
    let m = orange();
    let placed = Mat4::from_scale_rotation_translation(
        Vec3::new(1.0, 2.0, 0.5),
        glam::Quat::from_axis_angle(Vec3::new(1.0, 1.0, 0.0).normalize(), 0.7),
        Vec3::new(0.1, -3.0, 7.25),
    );
    let d = dir("round_trip");
    let path = d.join("two.glb");
    write_glb(
        &path,
        &[
            GlbMesh::new(&ball).with_name("ball").with_material(&m),
            GlbMesh::new(&bare).with_transform(placed),
        ],
    )
    .unwrap();
    // The gltf crate's own validation accepts the file.
    gltf_crate_validates(&fs::read(&path).unwrap());
    let model = load(&path);
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
    assert_eq!(model.meshes.len(), 2);
    let (a, b) = (&model.meshes[0], &model.meshes[1]);
    // The loader reads only the attributes a material uses: an untextured
    // material, no TEXCOORD sets.
    let (mut ball, mut bare) = (ball, bare);
    ball.uvs.clear();
    bare.uvs.clear();
    assert_eq!(a.data, ball);
    assert_eq!(a.name, "ball/0");
    assert_eq!(a.transform, Mat4::IDENTITY);
    assert_eq!(model.materials[a.material], m);
    assert_eq!(b.data, bare);
    assert_eq!(b.transform, placed);
    // No material: the scene format's default, appended.
    assert_eq!(model.materials[b.material], Material::default());
    assert_eq!(model.materials.len(), 2);
}

fn gltf_crate_validates(bytes: &[u8]) {
    if let Err(e) = ::gltf::Gltf::from_slice(bytes) {
        panic!("the gltf crate refuses the file: {e:?}");
    }
}

#[test]
fn writer_output_is_valid_gltf_even_when_empty() {
    gltf_crate_validates(&glb_bytes(&[]));
    let empty = MeshData::default();
    let bytes = glb_bytes(&[GlbMesh::new(&empty).with_name("nothing")]);
    gltf_crate_validates(&bytes);
    let d = dir("writer_empty");
    let model = load(&write(&d, "e.glb", &bytes));
    assert!(model.meshes.is_empty());
}

fn render_pair(scene_a: &str, scene_b: &str, files: &[(&str, Vec<u8>)], test: &str) {
    let d = dir(test);
    for (name, bytes) in files {
        write(&d, name, bytes);
    }
    let a = write(&d, "a.toml", scene_a.as_bytes());
    let b = write(&d, "b.toml", scene_b.as_bytes());
    let la = glint::scene::load(&a, Default::default()).unwrap();
    let lb = glint::scene::load(&b, Default::default()).unwrap();
    for shading in [
        glint::ShadingModel::Flat,
        glint::ShadingModel::Gouraud,
        glint::ShadingModel::Phong,
    ] {
        let s = glint::RenderSettings {
            width: 96,
            height: 72,
            shading,
            ..la.scene.render.settings()
        };
        let ia = glint::render(&la.scene, &s).unwrap().image;
        let ib = glint::render(&lb.scene, &s).unwrap().image;
        assert!(
            ia.rgb.iter().any(|c| c.max_element() > 0.1),
            "{test}: the ball is not seen"
        );
        assert_eq!(
            ia.to_rgb8(false),
            ib.to_rgb8(false),
            "{test}: {shading:?} PNG bytes differ"
        );
        assert_eq!(ia.rgb, ib.rgb, "{test}: {shading:?} values differ");
    }
}

const SCENE_HEAD: &str = r#"
[camera]
position = [0.5, 1.0, 4.0]
target = [0.0, 0.0, 0.0]
[ambient]
intensity = [0.2, 0.2, 0.2]
[[lights]]
type = "point"
position = [2.0, 3.0, 4.0]
diffuse = [0.8, 0.8, 0.8]
[[lights]]
type = "directional"
direction = [-1.0, 0.5, 0.2]
diffuse = [0.3, 0.2, 0.1]
[materials.orange]
ka = [0.9, 0.25, 0.05]
kd = [1.0, 0.3, 0.1]
ks = [0.7, 0.7, 0.65]
shininess = 37.5
"#;

#[test]
fn glb_ball_renders_like_the_primitive() {
    let ball = glint::primitives::icosphere(1.0, 2);
    let plain = glb_bytes(&[GlbMesh::new(&ball)]);
    let object = r#"
[[objects]]
MESH
material = "orange"
translation = [0.2, -0.1, 0.0]
scale = [1.0, 0.8, 1.0]
"#;
    let a = format!(
        "{SCENE_HEAD}{}",
        object.replace("MESH", "mesh = \"ball.glb\"")
    );
    let b = format!(
        "{SCENE_HEAD}{}",
        object.replace(
            "MESH",
            "primitive = \"icosphere\"\nradius = 1.0\nsubdivisions = 2"
        )
    );
    render_pair(&a, &b, &[("ball.glb", plain)], "render_ball");
}

#[test]
fn glb_material_extras_render_like_the_scene_material() {
    let ball = glint::primitives::icosphere(1.0, 1);
    let m = orange();
    let with_material = glb_bytes(&[GlbMesh::new(&ball).with_material(&m)]);
    let a = format!("{SCENE_HEAD}\n[[objects]]\nmesh = \"ball.glb\"\n");
    let b = format!(
        "{SCENE_HEAD}\n[[objects]]\nprimitive = \"icosphere\"\nradius = 1.0\nsubdivisions = 1\nmaterial = \"orange\"\n"
    );
    render_pair(&a, &b, &[("ball.glb", with_material)], "render_extras");
}

// ---------------------------------------------------------------------------
// Layouts.

#[test]
fn gltf_with_data_uri_buffer() {
    let m = Model::triangle(&TRI);
    let d = dir("data_uri");
    let model = load(&write(&d, "t.gltf", &m.gltf_embedded()));
    assert_eq!(model.meshes.len(), 1);
    let data = &model.meshes[0].data;
    assert_eq!(data.positions, TRI.map(Vec3::from).to_vec());
    assert_eq!(data.triangles, vec![[0, 1, 2]]);
    assert_eq!(data.normals, None);
}

#[test]
fn gltf_with_external_bin_and_percent_encoded_name() {
    let m = Model::triangle(&TRI);
    let d = dir("external");
    write(&d, "my mesh.bin", &m.bin);
    fs::create_dir_all(d.join("sub")).unwrap();
    write(&d, "sub/other.bin", &m.bin);
    let model = load(&write(&d, "t.gltf", &m.gltf_external("my%20mesh.bin")));
    assert_eq!(model.meshes[0].data.positions, TRI.map(Vec3::from).to_vec());
    let model = load(&write(
        &d,
        "u.gltf",
        &m.gltf_external("sub/../sub/other.bin"),
    ));
    assert_eq!(model.meshes[0].data.triangles, vec![[0, 1, 2]]);
}

#[test]
fn node_hierarchy_places_meshes() {
    // parent: T = (10, 0, 0), R = 90° about Z; child: matrix = T(0, 2, 0)·S(3).
    // The child's vertex (1, 0, 0): 3·(1, 0, 0) + (0, 2, 0) = (3, 2, 0);
    // R90z(3, 2, 0) = (-2, 3, 0); + (10, 0, 0) = (8, 3, 0).
    let mut m = Model::new();
    let p = m.vec3s(&TRI);
    let mesh = m.push(
        "meshes",
        json!({"name": "tri", "primitives": [{"attributes": {"POSITION": p}}]}),
    );
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let child = m.push(
        "nodes",
        json!({"mesh": mesh, "matrix": [3.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 2.0, 0.0, 1.0]}),
    );
    let parent = m.push(
        "nodes",
        json!({"mesh": mesh, "children": [child], "translation": [10.0, 0.0, 0.0], "rotation": [0.0, 0.0, h, h]}),
    );
    m.root(parent);
    let d = dir("hierarchy");
    let model = load(&write(&d, "h.glb", &m.glb()));
    assert_eq!(model.meshes.len(), 2);
    // Parents first: the parent's own instance, then the child's.
    let (pm, cm) = (&model.meshes[0], &model.meshes[1]);
    assert_eq!(pm.name, "tri/0");
    assert!(close(
        pm.transform.transform_point3(Vec3::X),
        Vec3::new(10.0, 1.0, 0.0)
    ));
    assert!(close(
        cm.transform.transform_point3(Vec3::X),
        Vec3::new(8.0, 3.0, 0.0)
    ));
    // (0, 1, 0): (0, 5, 0); rotated (-5, 0, 0); moved (5, 0, 0).
    assert!(close(
        cm.transform.transform_point3(Vec3::Y),
        Vec3::new(5.0, 0.0, 0.0)
    ));
}

#[test]
fn index_types_and_no_indices_give_the_same_triangles() {
    let quad = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let idx = [0, 1, 2, 0, 2, 3];
    let d = dir("indices");
    for comp in [U8, U16, U32] {
        let mut m = Model::new();
        let p = m.vec3s(&quad);
        let i = m.indices(&idx, comp);
        m.primitive(json!({"attributes": {"POSITION": p}, "indices": i}));
        let model = load(&write(&d, &format!("i{comp}.glb"), &m.glb()));
        assert_eq!(
            model.meshes[0].data.triangles,
            vec![[0, 1, 2], [0, 2, 3]],
            "component {comp}"
        );
    }
    // No indices: consecutive vertex triples.
    let six: Vec<[f32; 3]> = idx.iter().map(|&i| quad[i as usize]).collect();
    let model = load(&write(&d, "none.glb", &Model::triangle(&six).glb()));
    assert_eq!(model.meshes[0].data.triangles, vec![[0, 1, 2], [3, 4, 5]]);
    assert_eq!(model.meshes[0].data.positions.len(), 6);
}

#[test]
fn interleaved_attributes_with_byte_stride_and_sparse_positions() {
    // POSITION and NORMAL interleaved, 24 bytes apart.
    let mut m = Model::new();
    let mut bytes = Vec::new();
    for p in TRI {
        bytes.extend(p.iter().flat_map(|f| f.to_le_bytes()));
        bytes.extend([0.0f32, 0.0, 1.0].iter().flat_map(|f| f.to_le_bytes()));
    }
    let v = m.view(&bytes, Some(24));
    let p = m.accessor(v, FLOAT, 3, "VEC3");
    m.json["accessors"][p]["min"] = json!([0.0, 0.0, 0.0]);
    m.json["accessors"][p]["max"] = json!([1.0, 1.0, 0.0]);
    let n = m.push(
        "accessors",
        json!({"bufferView": v, "byteOffset": 12, "componentType": FLOAT, "count": 3, "type": "VEC3"}),
    );
    // Sparse: vertex 2 moved to (0, 2, 5).
    let si = m.view(&[2u8], None);
    let sv = m.view(
        &[0.0f32, 2.0, 5.0]
            .iter()
            .flat_map(|f| f.to_le_bytes())
            .collect::<Vec<_>>(),
        None,
    );
    m.json["accessors"][p]["sparse"] = json!({
        "count": 1,
        "indices": {"bufferView": si, "componentType": U8},
        "values": {"bufferView": sv},
    });
    m.primitive(json!({"attributes": {"POSITION": p, "NORMAL": n}}));
    let d = dir("interleaved");
    let model = load(&write(&d, "i.glb", &m.glb()));
    let data = &model.meshes[0].data;
    assert_eq!(
        data.positions,
        vec![Vec3::ZERO, Vec3::X, Vec3::new(0.0, 2.0, 5.0)]
    );
    assert_eq!(data.normals, Some(vec![Vec3::Z; 3]));
}

#[test]
fn triangle_strips_and_fans_become_triangles() {
    let five: Vec<[f32; 3]> = (0..5).map(|i| [i as f32, (i % 2) as f32, 0.0]).collect();
    let d = dir("strips");
    for (mode, expect) in [
        // glTF: strip triangle i = (v[i], v[i + 1 + i%2], v[i + 2 - i%2]).
        (5, vec![[0, 1, 2], [1, 3, 2], [2, 3, 4]]),
        // glTF: fan triangle i = (v[i + 1], v[i + 2], v[0]).
        (6, vec![[1, 2, 0], [2, 3, 0], [3, 4, 0]]),
    ] {
        let mut m = Model::new();
        let p = m.vec3s(&five);
        m.primitive(json!({"attributes": {"POSITION": p}, "mode": mode}));
        let model = load(&write(&d, &format!("m{mode}.glb"), &m.glb()));
        assert_eq!(model.meshes[0].data.triangles, expect, "mode {mode}");
        // Indexed: the same through a permutation.
        let mut m = Model::new();
        let p = m.vec3s(&five);
        let i = m.indices(&[4, 3, 2, 1, 0], U16);
        m.primitive(json!({"attributes": {"POSITION": p}, "indices": i, "mode": mode}));
        let model = load(&write(&d, &format!("i{mode}.glb"), &m.glb()));
        let permuted: Vec<[u32; 3]> = expect.iter().map(|t| t.map(|v| 4 - v)).collect();
        assert_eq!(
            model.meshes[0].data.triangles, permuted,
            "indexed mode {mode}"
        );
    }
}

/// alphaMode BLEND: loading says nothing (the ray tracer composites it);
/// the rasterizer, which draws it as MASK at 0.5, warns, naming the
/// material, and the ray tracer does not.
#[test]
fn blend_materials_warn_only_in_the_rasterizer() {
    for (mode, blend) in [("BLEND", true), ("MASK", false), ("OPAQUE", false)] {
        let mut m = Model::new();
        let p = m.vec3s(&TRI);
        let mat = m.push("materials", json!({"name": "glass", "alphaMode": mode}));
        let mesh = m.push(
            "meshes",
            json!({"primitives": [{"attributes": {"POSITION": p}, "material": mat}]}),
        );
        let n = m.push("nodes", json!({"mesh": mesh}));
        m.root(n);
        let d = dir(&format!("alpha-{mode}"));
        let path = write(&d, "a.glb", &m.glb());
        let model = load(&path);
        let w = model.warnings.join("\n");
        assert!(!w.contains("BLEND"), "{mode}: the loader warns: {w}");
        let loaded = glint::scene::load(&path, Default::default()).unwrap();
        for (backend, warned) in [
            (glint::Backend::Raster, blend),
            (glint::Backend::RayTrace, false),
        ] {
            let s = glint::RenderSettings {
                width: 8,
                height: 8,
                backend,
                ..Default::default()
            };
            let out = glint::render(&loaded.scene, &s).unwrap();
            let w = out.warnings.join("\n");
            assert_eq!(
                w.contains("alphaMode BLEND"),
                warned,
                "{mode}, {backend:?}: {w}"
            );
            if warned {
                assert_names(&w, &["\"glass\"", "raster", "MASK", "0.5", "1 material(s)"]);
            }
        }
    }
}

#[test]
fn points_and_lines_are_skipped_with_a_warning() {
    let mut m = Model::new();
    let p = m.vec3s(&TRI);
    let mesh = m.push(
        "meshes",
        json!({"name": "mixed", "primitives": [{"attributes": {"POSITION": p}, "mode": 0}, {"attributes": {"POSITION": p}}, {"attributes": {"POSITION": p}, "mode": 3}]}),
    );
    let n = m.push("nodes", json!({"mesh": mesh}));
    m.root(n);
    let d = dir("points");
    let model = load(&write(&d, "p.glb", &m.glb()));
    assert_eq!(model.meshes.len(), 1);
    assert_eq!(model.meshes[0].name, "mixed/1");
    let w = model.warnings.join("\n");
    assert_names(
        &w,
        &[
            "meshes[0] (\"mixed\").primitives[0]",
            "POINTS",
            "primitives[2]",
            "LINE_STRIP",
        ],
    );
}

#[test]
fn first_scene_without_default_and_root_nodes_without_scenes() {
    let mut m = Model::new();
    let p = m.vec3s(&TRI);
    let mesh = m.push(
        "meshes",
        json!({"primitives": [{"attributes": {"POSITION": p}}]}),
    );
    m.push(
        "nodes",
        json!({"mesh": mesh, "translation": [1.0, 0.0, 0.0]}),
    );
    m.push(
        "nodes",
        json!({"mesh": mesh, "translation": [2.0, 0.0, 0.0], "children": [2]}),
    );
    m.push(
        "nodes",
        json!({"mesh": mesh, "translation": [0.0, 5.0, 0.0]}),
    );
    let d = dir("scenes");
    let origin = |model: &GltfModel| -> Vec<Vec3> {
        model
            .meshes
            .iter()
            .map(|m| m.transform.transform_point3(Vec3::ZERO))
            .collect()
    };
    // Two scenes, no default: the first one.
    let mut two = m.finish(None);
    two["scenes"] = json!([{"nodes": [1]}, {"nodes": [0]}]);
    let model = load(&write(
        &d,
        "two.glb",
        &pack_glb(two.to_string().as_bytes(), &m.bin),
    ));
    assert_eq!(
        origin(&model),
        vec![Vec3::new(2.0, 0.0, 0.0), Vec3::new(2.0, 5.0, 0.0)]
    );
    assert_names(
        &model.warnings.join("\n"),
        &["no default scene", "scenes[0]"],
    );
    // No scenes: every root node (0 and 1, not 2, a child of 1).
    let none = m.finish(None);
    assert!(none.get("scenes").is_none());
    let model = load(&write(
        &d,
        "none.glb",
        &pack_glb(none.to_string().as_bytes(), &m.bin),
    ));
    assert_eq!(
        origin(&model),
        vec![
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 5.0, 0.0)
        ]
    );
}

// ---------------------------------------------------------------------------
// Materials, cameras, lights.

#[test]
fn pbr_materials_map_to_phong_by_the_documented_rule() {
    let mut m = Model::new();
    let p = m.vec3s(&TRI);
    m.json["materials"] = json!([
        {"name": "rusty", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.4, 0.2, 1.0], "metallicFactor": 0.25, "roughnessFactor": 0.5}},
        {"pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 1.0},
         "extensions": {"KHR_materials_specular": {"specularFactor": 0.5, "specularColorFactor": [1.0, 0.5, 0.0]}}},
        {"extras": {"kd": [0.1, 0.2, 0.3], "shininess": 7.0, "other tool": true}},
    ]);
    for mat in [Some(0), Some(1), Some(2), None] {
        let mut prim = json!({"attributes": {"POSITION": p}});
        if let Some(i) = mat {
            prim["material"] = json!(i);
        }
        m.primitive(prim);
    }
    let d = dir("materials");
    let model = load(&write(&d, "m.glb", &m.glb()));
    let mats: Vec<&Material> = model
        .meshes
        .iter()
        .map(|x| &model.materials[x.material])
        .collect();
    let c = Vec3::new(0.8, 0.4, 0.2);
    // Kd = c·(1 − m); Ks = 0.04·(1 − m) + c·m; r = 0.5 → s = 30.
    assert_eq!(mats[0].name, "rusty");
    assert!(close(mats[0].kd, c * 0.75));
    // Ka = c·ao (textures.md: a metal keeps its colour under ambient).
    assert!(close(mats[0].ka, c));
    assert!(close(mats[0].ks, Vec3::splat(0.04 * 0.75) + c * 0.25));
    assert_eq!(mats[0].shininess, 30.0);
    // White base, dielectric; specular: min(0.04·colour, 1)·0.5; r = 1 → s = 1.
    assert_eq!(mats[1].name, "materials[1]");
    assert!(close(mats[1].kd, Vec3::ONE));
    assert!(close(mats[1].ks, Vec3::new(0.02, 0.01, 0.0)));
    assert_eq!(mats[1].shininess, 1.0);
    // Extras: kd and shininess exact, Ka and Ks from the mapping (default
    // factors: metallic 1 → Ka = c = 1, Ks = base colour = 1, Kd = 0).
    assert_eq!(mats[2].kd, Vec3::new(0.1, 0.2, 0.3));
    assert_eq!(mats[2].ka, Vec3::ONE);
    assert_eq!(mats[2].ks, Vec3::ONE);
    assert_eq!(mats[2].shininess, 7.0);
    assert_eq!(*mats[3], Material::default());
    assert_eq!(model.materials.len(), 4);
    assert!(model.warnings.is_empty(), "{:?}", model.warnings);
}

#[test]
fn a_texture_on_a_primitive_without_its_texcoord_set_is_refused() {
    let mut m = Model::new();
    let p = m.vec3s(&TRI);
    m.json["materials"] = json!([
        {"pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "texCoord": 1}}},
    ]);
    m.json["textures"] = json!([{"source": 0}]);
    m.json["images"] = json!([{"uri": "never-read.png"}]);
    m.primitive(json!({"attributes": {"POSITION": p}, "material": 0}));
    let message = refusal("no_texcoord", "m.glb", &m.glb());
    assert_names(&message, &["m.glb", "meshes[0].primitives[0]", "TEXCOORD"]);
}

#[test]
fn camera_and_lights_are_placed_by_their_nodes() {
    let mut m = Model::new();
    let p = m.vec3s(&[[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0]]);
    let s = std::f32::consts::FRAC_1_SQRT_2;
    m.json["extensionsUsed"] = json!(["KHR_lights_punctual"]);
    m.json["extensions"] = json!({"KHR_lights_punctual": {"lights": [
        {"type": "directional", "color": [1.0, 0.9, 0.8], "intensity": 2.0},
        {"type": "point", "color": [1.0, 0.5, 0.25], "intensity": 4.0},
        {"type": "spot", "intensity": 1.0, "spot": {"outerConeAngle": 0.5}},
    ]}});
    m.json["cameras"] = json!([
        {"type": "orthographic", "orthographic": {"xmag": 1.0, "ymag": 1.0, "znear": 0.1, "zfar": 10.0}},
        {"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.05, "aspectRatio": 1.5}},
        {"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1, "zfar": 50.0}},
    ]);
    m.primitive(json!({"attributes": {"POSITION": p}}));
    let ortho = m.push("nodes", json!({"camera": 0}));
    // Camera: at (1, 2, 3), turned 90° about +Y: -Z becomes -X.
    let cam = m.push(
        "nodes",
        json!({"camera": 1, "translation": [1.0, 2.0, 3.0], "rotation": [0.0, s, 0.0, s]}),
    );
    let second = m.push("nodes", json!({"camera": 2}));
    // Sun: turned -90° about +X: +Z becomes +Y (it shines straight down).
    let sun = m.push(
        "nodes",
        json!({"extensions": {"KHR_lights_punctual": {"light": 0}}, "rotation": [-s, 0.0, 0.0, s]}),
    );
    let lamp = m.push("nodes", json!({"extensions": {"KHR_lights_punctual": {"light": 1}}, "translation": [0.0, 5.0, 0.0]}));
    let holder = m.push(
        "nodes",
        json!({"children": [lamp], "translation": [1.0, 0.0, 0.0]}),
    );
    let spot = m.push("nodes", json!({"extensions": {"KHR_lights_punctual": {"light": 2}}, "translation": [0.0, 0.0, -2.0]}));
    // The perspective camera is reached first; the orthographic one is a
    // second camera (ignored, with a warning).
    for n in [cam, ortho, second, sun, holder, spot] {
        m.root(n);
    }
    let d = dir("camera_lights");
    let model = load(&write(&d, "c.glb", &m.glb()));
    let (camera, aspect) = model.camera.unwrap();
    assert_eq!(aspect, Some(1.5));
    assert!(close(camera.position, Vec3::new(1.0, 2.0, 3.0)));
    assert!(close(camera.target, Vec3::new(0.0, 2.0, 3.0)));
    assert!(close(camera.up, Vec3::Y));
    assert!((camera.fov_y - 0.5f32.to_degrees()).abs() < 1e-4);
    assert_eq!(camera.near, 0.05);
    // No zfar: max(1000·znear, 2·(|centre − eye| + radius)) with the
    // triangle's box centred at the origin, farthest vertex at √2.
    let expect_far =
        (1000.0f32 * 0.05).max(2.0 * (Vec3::new(1.0, 2.0, 3.0).length() + 2f32.sqrt()));
    assert!(
        (camera.far - expect_far).abs() < 1e-3,
        "{} vs {expect_far}",
        camera.far
    );
    let w = model.warnings.join("\n");
    assert_names(&w, &["cameras[0]", "second camera", "cameras[2]"]);
    assert!(!w.contains("spot light") && !w.contains("cone"), "{w}");

    assert_eq!(model.lights.len(), 3);
    let l = &model.lights;
    match &l[0].kind {
        LightKind::Directional { direction } => assert!(close(*direction, Vec3::Y), "{direction}"),
        k => panic!("{k:?}"),
    }
    assert!(close(l[0].diffuse, Vec3::new(2.0, 1.8, 1.6)));
    assert_eq!(l[0].specular, l[0].diffuse);
    assert_eq!(l[0].attenuation, None);
    assert_eq!(
        l[1].kind,
        LightKind::Point {
            position: Vec3::new(1.0, 5.0, 0.0)
        }
    );
    assert_eq!(l[1].diffuse, Vec3::new(4.0, 2.0, 1.0));
    assert_eq!(l[1].attenuation, Some([0.0, 0.0, 1.0]));
    // The spot shines down its node's −Z; innerConeAngle defaults to 0.
    match l[2].kind {
        LightKind::Spot {
            position,
            axis,
            cos_inner,
            cos_outer,
        } => {
            assert!(close(position, Vec3::new(0.0, 0.0, -2.0)), "{position}");
            assert!(close(axis, Vec3::NEG_Z), "{axis}");
            assert_eq!(cos_inner, 1.0);
            assert!((cos_outer - 0.5f32.cos()).abs() < 1e-7);
        }
        ref k => panic!("{k:?}"),
    }
    assert_eq!(l[2].attenuation, Some([0.0, 0.0, 1.0]));
}

#[test]
fn orthographic_cameras_and_spot_cones_are_read_and_checked() {
    let build = |camera: serde_json::Value, spot: serde_json::Value| {
        let mut m = Model::new();
        let p = m.vec3s(&[[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0]]);
        m.json["extensionsUsed"] = json!(["KHR_lights_punctual"]);
        m.json["extensions"] = json!({"KHR_lights_punctual": {"lights": [
            {"type": "spot", "intensity": 2.0, "spot": spot},
        ]}});
        m.json["cameras"] = json!([camera]);
        m.primitive(json!({"attributes": {"POSITION": p}}));
        // At (0, 0, 5), looking down −Z; the spot at (0, 3, 0) turned
        // −90° about +X, so that its −Z points down (−Y).
        let s = std::f32::consts::FRAC_1_SQRT_2;
        let cam = m.push(
            "nodes",
            json!({"camera": 0, "translation": [0.0, 0.0, 5.0]}),
        );
        let lamp = m.push(
            "nodes",
            json!({"extensions": {"KHR_lights_punctual": {"light": 0}},
                   "translation": [0.0, 3.0, 0.0], "rotation": [-s, 0.0, 0.0, s]}),
        );
        m.root(cam);
        m.root(lamp);
        m
    };
    let d = dir("ortho_spot");
    let ortho = json!({"type": "orthographic",
        "orthographic": {"xmag": 1.5, "ymag": 1.0, "znear": 0.0, "zfar": 10.0}});
    let model = load(&write(
        &d,
        "o.glb",
        &build(
            ortho.clone(),
            json!({"innerConeAngle": 0.25, "outerConeAngle": 0.5}),
        )
        .glb(),
    ));
    let (camera, aspect) = model.camera.unwrap();
    // ortho_height = 2·ymag; aspect xmag/ymag; znear 0 becomes 1e-6·zfar.
    assert_eq!(
        camera.projection,
        glint::camera::Projection::Orthographic { height: 2.0 }
    );
    assert_eq!(aspect, Some(1.5));
    assert!(close(camera.position, Vec3::new(0.0, 0.0, 5.0)));
    assert!(close(camera.target, Vec3::new(0.0, 0.0, 4.0)));
    assert!((camera.near - 1e-5).abs() < 1e-9 && camera.far == 10.0);
    assert_names(&model.warnings.join("\n"), &["cameras[0]", "znear"]);
    match model.lights[0].kind {
        LightKind::Spot {
            axis,
            cos_inner,
            cos_outer,
            ..
        } => {
            assert!(close(axis, Vec3::NEG_Y), "{axis}");
            assert!((cos_inner - 0.25f32.cos()).abs() < 1e-7);
            assert!((cos_outer - 0.5f32.cos()).abs() < 1e-7);
        }
        ref k => panic!("{k:?}"),
    }
    // Cone angles out of KHR_lights_punctual's range are errors naming
    // the light and the angle.
    for (spot, key) in [
        (json!({"outerConeAngle": 2.0}), "outerConeAngle"),
        (
            json!({"innerConeAngle": 0.6, "outerConeAngle": 0.5}),
            "innerConeAngle",
        ),
    ] {
        let e = refusal(
            "ortho_spot_bad",
            "bad.glb",
            &build(ortho.clone(), spot).glb(),
        );
        assert_names(&e, &["bad.glb", "KHR_lights_punctual.lights[0]", key]);
    }
    let bad_cam = json!({"type": "orthographic",
        "orthographic": {"xmag": 1.0, "ymag": 1.0, "znear": 2.0, "zfar": 1.0}});
    let e = refusal(
        "ortho_spot_badcam",
        "badcam.glb",
        &build(bad_cam, json!({"outerConeAngle": 0.5})).glb(),
    );
    assert_names(&e, &["badcam.glb", "cameras[0]", "zfar"]);
}

#[test]
fn a_model_alone_becomes_a_framed_and_lit_scene() {
    let ball = glint::primitives::icosphere(2.0, 1);
    let placed = Mat4::from_translation(Vec3::new(3.0, 0.0, 0.0));
    let d = dir("load_scene");
    let path = d.join("ball.glb");
    write_glb(&path, &[GlbMesh::new(&ball).with_transform(placed)]).unwrap();
    let loaded = glint::scene::load(&path, Default::default()).unwrap();
    let scene = &loaded.scene;
    assert_eq!(scene.meshes.len(), 1);
    assert_eq!(scene.ambient, Vec3::splat(0.2));
    assert_eq!(scene.render, glint::settings::SceneRender::default());
    // Bounding sphere: centred on the box, radius of the farthest vertex
    // (the ball's radius 2, up to rounding).
    let (lo, hi) = scene.bounds().unwrap();
    let centre = (lo + hi) * 0.5;
    let radius = ball
        .positions
        .iter()
        .map(|&p| (placed.transform_point3(p) - centre).length())
        .fold(0.0, f32::max);
    assert!((radius - 2.0).abs() < 1e-5);
    let cam: Camera = scene.camera;
    assert!(close(cam.target, centre));
    let distance = 1.1 * radius / 22.5f32.to_radians().sin();
    let offset = cam.position - centre;
    assert!((offset.length() - distance).abs() < 1e-4);
    assert!(close(
        offset.normalize(),
        Vec3::new(1.0, 1.0, 2.0).normalize()
    ));
    assert!((cam.near - 0.5 * (distance - radius)).abs() < 1e-4);
    assert!((cam.far - 2.0 * (distance + radius)).abs() < 1e-3);
    assert_eq!(cam.fov_y, 45.0);
    assert_eq!(scene.lights.len(), 1);
    let f = cam.frame();
    match scene.lights[0].kind {
        LightKind::Directional { direction } => {
            assert!(close(
                direction,
                (f.right + f.up - 2.0 * f.forward).normalize()
            ))
        }
        ref k => panic!("{k:?}"),
    }
    assert_eq!(scene.lights[0].diffuse, Vec3::splat(0.8));
    // It renders: the centre pixel sees the ball.
    let s = glint::RenderSettings {
        width: 40,
        height: 30,
        ..glint::RenderSettings::default()
    };
    let out = glint::render(scene, &s).unwrap();
    assert!(out.image.pixel(20, 15).max_element() > 0.2);
    assert!(out.image.pixel(0, 0).max_element() == 0.0);
}

// ---------------------------------------------------------------------------
// Refusals, each naming its culprit.

#[test]
fn missing_empty_and_non_gltf_files() {
    let d = dir("missing");
    let e = gltf::load(&d.join("nope.glb"), &STRICT)
        .unwrap_err()
        .to_string();
    assert_names(&e, &["nope.glb", "cannot read"]);
    assert_names(&refusal("empty", "e.glb", b""), &["e.glb", "empty"]);
    assert_names(
        &refusal("text", "t.gltf", b"hello"),
        &["t.gltf", "not a glTF file"],
    );
    assert_names(
        &refusal("json", "j.gltf", b"{\"foo\": 1}"),
        &["j.gltf", "not a valid glTF", "asset"],
    );
    let v1 = br#"{"asset": {"version": "1.0"}}"#;
    assert_names(&refusal("v1", "v.gltf", v1), &["asset.version", "1.0"]);
}

#[test]
fn broken_glb_containers() {
    let good = Model::triangle(&TRI).glb();
    let mut magic = good.clone();
    magic[..4].copy_from_slice(b"glTX");
    assert_names(
        &refusal("magic", "m.glb", &magic),
        &["m.glb", "magic", "glTX"],
    );
    let mut version = good.clone();
    version[4] = 1;
    assert_names(
        &refusal("version", "v.glb", &version),
        &["GLB header", "version 1"],
    );
    assert_names(
        &refusal("short", "s.glb", &good[..9]),
        &["GLB header", "truncated", "9 bytes"],
    );
    let cut = &good[..good.len() - 10];
    assert_names(
        &refusal("truncated", "t.glb", cut),
        &[
            "GLB header",
            "truncated",
            &format!("declares {} bytes", good.len()),
        ],
    );
    // The BIN chunk claims more than the file holds (total length patched to agree).
    let jl = u32::from_le_bytes(good[12..16].try_into().unwrap()) as usize;
    let mut long_bin = good.clone();
    let at = 20 + jl;
    long_bin[at..at + 4].copy_from_slice(&1000u32.to_le_bytes());
    assert_names(
        &refusal("bin_past_end", "b.glb", &long_bin),
        &["BIN chunk", "1000", "past the end"],
    );
    let mut long_json = good.clone();
    long_json[12..16].copy_from_slice(&100_000u32.to_le_bytes());
    assert_names(
        &refusal("json_past_end", "j.glb", &long_json),
        &["JSON chunk", "100000", "past the end"],
    );
    // A .glb that is JSON text: the magic is wrong.
    assert_names(
        &refusal("json_as_glb", "x.glb", b"{\"asset\": {}}"),
        &["magic"],
    );
}

#[test]
fn out_of_range_index() {
    let mut m = Model::new();
    let p = m.vec3s(&TRI);
    let i = m.indices(&[0, 1, 7], U16);
    m.primitive(json!({"attributes": {"POSITION": p}, "indices": i}));
    let e = refusal("index_range", "i.glb", &m.glb());
    assert_names(
        &e,
        &[
            "meshes[0].primitives[0]",
            "index 7",
            "accessors[1]",
            "3 vertices",
        ],
    );
}

#[test]
fn accessor_past_its_buffer_view_and_view_past_its_buffer() {
    let mut m = Model::triangle(&TRI);
    m.json["accessors"][0]["count"] = json!(4);
    assert_names(
        &refusal("accessor_past", "a.glb", &m.glb()),
        &["accessors[0]", "bufferViews[0]", "need 48 bytes"],
    );
    let mut m = Model::triangle(&TRI);
    m.json["accessors"][0]["byteOffset"] = json!(4);
    assert_names(
        &refusal("offset_past", "o.glb", &m.glb()),
        &["accessors[0]", "byteOffset 4"],
    );
    let mut m = Model::triangle(&TRI);
    m.json["bufferViews"][0]["byteOffset"] = json!(8);
    assert_names(
        &refusal("view_past", "v.glb", &m.glb()),
        &["bufferViews[0]", "past the end of buffers[0]"],
    );
}

#[test]
fn mismatched_attribute_counts() {
    let mut m = Model::new();
    let p = m.vec3s(&TRI);
    let n = m.vec3s(&[[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]);
    m.primitive(json!({"attributes": {"POSITION": p, "NORMAL": n}}));
    let e = refusal("counts", "c.glb", &m.glb());
    assert_names(
        &e,
        &[
            "meshes[0].primitives[0]",
            "NORMAL (accessors[1]) has 2",
            "POSITION (accessors[0]) has 3",
        ],
    );
}

#[test]
fn nan_position() {
    let m = Model::triangle(&[[0.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    assert_names(
        &refusal("nan", "n.glb", &m.glb()),
        &["accessors[0]", "POSITION element 1", "not finite"],
    );
    let mut m = Model::new();
    let p = m.vec3s(&TRI);
    let n = m.vec3s(&[[0.0, 0.0, 1.0], [0.0, f32::INFINITY, 1.0], [0.0, 0.0, 1.0]]);
    m.primitive(json!({"attributes": {"POSITION": p, "NORMAL": n}}));
    assert_names(
        &refusal("inf_normal", "n.glb", &m.glb()),
        &["accessors[1]", "NORMAL element 1"],
    );
}

#[test]
fn unsupported_required_extension() {
    let mut m = Model::triangle(&TRI);
    m.json["extensionsUsed"] = json!(["EXT_mesh_gpu_instancing"]);
    m.json["extensionsRequired"] = json!(["EXT_mesh_gpu_instancing"]);
    let e = refusal("instancing", "d.glb", &m.glb());
    assert_names(
        &e,
        &[
            "extensionsRequired[0]",
            "EXT_mesh_gpu_instancing",
            "does not support",
        ],
    );
    // A required extension glint handles is fine.
    let mut m = Model::triangle(&TRI);
    m.json["extensionsRequired"] = json!(["KHR_materials_specular"]);
    let d = dir("required_ok");
    load(&write(&d, "ok.glb", &m.glb()));
}

#[test]
fn buffer_uris_outside_the_folder() {
    let m = Model::triangle(&TRI);
    let d = dir("outside");
    let secret = write(&d, "secret.bin", &m.bin);
    fs::create_dir_all(d.join("model")).unwrap();
    let abs = secret.to_str().unwrap().to_string();
    let file_uri = format!("file://{abs}");
    for (name, uri, why) in [
        ("dotdot.gltf", "../secret.bin", "leaves the model's folder"),
        ("abs.gltf", abs.as_str(), "absolute path"),
        ("file.gltf", file_uri.as_str(), "file: URI"),
    ] {
        let p = write(&d.join("model"), name, &m.gltf_external(uri));
        let e = gltf::load(&p, &STRICT).unwrap_err().to_string();
        assert_names(&e, &[name, "buffers[0]", uri, why, "--allow-outside-files"]);
        let model = gltf::load(&p, &LENIENT).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(model.meshes[0].data.positions.len(), 3);
    }
    // A symbolic link inside the folder that leads out is refused too.
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(&secret, d.join("model/link.bin")).unwrap();
        let p = write(&d.join("model"), "link.gltf", &m.gltf_external("link.bin"));
        let e = gltf::load(&p, &STRICT).unwrap_err().to_string();
        assert_names(
            &e,
            &["buffers[0]", "symbolic link", "--allow-outside-files"],
        );
        assert!(gltf::load(&p, &LENIENT).is_ok());
    }
    let p = write(
        &d.join("model"),
        "http.gltf",
        &m.gltf_external("https://example.com/x.bin"),
    );
    assert_names(
        &gltf::load(&p, &LENIENT).unwrap_err().to_string(),
        &["buffers[0]", "https:", "not supported"],
    );
}

#[test]
fn declared_buffer_size_beyond_the_data() {
    let mut m = Model::triangle(&TRI);
    let d = dir("declared");
    write(&d, "t.bin", &m.bin);
    let mut j = m.finish(Some("t.bin"));
    j["buffers"][0]["byteLength"] = json!(1_000_000_000_000u64);
    let p = write(&d, "t.gltf", j.to_string().as_bytes());
    let (r, largest) = largest_allocation_during(|| gltf::load(&p, &STRICT));
    assert_names(
        &r.unwrap_err().to_string(),
        &[
            "buffers[0]",
            "byteLength 1000000000000",
            "t.bin",
            "36 bytes",
        ],
    );
    assert!(largest < 1 << 20, "allocated {largest} bytes");
    // GLB: more than the BIN chunk; data URI: more than it decodes to.
    let mut j = m.finish(None);
    j["buffers"][0]["byteLength"] = json!(1u64 << 40);
    let glb = pack_glb(j.to_string().as_bytes(), &m.bin);
    assert_names(
        &refusal("declared_glb", "g.glb", &glb),
        &["buffers[0]", "BIN chunk"],
    );
    m.bin.truncate(30);
    let mut j: Value = serde_json::from_slice(&m.gltf_embedded()).unwrap();
    j["buffers"][0]["byteLength"] = json!(36);
    let e = refusal("declared_data", "e.gltf", j.to_string().as_bytes());
    assert_names(&e, &["buffers[0]", "byteLength 36", "30 bytes"]);
}

#[test]
fn hostile_accessor_counts_are_refused_without_allocating() {
    let mut m = Model::triangle(&TRI);
    m.json["accessors"][0]["count"] = json!(1_000_000_000u64);
    let d = dir("hostile");
    let p = write(&d, "h.glb", &m.glb());
    let (r, largest) = largest_allocation_during(|| gltf::load(&p, &STRICT));
    assert_names(
        &r.unwrap_err().to_string(),
        &[
            "meshes[0].primitives[0]",
            "accessors[0]",
            "1000000000 vertices",
            "limit",
        ],
    );
    assert!(largest < 1 << 20, "allocated {largest} bytes");
    // Under the limit (60 MB if it were believed) but past its bufferView.
    m.json["accessors"][0]["count"] = json!(5_000_000u64);
    let p = write(&d, "h5.glb", &m.glb());
    let (r, largest) = largest_allocation_during(|| gltf::load(&p, &STRICT));
    assert_names(
        &r.unwrap_err().to_string(),
        &["accessors[0]", "5000000 elements", "bufferViews[0]"],
    );
    assert!(largest < 1 << 20, "allocated {largest} bytes");
    // No bufferView (zeros) with a sparse part: bounded too.
    let mut m = Model::triangle(&TRI);
    let si = m.view(&[0u8], None);
    let sv = m.view(&[0u8; 12], None);
    let a = &mut m.json["accessors"][0];
    a.as_object_mut().unwrap().remove("bufferView");
    a["count"] = json!(1_000_000_000u64);
    a["sparse"] = json!({"count": 1, "indices": {"bufferView": si, "componentType": U8}, "values": {"bufferView": sv}});
    let p = write(&d, "s.glb", &m.glb());
    let (r, largest) = largest_allocation_during(|| gltf::load(&p, &STRICT));
    assert_names(&r.unwrap_err().to_string(), &["accessors[0]", "limit"]);
    assert!(largest < 1 << 20, "allocated {largest} bytes");
}

#[test]
fn instancing_bombs_are_refused_from_the_counts() {
    // 1024 triangles (3072 vertices, unindexed) placed by 2^16 + 1 nodes:
    // 2^26 + 1024 triangles, over limits::MAX_SCENE_TRIANGLES (2^25).
    let tris: Vec<[f32; 3]> = (0..3072).map(|i| [i as f32, (i % 3) as f32, 0.0]).collect();
    let mut m = Model::triangle(&tris);
    let nodes = (1 << 16) + 1;
    for _ in 1..nodes {
        m.push("nodes", json!({"mesh": 0}));
    }
    m.json["scenes"][0]["nodes"] = json!((0..nodes).collect::<Vec<_>>());
    let d = dir("bomb");
    let p = write(&d, "b.glb", &m.glb());
    let (r, largest) = largest_allocation_during(|| gltf::load(&p, &STRICT));
    let e = r.unwrap_err().to_string();
    // Vertices (3·1024 per instance) cross the limit first.
    let max = glint::limits::MAX_SCENE_TRIANGLES;
    let node = format!("nodes[{}]", max / 3072);
    let limit = format!("limit of {max}");
    assert_names(&e, &[node.as_str(), "meshes[0]", limit.as_str()]);
    assert!(largest < 64 << 20, "allocated {largest} bytes");
    // Twice is fine, and gives two placed copies of the same data.
    m.json["nodes"] = json!([{"mesh": 0}, {"mesh": 0, "translation": [0.0, 0.0, 1.0]}]);
    m.json["scenes"][0]["nodes"] = json!([0, 1]);
    let model = load(&write(&d, "two.glb", &m.glb()));
    assert_eq!(model.meshes.len(), 2);
    assert_eq!(model.meshes[0].data, model.meshes[1].data);
    assert_eq!(model.meshes[1].transform, Mat4::from_translation(Vec3::Z));
}

#[test]
fn other_malformed_models() {
    // A cycle in the node hierarchy.
    let mut m = Model::triangle(&TRI);
    m.push("nodes", json!({"children": [0]}));
    m.json["nodes"][0]["children"] = json!([1]);
    assert_names(
        &refusal("cycle", "c.glb", &m.glb()),
        &["nodes[0]", "reached twice"],
    );
    // A reference to a missing accessor (the crate's validation).
    let mut m = Model::triangle(&TRI);
    m.json["meshes"][0]["primitives"][0]["indices"] = json!(9);
    assert_names(
        &refusal("dangling", "d.glb", &m.glb()),
        &["meshes[0].primitives[0].indices", "does not exist"],
    );
    // Phong extras of the wrong type.
    let mut m = Model::triangle(&TRI);
    m.json["materials"] = json!([{"extras": {"ks": [1.0, "x", 0.0]}}]);
    m.json["meshes"][0]["primitives"][0]["material"] = json!(0);
    assert_names(
        &refusal("extras", "e.glb", &m.glb()),
        &["materials[0].extras.ks", "3 finite numbers"],
    );
    let mut m = Model::triangle(&TRI);
    m.json["materials"] = json!([{"extras": {"shininess": -2}}]);
    assert_names(
        &refusal("extras_s", "e.glb", &m.glb()),
        &["materials[0].extras.shininess", "greater than 0"],
    );
    // Positions that are not VEC3 (of FLOAT or a KHR_mesh_quantization type).
    let mut m = Model::triangle(&TRI);
    m.json["accessors"][0]["type"] = json!("VEC2");
    assert_names(
        &refusal("vec2", "v.glb", &m.glb()),
        &[
            "accessors[0]",
            "POSITION must be VEC3 FLOAT",
            "found FLOAT VEC2",
        ],
    );
    // Normals as UNSIGNED_BYTE: not among the extension's types.
    let mut m = Model::new();
    let p = m.vec3s(&TRI);
    let v = m.view(&[0u8; 12], Some(4));
    let n = m.accessor(v, U8, 3, "VEC3");
    m.json["accessors"][n]["normalized"] = json!(true);
    m.primitive(json!({"attributes": {"POSITION": p, "NORMAL": n}}));
    assert_names(
        &refusal("u8_normal", "n.glb", &m.glb()),
        &[
            "accessors[1]",
            "NORMAL must be VEC3 FLOAT, normalized BYTE, normalized SHORT",
            "found normalized UNSIGNED_BYTE VEC3",
        ],
    );
    // A light that does not exist, with and without the root extension.
    let mut m = Model::triangle(&TRI);
    m.json["nodes"][0]["extensions"] = json!({"KHR_lights_punctual": {"light": 3}});
    assert_names(
        &refusal("no_lights", "l.glb", &m.glb()),
        &["nodes[0]", "light"],
    );
    m.json["extensions"] = json!({"KHR_lights_punctual": {"lights": [{"type": "point"}]}});
    assert_names(
        &refusal("light_range", "l.glb", &m.glb()),
        &["nodes[0]", "light"],
    );
    // A buffer without uri in a .gltf.
    let m = Model::triangle(&TRI);
    let p = serde_json::to_vec(&m.finish(None)).unwrap();
    assert_names(
        &refusal("no_uri", "n.gltf", &p),
        &["buffers[0]", "has no uri"],
    );
}

#[test]
fn empty_models_load_with_no_meshes() {
    let d = dir("empty_model");
    let model = load(&write(&d, "e.gltf", br#"{"asset": {"version": "2.0"}}"#));
    assert!(model.meshes.is_empty() && model.materials.is_empty() && model.camera.is_none());
    let loaded = glint::scene::load(&d.join("e.gltf"), Default::default()).unwrap();
    assert!(loaded.warnings.iter().any(|w| w.contains("no triangles")));
    assert_eq!(loaded.scene.lights.len(), 1);
}

#[test]
fn the_allocation_tracker_sees_large_allocations() {
    let (v, largest) = largest_allocation_during(|| vec![1u8; 3 << 20]);
    assert_eq!(v.len(), 3 << 20);
    assert!(largest >= 3 << 20);
}
