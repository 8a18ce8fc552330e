//! glint's GLSL engine: the user's own vertex and fragment shaders, parsed
//! and validated by naga, run by glint's batched executor.
//!
//! The pipeline of [`Program::compile`]:
//! 1. `rewrite`: WebGL 1 (GLSL ES 1.00), ES 3.00 and desktop 330+ source
//!    becomes the Vulkan-style GLSL 450 naga accepts, line for line;
//! 2. naga parses and validates each stage; errors map back to the user's
//!    `file:line:col`;
//! 3. [`reflect`]: attributes, uniforms, varyings and used features;
//! 4. `compile`: each entry point becomes one flat program of scalar
//!    instructions over registers (every user function inlined, literals
//!    folded, variables kept in their values' registers while control flow
//!    has not diverged, uniform-only instructions hoisted into a prologue
//!    run once per bind, chains fused, registers allocated; see
//!    [`Options`]);
//! 5. [`exec`]: the flat program runs over a batch of [`LANES`] lanes at a
//!    time, with execution masks for divergent control flow, through
//!    baseline or AVX2 lane loops;
//! 6. [`vertex`] / [`runner`]: the stages' inputs and outputs (vertex
//!    results vertex after vertex or one array per component).
//!
//! See the crate README for the dialects, what is refused, the built-ins,
//! the optimizations and the instruction budget.

// Lane code indexes several per-lane arrays with one lane index; a range
// loop says that most plainly. Nested `if let` chains read as the GLSL rules.
#![allow(
    clippy::needless_range_loop,
    clippy::collapsible_if,
    clippy::type_complexity,
    clippy::manual_memcpy
)]

pub mod bind;
mod code;
mod compile;
pub mod error;
pub mod exec;
mod front;
mod fused;
pub mod host;
mod hostcall;
mod kernels;
mod kernelset;
mod lex;
pub mod limits;
mod offsets;
mod options;
pub mod program;
pub mod reflect;
mod rewrite;
pub mod runner;
pub mod types;
pub mod vertex;

pub use bind::{Bound, Value};
pub use error::{BindError, ShaderError};
pub use exec::LANES;
pub use host::{FetchRequest, Host, HostError, Lod, NoHost, SampleRequest};
pub use options::Options;
pub use program::Program;
pub use reflect::{
    Attribute, BlockMember, Features, Interpolation, Reflection, Uniform, UniformBlock, Varying,
};
pub use runner::{FragmentBatch, FragmentOutput, Runner};
pub use types::{GlslType, ScalarKind};
pub use vertex::{AttributeData, VertexOutput, VertexOutputSoa, VertexSoaMut};

/// One shader stage's source: a path (used only in messages) and its text.
#[derive(Clone, Debug)]
pub struct Source {
    pub path: String,
    pub text: String,
}

impl Source {
    pub fn new(path: impl Into<String>, text: impl Into<String>) -> Self {
        Source {
            path: path.into(),
            text: text.into(),
        }
    }
}

/// A shader stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    Vertex,
    Fragment,
}

/// The GLSL dialect a stage is written in (from its `#version` line).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dialect {
    /// No `#version`, or `#version 100`: WebGL 1.
    Es100,
    /// `#version 300 es` (310 es and 320 es are read the same way).
    Es300,
    /// `#version 330` … `460` (core profile).
    Desktop(u16),
}

impl Dialect {
    pub fn name(self) -> String {
        match self {
            Dialect::Es100 => "100".into(),
            Dialect::Es300 => "300 es".into(),
            Dialect::Desktop(v) => v.to_string(),
        }
    }
}

/// glint's beyond-GL built-in functions, for the ray tracer. A shader that
/// calls one cannot run in the rasterizer ([`Features::glint_builtins`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GlintBuiltin {
    /// `float glint_visibility(vec3 from_world, vec3 to_world)`: 1.0 when
    /// nothing blocks the segment between the two world-space points, else 0.0.
    Visibility,
    /// `float glint_visibility_dir(vec3 from_world, vec3 dir_world)`: 1.0
    /// when nothing blocks the ray from the point in the direction, else 0.0.
    VisibilityDir,
}

impl GlintBuiltin {
    pub const ALL: [GlintBuiltin; 2] = [GlintBuiltin::Visibility, GlintBuiltin::VisibilityDir];

    pub fn name(self) -> &'static str {
        match self {
            GlintBuiltin::Visibility => "glint_visibility",
            GlintBuiltin::VisibilityDir => "glint_visibility_dir",
        }
    }
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|b| b.name() == name)
    }
    /// The definition the rewrite injects; the compiler replaces its body
    /// by a call of [`Host::visibility`].
    pub(crate) fn injected_definition(self) -> &'static str {
        match self {
            GlintBuiltin::Visibility => {
                "float glint_visibility(vec3 from_world, vec3 to_world) { return 1.0; }"
            }
            GlintBuiltin::VisibilityDir => {
                "float glint_visibility_dir(vec3 from_world, vec3 dir_world) { return 1.0; }"
            }
        }
    }
}
