//! The public program: compile both stages, bind uniforms, run them.

use crate::bind::{Bound, StageWords, err, flatten};
use crate::compile::{Compiled, compile};
use crate::error::{BindError, ShaderError};
use crate::exec::{LANES, Machine, RunEnv, Trap};
use crate::front::parse_stage;
use crate::host::{Host, NoHost};
use crate::reflect::{Reflection, link};
use crate::{Options, Source, Stage, Value, limits};
use std::collections::HashMap;

/// A compiled vertex + fragment program.
pub struct Program {
    stages: [Compiled; 2],
    paths: [String; 2],
    reflection: Reflection,
    budget: u64,
    options: Options,
}

/// Per-vertex results of [`Program::run_vertex`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VertexOutput {
    /// `gl_Position` (clip space) per vertex.
    pub position: Vec<[f32; 4]>,
    /// Per vertex, `Reflection::varying_components` floats, each varying
    /// at its `offset` (ints and bools are not allowed as varyings).
    pub varyings: Vec<f32>,
}

/// One batch of fragments (see [`crate::exec`] for the lane model).
#[derive(Clone, Copy, Debug)]
pub struct FragmentBatch<'a> {
    /// Lanes to execute (covered fragments and helpers).
    pub lanes: u64,
    /// Lanes that only provide derivatives (subset of `lanes`): their
    /// colour and discard bits are meaningless.
    pub helpers: u64,
    /// One array per varying component, in the reflection's layout
    /// (`Varying::offset`), already interpolated. Length `varying_components`.
    pub varyings: &'a [[f32; LANES]],
    /// `gl_FragCoord`: window x, y (pixel centres at .5), depth z, 1/w.
    pub frag_coord: &'a [[f32; LANES]; 4],
    /// Bit set: `gl_FrontFacing` is true.
    pub front_facing: u64,
    /// Whether lanes 4q..4q+3 are real 2×2 quads. Without them a program
    /// that uses dFdx/dFdy/fwidth is refused, and implicit-LOD texture
    /// samples get no derivatives ([`crate::Lod::Implicit`]`(None)`).
    pub quads: bool,
}

/// Results of one fragment batch.
#[derive(Clone, Debug)]
pub struct FragmentOutput {
    /// rgba per lane (`color[channel][lane]`); a vec3 output has a = 1.
    pub color: [[f32; LANES]; 4],
    /// Lanes that executed `discard`.
    pub discarded: u64,
}

impl Default for FragmentOutput {
    fn default() -> Self {
        FragmentOutput {
            color: [[0.0; LANES]; 4],
            discarded: 0,
        }
    }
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
        let reflection = link(&vs, &fs, &vertex.path, fs_err)?;
        Ok(Program {
            stages: [vs, fs],
            paths: [vertex.path, fragment.path],
            reflection,
            budget: limits::DEFAULT_BUDGET,
            options,
        })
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
}

/// One stage's machine, bound and ready; reuse it across batches.
pub struct Runner<'p> {
    program: &'p Program,
    stage: usize,
    machine: Machine,
    units: Vec<u32>,
}

impl<'p> Runner<'p> {
    fn new(program: &'p Program, stage: usize, bound: &Bound) -> Self {
        let c = &program.stages[stage];
        let mut machine = Machine::new(&c.code);
        for &(r, w) in &bound.stages[stage].words {
            machine.regs[r as usize] = [w; LANES];
        }
        let units = bound.stages[stage].units.clone();
        let mut env = RunEnv {
            host: &mut NoHost,
            budget: u64::MAX,
            quads: false,
            units: &units,
        };
        // straight-line arithmetic only: it cannot trap
        let _ = machine.run_prologue(&c.code, &mut env);
        Runner {
            program,
            stage,
            machine,
            units,
        }
    }

    fn trap(&self, t: Trap) -> ShaderError {
        let Trap::Budget { site } = t;
        let c = &self.program.stages[self.stage];
        let s = &c.code.sites[site as usize];
        let msg = format!(
            "loop did not finish within {} instructions",
            self.program.budget
        );
        ShaderError::new(
            &self.program.paths[self.stage],
            (s.line > 0).then_some((s.line, s.col)),
            msg,
        )
    }

    /// See [`Program::run_vertex`].
    pub fn run_vertex(
        &mut self,
        attributes: &[&[f32]],
        n: usize,
    ) -> Result<VertexOutput, ShaderError> {
        let p = self.program;
        let c = &p.stages[0];
        let path = &p.paths[0];
        let refl = &p.reflection;
        if attributes.len() != refl.attributes.len() {
            let msg = format!(
                "{} attribute streams given, the program declares {}",
                attributes.len(),
                refl.attributes.len()
            );
            return Err(ShaderError::new(path, None, msg));
        }
        let mut streams = Vec::new();
        for (a, s) in refl.attributes.iter().zip(attributes) {
            let k = a.ty.components();
            if a.active && s.len() < n * k {
                return Err(ShaderError::new(
                    path,
                    None,
                    format!(
                        "attribute `{}`: {} floats for {n} vertices of {}",
                        a.name,
                        s.len(),
                        a.ty
                    ),
                ));
            }
            let io = c.inputs.iter().find(|io| io.name == a.name);
            streams.push((
                io.map(|io| io.regs.clone()).unwrap_or_default(),
                k,
                *s,
                a.active,
            ));
        }
        let pos = c.outputs.iter().find(|o| {
            matches!(
                o.binding,
                naga::Binding::BuiltIn(naga::BuiltIn::Position { .. })
            )
        });
        let stride = refl.varying_components;
        let mut out = VertexOutput {
            position: vec![[0.0; 4]; n],
            varyings: vec![0.0; n * stride],
        };
        let mut host = NoHost;
        for base in (0..n).step_by(LANES) {
            let len = (n - base).min(LANES);
            for (regs, k, s, active) in &streams {
                if !active {
                    continue;
                }
                for (comp, &r) in regs.iter().enumerate() {
                    let reg = &mut self.machine.regs[r as usize];
                    for l in 0..len {
                        reg[l] = s[(base + l) * k + comp].to_bits();
                    }
                }
            }
            let entry = if len == LANES {
                u64::MAX
            } else {
                (1u64 << len) - 1
            };
            let mut env = RunEnv {
                host: &mut host,
                budget: p.budget,
                quads: false,
                units: &self.units,
            };
            self.machine
                .run(&c.code, entry, &mut env)
                .map_err(|t| self.trap(t))?;
            if let Some(pos) = pos {
                for l in 0..len {
                    for (i, &r) in pos.regs.iter().enumerate().take(4) {
                        out.position[base + l][i] =
                            f32::from_bits(self.machine.regs[r as usize][l]);
                    }
                }
            }
            for v in &refl.varyings {
                let Some(o) = c.outputs.iter().find(|o| o.name == v.name) else {
                    continue;
                };
                for (comp, &r) in o.regs.iter().enumerate() {
                    let reg = &self.machine.regs[r as usize];
                    for l in 0..len {
                        out.varyings[(base + l) * stride + v.offset + comp] =
                            f32::from_bits(reg[l]);
                    }
                }
            }
        }
        Ok(out)
    }

    /// See [`Program::run_fragment`].
    pub fn run_fragment(
        &mut self,
        batch: &FragmentBatch<'_>,
        host: &mut dyn Host,
        out: &mut FragmentOutput,
    ) -> Result<(), ShaderError> {
        let p = self.program;
        let c = &p.stages[1];
        let refl = &p.reflection;
        if refl.features.derivatives && !batch.quads {
            let msg = "this shader uses dFdx/dFdy/fwidth, which this backend cannot provide here";
            return Err(ShaderError::new(&p.paths[1], None, msg));
        }
        if batch.varyings.len() < refl.varying_components {
            return Err(ShaderError::new(
                &p.paths[1],
                None,
                "fragment batch has too few varying components",
            ));
        }
        for io in &c.inputs {
            match &io.binding {
                naga::Binding::BuiltIn(naga::BuiltIn::Position { .. }) => {
                    for (i, &r) in io.regs.iter().enumerate() {
                        self.machine.regs[r as usize] = batch.frag_coord[i].map(f32::to_bits);
                    }
                }
                naga::Binding::BuiltIn(naga::BuiltIn::FrontFacing) => {
                    self.machine.regs[io.regs[0] as usize] = std::array::from_fn(|l| {
                        if batch.front_facing >> l & 1 != 0 {
                            u32::MAX
                        } else {
                            0
                        }
                    });
                }
                _ => {
                    let v = refl.varyings.iter().find(|v| v.name == io.name);
                    for (comp, &r) in io.regs.iter().enumerate() {
                        let dst = &mut self.machine.regs[r as usize];
                        match v {
                            Some(v) => dst
                                .iter_mut()
                                .zip(&batch.varyings[v.offset + comp])
                                .for_each(|(d, s)| *d = s.to_bits()),
                            None => *dst = [0; LANES],
                        }
                    }
                }
            }
        }
        let mut env = RunEnv {
            host,
            budget: p.budget,
            quads: batch.quads,
            units: &self.units,
        };
        out.discarded = self
            .machine
            .run(&c.code, batch.lanes, &mut env)
            .map_err(|t| self.trap(t))?;
        let color = c
            .outputs
            .iter()
            .find(|o| matches!(o.binding, naga::Binding::Location { location: 0, .. }));
        let n = color.map_or(0, |o| o.regs.len().min(4));
        for ch in 0..4 {
            let dst = &mut out.color[ch];
            match color.filter(|_| ch < n) {
                Some(o) => dst
                    .iter_mut()
                    .zip(&self.machine.regs[o.regs[ch] as usize])
                    .for_each(|(d, s)| *d = f32::from_bits(*s)),
                None => *dst = [if ch == 3 { 1.0 } else { 0.0 }; LANES],
            }
        }
        Ok(())
    }
}

impl Program {
    #[doc(hidden)]
    pub fn debug_listing(&self, stage: usize) -> String {
        let c = &self.stages[stage];
        let mut s = String::new();
        for (pc, i) in c.code.insts.iter().enumerate() {
            s += &format!("{pc:4} {i:?}\n");
        }
        s += &format!(
            "inputs {:?}\noutputs {:?}\nuniforms {:?}\n",
            c.inputs
                .iter()
                .map(|i| (&i.name, &i.regs))
                .collect::<Vec<_>>(),
            c.outputs
                .iter()
                .map(|i| (&i.name, &i.regs))
                .collect::<Vec<_>>(),
            c.uniforms
                .iter()
                .map(|i| (&i.name, &i.regs))
                .collect::<Vec<_>>()
        );
        s
    }
}
