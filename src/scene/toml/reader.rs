//! A typed reader of one TOML table: every getter checks the type and
//! range of its key, and every error and warning names the file, the line
//! and the dotted key.

use std::cell::RefCell;
use std::ops::Range;
use std::path::{Path, PathBuf};

use glam::Vec3;
use toml_edit::{Item, Key, TableLike, Value};

use super::LoadOptions;
use crate::error::{Error, Result};

pub(super) fn line_of(text: &str, offset: usize) -> usize {
    let offset = offset.min(text.len());
    text.as_bytes()[..offset]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// What every table of one file shares: the file, its text, the warnings
/// so far and the options.
pub(super) struct Cx<'a> {
    pub(super) file: &'a Path,
    pub(super) text: &'a str,
    pub(super) warnings: RefCell<Vec<String>>,
    pub(super) options: LoadOptions,
}

/// A table being read, with its dotted name for messages.
pub(super) struct Tbl<'a> {
    pub(super) cx: &'a Cx<'a>,
    pub(super) name: String,
    pub(super) table: &'a dyn TableLike,
    pub(super) span: Option<Range<usize>>,
}

pub(super) fn describe(item: &Item) -> String {
    match item {
        Item::None => "nothing".into(),
        Item::Table(_) => "a table".into(),
        Item::ArrayOfTables(_) => "an array of tables".into(),
        Item::Value(v) => match v {
            Value::String(s) => format!("the string {:?}", s.value()),
            Value::Integer(i) => format!("the integer {}", i.value()),
            Value::Float(f) => format!("the float {}", f.value()),
            Value::Boolean(b) => format!("the boolean {}", b.value()),
            Value::Datetime(_) => "a date-time".into(),
            Value::Array(a) => format!("an array of {} items", a.len()),
            Value::InlineTable(_) => "an inline table".into(),
        },
    }
}

impl<'a> Tbl<'a> {
    pub(super) fn key_path(&self, key: &str) -> String {
        if self.name.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.name)
        }
    }

    pub(super) fn line_of_key(&self, key: &str) -> Option<usize> {
        let span = self
            .table
            .key(key)
            .and_then(Key::span)
            .or_else(|| self.table.get(key).and_then(Item::span))
            .or_else(|| self.span.clone());
        span.map(|s| line_of(self.cx.text, s.start))
    }

    pub(super) fn err(&self, key: &str, msg: impl Into<String>) -> Error {
        Error::input(self.cx.file, self.line_of_key(key), self.key_path(key), msg)
    }

    pub(super) fn table_err(&self, msg: impl Into<String>) -> Error {
        let line = self.span.clone().map(|s| line_of(self.cx.text, s.start));
        Error::input(self.cx.file, line, self.name.clone(), msg)
    }

    pub(super) fn warn(&self, key: &str, msg: impl AsRef<str>) {
        let at = match self.line_of_key(key) {
            Some(l) => format!("{}:{l}", self.cx.file.display()),
            None => self.cx.file.display().to_string(),
        };
        self.cx.warnings.borrow_mut().push(format!(
            "{at}: {}: {}",
            self.key_path(key),
            msg.as_ref()
        ));
    }

    /// Refuses every key not in `allowed`.
    pub(super) fn only(&self, allowed: &[&str]) -> Result<()> {
        for (key, _) in self.table.iter() {
            if !allowed.contains(&key) {
                let mut list = allowed.to_vec();
                list.sort_unstable();
                return Err(self.err(
                    key,
                    format!("unknown key (allowed here: {})", list.join(", ")),
                ));
            }
        }
        Ok(())
    }

    pub(super) fn get(&self, key: &str) -> Option<&'a Item> {
        self.table.get(key).filter(|i| !i.is_none())
    }

    pub(super) fn number(&self, key: &str) -> Result<Option<f32>> {
        let Some(item) = self.get(key) else {
            return Ok(None);
        };
        let v = match item.as_value() {
            Some(Value::Float(f)) => *f.value(),
            Some(Value::Integer(i)) => *i.value() as f64,
            _ => {
                return Err(self.err(key, format!("expected a number, found {}", describe(item))));
            }
        };
        if !v.is_finite() {
            return Err(self.err(key, format!("must be a finite number, found {v}")));
        }
        if v.abs() > f32::MAX as f64 {
            return Err(self.err(key, format!("{v} is too large for a 32-bit float")));
        }
        Ok(Some(v as f32))
    }

    pub(super) fn positive(&self, key: &str) -> Result<Option<f32>> {
        match self.number(key)? {
            Some(v) if v <= 0.0 => Err(self.err(key, format!("must be greater than 0, found {v}"))),
            v => Ok(v),
        }
    }

    pub(super) fn integer(&self, key: &str, range: Range<i64>) -> Result<Option<u32>> {
        let Some(item) = self.get(key) else {
            return Ok(None);
        };
        let Some(v) = item.as_integer() else {
            return Err(self.err(
                key,
                format!("expected an integer, found {}", describe(item)),
            ));
        };
        if !range.contains(&v) {
            return Err(self.err(
                key,
                format!(
                    "{v} is out of range: it must be in {}..={}",
                    range.start,
                    range.end - 1
                ),
            ));
        }
        Ok(Some(v as u32))
    }

    pub(super) fn boolean(&self, key: &str) -> Result<Option<bool>> {
        let Some(item) = self.get(key) else {
            return Ok(None);
        };
        item.as_bool().map(Some).ok_or_else(|| {
            self.err(
                key,
                format!("expected true or false, found {}", describe(item)),
            )
        })
    }

    pub(super) fn string(&self, key: &str) -> Result<Option<&'a str>> {
        let Some(item) = self.get(key) else {
            return Ok(None);
        };
        item.as_str()
            .map(Some)
            .ok_or_else(|| self.err(key, format!("expected a string, found {}", describe(item))))
    }

    pub(super) fn vec3(&self, key: &str) -> Result<Option<Vec3>> {
        let Some(item) = self.get(key) else {
            return Ok(None);
        };
        let bad = || {
            self.err(
                key,
                format!("expected an array of 3 numbers, found {}", describe(item)),
            )
        };
        let Some(arr) = item.as_array() else {
            return Err(bad());
        };
        if arr.len() != 3 {
            return Err(bad());
        }
        let mut out = [0.0f32; 3];
        for (k, v) in arr.iter().enumerate() {
            let x = match v {
                Value::Float(f) => *f.value(),
                Value::Integer(i) => *i.value() as f64,
                other => {
                    return Err(self.err(
                        key,
                        format!(
                            "element {k} must be a number, found {}",
                            describe(&Item::Value(other.clone()))
                        ),
                    ));
                }
            };
            if !x.is_finite() || x.abs() > f32::MAX as f64 {
                return Err(self.err(
                    key,
                    format!("element {k} must be a finite number, found {x}"),
                ));
            }
            out[k] = x as f32;
        }
        Ok(Some(Vec3::from(out)))
    }

    /// A direction: non-zero; returned normalized.
    pub(super) fn direction(&self, key: &str) -> Result<Option<Vec3>> {
        match self.vec3(key)? {
            Some(v) if v.length_squared() == 0.0 || !v.length_squared().is_normal() => {
                Err(self.err(key, "must be a non-zero vector"))
            }
            Some(v) => Ok(Some(v.normalize())),
            None => Ok(None),
        }
    }

    /// A reflectivity: warns when a channel is outside [0, 1].
    pub(super) fn coefficient(&self, key: &str) -> Result<Option<Vec3>> {
        let v = self.vec3(key)?;
        if let Some(c) = v.filter(|c| c.min_element() < 0.0 || c.max_element() > 1.0) {
            self.warn(
                key,
                format!("[{}, {}, {}] has a channel outside [0, 1]", c.x, c.y, c.z),
            );
        }
        Ok(v)
    }

    /// An intensity: warns when a channel is negative.
    pub(super) fn intensity(&self, key: &str) -> Result<Option<Vec3>> {
        let v = self.vec3(key)?;
        if v.is_some_and(|c| c.min_element() < 0.0) {
            self.warn(key, "has a negative channel");
        }
        Ok(v)
    }

    pub(super) fn sub(&self, key: &str) -> Result<Option<Tbl<'a>>> {
        let Some(item) = self.get(key) else {
            return Ok(None);
        };
        match item.as_table_like() {
            Some(table) => Ok(Some(Tbl {
                cx: self.cx,
                name: self.key_path(key),
                table,
                span: item
                    .span()
                    .or_else(|| self.table.key(key).and_then(Key::span)),
            })),
            None => Err(self.err(key, format!("expected a table, found {}", describe(item)))),
        }
    }

    /// An array of tables (`[[key]]` or `key = [{..}, ..]`).
    pub(super) fn tables(&self, key: &str) -> Result<Vec<Tbl<'a>>> {
        let Some(item) = self.get(key) else {
            return Ok(Vec::new());
        };
        let name = |k: usize| format!("{}[{k}]", self.key_path(key));
        match item {
            Item::ArrayOfTables(arr) => Ok(arr
                .iter()
                .enumerate()
                .map(|(k, t)| Tbl {
                    cx: self.cx,
                    name: name(k),
                    table: t,
                    span: t.span(),
                })
                .collect()),
            Item::Value(Value::Array(arr)) => arr
                .iter()
                .enumerate()
                .map(|(k, v)| match v {
                    Value::InlineTable(t) => Ok(Tbl {
                        cx: self.cx,
                        name: name(k),
                        table: t,
                        span: t.span(),
                    }),
                    _ => Err(self.err(key, format!("element {k} must be a table"))),
                })
                .collect(),
            _ => Err(self.err(
                key,
                format!(
                    "expected an array of tables ([[{key}]]), found {}",
                    describe(item)
                ),
            )),
        }
    }
}

/// `relative` (a path in the scene file) against the scene file's folder.
pub(super) fn resolve(scene_file: &Path, relative: &str) -> PathBuf {
    let p = Path::new(relative);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        scene_file
            .parent()
            .unwrap_or_else(|| Path::new("."))
            .join(p)
    }
}
