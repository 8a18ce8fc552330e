//! The fragment stage of a scene's program over a batch of records (the
//! shading pass's stages (a) and (b) in one): varyings interpolated at
//! each record, the program run over the records as lanes, one run per
//! draw present in the batch, `discard`ed records sent further.

use glam::Vec3;
use glint_glsl::host::Lanes;
use glint_glsl::{FragmentBatch, FragmentOutput, Host, Interpolation, LANES, SampleRequest};

use super::{MAX_LAYERS, UserShader};
use crate::camera::FilmMap;
use crate::geometry::Geometry;
use crate::shading::Occluder;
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
struct OccluderHost<'o, O: Occluder> {
    occ: &'o O,
    ng: [Vec3; LANES],
}

impl<O: Occluder> Host for OccluderHost<'_, O> {
    fn sample_texture(&mut self, _req: &SampleRequest<'_>, out: &mut [Lanes; 4]) {
        // sampler2D uniforms cannot be bound (ShaderProgram::check)
        *out = [[0.0; LANES]; 4];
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
    /// discarded.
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
        let comps = self.interpolation.len();
        let mut varyings = vec![[0.0f32; LANES]; comps];
        let mut frag_coord = [[0.0f32; LANES]; 4];
        let mut front_facing = 0u64;
        let mut ng = [Vec3::ZERO; LANES];
        let eye = film.camera().position;
        let pos = &self.vertices.position;
        for l in bits(lanes) {
            let h = &hits[l];
            let t = h.tri as usize;
            let idx = geometry.triangles[t].map(|v| v as usize);
            let smooth = [1.0 - h.b1 - h.b2, h.b1, h.b2];
            // perspective-correct b_k = (s_k / w_k) / Σ s_j / w_j, so s_k ∝ b_k·w_k
            let bw: [f32; 3] = std::array::from_fn(|k| smooth[k] * pos[3][idx[k]]);
            let sum = bw[0] + bw[1] + bw[2];
            let linear = [bw[0] / sum, bw[1] / sum, bw[2] / sum];
            for (c, out) in varyings.iter_mut().enumerate() {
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
            let fc = film.frag_coord(h.at.sx, h.at.sy, h.depth);
            for (i, f) in fc.into_iter().enumerate() {
                frag_coord[i][l] = f;
            }
            let [p0, p1, p2] = geometry.corners(t);
            if (p1 - p0).cross(p2 - p0).dot(eye - p0) > 0.0 {
                front_facing |= 1 << l;
            }
            ng[l] = geometry.face_normals[t];
        }
        let batch = FragmentBatch {
            lanes,
            helpers: 0,
            varyings: &varyings,
            frag_coord: &frag_coord,
            front_facing,
            quads: false,
        };
        let mut out = FragmentOutput::default();
        let mut host = OccluderHost { occ, ng };
        let mut runner = self.program.fragment_runner(&self.draws[d].bound);
        if let Err(e) = runner.run_fragment(&batch, &mut host, &mut out) {
            self.fail(e.to_string());
            return 0;
        }
        let kept = lanes & !out.discarded;
        for l in bits(kept) {
            colours[l] = Vec3::new(out.color[0][l], out.color[1][l], out.color[2][l]);
        }
        lanes & out.discarded
    }
}
