//! MikkTSpace tangents for meshes without a TANGENT attribute
//! (`spec/textures.md`, "Normal maps"), through `bevy_mikktspace` (a safe
//! port that reports corners it cannot compute as `None` instead of
//! inventing a value, unlike `mikktspace` 0.3).
//!
//! Rules:
//! - Input in **model space**: positions, the mesh's normals and
//!   TEXCOORD_0 *before* any texture transform, counter-clockwise triangles.
//! - glTF's UVs run v-down and are fed as they are; the reference
//!   MikkTSpace then returns the opposite handedness, so `w` is negated
//!   (three.js does the same). Example: a quad in the xy plane with normal
//!   +z and `u = x`, `v = y` gets `T = (1, 0, 0)` and `w = −1`, so
//!   `B = cross(N, T)·w = −y`: the normal map's green (up in the image,
//!   toward smaller v) points toward −y, where v decreases.
//! - Tangents are per triangle corner. Where the corners of one vertex get
//!   different tangents (UV seams, mirrored UVs), the vertex is split; the
//!   result lists the new vertices with the old vertex each came from
//!   ([`GeneratedTangents::remap`]) so the caller duplicates the other
//!   attributes. Input vertices keep their indices (`remap[v] = v`);
//!   copies are appended, so an unsplit mesh keeps its layout. A vertex
//!   no triangle uses gets the fallback below.
//! - A corner MikkTSpace cannot compute (zero UV area with no welded
//!   neighbour; or a non-finite, non-unit result from NaN input) takes the first computed tangent of the same vertex, if
//!   any, else [`glam::Vec3::any_orthonormal_vector`] of its normal with
//!   `w = +1` (deterministic, perpendicular to N). Such corners are counted.

use glam::{Vec2, Vec3, Vec4};
use std::collections::HashMap;

/// Tangents on a (possibly) split vertex list.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratedTangents {
    /// One per output vertex: unit xyz in model space, `w = ±1` (glTF's
    /// TANGENT convention: `B = cross(N, T)·w`).
    pub tangents: Vec<Vec4>,
    /// One per output vertex: the input vertex it copies. The first
    /// `positions.len()` entries are `0, 1, 2, …` (every input vertex keeps
    /// its index); split copies are appended after them.
    pub remap: Vec<u32>,
    /// The input triangles, re-indexed into the output vertices (same
    /// order, same winding).
    pub triangles: Vec<[u32; 3]>,
    /// Corners that got a fallback tangent (degenerate UVs or geometry).
    pub fallback_corners: usize,
}

/// Why tangents could not be generated.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TangentError {
    /// Attribute arrays of different lengths.
    #[error(
        "{positions} positions, {normals} normals and {uvs} TEXCOORD_0 values: the counts must agree"
    )]
    Lengths {
        /// Positions given.
        positions: usize,
        /// Normals given.
        normals: usize,
        /// UVs given.
        uvs: usize,
    },
    /// An index beyond the vertex list.
    #[error("triangle {triangle} uses vertex {index}, but there are only {count}")]
    Index {
        /// The triangle's position in the list.
        triangle: usize,
        /// The bad index.
        index: u32,
        /// Number of vertices.
        count: usize,
    },
}

struct Corners<'a> {
    positions: &'a [Vec3],
    normals: &'a [Vec3],
    uvs: &'a [Vec2],
    triangles: &'a [[u32; 3]],
    out: Vec<Option<[f32; 4]>>,
}

impl Corners<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.triangles[face][vert] as usize
    }
}

impl bevy_mikktspace::Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.triangles.len()
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.positions[self.vertex(face, vert)].to_array()
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.normals[self.vertex(face, vert)].to_array()
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.uvs[self.vertex(face, vert)].to_array()
    }
    fn set_tangent(
        &mut self,
        tangent_space: Option<bevy_mikktspace::TangentSpace>,
        face: usize,
        vert: usize,
    ) {
        self.out[face * 3 + vert] = tangent_space.map(|t| t.tangent_encoded());
    }
}

/// MikkTSpace tangents of an indexed triangle mesh, by the rules above.
pub fn generate_tangents(
    positions: &[Vec3],
    normals: &[Vec3],
    uvs: &[Vec2],
    triangles: &[[u32; 3]],
) -> Result<GeneratedTangents, TangentError> {
    let count = positions.len();
    if normals.len() != count || uvs.len() != count {
        return Err(TangentError::Lengths {
            positions: count,
            normals: normals.len(),
            uvs: uvs.len(),
        });
    }
    for (t, tri) in triangles.iter().enumerate() {
        if let Some(&index) = tri.iter().find(|&&i| i as usize >= count) {
            return Err(TangentError::Index {
                triangle: t,
                index,
                count,
            });
        }
    }
    let mut corners = Corners {
        positions,
        normals,
        uvs,
        triangles,
        out: vec![None; triangles.len() * 3],
    };
    // The error type has no variants: generation cannot fail.
    let _ = bevy_mikktspace::generate_tangents(&mut corners);

    // glTF handedness (v-down UVs): negate w.
    let computed: Vec<Option<Vec4>> = corners
        .out
        .iter()
        .map(|t| {
            t.map(|[x, y, z, w]| Vec4::new(x, y, z, -w))
                .filter(|t| t.is_finite() && (t.truncate().length() - 1.0).abs() < 1e-3)
        })
        .collect();
    let corner_vertex = |c: usize| triangles[c / 3][c % 3];
    let mut first_of_vertex: HashMap<u32, Vec4> = HashMap::new();
    for (c, t) in computed.iter().enumerate() {
        if let Some(t) = t {
            first_of_vertex.entry(corner_vertex(c)).or_insert(*t);
        }
    }

    let mut fallback_corners = 0;
    let mut tangents: Vec<Option<Vec4>> = vec![None; count];
    let mut remap: Vec<u32> = (0..count as u32).collect();
    let mut extra: HashMap<(u32, [u32; 4]), u32> = HashMap::new();
    let bits = |t: Vec4| t.to_array().map(f32::to_bits);
    let mut new_index = vec![0u32; triangles.len() * 3];
    for (c, t) in computed.iter().enumerate() {
        let v = corner_vertex(c);
        let tangent = match t {
            Some(t) => *t,
            None => {
                fallback_corners += 1;
                first_of_vertex
                    .get(&v)
                    .copied()
                    .unwrap_or_else(|| fallback_tangent(normals[v as usize]))
            }
        };
        new_index[c] = match tangents[v as usize] {
            None => {
                tangents[v as usize] = Some(tangent);
                v
            }
            Some(have) if bits(have) == bits(tangent) => v,
            Some(_) => *extra.entry((v, bits(tangent))).or_insert_with(|| {
                remap.push(v);
                tangents.push(Some(tangent));
                remap.len() as u32 - 1
            }),
        };
    }
    let tangents = tangents
        .iter()
        .zip(&remap)
        .map(|(t, &v)| t.unwrap_or_else(|| fallback_tangent(normals[v as usize])))
        .collect();
    Ok(GeneratedTangents {
        tangents,
        remap,
        triangles: new_index
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect(),
        fallback_corners,
    })
}

/// A unit tangent perpendicular to `n` (or +x for a zero normal), `w = +1`.
fn fallback_tangent(n: Vec3) -> Vec4 {
    let t = n
        .try_normalize()
        .map_or(Vec3::X, |n| n.any_orthonormal_vector());
    t.extend(1.0)
}
