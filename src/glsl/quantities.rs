//! The values glint supplies to a program's uniforms, per draw (one mesh):
//! the quantities of docs/conventions.md, "Scene-supplied programs",
//! computed in f64 and handed over as f32.

use glam::{DMat3, DMat4, DVec3, DVec4};
use glint_glsl::{GlslType, Value};

use crate::camera::{Camera, Projection};
use crate::scene::program::{LightArray, LightQuantity, Quantity};
use crate::scene::{Light, LightKind, Material, Mesh};

/// What one draw's quantities are computed from.
pub struct DrawContext<'a> {
    /// The mesh's model matrix (object → world), in f64.
    pub model: DMat4,
    /// World → eye (`gluLookAt`), in f64.
    pub view: DMat4,
    /// Eye → clip (`gluPerspective`), in f64.
    pub projection: DMat4,
    /// The eye in world space.
    pub eye: DVec3,
    pub lights: &'a [Light],
    pub ambient: DVec3,
    pub material: &'a Material,
    /// (width, height) in pixels.
    pub viewport: (u32, u32),
}

/// `gluLookAt` in f64 (the same construction as [`Camera::view_matrix`]).
pub fn view_f64(c: &Camera) -> DMat4 {
    let (p, t, up) = (c.position.as_dvec3(), c.target.as_dvec3(), c.up.as_dvec3());
    let f = (t - p).normalize();
    let r = f.cross(up).normalize();
    let u = r.cross(f);
    DMat4::from_cols(
        DVec4::new(r.x, u.x, -f.x, 0.0),
        DVec4::new(r.y, u.y, -f.y, 0.0),
        DVec4::new(r.z, u.z, -f.z, 0.0),
        DVec4::new(-r.dot(p), -u.dot(p), f.dot(p), 1.0),
    )
}

/// `gluPerspective` in f64 (as [`Camera::projection_matrix`]).
pub fn projection_f64(c: &Camera, aspect: f64) -> DMat4 {
    let (n, fa) = (c.near as f64, c.far as f64);
    let r = 1.0 / (n - fa);
    if let Projection::Orthographic { height } = c.projection {
        // glOrtho(-w/2, w/2, -h/2, h/2, near, far)
        let h = height as f64;
        let w = h * aspect;
        return DMat4::from_cols(
            DVec4::new(2.0 / w, 0.0, 0.0, 0.0),
            DVec4::new(0.0, 2.0 / h, 0.0, 0.0),
            DVec4::new(0.0, 0.0, 2.0 * r, 0.0),
            DVec4::new(0.0, 0.0, (fa + n) * r, 1.0),
        );
    }
    let f = 1.0 / ((c.fov_y as f64).to_radians() * 0.5).tan();
    DMat4::from_cols(
        DVec4::new(f / aspect, 0.0, 0.0, 0.0),
        DVec4::new(0.0, f, 0.0, 0.0),
        DVec4::new(0.0, 0.0, (fa + n) * r, -1.0),
        DVec4::new(0.0, 0.0, 2.0 * fa * n * r, 0.0),
    )
}

impl<'a> DrawContext<'a> {
    /// The context of drawing `mesh` with `material` through `camera` on a
    /// `viewport` film.
    pub fn new(
        mesh: &Mesh,
        material: &'a Material,
        camera: &Camera,
        lights: &'a [Light],
        ambient: glam::Vec3,
        viewport: (u32, u32),
    ) -> Self {
        DrawContext {
            model: mesh.transform.as_dmat4(),
            view: view_f64(camera),
            projection: projection_f64(camera, viewport.0 as f64 / viewport.1 as f64),
            eye: camera.position.as_dvec3(),
            lights,
            ambient: ambient.as_dvec3(),
            material,
            viewport,
        }
    }

    fn light_position(l: &Light) -> Option<DVec3> {
        match &l.kind {
            LightKind::Point { position } | LightKind::Spot { position, .. } => {
                Some(position.as_dvec3())
            }
            LightKind::Area { center, .. } => Some(center.as_dvec3()),
            LightKind::Directional { .. } => None,
        }
    }

    fn light_direction(l: &Light) -> Option<DVec3> {
        match &l.kind {
            LightKind::Directional { direction } => Some(direction.as_dvec3().normalize()),
            _ => None,
        }
    }

    fn light_type(l: &Light) -> i32 {
        match l.kind {
            LightKind::Directional { .. } => 0,
            LightKind::Point { .. } => 1,
            LightKind::Area { .. } => 2,
            LightKind::Spot { .. } => 3,
        }
    }

    /// Light `l`'s per-light quantity `q`.
    fn light(&self, l: &Light, q: LightQuantity) -> Value {
        let v3 = |v: DVec3| Value::Vec(vec![v.x as f32, v.y as f32, v.z as f32]);
        let pos = Self::light_position(l);
        let dir = Self::light_direction(l);
        match q {
            LightQuantity::Position => v3(pos.unwrap_or(DVec3::ZERO)),
            LightQuantity::PositionEye => {
                v3(pos.map_or(DVec3::ZERO, |p| self.view.transform_point3(p)))
            }
            LightQuantity::PositionModel => {
                v3(pos.map_or(DVec3::ZERO, |p| self.model.inverse().transform_point3(p)))
            }
            LightQuantity::Direction => v3(dir.unwrap_or(DVec3::ZERO)),
            LightQuantity::DirectionEye => {
                v3(dir.map_or(DVec3::ZERO, |d| self.view.transform_vector3(d).normalize()))
            }
            LightQuantity::Diffuse => v3(l.diffuse.as_dvec3()),
            LightQuantity::Specular => v3(l.specular.as_dvec3()),
            LightQuantity::Type => Value::Int(Self::light_type(l)),
        }
    }

    /// The value of `q` for a uniform of type `ty`, and a warning when a
    /// light array is shorter than the scene's lights.
    pub fn value(&self, q: Quantity, ty: &GlslType) -> (Value, Option<String>) {
        let m4 = |m: DMat4| {
            Value::Mat(
                m.to_cols_array_2d()
                    .iter()
                    .map(|c| c.iter().map(|&x| x as f32).collect())
                    .collect(),
            )
        };
        let m3 = |m: DMat3| {
            Value::Mat(
                m.to_cols_array_2d()
                    .iter()
                    .map(|c| c.iter().map(|&x| x as f32).collect())
                    .collect(),
            )
        };
        let v3 = |v: DVec3| Value::Vec(vec![v.x as f32, v.y as f32, v.z as f32]);
        let mv = self.view * self.model;
        let mat = self.material;
        let value = match q {
            Quantity::Model => m4(self.model),
            Quantity::View => m4(self.view),
            Quantity::Projection => m4(self.projection),
            Quantity::ModelView => m4(mv),
            Quantity::ModelViewProjection => m4(self.projection * mv),
            Quantity::ViewProjection => m4(self.projection * self.view),
            Quantity::ViewInverse => m4(self.view.inverse()),
            Quantity::NormalMatrix => m3(DMat3::from_mat4(mv).inverse().transpose()),
            Quantity::WorldNormalMatrix => m3(DMat3::from_mat4(self.model).inverse().transpose()),
            Quantity::CameraPosition => v3(self.eye),
            Quantity::CameraPositionModel => v3(self.model.inverse().transform_point3(self.eye)),
            Quantity::Ambient => v3(self.ambient),
            Quantity::NumLights => Value::Int(self.lights.len() as i32),
            Quantity::ViewportSize => {
                Value::Vec(vec![self.viewport.0 as f32, self.viewport.1 as f32])
            }
            Quantity::Light(n, lq) => self.light(&self.lights[n], lq),
            Quantity::Lights(a) => return self.array(a, ty),
            Quantity::MaterialKa => v3(mat.ka.as_dvec3()),
            Quantity::MaterialKd => v3(mat.kd.as_dvec3()),
            Quantity::MaterialKs => v3(mat.ks.as_dvec3()),
            Quantity::MaterialShininess => Value::Float(mat.shininess),
            Quantity::MaterialEmissive => v3(DVec3::ZERO),
        };
        (value, None)
    }

    /// A light array filling the uniform's declared length.
    fn array(&self, a: LightArray, ty: &GlslType) -> (Value, Option<String>) {
        let len = match ty {
            GlslType::Array(_, n) => *n as usize,
            _ => 0,
        };
        let lq = match a {
            LightArray::Positions => LightQuantity::Position,
            LightArray::PositionsEye => LightQuantity::PositionEye,
            LightArray::Directions => LightQuantity::Direction,
            LightArray::DirectionsEye => LightQuantity::DirectionEye,
            LightArray::Diffuse => LightQuantity::Diffuse,
            LightArray::Specular => LightQuantity::Specular,
            LightArray::Types => LightQuantity::Type,
        };
        let items = self
            .lights
            .iter()
            .take(len)
            .map(|l| self.light(l, lq))
            .collect();
        let warning = (self.lights.len() > len).then(|| {
            format!(
                "the scene has {} lights, the uniform array holds {len}: the rest are left out",
                self.lights.len()
            )
        });
        (Value::Array(items), warning)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f64_matrices_agree_with_the_cameras_f32_ones() {
        let cam = Camera {
            position: glam::Vec3::new(1.0, 2.0, 3.0),
            target: glam::Vec3::new(-0.5, 0.2, 0.1),
            fov_y: 50.0,
            near: 0.25,
            far: 40.0,
            ..Camera::default()
        };
        let v = view_f64(&cam).as_mat4();
        assert!(v.abs_diff_eq(cam.view_matrix(), 1e-6));
        let p = projection_f64(&cam, 1.5).as_mat4();
        assert!(p.abs_diff_eq(cam.projection_matrix(1.5), 1e-6));
    }

    #[test]
    fn light_quantities_by_hand() {
        let lights = [
            Light::point(glam::Vec3::new(1.0, 2.0, 3.0), glam::Vec3::splat(0.5)),
            Light::directional(glam::Vec3::new(0.0, 3.0, 4.0), glam::Vec3::ONE),
        ];
        let mat = Material::default();
        let mesh = Mesh::new("m", Default::default(), 0)
            .with_transform(glam::Mat4::from_translation(glam::Vec3::new(1.0, 0.0, 0.0)));
        let cx = DrawContext::new(
            &mesh,
            &mat,
            &Camera::default(),
            &lights,
            glam::Vec3::ZERO,
            (4, 2),
        );
        let vec3 = GlslType::Vector(glint_glsl::ScalarKind::Float, 3);
        let get = |q| cx.value(q, &vec3).0;
        // model space: the translation undone
        assert_eq!(
            get(Quantity::Light(0, LightQuantity::PositionModel)),
            Value::Vec(vec![0.0, 2.0, 3.0])
        );
        // the default camera sits at z = 4 looking down −z: eye = world − (0, 0, 4)
        assert_eq!(
            get(Quantity::Light(0, LightQuantity::PositionEye)),
            Value::Vec(vec![1.0, 2.0, -1.0])
        );
        assert_eq!(
            get(Quantity::Light(1, LightQuantity::Direction)),
            Value::Vec(vec![0.0, 0.6, 0.8])
        );
        assert_eq!(
            get(Quantity::Light(1, LightQuantity::Position)),
            Value::Vec(vec![0.0, 0.0, 0.0])
        );
        let types = GlslType::Array(Box::new(GlslType::Scalar(glint_glsl::ScalarKind::Int)), 1);
        let (v, w) = cx.value(Quantity::Lights(LightArray::Types), &types);
        assert_eq!(v, Value::Array(vec![Value::Int(1)]));
        assert!(w.is_some());
    }
}
