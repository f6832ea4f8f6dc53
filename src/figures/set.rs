//! One method's figure set: plan every scheme with the method (and with the baseline, the
//! paper's comparison), fly the plans in the Monte Carlo, draw every figure into the output
//! directory, run the sweeps, and write `measurements.json`.
//!
//! Everything drawn comes from the library: the plans of [`crate::plan::plan_schemes`] (design,
//! history), the per-slot values of [`LinkModel`], the runs of [`montecarlo::simulate`] and
//! [`montecarlo::slot_secrecy_outage`], and the sweeps of [`crate::sweep::run`].
//!
//! Time axis: slot n (0-based) is drawn at `t = n dt`, `dt = T / N`.

use super::measure::{self, Measurements};
use super::{convergence, maps, monte_carlo, sweeps, time};
use crate::channel::ChannelMode;
use crate::chart::{write_figure, Figure};
use crate::error::{Context as _, Result};
use crate::link::{LinkModel, Scheme};
use crate::mission::Method;
use crate::mission::Mission;
use crate::plan::plan_schemes;
use crate::plan_file::SchemePlan;
use crate::sim::montecarlo::{self, MonteCarlo};
use std::path::{Path, PathBuf};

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
    /// The source revision recorded in measurements.json (`None`: asked of git, see
    /// `measure::source_commit`).
    pub commit: Option<String>,
}

/// What `figures` did.
#[derive(Debug, Clone)]
pub struct Report {
    pub written: Vec<PathBuf>,
    pub measurements: Measurements,
}

/// Everything a figure is drawn from.
pub struct Context<'a> {
    pub mission: &'a Mission,
    pub method: Method,
    pub link: LinkModel,
    /// The method's plans and the baseline's, in scheme order.
    pub plans: Vec<SchemePlan>,
    pub(crate) baselines: Vec<SchemePlan>,
    pub mc: MonteCarlo,
    /// Per-slot secrecy outage of each plan over the Monte Carlo's runs (`None`: not
    /// transmitting).
    pub(crate) slot_outage: Vec<Vec<Option<f64>>>,
    /// `t = n dt` of every slot (s).
    pub times: Vec<f64>,
    pub seed: u64,
}

impl Context<'_> {
    /// "(eh-aware method)": the suffix of every title.
    pub fn tag(&self) -> String {
        format!("({} method)", self.method)
    }

    pub(crate) fn baseline_of(&self, scheme: Scheme) -> &SchemePlan {
        self.baselines
            .iter()
            .find(|b| b.scheme == scheme)
            .expect("a baseline per scheme")
    }
}

/// Plan, fly and collect what the figures need.
fn context<'a>(mission: &'a Mission, method: Method, opts: &Options) -> Result<Context<'a>> {
    let plans = plan_schemes(mission, Scheme::all(), method)?;
    let baselines = if method == Method::Baseline {
        plans.clone()
    } else {
        plan_schemes(mission, Scheme::all(), Method::Baseline)?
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
    let slot_outage = plans
        .iter()
        .map(|p| {
            let channel = crate::channel::Channel::new(mission, ChannelMode::Stochastic);
            let flight =
                crate::sim::flight::Flight::of_plan(mission, p, mission.simulation.rates, channel);
            montecarlo::slot_secrecy_outage(&flight, mc.summary.runs, opts.seed)
        })
        .collect();
    let dt = mission.slot_s();
    Ok(Context {
        mission,
        method,
        link: mission.link_model(),
        plans,
        baselines,
        mc,
        slot_outage,
        times: (0..mission.time.slots).map(|n| n as f64 * dt).collect(),
        seed: opts.seed,
    })
}

/// Collects the files written.
struct Writer<'a> {
    out: &'a Path,
    written: Vec<PathBuf>,
    stems: Vec<String>,
}

impl Writer<'_> {
    fn put<F: Figure>(&mut self, stem: &str, figure: &F) -> Result<()> {
        self.written
            .extend(write_figure(figure, &self.out.join(stem))?);
        self.stems.push(stem.to_string());
        Ok(())
    }
}

/// Draw the figure set of `mission` planned with `method` into `opts.out`.
pub fn make(mission: &Mission, method: Method, opts: &Options) -> Result<Report> {
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("creating {}", opts.out.display()))?;
    let cx = context(mission, method, opts)?;
    let mut w = Writer {
        out: &opts.out,
        written: Vec::new(),
        stems: Vec::new(),
    };
    // The paper's figures, in its order (Figs. 2-10), then the Monte Carlo figures.
    match method {
        Method::Paper => w.put("asr-vs-iteration", &convergence::asr_vs_iteration(&cx))?,
        Method::EhAware => w.put("asr-vs-step", &convergence::asr_vs_step(&cx))?,
        Method::Baseline => {}
    }
    w.put("trajectories", &maps::all_schemes(&cx))?;
    for p in &cx.plans {
        let stem = format!("trajectories-{}", p.scheme.name().to_ascii_lowercase());
        w.put(&stem, &maps::scheme(&cx, p))?;
    }
    w.put("isr-vs-time", &time::isr(&cx))?;
    w.put("see-vs-time", &time::secrecy_energy_efficiency(&cx))?;
    w.put("power-vs-time", &time::power(&cx))?;
    w.put("zeta-vs-time", &time::zeta(&cx))?;
    w.put("hpe-total", &monte_carlo::hpe_total(&cx))?;
    w.put("hpe-vs-time", &time::hpe(&cx))?;
    w.put("asr-histogram", &monte_carlo::asr_histogram(&cx))?;
    w.put("secrecy-outage-vs-time", &time::secrecy_outage(&cx))?;

    let mut sweep_measurements = Vec::new();
    if let Some(sopts) = opts.sweeps {
        for (name, text) in sweeps::SWEEPS {
            let dir = opts.out.join("sweeps").join(name);
            let sweep = sweeps::FigureSweep {
                name,
                text,
                mission,
                method,
                options: sopts,
                seed: opts.seed,
            };
            let (files, meas) = sweep.run(&dir)?;
            w.written.extend(files);
            w.stems
                .extend(meas.plots.iter().map(|p| format!("sweeps/{name}/{p}")));
            sweep_measurements.push(meas);
        }
    }
    let commit = opts.commit.clone().or_else(measure::source_commit);
    let measurements = measure::measure(&cx, sweep_measurements, w.stems.clone(), commit);
    let path = opts.out.join(measure::MEASUREMENTS_FILE);
    crate::output::write_json(&path, &measurements)?;
    w.written.push(path);
    Ok(Report {
        written: w.written,
        measurements,
    })
}
