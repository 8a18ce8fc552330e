//! The readers of the scene file's sections: `[render]`, `[gallery]`,
//! `[camera]`, each `[[lights]]` entry and each `[materials.NAME]`.

use glam::Vec3;

use super::normalize::normalize_f64;
use super::reader::{Tbl, describe};
use crate::camera::{Camera, Projection};
use crate::error::Result;
use crate::limits::{
    MAX_INTENSITY, MAX_LIGHT_SAMPLES, MAX_PIXELS, MAX_SIDE, MAX_SPP, peak_intensity,
};
use crate::scene::{Light, LightKind, Material, SceneInfo};
use crate::settings::{
    AreaSampling, MAX_EXPOSURE, RenderSettings, SceneRender, ShadingModel, TextureFilter,
};

const RENDER_KEYS: &[&str] = &[
    "area_sampling",
    "texture_filter",
    "width",
    "height",
    "shading",
    "spp",
    "background",
    "shadows",
    "seed",
    "exposure",
];

pub(super) fn read_render(t: &Tbl) -> Result<SceneRender> {
    t.only(RENDER_KEYS)?;
    let mut s = SceneRender {
        width: t.integer("width", 1..MAX_SIDE as i64 + 1)?,
        height: t.integer("height", 1..MAX_SIDE as i64 + 1)?,
        ..SceneRender::default()
    };
    let d = RenderSettings::default();
    let (w, h) = (s.width.unwrap_or(d.width), s.height.unwrap_or(d.height));
    if w as u64 * h as u64 > MAX_PIXELS {
        return Err(t.err(
            "height",
            format!("{w}×{h} is over the limit of {MAX_PIXELS} pixels (2^28)"),
        ));
    }
    if let Some(name) = t.string("shading")? {
        s.shading = Some(
            name.parse::<ShadingModel>()
                .map_err(|e| t.err("shading", e))?,
        );
    }
    s.spp = t.integer("spp", 1..MAX_SPP as i64 + 1)?;
    s.background = t.intensity("background")?;
    s.shadows = t.boolean("shadows")?;
    if let Some(name) = t.string("area_sampling")? {
        s.area_sampling = Some(
            name.parse::<AreaSampling>()
                .map_err(|e| t.err("area_sampling", e))?,
        );
    }
    if let Some(name) = t.string("texture_filter")? {
        s.texture_filter = Some(
            name.parse::<TextureFilter>()
                .map_err(|e| t.err("texture_filter", e))?,
        );
    }
    s.exposure = t.number("exposure")?;
    if let Some(ev) = s.exposure.filter(|ev| ev.abs() > MAX_EXPOSURE) {
        return Err(t.err(
            "exposure",
            format!("{ev} stops is out of range: it must be in -{MAX_EXPOSURE}..={MAX_EXPOSURE}"),
        ));
    }
    if let Some(item) = t.get("seed") {
        match item.as_integer() {
            Some(v) if v >= 0 => s.seed = Some(v as u64),
            _ => {
                return Err(t.err(
                    "seed",
                    format!("expected a non-negative integer, found {}", describe(item)),
                ));
            }
        }
    }
    Ok(s)
}

pub(super) fn read_gallery(t: &Tbl) -> Result<SceneInfo> {
    t.only(&["title", "slide", "caption", "models", "readme"])?;
    let mut models = Vec::new();
    if let Some(item) = t.get("models") {
        let arr = item.as_array().ok_or_else(|| {
            t.err(
                "models",
                format!(
                    "expected an array of shading model names, found {}",
                    describe(item)
                ),
            )
        })?;
        for v in arr.iter() {
            let name = v
                .as_str()
                .ok_or_else(|| t.err("models", "every element must be a shading model name"))?;
            models.push(
                name.parse::<ShadingModel>()
                    .map_err(|e| t.err("models", e))?,
            );
        }
    }
    Ok(SceneInfo {
        title: t.string("title")?.map(str::to_string),
        slide: t.string("slide")?.map(str::to_string),
        caption: t.string("caption")?.map(str::to_string),
        models,
        readme: t.boolean("readme")?.unwrap_or(false),
    })
}

pub(super) fn read_camera(t: &Tbl) -> Result<Camera> {
    t.only(&[
        "position",
        "target",
        "up",
        "fov_y",
        "near",
        "far",
        "projection",
        "ortho_height",
    ])?;
    let d = Camera::default();
    let cam = Camera {
        position: t.position("position")?.unwrap_or(d.position),
        target: t.position("target")?.unwrap_or(d.target),
        up: t.direction("up")?.unwrap_or(d.up),
        fov_y: t.number("fov_y")?.unwrap_or(d.fov_y),
        near: t.number("near")?.unwrap_or(d.near),
        far: t.number("far")?.unwrap_or(d.far),
        projection: read_projection(t)?,
    };
    // In f64: a view direction too long or too short for f32's squares is
    // still a direction.
    let (p, q) = (cam.position.as_dvec3(), cam.target.as_dvec3());
    let Some(view) = normalize_f64((q - p).to_array()) else {
        return Err(t.err(
            "target",
            "equals the camera position: there is no view direction",
        ));
    };
    if (cam.position - cam.target).length_squared() == 0.0 {
        return Err(t.err(
            "target",
            "is too close to the camera position for 32-bit floats to tell them apart",
        ));
    }
    if view.cross(cam.up).length() < 1e-6 {
        return Err(t.err(
            "up",
            "is parallel to the view direction (target - position)",
        ));
    }
    if !(cam.fov_y > 0.0 && cam.fov_y < 180.0) {
        return Err(t.err(
            "fov_y",
            format!(
                "must lie strictly between 0 and 180 degrees, found {}",
                cam.fov_y
            ),
        ));
    }
    if cam.near <= 0.0 {
        return Err(t.err(
            "near",
            format!("must be greater than 0, found {}", cam.near),
        ));
    }
    if cam.near >= cam.far {
        return Err(t.err(
            "far",
            format!(
                "must be greater than near ({}), found {}",
                cam.near, cam.far
            ),
        ));
    }
    Ok(cam)
}

/// `projection` ("perspective", the default, or "orthographic") and
/// `ortho_height`, required with "orthographic" and only then, > 0
/// (scene-format.md, "Added keys"). `fov_y` beside "orthographic" is
/// ignored with a warning.
fn read_projection(t: &Tbl) -> Result<Projection> {
    let height = t.positive("ortho_height")?;
    match t.string("projection")?.unwrap_or("perspective") {
        "perspective" => match height {
            None => Ok(Projection::Perspective),
            Some(_) => Err(t.err(
                "ortho_height",
                "is only for projection = \"orthographic\" (this camera is perspective)",
            )),
        },
        "orthographic" => {
            let height = height.ok_or_else(|| {
                t.err(
                    "projection",
                    "\"orthographic\" needs ortho_height (the view's full height in world units)",
                )
            })?;
            if t.get("fov_y").is_some() {
                t.warn("fov_y", "is ignored: the camera is orthographic");
            }
            Ok(Projection::Orthographic { height })
        }
        other => Err(t.err(
            "projection",
            format!(
                "unknown projection \"{other}\" (expected \"perspective\" or \"orthographic\")"
            ),
        )),
    }
}

// `!(area > …)` is meant: a NaN area fails it too.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub(super) fn read_light(t: &Tbl) -> Result<Light> {
    let Some(kind) = t.string("type")? else {
        return Err(
            t.table_err("a light needs a type: \"directional\", \"point\", \"spot\" or \"area\"")
        );
    };
    let common = ["type", "diffuse", "specular"];
    let kind = match kind {
        "directional" => {
            t.only(&[&common[..], &["direction"]].concat())?;
            let direction = t
                .direction("direction")?
                .ok_or_else(|| t.table_err("a directional light needs a direction"))?;
            LightKind::Directional { direction }
        }
        "point" => {
            t.only(&[&common[..], &["position", "attenuation"]].concat())?;
            let position = t
                .position("position")?
                .ok_or_else(|| t.table_err("a point light needs a position"))?;
            LightKind::Point { position }
        }
        "spot" => {
            t.only(
                &[
                    &common[..],
                    &[
                        "position",
                        "target",
                        "inner_cone_deg",
                        "outer_cone_deg",
                        "attenuation",
                    ],
                ]
                .concat(),
            )?;
            read_spot(t)?
        }
        "area" => {
            t.only(
                &[
                    &common[..],
                    &["center", "edge_u", "edge_v", "samples", "attenuation"],
                ]
                .concat(),
            )?;
            let need = |k: &str| {
                t.position(k)?
                    .ok_or_else(|| t.table_err(format!("an area light needs {k}")))
            };
            let center = need("center")?;
            let edge_u = need("edge_u")?;
            let edge_v = need("edge_v")?;
            // In f64, relative to the edges' lengths: parallel or zero edges
            // have no area, whatever their scale.
            let (u, v) = (edge_u.as_dvec3(), edge_v.as_dvec3());
            let area = u.cross(v).length();
            if !(area > 1e-12 * u.length() * v.length())
                || !edge_u.cross(edge_v).length().is_normal()
            {
                return Err(t.err(
                    "edge_v",
                    "the rectangle has zero area: edge_u and edge_v must be non-zero and not parallel",
                ));
            }
            let samples = t
                .integer("samples", 1..MAX_LIGHT_SAMPLES as i64 + 1)?
                .unwrap_or(16);
            LightKind::Area {
                center,
                edge_u,
                edge_v,
                samples,
            }
        }
        other => {
            return Err(t.err(
                "type",
                format!("unknown light type \"{other}\" (expected \"directional\", \"point\", \"spot\" or \"area\")"),
            ));
        }
    };
    let diffuse = t.intensity("diffuse")?.unwrap_or(Vec3::ONE);
    let specular = t.intensity("specular")?.unwrap_or(diffuse);
    let attenuation = match t.vec3("attenuation")? {
        Some(a) if a.min_element() < 0.0 || a.max_element() <= 0.0 => {
            return Err(t.err(
                "attenuation",
                "must be [constant, linear, quadratic], none negative and not all zero",
            ));
        }
        Some(a) => Some(a.to_array()),
        None => None,
    };
    // The brightest the light gets: its intensity over the constant term.
    let peak = diffuse.abs().max(specular.abs()).max_element();
    let c = attenuation.map(|a| a[0]);
    if peak_intensity(peak, c) > MAX_INTENSITY {
        return Err(t.err(
            "attenuation",
            format!(
                "the constant term {} makes the light {:e} times as bright as its intensity {peak}: over the limit of {MAX_INTENSITY:e} (the image would overflow)",
                c.unwrap_or(1.0),
                1.0 / c.unwrap_or(1.0)
            ),
        ));
    }
    Ok(Light {
        kind,
        diffuse,
        specular,
        attenuation,
    })
}

/// A spot light's geometry (scene-format.md, "Added keys"): `position`,
/// `target` (not equal), `inner_cone_deg` and `outer_cone_deg`, both
/// required, 0 ≤ inner ≤ outer ≤ 90 and outer > 0.
fn read_spot(t: &Tbl) -> Result<LightKind> {
    let need = |k: &str| {
        t.vec3(k)?
            .ok_or_else(|| t.table_err(format!("a spot light needs {k}")))
    };
    let position = need("position")?;
    let target = need("target")?;
    let axis = target - position;
    if !axis.length_squared().is_normal() {
        return Err(t.err(
            "target",
            "equals the spot light's position: the cone has no axis",
        ));
    }
    let angle = |k: &str| {
        t.number(k)?.ok_or_else(|| {
            t.table_err(format!(
                "a spot light needs {k} (degrees, the cone's half-angle)"
            ))
        })
    };
    let inner = angle("inner_cone_deg")?;
    let outer = angle("outer_cone_deg")?;
    if !(outer > 0.0 && outer <= 90.0) {
        return Err(t.err(
            "outer_cone_deg",
            format!("must lie in (0, 90] degrees, found {outer}"),
        ));
    }
    if !(0.0..=outer).contains(&inner) {
        return Err(t.err(
            "inner_cone_deg",
            format!("must lie in [0, outer_cone_deg = {outer}] degrees, found {inner}"),
        ));
    }
    Ok(LightKind::Spot {
        position,
        axis: axis.normalize(),
        cos_inner: inner.to_radians().cos(),
        cos_outer: outer.to_radians().cos(),
    })
}

/// A material's constant terms; the texture keys are
/// [`super::textured::read_textures`]'s.
pub(super) fn read_material(t: &Tbl, name: &str) -> Result<Material> {
    t.only(
        &[
            &["ka", "kd", "ks", "shininess"],
            super::textured::TEXTURE_KEYS,
        ]
        .concat(),
    )?;
    let d = Material::default();
    let kd = t.coefficient("kd")?.unwrap_or(d.kd);
    Ok(Material {
        name: name.to_string(),
        ka: t.coefficient("ka")?.unwrap_or(kd),
        kd,
        ks: t.coefficient("ks")?.unwrap_or(d.ks),
        shininess: t.positive("shininess")?.unwrap_or(d.shininess),
    })
}
