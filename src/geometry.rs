//! World-space triangle soup prepared once from a [`Scene`] and read by both
//! backends and the shading core.
//!
//! Here the geometric rules of docs/conventions.md ("Spaces and camera")
//! are carried out: missing vertex
//! normals become the area-weighted average of the faces sharing the vertex
//! (object space), normals go through the normal matrix (inverse-transpose
//! of the model matrix's upper 3×3) and are normalized, and each face's
//! flat-shading normal is its object-space (v1 - v0) × (v2 - v0) through
//! the normal matrix, normalized.

use glam::{Mat3, Vec3};
use rayon::prelude::*;

use crate::scene::{MeshData, Scene};

/// Flattened world-space geometry of a whole scene.
#[derive(Debug, Clone, Default)]
pub struct Geometry {
    /// World-space vertex positions of all meshes.
    pub positions: Vec<Vec3>,
    /// World-space unit vertex normals, one per position.
    pub normals: Vec<Vec3>,
    /// Triangles as indices into `positions` (global).
    pub triangles: Vec<[u32; 3]>,
    /// World-space unit flat-shading normal per triangle (zero for a
    /// degenerate triangle).
    pub face_normals: Vec<Vec3>,
    /// Material of each triangle.
    pub materials: Vec<u32>,
}

/// Derives vertex normals as docs/conventions.md says: the normalized sum of
/// the unnormalized cross products of the faces that share each vertex.
pub fn area_weighted_normals(data: &MeshData) -> Vec<Vec3> {
    data.derived_normals()
}

/// Meshes with fewer elements than this are prepared on the calling
/// thread: handing each small mesh to the thread pool costs more than the
/// work (65,536 cubes spent seconds waiting on the pool, issue 15).
const PARALLEL_MIN: usize = 1 << 12;

/// Appends `f` of each element of `src` to `out`, in order: in parallel
/// for long slices, on this thread for short ones (the same values).
fn extend_mapped<T: Sync, U: Send>(out: &mut Vec<U>, src: &[T], f: impl Fn(&T) -> U + Sync + Send) {
    if src.len() >= PARALLEL_MIN {
        out.par_extend(src.par_iter().map(f));
    } else {
        out.extend(src.iter().map(f));
    }
}

impl Geometry {
    /// Prepares the world-space geometry of every mesh of `scene`.
    pub fn from_scene(scene: &Scene) -> Geometry {
        let vertices: usize = scene.meshes.iter().map(|m| m.data.positions.len()).sum();
        let tris = scene.triangle_count();
        let mut g = Geometry {
            positions: Vec::with_capacity(vertices),
            normals: Vec::with_capacity(vertices),
            triangles: Vec::with_capacity(tris),
            face_normals: Vec::with_capacity(tris),
            materials: Vec::with_capacity(tris),
        };
        for mesh in &scene.meshes {
            let model = mesh.transform;
            let normal_matrix = Mat3::from_mat4(model).inverse().transpose();
            let base = g.positions.len() as u32;
            let data = &mesh.data;
            let derived;
            let object_normals: &[Vec3] = match &data.normals {
                Some(n) => n,
                None => {
                    derived = area_weighted_normals(data);
                    &derived
                }
            };
            extend_mapped(&mut g.positions, &data.positions, |&p| {
                model.transform_point3(p)
            });
            extend_mapped(&mut g.normals, object_normals, |&n| {
                (normal_matrix * n).normalize_or_zero()
            });
            extend_mapped(&mut g.triangles, &data.triangles, |&[a, b, c]| {
                [a + base, b + base, c + base]
            });
            extend_mapped(&mut g.face_normals, &data.triangles, |&[a, b, c]| {
                let (pa, pb, pc) = (
                    data.positions[a as usize],
                    data.positions[b as usize],
                    data.positions[c as usize],
                );
                (normal_matrix * (pb - pa).cross(pc - pa)).normalize_or_zero()
            });
            g.materials.extend(std::iter::repeat_n(
                mesh.material as u32,
                data.triangles.len(),
            ));
        }
        g
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The three world-space corners of triangle `t`.
    #[inline]
    pub fn corners(&self, t: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// The per-vertex values `per_vertex` (positions, normals, Gouraud
    /// colours) of triangle `t`'s corners blended with weights `b1`, `b2`.
    #[inline]
    pub fn blend(&self, per_vertex: &[Vec3], t: usize, b1: f32, b2: f32) -> Vec3 {
        let [a, b, c] = self.triangles[t];
        interpolate(
            [
                per_vertex[a as usize],
                per_vertex[b as usize],
                per_vertex[c as usize],
            ],
            b1,
            b2,
        )
    }

    /// World-space bounds of all vertices.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        if self.positions.is_empty() {
            return None;
        }
        let lo = self.positions.iter().fold(Vec3::INFINITY, |a, &p| a.min(p));
        let hi = self
            .positions
            .iter()
            .fold(Vec3::NEG_INFINITY, |a, &p| a.max(p));
        Some((lo, hi))
    }

    /// Bytes held by this geometry (for the memory figures).
    pub fn heap_bytes(&self) -> usize {
        self.positions.capacity() * 12
            + self.normals.capacity() * 12
            + self.triangles.capacity() * 12
            + self.face_normals.capacity() * 12
            + self.materials.capacity() * 4
    }
}

/// Interpolates a per-vertex attribute with barycentric weights
/// (`b1`, `b2` weigh the second and third corner). Both backends use this
/// one function, so equal weights give equal bits.
#[inline]
pub fn interpolate(a: [Vec3; 3], b1: f32, b2: f32) -> Vec3 {
    let b0 = 1.0 - b1 - b2;
    a[0] * b0 + a[1] * b1 + a[2] * b2
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Material, Mesh};
    use glam::Mat4;

    fn one_triangle() -> MeshData {
        MeshData {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: None,
            triangles: vec![[0, 1, 2]],
            ..MeshData::default()
        }
    }

    #[test]
    fn derived_normals_are_area_weighted() {
        // Two faces share vertex 0: a big one facing +Z and a small one facing +X.
        let data = MeshData {
            positions: vec![
                Vec3::ZERO,
                Vec3::new(2.0, 0.0, 0.0),
                Vec3::new(0.0, 2.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(0.0, 0.0, 1.0),
            ],
            normals: None,
            triangles: vec![[0, 1, 2], [0, 3, 4]],
            ..MeshData::default()
        };
        let n = area_weighted_normals(&data);
        // Big face cross = (0,0,4), small = (1,0,0): sum (1,0,4) normalized.
        let expected = Vec3::new(1.0, 0.0, 4.0).normalize();
        assert!((n[0] - expected).length() < 1e-6, "{:?}", n[0]);
        assert!((n[1] - Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn mirrored_mesh_keeps_outward_face_normal() {
        let mut scene = Scene::default();
        let m = scene.add_material(Material::default());
        scene.meshes.push(
            Mesh::new("t", one_triangle(), m)
                .with_transform(Mat4::from_scale(Vec3::new(1.0, 1.0, -1.0))),
        );
        let g = Geometry::from_scene(&scene);
        // The object-space normal +Z, through the inverse-transpose of a
        // mirror in z, becomes -Z.
        assert!((g.face_normals[0] - Vec3::NEG_Z).length() < 1e-6);
        assert!((g.normals[0] - Vec3::NEG_Z).length() < 1e-6);
    }

    #[test]
    fn non_uniform_scale_uses_inverse_transpose() {
        // A 45° slanted triangle scaled by 2 in x: the normal must tilt
        // toward x less, not more.
        let data = MeshData {
            positions: vec![Vec3::ZERO, Vec3::Y, Vec3::new(1.0, 0.0, 1.0)],
            normals: None,
            triangles: vec![[0, 2, 1]],
            ..MeshData::default()
        };
        let mut scene = Scene::default();
        let m = scene.add_material(Material::default());
        scene.meshes.push(
            Mesh::new("t", data, m).with_transform(Mat4::from_scale(Vec3::new(2.0, 1.0, 1.0))),
        );
        let g = Geometry::from_scene(&scene);
        let [a, b, c] = g.corners(0);
        let world_cross = (b - a).cross(c - a).normalize();
        assert!((g.face_normals[0] - world_cross).length() < 1e-6);
    }
}
