//! Top views (x-y plane) with equal scales on both axes and no wasted range: the plot area's
//! pixel aspect follows the data's, and the legend sits in a column to the right.
//!
//! Items are drawn in the order given (put samples first and markers last, so that markers are
//! never buried). A route has direction arrows every `arrows_every` slots, a start marker (a
//! circle) and an end marker (a square), and its hover stretches ringed and labelled with their
//! length ([`hover_stretches`] finds them).
//!
//! The CSV ([`MapChart::table`]) has one row per plotted point: `item` (the legend label),
//! `kind`, `slot` (routes and hovers), x, y and `radius` (circles).

use super::draw::{
    draw_legend, draw_marker, draw_stroke, draw_title, drawing_error, house_mesh, legend_width,
    shape_style, LegendEntry, Swatch,
};
use super::line::{finite_range, padded, tick_decimals, TITLE_PX};
use super::output::{cell, Figure, Table};
use super::style::{Marker, Stroke, FONT_FAMILY, INK, LEGEND_FONT_PX};
use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Width of the plot's data area (px) and of the legend column.
const INNER_WIDTH_PX: u32 = 600;
const LEGEND_PX: (u32, u32) = (240, 420);
/// Bounds of the data area's height (px): a range outside them is widened, not squeezed.
const INNER_HEIGHT_PX: (u32, u32) = (320, 760);
/// Label areas and margins around the data area (px).
const Y_LABELS_PX: u32 = 72;
const X_LABELS_PX: u32 = 52;
const MARGIN_PX: (u32, u32, u32) = (8, 6, 16); // top, left, right
/// Size of start and end markers and of hover rings (px).
const END_MARKER_PX: u32 = 7;
const HOVER_RING_PX: u32 = 11;
/// Half-length of a direction arrow head (px).
const ARROW_PX: f64 = 7.0;

/// A stretch of consecutive slots in which a route moves less than a threshold per slot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hover {
    pub first_slot: usize,
    pub last_slot: usize,
    /// The mean position over the stretch.
    pub at: (f64, f64),
}

/// The hover stretches of `points`: maximal runs of at least `min_slots` slots in which each
/// move to the next slot is shorter than `max_move`.
pub fn hover_stretches(points: &[(f64, f64)], max_move: f64, min_slots: usize) -> Vec<Hover> {
    let still = |i: usize| {
        i + 1 < points.len()
            && (points[i + 1].0 - points[i].0).hypot(points[i + 1].1 - points[i].1) < max_move
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < points.len() {
        if !still(i) {
            i += 1;
            continue;
        }
        let first = i;
        while still(i) {
            i += 1;
        }
        // Slots first..=i are joined by short moves.
        if i - first + 1 >= min_slots {
            let n = (i - first + 1) as f64;
            let (sx, sy) = points[first..=i]
                .iter()
                .fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
            out.push(Hover {
                first_slot: first,
                last_slot: i,
                at: (sx / n, sy / n),
            });
        }
        i += 1;
    }
    out
}

/// One element of a map (positions in the map's length unit).
#[derive(Debug, Clone, PartialEq)]
pub enum MapItem {
    /// A route, one point per slot.
    Route {
        label: String,
        stroke: Stroke,
        points: Vec<(f64, f64)>,
        /// A direction arrow every this many slots (0: none).
        arrows_every: usize,
        /// Draw the start (circle) and end (square) markers.
        ends: bool,
        hovers: Vec<Hover>,
    },
    /// A named ground point.
    Point {
        label: String,
        marker: Marker,
        size: u32,
        colour: RGBColor,
        at: (f64, f64),
    },
    /// A circle outline.
    Circle {
        label: String,
        stroke: Stroke,
        centre: (f64, f64),
        radius: f64,
    },
    /// Small translucent markers (sampled positions).
    Scatter {
        label: String,
        marker: Marker,
        size: u32,
        colour: RGBColor,
        opacity: f64,
        points: Vec<(f64, f64)>,
    },
}

/// A top view.
#[derive(Debug, Clone, PartialEq)]
pub struct MapChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub items: Vec<MapItem>,
    /// CSV column names of x, y and radius, with units.
    pub columns: [String; 3],
    /// Shown under the legend.
    pub notes: Vec<String>,
}

fn circle_points(centre: (f64, f64), radius: f64) -> Vec<(f64, f64)> {
    (0..=180)
        .map(|k| {
            let a = k as f64 / 180.0 * std::f64::consts::TAU;
            (centre.0 + radius * a.cos(), centre.1 + radius * a.sin())
        })
        .collect()
}

impl MapItem {
    fn extent(&self) -> Vec<(f64, f64)> {
        match self {
            MapItem::Route { points, .. } | MapItem::Scatter { points, .. } => points.clone(),
            MapItem::Point { at, .. } => vec![*at],
            MapItem::Circle { centre, radius, .. } => vec![
                (centre.0 - radius, centre.1 - radius),
                (centre.0 + radius, centre.1 + radius),
            ],
        }
    }
}

/// Data ranges and the data area's pixel size, with equal scales.
type Layout = (((f64, f64), (f64, f64)), (u32, u32));

impl MapChart {
    fn layout(&self) -> Layout {
        let pts: Vec<(f64, f64)> = self.items.iter().flat_map(|i| i.extent()).collect();
        let xr = padded(
            finite_range(pts.iter().map(|p| p.0)).unwrap_or((0.0, 1.0)),
            0.04,
        );
        let yr = padded(
            finite_range(pts.iter().map(|p| p.1)).unwrap_or((0.0, 1.0)),
            0.04,
        );
        let (sx, sy) = (xr.1 - xr.0, yr.1 - yr.0);
        let w = INNER_WIDTH_PX as f64;
        let h = (w * sy / sx)
            .clamp(INNER_HEIGHT_PX.0 as f64, INNER_HEIGHT_PX.1 as f64)
            .round();
        // Widen the short side so that one unit is the same number of pixels on both axes.
        let scale = (sx / w).max(sy / h);
        let widen = |(lo, hi): (f64, f64), px: f64| {
            let c = 0.5 * (lo + hi);
            (c - 0.5 * scale * px, c + 0.5 * scale * px)
        };
        ((widen(xr, w), widen(yr, h)), (INNER_WIDTH_PX, h as u32))
    }

    fn legend(&self) -> Vec<LegendEntry> {
        let mut entries = Vec::new();
        let mut has_ends = false;
        let mut has_hovers = false;
        for item in &self.items {
            let (label, swatch) = match item {
                MapItem::Route {
                    label,
                    stroke,
                    ends,
                    hovers,
                    ..
                } => {
                    has_ends |= *ends;
                    has_hovers |= !hovers.is_empty();
                    (label, Swatch::Line(*stroke))
                }
                MapItem::Point {
                    label,
                    marker,
                    size,
                    colour,
                    ..
                } => (
                    label,
                    Swatch::Marker {
                        marker: *marker,
                        size: *size,
                        colour: *colour,
                        opacity: 1.0,
                    },
                ),
                MapItem::Circle { label, stroke, .. } => (label, Swatch::Line(*stroke)),
                MapItem::Scatter {
                    label,
                    marker,
                    size,
                    colour,
                    opacity,
                    ..
                } => (
                    label,
                    Swatch::Marker {
                        marker: *marker,
                        size: (*size).max(3),
                        colour: *colour,
                        opacity: opacity.max(0.6),
                    },
                ),
            };
            entries.push(LegendEntry {
                label: label.clone(),
                swatch,
            });
        }
        let marker = |label: &str, marker| LegendEntry {
            label: label.into(),
            swatch: Swatch::Marker {
                marker,
                size: END_MARKER_PX - 1,
                colour: INK,
                opacity: 1.0,
            },
        };
        if has_ends {
            entries.push(marker("start of a route", Marker::Circle));
            entries.push(marker("end of a route", Marker::Square));
        }
        if has_hovers {
            entries.push(marker("hover (label: slots)", Marker::Ring));
        }
        entries
    }
}

type MapArea<'a, DB> = DrawingArea<
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

fn draw_item<DB: DrawingBackend>(area: &MapArea<'_, DB>, item: &MapItem) -> Result<()>
where
    DB::ErrorType: 'static,
{
    match item {
        MapItem::Route {
            stroke,
            points,
            arrows_every,
            ends,
            ..
        } => {
            draw_stroke(area, points, stroke)?;
            if *arrows_every > 0 {
                draw_arrows(area, points, *arrows_every, stroke)?;
            }
            if *ends {
                if let (Some(&first), Some(&last)) = (points.first(), points.last()) {
                    draw_marker(
                        area,
                        first,
                        Marker::Circle,
                        END_MARKER_PX,
                        stroke.colour,
                        1.0,
                    )?;
                    draw_marker(
                        area,
                        last,
                        Marker::Square,
                        END_MARKER_PX - 1,
                        stroke.colour,
                        1.0,
                    )?;
                }
            }
            Ok(())
        }
        MapItem::Point {
            marker,
            size,
            colour,
            at,
            ..
        } => draw_marker(area, *at, *marker, *size, *colour, 1.0),
        MapItem::Circle {
            stroke,
            centre,
            radius,
            ..
        } => draw_stroke(area, &circle_points(*centre, *radius), stroke),
        MapItem::Scatter {
            marker,
            size,
            colour,
            opacity,
            points,
            ..
        } => {
            for &p in points {
                draw_marker(area, p, *marker, *size, *colour, *opacity)?;
            }
            Ok(())
        }
    }
}

/// The hover rings of a route and their lengths in slots, on a white box (drawn after every
/// item, so never buried).
fn draw_hovers<DB: DrawingBackend>(area: &MapArea<'_, DB>, item: &MapItem) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let MapItem::Route { stroke, hovers, .. } = item else {
        return Ok(());
    };
    for h in hovers {
        draw_marker(area, h.at, Marker::Ring, HOVER_RING_PX, stroke.colour, 1.0)?;
        let text = format!("{}", h.last_slot - h.first_slot + 1);
        let w = (0.62 * LEGEND_FONT_PX as f64 * text.len() as f64).ceil() as i32 + 4;
        let (x0, y0) = (
            HOVER_RING_PX as i32,
            -(HOVER_RING_PX as i32) - LEGEND_FONT_PX as i32 - 2,
        );
        let bg = Rectangle::new(
            [(x0, y0), (x0 + w, y0 + LEGEND_FONT_PX as i32 + 3)],
            WHITE.mix(0.85).filled(),
        );
        let style = TextStyle::from((FONT_FAMILY, LEGEND_FONT_PX).into_font())
            .color(&stroke.colour)
            .pos(Pos::new(HPos::Left, VPos::Top));
        area.draw(&(EmptyElement::at(h.at) + bg + Text::new(text, (x0 + 2, y0 + 1), style)))
            .map_err(drawing_error)?;
    }
    Ok(())
}

/// An arrow head in the middle of every `every`-th move that is long enough to have a direction.
fn draw_arrows<DB: DrawingBackend>(
    area: &MapArea<'_, DB>,
    points: &[(f64, f64)],
    every: usize,
    stroke: &Stroke,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let fill = shape_style(stroke.colour, stroke.opacity, 1, true);
    for i in (every / 2..points.len().saturating_sub(1)).step_by(every) {
        let (a, b) = (points[i], points[i + 1]);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = dx.hypot(dy);
        if len <= 1e-9 {
            continue;
        }
        // Pixel y points down: the on-screen direction is (dx, -dy).
        let (ux, uy) = (dx / len, -dy / len);
        let (px, py) = (-uy, ux);
        let tip = ((ARROW_PX * ux) as i32, (ARROW_PX * uy) as i32);
        let back = |s: f64| {
            (
                (-ARROW_PX * ux + s * 0.8 * ARROW_PX * px) as i32,
                (-ARROW_PX * uy + s * 0.8 * ARROW_PX * py) as i32,
            )
        };
        let mid = (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1));
        area.draw(&(EmptyElement::at(mid) + Polygon::new(vec![tip, back(1.0), back(-1.0)], fill)))
            .map_err(drawing_error)?;
    }
    Ok(())
}

impl Figure for MapChart {
    fn size(&self) -> (u32, u32) {
        let (_, (w, h)) = self.layout();
        let plot_w = w + Y_LABELS_PX + MARGIN_PX.1 + MARGIN_PX.2;
        let legend = legend_width(&self.legend(), LEGEND_PX);
        (plot_w + legend, TITLE_PX + h + X_LABELS_PX + MARGIN_PX.0)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let ((xr, yr), (w, _)) = self.layout();
        let body = draw_title(root, &self.title, TITLE_PX)?;
        let (plot, legend) = body.split_horizontally(w + Y_LABELS_PX + MARGIN_PX.1 + MARGIN_PX.2);
        let mut chart = ChartBuilder::on(&plot)
            .margin_top(MARGIN_PX.0)
            .margin_left(MARGIN_PX.1)
            .margin_right(MARGIN_PX.2)
            .x_label_area_size(X_LABELS_PX)
            .y_label_area_size(Y_LABELS_PX)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(drawing_error)?;
        let dec = tick_decimals((xr.1 - xr.0).max(yr.1 - yr.0)).min(2);
        let fmt = move |v: &f64| format!("{v:.dec$}");
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .x_label_formatter(&fmt)
            .y_label_formatter(&fmt);
        house_mesh(&mut mesh);
        mesh.draw().map_err(drawing_error)?;
        for item in &self.items {
            draw_item(chart.plotting_area(), item)?;
        }
        for item in &self.items {
            draw_hovers(chart.plotting_area(), item)?;
        }
        draw_legend(
            &legend.margin(MARGIN_PX.0, 0, 0, 0),
            &self.legend(),
            &self.notes,
        )
    }

    fn table(&self) -> Table {
        let [x, y, r] = &self.columns;
        let mut t = Table::new(&["item", "kind", "slot", x, y, r]);
        let mut push = |item: &str, kind: &str, slot: String, p: (f64, f64), radius: String| {
            t.rows.push(vec![
                item.into(),
                kind.into(),
                slot,
                cell(p.0),
                cell(p.1),
                radius,
            ]);
        };
        for item in &self.items {
            match item {
                MapItem::Route {
                    label,
                    points,
                    hovers,
                    ..
                } => {
                    for (n, &p) in points.iter().enumerate() {
                        push(label, "route", n.to_string(), p, String::new());
                    }
                    for h in hovers {
                        let what =
                            format!("{label}: hover, slots {}-{}", h.first_slot, h.last_slot);
                        push(
                            &what,
                            "hover",
                            h.first_slot.to_string(),
                            h.at,
                            String::new(),
                        );
                    }
                }
                MapItem::Point { label, at, .. } => {
                    push(label, "point", String::new(), *at, String::new())
                }
                MapItem::Circle {
                    label,
                    centre,
                    radius,
                    ..
                } => push(label, "circle", String::new(), *centre, cell(*radius)),
                MapItem::Scatter { label, points, .. } => {
                    for &p in points {
                        push(label, "sample", String::new(), p, String::new());
                    }
                }
            }
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hover_stretches_are_the_runs_of_short_moves() {
        let pts = [
            (0.0, 0.0),
            (1.0, 0.0),
            (1.01, 0.0),
            (1.02, 0.0),
            (1.03, 0.0),
            (2.0, 0.0),
            (2.0, 0.001),
        ];
        let h = hover_stretches(&pts, 0.05, 3);
        assert_eq!(h.len(), 1, "{h:?}");
        assert_eq!((h[0].first_slot, h[0].last_slot), (1, 4));
        assert!((h[0].at.0 - 1.015).abs() < 1e-12);
        // The last pair is a run of two: kept with min_slots 2.
        assert_eq!(hover_stretches(&pts, 0.05, 2).len(), 2);
    }

    #[test]
    fn equal_scales() {
        let map = MapChart {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            items: vec![
                MapItem::Point {
                    label: "p".into(),
                    marker: Marker::Cross,
                    size: 5,
                    colour: INK,
                    at: (0.0, 0.0),
                },
                MapItem::Point {
                    label: "q".into(),
                    marker: Marker::Cross,
                    size: 5,
                    colour: INK,
                    at: (4.0, 1.0),
                },
            ],
            columns: ["x".into(), "y".into(), "r".into()],
            notes: Vec::new(),
        };
        let ((xr, yr), (w, h)) = map.layout();
        let (ux, uy) = ((xr.1 - xr.0) / w as f64, (yr.1 - yr.0) / h as f64);
        assert!((ux - uy).abs() < 1e-3 * ux, "{ux} {uy}");
    }
}
