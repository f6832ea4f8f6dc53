//! The general optimisation layer: solvers and builders that know nothing of UAVs, links or
//! missions. The planners (the `plan` module) state their convex programs in these terms.
//!
//! - [`conic`]: a builder for conic programs (zero, nonnegative, second-order and exponential
//!   cones) and its solve with Clarabel.
//! - [`banded`]: a primal-dual interior-point method for smooth convex programs whose
//!   variables come in slots coupled only to their neighbours (block-tridiagonal Newton
//!   systems, `O(N)` per iteration), with Clarabel as its fallback.
//! - [`multiplier`]: bisection on a budget multiplier, for allocations whose per-slot
//!   responses do not increase with the price.

pub mod banded;
pub mod conic;
pub mod multiplier;
