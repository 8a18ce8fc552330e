//! The rewrite of WebGL 1 / ES 3.00 / desktop GLSL into the Vulkan-style
//! GLSL 450 that naga's front end accepts, keeping every line in place.
//!
//! What changes (token edits only; see [`crate::offsets`]):
//! - the `#version` line is removed (naga then parses with 450 rules) and
//!   the declarations glint injects go on that line, or, without a
//!   `#version`, in front of the first top-level token;
//! - `precision …;` statements and `#extension` lines of the accepted
//!   extensions are blanked;
//! - `attribute` → `layout(location = N) in`, `varying` → `in`/`out` with a
//!   location shared by both stages (matched by name), stage inputs and
//!   outputs get locations, a list `uniform vec3 Ia, Is, Id;` becomes one
//!   declaration per name, each loose uniform gets a unique `binding`;
//! - `uniform sampler2D t;` becomes a `texture2D t` plus a
//!   `sampler glint_s_t`, and `texture2D(t, uv)` / `texture(t, uv)` (any
//!   `texture*` call) becomes `texture(sampler2D(t, glint_s_t), uv)`;
//! - `gl_FragColor` becomes the injected `out vec4 glint_FragColor`;
//! - calls of glint's built-ins (see [`crate::GlintBuiltin`]) get an
//!   injected definition whose body the compiler replaces by a host call.
//!
//! What is refused here, by name: other sampler and image types, arrays of
//! samplers, interface blocks, `buffer`/`shared`, `gl_*` variables other
//! than `gl_Position`, `gl_PointSize` (ignored), `gl_FragCoord`,
//! `gl_FrontFacing` and `gl_FragColor`, identifiers starting `glint_`, and
//! hostile input (see [`crate::limits`]).

mod blocks;
mod decl;
mod expansion;
mod hostile;
pub(crate) mod split;

use crate::GlintBuiltin;
use crate::lex::{Tok, Token, tokenize};
use crate::limits;
use crate::offsets::{Edit, OffsetMap, apply};
use crate::{Dialect, Stage};
use std::collections::HashMap;

/// The rewritten text and what the rewrite learned about the interface.
pub(crate) struct Rewritten {
    pub text: String,
    pub map: OffsetMap,
    pub dialect: Dialect,
    /// `sampler2D` uniforms in declaration order.
    pub samplers: Vec<String>,
    /// Loose (non-sampler) uniforms, which the rewrite turns into plain globals.
    pub uniforms: Vec<String>,
    /// Stage outputs (vertex: varyings; fragment: the colour) with locations.
    pub outputs: Vec<(String, u32)>,
    /// Matrix and array varyings split into parts (see `split`).
    pub splits: Vec<split::Split>,
}

/// A refusal at byte `offset` of the user's source.
#[derive(Debug)]
pub(crate) struct RewriteError {
    pub offset: usize,
    pub message: String,
}

fn err<T>(offset: usize, message: impl Into<String>) -> Result<T, RewriteError> {
    Err(RewriteError {
        offset,
        message: message.into(),
    })
}

const QUALIFIERS: &[&str] = &[
    "layout",
    "uniform",
    "in",
    "out",
    "inout",
    "attribute",
    "varying",
    "flat",
    "smooth",
    "noperspective",
    "centroid",
    "invariant",
    "highp",
    "mediump",
    "lowp",
    "const",
    "precise",
    "buffer",
    "shared",
    "sample",
    "patch",
    "coherent",
    "volatile",
    "restrict",
    "readonly",
    "writeonly",
];
const BUILTIN_VARS_OK: &[&str] = &[
    "gl_Position",
    "gl_PointSize",
    "gl_FragCoord",
    "gl_FrontFacing",
    "gl_FragColor",
];
const EXTENSIONS_OK: &[&str] = &["GL_OES_standard_derivatives"];

/// Rewrites one stage. `varying_locs` are the vertex outputs' locations
/// (empty for the vertex stage); fragment inputs use them by name.
pub(crate) fn rewrite(
    src: &str,
    stage: Stage,
    varying_locs: &HashMap<String, u32>,
) -> Result<Rewritten, RewriteError> {
    if src.len() > limits::MAX_SOURCE_BYTES {
        return err(
            0,
            format!(
                "source is {} bytes (limit {})",
                src.len(),
                limits::MAX_SOURCE_BYTES
            ),
        );
    }
    let toks = tokenize(src).map_err(|b| RewriteError {
        offset: b.offset,
        message: format!("invalid character U+{:04X} in GLSL source", b.ch as u32),
    })?;
    hostile::check_hostile(src, &toks)?;
    expansion::check_expansion(src, &toks)?;
    let mut rw = Rw {
        src,
        toks: &toks,
        stage,
        dialect: Dialect::Es100,
        edits: Vec::new(),
        next_binding: 0,
        next_in: 0,
        next_out: 0,
        samplers: Vec::new(),
        uniforms: Vec::new(),
        outputs: Vec::new(),
        builtins: Vec::new(),
        uses_frag_color: false,
        uses_comp_mult: false,
        splits: Vec::new(),
        main_wrapped: false,
        varying_locs,
        version_tok: None,
        reserved: Vec::new(),
    };
    // explicit `location = N` anywhere: implicit locations skip them
    for w in toks.windows(3) {
        if w[0].text(src) == "location" && w[1].text(src) == "=" {
            if let Ok(n) = w[2].text(src).parse::<u32>() {
                rw.reserved.push(n);
            }
        }
    }
    rw.run()?;
    if rw.uses_frag_color && !rw.outputs.is_empty() {
        return err(
            0,
            "a fragment shader may write gl_FragColor or declare an `out`, not both",
        );
    }
    let mut inject = String::new();
    if rw.uses_frag_color {
        inject.push_str("layout(location = 0) out vec4 glint_FragColor; ");
        rw.outputs.push(("glint_FragColor".into(), 0));
    }
    for b in &rw.builtins {
        inject.push_str(b.injected_definition());
        inject.push(' ');
    }
    if rw.uses_comp_mult {
        inject.push_str(&blocks::comp_mult_definitions());
    }
    if !inject.is_empty() {
        let at = match rw.version_tok {
            Some(v) => toks[v].start,
            None => first_code_token(&toks).map_or(src.len(), |t| t.start),
        };
        match rw.edits.iter_mut().find(|e| e.start == at && e.end > at) {
            Some(e) => e.text = format!("{inject}{}", e.text),
            None => rw.edits.push(Edit {
                start: at,
                end: at,
                text: inject,
            }),
        }
    }
    if !rw.splits.is_empty() {
        if !rw.main_wrapped {
            return err(0, "declare matrix and array varyings before main()");
        }
        let wrapper = rw.main_wrapper();
        match toks.iter().rev().find(|t| t.kind != Tok::Directive) {
            Some(t) => rw.edits.push(Edit {
                start: t.end,
                end: t.end,
                text: wrapper,
            }),
            None => return err(0, "no main()"),
        }
    }
    let (text, map) = apply(src, std::mem::take(&mut rw.edits));
    Ok(Rewritten {
        text,
        map,
        dialect: rw.dialect,
        samplers: rw.samplers,
        uniforms: rw.uniforms,
        outputs: rw.outputs,
        splits: rw.splits,
    })
}

/// The first token outside preprocessor conditionals that is not a directive.
fn first_code_token(toks: &[Token]) -> Option<&Token> {
    toks.iter().find(|t| t.kind != Tok::Directive)
}

struct Rw<'a> {
    src: &'a str,
    toks: &'a [Token],
    stage: Stage,
    dialect: Dialect,
    edits: Vec<Edit>,
    next_binding: u32,
    next_in: u32,
    next_out: u32,
    samplers: Vec<String>,
    uniforms: Vec<String>,
    outputs: Vec<(String, u32)>,
    builtins: Vec<GlintBuiltin>,
    uses_frag_color: bool,
    /// `matrixCompMult` is called (naga's front end lacks it).
    uses_comp_mult: bool,
    splits: Vec<split::Split>,
    /// The user's `main` was renamed `glint_main` (there are splits).
    main_wrapped: bool,
    varying_locs: &'a HashMap<String, u32>,
    version_tok: Option<usize>,
    /// Locations the source gives explicitly.
    reserved: Vec<u32>,
}

impl<'a> Rw<'a> {
    fn text(&self, i: usize) -> &'a str {
        self.toks.get(i).map_or("", |t| t.text(self.src))
    }
    fn start(&self, i: usize) -> usize {
        self.toks.get(i).map_or(self.src.len(), |t| t.start)
    }
    fn replace(&mut self, i: usize, text: impl Into<String>) {
        let t = self.toks[i];
        self.edits.push(Edit {
            start: t.start,
            end: t.end,
            text: text.into(),
        });
    }
    fn insert_before(&mut self, i: usize, text: impl Into<String>) {
        let at = self.start(i);
        self.edits.push(Edit {
            start: at,
            end: at,
            text: text.into(),
        });
    }
    fn insert_after(&mut self, i: usize, text: impl Into<String>) {
        let at = self.toks[i].end;
        self.edits.push(Edit {
            start: at,
            end: at,
            text: text.into(),
        });
    }

    fn run(&mut self) -> Result<(), RewriteError> {
        let mut i = 0;
        while i < self.toks.len() {
            if self.toks[i].kind == Tok::Directive {
                self.directive(i)?;
                i += 1;
                continue;
            }
            i = self.top_level(i)?;
        }
        Ok(())
    }

    fn directive(&mut self, i: usize) -> Result<(), RewriteError> {
        let text = self.text(i);
        let words: Vec<&str> = text[1..].split_whitespace().collect();
        match words.first().copied() {
            Some("version") => {
                if self.toks[..i].iter().any(|t| t.kind != Tok::Directive)
                    || self.version_tok.is_some()
                {
                    return err(self.start(i), "#version must come before anything else");
                }
                self.dialect = match (words.get(1).copied(), words.get(2).copied()) {
                    (Some("100"), None | Some("es")) => Dialect::Es100,
                    (Some("300" | "310" | "320"), Some("es")) => Dialect::Es300,
                    (
                        Some(v @ ("330" | "400" | "410" | "420" | "430" | "440" | "450" | "460")),
                        None | Some("core"),
                    ) => Dialect::Desktop(v.parse().unwrap_or(450)),
                    (Some(_), Some("compatibility")) => {
                        return err(self.start(i), "unsupported: compatibility profile");
                    }
                    _ => {
                        return err(
                            self.start(i),
                            format!(
                                "unsupported: `{}` (supported: 100, 300 es, 330 and later)",
                                text.trim()
                            ),
                        );
                    }
                };
                self.version_tok = Some(i);
                self.replace(i, "");
            }
            Some("extension") => {
                let name = words.get(1).copied().unwrap_or("").trim_end_matches(':');
                if !EXTENSIONS_OK.contains(&name) {
                    return err(self.start(i), format!("unsupported: extension {name}"));
                }
                self.replace(i, "");
            }
            _ => {}
        }
        Ok(())
    }

    /// One top-level statement starting at token `i`; returns the index after it.
    fn top_level(&mut self, i: usize) -> Result<usize, RewriteError> {
        let first = self.text(i);
        if first == "precision" {
            let mut j = i;
            while j < self.toks.len() && self.text(j) != ";" {
                self.replace(j, "");
                j += 1;
            }
            if j < self.toks.len() {
                self.replace(j, "");
            }
            return Ok(j + 1);
        }
        // gather the statement head up to `;` or `{` at bracket depth 0
        let mut j = i;
        let mut depth = 0i32;
        while j < self.toks.len() {
            match self.text(j) {
                "(" | "[" => depth += 1,
                ")" | "]" => depth -= 1,
                ";" | "{" if depth <= 0 => break,
                _ => {}
            }
            if self.toks[j].kind == Tok::Directive {
                return err(
                    self.start(j),
                    "preprocessor directives inside a declaration are not supported",
                );
            }
            j += 1;
        }
        let head: Vec<usize> = (i..j).collect();
        let ends_brace = self.text(j) == "{";
        for &k in &head {
            self.check_ident(k, true)?;
        }
        let is_function = head.windows(2).any(|w| {
            self.toks[w[0]].kind == Tok::Ident
                && self.text(w[0]) != "layout"
                && self.text(w[1]) == "("
        });
        let storage = head.iter().map(|&k| self.text(k)).find(|w| {
            matches!(
                *w,
                "uniform" | "in" | "out" | "attribute" | "varying" | "buffer" | "shared"
            )
        });
        let storage = storage.filter(|_| !is_function);
        if first == "struct" && ends_brace {
            let close = self.skip_braces(j)?;
            return Ok(close + 1);
        }
        if ends_brace && storage == Some("uniform") {
            return self.uniform_block(&head, j);
        }
        if ends_brace {
            if let Some(q) = storage {
                let what = match q {
                    "uniform" => "uniform block",
                    "buffer" => "shader storage buffer (buffer)",
                    _ => "interface block",
                };
                return err(
                    self.start(i),
                    format!("unsupported: {what} (declare the variables one by one)"),
                );
            }
            // a function definition: parameters are in the head, then the body
            let name = head
                .windows(2)
                .find(|w| self.toks[w[0]].kind == Tok::Ident && self.text(w[1]) == "(");
            if let Some(&[n, _]) = name {
                if self.text(n) == "main" && !self.splits.is_empty() {
                    self.replace(n, "glint_main");
                    self.main_wrapped = true;
                }
            }
            let close = self.skip_braces(j)?;
            for k in j + 1..close {
                self.check_ident(k, false)?;
                self.body_token(k)?;
            }
            return Ok(close + 1);
        }
        if let Some(q) = storage {
            self.storage_decl(&head, q)?;
        } else if first == "invariant" {
            for &k in &head {
                self.replace(k, "");
            }
            if j < self.toks.len() {
                self.replace(j, "");
            }
        } else {
            for &k in &head {
                self.body_token(k)?;
            }
        }
        Ok(j + 1)
    }

    /// The index of the `}` matching the `{` at `open`.
    fn skip_braces(&self, open: usize) -> Result<usize, RewriteError> {
        let mut depth = 0;
        for k in open..self.toks.len() {
            match self.text(k) {
                "{" => depth += 1,
                "}" => {
                    depth -= 1;
                    if depth == 0 {
                        return Ok(k);
                    }
                }
                _ => {}
            }
            if self.toks[k].kind == Tok::Directive && k > open {
                continue;
            }
        }
        err(self.start(open), "unbalanced `{`")
    }

    /// Refuses opaque types other than `sampler2D`, and `glint_` names.
    fn check_ident(&mut self, k: usize, top: bool) -> Result<(), RewriteError> {
        let t = self.text(k);
        if self.toks[k].kind != Tok::Ident {
            return Ok(());
        }
        let opaque = [
            "sampler", "isampler", "usampler", "image", "iimage", "uimage", "texture",
        ]
        .iter()
        .any(|p| {
            t.strip_prefix(p).is_some_and(|r| {
                r.starts_with(|c: char| c.is_ascii_digit() || c.is_ascii_uppercase())
            })
        }) && !is_texture_function(t);
        if (opaque || t == "sampler" || t == "atomic_uint") && t != "sampler2D" && t != "texture2D"
        {
            return err(self.start(k), format!("unsupported: {t}"));
        }
        if (t == "texture2D" && top) || (t == "sampler2D" && !top) {
            let what = if t == "texture2D" {
                "separate texture2D (use sampler2D)"
            } else {
                "sampler2D outside a uniform declaration"
            };
            return err(self.start(k), format!("unsupported: {what}"));
        }
        if t.starts_with("glint_") && (top || GlintBuiltin::from_name(t).is_none()) {
            return err(
                self.start(k),
                format!("`{t}`: identifiers starting with glint_ are reserved"),
            );
        }
        Ok(())
    }

    /// Renames inside code: gl_ variables, texture calls, glint built-ins.
    fn body_token(&mut self, k: usize) -> Result<(), RewriteError> {
        let t = self.text(k);
        if self.toks[k].kind != Tok::Ident {
            return Ok(());
        }
        if t.starts_with("gl_") {
            if !BUILTIN_VARS_OK.contains(&t) {
                return err(self.start(k), format!("unsupported: {t}"));
            }
            if t == "gl_FragColor" {
                if self.stage != Stage::Fragment {
                    return err(
                        self.start(k),
                        "gl_FragColor exists only in fragment shaders",
                    );
                }
                if self.dialect == Dialect::Es300 {
                    return err(
                        self.start(k),
                        "gl_FragColor does not exist in GLSL ES 3.00 (declare an `out vec4`)",
                    );
                }
                self.uses_frag_color = true;
                self.replace(k, "glint_FragColor");
            }
            return Ok(());
        }
        if t == "matrixCompMult" {
            self.uses_comp_mult = true;
            self.replace(k, "glint_matrixCompMult");
            return Ok(());
        }
        if let Some(b) = GlintBuiltin::from_name(t) {
            if !self.builtins.contains(&b) {
                self.builtins.push(b);
            }
            return Ok(());
        }
        if let Some(s) = self.samplers.iter().position(|s| s == t) {
            let name = self.samplers[s].clone();
            let callee = k.checked_sub(2).map(|c| self.text(c)).unwrap_or("");
            let is_first_arg = self.text(k - 1) == "("
                && (callee.starts_with("texture") || callee.starts_with("texelFetch"))
                && matches!(self.text(k + 1), "," | ")");
            if !is_first_arg {
                return err(
                    self.start(k),
                    format!(
                        "unsupported: sampler `{name}` used other than as the first argument of texture()"
                    ),
                );
            }
            let mut renamed = match callee {
                "texture2D" => Some("texture"),
                "texture2DLod" | "texture2DLodEXT" => Some("textureLod"),
                "texture2DProj" => Some("textureProj"),
                "texture2DProjLod" | "texture2DProjLodEXT" => Some("textureProjLod"),
                "texture2DGradEXT" => Some("textureGrad"),
                _ => None,
            };
            // a vertex shader has no implicit level of detail: GL samples
            // level 0, so `texture(t, uv)` there is `textureLod(t, uv, 0.0)`
            if self.stage == Stage::Vertex {
                let implicit = match renamed.unwrap_or(callee) {
                    "texture" => Some("textureLod"),
                    "textureProj" => Some("textureProjLod"),
                    _ => None,
                };
                if let (Some(lod), Some((close, 1))) = (implicit, self.call_end(k)) {
                    renamed = Some(lod);
                    self.insert_before(close, ", 0.0");
                }
            }
            if let Some(r) = renamed {
                self.replace(k - 2, r);
            }
            self.replace(k, format!("sampler2D({name}, glint_s_{name})"));
        }
        Ok(())
    }

    /// For a token inside a call's parentheses: the closing `)` and the
    /// number of top-level commas from `k` to it.
    fn call_end(&self, k: usize) -> Option<(usize, usize)> {
        let (mut depth, mut commas) = (0i32, 0);
        for j in k..self.toks.len() {
            match self.text(j) {
                "(" | "[" => depth += 1,
                ")" | "]" if depth == 0 => return Some((j, commas)),
                ")" | "]" => depth -= 1,
                "," if depth == 0 => commas += 1,
                _ => {}
            }
        }
        None
    }
}

/// GLSL's texture functions, whose names start like the `texture*` types.
fn is_texture_function(w: &str) -> bool {
    w.strip_prefix("texture").is_some_and(|r| {
        [
            "Size", "Lod", "Grad", "Proj", "Offset", "Gather", "Query", "Samples",
        ]
        .iter()
        .any(|f| r.starts_with(f))
    }) || w.starts_with("texelFetch")
}
