//! A small typed reader over a TOML table that produces [`CellError`]s naming the
//! file, the dotted field path and what was expected.
//!
//! serde's messages name neither the file nor, for nested tables, the full path;
//! the cell file is hand-edited, so its errors must be exact. Every table is read
//! through a [`Fields`], and [`Fields::finish`] rejects keys nobody asked for,
//! pointing at the key with the same stem when only the unit suffix differs
//! (`margin_mm` → `margin_m`).

use crate::error::{CellError, Result};
use std::cell::RefCell;
use std::path::{Path, PathBuf};

/// Unit suffixes used in key names; a key's stem is the key without one of these.
const UNIT_SUFFIXES: &[&str] = &[
    "_m", "_mm", "_cm", "_deg", "_rad", "_s", "_ms", "_m_s", "_rad_s", "_deg_s",
];

/// One TOML table being read, with the keys read so far.
pub(crate) struct Fields<'a> {
    file: &'a Path,
    path: String,
    table: &'a toml::Table,
    used: RefCell<Vec<&'static str>>,
}

impl<'a> Fields<'a> {
    /// Reader for the top-level table of `file`.
    pub(crate) fn root(file: &'a Path, table: &'a toml::Table) -> Self {
        Self {
            file,
            path: String::new(),
            table,
            used: RefCell::new(Vec::new()),
        }
    }

    fn field(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    pub(crate) fn file(&self) -> PathBuf {
        self.file.to_path_buf()
    }

    fn get(&self, key: &'static str) -> Option<&'a toml::Value> {
        self.used.borrow_mut().push(key);
        self.table.get(key)
    }

    fn missing(&self, key: &str, expected: &str) -> CellError {
        // A key with the same stem but another unit suffix is a unit mistake.
        if let Some(other) = self
            .table
            .keys()
            .find(|k| k.as_str() != key && stem(k) == stem(key))
        {
            return CellError::UnknownField {
                file: self.file(),
                field: self.field(other),
                expected: format!("`{key}` (unit suffix differs; {expected})"),
            };
        }
        CellError::MissingField {
            file: self.file(),
            field: self.field(key),
            expected: expected.into(),
        }
    }

    pub(crate) fn invalid(&self, key: &str, expected: &str, found: impl ToString) -> CellError {
        CellError::InvalidField {
            file: self.file(),
            field: self.field(key),
            expected: expected.into(),
            found: found.to_string(),
        }
    }

    /// A required number (integers are accepted as floats).
    pub(crate) fn f64(&self, key: &'static str, expected: &str) -> Result<f64> {
        let v = self.get(key).ok_or_else(|| self.missing(key, expected))?;
        as_f64(v).ok_or_else(|| self.invalid(key, expected, describe(v)))
    }

    /// An optional number with a default.
    pub(crate) fn f64_or(&self, key: &'static str, default: f64, expected: &str) -> Result<f64> {
        match self.get(key) {
            None => Ok(default),
            Some(v) => as_f64(v).ok_or_else(|| self.invalid(key, expected, describe(v))),
        }
    }

    /// A required number within `[min, max]`.
    pub(crate) fn f64_in(
        &self,
        key: &'static str,
        min: f64,
        max: f64,
        expected: &str,
    ) -> Result<f64> {
        let x = self.f64(key, expected)?;
        if !(min..=max).contains(&x) {
            return Err(self.invalid(key, expected, x));
        }
        Ok(x)
    }

    /// A required array of exactly `N` numbers.
    pub(crate) fn array<const N: usize>(
        &self,
        key: &'static str,
        expected: &str,
    ) -> Result<[f64; N]> {
        let v = self.get(key).ok_or_else(|| self.missing(key, expected))?;
        let arr = v
            .as_array()
            .ok_or_else(|| self.invalid(key, expected, describe(v)))?;
        if arr.len() != N {
            return Err(self.invalid(key, expected, format!("{} values", arr.len())));
        }
        let mut out = [0.0; N];
        for (o, x) in out.iter_mut().zip(arr) {
            *o = as_f64(x).ok_or_else(|| self.invalid(key, expected, describe(x)))?;
        }
        Ok(out)
    }

    /// A required string.
    pub(crate) fn string(&self, key: &'static str, expected: &str) -> Result<String> {
        let v = self.get(key).ok_or_else(|| self.missing(key, expected))?;
        v.as_str()
            .map(str::to_string)
            .ok_or_else(|| self.invalid(key, expected, describe(v)))
    }

    /// A required sub-table.
    pub(crate) fn table(&self, key: &'static str, expected: &str) -> Result<Fields<'a>> {
        let v = self.get(key).ok_or_else(|| self.missing(key, expected))?;
        let t = v
            .as_table()
            .ok_or_else(|| self.invalid(key, expected, describe(v)))?;
        Ok(Fields {
            file: self.file,
            path: self.field(key),
            table: t,
            used: RefCell::new(Vec::new()),
        })
    }

    /// A required array of tables (`[[key]]`), each as a reader.
    pub(crate) fn tables(&self, key: &'static str, expected: &str) -> Result<Vec<Fields<'a>>> {
        let v = self.get(key).ok_or_else(|| self.missing(key, expected))?;
        let arr = v
            .as_array()
            .ok_or_else(|| self.invalid(key, expected, describe(v)))?;
        arr.iter()
            .enumerate()
            .map(|(i, x)| {
                let t = x
                    .as_table()
                    .ok_or_else(|| self.invalid(key, expected, describe(x)))?;
                Ok(Fields {
                    file: self.file,
                    path: format!("{}[{i}]", self.field(key)),
                    table: t,
                    used: RefCell::new(Vec::new()),
                })
            })
            .collect()
    }

    /// An optional array of tables; absent means empty.
    pub(crate) fn tables_or_empty(
        &self,
        key: &'static str,
        expected: &str,
    ) -> Result<Vec<Fields<'a>>> {
        if self.table.contains_key(key) {
            self.tables(key, expected)
        } else {
            self.used.borrow_mut().push(key);
            Ok(Vec::new())
        }
    }

    /// The raw key/value pairs of this table, for tables keyed by name (joint maps).
    pub(crate) fn entries(&self) -> impl Iterator<Item = (&'a String, &'a toml::Value)> {
        self.table.iter()
    }

    /// The dotted path of this table.
    pub(crate) fn path(&self) -> &str {
        &self.path
    }

    /// Rejects keys that were never asked for.
    pub(crate) fn finish(self) -> Result<()> {
        let used = self.used.borrow();
        for key in self.table.keys() {
            if used.iter().any(|u| u == key) {
                continue;
            }
            let key_stem = stem(key);
            let hint: Vec<&str> = used
                .iter()
                .copied()
                .filter(|u| stem(u) == key_stem)
                .collect();
            let expected = if hint.is_empty() {
                format!("one of {}", used.join(", "))
            } else {
                format!("`{}` (unit suffix differs)", hint.join("`, `"))
            };
            return Err(CellError::UnknownField {
                file: self.file(),
                field: self.field(key),
                expected,
            });
        }
        Ok(())
    }
}

fn stem(key: &str) -> &str {
    UNIT_SUFFIXES
        .iter()
        .filter_map(|s| key.strip_suffix(s))
        .min_by_key(|s| s.len())
        .unwrap_or(key)
}

fn as_f64(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// A short description of a TOML value for error messages.
pub(crate) fn describe(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => format!("string {s:?}"),
        toml::Value::Integer(i) => format!("integer {i}"),
        toml::Value::Float(x) => format!("number {x}"),
        toml::Value::Boolean(b) => format!("boolean {b}"),
        toml::Value::Datetime(d) => format!("date {d}"),
        toml::Value::Array(a) => format!("array of {}", a.len()),
        toml::Value::Table(_) => "table".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> toml::Table {
        s.parse().unwrap_or_default()
    }

    #[test]
    fn unit_suffix_mismatch_names_the_known_key() {
        let t = parse("margin_mm = 20");
        let f = Fields::root(Path::new("cell.toml"), &t);
        assert!(f.f64("margin_m", "metres").is_err());
        let err = f.finish().err().map(|e| e.to_string()).unwrap_or_default();
        assert!(
            err.contains("margin_mm") && err.contains("`margin_m`"),
            "{err}"
        );
    }

    #[test]
    fn nested_paths_and_sizes_are_reported() {
        let t = parse("[[arms]]\nbase_xyz_m = [1, 2]\n");
        let f = Fields::root(Path::new("c.toml"), &t);
        let arms = f.tables("arms", "arm tables").unwrap_or_default();
        let err = arms[0]
            .array::<3>("base_xyz_m", "3 numbers")
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            err.contains("arms[0].base_xyz_m") && err.contains("2 values"),
            "{err}"
        );
    }
}
