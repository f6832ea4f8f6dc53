//! A certified upper bound on the optimum of (P1) with the true ASR, per scheme
//! (docs/bound.md): the certified optimality gap of any plan is `(upper - plan) / upper`.
//!
//! The bound is the Lagrangian dual of a relaxation of (P1):
//! - the speed limits (C6, C9), launch (C5, C8) and landing (C7, C10) are relaxed to each slot's
//!   reachable set ([`geometry::Region::reachable`]), and the safety distance (C11) is dropped;
//! - the average-power budgets (C1, C2) are dualised with prices `lambda_S, lambda_J >= 0`:
//!
//! ```text
//! g(lambda) = lambda_S P_bar_S + lambda_J P_bar_J
//!             + (1/N) sum_n max_{slot n's variables} ([I_M - I_E_max]_+ - lambda_S P_S - lambda_J P_J)
//! ```
//!
//! Every `g(lambda)` is at or above the optimum of (P1) (weak duality). Each slot's inner
//! maximum is enclosed from above by branch and bound ([`inner`]); slots with equal reachable
//! sets share one solve ([`dual`]); the prices are chosen by minimising a lower model of `g`
//! ([`prices`]), which affects only the tightness, never the validity.
//!
//! Layout: [`geometry`] (reachable sets, extreme distances), [`inner`] (one slot's branch and
//! bound), [`dual`] (the dual function), [`prices`] (the price search). Every rate comes from
//! [`crate::link::LinkModel`].

pub mod dual;
pub mod geometry;
pub mod inner;
pub mod prices;
pub mod report;

use crate::link::Scheme;
use crate::plan::Planning;
use inner::InnerOptions;
use prices::SearchOptions;
use serde::Serialize;
use std::time::Instant;

/// The default search: coarse evaluations (10 000 cells per inner problem) refine the prices,
/// one final evaluation (250 000 cells per inner problem) gives the bound. An inner problem
/// stops early once its bound is within 1e-3 (coarse) or 1e-4 (final), relative and absolute,
/// of its best point. Where the final evaluation's capped problems cost more than
/// [`REFINE_ABOVE_COST_SHARE`] of the bound, they are solved again with
/// [`REFINED_MAX_CELLS`] cells each (docs/bound.md, "The cell cap").
pub fn default_options() -> SearchOptions {
    SearchOptions {
        coarse: InnerOptions {
            absolute_tolerance: 1e-3,
            relative_tolerance: 1e-3,
            max_cells: 10_000,
        },
        fine: InnerOptions {
            absolute_tolerance: 1e-4,
            relative_tolerance: 1e-4,
            max_cells: 250_000,
        },
        max_coarse: 8,
        price_tolerance: 1e-3,
        refine: Some(prices::Refinement {
            cost_share_above: REFINE_ABOVE_COST_SHARE,
            max_cells: REFINED_MAX_CELLS,
        }),
    }
}

/// The share of the bound above which the cell cap's cost earns a second pass.
pub const REFINE_ABOVE_COST_SHARE: f64 = 0.02;
/// The second pass's cell cap per inner problem (four times the first's: the cap's cost falls
/// about as the square root of the cells).
pub const REFINED_MAX_CELLS: usize = 1_000_000;

/// One scheme's certified bound, as `uavsim bound` prints and writes it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SchemeBound {
    pub scheme: Scheme,
    /// A rigorous upper bound on the optimum of (P1) with the true ASR (bits/s/Hz).
    pub upper_bound_bps_hz: f64,
    /// The dual value if every inner maximum were its best point found (not rigorous): the
    /// bound's distance above it is the branch and bound's share.
    pub dual_estimate_bps_hz: f64,
    /// The price of the source's budget (bits/s/Hz per mW).
    pub lambda_s: f64,
    /// The price of the jammer's budget (0 in WoJ).
    pub lambda_j: f64,
    /// Evaluations of the dual.
    pub evaluations: usize,
    /// Distinct slot sets (inner problems per evaluation).
    pub(crate) inner_problems: usize,
    /// Inner problems of the final evaluation that stopped at the cell cap (their bound is
    /// valid but looser than the tolerance).
    pub(crate) capped_inner_problems: usize,
    /// The cell cap of the final evaluation (cells per inner problem): the second pass's where
    /// it ran.
    pub(crate) cell_cap: usize,
    /// Inner problems the second pass solved again with more cells (0: it did not run).
    pub(crate) refined_inner_problems: usize,
    /// What the capped inner problems add to the bound at most: the mean over slots of their
    /// bound's excess over their best point found (bits/s/Hz). Solving them exactly could lower
    /// the bound by this much, never more.
    pub(crate) capped_cost_bps_hz: f64,
    pub seconds: f64,
}

/// The certified bound of `scheme` on `mission` with `options`.
pub fn scheme_bound(planning: &Planning, scheme: Scheme, options: &SearchOptions) -> SchemeBound {
    let started = Instant::now();
    let problem = dual::SchemeProblem::new(planning, scheme);
    let result = prices::search(&problem, options);
    let best = &result.best;
    SchemeBound {
        scheme,
        upper_bound_bps_hz: best.upper_bps_hz,
        dual_estimate_bps_hz: best.estimate_bps_hz,
        lambda_s: best.prices.source,
        lambda_j: best.prices.jammer,
        evaluations: result.evaluations,
        inner_problems: problem.groups.len(),
        capped_inner_problems: best.inner.iter().filter(|s| !s.converged).count(),
        cell_cap: match options.refine {
            Some(r) if result.refined > 0 => r.max_cells,
            _ => options.fine.max_cells,
        },
        refined_inner_problems: result.refined,
        capped_cost_bps_hz: problem.capped_cost(best),
        seconds: started.elapsed().as_secs_f64(),
    }
}

/// The certified optimality gap of a plan with true ASR `plan_bps_hz`: `(upper - plan) / upper`
/// (0 when the bound is 0).
pub fn gap(upper_bps_hz: f64, plan_bps_hz: f64) -> f64 {
    if upper_bps_hz > 0.0 {
        (upper_bps_hz - plan_bps_hz) / upper_bps_hz
    } else {
        0.0
    }
}
