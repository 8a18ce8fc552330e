//! A material's terms at a shading point: [`MaterialInputs`] and the
//! constant [`Material`] evaluated per texel, as textures.md says.
//!
//! The shading stage supplies the vertex colour `vc` (COLOR_0
//! interpolated, `Vec4::ONE` where the mesh has none) and a closure
//! `sample(slot, &texture_ref) -> Vec4` that returns the filtered texel of
//! one reference at the point (linear RGBA, decoded in
//! [`Slot::color_space`], the reference's TEXCOORD set through its
//! transform). The closure is called only for the slots the material has.
//!
//! - [`MaterialInputs::terms`] (phong): every slot sampled. glTF:
//!   `c = baseColorFactor.rgb·tex(baseColor).rgb·vc.rgb`,
//!   `a = baseColorFactor.a·tex(baseColor).a·vc.a`, metallic and roughness
//!   from the metallic-roughness texel's b and g, `ao = 1 +
//!   strength·(tex(occlusion).r − 1)`, `E = emissiveFactor·tex(emissive)·
//!   emissive_strength`, F from the IOR and KHR_materials_specular, all
//!   through `texture::pbr_to_phong`; then `extras` replaces Ka, Kd, Ks or
//!   s. TOML: Kd = kd·rgb and Ka = ka·rgb of kd_texture (its alpha the
//!   surface's), Ks = ks·rgb of ks_texture, E = emissive·rgb of
//!   emissive_texture. The normal map's texel is handed back for
//!   `texture::perturb_normal`.
//! - [`MaterialInputs::vertex_terms`] (flat and Gouraud): the untextured
//!   factors (`c = baseColorFactor.rgb·vc.rgb`), no emission (it is added
//!   per pixel, [`MaterialInputs::emission`]), and which texture modulates
//!   the lit sum `AD = Ka·Ia + Σ Kd·Id·max(N·L, 0)` (base colour, or
//!   kd_texture), per term: a Ka or Kd set by `extras` is not modulated.
//!   The pixel is then `E + tex·AD_modulated + AD_rest + S`.
//! - [`MaterialInputs::alpha`]: the surface alpha, per pixel in every
//!   model (1 for a [`MaterialInputs::Constant`] material).

use glam::{Vec3, Vec4};

use super::Material;
use super::material_inputs::{GltfInputs, MaterialInputs, Slot, TextureRef, TomlInputs};
use crate::texture::pbr_to_phong::{
    DEFAULT_F0, f0_from_ior, metallic_roughness, occlusion, specular_reflectance,
};
use crate::texture::{PbrInputs, PhongTerms, pbr_to_phong};

/// The terms at a shading point for the phong model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceTerms {
    /// Ka, Kd, Ks, s, the emission E and the alpha.
    pub phong: PhongTerms,
    /// The normal map's texel rgb (linear) and scale, where the material
    /// has one: the shading normal is
    /// `texture::perturb_normal(N, T, w, rgb, scale)`.
    pub normal: Option<(Vec3, f32)>,
}

/// The terms lit once per vertex (Gouraud) or face (flat).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VertexTerms {
    /// Ka, Kd, Ks and s from the untextured factors; E = 0, alpha 1 (both
    /// are per pixel).
    pub phong: PhongTerms,
    /// The texture that multiplies the lit sum per pixel (GL_MODULATE):
    /// glTF base colour or TOML kd_texture.
    pub modulation: Option<(Slot, TextureRef)>,
    /// Whether `modulation` multiplies the Ka·Ia part (false where `extras`
    /// sets Ka).
    pub modulate_ka: bool,
    /// Whether `modulation` multiplies the Kd part (false where `extras`
    /// sets Kd).
    pub modulate_kd: bool,
}

/// `Vec4::ONE` where `r` is absent, else the sample.
fn texel(
    sample: &mut impl FnMut(Slot, &TextureRef) -> Vec4,
    slot: Slot,
    r: &Option<TextureRef>,
) -> Vec4 {
    r.as_ref().map_or(Vec4::ONE, |r| sample(slot, r))
}

fn constant_terms(m: &Material) -> PhongTerms {
    PhongTerms {
        ka: m.ka,
        kd: m.kd,
        ks: m.ks,
        shininess: m.shininess,
        emission: Vec3::ZERO,
        alpha: 1.0,
    }
}

impl GltfInputs {
    /// F0 of the material's IOR: `((ior − 1)/(ior + 1))²` for ior ≥ 1,
    /// else glTF's default 0.04 (KHR_materials_ior allows 0 and nothing
    /// between 0 and 1).
    pub fn f0(&self) -> f32 {
        if self.ior >= 1.0 {
            f0_from_ior(self.ior)
        } else {
            DEFAULT_F0
        }
    }

    fn phong(&self, vc: Vec4, sample: &mut impl FnMut(Slot, &TextureRef) -> Vec4) -> PhongTerms {
        let base = texel(sample, Slot::BaseColor, &self.base_color_texture);
        let f = self.base_color_factor;
        let c = f.truncate() * base.truncate() * vc.truncate();
        let alpha = f.w * base.w * vc.w;
        let mr = texel(
            sample,
            Slot::MetallicRoughness,
            &self.metallic_roughness_texture,
        );
        let (m, r) = metallic_roughness(self.metallic_factor, self.roughness_factor, mr.truncate());
        let ao = match &self.occlusion_texture {
            Some(t) => occlusion(self.occlusion_strength, sample(Slot::Occlusion, t).x),
            None => 1.0,
        };
        let e = texel(sample, Slot::Emissive, &self.emissive_texture);
        let emission = self.emissive_factor * e.truncate() * self.emissive_strength;
        let f0 = self.f0();
        let specular = match &self.specular {
            Some(s) => specular_reflectance(
                f0,
                s.color_factor,
                texel(sample, Slot::SpecularColor, &s.color_texture).truncate(),
                s.factor,
                texel(sample, Slot::Specular, &s.texture).w,
            ),
            None => Vec3::splat(f0),
        };
        let mut t = pbr_to_phong(&PbrInputs {
            base_color: c,
            alpha,
            metallic: m,
            roughness: r,
            occlusion: ao,
            emission,
            specular,
        });
        let o = &self.overrides;
        t.ka = o.ka.unwrap_or(t.ka);
        t.kd = o.kd.unwrap_or(t.kd);
        t.ks = o.ks.unwrap_or(t.ks);
        t.shininess = o.shininess.unwrap_or(t.shininess);
        t
    }

    /// The constant Phong terms (every texture and vertex colour at 1):
    /// what the loader stores as the material's [`Material`].
    pub fn constant_terms(&self) -> PhongTerms {
        self.phong(Vec4::ONE, &mut |_, _| Vec4::ONE)
    }
}

impl TomlInputs {
    fn phong(
        &self,
        m: &Material,
        sample: &mut impl FnMut(Slot, &TextureRef) -> Vec4,
    ) -> PhongTerms {
        let kd = texel(sample, Slot::Kd, &self.kd_texture);
        let ks = texel(sample, Slot::Ks, &self.ks_texture);
        let e = texel(sample, Slot::Emissive, &self.emissive_texture);
        PhongTerms {
            ka: m.ka * kd.truncate(),
            kd: m.kd * kd.truncate(),
            ks: m.ks * ks.truncate(),
            shininess: m.shininess,
            emission: self.emissive * e.truncate(),
            alpha: kd.w,
        }
    }
}

impl MaterialInputs {
    /// The phong model's terms at a point (see the module docs).
    pub fn terms(
        &self,
        constant: &Material,
        vc: Vec4,
        mut sample: impl FnMut(Slot, &TextureRef) -> Vec4,
    ) -> SurfaceTerms {
        match self {
            MaterialInputs::Constant => SurfaceTerms {
                phong: constant_terms(constant),
                normal: None,
            },
            MaterialInputs::Gltf(g) => SurfaceTerms {
                phong: g.phong(vc, &mut sample),
                normal: g
                    .normal_texture
                    .map(|r| (sample(Slot::Normal, &r).truncate(), g.normal_scale)),
            },
            MaterialInputs::Toml(t) => SurfaceTerms {
                phong: t.phong(constant, &mut sample),
                normal: t
                    .normal_texture
                    .map(|r| (sample(Slot::Normal, &r).truncate(), 1.0)),
            },
        }
    }

    /// The flat and Gouraud terms at a vertex (face) with vertex colour
    /// `vc` (see the module docs).
    pub fn vertex_terms(&self, constant: &Material, vc: Vec4) -> VertexTerms {
        let untextured = VertexTerms {
            phong: constant_terms(constant),
            modulation: None,
            modulate_ka: false,
            modulate_kd: false,
        };
        match self {
            MaterialInputs::Constant => untextured,
            MaterialInputs::Gltf(g) => {
                let mut phong = g.phong(vc, &mut |_, _| Vec4::ONE);
                phong.emission = Vec3::ZERO;
                phong.alpha = 1.0;
                let modulation = self.modulation();
                VertexTerms {
                    phong,
                    modulation,
                    modulate_ka: modulation.is_some() && g.overrides.ka.is_none(),
                    modulate_kd: modulation.is_some() && g.overrides.kd.is_none(),
                }
            }
            MaterialInputs::Toml(_) => {
                let modulation = self.modulation();
                VertexTerms {
                    modulation,
                    modulate_ka: modulation.is_some(),
                    modulate_kd: modulation.is_some(),
                    ..untextured
                }
            }
        }
    }

    /// The texture that multiplies the flat and Gouraud lit sum per pixel
    /// ([`VertexTerms::modulation`]): glTF base colour or TOML kd_texture.
    pub fn modulation(&self) -> Option<(Slot, TextureRef)> {
        match self {
            MaterialInputs::Constant => None,
            MaterialInputs::Gltf(g) => g.base_color_texture.map(|r| (Slot::BaseColor, r)),
            MaterialInputs::Toml(t) => t.kd_texture.map(|r| (Slot::Kd, r)),
        }
    }

    /// The emission E at a point (per pixel in every model).
    pub fn emission(&self, mut sample: impl FnMut(Slot, &TextureRef) -> Vec4) -> Vec3 {
        match self {
            MaterialInputs::Constant => Vec3::ZERO,
            MaterialInputs::Gltf(g) => {
                g.emissive_factor
                    * texel(&mut sample, Slot::Emissive, &g.emissive_texture).truncate()
                    * g.emissive_strength
            }
            MaterialInputs::Toml(t) => {
                t.emissive * texel(&mut sample, Slot::Emissive, &t.emissive_texture).truncate()
            }
        }
    }

    /// The surface alpha at a point with vertex colour `vc`.
    pub fn alpha(&self, vc: Vec4, mut sample: impl FnMut(Slot, &TextureRef) -> Vec4) -> f32 {
        match self {
            MaterialInputs::Constant => 1.0,
            MaterialInputs::Gltf(g) => {
                g.base_color_factor.w
                    * texel(&mut sample, Slot::BaseColor, &g.base_color_texture).w
                    * vc.w
            }
            MaterialInputs::Toml(t) => texel(&mut sample, Slot::Kd, &t.kd_texture).w,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::material_inputs::{PhongOverrides, SpecularInputs};

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-6
    }

    /// Every slot returns a fixed texel; the test checks each term by hand.
    fn texels(slot: Slot, _: &TextureRef) -> Vec4 {
        match slot {
            Slot::BaseColor => Vec4::new(0.5, 0.25, 1.0, 0.5),
            Slot::MetallicRoughness => Vec4::new(0.0, 0.5, 0.5, 1.0), // g = r, b = m
            Slot::Occlusion => Vec4::new(0.2, 0.0, 0.0, 1.0),
            Slot::Emissive => Vec4::new(1.0, 0.5, 0.0, 1.0),
            Slot::Normal => Vec4::new(0.5, 0.5, 1.0, 1.0),
            Slot::Specular => Vec4::new(0.0, 0.0, 0.0, 0.5),
            Slot::SpecularColor => Vec4::new(1.0, 0.5, 0.25, 1.0),
            Slot::Kd => Vec4::new(0.5, 1.0, 0.25, 0.75),
            Slot::Ks => Vec4::new(0.5, 0.5, 0.5, 1.0),
        }
    }

    fn gltf() -> GltfInputs {
        let r = Some(TextureRef::plain(0));
        GltfInputs {
            base_color_factor: Vec4::new(0.8, 0.8, 0.4, 1.0),
            base_color_texture: r,
            metallic_factor: 1.0,
            roughness_factor: 1.0,
            metallic_roughness_texture: r,
            occlusion_texture: r,
            occlusion_strength: 0.5,
            emissive_factor: Vec3::new(0.2, 0.4, 0.6),
            emissive_strength: 2.0,
            emissive_texture: r,
            normal_texture: r,
            normal_scale: 0.7,
            ior: 1.5,
            specular: Some(SpecularInputs {
                factor: 0.8,
                texture: r,
                color_factor: Vec3::new(1.0, 1.0, 2.0),
                color_texture: r,
            }),
            ..GltfInputs::default()
        }
    }

    #[test]
    fn gltf_terms_per_texel_by_hand() {
        let vc = Vec4::new(1.0, 0.5, 1.0, 0.8);
        let t = MaterialInputs::Gltf(Box::new(gltf())).terms(&Material::default(), vc, texels);
        // c = (0.8, 0.8, 0.4)·(0.5, 0.25, 1)·(1, 0.5, 1) = (0.4, 0.1, 0.4);
        // a = 1·0.5·0.8 = 0.4; m = 1·0.5, r = 1·0.5 → s = 30;
        // ao = 1 + 0.5·(0.2 − 1) = 0.6; E = (0.2, 0.4, 0.6)·(1, 0.5, 0)·2;
        // F = min(0.04·(1, 1, 2)·(1, 0.5, 0.25), 1)·0.8·0.5 = (0.016, 0.008, 0.008).
        let c = Vec3::new(0.4, 0.1, 0.4);
        let f = Vec3::new(0.016, 0.008, 0.008);
        assert!(close(t.phong.kd, c * 0.5));
        assert!(close(t.phong.ks, f * 0.5 + c * 0.5));
        assert!(close(t.phong.ka, c * 0.6));
        assert_eq!(t.phong.shininess, 30.0);
        assert!(close(t.phong.emission, Vec3::new(0.4, 0.4, 0.0)));
        assert!((t.phong.alpha - 0.4).abs() < 1e-6);
        assert_eq!(t.normal, Some((Vec3::new(0.5, 0.5, 1.0), 0.7)));
    }

    #[test]
    fn extras_replace_terms_and_leave_ka_at_c_ao() {
        let mut g = gltf();
        g.overrides = PhongOverrides {
            kd: Some(Vec3::new(0.1, 0.2, 0.3)),
            shininess: Some(7.0),
            ..PhongOverrides::default()
        };
        let inputs = MaterialInputs::Gltf(Box::new(g));
        let t = inputs.terms(&Material::default(), Vec4::ONE, texels);
        assert_eq!(t.phong.kd, Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(t.phong.shininess, 7.0);
        // Ka = c·ao, c = (0.8, 0.8, 0.4)·(0.5, 0.25, 1) = (0.4, 0.2, 0.4), ao = 0.6.
        assert!(close(t.phong.ka, Vec3::new(0.4, 0.2, 0.4) * 0.6));
        let v = inputs.vertex_terms(&Material::default(), Vec4::ONE);
        assert!(v.modulate_ka && !v.modulate_kd);
        assert_eq!(v.phong.kd, Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(v.modulation.map(|m| m.0), Some(Slot::BaseColor));
    }

    #[test]
    fn vertex_terms_use_the_factors_and_the_vertex_colour() {
        let inputs = MaterialInputs::Gltf(Box::new(gltf()));
        let v = inputs.vertex_terms(&Material::default(), Vec4::new(0.5, 1.0, 1.0, 1.0));
        // c = (0.8, 0.8, 0.4)·(0.5, 1, 1); m = 1 → Kd = 0, Ka = c (ao 1).
        assert!(close(v.phong.ka, Vec3::new(0.4, 0.8, 0.4)));
        assert_eq!(v.phong.kd, Vec3::ZERO);
        assert_eq!(v.phong.emission, Vec3::ZERO);
        // E per pixel: (0.2, 0.4, 0.6)·(1, 0.5, 0)·2.
        assert!(close(inputs.emission(texels), Vec3::new(0.4, 0.4, 0.0)));
        assert!((inputs.alpha(Vec4::splat(0.5), texels) - 0.25).abs() < 1e-6);
    }

    #[test]
    fn constant_terms_of_an_untextured_metal_keep_its_colour_in_ka() {
        let g = GltfInputs {
            base_color_factor: Vec4::new(0.9, 0.6, 0.2, 1.0),
            metallic_factor: 1.0,
            roughness_factor: 0.5,
            ..GltfInputs::default()
        };
        let t = g.constant_terms();
        assert_eq!(t.kd, Vec3::ZERO);
        assert_eq!(t.ka, Vec3::new(0.9, 0.6, 0.2));
        assert_eq!(t.ks, Vec3::new(0.9, 0.6, 0.2));
        assert_eq!(t.shininess, 30.0);
    }

    #[test]
    fn toml_terms_multiply_the_constants() {
        let m = Material {
            ka: Vec3::splat(0.5),
            kd: Vec3::new(0.9, 0.8, 0.7),
            ks: Vec3::splat(0.6),
            ..Material::default()
        };
        let t = TomlInputs {
            kd_texture: Some(TextureRef::plain(0)),
            ks_texture: Some(TextureRef::plain(1)),
            normal_texture: Some(TextureRef::plain(2)),
            emissive: Vec3::splat(0.5),
            emissive_texture: Some(TextureRef::plain(3)),
            alpha_cutoff: Some(0.5),
        };
        let inputs = MaterialInputs::Toml(Box::new(t));
        let s = inputs.terms(&m, Vec4::splat(0.1), texels);
        assert!(close(s.phong.kd, Vec3::new(0.45, 0.8, 0.175)));
        assert!(close(s.phong.ka, Vec3::new(0.25, 0.5, 0.125)));
        assert!(close(s.phong.ks, Vec3::splat(0.3)));
        assert!(close(s.phong.emission, Vec3::new(0.5, 0.25, 0.0)));
        assert_eq!(s.phong.alpha, 0.75, "kd_texture's alpha, COLOR_0 ignored");
        assert_eq!(s.normal, Some((Vec3::new(0.5, 0.5, 1.0), 1.0)));
        let v = inputs.vertex_terms(&m, Vec4::ONE);
        assert_eq!((v.phong.kd, v.phong.ks), (m.kd, m.ks));
        assert!(v.modulate_ka && v.modulate_kd);
        let c = MaterialInputs::Constant.terms(&m, Vec4::splat(0.1), |_, _| panic!("no slots"));
        assert_eq!((c.phong.kd, c.phong.alpha, c.normal), (m.kd, 1.0, None));
    }
}
