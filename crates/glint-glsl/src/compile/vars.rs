//! Variable promotion: a variable kept in the register of the value last
//! stored to it, instead of a copy per store and per load.
//!
//! naga's IR keeps every local, every stage input and output, and every
//! function result in a variable, so a straight shader is mostly stores
//! and loads. Each variable has *home* registers; a masked `Store` writes
//! them in the current lanes only, which is what divergent control flow
//! needs. While nothing has diverged, though, the lanes executing a store
//! include every lane that will ever read the variable, so the store can
//! instead *rebind* the variable to the stored value's register (which is
//! written once and never changes): later loads read that register, and
//! no instruction runs.
//!
//! The rule ([`Cx::can_promote`]): a store to a variable owned by function
//! frame `o` (0 for globals and stage outputs) is a rebinding when no
//! `if`, loop or `switch` is open inside frame `o`, and no function frame
//! deeper than `o` has had lanes return early (then those lanes, which see
//! the variable again after the call, keep their old value). A `discard`
//! does not count: discarded lanes never run again and their results are
//! ignored. Before any `if`, loop or `switch` starts, every rebound
//! variable is written back to its home registers (one `Copy` each,
//! [`Cx::materialize_all`]); before an indexed access, the indexed
//! variable's components are.

use super::{Construct, Cx};
use crate::code::{Inst, Reg};
use crate::error::ShaderError;

impl Cx<'_> {
    /// The number of function frames open (the current frame's number).
    pub fn frame(&self) -> u32 {
        self.constructs
            .iter()
            .filter(|c| matches!(c, Construct::Func { .. }))
            .count() as u32
    }

    /// Registers `regs` are a variable's home, owned by frame `owner`.
    pub fn set_home(&mut self, regs: &[Reg], owner: u32) {
        for &r in regs {
            self.owner.insert(r, owner);
        }
    }

    /// Whether a store to home register `home` may rebind it (module docs).
    pub fn can_promote(&self, home: Reg) -> bool {
        if !self.opts.promote_variables {
            return false;
        }
        let Some(&owner) = self.owner.get(&home) else {
            return false;
        };
        let mut frame = 0;
        for c in &self.constructs {
            match c {
                Construct::Func { diverged, .. } => {
                    frame += 1;
                    if frame > owner && *diverged {
                        return false;
                    }
                }
                _ if frame >= owner => return false,
                _ => {}
            }
        }
        true
    }

    /// The register a read of home register `r` should use without a copy:
    /// its rebound value, or `r` itself when `r` never changes (constants,
    /// uniforms, hoisted values).
    pub fn read_direct(&self, r: Reg) -> Option<Reg> {
        if let Some(&v) = self.vals.get(&r) {
            return Some(v);
        }
        (self.opts.promote_variables && self.uniform[r as usize]).then_some(r)
    }

    /// `home = a` in the current lanes: a rebinding when allowed, else a
    /// masked store.
    pub fn write_var(&mut self, home: Reg, a: Reg) -> Result<(), ShaderError> {
        if self.can_promote(home) {
            self.vals.insert(home, a);
            return Ok(());
        }
        self.materialize(home)?;
        self.emit(Inst::Store { d: home, a })?;
        Ok(())
    }

    /// Writes a rebound variable component back to its home register.
    pub fn materialize(&mut self, home: Reg) -> Result<(), ShaderError> {
        if let Some(v) = self.vals.remove(&home) {
            self.emit(Inst::Copy { d: home, a: v })?;
        }
        Ok(())
    }

    /// Writes every rebound variable back (before control flow starts).
    pub fn materialize_all(&mut self) -> Result<(), ShaderError> {
        let vals = std::mem::take(&mut self.vals);
        for (d, a) in vals {
            self.emit(Inst::Copy { d, a })?;
        }
        Ok(())
    }

    /// Forgets the bindings of variables owned by frame `frame` or deeper
    /// (the function has ended; nothing reads them again).
    pub fn end_frame(&mut self, frame: u32) {
        let owner = &self.owner;
        self.vals
            .retain(|h, _| owner.get(h).is_none_or(|&o| o < frame));
    }

    /// Marks the frame that lanes leave by an early `return` as diverged.
    pub fn mark_diverged(&mut self) {
        if let Some(Construct::Func { diverged, .. }) = self
            .constructs
            .iter_mut()
            .rev()
            .find(|c| matches!(c, Construct::Func { .. }))
        {
            *diverged = true;
        }
    }
}
