//! A scene's own GLSL program (the `[shader]` table of
//! docs/conventions.md, "Scene-supplied programs"): plain data, the
//! quantity names glint supplies, and the check of the bindings against
//! what the program declares.
//!
//! The loader ([`crate::scene::toml`]) reads the table into a
//! [`ShaderProgram`] and calls [`ShaderProgram::check`] before anything is
//! rendered: every active attribute and uniform must be bound (an error
//! naming it), a quantity or literal must fit the uniform's type, and a
//! binding the program does not read is a warning. The backends
//! ([`crate::glsl`]) compile it again and compute the quantities per draw.

mod literal;
mod quantity;

use glint_glsl::{GlslType, Program, ScalarKind, Source};

use crate::texture::{ColorSpace, Sampler};

pub use literal::Literal;
pub use quantity::{LightArray, LightQuantity, Quantity};

/// A shader stage's file: its path (for messages) and its text.
#[derive(Debug, Clone, PartialEq)]
pub struct ShaderFile {
    /// The path as messages name it.
    pub path: String,
    /// The GLSL source.
    pub text: String,
}

/// Where a vertex attribute's values come from (model space).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AttributeSource {
    /// The mesh's positions (3 components).
    Position,
    /// The mesh's normals, or the area-weighted ones normalized (3).
    Normal,
    /// TEXCOORD_0 (2).
    Uv0,
    /// TEXCOORD_1 (2).
    Uv1,
    /// TANGENT (4).
    Tangent,
    /// COLOR_0, default (1, 1, 1, 1) (4).
    Color,
}

impl AttributeSource {
    /// Every source, with its scene-file name.
    pub const ALL: [(AttributeSource, &'static str); 6] = [
        (AttributeSource::Position, "position"),
        (AttributeSource::Normal, "normal"),
        (AttributeSource::Uv0, "uv0"),
        (AttributeSource::Uv1, "uv1"),
        (AttributeSource::Tangent, "tangent"),
        (AttributeSource::Color, "color"),
    ];

    /// The source called `name` in a scene file.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().find(|(_, n)| *n == name).map(|(s, _)| *s)
    }

    /// Its scene-file name.
    pub fn name(self) -> &'static str {
        Self::ALL.iter().find(|(s, _)| *s == self).unwrap().1
    }

    /// Why `mesh` cannot feed this source, or `None` when it can
    /// (positions, normals and COLOR_0 always can: normals are made from
    /// the faces, COLOR_0 defaults to 1).
    pub fn missing_in(self, mesh: &crate::scene::Mesh) -> Option<String> {
        let n = mesh.data.positions.len();
        match self {
            AttributeSource::Uv0 | AttributeSource::Uv1 => {
                let set = usize::from(self == AttributeSource::Uv1);
                match mesh.data.uvs.get(set) {
                    Some(uv) if uv.len() == n => None,
                    _ => Some(format!("mesh \"{}\" has no TEXCOORD_{set}", mesh.name)),
                }
            }
            AttributeSource::Tangent => match &mesh.data.tangents {
                Some(ts) if ts.len() == n => None,
                _ => Some(format!(
                    "mesh \"{}\" has no tangents (neither TANGENT nor TEXCOORD_0 for MikkTSpace)",
                    mesh.name
                )),
            },
            _ => None,
        }
    }
}

/// What a uniform is bound to.
#[derive(Debug, Clone, PartialEq)]
pub enum UniformSource {
    Quantity(Quantity),
    Literal(Literal),
    /// A `sampler2D`'s texture table `{ texture = "file.png", .. }`.
    Texture(TextureBinding),
}

/// A `sampler2D` uniform's texture: an image of the scene's texture table
/// ([`crate::scene::Scene::textures`]), how its texels are decoded and its
/// sampler (wrap per axis, GL LINEAR or NEAREST, level 0 only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextureBinding {
    /// Index into the scene's textures.
    pub texture: usize,
    /// sRGB decode of rgb (`srgb = true`), else UNORM.
    pub space: ColorSpace,
    /// Wraps and the filter (`mag_filter` stands for both GL filters).
    pub sampler: Sampler,
}

/// A scene's own vertex + fragment program and its bindings.
#[derive(Debug, Clone, PartialEq)]
pub struct ShaderProgram {
    pub vertex: ShaderFile,
    pub fragment: ShaderFile,
    /// Attribute name → source, in file order.
    pub attributes: Vec<(String, AttributeSource)>,
    /// Uniform name → source, in file order.
    pub uniforms: Vec<(String, UniformSource)>,
}

/// A binding problem found by [`ShaderProgram::check`]: the `[shader]`
/// key it concerns (`attributes.aPos`, `uniforms.Ka`, or `vertex` for the
/// program itself) and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct BindingProblem {
    pub key: String,
    pub message: String,
}

impl ShaderProgram {
    /// The vertex attributes the program's bindings read from every mesh
    /// beyond positions and normals (loaded beside the materials' own).
    pub fn attribute_needs(&self) -> crate::scene::AttributeNeeds {
        let mut n = crate::scene::AttributeNeeds::default();
        for (_, src) in &self.attributes {
            match src {
                AttributeSource::Uv0 => n.uv_sets = n.uv_sets.max(1),
                AttributeSource::Uv1 => n.uv_sets = n.uv_sets.max(2),
                AttributeSource::Color => n.colors = true,
                AttributeSource::Tangent => {
                    n.tangents = true;
                    n.uv_sets = n.uv_sets.max(1);
                }
                _ => {}
            }
        }
        n
    }

    /// Compiles both stages (an error is `file:line:col: message`).
    pub fn compile(&self) -> Result<Program, String> {
        let src = |f: &ShaderFile| Source::new(f.path.clone(), f.text.clone());
        Program::compile(src(&self.vertex), src(&self.fragment)).map_err(|e| e.to_string())
    }

    /// The uniform binding named `name`.
    pub fn uniform(&self, name: &str) -> Option<&UniformSource> {
        self.uniforms
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, s)| s)
    }

    /// The first binding whose source some mesh of `meshes` cannot feed:
    /// `(key, why)`, e.g. `("attributes.aUV", "mesh \"floor\" has no TEXCOORD_1")`.
    pub fn first_unfed(&self, meshes: &[crate::scene::Mesh]) -> Option<(String, String)> {
        self.attributes.iter().find_map(|(name, src)| {
            meshes.iter().find_map(|m| src.missing_in(m)).map(|why| {
                (
                    format!("attributes.{name}"),
                    format!("\"{}\": {why}", src.name()),
                )
            })
        })
    }

    /// The attribute binding named `name`.
    pub fn attribute(&self, name: &str) -> Option<AttributeSource> {
        self.attributes
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, s)| *s)
    }

    /// Checks the bindings against `program` (this one, compiled) for a
    /// scene with `lights` lights: `Err` with the first problem, else the
    /// warnings (keys bound to nothing the program reads).
    pub fn check(
        &self,
        program: &Program,
        lights: usize,
    ) -> Result<Vec<BindingProblem>, BindingProblem> {
        let refl = program.reflection();
        let problem = |key: String, message: String| BindingProblem { key, message };
        let mut warnings = Vec::new();
        for a in &refl.attributes {
            let key = format!("attributes.{}", a.name);
            match self.attribute(&a.name) {
                None if a.active => {
                    return Err(problem(
                        key,
                        format!(
                            "attribute `{}` ({}) is not bound: add `{} = \"position\"` (or normal, uv0, uv1, tangent, color)",
                            a.name, a.ty, a.name
                        ),
                    ));
                }
                None => {}
                Some(_) => {
                    let ok = matches!(&a.ty, GlslType::Scalar(ScalarKind::Float))
                        || matches!(&a.ty, GlslType::Vector(ScalarKind::Float, _));
                    if !ok {
                        return Err(problem(
                            key,
                            format!(
                                "attribute `{}` is a {}: only float and vecN attributes are fed",
                                a.name, a.ty
                            ),
                        ));
                    }
                    if !a.active {
                        warnings.push(problem(
                            key,
                            format!(
                                "attribute `{}` is bound but not used by the program",
                                a.name
                            ),
                        ));
                    }
                }
            }
        }
        for (name, _) in &self.attributes {
            if !refl.attributes.iter().any(|a| &a.name == name) {
                warnings.push(problem(
                    format!("attributes.{name}"),
                    format!("the program declares no attribute `{name}`"),
                ));
            }
        }
        for u in &refl.uniforms {
            let key = format!("uniforms.{}", u.name);
            match self.uniform(&u.name) {
                None if u.active => {
                    let give = match u.ty {
                        GlslType::Sampler2D => "give a texture table { texture = \"file.png\" }",
                        _ => "give a quantity name or a literal",
                    };
                    return Err(problem(
                        key,
                        format!("uniform `{}` ({}) is not bound: {give}", u.name, u.ty),
                    ));
                }
                None => {}
                Some(src) => {
                    match src {
                        UniformSource::Quantity(q) => {
                            if !q.fits(&u.ty) {
                                let has = match q.glsl_type() {
                                    Some(t) => t.to_string(),
                                    None => format!("an array of {}", Quantity::element_of(*q)),
                                };
                                return Err(problem(
                                    key,
                                    format!(
                                        "uniform `{}` is a {}, but the quantity is a {has}",
                                        u.name, u.ty
                                    ),
                                ));
                            }
                            if let Quantity::Light(n, _) = q
                                && *n >= lights
                            {
                                return Err(problem(
                                    key,
                                    format!(
                                        "light {n} does not exist: the scene has {lights} lights"
                                    ),
                                ));
                            }
                        }
                        UniformSource::Literal(l) => {
                            l.to_value(&u.ty).map_err(|m| {
                                problem(key.clone(), format!("uniform `{}`: {m}", u.name))
                            })?;
                        }
                        UniformSource::Texture(_) => {
                            if u.ty != GlslType::Sampler2D {
                                return Err(problem(
                                    key,
                                    format!(
                                        "uniform `{}` is a {}: a texture table binds only a sampler2D",
                                        u.name, u.ty
                                    ),
                                ));
                            }
                        }
                    }
                    if !u.active {
                        warnings.push(problem(
                            key,
                            format!("uniform `{}` is bound but not used by the program", u.name),
                        ));
                    }
                }
            }
        }
        for (name, _) in &self.uniforms {
            if refl.uniform(name).is_none() {
                warnings.push(problem(
                    format!("uniforms.{name}"),
                    format!("the program declares no uniform `{name}`"),
                ));
            }
        }
        Ok(warnings)
    }
}
