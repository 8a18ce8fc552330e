//! The one error type of the crate.
//!
//! Every error names its culprit: the file, and inside it the key (with its
//! line) or the glTF item, and why it was refused. The binary prints the
//! `Display` form on one line and exits non-zero.

use std::fmt;
use std::path::{Path, PathBuf};

/// Where in an input file a problem sits.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The file that holds the problem (or a pseudo-name such as `<embedded>`).
    pub file: PathBuf,
    /// 1-based line number, where the input has lines.
    pub line: Option<usize>,
    /// The key path (`lights[2].diffuse`) or glTF item (`accessors[3]`).
    pub item: String,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if !self.item.is_empty() {
            write!(f, ": {}", self.item)?;
        }
        Ok(())
    }
}

/// Everything that can go wrong in glint.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scene or model file is malformed or holds a bad value.
    #[error("{at}: {message}")]
    Input {
        /// Where the problem is.
        at: Location,
        /// Why it was refused.
        message: String,
    },
    /// Reading or writing a file failed.
    #[error("{}: {message}: {source}", path.display())]
    Io {
        /// The file or folder involved.
        path: PathBuf,
        /// What glint was doing.
        message: String,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// Settings or a request that cannot be carried out.
    #[error("{0}")]
    Invalid(String),
}

impl Error {
    /// An input error at a file, line and item.
    pub fn input(
        file: &Path,
        line: Option<usize>,
        item: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Error::Input {
            at: Location {
                file: file.to_path_buf(),
                line,
                item: item.into(),
            },
            message: message.into(),
        }
    }

    /// An I/O error on a path.
    pub fn io(path: &Path, message: impl Into<String>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.to_path_buf(),
            message: message.into(),
            source,
        }
    }
}

/// Result with the crate's error.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl From<crate::settings::InvalidSettings> for Error {
    fn from(e: crate::settings::InvalidSettings) -> Self {
        Error::Invalid(e.0)
    }
}
