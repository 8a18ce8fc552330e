//! The one shading pass: batches of visibility records in, film samples
//! out, through the one [`Shader`], for both backends.
//!
//! A backend fills a [`Batch`] with [`SampleHit`](crate::vis::SampleHit)s (the ray tracer: a
//! packet's lanes for one sample index, copied in lane array by lane array
//! by [`Batch::push_square`]; the rasterizer: a tile's pixels for one
//! sample index; the batch holds them one array per field, read as lanes
//! by the stages that work in lanes) and calls [`ShadingPass::shade`], which runs three
//! stages over the whole batch, each a loop of its own so that later work
//! can replace one stage:
//!
//! - **(a) surface** ([`Shader::surface`]): position, shading normal,
//!   geometric normal, view direction and the material's Phong terms per
//!   record, as far as the model and the outputs need them
//!   ([`Needs`]). Textures sample here (per-texel terms, normal maps, with
//!   [`BaryDerivatives`](crate::shading::BaryDerivatives) for the LOD). A
//!   GLSL program replaces (a) and (b): its executor runs the fragment
//!   shader over the batch's records as lanes and writes the colours.
//! - **(b) lighting** ([`Shader::colour`]): the illumination equation per
//!   record (flat and Gouraud: their cached colours). Phong evaluates the
//!   batch's records as SIMD lanes
//!   ([`PhongLanes`](crate::shading::PhongLanes), the same bits as one
//!   record alone) when there are no shadows or the occluder
//!   [batches](Occluder::batches) them (the ray tracer's): the queries
//!   toward each light point then go to it together, as one packet
//!   ([`Occluder::occluded_lanes`]). Otherwise (flat and Gouraud, and
//!   shadows answered one at a time: cut-outs, BLEND transmittance,
//!   [`Occluder::transmittance`]) a scalar loop per record, flat and
//!   Gouraud with batched queries replayed ([`Replay`]).
//! - **(c) film**: background for misses, the AOVs' normal and albedo, and
//!   the sum of each pixel's samples ([`PixelSum`]; without AOVs or a
//!   program, a packet's square of them as lanes: [`SquareSums`],
//!   [`ShadingPass::shade_square`]), in the order the
//!   records were pushed, so a pixel's samples add up as 0, 1, 2, … and its
//!   bytes do not depend on how batches fall or which backend made them.
//!   BLEND layers (the ray tracer's, [`Batch::push_layer`]) are
//!   composited here, front to back, a run of one sample's records into
//!   one film sample ([`crate::vis`]).
//!
//! The dispatcher ([`crate::render()`]) makes the pass once per render from
//! the backend's [`Plan`] and gives each backend a [`Job`].

mod batch;
mod job;
mod square;

use glam::Vec3;

use crate::camera::{FilmMap, SamplePattern};
use crate::film::PixelSum;
use crate::glsl::UserShader;
use crate::scene::LightKind;
use crate::settings::{AreaSampling, ShadingModel};
use crate::shading::{Needs, Occluder, Replay, SampleKey, Shader, ShadowQuery, Surface};
pub use batch::{BATCH, Batch, SQUARE, SquareSamples};
pub use job::{Job, Plan};
pub use square::SquareSums;

/// Turns batches of records into film samples ([module docs](self)).
#[derive(Debug, Clone)]
pub struct ShadingPass<'a> {
    shader: Shader<'a>,
    film: FilmMap,
    pattern: SamplePattern,
    background: Vec3,
    aovs: bool,
    needs: Needs,
    program: Option<&'a UserShader>,
    /// Phong without textures or AOVs: stages (a) and (b) in lanes
    /// ([`ShadingPass::lanes_eval`]).
    lanes: bool,
    /// Some light reads the records' sample keys (jittered area points).
    keyed: bool,
}

impl<'a> ShadingPass<'a> {
    /// The pass of `shader` over `film` sampled by `pattern`, with
    /// `background` where nothing is seen and, with `aovs`, the normal and
    /// albedo AOVs summed.
    pub fn new(
        shader: Shader<'a>,
        film: FilmMap,
        pattern: SamplePattern,
        background: Vec3,
        aovs: bool,
    ) -> Self {
        let needs = Needs::of(shader.model, shader.shadows, aovs);
        let lanes = shader.model == ShadingModel::Phong && shader.texturing.is_none() && !aovs;
        let l = &shader.lighting;
        let keyed = l.sampling == AreaSampling::Jittered
            && (l.lights.iter()).any(|x| matches!(x.kind, LightKind::Area { .. }));
        ShadingPass {
            lanes,
            keyed,
            shader,
            film,
            pattern,
            background,
            aovs,
            needs,
            program: None,
        }
    }

    /// The pass with a scene's own program in place of stages (a) and (b)
    /// ([`crate::glsl`]).
    #[must_use]
    pub fn with_program(mut self, program: Option<&'a UserShader>) -> Self {
        self.program = program;
        self
    }

    /// The scene's own program, if it has one.
    pub fn program(&self) -> Option<&'a UserShader> {
        self.program
    }

    /// The shading core.
    pub fn shader(&self) -> &Shader<'a> {
        &self.shader
    }

    /// The camera over the whole film.
    pub fn film(&self) -> &FilmMap {
        &self.film
    }

    /// Where each pixel is sampled.
    pub fn pattern(&self) -> SamplePattern {
        self.pattern
    }

    /// True when the lighting asks the occluder about shadows (the backend
    /// then passes one that casts them).
    pub fn shadows(&self) -> bool {
        self.shader.shadows
    }

    /// Shades every record of `batch` and adds each to `sums[slot]` (the
    /// slot it was pushed with); shadow queries go to `occ`. Empties the
    /// batch.
    #[inline]
    pub fn shade<O: Occluder>(&self, batch: &mut Batch, occ: &O, sums: &mut [PixelSum]) {
        if let Some(program) = self.program {
            let n = batch.len();
            // The executor takes (and may change: discards, continued
            // rays) the records as SampleHits.
            let hits = &mut batch.program_hits;
            hits.clear();
            hits.extend((0..n).map(|r| batch.recs.get(r)));
            program.shade(
                &self.film,
                self.shader.geometry,
                hits,
                &mut batch.colours[..n],
                occ,
            );
            for (r, hit) in hits.iter().enumerate() {
                batch.recs.set(r, hit);
            }
            if self.aovs {
                batch.surfaces[..n].fill(Surface::ZERO);
            }
            self.film_stage(batch, sums);
            batch.clear();
            return;
        }
        if self.lanes && (!self.shader.shadows || occ.batches()) {
            self.lanes_stages(batch, occ);
        } else {
            self.surface_stage(batch);
            self.lighting_stage(batch, occ);
        }
        self.film_stage(batch, sums);
        batch.clear();
    }

    /// Stages (a) and (b) in lanes ([`Self::lanes_eval`]), the colours
    /// copied out of the lanes for stage (c).
    #[inline]
    fn lanes_stages<O: Occluder>(&self, batch: &mut Batch, occ: &O) {
        if self.lanes_eval(batch, occ) {
            let n = batch.len();
            for (r, c) in batch.colours[..n].iter_mut().enumerate() {
                *c = batch.lanes.colour(r);
            }
        }
    }

    /// Stage (a): each hit's surface.
    #[inline]
    fn surface_stage(&self, batch: &mut Batch) {
        let n = batch.len();
        for (r, s) in batch.surfaces[..n].iter_mut().enumerate() {
            if batch.recs.is_hit(r) {
                self.shader.surface(&batch.recs.get(r), self.needs, s);
            }
        }
    }

    /// Stage (b): each hit's colour. With shadows and an occluder that
    /// [batches](Occluder::batches), the batch's shadow queries are
    /// collected first and answered together, one packet per light point
    /// (query index), then each record is shaded with its answers
    /// replayed ([`Replay`]): the same queries, the same answers, the same
    /// colours as asking one at a time.
    #[inline]
    fn lighting_stage<O: Occluder>(&self, batch: &mut Batch, occ: &O) {
        let batched = self.shader.shadows && occ.batches();
        if self.shader.model == ShadingModel::Phong && (batched || !self.shader.shadows) {
            return self.lighting_lanes(batch, occ);
        }
        if batched {
            return self.lighting_batched(batch, occ);
        }
        let n = batch.len();
        let (recs, surfaces) = (&batch.recs, &batch.surfaces[..n]);
        for (r, (s, c)) in surfaces.iter().zip(&mut batch.colours[..n]).enumerate() {
            if recs.is_hit(r) {
                let hit = recs.get(r);
                *c = self.shader.colour(&hit, s, self.key(recs, r), occ);
            }
        }
    }

    /// [`Self::lighting_stage`] for Phong, without shadows or with an
    /// occluder that batches them: the equation over the batch's records
    /// as lanes ([`PhongLanes`](crate::shading::PhongLanes)), each light point's shadow queries
    /// answered together; the same bits as each record alone.
    fn lighting_lanes<O: Occluder>(&self, batch: &mut Batch, occ: &O) {
        let n = batch.len();
        let Batch {
            recs,
            surfaces,
            colours,
            lanes: ls,
            ..
        } = batch;
        let mut lanes = 0u64;
        for (r, s) in surfaces[..n].iter().enumerate() {
            if recs.is_hit(r) {
                lanes |= 1 << r;
                ls.load(r, s, self.key(recs, r));
            }
        }
        ls.eval(&self.shader.lighting, lanes, self.shader.shadows, occ);
        let emission = self.shader.texturing.is_some();
        for (r, (s, c)) in surfaces[..n].iter().zip(&mut colours[..n]).enumerate() {
            if recs.is_hit(r) {
                *c = match emission {
                    true => ls.colour(r) + s.terms.emission,
                    false => ls.colour(r),
                };
            }
        }
    }

    /// [`Self::lighting_stage`] with the shadow queries answered together
    /// (flat and Gouraud).
    fn lighting_batched<O: Occluder>(&self, batch: &mut Batch, occ: &O) {
        let n = batch.len();
        let per = self.shader.shadow_query_count();
        let Batch {
            recs,
            surfaces,
            colours,
            queries,
            answers,
            ..
        } = batch;
        queries.clear();
        queries.resize(per * BATCH, ShadowQuery::NONE);
        let mut lanes = 0u64;
        for (r, s) in surfaces[..n].iter().enumerate() {
            if recs.is_hit(r) {
                lanes |= 1 << r;
                let key = self.key(recs, r);
                self.shader
                    .shadow_queries(&s.point, key, |k, q| queries[k * BATCH + r] = q);
            }
        }
        answers.clear();
        answers.extend(
            queries
                .chunks_exact(BATCH)
                .map(|qs| occ.occluded_all(&qs[..n], lanes)),
        );
        for (r, (s, c)) in surfaces[..n].iter().zip(&mut colours[..n]).enumerate() {
            if !recs.is_hit(r) {
                continue;
            }
            let hit = recs.get(r);
            let replay = Replay::new(answers, r as u32);
            *c = self.shader.colour(&hit, s, self.key(recs, r), &replay);
            debug_assert_eq!(replay.asked(), per, "the shading asked other queries");
        }
    }

    /// Stage (c): each record into its pixel's sum.
    #[inline]
    fn film_stage(&self, batch: &Batch, sums: &mut [PixelSum]) {
        if batch.layered {
            return self.film_composited(batch, sums);
        }
        let (n, recs) = (batch.len(), &batch.recs);
        for i in 0..n {
            let sum = &mut sums[batch.slots[i] as usize];
            if !recs.is_hit(i) {
                sum.add_background(self.background);
                continue;
            }
            // The surfaces are read only for the AOVs (the lanes stages
            // leave them unset).
            let aov = self.aovs.then(|| {
                let s = &batch.surfaces[i];
                (s.point.n, s.terms.kd)
            });
            sum.add(
                recs.index[i],
                batch.colours[i],
                recs.tri[i],
                recs.depth[i],
                aov,
            );
        }
    }

    /// Stage (c) for a batch of BLEND layers: each run of records of one
    /// sample (the same [`SampleHit::at`](crate::vis::SampleHit::at), consecutive, nearest first)
    /// becomes one film sample C = Σ T_i·a_i·c_i, T_i the product of
    /// (1 − a_j) over the layers in front of layer i (the last record's a
    /// is 1; a miss's colour is the background). The sample's triangle,
    /// depth, normal and albedo are its nearest record's.
    fn film_composited(&self, batch: &Batch, sums: &mut [PixelSum]) {
        let n = batch.len();
        let mut i = 0;
        while i < n {
            let (first, slot) = (batch.recs.get(i), batch.slots[i]);
            let (mut c, mut t) = (Vec3::ZERO, 1.0f32);
            let mut j = i;
            while j < n && batch.recs.get(j).at == first.at && batch.slots[j] == slot {
                let colour = match batch.recs.is_hit(j) {
                    true => batch.colours[j],
                    false => self.background,
                };
                let a = batch.alphas[j];
                c += (t * a) * colour;
                t *= 1.0 - a;
                j += 1;
            }
            let sum = &mut sums[slot as usize];
            if first.is_hit() {
                let s = &batch.surfaces[i];
                let aov = self.aovs.then_some((s.point.n, s.terms.kd));
                sum.add(first.at.index, c, first.tri, first.depth, aov);
            } else {
                sum.add_background(c);
            }
            i = j;
        }
    }

    /// The random-number key of record `r`'s sample (its area-light
    /// points): its pixel and sample index, read from the arrays.
    #[inline]
    fn key(&self, recs: &batch::Records, r: usize) -> SampleKey {
        let pixel = self.film.pixel_number(recs.x[r], recs.y[r]);
        SampleKey::pixel(pixel, recs.index[r], self.pattern.spp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Geometry;
    use crate::scene::{Light, Material, Mesh, Scene, primitives};
    use crate::settings::{AreaSampling, ShadingModel};
    use crate::shading::{Lighting, NoShadows, Surface};
    use crate::vis::SampleHit;

    /// Records of pixels (x, y) in 0..4 × 0..4, three samples each; every
    /// fifth sample a miss.
    fn records(tris: u32) -> Vec<(u32, SampleHit)> {
        let film = crate::camera::Camera::default().film(8, 8);
        let pattern = SamplePattern::new(3, 11);
        let mut out = Vec::new();
        for y in 0..4u32 {
            for x in 0..4u32 {
                for k in 0..3u32 {
                    let at = film.sample(x, y, k, pattern);
                    let n = (y * 4 + x) * 3 + k;
                    let hit = if n % 5 == 0 {
                        SampleHit::miss(at)
                    } else {
                        let b1 = 0.1 + 0.05 * k as f32;
                        SampleHit::on(at, (x * 7 + y) % tris, b1, 0.3, 2.0 + x as f32)
                    };
                    out.push((y * 4 + x, hit));
                }
            }
        }
        out
    }

    /// A lit ball: one material with a highlight, a point light and an
    /// area light of `area_points` points (also the square's tests').
    pub(super) fn lit_ball(area_points: u32) -> Scene {
        let mut scene = Scene::default();
        let m = scene.add_material(
            Material::lecture(Vec3::new(0.8, 0.4, 0.2)).with_specular(Vec3::ONE, 20.0),
        );
        scene
            .meshes
            .push(Mesh::new("ball", primitives::icosphere(1.0, 1), m));
        scene.lights = vec![
            Light::point(Vec3::new(2.0, 3.0, 4.0), Vec3::splat(0.6)),
            Light::area(
                Vec3::new(0.0, 3.0, 1.0),
                Vec3::X,
                Vec3::Z,
                area_points,
                Vec3::splat(0.4),
            ),
        ];
        scene.ambient = Vec3::splat(0.1);
        scene
    }

    #[test]
    fn sums_are_the_records_in_order_however_batches_fall() {
        let scene = lit_ball(9);
        let g = Geometry::from_scene(&scene);
        let recs = records(g.triangle_count() as u32);
        let film = scene.camera.film(8, 8);
        let pattern = SamplePattern::new(3, 11);
        let background = Vec3::new(0.1, 0.2, 0.3);
        for model in ShadingModel::ALL {
            let lighting = Lighting {
                lights: &scene.lights,
                ambient: scene.ambient,
                viewer: scene.camera.viewer(),
                sampling: AreaSampling::Jittered,
                seed: 11,
            };
            let shader = Shader::new(&g, &scene.materials, lighting, model, false);
            let pass = ShadingPass::new(shader.clone(), film, pattern, background, true);
            // The oracle: each record shaded on its own, added in order.
            let mut want = vec![PixelSum::EMPTY; 16];
            for (slot, hit) in &recs {
                let sum = &mut want[*slot as usize];
                if !hit.is_hit() {
                    sum.add_background(background);
                    continue;
                }
                let mut s = Surface::ZERO;
                let all = Needs {
                    point: true,
                    normal: true,
                    view: true,
                    terms: true,
                };
                shader.surface(hit, all, &mut s);
                let key = SampleKey::pixel(film.pixel_number(hit.at.x, hit.at.y), hit.at.index, 3);
                let c = shader.colour(hit, &s, key, &NoShadows);
                sum.add(
                    hit.at.index,
                    c,
                    hit.tri,
                    hit.depth,
                    Some((s.point.n, s.terms.kd)),
                );
            }
            for per in [1, 5, BATCH] {
                let mut sums = vec![PixelSum::EMPTY; 16];
                let mut batch = Batch::new();
                for (slot, hit) in &recs {
                    batch.push(*slot, *hit);
                    if batch.len() == per {
                        pass.shade(&mut batch, &NoShadows, &mut sums);
                    }
                }
                pass.shade(&mut batch, &NoShadows, &mut sums);
                assert!(batch.is_empty());
                assert_eq!(sums, want, "{model}, batches of {per}");
            }
        }
    }
}
