//! A bound stage ready to run ([`Runner`]) and the fragment stage's
//! batch types; the vertex stage's are in [`crate::vertex`].

use crate::bind::Bound;
use crate::code::{Reg, as_f32, as_u32};
use crate::compile::Compiled;
use crate::error::ShaderError;
use crate::exec::{LANES, Machine, RunEnv, Trap};
use crate::host::{Host, NoHost};
use crate::program::Program;
use std::collections::HashMap;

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

/// One stage's machine, bound and ready; reuse it across batches.
pub struct Runner<'p> {
    pub(crate) program: &'p Program,
    pub(crate) stage: usize,
    pub(crate) machine: Machine,
    pub(crate) units: Vec<u32>,
}

impl<'p> Runner<'p> {
    pub(crate) fn new(program: &'p Program, stage: usize, bound: &Bound) -> Self {
        let c = program.stage(stage);
        let mut machine = Machine::new(&c.code, program.options().wide_kernels);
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

    pub(crate) fn trap(&self, t: Trap) -> ShaderError {
        let c = self.program.stage(self.stage);
        let (site, msg) = match t {
            Trap::Budget { site } => (
                site,
                format!(
                    "loop did not finish within {} instructions",
                    self.program.budget()
                ),
            ),
            Trap::Host {
                site,
                what,
                message,
            } => (site, format!("{what}: {message}")),
        };
        let s = &c.code.sites[site as usize];
        ShaderError::new(
            self.program.path(self.stage),
            (s.line > 0).then_some((s.line, s.col)),
            msg,
        )
    }

    /// See [`Program::run_fragment`].
    pub fn run_fragment(
        &mut self,
        batch: &FragmentBatch<'_>,
        host: &mut dyn Host,
        out: &mut FragmentOutput,
    ) -> Result<(), ShaderError> {
        let p = self.program;
        let c = p.stage(1);
        let refl = p.reflection();
        if refl.features.derivatives && !batch.quads {
            let msg = "this shader uses dFdx/dFdy/fwidth, which this backend cannot provide here";
            return Err(ShaderError::new(p.path(1), None, msg));
        }
        if batch.varyings.len() < refl.varying_components {
            return Err(ShaderError::new(
                p.path(1),
                None,
                "fragment batch has too few varying components",
            ));
        }
        let io = p.fragment_io();
        let regs = &mut self.machine.regs;
        for &(r, src) in &io.inputs {
            let dst = &mut regs[r as usize];
            match src {
                FragIn::Varying(c) => *dst = *as_u32(&batch.varyings[c]),
                FragIn::FragCoord(i) => *dst = *as_u32(&batch.frag_coord[i]),
                FragIn::FrontFacing => {
                    for (l, d) in dst.iter_mut().enumerate() {
                        *d = 0u32.wrapping_sub((batch.front_facing >> l & 1) as u32);
                    }
                }
                FragIn::Zero => *dst = [0; LANES],
            }
        }
        let mut env = RunEnv {
            host,
            budget: p.budget(),
            quads: batch.quads,
            units: &self.units,
        };
        out.discarded = self
            .machine
            .run(&c.code, batch.lanes, &mut env)
            .map_err(|t| self.trap(t))?;
        for (ch, dst) in out.color.iter_mut().enumerate() {
            match io.color.get(ch) {
                Some(&r) => *dst = *as_f32(&self.machine.regs[r as usize]),
                None => *dst = [if ch == 3 { 1.0 } else { 0.0 }; LANES],
            }
        }
        Ok(())
    }
}

/// Where a fragment input register is filled from.
#[derive(Clone, Copy, Debug)]
pub(crate) enum FragIn {
    /// Component `c` of [`FragmentBatch::varyings`].
    Varying(usize),
    /// `gl_FragCoord[i]`.
    FragCoord(usize),
    FrontFacing,
    /// An input no vertex output feeds (never read: linking checks).
    Zero,
}

/// The fragment stage's registers, found once per program.
#[derive(Clone, Debug, Default)]
pub(crate) struct FragmentIo {
    inputs: Vec<(Reg, FragIn)>,
    /// The colour output's registers (up to 4).
    color: Vec<Reg>,
}

impl FragmentIo {
    /// `varying_at`: where each input starts in the varying layout.
    pub fn new(c: &Compiled, varying_at: &HashMap<String, usize>) -> FragmentIo {
        let mut inputs = Vec::new();
        for io in &c.inputs {
            match &io.binding {
                naga::Binding::BuiltIn(naga::BuiltIn::Position { .. }) => {
                    inputs.extend(
                        io.regs
                            .iter()
                            .take(4)
                            .enumerate()
                            .map(|(i, &r)| (r, FragIn::FragCoord(i))),
                    );
                }
                naga::Binding::BuiltIn(naga::BuiltIn::FrontFacing) => {
                    inputs.push((io.regs[0], FragIn::FrontFacing));
                }
                _ => {
                    let at = varying_at.get(&io.name);
                    for (comp, &r) in io.regs.iter().enumerate() {
                        let src = at.map_or(FragIn::Zero, |&at| FragIn::Varying(at + comp));
                        inputs.push((r, src));
                    }
                }
            }
        }
        let color = c
            .outputs
            .iter()
            .find(|o| matches!(o.binding, naga::Binding::Location { location: 0, .. }))
            .map(|o| o.regs.iter().take(4).copied().collect())
            .unwrap_or_default();
        FragmentIo { inputs, color }
    }
}
