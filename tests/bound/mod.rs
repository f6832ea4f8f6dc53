//! The certified upper bound (src/bound/, docs/bound.md): it lies at or above every feasible
//! design the project can make (every planner, random designs, the yardstick's stored plans)
//! and a brute-force grid optimum of tiny missions; its inner branch and bound and its
//! extreme distances are never beaten by dense sampling.

use crate::planner::common;
mod gaps;
mod grid;
mod inner;
mod plans;

use uavsim::bound::inner::InnerOptions;
use uavsim::bound::prices::SearchOptions;

/// A lighter search than the default (fewer cells): a looser bound, valid all the same, so
/// that the tests stay fast.
pub fn light_options() -> SearchOptions {
    SearchOptions {
        coarse: InnerOptions {
            absolute_tolerance: 1e-3,
            relative_tolerance: 1e-3,
            max_cells: 2_000,
        },
        fine: InnerOptions {
            absolute_tolerance: 1e-3,
            relative_tolerance: 1e-3,
            max_cells: 20_000,
        },
        max_coarse: 4,
        price_tolerance: 1e-3,
        refine: None,
    }
}

/// How far a planner's design may exceed the bound: plans are accepted with constraint
/// violations up to `uavsim::plan::AUDIT_TOLERANCE` (1e-7 mW on a budget, priced at a few
/// bits/s/Hz per mW), far below any error the bound could have.
pub const PLAN_SLACK_BPS_HZ: f64 = 1e-6;
