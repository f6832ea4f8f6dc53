//! The figure set of a mission (`uavsim figures`): every figure of the paper's Section VI and a
//! few Monte Carlo figures it lacks, each as SVG, PNG and a CSV of exactly the plotted data
//! (drawn with `crate::chart`), plus `measurements.json` with the numbers behind
//! docs/results.md, and the results page itself.
//!
//! - `set`: [`make`], planning, flying, drawing and measuring one method's set.
//! - `time`: the per-slot figures (ISR, ISEE, powers, zeta, harvested power efficiency,
//!   secrecy outage) in one panel per scheme.
//! - `convergence`: Algorithm 1's ASR per iteration (`paper`) and the best-so-far ASR per
//!   start against the planner's steps (`eh-aware`).
//! - `maps`: the trajectories.
//! - `monte_carlo`: the realised-ASR distribution and the harvested power efficiency of
//!   totals.
//! - `sweeps`: the sweeps of missions/sweeps/ run on the figures' mission.
//! - [`measure`]: the measurements (`measurements.json`) and the plan digest that tells when
//!   stored figures are older than the planner.
//! - `claims`: the nine claims of Section VI judged on the measurements.
//! - [`page`]: docs/results.md from the measurements of every method.
//!
//! Adding a figure: write a function that builds a chart from the `set::Context` and add one
//! line to [`set::make`]; its CSV comes with it.

pub(crate) mod claims;
pub(crate) mod convergence;
pub mod feedback;
pub(crate) mod maps;
pub mod measure;
pub(crate) mod monte_carlo;
pub mod page;
pub mod reliability;
pub(crate) mod set;
pub(crate) mod sweeps;
pub(crate) mod time;

pub use measure::Measurements;
pub use set::{make, Options, Report, SweepOptions};
