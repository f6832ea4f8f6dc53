//! Figures: SVG and PNG charts drawn with `plotters`.
//!
//! - [`plot`]: the shared helpers (embedded font, scheme colours, line charts with intervals).
//!
//! The sweep plots (ASR and average harvested power against a swept parameter) are drawn by
//! [`crate::sweep`] with these helpers.

pub mod plot;
