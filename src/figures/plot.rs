//! Plotting helpers shared by every figure: a line chart with one curve per series, drawn with
//! `plotters` to SVG and PNG without any system font (DejaVu Sans is embedded, see
//! assets/fonts/), the three schemes in fixed colours everywhere.
//!
//! Colours are the Okabe-Ito colour-blind-safe palette: FUJ blue, GJT vermillion, WoJ bluish
//! green. Planned (worst-case bound) curves are dashed, realised (Monte Carlo) curves solid with
//! their 95% intervals as error bars.

use crate::link::Scheme;
use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// DejaVu Sans (Bitstream Vera licence, assets/fonts/DejaVuSans-LICENSE.txt).
const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
/// Figure size in pixels (SVG user units and PNG pixels).
pub const FIGURE_SIZE: (u32, u32) = (900, 600);

static FONT_INIT: Once = Once::new();

/// Register the embedded font as "sans-serif" (idempotent).
pub fn register_fonts() {
    FONT_INIT.call_once(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("the embedded DejaVu Sans font is a valid TTF"));
    });
}

/// The fixed colour of a scheme.
pub fn scheme_colour(scheme: Scheme) -> RGBColor {
    match scheme {
        Scheme::Fuj => RGBColor(0, 114, 178),
        Scheme::Gjt => RGBColor(213, 94, 0),
        Scheme::Woj => RGBColor(0, 158, 115),
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineKind {
    /// Solid line with a dot at every point.
    Solid,
    /// Dashed line with a triangle at every point.
    Dashed,
    /// Solid line, no markers (long series, histogram steps).
    Line,
    /// Dashed line, no markers.
    DashedLine,
}

impl LineKind {
    fn dashed(self) -> bool {
        matches!(self, LineKind::Dashed | LineKind::DashedLine)
    }
}

/// The frame every figure shares: white background, title, labelled axes with a light grid,
/// over the ranges `((x0, x1), (y0, y1))`.
fn framed_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    ((x0, x1), (y0, y1)): ((f64, f64), (f64, f64)),
) -> Result<
    ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing failed: {e:?}");
    root.fill(&WHITE).map_err(e)?;
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 24))
        .margin(20)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(e)?;
    Ok(chart)
}

/// One curve of a chart.
#[derive(Debug, Clone)]
pub struct Curve {
    pub label: String,
    pub colour: RGBColor,
    pub line: LineKind,
    /// (x, y) in drawing order.
    pub points: Vec<(f64, f64)>,
    /// Optional (x, low, high) intervals drawn as error bars.
    pub intervals: Vec<(f64, f64, f64)>,
}

/// A chart of curves against one x axis.
#[derive(Debug, Clone)]
pub struct LineChart {
    pub title: String,
    /// Axis labels, with units.
    pub x_label: String,
    pub y_label: String,
    pub curves: Vec<Curve>,
    /// Start the y axis at zero (when all values are non-negative).
    pub y_from_zero: bool,
}

fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs().max(hi.abs())) {
        let w = 0.5 * (1.0 + lo.abs());
        return (lo - w, hi + w);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

impl LineChart {
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let xs = self
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.0));
        let ys = self.curves.iter().flat_map(|c| {
            c.points
                .iter()
                .map(|p| p.1)
                .chain(c.intervals.iter().flat_map(|i| [i.1, i.2]))
        });
        let (x0, x1) = xs
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        let (mut y0, y1) = ys
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        if self.y_from_zero && y0 >= 0.0 {
            y0 = 0.0;
        }
        let (y0p, y1p) = padded(y0, y1);
        let y0p = if self.y_from_zero && y0 >= 0.0 {
            0.0
        } else {
            y0p
        };
        // Headroom for the legend in the upper right: it takes about `legend` of the plot
        // height, so the top is raised until the curves stay below it.
        let legend = ((self.curves.len() as f64 * 22.0 + 20.0) / 450.0).min(0.6);
        let y1p = y0p + (y1p - y0p) / (1.0 - legend);
        (padded(x0, x1), (y0p, y1p))
    }

    fn draw_on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing failed: {e:?}");
        let mut chart = framed_chart(
            root,
            &self.title,
            &self.x_label,
            &self.y_label,
            self.ranges(),
        )?;
        for (i, c) in self.curves.iter().enumerate() {
            let colour = c.colour;
            // Marker-less lines are layered: a curve is drawn 3 px wider for every colour
            // that is drawn after it, so curves that coincide (e.g. every scheme at peak
            // power) all stay visible.
            let width = match c.line {
                LineKind::Line | LineKind::DashedLine => {
                    let mut later: Vec<RGBColor> = Vec::new();
                    for d in &self.curves[i + 1..] {
                        if d.colour != colour && !later.contains(&d.colour) {
                            later.push(d.colour);
                        }
                    }
                    2 + 3 * later.len() as u32
                }
                LineKind::Solid | LineKind::Dashed => 2,
            };
            let style = colour.stroke_width(width);
            let kind = c.line;
            let series = match kind.dashed() {
                false => chart
                    .draw_series(LineSeries::new(c.points.iter().copied(), style))
                    .map_err(e)?,
                true => chart
                    .draw_series(DashedLineSeries::new(
                        c.points.iter().copied(),
                        10,
                        6,
                        style,
                    ))
                    .map_err(e)?,
            };
            series.label(&c.label).legend(move |(x, y)| {
                let s = colour.stroke_width(2);
                if kind.dashed() {
                    PathElement::new(vec![(x, y), (x + 9, y)], s)
                } else {
                    PathElement::new(vec![(x, y), (x + 24, y)], s)
                }
            });
            match kind {
                LineKind::Solid => {
                    chart
                        .draw_series(c.points.iter().map(|&p| Circle::new(p, 4, colour.filled())))
                        .map_err(e)?;
                }
                LineKind::Dashed => {
                    chart
                        .draw_series(
                            c.points
                                .iter()
                                .map(|&p| TriangleMarker::new(p, 5, colour.stroke_width(1))),
                        )
                        .map_err(e)?;
                }
                LineKind::Line | LineKind::DashedLine => {}
            };
            if !c.intervals.is_empty() {
                chart
                    .draw_series(c.intervals.iter().map(|&(x, lo, hi)| {
                        ErrorBar::new_vertical(
                            x,
                            lo,
                            0.5 * (lo + hi),
                            hi,
                            colour.stroke_width(1),
                            8,
                        )
                    }))
                    .map_err(e)?;
            }
        }
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(e)?;
        root.present().map_err(e)?;
        Ok(())
    }

    /// Draw the chart as `<stem>.svg` and `<stem>.png`, each written atomically; returns both
    /// paths.
    pub fn write(&self, stem: &Path) -> Result<[PathBuf; 2]> {
        write_figure(self, stem)
    }
}

impl Figure for LineChart {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        self.draw_on(root)
    }
}

/// Anything drawn on a plotters drawing area: a figure written as SVG and PNG.
pub trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static;
}

/// Draw `figure` as `<stem>.svg` and `<stem>.png`, each written atomically; returns both paths.
pub fn write_figure<F: Figure>(figure: &F, stem: &Path) -> Result<[PathBuf; 2]> {
    register_fonts();
    let svg_path = stem.with_extension("svg");
    let png_path = stem.with_extension("png");
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, FIGURE_SIZE).into_drawing_area();
        figure.draw(&root)?;
    }
    crate::output::write(&svg_path, svg.as_bytes())?;
    // Draw into an RGB buffer and encode it with the best zlib compression and adaptive
    // filtering (about half the size of the bitmap backend's own encoder).
    let (w, h) = FIGURE_SIZE;
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, FIGURE_SIZE).into_drawing_area();
        figure.draw(&root)?;
    }
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Best);
        enc.set_filter(png::FilterType::Paeth);
        enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
        let mut writer = enc.write_header()?;
        writer.write_image_data(&rgb)?;
        writer.finish()?;
    }
    crate::output::write(&png_path, &bytes)?;
    Ok([svg_path, png_path])
}

/// One element of a [`MapChart`] (positions in the mission's length units).
#[derive(Debug, Clone)]
pub enum MapItem {
    /// A flown route, drawn as a line with a dot per slot and a bigger dot at its start.
    Route {
        label: String,
        colour: RGBColor,
        dashed: bool,
        points: Vec<(f64, f64)>,
    },
    /// A named ground point (drawn as a cross).
    Marker {
        label: String,
        colour: RGBColor,
        point: (f64, f64),
    },
    /// A circle (outline), e.g. the eavesdropper's uncertainty disc or the flying zone.
    Circle {
        label: String,
        colour: RGBColor,
        dashed: bool,
        centre: (f64, f64),
        radius: f64,
    },
    /// Small dots, e.g. sampled true eavesdroppers.
    Scatter {
        label: String,
        colour: RGBColor,
        points: Vec<(f64, f64)>,
    },
}

/// A top view (x-y plane) with equal scales on both axes.
#[derive(Debug, Clone)]
pub struct MapChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub items: Vec<MapItem>,
}

/// Points of a circle outline (closed).
fn circle_points(centre: (f64, f64), radius: f64) -> Vec<(f64, f64)> {
    (0..=120)
        .map(|k| {
            let a = k as f64 / 120.0 * std::f64::consts::TAU;
            (centre.0 + radius * a.cos(), centre.1 + radius * a.sin())
        })
        .collect()
}

impl MapChart {
    /// Equal-scale ranges holding every item, with room for the legend on the right.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for item in &self.items {
            let pts: Vec<(f64, f64)> = match item {
                MapItem::Route { points, .. } | MapItem::Scatter { points, .. } => points.clone(),
                MapItem::Marker { point, .. } => vec![*point],
                MapItem::Circle { centre, radius, .. } => vec![
                    (centre.0 - radius, centre.1 - radius),
                    (centre.0 + radius, centre.1 + radius),
                ],
            };
            for (x, y) in pts
                .into_iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
            {
                xs.push(x);
                ys.push(y);
            }
        }
        let lo_hi = |v: &[f64]| {
            v.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                })
        };
        let (x0, x1) = padded_pair(lo_hi(&xs));
        let (y0, y1) = padded_pair(lo_hi(&ys));
        // Plot area is about 620 x 480 pixels with the legend band of 260 on the right:
        // widen the x range for the legend, then equalise the scales.
        let (w_px, h_px, legend_px) = (800.0, 480.0, 260.0);
        let x1 = x1 + (x1 - x0) * legend_px / (w_px - legend_px);
        let (sx, sy) = ((x1 - x0) / w_px, (y1 - y0) / h_px);
        let s = sx.max(sy);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        (
            (cx - 0.5 * s * w_px, cx + 0.5 * s * w_px),
            (cy - 0.5 * s * h_px, cy + 0.5 * s * h_px),
        )
    }
}

fn padded_pair((lo, hi): (f64, f64)) -> (f64, f64) {
    padded(lo, hi)
}

impl Figure for MapChart {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing failed: {e:?}");
        let mut chart = framed_chart(
            root,
            &self.title,
            &self.x_label,
            &self.y_label,
            self.ranges(),
        )?;
        for item in &self.items {
            match item {
                MapItem::Route {
                    label,
                    colour,
                    dashed,
                    points,
                } => {
                    let (colour, dashed) = (*colour, *dashed);
                    let style = colour.stroke_width(2);
                    let series = if dashed {
                        chart
                            .draw_series(DashedLineSeries::new(points.iter().copied(), 8, 5, style))
                            .map_err(e)?
                    } else {
                        chart
                            .draw_series(LineSeries::new(points.iter().copied(), style))
                            .map_err(e)?
                    };
                    series.label(label).legend(move |(x, y)| {
                        PathElement::new(
                            vec![(x, y), (x + if dashed { 9 } else { 24 }, y)],
                            colour.stroke_width(2),
                        )
                    });
                    chart
                        .draw_series(points.iter().map(|&p| Circle::new(p, 2, colour.filled())))
                        .map_err(e)?;
                    if let Some(&start) = points.first() {
                        chart
                            .draw_series(std::iter::once(Circle::new(start, 6, colour.filled())))
                            .map_err(e)?;
                    }
                }
                MapItem::Marker {
                    label,
                    colour,
                    point,
                } => {
                    let colour = *colour;
                    chart
                        .draw_series(std::iter::once(Cross::new(
                            *point,
                            8,
                            colour.stroke_width(3),
                        )))
                        .map_err(e)?
                        .label(label)
                        .legend(move |(x, y)| Cross::new((x + 12, y), 6, colour.stroke_width(3)));
                }
                MapItem::Circle {
                    label,
                    colour,
                    dashed,
                    centre,
                    radius,
                } => {
                    let (colour, dashed) = (*colour, *dashed);
                    let pts = circle_points(*centre, *radius);
                    let style = colour.stroke_width(2);
                    let series = if dashed {
                        chart
                            .draw_series(DashedLineSeries::new(pts, 6, 4, style))
                            .map_err(e)?
                    } else {
                        chart.draw_series(LineSeries::new(pts, style)).map_err(e)?
                    };
                    series.label(label).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(2))
                    });
                }
                MapItem::Scatter {
                    label,
                    colour,
                    points,
                } => {
                    let colour = *colour;
                    chart
                        .draw_series(points.iter().map(|&p| Circle::new(p, 2, colour.filled())))
                        .map_err(e)?
                        .label(label)
                        .legend(move |(x, y)| Circle::new((x + 12, y), 3, colour.filled()));
                }
            }
        }
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(e)?;
        root.present().map_err(e)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_svg_and_png_with_text() {
        let dir = std::env::temp_dir().join(format!("uavsim-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let chart = LineChart {
            title: "test chart".into(),
            x_label: "x (units)".into(),
            y_label: "y (units)".into(),
            y_from_zero: true,
            curves: Scheme::all()
                .iter()
                .enumerate()
                .map(|(k, &s)| Curve {
                    label: s.name().into(),
                    colour: scheme_colour(s),
                    line: if k == 1 {
                        LineKind::Dashed
                    } else {
                        LineKind::Solid
                    },
                    points: (0..5).map(|i| (i as f64, (i * (k + 1)) as f64)).collect(),
                    intervals: (0..5)
                        .map(|i| {
                            (
                                i as f64,
                                (i * (k + 1)) as f64 - 0.3,
                                (i * (k + 1)) as f64 + 0.3,
                            )
                        })
                        .collect(),
                })
                .collect(),
        };
        let [svg, png] = chart.write(&dir.join("t")).unwrap();
        let svg_text = std::fs::read_to_string(svg).unwrap();
        assert!(svg_text.starts_with("<svg") && svg_text.contains("test chart"));
        assert!(svg_text.contains("GJT") && svg_text.contains("x (units)"));
        let png_bytes = std::fs::read(png).unwrap();
        assert_eq!(&png_bytes[..8], b"\x89PNG\r\n\x1a\n");
    }
}
