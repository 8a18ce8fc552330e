//! Bounds on the source as naga will see it after its preprocessor has
//! expanded every macro (see [`crate::limits`]).
//!
//! naga's front end takes time quadratic in the length of one function
//! (10,000 additions in one expression: 2.2 s, 20,000: 8 s), its parser
//! recurses once per bracket, and its preprocessor expands macros without
//! a bound (`#define M0 (M1+M1)` … thirty deep is 2³⁰ tokens; `#define O (`
//! used 200,000 times overflows any stack). So before naga sees the text,
//! an upper bound of each top-level declaration's expanded length and
//! bracket depth is worked out here from the macro definitions, and a
//! declaration over [`limits::MAX_EXPANDED_TOKENS_PER_ITEM`] tokens or
//! [`limits::MAX_EXPANDED_NESTING`] brackets is refused, and so is a stage
//! over [`limits::MAX_EXPANDED_TOKENS`] in all (many declarations each
//! using a large macro).
//!
//! The bound is conservative: every definition of a name counts (whatever
//! `#if` or `#undef` would have done), a function-like macro multiplies
//! its arguments' length by the number of parameter uses in its body. Four
//! rare forms are refused by name: a macro body with unbalanced brackets,
//! a body that names a function-like macro without its argument list, a
//! macro that refers to itself (directly or through others: legal in C,
//! where the name then stays unexpanded), and a name defined both with and
//! without parameters.

use std::collections::HashMap;

use super::{RewriteError, err};
use crate::lex::{Tok, Token, tokenize};
use crate::limits;

/// An upper bound of one token stream's expansion: `len + per_arg · A`
/// tokens and depth `max(depth, arg_depth + D)`, for arguments of total
/// length `A` and depth `D` (the `per_arg` and `arg_depth` parts only in a
/// function-like macro's body, where parameters stand for the arguments).
#[derive(Clone, Copy, Default, Debug)]
struct Bound {
    len: u64,
    per_arg: u64,
    depth: u64,
    /// Bracket depth at the deepest parameter use, if any.
    arg_depth: Option<u64>,
}

impl Bound {
    fn max(self, o: Bound) -> Bound {
        Bound {
            len: self.len.max(o.len),
            per_arg: self.per_arg.max(o.per_arg),
            depth: self.depth.max(o.depth),
            arg_depth: match (self.arg_depth, o.arg_depth) {
                (Some(a), Some(b)) => Some(a.max(b)),
                (a, b) => a.or(b),
            },
        }
    }
}

const DECLARATION: &str = "this declaration";

/// One `#define`: its parameters (`None`: object-like) and body tokens.
struct Define<'a> {
    params: Option<Vec<&'a str>>,
    body: Vec<&'a str>,
    /// Byte offset of the directive, for errors.
    at: usize,
}

struct Macros<'a> {
    defs: HashMap<&'a str, Vec<Define<'a>>>,
    memo: HashMap<&'a str, Bound>,
    expanding: Vec<&'a str>,
    /// Expanded tokens of the declarations and conditions checked so far.
    total: u64,
}

/// Checks every top-level declaration of `src` (tokens `toks`) and every
/// `#if`/`#elif` line against the expanded-length and depth limits.
pub(super) fn check_expansion(src: &str, toks: &[Token]) -> Result<(), RewriteError> {
    let mut m = Macros {
        defs: HashMap::new(),
        memo: HashMap::new(),
        expanding: Vec::new(),
        total: 0,
    };
    for t in toks.iter().filter(|t| t.kind == Tok::Directive) {
        if let Some((name, def)) = parse_define(src, t)? {
            m.defs.entry(name).or_default().push(def);
        }
    }
    for (name, defs) in &m.defs {
        let fn_like = defs.iter().filter(|d| d.params.is_some()).count();
        if fn_like != 0 && fn_like != defs.len() {
            return err(
                defs[0].at,
                format!("unsupported: macro `{name}` is defined both with and without parameters"),
            );
        }
    }
    // Each top-level declaration (ended by `;` or by the `}` that closes
    // it at depth 0) is one run of the stream.
    let mut item: Vec<&str> = Vec::new();
    let mut item_start = 0;
    let mut depth = 0usize;
    for t in toks {
        if t.kind == Tok::Directive {
            let line = t.text(src);
            let cond = line.trim_start_matches('#').trim_start();
            if cond.starts_with("if") || cond.starts_with("elif") {
                let word = if cond.starts_with("elif") { 4 } else { 2 };
                let body = lex_body(t, &cond[word..])?;
                m.check(&body, t.start, "this condition")?;
            }
            continue;
        }
        if item.is_empty() {
            item_start = t.start;
        }
        let s = t.text(src);
        item.push(s);
        match s {
            "(" | "[" | "{" => depth += 1,
            ")" | "]" => depth = depth.saturating_sub(1),
            "}" => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    m.check(&item, item_start, DECLARATION)?;
                    item.clear();
                }
            }
            ";" if depth == 0 => {
                m.check(&item, item_start, DECLARATION)?;
                item.clear();
            }
            _ => {}
        }
    }
    m.check(&item, item_start, DECLARATION)
}

/// `#define NAME body` or `#define NAME(a, b) body` (the `(` right after
/// the name, as pp-rs reads it); `None` for other directives.
fn parse_define<'a>(
    src: &'a str,
    t: &Token,
) -> Result<Option<(&'a str, Define<'a>)>, RewriteError> {
    let line = t.text(src);
    let rest = line[1..].trim_start();
    let Some(rest) = rest.strip_prefix("define") else {
        return Ok(None);
    };
    if !rest.starts_with([' ', '\t']) {
        return Ok(None); // `#defined…`: not a define; naga reports it
    }
    let rest = rest.trim_start();
    let name_len = rest
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(rest.len());
    if name_len == 0 {
        return Ok(None);
    }
    let name = &rest[..name_len];
    let after = &rest[name_len..];
    let (params, body_text) = if let Some(p) = after.strip_prefix('(') {
        let Some(close) = p.find(')') else {
            return Ok(None); // malformed: naga reports it
        };
        let params = p[..close]
            .split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .collect();
        (Some(params), &p[close + 1..])
    } else {
        (None, after)
    };
    let body = lex_body(t, body_text)?;
    let def = Define {
        params,
        body,
        at: t.start,
    };
    // a body whose brackets do not balance can open or close brackets
    // around whatever follows its use: not bounded here
    let mut d = 0i64;
    for s in &def.body {
        match *s {
            "(" | "[" | "{" => d += 1,
            ")" | "]" | "}" => d -= 1,
            _ => {}
        }
        if d < 0 {
            break;
        }
    }
    if d != 0 {
        return err(
            t.start,
            format!("unsupported: the body of macro `{name}` has unbalanced brackets"),
        );
    }
    Ok(Some((name, def)))
}

/// The tokens of `text`, a slice of directive `t`'s line (line
/// continuations dropped).
fn lex_body<'a>(t: &Token, text: &'a str) -> Result<Vec<&'a str>, RewriteError> {
    let toks = tokenize(text).map_err(|b| RewriteError {
        offset: t.start,
        message: format!("invalid character U+{:04X} in a directive", b.ch as u32),
    })?;
    Ok(toks
        .iter()
        .map(|k| k.text(text))
        .filter(|s| *s != "\\")
        .collect())
}

impl<'a> Macros<'a> {
    /// Refuses `toks` (one declaration, or an `#if` line, at `at`) when
    /// its expansion may exceed the limits.
    fn check(&mut self, toks: &[&'a str], at: usize, what: &str) -> Result<(), RewriteError> {
        if toks.is_empty() {
            return Ok(());
        }
        let b = self.stream(toks, &[], at)?;
        let tokens = limits::MAX_EXPANDED_TOKENS_PER_ITEM as u64;
        let hint = if what == DECLARATION {
            " (split it into functions)"
        } else {
            ""
        };
        if b.len > tokens {
            return err(
                at,
                format!("{what} is longer than {tokens} tokens after macro expansion{hint}"),
            );
        }
        let nesting = limits::MAX_EXPANDED_NESTING as u64;
        if b.depth > nesting {
            return err(
                at,
                format!("{what} nests brackets deeper than {nesting} after macro expansion"),
            );
        }
        self.total = self.total.saturating_add(b.len);
        let all = limits::MAX_EXPANDED_TOKENS as u64;
        if self.total > all {
            return err(
                at,
                format!("the source is longer than {all} tokens after macro expansion (at {what})"),
            );
        }
        Ok(())
    }

    /// The bound of `toks`; `params` names the parameters when `toks` is
    /// a function-like macro's body.
    fn stream(
        &mut self,
        toks: &[&'a str],
        params: &[&str],
        at: usize,
    ) -> Result<Bound, RewriteError> {
        let mut b = Bound::default();
        let mut depth = 0u64;
        let mut i = 0;
        while i < toks.len() {
            let s = toks[i];
            i += 1;
            if params.contains(&s) {
                b.per_arg = b.per_arg.saturating_add(1);
                b.arg_depth = Some(b.arg_depth.map_or(depth, |d| d.max(depth)));
                continue;
            }
            let fn_like = self.defs.get(s).map(|d| d[0].params.is_some());
            if fn_like.is_some() && self.expanding.contains(&s) {
                // legal in C (the name stays as it is), but it makes the
                // bound depend on where a macro is used
                let chain = self.expanding.join("` → `");
                return err(
                    at,
                    format!("unsupported: macro `{s}` refers to itself (`{chain}` → `{s}`)"),
                );
            }
            match fn_like {
                Some(false) => {
                    let m = self.summary(s)?;
                    b.len = b.len.saturating_add(m.len);
                    b.depth = b.depth.max(depth.saturating_add(m.depth));
                    continue;
                }
                Some(true) if toks.get(i) == Some(&"(") => {
                    let (args, end) = split_args(toks, i);
                    i = end;
                    let m = self.summary(s)?;
                    let mut a = Bound::default();
                    for arg in args {
                        let ab = self.stream(arg, params, at)?;
                        a.len = a.len.saturating_add(ab.len);
                        a.per_arg = a.per_arg.saturating_add(ab.per_arg);
                        a.depth = a.depth.max(ab.depth);
                        a.arg_depth = a.arg_depth.max(ab.arg_depth);
                    }
                    b.len = b
                        .len
                        .saturating_add(m.len.saturating_add(m.per_arg.saturating_mul(a.len)));
                    b.per_arg = b
                        .per_arg
                        .saturating_add(m.per_arg.saturating_mul(a.per_arg));
                    let inner = match m.arg_depth {
                        Some(d) => m.depth.max(d.saturating_add(a.depth)),
                        None => m.depth,
                    };
                    b.depth = b.depth.max(depth.saturating_add(inner));
                    if let (Some(md), Some(ad)) = (m.arg_depth, a.arg_depth) {
                        let d = depth.saturating_add(md).saturating_add(ad);
                        b.arg_depth = Some(b.arg_depth.map_or(d, |x| x.max(d)));
                    }
                    continue;
                }
                Some(true) if !self.expanding.is_empty() => {
                    // a function-like name without its arguments inside a
                    // body: the arguments would come from after the use
                    return err(
                        at,
                        format!(
                            "unsupported: a macro body names function-like macro `{s}` \
                             without its argument list"
                        ),
                    );
                }
                _ => {}
            }
            b.len = b.len.saturating_add(1);
            match s {
                "(" | "[" | "{" => {
                    depth += 1;
                    b.depth = b.depth.max(depth);
                }
                ")" | "]" | "}" => depth = depth.saturating_sub(1),
                _ => {}
            }
        }
        Ok(b)
    }

    /// The bound of one use of macro `name` (the largest over its
    /// definitions), memoized.
    fn summary(&mut self, name: &'a str) -> Result<Bound, RewriteError> {
        if let Some(b) = self.memo.get(name) {
            return Ok(*b);
        }
        self.expanding.push(name);
        let mut out = Bound::default();
        let n = self.defs.get(name).map_or(0, Vec::len);
        for k in 0..n {
            let (body, params, at) = {
                let d = &self.defs[name][k];
                (d.body.clone(), d.params.clone().unwrap_or_default(), d.at)
            };
            let b = self.stream(&body, &params, at);
            let b = match b {
                Ok(b) => b,
                Err(e) => {
                    self.expanding.pop();
                    return Err(e);
                }
            };
            out = out.max(b);
        }
        self.expanding.pop();
        self.memo.insert(name, out);
        Ok(out)
    }
}

/// The arguments of the invocation whose `(` is `toks[open]`, split at its
/// top-level commas, and the index after its `)`.
fn split_args<'t, 'a>(toks: &'t [&'a str], open: usize) -> (Vec<&'t [&'a str]>, usize) {
    let mut args = Vec::new();
    let mut depth = 0usize;
    let mut start = open + 1;
    let mut i = open;
    while i < toks.len() {
        match toks[i] {
            "(" | "[" | "{" => depth += 1,
            ")" | "]" | "}" => {
                depth -= 1;
                if depth == 0 {
                    args.push(&toks[start..i]);
                    return (args, i + 1);
                }
            }
            "," if depth == 1 => {
                args.push(&toks[start..i]);
                start = i + 1;
            }
            _ => {}
        }
        i += 1;
    }
    // unclosed: the rest is the argument (naga reports the error)
    args.push(&toks[start.min(toks.len())..]);
    (args, toks.len())
}
