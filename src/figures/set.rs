//! The figure set of one mission (`uavsim figures`): every plot of the paper's Section VI and
//! two Monte Carlo figures it lacks, as SVG and PNG, plus `measurements.json` with the numbers
//! behind the paper's claims (docs/results.md).
//!
//! Everything plotted comes from the library: the plans of [`plan_scheme`] with the given
//! method (ASR per iteration from `SchemePlan.history`, the design's P_S, P_J, zeta, q_S, q_J),
//! the per-slot values of [`LinkModel`] (`secrecy_rate`, `secrecy_energy_efficiency`,
//! `harvested_power_efficiency`), the Monte Carlo of [`montecarlo::simulate`] (realised ASR
//! per run, sampled true eavesdroppers) and [`montecarlo::slot_secrecy_outage`], and the
//! sweeps of missions/sweeps/ run through [`crate::sweep::run`] on this mission as base.
//!
//! Time axis: slot n (0-based) is drawn at `t = n dt`, `dt = T / N`.

use super::plot::{scheme_colour, write_figure, Curve, LineChart, LineKind, MapChart, MapItem};
use crate::channel::ChannelMode;
use crate::link::{LinkModel, Scheme};
use crate::mission::Method;
use crate::mission::Mission;
use crate::plan::{plan_scheme, PlanStatus, SchemePlan};
use crate::sim::montecarlo::{self, MonteCarlo};
use crate::sweep::spec::BaseMission;
use crate::sweep::{RunOptions, Shard, Sweep};
use anyhow::{Context, Result};
use plotters::style::RGBColor;
use rayon::prelude::*;
use serde::Serialize;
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

/// Most sampled true eavesdroppers drawn on a trajectory figure.
pub const MAX_DRAWN_EAVESDROPPERS: usize = 300;
/// Bins of the realised-ASR histogram.
pub const HISTOGRAM_BINS: usize = 30;

/// How the sweeps are run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SweepOptions {
    /// Monte Carlo runs per point.
    pub runs: usize,
    /// Keep this many evenly spaced values of each swept parameter (first and last included);
    /// `None` keeps them all.
    pub points: Option<usize>,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Options {
    pub out: PathBuf,
    /// Monte Carlo runs per scheme.
    pub runs: usize,
    pub seed: u64,
    /// `None`: no sweep figures.
    pub sweeps: Option<SweepOptions>,
}

/// One scheme's numbers behind the paper's claims.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SchemeMeasurements {
    pub scheme: Scheme,
    pub planner_status: PlanStatus,
    pub iterations: usize,
    /// Planned (worst-case bound) ASR of the method's plan (bits/s/Hz).
    pub planned_asr_bps_hz: f64,
    /// Planned ASR of the baseline (initial point) (bits/s/Hz).
    pub baseline_planned_asr_bps_hz: f64,
    pub realised_asr_mean_bps_hz: f64,
    pub realised_asr_ci95_bps_hz: [f64; 2],
    pub secrecy_outage_probability: Option<f64>,
    /// Planned ISR of the first and the last slot (bits/s/Hz).
    pub isr_first_slot_bps_hz: f64,
    pub isr_last_slot_bps_hz: f64,
    /// Leading and trailing slots with zero planned ISR.
    pub zero_isr_slots_at_start: usize,
    pub zero_isr_slots_at_end: usize,
    /// Mean over slots of `E_H / (P_S + P_J)` ([`LinkModel::harvested_power_efficiency`]).
    pub mean_harvested_power_efficiency: f64,
    pub planned_average_harvested_mw: f64,
    pub realised_average_harvested_mw: f64,
}

/// One scheme's curve of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepCurve {
    pub scheme: Scheme,
    pub x: Vec<f64>,
    pub planned_asr_bps_hz: Vec<f64>,
    pub realised_asr_bps_hz: Vec<f64>,
    pub realised_average_harvested_mw: Vec<f64>,
    /// Least-squares slope of the realised ASR against x (bits/s/Hz per length unit).
    pub realised_asr_slope: f64,
    /// Least-squares slope of the planned ASR against x.
    pub planned_asr_slope: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepMeasurements {
    pub name: String,
    /// The swept mission key (and component, for a point).
    pub x_key: String,
    pub x_component: Option<usize>,
    pub runs: usize,
    pub curves: Vec<SweepCurve>,
}

/// The numbers of docs/results.md, written as `measurements.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measurements {
    pub mission: String,
    pub method: Method,
    pub slots: usize,
    pub runs: usize,
    pub seed: u64,
    pub schemes: Vec<SchemeMeasurements>,
    pub sweeps: Vec<SweepMeasurements>,
}

/// What `figures` did.
#[derive(Debug, Clone)]
pub struct Report {
    pub written: Vec<PathBuf>,
    pub measurements: Measurements,
}

fn slot_times(m: &Mission) -> Vec<f64> {
    let dt = m.slot_s();
    (0..m.time.slots).map(|n| n as f64 * dt).collect()
}

fn series(times: &[f64], values: impl IntoIterator<Item = f64>) -> Vec<(f64, f64)> {
    times.iter().copied().zip(values).collect()
}

fn curve(label: String, scheme: Scheme, line: LineKind, points: Vec<(f64, f64)>) -> Curve {
    Curve {
        label,
        colour: scheme_colour(scheme),
        line,
        points,
        intervals: Vec::new(),
    }
}

const TIME_LABEL: &str = "time t (s)";

/// Plan every scheme with `method` (in parallel, results in scheme order).
fn plan_all(m: &Mission, method: Method) -> Result<Vec<SchemePlan>> {
    Scheme::all()
        .par_iter()
        .map(|&s| {
            plan_scheme(m, s, method)
                .with_context(|| format!("planning {s} with the {method} method"))
        })
        .collect()
}

/// Draw the figure set of `mission` planned with `method` into `opts.out`.
pub fn make(mission: &Mission, method: Method, opts: &Options) -> Result<Report> {
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("creating {}", opts.out.display()))?;
    let plans = plan_all(mission, method)?;
    let baselines = if method == Method::Baseline {
        plans.clone()
    } else {
        plan_all(mission, Method::Baseline)?
    };
    let mc = montecarlo::simulate(
        mission,
        &plans,
        montecarlo::MonteCarloOptions {
            runs: opts.runs,
            seed: opts.seed,
            mode: ChannelMode::Stochastic,
            rates: mission.simulation.rates,
        },
        false,
    );
    let link = mission.link_model();
    let times = slot_times(mission);
    let tag = format!("{method} method");
    let mut written = Vec::new();
    let mut put = |stem: &str, chart: &LineChart| -> Result<()> {
        written.extend(chart.write(&opts.out.join(stem))?);
        Ok(())
    };

    // ASR against iteration: the kept iterate's ASR at the end of each iteration.
    put(
        "asr-vs-iteration",
        &LineChart {
            title: format!("Planned ASR against iteration ({tag})"),
            x_label: "iteration of Algorithm 1 (0 = initial point)".into(),
            y_label: "ASR, worst-case bound (bits/s/Hz)".into(),
            y_from_zero: true,
            curves: plans
                .iter()
                .map(|p| {
                    let mut pts: Vec<(f64, f64)> = Vec::new();
                    for h in &p.history {
                        let x = h.iteration as f64;
                        match pts.last_mut() {
                            Some(last) if last.0 == x => last.1 = h.asr_bps_hz,
                            _ => pts.push((x, h.asr_bps_hz)),
                        }
                    }
                    curve(p.scheme.name().into(), p.scheme, LineKind::Solid, pts)
                })
                .collect(),
        },
    )?;

    // ISR against time, optimised and baseline.
    let isr_curves = plans
        .iter()
        .zip(&baselines)
        .flat_map(|(p, b)| {
            [
                curve(
                    format!("{} {}", p.scheme, method),
                    p.scheme,
                    LineKind::Line,
                    series(
                        &times,
                        p.design
                            .slot_iter()
                            .map(|s| link.secrecy_rate(p.scheme, &s)),
                    ),
                ),
                curve(
                    format!("{} baseline", b.scheme),
                    b.scheme,
                    LineKind::DashedLine,
                    series(
                        &times,
                        b.design
                            .slot_iter()
                            .map(|s| link.secrecy_rate(b.scheme, &s)),
                    ),
                ),
            ]
        })
        .collect();
    put(
        "isr-vs-time",
        &LineChart {
            title: format!("Instantaneous secrecy rate ({tag} and baseline)"),
            x_label: TIME_LABEL.into(),
            y_label: "ISR [I_M - I_E_max]+ (bits/s/Hz)".into(),
            y_from_zero: true,
            curves: isr_curves,
        },
    )?;

    // Secrecy energy efficiency, powers, zeta, harvested power efficiency against time.
    let per_slot = |f: &dyn Fn(&SchemePlan, &crate::link::SlotDesign) -> f64| -> Vec<Curve> {
        plans
            .iter()
            .map(|p| {
                curve(
                    p.scheme.name().into(),
                    p.scheme,
                    LineKind::Line,
                    series(&times, p.design.slot_iter().map(|s| f(p, &s))),
                )
            })
            .collect()
    };
    put(
        "see-vs-time",
        &LineChart {
            title: format!("Instantaneous secrecy energy efficiency ({tag})"),
            x_label: TIME_LABEL.into(),
            y_label: "ISR / (P_S + P_J) (bits/s/Hz per mW)".into(),
            y_from_zero: true,
            curves: per_slot(&|p, s| link.secrecy_energy_efficiency(p.scheme, s)),
        },
    )?;
    let mut power_curves = Vec::new();
    for p in &plans {
        power_curves.push(curve(
            format!("{} P_S", p.scheme),
            p.scheme,
            LineKind::Line,
            series(&times, p.design.p_s_mw.iter().copied()),
        ));
        if p.scheme.has_jammer() {
            power_curves.push(curve(
                format!("{} P_J", p.scheme),
                p.scheme,
                LineKind::DashedLine,
                series(&times, p.design.p_j_mw.iter().copied()),
            ));
        }
    }
    put(
        "power-vs-time",
        &LineChart {
            title: format!("Source power P_S (solid) and jammer power P_J (dashed) ({tag})"),
            x_label: TIME_LABEL.into(),
            y_label: "transmit power (mW)".into(),
            y_from_zero: true,
            curves: power_curves,
        },
    )?;
    put(
        "zeta-vs-time",
        &LineChart {
            title: format!("Power-splitting ratio ({tag})"),
            x_label: TIME_LABEL.into(),
            y_label: "zeta (fraction of power to the decoder)".into(),
            y_from_zero: true,
            curves: per_slot(&|_, s| s.zeta),
        },
    )?;
    put(
        "hpe-vs-time",
        &LineChart {
            title: format!("Harvested power efficiency ({tag})"),
            x_label: TIME_LABEL.into(),
            y_label: "E_H / (P_S + P_J) (dimensionless)".into(),
            y_from_zero: true,
            curves: per_slot(&|p, s| link.harvested_power_efficiency(p.scheme, s)),
        },
    )?;

    // Monte Carlo: realised ASR histogram and per-slot secrecy outage.
    put("asr-histogram", &asr_histogram(&plans, &mc, &tag))?;
    let outage_curves = plans
        .iter()
        .map(|p| {
            let flight = crate::sim::flight::Flight::new(
                mission,
                p.scheme,
                &p.design,
                &p.codes(),
                mission.simulation.rates,
                crate::channel::Channel::new(mission, ChannelMode::Stochastic),
            );
            let outage = montecarlo::slot_secrecy_outage(&flight, mc.summary.runs, opts.seed);
            let pts = times
                .iter()
                .zip(outage)
                .filter_map(|(&t, o)| o.map(|o| (t, o)))
                .collect();
            curve(p.scheme.name().into(), p.scheme, LineKind::Line, pts)
        })
        .collect();
    put(
        "secrecy-outage-vs-time",
        &LineChart {
            title: format!(
                "Secrecy outage probability per slot, {} runs ({tag})",
                mc.summary.runs
            ),
            x_label: format!("{TIME_LABEL} (transmitting slots only)"),
            y_label: "P(I_E >= I_M) over runs".into(),
            y_from_zero: true,
            curves: outage_curves,
        },
    )?;

    // Trajectories, one figure per scheme.
    for p in &plans {
        let map = trajectory_map(mission, p, &mc, &tag);
        let stem = opts.out.join(format!(
            "trajectories-{}",
            p.scheme.name().to_ascii_lowercase()
        ));
        written.extend(write_figure(&map, &stem)?);
    }

    // Sweeps on this mission.
    let mut sweeps = Vec::new();
    if let Some(sopts) = opts.sweeps {
        for (name, text) in SWEEPS {
            let dir = opts.out.join("sweeps").join(name);
            let (files, meas) = run_sweep(name, text, mission, method, sopts, opts.seed, &dir)?;
            written.extend(files);
            sweeps.push(meas);
        }
    }

    let measurements = Measurements {
        mission: mission.name.clone(),
        method,
        slots: mission.time.slots,
        runs: mc.summary.runs,
        seed: opts.seed,
        schemes: scheme_measurements(&link, &plans, &baselines, &mc),
        sweeps,
    };
    let path = opts.out.join("measurements.json");
    crate::output::write_json(&path, &measurements)?;
    written.push(path);
    Ok(Report {
        written,
        measurements,
    })
}

fn scheme_measurements(
    link: &LinkModel,
    plans: &[SchemePlan],
    baselines: &[SchemePlan],
    mc: &MonteCarlo,
) -> Vec<SchemeMeasurements> {
    plans
        .iter()
        .zip(baselines)
        .zip(&mc.summary.schemes)
        .map(|((p, b), s)| {
            let isr: Vec<f64> = p
                .design
                .slot_iter()
                .map(|d| link.secrecy_rate(p.scheme, &d))
                .collect();
            let hpe = crate::link::average(
                p.design
                    .slot_iter()
                    .map(|d| link.harvested_power_efficiency(p.scheme, &d)),
            );
            SchemeMeasurements {
                scheme: p.scheme,
                planner_status: p.status,
                iterations: p.iterations,
                planned_asr_bps_hz: p.asr_bps_hz,
                baseline_planned_asr_bps_hz: b.asr_bps_hz,
                realised_asr_mean_bps_hz: s.realised_asr_mean_bps_hz,
                realised_asr_ci95_bps_hz: s.realised_asr_ci95_bps_hz,
                secrecy_outage_probability: s.secrecy_outage_probability,
                isr_first_slot_bps_hz: isr.first().copied().unwrap_or(0.0),
                isr_last_slot_bps_hz: isr.last().copied().unwrap_or(0.0),
                zero_isr_slots_at_start: isr.iter().take_while(|&&v| v <= 0.0).count(),
                zero_isr_slots_at_end: isr.iter().rev().take_while(|&&v| v <= 0.0).count(),
                mean_harvested_power_efficiency: hpe,
                planned_average_harvested_mw: s.planned_average_harvested_mw,
                realised_average_harvested_mw: s.average_harvested_mw,
            }
        })
        .collect()
}

/// Step outlines of the realised ASR per run, on common bins, with each scheme's planned ASR
/// as a dashed vertical line.
fn asr_histogram(plans: &[SchemePlan], mc: &MonteCarlo, tag: &str) -> LineChart {
    let all: Vec<f64> = mc
        .runs
        .iter()
        .flat_map(|(_, o)| o.iter().map(|o| o.asr_bps_hz))
        .chain(plans.iter().map(|p| p.asr_bps_hz))
        .collect();
    let lo = all.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = all.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let width = if hi > lo {
        (hi - lo) / HISTOGRAM_BINS as f64
    } else {
        1e-3
    };
    let mut curves = Vec::new();
    let mut top: f64 = 0.0;
    for (scheme, outcomes) in &mc.runs {
        let mut counts = vec![0usize; HISTOGRAM_BINS];
        for o in outcomes {
            let k = (((o.asr_bps_hz - lo) / width) as usize).min(HISTOGRAM_BINS - 1);
            counts[k] += 1;
        }
        let n = outcomes.len().max(1) as f64;
        let mut pts = vec![(lo, 0.0)];
        for (k, &c) in counts.iter().enumerate() {
            let share = c as f64 / n;
            top = top.max(share);
            pts.push((lo + k as f64 * width, share));
            pts.push((lo + (k + 1) as f64 * width, share));
        }
        pts.push((lo + HISTOGRAM_BINS as f64 * width, 0.0));
        curves.push(curve(
            format!("{scheme} realised"),
            *scheme,
            LineKind::Line,
            pts,
        ));
    }
    for p in plans {
        curves.push(curve(
            format!("{} planned (worst case)", p.scheme),
            p.scheme,
            LineKind::DashedLine,
            vec![(p.asr_bps_hz, 0.0), (p.asr_bps_hz, top)],
        ));
    }
    LineChart {
        title: format!(
            "Realised ASR over {} Monte Carlo runs ({tag})",
            mc.summary.runs
        ),
        x_label: "realised ASR of a run (bits/s/Hz)".into(),
        y_label: "share of runs per bin".into(),
        y_from_zero: true,
        curves,
    }
}

const DESTINATION_COLOUR: RGBColor = RGBColor(0, 0, 0);
const EVE_COLOUR: RGBColor = RGBColor(204, 121, 167);
const SAMPLE_COLOUR: RGBColor = RGBColor(150, 150, 150);
const ZONE_COLOUR: RGBColor = RGBColor(190, 190, 190);

fn trajectory_map(m: &Mission, p: &SchemePlan, mc: &MonteCarlo, tag: &str) -> MapChart {
    let colour = scheme_colour(p.scheme);
    let xy = |v: &crate::geom::Vec2| (v.x, v.y);
    let mut items = vec![MapItem::Route {
        label: "S (source), start = big dot".into(),
        colour,
        dashed: false,
        points: p.design.q_s.iter().map(xy).collect(),
    }];
    if p.scheme.has_jammer() {
        items.push(MapItem::Route {
            label: "J (jammer), start = big dot".into(),
            colour,
            dashed: true,
            points: p.design.q_j.iter().map(xy).collect(),
        });
    }
    let samples: Vec<(f64, f64)> = mc
        .runs
        .iter()
        .find(|(s, _)| *s == p.scheme)
        .map(|(_, o)| {
            o.iter()
                .take(MAX_DRAWN_EAVESDROPPERS)
                .map(|o| (o.eve_x, o.eve_y))
                .collect()
        })
        .unwrap_or_default();
    items.extend([
        MapItem::Scatter {
            label: format!("sampled true E ({})", samples.len()),
            colour: SAMPLE_COLOUR,
            points: samples,
        },
        MapItem::Circle {
            label: format!("E's disc, R_E = {}", m.geometry.eve_radius),
            colour: EVE_COLOUR,
            dashed: true,
            centre: xy(&m.geometry.eve_estimate),
            radius: m.geometry.eve_radius,
        },
        MapItem::Marker {
            label: "estimated E (w_E_hat)".into(),
            colour: EVE_COLOUR,
            point: xy(&m.geometry.eve_estimate),
        },
        MapItem::Marker {
            label: "D (destination)".into(),
            colour: DESTINATION_COLOUR,
            point: xy(&m.geometry.destination),
        },
        MapItem::Circle {
            label: "flying zone".into(),
            colour: ZONE_COLOUR,
            dashed: false,
            centre: xy(&m.geometry.destination),
            radius: m.geometry.zone_radius,
        },
    ]);
    MapChart {
        title: format!("{} trajectories ({tag})", p.scheme),
        x_label: "x (length units)".into(),
        y_label: "y (length units)".into(),
        items,
    }
}

/// `k` evenly spaced indices of `0..len`, first and last included.
fn spaced_indices(len: usize, k: usize) -> Vec<usize> {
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

/// Run one sweep of missions/sweeps/ with `mission` as its base mission, `method`, and the
/// runs and points of `sopts`, into `dir`; returns the files written (the sweep's results,
/// manifest and plots) and the curves.
fn run_sweep(
    name: &str,
    text: &str,
    mission: &Mission,
    method: Method,
    sopts: SweepOptions,
    seed: u64,
    dir: &Path,
) -> Result<(Vec<PathBuf>, SweepMeasurements)> {
    let mut table: toml::Table = toml::from_str(text).context("an embedded sweep file")?;
    table.remove("mission");
    table.insert("method".into(), toml::Value::String(method.name().into()));
    table.insert("runs".into(), toml::Value::Integer(sopts.runs as i64));
    table.insert("seed".into(), toml::Value::Integer(seed as i64));
    if let (Some(k), Some(toml::Value::Array(params))) = (sopts.points, table.get_mut("parameter"))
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
    let curves = read_sweep_curves(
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
            curves,
        },
    ))
}

/// Least-squares slope of y against x (0 for fewer than two distinct x).
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    if x.len() < 2 {
        return 0.0;
    }
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    if sxx > 0.0 {
        sxy / sxx
    } else {
        0.0
    }
}

fn read_sweep_curves(
    results: &Path,
    x_key: &str,
    x_component: Option<usize>,
    schemes: &[Scheme],
) -> Result<Vec<SweepCurve>> {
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
    let (cp, cr, ch) = (
        col("planned_asr_bps_hz")?,
        col("realised_asr_mean_bps_hz")?,
        col("average_harvested_mw")?,
    );
    let mut rows: Vec<(Scheme, f64, f64, f64, f64)> = Vec::new();
    for rec in r.records() {
        let rec = rec?;
        let num = |i: usize| rec.get(i).and_then(|v| v.parse::<f64>().ok());
        let (Some(scheme), Some("ok")) = (rec.get(cs).and_then(Scheme::parse), rec.get(co)) else {
            continue;
        };
        let x = rec
            .get(cx)
            .and_then(|c| crate::sweep::plots::x_value(c, x_component));
        if let (Some(x), Some(p), Some(re), Some(h)) = (x, num(cp), num(cr), num(ch)) {
            rows.push((scheme, x, p, re, h));
        }
    }
    Ok(schemes
        .iter()
        .map(|&s| {
            let mut pts: Vec<_> = rows.iter().filter(|r| r.0 == s).collect();
            pts.sort_by(|a, b| a.1.total_cmp(&b.1));
            let x: Vec<f64> = pts.iter().map(|r| r.1).collect();
            let planned: Vec<f64> = pts.iter().map(|r| r.2).collect();
            let realised: Vec<f64> = pts.iter().map(|r| r.3).collect();
            SweepCurve {
                scheme: s,
                realised_asr_slope: slope(&x, &realised),
                planned_asr_slope: slope(&x, &planned),
                x,
                planned_asr_bps_hz: planned,
                realised_asr_bps_hz: realised,
                realised_average_harvested_mw: pts.iter().map(|r| r.4).collect(),
            }
        })
        .collect())
}

impl Measurements {
    /// The measurements as a short text table.
    pub fn to_text(&self) -> String {
        use std::fmt::Write as _;
        let mut s = String::new();
        let _ = writeln!(
            s,
            "mission {:?}, {} method, N = {}, {} runs, seed {}",
            self.mission, self.method, self.slots, self.runs, self.seed
        );
        let _ = writeln!(
            s,
            "{:<6} {:>9} {:>9} {:>9} {:>10} {:>10} {:>8}",
            "scheme", "planned", "baseline", "realised", "ISR first", "ISR last", "HPE"
        );
        for m in &self.schemes {
            let _ = writeln!(
                s,
                "{:<6} {:>9.4} {:>9.4} {:>9.4} {:>10.4} {:>10.4} {:>7.2}%",
                m.scheme.name(),
                m.planned_asr_bps_hz,
                m.baseline_planned_asr_bps_hz,
                m.realised_asr_mean_bps_hz,
                m.isr_first_slot_bps_hz,
                m.isr_last_slot_bps_hz,
                100.0 * m.mean_harvested_power_efficiency
            );
        }
        for sw in &self.sweeps {
            for c in &sw.curves {
                let _ = writeln!(
                    s,
                    "sweep {} {}: realised ASR slope {:.4}, planned ASR slope {:.4} (bits/s/Hz per unit)",
                    sw.name, c.scheme, c.realised_asr_slope, c.planned_asr_slope
                );
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spaced_indices_keep_the_ends() {
        assert_eq!(spaced_indices(9, 3), vec![0, 4, 8]);
        assert_eq!(spaced_indices(13, 2), vec![0, 12]);
        assert_eq!(spaced_indices(4, 10), vec![0, 1, 2, 3]);
    }

    #[test]
    fn slope_of_a_line() {
        assert!((slope(&[0.0, 1.0, 2.0], &[1.0, 3.0, 5.0]) - 2.0).abs() < 1e-12);
        assert_eq!(slope(&[1.0], &[4.0]), 0.0);
    }
}
