//! Uniform blocks (a binding added; std140) and the injected
//! `matrixCompMult` definitions.

use super::RewriteError;
use super::{Rw, err};
use crate::Dialect;
use crate::lex::Tok;

impl Rw<'_> {
    /// `[layout(…)] uniform Block { members } [instance];` (head: the
    /// tokens before `{` at `open`): gets a `binding` (naga requires one;
    /// the layout is std140 either way). Returns the index after `}`.
    pub(super) fn uniform_block(
        &mut self,
        head: &[usize],
        open: usize,
    ) -> Result<usize, RewriteError> {
        let at = self.start(head[0]);
        if self.dialect == Dialect::Es100 {
            return err(at, "uniform blocks need #version 300 es or later");
        }
        let words: Vec<&str> = head.iter().map(|&k| self.text(k)).collect();
        if let Some(w) = words
            .iter()
            .find(|w| matches!(**w, "row_major" | "packed" | "shared" | "std430"))
        {
            return err(
                at,
                format!("unsupported: `{w}` uniform block layout (std140 is)"),
            );
        }
        let b = self.next_binding;
        self.next_binding += 1;
        match words.iter().position(|w| *w == "layout") {
            Some(l) => {
                if !words.contains(&"binding") {
                    let close =
                        (l..head.len())
                            .find(|&c| words[c] == ")")
                            .ok_or_else(|| RewriteError {
                                offset: at,
                                message: "unclosed layout(".into(),
                            })?;
                    self.insert_before(head[close], format!(", binding = {b}"));
                }
            }
            None => self.insert_before(head[0], format!("layout(binding = {b}) ")),
        }
        let close = self.skip_braces(open)?;
        for k in open + 1..close {
            self.check_ident(k, false)?;
        }
        if self
            .toks
            .get(close + 1)
            .is_some_and(|t| t.kind == Tok::Ident)
            && self.text(close + 2) == "["
        {
            return err(
                self.start(close + 1),
                "unsupported: arrays of uniform blocks",
            );
        }
        Ok(close + 1)
    }
}

/// `matrixCompMult` for every float matrix type: column times column
/// (componentwise), one rounding per component as GLSL defines it.
pub(super) fn comp_mult_definitions() -> String {
    let mut out = String::new();
    for c in 2..=4 {
        for r in 2..=4 {
            let ty = if c == r {
                format!("mat{c}")
            } else {
                format!("mat{c}x{r}")
            };
            let cols: Vec<String> = (0..c).map(|i| format!("a[{i}] * b[{i}]")).collect();
            out.push_str(&format!(
                "{ty} glint_matrixCompMult({ty} a, {ty} b) {{ return {ty}({}); }} ",
                cols.join(", ")
            ));
        }
    }
    out
}
