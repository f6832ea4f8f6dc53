//! Step 2 of loading a mission: read every key with its type and range from the TOML table
//! (after the `--set` overrides), reject unknown keys, fill documented defaults.

use super::*;
use crate::input::{
    above_up_to, is_file_safe, non_negative, positive, within, Origins, TableReader,
    FILE_SAFE_RULE, MAX_RUNS,
};
use crate::link::{MAX_EAVESDROPPERS, MAX_LOGISTIC_STEEPNESS_TIMES_MIDPOINT};
use std::collections::HashMap;
use toml::Value;

/// The documentation page named in messages.
const DOCS: &str = "docs/mission-format.md";

/// Sections that must be present, with all their keys.
const REQUIRED_SECTIONS: [&str; 5] = ["time", "geometry", "source", "jammer", "link"];
/// Sections that may be left out (defaults in docs/mission-format.md).
const OPTIONAL_SECTIONS: [&str; 3] = ["channel", "planner", "simulation"];

/// Apply the overrides to `table`; returns, per full key, the `--set` that wrote it.
fn apply_overrides(
    table: &mut toml::Table,
    overrides: &[Override],
) -> Result<HashMap<String, String>, InputError> {
    let mut set_origin = HashMap::new();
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
        set_origin.insert(parts.join("."), origin);
    }
    Ok(set_origin)
}

pub(super) fn read_mission(
    mut table: toml::Table,
    origin: &str,
    overrides: &[Override],
) -> Result<Mission, InputError> {
    let set_origin = apply_overrides(&mut table, overrides)?;
    let origins = |key: &str| {
        set_origin
            .get(key)
            .cloned()
            .unwrap_or_else(|| origin.to_string())
    };
    let mut top = TableReader::new(table, "", &origins, DOCS);
    let mut sections = split_sections(&mut top)?;
    let name = read_name(&mut top)?;
    let eavesdroppers = read_eavesdroppers(&mut top)?;
    top.finish()?;
    let mut section = |key: &str| {
        TableReader::new(
            sections.remove(key).unwrap_or_default(),
            key,
            &origins,
            DOCS,
        )
    };
    Ok(Mission {
        time: read_time(section("time"))?,
        geometry: read_geometry(section("geometry"), !eavesdroppers.is_empty())?,
        source: read_uav(section("source"))?,
        jammer: read_uav(section("jammer"))?,
        link: read_link(section("link"))?,
        channel: read_channel(section("channel"))?,
        planner: read_planner(section("planner"))?,
        simulation: read_simulation(section("simulation"))?,
        name,
        eavesdroppers,
    })
    .and_then(|m| check_eavesdropper_forms(m, &origins))
}

/// The `[[eavesdropper]]` array, each entry `estimate` and `radius`; empty when absent.
fn read_eavesdroppers(top: &mut TableReader) -> Result<Vec<EavesdropperConfig>, InputError> {
    let Some(entries) = top.optional_array("eavesdropper")? else {
        return Ok(Vec::new());
    };
    if entries.is_empty() || entries.len() > MAX_EAVESDROPPERS {
        return Err(top.err(
            "eavesdropper",
            format!("({} entries)", entries.len()),
            format!("give 1 to {MAX_EAVESDROPPERS} [[eavesdropper]] entries"),
        ));
    }
    entries
        .into_iter()
        .enumerate()
        .map(|(k, entry)| {
            let key = format!("eavesdropper[{k}]");
            let Value::Table(t) = entry else {
                return Err(top.err(
                    &key,
                    entry.to_string(),
                    "must be a table (estimate, radius)",
                ));
            };
            let mut e = top.nested(&key, t);
            let config = EavesdropperConfig {
                estimate: e.point("estimate", None)?,
                radius: e.real("radius", None, non_negative)?,
            };
            e.finish()?;
            Ok(config)
        })
        .collect()
}

/// At most one of the two forms gives the eavesdroppers: `geometry.eve_estimate` and
/// `geometry.eve_radius` (one eavesdropper, required without the array, `read_geometry`),
/// or the `[[eavesdropper]]` array.
fn check_eavesdropper_forms(m: Mission, origins: Origins) -> Result<Mission, InputError> {
    let g = &m.geometry;
    let single = [
        ("eve_estimate", g.eve_estimate.is_some()),
        ("eve_radius", g.eve_radius.is_some()),
    ];
    let err = |key: &str, value: String, rule: &str| {
        let full = format!("geometry.{key}");
        InputError::new(origins(&full), full, value, rule)
    };
    if !m.eavesdroppers.is_empty() {
        if let Some((key, _)) = single.iter().find(|(_, given)| *given) {
            return Err(err(
                key,
                "(given)".to_string(),
                "the mission has an [[eavesdropper]] array: give every eavesdropper there, not also in geometry.eve_estimate / eve_radius",
            ));
        }
    }
    Ok(m)
}

/// Split off the sections; the top level keeps `name` only. A missing optional section is an
/// empty table (every key defaulted).
fn split_sections(top: &mut TableReader) -> Result<HashMap<&'static str, toml::Table>, InputError> {
    let mut sections = HashMap::new();
    for name in REQUIRED_SECTIONS.iter().chain(OPTIONAL_SECTIONS.iter()) {
        match top.take(name) {
            Some(Value::Table(t)) => {
                sections.insert(*name, t);
            }
            Some(other) => {
                return Err(top.err(
                    name,
                    other.to_string(),
                    "must be a section ([name] with keys)",
                ));
            }
            None if REQUIRED_SECTIONS.contains(name) => {
                return Err(top.err(
                    name,
                    "(missing)",
                    format!("this section is required (see {DOCS})"),
                ));
            }
            None => {
                sections.insert(*name, toml::Table::new());
            }
        }
    }
    Ok(sections)
}

fn read_name(top: &mut TableReader) -> Result<String, InputError> {
    let name = top.string("name")?;
    if !is_file_safe(&name) {
        return Err(top.err("name", format!("{name:?}"), FILE_SAFE_RULE));
    }
    Ok(name)
}

fn read_time(mut s: TableReader) -> Result<Time, InputError> {
    let time = Time {
        duration_s: s.real("duration_s", None, positive)?,
        slots: s.integer("slots", None, 2, MAX_SLOTS as u64)? as usize,
    };
    s.finish()?;
    Ok(time)
}

/// The geometry; the one eavesdropper's disc is required there unless the mission has an
/// `[[eavesdropper]]` array (`array_given`; giving both is refused afterwards).
fn read_geometry(mut s: TableReader, array_given: bool) -> Result<Geometry, InputError> {
    let altitude = s.real("altitude", None, positive)?;
    let zone_radius = s.real("zone_radius", None, positive)?;
    let destination = s.point("destination", None)?;
    let (eve_estimate, eve_radius) = if array_given {
        (
            s.optional_point("eve_estimate")?,
            s.optional_real("eve_radius", non_negative)?,
        )
    } else {
        (
            Some(s.point("eve_estimate", None)?),
            Some(s.real("eve_radius", None, non_negative)?),
        )
    };
    let geometry = Geometry {
        altitude,
        zone_radius,
        destination,
        eve_estimate,
        eve_radius,
        safety_distance: s.real("safety_distance", None, non_negative)?,
        max_speed: s.real("max_speed", None, positive)?,
    };
    s.finish()?;
    Ok(geometry)
}

fn read_uav(mut s: TableReader) -> Result<Uav, InputError> {
    let uav = Uav {
        start: s.point("start", None)?,
        end: s.point("end", None)?,
        average_power_mw: s.real("average_power_mw", None, positive)?,
        peak_power_mw: s.real("peak_power_mw", None, positive)?,
    };
    if uav.peak_power_mw < uav.average_power_mw {
        return Err(s.err(
            "peak_power_mw",
            uav.peak_power_mw.to_string(),
            format!(
                "the peak power must be >= the average power ({} = {})",
                s.full("average_power_mw"),
                uav.average_power_mw
            ),
        ));
    }
    s.finish()?;
    Ok(uav)
}

fn read_link(mut s: TableReader) -> Result<LinkConfig, InputError> {
    let noise_dbm = s.real("noise_dbm", None, within(-200.0, 100.0))?;
    let gamma0_db = s.real("gamma0_db", None, within(-100.0, 200.0))?;
    let path_loss_exponent = s.real("path_loss_exponent", None, within(2.0, 6.0))?;
    let eh_threshold_dbm = s.real("eh_threshold_dbm", None, within(-200.0, 100.0))?;
    let harvester = s.choice("harvester", HarvesterKind::Linear)?;
    let mut link = LinkConfig {
        noise_dbm,
        gamma0_db,
        path_loss_exponent,
        eh_threshold_dbm,
        eh_efficiency: None,
        harvester,
        logistic_max_mw: None,
        logistic_steepness_per_mw: None,
        logistic_midpoint_mw: None,
    };
    match harvester {
        HarvesterKind::Linear => {
            refuse_keys_of_other_harvester(&s, harvester, &LOGISTIC_KEYS)?;
            link.eh_efficiency = Some(s.real("eh_efficiency", None, above_up_to(0.0, 1.0))?);
        }
        HarvesterKind::Logistic => {
            refuse_keys_of_other_harvester(&s, harvester, &["eh_efficiency"])?;
            read_logistic(&mut s, &mut link)?;
        }
    }
    s.finish()?;
    Ok(link)
}

/// The keys of the logistic harvester's parameters.
const LOGISTIC_KEYS: [&str; 3] = [
    "logistic_max_mw",
    "logistic_steepness_per_mw",
    "logistic_midpoint_mw",
];

/// A key of another harvester's model is an error, not silently ignored.
fn refuse_keys_of_other_harvester(
    s: &TableReader,
    harvester: HarvesterKind,
    keys: &[&str],
) -> Result<(), InputError> {
    match keys.iter().find(|k| s.remaining().contains_key(**k)) {
        Some(key) => Err(s.err(
            key,
            s.remaining()[*key].to_string(),
            format!(
                "does not apply to {} = \"{harvester}\" (the linear harvester takes eh_efficiency, the logistic one {})",
                s.full("harvester"),
                LOGISTIC_KEYS.join(", ")
            ),
        )),
        None => Ok(()),
    }
}

/// The logistic's three parameters: all required and positive, `a b` small enough for
/// `exp(a b)` to stay finite, and `Psi_H` below the saturation `M` (else EH can never hold).
fn read_logistic(s: &mut TableReader, link: &mut LinkConfig) -> Result<(), InputError> {
    let max_mw = s.real("logistic_max_mw", None, positive)?;
    let steepness = s.real("logistic_steepness_per_mw", None, positive)?;
    let midpoint = s.real("logistic_midpoint_mw", None, positive)?;
    if steepness * midpoint > MAX_LOGISTIC_STEEPNESS_TIMES_MIDPOINT {
        return Err(s.err(
            "logistic_steepness_per_mw",
            steepness.to_string(),
            format!(
                "logistic_steepness_per_mw * logistic_midpoint_mw must be <= {MAX_LOGISTIC_STEEPNESS_TIMES_MIDPOINT} (here {midpoint} mW, product {})",
                steepness * midpoint
            ),
        ));
    }
    let psi_mw = dbm_to_mw(link.eh_threshold_dbm);
    if psi_mw >= max_mw {
        return Err(s.err(
            "eh_threshold_dbm",
            link.eh_threshold_dbm.to_string(),
            format!(
                "Psi_H = {psi_mw} mW is at or above the logistic harvester's saturation {} = {max_mw} mW: no input ever harvests it",
                s.full("logistic_max_mw")
            ),
        ));
    }
    link.logistic_max_mw = Some(max_mw);
    link.logistic_steepness_per_mw = Some(steepness);
    link.logistic_midpoint_mw = Some(midpoint);
    Ok(())
}

/// The LoS parameters: a preset fixes `a` and `b` (restating them is allowed, contradicting
/// them is not); `custom` needs both.
fn read_los_parameters(
    s: &mut TableReader,
    environment: Environment,
) -> Result<(f64, f64), InputError> {
    let Some((a, b)) = environment.los_parameters() else {
        return Ok((
            s.real("los_a", None, positive)?,
            s.real("los_b", None, positive)?,
        ));
    };
    let given_a = s.real("los_a", Some(a), positive)?;
    let given_b = s.real("los_b", Some(b), positive)?;
    for (key, given, preset) in [("los_a", given_a, a), ("los_b", given_b, b)] {
        if (given - preset).abs() > LOS_PRESET_TOLERANCE {
            return Err(s.err(
                key,
                given.to_string(),
                format!(
                    "the {environment} preset has {key} = {preset}; set channel.environment = \"custom\" to choose your own"
                ),
            ));
        }
    }
    Ok((a, b))
}

/// How far a restated preset LoS parameter may differ from the preset.
const LOS_PRESET_TOLERANCE: f64 = 1e-12;

fn read_channel(mut s: TableReader) -> Result<ChannelConfig, InputError> {
    let environment = s.choice("environment", Environment::Urban)?;
    let (los_a, los_b) = read_los_parameters(&mut s, environment)?;
    let channel = ChannelConfig {
        environment,
        los_a,
        los_b,
        nlos_excess_db: s.real("nlos_excess_db", Some(20.0), within(0.0, 100.0))?,
        rician_k_db: s.real("rician_k_db", Some(10.0), within(-50.0, 50.0))?,
        small_scale: s.choice("small_scale", SmallScale::Rician)?,
    };
    s.finish()?;
    Ok(channel)
}

fn read_planner(mut s: TableReader) -> Result<PlannerConfig, InputError> {
    let planner = PlannerConfig {
        method: s.choice("method", Method::DEFAULT)?,
        tolerance: s.real("tolerance", Some(1e-2), above_up_to(0.0, 1e3))?,
        max_iterations: s.integer("max_iterations", Some(50), 1, 10_000)? as usize,
        targets: read_targets(&mut s)?,
    };
    s.finish()?;
    Ok(planner)
}

/// A probability in (0, 1), or `None` when absent.
fn optional_probability(s: &mut TableReader, key: &str) -> Result<Option<f64>, InputError> {
    if s.remaining().contains_key(key) {
        s.real(key, None, |x| {
            if x > 0.0 && x < 1.0 {
                Ok(())
            } else {
                Err("must be a probability in (0, 1)".into())
            }
        })
        .map(Some)
    } else {
        Ok(None)
    }
}

fn read_targets(s: &mut TableReader) -> Result<OutageTargets, InputError> {
    Ok(OutageTargets {
        connection_outage_max: optional_probability(s, "connection_outage_max")?,
        secrecy_outage_max: optional_probability(s, "secrecy_outage_max")?,
        eh_outage_max: optional_probability(s, "eh_outage_max")?,
        outage_margin: s.real("outage_margin", Some(DEFAULT_OUTAGE_MARGIN), |x| {
            if (0.0..0.5).contains(&x) {
                Ok(())
            } else {
                Err("must be in [0, 0.5)".into())
            }
        })?,
    })
}

fn read_simulation(mut s: TableReader) -> Result<SimulationConfig, InputError> {
    let simulation = SimulationConfig {
        runs: s.integer("runs", Some(1000), 1, MAX_RUNS as u64)? as usize,
        seed: s.integer("seed", Some(1), 0, i64::MAX as u64)?,
        rates: s.choice("rates", RateModel::Fixed)?,
    };
    s.finish()?;
    Ok(simulation)
}
