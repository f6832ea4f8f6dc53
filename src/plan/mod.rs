//! The planner: from a mission to a plan per scheme, and the plan file (docs/plan-format.md).
//!
//! Layout:
//! - [`baseline`]: the initial point of docs/model.md, section 6 (also the `baseline` method).
//! - [`paper`]: the paper's Algorithm 1 (the `paper` method) and its blocks: power (P_S: P2,
//!   P_J: P3/P4), zeta (P6, closed form), source and jammer trajectories (P9/P11, P14).
//! - [`eh_aware`]: the `eh-aware` method (the default): true ASR with zeta eliminated; its
//!   power step, joint trust-region step (all powers and both routes in one convex program,
//!   solved by [`banded`]) and mode search over the boundaries between transmitting and
//!   energy-only slots.
//! - Shared by the methods: [`conic`] (the builder over Clarabel), [`banded`] (the
//!   interior-point method for programs banded in the slots), [`route`] (the route
//!   constraints as cones), [`multiplier`] (budget-multiplier bisection), [`executor`] (the
//!   one place that audits, accepts or rejects a candidate and records it) and [`history`]
//!   (the typed history).
//! - [`feedback`]: channel feedback from D (`--rates feedback`): the eavesdropper margins a plan
//!   flies with and the exact predictions of its flight (docs/feedback.md).
//! - [`SchemePlan`] / [`PlanFile`]: what a planner returns and `uavsim plan` writes: the design,
//!   its true ASR and smooth objective, the iteration history and the audit.
//!
//! docs/derivation.md derives every surrogate; docs/planner.md says what each method reaches.

pub mod banded;
pub mod baseline;
pub mod conic;
pub mod eh_aware;
pub mod executor;
pub mod feedback;
mod file;
pub mod history;
pub mod multiplier;
pub mod paper;
pub mod planning;
pub mod reliable;
pub mod route;

pub use baseline::baseline;
pub use file::PlanFile;
pub use history::{Block, ConicStatus, HistoryEntry, PlanStatus, StepStatus};

use crate::audit::{audit, Audit};
use crate::design::Design;
use crate::error::InputError;
use crate::link::{Scheme, WiretapCode};
use crate::mission::{Method, Mission};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The plan file's format name and version; readers refuse other values.
pub const PLAN_FORMAT: &str = "uavsim-plan";
pub const PLAN_FORMAT_VERSION: u32 = 1;
/// `uavsim fly` refuses a plan whose re-audited design breaks C1-C15 by more than this.
pub const FLY_AUDIT_TOLERANCE: f64 = 1e-6;
/// A planner's candidate that breaks a constraint by more than this is rejected (natural
/// units: mW, length units).
pub const AUDIT_TOLERANCE: f64 = 1e-7;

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
    /// Planned instantaneous secrecy rate `[I_M - I_E_max]_+` per slot (mean channel).
    pub isr_bps_hz: Vec<f64>,
    /// The fixed-rate wiretap code per slot: codeword rate `R_B` (bits/s/Hz). A nominal plan
    /// has `R_B = I_M` of the mean channel (docs/model.md, section 9).
    #[serde(default)]
    pub codeword_rate_bps_hz: Vec<f64>,
    /// The code's secrecy rate `R_S` per slot (bits/s/Hz); the source transmits where it is
    /// > 0. A nominal plan has `R_S = [I_M - I_E_max]_+`.
    #[serde(default)]
    pub secrecy_rate_bps_hz: Vec<f64>,
    /// Planned harvested power per slot (mW).
    pub harvested_mw: Vec<f64>,
    /// With outage targets: the targets and the exact predicted outages and delivered ASR of
    /// the plan's codes (docs/outage.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reliability: Option<reliable::Reliability>,
    /// The eavesdropper margin `r_E` per slot (bits/s/Hz) that the source keeps when flown with
    /// channel feedback (`--rates feedback`); absent: derived from the plan
    /// ([`feedback::plan_margins`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub eve_margin_bps_hz: Vec<f64>,
    /// Planned for `simulation.rates = "feedback"`: the exact predictions of the plan flown
    /// with feedback (docs/feedback.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feedback: Option<feedback::FeedbackPrediction>,
}

impl SchemePlan {
    /// The plan's wiretap code, one per slot.
    pub fn codes(&self) -> Vec<WiretapCode> {
        self.codeword_rate_bps_hz
            .iter()
            .zip(&self.secrecy_rate_bps_hz)
            .map(|(&b, &s)| WiretapCode {
                codeword_bps_hz: b,
                secrecy_bps_hz: s,
            })
            .collect()
    }

    /// Assemble a plan from a final design: computes ASR, smooth objective, per-slot series and
    /// the audit with the link model.
    pub fn from_design(
        mission: &Mission,
        scheme: Scheme,
        method: Method,
        design: Design,
        run: PlannerRun,
    ) -> SchemePlan {
        let link = mission.link_model();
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
            codeword_rate_bps_hz: rates.iter().map(|r| r.main_bps_hz).collect(),
            secrecy_rate_bps_hz: rates.iter().map(|r| r.secrecy_bps_hz).collect(),
            reliability: None,
            eve_margin_bps_hz: Vec::new(),
            feedback: None,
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
    let started = Instant::now();
    if !scheme.has_jammer() {
        let link = mission.link_model();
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
    if mission.planner.targets.any() {
        if method != Method::EhAware {
            return Err(InputError::new(
                "(mission)",
                "planner.method",
                method.to_string(),
                "outage targets (planner.*_outage_max) are planned by the eh-aware method only",
            )
            .into());
        }
        return reliable::plan(mission, scheme);
    }
    let (design, run) = match method {
        Method::Baseline => {
            let design = baseline(mission, scheme);
            let link = mission.link_model();
            let init = HistoryEntry {
                iteration: 0,
                block: Block::Init,
                asr_bps_hz: design.asr(&link, scheme),
                objective_bps_hz: design.smooth_objective(&link, scheme),
                solver_status: StepStatus::ClosedForm,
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
        Method::Paper => paper::plan(mission, scheme)?,
        Method::EhAware => eh_aware::plan(&planning::Planning::nominal(mission), scheme)?,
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
            crate::errln!(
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
        let status = serde_json::to_value(p.status)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "{:<7} {:<9} {:<15} {:>13.4} {:>11.4} {:>11} {:>8.3} {:>14.3e}",
            p.scheme,
            p.method,
            status,
            p.asr_bps_hz,
            p.smooth_objective_bps_hz,
            p.iterations,
            p.plan_seconds,
            p.audit.max_violation
        );
    }
    for p in plans {
        if let Some(r) = &p.reliability {
            let _ = writeln!(
                s,
                "{:<7} reliable: delivered ASR {:.4} bits/s/Hz; predicted outages: connection {:.4}, secrecy {:.4} at the worst eavesdropper ({:.4} uniform in the disc), EH {:.4}; {} of {} slots transmit; the {} candidate (back-off baseline: {:.4} bits/s/Hz at EH outage {:.4})",
                p.scheme,
                r.delivered_asr_bps_hz,
                r.connection_outage,
                r.secrecy_outage_worst,
                r.secrecy_outage,
                r.eh_outage,
                r.transmitting_slots,
                p.design.slots(),
                r.candidate,
                r.backoff_delivered_asr_bps_hz,
                r.backoff_eh_outage
            );
        }
    }
    s
}
