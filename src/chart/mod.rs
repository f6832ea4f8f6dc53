//! Charts drawn with `plotters`, written as SVG, PNG and CSV: the drawing layer under
//! `figures` (a mission's figure set) and `sweep::plots` (a sweep's plots).
//! It knows numbers, labels and styles only; it imports no planner, simulator, sweep or figure
//! code (the scheme colours are the one place it names a [`crate::link::Scheme`]).
//!
//! - [`style`]: the embedded font, the colour-blind-safe palette, strokes (colour, width, dash,
//!   marker), so no two curves differ by colour alone.
//! - [`draw`]: paths, markers, texts and the legend column.
//! - [`line`]: stacked panels over one x axis, curves with 95% bands or error bars, notes for
//!   coinciding curves.
//! - [`map`]: top views with equal scales, routes with arrows, start/end markers and hovers.
//! - [`bar`]: grouped bars with error bars.
//! - [`output`]: the [`Figure`] trait and [`write_figure`] (SVG, PNG and the CSV of exactly the
//!   plotted data, with units in the column names).
//!
//! Adding a figure: build a [`LineChart`], [`MapChart`] or [`BarChart`] from the numbers and
//! call [`write_figure`]; its CSV comes with it.

pub(crate) mod bar;
pub(crate) mod draw;
pub(crate) mod line;
pub(crate) mod map;
pub mod output;
pub(crate) mod style;

pub(crate) use bar::{BarChart, BarFill, BarSeries};
pub(crate) use line::{BandStyle, Columns, Curve, LineChart, Panel, YRange};
pub(crate) use map::{hover_stretches, MapChart, MapItem};
pub(crate) use output::{write_figure, Figure};
pub(crate) use style::{scheme_colour, Dash, Marker, Stroke};
