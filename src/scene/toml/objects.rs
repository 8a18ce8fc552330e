//! An object's placement and its built-in primitives: `translation`,
//! `rotation_axis`, `rotation_degrees`, `scale`, and `primitive = "sphere"`
//! (or icosphere, plane, cube, torus) with its size keys.

use glam::{Mat4, Quat, Vec3};

use super::reader::Tbl;
use crate::error::Result;
use crate::scene::MeshData;
use crate::scene::primitives;

pub(super) const TRANSFORM_KEYS: &[&str] =
    &["translation", "rotation_axis", "rotation_degrees", "scale"];

pub(super) fn read_transform(t: &Tbl) -> Result<Mat4> {
    let translation = t.vec3("translation")?.unwrap_or(Vec3::ZERO);
    let axis = t.direction("rotation_axis")?.unwrap_or(Vec3::Y);
    let degrees = t.number("rotation_degrees")?.unwrap_or(0.0);
    let scale = t.vec3("scale")?.unwrap_or(Vec3::ONE);
    if scale.x * scale.y * scale.z == 0.0 {
        return Err(t.err(
            "scale",
            "must not have a zero component (the mesh would be flat)",
        ));
    }
    Ok(Mat4::from_scale_rotation_translation(
        scale,
        Quat::from_axis_angle(axis, degrees.to_radians()),
        translation,
    ))
}

/// Primitive names and the size keys each takes.
const PRIMITIVES: &[(&str, &[&str])] = &[
    ("sphere", &["radius", "segments", "rings"]),
    ("icosphere", &["radius", "subdivisions"]),
    ("plane", &["size", "subdivisions"]),
    ("cube", &["size"]),
    ("torus", &["radius", "tube_radius", "segments", "sides"]),
];

pub(super) fn read_primitive(t: &Tbl, name: &str) -> Result<MeshData> {
    let Some((_, keys)) = PRIMITIVES.iter().find(|(n, _)| *n == name) else {
        let names: Vec<_> = PRIMITIVES.iter().map(|(n, _)| format!("\"{n}\"")).collect();
        return Err(t.err(
            "primitive",
            format!(
                "unknown primitive \"{name}\" (expected one of {})",
                names.join(", ")
            ),
        ));
    };
    let mut allowed = vec!["primitive", "material", "name"];
    allowed.extend_from_slice(TRANSFORM_KEYS);
    allowed.extend_from_slice(keys);
    t.only(&allowed)?;
    let radius = t.positive("radius")?.unwrap_or(1.0);
    let size = t.positive("size")?.unwrap_or(2.0);
    let count = |k: &str, default: u32, max: u32| -> Result<u32> {
        Ok(t.integer(k, 0..max as i64 + 1)?.unwrap_or(default))
    };
    // Count the triangles before generating any, against the budget.
    let budget = |key: &str, tris: u64| -> Result<()> {
        let limit = t.cx.options.max_primitive_triangles;
        if tris > limit as u64 {
            return Err(t.err(
                key,
                format!("would make {tris} triangles, over the limit of {limit}"),
            ));
        }
        Ok(())
    };
    Ok(match name {
        "sphere" => {
            let segments = count("segments", 32, 1 << 16)?.max(3);
            let rings = count("rings", 16, 1 << 16)?.max(2);
            budget("rings", 2 * segments as u64 * (rings as u64 - 1))?;
            primitives::uv_sphere(radius, segments, rings)
        }
        "icosphere" => {
            let n = count("subdivisions", 3, 12)?;
            budget("subdivisions", 20 * 4u64.pow(n))?;
            primitives::icosphere(radius, n)
        }
        "plane" => {
            let n = count("subdivisions", 1, 1 << 16)?.max(1);
            budget("subdivisions", 2 * n as u64 * n as u64)?;
            primitives::plane(size, n)
        }
        "cube" => primitives::cube(size),
        "torus" => {
            let tube = t.positive("tube_radius")?.unwrap_or(0.25);
            let segments = count("segments", 48, 1 << 16)?.max(3);
            let sides = count("sides", 24, 1 << 16)?.max(3);
            budget("sides", 2 * segments as u64 * sides as u64)?;
            primitives::torus(radius, tube, segments, sides)
        }
        _ => unreachable!("checked above"),
    })
}
