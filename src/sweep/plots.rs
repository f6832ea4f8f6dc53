//! The sweep's `[[plot]]`s, drawn from the rows of results.csv (so a merge draws exactly what
//! an unsharded run draws): for each scheme, the planned value (dashed) and, when the points
//! were flown, the realised Monte Carlo value (solid, with its 95% interval for ASR) against
//! the swept parameter. Error rows are left out of the curves.

use super::evaluate::{column_from_end, PointRecord};
use super::spec::{PlotQuantity, PlotSpec, SweepSpec};
use crate::figures::plot::{scheme_colour, Curve, LineChart, LineKind};
use crate::link::Scheme;
use anyhow::Result;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The x value of a row: the parameter cell (TOML text), or one component of it (also used by
/// [`crate::figures::set`] to read sweep results).
pub fn x_value(cell: &str, component: Option<usize>) -> Option<f64> {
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

fn cell_f64(row: &[String], column: &str) -> Option<f64> {
    column_from_end(row, column)
        .filter(|s| !s.is_empty())
        .and_then(|s| s.parse().ok())
}

/// The chart of one plot.
pub fn chart(
    spec: &SweepSpec,
    plot: &PlotSpec,
    header: &[String],
    records: &BTreeMap<usize, PointRecord>,
) -> LineChart {
    let x_col = header
        .iter()
        .position(|h| *h == plot.x)
        .expect("a plot's x is a parameter column");
    let (planned_col, realised_col, y_label) = match plot.y {
        PlotQuantity::Asr => (
            "planned_asr_bps_hz",
            "realised_asr_mean_bps_hz",
            "average secrecy rate (bits/s/Hz)",
        ),
        PlotQuantity::Harvested => (
            "planned_average_harvested_mw",
            "average_harvested_mw",
            "average harvested power (mW)",
        ),
    };
    let mut curves = Vec::new();
    for &scheme in &spec.schemes {
        let rows: Vec<&Vec<String>> = records
            .values()
            .flat_map(|r| r.rows.iter())
            .filter(|row| {
                column_from_end(row, "scheme").and_then(Scheme::parse) == Some(scheme)
                    && column_from_end(row, "outcome") == Some("ok")
            })
            .collect();
        let mut planned = Vec::new();
        let mut realised = Vec::new();
        let mut intervals = Vec::new();
        for row in rows {
            let Some(x) = x_value(&row[x_col], plot.x_component) else {
                continue;
            };
            if let Some(y) = cell_f64(row, planned_col) {
                planned.push((x, y));
            }
            if let Some(y) = cell_f64(row, realised_col) {
                realised.push((x, y));
                if plot.y == PlotQuantity::Asr {
                    if let (Some(lo), Some(hi)) = (
                        cell_f64(row, "realised_asr_ci95_low_bps_hz"),
                        cell_f64(row, "realised_asr_ci95_high_bps_hz"),
                    ) {
                        intervals.push((x, lo, hi));
                    }
                }
            }
        }
        for v in [&mut planned, &mut realised] {
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        let colour = scheme_colour(scheme);
        if !realised.is_empty() {
            curves.push(Curve {
                label: match plot.y {
                    PlotQuantity::Asr => format!("{} realised (mean, 95% CI)", scheme.name()),
                    PlotQuantity::Harvested => format!("{} realised (mean)", scheme.name()),
                },
                colour,
                line: LineKind::Solid,
                points: realised,
                intervals,
            });
        }
        if !planned.is_empty() {
            curves.push(Curve {
                label: match plot.y {
                    PlotQuantity::Asr => format!("{} planned (worst case)", scheme.name()),
                    PlotQuantity::Harvested => format!("{} planned", scheme.name()),
                },
                colour,
                line: LineKind::Dashed,
                points: planned,
                intervals: Vec::new(),
            });
        }
    }
    LineChart {
        title: format!("{} ({} method)", plot.title, spec.method),
        x_label: plot.x_label.clone(),
        y_label: y_label.into(),
        curves,
        y_from_zero: true,
    }
}

/// Draw every plot of the sweep into `dir`; returns the files written.
pub fn draw(
    dir: &Path,
    spec: &SweepSpec,
    header: &[String],
    records: &BTreeMap<usize, PointRecord>,
) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    for plot in &spec.plots {
        let files = chart(spec, plot, header, records).write(&dir.join(&plot.name))?;
        written.extend(files);
    }
    Ok(written)
}
