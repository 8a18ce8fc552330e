//! A small GLB (binary glTF 2.0) writer for triangle meshes, so that
//! meshes can be stored and handed to other tools (and back to glint).
//!
//! Each [`GlbMesh`] becomes one node (its transform as the node's matrix,
//! left out when it is the identity) holding one mesh with one TRIANGLES
//! primitive: FLOAT VEC3 positions (with min/max), FLOAT VEC3 normals when
//! the mesh has them, UNSIGNED_INT indices. A material becomes a glTF
//! material whose PBR factors approximate it for other viewers
//! (baseColorFactor = Kd clamped to [0, 1], metallic 0, roughness from the
//! shininess by the inverse of the loader's rule) and whose `extras` hold
//! the exact Phong terms, so glint reads it back unchanged. Equal materials
//! are written once. A mesh without triangles becomes a node without a
//! mesh (glTF has no empty meshes). Non-finite values or indices out of
//! range make a file that glint's loader refuses.
//!
//! ```
//! use glint::scene::glb::{GlbMesh, glb_bytes};
//! let ball = glint::primitives::icosphere(1.0, 1);
//! let bytes = glb_bytes(&[GlbMesh::new(&ball)]);
//! assert_eq!(&bytes[..4], b"glTF");
//! ```

use std::io::Write;
use std::path::Path;

use glam::{Mat4, Vec3};
use serde_json::{Value, json};

use super::gltf::roughness_from_shininess;
use super::{Material, MeshData};
use crate::error::Result;
use crate::image_io::write_atomically;

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;
const TRIANGLES: u32 = 4;

/// One mesh to write: its data, node matrix and optional material.
#[derive(Debug, Clone, Copy)]
pub struct GlbMesh<'a> {
    /// Name of the node and mesh (none when empty).
    pub name: &'a str,
    /// The triangles.
    pub data: &'a MeshData,
    /// The node's matrix (object to world).
    pub transform: Mat4,
    /// The material, or `None` for a primitive without one (glint then
    /// uses the scene format's default material).
    pub material: Option<&'a Material>,
}

impl<'a> GlbMesh<'a> {
    /// A mesh with no name, the identity transform and no material.
    pub fn new(data: &'a MeshData) -> Self {
        GlbMesh {
            name: "",
            data,
            transform: Mat4::IDENTITY,
            material: None,
        }
    }

    /// Sets the name.
    #[must_use]
    pub fn with_name(mut self, name: &'a str) -> Self {
        self.name = name;
        self
    }

    /// Sets the node matrix.
    #[must_use]
    pub fn with_transform(mut self, transform: Mat4) -> Self {
        self.transform = transform;
        self
    }

    /// Sets the material.
    #[must_use]
    pub fn with_material(mut self, material: &'a Material) -> Self {
        self.material = Some(material);
        self
    }
}

/// Numbers are written as the exact f64 value of each f32 (0.1 becomes
/// 0.10000000149011612): a reader that parses f64 and rounds to f32 gets
/// the same bits back, where the shortest f32 text could round twice.
fn vec3(v: Vec3) -> Value {
    json!([v.x, v.y, v.z])
}

/// The glTF material for `m`: approximate PBR factors, exact Phong extras.
fn material_json(m: &Material) -> Value {
    let base = m.kd.clamp(Vec3::ZERO, Vec3::ONE);
    json!({
        "name": m.name,
        "pbrMetallicRoughness": {
            "baseColorFactor": [base.x, base.y, base.z, 1.0],
            "metallicFactor": 0.0,
            "roughnessFactor": roughness_from_shininess(m.shininess),
        },
        "extras": {
            "ka": vec3(m.ka),
            "kd": vec3(m.kd),
            "ks": vec3(m.ks),
            "shininess": m.shininess,
        },
    })
}

/// Appends `bytes` to `bin` as a new bufferView (4-byte aligned) and
/// returns its index.
fn view(bin: &mut Vec<u8>, bytes: &[u8], target: u32, views: &mut Vec<Value>) -> usize {
    let offset = bin.len();
    bin.extend_from_slice(bytes);
    bin.resize(bin.len().div_ceil(4) * 4, 0);
    views.push(
        json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len(), "target": target}),
    );
    views.len() - 1
}

/// Builds the GLB file of `meshes`.
pub fn glb_bytes(meshes: &[GlbMesh]) -> Vec<u8> {
    let mut bin: Vec<u8> = Vec::new();
    let (mut views, mut accessors, mut gl_meshes, mut nodes) = (vec![], vec![], vec![], vec![]);
    let mut materials: Vec<&Material> = Vec::new();
    for mesh in meshes {
        let mut node = json!({});
        if !mesh.name.is_empty() {
            node["name"] = json!(mesh.name);
        }
        if mesh.transform != Mat4::IDENTITY {
            node["matrix"] = json!(mesh.transform.to_cols_array());
        }
        let data = mesh.data;
        if !data.triangles.is_empty() && !data.positions.is_empty() {
            let floats = |v: &[Vec3]| -> Vec<u8> {
                v.iter()
                    .flat_map(|p| p.to_array())
                    .flat_map(f32::to_le_bytes)
                    .collect()
            };
            let (lo, hi) = data.positions.iter().fold(
                (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
                |(lo, hi), &p| (lo.min(p), hi.max(p)),
            );
            let pv = view(&mut bin, &floats(&data.positions), ARRAY_BUFFER, &mut views);
            accessors.push(json!({
                "bufferView": pv, "componentType": FLOAT, "count": data.positions.len(),
                "type": "VEC3", "min": vec3(lo), "max": vec3(hi),
            }));
            let mut attributes = json!({"POSITION": accessors.len() - 1});
            if let Some(normals) = &data.normals {
                let nv = view(&mut bin, &floats(normals), ARRAY_BUFFER, &mut views);
                accessors.push(json!({"bufferView": nv, "componentType": FLOAT, "count": normals.len(), "type": "VEC3"}));
                attributes["NORMAL"] = json!(accessors.len() - 1);
            }
            for (set, uvs) in data.uvs.iter().enumerate() {
                let bytes: Vec<u8> = uvs
                    .iter()
                    .flat_map(|t| t.to_array())
                    .flat_map(f32::to_le_bytes)
                    .collect();
                let tv = view(&mut bin, &bytes, ARRAY_BUFFER, &mut views);
                accessors.push(json!({"bufferView": tv, "componentType": FLOAT, "count": uvs.len(), "type": "VEC2"}));
                attributes[format!("TEXCOORD_{set}")] = json!(accessors.len() - 1);
            }
            for (name, values) in [("COLOR_0", &data.colors), ("TANGENT", &data.tangents)] {
                if let Some(values) = values {
                    let bytes: Vec<u8> = values
                        .iter()
                        .flat_map(|t| t.to_array())
                        .flat_map(f32::to_le_bytes)
                        .collect();
                    let v = view(&mut bin, &bytes, ARRAY_BUFFER, &mut views);
                    accessors.push(json!({"bufferView": v, "componentType": FLOAT, "count": values.len(), "type": "VEC4"}));
                    attributes[name] = json!(accessors.len() - 1);
                }
            }
            let indices: Vec<u8> = data
                .triangles
                .iter()
                .flatten()
                .flat_map(|i| i.to_le_bytes())
                .collect();
            let iv = view(&mut bin, &indices, ELEMENT_ARRAY_BUFFER, &mut views);
            accessors.push(json!({
                "bufferView": iv, "componentType": UNSIGNED_INT,
                "count": data.triangles.len() * 3, "type": "SCALAR",
            }));
            let mut primitive = json!({"attributes": attributes, "indices": accessors.len() - 1, "mode": TRIANGLES});
            if let Some(m) = mesh.material {
                let index = match materials.iter().position(|&k| k == m) {
                    Some(i) => i,
                    None => {
                        materials.push(m);
                        materials.len() - 1
                    }
                };
                primitive["material"] = json!(index);
            }
            let mut gl_mesh = json!({"primitives": [primitive]});
            if !mesh.name.is_empty() {
                gl_mesh["name"] = json!(mesh.name);
            }
            gl_meshes.push(gl_mesh);
            node["mesh"] = json!(gl_meshes.len() - 1);
        }
        nodes.push(node);
    }
    let mut doc = json!({
        "asset": {"version": "2.0", "generator": concat!("glint ", env!("CARGO_PKG_VERSION"))},
    });
    if !nodes.is_empty() {
        // glTF arrays hold at least one item: without nodes there is no scene.
        doc["scene"] = json!(0);
        doc["scenes"] = json!([{"nodes": (0..nodes.len()).collect::<Vec<_>>()}]);
    }
    let mut put = |key: &str, items: Vec<Value>| {
        if !items.is_empty() {
            doc[key] = Value::Array(items);
        }
    };
    put("nodes", nodes);
    put("meshes", gl_meshes);
    put(
        "materials",
        materials.iter().map(|m| material_json(m)).collect(),
    );
    put("accessors", accessors);
    put("bufferViews", views);
    if !bin.is_empty() {
        doc["buffers"] = json!([{"byteLength": bin.len()}]);
    }
    pack(
        &serde_json::to_vec(&doc).expect("JSON values serialize"),
        &bin,
    )
}

/// Packs a JSON chunk and a BIN chunk (left out when empty) into a GLB.
fn pack(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let pad = |n: usize| n.div_ceil(4) * 4;
    let (jl, bl) = (pad(json.len()), pad(bin.len()));
    let total = 12 + 8 + jl + if bin.is_empty() { 0 } else { 8 + bl };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(jl as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(json);
    out.resize(20 + jl, b' ');
    if !bin.is_empty() {
        out.extend_from_slice(&(bl as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(bin);
        out.resize(total, 0);
    }
    out
}

/// Writes `meshes` as a GLB file at `path`, atomically (a temporary file
/// renamed into place).
pub fn write_glb(path: &Path, meshes: &[GlbMesh]) -> Result<()> {
    let bytes = glb_bytes(meshes);
    write_atomically(path, |w| {
        w.write_all(&bytes)
            .map_err(|e| format!("cannot write: {e}"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_are_aligned_and_lengths_add_up() {
        let cube = crate::scene::primitives::cube(1.0);
        let bytes = glb_bytes(&[GlbMesh::new(&cube)]);
        let le = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        assert_eq!(le(8), bytes.len());
        let jl = le(12);
        assert_eq!(jl % 4, 0);
        assert_eq!(&bytes[16..20], b"JSON");
        let bl = le(20 + jl);
        assert_eq!(&bytes[24 + jl..28 + jl], b"BIN\0");
        assert_eq!(28 + jl + bl, bytes.len());
        // 24 vertices × (12 + 12 + 8) bytes (position, normal, TEXCOORD_0)
        // + 12 triangles × 12 bytes.
        assert_eq!(cube.uvs.len(), 1);
        let expect = cube.positions.len() * (24 + 8) + cube.triangles.len() * 12;
        assert_eq!(bl, expect.div_ceil(4) * 4);
    }

    #[test]
    fn no_meshes_is_still_a_gltf() {
        let bytes = glb_bytes(&[]);
        let jl = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        let doc: Value = serde_json::from_slice(&bytes[20..20 + jl]).unwrap();
        assert_eq!(doc["asset"]["version"], "2.0");
        assert!(doc.get("buffers").is_none());
    }
}
