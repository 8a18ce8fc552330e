//! naga IR → one flat program per entry point ([`crate::code`]).
//!
//! The compiler walks the entry point once, inlining every user function
//! at its call site (recursion is refused by name), so the result is a
//! single straight instruction list with structured jumps. Values are
//! compile-time lists of registers, one per scalar component, so
//! swizzles, constructors, component and struct access cost nothing at
//! run time. Operations on constants are folded with the same kernels the
//! executor runs ([`crate::kernels`]). Afterwards [`regalloc`] removes
//! copies that only rename (loads of uniforms, inputs, variables stored
//! once) and maps the virtual registers onto as few physical ones as the
//! live ranges allow.
//!
//! Anything the engine does not run is refused with the IR construct's
//! name at its source position (mapped back through the rewrite).

mod expr;
mod fuse;
mod globals;
mod math;
mod regalloc;
mod stmt;
mod texture;
mod vars;

use crate::code::{Code, Inst, Reg, Site};
use crate::error::ShaderError;
use crate::front::Parsed;
use crate::kernels::Alu;
use crate::limits;
use crate::reflect::UniformBlock;
use crate::types::{GlslType, ScalarKind};
use crate::{GlintBuiltin, Options, Stage};
use naga::{Handle, Span};
use std::collections::{BTreeMap, HashMap, HashSet};
use std::rc::Rc;

/// One entry point input or output: its name, type, binding and registers.
#[derive(Clone, Debug)]
pub(crate) struct Io {
    pub name: String,
    pub ty: GlslType,
    pub binding: naga::Binding,
    pub regs: Vec<Reg>,
}

/// One uniform of the stage: a loose uniform or a uniform block member
/// (named as GL names it: `member`, or `Block.member` for a block with an
/// instance name).
#[derive(Clone, Debug)]
pub(crate) struct UniformSlot {
    pub name: String,
    pub ty: GlslType,
    pub regs: Vec<Reg>,
    pub active: bool,
    /// The `Used::read_globals` key that makes it active.
    pub key: String,
}

/// What a stage uses (merged into [`crate::Features`]).
#[derive(Clone, Debug, Default)]
pub(crate) struct Used {
    pub discard: bool,
    pub derivatives: bool,
    pub texture: bool,
    pub builtins: Vec<GlintBuiltin>,
    /// Names of globals the code reads (inputs, uniforms, samplers).
    pub read_globals: HashSet<String>,
}

/// One compiled stage.
pub(crate) struct Compiled {
    pub code: Code,
    pub inputs: Vec<Io>,
    pub outputs: Vec<Io>,
    pub uniforms: Vec<UniformSlot>,
    /// `sampler2D` uniforms, in the order their index appears in `Sample` (`ext[args]`).
    pub samplers: Vec<String>,
    pub used: Used,
    pub blocks: Vec<UniformBlock>,
}

/// A compile-time value.
#[derive(Clone, Debug)]
pub(crate) enum Val {
    /// A value: one register per component.
    Regs(Vec<Reg>),
    /// A pointer into a variable.
    Place(Place),
    /// A texture or sampler global (index into `samplers`).
    Image(u32),
    Sampler,
}

/// A pointer: component `offsets[k] + c` of `root` for `c < len`, where
/// `k` is the run-time value of `idx` (or 0 when there is none).
#[derive(Clone, Debug)]
pub(crate) struct Place {
    pub root: Rc<Vec<Reg>>,
    pub offsets: Vec<u32>,
    pub idx: Option<Reg>,
    pub len: u32,
}

/// An enclosing control construct (innermost last).
#[derive(Clone, Debug)]
pub(crate) enum Construct {
    /// `diverged`: lanes have returned early (see `vars`).
    Func {
        slot: u32,
        result: Option<Vec<Reg>>,
        diverged: bool,
    },
    If,
    Loop {
        slot: u32,
    },
    Switch {
        slot: u32,
    },
}

/// The compiler's state for one stage.
pub(crate) struct Cx<'m> {
    pub p: &'m Parsed,
    pub m: &'m naga::Module,
    pub stage: Stage,
    pub opts: Options,
    pub code: Vec<Inst>,
    /// The prologue: hoisted uniform-only instructions, run once per bind.
    pub pre: Vec<Inst>,
    pub cands: Vec<Reg>,
    pub ext: Vec<u32>,
    pub nregs: u32,
    pub pinned: Vec<bool>,
    /// Register → constant word, for folding.
    pub konst: HashMap<Reg, u32>,
    const_regs: HashMap<u32, Reg>,
    pub globals: HashMap<Handle<naga::GlobalVariable>, Val>,
    pub samplers: Vec<String>,
    pub constructs: Vec<Construct>,
    /// Slots in use (the next construct's first slot).
    pub depth: u32,
    pub max_slots: u32,
    pub calls: Vec<Handle<naga::Function>>,
    pub sites: Vec<Site>,
    pub loops: Vec<(usize, usize)>,
    pub used: Used,
    /// Globals that are uniforms (writes are refused).
    pub uniform_globals: HashSet<Handle<naga::GlobalVariable>>,
    /// Per register: its value depends only on uniforms and constants
    /// (and it is written once, or never).
    pub uniform: Vec<bool>,
    /// Rebound variables: home register → the register holding its value.
    pub vals: BTreeMap<Reg, Reg>,
    /// Variable home registers → the function frame that owns them.
    pub owner: HashMap<Reg, u32>,
    /// `Exit` and `Kill` instructions emitted so far.
    pub exits: u64,
}

impl<'m> Cx<'m> {
    /// A fresh virtual register.
    pub fn reg(&mut self) -> Result<Reg, ShaderError> {
        let r = self.nregs;
        self.nregs += 1;
        self.pinned.push(false);
        self.uniform.push(false);
        if self.nregs as usize > limits::MAX_REGISTERS * 16 {
            return Err(self.fail(Span::default(), "program too large (registers)"));
        }
        Ok(r)
    }
    pub fn regs(&mut self, n: usize) -> Result<Vec<Reg>, ShaderError> {
        (0..n).map(|_| self.reg()).collect()
    }
    fn pinned_regs(&mut self, n: usize) -> Result<Vec<Reg>, ShaderError> {
        let r = self.regs(n)?;
        for &x in &r {
            self.pinned[x as usize] = true;
        }
        Ok(r)
    }
    /// Registers a uniform is bound into (pinned; never written by the code).
    fn uniform_regs(&mut self, n: usize) -> Result<Vec<Reg>, ShaderError> {
        let r = self.pinned_regs(n)?;
        for &x in &r {
            self.uniform[x as usize] = true;
        }
        Ok(r)
    }
    /// The register holding constant word `w` (one per distinct word).
    pub fn konst(&mut self, w: u32) -> Reg {
        if let Some(&r) = self.const_regs.get(&w) {
            return r;
        }
        let r = self.nregs;
        self.nregs += 1;
        self.pinned.push(true);
        self.uniform.push(true);
        self.konst.insert(r, w);
        self.const_regs.insert(w, r);
        r
    }
    pub fn kf(&mut self, x: f32) -> Reg {
        self.konst(x.to_bits())
    }
    pub fn emit(&mut self, i: Inst) -> Result<usize, ShaderError> {
        if self.code.len() >= limits::MAX_INSTRUCTIONS {
            return Err(self.fail(
                Span::default(),
                format!(
                    "program too large (more than {} instructions after inlining)",
                    limits::MAX_INSTRUCTIONS
                ),
            ));
        }
        if matches!(i, Inst::Exit { .. } | Inst::Kill { .. }) {
            self.exits += 1;
        }
        self.code.push(i);
        Ok(self.code.len() - 1)
    }
    /// `op` on one component, folded when every operand is a constant.
    pub fn alu(&mut self, op: Alu, args: &[Reg]) -> Result<Reg, ShaderError> {
        let a = args[0];
        let b = *args.get(1).unwrap_or(&a);
        let c = *args.get(2).unwrap_or(&a);
        debug_assert_eq!(args.len(), op.arity());
        if let (Some(&x), Some(&y), Some(&z)) =
            (self.konst.get(&a), self.konst.get(&b), self.konst.get(&c))
        {
            return Ok(self.konst(op.eval(x, y, z)));
        }
        let d = self.reg()?;
        self.emit_value(Inst::Alu { op, d, a, b, c }, &[a, b, c], &[d])?;
        Ok(d)
    }
    /// Emits an instruction that computes `outs` from `ins` and nothing
    /// else: into the prologue when every input is uniform (and hoisting
    /// is on), then the outputs are uniform too.
    pub fn emit_value(&mut self, i: Inst, ins: &[Reg], outs: &[Reg]) -> Result<(), ShaderError> {
        if self.opts.hoist_uniforms && ins.iter().all(|&r| self.uniform[r as usize]) {
            if self.pre.len() + self.code.len() >= limits::MAX_INSTRUCTIONS {
                return Err(self.fail(Span::default(), "program too large (instructions)"));
            }
            self.pre.push(i);
            for &o in outs {
                self.uniform[o as usize] = true;
            }
            return Ok(());
        }
        self.emit(i)?;
        Ok(())
    }
    /// A fresh copy of `a` (for loads: the variable may change later).
    pub fn copy(&mut self, a: Reg) -> Result<Reg, ShaderError> {
        if let Some(r) = self.read_direct(a) {
            return Ok(r);
        }
        if self.konst.contains_key(&a) {
            return Ok(a);
        }
        let d = self.reg()?;
        self.emit(Inst::Copy { d, a })?;
        Ok(d)
    }
    pub fn fail(&self, span: Span, msg: impl Into<String>) -> ShaderError {
        self.p.error(span, msg)
    }
    /// Opens a construct using `n` slots; returns its first slot.
    pub fn open(&mut self, n: u32) -> Result<u32, ShaderError> {
        let s = self.depth;
        self.depth += n;
        self.max_slots = self.max_slots.max(self.depth);
        if self.depth as usize > limits::MAX_CONTROL_DEPTH * 3 {
            return Err(self.fail(Span::default(), "control flow nested too deeply"));
        }
        Ok(s)
    }
    /// The deepest slot in use.
    pub fn top(&self) -> u32 {
        self.depth - 1
    }
}

/// Compiles the (single) entry point of a parsed stage.
pub(crate) fn compile(p: &Parsed, stage: Stage, opts: Options) -> Result<Compiled, ShaderError> {
    let m = &p.module;
    let ep = m
        .entry_points
        .first()
        .ok_or_else(|| p.error(Span::default(), "missing entry point `main`"))?;
    let mut cx = Cx {
        p,
        m,
        stage,
        opts,
        code: Vec::new(),
        pre: Vec::new(),
        cands: Vec::new(),
        ext: Vec::new(),
        nregs: 0,
        pinned: Vec::new(),
        konst: HashMap::new(),
        const_regs: HashMap::new(),
        globals: HashMap::new(),
        samplers: p.rw.samplers.clone(),
        constructs: Vec::new(),
        depth: 0,
        max_slots: 0,
        calls: Vec::new(),
        sites: Vec::new(),
        loops: Vec::new(),
        used: Used::default(),
        uniform_globals: HashSet::new(),
        uniform: Vec::new(),
        vals: BTreeMap::new(),
        owner: HashMap::new(),
        exits: 0,
    };
    let (mut uniforms, blocks) = globals::globals(&mut cx)?;
    // inputs: the entry wrapper's arguments
    let mut inputs = Vec::new();
    for arg in &ep.function.arguments {
        let name = arg.name.clone().unwrap_or_default();
        let ty = GlslType::from_naga(m, arg.ty)
            .map_err(|e| cx.fail(Span::default(), format!("input `{name}`: {e}")))?;
        let binding = arg
            .binding
            .clone()
            .ok_or_else(|| cx.fail(Span::default(), format!("input `{name}` has no binding")))?;
        let regs = cx.pinned_regs(ty.components())?;
        inputs.push(Io {
            name,
            ty,
            binding,
            regs,
        });
    }
    let args: Vec<Val> = inputs.iter().map(|io| Val::Regs(io.regs.clone())).collect();
    let out_val =
        stmt::inline_function(&mut cx, &ep.function, p.info.get_entry_point(0), args, None)?;
    // outputs: the members of the wrapper's result struct, left in the
    // registers that hold them (live to the end: see `Inst::Live`)
    let mut outputs = Vec::new();
    if let (Some(res), Some(Val::Regs(vals))) = (&ep.function.result, out_val) {
        let members = match &m.types[res.ty].inner {
            naga::TypeInner::Struct { members, .. } => members.clone(),
            _ => Vec::new(),
        };
        let mut at = 0;
        for mem in members {
            let ty = GlslType::from_naga(m, mem.ty).map_err(|e| cx.fail(Span::default(), e))?;
            let n = ty.components();
            let regs = vals[at..at + n].to_vec();
            at += n;
            let binding = mem
                .binding
                .clone()
                .ok_or_else(|| cx.fail(Span::default(), "output without binding"))?;
            outputs.push(Io {
                name: mem.name.clone().unwrap_or_default(),
                ty,
                binding,
                regs,
            });
        }
    }
    let live: Vec<Reg> = outputs
        .iter()
        .flat_map(|o| o.regs.iter().copied())
        .collect();
    let args = cx.ext.len() as u32;
    cx.ext.extend(&live);
    cx.emit(Inst::Live {
        args,
        n: live.len() as u32,
    })?;
    for u in &mut uniforms {
        u.active = cx.used.read_globals.contains(&u.key);
    }
    if opts.fuse {
        let n = cx.nregs as usize;
        fuse::fuse([&mut cx.pre, &mut cx.code], &mut cx.ext, &mut cx.cands, n);
    }
    let code = regalloc::finish(&mut cx, &mut inputs, &mut outputs, &mut uniforms)?;
    code.check()
        .map_err(|e| cx.fail(Span::default(), format!("internal error: {e}")))?;
    Ok(Compiled {
        code,
        inputs,
        outputs,
        uniforms,
        samplers: cx.samplers.clone(),
        used: cx.used,
        blocks,
    })
}

impl Place {
    pub fn whole(regs: Vec<Reg>) -> Place {
        let len = regs.len() as u32;
        Place {
            root: Rc::new(regs),
            offsets: vec![0],
            idx: None,
            len,
        }
    }
}

/// The scalar kind of a numeric type's components (vectors, matrices, scalars).
pub(crate) fn scalar_kind(inner: &naga::TypeInner) -> Option<ScalarKind> {
    use naga::TypeInner as T;
    let s = match inner {
        T::Scalar(s) | T::Vector { scalar: s, .. } | T::Matrix { scalar: s, .. } => *s,
        T::ValuePointer { scalar, .. } => *scalar,
        _ => return None,
    };
    Some(match s.kind {
        naga::ScalarKind::Float | naga::ScalarKind::AbstractFloat => ScalarKind::Float,
        naga::ScalarKind::Sint | naga::ScalarKind::AbstractInt => ScalarKind::Int,
        naga::ScalarKind::Uint => ScalarKind::Uint,
        naga::ScalarKind::Bool => ScalarKind::Bool,
    })
}

/// Components of a type (0 for opaque types).
pub(crate) fn type_size(m: &naga::Module, inner: &naga::TypeInner) -> usize {
    use naga::TypeInner as T;
    match inner {
        T::Scalar(_) | T::Atomic(_) => 1,
        T::Vector { size, .. } => *size as usize,
        T::Matrix { columns, rows, .. } => *columns as usize * *rows as usize,
        T::Array {
            base,
            size: naga::ArraySize::Constant(n),
            ..
        } => type_size(m, &m.types[*base].inner) * n.get() as usize,
        T::Struct { members, .. } => members
            .iter()
            .map(|mm| type_size(m, &m.types[mm.ty].inner))
            .sum(),
        T::Pointer { base, .. } => type_size(m, &m.types[*base].inner),
        T::ValuePointer { size: Some(s), .. } => *s as usize,
        T::ValuePointer { size: None, .. } => 1,
        _ => 0,
    }
}
