//! The public program: compile both stages, bind uniforms, run them.

use crate::bind::{Bound, StageWords, err, flatten};
use crate::compile::{Compiled, compile};
use crate::error::{BindError, ShaderError};
use crate::front::parse_stage;
use crate::host::Host;
use crate::reflect::{Reflection, link};
use crate::runner::FragmentIo;
pub use crate::runner::{FragmentBatch, FragmentOutput, Runner};
use crate::vertex::VertexIo;
pub use crate::vertex::{AttributeData, VertexOutput, VertexOutputSoa, VertexSoaMut};
use crate::{Options, Source, Stage, Value, limits};
use std::collections::HashMap;

/// A compiled vertex + fragment program.
pub struct Program {
    stages: [Compiled; 2],
    paths: [String; 2],
    reflection: Reflection,
    budget: u64,
    options: Options,
    vertex_io: VertexIo,
    fragment_io: FragmentIo,
}

impl Program {
    /// Parses, validates, compiles and links a vertex and a fragment
    /// shader, with every optimization on ([`Options::default`]).
    pub fn compile(vertex: Source, fragment: Source) -> Result<Program, ShaderError> {
        Self::compile_with(vertex, fragment, Options::default())
    }

    /// [`Program::compile`] with chosen [`Options`] (results are the same
    /// for every choice; only the speed differs).
    pub fn compile_with(
        vertex: Source,
        fragment: Source,
        options: Options,
    ) -> Result<Program, ShaderError> {
        let pv = parse_stage(&vertex, Stage::Vertex, &HashMap::new())?;
        let locs: HashMap<String, u32> = pv.rw.outputs.iter().cloned().collect();
        let pf = parse_stage(&fragment, Stage::Fragment, &locs)?;
        let vs = compile(&pv, Stage::Vertex, options)?;
        let fs = compile(&pf, Stage::Fragment, options)?;
        let fs_err = |name: &str, msg: String| {
            let pos = pf
                .orig
                .find(name)
                .map(|o| crate::error::line_col(&pf.orig, o));
            ShaderError::new(&fragment.path, pos, msg)
        };
        for io in &fs.inputs {
            if let naga::Binding::BuiltIn(b) = &io.binding {
                if !matches!(
                    b,
                    naga::BuiltIn::Position { .. } | naga::BuiltIn::FrontFacing
                ) {
                    return Err(fs_err(
                        &io.name,
                        format!("unsupported: fragment input {}", io.name),
                    ));
                }
            }
        }
        let (reflection, varying_at) =
            link(&vs, &fs, &pv.rw.splits, &pf.rw.splits, &vertex.path, fs_err)?;
        Ok(Program {
            stages: [vs, fs],
            paths: [vertex.path, fragment.path],
            reflection,
            budget: limits::DEFAULT_BUDGET,
            options,
            vertex_io: VertexIo::default(),
            fragment_io: FragmentIo::default(),
        }
        .with_io(&varying_at))
    }

    /// The options the program was compiled with.
    pub fn options(&self) -> Options {
        self.options
    }

    pub fn reflection(&self) -> &Reflection {
        &self.reflection
    }

    /// Instructions one batch may execute before a loop is stopped
    /// (default [`limits::DEFAULT_BUDGET`] = 2^24). One instruction is one
    /// scalar operation for all lanes of the batch.
    pub fn set_budget(&mut self, budget: u64) {
        self.budget = budget;
    }

    /// Type-checks `values` against the uniforms and lays them out.
    pub fn bind(&self, values: &HashMap<String, Value>) -> Result<Bound, BindError> {
        let mut bound = Bound::default();
        for u in &self.reflection.uniforms {
            match values.get(&u.name) {
                Some(v) => {
                    flatten(&u.ty, v).map_err(|m| err(&u.name, m))?;
                    if !u.active {
                        bound.warnings.push(format!(
                            "uniform `{}` is bound but not used by the program",
                            u.name
                        ));
                    }
                }
                None if u.active => {
                    return Err(err(&u.name, format!("not bound (expected {})", u.ty)));
                }
                None => {}
            }
        }
        let mut names: Vec<&String> = values.keys().collect();
        names.sort();
        for name in names {
            if self.reflection.uniform(name).is_none() {
                bound
                    .warnings
                    .push(format!("uniform `{name}` is not declared by the program"));
            }
        }
        for (s, stage) in self.stages.iter().enumerate() {
            let sw: &mut StageWords = &mut bound.stages[s];
            for u in &stage.uniforms {
                if let Some(v) = values.get(&u.name) {
                    let words = flatten(&u.ty, v).map_err(|m| err(&u.name, m))?;
                    sw.words.extend(u.regs.iter().copied().zip(words));
                }
            }
            for name in &stage.samplers {
                let unit = match values.get(name) {
                    Some(v) => {
                        flatten(&crate::GlslType::Sampler2D, v).map_err(|m| err(name, m))?[0]
                    }
                    None => 0,
                };
                sw.units.push(unit);
            }
        }
        Ok(bound)
    }

    /// A reusable vertex executor with `bound`'s uniforms in place.
    pub fn vertex_runner(&self, bound: &Bound) -> Runner<'_> {
        Runner::new(self, 0, bound)
    }

    /// A reusable fragment executor with `bound`'s uniforms in place.
    pub fn fragment_runner(&self, bound: &Bound) -> Runner<'_> {
        Runner::new(self, 1, bound)
    }

    /// Runs the vertex shader over `n` vertices. `attributes` has one
    /// stream per entry of `Reflection::attributes` (an inactive one may be
    /// empty), each `n × components` floats.
    pub fn run_vertex(
        &self,
        bound: &Bound,
        attributes: &[&[f32]],
        n: usize,
    ) -> Result<VertexOutput, ShaderError> {
        self.vertex_runner(bound).run_vertex(attributes, n)
    }

    /// Runs the vertex shader over `n` vertices into per-component arrays
    /// ([`VertexOutputSoa`]); `attributes` has one entry per
    /// `Reflection::attributes`, `host` answers texture lookups.
    pub fn run_vertex_soa(
        &self,
        bound: &Bound,
        attributes: &[AttributeData<'_>],
        n: usize,
        host: &mut dyn Host,
    ) -> Result<VertexOutputSoa, ShaderError> {
        let mut out = VertexOutputSoa::new(self.reflection.varying_components, n);
        self.vertex_runner(bound)
            .run_vertex_soa(attributes, 0, out.as_mut(), host)?;
        Ok(out)
    }

    /// Runs the fragment shader over one batch into `out`.
    pub fn run_fragment(
        &self,
        bound: &Bound,
        batch: &FragmentBatch<'_>,
        host: &mut dyn Host,
        out: &mut FragmentOutput,
    ) -> Result<(), ShaderError> {
        self.fragment_runner(bound).run_fragment(batch, host, out)
    }

    fn with_io(mut self, varying_at: &HashMap<String, usize>) -> Program {
        self.vertex_io = VertexIo::new(&self.stages[0], &self.reflection, varying_at);
        self.fragment_io = FragmentIo::new(&self.stages[1], varying_at);
        self
    }

    pub(crate) fn stage(&self, s: usize) -> &Compiled {
        &self.stages[s]
    }
    pub(crate) fn path(&self, s: usize) -> &str {
        &self.paths[s]
    }
    pub(crate) fn budget(&self) -> u64 {
        self.budget
    }
    pub(crate) fn vertex_io(&self) -> &VertexIo {
        &self.vertex_io
    }
    pub(crate) fn fragment_io(&self) -> &FragmentIo {
        &self.fragment_io
    }

    /// A readable listing of a stage's flat program (the prologue of
    /// hoisted uniform instructions, then the per-batch code), for
    /// debugging and performance work; the format is not stable.
    pub fn listing(&self, stage: Stage) -> String {
        let c = &self.stages[stage as usize];
        let mut s = String::new();
        for (pc, i) in c.code.insts.iter().enumerate() {
            if pc == 0 && c.code.pre_len > 0 {
                s += "prologue (once per bind):\n";
            }
            if pc == c.code.pre_len {
                s += "per batch:\n";
            }
            s += &format!("{pc:4} {i:?}\n");
        }
        for (what, ios) in [("input", &c.inputs), ("output", &c.outputs)] {
            for io in ios {
                s += &format!("{what} {} {:?}\n", io.name, io.regs);
            }
        }
        for u in &c.uniforms {
            s += &format!("uniform {} {:?}\n", u.name, u.regs);
        }
        s
    }

    /// The lane loops this program's runners use: `"avx2"` or `"baseline"`
    /// ([`Options::wide_kernels`] and the CPU decide).
    pub fn kernel_set(&self) -> &'static str {
        crate::kernelset::select(self.options.wide_kernels).name
    }

    /// Instructions per batch, and in the prologue, of a stage.
    pub fn instruction_counts(&self, stage: Stage) -> (usize, usize) {
        let c = &self.stages[stage as usize].code;
        (c.insts.len() - c.pre_len, c.pre_len)
    }
}
