//! # uavsim
//!
//! Mission planner and simulator for physical-layer-secure UAV transmission with wireless
//! energy harvesting (Tatar Mamaghani & Hong). A UAV source S sends confidential data to a
//! ground destination D that splits the received power (fraction zeta to the decoder, 1 - zeta
//! to the harvester) while a UAV jammer J degrades a ground eavesdropper E known only to lie in
//! a disc of radius R_E around w_E_hat. Over N slots the planner maximises the average secrecy
//! rate
//!
//! ```text
//! ASR = (1/N) sum_n [ I_M[n] - I_E_max[n] ]_+
//! ```
//!
//! subject to power budgets and peaks, speed, start and landing, safety distance, flying zone
//! and energy harvesting `E_H[n] >= Psi_H` (C1-C15, docs/model.md).
//!
//! The model, with every correction to the paper, is docs/model.md.
//!
//! # The tree, bottom layer first
//!
//! Each module uses only modules above it in this list (a test, `tests/foundation/layout.rs`,
//! checks that no two top-level modules import each other, directly or not).
//!
//! ```text
//! src/
//!   error.rs, named.rs, geom.rs   InputError and exit codes; enum names; Vec2 and its serde
//!   io.rs                         temporary files (atomic replacement), removed on interruption
//!   output.rs                     the one writer of every output file and of printed text
//!   input.rs                      the typed TOML reader shared by mission and sweep files
//!   link.rs                       rates, worst-case bound, secrecy, harvested power: every formula
//!   mission/                      mission file, --set overrides, validation, the planner method
//!   channel/                      the simulator's LoS/NLoS and fading channel, beta0, and the
//!                                 exact outage laws of its draws (docs/outage.md)
//!   solve/                        the optimisation layer, which knows nothing of UAVs: the
//!                                 conic builder over Clarabel, the banded interior-point
//!                                 method, budget-multiplier bisection
//!   design.rs, audit.rs           the decision variables of all slots; C1-C15
//!   plan_file/                    the plan file format: a scheme's plan, the typed history,
//!                                 the outage predictions, reading and checking a plan file
//!   plan/                         the planners, each taking the planning context
//!     context.rs                    the context: mission, link model (built once), gains
//!     baseline.rs                   the initial point (also the `baseline` method)
//!     paper/                        Algorithm 1 and its blocks (power, trajectories)
//!     eh_aware/                     power step, joint trust-region step, mode search
//!     reliable.rs                   plans with outage targets
//!     route.rs, executor.rs         route constraints as cones; audit / accept / record
//!     feedback.rs                   channel feedback from D: margins, exact predictions
//!   sim/                          the simulator: flight (fly-through), Monte Carlo and summary
//!   report.rs                     what `uavsim check` prints
//!   bound/                        the certified upper bound on (P1)'s optimum: reachable sets,
//!                                 the inner branch and bound, the dual and its prices
//!                                 (docs/bound.md)
//!   record/                       recordings: the record stream and its MCAP and Rerun sinks
//!   chart/                        charts: line charts in panels, maps, bars; SVG, PNG and CSV
//!   sweep/                        sweeps: grid, shards, journal and resume, merge, plots
//!   figures/                      the paper's figures, measurements.json and docs/results.md
//!   plan_and_fly.rs               the `plan-and-fly` pipeline and its resume
//!   main.rs                       the command line: parse, dispatch, exit codes
//! ```

pub mod audit;
pub mod bound;
pub mod channel;
pub(crate) mod chart;
pub mod design;
pub mod error;
pub mod figures;
pub mod geom;
pub mod input;
pub mod io;
pub mod link;
pub mod mission;
pub mod named;
pub mod output;
pub mod plan;
pub mod plan_and_fly;
pub mod plan_file;
pub mod record;
pub mod report;
pub mod sim;
pub mod solve;
pub mod sweep;

pub use design::Design;
pub use error::InputError;
pub use link::{LinkModel, Scheme};
pub use mission::Mission;
