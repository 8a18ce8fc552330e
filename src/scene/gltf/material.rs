//! glTF metallic-roughness materials mapped to the lecture's Phong terms
//! (the rule is stated in the module docs of [`super`]), with exact Phong
//! terms from the material's `extras` taking precedence.

use glam::Vec3;
use serde_json::Value;

use super::Cx;
use crate::error::Result;
use crate::scene::Material;

/// Largest shininess the roughness mapping gives (roughness 0).
pub const MAX_SHININESS: f32 = 1000.0;

/// What the materials use that glint ignores, for one warning each per file.
#[derive(Debug, Default)]
pub(super) struct Ignored {
    pub textures: bool,
    pub emission: bool,
    pub transparency: bool,
}

/// Shininess from roughness: alpha = r², s = clamp(2/alpha² − 2, 1, 1000).
pub fn shininess_from_roughness(roughness: f32) -> f32 {
    let alpha = roughness * roughness;
    let s = 2.0 / (alpha * alpha) - 2.0;
    if s.is_nan() {
        return MAX_SHININESS;
    }
    s.clamp(1.0, MAX_SHININESS)
}

/// The inverse of [`shininess_from_roughness`] inside its range, for the
/// GLB writer's PBR factors: r = (2/(s + 2))^(1/4).
pub fn roughness_from_shininess(shininess: f32) -> f32 {
    (2.0 / (shininess.max(0.0) + 2.0))
        .powf(0.25)
        .clamp(0.0, 1.0)
}

/// Maps `materials[index]` to a Phong material.
pub(super) fn phong(cx: &mut Cx, m: &gltf::Material, ignored: &mut Ignored) -> Result<Material> {
    let index = m.index().unwrap_or(0);
    let item = format!("materials[{index}]");
    let pbr = m.pbr_metallic_roughness();
    let base = pbr.base_color_factor();
    let colour = unit(
        cx,
        &format!("{item}.pbrMetallicRoughness.baseColorFactor"),
        Vec3::new(base[0], base[1], base[2]),
    );
    let metallic = pbr.metallic_factor().clamp(0.0, 1.0);
    let roughness = pbr.roughness_factor().clamp(0.0, 1.0);
    let ior = m.ior().unwrap_or(1.5);
    let f0 = if ior >= 1.0 {
        ((ior - 1.0) / (ior + 1.0)).powi(2)
    } else {
        0.04
    };
    let (spec_factor, spec_colour) = match m.specular() {
        Some(s) => (
            s.specular_factor().clamp(0.0, 1.0),
            Vec3::from(s.specular_color_factor()).max(Vec3::ZERO),
        ),
        None => (1.0, Vec3::ONE),
    };
    let dielectric = (f0 * spec_colour).min(Vec3::ONE) * spec_factor;
    let kd = colour * (1.0 - metallic);
    let mut material = Material {
        name: m.name().map_or_else(|| item.clone(), str::to_string),
        ka: kd,
        kd,
        ks: dielectric * (1.0 - metallic) + colour * metallic,
        shininess: shininess_from_roughness(roughness),
    };

    ignored.textures |= pbr.base_color_texture().is_some()
        || pbr.metallic_roughness_texture().is_some()
        || m.normal_texture().is_some()
        || m.occlusion_texture().is_some()
        || m.emissive_texture().is_some();
    ignored.emission |= m.emissive_factor().iter().any(|&e| e > 0.0);
    ignored.transparency |= base[3] < 1.0 || m.alpha_mode() != gltf::material::AlphaMode::Opaque;

    if let Some(raw) = m.extras() {
        let extras: Value = serde_json::from_str(raw.get())
            .map_err(|e| cx.err(format!("{item}.extras"), format!("not JSON: {e}")))?;
        apply_extras(cx, &item, &extras, &mut material)?;
    }
    Ok(material)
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
/// any subset; `ka` defaults to the final `kd` when only `kd` is given (as
/// in the scene format). Other keys belong to other tools and are left alone.
fn apply_extras(cx: &mut Cx, item: &str, extras: &Value, m: &mut Material) -> Result<()> {
    let Value::Object(map) = extras else {
        return Ok(());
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
    let ka = coefficient(cx, "ka")?;
    let kd = coefficient(cx, "kd")?;
    let ks = coefficient(cx, "ks")?;
    if let Some(kd) = kd {
        m.kd = kd;
        m.ka = kd;
    }
    if let Some(ka) = ka {
        m.ka = ka;
    }
    if let Some(ks) = ks {
        m.ks = ks;
    }
    if let Some(v) = map.get("shininess") {
        match v.as_f64().map(|f| f as f32) {
            Some(s) if s.is_finite() && s > 0.0 => m.shininess = s,
            _ => {
                return Err(cx.err(
                    format!("{item}.extras.shininess"),
                    format!("expected a finite number greater than 0, found {v}"),
                ));
            }
        }
    }
    Ok(())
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
