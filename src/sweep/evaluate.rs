//! Evaluating one point: plan each scheme with the sweep's method ([`plan_scheme`]), fly the
//! plan `runs` times on the point's channel ([`crate::sim::montecarlo`]: the channel is calibrated
//! once per point from the point seed, run `r` draws from the stream of (point seed, r)), and
//! turn the outcome into its rows of results.csv and timings.csv.
//!
//! A point never fails the sweep: an invalid mission, a planner error or a panic inside the
//! planner or simulator becomes a row with `outcome = error` and the message in `error`.
//! A planner that ends with `solver-failure` still returns its last good iterate, which is
//! flown: the row is `ok` with that `planner_status`.

use super::grid::Point;
use super::spec::SweepSpec;
use crate::channel::Channel;
use crate::link::{average, Scheme};
use crate::mission::Method;
use crate::mission::Mission;
use crate::plan::plan_scheme;
use crate::plan_file::SchemePlan;
use crate::sim::flight::Flight;
use crate::sim::montecarlo::{run_flight, summarise_scheme};
use indicatif::ProgressBar;
use serde::{Deserialize, Serialize};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::Instant;

/// The columns of results.csv after `point` and the parameter columns.
pub const RESULT_COLUMNS: [&str; 22] = [
    "scheme",
    "method",
    "rates",
    "runs",
    "seed",
    "outcome",
    "planner_status",
    "iterations",
    "planned_asr_bps_hz",
    "smooth_objective_bps_hz",
    "planned_average_harvested_mw",
    "audit_max_violation",
    "realised_asr_mean_bps_hz",
    "realised_asr_ci95_low_bps_hz",
    "realised_asr_ci95_high_bps_hz",
    "connection_outage_probability",
    "secrecy_outage_probability",
    "eh_outage_probability",
    "average_harvested_mw",
    "predicted_delivered_asr_bps_hz",
    "backoff_delivered_asr_bps_hz",
    "error",
];

/// The columns of timings.csv (wall-clock seconds: not deterministic).
pub const TIMING_COLUMNS: [&str; 4] = ["point", "scheme", "plan_seconds", "fly_seconds"];

/// The header of results.csv for a sweep: `point`, one column per parameter key, then
/// [`RESULT_COLUMNS`].
pub fn results_header(spec: &SweepSpec) -> Vec<String> {
    std::iter::once("point".to_string())
        .chain(spec.parameters.iter().map(|p| p.key.clone()))
        .chain(RESULT_COLUMNS.iter().map(|c| c.to_string()))
        .collect()
}

/// A finished point: its rows, formatted, as journaled and written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointRecord {
    pub point: usize,
    /// One row of results.csv per scheme, in scheme order.
    pub rows: Vec<Vec<String>>,
    /// One row of timings.csv per scheme.
    pub timings: Vec<Vec<String>>,
}

impl PointRecord {
    /// How many of the point's rows are error rows.
    pub fn failed_rows(&self) -> usize {
        self.rows
            .iter()
            .filter(|r| column_from_end(r, "outcome") == Some("error"))
            .count()
    }
}

/// The cell of `row` under one of [`RESULT_COLUMNS`] (counted from the end, so it does not
/// depend on the number of parameter columns).
pub fn column_from_end<'a>(row: &'a [String], column: &str) -> Option<&'a str> {
    let pos = RESULT_COLUMNS.iter().position(|c| *c == column)?;
    let from_end = RESULT_COLUMNS.len() - pos;
    row.len().checked_sub(from_end).map(|i| row[i].as_str())
}

/// The Monte Carlo summary of a flown plan (the realised columns).
#[derive(Debug, Clone, PartialEq)]
pub struct Realised {
    pub asr_mean_bps_hz: f64,
    pub asr_ci95_bps_hz: (f64, f64),
    /// `None` when the plan transmits in no slot (the probability is undefined).
    pub connection_outage_probability: Option<f64>,
    /// `None` when the plan transmits in no slot (the probability is undefined).
    pub secrecy_outage_probability: Option<f64>,
    pub eh_outage_probability: f64,
    pub average_harvested_mw: f64,
}

/// What happened to one scheme at one point.
#[derive(Debug, Clone)]
struct SchemeOutcome {
    scheme: Scheme,
    plan: Option<SchemePlan>,
    realised: Option<Realised>,
    error: Option<String>,
    plan_seconds: f64,
    fly_seconds: f64,
}

/// Run `f`, turning a panic into an error message.
fn guarded<T>(what: &str, f: impl FnOnce() -> crate::error::Result<T>) -> Result<T, String> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(format!("{what}: {e:#}")),
        Err(panic) => {
            let msg = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "(no message)".into());
            Err(format!("{what} panicked: {msg}"))
        }
    }
}

/// Fly `plan` on `mission` (its `simulation.runs`, `simulation.seed` and `simulation.rates`)
/// over `channel`.
fn fly(mission: &Mission, plan: &SchemePlan, channel: Channel) -> Realised {
    let rates = mission.simulation.rates;
    let flight = Flight::of_plan(mission, plan, rates, channel);
    let outcomes = run_flight(
        &flight,
        mission.simulation.runs,
        mission.simulation.seed,
        &ProgressBar::hidden(),
    );
    let s = summarise_scheme(&flight, Some(plan.method), &outcomes);
    Realised {
        asr_mean_bps_hz: s.realised_asr_mean_bps_hz,
        asr_ci95_bps_hz: (s.realised_asr_ci95_bps_hz[0], s.realised_asr_ci95_bps_hz[1]),
        connection_outage_probability: s.connection_outage_probability,
        secrecy_outage_probability: s.secrecy_outage_probability,
        eh_outage_probability: s.eh_outage_probability,
        average_harvested_mw: s.average_harvested_mw,
    }
}

/// Plan and fly one scheme; `channel` is the point's channel (or why it could not be made).
fn evaluate_scheme(
    mission: &Mission,
    scheme: Scheme,
    method: Method,
    channel: &Result<Channel, String>,
) -> SchemeOutcome {
    let started = Instant::now();
    let plan = guarded("planner", || plan_scheme(mission, scheme, method));
    let plan_seconds = started.elapsed().as_secs_f64();
    let mut out = SchemeOutcome {
        scheme,
        plan: None,
        realised: None,
        error: None,
        plan_seconds,
        fly_seconds: 0.0,
    };
    match (plan, channel) {
        (Err(e), _) => out.error = Some(e),
        (Ok(plan), Err(e)) => {
            out.error = Some(e.clone());
            out.plan = Some(plan);
        }
        (Ok(plan), Ok(channel)) => {
            let started = Instant::now();
            match guarded("simulator", || Ok(fly(mission, &plan, *channel))) {
                Ok(r) => out.realised = Some(r),
                Err(e) => out.error = Some(e),
            }
            out.fly_seconds = started.elapsed().as_secs_f64();
            out.plan = Some(plan);
        }
    }
    out
}

/// The outcomes of every scheme at a valid point: the channel is calibrated once (its time
/// is counted in the first scheme's `fly_seconds`), then each scheme is planned and flown.
fn evaluate_mission(spec: &SweepSpec, mission: &Mission) -> Vec<SchemeOutcome> {
    let started = Instant::now();
    let channel = guarded("channel", || Ok(Channel::new(mission, spec.channel)));
    let calibration_seconds = started.elapsed().as_secs_f64();
    let mut outcomes: Vec<SchemeOutcome> = spec
        .schemes
        .iter()
        .map(|&scheme| evaluate_scheme(mission, scheme, mission.planner.method, &channel))
        .collect();
    if let Some(first) = outcomes.first_mut() {
        first.fly_seconds += calibration_seconds;
    }
    outcomes
}

/// A number for a CSV cell: the shortest text that parses back to the same `f64`, in
/// exponent form outside [1e-4, 1e15) (so tiny audit violations stay short).
pub fn num(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// One line, for a CSV cell.
fn one_line(s: &str) -> String {
    s.replace(['\r', '\n'], " | ")
}

/// Evaluate a point: every scheme of the sweep, in scheme order.
pub fn evaluate(spec: &SweepSpec, point: &Point) -> PointRecord {
    let outcomes: Vec<SchemeOutcome> = match &point.mission {
        Err(e) => spec
            .schemes
            .iter()
            .map(|&scheme| SchemeOutcome {
                scheme,
                plan: None,
                realised: None,
                error: Some(format!("invalid mission: {e}")),
                plan_seconds: 0.0,
                fly_seconds: 0.0,
            })
            .collect(),
        Ok(m) => evaluate_mission(spec, m),
    };
    // The point's own settings, or the sweep's where its mission is invalid.
    let (method, runs, rates) = match &point.mission {
        Ok(m) => (m.planner.method, m.simulation.runs, m.simulation.rates),
        Err(_) => (spec.method, spec.runs, spec.rates),
    };
    let rows = outcomes
        .iter()
        .map(|o| {
            let mut row = vec![point.index.to_string()];
            row.extend(point.values.iter().map(|v| v.to_string()));
            row.push(o.scheme.name().into());
            row.push(method.name().into());
            row.push(rates.name().into());
            row.push(runs.to_string());
            row.push(point.seed.to_string());
            row.push(if o.error.is_some() { "error" } else { "ok" }.into());
            match &o.plan {
                Some(p) => {
                    let status = serde_json::to_value(p.status)
                        .ok()
                        .and_then(|v| v.as_str().map(str::to_string))
                        .unwrap_or_default();
                    row.push(status);
                    row.push(p.iterations.to_string());
                    row.push(num(p.asr_bps_hz));
                    row.push(num(p.smooth_objective_bps_hz));
                    row.push(num(average(p.harvested_mw.iter().copied())));
                    row.push(num(p.audit.max_violation));
                }
                None => row.extend(std::iter::repeat_n(String::new(), 6)),
            }
            match &o.realised {
                Some(r) => {
                    row.push(num(r.asr_mean_bps_hz));
                    row.push(num(r.asr_ci95_bps_hz.0));
                    row.push(num(r.asr_ci95_bps_hz.1));
                    row.push(r.connection_outage_probability.map(num).unwrap_or_default());
                    row.push(r.secrecy_outage_probability.map(num).unwrap_or_default());
                    row.push(num(r.eh_outage_probability));
                    row.push(num(r.average_harvested_mw));
                }
                None => row.extend(std::iter::repeat_n(String::new(), 7)),
            }
            // A plan made with outage targets: its prediction and the back-off baseline's.
            match o.plan.as_ref().and_then(|p| p.reliability.as_ref()) {
                Some(r) => {
                    row.push(num(r.delivered_asr_bps_hz));
                    row.push(num(r.backoff_delivered_asr_bps_hz));
                }
                None => row.extend(std::iter::repeat_n(String::new(), 2)),
            }
            row.push(o.error.as_deref().map(one_line).unwrap_or_default());
            row
        })
        .collect();
    let timings = outcomes
        .iter()
        .map(|o| {
            vec![
                point.index.to_string(),
                o.scheme.name().into(),
                num(o.plan_seconds),
                num(o.fly_seconds),
            ]
        })
        .collect();
    PointRecord {
        point: point.index,
        rows,
        timings,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_and_panics_become_messages() {
        assert_eq!(guarded("x", || Ok(3)), Ok(3));
        let e = guarded::<()>("planner", || crate::bail!("no plan")).unwrap_err();
        assert_eq!(e, "planner: no plan");
        let e = guarded::<()>("simulator", || panic!("index out of range")).unwrap_err();
        assert_eq!(e, "simulator panicked: index out of range");
    }

    #[test]
    fn numbers_read_back_exactly() {
        for x in [
            0.0,
            0.1,
            1.0 / 3.0,
            6.661338147750939e-16,
            12345.678,
            2e20,
            -3.5e-7,
        ] {
            let s = num(x);
            assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
            assert!(s.len() <= 24, "{s}");
        }
        assert_eq!(num(0.25), "0.25");
        assert_eq!(num(6.661338147750939e-16), "6.661338147750939e-16");
    }
}
