//! Filtered lookups on a [`Texture`]: the two filter modes of
//! `spec/textures.md` ("bilinear mode", "mipmapped mode").
//!
//! - [`Filter::Bilinear`]: level 0 only; bilinear, or NEAREST where the
//!   sampler's `magFilter` says so. Derivatives are ignored.
//! - [`Filter::Mipmapped`]: the level of detail λ from the UV derivatives
//!   by GL's isotropic formula (GL 4.6 §8.14.1, eq. 8.7–8.9 without the
//!   optional approximations): with `(W, H)` the level-0 size,
//!   `ρ = max(|(∂u/∂x·W, ∂v/∂x·H)|, |(∂u/∂y·W, ∂v/∂y·H)|)` and
//!   `λ = log2 ρ`, clamped to `[0, levels − 1]` (no bias, no min/max LOD,
//!   no anisotropy). Then, as GL's `LINEAR_MIPMAP_LINEAR` (§8.14.3):
//!   at `λ ≤ 0` the magnification filter on level 0 (bilinear or NEAREST);
//!   above, `d = floor(λ)`, bilinear on levels `d` and `d + 1`, blended as
//!   `(1 − frac(λ))·τ_d + frac(λ)·τ_{d+1}` (level `d` alone at the last
//!   level). `minFilter` is not consulted (decided: stills are always
//!   trilinear). Without derivatives, λ = 0.
//!
//! Derivatives are of the UV actually sampled: after the texture
//! transform ([`super::TextureTransform::apply_vector`] maps them).

use super::color_space::ColorSpace;
use super::sampler::{Filter, Lookup, MagFilter, Sampler, bilinear_taps, nearest_tap};
use super::storage::Texture;
use glam::{Vec2, Vec4};

/// GL's unclamped level of detail `λ = log2 ρ` for a `width × height`
/// level 0 and the UV derivatives `dx = ∂(u,v)/∂x`, `dy = ∂(u,v)/∂y`
/// (UV units per pixel). `−∞` for zero derivatives, NaN for NaN input.
#[must_use]
pub fn lod_from_derivatives(width: u32, height: u32, dx: Vec2, dy: Vec2) -> f32 {
    let size = Vec2::new(width as f32, height as f32);
    let rho = (dx * size).length().max((dy * size).length());
    rho.log2()
}

impl Texture {
    /// One filtered lookup at `uv` (after the texture transform), with
    /// `duv = Some((∂uv/∂x, ∂uv/∂y))` for the mipmapped mode. Returns
    /// linear RGBA: rgb decoded by `lookup.space`, alpha always linear.
    #[must_use]
    pub fn sample(&self, uv: Vec2, duv: Option<(Vec2, Vec2)>, lookup: &Lookup) -> Vec4 {
        match lookup.filter {
            Filter::Bilinear => self.magnify(uv, lookup.space, lookup.sampler),
            Filter::Mipmapped => {
                let lambda = duv.map_or(0.0, |(dx, dy)| self.lod(dx, dy));
                self.sample_lod(uv, lambda, lookup.space, lookup.sampler)
            }
        }
    }

    /// [`Texture::sample`] over `N` lanes (a 2×2 quad, a SIMD packet):
    /// the same values as `N` scalar calls, lane by lane.
    #[must_use]
    pub fn sample_lanes<const N: usize>(
        &self,
        uvs: &[Vec2; N],
        duvs: Option<&[(Vec2, Vec2); N]>,
        lookup: &Lookup,
    ) -> [Vec4; N] {
        std::array::from_fn(|k| self.sample(uvs[k], duvs.map(|d| d[k]), lookup))
    }

    /// GL's unclamped λ for this texture ([`lod_from_derivatives`]).
    #[must_use]
    pub fn lod(&self, dx: Vec2, dy: Vec2) -> f32 {
        lod_from_derivatives(self.width, self.height, dx, dy)
    }

    /// A mipmapped lookup at a given level of detail `lambda` (clamped to
    /// `[0, levels − 1]`; NaN reads as 0): for a ray tracer that computes
    /// λ itself (ray cones).
    #[must_use]
    pub fn sample_lod(&self, uv: Vec2, lambda: f32, space: ColorSpace, sampler: Sampler) -> Vec4 {
        let top = (self.level_count() - 1) as f32;
        let lambda = if lambda.is_nan() {
            0.0
        } else {
            lambda.clamp(0.0, top)
        };
        if lambda <= 0.0 {
            return self.magnify(uv, space, sampler);
        }
        let d = lambda.floor();
        let f = lambda - d;
        let t1 = self.bilinear_level(uv, d as u32, space, sampler);
        if f == 0.0 || d >= top {
            return t1;
        }
        let t2 = self.bilinear_level(uv, d as u32 + 1, space, sampler);
        t1 * (1.0 - f) + t2 * f
    }

    /// Level 0 under the magnification filter.
    fn magnify(&self, uv: Vec2, space: ColorSpace, sampler: Sampler) -> Vec4 {
        match sampler.mag_filter {
            MagFilter::Linear => self.bilinear_level(uv, 0, space, sampler),
            MagFilter::Nearest => {
                self.fetch(nearest_tap(uv, self.width, self.height, sampler), space)
            }
        }
    }

    /// Bilinear on one level (0 = the stored texels).
    fn bilinear_level(&self, uv: Vec2, level: u32, space: ColorSpace, sampler: Sampler) -> Vec4 {
        if level == 0 {
            let taps = bilinear_taps(uv, self.width, self.height, sampler);
            return combine(&taps.weight, |k| self.fetch(taps.index[k], space));
        }
        let l = &self.mips(space).levels[level as usize - 1];
        let taps = bilinear_taps(uv, l.width, l.height, sampler);
        combine(&taps.weight, |k| l.texels[taps.index[k]])
    }
}

/// `Σ weight[k]·texel(k)` in the order of [`super::BilinearTaps`].
#[inline]
fn combine(weight: &[f32; 4], texel: impl Fn(usize) -> Vec4) -> Vec4 {
    texel(0) * weight[0] + texel(1) * weight[1] + texel(2) * weight[2] + texel(3) * weight[3]
}
