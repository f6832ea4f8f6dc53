//! The sweep file (TOML, docs/sweep-format.md): what to vary, over which base mission, with
//! which schemes, planner method, Monte Carlo runs and seed, and which plots to draw.
//!
//! [`Sweep::load`] reads and validates it. Every rule it breaks is one [`InputError`] naming
//! the sweep file, the key (`parameter[0].values[2]`), the value and the rule. The base mission
//! (a path relative to the sweep file, or the embedded paper mission) is validated by the
//! mission rules; each point's mission is validated again when the grid is built.

use crate::channel::ChannelMode;
use crate::error::InputError;
use crate::input::{parse_table, TableReader, MAX_RUNS};
use crate::link::{RateModel, Scheme};
use crate::mission::{
    Method, Mission, Override, EMBEDDED_ORIGIN, OPTIONAL_REAL_KEYS, PAPER_MISSION_TOML,
};
use crate::named::{display_by_name, Named};
use clap::ValueEnum;
use serde::{Deserialize, Serialize};
use std::path::Path;
use toml::Value;

/// The documentation page named in messages.
const DOCS: &str = "docs/sweep-format.md";

/// Largest number of points (product of the parameters' value counts) a sweep may have.
pub(crate) const MAX_POINTS: usize = 100_000;

/// How each point's random streams are seeded (docs/sweep-format.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "kebab-case")]
#[value(rename_all = "kebab-case")]
pub enum Streams {
    /// Each point flies with its own seed, mixed from the sweep seed and the point index.
    PerPoint,
    /// Every point flies with the sweep seed itself (common random numbers: smoother curves,
    /// correlated points).
    Common,
}

/// One swept mission key and its values, in the order given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parameter {
    /// A mission key `section.key` (docs/mission-format.md).
    pub key: String,
    pub values: Vec<Value>,
}

/// What a plot shows on its y axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "kebab-case")]
#[value(rename_all = "kebab-case")]
pub enum PlotQuantity {
    /// Planned (worst-case bound) and realised ASR, bits/s/Hz.
    Asr,
    /// Planned and realised average harvested power, mW.
    Harvested,
}

display_by_name!(Streams, PlotQuantity);

/// One figure drawn from the results, as `<name>.svg` and `<name>.png` next to results.csv.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlotSpec {
    pub name: String,
    /// The parameter on the x axis.
    pub x: String,
    /// For a point-valued parameter (`[x, y]`), which component is plotted (0 or 1).
    pub(crate) x_component: Option<usize>,
    pub x_label: String,
    pub y: PlotQuantity,
    pub(crate) title: String,
    /// A second parameter drawn as one curve per value in each scheme's panel (the measured
    /// delivered ASR; e.g. `simulation.rates`), or none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) series: Option<String>,
}

/// A validated sweep file, with the values it leaves to the base mission resolved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    pub name: String,
    pub(crate) description: String,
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
    /// How the simulated source sets its rates: the base mission's `simulation.rates`.
    pub rates: RateModel,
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

/// Unknown top-level keys first: a misspelt `[[parameter]]` is named as such.
fn check_top_keys(r: &TableReader) -> Result<(), InputError> {
    match r
        .remaining()
        .iter()
        .find(|(k, _)| !TOP_KEYS.contains(&k.as_str()))
    {
        Some((key, value)) => Err(r.err(
            key,
            value.to_string(),
            format!(
                "unknown key (a sweep file has {}; see {DOCS})",
                TOP_KEYS.join(", ")
            ),
        )),
        None => Ok(()),
    }
}

/// The `set` overrides; messages about their keys then name the sweep file:
/// "--set KEY=VALUE (in FILE set[i])". Returns the parsed overrides and their texts.
fn read_set(r: &mut TableReader, origin: &str) -> Result<(Vec<Override>, Vec<String>), InputError> {
    let mut set = Vec::new();
    let mut set_text = Vec::new();
    for (i, v) in r
        .optional_array("set")?
        .unwrap_or_default()
        .into_iter()
        .enumerate()
    {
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
        o.text = format!("{s} (in {origin} set[{i}])");
        set.push(o);
        set_text.push(s);
    }
    Ok((set, set_text))
}

/// The base mission (a path relative to the sweep file's directory `dir`, or the embedded
/// paper mission) with `set` applied, and its path as written.
fn read_base_mission(
    r: &mut TableReader,
    origin: &str,
    dir: &Path,
) -> Result<(Option<String>, BaseMission, Vec<String>), InputError> {
    let mission_path = r.optional_string("mission")?;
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
    let table = parse_table(&base_text, &base_origin)?;
    let (set, set_text) = read_set(r, origin)?;
    let mission = Mission::from_table(table.clone(), &base_origin, &set)?;
    let base = BaseMission {
        table,
        origin: base_origin,
        set,
        mission,
    };
    Ok((mission_path, base, set_text))
}

/// The schemes, in their fixed order (all three when absent).
fn read_schemes(r: &mut TableReader) -> Result<Vec<Scheme>, InputError> {
    let Some(list) = r.optional_array("schemes")? else {
        return Ok(Scheme::all().to_vec());
    };
    let mut schemes = Vec::new();
    for (i, v) in list.iter().enumerate() {
        let key = format!("schemes[{i}]");
        let s = v
            .as_str()
            .and_then(Scheme::from_name_ignore_case)
            .ok_or_else(|| {
                r.err(
                    &key,
                    v.to_string(),
                    format!("must be one of {}", Scheme::name_list()),
                )
            })?;
        if schemes.contains(&s) {
            return Err(r.err(&key, v.to_string(), "each scheme may be named once"));
        }
        schemes.push(s);
    }
    if schemes.is_empty() {
        return Err(r.err("schemes", "[]", "name at least one scheme"));
    }
    schemes.sort();
    Ok(schemes)
}

/// One `[[parameter]]`: its key must be a mission key not fixed elsewhere, its values of the
/// mission's type at that key.
fn read_parameter(
    mut pr: TableReader,
    canonical: &toml::Table,
    set: &[Override],
    earlier: &[Parameter],
) -> Result<Parameter, InputError> {
    let key = match pr.required("key")? {
        Value::String(s) => s,
        v => return Err(pr.err("key", v.to_string(), "must be a string \"section.key\"")),
    };
    let optional = OPTIONAL_REAL_KEYS
        .contains(&key.as_str())
        .then_some(Value::Float(0.0));
    let base_value = key
        .split_once('.')
        .and_then(|(section, k)| canonical.get(section)?.as_table()?.get(k))
        .or(optional.as_ref());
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
    if earlier.iter().any(|q| q.key == key) {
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
    Ok(Parameter { key, values })
}

/// The `[[parameter]]` tables, with the grid size bounded by [`MAX_POINTS`].
fn read_parameters(
    r: &mut TableReader,
    canonical: &toml::Table,
    set: &[Override],
) -> Result<Vec<Parameter>, InputError> {
    let raw = match r.take("parameter") {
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
    for (i, p) in raw.into_iter().enumerate() {
        let key = format!("parameter[{i}]");
        let Value::Table(t) = p else {
            return Err(r.err(&key, p.to_string(), "must be a table with key and values"));
        };
        let parameter = read_parameter(r.nested(&key, t), canonical, set, &parameters)?;
        points = points.saturating_mul(parameter.values.len());
        if points > MAX_POINTS {
            return Err(r.err(
                &format!("{key}.values"),
                format!("({} values)", parameter.values.len()),
                format!("the grid would have more than {MAX_POINTS} points"),
            ));
        }
        parameters.push(parameter);
    }
    Ok(parameters)
}

/// The component of a point-valued x parameter: required for a point `[x, y]`, forbidden for
/// a number.
fn read_x_component(
    pr: &mut TableReader,
    x: &str,
    param: &Parameter,
) -> Result<Option<usize>, InputError> {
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
    let x_component = pr
        .optional_integer("x_component", 0, 1)?
        .map(|c| c as usize);
    match (arity, x_component) {
        (Some(_), None) => Err(pr.err(
            "x_component",
            "(missing)",
            format!("{x} is a point [x, y]: say which component to plot (0 or 1)"),
        )),
        (None, Some(c)) => Err(pr.err(
            "x_component",
            c.to_string(),
            format!("{x} is a number, so it has no components"),
        )),
        (Some(n), Some(c)) if c >= n => Err(pr.err(
            "x_component",
            c.to_string(),
            format!("{x} has {n} components"),
        )),
        _ => Ok(x_component),
    }
}

/// The plot's x parameter: one of the swept keys, every other parameter but the plot's
/// `series` with one value.
fn read_plot_x<'p>(
    pr: &mut TableReader,
    parameters: &'p [Parameter],
    series: Option<&str>,
) -> Result<(String, &'p Parameter), InputError> {
    let x = match pr.required("x")? {
        Value::String(s) => s,
        v => return Err(pr.err("x", v.to_string(), "must be a parameter key")),
    };
    let Some(param) = parameters.iter().find(|q| q.key == x) else {
        let keys: Vec<&str> = parameters.iter().map(|q| q.key.as_str()).collect();
        return Err(pr.err(
            "x",
            format!("{x:?}"),
            format!("must be one of the parameter keys: {}", keys.join(", ")),
        ));
    };
    let free = |q: &&Parameter| q.key != x && Some(q.key.as_str()) != series;
    if let Some(other) = parameters.iter().filter(free).find(|q| q.values.len() > 1) {
        return Err(pr.err(
            "x",
            format!("{x:?}"),
            format!(
                "a plot draws one curve per scheme (and per value of its series), so every other parameter must have one value ({} has {})",
                other.key,
                other.values.len()
            ),
        ));
    }
    Ok((x, param))
}

/// One `[[plot]]`.
fn read_plot(
    mut pr: TableReader,
    parameters: &[Parameter],
    earlier: &[PlotSpec],
) -> Result<PlotSpec, InputError> {
    let name = pr.file_safe_name("name")?;
    if earlier.iter().any(|q| q.name == name) || name == "results" || name == "timings" {
        return Err(pr.err(
            "name",
            format!("{name:?}"),
            "plot names must be unique and not results or timings",
        ));
    }
    let series = read_plot_series(&mut pr, parameters)?;
    let (x, param) = read_plot_x(&mut pr, parameters, series.as_deref())?;
    if series.as_deref() == Some(x.as_str()) {
        return Err(pr.err("series", format!("{x:?}"), "must not be the plot's x"));
    }
    let x_component = read_x_component(&mut pr, &x, param)?;
    let y_name = match pr.required("y")? {
        Value::String(s) => s,
        v => v.to_string(),
    };
    let y = PlotQuantity::from_name(&y_name).ok_or_else(|| {
        pr.err(
            "y",
            format!("{y_name:?}"),
            format!("must be one of {}", PlotQuantity::name_list()),
        )
    })?;
    let x_label = pr.optional_string("x_label")?.unwrap_or_else(|| x.clone());
    let title = pr.optional_string("title")?.unwrap_or_else(|| name.clone());
    pr.finish()?;
    Ok(PlotSpec {
        name,
        x,
        x_component,
        x_label,
        y,
        title,
        series,
    })
}

/// The plot's optional `series`: a parameter key.
fn read_plot_series(
    pr: &mut TableReader,
    parameters: &[Parameter],
) -> Result<Option<String>, InputError> {
    let Some(series) = pr.optional_string("series")? else {
        return Ok(None);
    };
    if !parameters.iter().any(|q| q.key == series) {
        let keys: Vec<&str> = parameters.iter().map(|q| q.key.as_str()).collect();
        return Err(pr.err(
            "series",
            format!("{series:?}"),
            format!("must be one of the parameter keys: {}", keys.join(", ")),
        ));
    }
    Ok(Some(series))
}

/// The `[[plot]]` tables (none when absent).
fn read_plots(r: &mut TableReader, parameters: &[Parameter]) -> Result<Vec<PlotSpec>, InputError> {
    let raw = match r.take("plot") {
        None => Vec::new(),
        Some(Value::Array(a)) => a,
        Some(v) => return Err(r.err("plot", v.to_string(), "must be [[plot]] tables")),
    };
    let mut plots: Vec<PlotSpec> = Vec::new();
    for (i, p) in raw.into_iter().enumerate() {
        let key = format!("plot[{i}]");
        let Value::Table(t) = p else {
            return Err(r.err(&key, p.to_string(), "must be a table"));
        };
        let plot = read_plot(r.nested(&key, t), parameters, &plots)?;
        plots.push(plot);
    }
    Ok(plots)
}

impl Sweep {
    /// Read and validate a sweep file.
    pub fn load(path: &Path) -> Result<Sweep, InputError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError::unreadable(path, "sweep file", &e))?;
        let dir = path.parent().unwrap_or(Path::new(""));
        Sweep::from_toml_str(&text, &origin, dir)
    }

    /// Parse and validate a sweep given as text; a relative `mission` path is taken relative
    /// to `dir`.
    pub fn from_toml_str(text: &str, origin: &str, dir: &Path) -> Result<Sweep, InputError> {
        let origins = |_: &str| origin.to_string();
        let mut r = TableReader::new(parse_table(text, origin)?, "", &origins, DOCS);
        check_top_keys(&r)?;
        let name = r.file_safe_name("name")?;
        let description = r.optional_string("description")?.unwrap_or_default();
        let (mission_path, base, set_text) = read_base_mission(&mut r, origin, dir)?;
        let defaults = &base.mission;
        let schemes = read_schemes(&mut r)?;
        let method = r.choice("method", defaults.planner.method)?;
        let runs = r
            .optional_integer("runs", 1, MAX_RUNS as u64)?
            .map_or(defaults.simulation.runs, |v| v as usize);
        let seed = r
            .optional_integer("seed", 0, i64::MAX as u64)?
            .unwrap_or(defaults.simulation.seed);
        let streams = r.choice("streams", Streams::PerPoint)?;
        let channel = r.choice("channel", ChannelMode::Stochastic)?;
        let parameters = read_parameters(&mut r, &defaults.to_table(), &base.set)?;
        let plots = read_plots(&mut r, &parameters)?;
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
                rates: base.mission.simulation.rates,
                streams,
                channel,
                parameters,
                plots,
            },
            base,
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
        assert_eq!(s.spec.schemes, Scheme::all().to_vec());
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
