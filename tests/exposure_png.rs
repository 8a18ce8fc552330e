//! `--exposure EV` / `[render] exposure` (glint's extension: the colour
//! film scaled by 2^EV before any encoding, PNG and EXR alike) and the
//! sRGB chunk of PNGs written with `--srgb`, through the `glint` binary.
//! Expected values are worked by hand from docs/conventions.md's output
//! encoding: byte = floor(clamp(v, 0, 1)·255 + 0.5), after the sRGB curve
//! with `--srgb`.

use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A background of exact binary fractions (so that 2^EV times it is exact
/// too) and a plane lit by ambient light only in the middle.
const SCENE: &str = r#"
[render]
width = 24
height = 16
background = [0.25, 0.125, 0.0625]

[camera]
position = [0.0, 0.0, 3.0]

[ambient]
intensity = [0.5, 0.5, 0.5]

[[lights]]
type = "directional"
direction = [0.0, 0.0, -1.0]
diffuse = [0.3, 0.3, 0.3]

[materials.grey]
ka = [0.5, 0.5, 0.5]
kd = [0.5, 0.5, 0.5]

[[objects]]
primitive = "plane"
size = 1.0
material = "grey"
rotation_axis = [1.0, 0.0, 0.0]
rotation_degrees = 90.0
"#;

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("exposure-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn glint(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_glint"))
        .args(args)
        .output()
        .expect("the glint binary runs")
}

/// Renders `scene` to `out` with `extra` flags; asserts success.
fn render(scene: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec![
        "render",
        scene.to_str().unwrap(),
        "-q",
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = glint(&args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn scene_file(d: &Path, extra_render: &str) -> PathBuf {
    let p = d.join("scene.toml");
    let text = SCENE.replace("[render]\n", &format!("[render]\n{extra_render}"));
    std::fs::write(&p, text).unwrap();
    p
}

/// 8-bit RGB pixel (x, y) of a PNG.
fn png_pixel(path: &Path, x: u32, y: u32) -> [u8; 3] {
    let img = image::open(path).unwrap().to_rgb8();
    img.get_pixel(x, y).0
}

fn exr_pixel(path: &Path, x: u32, y: u32) -> [f32; 3] {
    let r = glint::image_io::read(path).unwrap();
    r.image.pixel(x, y).to_array()
}

#[test]
fn exposure_scales_the_film_by_two_to_the_ev() {
    let d = dir("known-answer");
    let scene = scene_file(&d, "");
    let (plain, up, down) = (d.join("plain.exr"), d.join("up.exr"), d.join("down.exr"));
    render(&scene, &plain, &[]);
    render(&scene, &up, &["--exposure", "1"]);
    render(&scene, &down, &["--exposure", "-2.0"]);
    // The background: exactly the scene's, then ×2 and ×1/4.
    assert_eq!(exr_pixel(&plain, 0, 0), [0.25, 0.125, 0.0625]);
    assert_eq!(exr_pixel(&up, 0, 0), [0.5, 0.25, 0.125]);
    assert_eq!(exr_pixel(&down, 0, 0), [0.0625, 0.03125, 0.015625]);
    // The plane in the middle faces +z, its light is behind it (direction
    // points toward the light): Ka·Ia = 0.5·0.5, then ×2.
    assert_eq!(exr_pixel(&plain, 12, 8), [0.25; 3]);
    assert_eq!(exr_pixel(&up, 12, 8), [0.5; 3]);

    // PNG: the scaled value is what is encoded, 0.25 → 64 and 0.5 → 128
    // (floor(v·255 + 0.5)).
    let (plain, up) = (d.join("plain.png"), d.join("up.png"));
    render(&scene, &plain, &[]);
    render(&scene, &up, &["--exposure", "1"]);
    assert_eq!(png_pixel(&plain, 0, 0), [64, 32, 16]);
    assert_eq!(png_pixel(&up, 0, 0), [128, 64, 32]);

    // The scene key does the same, and the flag wins over it.
    let keyed = scene_file(&d, "exposure = 1.0\n");
    let k = d.join("keyed.png");
    render(&keyed, &k, &[]);
    assert_eq!(std::fs::read(&k).unwrap(), std::fs::read(&up).unwrap());
    render(&keyed, &k, &["--force", "--exposure", "0"]);
    assert_eq!(png_pixel(&k, 0, 0), [64, 32, 16]);
}

#[test]
fn exposure_zero_writes_the_same_bytes_as_no_flag() {
    let d = dir("zero");
    let scene = scene_file(&d, "");
    for ext in ["png", "exr"] {
        let (a, b) = (d.join(format!("a.{ext}")), d.join(format!("b.{ext}")));
        render(&scene, &a, &[]);
        render(&scene, &b, &["--exposure", "0"]);
        assert_eq!(
            std::fs::read(&a).unwrap(),
            std::fs::read(&b).unwrap(),
            "{ext}"
        );
    }
}

#[test]
fn bad_exposures_are_refused_in_one_line() {
    let d = dir("bad");
    let scene = scene_file(&d, "");
    let out = d.join("x.png");
    for ev in ["nan", "inf", "21", "-100", "abc"] {
        let o = glint(&[
            "render",
            scene.to_str().unwrap(),
            "-q",
            "-o",
            out.to_str().unwrap(),
            "--exposure",
            ev,
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && o.status.code() != Some(101),
            "--exposure {ev}: {err}"
        );
        assert!(
            err.contains("--exposure") || err.contains("exposure"),
            "--exposure {ev}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    for (value, says) in [
        ("50.0", "out of range"),
        ("\"bright\"", "expected a number"),
    ] {
        let bad = scene_file(&d, &format!("exposure = {value}\n"));
        let o = glint(&[
            "render",
            bad.to_str().unwrap(),
            "-q",
            "-o",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "exposure = {value}");
        assert!(
            err.contains("scene.toml") && err.contains("exposure") && err.contains(says),
            "exposure = {value}: {err}"
        );
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
    assert!(!out.exists());
}

/// The PNG's sRGB rendering intent, gAMA and cHRM presence, and its
/// chunk types in order (read with the `png` crate, which checks CRCs).
fn png_chunks(path: &Path) -> (Option<png::SrgbRenderingIntent>, bool, bool, Vec<String>) {
    let bytes = std::fs::read(path).unwrap();
    let reader = png::Decoder::new(Cursor::new(bytes.clone()))
        .read_info()
        .unwrap();
    let info = reader.info();
    let (srgb, gama, chrm) = (
        info.srgb,
        info.gama_chunk.is_some(),
        info.chrm_chunk.is_some(),
    );
    let mut types = Vec::new();
    let mut at = 8;
    while at + 8 <= bytes.len() {
        let len = u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        types.push(String::from_utf8_lossy(&bytes[at + 4..at + 8]).into_owned());
        at += 12 + len;
    }
    (srgb, gama, chrm, types)
}

#[test]
fn srgb_pngs_carry_the_srgb_chunk_and_plain_ones_none() {
    let d = dir("srgb-chunk");
    let scene = scene_file(&d, "");
    let (plain, srgb) = (d.join("plain.png"), d.join("srgb.png"));
    render(&scene, &plain, &[]);
    render(&scene, &srgb, &["--srgb"]);
    let (intent, gama, chrm, types) = png_chunks(&srgb);
    assert_eq!(intent, Some(png::SrgbRenderingIntent::Perceptual));
    assert!(!gama && !chrm, "the sRGB chunk alone: {types:?}");
    assert_eq!(types[..2], ["IHDR", "sRGB"], "{types:?}");
    // The bytes are the sRGB curve's: 0.25 → 1.055·0.25^(1/2.4) − 0.055
    // = 0.5371 → 137; 0.125 → 0.3900 → 99; 0.0625 → 0.2801 → 71.
    assert_eq!(png_pixel(&srgb, 0, 0), [137, 99, 71]);

    let (intent, gama, chrm, types) = png_chunks(&plain);
    assert_eq!(intent, None, "{types:?}");
    assert!(
        !gama && !chrm && !types.iter().any(|t| t == "iCCP"),
        "{types:?}"
    );
    assert_eq!(png_pixel(&plain, 0, 0), [64, 32, 16]);

    // A tile PNG keeps both chunks, the sRGB one first; merged, the tiles
    // are the whole image's bytes.
    let tiles: Vec<PathBuf> = (0..2).map(|i| d.join(format!("t{i}.png"))).collect();
    for (i, t) in tiles.iter().enumerate() {
        render(&scene, t, &["--srgb", "--tile", &format!("{i}/2")]);
        let (intent, _, _, types) = png_chunks(t);
        assert_eq!(intent, Some(png::SrgbRenderingIntent::Perceptual));
        assert_eq!(types[..3], ["IHDR", "sRGB", "iTXt"], "{types:?}");
    }
    let merged = d.join("merged.png");
    let mut args = vec!["merge"];
    args.extend(tiles.iter().map(|t| t.to_str().unwrap()));
    args.extend(["-o", merged.to_str().unwrap()]);
    let o = glint(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let whole = image::open(&srgb).unwrap().to_rgb8();
    assert_eq!(image::open(&merged).unwrap().to_rgb8(), whole);
}
