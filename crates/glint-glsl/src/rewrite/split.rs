//! Matrix and array varyings, which naga refuses as stage inputs and
//! outputs, split into one vector (or scalar) varying per column or
//! element.
//!
//! `out mat3 m;` (or `varying mat3 m;`, `flat out float a[2];`) becomes
//! the plain global `mat3 m;` followed, on the same line, by
//! `layout(location = L) out vec3 glint_v_m_0; …`; the user's `main` is
//! renamed `glint_main`, and a `main` injected after the last token calls
//! it and then copies the global into the parts (vertex shader) or first
//! copies the parts into the global (fragment shader). The reflection
//! merges the parts back into one varying (`reflect::link`), so the
//! caller sees `m` as a mat3 of 9 components, column after column.

use super::{QUALIFIERS, RewriteError, Rw, err};
use crate::Stage;
use crate::types::GlslType;

/// A varying split into `parts` columns (`matrix`) or elements.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Split {
    pub name: String,
    pub parts: usize,
    pub matrix: bool,
}

impl Split {
    pub fn part(&self, k: usize) -> String {
        format!("glint_v_{}_{k}", self.name)
    }
    /// The varying's type, from the type of one part.
    pub fn whole(&self, part: &GlslType) -> GlslType {
        if self.matrix {
            GlslType::Matrix {
                columns: self.parts as u8,
                rows: part.components() as u8,
            }
        } else {
            GlslType::Array(Box::new(part.clone()), self.parts as u32)
        }
    }
    /// `(split, k)` when `io` is part `k` of one of `splits`.
    pub fn find<'a>(splits: &'a [Split], io: &str) -> Option<(&'a Split, usize)> {
        splits
            .iter()
            .find_map(|s| (0..s.parts).find(|&k| s.part(k) == io).map(|k| (s, k)))
    }
}

const INTERPOLATION: &[&str] = &["flat", "smooth", "noperspective", "centroid"];

impl Rw<'_> {
    /// Whether a varying declaration (the tokens before its `;`) declares a
    /// matrix or an array.
    pub(super) fn needs_split(&self, head: &[usize]) -> bool {
        let mut k = 0;
        while k < head.len() && QUALIFIERS.contains(&self.text(head[k])) {
            if self.text(head[k]) == "layout" {
                while k < head.len() && self.text(head[k]) != ")" {
                    k += 1;
                }
            }
            k += 1;
        }
        head.get(k)
            .is_some_and(|&t| self.text(t).starts_with("mat"))
            || head[k.min(head.len())..]
                .iter()
                .any(|&t| self.text(t) == "[")
    }

    pub(super) fn split_varying(
        &mut self,
        head: &[usize],
        storage: &str,
    ) -> Result<(), RewriteError> {
        let at = self.start(head[0]);
        let mut k = 0;
        let mut interp = Vec::new();
        while k < head.len() && QUALIFIERS.contains(&self.text(head[k])) {
            let w = self.text(head[k]);
            if INTERPOLATION.contains(&w) {
                interp.push(w);
            }
            self.replace(head[k], "");
            if w == "layout" {
                k += 1;
                while k < head.len() && self.text(head[k]) != ")" {
                    self.replace(head[k], "");
                    k += 1;
                }
                if k < head.len() {
                    self.replace(head[k], "");
                }
            }
            k += 1;
        }
        let rest: Vec<&str> = head[k..].iter().map(|&t| self.text(t)).collect();
        let (ty, name, dims) = match rest[..] {
            [ty, name] => (ty, name, None),
            [ty, name, "[", n, "]"] | [ty, "[", n, "]", name] => (ty, name, Some(n)),
            _ => {
                return err(
                    at,
                    "unsupported: this matrix or array varying (declare one per statement: `out mat3 m;`, `out vec2 a[4];`)",
                );
            }
        };
        let matrix = ty.starts_with("mat");
        let (parts, part_ty) = match (matrix, dims) {
            (true, None) => {
                let dims = &ty[3..];
                let (c, r) = dims.split_once('x').unwrap_or((dims, dims));
                match (c.parse::<usize>(), r.parse::<usize>()) {
                    (Ok(c @ 2..=4), Ok(r @ 2..=4)) => (c, format!("vec{r}")),
                    _ => return err(at, format!("unsupported: varying of type {ty}")),
                }
            }
            (true, Some(_)) => return err(at, "unsupported: arrays of matrices as varyings"),
            (false, Some(n)) => match n.parse::<usize>() {
                Ok(n @ 1..=64) => (n, ty.to_string()),
                _ => {
                    return err(
                        at,
                        "unsupported: a varying array size that is not a literal 1 to 64",
                    );
                }
            },
            (false, None) => return err(at, "internal error: nothing to split"),
        };
        let io = if self.stage == Stage::Vertex {
            "out"
        } else {
            "in"
        };
        let quals = interp.join(" ");
        let mut decls = String::new();
        let split = Split {
            name: name.to_string(),
            parts,
            matrix,
        };
        for p in 0..parts {
            let part = split.part(p);
            let lay = self.layout_for(storage, &part, None, at)?;
            decls.push_str(&format!(" {lay}{quals} {io} {part_ty} {part};"));
        }
        let last = head[head.len() - 1];
        self.insert_after(last + 1, decls);
        self.splits.push(split);
        Ok(())
    }

    /// The injected `main` around the user's (renamed `glint_main`).
    pub(super) fn main_wrapper(&self) -> String {
        let mut copies = String::new();
        for s in &self.splits {
            for k in 0..s.parts {
                let (part, elem) = (s.part(k), format!("{}[{k}]", s.name));
                let (d, a) = if self.stage == Stage::Vertex {
                    (part, elem)
                } else {
                    (elem, part)
                };
                copies.push_str(&format!("{d} = {a}; "));
            }
        }
        if self.stage == Stage::Vertex {
            format!(" void main() {{ glint_main(); {copies}}}")
        } else {
            format!(" void main() {{ {copies}glint_main(); }}")
        }
    }
}
