//! Helpers shared by the integration tests, in one place:
//! - `reference`: an independent f64 reference of the shading contract
//!   and small scene builders (re-exported here);
//! - `images`: [`assert_images_close`], the one image assertion, which
//!   leaves actual / expected / difference images under
//!   `out/test-failures/<name>/` when it fails;
//! - `texture`: texture builders and lookups for the texture tests;
//! - `oracle`: the GL oracle's Python, probe, case generator, batch and
//!   the `glint render` call its checks read (tests/gl_oracle*.rs).
//!
//! Each test file includes this with `mod common;` and uses what it needs.
#![allow(dead_code, unused_imports)]

pub mod images;
pub mod oracle;
pub mod reference;
pub mod texture;

pub use images::{Agreement, assert_images_close, crop, failure_dir, write_failure_images};
pub use reference::*;
