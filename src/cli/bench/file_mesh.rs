//! `glint bench --mesh FILE`: a user's glTF mesh as the sweep's meshes.
//!
//! Every triangle primitive of the file is placed in world space by its
//! node and merged into one mesh, which is then centred and scaled so its
//! bounding box's half-diagonal is [`RADIUS`], the size of the procedural
//! spheres (so the default bench camera frames it the same way). Each
//! sweep size is then reached from that mesh:
//! - below the file's triangle count, by decimation with meshoptimizer's
//!   `simplify` (edge collapses under a quadric error, no error bound),
//!   and its `simplify_sloppy` where the first stops above the target
//!   (seams and borders it will not collapse);
//! - above it, by instancing: k copies scaled by 1/g and laid out on a
//!   g×g×g grid inside the same box (k the fewest copies that reach the
//!   size, g = ⌈∛k⌉), as a real scene of repeated assets would be.
//!
//! The name of each mesh says which was done, so a row is never mistaken
//! for the file itself.

use std::path::Path;

use glam::Vec3;

use glint::error::{Error, Result};
use glint::scene::MeshData;
use glint::scene::gltf::{GltfOptions, load};
use glint::workload::{BenchMesh, MeshKind, RADIUS};

/// A user's mesh, merged, centred and scaled.
#[derive(Debug, Clone)]
pub struct FileMesh {
    /// The file's name (no folders), for row names.
    pub stem: String,
    /// World-space positions, centred, half-diagonal [`RADIUS`].
    pub positions: Vec<Vec3>,
    /// Counter-clockwise triangles.
    pub triangles: Vec<[u32; 3]>,
}

impl FileMesh {
    /// Loads every triangle of the glTF file at `path`.
    pub fn load(path: &Path) -> Result<FileMesh> {
        let model = load(path, &GltfOptions::default())?;
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for m in &model.meshes {
            let base = u32::try_from(positions.len()).map_err(|_| {
                Error::input(path, None, "meshes", "more than 2^32 vertices in all")
            })?;
            positions.extend(
                m.data
                    .positions
                    .iter()
                    .map(|&p| m.transform.transform_point3(p)),
            );
            triangles.extend(
                m.data
                    .triangles
                    .iter()
                    .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
            );
        }
        if triangles.is_empty() {
            return Err(Error::input(
                path,
                None,
                "meshes",
                "the file holds no triangles to benchmark",
            ));
        }
        let (lo, hi) = positions.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        let centre = 0.5 * (lo + hi);
        let half = 0.5 * (hi - lo).length();
        if !(half.is_finite() && half > 0.0) {
            return Err(Error::input(
                path,
                None,
                "meshes",
                "the triangles have no extent (every vertex at one point)",
            ));
        }
        let scale = RADIUS / half;
        for p in &mut positions {
            *p = (*p - centre) * scale;
        }
        let stem = path
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| path.display().to_string());
        Ok(FileMesh {
            stem,
            positions,
            triangles,
        })
    }

    /// Triangles of the file's mesh.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The mesh at about `target` triangles (module docs).
    pub fn at(&self, target: usize) -> BenchMesh {
        let n = self.triangle_count();
        let (name, data) = if target == n {
            (
                format!("{} as is", self.stem),
                self.data(self.triangles.clone()),
            )
        } else if target < n {
            let tris = self.decimated(target);
            (
                format!("{} decimated to {}", self.stem, tris.len()),
                self.data(tris),
            )
        } else {
            let copies = target.div_ceil(n);
            (
                format!("{} x{copies} instanced", self.stem),
                self.instanced(copies),
            )
        };
        BenchMesh {
            kind: MeshKind::File,
            name,
            data,
        }
    }

    fn data(&self, triangles: Vec<[u32; 3]>) -> MeshData {
        MeshData {
            positions: self.positions.clone(),
            normals: None,
            triangles,
            ..MeshData::default()
        }
    }

    /// Triangles of the mesh decimated to about `target`.
    fn decimated(&self, target: usize) -> Vec<[u32; 3]> {
        let indices: Vec<u32> = self.triangles.iter().flatten().copied().collect();
        let verts: Vec<[f32; 3]> = self.positions.iter().map(|p| p.to_array()).collect();
        let want = 3 * target.max(1);
        let mut out = meshopt::simplify_decoder(
            &indices,
            &verts,
            want,
            1.0,
            meshopt::SimplifyOptions::None,
            None,
        );
        if out.len() > want + want / 10 {
            out = meshopt::simplify_sloppy_decoder(&indices, &verts, want, 1.0, None);
        }
        out.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect()
    }

    /// `copies` copies on a grid inside the mesh's box.
    fn instanced(&self, copies: usize) -> MeshData {
        let g = (1..).find(|g: &usize| g * g * g >= copies).unwrap_or(1);
        let cell = 2.0 * RADIUS / 3f32.sqrt() / g as f32;
        // Each copy scaled to fit its cell whatever the mesh's box.
        let (lo, hi) = self.positions.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        let centre = 0.5 * (lo + hi);
        let scale = cell / (hi - lo).max_element().max(f32::MIN_POSITIVE);
        let nv = self.positions.len();
        let mut positions = Vec::with_capacity(nv * copies);
        let mut triangles = Vec::with_capacity(self.triangles.len() * copies);
        for c in 0..copies {
            let (i, j, k) = (c % g, (c / g) % g, c / (g * g));
            let offset = Vec3::new(
                (i as f32 + 0.5) * cell,
                (j as f32 + 0.5) * cell,
                (k as f32 + 0.5) * cell,
            ) - Vec3::splat(0.5 * cell * g as f32);
            let base = (c * nv) as u32;
            positions.extend(
                self.positions
                    .iter()
                    .map(|&p| (p - centre) * scale + offset),
            );
            triangles.extend(
                self.triangles
                    .iter()
                    .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
            );
        }
        MeshData {
            positions,
            normals: None,
            triangles,
            ..MeshData::default()
        }
    }
}

/// The sizes of a file's sweep: the procedural sweep's sizes up to `max`
/// and the file's own count.
pub fn file_sizes(sweep: &[usize], own: usize) -> Vec<usize> {
    let mut s: Vec<usize> = sweep.to_vec();
    s.push(own);
    s.sort_unstable();
    s.dedup();
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use glint::scene::primitives;

    fn sphere() -> FileMesh {
        let d = primitives::icosphere(2.0, 3);
        FileMesh {
            stem: "ico.glb".into(),
            positions: d.positions.iter().map(|&p| p * (RADIUS / 2.0)).collect(),
            triangles: d.triangles,
        }
    }

    #[test]
    fn decimation_reaches_about_the_target() {
        let m = sphere();
        assert_eq!(m.triangle_count(), 1280);
        let d = m.at(320);
        let n = d.data.triangles.len();
        assert!((250..=360).contains(&n), "{n} triangles for 320");
        assert!(d.name.contains("decimated"), "{}", d.name);
        // Every index still names a vertex.
        assert!(
            d.data
                .triangles
                .iter()
                .flatten()
                .all(|&i| (i as usize) < d.data.positions.len())
        );
    }

    #[test]
    fn instancing_reaches_the_target_inside_the_box() {
        let m = sphere();
        let d = m.at(10_000);
        // 8 copies of 1280: the fewest that reach 10,000.
        assert_eq!(d.data.triangles.len(), 8 * 1280);
        assert!(d.name.contains("x8"), "{}", d.name);
        let reach = RADIUS / 3f32.sqrt() + 1e-4;
        for p in &d.data.positions {
            assert!(p.abs().max_element() <= reach, "{p} outside the box");
        }
        // The copies do not coincide: the positions span the grid.
        let (lo, hi) = d
            .data
            .positions
            .iter()
            .fold((Vec3::splat(9.0), Vec3::splat(-9.0)), |(lo, hi), &p| {
                (lo.min(p), hi.max(p))
            });
        assert!((hi - lo).min_element() > RADIUS, "{lo} {hi}");
    }

    #[test]
    fn the_own_size_is_the_file_unchanged_and_sizes_merge() {
        let m = sphere();
        let d = m.at(1280);
        assert_eq!(d.data.triangles, m.triangles);
        assert_eq!(file_sizes(&[1280, 2560], 1500), vec![1280, 1500, 2560]);
        assert_eq!(file_sizes(&[1280], 1280), vec![1280]);
    }
}
