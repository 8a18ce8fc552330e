//! The vertex stage's inputs and outputs, and its batch loop.
//!
//! Vertices run 64 at a time ([`LANES`]): each attribute component is
//! read straight into its register, the program runs once per batch, and
//! each output component is written from its register. Two output
//! layouts:
//! - [`VertexOutput`] (vertex after vertex, `Reflection::varying_components`
//!   floats each: what [`Runner::run_vertex`] always returned);
//! - [`VertexOutputSoa`]: one array per component (`varyings[c][v]`), so a
//!   rasterizer or ray tracer interpolating component `c` reads one array,
//!   and a register is written with one contiguous copy. It can be filled
//!   in pieces ([`VertexSoaMut::split_at`]), e.g. one per thread.

use crate::code::Reg;
use crate::compile::Compiled;
use crate::error::ShaderError;
use crate::exec::{LANES, RunEnv};
use crate::host::{Host, NoHost};
use crate::reflect::Reflection;
use crate::runner::Runner;
use std::collections::HashMap;

/// Per-vertex results of [`Runner::run_vertex`] (vertex after vertex).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VertexOutput {
    /// `gl_Position` (clip space) per vertex.
    pub position: Vec<[f32; 4]>,
    /// Per vertex, `Reflection::varying_components` floats, each varying
    /// at its `offset` (ints and bools are not allowed as varyings).
    pub varyings: Vec<f32>,
}

/// Per-component results of [`Runner::run_vertex_soa`]: `position[i][v]`
/// is `gl_Position[i]` of vertex `v`, `varyings[c][v]` component `c` (in
/// the reflection's layout, `Varying::offset`) of vertex `v`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VertexOutputSoa {
    pub position: [Vec<f32>; 4],
    pub varyings: Vec<Vec<f32>>,
}

impl VertexOutputSoa {
    /// Zeroed arrays for `n` vertices of `components` varying components.
    pub fn new(components: usize, n: usize) -> Self {
        VertexOutputSoa {
            position: std::array::from_fn(|_| vec![0.0; n]),
            varyings: vec![vec![0.0; n]; components],
        }
    }
    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.position[0].len()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// A view of every vertex, to run into.
    pub fn as_mut(&mut self) -> VertexSoaMut<'_> {
        let [p0, p1, p2, p3] = &mut self.position;
        VertexSoaMut {
            position: [p0, p1, p2, p3],
            varyings: self.varyings.iter_mut().map(|v| &mut v[..]).collect(),
        }
    }
}

/// A mutable view of consecutive vertices of a [`VertexOutputSoa`].
#[derive(Debug)]
pub struct VertexSoaMut<'a> {
    pub position: [&'a mut [f32]; 4],
    pub varyings: Vec<&'a mut [f32]>,
}

impl<'a> VertexSoaMut<'a> {
    /// Number of vertices (the shortest array).
    pub fn len(&self) -> usize {
        self.position
            .iter()
            .map(|p| p.len())
            .chain(self.varyings.iter().map(|v| v.len()))
            .min()
            .unwrap_or(0)
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Vertices `..mid` and `mid..` (e.g. for two threads).
    pub fn split_at(self, mid: usize) -> (VertexSoaMut<'a>, VertexSoaMut<'a>) {
        let [p0, p1, p2, p3] = self.position.map(|p| p.split_at_mut(mid));
        let (a, b): (Vec<_>, Vec<_>) = self
            .varyings
            .into_iter()
            .map(|v| v.split_at_mut(mid))
            .unzip();
        (
            VertexSoaMut {
                position: [p0.0, p1.0, p2.0, p3.0],
                varyings: a,
            },
            VertexSoaMut {
                position: [p0.1, p1.1, p2.1, p3.1],
                varyings: b,
            },
        )
    }
}

/// Where one attribute's components are.
#[derive(Clone, Copy, Debug)]
pub enum AttributeData<'a> {
    /// Component `c` of vertex `v` at `data[v * stride + c]` (`stride` ≥
    /// the attribute's components; `stride == components` is the layout of
    /// [`Runner::run_vertex`], a larger one an interleaved vertex buffer
    /// sliced at the attribute's first float).
    Strided { data: &'a [f32], stride: usize },
    /// One array per component: component `c` of vertex `v` at `comps[c][v]`.
    Planar(&'a [&'a [f32]]),
    /// Not read by the program (allowed for inactive attributes only).
    Unused,
}

/// The vertex stage's registers, found once per program.
#[derive(Clone, Debug, Default)]
pub(crate) struct VertexIo {
    /// Per reflection attribute: its input registers (empty when inactive).
    attrs: Vec<Vec<Reg>>,
    position: Option<Vec<Reg>>,
    /// Per varying component (the reflection's layout): its register.
    varyings: Vec<Option<Reg>>,
}

impl VertexIo {
    /// `varying_at`: where each output starts in the varying layout.
    pub fn new(c: &Compiled, refl: &Reflection, varying_at: &HashMap<String, usize>) -> VertexIo {
        let attrs = refl
            .attributes
            .iter()
            .map(|a| match c.inputs.iter().find(|io| io.name == a.name) {
                Some(io) if a.active => io.regs.clone(),
                _ => Vec::new(),
            })
            .collect();
        let position = c
            .outputs
            .iter()
            .find(|o| {
                matches!(
                    o.binding,
                    naga::Binding::BuiltIn(naga::BuiltIn::Position { .. })
                )
            })
            .map(|o| o.regs.clone());
        let mut varyings = vec![None; refl.varying_components];
        for o in &c.outputs {
            if let Some(&at) = varying_at.get(&o.name) {
                for (k, &r) in o.regs.iter().enumerate() {
                    varyings[at + k] = Some(r);
                }
            }
        }
        VertexIo {
            attrs,
            position,
            varyings,
        }
    }
}

impl Runner<'_> {
    /// See [`crate::Program::run_vertex`]: vertex after vertex in and out.
    pub fn run_vertex(
        &mut self,
        attributes: &[&[f32]],
        n: usize,
    ) -> Result<VertexOutput, ShaderError> {
        let refl = self.program.reflection();
        let data: Vec<AttributeData> = attributes
            .iter()
            .zip(&refl.attributes)
            .map(|(s, a)| AttributeData::Strided {
                data: s,
                stride: a.ty.components(),
            })
            .collect();
        let stride = refl.varying_components;
        self.check_attributes(&data, attributes.len(), 0, n)?;
        // filled batch by batch (no zeroing pass over the whole output)
        let mut out = VertexOutput {
            position: Vec::with_capacity(n),
            varyings: Vec::with_capacity(n * stride),
        };
        let mut rows = vec![0.0f32; LANES * stride];
        let io = self.program.vertex_io();
        self.batches(&data, 0, n, &mut NoHost, |regs, _, len| {
            let mut pos = [[0.0f32; 4]; LANES];
            if let Some(p) = &io.position {
                for (i, &r) in p.iter().enumerate().take(4) {
                    for (p, &w) in pos.iter_mut().zip(&regs[r as usize]) {
                        p[i] = f32::from_bits(w);
                    }
                }
            }
            out.position.extend_from_slice(&pos[..len]);
            if stride > 0 {
                for (c, r) in io.varyings.iter().enumerate() {
                    if let Some(r) = r {
                        let reg = &regs[*r as usize][..len];
                        for (row, &w) in rows.chunks_exact_mut(stride).zip(reg) {
                            row[c] = f32::from_bits(w);
                        }
                    }
                }
                out.varyings.extend_from_slice(&rows[..len * stride]);
            }
        })?;
        Ok(out)
    }

    /// Runs vertices `first..first + out.len()` into `out`, one array per
    /// component. `attributes` has one entry per `Reflection::attributes`;
    /// `host` answers texture lookups in the vertex shader (implicit-LOD
    /// samples there are level 0).
    pub fn run_vertex_soa(
        &mut self,
        attributes: &[AttributeData<'_>],
        first: usize,
        mut out: VertexSoaMut<'_>,
        host: &mut dyn Host,
    ) -> Result<(), ShaderError> {
        let n = out.len();
        let comps = self.program.reflection().varying_components;
        if out.varyings.len() != comps {
            let msg = format!(
                "vertex output has {} varying arrays, the program writes {comps} components",
                out.varyings.len()
            );
            return Err(ShaderError::new(self.program.path(0), None, msg));
        }
        self.check_attributes(attributes, attributes.len(), first, n)?;
        let io = self.program.vertex_io();
        self.batches(attributes, first, n, host, |regs, base, len| {
            let at = base - first;
            if let Some(pos) = &io.position {
                for (dst, &r) in out.position.iter_mut().zip(pos) {
                    copy_out(&mut dst[at..at + len], &regs[r as usize]);
                }
            }
            for (dst, r) in out.varyings.iter_mut().zip(&io.varyings) {
                if let Some(r) = r {
                    copy_out(&mut dst[at..at + len], &regs[*r as usize]);
                }
            }
        })
    }

    /// Checks the attribute data covers vertices `first..first + n`.
    fn check_attributes(
        &self,
        data: &[AttributeData<'_>],
        given: usize,
        first: usize,
        n: usize,
    ) -> Result<(), ShaderError> {
        let p = self.program;
        let refl = p.reflection();
        let fail = |msg: String| Err(ShaderError::new(p.path(0), None, msg));
        if given != refl.attributes.len() {
            return fail(format!(
                "{given} attribute streams given, the program declares {}",
                refl.attributes.len()
            ));
        }
        let end = first.checked_add(n).ok_or_else(|| {
            ShaderError::new(p.path(0), None, "vertex range overflows".to_string())
        })?;
        for (a, d) in refl.attributes.iter().zip(data) {
            if !a.active || n == 0 {
                continue;
            }
            let k = a.ty.components();
            let what = format!("attribute `{}` ({})", a.name, a.ty);
            match *d {
                AttributeData::Strided { data, stride } => {
                    let need = (end - 1).checked_mul(stride).and_then(|x| x.checked_add(k));
                    if stride < k {
                        return fail(format!("{what}: stride {stride} is less than {k}"));
                    }
                    if need.is_none_or(|need| data.len() < need) {
                        return fail(format!(
                            "{what}: {} floats for {end} vertices of stride {stride}",
                            data.len()
                        ));
                    }
                }
                AttributeData::Planar(comps) => {
                    if comps.len() != k {
                        return fail(format!("{what}: {} component arrays, not {k}", comps.len()));
                    }
                    if let Some(c) = comps.iter().find(|c| c.len() < end) {
                        return fail(format!("{what}: {} values for {end} vertices", c.len()));
                    }
                }
                AttributeData::Unused => return fail(format!("{what} is used but not given")),
            }
        }
        Ok(())
    }

    /// The batch loop: fills the input registers of vertices
    /// `first..first + n`, 64 at a time, runs, and hands the registers to
    /// `write(regs, first_vertex, len)`. The data must have been checked.
    fn batches(
        &mut self,
        data: &[AttributeData<'_>],
        first: usize,
        n: usize,
        host: &mut dyn Host,
        mut write: impl FnMut(&[[u32; LANES]], usize, usize),
    ) -> Result<(), ShaderError> {
        let p = self.program;
        let io = p.vertex_io();
        let code = &p.stage(0).code;
        for base in (first..first + n).step_by(LANES) {
            let len = (first + n - base).min(LANES);
            for (regs, d) in io.attrs.iter().zip(data) {
                for (c, &r) in regs.iter().enumerate() {
                    let reg = &mut self.machine.regs[r as usize];
                    match *d {
                        AttributeData::Strided { data, stride } => {
                            let src = data[base * stride + c..].iter().step_by(stride);
                            for (dst, s) in reg[..len].iter_mut().zip(src) {
                                *dst = s.to_bits();
                            }
                        }
                        AttributeData::Planar(comps) => {
                            let src = &comps[c][base..base + len];
                            for (dst, s) in reg[..len].iter_mut().zip(src) {
                                *dst = s.to_bits();
                            }
                        }
                        AttributeData::Unused => {}
                    }
                }
            }
            let entry = if len == LANES {
                u64::MAX
            } else {
                (1u64 << len) - 1
            };
            let mut env = RunEnv {
                host: &mut *host,
                budget: p.budget(),
                quads: false,
                units: &self.units,
            };
            self.machine
                .run(code, entry, &mut env)
                .map_err(|t| self.trap(t))?;
            write(&self.machine.regs, base, len);
        }
        Ok(())
    }
}

fn copy_out(dst: &mut [f32], reg: &[u32; LANES]) {
    for (d, &w) in dst.iter_mut().zip(reg) {
        *d = f32::from_bits(w);
    }
}
