//! Documented limits, checked before anything is allocated or parsed.
//!
//! naga's GLSL parser is recursive descent, so bracket nesting and runs of
//! prefix operators are bounded before it sees the text (and parsing runs
//! on a thread with a large stack as a second guard). Arrays and the
//! register file are bounded so that a hostile declaration cannot make the
//! compiler allocate without limit.

/// Largest accepted source text per stage.
pub const MAX_SOURCE_BYTES: usize = 4 << 20;
/// Deepest nesting of `(`, `[` and `{` together, and the longest run of
/// prefix operators (`- - - x`).
pub const MAX_NESTING: usize = 96;
/// Most tokens in one top-level declaration (a function, a global) after
/// macro expansion: naga's front end takes time quadratic in a function's
/// length (see `rewrite/expansion.rs`).
pub const MAX_EXPANDED_TOKENS_PER_ITEM: usize = 16_384;
/// Most tokens in one stage after macro expansion (4 MiB of source holds
/// at most about this many without macros).
pub const MAX_EXPANDED_TOKENS: usize = 1 << 22;
/// Deepest bracket nesting after macro expansion.
pub const MAX_EXPANDED_NESTING: usize = 256;
/// Largest array length in a declaration.
pub const MAX_ARRAY_LEN: usize = 4096;
/// Most scalar components in one variable (an array of 1024 vec4s).
pub const MAX_VARIABLE_COMPONENTS: usize = 4096;
/// Most flat instructions in one compiled stage (after inlining).
pub const MAX_INSTRUCTIONS: usize = 1 << 20;
/// Most registers in one compiled stage (each holds one scalar for every lane).
pub const MAX_REGISTERS: usize = 65_000;
/// Deepest nesting of inlined calls and control flow.
pub const MAX_CONTROL_DEPTH: usize = 200;
/// Default instruction budget per batch execution (see [`crate::Program::set_budget`]).
pub const DEFAULT_BUDGET: u64 = 1 << 24;
/// Stack size of the thread that runs naga's parser and validator.
pub const PARSE_STACK_BYTES: usize = 256 << 20;
