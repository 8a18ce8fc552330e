//! The commands behind the `glint` binary, one per file, each with its
//! clap arguments: [`render`] (one backend), [`both`] (`render --backend
//! both`), [`default`] (no command), [`compare`], [`merge`], [`gallery`],
//! [`bench`]. [`job`] is what `render` and `both` share (the scene loaded,
//! the settings layered, everything checkable checked before the render),
//! [`report`] what the commands print, [`out`] the checked writes to
//! stdout and stderr, [`signals`] the clean-up on SIGINT, SIGTERM and
//! SIGHUP, [`scenes`] the gallery scenes built into the binary.

pub mod bench;
pub mod both;
pub mod compare;
pub mod default;
pub mod gallery;
mod gallery_oracle;
mod gallery_programs;
pub mod job;
pub mod merge;
pub mod out;
pub mod render;
pub mod report;
pub mod scenes;
pub mod signals;

use std::process::ExitCode;

/// Exit status of a command that did what it was asked.
pub const EXIT_OK: u8 = 0;
/// Exit status of bad input, a refused limit or a failed read or write.
pub const EXIT_BAD_INPUT: u8 = 1;
/// Exit status of bad usage (clap's, for an unknown flag or value).
#[allow(dead_code)]
pub const EXIT_USAGE: u8 = 2;
/// Exit status of a comparison that failed (`compare`, `--backend both`).
pub const EXIT_DIFFERENT: u8 = 3;

/// How a command that ran to its end came out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// It did its work (a comparison passed).
    Done,
    /// A comparison found the images different beyond the bounds.
    Different,
}

impl Outcome {
    /// [`EXIT_OK`] or [`EXIT_DIFFERENT`].
    pub fn exit_code(self) -> ExitCode {
        match self {
            Outcome::Done => ExitCode::from(EXIT_OK),
            Outcome::Different => ExitCode::from(EXIT_DIFFERENT),
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn usage_errors_are_clap_s_exit_status() {
        assert_eq!(
            super::EXIT_USAGE as i32,
            clap::Error::new(clap::error::ErrorKind::UnknownArgument).exit_code()
        );
    }
}
