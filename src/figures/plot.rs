//! Plotting helpers shared by every figure: a line chart with one curve per series, drawn with
//! `plotters` to SVG and PNG without any system font (DejaVu Sans is embedded, see
//! assets/fonts/), the three schemes in fixed colours everywhere.
//!
//! Colours are the Okabe-Ito colour-blind-safe palette: FUJ blue, GJT vermillion, WoJ bluish
//! green. Planned (worst-case bound) curves are dashed, realised (Monte Carlo) curves solid with
//! their 95% intervals as error bars.

use crate::link::Scheme;
use anyhow::{anyhow, Context, Result};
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
    Solid,
    Dashed,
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
        root.fill(&WHITE).map_err(e)?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 24))
            .margin(20)
            .x_label_area_size(55)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(e)?;
        for c in &self.curves {
            let colour = c.colour;
            let style = colour.stroke_width(2);
            let kind = c.line;
            let series = match kind {
                LineKind::Solid => chart
                    .draw_series(LineSeries::new(c.points.iter().copied(), style))
                    .map_err(e)?,
                LineKind::Dashed => chart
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
                match kind {
                    LineKind::Solid => PathElement::new(vec![(x, y), (x + 24, y)], s),
                    LineKind::Dashed => PathElement::new(vec![(x, y), (x + 9, y)], s),
                }
            });
            match kind {
                LineKind::Solid => chart
                    .draw_series(c.points.iter().map(|&p| Circle::new(p, 4, colour.filled())))
                    .map_err(e)?,
                LineKind::Dashed => chart
                    .draw_series(
                        c.points
                            .iter()
                            .map(|&p| TriangleMarker::new(p, 5, colour.stroke_width(1))),
                    )
                    .map_err(e)?,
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
        register_fonts();
        let svg_path = stem.with_extension("svg");
        let png_path = stem.with_extension("png");
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, FIGURE_SIZE).into_drawing_area();
            self.draw_on(&root)?;
        }
        crate::io::write_atomic(&svg_path, svg.as_bytes())
            .with_context(|| format!("writing {}", svg_path.display()))?;
        // The bitmap backend writes the file itself and picks the encoder by extension: draw
        // into a temporary .png beside the target, then rename it over the target.
        let name = png_path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "figure.png".into());
        let tmp = png_path.with_file_name(format!(".{name}.tmp-{}.png", std::process::id()));
        let drawn = (|| -> Result<()> {
            let root = BitMapBackend::new(&tmp, FIGURE_SIZE).into_drawing_area();
            self.draw_on(&root)?;
            drop(root);
            std::fs::File::open(&tmp)?.sync_all()?;
            std::fs::rename(&tmp, &png_path)?;
            Ok(())
        })();
        if drawn.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        drawn.with_context(|| format!("writing {}", png_path.display()))?;
        Ok([svg_path, png_path])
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
            curves: Scheme::ALL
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
