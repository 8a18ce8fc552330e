//! Per-texel materials in the surface stage (`spec/textures.md`): the
//! vertex attributes textures read (TEXCOORD sets, COLOR_0, TANGENT),
//! flattened like [`Geometry`]'s positions, the scene's material inputs
//! and textures, and the evaluation of one record's terms, normal-mapped
//! shading normal, `doubleSided` flip and alpha cut-out.
//!
//! Both backends reach this through the one shading pass, so a record
//! gives the same texels whichever backend found it. The alpha test
//! ([`Texturing::cut_out`]) is the same function the ray tracer's
//! continuation and the rasterizer's fragment discard call.
//!
//! Where a render has no material with inputs beyond its constant terms,
//! the shader carries no `Texturing` and every untextured path is as it
//! was (byte-identical images).
//!
//! **Level of detail** (mipmapped mode): the UV derivatives per film pixel
//! from [`BaryDerivatives`] (the barycentrics of the record's triangle
//! plane at neighbouring film positions), through the reference's texture
//! transform, by the backend's [`LodRule`]: the ray tracer's ray
//! differentials at the sample ([`BaryDerivatives::at`]), the rasterizer's
//! GL 2×2 quad ([`BaryDerivatives::of_quad`]). The two agree for UVs linear
//! on the film and differ under perspective, so the backends agree in this
//! mode statistically, not per pixel (textures.md).

use glam::{Mat3, Vec2, Vec3, Vec4};

use super::surface::Surface;
use super::{BaryDerivatives, LodRule};
use crate::camera::{FilmMap, FilmSample, Viewer};
use crate::geometry::Geometry;
use crate::scene::texture_table::texture_filter;
use crate::scene::{
    AlphaMode, Material, MaterialInputs, Scene, SceneTexture, Slot, SurfaceTerms, TextureRef,
    VertexTerms,
};
use crate::settings::TextureFilter;
use crate::texture::{Filter, perturb_normal};

/// Everything the surface stage needs to texture records ([module docs](self)).
#[derive(Debug, Clone)]
pub struct Texturing<'a> {
    /// TEXCOORD set `n` per global vertex (zero where a mesh lacks it).
    uvs: Vec<Vec<Vec2>>,
    /// COLOR_0 per global vertex (one where a mesh lacks it), or empty.
    colors: Vec<Vec4>,
    /// World-space tangent xyz and handedness w per global vertex, or empty.
    tangents: Vec<Vec4>,
    inputs: Vec<MaterialInputs>,
    materials: &'a [Material],
    textures: &'a [SceneTexture],
    filter: Filter,
    film: FilmMap,
    /// The backend's level-of-detail rule (mipmapped mode).
    lod: LodRule,
    /// Per material: alpha cut-out at this cutoff (MASK; BLEND as MASK at
    /// 0.5, the rasterizer's rule, see [`AlphaMode::Blend`]).
    cutoffs: Vec<Option<f32>>,
    /// Per material: alphaMode BLEND (the ray tracer composites it,
    /// [`Texturing::coverage`]).
    blends: Vec<bool>,
    /// Some entry of `cutoffs` is set: asked per camera ray, so computed
    /// once.
    any_cut_out: bool,
    /// Some entry of `blends` is set (likewise).
    any_blend: bool,
}

/// What the ray tracer finds at a surface point, by its material's alpha
/// ([`Texturing::coverage`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Coverage {
    /// The point is there and hides what lies behind it.
    Solid,
    /// The point is not there: the ray continues (MASK with a < cutoff,
    /// BLEND with a ≤ 0).
    CutOut,
    /// A BLEND point of alpha `a` in (0, 1): it covers `a` of what lies
    /// behind it.
    Blend(f32),
}

impl<'a> Texturing<'a> {
    /// The texturing of `scene` (whose flattened geometry is made by
    /// [`Geometry::from_scene`] in the same mesh order) seen through
    /// `film` with `filter`, the level of detail by `lod`; `None` when no
    /// material reads more than its constant terms.
    pub fn new(
        scene: &'a Scene,
        film: FilmMap,
        filter: TextureFilter,
        lod: LodRule,
    ) -> Option<Self> {
        let inputs: Vec<MaterialInputs> = (0..scene.materials.len())
            .map(|m| scene.inputs(m).clone())
            .collect();
        if inputs.iter().all(|i| *i == MaterialInputs::Constant) {
            return None;
        }
        let vertices: usize = scene.meshes.iter().map(|m| m.data.positions.len()).sum();
        let sets = scene
            .meshes
            .iter()
            .map(|m| m.data.uvs.len())
            .max()
            .unwrap_or(0);
        let has_colors = scene.meshes.iter().any(|m| m.data.colors.is_some());
        let has_tangents = scene.meshes.iter().any(|m| m.data.tangents.is_some());
        let mut uvs = vec![Vec::with_capacity(vertices); sets];
        let mut colors = Vec::with_capacity(if has_colors { vertices } else { 0 });
        let mut tangents = Vec::with_capacity(if has_tangents { vertices } else { 0 });
        for mesh in &scene.meshes {
            let d = &mesh.data;
            let n = d.positions.len();
            for (s, out) in uvs.iter_mut().enumerate() {
                match d.uvs.get(s) {
                    Some(v) if v.len() == n => out.extend_from_slice(v),
                    _ => out.extend(std::iter::repeat_n(Vec2::ZERO, n)),
                }
            }
            if has_colors {
                match &d.colors {
                    Some(c) if c.len() == n => colors.extend_from_slice(c),
                    _ => colors.extend(std::iter::repeat_n(Vec4::ONE, n)),
                }
            }
            if has_tangents {
                let m = Mat3::from_mat4(mesh.transform);
                match &d.tangents {
                    Some(t) if t.len() == n => world_tangents(&mut tangents, t, m),
                    _ => tangents.extend(std::iter::repeat_n(Vec4::new(1.0, 0.0, 0.0, 1.0), n)),
                }
            }
        }
        let cutoffs: Vec<Option<f32>> = inputs
            .iter()
            .map(|i| match i.alpha_mode() {
                AlphaMode::Opaque => None,
                AlphaMode::Mask { cutoff } => Some(cutoff),
                AlphaMode::Blend => Some(0.5),
            })
            .collect();
        let blends: Vec<bool> = inputs
            .iter()
            .map(|i| i.alpha_mode() == AlphaMode::Blend)
            .collect();
        let any_cut_out = cutoffs.iter().any(Option::is_some);
        let any_blend = blends.iter().any(|&b| b);
        Some(Texturing {
            uvs,
            colors,
            tangents,
            inputs,
            materials: &scene.materials,
            textures: &scene.textures,
            filter: texture_filter(filter),
            film,
            lod,
            cutoffs,
            blends,
            any_cut_out,
            any_blend,
        })
    }

    /// True when some material cuts out points (MASK or BLEND).
    #[inline]
    pub fn has_cut_outs(&self) -> bool {
        self.any_cut_out
    }

    /// True when some material is alphaMode BLEND.
    #[inline]
    pub fn has_blend(&self) -> bool {
        self.any_blend
    }

    /// The material inputs of material `m`.
    pub fn inputs(&self, m: usize) -> &MaterialInputs {
        &self.inputs[m]
    }

    /// The flat and Gouraud terms of material `m` lit at a face or vertex
    /// whose COLOR_0 is `vc` ([`MaterialInputs::vertex_terms`]).
    pub fn vertex_terms(&self, m: usize, vc: Vec4) -> VertexTerms {
        self.inputs[m].vertex_terms(&self.materials[m], vc)
    }

    /// COLOR_0 of global vertex `v` as material `m` reads it (one where
    /// the mesh has none or the material ignores it): Gouraud's.
    pub fn colour_of_vertex(&self, m: usize, v: usize) -> Vec4 {
        if self.colors.is_empty() || !self.inputs[m].reads_vertex_colors() {
            return Vec4::ONE;
        }
        self.colors[v]
    }

    /// The mean of triangle `t`'s corners' COLOR_0 as material `m` reads
    /// it: flat's vertex colour (textures.md).
    pub fn colour_of_face(&self, g: &Geometry, m: usize, t: usize) -> Vec4 {
        if self.colors.is_empty() || !self.inputs[m].reads_vertex_colors() {
            return Vec4::ONE;
        }
        let [a, b, c] = g.triangles[t];
        (self.colors[a as usize] + self.colors[b as usize] + self.colors[c as usize]) / 3.0
    }

    /// True when triangle `t` has a `doubleSided` material and looks away
    /// from `viewer`: its face normal against the view at its centroid
    /// (textures.md; on the triangle's plane every point gives the same
    /// sign). Flat and Gouraud light it, and offset its shadow rays, with
    /// the normals negated.
    pub fn turned_away(&self, g: &Geometry, t: usize, viewer: Viewer) -> bool {
        if !self.inputs[g.materials[t] as usize].double_sided() {
            return false;
        }
        let [a, b, c] = g.corners(t);
        g.face_normals[t].dot(viewer.toward((a + b + c) / 3.0)) < 0.0
    }

    /// True when some material's texture multiplies the flat and Gouraud
    /// lit sum ([`MaterialInputs::modulation`]).
    pub fn has_modulation(&self) -> bool {
        self.inputs.iter().any(|i| i.modulation().is_some())
    }

    /// The blend of per-vertex `values` at triangle `t`'s weights.
    #[inline]
    fn blend4(g: &Geometry, values: &[Vec4], t: usize, b1: f32, b2: f32) -> Vec4 {
        let [a, b, c] = g.triangles[t];
        let b0 = 1.0 - b1 - b2;
        values[a as usize] * b0 + values[b as usize] * b1 + values[c as usize] * b2
    }

    #[inline]
    fn blend2(g: &Geometry, values: &[Vec2], t: usize, b1: f32, b2: f32) -> Vec2 {
        let [a, b, c] = g.triangles[t];
        let b0 = 1.0 - b1 - b2;
        values[a as usize] * b0 + values[b as usize] * b1 + values[c as usize] * b2
    }

    /// The vertex colour at a point of triangle `t` of material `m`.
    #[inline]
    fn vertex_colour(&self, g: &Geometry, m: usize, t: usize, b1: f32, b2: f32) -> Vec4 {
        if self.colors.is_empty() || !self.inputs[m].reads_vertex_colors() {
            return Vec4::ONE;
        }
        Self::blend4(g, &self.colors, t, b1, b2)
    }

    /// The filtered texel of reference `r` (in `slot`'s colour space) at
    /// weights (b1, b2) of triangle `t`, with the barycentric derivatives
    /// `d` for the mipmapped mode.
    #[inline]
    fn sample(
        &self,
        g: &Geometry,
        (t, b1, b2): (usize, f32, f32),
        d: Option<BaryDerivatives>,
        slot: Slot,
        r: &TextureRef,
    ) -> Vec4 {
        let Some(set) = self.uvs.get(r.tex_coord as usize) else {
            return Vec4::ONE;
        };
        let uv = r.transform.apply(Self::blend2(g, set, t, b1, b2));
        let duv = match (self.filter, d) {
            (Filter::Mipmapped, Some(d)) => {
                let [a, b, c] = g.triangles[t];
                let (ua, ub, uc) = (set[a as usize], set[b as usize], set[c as usize]);
                let (e1, e2) = (ub - ua, uc - ua);
                let dx = e1 * d.dx.x + e2 * d.dx.y;
                let dy = e1 * d.dy.x + e2 * d.dy.y;
                Some((r.transform.apply_vector(dx), r.transform.apply_vector(dy)))
            }
            _ => None,
        };
        self.textures[r.texture]
            .texture
            .sample(uv, duv, &r.lookup(slot, self.filter))
    }

    /// The barycentric derivatives of a record (mipmapped mode only).
    #[inline]
    fn derivatives(&self, g: &Geometry, t: usize, at: &FilmSample) -> Option<BaryDerivatives> {
        match self.filter {
            Filter::Mipmapped => self.lod.derivatives(&self.film, g.corners(t), at),
            Filter::Bilinear => None,
        }
    }

    /// True when the point at weights (b1, b2) of triangle `t`, seen by
    /// sample `at` (`None`: a shadow ray, level 0), is cut out by its
    /// material's alpha (`a < cutoff`).
    pub fn cut_out(
        &self,
        g: &Geometry,
        t: usize,
        b1: f32,
        b2: f32,
        at: Option<&FilmSample>,
    ) -> bool {
        let m = g.materials[t] as usize;
        let Some(cutoff) = self.cutoffs[m] else {
            return false;
        };
        self.alpha(g, m, (t, b1, b2), at) < cutoff
    }

    /// The alpha of material `m` at weights (b1, b2) of triangle `t`.
    #[inline]
    fn alpha(&self, g: &Geometry, m: usize, tb: (usize, f32, f32), at: Option<&FilmSample>) -> f32 {
        let (t, b1, b2) = tb;
        let d = at.and_then(|at| self.derivatives(g, t, at));
        let vc = self.vertex_colour(g, m, t, b1, b2);
        self.inputs[m].alpha(vc, |slot, r| self.sample(g, tb, d, slot, r))
    }

    /// The ray tracer's view of the point at weights (b1, b2) of triangle
    /// `t`, seen by sample `at` (`None`: a shadow ray, level 0): MASK as
    /// [`Texturing::cut_out`]; BLEND by its alpha (clamped to [0, 1]),
    /// not cut out at 0.5.
    pub fn coverage(
        &self,
        g: &Geometry,
        t: usize,
        b1: f32,
        b2: f32,
        at: Option<&FilmSample>,
    ) -> Coverage {
        let m = g.materials[t] as usize;
        if !self.blends[m] {
            return match self.cut_out(g, t, b1, b2, at) {
                true => Coverage::CutOut,
                false => Coverage::Solid,
            };
        }
        let a = self.alpha(g, m, (t, b1, b2), at);
        if a >= 1.0 {
            Coverage::Solid
        } else if a > 0.0 {
            Coverage::Blend(a)
        } else {
            // Zero, negative or NaN: nothing there.
            Coverage::CutOut
        }
    }

    /// Textures the surface `out` of a record on triangle `t` (Phong: the
    /// terms per texel, the normal map, `doubleSided`; flat and Gouraud:
    /// the texel that multiplies the modulated sums,
    /// [`Surface::modulation`]; every model: the emission), where the
    /// model and outputs asked for `terms`.
    pub fn apply(
        &self,
        g: &Geometry,
        hit: &crate::vis::SampleHit,
        phong: bool,
        viewer: Viewer,
        out: &mut Surface,
    ) {
        let t = hit.tri as usize;
        let m = g.materials[t] as usize;
        let inputs = &self.inputs[m];
        if *inputs == MaterialInputs::Constant {
            out.terms.emission = Vec3::ZERO;
            out.modulation = Vec3::ONE;
            return;
        }
        let (b1, b2) = (hit.b1, hit.b2);
        let d = self.derivatives(g, t, &hit.at);
        let vc = self.vertex_colour(g, m, t, b1, b2);
        let mut sample = |slot: Slot, r: &TextureRef| self.sample(g, (t, b1, b2), d, slot, r);
        if !phong {
            out.terms.emission = inputs.emission(&mut sample);
            out.modulation = inputs
                .modulation()
                .map_or(Vec3::ONE, |(slot, r)| sample(slot, &r).truncate());
            return;
        }
        let SurfaceTerms {
            phong: terms,
            normal,
        } = inputs.terms(&self.materials[m], vc, sample);
        out.terms = terms;
        let s = &mut out.point;
        if let (Some((rgb, scale)), false) = (normal, self.tangents.is_empty()) {
            let tw = Self::blend4(g, &self.tangents, t, b1, b2);
            s.n = perturb_normal(s.n, tw.truncate(), tw.w, rgb, scale);
        }
        let toward_viewer = match viewer {
            Viewer::At(eye) => eye - s.p,
            Viewer::Along(v) => v,
        };
        if inputs.double_sided() && s.ng.dot(toward_viewer) < 0.0 {
            s.ng = -s.ng;
            s.n = -s.n;
        }
    }
}

/// Appends `t` (object-space tangents with handedness) through the model
/// matrix's upper 3×3 `m`, xyz normalized.
fn world_tangents(out: &mut Vec<Vec4>, t: &[Vec4], m: Mat3) {
    out.extend(t.iter().map(|t| {
        let xyz = (m * t.truncate()).normalize_or_zero();
        xyz.extend(t.w)
    }));
}
