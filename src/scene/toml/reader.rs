//! A typed reader of one TOML table: every getter checks the type and
//! range of its key, and every error and warning names the file, the line
//! and the dotted key.

use super::normalize::normalize_f64;
use std::cell::{Cell, OnceCell, RefCell};
use std::ops::Range;
use std::path::{Path, PathBuf};

use glam::Vec3;
use toml_edit::{Item, Key, Table, TableLike, Value};

use super::LoadOptions;
use super::overrides::{Override, key_under};
use crate::error::{Error, Result};
use crate::limits::{MAX_COEFFICIENT, MAX_INTENSITY};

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

pub(super) fn line_of(text: &str, offset: usize) -> usize {
    let offset = offset.min(text.len());
    text.as_bytes()[..offset]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// Coordinates (positions, edges, translations) are limited to this
/// magnitude, so that a squared distance between two points stays a finite
/// 32-bit float (3 · (2e18)² = 1.2e37 < 3.4e38).
pub(super) const MAX_COORDINATE: f64 = 1e18;

/// What every table of one file shares: the file, its text (and where its
/// lines start), the warnings so far, the options and their `--set`
/// values, and the triangles counted so far.
pub(super) struct Cx<'a> {
    pub(super) file: &'a Path,
    pub(super) text: &'a str,
    pub(super) warnings: RefCell<Vec<String>>,
    pub(super) options: &'a LoadOptions,
    /// Offsets where lines start, made on first use: a line number is
    /// then a binary search, not a scan of the file (a file with tens of
    /// thousands of warnings stays linear).
    pub(super) line_starts: OnceCell<Vec<usize>>,
    /// An empty table, for a table that only `--set` gives.
    pub(super) empty: Table,
    /// Triangles of the scene counted so far (primitives, then glTF models).
    pub(super) triangles: Cell<u64>,
}

impl Cx<'_> {
    /// The 1-based line of byte `offset` of the text.
    pub(super) fn line(&self, offset: usize) -> usize {
        let starts = self.line_starts.get_or_init(|| {
            std::iter::once(0)
                .chain(
                    self.text
                        .bytes()
                        .enumerate()
                        .filter(|&(_, b)| b == b'\n')
                        .map(|(i, _)| i + 1),
                )
                .collect()
        });
        starts.partition_point(|&s| s <= offset)
    }

    /// The `--set` value for the dotted `path`, marked as read.
    pub(super) fn override_at(&self, path: &str) -> Option<&Override> {
        let o = self
            .options
            .overrides
            .iter()
            .rev()
            .find(|o| o.path == path)?;
        o.used.set(true);
        Some(o)
    }

    /// The `--set` value for `path`, without marking it.
    fn source_of(&self, path: &str) -> Option<&Override> {
        self.options.overrides.iter().rev().find(|o| o.path == path)
    }

    /// Refuses `--set` values the reader never read: they name nothing
    /// the scene has.
    pub(super) fn check_overrides_used(&self) -> Result<()> {
        match self.options.overrides.iter().find(|o| !o.used.get()) {
            Some(o) => Err(Error::input(
                Path::new(&o.source),
                None,
                o.path.clone(),
                "names nothing this scene reads: --set changes or adds keys of tables and array entries the scene has (and of [render], [camera], [ambient])",
            )),
            None => Ok(()),
        }
    }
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
        span.map(|s| self.cx.line(s.start))
    }

    /// The `--set` argument that gives `key`, or that gives this table
    /// (or an entry above it) whole.
    fn set_source(&self, key: &str) -> Option<&'a str> {
        let path = self.key_path(key);
        let mut at = path.as_str();
        loop {
            if let Some(o) = self.cx.source_of(at) {
                return Some(o.source.as_str());
            }
            let cut = at.rfind(['.', '['])?;
            at = &at[..cut];
        }
    }

    pub(super) fn err(&self, key: &str, msg: impl Into<String>) -> Error {
        match self.set_source(key) {
            Some(src) => Error::input(Path::new(src), None, self.key_path(key), msg),
            None => Error::input(self.cx.file, self.line_of_key(key), self.key_path(key), msg),
        }
    }

    pub(super) fn table_err(&self, msg: impl Into<String>) -> Error {
        if let Some(src) = self.cx.source_of(&self.name).map(|o| o.source.clone()) {
            return Error::input(Path::new(&src), None, self.name.clone(), msg);
        }
        let line = self.span.clone().map(|s| self.cx.line(s.start));
        Error::input(self.cx.file, line, self.name.clone(), msg)
    }

    pub(super) fn warn(&self, key: &str, msg: impl AsRef<str>) {
        let at = match (self.set_source(key), self.line_of_key(key)) {
            (Some(src), _) => src.to_string(),
            (None, Some(l)) => format!("{}:{l}", self.cx.file.display()),
            (None, None) => self.cx.file.display().to_string(),
        };
        self.cx.warnings.borrow_mut().push(format!(
            "{at}: {}: {}",
            self.key_path(key),
            msg.as_ref()
        ));
    }

    /// Refuses every key not in `allowed`, in the file or from `--set`.
    pub(super) fn only(&self, allowed: &[&str]) -> Result<()> {
        let unknown = |key: &str| {
            let mut list = allowed.to_vec();
            list.sort_unstable();
            self.err(
                key,
                format!("unknown key (allowed here: {})", list.join(", ")),
            )
        };
        for (key, _) in self.table.iter() {
            if !allowed.contains(&key) {
                return Err(unknown(key));
            }
        }
        for o in &self.cx.options.overrides {
            if let Some(key) = key_under(&o.path, &self.name)
                && !allowed.contains(&key)
            {
                o.used.set(true);
                return Err(unknown(key));
            }
        }
        Ok(())
    }

    /// The value of `key`: the `--set` value where one is given, else the
    /// file's.
    pub(super) fn get(&self, key: &str) -> Option<&'a Item> {
        let cx: &'a Cx<'a> = self.cx;
        if let Some(o) = cx.override_at(&self.key_path(key)) {
            return Some(&o.value);
        }
        self.table.get(key).filter(|i| !i.is_none())
    }

    /// True when `--set` gives a key inside `key` (so that a table the
    /// file lacks is read anyway).
    fn set_inside(&self, key: &str) -> bool {
        let path = self.key_path(key);
        self.cx.options.overrides.iter().any(|o| {
            o.path
                .strip_prefix(path.as_str())
                .is_some_and(|r| r.starts_with('.'))
        })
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
            return Err(self.err(
                key,
                format!("{v} is too large for a 32-bit float (largest 3.4e38)"),
            ));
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

    /// Three finite numbers, as f64 (no 32-bit range check yet).
    pub(super) fn vec3_f64(&self, key: &str) -> Result<Option<[f64; 3]>> {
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
        let mut out = [0.0f64; 3];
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
            if !x.is_finite() {
                return Err(self.err(
                    key,
                    format!("element {k} must be a finite number, found {x}"),
                ));
            }
            out[k] = x;
        }
        Ok(Some(out))
    }

    /// Three numbers of magnitude at most `max` (within f32's range).
    pub(super) fn vec3_within(&self, key: &str, max: f64, what: &str) -> Result<Option<Vec3>> {
        let Some(v) = self.vec3_f64(key)? else {
            return Ok(None);
        };
        let max = max.min(f32::MAX as f64);
        if let Some(k) = (0..3).find(|&k| v[k].abs() > max) {
            return Err(self.err(
                key,
                format!(
                    "element {k} ({}) is too large: {what} are limited to ±{max:e}",
                    v[k]
                ),
            ));
        }
        Ok(Some(Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)))
    }

    pub(super) fn vec3(&self, key: &str) -> Result<Option<Vec3>> {
        self.vec3_within(key, f32::MAX as f64, "32-bit floats")
    }

    /// A position, an edge or a translation: within [`MAX_COORDINATE`].
    pub(super) fn position(&self, key: &str) -> Result<Option<Vec3>> {
        self.vec3_within(key, MAX_COORDINATE, "coordinates")
    }

    /// A direction: non-zero; normalized in f32 (as ever, so images stay
    /// the same bits), or in f64 where f32's square of the length would
    /// overflow or underflow: any finite non-zero vector is a direction.
    pub(super) fn direction(&self, key: &str) -> Result<Option<Vec3>> {
        let Some(v) = self.vec3_f64(key)? else {
            return Ok(None);
        };
        let f = Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32);
        if f.is_finite() && f.length_squared().is_normal() {
            return Ok(Some(f.normalize()));
        }
        match normalize_f64(v) {
            Some(n) => Ok(Some(n)),
            None => Err(self.err(key, "must be a non-zero vector")),
        }
    }

    /// A reflectivity: warns when a channel is outside [0, 1]; refused
    /// beyond [`MAX_COEFFICIENT`].
    pub(super) fn coefficient(&self, key: &str) -> Result<Option<Vec3>> {
        let v = self.vec3_within(key, MAX_COEFFICIENT as f64, "reflectivities")?;
        if let Some(c) = v.filter(|c| c.min_element() < 0.0 || c.max_element() > 1.0) {
            self.warn(
                key,
                format!("[{}, {}, {}] has a channel outside [0, 1]", c.x, c.y, c.z),
            );
        }
        Ok(v)
    }

    /// An intensity (or a background colour): warns when a channel is
    /// negative; refused beyond [`MAX_INTENSITY`], past which the image
    /// would overflow.
    pub(super) fn intensity(&self, key: &str) -> Result<Option<Vec3>> {
        let v = self.vec3_within(
            key,
            MAX_INTENSITY as f64,
            "intensities (larger ones overflow the image)",
        )?;
        if v.is_some_and(|c| c.min_element() < 0.0) {
            self.warn(key, "has a negative channel");
        }
        Ok(v)
    }

    pub(super) fn sub(&self, key: &str) -> Result<Option<Tbl<'a>>> {
        let Some(item) = self.get(key) else {
            if self.set_inside(key) {
                return Ok(Some(Tbl {
                    cx: self.cx,
                    name: self.key_path(key),
                    table: &self.cx.empty,
                    span: None,
                }));
            }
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
