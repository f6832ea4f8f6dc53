//! Step 2 of loading a mission: read every key with its type and range from the TOML table
//! (after the `--set` overrides), reject unknown keys, fill documented defaults.

use super::*;
use std::collections::HashMap;
use toml::Value;

/// Sections that must be present, with all their keys.
const REQUIRED_SECTIONS: [&str; 5] = ["time", "geometry", "source", "jammer", "link"];
/// Sections that may be left out (defaults in docs/mission-format.md).
const OPTIONAL_SECTIONS: [&str; 3] = ["channel", "planner", "simulation"];

struct Ctx<'a> {
    file_origin: &'a str,
    /// Full key -> the `--set` that wrote it.
    set_origin: HashMap<String, String>,
}

impl Ctx<'_> {
    fn origin(&self, key: &str) -> String {
        self.set_origin
            .get(key)
            .cloned()
            .unwrap_or_else(|| self.file_origin.to_string())
    }

    fn err(&self, key: &str, value: impl Into<String>, rule: impl Into<String>) -> InputError {
        InputError::new(self.origin(key), key, value, rule)
    }
}

/// A section being read: keys are removed as they are read, what is left is unknown.
struct Section<'a> {
    name: &'static str,
    table: toml::Table,
    ctx: &'a Ctx<'a>,
}

impl<'a> Section<'a> {
    fn full(&self, key: &str) -> String {
        if self.name.is_empty() {
            key.to_string()
        } else {
            format!("{}.{}", self.name, key)
        }
    }

    fn take(&mut self, key: &str, required: bool) -> Result<Option<Value>, InputError> {
        match self.table.remove(key) {
            Some(v) => Ok(Some(v)),
            None if required => Err(self.ctx.err(
                &self.full(key),
                "(missing)",
                "this key is required (see docs/mission-format.md)",
            )),
            None => Ok(None),
        }
    }

    /// A finite real number (integers accepted) that passes `check`.
    fn real(
        &mut self,
        key: &str,
        default: Option<f64>,
        check: impl Fn(f64) -> Result<(), String>,
    ) -> Result<f64, InputError> {
        let full = self.full(key);
        let Some(v) = self.take(key, default.is_none())? else {
            return Ok(default.expect("default present when key is optional"));
        };
        let x = match &v {
            Value::Float(x) => *x,
            Value::Integer(i) => *i as f64,
            other => {
                return Err(self.ctx.err(&full, other.to_string(), "must be a number"));
            }
        };
        if !x.is_finite() {
            return Err(self
                .ctx
                .err(&full, v.to_string(), "must be a finite number"));
        }
        check(x).map_err(|rule| self.ctx.err(&full, v.to_string(), rule))?;
        Ok(x)
    }

    /// A non-negative integer in `[lo, hi]`.
    fn integer(
        &mut self,
        key: &str,
        default: Option<u64>,
        lo: u64,
        hi: u64,
    ) -> Result<u64, InputError> {
        let full = self.full(key);
        let Some(v) = self.take(key, default.is_none())? else {
            return Ok(default.expect("default present when key is optional"));
        };
        let Value::Integer(i) = v else {
            return Err(self.ctx.err(&full, v.to_string(), "must be a whole number"));
        };
        if i < lo as i64 || (i as u64) > hi {
            return Err(self.ctx.err(
                &full,
                i.to_string(),
                format!("must be a whole number from {lo} to {hi}"),
            ));
        }
        Ok(i as u64)
    }

    /// A point `[x, y]` of finite numbers.
    fn point(&mut self, key: &str, default: Option<Vec2>) -> Result<Vec2, InputError> {
        let full = self.full(key);
        let Some(v) = self.take(key, default.is_none())? else {
            return Ok(default.expect("default present when key is optional"));
        };
        let bad = || {
            self.ctx.err(
                &full,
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

    fn string(&mut self, key: &str, default: Option<&str>) -> Result<(String, String), InputError> {
        let full = self.full(key);
        let Some(v) = self.take(key, default.is_none())? else {
            let d = default
                .expect("default present when key is optional")
                .to_string();
            return Ok((d.clone(), d));
        };
        match v {
            Value::String(s) => Ok((s, full)),
            other => Err(self.ctx.err(&full, other.to_string(), "must be a string")),
        }
    }

    fn finish(self) -> Result<(), InputError> {
        if let Some((key, value)) = self.table.iter().next() {
            let full = self.full(key);
            return Err(self.ctx.err(
                &full,
                value.to_string(),
                "unknown key (see docs/mission-format.md for the keys of each section)",
            ));
        }
        Ok(())
    }
}

fn positive(x: f64) -> Result<(), String> {
    if x > 0.0 {
        Ok(())
    } else {
        Err("must be > 0".into())
    }
}

fn non_negative(x: f64) -> Result<(), String> {
    if x >= 0.0 {
        Ok(())
    } else {
        Err("must be >= 0".into())
    }
}

fn within(lo: f64, hi: f64) -> impl Fn(f64) -> Result<(), String> {
    move |x| {
        if (lo..=hi).contains(&x) {
            Ok(())
        } else {
            Err(format!("must be in [{lo}, {hi}]"))
        }
    }
}

fn apply_overrides(
    table: &mut toml::Table,
    overrides: &[Override],
    ctx: &mut Ctx,
) -> Result<(), InputError> {
    for o in overrides {
        let origin = format!("--set {}", o.text);
        let parts: Vec<&str> = o.key.split('.').map(str::trim).collect();
        match parts.as_slice() {
            [top] => {
                table.insert(top.to_string(), o.value.clone());
            }
            [section, key] => {
                let entry = table
                    .entry(section.to_string())
                    .or_insert_with(|| Value::Table(toml::Table::new()));
                let Value::Table(t) = entry else {
                    return Err(InputError::new(
                        origin,
                        *section,
                        entry.to_string(),
                        "is not a section, so it has no keys to set",
                    ));
                };
                t.insert(key.to_string(), o.value.clone());
            }
            _ => {
                return Err(InputError::new(
                    origin,
                    &o.key,
                    o.value.to_string(),
                    "keys have the form `name` or `section.key` (one dot)",
                ))
            }
        }
        ctx.set_origin.insert(parts.join("."), origin);
    }
    Ok(())
}

pub(super) fn read_mission(
    mut table: toml::Table,
    origin: &str,
    overrides: &[Override],
) -> Result<Mission, InputError> {
    let mut ctx = Ctx {
        file_origin: origin,
        set_origin: HashMap::new(),
    };
    apply_overrides(&mut table, overrides, &mut ctx)?;
    let ctx = ctx;

    // Split off the sections; the top level keeps `name` only.
    let mut sections: HashMap<&'static str, toml::Table> = HashMap::new();
    for name in REQUIRED_SECTIONS.iter().chain(OPTIONAL_SECTIONS.iter()) {
        match table.remove(*name) {
            Some(Value::Table(t)) => {
                sections.insert(name, t);
            }
            Some(other) => {
                return Err(ctx.err(
                    name,
                    other.to_string(),
                    "must be a section ([name] with keys)",
                ));
            }
            None if REQUIRED_SECTIONS.contains(name) => {
                return Err(ctx.err(
                    name,
                    "(missing)",
                    "this section is required (see docs/mission-format.md)",
                ));
            }
            None => {
                sections.insert(name, toml::Table::new());
            }
        }
    }
    let mut section = |name: &'static str| Section {
        name,
        table: sections.remove(name).unwrap_or_default(),
        ctx: &ctx,
    };

    let mut top = Section {
        name: "",
        table,
        ctx: &ctx,
    };
    let (name, _) = top.string("name", None)?;
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
        || name.starts_with('.')
    {
        return Err(ctx.err(
            "name",
            format!("{name:?}"),
            "must be a non-empty file-name-safe word (letters, digits, - _ .), not starting with '.'",
        ));
    }
    top.finish()?;

    let mut s = section("time");
    let time = Time {
        duration_s: s.real("duration_s", None, positive)?,
        slots: s.integer("slots", None, 2, MAX_SLOTS as u64)? as usize,
    };
    s.finish()?;

    let mut s = section("geometry");
    let geometry = Geometry {
        altitude: s.real("altitude", None, positive)?,
        zone_radius: s.real("zone_radius", None, positive)?,
        destination: s.point("destination", None)?,
        eve_estimate: s.point("eve_estimate", None)?,
        eve_radius: s.real("eve_radius", None, non_negative)?,
        safety_distance: s.real("safety_distance", None, non_negative)?,
        max_speed: s.real("max_speed", None, positive)?,
    };
    s.finish()?;

    let mut read_uav = |name: &'static str| -> Result<Uav, InputError> {
        let mut s = section(name);
        let uav = Uav {
            start: s.point("start", None)?,
            end: s.point("end", None)?,
            average_power_mw: s.real("average_power_mw", None, positive)?,
            peak_power_mw: s.real("peak_power_mw", None, positive)?,
        };
        s.finish()?;
        if uav.peak_power_mw < uav.average_power_mw {
            let key = format!("{name}.peak_power_mw");
            return Err(ctx.err(
                &key,
                uav.peak_power_mw.to_string(),
                format!(
                    "the peak power must be >= the average power ({name}.average_power_mw = {})",
                    uav.average_power_mw
                ),
            ));
        }
        Ok(uav)
    };
    let source = read_uav("source")?;
    let jammer = read_uav("jammer")?;

    let mut s = section("link");
    let link = LinkConfig {
        noise_dbm: s.real("noise_dbm", None, within(-200.0, 100.0))?,
        gamma0_db: s.real("gamma0_db", None, within(-100.0, 200.0))?,
        path_loss_exponent: s.real("path_loss_exponent", None, within(2.0, 6.0))?,
        eh_threshold_dbm: s.real("eh_threshold_dbm", None, within(-200.0, 100.0))?,
        eh_efficiency: s.real("eh_efficiency", None, |x| {
            if x > 0.0 && x <= 1.0 {
                Ok(())
            } else {
                Err("must be in (0, 1]".into())
            }
        })?,
    };
    s.finish()?;

    let mut s = section("channel");
    let (env_name, env_key) = s.string("environment", Some("urban"))?;
    let environment = Environment::parse(&env_name).ok_or_else(|| {
        ctx.err(
            &env_key,
            format!("{env_name:?}"),
            format!("must be one of {}", Environment::NAMES.join(", ")),
        )
    })?;
    let (los_a, los_b) = match environment.los_parameters() {
        Some((a, b)) => {
            // A preset fixes a and b; restating them is allowed, contradicting them is not.
            let given_a = s.real("los_a", Some(a), positive)?;
            let given_b = s.real("los_b", Some(b), positive)?;
            for (key, given, preset) in [("los_a", given_a, a), ("los_b", given_b, b)] {
                if (given - preset).abs() > 1e-12 {
                    return Err(ctx.err(
                        &format!("channel.{key}"),
                        given.to_string(),
                        format!(
                            "the {env_name} preset has {key} = {preset}; set channel.environment = \"custom\" to choose your own"
                        ),
                    ));
                }
            }
            (a, b)
        }
        None => (
            s.real("los_a", None, positive)?,
            s.real("los_b", None, positive)?,
        ),
    };
    let nlos_excess_db = s.real("nlos_excess_db", Some(20.0), within(0.0, 100.0))?;
    let rician_k_db = s.real("rician_k_db", Some(10.0), within(-50.0, 50.0))?;
    let (ss, ss_key) = s.string("small_scale", Some("rician"))?;
    let small_scale = match ss.as_str() {
        "none" => SmallScale::None,
        "rician" => SmallScale::Rician,
        _ => {
            return Err(ctx.err(&ss_key, format!("{ss:?}"), "must be one of none, rician"));
        }
    };
    s.finish()?;
    let channel = ChannelConfig {
        environment,
        los_a,
        los_b,
        nlos_excess_db,
        rician_k_db,
        small_scale,
    };

    let mut s = section("planner");
    let (method_name, method_key) = s.string("method", Some(Method::DEFAULT.name()))?;
    let method = Method::parse(&method_name).ok_or_else(|| {
        ctx.err(
            &method_key,
            format!("{method_name:?}"),
            format!("must be one of {}", Method::names().join(", ")),
        )
    })?;
    let planner = PlannerConfig {
        method,
        tolerance: s.real("tolerance", Some(1e-2), |x| {
            if x > 0.0 && x <= 1e3 {
                Ok(())
            } else {
                Err("must be in (0, 1000]".into())
            }
        })?,
        max_iterations: s.integer("max_iterations", Some(50), 1, 10_000)? as usize,
    };
    s.finish()?;

    let mut s = section("simulation");
    let simulation = SimulationConfig {
        runs: s.integer("runs", Some(1000), 1, MAX_RUNS as u64)? as usize,
        seed: s.integer("seed", Some(1), 0, i64::MAX as u64)?,
    };
    s.finish()?;

    Ok(Mission {
        name,
        time,
        geometry,
        source,
        jammer,
        link,
        channel,
        planner,
        simulation,
    })
}
