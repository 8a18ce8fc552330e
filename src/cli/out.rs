//! Checked writes to stdout and stderr. `print!` and `eprint!` panic when
//! the stream is closed or the disk full (and Rust ignores SIGPIPE, so a
//! closed pipe is an error, EPIPE): every line glint prints goes through
//! here and a failure becomes an error, exit status 1.

use std::io::Write;

use glint::{Error, Result};

/// Writes `text` and a newline to stdout.
pub fn line(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{text}")
        .and_then(|_| out.flush())
        .map_err(|e| Error::Invalid(format!("cannot write to standard output: {e}")))
}

/// Writes `text` (its own newlines included) to stdout.
pub fn text(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|_| out.flush())
        .map_err(|e| Error::Invalid(format!("cannot write to standard output: {e}")))
}

/// Writes `text` and a newline to stderr.
pub fn err_line(text: &str) -> Result<()> {
    let mut err = std::io::stderr().lock();
    writeln!(err, "{text}")
        .and_then(|_| err.flush())
        .map_err(|e| Error::Invalid(format!("cannot write to standard error: {e}")))
}

/// Writes `text` and a newline to stderr, ignoring a failure: for the last
/// message of a command that is failing already.
pub fn last_words(text: &str) {
    let mut err = std::io::stderr().lock();
    let _ = writeln!(err, "{text}").and_then(|_| err.flush());
}
