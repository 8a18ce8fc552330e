//! A small GLSL tokenizer for the source rewrite (not a parser).
//!
//! It yields identifiers, numbers, punctuation and whole preprocessor
//! lines with their byte ranges, and skips whitespace and comments. The
//! rewrite only needs token boundaries: it edits tokens in place and never
//! touches the whitespace between them, which is what keeps every line
//! number of the user's source intact.

/// The kind of one token.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Tok {
    Ident,
    Number,
    /// One punctuation character, or a two-character operator.
    Punct,
    /// A whole preprocessor line (from `#` to the end of the line,
    /// continuation lines included).
    Directive,
}

/// One token: its kind and its byte range in the source.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Token {
    pub kind: Tok,
    pub start: usize,
    pub end: usize,
}

impl Token {
    pub fn text<'a>(&self, src: &'a str) -> &'a str {
        &src[self.start..self.end]
    }
}

/// A character the lexer refuses, with its byte offset.
#[derive(Debug)]
pub(crate) struct BadChar {
    pub offset: usize,
    pub ch: char,
}

/// Tokenizes `src`. Control characters other than tab, newline, carriage
/// return, vertical tab and form feed (NUL among them) are refused, as is
/// any non-ASCII character outside comments.
pub(crate) fn tokenize(src: &str) -> Result<Vec<Token>, BadChar> {
    let b = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let mut line_start = true; // only whitespace since the last newline
    while i < b.len() {
        let c = b[i];
        match c {
            b'\n' => {
                line_start = true;
                i += 1;
            }
            b' ' | b'\t' | b'\r' | 0x0b | 0x0c => i += 1,
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i < b.len() && !(b[i] == b'*' && b.get(i + 1) == Some(&b'/')) {
                    i += 1;
                }
                i = (i + 2).min(b.len());
            }
            b'#' if line_start => {
                let start = i;
                while i < b.len() && b[i] != b'\n' {
                    if b[i] == b'\\' && b.get(i + 1) == Some(&b'\n') {
                        i += 1;
                    }
                    i += 1;
                }
                out.push(Token {
                    kind: Tok::Directive,
                    start,
                    end: i,
                });
            }
            _ if c.is_ascii_alphabetic() || c == b'_' => {
                let start = i;
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                    i += 1;
                }
                out.push(Token {
                    kind: Tok::Ident,
                    start,
                    end: i,
                });
                line_start = false;
            }
            _ if c.is_ascii_digit()
                || (c == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit)) =>
            {
                let start = i;
                while i < b.len() {
                    let d = b[i];
                    let exp_sign = (d == b'+' || d == b'-')
                        && matches!(b[i - 1], b'e' | b'E')
                        && !src[start..i].starts_with("0x");
                    if d.is_ascii_alphanumeric() || d == b'.' || exp_sign {
                        i += 1;
                    } else {
                        break;
                    }
                }
                out.push(Token {
                    kind: Tok::Number,
                    start,
                    end: i,
                });
                line_start = false;
            }
            _ if c.is_ascii_graphic() => {
                let two = [
                    b"++", b"--", b"&&", b"||", b"^^", b"==", b"!=", b"<=", b">=", b"<<", b">>",
                    b"+=", b"-=", b"*=", b"/=",
                ];
                let len = if two.iter().any(|t| b[i..].starts_with(&t[..])) {
                    2
                } else {
                    1
                };
                out.push(Token {
                    kind: Tok::Punct,
                    start: i,
                    end: i + len,
                });
                i += len;
                line_start = false;
            }
            _ => {
                let ch = src[i..].chars().next().unwrap_or('\0');
                return Err(BadChar { offset: i, ch });
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_and_directives() {
        let src = "#version 100\n// c\nuniform vec3 a; /* x\ny */ float b=1.5e-3;\n  #define X 1\n";
        let t = tokenize(src).unwrap();
        let texts: Vec<&str> = t.iter().map(|t| t.text(src)).collect();
        assert_eq!(
            texts,
            [
                "#version 100",
                "uniform",
                "vec3",
                "a",
                ";",
                "float",
                "b",
                "=",
                "1.5e-3",
                ";",
                "#define X 1"
            ]
        );
        assert_eq!(t[0].kind, Tok::Directive);
        assert_eq!(t[10].kind, Tok::Directive);
    }

    #[test]
    fn refuses_nul() {
        let e = tokenize("float a;\0").unwrap_err();
        assert_eq!((e.offset, e.ch), (8, '\0'));
    }
}
