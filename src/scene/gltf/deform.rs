//! How a placed mesh instance changes its primitives at the rest pose:
//! morph targets at its default weights ([`super::morph`]), then its skin
//! ([`super::skin`]), as glTF orders them. Planned from the JSON before
//! any buffer is loaded (the accessors to read join the needed views, the
//! elements they hold count against [`MAX_DEFORM_ELEMENTS`]), applied to
//! each instance's own copy of the decoded primitive.

use std::collections::BTreeSet;

use glam::Mat4;
use gltf::json;
use gltf::json::mesh::Mode;
use gltf::json::validation::Checked;

use super::accessor::{Buffers, views_of};
use super::skin::Worlds;
use super::{Cx, mesh, morph, skin};
use crate::error::Result;
use crate::scene::{AttributeNeeds, MeshData};

/// Most target and skin-set elements the model's instances read in all
/// (each instance of a deformed primitive reads its own).
pub const MAX_DEFORM_ELEMENTS: u64 = 1 << 27;

/// A skinned primitive's JOINTS_n/WEIGHTS_n accessor pairs.
type Sets = Vec<(usize, usize)>;

/// What one instance does to its mesh's primitives.
#[derive(Debug, Default)]
pub(super) struct Deform {
    weights: Vec<f32>,
    skin: Option<usize>,
    /// Per primitive: morphed, and its skin sets when skinned.
    prims: Vec<(bool, Option<Sets>)>,
}

impl Deform {
    /// Whether primitive `i` differs from its decoded base.
    pub fn changes(&self, i: usize) -> bool {
        self.prims
            .get(i)
            .is_some_and(|(morphed, sets)| *morphed || sets.is_some())
    }

    /// Whether the instance's node has a skin (its transform is ignored).
    pub fn skinned(root: &json::Root, node: usize) -> bool {
        root.nodes[node].skin.is_some()
    }
}

/// Plans node `node`'s instance of mesh `m`: adds the bufferViews it reads
/// to `views` and its elements to `total`, refusing the model over
/// [`MAX_DEFORM_ELEMENTS`]. `needs` gives a primitive's attribute needs.
pub(super) fn plan(
    cx: &mut Cx,
    root: &json::Root,
    (node, m): (usize, usize),
    needs: impl Fn(&json::mesh::Primitive) -> AttributeNeeds,
    views: &mut BTreeSet<usize>,
    total: &mut u64,
) -> Result<Deform> {
    let weights = morph::weights(cx, root, node, m)?;
    let skin = root.nodes[node].skin.map(|s| s.value());
    if let Some(s) = skin
        && let Some(ibm) = skin::check(cx, root, s)?
    {
        views_of(root, ibm, views);
    }
    let mut d = Deform {
        weights,
        skin,
        prims: Vec::new(),
    };
    for (i, prim) in root.meshes[m].primitives.iter().enumerate() {
        let triangles = matches!(
            prim.mode,
            Checked::Valid(Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan)
        );
        if !triangles {
            d.prims.push((false, None));
            continue;
        }
        let needs = needs(prim);
        let morph_elements = morph::check_counts(cx, root, m, i, &d.weights, needs)?;
        let mut elements = morph_elements;
        for (_, _, _, a) in morph::reads(prim, &d.weights, needs) {
            views_of(root, a, views);
        }
        let sets = match skin {
            Some(_) => skin::sets(cx, root, node, m, i)?,
            None => None,
        };
        for &(j, w) in sets.iter().flatten() {
            views_of(root, j, views);
            views_of(root, w, views);
            elements = elements.saturating_add(2 * root.accessors[j].count.0);
        }
        d.prims.push((morph_elements > 0, sets));
        *total = total.saturating_add(elements);
        if *total > MAX_DEFORM_ELEMENTS {
            return Err(cx.err(
                format!("nodes[{node}]"),
                format!(
                    "its morph targets and skin sets bring the model to {total} elements to read, over glint's limit of {MAX_DEFORM_ELEMENTS}"
                ),
            ));
        }
    }
    Ok(d)
}

/// Applies `d` to primitive `i` of mesh `m`, decoded as `data`: returns
/// the posed data and its transform (the node's `world`, or identity when
/// skinned: the vertices are in world space).
#[allow(clippy::too_many_arguments)]
pub(super) fn apply(
    cx: &mut Cx,
    root: &json::Root,
    buffers: &Buffers,
    worlds: &mut Option<Worlds>,
    d: &Deform,
    (m, i): (usize, usize),
    needs: AttributeNeeds,
    data: &mut MeshData,
    world: Mat4,
) -> Result<Mat4> {
    let Some((morphed, sets)) = d.prims.get(i) else {
        return Ok(world);
    };
    if *morphed {
        morph::apply(cx, root, buffers, (m, i), &d.weights, needs, data)?;
    }
    let (Some(s), Some(sets)) = (d.skin, sets) else {
        return Ok(world);
    };
    if worlds.is_none() {
        *worlds = Some(Worlds::new(cx, root)?);
    }
    let joints = worlds
        .as_mut()
        .expect("made above")
        .joints(cx, root, buffers, s)?;
    skin::apply(cx, root, buffers, (m, i), joints, sets, data)?;
    Ok(Mat4::IDENTITY)
}

/// Primitive `i` of mesh `m` (triangle mode `mode`) for an instance that
/// changes it: its own copy decoded, posed by `d`, then given MikkTSpace
/// tangents where its material needs them and it has none (from the posed
/// shape). Returns it with its transform (see [`apply`]).
#[allow(clippy::too_many_arguments)]
pub(super) fn posed(
    cx: &mut Cx,
    root: &json::Root,
    buffers: &Buffers,
    worlds: &mut Option<Worlds>,
    d: &Deform,
    (m, i, mode): (usize, usize, Mode),
    needs: AttributeNeeds,
    world: Mat4,
) -> Result<(MeshData, Mat4)> {
    let mut data = mesh::decode(cx, root, buffers, m, i, mode, needs)?;
    let transform = apply(
        cx,
        root,
        buffers,
        worlds,
        d,
        (m, i),
        needs,
        &mut data,
        world,
    )?;
    Ok((mesh::add_tangents(cx, root, m, i, needs, data)?, transform))
}
