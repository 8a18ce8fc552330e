//! Morph targets at their default weights (glTF 2.0 §3.7.2.2): an
//! instance's weights are its node's `weights`, else its mesh's, else
//! zeros; every primitive of the mesh has one target per weight. The base
//! shape is displaced by Σ wᵢ·targetᵢ: POSITION, NORMAL (used as is: glint
//! renormalizes shading normals) and TANGENT.xyz (w kept) when the
//! material reads tangents. Only targets of non-zero weight are read, so a
//! model whose weights are all zero reads no target accessor at all.
//! Target accessors take the formats of [`super::quantization`]'s table
//! (sparse included) and have POSITION's count, checked from the counts
//! before anything is decoded.

use gltf::json;
use gltf::json::mesh::Semantic;
use gltf::json::validation::Checked;

use super::accessor::{self, Buffers};
use super::quantization::Attribute;
use super::{Cx, mesh};
use crate::error::Result;
use crate::scene::{AttributeNeeds, MeshData};

/// The instance's weights: its node's, else its mesh's, else none (all
/// zero), refused when not finite or when a primitive's target count
/// differs.
pub(super) fn weights(cx: &Cx, root: &json::Root, node: usize, m: usize) -> Result<Vec<f32>> {
    let mesh = &root.meshes[m];
    let (item, given) = match (&root.nodes[node].weights, &mesh.weights) {
        (Some(w), _) => (format!("nodes[{node}].weights"), Some(w)),
        (None, Some(w)) => (format!("meshes[{m}].weights"), Some(w)),
        (None, None) => (String::new(), None),
    };
    let targets = |p: &json::mesh::Primitive| p.targets.as_ref().map_or(0, Vec::len);
    let Some(w) = given else {
        return Ok(Vec::new());
    };
    if let Some(k) = w.iter().position(|x| !x.is_finite()) {
        return Err(cx.err(item, format!("weight {k} is not finite: {}", w[k])));
    }
    for (i, p) in mesh.primitives.iter().enumerate() {
        if targets(p) != w.len() {
            return Err(cx.err(
                item,
                format!(
                    "{} weights, but {} has {} morph targets (glTF asks for one weight per target)",
                    w.len(),
                    mesh::primitive_item(root, m, i),
                    targets(p)
                ),
            ));
        }
    }
    Ok(w.clone())
}

/// The target accessors to read for primitive `p` under `weights`:
/// (target, weight, attribute name, accessor), non-zero weights only;
/// TANGENT displacements only when the material reads tangents.
pub(super) fn reads(
    p: &json::mesh::Primitive,
    weights: &[f32],
    needs: AttributeNeeds,
) -> Vec<(usize, f32, &'static str, usize)> {
    let mut out = Vec::new();
    for (k, t) in p.targets.iter().flatten().enumerate() {
        let w = weights.get(k).copied().unwrap_or(0.0);
        if w == 0.0 {
            continue;
        }
        let tangents = t.tangents.filter(|_| needs.tangents);
        for (name, a) in [
            ("POSITION", t.positions),
            ("NORMAL", t.normals),
            ("TANGENT", tangents),
        ] {
            if let Some(a) = a {
                out.push((k, w, name, a.value()));
            }
        }
    }
    out
}

/// Checks the counts of the target accessors [`reads`] names against
/// POSITION's, from the JSON alone, and returns how many elements they
/// hold in all.
pub(super) fn check_counts(
    cx: &Cx,
    root: &json::Root,
    m: usize,
    i: usize,
    weights: &[f32],
    needs: AttributeNeeds,
) -> Result<u64> {
    let prim = &root.meshes[m].primitives[i];
    let Some(pa) = prim.attributes.get(&Checked::Valid(Semantic::Positions)) else {
        return Ok(0);
    };
    let n = root.accessors[pa.value()].count.0;
    let mut total = 0u64;
    for (k, _, name, a) in reads(prim, weights, needs) {
        let c = root.accessors[a].count.0;
        if c != n {
            return Err(cx.err(
                format!("{}.targets[{k}].{name}", mesh::primitive_item(root, m, i)),
                format!(
                    "accessors[{a}] has {c} elements but POSITION (accessors[{}]) has {n}",
                    pa.value()
                ),
            ));
        }
        total = total.saturating_add(c);
    }
    Ok(total)
}

/// Displaces `data` by the weighted targets (see the module docs).
pub(super) fn apply(
    cx: &Cx,
    root: &json::Root,
    buffers: &Buffers,
    (m, i): (usize, usize),
    weights: &[f32],
    needs: AttributeNeeds,
    data: &mut MeshData,
) -> Result<()> {
    let prim = &root.meshes[m].primitives[i];
    let item = mesh::primitive_item(root, m, i);
    for (k, w, name, a) in reads(prim, weights, needs) {
        let attribute = match name {
            "POSITION" => Attribute::TargetPosition,
            _ => Attribute::TargetDirection,
        };
        let what = format!("{item}.targets[{k}].{name}");
        let d = accessor::read_channel(cx, root, buffers, a, attribute, &what)?.vec3s();
        if d.len() != data.positions.len() {
            // The counts were checked; a Draco stream may decode another.
            return Err(cx.err(
                &what,
                format!(
                    "accessors[{a}] has {} elements but the primitive has {} vertices",
                    d.len(),
                    data.positions.len()
                ),
            ));
        }
        match name {
            "POSITION" => {
                for (p, d) in data.positions.iter_mut().zip(&d) {
                    *p += w * *d;
                }
            }
            "NORMAL" => {
                for (n, d) in data.normals.iter_mut().flatten().zip(&d) {
                    *n += w * *d;
                }
            }
            _ => {
                for (t, d) in data.tangents.iter_mut().flatten().zip(&d) {
                    *t += (w * *d).extend(0.0);
                }
            }
        }
    }
    let finite = data.positions.iter().all(|p| p.is_finite())
        && data.normals.iter().flatten().all(|n| n.is_finite())
        && data.tangents.iter().flatten().all(|t| t.is_finite());
    if !finite {
        return Err(cx.err(
            item,
            "its morph targets at their weights overflow (non-finite vertices)",
        ));
    }
    Ok(())
}
