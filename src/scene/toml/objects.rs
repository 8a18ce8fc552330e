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
    let translation = t.position("translation")?.unwrap_or(Vec3::ZERO);
    let axis = t.direction("rotation_axis")?.unwrap_or(Vec3::Y);
    let degrees = t.number("rotation_degrees")?.unwrap_or(0.0);
    let scale = t.position("scale")?.unwrap_or(Vec3::ONE);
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

/// A built-in primitive read from its object, not generated yet: its
/// triangle count is known first, so that the scene's total is checked
/// before any triangle is made.
#[derive(Debug, Clone, Copy)]
pub(super) enum Primitive {
    Sphere {
        radius: f32,
        segments: u32,
        rings: u32,
    },
    Icosphere {
        radius: f32,
        subdivisions: u32,
    },
    Plane {
        size: f32,
        subdivisions: u32,
    },
    Cube {
        size: f32,
    },
    Torus {
        radius: f32,
        tube: f32,
        segments: u32,
        sides: u32,
    },
}

impl Primitive {
    /// Triangles it will have, and the key that sets the count.
    pub(super) fn triangles(&self) -> (u64, &'static str) {
        match *self {
            Primitive::Sphere {
                segments, rings, ..
            } => (2 * segments as u64 * (rings as u64 - 1), "rings"),
            Primitive::Icosphere { subdivisions, .. } => {
                (20 * 4u64.pow(subdivisions), "subdivisions")
            }
            Primitive::Plane { subdivisions, .. } => (
                2 * subdivisions as u64 * subdivisions as u64,
                "subdivisions",
            ),
            Primitive::Cube { .. } => (12, "size"),
            Primitive::Torus {
                segments, sides, ..
            } => (2 * segments as u64 * sides as u64, "sides"),
        }
    }

    /// Makes the triangles.
    pub(super) fn generate(&self) -> MeshData {
        match *self {
            Primitive::Sphere {
                radius,
                segments,
                rings,
            } => primitives::uv_sphere(radius, segments, rings),
            Primitive::Icosphere {
                radius,
                subdivisions,
            } => primitives::icosphere(radius, subdivisions),
            Primitive::Plane { size, subdivisions } => primitives::plane(size, subdivisions),
            Primitive::Cube { size } => primitives::cube(size),
            Primitive::Torus {
                radius,
                tube,
                segments,
                sides,
            } => primitives::torus(radius, tube, segments, sides),
        }
    }
}

/// Reads a `primitive = "..."` object's keys (nothing is generated).
pub(super) fn read_primitive(t: &Tbl, name: &str) -> Result<Primitive> {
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
    Ok(match name {
        "sphere" => Primitive::Sphere {
            radius,
            segments: count("segments", 32, 1 << 16)?.max(3),
            rings: count("rings", 16, 1 << 16)?.max(2),
        },
        "icosphere" => Primitive::Icosphere {
            radius,
            subdivisions: count("subdivisions", 3, 12)?,
        },
        "plane" => Primitive::Plane {
            size,
            subdivisions: count("subdivisions", 1, 1 << 16)?.max(1),
        },
        "cube" => Primitive::Cube { size },
        "torus" => Primitive::Torus {
            radius,
            tube: t.positive("tube_radius")?.unwrap_or(0.25),
            segments: count("segments", 48, 1 << 16)?.max(3),
            sides: count("sides", 24, 1 << 16)?.max(3),
        },
        _ => unreachable!("checked above"),
    })
}
