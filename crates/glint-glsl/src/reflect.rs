//! Reflection and linking: what the program reads and writes, and what it
//! needs from the caller.
//!
//! "Active" means the compiled code reads it (after inlining everything
//! reachable from `main`); declared but unused attributes and uniforms are
//! listed with `active == false` so the caller can warn and need not bind
//! them. Varyings are matched between the stages by name (the rewrite
//! gives both ends the same location) and must agree in type.

use crate::GlintBuiltin;
use crate::compile::Compiled;
use crate::error::ShaderError;
use crate::rewrite::split::Split;
use crate::types::GlslType;
use std::collections::HashMap;

/// A vertex attribute.
#[derive(Clone, Debug, PartialEq)]
pub struct Attribute {
    pub name: String,
    pub ty: GlslType,
    pub location: u32,
    pub active: bool,
}

/// A uniform (loose uniforms of either stage, merged by name).
#[derive(Clone, Debug, PartialEq)]
pub struct Uniform {
    pub name: String,
    pub ty: GlslType,
    /// Read by either stage.
    pub active: bool,
}

/// A uniform block (`uniform Block { … } [instance];`). Its members are
/// bound by name like loose uniforms (they are in
/// [`Reflection::uniforms`]): `member`, or `Block.member` when the block
/// has an instance name, as GL names them. A block that is read needs
/// every member bound.
#[derive(Clone, Debug, PartialEq)]
pub struct UniformBlock {
    /// The block name.
    pub name: String,
    /// The instance name, if any.
    pub instance: Option<String>,
    /// std140 size in bytes.
    pub size: u32,
    pub members: Vec<BlockMember>,
}

/// A member of a [`UniformBlock`].
#[derive(Clone, Debug, PartialEq)]
pub struct BlockMember {
    /// The name it is bound by.
    pub name: String,
    pub ty: GlslType,
    /// std140 byte offset in the block.
    pub offset: u32,
}

/// How a varying is interpolated across a triangle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// `smooth` (the default): perspective-correct.
    Smooth,
    /// `flat`: the provoking vertex's value.
    Flat,
    /// `noperspective`: linear in screen space.
    NoPerspective,
}

/// A vertex output read by the fragment stage.
#[derive(Clone, Debug, PartialEq)]
pub struct Varying {
    pub name: String,
    pub ty: GlslType,
    pub interpolation: Interpolation,
    /// First component in [`crate::VertexOutput::varyings`] and in
    /// [`crate::FragmentBatch::varyings`].
    pub offset: usize,
    /// Whether the fragment shader reads it.
    pub active: bool,
}

/// What the program uses.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Features {
    pub discard: bool,
    /// `dFdx`, `dFdy`, `fwidth` (a batch without quads refuses them).
    pub derivatives: bool,
    pub frag_coord: bool,
    pub front_facing: bool,
    /// Any `texture*()` call.
    pub texture: bool,
    /// glint's beyond-GL built-ins: such a program cannot run in a rasterizer.
    pub glint_builtins: Vec<GlintBuiltin>,
}

/// Everything the caller needs to feed and bind a program.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Reflection {
    pub attributes: Vec<Attribute>,
    pub uniforms: Vec<Uniform>,
    /// `sampler2D` uniforms (also listed in `uniforms`), in unit-table order.
    pub samplers: Vec<String>,
    /// Uniform blocks of either stage (merged by name); their members are
    /// also in `uniforms`.
    pub blocks: Vec<UniformBlock>,
    pub varyings: Vec<Varying>,
    /// Total components of all varyings (the stride of `VertexOutput::varyings`).
    pub varying_components: usize,
    pub features: Features,
}

impl Reflection {
    /// The active attributes.
    pub fn active_attributes(&self) -> impl Iterator<Item = &Attribute> {
        self.attributes.iter().filter(|a| a.active)
    }
    /// Declared attributes the program never reads.
    pub fn inactive_attributes(&self) -> impl Iterator<Item = &Attribute> {
        self.attributes.iter().filter(|a| !a.active)
    }
    pub fn active_uniforms(&self) -> impl Iterator<Item = &Uniform> {
        self.uniforms.iter().filter(|u| u.active)
    }
    /// Declared uniforms the program never reads.
    pub fn inactive_uniforms(&self) -> impl Iterator<Item = &Uniform> {
        self.uniforms.iter().filter(|u| !u.active)
    }
    pub fn uniform(&self, name: &str) -> Option<&Uniform> {
        self.uniforms.iter().find(|u| u.name == name)
    }
}

fn interpolation(b: &naga::Binding) -> Interpolation {
    match b {
        naga::Binding::Location {
            interpolation: Some(naga::Interpolation::Flat),
            ..
        } => Interpolation::Flat,
        naga::Binding::Location {
            interpolation: Some(naga::Interpolation::Linear),
            ..
        } => Interpolation::NoPerspective,
        _ => Interpolation::Smooth,
    }
}

fn location(b: &naga::Binding) -> Option<u32> {
    match b {
        naga::Binding::Location { location, .. } => Some(*location),
        _ => None,
    }
}

/// The type the user wrote for a stage input/output of type `ty`.
fn whole_type(splits: &[Split], io: &str, ty: &GlslType) -> GlslType {
    Split::find(splits, io).map_or_else(|| ty.clone(), |(s, _)| s.whole(ty))
}

/// The name the user wrote for a stage input/output (split parts are
/// named after their varying).
fn user_name(splits: &[Split], io: &str) -> String {
    Split::find(splits, io).map_or_else(|| io.to_string(), |(s, _)| s.name.clone())
}

/// Links the two stages and builds the reflection, and where each vertex
/// output / fragment input starts in the varying layout (split parts
/// included). `fs_err(name, msg)` gives an error at a fragment name.
pub(crate) fn link(
    vs: &Compiled,
    fs: &Compiled,
    splits: &[Split],
    fs_splits: &[Split],
    vs_path: &str,
    fs_err: impl Fn(&str, String) -> ShaderError,
) -> Result<(Reflection, HashMap<String, usize>), ShaderError> {
    let mut r = Reflection::default();
    let mut at = HashMap::new();
    for io in &vs.inputs {
        let Some(loc) = location(&io.binding) else {
            continue;
        };
        if io
            .ty
            .component_kinds()
            .iter()
            .any(|k| *k != crate::ScalarKind::Float)
        {
            return Err(ShaderError::new(
                vs_path,
                None,
                format!("unsupported: integer attribute `{}`", io.name),
            ));
        }
        let active = vs.used.read_globals.contains(&io.name);
        r.attributes.push(Attribute {
            name: io.name.clone(),
            ty: io.ty.clone(),
            location: loc,
            active,
        });
    }
    // split matrix/array varyings: the first part seen reserves the whole
    let mut split_at: HashMap<String, usize> = HashMap::new();
    for out in vs.outputs.iter() {
        let Some(loc) = location(&out.binding) else {
            continue;
        };
        let consumer = fs.inputs.iter().find(|i| location(&i.binding) == Some(loc));
        let interp = interpolation(consumer.map_or(&out.binding, |c| &c.binding));
        let active = consumer.is_some_and(|c| fs.used.read_globals.contains(&c.name));
        let part = Split::find(splits, &out.name);
        if let Some(c) = consumer {
            let (vt, ft) = (
                whole_type(splits, &out.name, &out.ty),
                whole_type(fs_splits, &c.name, &c.ty),
            );
            if c.ty != out.ty || vt != ft {
                let name = user_name(splits, &c.name);
                return Err(fs_err(
                    &name,
                    format!("varying `{name}` is {ft} here but {vt} in the vertex shader"),
                ));
            }
        }
        if !matches!(out.ty, GlslType::Scalar(_) | GlslType::Vector(..)) {
            return Err(ShaderError::new(
                vs_path,
                None,
                format!("unsupported: varying `{}` of type {}", out.name, out.ty),
            ));
        }
        let n = out.ty.components();
        match part {
            Some((s, k)) => {
                let base = match split_at.get(&s.name) {
                    Some(&b) => b,
                    None => {
                        let ty = s.whole(&out.ty);
                        let b = r.varying_components;
                        r.varyings.push(Varying {
                            name: s.name.clone(),
                            ty,
                            interpolation: interp,
                            offset: b,
                            active,
                        });
                        r.varying_components += n * s.parts;
                        split_at.insert(s.name.clone(), b);
                        b
                    }
                };
                at.insert(out.name.clone(), base + k * n);
            }
            None => {
                at.insert(out.name.clone(), r.varying_components);
                r.varyings.push(Varying {
                    name: out.name.clone(),
                    ty: out.ty.clone(),
                    interpolation: interp,
                    offset: r.varying_components,
                    active,
                });
                r.varying_components += n;
            }
        }
    }
    for input in &fs.inputs {
        if let Some(loc) = location(&input.binding) {
            let written = vs.outputs.iter().any(|o| location(&o.binding) == Some(loc));
            if !written && fs.used.read_globals.contains(&input.name) {
                let name = user_name(splits, &input.name);
                return Err(fs_err(
                    &name,
                    format!("varying `{name}` is not written by the vertex shader ({vs_path})"),
                ));
            }
        }
    }
    for stage in [vs, fs] {
        for u in &stage.uniforms {
            match r.uniforms.iter_mut().find(|x| x.name == u.name) {
                Some(x) if x.ty != u.ty => {
                    return Err(fs_err(
                        &u.name,
                        format!(
                            "uniform `{}` is {} here but {} in the vertex shader",
                            u.name, u.ty, x.ty
                        ),
                    ));
                }
                Some(x) => x.active |= u.active,
                None => r.uniforms.push(Uniform {
                    name: u.name.clone(),
                    ty: u.ty.clone(),
                    active: u.active,
                }),
            }
        }
        for s in &stage.samplers {
            let active = stage.used.read_globals.contains(s);
            if !r.samplers.contains(s) {
                r.samplers.push(s.clone());
            }
            match r.uniforms.iter_mut().find(|x| x.name == *s) {
                Some(x) => x.active |= active,
                None => r.uniforms.push(Uniform {
                    name: s.clone(),
                    ty: GlslType::Sampler2D,
                    active,
                }),
            }
        }
    }
    for b in vs.blocks.iter().chain(&fs.blocks) {
        match r.blocks.iter().find(|x| x.name == b.name) {
            Some(x) if x != b => {
                return Err(fs_err(
                    &b.name,
                    format!("uniform block `{}` differs between the stages", b.name),
                ));
            }
            Some(_) => {}
            None => r.blocks.push(b.clone()),
        }
    }
    let f = &mut r.features;
    f.discard = fs.used.discard;
    f.derivatives = fs.used.derivatives;
    f.frag_coord = fs.used.read_globals.contains("gl_FragCoord");
    f.front_facing = fs.used.read_globals.contains("gl_FrontFacing");
    f.texture = vs.used.texture || fs.used.texture;
    for b in vs.used.builtins.iter().chain(&fs.used.builtins) {
        if !f.glint_builtins.contains(b) {
            f.glint_builtins.push(*b);
        }
    }
    Ok((r, at))
}
