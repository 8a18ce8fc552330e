//! The module graph of `src/` has no import cycle, and no file in `src/`
//! is over 500 lines unless its header says why.
//!
//! `cargo test --release --test module_graph -- --nocapture` prints the
//! graph's figures and the parent/child edges it leaves out;
//! `GLINT_MODULE_GRAPH_SRC=DIR` checks another `src/` (main at 17e43e6
//! fails with the cycle through `render.rs`).
//!
//! How the graph is read (a parser of its own, because the cycle tools at
//! hand miss imports of functions, globs and paths inside function bodies):
//! every `crate::…`, `super::…` and `self::…` path in the code (comments
//! and string literals removed first), in `use` items and in expressions
//! alike, `use` groups expanded, is resolved to the deepest module that
//! exists (files, and inline `mod NAME { … }` blocks, so that `super::`
//! inside `mod tests` means the file). The library (`src/lib.rs` and
//! below) and the binary (`src/main.rs` and `src/cli/`) are two crates;
//! the binary's `glint::…` paths name the library and form no cycle.
//!
//! Two granularities are checked:
//! - **top level**: one node per top-level module of the library (a
//!   folder counts as one node); the crate root `lib.rs`, which declares
//!   and re-exports everything, is no node;
//! - **within a folder** (`raytrace/`, `raster/`, `scene/`, `cli/` and the
//!   folders inside them): one node per child file or sub-folder. The
//!   folder's own `mod.rs` is no node: it declares its children and holds
//!   what they share, so a child's `use super::Item` and the parent's use
//!   of its children are the module tree itself, not a cycle between
//!   siblings. (Those edges are printed with `--nocapture`.)
//!
//! A bare path such as `packet::trace` names a child module or an extern
//! crate (a sibling or an ancestor needs `super::` or `crate::`), so it
//! cannot close a cycle and is not read.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// One source file: its crate, its module path and its code.
struct SourceFile {
    name: String,
    krate: Crate,
    module: Vec<String>,
    text: String,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Crate {
    Lib,
    Bin,
}

/// An import: from module `from` to module `to`, at `file:line`.
#[derive(Debug, Clone)]
struct Edge {
    krate: Crate,
    from: Vec<String>,
    to: Vec<String>,
    at: String,
}

/// The code of `src` with comments, string and char literals blanked out
/// (newlines kept, so that offsets keep their line numbers).
fn strip(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    let blank = |out: &mut String, s: &[u8]| {
        for &c in s {
            out.push(if c == b'\n' { '\n' } else { ' ' });
        }
    };
    while i < b.len() {
        let rest = &b[i..];
        if rest.starts_with(b"//") {
            let end = rest.iter().position(|&c| c == b'\n').unwrap_or(rest.len());
            blank(&mut out, &rest[..end]);
            i += end;
        } else if rest.starts_with(b"/*") {
            let mut depth = 0;
            let mut j = 0;
            while j < rest.len() {
                if rest[j..].starts_with(b"/*") {
                    depth += 1;
                    j += 2;
                } else if rest[j..].starts_with(b"*/") {
                    depth -= 1;
                    j += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    j += 1;
                }
            }
            blank(&mut out, &rest[..j]);
            i += j;
        } else if (rest[0] == b'r' || rest.starts_with(b"br"))
            && !prev_is_ident(b, i)
            && raw_string_len(if rest[0] == b'b' { &rest[1..] } else { rest }).is_some()
        {
            let skip = usize::from(rest[0] == b'b');
            let n = raw_string_len(&rest[skip..]).unwrap() + skip;
            blank(&mut out, &rest[..n]);
            i += n;
        } else if rest[0] == b'"' {
            let mut j = 1;
            while j < rest.len() && rest[j] != b'"' {
                j += if rest[j] == b'\\' { 2 } else { 1 };
            }
            let n = (j + 1).min(rest.len());
            blank(&mut out, &rest[..n]);
            i += n;
        } else if rest[0] == b'\'' {
            // A char literal ('x', '\n', '\u{..}') or a lifetime ('a).
            let n = if rest.get(1) == Some(&b'\\') {
                rest[2..].iter().position(|&c| c == b'\'').map(|p| p + 3)
            } else {
                let ch = src[i + 1..].chars().next().map_or(1, char::len_utf8);
                (rest.get(1 + ch) == Some(&b'\'')).then_some(2 + ch)
            };
            match n {
                Some(n) => {
                    blank(&mut out, &rest[..n]);
                    i += n;
                }
                None => {
                    out.push('\'');
                    i += 1;
                }
            }
        } else {
            let ch = src[i..].chars().next().unwrap();
            out.push(ch);
            i += ch.len_utf8();
        }
    }
    out
}

fn prev_is_ident(b: &[u8], i: usize) -> bool {
    i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_')
}

/// Length of a raw string `r#*"…"#*` at the start of `s`, if it is one.
fn raw_string_len(s: &[u8]) -> Option<usize> {
    if s.first() != Some(&b'r') {
        return None;
    }
    let hashes = s[1..].iter().take_while(|&&c| c == b'#').count();
    if s.get(1 + hashes) != Some(&b'"') {
        return None;
    }
    let mut close = vec![b'"'];
    close.extend(std::iter::repeat_n(b'#', hashes));
    let body = 2 + hashes;
    let end = s[body..].windows(close.len()).position(|w| w == close)?;
    Some(body + end + close.len())
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// A reader of paths over the stripped code.
struct Lexer<'a> {
    s: &'a [char],
    i: usize,
}

impl Lexer<'_> {
    fn ws(&mut self) {
        while self.i < self.s.len() && self.s[self.i].is_whitespace() {
            self.i += 1;
        }
    }
    fn ident(&mut self) -> Option<String> {
        self.ws();
        let start = self.i;
        while self.i < self.s.len() && is_ident(self.s[self.i]) {
            self.i += 1;
        }
        (self.i > start).then(|| self.s[start..self.i].iter().collect())
    }
    fn eat(&mut self, t: &str) -> bool {
        self.ws();
        let t: Vec<char> = t.chars().collect();
        if self.s[self.i..].starts_with(&t) {
            self.i += t.len();
            true
        } else {
            false
        }
    }
    /// The paths of a use tree after `prefix` (`a::b`, `{x, y::z}`, `*`).
    fn tree(&mut self, prefix: Vec<String>, out: &mut Vec<Vec<String>>) {
        if self.eat("{") {
            loop {
                if self.eat("}") {
                    return;
                }
                self.tree(prefix.clone(), out);
                if !self.eat(",") {
                    self.eat("}");
                    return;
                }
            }
        }
        if self.eat("*") {
            out.push(prefix);
            return;
        }
        let Some(seg) = self.ident() else {
            out.push(prefix);
            return;
        };
        let mut path = prefix;
        path.push(seg);
        let save = self.i;
        if self.eat("::") && !self.eat("<") {
            self.tree(path, out);
        } else {
            self.i = save;
            out.push(path);
        }
    }
}

/// The paths in `code` that start with `crate`, `super` or `self`, each
/// with the inline-module path it sits in and its line.
fn paths_in(code: &str) -> Vec<(Vec<String>, Vec<String>, usize)> {
    let s: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut inline: Vec<(String, usize)> = Vec::new();
    let mut depth = 0usize;
    let mut line = 1;
    let mut i = 0;
    while i < s.len() {
        let c = s[i];
        if c == '\n' {
            line += 1;
        }
        if c == '{' {
            depth += 1;
        }
        if c == '}' {
            depth = depth.saturating_sub(1);
            if inline.last().is_some_and(|&(_, d)| d == depth) {
                inline.pop();
            }
        }
        let word_start = is_ident(c) && (i == 0 || !is_ident(s[i - 1]));
        if !word_start {
            i += 1;
            continue;
        }
        let mut lx = Lexer { s: &s, i };
        let word = lx.ident().unwrap();
        if word == "mod"
            && let Some(name) = lx.ident()
            && lx.eat("{")
        {
            inline.push((name, depth));
            depth += 1;
            i = lx.i;
            continue;
        }
        if matches!(word.as_str(), "crate" | "super" | "self") && lx.eat("::") {
            let mut paths = Vec::new();
            lx.tree(vec![word], &mut paths);
            let inside: Vec<String> = inline.iter().map(|(n, _)| n.clone()).collect();
            // Only whole-path heads: `x::crate::y` does not occur.
            for p in paths {
                out.push((inside.clone(), p, line));
            }
            line += s[i..lx.i].iter().filter(|&&c| c == '\n').count();
            // The group's braces are balanced: skipping them keeps `depth`.
            i = lx.i;
            continue;
        }
        i += word.chars().count();
    }
    out
}

/// The module path of `rel` (a path under `src/`), and its crate.
fn module_of(rel: &Path) -> (Crate, Vec<String>) {
    let parts: Vec<String> = rel
        .with_extension("")
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let krate = if parts[0] == "main" || parts[0] == "cli" {
        Crate::Bin
    } else {
        Crate::Lib
    };
    let mut m = parts;
    if matches!(m.last().map(String::as_str), Some("mod" | "lib" | "main")) {
        m.pop();
    }
    (krate, m)
}

/// Resolves `path` (starting with crate/super/self) written in `module`
/// to the deepest known module of `modules`.
fn resolve(path: &[String], module: &[String], modules: &BTreeSet<Vec<String>>) -> Vec<String> {
    let mut base: Vec<String> = module.to_vec();
    let mut rest = path;
    match path[0].as_str() {
        "crate" => {
            base.clear();
            rest = &path[1..];
        }
        "self" => rest = &path[1..],
        _ => {
            while rest.first().is_some_and(|s| s == "super") {
                base.pop();
                rest = &rest[1..];
            }
        }
    }
    for seg in rest {
        let mut next = base.clone();
        next.push(seg.clone());
        if !modules.contains(&next) {
            break;
        }
        base = next;
    }
    base
}

/// Every import edge among `files`.
fn edges_of(files: &[SourceFile]) -> Vec<Edge> {
    let mut parsed = Vec::new();
    let mut modules: BTreeMap<Crate, BTreeSet<Vec<String>>> = BTreeMap::new();
    for f in files {
        let code = strip(&f.text);
        let paths = paths_in(&code);
        let set = modules.entry(f.krate).or_default();
        set.insert(f.module.clone());
        for (inside, _, _) in &paths {
            for k in 1..=inside.len() {
                let mut m = f.module.clone();
                m.extend(inside[..k].iter().cloned());
                set.insert(m);
            }
        }
        parsed.push(paths);
    }
    let mut edges = Vec::new();
    for (f, paths) in files.iter().zip(parsed) {
        let set = &modules[&f.krate];
        for (inside, path, line) in paths {
            let mut here = f.module.clone();
            here.extend(inside);
            let to = resolve(&path, &here, set);
            // `crate::Name` through the root's re-exports would hide the
            // edge to the defining module: refuse it outside the root.
            if path[0] == "crate" && path.len() > 1 && to.is_empty() && !f.module.is_empty() {
                edges.push(Edge {
                    krate: f.krate,
                    from: f.module.clone(),
                    to: vec![format!("<crate root re-export {}>", path[1..].join("::"))],
                    at: format!("{}:{line}", f.name),
                });
                continue;
            }
            edges.push(Edge {
                krate: f.krate,
                from: f.module.clone(),
                to,
                at: format!("{}:{line}", f.name),
            });
        }
    }
    edges
}

/// The graph of one granularity: for the folder `folder` of crate
/// `krate` (empty for the crate's top level), edges between the nodes
/// strictly inside it, each node the first module path segment below
/// `folder`.
fn graph(
    edges: &[Edge],
    krate: Crate,
    folder: &[String],
) -> BTreeMap<String, BTreeMap<String, String>> {
    let node = |m: &[String]| {
        (m.len() > folder.len() && m.starts_with(folder)).then(|| m[folder.len()].clone())
    };
    let mut g: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    for e in edges.iter().filter(|e| e.krate == krate) {
        if let (Some(a), Some(b)) = (node(&e.from), node(&e.to))
            && a != b
        {
            g.entry(a)
                .or_default()
                .entry(b)
                .or_insert_with(|| e.at.clone());
        }
    }
    g
}

/// A cycle of `g`, as its nodes in order with the edge locations, if any.
fn find_cycle(g: &BTreeMap<String, BTreeMap<String, String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        g: &BTreeMap<String, BTreeMap<String, String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for m in g.get(n).into_iter().flat_map(|t| t.keys()) {
            match state.get(m.as_str()).copied().unwrap_or(0) {
                1 => {
                    let start = stack.iter().position(|s| s == m).unwrap();
                    let mut cycle: Vec<String> = stack[start..].to_vec();
                    cycle.push(m.clone());
                    return Some(cycle);
                }
                0 => {
                    if let Some(c) = visit(m, g, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in g.keys() {
        if state.get(n.as_str()).copied().unwrap_or(0) == 0 {
            let mut stack = Vec::new();
            if let Some(c) = visit(n, g, &mut state, &mut stack) {
                return Some(c);
            }
        }
    }
    None
}

/// The strongly connected components of `g` with two or more nodes.
fn components(g: &BTreeMap<String, BTreeMap<String, String>>) -> Vec<BTreeSet<String>> {
    let nodes: BTreeSet<&String> = g.keys().chain(g.values().flat_map(|t| t.keys())).collect();
    let reach = |from: &String| {
        let mut seen = BTreeSet::new();
        let mut todo = vec![from.clone()];
        while let Some(n) = todo.pop() {
            for m in g.get(&n).into_iter().flat_map(|t| t.keys()) {
                if seen.insert(m.clone()) {
                    todo.push(m.clone());
                }
            }
        }
        seen
    };
    let reachable: BTreeMap<&String, BTreeSet<String>> =
        nodes.iter().map(|&n| (n, reach(n))).collect();
    let mut done = BTreeSet::new();
    let mut out = Vec::new();
    for &n in &nodes {
        if done.contains(n) || !reachable[n].contains(n) {
            continue;
        }
        let scc: BTreeSet<String> = reachable[n]
            .iter()
            .filter(|m| reachable[*m].contains(n))
            .cloned()
            .collect();
        done.extend(scc.iter().cloned());
        if scc.len() > 1 {
            out.push(scc);
        }
    }
    out
}

/// `a -> b (file:line) -> c (file:line) -> a (file:line)`.
fn describe(cycle: &[String], g: &BTreeMap<String, BTreeMap<String, String>>) -> String {
    let mut s = cycle[0].clone();
    for w in cycle.windows(2) {
        s += &format!(" -> {} ({})", w[1], g[&w[0]][&w[1]]);
    }
    s
}

/// Every folder of `krate` among `files` (as module paths), the top level
/// (empty) first.
fn folders(files: &[SourceFile], krate: Crate) -> Vec<Vec<String>> {
    let mut out: BTreeSet<Vec<String>> = BTreeSet::new();
    for f in files.iter().filter(|f| f.krate == krate) {
        for k in 0..f.module.len() {
            out.insert(f.module[..k].to_vec());
        }
    }
    out.into_iter().collect()
}

/// The cycles of every granularity, as messages.
fn cycles(files: &[SourceFile]) -> Vec<String> {
    let edges = edges_of(files);
    let mut found: Vec<String> = edges
        .iter()
        .filter(|e| e.to.len() == 1 && e.to[0].starts_with("<crate root"))
        .map(|e| format!("{}: {} (name the defining module instead)", e.at, e.to[0]))
        .collect();
    for krate in [Crate::Lib, Crate::Bin] {
        for folder in folders(files, krate) {
            let g = graph(&edges, krate, &folder);
            let at = if folder.is_empty() {
                format!("{krate:?} top level")
            } else {
                format!("{krate:?} {}/", folder.join("/"))
            };
            for scc in components(&g) {
                let sub: BTreeMap<String, BTreeMap<String, String>> = scc
                    .iter()
                    .map(|n| {
                        let out = g.get(n).cloned().unwrap_or_default();
                        let out = out.into_iter().filter(|(m, _)| scc.contains(m)).collect();
                        (n.clone(), out)
                    })
                    .collect();
                let c = find_cycle(&sub).expect("a component of 2 or more has a cycle");
                let members: Vec<&str> = scc.iter().map(String::as_str).collect();
                if members.len() > 2 {
                    found.push(format!(
                        "{at}: {} modules import each other ({}), e.g. {}",
                        members.len(),
                        members.join(", "),
                        describe(&c, &sub)
                    ));
                } else {
                    found.push(format!("{at}: {}", describe(&c, &sub)));
                }
            }
        }
    }
    found
}

fn src_files() -> Vec<SourceFile> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    // GLINT_MODULE_GRAPH_SRC=/other/checkout/src checks another tree
    // (e.g. an older main, to see the cycles this test refuses).
    let src = std::env::var_os("GLINT_MODULE_GRAPH_SRC")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
    let mut paths = Vec::new();
    walk(&src, &mut paths);
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let rel = p.strip_prefix(&src).unwrap().to_path_buf();
            let (krate, module) = module_of(&rel);
            SourceFile {
                name: format!("src/{}", rel.display()),
                krate,
                module,
                text: std::fs::read_to_string(&p).unwrap(),
            }
        })
        .collect()
}

/// A fixture crate from (path under src/, source) pairs.
fn fixture(files: &[(&str, &str)]) -> Vec<SourceFile> {
    files
        .iter()
        .map(|(rel, text)| {
            let (krate, module) = module_of(Path::new(rel));
            SourceFile {
                name: format!("src/{rel}"),
                krate,
                module,
                text: text.to_string(),
            }
        })
        .collect()
}

#[test]
fn no_import_cycle_among_src_modules() {
    let files = src_files();
    let edges = edges_of(&files);
    let found = cycles(&files);
    // What the folder rule leaves out: edges between a folder's mod.rs and
    // its children.
    let mut parent_child = 0;
    for e in &edges {
        let up = e.from.len() > e.to.len() && e.from.starts_with(&e.to) && !e.to.is_empty();
        if up {
            parent_child += 1;
        }
    }
    println!(
        "{} files, {} paths into the crate, {} of them from a child into its folder's mod.rs (not counted)",
        files.len(),
        edges.len(),
        parent_child
    );
    assert!(
        found.is_empty(),
        "import cycles in src/:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_checker_finds_cycles_through_function_bodies_groups_and_super() {
    // a -> b through a use group, b -> a through a path in a function body.
    let two = fixture(&[
        ("lib.rs", "pub mod a;\npub mod b;\n"),
        ("a.rs", "use crate::{b::{self, Thing}, c};\npub fn g() {}\n"),
        (
            "b.rs",
            "pub struct Thing;\nfn f() {\n    crate::a::g();\n}\n",
        ),
        ("c.rs", ""),
    ]);
    let found = cycles(&two);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(
        found[0],
        "Lib top level: a -> b (src/a.rs:1) -> a (src/b.rs:3)"
    );

    // Three siblings in a folder, through super::, with a function import.
    let folder = fixture(&[
        ("lib.rs", "pub mod r;\n"),
        ("r/mod.rs", "mod x;\nmod y;\nmod z;\nuse x::f;\n"),
        ("r/x.rs", "use super::y::h;\npub fn f() {}\n"),
        ("r/y.rs", "pub fn h() { super::z::k() }\n"),
        ("r/z.rs", "pub fn k() { let _ = super::super::r::x::f; }\n"),
    ]);
    let found = cycles(&folder);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(
        found[0],
        "Lib r/: 3 modules import each other (x, y, z), e.g. x -> y (src/r/x.rs:1) -> z (src/r/y.rs:1) -> x (src/r/z.rs:1)"
    );

    // No cycle: comments, strings, doc links, `mod tests` and a child's
    // `use super::Item` into its folder's mod.rs do not count.
    let clean = fixture(&[
        ("lib.rs", "pub mod a;\npub mod b;\npub mod r;\n"),
        (
            "a.rs",
            "use crate::b::X;\n#[cfg(test)]\nmod tests {\n    use super::*;\n}\n",
        ),
        (
            "b.rs",
            "//! See [`crate::a`].\npub struct X;\n/* crate::a::y */\nconst S: &str = \"crate::a::z\";\nconst R: &str = r#\"crate::a\"#;\nconst C: char = '\"';\nfn f<'a>(x: &'a str) -> &'a str { x }\n",
        ),
        ("r/mod.rs", "mod p;\npub struct Shared;\npub use p::P;\n"),
        ("r/p.rs", "use super::Shared;\npub struct P(Shared);\n"),
    ]);
    assert_eq!(cycles(&clean), Vec::<String>::new());

    // A path through the crate root's re-export would hide an edge.
    let hidden = fixture(&[
        ("lib.rs", "pub mod a;\npub mod b;\npub use a::Thing;\n"),
        ("a.rs", "pub struct Thing;\nuse crate::b::f;\n"),
        ("b.rs", "pub fn f() -> crate::Thing { todo!() }\n"),
    ]);
    let found = cycles(&hidden);
    assert_eq!(
        found,
        vec!["src/b.rs:1: <crate root re-export Thing> (name the defining module instead)"]
    );
}

#[test]
fn no_source_file_over_500_lines_without_a_reason() {
    let mut over = Vec::new();
    for f in src_files() {
        let lines = f.text.lines().count();
        let header: String = f.text.lines().take(12).collect::<Vec<_>>().join("\n");
        if lines > 500 && !header.contains("over 500 lines") {
            over.push(format!("{} ({lines} lines)", f.name));
        }
    }
    assert!(
        over.is_empty(),
        "files over 500 lines whose header states no reason (write \"over 500 lines: <why>\" in its first 12 lines): {}",
        over.join(", ")
    );
}
