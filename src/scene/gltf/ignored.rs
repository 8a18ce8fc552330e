//! What a model holds that glint does not render: one warning each per
//! file (material extensions, texture images passed over for their
//! fallback, skins, morph targets, animations) or renders otherwise than
//! the file asks (alphaMode BLEND, drawn as MASK at 0.5).

use std::collections::BTreeSet;

use gltf::json;

use super::Cx;
use super::material;

/// Warns once for each kind of ignored content in `root`, counting the
/// material extensions of the used materials only.
pub(super) fn warn(
    cx: &mut Cx,
    root: &json::Root,
    used_materials: &BTreeSet<usize>,
    fallbacks: &BTreeSet<&'static str>,
) {
    let mut extensions = BTreeSet::new();
    for &m in used_materials {
        extensions.extend(material::ignored_extensions(root, m));
    }
    for ext in extensions {
        cx.warn(
            "",
            format!("{ext} is ignored: materials keep their base terms"),
        );
    }
    for ext in fallbacks {
        cx.warn(
            "",
            format!("{ext} images are not decoded: the textures' plain source images are used"),
        );
    }
    let blended: Vec<usize> = used_materials
        .iter()
        .copied()
        .filter(|&m| {
            root.materials.get(m).is_some_and(|x| {
                x.alpha_mode == json::validation::Checked::Valid(json::material::AlphaMode::Blend)
            })
        })
        .collect();
    if let Some(&first) = blended.first() {
        cx.warn(
            &format!("materials[{first}]"),
            format!(
                "alphaMode BLEND ({} material(s)) is drawn as MASK with alpha cutoff 0.5 by both \
                 backends: glint does not blend surfaces yet",
                blended.len()
            ),
        );
    }
    if !root.skins.is_empty() {
        cx.warn(
            "",
            "skins are ignored: skinned meshes are drawn unposed, placed by their nodes",
        );
    }
    if root
        .meshes
        .iter()
        .any(|m| m.primitives.iter().any(|p| p.targets.is_some()))
    {
        cx.warn(
            "",
            "morph targets are ignored: meshes are drawn with their base shape",
        );
    }
    if !root.animations.is_empty() {
        cx.warn(
            "",
            "animations are ignored: the model is drawn as its nodes place it",
        );
    }
}
