//! A bound stage ready to run ([`Runner`]) and the fragment stage's
//! batch types; the vertex stage's are in [`crate::vertex`].

use crate::bind::Bound;
use crate::error::ShaderError;
use crate::exec::{LANES, Machine, RunEnv, Trap};
use crate::host::{Host, NoHost};
use crate::program::Program;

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

    pub(crate) fn trap(&self, t: Trap) -> ShaderError {
        let Trap::Budget { site } = t;
        let c = self.program.stage(self.stage);
        let s = &c.code.sites[site as usize];
        let msg = format!(
            "loop did not finish within {} instructions",
            self.program.budget()
        );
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
            budget: p.budget(),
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
