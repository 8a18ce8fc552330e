//! `--set key.path=value`: scene values given on the command line.
//!
//! The value is parsed as a TOML value (`64`, `[1, 0, 0]`, `"gouraud"`,
//! `{ fov_y = 30 }`; a bare word such as `gouraud` is taken as a string)
//! and read by the very reader that reads the file, in place of the file's
//! value at that key: the same type checks, ranges and messages, with the
//! `--set` argument named as the place instead of the file and line.
//!
//! A path is dotted keys with array indices: `render.spp`,
//! `camera.fov_y`, `lights[0].diffuse`, `materials.red.kd`,
//! `objects[2].translation`. It may name a key the file leaves out (in a
//! table or array entry that exists, or in `[render]`, `[camera]` and
//! `[ambient]`, which need not exist), or a whole value (`lights = [{...}]`
//! replaces every light). A path that names nothing the scene reads
//! (`lights[5]` of a scene with two lights, a material the file does not
//! define) is an error.

use std::cell::Cell;

use toml_edit::{Item, Value};

/// One `--set` argument, parsed.
#[derive(Debug, Clone)]
pub struct Override {
    /// The key path, normalized: `lights[0].diffuse`.
    pub path: String,
    /// The value.
    pub value: Item,
    /// The argument as given, for messages: `--set lights[0].diffuse=[1,0,0]`.
    pub source: String,
    /// Set when the reader read it.
    pub(super) used: Cell<bool>,
}

impl Override {
    /// Parses `KEY.PATH=VALUE`.
    pub fn parse(arg: &str) -> Result<Override, String> {
        let source = format!("--set {arg}");
        let Some((key, value)) = arg.split_once('=') else {
            return Err(format!(
                "{source}: expected KEY=VALUE, e.g. --set render.spp=64"
            ));
        };
        let path = normalize_path(key.trim()).map_err(|m| format!("{source}: {m}"))?;
        let text = value.trim();
        let value = match text.parse::<Value>() {
            Ok(v) => v,
            Err(_) if is_bare_word(text) => Value::from(text),
            Err(e) => {
                let why = e.to_string();
                let why = why.lines().map(str::trim).filter(|l| !l.is_empty());
                return Err(format!(
                    "{source}: the value is not a TOML value ({})",
                    why.collect::<Vec<_>>().join("; ")
                ));
            }
        };
        Ok(Override {
            path,
            value: Item::Value(value),
            source,
            used: Cell::new(false),
        })
    }

    /// Parses every argument.
    pub fn parse_all(args: &[String]) -> Result<Vec<Override>, String> {
        args.iter().map(|a| Override::parse(a)).collect()
    }
}

fn is_bare_word(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        && s.starts_with(|c: char| c.is_ascii_alphabetic())
}

/// `a.b[3].c` with bare keys (letters, digits, `_`, `-`) and indices.
fn normalize_path(key: &str) -> Result<String, String> {
    if key.is_empty() {
        return Err("the key is empty".into());
    }
    let mut out = Vec::new();
    for part in key.split('.') {
        let (name, rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        let bare = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        if !bare {
            return Err(format!(
                "\"{part}\" is not a key: keys are letters, digits, '_' and '-', with [N] for an array entry"
            ));
        }
        let mut seg = name.to_string();
        let mut rest = rest;
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .filter(|_| rest.starts_with('['))
                .ok_or_else(|| format!("\"{part}\": expected [N] after the key"))?;
            let index: usize = rest[1..close]
                .trim()
                .parse()
                .map_err(|_| format!("\"{part}\": the index must be a whole number"))?;
            seg.push_str(&format!("[{index}]"));
            rest = &rest[close + 1..];
        }
        out.push(seg);
    }
    Ok(out.join("."))
}

/// The first segment of `path` after `prefix` (a table's dotted name, ""
/// for the root), without its array index: the key of that table the
/// path goes through. `None` when `path` is not under `prefix`.
pub(super) fn key_under<'p>(path: &'p str, prefix: &str) -> Option<&'p str> {
    let rest = if prefix.is_empty() {
        path
    } else {
        path.strip_prefix(prefix)?.strip_prefix('.')?
    };
    let seg = rest.split('.').next()?;
    Some(seg.split('[').next().unwrap_or(seg))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_and_values_parse() {
        let o = Override::parse("lights[0].diffuse=[1, 0, 0]").unwrap();
        assert_eq!(o.path, "lights[0].diffuse");
        assert_eq!(o.value.as_array().map(|a| a.len()), Some(3));
        let o = Override::parse("render.shading=gouraud").unwrap();
        assert_eq!(o.value.as_str(), Some("gouraud"));
        let o = Override::parse("render.spp = 64").unwrap();
        assert_eq!(o.value.as_integer(), Some(64));
        assert_eq!(o.source, "--set render.spp = 64");
        assert!(Override::parse("render.spp").is_err());
        assert!(Override::parse("=3").is_err());
        assert!(Override::parse("a..b=3").is_err());
        assert!(Override::parse("lights[x].diffuse=3").is_err());
        assert!(Override::parse("render.spp=[1,").is_err());
        assert_eq!(key_under("lights[0].diffuse", ""), Some("lights"));
        assert_eq!(key_under("lights[0].diffuse", "lights[0]"), Some("diffuse"));
        assert_eq!(key_under("render.spp", "camera"), None);
        assert_eq!(key_under("rendering.spp", "render"), None);
    }
}
