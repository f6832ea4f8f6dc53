//! The simulator: fly a planned design slot by slot under the stochastic channel
//! (docs/model.md, section 7).
//!
//! - [`flight`]: one design prepared for flights ([`flight::Flight`]), one flown slot and run
//!   ([`flight::FlownSlot`], [`flight::FlownRun`]), the per-run random streams.
//! - [`feedback`]: flying with channel feedback from D (`--rates feedback`): the per-slot rule,
//!   the eavesdropper margins and the exact predictions.
//! - [`montecarlo`]: many runs over true eavesdroppers and channel draws, and their summary.
//!
//! The channel itself (LoS/NLoS, fading, `beta0`) is [`crate::channel`]; every rate and
//! harvested power comes from [`crate::link`].

pub mod feedback;
pub mod flight;
pub mod montecarlo;
