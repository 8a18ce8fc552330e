//! The commands behind the `glint` binary.

pub mod bench;
pub mod compare;
pub mod gallery;
pub mod merge;
pub mod render;
