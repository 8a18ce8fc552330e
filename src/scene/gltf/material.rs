//! glTF metallic-roughness materials: every input of textures.md read
//! into [`GltfInputs`], and the material's constant Phong terms (the
//! mapping with every texture and vertex colour at 1, `extras` applied:
//! [`GltfInputs::constant_terms`]). The rule is stated in the module docs
//! of [`super`].

use glam::Vec3;
use gltf::json;
use serde_json::Value;

use super::Cx;
use super::textures::{self, InfoRef};
use crate::error::Result;
use crate::scene::Material;
use crate::scene::material_inputs::{
    AlphaMode, GltfInputs, PhongOverrides, Slot, SpecularInputs, TextureRef,
};

/// Largest shininess the roughness mapping gives (roughness 0).
pub const MAX_SHININESS: f32 = 1000.0;

/// Material extensions that change a material's look and that glint does
/// not implement (one warning each per file).
pub(super) const IGNORED_EXTENSIONS: &[&str] = &[
    "KHR_materials_clearcoat",
    "KHR_materials_transmission",
    "KHR_materials_volume",
    "KHR_materials_sheen",
    "KHR_materials_iridescence",
    "KHR_materials_anisotropy",
    "KHR_materials_dispersion",
    "KHR_materials_diffuse_transmission",
    "KHR_materials_unlit",
    "KHR_materials_pbrSpecularGlossiness",
];

/// Shininess from roughness: alpha = r², s = clamp(2/alpha² − 2, 1, 1000).
pub fn shininess_from_roughness(roughness: f32) -> f32 {
    crate::texture::pbr_to_phong::shininess_from_roughness(roughness)
}

/// The inverse of [`shininess_from_roughness`] inside its range, for the
/// GLB writer's PBR factors: r = (2/(s + 2))^(1/4).
pub fn roughness_from_shininess(shininess: f32) -> f32 {
    (2.0 / (shininess.max(0.0) + 2.0))
        .powf(0.25)
        .clamp(0.0, 1.0)
}

/// `materials[index]` read: its inputs, with every [`TextureRef::texture`]
/// holding the glTF *texture* index (re-pointed at the scene's table once
/// the images are decoded), and its constant Phong terms.
pub(super) fn read(
    cx: &mut Cx,
    doc: &gltf::Document,
    index: usize,
) -> Result<(Material, GltfInputs)> {
    let root = doc.as_json();
    let m = doc
        .materials()
        .nth(index)
        .expect("the caller iterates the materials");
    let item = format!("materials[{index}]");
    let pbr = m.pbr_metallic_roughness();
    let base = pbr.base_color_factor();
    let colour = unit(
        cx,
        &format!("{item}.pbrMetallicRoughness.baseColorFactor"),
        Vec3::new(base[0], base[1], base[2]),
    );
    let mut inputs = GltfInputs {
        base_color_factor: colour.extend(base[3].clamp(0.0, 1.0)),
        metallic_factor: pbr.metallic_factor().clamp(0.0, 1.0),
        roughness_factor: pbr.roughness_factor().clamp(0.0, 1.0),
        emissive_factor: unit(
            cx,
            &format!("{item}.emissiveFactor"),
            Vec3::from(m.emissive_factor()),
        ),
        emissive_strength: emissive_strength(cx, &item, &m)?,
        ior: m.ior().unwrap_or(1.5),
        specular: m.specular().map(|s| SpecularInputs {
            factor: s.specular_factor().clamp(0.0, 1.0),
            texture: None,
            color_factor: Vec3::from(s.specular_color_factor()).max(Vec3::ZERO),
            color_texture: None,
        }),
        alpha_mode: match m.alpha_mode() {
            gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
            gltf::material::AlphaMode::Mask => AlphaMode::Mask {
                cutoff: m.alpha_cutoff().unwrap_or(0.5),
            },
            gltf::material::AlphaMode::Blend => AlphaMode::Blend,
        },
        double_sided: m.double_sided(),
        ..GltfInputs::default()
    };
    if let AlphaMode::Mask { cutoff } = inputs.alpha_mode
        && !(cutoff.is_finite() && cutoff >= 0.0)
    {
        return Err(cx.err(
            format!("{item}.alphaCutoff"),
            format!("must be a finite number of at least 0, found {cutoff}"),
        ));
    }
    if let Some(n) = m.normal_texture() {
        inputs.normal_scale = finite(cx, &format!("{item}.normalTexture.scale"), n.scale())?;
    }
    if let Some(o) = m.occlusion_texture() {
        inputs.occlusion_strength = o.strength().clamp(0.0, 1.0);
    }
    for info in textures::infos(root, index) {
        let r = textures::reference(cx, root, &info)?;
        set_slot(&mut inputs, &info, r);
    }
    if let Some(raw) = m.extras() {
        let extras: Value = serde_json::from_str(raw.get())
            .map_err(|e| cx.err(format!("{item}.extras"), format!("not JSON: {e}")))?;
        inputs.overrides = read_extras(cx, &item, &extras)?;
    }
    let t = inputs.constant_terms();
    let material = Material {
        name: m.name().map_or_else(|| item.clone(), str::to_string),
        ka: t.ka,
        kd: t.kd,
        ks: t.ks,
        shininess: t.shininess,
    };
    Ok((material, inputs))
}

fn set_slot(g: &mut GltfInputs, info: &InfoRef, r: TextureRef) {
    let r = Some(r);
    match info.slot {
        Slot::BaseColor => g.base_color_texture = r,
        Slot::MetallicRoughness => g.metallic_roughness_texture = r,
        Slot::Occlusion => g.occlusion_texture = r,
        Slot::Emissive => g.emissive_texture = r,
        Slot::Normal => g.normal_texture = r,
        Slot::Specular => {
            if let Some(s) = &mut g.specular {
                s.texture = r;
            }
        }
        Slot::SpecularColor => {
            if let Some(s) = &mut g.specular {
                s.color_texture = r;
            }
        }
        Slot::Kd | Slot::Ks => unreachable!("TOML slots"),
    }
}

/// KHR_materials_emissive_strength's `emissiveStrength` (default 1, at least 0).
fn emissive_strength(cx: &Cx, item: &str, m: &gltf::Material) -> Result<f32> {
    let Some(ext) = m.extension_value("KHR_materials_emissive_strength") else {
        return Ok(1.0);
    };
    let at = format!("{item}.extensions.KHR_materials_emissive_strength.emissiveStrength");
    match ext.get("emissiveStrength") {
        None => Ok(1.0),
        Some(v) => match v.as_f64().map(|f| f as f32) {
            Some(s) if s.is_finite() && s >= 0.0 => Ok(s),
            _ => Err(cx.err(
                at,
                format!("expected a finite number of at least 0, found {v}"),
            )),
        },
    }
}

fn finite(cx: &Cx, item: &str, v: f32) -> Result<f32> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(cx.err(item, format!("must be a finite number, found {v}")))
    }
}

/// The material extensions of `materials[index]` that glint ignores.
pub(super) fn ignored_extensions(root: &json::Root, index: usize) -> Vec<&'static str> {
    let Some(ext) = root.materials[index].extensions.as_ref() else {
        return Vec::new();
    };
    IGNORED_EXTENSIONS
        .iter()
        .copied()
        .filter(|name| ext.others.contains_key(*name))
        .collect()
}

/// Clamps a factor to [0, 1], warning when it had to.
fn unit(cx: &mut Cx, item: &str, v: Vec3) -> Vec3 {
    let c = v.clamp(Vec3::ZERO, Vec3::ONE);
    if c != v {
        cx.warn(
            item,
            format!("[{}, {}, {}] is clamped to [0, 1]", v.x, v.y, v.z),
        );
    }
    c
}

/// `extras: {"ka": [r, g, b], "kd": [..], "ks": [..], "shininess": s}`,
/// any subset, each replacing its mapped term (textures included; an
/// extras `kd` without `ka` leaves Ka at the mapping's c·ao, as
/// textures.md reads it). Other keys belong to other tools and are left
/// alone.
fn read_extras(cx: &mut Cx, item: &str, extras: &Value) -> Result<PhongOverrides> {
    let Value::Object(map) = extras else {
        return Ok(PhongOverrides::default());
    };
    let coefficient = |cx: &mut Cx, key: &str| -> Result<Option<Vec3>> {
        let Some(v) = map.get(key) else {
            return Ok(None);
        };
        let at = format!("{item}.extras.{key}");
        let numbers: Option<Vec<f32>> = v
            .as_array()
            .filter(|a| a.len() == 3)
            .and_then(|a| a.iter().map(|x| x.as_f64().map(|f| f as f32)).collect());
        match numbers {
            Some(n) if n.iter().all(|x| x.is_finite()) => {
                let c = Vec3::new(n[0], n[1], n[2]);
                if c.min_element() < 0.0 || c.max_element() > 1.0 {
                    cx.warn(
                        &at,
                        format!("[{}, {}, {}] has a channel outside [0, 1]", c.x, c.y, c.z),
                    );
                }
                Ok(Some(c))
            }
            _ => Err(cx.err(
                at,
                format!("expected an array of 3 finite numbers, found {v}"),
            )),
        }
    };
    let mut o = PhongOverrides {
        ka: coefficient(cx, "ka")?,
        kd: coefficient(cx, "kd")?,
        ks: coefficient(cx, "ks")?,
        shininess: None,
    };
    if let Some(v) = map.get("shininess") {
        match v.as_f64().map(|f| f as f32) {
            Some(s) if s.is_finite() && s > 0.0 => o.shininess = Some(s),
            _ => {
                return Err(cx.err(
                    format!("{item}.extras.shininess"),
                    format!("expected a finite number greater than 0, found {v}"),
                ));
            }
        }
    }
    Ok(o)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roughness_mapping() {
        assert_eq!(shininess_from_roughness(0.0), 1000.0);
        assert_eq!(shininess_from_roughness(1.0), 1.0);
        // r = 0.5: alpha = 0.25, 2/0.0625 - 2 = 30.
        assert_eq!(shininess_from_roughness(0.5), 30.0);
        for s in [1.0f32, 2.0, 30.0, 100.0, 999.0] {
            let back = shininess_from_roughness(roughness_from_shininess(s));
            assert!((back - s).abs() <= s * 1e-4, "{s} -> {back}");
        }
    }
}
