//! What a model holds that glint does not render: one warning each per
//! file (material extensions, texture images passed over for their
//! fallback, animations: skins and morph targets are drawn at the rest
//! pose, [`super::deform`]). (alphaMode BLEND is the
//! rasterizer's warning, [`crate::raster::blend_warning`]: the ray tracer
//! composites it.)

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
    if !root.animations.is_empty() {
        cx.warn(
            "",
            "animations are ignored: the model is drawn at its rest pose (nodes, skins and morph weights as stored)",
        );
    }
}
