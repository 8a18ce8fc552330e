//! Global `uniform`/`in`/`out`/`attribute`/`varying` declarations:
//! qualifiers mapped to Vulkan GLSL, locations and bindings assigned,
//! declarator lists split, `sampler2D` turned into a texture and a sampler.

use super::{QUALIFIERS, RewriteError, Rw, err};
use crate::lex::Tok;
use crate::{Dialect, Stage};

impl Rw<'_> {
    /// A global `uniform`/`in`/`out`/`attribute`/`varying` declaration.
    pub(super) fn storage_decl(
        &mut self,
        head: &[usize],
        storage: &str,
    ) -> Result<(), RewriteError> {
        let at = self.start(head[0]);
        let es100 = self.dialect == Dialect::Es100;
        match storage {
            "buffer" => return err(at, "unsupported: shader storage buffer (buffer)"),
            "shared" => return err(at, "unsupported: shared variables (compute shaders)"),
            "attribute" | "varying" if !es100 => {
                return err(
                    at,
                    format!(
                        "`{storage}` is GLSL ES 1.00 only (use in/out with #version {})",
                        self.dialect.name()
                    ),
                );
            }
            "in" | "out" if es100 => {
                return err(
                    at,
                    format!(
                        "`{storage}` needs #version 300 es or later (GLSL ES 1.00 uses attribute/varying)"
                    ),
                );
            }
            "attribute" if self.stage == Stage::Fragment => {
                return err(at, "`attribute` in a fragment shader");
            }
            _ => {}
        }
        let varying = matches!(
            (storage, self.stage),
            ("out" | "varying", Stage::Vertex) | ("in" | "varying", Stage::Fragment)
        );
        if varying && self.needs_split(head) {
            return self.split_varying(head, storage);
        }
        // split the head: [layout(...)] qualifiers type [dims] name [dims] (, name [dims])*
        let mut k = 0;
        let mut layout: Option<(usize, usize)> = None; // token index range of layout(...)
        let mut explicit_location = None;
        let mut quals: Vec<String> = Vec::new();
        while k < head.len() && QUALIFIERS.contains(&self.text(head[k])) {
            let word = self.text(head[k]);
            if word == "layout" {
                let open = k + 1;
                let mut close = open;
                while close < head.len() && self.text(head[close]) != ")" {
                    close += 1;
                }
                let inner: String = (open + 1..close)
                    .map(|c| self.text(head[c]))
                    .collect::<Vec<_>>()
                    .join(" ");
                if let Some(loc) = inner
                    .split(',')
                    .find_map(|p| p.trim().strip_prefix("location"))
                {
                    explicit_location = loc
                        .trim()
                        .trim_start_matches('=')
                        .trim()
                        .parse::<u32>()
                        .ok();
                }
                layout = Some((k, close.min(head.len() - 1)));
                k = close + 1;
                continue;
            }
            let mapped = match (word, self.stage) {
                ("attribute", _) => "in",
                ("varying", Stage::Vertex) => "out",
                ("varying", Stage::Fragment) => "in",
                (w, _) => w,
            };
            if mapped != word {
                self.replace(head[k], mapped);
            }
            quals.push(mapped.to_string());
            k += 1;
        }
        let Some(&ty_tok) = head.get(k) else {
            return err(at, "declaration without a type");
        };
        let ty = self.text(ty_tok);
        let is_sampler = ty == "sampler2D";
        if storage == "uniform" && !is_sampler {
            // a loose uniform becomes a plain global: no std140 layout
            // rules, no bindings; the compiler pins it and refuses writes
            for &t in &head[..k] {
                if self.text(t) == "uniform"
                    || layout.is_some_and(|(a, b)| (head[a]..=head[b]).contains(&t))
                {
                    self.replace(t, "");
                }
            }
            for &t in &head[k + 1..] {
                if self.toks[t].kind == Tok::Ident && !is_type_word(self.text(t)) {
                    let name = self.text(t).to_string();
                    if !self.uniforms.contains(&name) {
                        self.uniforms.push(name);
                    }
                }
            }
            return Ok(());
        }
        if is_sampler {
            if storage != "uniform" {
                return err(at, "a sampler2D must be a uniform");
            }
            self.replace(ty_tok, "texture2D");
        }
        if let Some((a, b)) = layout {
            let keep = explicit_location.is_some()
                && ((storage == "in" && self.stage == Stage::Vertex)
                    || (storage == "out" && self.stage == Stage::Fragment));
            if !keep {
                for c in a..=b {
                    self.replace(head[c], "");
                }
            }
        }
        let mut type_text = ty.to_string();
        k += 1;
        while k < head.len() && self.text(head[k]) == "[" {
            if is_sampler {
                return err(self.start(head[k]), "unsupported: array of sampler2D");
            }
            while k < head.len() && self.text(head[k]) != "]" {
                type_text.push_str(self.text(head[k]));
                k += 1;
            }
            type_text.push(']');
            k += 1;
        }
        // the declarators, split at depth-0 commas
        let mut names: Vec<(usize, usize)> = Vec::new(); // (name token, separator token or end)
        let mut depth = 0;
        let mut name_tok = None;
        for (n, &tok) in head.iter().enumerate().skip(k) {
            match self.text(tok) {
                "(" | "[" => depth += 1,
                ")" | "]" => depth -= 1,
                "," if depth == 0 => {
                    names.push((name_tok.take().unwrap_or(tok), n));
                    continue;
                }
                _ => {}
            }
            if name_tok.is_none() && self.toks[tok].kind == Tok::Ident {
                name_tok = Some(tok);
            }
            if depth > 0 && is_sampler {
                return err(self.start(tok), "unsupported: array of sampler2D");
            }
        }
        names.push((name_tok.unwrap_or(head[head.len() - 1]), head.len()));
        let qual_text = quals.join(" ");
        for (idx, &(name_tok, sep)) in names.iter().enumerate() {
            let name = self.text(name_tok).to_string();
            let lay = self.layout_for(
                storage,
                &name,
                explicit_location.filter(|_| names.len() == 1),
                at,
            )?;
            if idx == 0 {
                if layout.is_none() || !lay.is_empty() {
                    self.insert_before(head[0], lay);
                }
            } else {
                let prev = head[names[idx - 1].1];
                let sampler_tail = if is_sampler {
                    self.sampler_decl(self.text(names[idx - 1].0))
                } else {
                    String::new()
                };
                self.replace(
                    prev,
                    format!(";{sampler_tail} {lay}{qual_text} {type_text}"),
                );
            }
            if is_sampler {
                self.samplers.push(name.clone());
            }
            if idx == names.len() - 1 && is_sampler {
                let last = head[head.len() - 1];
                let tail = self.sampler_decl(&name);
                // after the `;` that ends the statement
                self.insert_after(last + 1, tail);
            }
            let _ = sep;
        }
        Ok(())
    }

    pub(super) fn sampler_decl(&mut self, name: &str) -> String {
        let b = self.next_binding;
        self.next_binding += 1;
        format!(" layout(binding = {b}) uniform sampler glint_s_{name};")
    }

    /// The layout qualifier for one declared name ("" when it keeps the user's).
    pub(super) fn layout_for(
        &mut self,
        storage: &str,
        name: &str,
        explicit: Option<u32>,
        at: usize,
    ) -> Result<String, RewriteError> {
        Ok(match (storage, self.stage) {
            ("uniform", _) => {
                let b = self.next_binding;
                self.next_binding += 1;
                format!("layout(binding = {b}) ")
            }
            ("in" | "attribute", Stage::Vertex) => match explicit {
                Some(_) => String::new(),
                None => {
                    while self.reserved.contains(&self.next_in) {
                        self.next_in += 1;
                    }
                    let l = self.next_in;
                    self.next_in += 1;
                    format!("layout(location = {l}) ")
                }
            },
            ("out" | "varying", Stage::Vertex) => {
                let l = self.next_out;
                self.next_out += 1;
                self.outputs.push((name.to_string(), l));
                format!("layout(location = {l}) ")
            }
            ("in" | "varying", Stage::Fragment) => {
                let l = match self.varying_locs.get(name) {
                    Some(&l) => l,
                    None => {
                        let l =
                            self.varying_locs.values().max().map_or(0, |m| m + 1) + self.next_in;
                        self.next_in += 1;
                        l
                    }
                };
                format!("layout(location = {l}) ")
            }
            ("out", Stage::Fragment) => {
                if !self.outputs.is_empty() || self.uses_frag_color {
                    return err(at, "unsupported: more than one fragment output");
                }
                let l = explicit.unwrap_or(0);
                if l != 0 {
                    return err(
                        at,
                        "unsupported: a fragment output at a location other than 0",
                    );
                }
                self.outputs.push((name.to_string(), 0));
                if explicit.is_some() {
                    String::new()
                } else {
                    "layout(location = 0) ".to_string()
                }
            }
            _ => return err(at, format!("`{storage}` here is not supported")),
        })
    }
}

/// Identifiers that can appear after the type in a declarator list
/// without being declared names (array sizes may be constants: those are
/// declared elsewhere, so a false "uniform" name is harmless).
fn is_type_word(w: &str) -> bool {
    matches!(w, "true" | "false")
}
