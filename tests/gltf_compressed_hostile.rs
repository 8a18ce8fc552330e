//! Hostile compressed geometry: truncated and lying Draco and meshopt
//! streams, and extensions that point at nothing. Each must be a one-line
//! error naming the file and the item, with no large allocation and no
//! output written (the command-line check at the end).
//!
//! The fixtures are the committed test models (tests/data/compressed)
//! taken apart and patched here.

mod compressed;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::{Path, PathBuf};

use compressed::{Glb, data};
use glint::scene::gltf::{self, GltfOptions};
use serde_json::json;

// ---------------------------------------------------------------------------
// The largest single allocation of the current thread.

struct Tracking;

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Tracking {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.with(|l| l.set(l.get().max(layout.size())));
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        LARGEST.with(|l| l.set(l.get().max(layout.size())));
        unsafe { System.alloc_zeroed(layout) }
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

/// Fewer bytes than any of these models decodes to in memory, many times
/// less than what the lying headers declare.
const SMALL: usize = 8 << 20;

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("gltf-compressed-hostile")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes `glb` as `test/name.glb`, loads it, and returns the one-line
/// error after checking it names the file and each of `parts`, and that
/// loading allocated less than [`SMALL`] at once.
#[track_caller]
fn refused(test: &str, glb: &Glb, parts: &[&str]) -> String {
    let path = dir(test).join(format!("{test}.glb"));
    std::fs::write(&path, glb.bytes()).unwrap();
    LARGEST.with(|l| l.set(0));
    let result = gltf::load(&path, &GltfOptions::default());
    let largest = LARGEST.with(Cell::get);
    let message = match result {
        Ok(_) => panic!("{test}: loaded"),
        Err(e) => e.to_string(),
    };
    if std::env::var_os("GLINT_SHOW_MESSAGES").is_some() {
        eprintln!("MESSAGE {message} (largest allocation {largest} bytes)");
    }
    assert!(!message.contains('\n'), "{test}: one line: {message}");
    assert!(
        message.contains(&path.display().to_string()),
        "{test}: names the file: {message}"
    );
    for p in parts {
        assert!(
            message.contains(p),
            "{test}: {message:?} does not name {p:?}"
        );
    }
    assert!(largest < SMALL, "{test}: allocated {largest} bytes at once");
    message
}

const BODY_BOX: &str = "meshes[0] (\"body\").primitives[0]";

fn draco() -> Glb {
    Glb::read(&data("parts-draco.glb"))
}

/// Puts `stream` in a new bufferView and points the first primitive's
/// Draco extension at it.
fn with_stream(mut g: Glb, stream: &[u8]) -> Glb {
    let v = g.push_view(stream);
    g.json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"] =
        json!(v);
    g
}

fn varint(mut v: u64) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let b = (v & 0x7f) as u8;
        v >>= 7;
        if v == 0 {
            out.push(b);
            return out;
        }
        out.push(b | 0x80);
    }
}

#[test]
fn truncated_draco_streams() {
    let g = draco();
    let stream = g.view(0);
    for cut in [0, 10, stream.len() / 2, stream.len() - 1] {
        refused(
            &format!("draco_cut_{cut}"),
            &with_stream(draco(), &stream[..cut]),
            &[BODY_BOX, "Draco stream", "does not decode"],
        );
    }
}

/// The sequential-connectivity stream: after the 11-byte header (DRACO,
/// version 2.2, mesh, method 0, flags 0) come varint faces and points.
fn sequential_stream() -> Vec<u8> {
    let g = Glb::read(&data("parts-draco-seq.glb"));
    let s = g.view(0);
    assert_eq!(&s[..5], b"DRACO");
    assert_eq!(s[8], 0, "sequential connectivity");
    assert_eq!((s[11], s[12]), (12, 24), "12 faces over 24 points");
    s
}

#[test]
fn draco_headers_that_declare_huge_counts() {
    let s = sequential_stream();
    let seq = || Glb::read(&data("parts-draco-seq.glb"));
    // 2^31 points, then 2^31 faces, over the same few hundred bytes.
    let mut points = s[..12].to_vec();
    points.extend(varint(1 << 31));
    points.extend_from_slice(&s[13..]);
    refused(
        "draco_2e31_points",
        &with_stream(seq(), &points),
        &[BODY_BOX, "does not decode"],
    );
    let mut faces = s[..11].to_vec();
    faces.extend(varint(1 << 31));
    faces.extend_from_slice(&s[12..]);
    refused(
        "draco_2e31_faces",
        &with_stream(seq(), &faces),
        &[BODY_BOX, "does not decode"],
    );
    // The stream unchanged decodes (the patching is what is refused).
    let mut same = s[..12].to_vec();
    same.extend(varint(24));
    same.extend_from_slice(&s[13..]);
    let g = with_stream(seq(), &same);
    let path = dir("draco_same").join("same.glb");
    std::fs::write(&path, g.bytes()).unwrap();
    let m = gltf::load(&path, &GltfOptions::default()).unwrap();
    assert_eq!(m.meshes[0].data.triangles.len(), 12);
}

#[test]
fn draco_streams_that_disagree_with_their_accessors() {
    // The box primitive: indices accessors[0] (36), POSITION [1], NORMAL
    // [2], TEXCOORD_0 [3], 24 points.
    let mut g = draco();
    g.json["accessors"][1]["count"] = json!(23);
    refused(
        "draco_points",
        &g,
        &[
            BODY_BOX,
            "decodes 24 points",
            "POSITION (accessors[1]) declares count 23",
        ],
    );
    let mut g = draco();
    g.json["accessors"][0]["count"] = json!(39);
    refused(
        "draco_corners",
        &g,
        &[
            BODY_BOX,
            "decodes 12 triangles",
            "(accessors[0]) declare 39 corners",
        ],
    );
    // Fewer faces declared than the stream holds: the decoder's face
    // ceiling (from the accessor) refuses it.
    let mut g = draco();
    g.json["accessors"][0]["count"] = json!(30);
    refused(
        "draco_faces_ceiling",
        &g,
        &[BODY_BOX, "does not decode", "ceiling of 10"],
    );
    let mut g = draco();
    g.json["accessors"][0]["count"] = json!(35);
    refused(
        "draco_corners_3",
        &g,
        &[BODY_BOX, "35 corners, not a multiple of 3"],
    );
    let mut g = draco();
    g.json["accessors"][2]["count"] = json!(25);
    refused(
        "draco_normals",
        &g,
        &[
            "NORMAL (accessors[2])",
            "declares count 25",
            "decodes 24 points",
        ],
    );
    let mut g = draco();
    g.json["accessors"][3]["type"] = json!("VEC3");
    refused(
        "draco_uv_type",
        &g,
        &["accessors[3]", "TEXCOORD_0 must be VEC2"],
    );
    let mut g = draco();
    g.json["accessors"][2]["componentType"] = json!(5120);
    g.json["accessors"][2]["normalized"] = json!(true);
    refused(
        "draco_normal_kind",
        &g,
        &["NORMAL (accessors[2])", "BYTE", "Float32"],
    );
    let mut g = draco();
    g.json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["attributes"]
        ["POSITION"] = json!(9);
    refused(
        "draco_unique_id",
        &g,
        &["POSITION (accessors[1])", "no attribute with unique id 9"],
    );
    // The accessor counts are the triangle budget, checked before decoding.
    let mut g = draco();
    g.json["accessors"][1]["count"] = json!(1u64 << 31);
    refused(
        "draco_budget",
        &g,
        &[BODY_BOX, "2147483648 vertices", "over glint's limit"],
    );
}

#[test]
fn extensions_that_point_at_nothing() {
    let mut g = draco();
    g.json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"] =
        json!(99);
    refused(
        "draco_view",
        &g,
        &[
            "meshes[0] (\"body\").primitives[0].extensions.KHR_draco_mesh_compression.bufferView",
            "bufferViews[99]",
        ],
    );
    let mut g = draco();
    g.json["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]
        .as_object_mut()
        .unwrap()
        .remove("bufferView");
    refused(
        "draco_no_view",
        &g,
        &["KHR_draco_mesh_compression.bufferView", "is missing"],
    );
    let mut g = meshopt();
    g.json["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["buffer"] = json!(7);
    refused(
        "meshopt_buffer",
        &g,
        &[
            "bufferViews[0].extensions.EXT_meshopt_compression.buffer",
            "buffers[7]",
        ],
    );
    // A plain view reading the data-less fallback buffer.
    let mut g = meshopt();
    g.json["bufferViews"][1]["extensions"]
        .as_object_mut()
        .unwrap()
        .remove("EXT_meshopt_compression");
    refused(
        "meshopt_fallback_read",
        &g,
        &["buffers[1]", "fallback buffer without data"],
    );
}

fn meshopt() -> Glb {
    Glb::read(&data("parts-meshopt.glb"))
}

const MESHOPT_VIEW: &str = "bufferViews[1].extensions.EXT_meshopt_compression";

#[test]
fn truncated_and_garbled_meshopt_streams() {
    // bufferViews[1]: 24 octahedral normals, stride 4, 60 bytes.
    let g = meshopt();
    assert_eq!(
        g.json["bufferViews"][1]["extensions"]["EXT_meshopt_compression"]["byteLength"],
        60
    );
    for len in [0, 1, 30, 59] {
        let mut g = meshopt();
        g.json["bufferViews"][1]["extensions"]["EXT_meshopt_compression"]["byteLength"] =
            json!(len);
        refused(&format!("meshopt_cut_{len}"), &g, &[MESHOPT_VIEW]);
    }
    // Garbage in place of the stream: a bad header byte, then a good header
    // over garbage.
    let mut g = meshopt();
    let off = g.json["bufferViews"][1]["extensions"]["EXT_meshopt_compression"]["byteOffset"]
        .as_u64()
        .unwrap() as usize;
    g.bin[off] = 0x55;
    refused(
        "meshopt_header",
        &g,
        &[MESHOPT_VIEW, "not a meshopt vertex codec header"],
    );
    let mut g = meshopt();
    for b in &mut g.bin[off + 1..off + 28] {
        *b = 0xff;
    }
    // Garbage decodes or not; either way no panic and no large allocation.
    let path = dir("meshopt_garbage").join("g.glb");
    std::fs::write(&path, g.bytes()).unwrap();
    let _ = gltf::load(&path, &GltfOptions::default());
    // Index streams: TRIANGLES in bufferViews[0].
    let mut g = meshopt();
    g.json["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["byteLength"] = json!(100);
    refused(
        "meshopt_triangles_cut",
        &g,
        &["bufferViews[0].extensions.EXT_meshopt_compression"],
    );
}

#[test]
fn meshopt_views_whose_sizes_lie() {
    // The compressed range runs past its buffer.
    let mut g = meshopt();
    g.json["bufferViews"][1]["extensions"]["EXT_meshopt_compression"]["byteLength"] =
        json!(1u64 << 40);
    refused(
        "meshopt_past_end",
        &g,
        &[
            &format!("{MESHOPT_VIEW}.byteLength"),
            "run past the end of buffers[0]",
        ],
    );
    // The parent's byteLength is not count·byteStride.
    let mut g = meshopt();
    g.json["bufferViews"][1]["byteLength"] = json!(100);
    refused(
        "meshopt_parent_length",
        &g,
        &[
            MESHOPT_VIEW,
            "count 24 × byteStride 4 = 96 bytes",
            "byteLength is 100",
        ],
    );
    // Counts of 2^28 and 2^31 elements (with a parent and a placeholder
    // buffer as large) over the same 60 bytes: refused before 1 or 8 GiB
    // are asked for, by the stream's length and by the decoded-bytes cap.
    for (count, why) in [
        (
            1u64 << 28,
            "truncated or lying: 268435456 elements of 4 bytes need a stream of at least",
        ),
        (1u64 << 31, "over glint's limit of 2147483648 bytes"),
    ] {
        let mut g = meshopt();
        g.json["bufferViews"][1]["extensions"]["EXT_meshopt_compression"]["count"] = json!(count);
        g.json["bufferViews"][1]["byteLength"] = json!(count * 4);
        g.json["bufferViews"][1]["byteOffset"] = json!(0);
        g.json["buffers"][1]["byteLength"] = json!(count * 4);
        refused(&format!("meshopt_count_{count}"), &g, &[MESHOPT_VIEW, why]);
    }
    // Strides the C decoder would assert on.
    for (stride, why) in [
        (3, "byteStride 3"),
        (0, "byteStride 0"),
        (512, "byteStride 512"),
    ] {
        let mut g = meshopt();
        g.json["bufferViews"][5]["extensions"]["EXT_meshopt_compression"]["byteStride"] =
            json!(stride);
        g.json["bufferViews"][5]
            .as_object_mut()
            .unwrap()
            .remove("byteStride");
        refused(
            &format!("meshopt_stride_{stride}"),
            &g,
            &["bufferViews[5]", why],
        );
    }
    let mut g = meshopt();
    g.json["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["count"] = json!(2147);
    refused(
        "meshopt_triangles_3",
        &g,
        &["bufferViews[0]", "not a multiple of 3"],
    );
    let mut g = meshopt();
    g.json["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["filter"] =
        json!("OCTAHEDRAL");
    refused(
        "meshopt_index_filter",
        &g,
        &["bufferViews[0]", "for ATTRIBUTES only"],
    );
    let mut g = meshopt();
    g.json["bufferViews"][1]["extensions"]["EXT_meshopt_compression"]["mode"] = json!("STRIPS");
    refused(
        "meshopt_mode",
        &g,
        &[&format!("{MESHOPT_VIEW}.mode"), "\"STRIPS\""],
    );
}

#[test]
fn the_command_line_writes_nothing_for_a_hostile_model() {
    let s = sequential_stream();
    let mut points = s[..12].to_vec();
    points.extend(varint(1 << 31));
    points.extend_from_slice(&s[13..]);
    let g = with_stream(Glb::read(&data("parts-draco-seq.glb")), &points);
    let d = dir("cli");
    let model = d.join("lying.glb");
    std::fs::write(&model, g.bytes()).unwrap();
    let out = d.join("out.png");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_glint"))
        .args([
            "render",
            model.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success(), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("lying.glb") && stderr.contains(BODY_BOX),
        "{stderr}"
    );
    assert!(!out.exists(), "nothing is written");
}
