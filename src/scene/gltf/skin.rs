//! Skins at the rest pose (glTF 2.0 §3.7.3): the nodes as stored, no
//! animation. Joint k's matrix is Jₖ = world(jointₖ)·IBMₖ (the skin's
//! inverseBindMatrices, MAT4 FLOAT, at least one per joint; absent:
//! identity); a vertex's matrix is M = Σ weight·J[joint] over its
//! JOINTS_n/WEIGHTS_n sets (sets 0..n, each pair present); position =
//! M·(p, 1) (its xyz, as three.js takes it), normal by the inverse
//! transpose of M's 3×3, TANGENT.xyz by M's 3×3 (w kept). The vertices
//! are then in world space: the skinned mesh's own node transform is
//! ignored, as glTF says. Weights are used as stored (glTF asks that they
//! sum to 1; three.js does not normalise them when it draws, nor does
//! glint). A vertex whose M is singular (weights all zero, say) keeps
//! M·p as three.js does (all-zero weights put it at the origin); its
//! normal then goes by M's cofactor matrix (det·M⁻ᵀ where M is regular:
//! the normal of the flattened shape), or stays as stored where that is
//! zero, with one warning per primitive.
//!
//! world(joint) follows the node hierarchy through a parent map, whether
//! or not the scene reaches the joint, without recursion and with each
//! node's world computed once: a cycle is refused, a chain of a million
//! nodes costs a million steps, a non-finite world is refused.

use std::collections::HashMap;

use glam::{Mat3, Mat4, Vec3};
use gltf::json;
use gltf::json::mesh::Semantic;
use gltf::json::validation::Checked;

use super::accessor::{self, Buffers};
use super::quantization::Attribute;
use super::{Cx, draco, mesh, nodes};
use crate::error::Result;
use crate::scene::MeshData;

/// Most joints a skin may have: JOINTS_n holds UNSIGNED_SHORT indices at
/// most, so no vertex can name a joint past 65,536.
pub const MAX_JOINTS: usize = 1 << 16;

/// Checks skin `s` from the JSON (joint count, inverseBindMatrices' type
/// and count) and returns the IBM accessor, if any.
pub(super) fn check(cx: &Cx, root: &json::Root, s: usize) -> Result<Option<usize>> {
    let skin = &root.skins[s];
    let n = skin.joints.len();
    if n == 0 || n > MAX_JOINTS {
        return Err(cx.err(
            format!("skins[{s}].joints"),
            format!("{n} joints: a skin has 1 to {MAX_JOINTS} (what JOINTS_n can address)"),
        ));
    }
    let Some(ibm) = skin.inverse_bind_matrices.map(|a| a.value()) else {
        return Ok(None);
    };
    let a = &root.accessors[ibm];
    let count = a.count.0;
    if count < n as u64 {
        return Err(cx.err(
            format!("skins[{s}].inverseBindMatrices"),
            format!("accessors[{ibm}] holds {count} matrices for {n} joints"),
        ));
    }
    Ok(Some(ibm))
}

/// The JOINTS_n/WEIGHTS_n accessor pairs of primitive `i` of mesh `m`,
/// skinned by `node`: `None` (with a warning) when its Draco stream holds
/// them, which the decoder does not give. Their counts must be POSITION's.
pub(super) fn sets(
    cx: &mut Cx,
    root: &json::Root,
    node: usize,
    m: usize,
    i: usize,
) -> Result<Option<Vec<(usize, usize)>>> {
    let prim = &root.meshes[m].primitives[i];
    let item = mesh::primitive_item(root, m, i);
    let get = |s: Semantic| prim.attributes.get(&Checked::Valid(s)).map(|a| a.value());
    let highest = prim
        .attributes
        .keys()
        .filter_map(|k| match k {
            Checked::Valid(Semantic::Joints(n) | Semantic::Weights(n)) => Some(*n),
            _ => None,
        })
        .max();
    let Some(highest) = highest else {
        return Err(cx.err(
            item,
            format!("nodes[{node}] skins it, but it has no JOINTS_0 and WEIGHTS_0"),
        ));
    };
    let mut out = Vec::new();
    for k in 0..=highest {
        match (get(Semantic::Joints(k)), get(Semantic::Weights(k))) {
            (Some(j), Some(w)) => out.push((j, w)),
            (j, _) => {
                let missing = if j.is_none() { "JOINTS" } else { "WEIGHTS" };
                return Err(cx.err(
                    item,
                    format!(
                        "has skin sets up to {highest} but no {missing}_{k} (JOINTS_n and WEIGHTS_n come in pairs, from 0 without a gap)"
                    ),
                ));
            }
        }
    }
    let from_stream = draco::stream_accessors(prim);
    if out
        .iter()
        .any(|(j, w)| from_stream.contains(j) || from_stream.contains(w))
    {
        cx.warn(
            &item,
            format!(
                "its JOINTS/WEIGHTS are in its Draco stream, which glint's decoder does not give: it is drawn unposed, placed by nodes[{node}]"
            ),
        );
        return Ok(None);
    }
    let n = prim
        .attributes
        .get(&Checked::Valid(Semantic::Positions))
        .map_or(0, |a| root.accessors[a.value()].count.0);
    for &(j, w) in &out {
        for a in [j, w] {
            let c = root.accessors[a].count.0;
            if c != n {
                return Err(cx.err(
                    item,
                    format!("accessors[{a}] (a skin set) has {c} elements but POSITION has {n}"),
                ));
            }
        }
    }
    Ok(Some(out))
}

/// World transforms of any node, through a parent map, each computed
/// once; and the joint matrices of each skin used.
pub(super) struct Worlds {
    parent: Vec<Option<usize>>,
    memo: Vec<Option<Mat4>>,
    on_path: Vec<bool>,
    skins: HashMap<usize, Vec<Mat4>>,
}

impl Worlds {
    /// The parent map; a node listed as the child of two nodes is refused.
    pub fn new(cx: &Cx, root: &json::Root) -> Result<Worlds> {
        let mut parent = vec![None; root.nodes.len()];
        for (p, node) in root.nodes.iter().enumerate() {
            for c in node.children.iter().flatten() {
                if let Some(q) = parent[c.value()].replace(p) {
                    return Err(cx.err(
                        format!("nodes[{}]", c.value()),
                        format!("is a child of both nodes[{q}] and nodes[{p}]: the node hierarchy must be a set of trees"),
                    ));
                }
            }
        }
        let n = root.nodes.len();
        Ok(Worlds {
            parent,
            memo: vec![None; n],
            on_path: vec![false; n],
            skins: HashMap::new(),
        })
    }

    /// Node `n`'s world transform (its ancestors' and its own).
    fn world(&mut self, cx: &Cx, root: &json::Root, n: usize) -> Result<Mat4> {
        let mut path = Vec::new();
        let mut base = Mat4::IDENTITY;
        let mut at = Some(n);
        while let Some(k) = at {
            if let Some(w) = self.memo[k] {
                base = w;
                break;
            }
            if std::mem::replace(&mut self.on_path[k], true) {
                return Err(cx.err(
                    format!("nodes[{k}]"),
                    "is its own ancestor: the node hierarchy has a cycle",
                ));
            }
            path.push(k);
            at = self.parent[k];
        }
        for &k in path.iter().rev() {
            base *= nodes::local(cx, root, k)?;
            if !base.is_finite() {
                return Err(cx.err(
                    format!("nodes[{k}]"),
                    "its world transform overflows (non-finite)",
                ));
            }
            self.memo[k] = Some(base);
        }
        Ok(base)
    }

    /// Skin `s`'s joint matrices Jₖ = world(jointₖ)·IBMₖ (checked by
    /// [`check`]), computed once per skin.
    pub fn joints(
        &mut self,
        cx: &Cx,
        root: &json::Root,
        buffers: &Buffers,
        s: usize,
    ) -> Result<&[Mat4]> {
        if !self.skins.contains_key(&s) {
            let skin = &root.skins[s];
            let ibm = match skin.inverse_bind_matrices {
                Some(a) => {
                    let what = format!("skins[{s}].inverseBindMatrices");
                    accessor::read_matrices(cx, root, buffers, a.value(), &what)?
                }
                None => vec![Mat4::IDENTITY; skin.joints.len()],
            };
            let mut out = Vec::with_capacity(skin.joints.len());
            for (k, j) in skin.joints.iter().enumerate() {
                let m = self.world(cx, root, j.value())? * ibm[k];
                if !m.is_finite() {
                    return Err(cx.err(
                        format!("skins[{s}].joints[{k}]"),
                        "its joint matrix overflows (non-finite)",
                    ));
                }
                out.push(m);
            }
            self.skins.insert(s, out);
        }
        Ok(&self.skins[&s])
    }
}

/// Poses `data` by `joints` through the primitive's skin `sets` (see the
/// module docs).
pub(super) fn apply(
    cx: &mut Cx,
    root: &json::Root,
    buffers: &Buffers,
    (m, i): (usize, usize),
    joints: &[Mat4],
    sets: &[(usize, usize)],
    data: &mut MeshData,
) -> Result<()> {
    let item = mesh::primitive_item(root, m, i);
    let n = data.positions.len();
    let mut mats = vec![Mat4::ZERO; n];
    for (k, &(ja, wa)) in sets.iter().enumerate() {
        let j = accessor::read_channel(
            cx,
            root,
            buffers,
            ja,
            Attribute::Joints,
            &format!("JOINTS_{k}"),
        )?;
        let w = accessor::read_channel(
            cx,
            root,
            buffers,
            wa,
            Attribute::Weights,
            &format!("WEIGHTS_{k}"),
        )?;
        for (a, c) in [(ja, &j), (wa, &w)] {
            if c.len() != n {
                return Err(cx.err(
                    &item,
                    format!(
                        "accessors[{a}] has {} elements but the primitive has {n} vertices",
                        c.len()
                    ),
                ));
            }
        }
        for (v, m) in mats.iter_mut().enumerate() {
            for c in 0..4 {
                let joint = j.values[v * 4 + c] as usize;
                let Some(jm) = joints.get(joint) else {
                    return Err(cx.err(
                        format!("accessors[{ja}]"),
                        format!(
                            "JOINTS_{k} element {v} names joint {joint}, but the skin has {} joints",
                            joints.len()
                        ),
                    ));
                };
                let weight = w.values[v * 4 + c];
                if weight != 0.0 {
                    *m += *jm * weight;
                }
            }
        }
    }
    let mut singular = 0usize;
    for (v, m) in mats.iter().enumerate() {
        let p = data.positions[v];
        data.positions[v] = (*m * p.extend(1.0)).truncate();
        let m3 = Mat3::from_mat4(*m);
        if let Some(t) = data.tangents.as_mut().map(|t| &mut t[v]) {
            *t = (m3 * t.truncate()).extend(t.w);
        }
        if let Some(normal) = data.normals.as_mut().map(|n| &mut n[v]) {
            let det = m3.determinant();
            *normal = if det != 0.0 && det.is_finite() {
                m3.inverse().transpose() * *normal
            } else {
                singular += 1;
                let cofactors = Mat3::from_cols(
                    m3.y_axis.cross(m3.z_axis),
                    m3.z_axis.cross(m3.x_axis),
                    m3.x_axis.cross(m3.y_axis),
                );
                let n = cofactors * *normal;
                if n != Vec3::ZERO && n.is_finite() {
                    n
                } else {
                    *normal
                }
            };
        }
    }
    if singular > 0 {
        cx.warn(
            &item,
            format!(
                "{singular} vertices have a singular skinning matrix (weights all zero, say): placed by it as three.js places them, their normals by its cofactors or, where those vanish, as stored"
            ),
        );
    }
    let finite = |v: &Vec3| v.is_finite();
    let ok = data.positions.iter().all(finite)
        && data.normals.iter().flatten().all(finite)
        && data.tangents.iter().flatten().all(|t| t.is_finite());
    if !ok {
        return Err(cx.err(item, "its skinned vertices overflow (non-finite)"));
    }
    Ok(())
}
