//! Per-vertex attributes of [`MeshData`] beyond positions: the derived
//! normals of a mesh without any, a check that every attribute has one
//! value per position, and the vertex remapping that tangent generation
//! asks for (every attribute duplicated along the split vertices).

use glam::Vec3;

use super::MeshData;

impl MeshData {
    /// The normals glint derives where a mesh has none
    /// (docs/conventions.md, "Spaces and camera"): per vertex, the
    /// normalized sum of the unnormalized cross products of the faces
    /// that share its index.
    pub fn derived_normals(&self) -> Vec<Vec3> {
        let mut sum = vec![Vec3::ZERO; self.positions.len()];
        for &[a, b, c] in &self.triangles {
            let (pa, pb, pc) = (
                self.positions[a as usize],
                self.positions[b as usize],
                self.positions[c as usize],
            );
            let n = (pb - pa).cross(pc - pa);
            sum[a as usize] += n;
            sum[b as usize] += n;
            sum[c as usize] += n;
        }
        sum.into_iter().map(Vec3::normalize_or_zero).collect()
    }

    /// The first attribute whose length is not the vertex count, as a
    /// sentence (`"TEXCOORD_1 has 3 values for 4 positions"`).
    pub fn attribute_mismatch(&self) -> Option<String> {
        let n = self.positions.len();
        let bad = |what: String, len: usize| {
            (len != n).then(|| format!("{what} has {len} values for {n} positions"))
        };
        let normals = self.normals.as_ref().map(Vec::len);
        normals
            .and_then(|l| bad("NORMAL".into(), l))
            .or_else(|| {
                self.uvs
                    .iter()
                    .enumerate()
                    .find_map(|(k, s)| bad(format!("TEXCOORD_{k}"), s.len()))
            })
            .or_else(|| {
                self.colors
                    .as_ref()
                    .and_then(|c| bad("COLOR_0".into(), c.len()))
            })
            .or_else(|| {
                self.tangents
                    .as_ref()
                    .and_then(|t| bad("TANGENT".into(), t.len()))
            })
    }

    /// Replaces the vertex list by `remap` (new vertex k copies old vertex
    /// `remap[k]`) and the triangles by `triangles`: positions and every
    /// attribute present are duplicated along. `remap` entries must be
    /// below the vertex count.
    pub fn remap_vertices(&mut self, remap: &[u32], triangles: Vec<[u32; 3]>) {
        fn pick<T: Copy>(values: &[T], remap: &[u32]) -> Vec<T> {
            remap.iter().map(|&v| values[v as usize]).collect()
        }
        self.positions = pick(&self.positions, remap);
        if let Some(n) = &mut self.normals {
            *n = pick(n, remap);
        }
        for set in &mut self.uvs {
            *set = pick(set, remap);
        }
        if let Some(c) = &mut self.colors {
            *c = pick(c, remap);
        }
        if let Some(t) = &mut self.tangents {
            *t = pick(t, remap);
        }
        self.triangles = triangles;
    }

    /// Heap bytes of the vertex and triangle arrays (for memory figures).
    pub fn heap_bytes(&self) -> u64 {
        let v = |len: usize, size: usize| (len * size) as u64;
        v(self.positions.len(), 12)
            + self.normals.as_ref().map_or(0, |n| v(n.len(), 12))
            + v(self.triangles.len(), 12)
            + self.uvs.iter().map(|s| v(s.len(), 8)).sum::<u64>()
            + self.colors.as_ref().map_or(0, |c| v(c.len(), 16))
            + self.tangents.as_ref().map_or(0, |t| v(t.len(), 16))
    }
}

#[cfg(test)]
mod tests {
    use glam::{Vec2, Vec4};

    use super::*;

    #[test]
    fn remapping_duplicates_every_attribute() {
        let mut m = MeshData {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: Some(vec![Vec3::Z; 3]),
            triangles: vec![[0, 1, 2]],
            uvs: vec![vec![
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(0.0, 1.0),
            ]],
            colors: Some(vec![Vec4::ONE, Vec4::ZERO, Vec4::splat(0.5)]),
            tangents: None,
        };
        assert_eq!(m.attribute_mismatch(), None);
        m.remap_vertices(&[0, 1, 2, 1], vec![[0, 3, 2]]);
        assert_eq!(m.positions[3], Vec3::X);
        assert_eq!(m.uvs[0][3], Vec2::new(1.0, 0.0));
        assert_eq!(m.colors.as_ref().unwrap()[3], Vec4::ZERO);
        assert_eq!(m.normals.as_ref().unwrap().len(), 4);
        assert_eq!(m.triangles, vec![[0, 3, 2]]);
        assert_eq!(m.attribute_mismatch(), None);
        m.uvs.push(vec![Vec2::ZERO]);
        assert_eq!(
            m.attribute_mismatch().as_deref(),
            Some("TEXCOORD_1 has 1 values for 4 positions")
        );
    }
}
