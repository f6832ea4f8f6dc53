//! The planners: from a mission to a plan per scheme. Each method is a folder or file of its
//! own, and each takes the scheme's planning context ([`Planning`]: the mission, its link
//! model built once, and the gains it plans at).
//!
//! - [`baseline`](mod@baseline): the initial point of docs/model.md, section 6 (also the `baseline` method).
//! - [`paper`]: the paper's Algorithm 1 (the `paper` method) and its blocks: power (P_S: P2,
//!   P_J: P3/P4), zeta (P6, closed form), source and jammer trajectories (P9/P11, P14).
//! - [`eh_aware`]: the `eh-aware` method (the default): true ASR with zeta eliminated; its
//!   power step, joint trust-region step (all powers and both routes in one convex program,
//!   solved by `solve::banded`) and mode search over the boundaries between transmitting and
//!   energy-only slots.
//! - `reliable`: plans with outage targets (docs/outage.md), the eh-aware climb at
//!   quantile gains.
//! - Shared by the methods: [`context`] (the planning context), [`route`] (the route
//!   constraints C6-C15 as cones, for the trajectory blocks) and `executor` (the one place
//!   that audits, accepts or rejects a candidate and records it).
//! - [`feedback`]: channel feedback from D (`--rates feedback`): the feedback planner (plans with
//!   outage targets for a mission flown with feedback), the eavesdropper margins a plan flies
//!   with and the exact predictions of its flight (docs/feedback.md).
//!
//! The general optimisation layer the methods build on (the conic builder over Clarabel, the
//! banded interior-point method, budget-multiplier bisection) is `crate::solve`; what a
//! planner returns and `uavsim plan` writes is `crate::plan_file`. docs/algorithm1.md derives
//! Algorithm 1's surrogates, docs/eh-aware.md the eh-aware method; docs/planner.md says what
//! each method reaches.

pub mod baseline;
pub(crate) mod ceiling;
pub mod context;
pub mod eh_aware;
pub mod eh_floor;
pub(crate) mod executor;
pub mod feedback;
pub mod paper;
pub(crate) mod reliable;
pub mod route;

pub use baseline::baseline;
pub use context::Planning;

use crate::design::Design;
use crate::error::{Infeasible, InputError};
use crate::link::{RateModel, Scheme};
use crate::mission::{Method, Mission};
use crate::plan_file::{Block, HistoryEntry, PlanStatus, PlannerRun, SchemePlan, StepStatus};
use std::time::Instant;

/// A planner's candidate that breaks a constraint by more than this is rejected (natural
/// units: mW, length units).
pub const AUDIT_TOLERANCE: f64 = 1e-7;

/// Plan one scheme with `method`: builds the scheme's planning context (the mission's link
/// model, once) and hands it to the method's planner.
///
/// WoJ needs its own EH bound (the source alone powers D, docs/model.md section 2): a mission whose
/// zone is too wide for it is refused here with an [`InputError`].
pub fn plan_scheme(
    mission: &Mission,
    scheme: Scheme,
    method: Method,
) -> crate::error::Result<SchemePlan> {
    let started = Instant::now();
    let planning = Planning::nominal(mission);
    if !scheme.has_jammer() {
        check_woj_zone(&planning)?;
    }
    // The genie (`simulation.rates = "adaptive"`) adapts to every channel and has no outage:
    // outage targets do not apply to it, and it flies the nominal plan.
    if mission.planner.targets.any() && mission.simulation.rates != RateModel::Adaptive {
        if method != Method::EhAware {
            return Err(InputError::new(
                mission.origin(),
                "planner.method",
                method.to_string(),
                "outage targets (planner.*_outage_max) are planned by the eh-aware method only",
            )
            .into());
        }
        if mission.simulation.rates.is_feedback() {
            return feedback::plan(&planning, scheme);
        }
        return reliable::plan(&planning, scheme);
    }
    let (design, run) = match method {
        Method::Baseline => baseline_run(&planning, scheme, started),
        Method::Paper => paper::plan(&planning, scheme)?,
        Method::EhAware => eh_aware::plan(&planning, scheme)?,
    };
    Ok(SchemePlan::from_design(
        mission,
        &planning.link,
        scheme,
        method,
        design,
        run,
    ))
}

/// Refuse a mission whose zone is too wide for WoJ to harvest at its edge.
fn check_woj_zone(planning: &Planning) -> Result<(), Infeasible> {
    let mission = planning.mission;
    let bound = planning
        .link
        .eh_zone_radius_bound(mission.source.peak_power_mw);
    let zone = mission.geometry.zone_radius;
    if bound.is_none_or(|r| zone > r) {
        let at = InputError::new(
            mission.origin(),
            "geometry.zone_radius",
            zone.to_string(),
            format!(
                "WoJ cannot harvest at the zone edge: with the source alone at peak power ({} mW) and zeta = 0 it needs zone_radius <= {} (docs/model.md section 2)",
                mission.source.peak_power_mw,
                bound.map(|r| format!("{r:.4}")).unwrap_or_else(|| "(unreachable)".into())
            ),
        );
        return Err(Infeasible {
            at,
            reachable: bound,
        });
    }
    Ok(())
}

/// The `baseline` method: the baseline design, not optimised, with its one history entry.
fn baseline_run(planning: &Planning, scheme: Scheme, started: Instant) -> (Design, PlannerRun) {
    let design = baseline(planning, scheme);
    let link = &planning.link;
    let init = HistoryEntry {
        iteration: 0,
        block: Block::Init,
        asr_bps_hz: design.asr(link, scheme),
        objective_bps_hz: design.smooth_objective(link, scheme),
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

/// Plan `schemes` with `method`. The schemes are independent: they are planned in parallel
/// (results in scheme order, the same whatever the thread count). Warns on stderr about a
/// scheme whose solver failed.
pub fn plan_schemes(
    mission: &Mission,
    schemes: &[Scheme],
    method: Method,
) -> crate::error::Result<Vec<SchemePlan>> {
    use crate::error::Context;
    use rayon::prelude::*;
    let plans = schemes
        .par_iter()
        .map(|&s| {
            plan_scheme(mission, s, method)
                .with_context(|| format!("planning {s} with the {method} method"))
        })
        .collect::<crate::error::Result<Vec<_>>>()?;
    warn_solver_failures(&plans);
    Ok(plans)
}

/// Warn on stderr about each plan whose solver failed (it holds the last good iterate) and
/// each plan that never transmits (its secrecy rate is 0 in every slot).
pub fn warn_solver_failures(plans: &[SchemePlan]) {
    for p in plans {
        if p.status == PlanStatus::SolverFailure {
            crate::errln!(
                "warning: {}: a solver failed; the plan holds the last good iterate (see its history)",
                p.scheme
            );
        }
        if let Some(why) = never_transmits(p) {
            crate::errln!("warning: {}: {why}", p.scheme);
        }
    }
}

/// Why a plan never transmits, in words, or `None` when some slot carries a secret.
pub(crate) fn never_transmits(plan: &SchemePlan) -> Option<String> {
    let n = plan.secrecy_rate_bps_hz.len();
    if let Some(f) = plan.reliability.as_ref().and(plan.feedback.as_ref()) {
        return (f.transmitting_slots <= 0.0).then(|| format!(
            "the plan never transmits: with feedback, at these outage targets no slot's measured main rate ever beats its eavesdropper margin (0 of {n} slots), so it delivers nothing; loosen planner.secrecy_outage_max (docs/feedback.md)"
        ));
    }
    if plan.secrecy_rate_bps_hz.iter().any(|&r| r > 0.0) {
        return None;
    }
    Some(match &plan.reliability {
        Some(_) => format!(
            "the plan never transmits: at these outage targets no slot's code has a positive secrecy rate (0 of {n} slots), so it delivers nothing; loosen planner.secrecy_outage_max or planner.connection_outage_max (docs/outage.md)"
        ),
        None => format!(
            "the plan never transmits: the worst-case eavesdropper's rate is at least the main rate in all {n} slots, so its ASR is 0"
        ),
    })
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
        if let Some(r) = p.reliability.as_ref().filter(|r| r.rates.is_feedback()) {
            let _ = writeln!(
                s,
                "{:<7} feedback: delivered ASR {:.4} bits/s/Hz; predicted outages: secrecy {:.4} at the worst eavesdropper ({:.4} uniform in the disc), EH {:.4}; {:.1} of {} slots transmit on average; the {} candidate (the nominal plan at the worst-point quantile margins: {:.4} bits/s/Hz at EH outage {:.4})",
                p.scheme,
                r.delivered_asr_bps_hz,
                r.secrecy_outage_worst,
                r.secrecy_outage,
                r.eh_outage,
                p.feedback.as_ref().map_or(0.0, |f| f.transmitting_slots),
                p.design.slots(),
                r.candidate,
                r.backoff_delivered_asr_bps_hz,
                r.backoff_eh_outage
            );
        } else if let Some(r) = &p.reliability {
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
