//! Figures: SVG and PNG charts drawn with `plotters`.
//!
//! - [`plot`]: the shared helpers (embedded font, scheme colours, line charts with intervals,
//!   top-view maps, the SVG + PNG writer).
//! - [`set`]: the figure set of a mission (`uavsim figures`) and the measurements behind
//!   docs/results.md.
//!
//! The sweep plots (ASR and average harvested power against a swept parameter) are drawn by
//! [`crate::sweep`] with these helpers.

pub mod plot;
pub mod set;
