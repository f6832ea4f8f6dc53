//! The sweep's `[[plot]]`s, drawn from the rows of results.csv (so a merge draws exactly what
//! an unsharded run draws) with [`crate::chart`]: one panel per scheme, each with its own y
//! range (the schemes differ by 10x), the realised Monte Carlo mean (solid, with its 95%
//! confidence band for ASR) and the planned value (dashed) against the swept parameter, and
//! the least-squares slope of each with its standard error in the panel title. Error rows are
//! left out. Each plot is written as `<name>.svg`, `<name>.png` and `<name>.csv` (the plotted
//! points).
//!
//! The slope ([`least_squares`]) is the one trend estimate of the project: `b = Sxy / Sxx`,
//! standard error `sqrt(s^2 / Sxx)` with `s^2 = sum r_i^2 / (n - 2)` (ordinary least squares;
//! the residual scatter includes the Monte Carlo noise of each point, which is independent
//! between points since each point has its own seed).

use super::evaluate::{column_from_end, PointRecord};
use super::spec::{PlotQuantity, PlotSpec, SweepSpec};
use crate::chart::{
    scheme_colour, write_figure, BandStyle, Columns, Curve, Dash, LineChart, Marker, Panel, Stroke,
};
use crate::error::Result;
use crate::link::Scheme;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The x value of a row: the parameter cell (TOML text), or one component of it (also used by
/// `figures` to read sweep results).
pub(crate) fn x_value(cell: &str, component: Option<usize>) -> Option<f64> {
    let v: toml::Value = toml::from_str::<toml::Table>(&format!("v = {cell}"))
        .ok()?
        .remove("v")?;
    let v = match (component, v) {
        (Some(c), toml::Value::Array(a)) => a.get(c)?.clone(),
        (None, v) => v,
        _ => return None,
    };
    match v {
        toml::Value::Float(x) => Some(x),
        toml::Value::Integer(i) => Some(i as f64),
        _ => None,
    }
}

/// A least-squares line `y = intercept + slope x`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Fit {
    pub(crate) slope: f64,
    /// Standard error of the slope; `None` with fewer than three points.
    pub(crate) slope_se: Option<f64>,
    pub(crate) intercept: f64,
    pub(crate) points: usize,
}

/// Ordinary least squares of `y` on `x`; `None` with fewer than two distinct x.
pub(crate) fn least_squares(x: &[f64], y: &[f64]) -> Option<Fit> {
    let n = x.len().min(y.len());
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let mx = x[..n].iter().sum::<f64>() / nf;
    let my = y[..n].iter().sum::<f64>() / nf;
    let sxx: f64 = x[..n].iter().map(|a| (a - mx) * (a - mx)).sum();
    if sxx.is_nan() || sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = x[..n].iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let slope_se = if n > 2 {
        let rss: f64 = x[..n]
            .iter()
            .zip(y)
            .map(|(a, b)| (b - intercept - slope * a).powi(2))
            .sum();
        Some((rss / (nf - 2.0) / sxx).sqrt())
    } else {
        None
    };
    Some(Fit {
        slope,
        slope_se,
        intercept,
        points: n,
    })
}

impl Fit {
    /// `-0.091 ± 0.036`: the standard error to two significant digits and the slope to the
    /// same decimals (`± n/a` without a standard error; `0 (exact)` for a flat exact line).
    pub(crate) fn text(&self) -> String {
        let digits =
            |v: f64, sig: i32| (sig - 1 - v.abs().log10().floor() as i32).clamp(0, 9) as usize;
        match self.slope_se {
            Some(se) if se > 1e-12 => {
                let d = digits(se, 2);
                format!("{:.d$} ± {se:.d$}", self.slope)
            }
            _ if self.slope.abs() <= 1e-12 => "0 (exact)".into(),
            Some(_) => format!("{:.*} (exact)", digits(self.slope, 3), self.slope),
            None => format!("{:.*} ± n/a", digits(self.slope, 3), self.slope),
        }
    }
}

fn cell_f64(row: &[String], column: &str) -> Option<f64> {
    column_from_end(row, column)
        .filter(|s| !s.is_empty())
        .and_then(|s| s.parse().ok())
}

/// The CSV name of a plot's x column: the key (and component), with the unit of `x_label`'s
/// last parenthesis as a suffix when it is a known one (`geometry.eve_radius_lu`).
pub(crate) fn x_column(plot: &PlotSpec) -> String {
    let mut name = plot.x.clone();
    if let Some(c) = plot.x_component {
        name.push_str(&format!("[{c}]"));
    }
    let unit = plot
        .x_label
        .rsplit_once('(')
        .and_then(|(_, u)| u.strip_suffix(')'));
    let suffix = match unit {
        Some("length units") => Some("lu"),
        Some("mW") => Some("mw"),
        Some("s") => Some("s"),
        Some("dB") => Some("db"),
        Some("bits/s/Hz") => Some("bps_hz"),
        _ => None,
    };
    if let Some(s) = suffix {
        name.push('_');
        name.push_str(s);
    }
    name
}

/// One scheme's (x, planned) and (x, realised, low, high) points, sorted by x, and whether the
/// planned values are the predictions of plans with outage targets.
type SchemePoints = (Vec<(f64, f64)>, Vec<(f64, f64, Option<(f64, f64)>)>, bool);

/// A series of a plot: its column and the value (a cell's text) its rows have.
type SeriesFilter<'a> = Option<(usize, &'a str)>;

fn scheme_points(
    scheme: Scheme,
    plot: &PlotSpec,
    (x_col, series): (usize, SeriesFilter),
    records: &BTreeMap<usize, PointRecord>,
) -> SchemePoints {
    let (planned_col, realised_col) = match plot.y {
        PlotQuantity::Asr => ("planned_asr_bps_hz", "realised_asr_mean_bps_hz"),
        PlotQuantity::Harvested => ("planned_average_harvested_mw", "average_harvested_mw"),
    };
    let mut planned = Vec::new();
    let mut realised = Vec::new();
    let mut predicted = false;
    let rows = records.values().flat_map(|r| r.rows.iter()).filter(|row| {
        column_from_end(row, "scheme").and_then(Scheme::parse) == Some(scheme)
            && column_from_end(row, "outcome") == Some("ok")
            && series.is_none_or(|(c, v)| row[c] == v)
    });
    for row in rows {
        let Some(x) = x_value(&row[x_col], plot.x_component) else {
            continue;
        };
        // A plan with outage targets predicts its securely delivered ASR: that is what its
        // fixed-rate flight is to be compared with.
        let prediction = match plot.y {
            PlotQuantity::Asr => cell_f64(row, "predicted_delivered_asr_bps_hz"),
            PlotQuantity::Harvested => None,
        };
        predicted |= prediction.is_some();
        if let Some(y) = prediction.or_else(|| cell_f64(row, planned_col)) {
            planned.push((x, y));
        }
        if let Some(y) = cell_f64(row, realised_col) {
            let ci = match plot.y {
                PlotQuantity::Asr => cell_f64(row, "realised_asr_ci95_low_bps_hz")
                    .zip(cell_f64(row, "realised_asr_ci95_high_bps_hz")),
                PlotQuantity::Harvested => None,
            };
            realised.push((x, y, ci));
        }
    }
    planned.sort_by(|a, b| a.0.total_cmp(&b.0));
    realised.sort_by(|a, b| a.0.total_cmp(&b.0));
    (planned, realised, predicted)
}

/// The panel of one scheme, titled with both slopes.
fn scheme_panel(
    scheme: Scheme,
    plot: &PlotSpec,
    (planned, realised, predicted): SchemePoints,
) -> Panel {
    let colour = scheme_colour(scheme);
    let (y_label, what) = match plot.y {
        PlotQuantity::Asr => ("ASR (bits/s/Hz)", "ASR slope (bits/s/Hz)"),
        PlotQuantity::Harvested => ("harvested power (mW)", "slope (mW)"),
    };
    let mut curves = Vec::new();
    let mut slopes = Vec::new();
    if !realised.is_empty() {
        let pts: Vec<(f64, f64)> = realised.iter().map(|r| (r.0, r.1)).collect();
        let mut c = Curve::new(
            "realised (Monte Carlo mean)",
            Stroke::line(colour, 2).marked(Marker::Circle, 1),
            pts.clone(),
        );
        if realised.iter().all(|r| r.2.is_some()) {
            let band = realised.iter().filter_map(|r| r.2).collect();
            c = c.with_band(band, BandStyle::Band, "95% CI of the mean");
        }
        curves.push(c);
        let (x, y): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
        if let Some(f) = least_squares(&x, &y) {
            slopes.push(format!("realised {}", f.text()));
        }
    }
    if !planned.is_empty() {
        curves.push(Curve::new(
            match plot.y {
                PlotQuantity::Asr if predicted => "predicted (delivered, fixed-rate codes)",
                PlotQuantity::Asr => "planned (worst-case bound)",
                PlotQuantity::Harvested => "planned (mean channel)",
            },
            Stroke::line(colour, 2)
                .dashed(Dash::Dashed)
                .marked(Marker::Triangle, 1),
            planned.clone(),
        ));
        let (x, y): (Vec<f64>, Vec<f64>) = planned.into_iter().unzip();
        if let Some(f) = least_squares(&x, &y) {
            let what = if predicted { "predicted" } else { "planned" };
            slopes.push(format!("{what} {}", f.text()));
        }
    }
    let mut panel = Panel::new(scheme.name(), y_label, curves);
    if !slopes.is_empty() {
        panel.title = format!(
            "{} - {what} per unit of x: {}",
            scheme.name(),
            slopes.join(", ")
        );
    }
    panel
}

/// The markers and dashes of a plot's series, in order (cycled).
const SERIES_MARKERS: [Marker; 6] = [
    Marker::Circle,
    Marker::Square,
    Marker::Diamond,
    Marker::Triangle,
    Marker::Cross,
    Marker::Ring,
];
const SERIES_DASHES: [Dash; 3] = [Dash::Solid, Dash::Dashed, Dash::Dotted];

/// The panel of one scheme for a plot with a series: per value of the series, the realised
/// Monte Carlo mean with its 95% interval (ASR), in the scheme's colour with the value's
/// marker and dash.
fn series_panel(scheme: Scheme, plot: &PlotSpec, series: Vec<(String, SchemePoints)>) -> Panel {
    let colour = scheme_colour(scheme);
    let y_label = match plot.y {
        PlotQuantity::Asr => "ASR (bits/s/Hz)",
        PlotQuantity::Harvested => "harvested power (mW)",
    };
    let key = plot.series.as_deref().unwrap_or_default();
    let curves = series
        .into_iter()
        .enumerate()
        .filter(|(_, (_, (_, realised, _)))| !realised.is_empty())
        .map(|(i, (value, (_, realised, _)))| {
            let stroke = Stroke::line(colour, 2)
                .dashed(SERIES_DASHES[i % SERIES_DASHES.len()])
                .marked(SERIES_MARKERS[i % SERIES_MARKERS.len()], 1);
            let pts: Vec<(f64, f64)> = realised.iter().map(|r| (r.0, r.1)).collect();
            let c = Curve::new(format!("{key} = {value} (Monte Carlo mean)"), stroke, pts);
            if realised.iter().all(|r| r.2.is_some()) {
                let band = realised.iter().filter_map(|r| r.2).collect();
                c.with_band(band, BandStyle::Band, "95% CI of the mean")
            } else {
                c
            }
        })
        .collect();
    Panel::new(scheme.name(), y_label, curves)
}

/// The values of the series column `col` in the order of the points.
fn series_values(col: usize, records: &BTreeMap<usize, PointRecord>) -> Vec<String> {
    let mut values: Vec<String> = Vec::new();
    for row in records.values().flat_map(|r| r.rows.iter()) {
        if !values.contains(&row[col]) {
            values.push(row[col].clone());
        }
    }
    values
}

/// The chart of one plot.
pub(crate) fn chart(
    spec: &SweepSpec,
    plot: &PlotSpec,
    header: &[String],
    records: &BTreeMap<usize, PointRecord>,
) -> LineChart {
    let x_col = header
        .iter()
        .position(|h| *h == plot.x)
        .expect("a plot's x is a parameter column");
    let series_col = plot.series.as_ref().map(|k| {
        header
            .iter()
            .position(|h| h == k)
            .expect("a series is a parameter column")
    });
    let panels = spec
        .schemes
        .iter()
        .map(|&s| match series_col {
            None => scheme_panel(s, plot, scheme_points(s, plot, (x_col, None), records)),
            Some(c) => {
                let series = series_values(c, records)
                    .into_iter()
                    .map(|v| {
                        let pts = scheme_points(s, plot, (x_col, Some((c, v.as_str()))), records);
                        (v, pts)
                    })
                    .collect();
                series_panel(s, plot, series)
            }
        })
        .collect();
    let columns = match plot.y {
        PlotQuantity::Asr => Columns::new(&x_column(plot), "asr_bps_hz")
            .with_band("asr_ci95_low_bps_hz", "asr_ci95_high_bps_hz"),
        PlotQuantity::Harvested => Columns::new(&x_column(plot), "harvested_power_mw"),
    };
    LineChart {
        title: format!("{} ({} method)", plot.title, spec.method),
        x_label: plot.x_label.clone(),
        panels,
        columns,
        integer_x: false,
        shared_x: true,
    }
}

/// Draw every plot of the sweep into `dir`; returns the files written.
pub(crate) fn draw(
    dir: &Path,
    spec: &SweepSpec,
    header: &[String],
    records: &BTreeMap<usize, PointRecord>,
) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    for plot in &spec.plots {
        let files = write_figure(&chart(spec, plot, header, records), &dir.join(&plot.name))?;
        written.extend(files);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn least_squares_of_a_line_and_of_noise() {
        let f = least_squares(&[0.0, 1.0, 2.0], &[1.0, 3.0, 5.0]).unwrap();
        assert!((f.slope - 2.0).abs() < 1e-12 && (f.intercept - 1.0).abs() < 1e-12);
        assert!(f.slope_se.unwrap().abs() < 1e-12);
        // By hand: mean 1.5 and 1.5, Sxx = 5, Sxy = 3, slope 0.6, intercept 0.6; residuals
        // 0.4, -1.2, 1.2, -0.4: rss 3.2, s^2 = 1.6, se = sqrt(1.6 / 5).
        let x = [0.0, 1.0, 2.0, 3.0];
        let f = least_squares(&x, &[1.0, 0.0, 3.0, 2.0]).unwrap();
        assert!(
            (f.slope - 0.6).abs() < 1e-12 && (f.intercept - 0.6).abs() < 1e-12,
            "{f:?}"
        );
        assert!(
            (f.slope_se.unwrap() - 0.32f64.sqrt()).abs() < 1e-12,
            "{f:?}"
        );
        assert!(least_squares(&[1.0], &[4.0]).is_none());
        assert!(least_squares(&[1.0, 1.0], &[4.0, 5.0]).is_none());
        assert!(least_squares(&[1.0, 2.0], &[4.0, 5.0])
            .unwrap()
            .slope_se
            .is_none());
    }
}
