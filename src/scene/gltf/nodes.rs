//! The node hierarchy: which nodes the rendered scene reaches, in order,
//! with their world transforms.

use glam::{Mat4, Quat, Vec3};
use gltf::json;

use super::Cx;
use crate::error::Result;

/// A node reached from the scene, with its world transform.
#[derive(Debug, Clone, Copy)]
pub(super) struct Placed {
    pub node: usize,
    pub world: Mat4,
}

/// The nodes of the default scene (no default: the first scene; no scenes:
/// every root node, in index order), depth first, parents before children,
/// children in their listed order.
pub(super) fn reached(cx: &mut Cx, root: &json::Root) -> Result<Vec<Placed>> {
    let roots: Vec<usize> = match (root.scene, root.scenes.first()) {
        (Some(s), _) => root.scenes[s.value()]
            .nodes
            .iter()
            .map(|n| n.value())
            .collect(),
        (None, Some(first)) => {
            if root.scenes.len() > 1 {
                let others = match root.scenes.len() - 1 {
                    1 => "scenes[1] is ignored".to_string(),
                    n => format!("the other {n} scenes are ignored"),
                };
                cx.warn(
                    "scene",
                    format!("no default scene: scenes[0] is rendered, {others}"),
                );
            }
            first.nodes.iter().map(|n| n.value()).collect()
        }
        (None, None) => {
            let mut is_child = vec![false; root.nodes.len()];
            for node in &root.nodes {
                for c in node.children.iter().flatten() {
                    is_child[c.value()] = true;
                }
            }
            (0..root.nodes.len()).filter(|&i| !is_child[i]).collect()
        }
    };
    let mut seen = vec![false; root.nodes.len()];
    let mut out = Vec::new();
    // An explicit stack: a hostile chain of a million nodes must not
    // overflow the call stack.
    let mut stack: Vec<(usize, Mat4)> = roots.iter().rev().map(|&n| (n, Mat4::IDENTITY)).collect();
    while let Some((n, parent)) = stack.pop() {
        if std::mem::replace(&mut seen[n], true) {
            return Err(cx.err(
                format!("nodes[{n}]"),
                "is reached twice from the scene: the node hierarchy must be a set of trees",
            ));
        }
        let world = parent * local(cx, root, n)?;
        if !world.is_finite() {
            return Err(cx.err(
                format!("nodes[{n}]"),
                "its world transform overflows (non-finite)",
            ));
        }
        out.push(Placed { node: n, world });
        if let Some(children) = &root.nodes[n].children {
            stack.extend(children.iter().rev().map(|c| (c.value(), world)));
        }
    }
    Ok(out)
}

/// The node's own transform: its matrix, else T·R·S (rotation normalized).
pub(super) fn local(cx: &Cx, root: &json::Root, n: usize) -> Result<Mat4> {
    let node = &root.nodes[n];
    let finite = |name: &str, v: &[f32]| {
        if v.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(cx.err(
                format!("nodes[{n}].{name}"),
                format!("has a non-finite value: {v:?}"),
            ))
        }
    };
    if let Some(m) = &node.matrix {
        finite("matrix", m)?;
        return Ok(Mat4::from_cols_array(m));
    }
    let t = node.translation.unwrap_or([0.0; 3]);
    let s = node.scale.unwrap_or([1.0; 3]);
    let r = node.rotation.as_ref().map_or([0.0, 0.0, 0.0, 1.0], |q| q.0);
    finite("translation", &t)?;
    finite("scale", &s)?;
    finite("rotation", &r)?;
    let q = Quat::from_array(r);
    let len = q.length();
    if !len.is_finite() || len <= 0.0 {
        return Err(cx.err(
            format!("nodes[{n}].rotation"),
            format!("{r:?} is not a rotation quaternion"),
        ));
    }
    Ok(Mat4::from_scale_rotation_translation(
        Vec3::from(s),
        q / len,
        Vec3::from(t),
    ))
}
