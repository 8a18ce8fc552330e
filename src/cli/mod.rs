//! The commands behind the `glint` binary.

pub mod merge;
pub mod render;
