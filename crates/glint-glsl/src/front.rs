//! naga's GLSL front end and validator on the rewritten text, with errors
//! mapped back to the user's `file:line:col`.

use crate::error::{ShaderError, line_col};
use crate::limits;
use crate::rewrite::{Rewritten, rewrite};
use crate::{Dialect, Source, Stage};
use naga::front::glsl::{Frontend, Options};
use naga::valid::{Capabilities, ModuleInfo, ValidationFlags, Validator};
use std::collections::HashMap;

/// One parsed and validated stage.
pub(crate) struct Parsed {
    pub module: naga::Module,
    #[allow(dead_code)]
    pub info: ModuleInfo,
    pub rw: Rewritten,
    pub path: String,
    /// The user's text.
    pub orig: String,
}

impl Parsed {
    /// `(line, col)` in the user's text of an offset in the rewritten text.
    pub fn pos_of_new(&self, new_offset: usize) -> (u32, u32) {
        line_col(&self.orig, self.rw.map.to_orig(new_offset))
    }
    /// `(line, col)` of a naga span, if it is defined.
    pub fn pos_of_span(&self, span: naga::Span) -> Option<(u32, u32)> {
        span.to_range().map(|r| self.pos_of_new(r.start))
    }
    pub fn error(&self, span: naga::Span, message: impl Into<String>) -> ShaderError {
        ShaderError::new(&self.path, self.pos_of_span(span), message)
    }
}

/// Rewrites, parses and validates one stage.
pub(crate) fn parse_stage(
    src: &Source,
    stage: Stage,
    varying_locs: &HashMap<String, u32>,
) -> Result<Parsed, ShaderError> {
    if src.text.trim().is_empty() {
        return Err(ShaderError::new(&src.path, None, "empty shader source"));
    }
    let rw = rewrite(&src.text, stage, varying_locs)
        .map_err(|e| ShaderError::new(&src.path, Some(line_col(&src.text, e.offset)), e.message))?;
    let text = rw.text.clone();
    let es = matches!(rw.dialect, Dialect::Es100 | Dialect::Es300);
    let naga_stage = match stage {
        Stage::Vertex => naga::ShaderStage::Vertex,
        Stage::Fragment => naga::ShaderStage::Fragment,
    };
    // naga's parser recurses; run it on a thread with a large stack
    let result = std::thread::Builder::new()
        .stack_size(limits::PARSE_STACK_BYTES)
        .spawn(move || parse_and_validate(&text, naga_stage, es))
        .map_err(|e| {
            ShaderError::new(
                &src.path,
                None,
                format!("cannot start the parser thread: {e}"),
            )
        })?
        .join()
        .map_err(|_| {
            ShaderError::new(&src.path, None, "internal error: the GLSL parser panicked")
        })?;
    let mut parsed = Parsed {
        module: naga::Module::default(),
        info: ModuleInfo::default(),
        rw,
        path: src.path.clone(),
        orig: src.text.clone(),
    };
    match result {
        Ok((module, info)) => {
            parsed.module = module;
            parsed.info = info;
            Ok(parsed)
        }
        Err((offset, message)) => {
            let pos = offset.map(|o| parsed.pos_of_new(o));
            Err(ShaderError::new(&src.path, pos, message))
        }
    }
}

type NagaResult = Result<(naga::Module, ModuleInfo), (Option<usize>, String)>;

fn parse_and_validate(text: &str, stage: naga::ShaderStage, es: bool) -> NagaResult {
    let mut options = Options::from(stage);
    if es {
        options.defines.insert("GL_ES".into(), "1".into());
    }
    let module =
        Frontend::default()
            .parse(&options, text)
            .map_err(|errs| match errs.errors.first() {
                Some(e) => (
                    e.meta.to_range().map(|r| r.start),
                    one_line(&recursion(&friendly(&e.kind.to_string()), text)),
                ),
                None => (None, "parse error".to_string()),
            })?;
    let info = Validator::new(
        ValidationFlags::all(),
        // `noperspective` varyings
        Capabilities::default() | Capabilities::LINEAR_INTERPOLATION,
    )
    .validate(&module)
    .map_err(|e| {
        let mut msg = e.as_inner().to_string();
        let mut src = std::error::Error::source(e.as_inner());
        while let Some(s) = src {
            msg = s.to_string();
            src = s.source();
        }
        // the most specific span: the shortest one, or the expression the
        // message names (`[N]`) in the function that failed
        let mut offset = e
            .spans()
            .filter_map(|(span, _)| span.to_range())
            .min_by_key(|r| r.len())
            .map(|r| r.start);
        let func = match e.as_inner() {
            naga::valid::ValidationError::Function { handle, .. } => {
                Some(&module.functions[*handle])
            }
            naga::valid::ValidationError::EntryPoint { .. } => {
                module.entry_points.first().map(|ep| &ep.function)
            }
            _ => None,
        };
        if let (Some(f), Some(idx)) = (func, first_handle(&msg)) {
            let span = f
                .expressions
                .iter()
                .find(|(h, _)| h.index() == idx)
                .map(|(h, _)| f.expressions.get_span(h));
            if let Some(r) = span.and_then(|s| s.to_range()) {
                offset = Some(r.start);
            }
        }
        if msg.contains("of kind \"naga::ir::Function\" depends on") {
            let name = first_handle(&msg)
                .and_then(|i| module.functions.iter().nth(i))
                .and_then(|(_, f)| f.name.clone());
            msg = format!(
                "unsupported: recursion (`{}` calls itself)",
                name.unwrap_or_default()
            );
        }
        (offset, one_line(&friendly(&msg)))
    })?;
    Ok((module, info))
}

/// The index of the first `[N]` in a message.
fn first_handle(msg: &str) -> Option<usize> {
    let start = msg.find('[')?;
    let end = start + msg[start..].find(']')?;
    msg[start + 1..end].parse().ok()
}

/// naga's "Unknown function 'f'" for a call of `f` inside its own
/// definition (GLSL has no recursion; naga declares a function only once
/// its body is parsed) says so.
fn recursion(msg: &str, text: &str) -> String {
    let Some(name) = msg
        .strip_prefix("Unknown function '")
        .and_then(|r| r.strip_suffix('\''))
    else {
        return msg.to_string();
    };
    let defined = text.match_indices(name).any(|(at, _)| {
        let before = &text[..at];
        let after = text[at + name.len()..].trim_start();
        let boundary = !before.ends_with(|c: char| c.is_alphanumeric() || c == '_');
        // `type name(`: the word before is a type, not `return` or an operator.
        let word: String = before
            .trim_end()
            .chars()
            .rev()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        boundary
            && after.starts_with('(')
            && !word.is_empty()
            && !["nruter", "esle", "od"].contains(&word.as_str())
            && before.len() > before.trim_end().len()
    });
    if defined {
        format!(
            "unsupported: recursion (`{name}` is called inside its own definition; GLSL forbids recursion)"
        )
    } else {
        msg.to_string()
    }
}

/// naga's messages name IR handles; say what they mean for GLSL.
fn friendly(msg: &str) -> String {
    if msg.contains("Missing entry point") {
        return "no `void main()`: each shader stage needs one".into();
    }
    if msg.contains("must return a `@builtin(position)` output value") {
        return "the vertex shader never writes gl_Position".into();
    }
    if msg.contains("doesn't match the type stored in") {
        return "type mismatch: the value's type differs from the variable's".into();
    }
    if msg.contains("operations forbidden at this stage") {
        // naga's words for derivatives (and implicit-LOD lookups, which
        // take them) outside the fragment stage
        return "dFdx/dFdy/fwidth (or a texture lookup without an explicit level) outside the \
                fragment shader: GL has derivatives only between fragments"
            .into();
    }
    if msg.contains("Initializer doesn't match the variable type") {
        return "type mismatch: the initializer's type differs from the variable's".into();
    }
    msg.to_string()
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}
