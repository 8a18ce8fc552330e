//! Errors: one line each, `path:line:col: message`.
//!
//! Positions are the user's own: the rewrite (see the `rewrite` module)
//! keeps every line where it was and records each edit, so an offset in
//! the text naga parsed maps back to the user's byte, whose line and
//! column (1-based; the column counts characters) are printed here.

use std::fmt;

/// A shader that does not compile, link, bind or run. `Display` is one line
/// `path:line:col: message` (or `path: message` when no position applies).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ShaderError {
    /// The path given in the [`crate::Source`] (for messages only).
    pub path: String,
    /// 1-based line in the user's source; 0 when there is no position.
    pub line: u32,
    /// 1-based column (characters) in that line; 0 when there is no position.
    pub col: u32,
    /// What is wrong, without the position.
    pub message: String,
}

impl ShaderError {
    pub(crate) fn new(path: &str, pos: Option<(u32, u32)>, message: impl Into<String>) -> Self {
        let (line, col) = pos.unwrap_or((0, 0));
        ShaderError {
            path: path.to_string(),
            line,
            col,
            message: message.into(),
        }
    }
}

impl fmt::Display for ShaderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            write!(f, "{}: {}", self.path, self.message)
        } else {
            write!(
                f,
                "{}:{}:{}: {}",
                self.path, self.line, self.col, self.message
            )
        }
    }
}

impl std::error::Error for ShaderError {}

/// A uniform binding that does not fit the program (see [`crate::Program::bind`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BindError {
    /// The uniform's name.
    pub uniform: String,
    /// What is wrong, e.g. "expected vec3, got float".
    pub message: String,
}

impl fmt::Display for BindError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "uniform `{}`: {}", self.uniform, self.message)
    }
}

impl std::error::Error for BindError {}

/// Line and column (1-based, columns in characters) of byte `offset` in `text`.
pub(crate) fn line_col(text: &str, offset: usize) -> (u32, u32) {
    let offset = offset.min(text.len());
    let mut off = offset;
    while !text.is_char_boundary(off) {
        off -= 1;
    }
    let before = &text[..off];
    let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |p| p + 1);
    let col = before[line_start..].chars().count() + 1;
    (line as u32, col as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_and_positions() {
        let e = ShaderError::new("a.frag", Some((3, 7)), "unsupported: sampler3D");
        assert_eq!(e.to_string(), "a.frag:3:7: unsupported: sampler3D");
        let e = ShaderError::new("a.frag", None, "empty source");
        assert_eq!(e.to_string(), "a.frag: empty source");
        assert_eq!(line_col("ab\ncd\nef", 4), (2, 2));
        assert_eq!(line_col("x", 0), (1, 1));
    }
}
