//! Hostile input bounded before naga sees the text (see [`crate::limits`]).

use super::{RewriteError, err};
use crate::lex::{Tok, Token};
use crate::limits;

/// Bounds what would make naga's recursive-descent parser recurse deeply,
/// and array sizes, before naga sees the text.
pub(super) fn check_hostile(src: &str, toks: &[Token]) -> Result<(), RewriteError> {
    let mut depth = 0usize;
    let mut unary_run = 0usize;
    for (i, t) in toks.iter().enumerate() {
        let s = t.text(src);
        match s {
            "(" | "[" | "{" => {
                depth += 1;
                if depth > limits::MAX_NESTING {
                    return err(
                        t.start,
                        format!("brackets nested deeper than {}", limits::MAX_NESTING),
                    );
                }
            }
            ")" | "]" | "}" => depth = depth.saturating_sub(1),
            _ => {}
        }
        if matches!(s, "-" | "+" | "!" | "~" | "++" | "--") {
            unary_run += 1;
            if unary_run > limits::MAX_NESTING {
                return err(
                    t.start,
                    format!("more than {} operators in a row", limits::MAX_NESTING),
                );
            }
        } else {
            unary_run = 0;
        }
        if s == "[" && t.kind == Tok::Punct {
            if let (Some(n), Some(close)) = (toks.get(i + 1), toks.get(i + 2)) {
                if n.kind == Tok::Number && close.text(src) == "]" {
                    let digits = n.text(src).trim_end_matches(['u', 'U']);
                    let big = digits
                        .parse::<u64>()
                        .map_or(digits.len() > 6, |v| v > limits::MAX_ARRAY_LEN as u64);
                    if big {
                        return err(
                            n.start,
                            format!(
                                "array size {digits} exceeds the limit {}",
                                limits::MAX_ARRAY_LEN
                            ),
                        );
                    }
                }
            }
        }
    }
    Ok(())
}
