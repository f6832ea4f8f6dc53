//! The sweep file (TOML, docs/sweep-format.md): what to vary, over which base mission, with
//! which schemes, planner method, Monte Carlo runs and seed, and which plots to draw.
//!
//! [`Sweep::load`] reads and validates it. Every rule it breaks is one [`InputError`] naming
//! the sweep file, the key (`parameter[0].values[2]`), the value and the rule. The base mission
//! (a path relative to the sweep file, or the embedded paper mission) is validated by the
//! mission rules; each point's mission is validated again when the grid is built.

use crate::channel::ChannelMode;
use crate::error::InputError;
use crate::link::Scheme;
use crate::mission::{Mission, Override, EMBEDDED_ORIGIN, PAPER_MISSION_TOML};
use crate::plan::Method;
use serde::{Deserialize, Serialize};
use std::path::Path;
use toml::Value;

/// Largest number of points (product of the parameters' value counts) a sweep may have.
pub const MAX_POINTS: usize = 100_000;

/// The top-level keys of a sweep file.
const TOP_KEYS: [&str; 12] = [
    "name",
    "description",
    "mission",
    "set",
    "schemes",
    "method",
    "runs",
    "seed",
    "streams",
    "channel",
    "parameter",
    "plot",
];

/// How each point's random streams are seeded (docs/sweep-format.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Streams {
    /// Each point flies with its own seed, mixed from the sweep seed and the point index.
    PerPoint,
    /// Every point flies with the sweep seed itself (common random numbers: smoother curves,
    /// correlated points).
    Common,
}

impl Streams {
    pub const NAMES: [&'static str; 2] = ["per-point", "common"];
}

/// One swept mission key and its values, in the order given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parameter {
    /// A mission key `section.key` (docs/mission-format.md).
    pub key: String,
    pub values: Vec<Value>,
}

/// What a plot shows on its y axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlotQuantity {
    /// Planned (worst-case bound) and realised ASR, bits/s/Hz.
    Asr,
    /// Planned and realised average harvested power, mW.
    Harvested,
}

impl PlotQuantity {
    pub const NAMES: [&'static str; 2] = ["asr", "harvested"];
}

/// One figure drawn from the results, as `<name>.svg` and `<name>.png` next to results.csv.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlotSpec {
    pub name: String,
    /// The parameter on the x axis.
    pub x: String,
    /// For a point-valued parameter (`[x, y]`), which component is plotted (0 or 1).
    pub x_component: Option<usize>,
    pub x_label: String,
    pub y: PlotQuantity,
    pub title: String,
}

/// A validated sweep file, with the values it leaves to the base mission resolved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    pub name: String,
    pub description: String,
    /// The base mission as written in the sweep file (relative to it), or `None` for the
    /// embedded paper mission.
    pub mission: Option<String>,
    /// `section.key=VALUE` overrides applied to the base mission before the parameters.
    pub set: Vec<String>,
    /// Schemes in their fixed order (FUJ, GJT, WoJ).
    pub schemes: Vec<Scheme>,
    pub method: Method,
    pub runs: usize,
    pub seed: u64,
    pub streams: Streams,
    /// The simulator's channel: stochastic (LoS/NLoS and fading) or the average channel.
    pub channel: ChannelMode,
    /// Outermost first: the last parameter varies fastest (docs/sweep-format.md).
    pub parameters: Vec<Parameter>,
    pub plots: Vec<PlotSpec>,
}

/// The base mission of a sweep: its TOML table (before overrides) and its origin for messages.
#[derive(Debug, Clone)]
pub struct BaseMission {
    pub table: toml::Table,
    pub origin: String,
    /// The `set` overrides, parsed.
    pub set: Vec<Override>,
    /// The base mission with `set` applied, validated.
    pub mission: Mission,
}

/// A loaded sweep: the spec, its base mission and where it came from.
#[derive(Debug, Clone)]
pub struct Sweep {
    pub spec: SweepSpec,
    pub base: BaseMission,
    /// The sweep file's path as given, for messages.
    pub origin: String,
}

struct Reader<'a> {
    origin: &'a str,
    prefix: String,
    table: toml::Table,
}

impl Reader<'_> {
    fn full(&self, key: &str) -> String {
        if self.prefix.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.prefix)
        }
    }

    fn err(&self, key: &str, value: impl Into<String>, rule: impl Into<String>) -> InputError {
        InputError::new(self.origin, self.full(key), value, rule)
    }

    fn take(&mut self, key: &str) -> Option<Value> {
        self.table.remove(key)
    }

    fn required(&mut self, key: &str) -> Result<Value, InputError> {
        self.take(key).ok_or_else(|| {
            self.err(
                key,
                "(missing)",
                "this key is required (see docs/sweep-format.md)",
            )
        })
    }

    fn string(&mut self, key: &str) -> Result<Option<String>, InputError> {
        match self.take(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s)),
            Some(v) => Err(self.err(key, v.to_string(), "must be a string")),
        }
    }

    fn integer(&mut self, key: &str, lo: u64, hi: u64) -> Result<Option<u64>, InputError> {
        match self.take(key) {
            None => Ok(None),
            Some(Value::Integer(i)) if i >= lo as i64 && (i as u64) <= hi => Ok(Some(i as u64)),
            Some(v) => Err(self.err(
                key,
                v.to_string(),
                format!("must be a whole number from {lo} to {hi}"),
            )),
        }
    }

    fn array(&mut self, key: &str) -> Result<Option<Vec<Value>>, InputError> {
        match self.take(key) {
            None => Ok(None),
            Some(Value::Array(a)) => Ok(Some(a)),
            Some(v) => Err(self.err(key, v.to_string(), "must be an array [ ... ]")),
        }
    }

    fn finish(self) -> Result<(), InputError> {
        if let Some((key, value)) = self.table.iter().next() {
            return Err(self.err(
                key,
                value.to_string(),
                "unknown key (see docs/sweep-format.md for the keys of a sweep file)",
            ));
        }
        Ok(())
    }
}

/// Whether `name` is usable as a file name stem.
fn file_safe(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

const FILE_SAFE_RULE: &str =
    "must be a non-empty file-name-safe word (letters, digits, - _ .), not starting with '.'";

/// The kind of a TOML value, as named in messages.
fn kind(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "a whole number",
        Value::Float(_) => "a number",
        Value::Boolean(_) => "true/false",
        Value::Datetime(_) => "a date",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

/// Whether `v` has the type of the mission's value `base` at that key (integers may stand for
/// reals; arrays must match in length and element types).
fn same_type(base: &Value, v: &Value) -> bool {
    match (base, v) {
        (Value::Float(_), Value::Float(_) | Value::Integer(_)) => true,
        (Value::Array(b), Value::Array(a)) => {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| same_type(y, x))
        }
        _ => std::mem::discriminant(base) == std::mem::discriminant(v),
    }
}

impl Sweep {
    /// Read and validate a sweep file.
    pub fn load(path: &Path) -> Result<Sweep, InputError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| {
            InputError::new(
                &origin,
                "(file)",
                "(unreadable)",
                format!("cannot read the sweep file: {e}"),
            )
        })?;
        let dir = path.parent().unwrap_or(Path::new(""));
        Sweep::from_toml_str(&text, &origin, dir)
    }

    /// Parse and validate a sweep given as text; a relative `mission` path is taken relative
    /// to `dir`.
    pub fn from_toml_str(text: &str, origin: &str, dir: &Path) -> Result<Sweep, InputError> {
        let table: toml::Table = toml::from_str(text).map_err(|e| {
            InputError::new(
                origin,
                "(TOML syntax)",
                "(text)",
                e.to_string().trim().replace('\n', " | "),
            )
        })?;
        let mut r = Reader {
            origin,
            prefix: String::new(),
            table,
        };
        // Unknown top-level keys first: a misspelt `[[parameter]]` is named as such.
        if let Some((key, value)) = r
            .table
            .iter()
            .find(|(k, _)| !TOP_KEYS.contains(&k.as_str()))
        {
            return Err(r.err(
                key,
                value.to_string(),
                format!(
                    "unknown key (a sweep file has {}; see docs/sweep-format.md)",
                    TOP_KEYS.join(", ")
                ),
            ));
        }

        let name = match r.required("name")? {
            Value::String(s) if file_safe(&s) => s,
            v => return Err(r.err("name", v.to_string(), FILE_SAFE_RULE)),
        };
        let description = r.string("description")?.unwrap_or_default();

        // The base mission.
        let mission_path = r.string("mission")?;
        let (base_text, base_origin) = match &mission_path {
            None => (PAPER_MISSION_TOML.to_string(), EMBEDDED_ORIGIN.to_string()),
            Some(p) => {
                let full = dir.join(p);
                let text = std::fs::read_to_string(&full).map_err(|e| {
                    r.err(
                        "mission",
                        format!("{p:?}"),
                        format!(
                            "cannot read the base mission {} (paths are relative to the sweep file): {e}",
                            full.display()
                        ),
                    )
                })?;
                (text, full.display().to_string())
            }
        };
        let base_table: toml::Table = toml::from_str(&base_text).map_err(|e| {
            InputError::new(
                &base_origin,
                "(TOML syntax)",
                "(text)",
                e.to_string().trim().replace('\n', " | "),
            )
        })?;
        let mut set = Vec::new();
        let mut set_text = Vec::new();
        for (i, v) in r.array("set")?.unwrap_or_default().into_iter().enumerate() {
            let Value::String(s) = v else {
                return Err(r.err(
                    &format!("set[{i}]"),
                    v.to_string(),
                    "must be a string \"section.key=VALUE\"",
                ));
            };
            let mut o = Override::parse(&s).map_err(|e| InputError {
                origin: format!("{origin} set[{i}]"),
                ..e
            })?;
            // Messages about this key then name the sweep file: "--set KEY=VALUE (in FILE set[i])".
            o.text = format!("{s} (in {origin} set[{i}])");
            set.push(o);
            set_text.push(s);
        }
        let base_mission = Mission::from_table(base_table.clone(), &base_origin, &set)?;
        let canonical = base_mission.to_table();

        // Schemes, method, runs, seed, streams.
        let schemes = match r.array("schemes")? {
            None => Scheme::ALL.to_vec(),
            Some(list) => {
                let mut schemes = Vec::new();
                for (i, v) in list.iter().enumerate() {
                    let s = v.as_str().and_then(Scheme::parse).ok_or_else(|| {
                        r.err(
                            &format!("schemes[{i}]"),
                            v.to_string(),
                            "must be one of \"FUJ\", \"GJT\", \"WoJ\"",
                        )
                    })?;
                    if schemes.contains(&s) {
                        return Err(r.err(
                            &format!("schemes[{i}]"),
                            v.to_string(),
                            "each scheme may be named once",
                        ));
                    }
                    schemes.push(s);
                }
                if schemes.is_empty() {
                    return Err(r.err("schemes", "[]", "name at least one scheme"));
                }
                schemes.sort();
                schemes
            }
        };
        let method = match r.string("method")? {
            None => base_mission.planner.method,
            Some(m) => Method::parse(&m).ok_or_else(|| {
                r.err(
                    "method",
                    format!("{m:?}"),
                    format!("must be one of {}", Method::names().join(", ")),
                )
            })?,
        };
        let runs = r
            .integer("runs", 1, crate::mission::MAX_RUNS as u64)?
            .map(|v| v as usize)
            .unwrap_or(base_mission.simulation.runs);
        let seed = r
            .integer("seed", 0, i64::MAX as u64)?
            .unwrap_or(base_mission.simulation.seed);
        let streams = match r.string("streams")? {
            None => Streams::PerPoint,
            Some(s) if s == "per-point" => Streams::PerPoint,
            Some(s) if s == "common" => Streams::Common,
            Some(s) => {
                return Err(r.err(
                    "streams",
                    format!("{s:?}"),
                    format!("must be one of {}", Streams::NAMES.join(", ")),
                ))
            }
        };
        let channel = match r.string("channel")? {
            None => ChannelMode::Stochastic,
            Some(c) => ChannelMode::parse(&c).ok_or_else(|| {
                r.err(
                    "channel",
                    format!("{c:?}"),
                    format!(
                        "must be one of {}",
                        ChannelMode::ALL.map(ChannelMode::name).join(", ")
                    ),
                )
            })?,
        };

        // Parameters.
        let parameters_raw = match r.take("parameter") {
            Some(Value::Array(a)) if !a.is_empty() => a,
            Some(v) => {
                return Err(r.err(
                    "parameter",
                    v.to_string(),
                    "must be one or more [[parameter]] tables",
                ))
            }
            None => {
                return Err(r.err(
                    "parameter",
                    "(missing)",
                    "a sweep needs at least one [[parameter]] with a key and values",
                ))
            }
        };
        let mut parameters: Vec<Parameter> = Vec::new();
        let mut points: usize = 1;
        for (i, p) in parameters_raw.into_iter().enumerate() {
            let prefix = format!("parameter[{i}]");
            let Value::Table(t) = p else {
                return Err(r.err(
                    &prefix,
                    p.to_string(),
                    "must be a table with key and values",
                ));
            };
            let mut pr = Reader {
                origin,
                prefix,
                table: t,
            };
            let key = match pr.required("key")? {
                Value::String(s) => s,
                v => return Err(pr.err("key", v.to_string(), "must be a string \"section.key\"")),
            };
            let base_value = key
                .split_once('.')
                .and_then(|(section, k)| canonical.get(section)?.as_table()?.get(k));
            let Some(base_value) = base_value else {
                return Err(pr.err(
                    "key",
                    format!("{key:?}"),
                    "must be a mission key section.key (see docs/mission-format.md)",
                ));
            };
            if key == "simulation.seed" {
                return Err(pr.err(
                    "key",
                    format!("{key:?}"),
                    "the sweep derives each point's seed from its top-level `seed`; it cannot be a parameter",
                ));
            }
            if parameters.iter().any(|q| q.key == key) {
                return Err(pr.err("key", format!("{key:?}"), "each key may be swept once"));
            }
            if let Some(o) = set.iter().find(|o| o.key == key) {
                return Err(pr.err(
                    "key",
                    format!("{key:?}"),
                    format!("is also fixed by set = {:?}; keep one of the two", o.text),
                ));
            }
            let values = match pr.required("values")? {
                Value::Array(a) if !a.is_empty() => a,
                v => return Err(pr.err("values", v.to_string(), "must be a non-empty array")),
            };
            for (j, v) in values.iter().enumerate() {
                if !same_type(base_value, v) {
                    return Err(pr.err(
                        &format!("values[{j}]"),
                        v.to_string(),
                        format!(
                            "must be {} like the mission's {key} (e.g. {base_value})",
                            kind(base_value)
                        ),
                    ));
                }
            }
            pr.finish()?;
            points = points.saturating_mul(values.len());
            if points > MAX_POINTS {
                return Err(r.err(
                    &format!("parameter[{i}].values"),
                    format!("({} values)", values.len()),
                    format!("the grid would have more than {MAX_POINTS} points"),
                ));
            }
            parameters.push(Parameter { key, values });
        }

        // Plots.
        let mut plots: Vec<PlotSpec> = Vec::new();
        let plots_raw = match r.take("plot") {
            None => Vec::new(),
            Some(Value::Array(a)) => a,
            Some(v) => return Err(r.err("plot", v.to_string(), "must be [[plot]] tables")),
        };
        for (i, p) in plots_raw.into_iter().enumerate() {
            let prefix = format!("plot[{i}]");
            let Value::Table(t) = p else {
                return Err(r.err(&prefix, p.to_string(), "must be a table"));
            };
            let mut pr = Reader {
                origin,
                prefix,
                table: t,
            };
            let name = match pr.required("name")? {
                Value::String(s) if file_safe(&s) => s,
                v => return Err(pr.err("name", v.to_string(), FILE_SAFE_RULE)),
            };
            if plots.iter().any(|q| q.name == name) || name == "results" || name == "timings" {
                return Err(pr.err(
                    "name",
                    format!("{name:?}"),
                    "plot names must be unique and not results or timings",
                ));
            }
            let x = match pr.required("x")? {
                Value::String(s) => s,
                v => return Err(pr.err("x", v.to_string(), "must be a parameter key")),
            };
            let Some(param) = parameters.iter().find(|q| q.key == x) else {
                return Err(pr.err(
                    "x",
                    format!("{x:?}"),
                    format!(
                        "must be one of the parameter keys: {}",
                        parameters
                            .iter()
                            .map(|q| q.key.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            };
            if let Some(other) = parameters.iter().find(|q| q.key != x && q.values.len() > 1) {
                return Err(pr.err(
                    "x",
                    format!("{x:?}"),
                    format!(
                        "a plot draws one curve per scheme, so every other parameter must have one value ({} has {})",
                        other.key,
                        other.values.len()
                    ),
                ));
            }
            let arity = match &param.values[0] {
                Value::Array(a) => Some(a.len()),
                Value::Float(_) | Value::Integer(_) => None,
                v => {
                    return Err(pr.err(
                        "x",
                        format!("{x:?}"),
                        format!("a plot's x parameter must be numeric, not {}", kind(v)),
                    ))
                }
            };
            let x_component = pr.integer("x_component", 0, 1)?.map(|c| c as usize);
            match (arity, x_component) {
                (Some(_), None) => {
                    return Err(pr.err(
                        "x_component",
                        "(missing)",
                        format!("{x} is a point [x, y]: say which component to plot (0 or 1)"),
                    ))
                }
                (None, Some(c)) => {
                    return Err(pr.err(
                        "x_component",
                        c.to_string(),
                        format!("{x} is a number, so it has no components"),
                    ))
                }
                (Some(n), Some(c)) if c >= n => {
                    return Err(pr.err(
                        "x_component",
                        c.to_string(),
                        format!("{x} has {n} components"),
                    ))
                }
                _ => {}
            }
            let y = match pr.required("y")? {
                Value::String(s) if s == "asr" => PlotQuantity::Asr,
                Value::String(s) if s == "harvested" => PlotQuantity::Harvested,
                v => {
                    return Err(pr.err(
                        "y",
                        v.to_string(),
                        format!("must be one of {}", PlotQuantity::NAMES.join(", ")),
                    ))
                }
            };
            let x_label = pr.string("x_label")?.unwrap_or_else(|| x.clone());
            let title = pr.string("title")?.unwrap_or_else(|| name.clone());
            pr.finish()?;
            plots.push(PlotSpec {
                name,
                x,
                x_component,
                x_label,
                y,
                title,
            });
        }
        r.finish()?;

        Ok(Sweep {
            spec: SweepSpec {
                name,
                description,
                mission: mission_path,
                set: set_text,
                schemes,
                method,
                runs,
                seed,
                streams,
                channel,
                parameters,
                plots,
            },
            base: BaseMission {
                table: base_table,
                origin: base_origin,
                set,
                mission: base_mission,
            },
            origin: origin.to_string(),
        })
    }

    /// Number of grid points (product of the parameters' value counts).
    pub fn point_count(&self) -> usize {
        self.spec
            .parameters
            .iter()
            .map(|p| p.values.len())
            .product()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(text: &str) -> Result<Sweep, InputError> {
        Sweep::from_toml_str(text, "t.toml", Path::new("."))
    }

    const OK: &str = r#"
name = "t"
[[parameter]]
key = "geometry.eve_radius"
values = [0.1, 0.2]
"#;

    #[test]
    fn defaults_come_from_the_base_mission() {
        let s = load(OK).unwrap();
        let m = Mission::paper();
        assert_eq!(s.spec.method, m.planner.method);
        assert_eq!(s.spec.runs, m.simulation.runs);
        assert_eq!(s.spec.seed, m.simulation.seed);
        assert_eq!(s.spec.schemes, Scheme::ALL.to_vec());
        assert_eq!(s.point_count(), 2);
    }

    #[test]
    fn errors_name_key_value_and_rule() {
        let cases = [
            (
                OK.replace("eve_radius\"", "eve_radiu\""),
                "parameter[0].key",
            ),
            (
                OK.replace("[0.1, 0.2]", "[0.1, \"x\"]"),
                "parameter[0].values[1]",
            ),
            (OK.replace("[0.1, 0.2]", "[]"), "parameter[0].values"),
            (format!("bogus = 1\n{OK}"), "bogus"),
            (format!("{OK}\nbogus = 1"), "parameter[0].bogus"),
            (
                OK.replace("name = \"t\"", "name = \"t\"\nschemes = [\"XYZ\"]"),
                "schemes[0]",
            ),
            (
                OK.replace("name = \"t\"", "name = \"t\"\nmethod = \"nope\""),
                "method",
            ),
            (OK.replace("name = \"t\"", "name = \"t\"\nruns = 0"), "runs"),
            (
                OK.replace("geometry.eve_radius", "simulation.seed")
                    .replace("[0.1, 0.2]", "[1]"),
                "parameter[0].key",
            ),
            (
                format!("{OK}\n[[plot]]\nname = \"p\"\nx = \"geometry.altitude\"\ny = \"asr\""),
                "plot[0].x",
            ),
            (
                format!("{OK}\n[[plot]]\nname = \"p\"\nx = \"geometry.eve_radius\"\ny = \"power\""),
                "plot[0].y",
            ),
        ];
        for (text, key) in cases {
            let e = load(&text).expect_err(&text);
            assert_eq!(e.origin, "t.toml", "{e}");
            assert_eq!(e.key, key, "{e}");
            assert!(!e.rule.is_empty());
        }
    }

    #[test]
    fn a_point_parameter_needs_a_component_to_plot() {
        let text = r#"
name = "t"
[[parameter]]
key = "geometry.eve_estimate"
values = [[1.0, 0.0], [2, 0]]
[[plot]]
name = "p"
x = "geometry.eve_estimate"
y = "asr"
"#;
        assert_eq!(load(text).unwrap_err().key, "plot[0].x_component");
        let ok = text.replace("y = \"asr\"", "y = \"asr\"\nx_component = 0");
        assert_eq!(load(&ok).unwrap().spec.plots[0].x_component, Some(0));
    }

    #[test]
    fn grid_size_is_bounded() {
        let many: Vec<String> = (0..400)
            .map(|i| format!("{}", 0.1 + i as f64 * 1e-4))
            .collect();
        let text = format!(
            "name = \"t\"\n[[parameter]]\nkey = \"geometry.eve_radius\"\nvalues = [{0}]\n[[parameter]]\nkey = \"geometry.altitude\"\nvalues = [{0}]\n",
            many.join(", ")
        );
        assert!(load(&text).unwrap_err().rule.contains("more than"));
    }
}
