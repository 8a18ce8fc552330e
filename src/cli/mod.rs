//! The commands behind the `glint` binary.

pub mod render;
