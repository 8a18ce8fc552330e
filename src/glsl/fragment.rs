//! The fragment stage of a scene's program over a batch of records (the
//! shading pass's stages (a) and (b) in one): varyings interpolated at
//! each record, the program run over the records as lanes, one run per
//! draw present in the batch, `discard`ed records sent further.

use std::sync::Arc;

use glam::{Vec2, Vec3};
use glint_glsl::host::{FetchRequest, HostError, Lanes};
use glint_glsl::{
    FragmentBatch, FragmentOutput, Host, Interpolation, LANES, Runner, SampleRequest,
};

use super::{MAX_LAYERS, UserShader, quad};
use crate::camera::FilmMap;
use crate::geometry::Geometry;
use crate::shading::Occluder;
use crate::texture::{Lookup, Texture};
use crate::vis::SampleHit;

/// The lanes of a mask, lowest first.
fn bits(mut m: u64) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (m != 0).then(|| {
            let l = m.trailing_zeros() as usize;
            m &= m - 1;
            l
        })
    })
}

/// glint's built-ins answered by the backend's occluder; shadow rays
/// leave the lane's triangle on the target's side (its geometric normal).
/// Textures are the program's units (`UserShader::textures`), level 0.
struct OccluderHost<'o, O: Occluder> {
    occ: &'o O,
    ng: [Vec3; LANES],
    textures: &'o [(Arc<Texture>, Lookup)],
}

impl<O: Occluder> OccluderHost<'_, O> {
    /// The texture on `unit`; `textureSize`/`texelFetch` of another level
    /// than 0 is refused.
    fn unit(&self, unit: u32, lod: i32) -> Result<&(Arc<Texture>, Lookup), HostError> {
        if lod != 0 {
            return Err(HostError(format!(
                "level {lod}: glint's scene textures have level 0 only"
            )));
        }
        self.textures
            .get(unit as usize)
            .ok_or_else(|| HostError(format!("no texture is bound to unit {unit}")))
    }
}

impl<O: Occluder> Host for OccluderHost<'_, O> {
    fn sample_texture(&mut self, req: &SampleRequest<'_>, out: &mut [Lanes; 4]) {
        // every sampler2D is bound (ShaderProgram::check); level 0 whatever the Lod
        let Some((tex, lookup)) = self.textures.get(req.unit as usize) else {
            *out = [[0.0; LANES], [0.0; LANES], [0.0; LANES], [1.0; LANES]];
            return;
        };
        for l in bits(req.mask) {
            let c = tex.sample(Vec2::new(req.u[l], req.v[l]), None, lookup);
            for (k, ch) in out.iter_mut().enumerate() {
                ch[l] = c[k];
            }
        }
    }

    fn fetch_texel(
        &mut self,
        req: &FetchRequest<'_>,
        out: &mut [Lanes; 4],
    ) -> Result<(), HostError> {
        for l in bits(req.mask) {
            let (tex, lookup) = self.unit(req.unit, req.lod[l])?;
            let (x, y) = (req.x[l], req.y[l]);
            let c = (x >= 0 && y >= 0)
                .then(|| tex.texel(x as u32, y as u32, lookup.space))
                .flatten()
                .unwrap_or(glam::Vec4::ZERO);
            for (k, ch) in out.iter_mut().enumerate() {
                ch[l] = c[k];
            }
        }
        Ok(())
    }

    fn texture_size(&mut self, unit: u32, lod: i32) -> Result<[i32; 2], HostError> {
        let (tex, _) = self.unit(unit, lod)?;
        Ok([tex.width() as i32, tex.height() as i32])
    }

    fn visibility(&mut self, mask: u64, from: [&Lanes; 3], to: [&Lanes; 3], out: &mut Lanes) {
        for l in bits(mask) {
            let p = Vec3::new(from[0][l], from[1][l], from[2][l]);
            let d = Vec3::new(to[0][l], to[1][l], to[2][l]) - p;
            let dist = d.length();
            let blocked = dist > 0.0 && self.occ.occluded(p, self.ng[l], d / dist, dist);
            out[l] = if blocked { 0.0 } else { 1.0 };
        }
    }

    fn visibility_dir(&mut self, mask: u64, from: [&Lanes; 3], dir: [&Lanes; 3], out: &mut Lanes) {
        for l in bits(mask) {
            let p = Vec3::new(from[0][l], from[1][l], from[2][l]);
            let d = Vec3::new(dir[0][l], dir[1][l], dir[2][l]).normalize_or_zero();
            let blocked = d != Vec3::ZERO && self.occ.occluded(p, self.ng[l], d, f32::INFINITY);
            out[l] = if blocked { 0.0 } else { 1.0 };
        }
    }
}

impl UserShader {
    /// Shades the records `hits` (up to [`LANES`]) into `colours`; a
    /// discarded record is replaced by what its sample sees beyond it
    /// (`occ`'s [`Occluder::beyond`]), possibly the background. Misses are
    /// left alone. A run-time error is kept ([`UserShader::error`]) and
    /// leaves black.
    pub fn shade<O: Occluder>(
        &self,
        film: &FilmMap,
        geometry: &Geometry,
        hits: &mut [SampleHit],
        colours: &mut [Vec3],
        occ: &O,
    ) {
        debug_assert!(hits.len() <= LANES);
        let mut pending: u64 = 0;
        for (l, h) in hits.iter().enumerate() {
            if h.is_hit() {
                pending |= 1 << l;
                colours[l] = Vec3::ZERO;
            }
        }
        let mut layers = 0;
        while pending != 0 {
            if self.failed.load(std::sync::atomic::Ordering::Relaxed) {
                return;
            }
            let mut todo = pending;
            let mut discarded = 0u64;
            while todo != 0 {
                let d = self.draw_of(hits[todo.trailing_zeros() as usize].tri);
                let lanes = bits(todo)
                    .filter(|&l| self.draw_of(hits[l].tri) == d)
                    .fold(0u64, |m, l| m | 1 << l);
                todo &= !lanes;
                discarded |= self.run_draw(d, lanes, film, geometry, hits, colours, occ);
            }
            layers += 1;
            pending = 0;
            for l in bits(discarded) {
                hits[l] = if layers >= MAX_LAYERS {
                    SampleHit::miss(hits[l].at)
                } else {
                    occ.beyond(&hits[l])
                };
                if hits[l].is_hit() {
                    pending |= 1 << l;
                }
            }
        }
    }

    /// Runs draw `d`'s fragment shader on `lanes`; returns the lanes that
    /// discarded. A program that takes derivatives runs on quads instead
    /// ([`Self::run_quads`]).
    #[allow(clippy::too_many_arguments)]
    fn run_draw<O: Occluder>(
        &self,
        d: usize,
        lanes: u64,
        film: &FilmMap,
        geometry: &Geometry,
        hits: &[SampleHit],
        colours: &mut [Vec3],
        occ: &O,
    ) -> u64 {
        if self.quads {
            return self.run_quads(d, lanes, film, geometry, hits, colours, occ);
        }
        let mut inp = Inputs::new(self.interpolation.len());
        for l in bits(lanes) {
            let h = &hits[l];
            let smooth = [1.0 - h.b1 - h.b2, h.b1, h.b2];
            let fc = film.frag_coord(h.at.sx, h.at.sy, h.depth);
            self.fill(&mut inp, l, h.tri as usize, smooth, fc, film, geometry);
        }
        let mut runner = self.program.fragment_runner(&self.draws[d].bound);
        let Some(out) = self.run(&mut runner, &inp, lanes, 0, occ) else {
            return 0;
        };
        let kept = lanes & !out.discarded;
        for l in bits(kept) {
            colours[l] = Vec3::new(out.color[0][l], out.color[1][l], out.color[2][l]);
        }
        lanes & out.discarded
    }

    /// [`Self::run_draw`] with each record expanded to its 2×2 quad
    /// ([`super::quad`]): [`quad::RECORDS`] records per run, lanes 4i..4i + 3
    /// the quad of the i-th, helpers dropped.
    #[allow(clippy::too_many_arguments)]
    fn run_quads<O: Occluder>(
        &self,
        d: usize,
        lanes: u64,
        film: &FilmMap,
        geometry: &Geometry,
        hits: &[SampleHit],
        colours: &mut [Vec3],
        occ: &O,
    ) -> u64 {
        let records: Vec<usize> = bits(lanes).collect();
        let pos = &self.vertices.position;
        let mut discarded = 0u64;
        let mut runner = self.program.fragment_runner(&self.draws[d].bound);
        for group in records.chunks(quad::RECORDS) {
            let mut inp = Inputs::new(self.interpolation.len());
            let mut own = [0usize; quad::RECORDS];
            for (i, &r) in group.iter().enumerate() {
                let h = &hits[r];
                let t = h.tri as usize;
                let idx = geometry.triangles[t].map(|v| v as usize);
                let clip = idx.map(|v| std::array::from_fn(|c| pos[c][v] as f64));
                let smooth = [1.0 - h.b1 - h.b2, h.b1, h.b2];
                let fc = film.frag_coord(h.at.sx, h.at.sy, h.depth);
                let (quad, o) = quad::lanes(film, &clip, h, smooth, fc);
                own[i] = 4 * i + o;
                for (j, q) in quad.iter().enumerate() {
                    self.fill(
                        &mut inp,
                        4 * i + j,
                        t,
                        q.smooth,
                        q.frag_coord,
                        film,
                        geometry,
                    );
                }
            }
            let n = 4 * group.len();
            let all = if n == LANES {
                u64::MAX
            } else {
                (1u64 << n) - 1
            };
            let real = own[..group.len()].iter().fold(0u64, |m, &l| m | 1 << l);
            let Some(out) = self.run(&mut runner, &inp, all, all & !real, occ) else {
                return 0;
            };
            for (i, &r) in group.iter().enumerate() {
                let l = own[i];
                if out.discarded >> l & 1 == 1 {
                    discarded |= 1 << r;
                } else {
                    colours[r] = Vec3::new(out.color[0][l], out.color[1][l], out.color[2][l]);
                }
            }
        }
        discarded
    }

    /// Lane `l`'s inputs: triangle `t`'s varyings at the smooth
    /// barycentrics `smooth` (corners 0, 1, 2), `gl_FragCoord` `fc`, its
    /// winding and face normal.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn fill(
        &self,
        inp: &mut Inputs,
        l: usize,
        t: usize,
        smooth: [f32; 3],
        fc: [f32; 4],
        film: &FilmMap,
        geometry: &Geometry,
    ) {
        let pos = &self.vertices.position;
        let idx = geometry.triangles[t].map(|v| v as usize);
        // perspective-correct b_k = (s_k / w_k) / Σ s_j / w_j, so s_k ∝ b_k·w_k
        let bw: [f32; 3] = std::array::from_fn(|k| smooth[k] * pos[3][idx[k]]);
        let sum = bw[0] + bw[1] + bw[2];
        let linear = [bw[0] / sum, bw[1] / sum, bw[2] / sum];
        for (c, out) in inp.varyings.iter_mut().enumerate() {
            let v = &self.vertices.varyings[c];
            out[l] = match self.interpolation[c] {
                Interpolation::Smooth => {
                    smooth[0] * v[idx[0]] + smooth[1] * v[idx[1]] + smooth[2] * v[idx[2]]
                }
                Interpolation::NoPerspective => {
                    linear[0] * v[idx[0]] + linear[1] * v[idx[1]] + linear[2] * v[idx[2]]
                }
                Interpolation::Flat => v[idx[2]],
            };
        }
        for (i, f) in fc.into_iter().enumerate() {
            inp.frag_coord[i][l] = f;
        }
        let [p0, p1, p2] = geometry.corners(t);
        if (p1 - p0).cross(p2 - p0).dot(film.camera().position - p0) > 0.0 {
            inp.front_facing |= 1 << l;
        }
        inp.ng[l] = geometry.face_normals[t];
    }

    /// Runs the fragment shader (`runner`, bound to one draw) on `inp`
    /// over `lanes`, of which `helpers` only give derivatives; `None` after
    /// a run-time error (kept, [`UserShader::error`]).
    fn run<O: Occluder>(
        &self,
        runner: &mut Runner<'_>,
        inp: &Inputs,
        lanes: u64,
        helpers: u64,
        occ: &O,
    ) -> Option<FragmentOutput> {
        let batch = FragmentBatch {
            lanes,
            helpers,
            varyings: &inp.varyings,
            frag_coord: &inp.frag_coord,
            front_facing: inp.front_facing,
            quads: self.quads,
        };
        let mut out = FragmentOutput::default();
        let mut host = OccluderHost {
            occ,
            ng: inp.ng,
            textures: &self.textures,
        };
        if let Err(e) = runner.run_fragment(&batch, &mut host, &mut out) {
            self.fail(e.to_string());
            return None;
        }
        Some(out)
    }
}

/// One run's per-lane inputs.
struct Inputs {
    varyings: Vec<[f32; LANES]>,
    frag_coord: [[f32; LANES]; 4],
    front_facing: u64,
    ng: [Vec3; LANES],
}

impl Inputs {
    fn new(components: usize) -> Self {
        Inputs {
            varyings: vec![[0.0f32; LANES]; components],
            frag_coord: [[0.0f32; LANES]; 4],
            front_facing: 0,
            ng: [Vec3::ZERO; LANES],
        }
    }
}
