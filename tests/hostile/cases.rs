//! The second round's hostile cases, by the classes of issue 15. Each
//! failed on main before this round (a hang, an abort, a panic, an
//! overwritten input, a refusal after the work, a silent non-finite pixel
//! or a broken promise) and is refused cleanly, or works, now. Class 4
//! (degenerate geometry) is in `degenerate.rs`.
//!
//! over 500 lines: one table of cases, each a few lines of set-up; split
//! by class it would only scatter the shared scene and file makers.

use std::path::Path;
use std::process::Command;

use super::{Case, Expect, Io, SMALL, Setup, fifo, write};

/// The triangle's 36 bytes of positions: (0,0,0), (1,0,0), (0,1,0).
pub(super) fn triangle_bin() -> Vec<u8> {
    [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect()
}

/// A .gltf of one triangle whose buffer is `uri` with `byte_length`.
fn gltf_with_buffer(uri: &str, byte_length: u64) -> String {
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],
"bufferViews":[{{"buffer":0,"byteLength":36}}],"buffers":[{{"uri":"{uri}","byteLength":{byte_length}}}]}}"#
    )
}

/// A .gltf whose positions and indices are in two external buffers
/// (`a.bin`, `b.bin`) of `byte_length` each.
fn two_buffers_gltf(byte_length: u64) -> String {
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
{{"bufferView":1,"componentType":5125,"count":3,"type":"SCALAR"}}],
"bufferViews":[{{"buffer":0,"byteLength":36}},{{"buffer":1,"byteLength":12}}],
"buffers":[{{"uri":"a.bin","byteLength":{byte_length}}},{{"uri":"b.bin","byteLength":{byte_length}}}]}}"#
    )
}

/// Runs glint in `dir` (for a case's set-up: tiles, images).
fn glint(dir: &Path, args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "set-up {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Three tiles of SMALL as EXR (t0..t2.exr) and two images a.png, b.png.
fn tiles(dir: &Path) {
    write(dir, "s.toml", SMALL);
    for i in 0..3 {
        let t = format!("{i}/3");
        let o = format!("t{i}.exr");
        glint(
            dir,
            &["render", "s.toml", "--tile", &t, "-o", &o, "--quiet"],
        );
    }
    glint(dir, &["render", "s.toml", "-o", "a.png", "--quiet"]);
    glint(
        dir,
        &[
            "render",
            "s.toml",
            "-o",
            "b.png",
            "--quiet",
            "--shading",
            "flat",
        ],
    );
}

/// An EXR of one pixel whose display window is `w`×`h`.
fn exr_with_display(path: &Path, w: usize, h: usize) {
    use exr::prelude::*;
    let layer = Layer::new(
        (1, 1),
        LayerAttributes::default(),
        Encoding::UNCOMPRESSED,
        AnyChannels::sort(SmallVec::from_vec(vec![
            AnyChannel::new("B", FlatSamples::F32(vec![0.0])),
            AnyChannel::new("G", FlatSamples::F32(vec![0.0])),
            AnyChannel::new("R", FlatSamples::F32(vec![0.0])),
        ])),
    );
    let img = Image::new(
        ImageAttributes::new(IntegerBounds::new((0, 0), (w, h))),
        layer,
    );
    img.write().to_file(path).unwrap();
}

/// A valid PNG of `w`×`h` black pixels, written row by row (a 16384²
/// one is 805 MB decoded and about 250 KB on disk).
fn black_png(path: &Path, w: u32, h: u32) {
    if path.exists() {
        return;
    }
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut enc = png::Encoder::new(file, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::Fast);
    let mut writer = enc.write_header().unwrap();
    let mut stream = writer.stream_writer().unwrap();
    let row = vec![0u8; w as usize * 3];
    for _ in 0..h {
        use std::io::Write;
        stream.write_all(&row).unwrap();
    }
    stream.finish().unwrap();
}

/// A scene whose render would take minutes: what a check made only after
/// the render would let run.
const SLOW: &str = "[render]\nwidth = 2048\nheight = 2048\nspp = 256\nshadows = true\n[[objects]]\nprimitive = \"sphere\"\n[[lights]]\ntype = \"area\"\ncenter = [0, 3, 0]\nedge_u = [1, 0, 0]\nedge_v = [0, 0, 1]\nsamples = 64\n";

fn class1() -> Vec<Case> {
    vec![
        Case::new(
            1,
            "glTF buffer URI is a FIFO",
            Expect::Refused(&["buffers[0]", "pipe.bin", "FIFO"]),
            |d| {
                fifo(d, "pipe.bin");
                write(d, "m.gltf", gltf_with_buffer("pipe.bin", 36));
                Setup::new(&["render", "m.gltf", "-o", "out.png"]).outputs(d, &["out.png"])
            },
        ),
        Case::new(
            1,
            "glTF buffer URI is a folder",
            Expect::Refused(&["buffers[0]", "is a folder"]),
            |d| {
                std::fs::create_dir_all(d.join("dir.bin")).unwrap();
                write(d, "m.gltf", gltf_with_buffer("dir.bin", 36));
                Setup::new(&["render", "m.gltf", "-o", "out.png"]).outputs(d, &["out.png"])
            },
        ),
        Case::new(
            1,
            "glTF buffer URI is a device",
            Expect::Refused(&["buffers[0]", "a device"]),
            |d| {
                write(d, "m.gltf", gltf_with_buffer("/dev/zero", 36));
                Setup::new(&["render", "m.gltf", "-o", "out.png", "--allow-outside-files"])
                    .outputs(d, &["out.png"])
            },
        ),
        Case::new(
            1,
            "scene mesh .glb is a FIFO",
            Expect::Refused(&["m.glb", "FIFO"]),
            |d| {
                fifo(d, "m.glb");
                write(d, "s.toml", "[[objects]]\nmesh = \"m.glb\"\n");
                Setup::new(&["render", "s.toml", "-o", "out.png"]).outputs(d, &["out.png"])
            },
        ),
        Case::new(
            1,
            "huge file of zeros named .glb",
            Expect::Refused(&["zeros.glb", "not a GLB file"]),
            |d| {
                let f = std::fs::File::create(d.join("zeros.glb")).unwrap();
                f.set_len(1 << 30).unwrap();
                Setup::new(&["render", "zeros.glb", "-o", "out.png"]).outputs(d, &["out.png"])
            },
        ),
        Case::new(
            1,
            "GLB whose header lies about its length",
            Expect::Refused(&["GLB header", "declares"]),
            |d| {
                let mut b = b"glTF".to_vec();
                b.extend(2u32.to_le_bytes());
                b.extend(4000u32.to_le_bytes());
                b.extend([0u8; 20]);
                write(d, "m.glb", b);
                Setup::new(&["render", "m.glb", "-o", "out.png"]).outputs(d, &["out.png"])
            },
        ),
        Case::new(
            1,
            "merge tile is a FIFO",
            Expect::Refused(&["t.exr", "FIFO"]),
            |d| {
                fifo(d, "t.exr");
                Setup::new(&["merge", "t.exr", "-o", "out.exr"]).outputs(d, &["out.exr"])
            },
        ),
        Case::new(
            1,
            "merge tile is a folder",
            Expect::Refused(&["t.exr", "is a folder"]),
            |d| {
                std::fs::create_dir_all(d.join("t.exr")).unwrap();
                Setup::new(&["merge", "t.exr", "-o", "out.exr"]).outputs(d, &["out.exr"])
            },
        ),
        Case::new(
            1,
            "compare input is a FIFO",
            Expect::Refused(&["a.png", "FIFO"]),
            |d| {
                fifo(d, "a.png");
                write(d, "b.png", b"x");
                Setup::new(&["compare", "a.png", "b.png"])
            },
        ),
        Case::new(
            1,
            "compare input is a device",
            Expect::Refused(&["a.png", "a device"]),
            |d| {
                std::os::unix::fs::symlink("/dev/zero", d.join("a.png")).unwrap();
                Setup::new(&["compare", "a.png", "a.png"])
            },
        ),
        Case::new(
            1,
            "compare input with the wrong magic",
            Expect::Refused(&["fake.png", "not a PNG file", "OpenEXR"]),
            |d| {
                tiles(d);
                std::fs::copy(d.join("t0.exr"), d.join("fake.png")).unwrap();
                Setup::new(&["compare", "fake.png", "a.png"])
            },
        ),
    ]
}

fn class2() -> Vec<Case> {
    vec![
        Case::new(
            2,
            "two external buffers of 1.5 GiB each",
            Expect::Refused(&["buffers[1]", "declare", "over glint's limit"]),
            |d| {
                for f in ["a.bin", "b.bin"] {
                    std::fs::File::create(d.join(f))
                        .unwrap()
                        .set_len(3 << 29)
                        .unwrap();
                }
                write(d, "m.gltf", two_buffers_gltf(3 << 29));
                Setup::new(&["render", "m.gltf", "-o", "out.png"]).outputs(d, &["out.png"])
            },
        ),
        Case::new(
            2,
            "external buffer of 12 GiB",
            Expect::Refused(&["buffers[0]", "over glint's limit"]),
            |d| {
                let f = std::fs::File::create(d.join("big.bin")).unwrap();
                f.set_len(12 << 30).unwrap();
                write(d, "m.gltf", gltf_with_buffer("big.bin", 12 << 30));
                Setup::new(&["render", "m.gltf", "-o", "out.png"]).outputs(d, &["out.png"])
            },
        ),
        Case::new(
            2,
            "tile with a 65536² display window",
            Expect::Refused(&["t.exr", "display window", "65536×65536"]),
            |d| {
                exr_with_display(&d.join("t.exr"), 65536, 65536);
                Setup::new(&["merge", "t.exr", "-o", "out.exr"]).outputs(d, &["out.exr"])
            },
        ),
        Case::new(
            2,
            "compare an EXR with a 2^30-pixel display window",
            Expect::Refused(&["t.exr", "display window"]),
            |d| {
                exr_with_display(&d.join("t.exr"), 1 << 15, 1 << 15);
                Setup::new(&["compare", "t.exr", "t.exr"])
            },
        ),
        Case::new(
            2,
            "tile with a bit-flipped display window",
            Expect::Refused(&["t.exr"]),
            |d| {
                exr_with_display(&d.join("t.exr"), 64, 64);
                let mut b = std::fs::read(d.join("t.exr")).unwrap();
                // The display window's xMax: find "displayWindow" and flip a high bit.
                let at = b.windows(13).position(|w| w == b"displayWindow").unwrap();
                let value = at + 14 + 6 + 4 + 8; // name, type "box2i", size, xMin, yMin
                b[value + 3] ^= 0x40;
                write(d, "t.exr", b);
                Setup::new(&["merge", "t.exr", "-o", "out.exr"]).outputs(d, &["out.exr"])
            },
        ),
        Case::new(
            2,
            "two small PNGs that decode to 16384²",
            Expect::Refused(&["memory"]),
            |d| {
                let big = Path::new(env!("CARGO_TARGET_TMPDIR")).join("hostile-black-16384.png");
                black_png(&big, 16384, 16384);
                std::fs::copy(&big, d.join("a.png")).unwrap();
                std::fs::copy(&big, d.join("b.png")).unwrap();
                Setup::new(&["compare", "a.png", "b.png"]).env("GLINT_MAX_MEMORY", "2G")
            },
        ),
        Case::new(
            2,
            "PNG header wider than any image",
            Expect::Refused(&["wide.png", "100000×1"]),
            |d| {
                black_png(&d.join("wide.png"), 100_000, 1);
                Setup::new(&["compare", "wide.png", "wide.png"])
            },
        ),
    ]
}

fn class3() -> Vec<Case> {
    vec![
        Case::new(
            3,
            "twelve highly subdivided planes",
            Expect::Refused(&["objects[", "subdivisions", "primitives to", "limit"]),
            |d| {
                let s = "[[objects]]\nprimitive = \"plane\"\nsubdivisions = 4000\n".repeat(12);
                write(d, "s.toml", s);
                Setup::new(&["render", "s.toml", "-o", "out.png"]).outputs(d, &["out.png"])
            },
        ),
        Case::new(
            3,
            "70,000 sphere objects",
            Expect::Refused(&["objects", "70000 objects", "limit of 65536"]),
            |d| {
                write(
                    d,
                    "s.toml",
                    "[[objects]]\nprimitive = \"sphere\"\n".repeat(70_000),
                );
                Setup::new(&["render", "s.toml", "-o", "out.png"]).outputs(d, &["out.png"])
            },
        ),
        Case::new(
            3,
            "a 2^28-pixel EXR with AOVs under 2 GiB",
            Expect::Refused(&["the render", "GiB", "available"]),
            |d| {
                write(d, "s.toml", SMALL);
                Setup::new(&[
                    "render",
                    "s.toml",
                    "--width",
                    "16384",
                    "--height",
                    "16384",
                    "--aov",
                    "depth,normal,albedo,triangle",
                    "-o",
                    "out.exr",
                ])
                .env("GLINT_MAX_MEMORY", "2G")
                .outputs(d, &["out.exr"])
            },
        ),
        Case::new(
            3,
            "primitives and glTF models over the total",
            Expect::Refused(&["triangles"]),
            |d| {
                write(d, "t.bin", triangle_bin());
                write(d, "m.gltf", gltf_with_buffer("t.bin", 36));
                write(
                    d,
                    "s.toml",
                    "[[objects]]\nprimitive = \"plane\"\nsubdivisions = 4096\n[[objects]]\nmesh = \"m.gltf\"\n",
                );
                Setup::new(&["render", "s.toml", "-o", "out.png"]).outputs(d, &["out.png"])
            },
        ),
    ]
}

fn class5() -> Vec<Case> {
    let warn = "[materials.m]\nkd = [2, 0, 0]\n[[objects]]\nprimitive = \"cube\"\nmaterial = \"m\"\n[render]\nwidth = 8\nheight = 8\n";
    vec![
        Case::new(
            5,
            "a warning to a full stderr",
            Expect::Exit(1, &[]),
            move |d| {
                write(d, "s.toml", warn);
                Setup::new(&["render", "s.toml", "-o", "out.png"]).io(Io::StderrFull)
            },
        ),
        Case::new(
            5,
            "--stats into a closed pipe",
            Expect::Refused(&["standard output"]),
            |d| {
                write(d, "s.toml", SMALL);
                Setup::new(&["render", "s.toml", "-o", "out.png", "--stats", "--quiet"])
                    .io(Io::StdoutClosed)
            },
        ),
        Case::new(
            5,
            "compare > /dev/full",
            Expect::Refused(&["standard output"]),
            |d| {
                tiles(d);
                Setup::new(&["compare", "a.png", "a.png"]).io(Io::StdoutFull)
            },
        ),
        Case::new(
            5,
            "--backend both > /dev/full",
            Expect::Exit(1, &["standard output"]),
            |d| {
                write(d, "s.toml", SMALL);
                Setup::new(&["render", "s.toml", "--backend", "both", "-o", "out.png"])
                    .io(Io::StdoutFull)
            },
        ),
        Case::new(
            5,
            "merge message to a full stderr",
            Expect::Exit(1, &[]),
            |d| {
                tiles(d);
                Setup::new(&["merge", "t0.exr", "t1.exr", "t2.exr", "-o", "m.exr"])
                    .io(Io::StderrFull)
            },
        ),
    ]
}

fn class6() -> Vec<Case> {
    vec![
        Case::new(
            6,
            "merge -o one of its tiles",
            Expect::Refused(&["t0.exr", "overwrite"]),
            |d| {
                tiles(d);
                Setup::new(&["merge", "t0.exr", "t1.exr", "t2.exr", "-o", "t0.exr"])
                    .inputs(d, &["t0.exr", "t1.exr", "t2.exr"])
            },
        ),
        Case::new(
            6,
            "merge -o another spelling of a tile",
            Expect::Refused(&["overwrite", "t1.exr"]),
            |d| {
                tiles(d);
                Setup::new(&[
                    "merge",
                    "t0.exr",
                    "t1.exr",
                    "t2.exr",
                    "-o",
                    "./sub/../t1.exr",
                ])
                .inputs(d, &["t0.exr", "t1.exr", "t2.exr"])
            },
        ),
        Case::new(
            6,
            "merge -o a hard link to a tile",
            Expect::Refused(&["overwrite", "t2.exr"]),
            |d| {
                tiles(d);
                std::fs::hard_link(d.join("t2.exr"), d.join("link.exr")).unwrap();
                Setup::new(&["merge", "t0.exr", "t1.exr", "t2.exr", "-o", "link.exr"])
                    .inputs(d, &["t0.exr", "t1.exr", "t2.exr", "link.exr"])
            },
        ),
        Case::new(
            6,
            "compare A B --diff A",
            Expect::Refused(&["a.png", "overwrite"]),
            |d| {
                tiles(d);
                Setup::new(&["compare", "a.png", "b.png", "--diff", "a.png"])
                    .inputs(d, &["a.png", "b.png"])
            },
        ),
        Case::new(
            6,
            "compare --diff through a symlink to B",
            Expect::Refused(&["overwrite", "b.png"]),
            |d| {
                tiles(d);
                std::os::unix::fs::symlink(d.join("b.png"), d.join("d.png")).unwrap();
                Setup::new(&["compare", "a.png", "b.png", "--diff", "d.png"])
                    .inputs(d, &["a.png", "b.png"])
            },
        ),
        Case::new(
            6,
            "render -o the model's buffer",
            Expect::Refused(&["data.png", "overwrite"]),
            |d| {
                write(d, "data.png", triangle_bin());
                write(d, "m.gltf", gltf_with_buffer("data.png", 36));
                Setup::new(&["render", "m.gltf", "-o", "data.png"])
                    .inputs(d, &["data.png", "m.gltf"])
            },
        ),
        Case::new(
            6,
            "--backend both writes over a model's buffer",
            Expect::Refused(&["x-raster.png", "overwrite"]),
            |d| {
                write(d, "x-raster.png", triangle_bin());
                write(d, "m.gltf", gltf_with_buffer("x-raster.png", 36));
                Setup::new(&["render", "m.gltf", "--backend", "both", "-o", "x.png"])
                    .inputs(d, &["x-raster.png", "m.gltf"])
            },
        ),
    ]
}

fn class7() -> Vec<Case> {
    vec![
        Case::new(
            7,
            "AOVs with a PNG output",
            Expect::Refused(&["x.png", "AOVs need an .exr"]),
            |d| {
                write(d, "s.toml", SLOW);
                Setup::new(&["render", "s.toml", "--aov", "depth", "-o", "x.png"])
                    .outputs(d, &["x.png"])
            },
        ),
        Case::new(
            7,
            "an output whose parent is a file",
            Expect::Refused(&["file.txt", "is a file, not a folder"]),
            |d| {
                write(d, "s.toml", SLOW);
                write(d, "file.txt", "x");
                Setup::new(&["render", "s.toml", "-o", "file.txt/x.png"])
            },
        ),
        Case::new(
            7,
            "an output name over NAME_MAX",
            Expect::Refused(&["over the limit of 255"]),
            |d| {
                write(d, "s.toml", SLOW);
                let name = "x".repeat(260) + ".png";
                let mut s = Setup::new(&["render", "s.toml", "-o"]);
                s.args.push(name.into());
                s
            },
        ),
        Case::new(
            7,
            "a non-ASCII scene path with an EXR output",
            Expect::Done(&[]),
            |d| {
                write(d, "场景 é.toml", SMALL);
                Setup::new(&["render", "场景 é.toml", "-o", "out.exr", "--quiet"])
            },
        ),
        Case::new(
            7,
            "--backend both: the diff path's folder is a file",
            Expect::Refused(&["is a file, not a folder"]),
            |d| {
                write(d, "s.toml", SLOW);
                write(d, "f", "x");
                Setup::new(&["render", "s.toml", "--backend", "both", "-o", "f/x.png"])
            },
        ),
    ]
}

fn class8() -> Vec<Case> {
    vec![
        Case::new(
            8,
            "a light intensity near f32's limit",
            Expect::Refused(&["lights[0].diffuse", "too large"]),
            |d| {
                write(
                    d,
                    "s.toml",
                    "[[objects]]\nprimitive = \"cube\"\n[[lights]]\ntype = \"point\"\nposition = [0, 3, 4]\ndiffuse = [3e38, 3e38, 3e38]\n",
                );
                Setup::new(&["render", "s.toml", "-o", "out.png"]).outputs(d, &["out.png"])
            },
        ),
        Case::new(
            8,
            "a tiny attenuation constant",
            Expect::Refused(&["lights[0].attenuation", "times as bright"]),
            |d| {
                write(
                    d,
                    "s.toml",
                    "[[objects]]\nprimitive = \"cube\"\n[[lights]]\ntype = \"point\"\nposition = [0, 3, 4]\ndiffuse = [1e6, 1e6, 1e6]\nattenuation = [1e-30, 0, 0]\n",
                );
                Setup::new(&["render", "s.toml", "-o", "out.png"]).outputs(d, &["out.png"])
            },
        ),
        Case::new(
            8,
            "a huge background",
            Expect::Refused(&["render.background", "too large"]),
            |d| {
                write(
                    d,
                    "s.toml",
                    "[render]\nbackground = [3e38, 0, 0]\nspp = 4\n",
                );
                Setup::new(&["render", "s.toml", "-o", "out.exr"]).outputs(d, &["out.exr"])
            },
        ),
        Case::new(
            8,
            "a huge ambient intensity",
            Expect::Refused(&["ambient.intensity", "too large"]),
            |d| {
                write(
                    d,
                    "s.toml",
                    "[ambient]\nintensity = [1e30, 1e30, 1e30]\n[[objects]]\nprimitive = \"cube\"\n",
                );
                Setup::new(&["render", "s.toml", "-o", "out.exr"]).outputs(d, &["out.exr"])
            },
        ),
        Case::new(
            8,
            "a glTF light near f32's limit",
            Expect::Refused(&["light 0", "too large"]),
            |d| {
                write(d, "t.bin", triangle_bin());
                let mut g: serde_json::Value =
                    serde_json::from_str(&gltf_with_buffer("t.bin", 36)).unwrap();
                g["extensionsUsed"] = serde_json::json!(["KHR_lights_punctual"]);
                g["extensions"] = serde_json::json!({"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 3e38}]}});
                g["nodes"] = serde_json::json!([{"mesh": 0}, {"extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [0, 0, 3]}]);
                g["scenes"] = serde_json::json!([{"nodes": [0, 1]}]);
                write(d, "m.gltf", g.to_string());
                Setup::new(&["render", "m.gltf", "-o", "out.exr"]).outputs(d, &["out.exr"])
            },
        ),
        Case::new(
            8,
            "a coefficient near f32's limit",
            Expect::Refused(&["materials.m.kd", "too large"]),
            |d| {
                write(
                    d,
                    "s.toml",
                    "[materials.m]\nkd = [3e38, 0, 0]\n[[objects]]\nprimitive = \"cube\"\nmaterial = \"m\"\n",
                );
                Setup::new(&["render", "s.toml", "-o", "out.exr"]).outputs(d, &["out.exr"])
            },
        ),
    ]
}

fn class9() -> Vec<Case> {
    vec![
        Case::new(
            9,
            "--threads in the thousands",
            Expect::Refused(&["--threads 5000", "over the limit"]),
            |d| {
                write(d, "s.toml", SMALL);
                Setup::new(&["render", "s.toml", "--threads", "5000", "-o", "out.png"])
                    .outputs(d, &["out.png"])
            },
        ),
        Case::new(
            9,
            "a render that would take years",
            Expect::Refused(&["would cost", "--force"]),
            |d| {
                write(d, "s.toml", SMALL);
                Setup::new(&[
                    "render", "s.toml", "--width", "4096", "--height", "4096", "--spp", "65536",
                    "-o", "out.png",
                ])
                .outputs(d, &["out.png"])
            },
        ),
        Case::new(
            9,
            "32,000 warnings",
            Expect::Done(&["more distinct warnings not shown"]),
            |d| {
                let mut s = String::from("[render]\nwidth = 8\nheight = 8\n");
                for k in 0..32_000 {
                    s += &format!("[materials.m{k}]\nkd = [2, 0, 0]\n");
                }
                write(d, "s.toml", s);
                Setup::new(&["render", "s.toml", "-o", "out.png"])
            },
        ),
        Case::new(
            9,
            "a legal 244-character output name",
            Expect::Done(&[]),
            |d| {
                write(d, "s.toml", SMALL);
                let name = "x".repeat(240) + ".png";
                let mut s = Setup::new(&["render", "s.toml", "--quiet", "-o"]);
                s.args.push(name.into());
                s
            },
        ),
        Case::new(9, "an f32-overflowing direction", Expect::Done(&[]), |d| {
            write(
                d,
                "s.toml",
                "[render]\nwidth = 8\nheight = 8\n[[objects]]\nprimitive = \"cube\"\n[[lights]]\ntype = \"directional\"\ndirection = [1e20, 1e20, 0]\n",
            );
            Setup::new(&["render", "s.toml", "-o", "out.png", "--quiet"])
        }),
        Case::new(
            9,
            "an f32-overflowing position is too large, not zero",
            Expect::Refused(&["camera.position", "too large"]),
            |d| {
                write(d, "s.toml", "[camera]\nposition = [1e39, 0, 0]\n");
                Setup::new(&["render", "s.toml", "-o", "out.png"]).outputs(d, &["out.png"])
            },
        ),
        Case::new(
            9,
            "a BOM-prefixed .gltf",
            Expect::Done(&["byte-order mark"]),
            |d| {
                write(d, "t.bin", triangle_bin());
                let mut b = b"\xEF\xBB\xBF".to_vec();
                b.extend(gltf_with_buffer("t.bin", 36).into_bytes());
                write(d, "m.gltf", b);
                Setup::new(&[
                    "render", "m.gltf", "-o", "out.png", "--width", "8", "--height", "8",
                ])
            },
        ),
        Case::new(
            9,
            "two spellings of one scene path merge",
            Expect::Done(&["merged 2 tiles"]),
            |d| {
                std::fs::create_dir_all(d.join("scenes")).unwrap();
                write(d, "scenes/s.toml", SMALL);
                glint(
                    d,
                    &[
                        "render",
                        "scenes/s.toml",
                        "--tile",
                        "0/2",
                        "-o",
                        "t0.exr",
                        "--quiet",
                    ],
                );
                glint(
                    d,
                    &[
                        "render",
                        "./scenes/s.toml",
                        "--tile",
                        "1/2",
                        "-o",
                        "t1.exr",
                        "--quiet",
                    ],
                );
                Setup::new(&["merge", "t0.exr", "t1.exr", "-o", "m.exr"])
                    .inputs(d, &["t0.exr", "t1.exr"])
            },
        ),
    ]
}

/// Every second-round case.
pub fn all() -> Vec<Case> {
    let mut v = class1();
    v.extend(class2());
    v.extend(class3());
    v.extend(super::degenerate::class4());
    v.extend(class5());
    v.extend(class6());
    v.extend(class7());
    v.extend(class8());
    v.extend(class9());
    v
}
