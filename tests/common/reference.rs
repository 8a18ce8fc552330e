//! An independent f64 reference of the shading contract
//! (docs/conventions.md: camera rays, ray-triangle intersection, the
//! illumination equation), written from its text and sharing no code with
//! the renderer, and small scene builders.

use glam::{DMat3, DVec3, Vec3};
use glint::prelude::*;
use glint::scene::LightKind;

pub fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// A mesh in world space, in f64.
pub struct RefMesh {
    pub positions: Vec<DVec3>,
    pub normals: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
    pub face_normals: Vec<DVec3>,
    pub material: Material,
}

/// World-space f64 copies of every mesh, in the scene's order (so that
/// global triangle ids count through them in order).
pub fn ref_meshes(scene: &Scene) -> Vec<RefMesh> {
    scene
        .meshes
        .iter()
        .map(|m| {
            let model = m.transform.as_dmat4();
            let nm = DMat3::from_mat4(model).inverse().transpose();
            let data = &m.data;
            let normals: Vec<DVec3> = match &data.normals {
                Some(n) => n.iter().map(|&n| (nm * d(n)).normalize()).collect(),
                None => {
                    let mut sum = vec![DVec3::ZERO; data.positions.len()];
                    for &[a, b, c] in &data.triangles {
                        let (pa, pb, pc) = (
                            d(data.positions[a as usize]),
                            d(data.positions[b as usize]),
                            d(data.positions[c as usize]),
                        );
                        let n = (pb - pa).cross(pc - pa);
                        for v in [a, b, c] {
                            sum[v as usize] += n;
                        }
                    }
                    sum.iter().map(|&n| (nm * n).normalize()).collect()
                }
            };
            let face_normals = data
                .triangles
                .iter()
                .map(|&[a, b, c]| {
                    let (pa, pb, pc) = (
                        d(data.positions[a as usize]),
                        d(data.positions[b as usize]),
                        d(data.positions[c as usize]),
                    );
                    (nm * (pb - pa).cross(pc - pa)).normalize()
                })
                .collect();
            RefMesh {
                positions: data
                    .positions
                    .iter()
                    .map(|&p| model.transform_point3(d(p)))
                    .collect(),
                normals,
                triangles: data.triangles.clone(),
                face_normals,
                material: scene.materials[m.material].clone(),
            }
        })
        .collect()
}

/// The eye-space ray of the contract for film position (sx, sy), in world
/// space: (x·tan(fov/2)·aspect, y·tan(fov/2), -1) through the camera frame.
pub fn ref_ray(cam: &Camera, w: u32, h: u32, sx: f64, sy: f64) -> (DVec3, DVec3) {
    let f = (d(cam.target) - d(cam.position)).normalize();
    let r = f.cross(d(cam.up)).normalize();
    let u = r.cross(f);
    let x = 2.0 * sx / w as f64 - 1.0;
    let y = 1.0 - 2.0 * sy / h as f64;
    let t = (cam.fov_y as f64).to_radians() * 0.5;
    let aspect = w as f64 / h as f64;
    let dir = r * (x * t.tan() * aspect) + u * (y * t.tan()) + f;
    (d(cam.position), dir)
}

/// Barycentrics (b1, b2) and t of the ray's crossing of the plane of a
/// triangle (solving o + t·dir = a + b1·(b - a) + b2·(c - a) exactly).
pub fn ref_bary(o: DVec3, dir: DVec3, [a, b, c]: [DVec3; 3]) -> (f64, f64, f64) {
    let e1 = b - a;
    let e2 = c - a;
    let m = DMat3::from_cols(e1, e2, -dir);
    let sol = m.inverse() * (o - a);
    (sol.x, sol.y, sol.z)
}

/// One light's f64 point samples for the contract's area-light definition
/// on an n×n grid (directional: None).
pub enum RefLight {
    Directional(DVec3, DVec3, DVec3),
    Points(Vec<DVec3>, DVec3, DVec3),
}

pub fn ref_lights(scene: &Scene, grid: usize) -> Vec<RefLight> {
    scene
        .lights
        .iter()
        .map(|l| match l.kind {
            LightKind::Directional { direction } => {
                RefLight::Directional(d(direction).normalize(), d(l.diffuse), d(l.specular))
            }
            LightKind::Point { position } => {
                RefLight::Points(vec![d(position)], d(l.diffuse), d(l.specular))
            }
            LightKind::Area {
                center,
                edge_u,
                edge_v,
                ..
            } => {
                let mut pts = Vec::new();
                for i in 0..grid {
                    for j in 0..grid {
                        let u = (j as f64 + 0.5) / grid as f64 - 0.5;
                        let v = (i as f64 + 0.5) / grid as f64 - 0.5;
                        pts.push(d(center) + d(edge_u) * u + d(edge_v) * v);
                    }
                }
                RefLight::Points(pts, d(l.diffuse), d(l.specular))
            }
        })
        .collect()
}

/// The contract's illumination equation in f64.
pub fn ref_phong(
    m: &Material,
    ia: DVec3,
    lights: &[RefLight],
    p: DVec3,
    n: DVec3,
    eye: DVec3,
) -> DVec3 {
    let (ka, kd, ks, s) = (d(m.ka), d(m.kd), d(m.ks), m.shininess as f64);
    let v = (eye - p).normalize();
    let one = |l: DVec3, id: DVec3, is: DVec3| {
        let nl = n.dot(l);
        let mut c = kd * id * nl.max(0.0);
        if nl > 0.0 {
            let r = 2.0 * nl * n - l;
            c += ks * is * r.dot(v).max(0.0).powf(s);
        }
        c
    };
    let mut c = ka * ia;
    for light in lights {
        match light {
            RefLight::Directional(l, id, is) => c += one(*l, *id, *is),
            RefLight::Points(pts, id, is) => {
                let k = pts.len() as f64;
                for &q in pts {
                    c += one((q - p).normalize(), *id / k, *is / k);
                }
            }
        }
    }
    c
}

/// The reference colour of pixel (x, y) given the triangle glint says it
/// shows (global id), for a shading model, at the pixel centre.
#[allow(clippy::too_many_arguments)]
pub fn ref_pixel(
    scene: &Scene,
    meshes: &[RefMesh],
    lights: &[RefLight],
    w: u32,
    h: u32,
    x: u32,
    y: u32,
    global_tri: u32,
    model: ShadingModel,
) -> DVec3 {
    let mut t = global_tri as usize;
    let mesh = meshes
        .iter()
        .find(|m| {
            if t < m.triangles.len() {
                true
            } else {
                t -= m.triangles.len();
                false
            }
        })
        .expect("triangle id within the scene");
    let [a, b, c] = mesh.triangles[t];
    let corners = [
        mesh.positions[a as usize],
        mesh.positions[b as usize],
        mesh.positions[c as usize],
    ];
    let eye = d(scene.camera.position);
    let ia = d(scene.ambient);
    let m = &mesh.material;
    match model {
        ShadingModel::Flat => {
            let centroid = (corners[0] + corners[1] + corners[2]) / 3.0;
            ref_phong(m, ia, lights, centroid, mesh.face_normals[t], eye)
        }
        ShadingModel::Gouraud | ShadingModel::Phong => {
            let (o, dir) = ref_ray(&scene.camera, w, h, x as f64 + 0.5, y as f64 + 0.5);
            let (b1, b2, _) = ref_bary(o, dir, corners);
            let b0 = 1.0 - b1 - b2;
            let ns = [
                mesh.normals[a as usize],
                mesh.normals[b as usize],
                mesh.normals[c as usize],
            ];
            if model == ShadingModel::Gouraud {
                let col: Vec<DVec3> = (0..3)
                    .map(|k| ref_phong(m, ia, lights, corners[k], ns[k], eye))
                    .collect();
                col[0] * b0 + col[1] * b1 + col[2] * b2
            } else {
                let p = corners[0] * b0 + corners[1] * b1 + corners[2] * b2;
                let n = (ns[0] * b0 + ns[1] * b1 + ns[2] * b2).normalize();
                ref_phong(m, ia, lights, p, n, eye)
            }
        }
    }
}

/// Settings of a small test render.
pub fn settings(w: u32, h: u32, model: ShadingModel) -> RenderSettings {
    RenderSettings {
        width: w,
        height: h,
        shading: model,
        ..RenderSettings::default()
    }
}

/// The lecture's orange: Ka = Kd = (1, 0.3, 0).
pub fn orange() -> Material {
    Material::lecture(Vec3::new(1.0, 0.3, 0.0))
}

/// Largest per-channel difference.
pub fn max_diff(a: Vec3, b: DVec3) -> f64 {
    (d(a) - b).abs().max_element()
}
