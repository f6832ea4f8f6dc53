//! The sweeps of missions/sweeps/ (paper Figs. 5 and 6) run on the figures' mission with the
//! figures' method: each writes its results.csv, manifest.json and plots (with their CSVs,
//! `sweep::plots`) under `sweeps/<name>/`, and its curves and least-squares slopes
//! (with standard errors) go into the measurements.

use super::set::SweepOptions;
use crate::error::{Context, Result};
use crate::link::Scheme;
use crate::mission::Method;
use crate::mission::Mission;
use crate::sweep::plots::{least_squares, x_value, Fit};
use crate::sweep::spec::BaseMission;
use crate::sweep::{RunOptions, Shard, Sweep};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The sweeps of missions/sweeps/ (embedded: `figures` runs them wherever it is started).
pub const SWEEPS: [(&str, &str); 2] = [
    (
        "eve-radius",
        include_str!("../../missions/sweeps/eve-radius.toml"),
    ),
    (
        "eve-distance",
        include_str!("../../missions/sweeps/eve-distance.toml"),
    ),
];

/// One scheme's values of a sweep, by increasing x.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepCurve {
    pub scheme: Scheme,
    pub x: Vec<f64>,
    pub planned_asr_bps_hz: Vec<f64>,
    pub realised_asr_bps_hz: Vec<f64>,
    pub realised_asr_ci95_bps_hz: Vec<[f64; 2]>,
    pub planned_average_harvested_mw: Vec<f64>,
    pub realised_average_harvested_mw: Vec<f64>,
    /// Least-squares lines against x (slope per unit of x, with its standard error).
    pub planned_asr_fit: Option<Fit>,
    pub realised_asr_fit: Option<Fit>,
    pub planned_harvested_fit: Option<Fit>,
    pub realised_harvested_fit: Option<Fit>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepMeasurements {
    pub name: String,
    /// The swept mission key (and component, for a point).
    pub x_key: String,
    pub x_component: Option<usize>,
    pub runs: usize,
    /// The plots drawn (file stems under `sweeps/<name>/`).
    pub plots: Vec<String>,
    pub curves: Vec<SweepCurve>,
}

/// `k` evenly spaced indices of `0..len`, first and last included.
pub fn spaced_indices(len: usize, k: usize) -> Vec<usize> {
    if k >= len || len <= 1 {
        return (0..len).collect();
    }
    let k = k.max(2);
    let mut out: Vec<usize> = (0..k)
        .map(|i| ((i * (len - 1)) as f64 / (k - 1) as f64).round() as usize)
        .collect();
    out.dedup();
    out
}

/// One of the figures' sweeps: an embedded sweep file of missions/sweeps/ run on the figures'
/// mission, with their method, seed, runs and points.
pub struct FigureSweep<'a> {
    pub name: &'a str,
    pub text: &'a str,
    pub mission: &'a Mission,
    pub method: Method,
    pub options: SweepOptions,
    pub seed: u64,
}

impl FigureSweep<'_> {
    /// The sweep file with the figures' mission as its base, their method, and the runs and
    /// points of the options.
    fn sweep(&self) -> Result<Sweep> {
        let (name, mission, sopts) = (self.name, self.mission, self.options);
        let mut table: toml::Table = toml::from_str(self.text).context("an embedded sweep file")?;
        table.remove("mission");
        table.insert(
            "method".into(),
            toml::Value::String(self.method.name().into()),
        );
        table.insert("runs".into(), toml::Value::Integer(sopts.runs as i64));
        table.insert("seed".into(), toml::Value::Integer(self.seed as i64));
        if let (Some(k), Some(toml::Value::Array(params))) =
            (sopts.points, table.get_mut("parameter"))
        {
            for p in params.iter_mut() {
                if let Some(toml::Value::Array(values)) = p.get_mut("values") {
                    let keep = spaced_indices(values.len(), k);
                    *values = keep.into_iter().map(|i| values[i].clone()).collect();
                }
            }
        }
        let text = toml::to_string(&table)?;
        let origin = format!("missions/sweeps/{name}.toml (in figures)");
        let mut sweep = Sweep::from_toml_str(&text, &origin, Path::new("."))?;
        sweep.base = BaseMission {
            table: mission.to_table(),
            origin: format!("the figures' mission {:?}", mission.name),
            set: Vec::new(),
            mission: mission.clone(),
        };
        sweep.spec.mission = Some(format!("(the figures' mission {:?})", mission.name));
        Ok(sweep)
    }

    /// Run the sweep into `dir`; returns the files written and the curves.
    pub fn run(&self, dir: &Path) -> Result<(Vec<PathBuf>, SweepMeasurements)> {
        let (name, sopts) = (self.name, self.options);
        let sweep = self.sweep()?;
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        // This directory is figures' own output: a journal left by an earlier figures run is
        // replaced, not resumed.
        let journal = dir.join(crate::sweep::journal::JOURNAL_FILE);
        if journal.exists() {
            std::fs::remove_file(&journal)
                .with_context(|| format!("removing {}", journal.display()))?;
        }
        let report = crate::sweep::run(
            &sweep,
            &RunOptions {
                shard: Shard::WHOLE,
                out: dir.to_path_buf(),
                resume: false,
                progress: false,
            },
        )?;
        let plot = sweep.spec.plots.first();
        let x_key = plot
            .map(|p| p.x.clone())
            .unwrap_or_else(|| sweep.spec.parameters[0].key.clone());
        let x_component = plot.and_then(|p| p.x_component);
        let curves = read_curves(
            &dir.join(crate::sweep::output::RESULTS_FILE),
            &x_key,
            x_component,
            &sweep.spec.schemes,
        )?;
        Ok((
            report.written,
            SweepMeasurements {
                name: name.into(),
                x_key,
                x_component,
                runs: sopts.runs,
                plots: sweep.spec.plots.iter().map(|p| p.name.clone()).collect(),
                curves,
            },
        ))
    }
}

/// One ok row of results.csv: scheme, x, planned ASR, realised ASR, its CI, planned and
/// realised harvested power.
type Row = (Scheme, f64, f64, f64, [f64; 2], f64, f64);

fn read_rows(results: &Path, x_key: &str, x_component: Option<usize>) -> Result<Vec<Row>> {
    let mut r = csv::Reader::from_path(results)
        .with_context(|| format!("reading {}", results.display()))?;
    let header = r.headers()?.clone();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .with_context(|| format!("{} has no column {name}", results.display()))
    };
    let (cx, cs, co) = (col(x_key)?, col("scheme")?, col("outcome")?);
    let num_cols = [
        col("planned_asr_bps_hz")?,
        col("realised_asr_mean_bps_hz")?,
        col("realised_asr_ci95_low_bps_hz")?,
        col("realised_asr_ci95_high_bps_hz")?,
        col("planned_average_harvested_mw")?,
        col("average_harvested_mw")?,
    ];
    let mut rows = Vec::new();
    for rec in r.records() {
        let rec = rec?;
        let (Some(scheme), Some("ok")) = (rec.get(cs).and_then(Scheme::parse), rec.get(co)) else {
            continue;
        };
        let x = rec.get(cx).and_then(|c| x_value(c, x_component));
        let v: Vec<Option<f64>> = num_cols
            .iter()
            .map(|&i| rec.get(i).and_then(|v| v.parse::<f64>().ok()))
            .collect();
        if let (Some(x), [Some(p), Some(re), Some(lo), Some(hi), Some(ph), Some(h)]) = (x, &v[..]) {
            rows.push((scheme, x, *p, *re, [*lo, *hi], *ph, *h));
        }
    }
    Ok(rows)
}

fn read_curves(
    results: &Path,
    x_key: &str,
    x_component: Option<usize>,
    schemes: &[Scheme],
) -> Result<Vec<SweepCurve>> {
    let rows = read_rows(results, x_key, x_component)?;
    Ok(schemes
        .iter()
        .map(|&s| {
            let mut pts: Vec<&Row> = rows.iter().filter(|r| r.0 == s).collect();
            pts.sort_by(|a, b| a.1.total_cmp(&b.1));
            let x: Vec<f64> = pts.iter().map(|r| r.1).collect();
            let col = |f: fn(&Row) -> f64| pts.iter().map(|r| f(r)).collect::<Vec<f64>>();
            let (planned, realised) = (col(|r| r.2), col(|r| r.3));
            let (planned_h, realised_h) = (col(|r| r.5), col(|r| r.6));
            SweepCurve {
                scheme: s,
                planned_asr_fit: least_squares(&x, &planned),
                realised_asr_fit: least_squares(&x, &realised),
                planned_harvested_fit: least_squares(&x, &planned_h),
                realised_harvested_fit: least_squares(&x, &realised_h),
                realised_asr_ci95_bps_hz: pts.iter().map(|r| r.4).collect(),
                x,
                planned_asr_bps_hz: planned,
                realised_asr_bps_hz: realised,
                planned_average_harvested_mw: planned_h,
                realised_average_harvested_mw: realised_h,
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::spaced_indices;

    #[test]
    fn spaced_indices_keep_the_ends() {
        assert_eq!(spaced_indices(9, 3), vec![0, 4, 8]);
        assert_eq!(spaced_indices(13, 2), vec![0, 12]);
        assert_eq!(spaced_indices(4, 10), vec![0, 1, 2, 3]);
    }
}
