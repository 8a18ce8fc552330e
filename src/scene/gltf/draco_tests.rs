//! Every attribute of a Draco stream, for the texture work too: the
//! sphere of tests/data/compressed/parts-draco.glb (POSITION, NORMAL,
//! TEXCOORD_0, TANGENT, COLOR_0) against the same primitive of the
//! uncompressed parts.glb, read by the plain accessor path. gltf-transform
//! quantized it (its defaults): positions 14 bits, normals 10, texture
//! coordinates 12, colours 8, other attributes (TANGENT) 12 bits.

use std::collections::HashMap;
use std::path::Path;

use super::*;
use crate::scene::gltf::{Cx, container};
use glam::Vec3;

fn parsed_buffers<'a>(cx: &mut Cx, bytes: &'a [u8]) -> (container::Parsed<'a>, Buffers<'a>) {
    let parsed = container::parse(cx, bytes).unwrap();
    let data = vec![Some(container::load_buffer(cx, &parsed, 0, false).unwrap())];
    let buffers = Buffers {
        data,
        decoded: HashMap::new(),
    };
    (parsed, buffers)
}

#[test]
fn the_sphere_keeps_its_texture_coordinates_tangents_and_colours() {
    let root_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/compressed");
    let plain_bytes = std::fs::read(root_dir.join("parts.glb")).unwrap();
    let draco_bytes = std::fs::read(root_dir.join("parts-draco.glb")).unwrap();
    let mut cx = Cx {
        file: Path::new("parts.glb"),
        warnings: Vec::new(),
    };
    let (plain, plain_buffers) = parsed_buffers(&mut cx, &plain_bytes);
    let (draco, draco_buffers) = parsed_buffers(&mut cx, &draco_bytes);
    let (pr, dr) = (plain.doc.as_json(), draco.doc.as_json());
    let (pp, dp) = (&pr.meshes[0].primitives[1], &dr.meshes[0].primitives[1]);

    let ext = extension(&cx, dr, dp, "sphere")
        .unwrap()
        .expect("a Draco primitive");
    let s = decode(&cx, dr, &draco_buffers, dp, "sphere", &ext).unwrap();
    let plain_channel = |semantic: &str, attribute| {
        let a = accessor_of(pp, semantic).unwrap();
        accessor::read_channel(&cx, pr, &plain_buffers, a, attribute, semantic).unwrap()
    };
    let pos = plain_channel("POSITION", Attribute::Position).vec3s();
    let uv = plain_channel("TEXCOORD_0", Attribute::TexCoord).vec2s();
    let tangent = plain_channel("TANGENT", Attribute::Tangent).vec4s();
    let colour = plain_channel("COLOR_0", Attribute::Color).vec4s();

    assert_eq!(
        s.channels.keys().collect::<Vec<_>>(),
        ["COLOR_0", "NORMAL", "POSITION", "TANGENT", "TEXCOORD_0"]
    );
    let d_pos = s.channels["POSITION"].vec3s();
    let d_uv = s.channels["TEXCOORD_0"].vec2s();
    let d_tangent = s.channels["TANGENT"].vec4s();
    let d_colour = s.channels["COLOR_0"].vec4s();
    assert_eq!(s.channels["COLOR_0"].len(), s.points);
    assert_eq!(s.indices.len(), 288 * 3);
    // Each decoded point is an original vertex: the nearest by position
    // and texture coordinate (seams and poles repeat positions, not UVs).
    let (mut e_uv, mut e_tangent, mut e_colour) = (0.0f32, 0.0f32, 0.0f32);
    for i in 0..s.points {
        let key = |p: Vec3, t: [f32; 2]| (p, glam::Vec2::from(t));
        let (dp, dt) = key(d_pos[i], d_uv[i]);
        let o = (0..pos.len())
            .min_by(|&a, &b| {
                let da = pos[a].distance(dp) + glam::Vec2::from(uv[a]).distance(dt);
                let db = pos[b].distance(dp) + glam::Vec2::from(uv[b]).distance(dt);
                da.total_cmp(&db)
            })
            .unwrap();
        assert!(pos[o].distance(dp) < 1e-3, "point {i}");
        e_uv = e_uv.max(glam::Vec2::from(uv[o]).distance(dt));
        let (t, dt4) = (glam::Vec4::from(tangent[o]), glam::Vec4::from(d_tangent[i]));
        e_tangent = e_tangent.max((t.truncate() - dt4.truncate()).abs().max_element());
        assert_eq!(t.w, dt4.w, "point {i}: the tangent's handedness");
        e_colour = e_colour.max(
            (glam::Vec4::from(colour[o]) - glam::Vec4::from(d_colour[i]))
                .abs()
                .max_element(),
        );
    }
    eprintln!("Draco sphere: uv error {e_uv:.2e}, tangent {e_tangent:.2e}, colour {e_colour:.2e}");
    // One quantization step at each attribute's bit count (range 1 for UVs
    // and colours, 2 for the tangent's [-1, 1] components).
    assert!(e_uv <= 1.5 / 4095.0, "uv {e_uv}");
    assert!(e_tangent <= 2.0 / 4095.0, "tangent {e_tangent}");
    assert!(e_colour <= 1.0 / 255.0, "colour {e_colour}");
}
