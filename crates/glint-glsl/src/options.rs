//! Optimization switches: every combination gives bit-identical results
//! (the tests compare them); turning them off gives the straightforward
//! program, for checking and for measuring what each one buys.

/// How a program is compiled and run. [`Options::default`] turns
/// everything on; [`Options::straightforward`] turns everything off.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Options {
    /// Keep variables in the registers of the values stored to them while
    /// control flow has not diverged, instead of copying every store and
    /// load (naga's IR stores every local, input and output).
    pub promote_variables: bool,
    /// Compute expressions that depend only on uniforms and constants once
    /// per bind (when a [`crate::Runner`] is made), not per batch.
    pub hoist_uniforms: bool,
    /// Fused instructions: sums of products (`dot`, matrix × vector rows,
    /// `a * b + c`), `x - a * b`, `normalize`; same operations, same order.
    pub fuse: bool,
    /// Run the lane loops with AVX2 where the CPU has it (x86-64); the
    /// operations are IEEE-exact either way, so results do not change.
    pub wide_kernels: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            promote_variables: true,
            hoist_uniforms: true,
            fuse: true,
            wide_kernels: true,
        }
    }
}

impl Options {
    /// Every optimization off: one instruction per scalar operation, every
    /// variable access a copy, every uniform expression per batch.
    pub fn straightforward() -> Self {
        Options {
            promote_variables: false,
            hoist_uniforms: false,
            fuse: false,
            wide_kernels: false,
        }
    }
}
