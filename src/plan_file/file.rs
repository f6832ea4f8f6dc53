//! The plan file (docs/plan-format.md): the resolved mission and one [`SchemePlan`] per scheme,
//! read back with every check `uavsim fly` and `record` rely on.

use super::{SchemePlan, PLAN_FORMAT, PLAN_FORMAT_VERSION};
use crate::audit::audit;
use crate::error::InputError;
use crate::mission::Mission;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The plan file: the resolved mission and one plan per scheme.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanFile {
    pub format: String,
    pub format_version: u32,
    pub mission: Mission,
    pub schemes: Vec<SchemePlan>,
}

impl PlanFile {
    pub fn new(mission: Mission, schemes: Vec<SchemePlan>) -> PlanFile {
        PlanFile {
            format: PLAN_FORMAT.into(),
            format_version: PLAN_FORMAT_VERSION,
            mission,
            schemes,
        }
    }

    /// This plan file with its wall-clock fields (each scheme's `plan_seconds` and its
    /// history's `seconds`) set to 0: what two runs of the same planning have in common.
    pub fn without_wall_clock(&self) -> PlanFile {
        let mut file = self.clone();
        for s in &mut file.schemes {
            s.plan_seconds = 0.0;
            for h in &mut s.history {
                h.seconds = 0.0;
            }
        }
        file
    }

    /// Re-audit every scheme's design against its mission (the file's own `audit` field is not
    /// trusted) and refuse a plan that breaks C1-C15 by more than `tolerance`, naming the
    /// scheme, the constraint, the slot and the amount.
    pub fn check_feasible(&self, origin: &str, tolerance: f64) -> Result<(), InputError> {
        for (i, s) in self.schemes.iter().enumerate() {
            let a = audit(&self.mission, s.scheme, &s.design);
            if !a.passes(tolerance) {
                let worst = a.worst().expect("an audit lists 15 constraints");
                return Err(InputError::new(
                    origin,
                    format!("schemes[{i}] ({})", s.scheme),
                    format!(
                        "{} violated by {:.3e}{}",
                        worst.id,
                        worst.violation,
                        worst.where_broken()
                    ),
                    format!(
                        "a plan to fly must satisfy C1-C15 within {tolerance:e} ({})",
                        worst.description
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Read and check a plan file: format and version, the mission re-validated by the mission
    /// rules, every per-slot array of length N.
    pub fn read(path: &Path) -> Result<PlanFile, InputError> {
        let origin = path.display().to_string();
        let value =
            crate::io::read_versioned_json(path, "plan file", PLAN_FORMAT, PLAN_FORMAT_VERSION)?;
        let mission_value = value.get("mission").cloned().ok_or_else(|| {
            InputError::new(
                &origin,
                "mission",
                "(missing)",
                "a plan file holds its mission",
            )
        })?;
        let table: toml::Table = serde_json::from_value(mission_value).map_err(|e| {
            InputError::new(
                &origin,
                "mission",
                "(object)",
                format!("not a mission: {e}"),
            )
        })?;
        let mission = Mission::from_table(table, &format!("{origin} (mission)"), &[])?;
        let file: PlanFile = serde_path_to_error::deserialize(value.clone()).map_err(|e| {
            // The path stops at the scheme for the design's fields (flattened into it).
            let path = e.path().to_string();
            InputError::new(
                &origin,
                if path == "." { "(plan)".into() } else { path },
                value_at(&value, e.path()),
                format!("not a plan file: {}", e.inner()),
            )
        })?;
        let mut file = file;
        for (i, s) in file.schemes.iter_mut().enumerate() {
            let n = mission.time.slots;
            fill_nominal_codes(&mission, s);
            if s.design.slots() != n
                || s.isr_bps_hz.len() != n
                || s.harvested_mw.len() != n
                || s.codeword_rate_bps_hz.len() != n
                || s.secrecy_rate_bps_hz.len() != n
            {
                return Err(InputError::new(
                    &origin,
                    format!("schemes[{i}]"),
                    s.scheme.to_string(),
                    format!("every per-slot array must have time.slots = {n} entries"),
                ));
            }
            check_codes(&origin, i, s)?;
            check_eve_margins(&origin, i, s)?;
        }
        Ok(PlanFile { mission, ..file })
    }
}

/// A plan file written before plans carried their wiretap codes holds neither code array:
/// such a plan flies its nominal code (docs/model.md, section 9).
fn fill_nominal_codes(mission: &Mission, s: &mut SchemePlan) {
    if s.codeword_rate_bps_hz.is_empty() && s.secrecy_rate_bps_hz.is_empty() {
        let link = mission.link_model();
        let codes: Vec<_> = s
            .design
            .slot_iter()
            .map(|d| link.nominal_code(s.scheme, &d))
            .collect();
        s.codeword_rate_bps_hz = codes.iter().map(|c| c.codeword_bps_hz).collect();
        s.secrecy_rate_bps_hz = codes.iter().map(|c| c.secrecy_bps_hz).collect();
    }
}

/// Every slot's code must have finite rates with `0 <= R_S <= R_B`.
fn check_codes(origin: &str, i: usize, s: &SchemePlan) -> Result<(), InputError> {
    for (n, c) in s.codes().iter().enumerate() {
        let ok = c.codeword_bps_hz.is_finite()
            && c.secrecy_bps_hz.is_finite()
            && c.secrecy_bps_hz >= 0.0
            && c.secrecy_bps_hz <= c.codeword_bps_hz;
        if !ok {
            return Err(InputError::new(
                origin,
                format!("schemes[{i}].secrecy_rate_bps_hz[{n}]"),
                format!("{} (R_B = {})", c.secrecy_bps_hz, c.codeword_bps_hz),
                "a slot's code needs finite rates with 0 <= R_S <= R_B",
            ));
        }
    }
    Ok(())
}

/// The optional feedback margins: absent, or one finite non-negative rate per slot.
fn check_eve_margins(origin: &str, i: usize, s: &SchemePlan) -> Result<(), InputError> {
    let m = &s.eve_margin_bps_hz;
    if !m.is_empty() && m.len() != s.design.slots() {
        return Err(InputError::new(
            origin,
            format!("schemes[{i}].eve_margin_bps_hz"),
            format!("{} entries", m.len()),
            format!(
                "must be absent or have time.slots = {} entries",
                s.design.slots()
            ),
        ));
    }
    match m.iter().position(|r| !(r.is_finite() && *r >= 0.0)) {
        Some(n) => Err(InputError::new(
            origin,
            format!("schemes[{i}].eve_margin_bps_hz[{n}]"),
            m[n].to_string(),
            "an eavesdropper margin must be a finite rate >= 0 (bits/s/Hz)",
        )),
        None => Ok(()),
    }
}

/// The value at a deserializer's error path, as an [`InputError`] shows it: a short JSON text
/// for a number, string or boolean, else `(object)`, `(array)` or `(missing)`.
fn value_at(root: &serde_json::Value, path: &serde_path_to_error::Path) -> String {
    use serde_json::Value;
    use serde_path_to_error::Segment;
    let mut v = root;
    for segment in path.iter() {
        let next = match segment {
            Segment::Seq { index } => v.get(*index),
            Segment::Map { key } => v.get(key.as_str()),
            Segment::Enum { .. } => Some(v),
            Segment::Unknown => None,
        };
        match next {
            Some(n) => v = n,
            None => return "(missing)".into(),
        }
    }
    match v {
        Value::Object(_) => "(object)".into(),
        Value::Array(_) => "(array)".into(),
        other => {
            let text = other.to_string();
            if text.chars().count() > 60 {
                text.chars().take(57).collect::<String>() + "..."
            } else {
                text
            }
        }
    }
}
