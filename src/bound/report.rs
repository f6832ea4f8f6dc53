//! What `uavsim bound` prints and writes: per scheme the certified upper bound, the plan's true
//! ASR (planned with the mission's method), the certified gap `(upper - plan) / upper`, the
//! prices and the seconds; the JSON is `{"schemes": [...]}` with those field names.

use super::prices::SearchOptions;
use super::{gap, scheme_bound, SchemeBound};
use crate::link::Scheme;
use crate::mission::{Method, Mission};
use crate::plan_file::SchemePlan;
use serde::Serialize;

/// One scheme's row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoundRow {
    pub scheme: Scheme,
    pub method: Method,
    pub upper_bound_bps_hz: f64,
    pub plan_asr_bps_hz: f64,
    /// `(upper - plan) / upper`.
    pub gap: f64,
    pub lambda_s: f64,
    pub lambda_j: f64,
    /// Seconds to compute the bound (the planning not included).
    pub seconds: f64,
    /// Seconds the planner took.
    pub plan_seconds: f64,
    pub dual_estimate_bps_hz: f64,
    pub evaluations: usize,
    pub(crate) inner_problems: usize,
    pub(crate) capped_inner_problems: usize,
    /// The cell cap per inner problem of the final evaluation (the second pass's where it ran).
    pub(crate) cell_cap: usize,
    /// Inner problems solved again in the second pass (0: it did not run).
    pub(crate) refined_inner_problems: usize,
    /// What the capped inner problems add to the bound at most (bits/s/Hz).
    pub(crate) capped_cost_bps_hz: f64,
}

/// The JSON `uavsim bound --json` writes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoundReport {
    pub schemes: Vec<BoundRow>,
}

impl BoundRow {
    /// The row of `plan` against its scheme's `bound`.
    pub fn new(bound: &SchemeBound, plan: &SchemePlan) -> BoundRow {
        BoundRow {
            scheme: bound.scheme,
            method: plan.method,
            upper_bound_bps_hz: bound.upper_bound_bps_hz,
            plan_asr_bps_hz: plan.asr_bps_hz,
            gap: gap(bound.upper_bound_bps_hz, plan.asr_bps_hz),
            lambda_s: bound.lambda_s,
            lambda_j: bound.lambda_j,
            seconds: bound.seconds,
            plan_seconds: plan.plan_seconds,
            dual_estimate_bps_hz: bound.dual_estimate_bps_hz,
            evaluations: bound.evaluations,
            inner_problems: bound.inner_problems,
            capped_inner_problems: bound.capped_inner_problems,
            cell_cap: bound.cell_cap,
            refined_inner_problems: bound.refined_inner_problems,
            capped_cost_bps_hz: bound.capped_cost_bps_hz,
        }
    }
}

impl BoundRow {
    /// The plain-words note on the cell cap: what it is and what it costs the bound.
    pub fn cap_note(&self) -> String {
        let share = if self.upper_bound_bps_hz > 0.0 {
            100.0 * self.capped_cost_bps_hz / self.upper_bound_bps_hz
        } else {
            0.0
        };
        let second = if self.refined_inner_problems > 0 {
            format!(
                " (a second pass gave {} of them {} cells each, since at the first pass's cap \
                 they cost more than {:.0} % of the bound)",
                self.refined_inner_problems,
                self.cell_cap,
                100.0 * super::REFINE_ABOVE_COST_SHARE
            )
        } else {
            String::new()
        };
        format!(
            "{:<7} note: {} of {} slot problems used up their budget of {} search cells before \
             reaching the tolerance{second}. The bound is still valid; those slots make it at \
             most {:.4} bits/s/Hz ({:.2} % of the bound) higher than solving them exactly could.",
            self.scheme,
            self.capped_inner_problems,
            self.inner_problems,
            self.cell_cap,
            self.capped_cost_bps_hz,
            share
        )
    }
}

/// The bound of every plan's scheme on `mission`, one after the other (each uses every thread).
pub fn bound_plans(
    mission: &Mission,
    plans: &[SchemePlan],
    options: &SearchOptions,
) -> BoundReport {
    let schemes = plans
        .iter()
        .map(|p| {
            let planning = crate::plan::Planning::nominal(mission);
            BoundRow::new(&scheme_bound(&planning, p.scheme, options), p)
        })
        .collect();
    BoundReport { schemes }
}

/// The units of the table's columns, printed under it.
const BOUND_UNITS: &str = "upper bound and plan ASR in bits/s/Hz; gap = (upper - plan) / upper; lambda_S, lambda_J: the prices of the source and jammer power budgets at which the bound was evaluated, in bits/s/Hz per mW (docs/bound.md)\n";

impl BoundReport {
    /// The table `uavsim bound` prints.
    pub fn to_text(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::from(
            "scheme  method    upper bound  plan ASR    gap      lambda_S   lambda_J   seconds\n",
        );
        for r in &self.schemes {
            let _ = writeln!(
                s,
                "{:<7} {:<9} {:>11.4} {:>9.4} {:>7.3} % {:>9.4} {:>10.4} {:>9.2}",
                r.scheme,
                r.method,
                r.upper_bound_bps_hz,
                r.plan_asr_bps_hz,
                100.0 * r.gap,
                r.lambda_s,
                r.lambda_j,
                r.seconds
            );
            if r.capped_inner_problems > 0 {
                let _ = writeln!(s, "{}", r.cap_note());
            }
        }
        s.push_str(BOUND_UNITS);
        s
    }
}
