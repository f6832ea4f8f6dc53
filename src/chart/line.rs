//! Line charts: one or more panels stacked over a shared x quantity, each with its own y range
//! (so schemes that differ by 10x each show their effect), curves with optional 95% bands or
//! error bars, and the legend in a column right of each panel (never over the data).
//!
//! Curves that coincide stay visible: each curve has its own dash and marker, and a panel whose
//! curves coincide says so in a note under its legend (found by [`coinciding`]).
//!
//! The CSV ([`LineChart::table`]) has one row per plotted point: `panel` (when there are
//! several), `series` (the legend label), the optional index column (the slot), x, y and the
//! band's low and high.

use super::draw::{
    draw_error_bar, draw_legend, draw_stroke, draw_title, drawing_error, house_mesh, legend_width,
    shape_style, LegendEntry, Swatch,
};
use super::output::{cell, Figure, Table};
use super::style::{Stroke, FONT_FAMILY, PANEL_TITLE_FONT_PX};
use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Width of the plot column (px) and the bounds of the legend column's (fitted to its labels).
pub const PLOT_WIDTH_PX: u32 = 720;
pub const LEGEND_PX: (u32, u32) = (240, 420);
/// Height of the figure title band and of the x-axis description below the last panel.
pub const TITLE_PX: u32 = 44;
const X_DESC_PX: u32 = 30;
/// Opacity of a 95% band.
pub const BAND_OPACITY: f64 = 0.22;
/// Relative tolerance under which two curves count as coinciding.
pub const COINCIDE_RELATIVE: f64 = 1e-6;

/// How a curve's interval is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BandStyle {
    /// A translucent band between low and high.
    Band,
    /// Vertical error bars with caps.
    ErrorBars,
}

/// One curve of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend label (and the CSV's `series`).
    pub label: String,
    pub stroke: Stroke,
    /// (x, y) in drawing order.
    pub points: Vec<(f64, f64)>,
    /// (low, high) per point (same length as `points`), or empty.
    pub band: Vec<(f64, f64)>,
    pub band_style: BandStyle,
    /// Legend label of the band, when there is one.
    pub band_label: String,
}

impl Curve {
    /// A curve without a band.
    pub fn new(label: impl Into<String>, stroke: Stroke, points: Vec<(f64, f64)>) -> Curve {
        Curve {
            label: label.into(),
            stroke,
            points,
            band: Vec::new(),
            band_style: BandStyle::Band,
            band_label: String::new(),
        }
    }

    /// With a (low, high) interval per point.
    pub fn with_band(
        mut self,
        band: Vec<(f64, f64)>,
        style: BandStyle,
        label: impl Into<String>,
    ) -> Curve {
        assert_eq!(band.len(), self.points.len(), "one interval per point");
        self.band = band;
        self.band_style = style;
        self.band_label = label.into();
        self
    }
}

/// How a panel's y range is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum YRange {
    /// The data's range, padded.
    Auto,
    /// From zero (for non-negative data) to the padded maximum.
    FromZero,
    /// Exactly this range.
    Fixed(f64, f64),
}

/// One panel: a y axis and its curves.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// The panel's name in the CSV's `panel` column (e.g. the scheme).
    pub key: String,
    /// Drawn above the panel (empty: none).
    pub title: String,
    /// The y-axis description, with units.
    pub y_label: String,
    pub curves: Vec<Curve>,
    pub y_range: YRange,
    /// Shown under the legend (in addition to the coinciding-curves note).
    pub notes: Vec<String>,
}

impl Panel {
    pub fn new(key: impl Into<String>, y_label: impl Into<String>, curves: Vec<Curve>) -> Panel {
        let key = key.into();
        Panel {
            title: key.clone(),
            key,
            y_label: y_label.into(),
            curves,
            y_range: YRange::Auto,
            notes: Vec::new(),
        }
    }
}

/// The CSV's column names (with units).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Columns {
    /// The index of a point within its series (e.g. `slot`), or none.
    pub index: Option<String>,
    pub x: String,
    pub y: String,
    /// Names of the band's low and high columns.
    pub band: Option<(String, String)>,
}

impl Columns {
    pub fn new(x: &str, y: &str) -> Columns {
        Columns {
            index: None,
            x: x.into(),
            y: y.into(),
            band: None,
        }
    }

    pub fn indexed(mut self, index: &str) -> Columns {
        self.index = Some(index.into());
        self
    }

    pub fn with_band(mut self, low: &str, high: &str) -> Columns {
        self.band = Some((low.into(), high.into()));
        self
    }
}

/// A chart of stacked panels over one x axis.
#[derive(Debug, Clone, PartialEq)]
pub struct LineChart {
    pub title: String,
    /// The x-axis description, with units.
    pub x_label: String,
    pub panels: Vec<Panel>,
    pub columns: Columns,
    /// Whole-number x ticks (iterations, steps).
    pub integer_x: bool,
    /// One x range for every panel (else each panel has its own).
    pub shared_x: bool,
}

/// Pairs of curve labels whose points are the same within [`COINCIDE_RELATIVE`].
pub fn coinciding(curves: &[Curve]) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (i, a) in curves.iter().enumerate() {
        for b in &curves[i + 1..] {
            if a.points.len() != b.points.len() || a.points.is_empty() {
                continue;
            }
            let scale = a
                .points
                .iter()
                .chain(&b.points)
                .fold(1e-12_f64, |m, p| m.max(p.1.abs()));
            let same = a
                .points
                .iter()
                .zip(&b.points)
                .all(|(p, q)| p.0 == q.0 && (p.1 - q.1).abs() <= COINCIDE_RELATIVE * scale);
            if same {
                out.push((a.label.clone(), b.label.clone()));
            }
        }
    }
    out
}

/// For each panel, the key of an earlier panel whose curves are the same (same labels, points
/// within [`COINCIDE_RELATIVE`]), if any.
pub fn same_as_earlier(panels: &[Panel]) -> Vec<Option<String>> {
    let same = |a: &Panel, b: &Panel| {
        a.curves.len() == b.curves.len()
            && a.curves.iter().zip(&b.curves).all(|(c, d)| {
                let pair = [
                    c.clone(),
                    Curve {
                        label: c.label.clone(),
                        ..d.clone()
                    },
                ];
                c.label == d.label && !coinciding(&pair).is_empty()
            })
    };
    panels
        .iter()
        .enumerate()
        .map(|(i, p)| {
            panels[..i]
                .iter()
                .find(|q| same(q, p))
                .map(|q| q.key.clone())
        })
        .collect()
}

/// The (min, max) of the finite values, or `None`.
pub fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// `(lo, hi)` widened by `fraction` of its span on each side; a flat range is widened by 5% of
/// its value (or 0.5 at zero) so that a constant curve is drawn as a flat line.
pub fn padded((lo, hi): (f64, f64), fraction: f64) -> (f64, f64) {
    let span = hi - lo;
    if span <= 1e-9 * (1.0 + lo.abs().max(hi.abs())) {
        let w = if lo.abs() > 0.0 { 0.05 * lo.abs() } else { 0.5 };
        return (lo - w, hi + w);
    }
    (lo - fraction * span, hi + fraction * span)
}

/// Decimals that tell ticks about an eighth of `span` apart.
pub fn tick_decimals(span: f64) -> usize {
    if !(span.is_finite() && span > 0.0) {
        return 1;
    }
    (-(span / 8.0).log10().floor()).clamp(0.0, 8.0) as usize
}

impl Panel {
    fn x_values(&self) -> impl Iterator<Item = f64> + '_ {
        self.curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.0))
    }

    fn y_range(&self) -> (f64, f64) {
        let ys = self.curves.iter().flat_map(|c| {
            c.points
                .iter()
                .map(|p| p.1)
                .chain(c.band.iter().flat_map(|b| [b.0, b.1]))
        });
        let data = finite_range(ys).unwrap_or((0.0, 1.0));
        match self.y_range {
            YRange::Fixed(lo, hi) => (lo, hi),
            YRange::Auto => padded(data, 0.06),
            YRange::FromZero if data.0 >= 0.0 => (0.0, padded((0.0, data.1), 0.06).1),
            YRange::FromZero => padded(data, 0.06),
        }
    }

    fn legend(&self) -> (Vec<LegendEntry>, Vec<String>) {
        let mut entries = Vec::new();
        for c in &self.curves {
            entries.push(LegendEntry {
                label: c.label.clone(),
                swatch: Swatch::Line(c.stroke),
            });
            if !c.band.is_empty() && !c.band_label.is_empty() {
                entries.push(LegendEntry {
                    label: c.band_label.clone(),
                    swatch: Swatch::Fill(c.stroke.colour, BAND_OPACITY * 1.5),
                });
            }
        }
        let mut notes = self.notes.clone();
        for (a, b) in coinciding(&self.curves) {
            notes.push(format!(
                "\"{a}\" and \"{b}\" coincide (the latter drawn on top)."
            ));
        }
        (entries, notes)
    }
}

impl LineChart {
    /// Height of each panel (px).
    fn panel_px(&self) -> u32 {
        match self.panels.len() {
            0 | 1 => 430,
            2 => 300,
            _ => 250,
        }
    }

    fn x_range<'a>(&self, panels: impl IntoIterator<Item = &'a Panel>) -> (f64, f64) {
        let data =
            finite_range(panels.into_iter().flat_map(|p| p.x_values())).unwrap_or((0.0, 1.0));
        if self.integer_x {
            padded(data, 0.03)
        } else {
            padded(data, 0.02)
        }
    }

    /// The legend column's width: the widest panel legend's.
    fn legend_px(&self) -> u32 {
        self.panels
            .iter()
            .map(|p| legend_width(&p.legend().0, LEGEND_PX))
            .max()
            .unwrap_or(LEGEND_PX.0)
    }

    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        panel: &Panel,
        x_range: (f64, f64),
        last: bool,
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (plot, legend) = area.split_horizontally(PLOT_WIDTH_PX);
        let plot = if panel.title.is_empty() {
            plot
        } else {
            plot.titled(&panel.title, (FONT_FAMILY, PANEL_TITLE_FONT_PX))
                .map_err(drawing_error)?
        };
        let (y0, y1) = panel.y_range();
        let mut chart = ChartBuilder::on(&plot)
            .margin_top(4)
            .margin_right(14)
            .margin_left(6)
            .x_label_area_size(if last { 52 } else { 30 })
            .y_label_area_size(84)
            .build_cartesian_2d(x_range.0..x_range.1, y0..y1)
            .map_err(drawing_error)?;
        let x_dec = if self.integer_x {
            0
        } else {
            tick_decimals(x_range.1 - x_range.0)
        };
        let y_dec = tick_decimals(y1 - y0);
        let x_fmt = move |v: &f64| format!("{v:.x_dec$}");
        let y_fmt = move |v: &f64| format!("{v:.y_dec$}");
        let x_ticks = if self.integer_x {
            ((x_range.1 - x_range.0).round() as usize + 1).clamp(2, 11)
        } else {
            10
        };
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(if last { self.x_label.as_str() } else { "" })
            .y_desc(panel.y_label.as_str())
            .x_labels(x_ticks)
            .y_labels(6)
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt);
        house_mesh(&mut mesh);
        mesh.draw().map_err(drawing_error)?;
        let area = chart.plotting_area();
        for c in panel.curves.iter().filter(|c| !c.band.is_empty()) {
            draw_band(area, c)?;
        }
        for c in &panel.curves {
            draw_stroke(area, &c.points, &c.stroke)?;
        }
        let (entries, notes) = panel.legend();
        draw_legend(&legend.margin(6, 0, 0, 0), &entries, &notes)
    }
}

fn draw_band<DB: DrawingBackend>(
    area: &DrawingArea<
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    c: &Curve,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    match c.band_style {
        BandStyle::Band => {
            let mut outline: Vec<(f64, f64)> = c
                .points
                .iter()
                .zip(&c.band)
                .map(|(p, b)| (p.0, b.0))
                .collect();
            outline.extend(c.points.iter().zip(&c.band).rev().map(|(p, b)| (p.0, b.1)));
            area.draw(&Polygon::new(
                outline,
                shape_style(c.stroke.colour, BAND_OPACITY, 1, true),
            ))
            .map_err(drawing_error)
        }
        BandStyle::ErrorBars => {
            for (p, b) in c.points.iter().zip(&c.band) {
                draw_error_bar(area, p.0, *b, c.stroke.colour)?;
            }
            Ok(())
        }
    }
}

impl Figure for LineChart {
    fn size(&self) -> (u32, u32) {
        let n = self.panels.len().max(1) as u32;
        (
            PLOT_WIDTH_PX + self.legend_px(),
            TITLE_PX + n * self.panel_px() + X_DESC_PX,
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let mut rest = draw_title(root, &self.title, TITLE_PX)?;
        let shared = self.x_range(&self.panels);
        let twins = same_as_earlier(&self.panels);
        for (i, panel) in self.panels.iter().enumerate() {
            let mut panel = panel.clone();
            if let Some(key) = &twins[i] {
                panel
                    .notes
                    .push(format!("The same values as the {key} panel."));
            }
            let panel = &panel;
            let x_range = if self.shared_x {
                shared
            } else {
                self.x_range([panel])
            };
            let last = i + 1 == self.panels.len();
            let h = self.panel_px() + if last { X_DESC_PX } else { 0 };
            let (area, below) = rest.split_vertically(h);
            self.draw_panel(&area, panel, x_range, last)?;
            rest = below;
        }
        Ok(())
    }

    fn table(&self) -> Table {
        let c = &self.columns;
        let many = self.panels.len() > 1;
        let mut header: Vec<&str> = Vec::new();
        if many {
            header.push("panel");
        }
        header.push("series");
        if let Some(i) = &c.index {
            header.push(i);
        }
        header.extend([c.x.as_str(), c.y.as_str()]);
        if let Some((lo, hi)) = &c.band {
            header.extend([lo.as_str(), hi.as_str()]);
        }
        let mut table = Table::new(&header);
        for p in &self.panels {
            for curve in &p.curves {
                for (i, &(x, y)) in curve.points.iter().enumerate() {
                    let mut row = Vec::new();
                    if many {
                        row.push(p.key.clone());
                    }
                    row.push(curve.label.clone());
                    if c.index.is_some() {
                        row.push(i.to_string());
                    }
                    row.extend([cell(x), cell(y)]);
                    if c.band.is_some() {
                        let b = curve.band.get(i).copied().unwrap_or((f64::NAN, f64::NAN));
                        row.extend([cell(b.0), cell(b.1)]);
                    }
                    table.rows.push(row);
                }
            }
        }
        table
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chart::style::{BLUE, VERMILLION};

    fn curve(label: &str, ys: &[f64]) -> Curve {
        Curve::new(
            label,
            Stroke::line(BLUE, 2),
            ys.iter().enumerate().map(|(i, &y)| (i as f64, y)).collect(),
        )
    }

    #[test]
    fn coinciding_curves_are_found_and_distinct_ones_not() {
        let a = curve("a", &[1.0, 2.0, 3.0]);
        let b = curve("b", &[1.0, 2.0 + 1e-9, 3.0]);
        let c = curve("c", &[1.0, 2.1, 3.0]);
        assert_eq!(
            coinciding(&[a, b, c]),
            vec![("a".to_string(), "b".to_string())]
        );
    }

    #[test]
    fn ranges_and_decimals() {
        assert_eq!(padded((1.0, 1.0), 0.1), (0.95, 1.05));
        assert_eq!(padded((0.0, 0.0), 0.1), (-0.5, 0.5));
        assert_eq!(padded((0.0, 10.0), 0.1), (-1.0, 11.0));
        assert_eq!(tick_decimals(10.0), 0);
        assert_eq!(tick_decimals(1.0), 1);
        assert_eq!(tick_decimals(0.0025), 4);
    }

    #[test]
    fn table_has_a_row_per_point_with_panel_and_band() {
        let mut p1 = Panel::new("FUJ", "y (u)", vec![curve("a", &[1.0, 2.0])]);
        p1.curves[0] =
            p1.curves[0]
                .clone()
                .with_band(vec![(0.5, 1.5), (1.5, 2.5)], BandStyle::Band, "CI");
        let p2 = Panel::new(
            "GJT",
            "y (u)",
            vec![Curve::new(
                "b",
                Stroke::line(VERMILLION, 2),
                vec![(0.0, 0.25)],
            )],
        );
        let chart = LineChart {
            title: "t".into(),
            x_label: "x (u)".into(),
            panels: vec![p1, p2],
            columns: Columns::new("x_u", "y_u")
                .indexed("slot")
                .with_band("lo_u", "hi_u"),
            integer_x: false,
            shared_x: true,
        };
        let t = chart.table();
        assert_eq!(
            t.header,
            ["panel", "series", "slot", "x_u", "y_u", "lo_u", "hi_u"]
        );
        assert_eq!(t.rows.len(), 3);
        assert_eq!(t.rows[1], ["FUJ", "a", "1", "1", "2", "1.5", "2.5"]);
        assert_eq!(t.rows[2], ["GJT", "b", "0", "0", "0.25", "", ""]);
    }
}
