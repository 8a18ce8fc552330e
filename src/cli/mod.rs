//! The commands behind the `glint` binary, one per file, each with its
//! clap arguments: [`render`] (one backend), [`both`] (`render --backend
//! both`), [`default`] (no command), [`compare`], [`merge`], [`gallery`],
//! [`bench`]. [`job`] is what `render` and `both` share (the scene loaded
//! and the settings layered), [`report`] what the commands print.

pub mod bench;
pub mod both;
pub mod compare;
pub mod default;
pub mod gallery;
pub mod job;
pub mod merge;
pub mod render;
pub mod report;
