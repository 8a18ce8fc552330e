//! The commands behind the `glint` binary.

pub mod compare;
pub mod render;
