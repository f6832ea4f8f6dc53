//! Grouped bar charts: one group per category (e.g. a scheme, in its colour), one bar per
//! series within a group, told apart by fill (solid, light, outline) so they survive greyscale,
//! with optional 95% error bars and each value printed above its bar.
//!
//! The CSV ([`BarChart::table`]) has one row per bar: group, series, value, low, high.

use super::draw::{
    draw_error_bar, draw_legend, draw_title, drawing_error, house_mesh, shape_style, LegendEntry,
    Swatch,
};
use super::line::{finite_range, tick_decimals, TITLE_PX};
use super::output::{cell, Figure, Table};
use super::style::{AXIS_FONT_PX, FONT_FAMILY, GREY, INK, LEGEND_FONT_PX};
use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

const SIZE_PX: (u32, u32) = (1000, 560);
const LEGEND_PX: u32 = 300;

/// How a series' bars are filled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BarFill {
    Solid,
    /// The group colour at 40% opacity.
    Light,
    /// An outline only.
    Outline,
}

/// One bar per group; `None` where a group has no value.
#[derive(Debug, Clone, PartialEq)]
pub struct BarSeries {
    pub label: String,
    pub fill: BarFill,
    pub values: Vec<Option<f64>>,
    /// (low, high) per group, or empty.
    pub intervals: Vec<Option<(f64, f64)>>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct BarChart {
    pub title: String,
    pub y_label: String,
    /// Group names and colours.
    pub groups: Vec<(String, RGBColor)>,
    pub series: Vec<BarSeries>,
    /// Digits after the point in the value printed above a bar.
    pub value_decimals: usize,
    /// CSV column names: group, value, low, high (with units).
    pub columns: [String; 4],
    pub notes: Vec<String>,
}

impl BarChart {
    fn y_top(&self) -> f64 {
        let vals = self.series.iter().flat_map(|s| {
            s.values
                .iter()
                .flatten()
                .copied()
                .chain(s.intervals.iter().flatten().map(|i| i.1))
        });
        let hi = finite_range(vals).map(|r| r.1).unwrap_or(1.0).max(0.0);
        if hi > 0.0 {
            1.15 * hi
        } else {
            1.0
        }
    }

    fn bar_style(&self, fill: BarFill, colour: RGBColor) -> ShapeStyle {
        match fill {
            BarFill::Solid => shape_style(colour, 1.0, 1, true),
            BarFill::Light => shape_style(colour, 0.4, 1, true),
            BarFill::Outline => shape_style(colour, 1.0, 2, false),
        }
    }
}

impl Figure for BarChart {
    fn size(&self) -> (u32, u32) {
        SIZE_PX
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let body = draw_title(root, &self.title, TITLE_PX)?;
        let (w, _) = root.dim_in_pixel();
        let (plot, legend) = body.split_horizontally(w - LEGEND_PX);
        let g = self.groups.len().max(1) as f64;
        let top = self.y_top();
        let mut chart = ChartBuilder::on(&plot)
            .margin_top(8)
            .margin_right(14)
            .margin_left(6)
            .x_label_area_size(40)
            .y_label_area_size(84)
            .build_cartesian_2d(-0.5..g - 0.5, 0.0..top)
            .map_err(drawing_error)?;
        let dec = tick_decimals(top);
        let fmt = move |v: &f64| format!("{v:.dec$}");
        let mut mesh = chart.configure_mesh();
        mesh.disable_x_mesh()
            .x_label_formatter(&|_| String::new())
            .y_desc(self.y_label.as_str())
            .y_label_formatter(&fmt);
        house_mesh(&mut mesh);
        mesh.draw().map_err(drawing_error)?;
        let n = self.series.len().max(1) as f64;
        let width = 0.8 / n;
        let area = chart.plotting_area();
        for (k, (name, colour)) in self.groups.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(k as f64, 0.0));
            root.draw(&Text::new(
                name.clone(),
                (px, py + 12),
                TextStyle::from((FONT_FAMILY, AXIS_FONT_PX).into_font())
                    .pos(Pos::new(HPos::Center, VPos::Top)),
            ))
            .map_err(drawing_error)?;
            for (j, s) in self.series.iter().enumerate() {
                let Some(v) = s.values.get(k).copied().flatten() else {
                    continue;
                };
                let x0 = k as f64 - 0.4 + j as f64 * width;
                let (a, b) = (x0 + 0.08 * width, x0 + 0.92 * width);
                area.draw(&Rectangle::new(
                    [(a, 0.0), (b, v)],
                    self.bar_style(s.fill, *colour),
                ))
                .map_err(drawing_error)?;
                let d = self.value_decimals;
                let mut label_y = v;
                // The value, and above a bar with an interval its half-width on a line of its
                // own (so the labels of neighbouring bars do not run into each other).
                let mut lines = vec![format!("{v:.d$}")];
                if let Some((lo, hi)) = s.intervals.get(k).copied().flatten() {
                    draw_error_bar(area, 0.5 * (a + b), (lo, hi), INK)?;
                    label_y = hi;
                    let half = 0.5 * (hi - lo);
                    lines.insert(0, format!("± {half:.*}", half_width_decimals(half, d)));
                }
                let style = TextStyle::from((FONT_FAMILY, LEGEND_FONT_PX).into_font())
                    .color(&GREY)
                    .pos(Pos::new(HPos::Center, VPos::Bottom));
                for (i, line) in lines.iter().rev().enumerate() {
                    let dy = -4 - (i as i32) * (LEGEND_FONT_PX as i32 + 2);
                    area.draw(
                        &(EmptyElement::at((0.5 * (a + b), label_y))
                            + Text::new(line.clone(), (0, dy), style.clone())),
                    )
                    .map_err(drawing_error)?;
                }
            }
        }
        let entries: Vec<LegendEntry> = self
            .series
            .iter()
            .map(|s| LegendEntry {
                label: s.label.clone(),
                swatch: match s.fill {
                    BarFill::Solid => Swatch::Fill(GREY, 1.0),
                    BarFill::Light => Swatch::Fill(GREY, 0.4),
                    BarFill::Outline => Swatch::Line(super::style::Stroke::line(GREY, 2)),
                },
            })
            .collect();
        draw_legend(&legend.margin(8, 0, 0, 0), &entries, &self.notes)
    }

    fn table(&self) -> Table {
        let [g, v, lo, hi] = &self.columns;
        let mut t = Table::new(&[g, "series", v, lo, hi]);
        for s in &self.series {
            for (k, (name, _)) in self.groups.iter().enumerate() {
                let Some(value) = s.values.get(k).copied().flatten() else {
                    continue;
                };
                let (l, h) = s
                    .intervals
                    .get(k)
                    .copied()
                    .flatten()
                    .unwrap_or((f64::NAN, f64::NAN));
                t.rows.push(vec![
                    name.clone(),
                    s.label.clone(),
                    cell(value),
                    cell(l),
                    cell(h),
                ]);
            }
        }
        t
    }
}

/// Most decimals a half-width label shows.
const MAX_HALF_WIDTH_DECIMALS: usize = 4;

/// Decimals that show a half-width `half` to about two significant digits, at least
/// `decimals` (the value's) and at most [`MAX_HALF_WIDTH_DECIMALS`]: a narrow interval is not
/// printed as "± 0.00".
fn half_width_decimals(half: f64, decimals: usize) -> usize {
    if !(half > 0.0 && half.is_finite()) {
        return decimals;
    }
    let needed = (1.0 - half.log10().floor()).max(0.0) as usize;
    needed.clamp(decimals, MAX_HALF_WIDTH_DECIMALS.max(decimals))
}

#[cfg(test)]
mod tests {
    use super::half_width_decimals;

    #[test]
    fn narrow_half_widths_keep_two_significant_digits() {
        assert_eq!(
            format!("{:.*}", half_width_decimals(0.0042, 2), 0.0042),
            "0.0042"
        );
        assert_eq!(
            format!("{:.*}", half_width_decimals(0.013, 2), 0.013),
            "0.013"
        );
        assert_eq!(
            half_width_decimals(0.5, 2),
            2,
            "never fewer than the value's"
        );
        assert_eq!(half_width_decimals(1e-9, 2), 4, "capped");
        assert_eq!(half_width_decimals(0.0, 2), 2);
    }
}
