//! The shader backend: a scene's own GLSL program ([`crate::scene::program`])
//! run by both backends through the one shading pass.
//!
//! [`UserShader::new`] compiles the program (glint-glsl: naga front end,
//! glint's batched executor), binds each draw's uniforms (one draw per
//! mesh: its model matrix and material differ, [`quantities`]) and runs the
//! vertex shader once per vertex of the geometry ([`vertex`]): clip-space
//! `gl_Position` and the varyings per vertex, in the geometry's vertex
//! order. The shading pass then hands it its batches of records
//! ([`UserShader::shade`], `fragment.rs`): the varyings interpolated at
//! each record's barycentrics, the fragment shader run over the batch as
//! lanes, its colour the record's.
//!
//! Interpolation (`fragment.rs`): `smooth` takes the record's
//! perspective-correct barycentrics as they are; `noperspective` turns
//! them into screen-space weights with the vertices' own clip w
//! (`s_k = b_k·w_k / Σ b_j·w_j`, the inverse of GL's perspective correction); `flat` takes the provoking vertex,
//! the triangle's last, as GL does. `gl_FragCoord` is the record's
//! ([`crate::camera::FilmMap::frag_coord`]); `gl_FrontFacing` is the
//! world-space winding seen from the eye (`((p1 − p0) × (p2 − p0))·(eye −
//! p0) > 0`), which is GL's window-space winding.
//!
//! `discard`: the record's sample looks further, past the discarded point
//! ([`crate::shading::Occluder::beyond`]: the ray tracer continues the
//! ray; the rasterizer takes the next fragment behind it), and the program
//! runs again on what is found there, up to [`MAX_LAYERS`] times.
//!
//! Derivatives (`dFdx`/`dFdy`/`fwidth`, `Fine`/`Coarse`): a program that
//! takes them runs each record as the GL 2×2 quad of window pixels around
//! it, one real lane and three helpers on the record's triangle plane
//! (`quad.rs`), in both backends alike: the ray tracer's derivatives are
//! the rasterizer's. Other programs run one lane per record, as before.
//!
//! Textures: a `sampler2D` bound to a texture table (`UniformSource::Texture`)
//! is given texture unit k, its order among the program's texture bindings;
//! `texture2D`/`texture` sample level 0 of the scene's decoded image with
//! the texture module's bilinear (GL LINEAR) or NEAREST and the table's
//! wraps, whatever the Lod form (bias, `textureLod`, `textureGrad` read
//! level 0 too); `texelFetch` reads level 0 (0 outside the image, as
//! robust access does) and `textureSize` gives level 0's size; other
//! levels are refused by name.
//!
//! What each backend refuses ([`UserShader::refuse`]): glint's beyond-GL
//! built-ins (`glint_visibility`, `glint_visibility_dir`) need the ray
//! tracer.

mod fragment;
mod quad;
pub mod quantities;
mod vertex;

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use glint_glsl::{Bound, Interpolation, Program, VertexOutputSoa};

use crate::error::{Error, Result};
use crate::geometry::Geometry;
use crate::scene::Scene;
use crate::scene::program::{ShaderProgram, UniformSource};
use crate::settings::Backend;
use crate::texture::{Filter, Lookup, Texture};
use quantities::DrawContext;

/// Most `discard`s one sample may pass through before it is taken as
/// seeing the background.
pub const MAX_LAYERS: usize = 64;

/// One draw: a mesh, its bound uniforms and its triangles in the geometry.
struct Draw {
    bound: Bound,
    /// First triangle (global index) of the mesh.
    first_tri: u32,
}

/// A scene's program, compiled, bound per draw, its vertex stage done.
pub struct UserShader {
    program: Program,
    draws: Vec<Draw>,
    /// Per vertex of the geometry: `gl_Position` and the varyings.
    vertices: VertexOutputSoa,
    /// Per texture unit: the image and how it is read (level 0).
    textures: Vec<(Arc<Texture>, Lookup)>,
    /// The interpolation of each varying component.
    interpolation: Vec<Interpolation>,
    /// Whether the program takes derivatives: each record then runs as a
    /// 2×2 quad of lanes (`quad.rs`).
    quads: bool,
    /// The first run-time error (a loop over budget, a host refusal).
    error: Mutex<Option<String>>,
    failed: AtomicBool,
    /// Warnings of binding (unused names, short light arrays).
    pub warnings: Vec<String>,
}

impl std::fmt::Debug for UserShader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("UserShader")
            .field("draws", &self.draws.len())
            .field("vertices", &self.vertices.len())
            .finish()
    }
}

impl UserShader {
    /// Compiles `spec`, binds every mesh of `scene` (whose world-space
    /// geometry is `geometry`) for a `width` × `height` film and runs the
    /// vertex stage.
    pub fn new(
        spec: &ShaderProgram,
        scene: &Scene,
        geometry: &Geometry,
        width: u32,
        height: u32,
    ) -> Result<UserShader> {
        let program = spec.compile().map_err(Error::Invalid)?;
        let mut warnings = Vec::new();
        spec.check(&program, scene.lights.len())
            .map_err(|p| Error::Invalid(format!("[shader] {}: {}", p.key, p.message)))?;
        let refl = program.reflection();
        let mut textures = Vec::new();
        let mut units = HashMap::new();
        for (name, src) in &spec.uniforms {
            if let UniformSource::Texture(b) = src {
                let Some(t) = scene.textures.get(b.texture) else {
                    return Err(Error::Invalid(format!(
                        "[shader] uniforms.{name}: texture {} is not among the scene's {}",
                        b.texture,
                        scene.textures.len()
                    )));
                };
                let lookup = Lookup {
                    space: b.space,
                    sampler: b.sampler,
                    filter: Filter::Bilinear,
                };
                units.insert(name.clone(), textures.len() as u32);
                textures.push((t.texture.clone(), lookup));
            }
        }
        let mut draws = Vec::with_capacity(scene.meshes.len());
        let mut first_tri = 0u32;
        for mesh in &scene.meshes {
            let material = &scene.materials[mesh.material];
            let cx = DrawContext::new(
                mesh,
                material,
                &scene.camera,
                &scene.lights,
                scene.ambient,
                (width, height),
            );
            let mut values = HashMap::new();
            for u in &refl.uniforms {
                let Some(src) = spec.uniform(&u.name) else {
                    continue;
                };
                let value = match src {
                    UniformSource::Quantity(q) => {
                        let (v, w) = cx.value(*q, &u.ty);
                        if let Some(w) = w.filter(|_| draws.is_empty()) {
                            warnings.push(format!("[shader] uniforms.{}: {w}", u.name));
                        }
                        v
                    }
                    UniformSource::Literal(l) => l.to_value(&u.ty).map_err(|m| {
                        Error::Invalid(format!("[shader] uniforms.{}: {m}", u.name))
                    })?,
                    UniformSource::Texture(_) => glint_glsl::Value::Sampler(units[&u.name]),
                };
                values.insert(u.name.clone(), value);
            }
            let bound = program
                .bind(&values)
                .map_err(|e| Error::Invalid(format!("[shader] {e}")))?;
            draws.push(Draw { bound, first_tri });
            first_tri += mesh.data.triangles.len() as u32;
        }
        debug_assert_eq!(first_tri as usize, geometry.triangle_count());
        let vertices = vertex::run(&program, spec, scene, &draws, geometry.positions.len())?;
        let mut interpolation = vec![Interpolation::Smooth; refl.varying_components];
        for v in &refl.varyings {
            for i in &mut interpolation[v.offset..v.offset + v.ty.components()] {
                *i = v.interpolation;
            }
        }
        let quads = refl.features.derivatives;
        Ok(UserShader {
            program,
            draws,
            vertices,
            textures,
            interpolation,
            quads,
            error: Mutex::new(None),
            failed: AtomicBool::new(false),
            warnings,
        })
    }

    /// Refuses what `backend` cannot run, naming it.
    pub fn refuse(&self, backend: Backend) -> Result<()> {
        let f = &self.program.reflection().features;
        if let (Backend::Raster, Some(b)) = (backend, f.glint_builtins.first()) {
            return Err(Error::Invalid(format!(
                "[shader]: the program calls {}, a glint built-in only the ray tracer \
                 provides: render it with --backend raytrace",
                b.name()
            )));
        }
        Ok(())
    }

    /// Whether the program calls glint's beyond-GL built-ins.
    pub fn uses_builtins(&self) -> bool {
        !self.program.reflection().features.glint_builtins.is_empty()
    }

    /// Every vertex's `gl_Position`, for the rasterizer.
    pub fn clip_positions(&self) -> Vec<glam::Vec4> {
        let p = &self.vertices.position;
        (0..self.vertices.len())
            .map(|v| glam::Vec4::new(p[0][v], p[1][v], p[2][v], p[3][v]))
            .collect()
    }

    /// The program's `gl_Position` of geometry vertex `v`.
    pub fn clip_position(&self, v: usize) -> [f32; 4] {
        std::array::from_fn(|i| self.vertices.position[i][v])
    }

    /// The first run-time error of the fragment stage, if any (the render
    /// then fails as a whole).
    pub fn error(&self) -> Option<String> {
        self.error.lock().ok().and_then(|e| e.clone())
    }

    fn fail(&self, message: String) {
        if let Ok(mut e) = self.error.lock() {
            e.get_or_insert(message);
        }
        self.failed.store(true, Ordering::Relaxed);
    }

    /// The draw that triangle `tri` belongs to.
    #[inline]
    fn draw_of(&self, tri: u32) -> usize {
        self.draws.partition_point(|d| d.first_tri <= tri) - 1
    }
}
