//! Farm rendering: a scene rendered as 7 tiles and merged is byte-identical
//! to the whole render; merge refuses tiles that do not make one image.

use std::path::{Path, PathBuf};
use std::process::Command;

fn glint(args: &[&str]) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .args(args)
        .output()
        .expect("glint runs");
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("tiles-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const SCENE: &str = r#"
[render]
width = 61
height = 47
shadows = true

[camera]
position = [0.0, 2.0, 5.0]

[ambient]
intensity = [0.1, 0.1, 0.1]

[[lights]]
type = "area"
center = [1.0, 4.0, 1.0]
edge_u = [2.0, 0.0, 0.0]
edge_v = [0.0, 0.0, 2.0]
samples = 9

[[lights]]
type = "point"
position = [-3.0, 3.0, 2.0]
diffuse = [0.3, 0.3, 0.4]

[materials.m]
kd = [0.7, 0.6, 0.2]
ks = [0.4, 0.4, 0.4]
shininess = 30

[[objects]]
primitive = "torus"
segments = 24
sides = 12
material = "m"
rotation_axis = [1, 0, 0]
rotation_degrees = 60

[[objects]]
primitive = "plane"
size = 8
translation = [0, -1, 0]
material = "m"
"#;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn seven_tiles_merge_to_the_whole_render_bit_for_bit() {
    let dir = temp_dir("seven");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    for spp in ["1", "16"] {
        let whole = dir.join(format!("whole-{spp}.exr"));
        let aov = "depth,normal,albedo,triangle";
        let (ok, e) = glint(&[
            "render",
            s(&scene),
            "-o",
            s(&whole),
            "--spp",
            spp,
            "--aov",
            aov,
            "--quiet",
        ]);
        assert!(ok, "{e}");
        let mut tiles = Vec::new();
        for i in 0..7 {
            let t = dir.join(format!("tile-{spp}-{i}.exr"));
            let tile = format!("{i}/7");
            let (ok, e) = glint(&[
                "render",
                s(&scene),
                "-o",
                s(&t),
                "--spp",
                spp,
                "--aov",
                aov,
                "--tile",
                &tile,
                "--quiet",
            ]);
            assert!(ok, "{e}");
            tiles.push(t);
        }
        // Merge in a scrambled order.
        tiles.swap(0, 5);
        tiles.swap(2, 6);
        let merged = dir.join(format!("merged-{spp}.exr"));
        let mut args = vec!["merge"];
        args.extend(tiles.iter().map(|p| s(p)));
        args.extend(["-o", s(&merged)]);
        let (ok, e) = glint(&args);
        assert!(ok, "{e}");
        assert!(
            std::fs::read(&whole).unwrap() == std::fs::read(&merged).unwrap(),
            "spp {spp}: merged EXR differs from the whole render"
        );
        // And as PNG.
        let whole_png = dir.join(format!("whole-{spp}.png"));
        let (ok, e) = glint(&[
            "render",
            s(&scene),
            "-o",
            s(&whole_png),
            "--spp",
            spp,
            "--quiet",
        ]);
        assert!(ok, "{e}");
        let merged_png = dir.join(format!("merged-{spp}.png"));
        args.pop();
        args.push(s(&merged_png));
        let (ok, e) = glint(&args);
        assert!(ok, "{e}");
        assert!(std::fs::read(&whole_png).unwrap() == std::fs::read(&merged_png).unwrap());
    }
}

#[test]
fn a_tile_keeps_the_whole_image_as_display_window_and_its_settings() {
    let dir = temp_dir("window");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let t = dir.join("t.exr");
    let (ok, e) = glint(&[
        "render",
        s(&scene),
        "-o",
        s(&t),
        "--pixel-bounds",
        "10,30,5,20",
        "--spp",
        "4",
        "--seed",
        "9",
        "--quiet",
    ]);
    assert!(ok, "{e}");
    let read = glint::image_io::read(&t).unwrap();
    let r = read.image.region;
    assert_eq!((r.x0, r.x1, r.y0, r.y1), (10, 30, 5, 20));
    assert_eq!((read.image.width, read.image.height), (61, 47));
    let get = |k: &str| {
        read.metadata
            .iter()
            .find(|(key, _)| key == k)
            .map(|(_, v)| v.clone())
    };
    assert_eq!(get("spp").as_deref(), Some("4"));
    assert_eq!(get("seed").as_deref(), Some("9"));
    assert_eq!(get("shading").as_deref(), Some("phong"));
    assert_eq!(get("backend").as_deref(), Some("raytrace"));
    assert!(get("render_ms").unwrap().parse::<f64>().unwrap() > 0.0);
    // The crop window 0.5..1 × 0..0.5 is pixels ceil(30.5)=31..61, 0..ceil(23.5)=24.
    let c = dir.join("c.exr");
    let (ok, e) = glint(&[
        "render",
        s(&scene),
        "-o",
        s(&c),
        "--crop-window",
        "0.5,1,0,0.5",
        "--quiet",
    ]);
    assert!(ok, "{e}");
    let r = glint::image_io::read(&c).unwrap().image.region;
    assert_eq!((r.x0, r.x1, r.y0, r.y1), (31, 61, 0, 24));
}

#[test]
fn merge_refuses_missing_overlapping_and_mismatched_tiles() {
    let dir = temp_dir("refuse");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let tile = |name: &str, extra: &[&str]| {
        let p = dir.join(name);
        let mut args = vec!["render", s(&scene), "-o", s(&p), "--quiet"];
        args.extend_from_slice(extra);
        let (ok, e) = glint(&args);
        assert!(ok, "{e}");
        p
    };
    let t0 = tile("t0.exr", &["--tile", "0/3"]);
    let t1 = tile("t1.exr", &["--tile", "1/3"]);
    let t2 = tile("t2.exr", &["--tile", "2/3"]);
    let t2_seed = tile("t2s.exr", &["--tile", "2/3", "--seed", "5"]);
    let wide = tile("wide.exr", &["--pixel-bounds", "0,61,10,30"]);
    let out = dir.join("full.exr");
    let merge = |parts: &[&Path]| {
        let mut args = vec!["merge"];
        args.extend(parts.iter().map(|p| s(p)));
        args.extend(["-o", s(&out)]);
        glint(&args)
    };
    let (ok, e) = merge(&[&t0, &t2]);
    assert!(!ok && e.contains("missing tile 1/3"), "{e}");
    let (ok, e) = merge(&[&t0, &t1, &t2, &wide]);
    assert!(
        !ok && e.contains("overlap") && e.contains("wide.exr"),
        "{e}"
    );
    let (ok, e) = merge(&[&t0, &t1, &t2_seed]);
    assert!(
        !ok && e.contains("not tiles of the same render") && e.contains("seed = 0 vs 5"),
        "{e}"
    );
    assert!(!out.exists(), "no output on refusal");
    let (ok, e) = merge(&[&t0, &t1, &t2]);
    assert!(ok, "{e}");
}
