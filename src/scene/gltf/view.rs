//! Cameras and KHR_lights_punctual lights placed by their nodes, and the
//! defaults `load_scene` uses when the model has none.

use glam::{Mat4, Vec3};
use gltf::camera::Projection;
use gltf::khr_lights_punctual::Kind;

use super::Cx;
use super::nodes::Placed;
use crate::camera::{Camera, Projection as CameraProjection};
use crate::error::Result;
use crate::scene::{Light, LightKind};

/// Far distance for a camera without `zfar` (infinite projection): at
/// least `FAR_PER_NEAR`·znear and twice the distance to the far side of the
/// model's bounding sphere.
pub const FAR_PER_NEAR: f32 = 1000.0;

/// Vertical field of view of the framing camera, degrees.
pub const FRAMING_FOV_Y: f32 = 45.0;

/// Direction from the model's centre toward the framing camera: in front
/// (+Z, glTF's "front"), a little right and above.
pub const FRAMING_DIRECTION: Vec3 = Vec3::new(1.0, 1.0, 2.0);

/// Margin of the framing camera: the bounding sphere fills 1/1.1 of the
/// image height.
pub const FRAMING_MARGIN: f32 = 1.1;

/// Intensity of the default light (diffuse = specular).
pub const DEFAULT_LIGHT: f32 = 0.8;

/// The model's bounding sphere: centred on the world-space bounding box,
/// with the radius of the farthest vertex from that centre.
pub(super) fn bounding_sphere<'a>(
    meshes: impl Iterator<Item = (&'a [Vec3], Mat4)> + Clone,
) -> Option<(Vec3, f32)> {
    let world = |it: &mut dyn FnMut(Vec3)| {
        for (positions, m) in meshes.clone() {
            for &p in positions {
                it(m.transform_point3(p));
            }
        }
    };
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    world(&mut |w| {
        lo = lo.min(w);
        hi = hi.max(w);
    });
    if lo.x > hi.x {
        return None;
    }
    let centre = (lo + hi) * 0.5;
    let mut r2 = 0.0f32;
    world(&mut |w| r2 = r2.max(w.distance_squared(centre)));
    Some((centre, r2.sqrt()))
}

/// The first camera reached (perspective or orthographic), placed by its
/// node: eye at the node's origin, looking down its −Z with its +Y up. An
/// orthographic camera's `ymag` (half the view's height) gives
/// ortho_height = 2·ymag, and xmag/ymag its aspect ratio.
pub(super) fn camera(
    cx: &mut Cx,
    doc: &gltf::Document,
    placed: &[Placed],
    sphere: Option<(Vec3, f32)>,
) -> Result<Option<(Camera, Option<f32>)>> {
    let nodes: Vec<_> = doc.nodes().collect();
    let mut found = None;
    for p in placed {
        let Some(cam) = nodes[p.node].camera() else {
            continue;
        };
        let item = format!("cameras[{}]", cam.index());
        if found.is_some() {
            cx.warn(
                &item,
                format!(
                    "ignored: nodes[{}] reaches a second camera; the first is used",
                    p.node
                ),
            );
            continue;
        }
        let position = p.world.transform_point3(Vec3::ZERO);
        let forward = p.world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
        let up = p.world.transform_vector3(Vec3::Y).normalize_or_zero();
        if forward == Vec3::ZERO || up == Vec3::ZERO || forward.cross(up).length() < 1e-6 {
            cx.warn(
                &item,
                format!("ignored: the transform of nodes[{}] is degenerate", p.node),
            );
            continue;
        }
        let lens = match cam.projection() {
            Projection::Perspective(persp) => perspective(cx, &item, &persp, position, sphere)?,
            Projection::Orthographic(ortho) => orthographic(cx, &item, &ortho)?,
        };
        let camera = Camera {
            position,
            target: position + forward,
            up,
            fov_y: lens.fov_y,
            near: lens.near,
            far: lens.far,
            projection: lens.projection,
        };
        found = Some((camera, lens.aspect));
    }
    Ok(found)
}

/// What a glTF camera's projection object gives.
struct GltfLens {
    fov_y: f32,
    near: f32,
    far: f32,
    projection: CameraProjection,
    aspect: Option<f32>,
}

fn perspective(
    cx: &mut Cx,
    item: &str,
    persp: &gltf::camera::Perspective,
    position: Vec3,
    sphere: Option<(Vec3, f32)>,
) -> Result<GltfLens> {
    let yfov = persp.yfov();
    if !(yfov > 0.0 && yfov < std::f32::consts::PI) {
        return Err(cx.err(
            format!("{item}.perspective.yfov"),
            format!("{yfov} rad is not in (0, π)"),
        ));
    }
    let near = persp.znear();
    if !(near > 0.0 && near.is_finite()) {
        return Err(cx.err(
            format!("{item}.perspective.znear"),
            format!("{near} must be greater than 0"),
        ));
    }
    let far = match persp.zfar() {
        Some(f) if f.is_finite() => {
            if f <= near {
                return Err(cx.err(
                    format!("{item}.perspective.zfar"),
                    format!("{f} must be greater than znear {near}"),
                ));
            }
            f
        }
        _ => {
            let reach = sphere.map_or(0.0, |(c, r)| 2.0 * ((c - position).length() + r));
            reach.max(FAR_PER_NEAR * near)
        }
    };
    Ok(GltfLens {
        fov_y: yfov.to_degrees(),
        near,
        far,
        projection: CameraProjection::Perspective,
        aspect: persp.aspect_ratio().filter(|a| *a > 0.0 && a.is_finite()),
    })
}

/// glTF's orthographic camera: `xmag`, `ymag` half the view's width and
/// height, `znear` ≥ 0, `zfar` > `znear`. glint's near plane must be
/// positive (as the ray tracer's nearest hit), so `znear` = 0 becomes
/// 1e-6·zfar, with a warning.
fn orthographic(cx: &mut Cx, item: &str, ortho: &gltf::camera::Orthographic) -> Result<GltfLens> {
    let (xmag, ymag) = (ortho.xmag(), ortho.ymag());
    if !(ymag > 0.0 && ymag.is_finite()) {
        return Err(cx.err(
            format!("{item}.orthographic.ymag"),
            format!("{ymag} must be greater than 0"),
        ));
    }
    let (mut near, far) = (ortho.znear(), ortho.zfar());
    if !(far.is_finite() && far > 0.0 && near.is_finite() && near >= 0.0 && far > near) {
        return Err(cx.err(
            format!("{item}.orthographic.zfar"),
            format!("znear {near} and zfar {far} must satisfy 0 <= znear < zfar"),
        ));
    }
    if near == 0.0 {
        near = 1e-6 * far;
        cx.warn(
            item,
            format!("orthographic.znear 0 is taken as {near} (glint's near plane is positive)"),
        );
    }
    let aspect = (xmag / ymag).abs();
    Ok(GltfLens {
        fov_y: Camera::default().fov_y,
        near,
        far,
        projection: CameraProjection::Orthographic { height: 2.0 * ymag },
        aspect: (aspect > 0.0 && aspect.is_finite()).then_some(aspect),
    })
}

/// KHR_lights_punctual lights placed by their nodes. Intensities:
/// Id = Is = colour·intensity; point and spot lights fall off with the
/// inverse square of the distance (attenuation [0, 0, 1]); a spot light
/// shines down its node's −Z with the extension's cone falloff. A cone
/// angle out of the extension's range is an error naming the light.
pub(super) fn lights(cx: &mut Cx, doc: &gltf::Document, placed: &[Placed]) -> Result<Vec<Light>> {
    let nodes: Vec<_> = doc.nodes().collect();
    let mut out = Vec::new();
    let mut range_warned = false;
    for p in placed {
        let Some(light) = nodes[p.node].light() else {
            continue;
        };
        let item = format!("extensions.KHR_lights_punctual.lights[{}]", light.index());
        let intensity = light.intensity();
        if intensity < 0.0 || intensity.is_nan() {
            cx.warn(&item, format!("intensity {intensity} is negative"));
        }
        let colour = Vec3::from(light.color()) * intensity;
        if light.range().is_some() && !range_warned {
            cx.warn(&item, "a light's range is ignored: lights reach everywhere");
            range_warned = true;
        }
        let position = p.world.transform_point3(Vec3::ZERO);
        let kind = match light.kind() {
            Kind::Directional => {
                let toward = p.world.transform_vector3(Vec3::Z).normalize_or_zero();
                if toward == Vec3::ZERO {
                    cx.warn(
                        &item,
                        format!("ignored: the transform of nodes[{}] is degenerate", p.node),
                    );
                    continue;
                }
                LightKind::Directional { direction: toward }
            }
            Kind::Point => LightKind::Point { position },
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => {
                // KHR_lights_punctual: the spot shines down the node's −Z;
                // 0 ≤ innerConeAngle < outerConeAngle ≤ π/2 (radians).
                let axis = p.world.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
                if axis == Vec3::ZERO {
                    cx.warn(
                        &item,
                        format!("ignored: the transform of nodes[{}] is degenerate", p.node),
                    );
                    continue;
                }
                let (inner, outer) = (inner_cone_angle, outer_cone_angle);
                if !(outer > 0.0 && outer <= std::f32::consts::FRAC_PI_2) {
                    return Err(cx.err(
                        format!("{item}.spot.outerConeAngle"),
                        format!("{outer} rad is not in (0, π/2]"),
                    ));
                }
                if !(0.0..=outer).contains(&inner) {
                    return Err(cx.err(
                        format!("{item}.spot.innerConeAngle"),
                        format!("{inner} rad is not in [0, outerConeAngle = {outer}]"),
                    ));
                }
                LightKind::Spot {
                    position,
                    axis,
                    cos_inner: inner.cos(),
                    cos_outer: outer.cos(),
                }
            }
        };
        let attenuation = match kind {
            LightKind::Directional { .. } => None,
            _ => Some([0.0, 0.0, 1.0]),
        };
        out.push(Light {
            kind,
            diffuse: colour,
            specular: colour,
            attenuation,
        });
    }
    Ok(out)
}

/// A camera that frames the bounding sphere (centre `c`, radius `r`; an
/// empty or point-sized model counts as radius 1): it looks at `c` from
/// direction [`FRAMING_DIRECTION`] at distance `d = 1.1·r / sin(fov/2)`,
/// fov 45°, +Y up, near = (d − r)/2, far = 2(d + r).
pub fn framing_camera(sphere: Option<(Vec3, f32)>) -> Camera {
    let (centre, radius) = match sphere {
        Some((c, r)) if r > 0.0 && r.is_finite() && c.is_finite() => (c, r),
        Some((c, _)) if c.is_finite() => (c, 1.0),
        _ => (Vec3::ZERO, 1.0),
    };
    let distance = FRAMING_MARGIN * radius / (FRAMING_FOV_Y.to_radians() * 0.5).sin();
    Camera {
        position: centre + FRAMING_DIRECTION.normalize() * distance,
        target: centre,
        up: Vec3::Y,
        fov_y: FRAMING_FOV_Y,
        near: 0.5 * (distance - radius),
        far: 2.0 * (distance + radius),
        projection: CameraProjection::Perspective,
    }
}

/// The default light: directional, from over the camera's right shoulder
/// (toward the light = normalize(right + up − 2·forward) in the camera's
/// frame), Id = Is = 0.8.
pub fn default_light(camera: &Camera) -> Light {
    let f = camera.frame();
    Light::directional(f.right + f.up - 2.0 * f.forward, Vec3::splat(DEFAULT_LIGHT))
}
