//! Typed reading of the TOML files users write: mission files (docs/mission-format.md) and
//! sweep files (docs/sweep-format.md).
//!
//! A `TableReader` holds one table (a section, or a `[[parameter]]` entry) and removes each
//! key as it reads it with its type and range, so that what is left at `TableReader::finish`
//! is an unknown key. Every failure is one [`InputError`] naming the origin of the key (the file,
//! or the `--set` that wrote it), the full dotted key, the value as written and the rule.

use crate::error::InputError;
use crate::geom::Vec2;
use crate::named::Named;
use toml::Value;

/// Largest number of Monte Carlo runs a mission, a sweep or a command line may ask for.
pub const MAX_RUNS: usize = 10_000_000;

/// The rule of a name that becomes a file name stem.
pub(crate) const FILE_SAFE_RULE: &str =
    "must be a non-empty file-name-safe word (letters, digits, - _ .), not starting with '.'";

/// Whether `name` is usable as a file name stem: letters, digits, `-`, `_`, `.`, not empty
/// and not starting with `.`.
pub(crate) fn is_file_safe(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

/// Parse TOML text into a table; a syntax error names `origin` and the parser's message.
pub(crate) fn parse_table(text: &str, origin: &str) -> Result<toml::Table, InputError> {
    toml::from_str(text).map_err(|e| {
        InputError::new(
            origin,
            "(TOML syntax)",
            "(text)",
            e.to_string().trim().replace('\n', " | "),
        )
    })
}

/// A Monte Carlo run count from `origin`'s `key`: a whole number from 1 to [`MAX_RUNS`].
pub fn check_runs(origin: &str, key: &str, runs: u64) -> Result<usize, InputError> {
    if runs == 0 || runs > MAX_RUNS as u64 {
        return Err(InputError::new(
            origin,
            key,
            runs.to_string(),
            format!("must be a whole number from 1 to {MAX_RUNS}"),
        ));
    }
    Ok(runs as usize)
}

/// Where a (full, dotted) key's value came from, for messages.
pub(crate) type Origins<'a> = &'a dyn Fn(&str) -> String;

/// One TOML table being read; see the module docs.
pub(crate) struct TableReader<'a> {
    table: toml::Table,
    /// The table's own key (`geometry`, `parameter[0]`), or empty at the top level.
    prefix: String,
    origins: Origins<'a>,
    /// The format's documentation page, named in "required" and "unknown key" messages.
    docs: &'static str,
    /// The keys asked for so far: the keys this table knows, for "did you mean" hints.
    asked: Vec<String>,
}

impl<'a> TableReader<'a> {
    pub fn new(
        table: toml::Table,
        prefix: impl Into<String>,
        origins: Origins<'a>,
        docs: &'static str,
    ) -> TableReader<'a> {
        TableReader {
            table,
            prefix: prefix.into(),
            origins,
            docs,
            asked: Vec::new(),
        }
    }

    /// A reader of `table`, which sits at `key` inside this one (a sub-table or an array entry).
    pub(crate) fn nested(&self, key: &str, table: toml::Table) -> TableReader<'a> {
        TableReader::new(table, self.full(key), self.origins, self.docs)
    }

    /// The full dotted key of `key` in this table.
    pub fn full(&self, key: &str) -> String {
        if self.prefix.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.prefix)
        }
    }

    /// An error about `key` of this table.
    pub fn err(&self, key: &str, value: impl Into<String>, rule: impl Into<String>) -> InputError {
        let full = self.full(key);
        InputError::new((self.origins)(&full), full, value, rule)
    }

    /// The table's keys and values still unread.
    pub(crate) fn remaining(&self) -> &toml::Table {
        &self.table
    }

    /// Remove and return `key`.
    pub fn take(&mut self, key: &str) -> Option<Value> {
        self.asked.push(key.to_string());
        self.table.remove(key)
    }

    /// Remove and return `key`, which must be present. When it is missing and a key still
    /// unread is spelt like it, the message names that key.
    pub fn required(&mut self, key: &str) -> Result<Value, InputError> {
        self.take(key).ok_or_else(|| {
            let near = crate::error::nearest_name(key, self.table.keys().map(String::as_str));
            let hint = near
                .map(|k| format!("; the table has {}, is it misspelt?", self.full(k)))
                .unwrap_or_default();
            self.err(
                key,
                "(missing)",
                format!("this key is required (see {}){hint}", self.docs),
            )
        })
    }

    /// `key`'s value, or `None` when it is absent and has a default.
    fn take_or_default<T>(
        &mut self,
        key: &str,
        default: &Option<T>,
    ) -> Result<Option<Value>, InputError> {
        if default.is_some() {
            Ok(self.take(key))
        } else {
            self.required(key).map(Some)
        }
    }

    /// A finite real number (integers accepted) that passes `check`; `default` when absent
    /// (required when `default` is `None`).
    pub fn real(
        &mut self,
        key: &str,
        default: Option<f64>,
        check: impl Fn(f64) -> Result<(), String>,
    ) -> Result<f64, InputError> {
        let Some(v) = self.take_or_default(key, &default)? else {
            return Ok(default.expect("absent only with a default"));
        };
        let x = match &v {
            Value::Float(x) => *x,
            Value::Integer(i) => *i as f64,
            other => return Err(self.err(key, other.to_string(), "must be a number")),
        };
        if !x.is_finite() {
            return Err(self.err(key, v.to_string(), "must be a finite number"));
        }
        check(x).map_err(|rule| self.err(key, v.to_string(), rule))?;
        Ok(x)
    }

    /// A whole number in `[lo, hi]`, or `None` when absent.
    pub(crate) fn optional_integer(
        &mut self,
        key: &str,
        lo: u64,
        hi: u64,
    ) -> Result<Option<u64>, InputError> {
        let Some(v) = self.take(key) else {
            return Ok(None);
        };
        let Value::Integer(i) = v else {
            return Err(self.err(key, v.to_string(), "must be a whole number"));
        };
        if i < lo as i64 || (i as u64) > hi {
            return Err(self.err(
                key,
                i.to_string(),
                format!("must be a whole number from {lo} to {hi}"),
            ));
        }
        Ok(Some(i as u64))
    }

    /// A whole number in `[lo, hi]`; `default` when absent (required when `None`).
    pub(crate) fn integer(
        &mut self,
        key: &str,
        default: Option<u64>,
        lo: u64,
        hi: u64,
    ) -> Result<u64, InputError> {
        if default.is_none() && !self.table.contains_key(key) {
            self.required(key)?;
        }
        Ok(self
            .optional_integer(key, lo, hi)?
            .or(default)
            .expect("present or defaulted"))
    }

    /// A point `[x, y]` of finite numbers; `default` when absent (required when `None`).
    pub fn point(&mut self, key: &str, default: Option<Vec2>) -> Result<Vec2, InputError> {
        let Some(v) = self.take_or_default(key, &default)? else {
            return Ok(default.expect("absent only with a default"));
        };
        let bad = || {
            self.err(
                key,
                v.to_string(),
                "must be a point [x, y] of two finite numbers",
            )
        };
        let Value::Array(items) = &v else {
            return Err(bad());
        };
        if items.len() != 2 {
            return Err(bad());
        }
        let mut xy = [0.0; 2];
        for (slot, item) in xy.iter_mut().zip(items) {
            *slot = match item {
                Value::Float(x) if x.is_finite() => *x,
                Value::Integer(i) => *i as f64,
                _ => return Err(bad()),
            };
        }
        Ok(Vec2::new(xy[0], xy[1]))
    }

    /// [`TableReader::point`], or `None` when absent.
    pub(crate) fn optional_point(&mut self, key: &str) -> Result<Option<Vec2>, InputError> {
        if self.table.contains_key(key) {
            self.point(key, None).map(Some)
        } else {
            self.asked.push(key.to_string());
            Ok(None)
        }
    }

    /// [`TableReader::real`] without a default, or `None` when absent.
    pub(crate) fn optional_real(
        &mut self,
        key: &str,
        check: impl Fn(f64) -> Result<(), String>,
    ) -> Result<Option<f64>, InputError> {
        if self.table.contains_key(key) {
            self.real(key, None, check).map(Some)
        } else {
            self.asked.push(key.to_string());
            Ok(None)
        }
    }

    /// A string, or `None` when absent.
    pub(crate) fn optional_string(&mut self, key: &str) -> Result<Option<String>, InputError> {
        match self.take(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s)),
            Some(v) => Err(self.err(key, v.to_string(), "must be a string")),
        }
    }

    /// A string, which must be present.
    pub fn string(&mut self, key: &str) -> Result<String, InputError> {
        match self.required(key)? {
            Value::String(s) => Ok(s),
            v => Err(self.err(key, v.to_string(), "must be a string")),
        }
    }

    /// A name usable as a file name stem ([`is_file_safe`]), which must be present.
    pub(crate) fn file_safe_name(&mut self, key: &str) -> Result<String, InputError> {
        match self.required(key)? {
            Value::String(s) if is_file_safe(&s) => Ok(s),
            Value::String(s) => Err(self.err(key, format!("{s:?}"), FILE_SAFE_RULE)),
            v => Err(self.err(key, v.to_string(), FILE_SAFE_RULE)),
        }
    }

    /// One of a [`Named`] enum's names, or `None` when absent.
    pub(crate) fn optional_choice<T: Named>(&mut self, key: &str) -> Result<Option<T>, InputError> {
        let Some(name) = self.optional_string(key)? else {
            return Ok(None);
        };
        T::from_name(&name).map(Some).ok_or_else(|| {
            self.err(
                key,
                format!("{name:?}"),
                format!("must be one of {}", T::name_list()),
            )
        })
    }

    /// One of a [`Named`] enum's names; `default` when absent.
    pub fn choice<T: Named>(&mut self, key: &str, default: T) -> Result<T, InputError> {
        Ok(self.optional_choice(key)?.unwrap_or(default))
    }

    /// An array, or `None` when absent.
    pub(crate) fn optional_array(&mut self, key: &str) -> Result<Option<Vec<Value>>, InputError> {
        match self.take(key) {
            None => Ok(None),
            Some(Value::Array(a)) => Ok(Some(a)),
            Some(v) => Err(self.err(key, v.to_string(), "must be an array [ ... ]")),
        }
    }

    /// Fail on the first key left unread.
    pub fn finish(self) -> Result<(), InputError> {
        if let Some((key, value)) = self.table.iter().next() {
            let near = crate::error::nearest_name(key, self.asked.iter().map(String::as_str));
            let hint = near
                .map(|k| format!("; did you mean {}?", self.full(k)))
                .unwrap_or_default();
            return Err(self.err(
                key,
                value.to_string(),
                format!(
                    "unknown key (see {} for the keys of each table){hint}",
                    self.docs
                ),
            ));
        }
        Ok(())
    }
}

/// `x > 0`.
pub fn positive(x: f64) -> Result<(), String> {
    if x > 0.0 {
        Ok(())
    } else {
        Err("must be > 0".into())
    }
}

/// `x >= 0`.
pub(crate) fn non_negative(x: f64) -> Result<(), String> {
    if x >= 0.0 {
        Ok(())
    } else {
        Err("must be >= 0".into())
    }
}

/// `lo <= x <= hi`.
pub fn within(lo: f64, hi: f64) -> impl Fn(f64) -> Result<(), String> {
    move |x| {
        if (lo..=hi).contains(&x) {
            Ok(())
        } else {
            Err(format!("must be in [{lo}, {hi}]"))
        }
    }
}

/// `lo < x <= hi`.
pub(crate) fn above_up_to(lo: f64, hi: f64) -> impl Fn(f64) -> Result<(), String> {
    move |x| {
        if x > lo && x <= hi {
            Ok(())
        } else {
            Err(format!("must be in ({lo}, {hi}]"))
        }
    }
}
