//! The planner: from a mission to a plan per scheme, and the plan file (docs/plan-format.md).
//!
//! - [`baseline`]: the initial point of docs/model.md section 6 (also the `baseline` method).
//! - [`algorithm1`]: the paper's Algorithm 1 (the `paper` method), built from the blocks
//!   [`power`] (P_S: P2, P_J: P3/P4), [`psr`] (zeta: P6), [`source_trajectory`] (q_S: P9/P11)
//!   and [`jammer_trajectory`] (q_J: P14); the trajectory blocks share [`trajectory`] (route
//!   cones) and [`conic`] (the builder over Clarabel). docs/derivation.md derives every
//!   surrogate.
//! - [`eh_aware`]: the `eh-aware` method (the default): true ASR with zeta eliminated; its
//!   [`joint`] trust-region step (all powers and both routes in one Clarabel program) and its
//!   [`mode_search`] over the boundaries between transmitting and energy-only slots.
//! - [`Method`]: which planner runs; [`plan_scheme`] dispatches.
//! - [`SchemePlan`] / [`PlanFile`]: what a planner returns and `uavsim plan` writes: the design,
//!   its true ASR and smooth objective, the iteration history and the audit.

pub mod algorithm1;
pub mod baseline;
pub mod conic;
pub mod eh_aware;
pub mod jammer_trajectory;
pub mod joint;
mod method;
pub mod mode_search;
pub mod power;
pub mod psr;
pub mod source_trajectory;
pub mod trajectory;

pub use baseline::baseline;
pub use method::Method;

use crate::audit::{audit, Audit};
use crate::design::Design;
use crate::error::InputError;
use crate::link::{LinkModel, Scheme};
use crate::mission::Mission;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The plan file's format name and version; readers refuse other values.
pub const PLAN_FORMAT: &str = "uavsim-plan";
pub const PLAN_FORMAT_VERSION: u32 = 1;
/// `uavsim fly` refuses a plan whose re-audited design breaks C1-C15 by more than this.
pub const FLY_AUDIT_TOLERANCE: f64 = 1e-6;

/// One step of a planner's history: a block (or a whole iteration) and what it did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HistoryEntry {
    /// 1-based iteration (0 for the initial point).
    pub iteration: usize,
    /// Which block ran: "init", "p_s", "p_j", "zeta", "q_s", "q_j" (paper); "init", "p_eh",
    /// "joint" (eh-aware, one "init" per start), then "init" and "mode" (the mode search from
    /// the best end point).
    pub block: String,
    /// True ASR after the block (of the kept iterate), bits/s/Hz.
    pub asr_bps_hz: f64,
    /// The smooth objective after the block (of the kept iterate), bits/s/Hz.
    pub objective_bps_hz: f64,
    /// "closed-form" (P_S, P_J, zeta), "grid+dual" (eh-aware's power step), "pinned" (a trajectory block whose every slot is pinned,
    /// so its feasible set is the current route and no solver runs), or the Clarabel status
    /// ("Solved", "AlmostSolved", "MaxIterations", ...).
    pub solver_status: String,
    pub seconds: f64,
    /// Whether the block's result was kept (a result that lowers the objective or breaks the
    /// audit is rejected and the previous iterate kept).
    pub accepted: bool,
    /// Why a result was rejected, or other remarks; empty when there is nothing to say.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub note: String,
}

/// How a planner ended.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlanStatus {
    /// The stopping rule was met (increase below the tolerance).
    Converged,
    /// `max_iterations` reached first.
    MaxIterations,
    /// No optimisation was asked for (`baseline`).
    NotOptimised,
    /// A solver failed; the plan holds the last good iterate and `history` says where.
    SolverFailure,
}

/// How a planner's run went, besides the design it returns.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerRun {
    pub status: PlanStatus,
    pub history: Vec<HistoryEntry>,
    pub iterations: usize,
    pub plan_seconds: f64,
}

/// A planner's result for one scheme.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SchemePlan {
    pub scheme: Scheme,
    pub method: Method,
    pub status: PlanStatus,
    /// True ASR `(1/N) sum [I_M - I_E_max]_+` of the design (bits/s/Hz).
    pub asr_bps_hz: f64,
    /// The paper's smooth objective `(1/N) sum (I_M - I_E_max)`.
    pub smooth_objective_bps_hz: f64,
    pub iterations: usize,
    pub history: Vec<HistoryEntry>,
    pub audit: Audit,
    /// Wall-clock planning time (s).
    pub plan_seconds: f64,
    #[serde(flatten)]
    pub design: Design,
    /// Planned instantaneous secrecy rate `[I_M - I_E_max]_+` per slot.
    pub isr_bps_hz: Vec<f64>,
    /// Planned harvested power per slot (mW).
    pub harvested_mw: Vec<f64>,
}

impl SchemePlan {
    /// Assemble a plan from a final design: computes ASR, smooth objective, per-slot series and
    /// the audit with the link model.
    pub fn from_design(
        mission: &Mission,
        scheme: Scheme,
        method: Method,
        design: Design,
        run: PlannerRun,
    ) -> SchemePlan {
        let link = LinkModel::new(mission);
        let rates = design.slot_rates(&link, scheme);
        SchemePlan {
            scheme,
            method,
            status: run.status,
            asr_bps_hz: design.asr(&link, scheme),
            smooth_objective_bps_hz: design.smooth_objective(&link, scheme),
            iterations: run.iterations,
            history: run.history,
            audit: audit(mission, scheme, &design),
            plan_seconds: run.plan_seconds,
            isr_bps_hz: rates.iter().map(|r| r.secrecy_bps_hz).collect(),
            harvested_mw: rates.iter().map(|r| r.harvested_mw).collect(),
            design,
        }
    }
}

/// Plan one scheme with `method`.
///
/// WoJ needs its own EH bound (the source alone powers D, docs/model.md section 2): a mission whose
/// zone is too wide for it is refused here with an [`InputError`].
pub fn plan_scheme(
    mission: &Mission,
    scheme: Scheme,
    method: Method,
) -> anyhow::Result<SchemePlan> {
    let started = std::time::Instant::now();
    let link = LinkModel::new(mission);
    if !scheme.has_jammer() {
        let bound = link.eh_zone_radius_bound(mission.source.peak_power_mw);
        let zone = mission.geometry.zone_radius;
        if bound.is_none_or(|r| zone > r) {
            return Err(InputError::new(
                "(mission)",
                "geometry.zone_radius",
                zone.to_string(),
                format!(
                    "WoJ cannot harvest at the zone edge: with the source alone at peak power ({} mW) and zeta = 0 it needs zone_radius <= {} (docs/model.md section 2)",
                    mission.source.peak_power_mw,
                    bound.map(|r| format!("{r:.4}")).unwrap_or_else(|| "(unreachable)".into())
                ),
            )
            .into());
        }
    }
    let (design, run) = match method {
        Method::Baseline => {
            let design = baseline(mission, scheme);
            let init = HistoryEntry {
                iteration: 0,
                block: "init".into(),
                asr_bps_hz: design.asr(&link, scheme),
                objective_bps_hz: design.smooth_objective(&link, scheme),
                solver_status: "closed-form".into(),
                seconds: started.elapsed().as_secs_f64(),
                accepted: true,
                note: String::new(),
            };
            let run = PlannerRun {
                status: PlanStatus::NotOptimised,
                history: vec![init],
                iterations: 0,
                plan_seconds: started.elapsed().as_secs_f64(),
            };
            (design, run)
        }
        Method::Paper => algorithm1::plan(mission, scheme)?,
        Method::EhAware => eh_aware::plan(mission, scheme)?,
    };
    Ok(SchemePlan::from_design(
        mission, scheme, method, design, run,
    ))
}

/// Plan `schemes` with `method`. The schemes are independent: they are planned in parallel
/// (results in scheme order, the same whatever the thread count). Warns on stderr about a
/// scheme whose solver failed.
pub fn plan_schemes(
    mission: &Mission,
    schemes: &[Scheme],
    method: Method,
) -> anyhow::Result<Vec<SchemePlan>> {
    use anyhow::Context;
    use rayon::prelude::*;
    let plans = schemes
        .par_iter()
        .map(|&s| {
            plan_scheme(mission, s, method)
                .with_context(|| format!("planning {s} with the {method} method"))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    warn_solver_failures(&plans);
    Ok(plans)
}

/// Warn on stderr about each plan whose solver failed (it holds the last good iterate).
pub fn warn_solver_failures(plans: &[SchemePlan]) {
    for p in plans {
        if p.status == PlanStatus::SolverFailure {
            eprintln!(
                "warning: {}: a solver failed; the plan holds the last good iterate (see its history)",
                p.scheme
            );
        }
    }
}

/// The summary table `uavsim plan` prints: one row per scheme.
pub fn summary_table(plans: &[SchemePlan]) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "scheme  method    status          ASR bits/s/Hz  smooth obj  iterations  seconds  max violation"
    );
    for p in plans {
        let status = serde_json::to_value(&p.status)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "{:<7} {:<9} {:<15} {:>13.4} {:>11.4} {:>11} {:>8.3} {:>14.3e}",
            p.scheme.name(),
            p.method.name(),
            status,
            p.asr_bps_hz,
            p.smooth_objective_bps_hz,
            p.iterations,
            p.plan_seconds,
            p.audit.max_violation
        );
    }
    s
}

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
                        "{} violated by {:.3e} at slot {:?}",
                        worst.id,
                        worst.violation,
                        worst.worst_slot.map(|n| n + 1)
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
        for (i, s) in file.schemes.iter().enumerate() {
            let n = mission.time.slots;
            if !s.design.is_consistent()
                || s.design.slots() != n
                || s.isr_bps_hz.len() != n
                || s.harvested_mw.len() != n
            {
                return Err(InputError::new(
                    &origin,
                    format!("schemes[{i}]"),
                    s.scheme.name(),
                    format!("every per-slot array must have time.slots = {n} entries"),
                ));
            }
        }
        Ok(PlanFile { mission, ..file })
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
