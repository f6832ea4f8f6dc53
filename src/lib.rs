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
//! and energy harvesting `E_H[n] >= Psi_H` (C1-C15, MODEL.md).
//!
//! Module map:
//! - [`mission`]: mission files, overrides, validation.
//! - [`link`]: rates, worst-case eavesdropper bound, secrecy rate, harvested power — the single
//!   source of truth for every formula.
//! - [`design`]: the decision variables of all slots and their objectives.
//! - [`audit`]: C1-C15 violations of a design.
//! - [`plan`]: baseline and planners.
//! - [`plan_and_fly`]: the `plan-and-fly` pipeline and its resume.
//! - [`record`]: recordings of plans and flown runs (MCAP for Foxglove, Rerun `.rrd`).
//! - [`report`]: what `uavsim check` prints.
//! - [`channel`]: the simulator's LoS/NLoS and fading channel, `beta0` calibration.
//! - [`fly`]: flying a design slot by slot at a true eavesdropper.
//! - [`montecarlo`]: Monte Carlo over eavesdroppers and channel draws, and its summary.
//! - [`io`]: atomic file output, temporary files on interruption.
//! - [`sweep`]: parameter sweeps (grid, shards, journal and resume, merge).
//! - [`chart`]: charts (line charts in panels, maps, bars) as SVG, PNG and CSV.
//! - [`figures`]: a mission's figure set, its measurements and docs/results.md.

pub mod audit;
pub mod channel;
pub mod chart;
pub mod design;
pub mod error;
pub mod figures;
pub mod flight;
pub mod fly;
pub mod io;
pub mod link;
pub mod mission;
pub mod montecarlo;
pub mod plan;
pub mod plan_and_fly;
pub mod record;
pub mod report;
pub mod sweep;

pub use design::Design;
pub use error::InputError;
pub use link::{LinkModel, Scheme};
pub use mission::Mission;
