//! Class 11, hostile textured materials (spec/textures.md): images whose
//! header declares too much, that are cut short or are not what they say,
//! references to images, samplers and TEXCOORD sets that do not exist,
//! non-finite texture transforms, cutoffs and scales, and a BLEND stack of
//! thousands of layers. Each is refused before a pixel is written, in one
//! line naming the file and the item (glTF's JSON path, or the TOML key
//! and line), or, for the BLEND stack (which the spec renders), renders
//! within the harness's limits. JSON has no NaN: `1e39` stands for a
//! non-finite value (it reads as infinity in f32); TOML's `nan` is tried
//! where TOML takes the value.
//!
//! One message was wrong when the cases were added: a `texCoord` of 3 on
//! a primitive with TEXCOORD_0 only was refused as reading "TEXCOORD_1"
//! (the first set missing below it), which the file never asks for.

use std::path::Path;

use serde_json::{Value, json};

use super::{Case, Expect, Setup, write};

/// Positions, normals, UVs and indices of a quad facing +z (140 bytes).
fn quad_bin() -> Vec<u8> {
    let corners = [(-1.0f32, 1.0f32), (-1.0, -1.0), (1.0, -1.0), (1.0, 1.0)];
    let uvs = [(0.0f32, 0.0f32), (0.0, 1.0), (1.0, 1.0), (1.0, 0.0)];
    let mut b = Vec::new();
    for (x, y) in corners {
        b.extend([x, y, 0.0].iter().flat_map(|f| f.to_le_bytes()));
    }
    for _ in 0..4 {
        b.extend([0.0f32, 0.0, 1.0].iter().flat_map(|f| f.to_le_bytes()));
    }
    for (u, v) in uvs {
        b.extend([u, v].iter().flat_map(|f| f.to_le_bytes()));
    }
    b.extend([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()));
    b
}

/// A textured quad (`q.bin`, image `t.png`) in front of its own camera.
fn quad_gltf() -> Value {
    json!({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0, 0, 3]}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
            "indices": 3, "material": 0}]}],
        "materials": [{"name": "tex", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
            "metallicFactor": 0}}],
        "textures": [{"source": 0, "sampler": 0}], "samplers": [{}], "images": [{"uri": "t.png"}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [-1, -1, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"}],
        "bufferViews": [
            {"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 48},
            {"buffer": 0, "byteOffset": 96, "byteLength": 32},
            {"buffer": 0, "byteOffset": 128, "byteLength": 12}],
        "buffers": [{"uri": "q.bin", "byteLength": 140}]
    })
}

/// A good 8-bit PNG (the repository's checker texture).
fn png() -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/textures/checker.png"))
        .unwrap()
}

/// `png` with its IHDR size set to `w` × `h` (and the chunk's CRC fixed).
fn resized_png(w: u32, h: u32) -> Vec<u8> {
    let mut p = png();
    p[16..20].copy_from_slice(&w.to_be_bytes());
    p[20..24].copy_from_slice(&h.to_be_bytes());
    let crc = crc32(&p[12..29]);
    p[29..33].copy_from_slice(&crc.to_be_bytes());
    p
}

fn crc32(data: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in data {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 == 1 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// The model as text, with `"INF"` written as 1e39 (JSON has no
/// non-finite numbers; 1e39 overflows f32).
fn text(g: &Value) -> String {
    g.to_string().replace("\"INF\"", "1e39")
}

/// A case rendering `m.gltf` (the quad, changed by `edit`) with the
/// image bytes `image` written as `name` (`None`: the checker as t.png).
fn gltf_case(
    name: &str,
    expect: Expect,
    image: Option<ImageFile>,
    edit: impl Fn(&mut Value) + 'static,
) -> Case {
    Case::new(11, name, expect, move |d| {
        write(d, "q.bin", quad_bin());
        write(d, "t.png", png());
        let mut g = quad_gltf();
        if let Some((file, bytes)) = image {
            write(d, file, bytes());
            g["images"] = json!([{ "uri": file }]);
        }
        edit(&mut g);
        write(d, "m.gltf", text(&g));
        Setup::new(&["render", "m.gltf", "-o", "out.png"])
            .inputs(d, &["m.gltf", "q.bin"])
            .outputs(d, &["out.png"])
    })
}

/// A case rendering `s.toml`: a plane whose material `m` has `keys`, with
/// the image bytes `image` written as `file`.
fn toml_case(name: &str, expect: Expect, (file, image): ImageFile, keys: &'static str) -> Case {
    Case::new(11, name, expect, move |d| {
        write(d, file, image());
        write(
            d,
            "s.toml",
            format!(
                "[render]\nwidth = 24\nheight = 16\n[materials.m]\n{keys}\n[[objects]]\nprimitive = \"plane\"\nmaterial = \"m\"\n"
            ),
        );
        Setup::new(&["render", "s.toml", "-o", "out.png"])
            .inputs(d, &["s.toml", file])
            .outputs(d, &["out.png"])
    })
}

fn truncated_png() -> Vec<u8> {
    let p = png();
    p[..p.len() / 2].to_vec()
}

/// SOI, an APP0 segment, then huffman tables and a scan of nonsense.
fn bad_jpeg() -> Vec<u8> {
    let mut b = b"\xff\xd8\xff\xe0\x00\x10JFIF\x00".to_vec();
    for _ in 0..20 {
        b.extend(b"\xff\x00\xff\xc4\xff\xff\xff\xda");
    }
    b.extend([0x12, 0x34].repeat(50));
    b
}

/// A RIFF/WEBP header over bytes that are no WebP chunk.
fn fake_webp() -> Vec<u8> {
    let mut b = b"RIFF\x20\x00\x00\x00WEBPVP8X".to_vec();
    b.extend([0xde, 0xad].repeat(40));
    b
}

/// `n` BLEND quads 1e-4 apart in depth, alpha 0.3 (one primitive).
fn blend_stack(n: u32) -> (Value, Vec<u8>) {
    let (mut pos, mut nor, mut idx) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..n {
        let z = -(k as f32) * 1e-4;
        for (x, y) in [(-1.0f32, 1.0f32), (-1.0, -1.0), (1.0, -1.0), (1.0, 1.0)] {
            pos.extend([x, y, z].iter().flat_map(|f| f.to_le_bytes()));
            nor.extend([0.0f32, 0.0, 1.0].iter().flat_map(|f| f.to_le_bytes()));
        }
        let b = 4 * k;
        idx.extend(
            [b, b + 1, b + 2, b, b + 2, b + 3]
                .iter()
                .flat_map(|i| i.to_le_bytes()),
        );
    }
    let (p, q) = (pos.len(), nor.len());
    let data = [pos, nor, idx].concat();
    let g = json!({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2,
            "material": 0}]}],
        "materials": [{"alphaMode": "BLEND", "pbrMetallicRoughness": {
            "baseColorFactor": [1, 0.5, 0.2, 0.3], "metallicFactor": 0}}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4 * n, "type": "VEC3",
             "min": [-1, -1, -((n - 1) as f32) * 1e-4], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4 * n, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5125, "count": 6 * n, "type": "SCALAR"}],
        "bufferViews": [
            {"buffer": 0, "byteLength": p}, {"buffer": 0, "byteOffset": p, "byteLength": q},
            {"buffer": 0, "byteOffset": p + q, "byteLength": data.len() - p - q}],
        "buffers": [{"uri": "stack.bin", "byteLength": data.len()}]
    });
    (g, data)
}

/// An image file a case writes: its name and how its bytes are made.
type ImageFile = (&'static str, fn() -> Vec<u8>);

fn base_colour(g: &mut Value) -> &mut Value {
    &mut g["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]
}

pub fn class11() -> Vec<Case> {
    let refused = Expect::Refused;
    vec![
        gltf_case(
            "a PNG header wider than a texture may be",
            refused(&["m.gltf: images[0]", "100000×4 texels", "1 to 16384"]),
            Some(("wide.png", || resized_png(100_000, 4))),
            |_| {},
        ),
        Case::new(
            11,
            "a PNG header over the texture budget",
            refused(&["m.gltf: images[0]", "16384×16384 texels", "over the budget"]),
            |d| {
                write(d, "q.bin", quad_bin());
                write(d, "big.png", resized_png(16384, 16384));
                let mut g = quad_gltf();
                g["images"] = json!([{"uri": "big.png"}]);
                write(d, "m.gltf", text(&g));
                Setup::new(&["render", "m.gltf", "-o", "out.png"])
                    .env("GLINT_MAX_MEMORY", "256M")
                    .outputs(d, &["out.png"])
            },
        ),
        gltf_case(
            "a truncated PNG",
            refused(&["m.gltf: images[0]", "corrupt or truncated PNG data"]),
            Some(("cut.png", truncated_png)),
            |_| {},
        ),
        gltf_case(
            "a JPEG with bad markers",
            refused(&["m.gltf: images[0]", "corrupt or truncated JPEG data"]),
            Some(("bad.jpg", bad_jpeg)),
            |_| {},
        ),
        gltf_case(
            "an EXT_texture_webp image that is not WebP",
            refused(&["m.gltf: images[0]", "corrupt or truncated WebP data"]),
            Some(("fake.webp", fake_webp)),
            |g| {
                g["extensionsUsed"] = json!(["EXT_texture_webp"]);
                g["extensionsRequired"] = json!(["EXT_texture_webp"]);
                g["textures"] = json!([{"extensions": {"EXT_texture_webp": {"source": 0}}}]);
            },
        ),
        gltf_case(
            "a KTX2 image",
            refused(&["m.gltf: images[0]", "KHR_texture_basisu"]),
            Some(("t.ktx2", || {
                let mut b = b"\xabKTX 20\xbb\r\n\x1a\n".to_vec();
                b.extend([0u8; 80]);
                b
            })),
            |g| g["images"][0]["mimeType"] = json!("image/ktx2"),
        ),
        gltf_case(
            "an embedded image cut short (data URI)",
            refused(&["m.gltf: images[0]", "corrupt or truncated PNG data"]),
            None,
            |g| g["images"] = json!([{"uri": "data:image/png;base64,iVBORw0KGgo="}]),
        ),
        gltf_case(
            "an image in a bufferView that does not exist",
            refused(&["m.gltf: images[0].bufferView", "does not exist"]),
            None,
            |g| g["images"] = json!([{"bufferView": 9, "mimeType": "image/png"}]),
        ),
        gltf_case(
            "an image file that is missing",
            refused(&["m.gltf: images[0]", "missing.png", "cannot read"]),
            None,
            |g| g["images"] = json!([{"uri": "missing.png"}]),
        ),
        gltf_case(
            "an image index out of range",
            refused(&["m.gltf: textures[0].source", "does not exist"]),
            None,
            |g| g["textures"] = json!([{"source": 5}]),
        ),
        gltf_case(
            "a sampler index out of range",
            refused(&["m.gltf: textures[0].sampler", "does not exist"]),
            None,
            |g| g["textures"] = json!([{"source": 0, "sampler": 7}]),
        ),
        gltf_case(
            "a texture index out of range",
            refused(&["m.gltf: materials[0]", "does not exist"]),
            None,
            |g| *base_colour(g) = json!({"index": 4}),
        ),
        gltf_case(
            "a KHR_texture_transform offset and scale of infinity",
            refused(&[
                "m.gltf: materials[0].pbrMetallicRoughness.baseColorTexture.extensions.KHR_texture_transform.offset",
                "finite",
            ]),
            None,
            |g| {
                g["extensionsUsed"] = json!(["KHR_texture_transform"]);
                *base_colour(g) = json!({"index": 0, "extensions": {"KHR_texture_transform":
                    {"offset": ["INF", 0], "scale": [1, "INF"]}}});
            },
        ),
        gltf_case(
            "a KHR_texture_transform rotation of infinity",
            refused(&["KHR_texture_transform.rotation", "finite"]),
            None,
            |g| {
                g["extensionsUsed"] = json!(["KHR_texture_transform"]);
                *base_colour(g) = json!({"index": 0, "extensions": {"KHR_texture_transform":
                    {"rotation": "INF"}}});
            },
        ),
        gltf_case(
            "a texCoord set the mesh lacks",
            refused(&[
                "m.gltf: meshes[0].primitives[0]",
                "reads TEXCOORD_3",
                "has TEXCOORD_0",
            ]),
            None,
            |g| *base_colour(g) = json!({"index": 0, "texCoord": 3}),
        ),
        gltf_case(
            "a KHR_texture_transform texCoord the mesh lacks",
            refused(&["m.gltf: meshes[0].primitives[0]", "reads TEXCOORD_9"]),
            None,
            |g| {
                g["extensionsUsed"] = json!(["KHR_texture_transform"]);
                *base_colour(g) = json!({"index": 0, "extensions": {"KHR_texture_transform":
                    {"texCoord": 9}}});
            },
        ),
        gltf_case(
            "a negative alphaCutoff",
            refused(&["m.gltf: materials[0].alphaCutoff", "at least 0", "-0.5"]),
            None,
            |g| {
                g["materials"][0]["alphaMode"] = json!("MASK");
                g["materials"][0]["alphaCutoff"] = json!(-0.5);
            },
        ),
        gltf_case(
            "an alphaCutoff of infinity",
            refused(&["m.gltf: materials[0].alphaCutoff", "finite"]),
            None,
            |g| {
                g["materials"][0]["alphaMode"] = json!("MASK");
                g["materials"][0]["alphaCutoff"] = json!("INF");
            },
        ),
        gltf_case(
            "a normal texture whose scale is infinity",
            refused(&["m.gltf: materials[0].normalTexture.scale", "finite"]),
            None,
            |g| g["materials"][0]["normalTexture"] = json!({"index": 0, "scale": "INF"}),
        ),
        gltf_case(
            "an emissive strength of infinity",
            refused(&[
                "m.gltf: materials[0].extensions.KHR_materials_emissive_strength",
                "finite",
            ]),
            None,
            |g| {
                g["extensionsUsed"] = json!(["KHR_materials_emissive_strength"]);
                g["materials"][0]["emissiveFactor"] = json!([1, 1, 1]);
                g["materials"][0]["extensions"] =
                    json!({"KHR_materials_emissive_strength": {"emissiveStrength": "INF"}});
            },
        ),
        toml_case(
            "a TOML alpha_cutoff of nan",
            refused(&["s.toml:", "materials.m.alpha_cutoff", "finite", "NaN"]),
            ("t.png", png),
            "kd_texture = \"t.png\"\nalpha_cutoff = nan",
        ),
        toml_case(
            "a TOML kd_texture cut short",
            refused(&[
                "s.toml:",
                "materials.m.kd_texture",
                "corrupt or truncated PNG data",
            ]),
            ("cut.png", truncated_png),
            "kd_texture = \"cut.png\"",
        ),
        toml_case(
            "a TOML kd_texture JPEG with bad markers",
            refused(&[
                "s.toml:",
                "materials.m.kd_texture",
                "corrupt or truncated JPEG data",
            ]),
            ("bad.jpg", bad_jpeg),
            "kd_texture = \"bad.jpg\"",
        ),
        toml_case(
            "a TOML normal_texture that is WebP",
            refused(&["s.toml:", "materials.m.normal_texture", "PNG or JPEG"]),
            ("fake.webp", fake_webp),
            "normal_texture = \"fake.webp\"",
        ),
        Case::new(
            11,
            "a BLEND stack of 3000 layers, with shadows",
            Expect::Done(&[]),
            |d| {
                let (g, data) = blend_stack(3000);
                write(d, "stack.bin", data);
                write(d, "stack.gltf", g.to_string());
                write(
                    d,
                    "s.toml",
                    "[render]\nwidth = 48\nheight = 32\nshadows = true\n[camera]\nposition = [0, 0, 3]\n[[objects]]\nmesh = \"stack.gltf\"\n[[lights]]\ntype = \"point\"\nposition = [0.5, 0.5, 3]\n",
                );
                Setup::new(&["render", "s.toml", "-o", "out.png", "--quiet"])
                    .inputs(d, &["stack.gltf", "stack.bin"])
            },
        ),
    ]
}
