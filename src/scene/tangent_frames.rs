//! Tangents for a mesh whose material has a normal map but whose file
//! gives none: MikkTSpace on load (textures.md, "Normal maps"), through
//! `texture::generate_tangents`.
//!
//! The input is model space, before any transform: the positions, the
//! mesh's normals (or, where it has none, the normals glint derives, which
//! are then stored so that the vertex splits below cannot change them) and
//! TEXCOORD_0 before any texture transform. The texture module negates
//! MikkTSpace's `w` for glTF's v-down coordinates. Where a vertex's
//! corners get different tangents (UV seams, mirrored UVs) it is split:
//! the mesh's vertex list is remapped and every attribute duplicated along
//! ([`MeshData::remap_vertices`]); vertices keep their indices and copies
//! are appended, so triangles keep their order and their corners'
//! positions, normals and coordinates.

use super::MeshData;
use crate::texture::generate_tangents;

/// What [`ensure_tangents`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TangentSource {
    /// The mesh had tangents already.
    Given,
    /// MikkTSpace computed them; `fallback_corners` triangle corners had
    /// degenerate UVs or geometry and took a fallback tangent, and
    /// `added_vertices` copies were appended by seam splits.
    Generated {
        /// Corners without a computable tangent.
        fallback_corners: usize,
        /// Vertices added by splitting.
        added_vertices: usize,
    },
}

/// Gives `mesh` tangents if it has none (see the module docs). Fails,
/// with a sentence, where there is no TEXCOORD_0 or the arrays disagree.
pub fn ensure_tangents(mesh: &mut MeshData) -> Result<TangentSource, String> {
    if mesh.tangents.is_some() {
        return Ok(TangentSource::Given);
    }
    let Some(uvs) = mesh
        .uvs
        .first()
        .filter(|u| !u.is_empty() || mesh.positions.is_empty())
    else {
        return Err(
            "has a normal map but neither TANGENT nor TEXCOORD_0, so no tangents can be computed"
                .into(),
        );
    };
    if mesh.normals.is_none() {
        mesh.normals = Some(mesh.derived_normals());
    }
    let normals = mesh.normals.as_deref().unwrap_or(&[]);
    let before = mesh.positions.len();
    let generated = generate_tangents(&mesh.positions, normals, uvs, &mesh.triangles)
        .map_err(|e| format!("MikkTSpace tangents: {e}"))?;
    mesh.remap_vertices(&generated.remap, generated.triangles);
    mesh.tangents = Some(generated.tangents);
    Ok(TangentSource::Generated {
        fallback_corners: generated.fallback_corners,
        added_vertices: mesh.positions.len() - before,
    })
}

#[cfg(test)]
mod tests {
    use glam::{Vec2, Vec3, Vec4};

    use super::*;

    /// A quad in the xy plane facing +z, u = x, v = y: T = +x and, with
    /// glTF's v-down UVs, w = −1 (docs/textures.md's example).
    #[test]
    fn a_quad_gets_the_documented_handedness() {
        let mut m = MeshData {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            normals: None,
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            uvs: vec![vec![
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(1.0, 1.0),
                Vec2::new(0.0, 1.0),
            ]],
            ..MeshData::default()
        };
        let got = ensure_tangents(&mut m).unwrap();
        assert_eq!(
            got,
            TangentSource::Generated {
                fallback_corners: 0,
                added_vertices: 0
            }
        );
        for t in m.tangents.as_ref().unwrap() {
            assert!(
                (*t - Vec4::new(1.0, 0.0, 0.0, -1.0)).abs().max_element() < 1e-5,
                "{t}"
            );
        }
        // The derived normals were stored.
        assert_eq!(m.normals.as_ref().unwrap()[0], Vec3::Z);
        assert_eq!(ensure_tangents(&mut m), Ok(TangentSource::Given));
    }

    #[test]
    fn a_mirrored_seam_splits_vertices_and_duplicates_attributes() {
        // Two quads sharing the edge x = 1; the right one's u runs back
        // (a mirror), so the shared vertices need two tangents each.
        let p = |x: f32, y: f32| Vec3::new(x, y, 0.0);
        let mut m = MeshData {
            positions: vec![
                p(0., 0.),
                p(1., 0.),
                p(1., 1.),
                p(0., 1.),
                p(2., 0.),
                p(2., 1.),
            ],
            normals: Some(vec![Vec3::Z; 6]),
            triangles: vec![[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]],
            uvs: vec![vec![
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(1.0, 1.0),
                Vec2::new(0.0, 1.0),
                Vec2::new(0.0, 0.0),
                Vec2::new(0.0, 1.0),
            ]],
            colors: Some((0..6).map(|k| Vec4::splat(k as f32)).collect()),
            ..MeshData::default()
        };
        let TangentSource::Generated { added_vertices, .. } = ensure_tangents(&mut m).unwrap()
        else {
            panic!("generated");
        };
        assert_eq!(added_vertices, 2, "vertices 1 and 2 split");
        assert_eq!(m.attribute_mismatch(), None);
        let t = m.tangents.as_ref().unwrap();
        let colours = m.colors.as_ref().unwrap();
        // Every corner of the right quad has T = −x; of the left, +x; and
        // each corner keeps its position and colour.
        for (k, tri) in m.triangles.iter().enumerate() {
            for &v in tri {
                let want = if k < 2 { 1.0 } else { -1.0 };
                assert!((t[v as usize].x - want).abs() < 1e-5, "triangle {k}");
                let original = [[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]][k];
                let pos = m.positions[v as usize];
                assert!(original.iter().any(|&o| [
                    p(0., 0.),
                    p(1., 0.),
                    p(1., 1.),
                    p(0., 1.),
                    p(2., 0.),
                    p(2., 1.)
                ][o] == pos));
                assert_eq!(
                    colours[v as usize].x,
                    original[tri.iter().position(|&x| x == v).unwrap()] as f32
                );
            }
        }
    }

    #[test]
    fn no_texcoords_is_an_error() {
        let mut m = MeshData {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            triangles: vec![[0, 1, 2]],
            ..MeshData::default()
        };
        assert!(ensure_tangents(&mut m).unwrap_err().contains("TEXCOORD_0"));
    }
}
