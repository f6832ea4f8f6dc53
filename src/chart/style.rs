//! Fonts, colours and strokes shared by every chart.
//!
//! - The font: DejaVu Sans, embedded (assets/fonts/), registered as "sans-serif", so no system
//!   font is needed.
//! - Colours: the Okabe-Ito colour-blind-safe palette. The three schemes keep fixed colours
//!   everywhere (FUJ blue, GJT vermillion, WoJ bluish green); the roles on a map (S, J, D, E)
//!   have their own colours, distinct from the schemes'.
//! - A [`Stroke`] is a colour, a width, a dash pattern and a marker: two curves never differ by
//!   colour alone, so they survive greyscale printing.

use crate::link::Scheme;
use plotters::style::{register_font, FontStyle, RGBColor};
use std::sync::Once;

/// DejaVu Sans (Bitstream Vera licence, assets/fonts/DejaVuSans-LICENSE.txt).
const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
/// The font family every text uses.
pub(crate) const FONT_FAMILY: &str = "sans-serif";
/// Font sizes (pixels).
pub(crate) const TITLE_FONT_PX: u32 = 22;
pub(crate) const PANEL_TITLE_FONT_PX: u32 = 17;
pub(crate) const AXIS_FONT_PX: u32 = 17;
pub(crate) const TICK_FONT_PX: u32 = 15;
pub(crate) const LEGEND_FONT_PX: u32 = 14;
pub(crate) const NOTE_FONT_PX: u32 = 13;

static FONT_INIT: Once = Once::new();

/// Register the embedded font as "sans-serif" (idempotent).
pub(crate) fn register_fonts() {
    FONT_INIT.call_once(|| {
        register_font(FONT_FAMILY, FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans font is a valid TTF"));
    });
}

/// Okabe-Ito blue: FUJ.
pub(crate) const BLUE: RGBColor = RGBColor(0, 114, 178);
/// Okabe-Ito vermillion: GJT.
pub(crate) const VERMILLION: RGBColor = RGBColor(213, 94, 0);
/// Okabe-Ito bluish green: WoJ.
pub(crate) const GREEN: RGBColor = RGBColor(0, 158, 115);
/// Okabe-Ito orange: the jammer J on maps.
pub(crate) const ORANGE: RGBColor = RGBColor(230, 159, 0);
/// Okabe-Ito sky blue: the destination D on maps.
pub(crate) const SKY_BLUE: RGBColor = RGBColor(86, 180, 233);
/// Okabe-Ito reddish purple: the eavesdropper E (estimate and disc).
pub(crate) const PURPLE: RGBColor = RGBColor(204, 121, 167);
/// Black: the source S on maps, second curves (P_J) in a scheme's panel.
pub(crate) const INK: RGBColor = RGBColor(0, 0, 0);
/// Greys: references, samples, the flying zone, the grid.
pub(crate) const GREY: RGBColor = RGBColor(110, 110, 110);
pub(crate) const LIGHT_GREY: RGBColor = RGBColor(170, 170, 170);
pub(crate) const GRID_GREY: RGBColor = RGBColor(232, 232, 232);
pub(crate) const BOLD_GRID_GREY: RGBColor = RGBColor(215, 215, 215);

/// The fixed colour of a scheme.
pub(crate) fn scheme_colour(scheme: Scheme) -> RGBColor {
    match scheme {
        Scheme::Fuj => BLUE,
        Scheme::Gjt => VERMILLION,
        Scheme::Woj => GREEN,
    }
}

/// A line's dash pattern.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Dash {
    Solid,
    /// Long dashes (10 px on, 6 px off).
    Dashed,
    /// Short dashes (3 px on, 4 px off).
    Dotted,
}

/// A marker shape drawn at points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Marker {
    None,
    Circle,
    Square,
    Triangle,
    Cross,
    Diamond,
    /// A hollow circle.
    Ring,
}

/// How a curve or route is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Stroke {
    pub(crate) colour: RGBColor,
    /// Line width (px); 0 draws no line (markers only).
    pub(crate) width: u32,
    pub(crate) dash: Dash,
    pub(crate) marker: Marker,
    /// A marker at every `marker_every`-th point (0: none), counted from the first.
    pub(crate) marker_every: usize,
    /// Opacity of line and markers, 0 to 1.
    pub(crate) opacity: f64,
}

impl Stroke {
    /// A solid line of `colour` and `width`, no markers, opaque.
    pub(crate) const fn line(colour: RGBColor, width: u32) -> Stroke {
        Stroke {
            colour,
            width,
            dash: Dash::Solid,
            marker: Marker::None,
            marker_every: 0,
            opacity: 1.0,
        }
    }

    pub(crate) const fn dashed(self, dash: Dash) -> Stroke {
        Stroke { dash, ..self }
    }

    /// A marker every `every` points.
    pub(crate) const fn marked(self, marker: Marker, every: usize) -> Stroke {
        Stroke {
            marker,
            marker_every: every,
            ..self
        }
    }

    pub(crate) const fn faded(self, opacity: f64) -> Stroke {
        Stroke { opacity, ..self }
    }
}

/// Marker size (px, half-width) for a line of `width`.
pub(crate) fn marker_size(width: u32) -> u32 {
    3 + width
}
