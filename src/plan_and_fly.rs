//! `uavsim plan-and-fly`: plan the three schemes with the mission's `planner.method`, fly them
//! in a Monte Carlo, record the first K runs of each scheme. Its files in the output directory
//! DIR ([`Outputs`]), written in this order, each through [`crate::output`] (atomic for files):
//! `<mission>.plan.json`, `<mission>.summary.json`, then `<mission>.mcap` and `<mission>.rrd`
//! as a set. The recordings stream to their temporary files while the Monte Carlo flies, each
//! scheme's first K runs handed over as soon as that scheme is flown ([`fly_and_record`]), and
//! are renamed into place after the summary.
//!
//! Resume ([`plan`] with `resume`): planning is the costly step, and an interrupted run may have
//! left its plan file. That file is reused, and the planning skipped, when [`reusable_plan`]
//! accepts it: it reads as a plan file ([`PlanFile::read`]), was planned for the same resolved
//! mission (mission file and every `--set`, hence the same method), holds FUJ, GJT and WoJ in
//! that order, each planned with that method, and passes the feasibility check `fly` applies.
//! Otherwise the run plans as usual and says why on stderr. Flying and recording are always
//! redone: they depend only on the plan, the mission, the runs and the seed, so a resumed run
//! writes the same summary and recordings as an uninterrupted one.

use crate::error::Result;
use crate::io;
use crate::link::Scheme;
use crate::mission::Method;
use crate::mission::Mission;
use crate::output;
use crate::plan::warn_solver_failures;
use crate::plan_file::{PlanFile, SchemePlan, FLY_AUDIT_TOLERANCE};
use crate::record::{self, Format};
use crate::sim::montecarlo::MonteCarloOptions;
use crate::sim::montecarlo::{self, MonteCarlo};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::{mpsc, Mutex};
use std::time::Duration;

/// Monte Carlo runs per scheme recorded when `--record-runs` is not given (or fewer, when fewer
/// runs are flown).
pub const DEFAULT_RECORD_RUNS: usize = 3;

/// The final paths of one plan-and-fly run.
#[derive(Debug, Clone, PartialEq)]
pub struct Outputs {
    pub dir: PathBuf,
    /// The mission's name: the base name of every file.
    pub name: String,
    pub plan: PathBuf,
    pub summary: PathBuf,
}

impl Outputs {
    pub fn new(dir: &Path, name: &str) -> Outputs {
        Outputs {
            dir: dir.to_path_buf(),
            name: name.to_string(),
            plan: dir.join(format!("{name}.plan.json")),
            summary: dir.join(format!("{name}.summary.json")),
        }
    }

    /// The recordings' paths, one per format this build writes.
    pub fn recordings(&self) -> Vec<PathBuf> {
        Format::all()
            .iter()
            .map(|f| self.dir.join(format!("{}.{}", self.name, f.extension())))
            .collect()
    }

    /// Every final path: plan, summary, recordings.
    pub fn all(&self) -> Vec<PathBuf> {
        let mut all = vec![self.plan.clone(), self.summary.clone()];
        all.extend(self.recordings());
        all
    }

    /// Remove the temporary files of these outputs left by dead (killed) processes
    /// ([`io::remove_stale_temporaries`]); returns what was removed.
    pub fn remove_stale_temporaries(&self) -> Vec<PathBuf> {
        self.all()
            .iter()
            .flat_map(|p| io::remove_stale_temporaries(p))
            .collect()
    }
}

/// The plan file at `path` when a plan-and-fly run of `mission` may reuse it (see the module
/// docs), else why not, in words.
pub fn reusable_plan(path: &Path, mission: &Mission) -> Result<PlanFile, String> {
    if !path.exists() {
        return Err(format!("no plan file at {}", path.display()));
    }
    let file = PlanFile::read(path).map_err(|e| format!("cannot reuse it: {e}"))?;
    if file.mission != *mission {
        let here = serde_json::to_value(mission).unwrap_or_default();
        let there = serde_json::to_value(&file.mission).unwrap_or_default();
        let diff = match first_difference(&here, &there, "") {
            Some((key, now, then)) => format!(": {key} is {then} there, {now} here"),
            None => String::new(),
        };
        return Err(format!(
            "{} was planned for another mission{diff}",
            path.display()
        ));
    }
    let schemes: Vec<Scheme> = file.schemes.iter().map(|s| s.scheme).collect();
    if schemes != Scheme::all() {
        let names: Vec<&str> = schemes.iter().map(|s| s.name()).collect();
        return Err(format!(
            "{} holds the schemes [{}], plan-and-fly plans FUJ, GJT, WoJ",
            path.display(),
            names.join(", ")
        ));
    }
    let method = mission.planner.method;
    if let Some(s) = file.schemes.iter().find(|s| s.method != method) {
        return Err(format!(
            "{}: {} was planned with the {} method, the mission asks for {method}",
            path.display(),
            s.scheme,
            s.method
        ));
    }
    file.check_feasible(&path.display().to_string(), FLY_AUDIT_TOLERANCE)
        .map_err(|e| format!("cannot reuse it: {e}"))?;
    Ok(file)
}

/// The first key (dotted) where two JSON values differ, with both values (`a`'s first).
fn first_difference(
    a: &serde_json::Value,
    b: &serde_json::Value,
    prefix: &str,
) -> Option<(String, String, String)> {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                match (x.get(k), y.get(k)) {
                    (Some(u), Some(v)) => first_difference(u, v, &key),
                    (u, v) => Some((key, shown(u), shown(v))),
                }
            })
        }
        _ if a == b => None,
        _ => Some((prefix.to_string(), a.to_string(), b.to_string())),
    }
}

fn shown(v: Option<&serde_json::Value>) -> String {
    v.map_or("(missing)".into(), |v| v.to_string())
}

/// How long planning runs before [`plan_schemes`] shows its spinner: shorter plans show none.
pub const PROGRESS_DELAY: Duration = Duration::from_secs(2);

/// The spinner's redraw interval.
const SPINNER_TICK: Duration = Duration::from_millis(120);

/// Plan `schemes` with `method` as [`crate::plan::plan_schemes`] does (in parallel, results in
/// scheme order, the same bytes whatever the thread count), with progress on stderr when it
/// is a terminal: a spinner that appears once planning has run [`PROGRESS_DELAY`], counting
/// and naming the schemes planned.
pub fn plan_schemes(
    mission: &Mission,
    schemes: &[Scheme],
    method: Method,
) -> Result<Vec<SchemePlan>> {
    use rayon::prelude::*;
    let progress = PlanProgress::start(schemes.len(), method);
    let plans = schemes
        .par_iter()
        .map(|&s| {
            let plan = crate::plan::plan_schemes(mission, &[s], method);
            progress.scheme_done(s);
            plan
        })
        .collect::<Result<Vec<_>>>();
    progress.finish();
    let mut plans: Vec<SchemePlan> = plans?.into_iter().flatten().collect();
    crate::sim::feedback::attach_predictions(mission, &mut plans);
    Ok(plans)
}

/// The planning spinner of [`plan_schemes`]: hidden until [`PROGRESS_DELAY`] has passed (a
/// thread waits for it, or for the end of planning), and always on a non-terminal stderr.
struct PlanProgress {
    bar: ProgressBar,
    done: Mutex<Vec<&'static str>>,
    waiter: Option<(mpsc::Sender<()>, std::thread::JoinHandle<()>)>,
}

impl PlanProgress {
    fn start(schemes: usize, method: Method) -> PlanProgress {
        let bar = ProgressBar::with_draw_target(Some(schemes as u64), ProgressDrawTarget::hidden());
        let mut progress = PlanProgress {
            bar: bar.clone(),
            done: Mutex::new(Vec::new()),
            waiter: None,
        };
        if !std::io::stderr().is_terminal() {
            return progress;
        }
        if let Ok(style) = ProgressStyle::with_template(
            "{spinner} plan ({prefix}): {pos}/{len} schemes planned{msg}, {elapsed}",
        ) {
            bar.set_style(style);
        }
        bar.set_prefix(method.to_string());
        let (tx, rx) = mpsc::channel::<()>();
        let waiter = std::thread::spawn(move || {
            if rx.recv_timeout(PROGRESS_DELAY) == Err(mpsc::RecvTimeoutError::Timeout) {
                bar.set_draw_target(ProgressDrawTarget::stderr());
                bar.enable_steady_tick(SPINNER_TICK);
            }
        });
        progress.waiter = Some((tx, waiter));
        progress
    }

    fn scheme_done(&self, scheme: Scheme) {
        let mut done = self.done.lock().unwrap_or_else(|e| e.into_inner());
        done.push(scheme.name());
        self.bar.set_message(format!(" ({})", done.join(", ")));
        self.bar.inc(1);
    }

    fn finish(self) {
        if let Some((tx, waiter)) = self.waiter {
            drop(tx);
            let _ = waiter.join();
        }
        self.bar.finish_and_clear();
    }
}

/// Plan the three schemes of `mission` and write the plan file; with `resume`, reuse the plan
/// file already there when [`reusable_plan`] accepts it (it is then left as it is). Says on
/// stderr what it did with an existing plan file.
pub fn plan(mission: Mission, outputs: &Outputs, resume: bool) -> Result<PlanFile> {
    if resume {
        match reusable_plan(&outputs.plan, &mission) {
            Ok(file) => {
                crate::errln!(
                    "resume: reusing {} (planned for this mission with the {} method), not planning again",
                    outputs.plan.display(),
                    mission.planner.method
                );
                warn_solver_failures(&file.schemes);
                return Ok(file);
            }
            Err(why) => crate::errln!("resume: planning: {why}"),
        }
    }
    let method = mission.planner.method;
    let plans = plan_schemes(&mission, Scheme::all(), method)?;
    let file = PlanFile::new(mission, plans);
    output::write_json(&outputs.plan, &file)?;
    Ok(file)
}

/// Fly every scheme of `file` (a progress bar on stderr), write the summary, and record the
/// plans with Monte Carlo runs `0..runs_per_scheme` of each scheme in every format. The
/// recorded runs are the Monte Carlo's own, handed to the recorder scheme by scheme as they are
/// flown (`montecarlo::simulate_keeping`); the recordings stream to temporary files and are
/// renamed into place, as a set, after the summary. Returns the Monte Carlo and the
/// recordings' paths.
pub fn fly_and_record(
    file: &PlanFile,
    outputs: &Outputs,
    options: MonteCarloOptions,
    runs_per_scheme: usize,
) -> Result<(MonteCarlo, Vec<PathBuf>)> {
    use crate::error::Context;
    let selection = record::Selection::monte_carlo(file, &options, runs_per_scheme);
    let mut recorder = record::Recorder::create(
        &outputs.dir,
        &outputs.name,
        &Format::all(),
        file,
        selection,
        Vec::new(),
    )?;
    let mut recorded = Ok(());
    let mc = montecarlo::simulate_keeping(
        &file.mission,
        &file.schemes,
        options,
        true,
        runs_per_scheme,
        |flight, runs| {
            if recorded.is_ok() {
                recorded = recorder.scheme(flight.scheme, &runs);
            }
        },
    );
    recorded.with_context(|| format!("recording in {}", outputs.dir.display()))?;
    output::write(&outputs.summary, mc.summary.to_json().as_bytes())?;
    let paths = recorder.finish()?;
    Ok((mc, paths))
}
