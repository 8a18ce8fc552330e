//! Class 12, hostile skins and morph targets (issue 11): a target
//! accessor of 2^31 elements, 10,000 weighted targets, a skin of a
//! million joints, joint indices out of range, non-finite weights, an
//! inverse-bind-matrix accessor too short, joints whose hierarchy is a
//! cycle, and a joint at the end of a chain of a million nodes (which
//! must render; the joint's walk up is iterative and each world computed
//! once). Each refusal is one line naming the file and the item,
//! before a pixel is written. JSON has no NaN: `1e39` stands for a
//! non-finite weight (it reads as infinity in f32); a NaN WEIGHTS value is
//! stored in the buffer.

use serde_json::{Value, json};

use super::{Case, Expect, Setup, write};

/// Positions (3 × VEC3), JOINTS_0 (3 × u8 VEC4), WEIGHTS_0 (3 × f32
/// VEC4: 1/0, 0/1, 0.5/0.5), two identity inverse bind matrices, then
/// [`BIG`] VEC3 of zeros.
fn skin_bin(weight: f32) -> Vec<u8> {
    let mut b = Vec::new();
    for p in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        b.extend(p.iter().flat_map(|f| f.to_le_bytes()));
    }
    b.extend([0u8, 1, 0, 0].repeat(3));
    let w = [
        weight, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 0.5, 0.0, 0.0,
    ];
    b.extend(w.iter().flat_map(|f| f.to_le_bytes()));
    for _ in 0..2 {
        b.extend(
            glint::Mat4::IDENTITY
                .to_cols_array()
                .iter()
                .flat_map(|f| f.to_le_bytes()),
        );
    }
    b.resize(224 + BIG * 12, 0);
    b
}

/// Vertices of the zeros that close the buffer (bufferViews[4]).
const BIG: usize = 16_384;

/// A skinned triangle: nodes[0] holds the mesh and skins[0], whose joints
/// are nodes[1] and its child nodes[2]; a mesh weight for one morph target
/// (accessors[4], the positions again) of weight 0.
fn skin_gltf() -> Value {
    let view = |o: usize, l: usize| json!({"buffer": 0, "byteOffset": o, "byteLength": l});
    json!({
        "asset": {"version": "2.0"},
        "buffers": [{"uri": "s.bin", "byteLength": 224 + BIG * 12}],
        "bufferViews": [view(0, 36), view(36, 12), view(48, 48), view(96, 128), view(224, BIG * 12)],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5121, "count": 3, "type": "VEC4"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC4"},
            {"bufferView": 3, "componentType": 5126, "count": 2, "type": "MAT4"},
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}
        ],
        "meshes": [{"primitives": [{
            "attributes": {"POSITION": 0, "JOINTS_0": 1, "WEIGHTS_0": 2},
            "targets": [{"POSITION": 4}]}],
            "weights": [0.0]}],
        "nodes": [
            {"mesh": 0, "skin": 0},
            {"translation": [0, 0, -3], "children": [2]},
            {"translation": [0, 1, 0]}
        ],
        "skins": [{"joints": [1, 2], "inverseBindMatrices": 3}],
        "scenes": [{"nodes": [0]}],
        "scene": 0
    })
}

fn text(g: &Value) -> String {
    g.to_string().replace("\"INF\"", "1e39")
}

/// A case rendering `m.gltf` (the skinned triangle, changed by `edit`).
fn case(name: &str, expect: Expect, weight: f32, edit: impl Fn(&mut Value) + 'static) -> Case {
    Case::new(12, name, expect, move |d| {
        write(d, "s.bin", skin_bin(weight));
        let mut g = skin_gltf();
        edit(&mut g);
        write(d, "m.gltf", text(&g));
        Setup::new(&[
            "render", "m.gltf", "-o", "out.png", "--width", "16", "--height", "12",
        ])
        .inputs(d, &["m.gltf", "s.bin"])
        .outputs(d, &["out.png"])
    })
}

pub fn class12() -> Vec<Case> {
    vec![
        case(
            "a morph target accessor of 2^31 elements",
            Expect::Refused(&["m.gltf", "targets[0].POSITION", "2147483648", "POSITION"]),
            1.0,
            |g| {
                g["accessors"][4]["count"] = json!(1u64 << 31);
                g["meshes"][0]["weights"] = json!([1.0]);
            },
        ),
        case(
            "10,000 weighted morph targets of 16,384 vertices",
            Expect::Refused(&["m.gltf", "nodes[0]", "over glint's limit"]),
            1.0,
            |g| {
                let n = BIG;
                g["accessors"][0] =
                    json!({"bufferView": 4, "componentType": 5126, "count": n, "type": "VEC3"});
                g["accessors"][4] =
                    json!({"bufferView": 4, "componentType": 5126, "count": n, "type": "VEC3"});
                let p = &mut g["meshes"][0]["primitives"][0];
                p["attributes"] = json!({"POSITION": 0});
                p["targets"] = json!(vec![json!({"POSITION": 4}); 10_000]);
                g["meshes"][0]["weights"] = json!(vec![1.0; 10_000]);
                g["nodes"][0].as_object_mut().unwrap().remove("skin");
            },
        ),
        case(
            "a skin of a million joints",
            Expect::Refused(&["m.gltf", "skins[0].joints", "1000000 joints"]),
            1.0,
            |g| g["skins"][0]["joints"] = json!(vec![1; 1_000_000]),
        ),
        case(
            "a joint index out of range",
            Expect::Refused(&["m.gltf", "accessors[1]", "element 0", "joint 1"]),
            1.0,
            |g| g["skins"][0]["joints"] = json!([1]),
        ),
        case(
            "a non-finite node weight",
            Expect::Refused(&["m.gltf", "nodes[0].weights", "not finite"]),
            1.0,
            |g| g["nodes"][0]["weights"] = json!(["INF"]),
        ),
        case(
            "a NaN in WEIGHTS_0",
            Expect::Refused(&["m.gltf", "accessors[2]", "WEIGHTS_0", "not finite"]),
            f32::NAN,
            |_| {},
        ),
        case(
            "an inverseBindMatrices accessor too short",
            Expect::Refused(&[
                "m.gltf",
                "skins[0].inverseBindMatrices",
                "1 matrices for 2 joints",
            ]),
            1.0,
            |g| g["accessors"][3]["count"] = json!(1),
        ),
        case(
            "joints whose hierarchy is a cycle",
            Expect::Refused(&["m.gltf", "cycle"]),
            1.0,
            |g| g["nodes"][2]["children"] = json!([1]),
        ),
        case(
            "a joint at the end of a chain of a million nodes",
            Expect::Done(&[]),
            1.0,
            |g| {
                let n = 1_000_000;
                let nodes = g["nodes"].as_array_mut().unwrap();
                nodes[2]["children"] = json!([3]);
                for k in 3..n {
                    nodes.push(json!({"children": [k + 1]}));
                }
                nodes.push(json!({"translation": [0, 0, 1e-6]}));
                g["skins"][0]["joints"] = json!([1, n]);
            },
        ),
    ]
}
