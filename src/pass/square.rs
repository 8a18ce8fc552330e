//! Stage (c) for a square of pixels without AOVs: the ray tracer's packet
//! loop keeps a square's pixel sums as lanes ([`SquareSums`]: colour x, y,
//! z and the triangle of sample 0, one array each), and a batch that
//! [`Batch::push_square`] filled is added to them a lane array at a time
//! ([`ShadingPass::shade_square`]). The same additions in the same order
//! as [`PixelSum`](crate::film::PixelSum)'s, so the same bits; only the
//! layout differs (no normal, albedo or depth sums, nothing read per
//! record through its slot where the slots are the lanes).

use glam::Vec3;

use super::{BATCH, Batch, SQUARE, ShadingPass};
use crate::film::{FilmBand, NO_TRIANGLE};
use crate::shading::{Lanes3, Occluder};

/// The sums of the samples of a square's pixels, by lane (pixel (i, j) of
/// the square is lane j·8 + i): what a [`PixelSum`](crate::film::PixelSum)
/// holds without AOVs.
#[derive(Debug, Clone)]
pub struct SquareSums {
    colour: Lanes3,
    triangle: [u32; BATCH],
    /// Whether the CPU has AVX2 (asked once, not per row written).
    avx2: bool,
}

impl Default for SquareSums {
    fn default() -> Self {
        SquareSums {
            colour: Lanes3::ZERO,
            triangle: [NO_TRIANGLE; BATCH],
            #[cfg(target_arch = "x86_64")]
            avx2: std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(not(target_arch = "x86_64"))]
            avx2: false,
        }
    }
}

impl SquareSums {
    /// No samples yet, in every lane.
    #[inline(always)]
    pub fn clear(&mut self) {
        // In place (a whole new value would be made and copied in).
        let c = &mut self.colour;
        c.x.fill(0.0);
        c.y.fill(0.0);
        c.z.fill(0.0);
        self.triangle.fill(NO_TRIANGLE);
    }

    /// [`FilmBand::write_run`] of lanes `l0 .. l0 + n` (a row of the
    /// square) into pixels `i .. i + n` of `out`, each the sum of `spp`
    /// samples. `out` must hold no AOVs.
    #[inline(always)]
    pub fn write_run(&self, out: &mut FilmBand, i: usize, l0: usize, n: usize, spp: u32) {
        debug_assert!(out.aovs.is_none(), "a square's sums have no AOVs");
        let c = &self.colour;
        let (x, y, z) = (&c.x[l0..l0 + n], &c.y[l0..l0 + n], &c.z[l0..l0 + n]);
        let rgb = &mut out.rgb[i..i + n];
        #[cfg(target_arch = "x86_64")]
        if n == BATCH / SQUARE && self.avx2 {
            let (x, y, z) = (
                x.try_into().unwrap(),
                y.try_into().unwrap(),
                z.try_into().unwrap(),
            );
            let scale = match spp {
                1 => None,
                _ => Some(1.0 / spp as f32),
            };
            // SAFETY: the CPU has AVX2 (`self.avx2`).
            unsafe { write_row_avx2(rgb.try_into().unwrap(), [x, y, z], scale) };
        } else {
            write_row(rgb, [x, y, z], spp);
        }
        #[cfg(not(target_arch = "x86_64"))]
        write_row(rgb, [x, y, z], spp);
        if !out.triangle.is_empty() {
            copy_row(&mut out.triangle[i..i + n], &self.triangle[l0..l0 + n]);
        }
    }
}

/// Pixels `rgb` from the colour lanes `x`, `y`, `z`, each the sum of
/// `spp` samples.
#[inline(always)]
fn write_row(rgb: &mut [Vec3], [x, y, z]: [&[f32]; 3], spp: u32) {
    match spp {
        1 => {
            for (k, p) in rgb.iter_mut().enumerate() {
                *p = Vec3::new(x[k], y[k], z[k]);
            }
        }
        _ => {
            let inv = 1.0 / spp as f32;
            for (k, p) in rgb.iter_mut().enumerate() {
                *p = Vec3::new(x[k], y[k], z[k]) * inv;
            }
        }
    }
}

/// [`write_row`] of a whole row of the square in AVX2: the x, y and z
/// lanes (times `scale`, where given: the same products) interleaved by
/// permutes and blends into three 32-byte stores, where one store per
/// channel and pixel filled the store buffer while the image's new pages
/// came in.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx2")]
unsafe fn write_row_avx2(rgb: &mut [Vec3; 8], [x, y, z]: [&[f32; 8]; 3], scale: Option<f32>) {
    use std::arch::x86_64::*;
    // SAFETY: AVX2 (the caller's promise); unaligned loads and stores of
    // whole arrays: 8 lanes each in, 24 floats out.
    unsafe {
        let (mut x, mut y, mut z) = (
            _mm256_loadu_ps(x.as_ptr()),
            _mm256_loadu_ps(y.as_ptr()),
            _mm256_loadu_ps(z.as_ptr()),
        );
        if let Some(s) = scale {
            let s = _mm256_set1_ps(s);
            (x, y, z) = (
                _mm256_mul_ps(x, s),
                _mm256_mul_ps(y, s),
                _mm256_mul_ps(z, s),
            );
        }
        // Output vector k holds floats 8k .. 8k + 8 of x0 y0 z0 x1 y1 z1 …:
        // float f is channel f % 3 of pixel f / 3.
        let idx = |k: i32| {
            let p = |f: i32| (8 * k + f) / 3;
            _mm256_setr_epi32(p(0), p(1), p(2), p(3), p(4), p(5), p(6), p(7))
        };
        let out = rgb.as_mut_ptr() as *mut f32;
        for k in 0..3 {
            let i = idx(k as i32);
            let (px, py, pz) = (
                _mm256_permutevar8x32_ps(x, i),
                _mm256_permutevar8x32_ps(y, i),
                _mm256_permutevar8x32_ps(z, i),
            );
            // The channel of float f: blend masks by lane.
            let v = match k {
                0 => _mm256_blend_ps::<0b0010_0100>(_mm256_blend_ps::<0b1001_0010>(px, py), pz),
                1 => _mm256_blend_ps::<0b0100_1001>(_mm256_blend_ps::<0b0010_0100>(px, py), pz),
                _ => _mm256_blend_ps::<0b1001_0010>(_mm256_blend_ps::<0b0100_1001>(px, py), pz),
            };
            _mm256_storeu_ps(out.add(8 * k), v);
        }
    }
}

impl ShadingPass<'_> {
    /// True when [`ShadingPass::shade_square`] can take this pass's
    /// batches: no AOVs and no scene program.
    pub fn shades_squares(&self) -> bool {
        !self.aovs && self.program.is_none()
    }

    /// [`ShadingPass::shade`] of a batch that [`Batch::push_square`]
    /// filled (no layers), into `sums` by lane. Needs
    /// [`ShadingPass::shades_squares`].
    #[inline]
    pub fn shade_square<O: Occluder>(&self, batch: &mut Batch, occ: &O, sums: &mut SquareSums) {
        debug_assert!(self.shades_squares() && !batch.layered);
        if self.lanes && (!self.shader.shadows || occ.batches()) {
            // The colours stay in the lanes.
            if self.lanes_eval(batch, occ) {
                let c = batch.lanes.colours();
                film_square(batch, sums, |l| (c.x[l], c.y[l], c.z[l]), self.background);
            } else {
                film_square(batch, sums, |_| (0.0, 0.0, 0.0), self.background);
            }
        } else {
            self.surface_stage(batch);
            self.lighting_stage(batch, occ);
            let c = &batch.colours;
            film_square(batch, sums, |l| (c[l].x, c[l].y, c[l].z), self.background);
        }
        batch.clear();
    }

    /// Stages (a) and (b) for Phong without textures or AOVs, with no
    /// shadows or an occluder that batches them: the surfaces made
    /// straight into the Phong lanes ([`PhongLanes::load_hits`](crate::shading::PhongLanes::load_hits)), eight
    /// records at a time, and the equation over them
    /// ([`Self::lighting_lanes`]'s); the same bits as each record's
    /// [`Shader::surface`](crate::shading::Shader::surface) and colour
    /// alone. The colours stay in the batch's lanes; false when no record
    /// is a hit (nothing was evaluated). Leaves the surfaces unset
    /// (nothing after reads them without AOVs or textures).
    #[inline]
    pub(super) fn lanes_eval<O: Occluder>(&self, batch: &mut Batch, occ: &O) -> bool {
        let n = batch.len();
        let Batch {
            recs, lanes: ls, ..
        } = batch;
        let lanes = recs.hit_mask(n);
        if lanes == 0 {
            return false;
        }
        let sh = &self.shader;
        let key = self.keyed.then_some(|r: usize| self.key(recs, r).key);
        ls.load_hits(sh, recs.hit_lanes(), lanes, key);
        ls.eval(&sh.lighting, lanes, sh.shadows, occ);
        true
    }
}

/// Adds each record of `batch` to its lane of `sums`: `colour(r)` for a
/// hit, `background` for a miss, and sample 0's triangle. A whole square
/// (every slot its own record's lane) goes a lane array at a time.
#[inline(always)]
fn film_square(
    batch: &Batch,
    sums: &mut SquareSums,
    colour: impl Fn(usize) -> (f32, f32, f32),
    background: Vec3,
) {
    let (n, recs) = (batch.len(), &batch.recs);
    let s = &mut sums.colour;
    if batch.whole_square {
        debug_assert!(n == BATCH && (0..BATCH).all(|r| batch.slots[r] == r as u32));
        debug_assert!(recs.index.iter().all(|&k| k == recs.index[0]));
        for r in 0..BATCH {
            let seen = recs.tri[r] != NO_TRIANGLE;
            let (x, y, z) = colour(r);
            s.x[r] += if seen { x } else { background.x };
            s.y[r] += if seen { y } else { background.y };
            s.z[r] += if seen { z } else { background.z };
        }
        // A whole square is one sample index's.
        if recs.index[0] == 0 {
            sums.triangle = recs.tri;
        }
        return;
    }
    for r in 0..n {
        let l = batch.slots[r] as usize;
        let (x, y, z) = match recs.tri[r] != NO_TRIANGLE {
            true => colour(r),
            false => (background.x, background.y, background.z),
        };
        s.x[l] += x;
        s.y[l] += y;
        s.z[l] += z;
        if recs.index[r] == 0 {
            sums.triangle[l] = recs.tri[r];
        }
    }
}

/// `dst` = `src` (the same length); a whole row as one array (a slice
/// copy of unknown length calls memcpy).
#[inline(always)]
fn copy_row(dst: &mut [u32], src: &[u32]) {
    let whole = src.len() == SQUARE;
    if let (Some(d), Some(s), true) = (dst.first_chunk_mut::<SQUARE>(), src.first_chunk(), whole) {
        *d = *s;
    } else {
        dst.copy_from_slice(src);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{FilmSample, SamplePattern};
    use crate::film::{FilmBand, PixelSum};
    use crate::geometry::Geometry;
    use crate::pass::SquareSamples;
    use crate::settings::{AreaSampling, ShadingModel};
    use crate::shading::{Lighting, Needs, NoShadows, SampleKey, Shader, Surface};
    use crate::vis::SampleHit;

    /// A row written by the AVX2 interleave holds what the plain loop
    /// writes, bit for bit, at 1 spp and with the division by spp.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_avx2_row_is_the_plain_row() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let lanes = |c: f32| std::array::from_fn::<f32, 8, _>(|i| c * (i as f32 + 0.37) / 7.0);
        let (x, y, z) = (lanes(1.0), lanes(-2.5), lanes(3.3e-3));
        for spp in [1, 3, 16] {
            let mut plain = [Vec3::NAN; 8];
            write_row(&mut plain, [&x, &y, &z], spp);
            let mut avx2 = [Vec3::NAN; 8];
            let scale = (spp > 1).then(|| 1.0 / spp as f32);
            // SAFETY: checked above.
            unsafe { write_row_avx2(&mut avx2, [&x, &y, &z], scale) };
            let bits = |r: &[Vec3; 8]| r.map(|p| p.to_array().map(f32::to_bits));
            assert_eq!(bits(&avx2), bits(&plain), "spp {spp}");
            assert_eq!(plain[5], Vec3::new(x[5], y[5], z[5]) * scale.unwrap_or(1.0));
        }
    }

    /// A square's pixels shaded by lanes into [`SquareSums`] and written
    /// out are what each record shaded alone, added into a
    /// [`PixelSum`] and written, gives: the same bits, for a whole square
    /// and a part one (5 × 3, at the film's edge), three samples each,
    /// misses among them, for every shading model.
    #[test]
    fn square_sums_are_pixel_sums() {
        let scene = crate::pass::tests::lit_ball(4);
        let g = Geometry::from_scene(&scene);
        let tris = g.triangle_count() as u32;
        let (film, spp) = (scene.camera.film(13, 11), 3);
        let pattern = SamplePattern::new(spp, 7);
        let background = Vec3::new(0.1, 0.2, 0.3);
        for model in ShadingModel::ALL {
            let lighting = Lighting {
                lights: &scene.lights,
                ambient: scene.ambient,
                viewer: scene.camera.viewer(),
                sampling: AreaSampling::Jittered,
                seed: 7,
            };
            let shader = Shader::new(&g, &scene.materials, lighting, model, false);
            let pass = ShadingPass::new(shader.clone(), film, pattern, background, false);
            assert!(pass.shades_squares());
            for (x0, y0, w, h) in [(0, 0, 8, 8), (8, 8, 5, 3)] {
                let (mut want_rgb, mut want_tri) = (vec![Vec3::NAN; 64], vec![7; 64]);
                let (mut rgb, mut tri) = (vec![Vec3::NAN; 64], vec![7; 64]);
                let mut want = vec![PixelSum::EMPTY; 64];
                let (mut sums, mut batch) = (SquareSums::default(), Batch::new());
                sums.clear();
                for k in 0..spp {
                    let (mut sx, mut sy) = ([[0.5; SQUARE]; SQUARE], [[0.5; SQUARE]; SQUARE]);
                    let (mut t, mut b1, mut b2, mut depth) = (
                        [NO_TRIANGLE; BATCH],
                        [0.3; BATCH],
                        [0.2; BATCH],
                        [9.0; BATCH],
                    );
                    for l in 0..BATCH {
                        let (i, j) = ((l % SQUARE) as u32, (l / SQUARE) as u32);
                        if i >= w || j >= h {
                            continue;
                        }
                        let at = film.sample(x0 + i, y0 + j, k, pattern);
                        (sx[j as usize][i as usize], sy[j as usize][i as usize]) = (at.sx, at.sy);
                        if !(l as u32 * 3 + k).is_multiple_of(5) {
                            t[l] = (l as u32 * 7 + k) % tris;
                            (b1[l], b2[l]) = (0.1 + 0.01 * i as f32, 0.2 + 0.02 * k as f32);
                            depth[l] = 2.0 + j as f32;
                        }
                        // The oracle: this record alone.
                        let at = FilmSample {
                            x: x0 + i,
                            y: y0 + j,
                            index: k,
                            sx: at.sx,
                            sy: at.sy,
                        };
                        let sum = &mut want[l];
                        if t[l] == NO_TRIANGLE {
                            sum.add_background(background);
                            continue;
                        }
                        let hit = SampleHit::on(at, t[l], b1[l], b2[l], depth[l]);
                        let mut s = Surface::ZERO;
                        let all = Needs {
                            point: true,
                            normal: true,
                            view: true,
                            terms: true,
                        };
                        shader.surface(&hit, all, &mut s);
                        let key = SampleKey::pixel(film.pixel_number(at.x, at.y), k, spp);
                        let c = shader.colour(&hit, &s, key, &NoShadows);
                        sum.add(k, c, t[l], depth[l], None);
                    }
                    batch.push_square(&SquareSamples {
                        x0,
                        y0,
                        index: k,
                        w,
                        h,
                        sx: &sx,
                        sy: &sy,
                        tri: &t,
                        b1: &b1,
                        b2: &b2,
                        depth: &depth,
                    });
                    pass.shade_square(&mut batch, &NoShadows, &mut sums);
                    assert!(batch.is_empty());
                }
                let mut out = FilmBand {
                    rgb: &mut rgb,
                    triangle: &mut tri,
                    aovs: None,
                };
                let mut oracle = FilmBand {
                    rgb: &mut want_rgb,
                    triangle: &mut want_tri,
                    aovs: None,
                };
                for j in 0..h as usize {
                    sums.write_run(&mut out, j * 8, j * SQUARE, w as usize, spp);
                    for i in 0..w as usize {
                        oracle.write(j * 8 + i, &want[j * SQUARE + i], spp);
                    }
                }
                let bits = |v: &[Vec3]| {
                    v.iter()
                        .map(|c| c.to_array().map(f32::to_bits))
                        .collect::<Vec<_>>()
                };
                assert_eq!(bits(&rgb), bits(&want_rgb), "{model} {w}×{h}");
                assert_eq!(tri, want_tri, "{model} {w}×{h}");
                assert!(tri.contains(&NO_TRIANGLE) && tri.iter().any(|&t| t < tris));
            }
        }
    }
}
