//! Monte Carlo over flights (docs/model.md section 7): `runs` runs per scheme, each with a true
//! eavesdropper uniform in the disc and fresh channel draws in every slot.
//!
//! Per run (N slots, `T_x` of them transmitting, see [`crate::sim::flight`]):
//! - realised ASR `(1/N) sum_n S[n]`, `S[n] = [I_M - I_E]_+` in transmitting slots, else 0;
//! - secrecy outage probability `#{transmitting n: I_E >= I_M} / T_x` (undefined when
//!   `T_x = 0`; `T_x` depends only on the plan, so it is then undefined for every run);
//!   With channel feedback ([`crate::sim::feedback`]) the transmitting slots vary from run to
//!   run; the summary's share is then pooled over all runs' transmitting slots.
//! - EH outage probability `#{n: E_H[n] < Psi_H (1 - EH_OUTAGE_RELATIVE_TOLERANCE)} / N`
//!   (a plan makes EH tight, so `E_H = Psi_H` up to rounding in many slots: without the
//!   tolerance the mean channel would show rounding noise as outages);
//! - average harvested power `(1/N) sum E_H[n]` (mW) and harvested energy
//!   `dt sum E_H[n]` (mJ).
//!
//! Over runs, per quantity: the mean, the standard deviation, the 95% confidence interval of
//! the mean `mean +- 1.96 sd / sqrt(runs)` and percentiles (linear interpolation between order
//! statistics). Runs execute in parallel with rayon; run `r` draws only from
//! [`crate::sim::flight::run_rng`]`(seed, r)` and the results are reduced in run order, so the output is
//! the same bytes for any thread count. The summary holds no wall-clock values
//! (docs/summary-format.md).

use crate::channel::{Calibration, Channel, ChannelMode};
use crate::link::RateModel;
use crate::link::Scheme;
use crate::mission::Method;
use crate::mission::{Environment, Mission, SmallScale};
use crate::plan_file::Reliability;
use crate::plan_file::SchemePlan;
use crate::sim::flight::{draw_eve_positions, run_rng, Flight, FlownRun, RateProduct};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::io::IsTerminal;

/// The summary file's format name and version.
pub(crate) const SUMMARY_FORMAT: &str = "uavsim-summary";
pub(crate) const SUMMARY_FORMAT_VERSION: u32 = 1;

/// Show a progress bar only for at least this many slot evaluations (about a second's work).
pub(crate) const PROGRESS_MIN_SLOT_EVALUATIONS: u64 = 5_000_000;

/// Relative shortfall below Psi_H that counts as an EH outage (rounding of an EH-tight plan
/// is not an outage).
pub const EH_OUTAGE_RELATIVE_TOLERANCE: f64 = 1e-9;

/// What to simulate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MonteCarloOptions {
    pub runs: usize,
    pub seed: u64,
    pub mode: ChannelMode,
    /// How the source sets its rates in flight.
    pub rates: RateModel,
}

impl MonteCarloOptions {
    /// Runs and seed from the mission's `[simulation]`, stochastic channel.
    pub fn from_mission(m: &Mission) -> MonteCarloOptions {
        MonteCarloOptions {
            runs: m.simulation.runs,
            seed: m.simulation.seed,
            mode: ChannelMode::Stochastic,
            rates: m.simulation.rates,
        }
    }
}

/// The outcome of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunOutcome {
    pub run: usize,
    /// The (first) eavesdropper's true position.
    pub eve_x: f64,
    pub eve_y: f64,
    pub asr_bps_hz: f64,
    /// Share of the transmitting slots that D could not decode; `None` when the plan
    /// transmits in no slot.
    pub connection_outage_probability: Option<f64>,
    /// Share of the transmitting slots whose secret leaked; `None` when the plan transmits in
    /// no slot.
    pub secrecy_outage_probability: Option<f64>,
    pub eh_outage_probability: f64,
    pub average_harvested_mw: f64,
    pub(crate) harvested_energy_mj: f64,
    /// Slots in which the source transmitted (with feedback it varies from run to run).
    #[serde(skip)]
    pub(crate) transmitting_slots: usize,
    /// Transmitting slots whose secret leaked.
    #[serde(skip)]
    pub(crate) secrecy_outage_slots: usize,
}

impl RunOutcome {
    /// Slots in which the source transmitted in this run.
    pub fn transmitting_slots(&self) -> usize {
        self.transmitting_slots
    }
}

/// Fly run `run` of `seed` and reduce it to its outcome (no allocation), on the fast path
/// ([`Flight::fly_tallies`]: the outcomes of [`Flight::fly_with`], draw for draw).
pub fn run_outcome(flight: &Flight, seed: u64, run: usize) -> RunOutcome {
    let mut rng = run_rng(seed, run);
    let eves = draw_eve_positions(&flight.link, &mut rng);
    let eve = eves[0];
    let psi = flight.link.eh_threshold_mw * (1.0 - EH_OUTAGE_RELATIVE_TOLERANCE);
    let (mut secrecy_sum, mut harvested_sum) = (0.0, 0.0);
    let (mut transmitting, mut eh_outages) = (0usize, 0usize);
    let (mut connection_outages, mut secrecy_outages) = (0usize, 0usize);
    let mut rate_product = RateProduct::default();
    flight.fly_tallies(&eves, &mut rng, |_, s| {
        secrecy_sum += s.secrecy_bps_hz;
        rate_product.multiply(s.rate_factor);
        harvested_sum += s.harvested_mw;
        transmitting += usize::from(s.transmitting);
        connection_outages += usize::from(s.connection_outage);
        secrecy_outages += usize::from(s.secrecy_outage);
        eh_outages += usize::from(s.harvested_mw < psi);
    });
    let n = flight.slots() as f64;
    let share = |count: usize| (transmitting > 0).then(|| count as f64 / transmitting as f64);
    RunOutcome {
        run,
        eve_x: eve.x,
        eve_y: eve.y,
        asr_bps_hz: (secrecy_sum + rate_product.log2()) / n,
        connection_outage_probability: share(connection_outages),
        secrecy_outage_probability: share(secrecy_outages),
        eh_outage_probability: eh_outages as f64 / n,
        average_harvested_mw: harvested_sum / n,
        harvested_energy_mj: harvested_sum * flight.slot_s,
        transmitting_slots: transmitting,
        secrecy_outage_slots: secrecy_outages,
    }
}

/// All runs `0..runs` of one flight, in parallel on the current rayon pool, in run order.
pub(crate) fn run_flight(
    flight: &Flight,
    runs: usize,
    seed: u64,
    progress: &ProgressBar,
) -> Vec<RunOutcome> {
    run_flight_keeping(flight, runs, seed, progress, 0).0
}

/// [`run_flight`], also keeping runs `0..keep` slot by slot (the same flights, not flown again).
pub(crate) fn run_flight_keeping(
    flight: &Flight,
    runs: usize,
    seed: u64,
    progress: &ProgressBar,
    keep: usize,
) -> (Vec<RunOutcome>, Vec<FlownRun>) {
    let outcomes = (0..runs)
        .into_par_iter()
        .map(|r| {
            progress.inc(1);
            run_outcome(flight, seed, r)
        })
        .collect();
    // A kept run is flown again slot by slot (the same draws): the outcomes are the fast
    // path's for every run, whatever `keep` is.
    let kept = (0..keep.min(runs))
        .into_par_iter()
        .map(|r| flight.flown_run(seed, r))
        .collect();
    (outcomes, kept)
}

/// The secrecy outage probability of every slot over runs `0..runs` of one flight: for a slot
/// in which the source transmits, the share of runs whose slot is a secrecy outage
/// ([`crate::sim::flight::FlownSlot::secrecy_outage`]); `None` for a slot that does not transmit.
/// Run `r` makes the same draws as in [`run_outcome`] (the stream of ([`run_rng`]`(seed, r)`),
/// and the counts are integers, so the result does not depend on the thread count.
pub fn slot_secrecy_outage(flight: &Flight, runs: usize, seed: u64) -> Vec<Option<f64>> {
    let n = flight.slots();
    let counts = (0..runs)
        .into_par_iter()
        .map(|r| {
            let mut rng = run_rng(seed, r);
            let eves = draw_eve_positions(&flight.link, &mut rng);
            let mut outages = vec![0u64; n];
            flight.fly_tallies(&eves, &mut rng, |slot, s| {
                outages[slot] += u64::from(s.secrecy_outage);
            });
            outages
        })
        .reduce(
            || vec![0u64; n],
            |mut a, b| {
                a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
                a
            },
        );
    counts
        .into_iter()
        .enumerate()
        .map(|(k, c)| (flight.transmitting(k) && runs > 0).then(|| c as f64 / runs as f64))
        .collect()
}

/// Percentiles of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Percentiles {
    pub(crate) p05: f64,
    pub(crate) p25: f64,
    pub(crate) p50: f64,
    pub(crate) p75: f64,
    pub(crate) p95: f64,
}

/// A quantity over runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Distribution {
    pub mean: f64,
    /// Sample standard deviation (0 for a single run).
    pub std: f64,
    /// 95% confidence interval of the mean, `mean +- 1.96 std / sqrt(runs)`.
    pub ci95: [f64; 2],
    pub min: f64,
    pub max: f64,
    pub(crate) percentiles: Percentiles,
}

/// The `p`-quantile (0..1) of sorted values, linear between order statistics.
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

impl Distribution {
    /// The distribution of `values` (in a fixed order: the result is deterministic); `None`
    /// for an empty sample.
    pub fn of(values: &[f64]) -> Option<Distribution> {
        if values.is_empty() {
            return None;
        }
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let std = if values.len() > 1 {
            (values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        let half = 1.96 * std / n.sqrt();
        let mut sorted = values.to_vec();
        // A total order: the sorted values are the same whatever the sort and thread count.
        sorted.par_sort_unstable_by(f64::total_cmp);
        Some(Distribution {
            mean,
            std,
            ci95: [mean - half, mean + half],
            min: sorted[0],
            max: sorted[sorted.len() - 1],
            percentiles: Percentiles {
                p05: quantile(&sorted, 0.05),
                p25: quantile(&sorted, 0.25),
                p50: quantile(&sorted, 0.50),
                p75: quantile(&sorted, 0.75),
                p95: quantile(&sorted, 0.95),
            },
        })
    }
}

/// The per-run quantities' distributions of one scheme.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Distributions {
    pub asr_bps_hz: Distribution,
    /// `None` when the plan transmits in no slot.
    pub connection_outage_probability: Option<Distribution>,
    /// `None` when the plan transmits in no slot.
    pub secrecy_outage_probability: Option<Distribution>,
    pub eh_outage_probability: Distribution,
    pub average_harvested_mw: Distribution,
    pub(crate) harvested_energy_mj: Distribution,
}

/// One scheme's line of the summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SchemeSummary {
    pub scheme: Scheme,
    /// The planner that made the plan, when known.
    pub method: Option<Method>,
    /// How the source set its rates: the plan's fixed codes, or the adaptive genie.
    pub rates: RateModel,
    /// Planned ASR `(1/N) sum R_S` of the plan's codes (bits/s/Hz); for a nominal plan the
    /// worst-case-bound ASR `(1/N) sum [I_M - I_E_max]_+`.
    pub planned_asr_bps_hz: f64,
    pub realised_asr_mean_bps_hz: f64,
    pub realised_asr_ci95_bps_hz: [f64; 2],
    pub(crate) realised_asr_std_bps_hz: f64,
    pub(crate) realised_asr_percentiles_bps_hz: Percentiles,
    /// Share of the transmitting slots over all runs that D could not decode (0 with
    /// adaptive rates); `None` when the plan transmits in no slot.
    pub connection_outage_probability: Option<f64>,
    /// Share of the transmitting slots over all runs whose secret leaked, under the active
    /// rate model; `None` when the plan transmits in no slot.
    pub secrecy_outage_probability: Option<f64>,
    /// Mean over runs of the per-run EH outage probability.
    pub eh_outage_probability: f64,
    /// Mean over runs of the average harvested power (mW).
    pub average_harvested_mw: f64,
    /// The plan's average harvested power under the mean channel (mW).
    pub(crate) planned_average_harvested_mw: f64,
    /// Mean over runs of the energy harvested over the mission (mJ).
    pub(crate) harvested_energy_mj: f64,
    pub slots: usize,
    /// Slots in which the source sends confidential data (planned secrecy rate > 0).
    pub transmitting_slots: usize,
    pub distributions: Distributions,
    /// The plan's predicted outages and delivered ASR, when it was planned with outage targets
    /// (its `reliability`), for comparison with the measured ones.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predicted: Option<Reliability>,
    /// With feedback rates: the exact predictions of the flight (docs/feedback.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predicted_feedback: Option<crate::plan_file::FeedbackPrediction>,
}

/// The channel the runs were flown on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelSummary {
    pub mode: ChannelMode,
    pub environment: Environment,
    pub los_a: f64,
    pub los_b: f64,
    /// NLoS excess loss used (linear; 1 in average mode).
    pub kappa: f64,
    pub rician_k_db: f64,
    /// Small-scale fading used (`none` in average mode).
    pub small_scale: SmallScale,
    pub beta_bar: f64,
    pub beta0: f64,
    /// The `beta0` calibration (stochastic mode only).
    pub calibration: Option<Calibration>,
}

/// The summary file (docs/summary-format.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub format: String,
    pub format_version: u32,
    pub mission: String,
    pub channel_mode: ChannelMode,
    pub runs: usize,
    pub seed: u64,
    pub channel: ChannelSummary,
    pub schemes: Vec<SchemeSummary>,
}

/// A whole Monte Carlo: the summary and every run's outcome per scheme.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarlo {
    pub summary: Summary,
    pub runs: Vec<(Scheme, Vec<RunOutcome>)>,
}

/// Summarise one scheme's runs.
pub(crate) fn summarise_scheme(
    flight: &Flight,
    method: Option<Method>,
    outcomes: &[RunOutcome],
) -> SchemeSummary {
    // The six columns, side by side (sorting them is the serial part of a Monte Carlo). The
    // shares are `None` in the runs without a transmitting slot; the plan's transmitting
    // slots are the same in every run, so the mean of the per-run shares is the share over
    // all runs.
    let columns: [fn(&RunOutcome) -> Option<f64>; 6] = [
        |o| Some(o.asr_bps_hz),
        |o| o.connection_outage_probability,
        |o| o.secrecy_outage_probability,
        |o| Some(o.eh_outage_probability),
        |o| Some(o.average_harvested_mw),
        |o| Some(o.harvested_energy_mj),
    ];
    let distributions: Vec<Option<Distribution>> = columns
        .par_iter()
        .map(|f| Distribution::of(&outcomes.iter().filter_map(f).collect::<Vec<_>>()))
        .collect();
    let [asr, connection, outage, eh, harvested, energy]: [Option<Distribution>; 6] =
        distributions.try_into().expect("six columns");
    let every_run = |d: Option<Distribution>| d.expect("at least one run");
    let (asr, eh, harvested, energy) = (
        every_run(asr),
        every_run(eh),
        every_run(harvested),
        every_run(energy),
    );
    // With feedback the transmitting slots vary from run to run: the share over all runs is
    // pooled from the counts (otherwise it is the mean of the per-run shares, the same value).
    let pooled = |count: fn(&RunOutcome) -> usize, d: &Option<Distribution>| {
        let tx: usize = outcomes.iter().map(|o| o.transmitting_slots).sum();
        if !flight.rates.is_feedback() {
            d.as_ref().map(|d| d.mean)
        } else {
            (tx > 0).then(|| outcomes.iter().map(count).sum::<usize>() as f64 / tx as f64)
        }
    };
    let connection_share = pooled(|_| 0, &connection);
    let secrecy_share = pooled(|o| o.secrecy_outage_slots, &outage);
    SchemeSummary {
        scheme: flight.scheme,
        method,
        rates: flight.rates,
        planned_asr_bps_hz: flight.planned_asr_bps_hz,
        realised_asr_mean_bps_hz: asr.mean,
        realised_asr_ci95_bps_hz: asr.ci95,
        realised_asr_std_bps_hz: asr.std,
        realised_asr_percentiles_bps_hz: asr.percentiles,
        connection_outage_probability: connection_share,
        secrecy_outage_probability: secrecy_share,
        eh_outage_probability: eh.mean,
        average_harvested_mw: harvested.mean,
        planned_average_harvested_mw: flight.planned_average_harvested_mw,
        harvested_energy_mj: energy.mean,
        slots: flight.slots(),
        transmitting_slots: flight.transmitting_slots(),
        distributions: Distributions {
            asr_bps_hz: asr,
            connection_outage_probability: connection,
            secrecy_outage_probability: outage,
            eh_outage_probability: eh,
            average_harvested_mw: harvested,
            harvested_energy_mj: energy,
        },
        predicted: None,
        predicted_feedback: None,
    }
}

/// A progress bar on stderr for `runs` runs of `slot_evaluations` slot evaluations in all;
/// hidden when stderr is not a terminal or the work is small.
pub(crate) fn progress_bar(runs: u64, slot_evaluations: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() || slot_evaluations < PROGRESS_MIN_SLOT_EVALUATIONS {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(runs), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} runs, {eta} left")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix("fly");
    bar
}

/// Fly every plan `options.runs` times on `mission`'s channel in `options.mode`; `progress`
/// asks for a progress bar on stderr (shown only for long runs on a terminal).
pub fn simulate(
    mission: &Mission,
    plans: &[SchemePlan],
    options: MonteCarloOptions,
    progress: bool,
) -> MonteCarlo {
    simulate_keeping(mission, plans, options, progress, 0, |_, _| {})
}

/// [`simulate`] for prepared flights (all on the same channel); `options.runs` below 1 counts
/// as 1.
pub fn simulate_flights(
    mission: &Mission,
    flights: &[(Option<Method>, Flight)],
    options: MonteCarloOptions,
    progress: bool,
) -> MonteCarlo {
    simulate_flights_keeping(mission, flights, options, progress, 0, |_, _| {})
}

/// [`simulate`], handing runs `0..keep` of each plan, slot by slot, to `kept` as soon as that
/// plan's runs are flown (plan by plan, in order; dropped after the call): a recorder's runs
/// are the Monte Carlo's own, and no more than one plan's kept runs are held at once.
pub(crate) fn simulate_keeping(
    mission: &Mission,
    plans: &[SchemePlan],
    options: MonteCarloOptions,
    progress: bool,
    keep: usize,
    kept: impl FnMut(&Flight, Vec<FlownRun>),
) -> MonteCarlo {
    let channel = Channel::new(mission, options.mode);
    let flights: Vec<(Option<Method>, Flight)> = plans
        .iter()
        .map(|p| {
            let flight = Flight::of_plan(mission, p, options.rates, channel);
            (Some(p.method), flight)
        })
        .collect();
    let mut mc = simulate_flights_keeping(mission, &flights, options, progress, keep, kept);
    for (summary, plan) in mc.summary.schemes.iter_mut().zip(plans) {
        // The fixed-rate codes' predictions do not apply to a flight with feedback, nor the
        // feedback planner's to a flight without.
        if !options.rates.is_feedback() {
            summary.predicted = plan.reliability.clone().filter(|r| !r.rates.is_feedback());
        }
    }
    let model = crate::channel::outage::OutageModel {
        link: mission.link_model(),
        channel,
    };
    for ((summary, (_, flight)), plan) in mc.summary.schemes.iter_mut().zip(&flights).zip(plans) {
        summary.predicted_feedback = crate::sim::feedback::stored_prediction(flight, plan)
            .or_else(|| crate::sim::feedback::predict(&model, flight));
    }
    mc
}

/// [`simulate_flights`] with the kept runs of [`simulate_keeping`].
pub(crate) fn simulate_flights_keeping(
    mission: &Mission,
    flights: &[(Option<Method>, Flight)],
    options: MonteCarloOptions,
    progress: bool,
    keep: usize,
    mut kept: impl FnMut(&Flight, Vec<FlownRun>),
) -> MonteCarlo {
    let runs = options.runs.max(1);
    let total_runs = (runs * flights.len()) as u64;
    let evaluations: u64 = flights.iter().map(|(_, f)| (runs * f.slots()) as u64).sum();
    let bar = if progress {
        progress_bar(total_runs, evaluations)
    } else {
        ProgressBar::hidden()
    };
    let mut all = Vec::with_capacity(flights.len());
    let mut schemes = Vec::with_capacity(flights.len());
    for (method, flight) in flights {
        let (outcomes, runs_kept) = run_flight_keeping(flight, runs, options.seed, &bar, keep);
        kept(flight, runs_kept);
        schemes.push(summarise_scheme(flight, *method, &outcomes));
        all.push((flight.scheme, outcomes));
    }
    bar.finish_and_clear();
    let channel = flights
        .first()
        .map(|(_, f)| f.channel)
        .unwrap_or_else(|| Channel::new(mission, options.mode));
    MonteCarlo {
        summary: Summary {
            format: SUMMARY_FORMAT.into(),
            format_version: SUMMARY_FORMAT_VERSION,
            mission: mission.name.clone(),
            channel_mode: options.mode,
            runs,
            seed: options.seed,
            channel: ChannelSummary {
                mode: channel.mode,
                environment: mission.channel.environment,
                los_a: channel.los_a,
                los_b: channel.los_b,
                kappa: channel.kappa,
                rician_k_db: mission.channel.rician_k_db,
                small_scale: channel.small_scale,
                beta_bar: mission.beta_bar(),
                beta0: channel.beta0,
                calibration: channel.calibration,
            },
            schemes,
        },
        runs: all,
    }
}

impl Summary {
    /// The summary as pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a summary serializes") + "\n"
    }

    /// The table `fly` and `plan-and-fly` print.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "mission {:?}: {} runs, seed {}, {} channel (beta0 = {:.6}, beta_bar = {:.6})",
            self.mission,
            self.runs,
            self.seed,
            self.channel_mode,
            self.channel.beta0,
            self.channel.beta_bar
        );
        let _ = writeln!(
            s,
            "{:<6} {:<8} {:>9} {:>10} {:>21} {:>9} {:>9} {:>9} {:>11} {:>11}",
            "scheme",
            "rates",
            "planned",
            "realised",
            "95% CI of mean",
            "conn.out",
            "sec.out",
            "EH out",
            "E_H (mW)",
            "planned E_H"
        );
        let share = |p: Option<f64>| p.map(|p| format!("{p:.4}")).unwrap_or_else(|| "-".into());
        for r in &self.schemes {
            let _ = writeln!(
                s,
                "{:<6} {:<8} {:>9.4} {:>10.4} {:>21} {:>9} {:>9} {:>9.4} {:>11.5} {:>11.5}",
                r.scheme,
                r.rates,
                r.planned_asr_bps_hz,
                r.realised_asr_mean_bps_hz,
                format!(
                    "[{:.4}, {:.4}]",
                    r.realised_asr_ci95_bps_hz[0], r.realised_asr_ci95_bps_hz[1]
                ),
                share(r.connection_outage_probability),
                share(r.secrecy_outage_probability),
                r.eh_outage_probability,
                r.average_harvested_mw,
                r.planned_average_harvested_mw
            );
        }
        for r in &self.schemes {
            if let Some(p) = &r.predicted_feedback {
                let _ = writeln!(
                    s,
                    "{:<6} predicted ({}): delivered {:.4}, conn.out 0, sec.out {:.4} (worst point {:.4}), EH out {:.4}, transmitting {:.1} of {} slots on average",
                    r.scheme,
                    r.rates,
                    p.delivered_asr_bps_hz,
                    p.secrecy_outage,
                    p.secrecy_outage_worst,
                    p.eh_outage,
                    p.transmitting_slots,
                    r.slots
                );
            }
        }
        for r in &self.schemes {
            if let Some(p) = &r.predicted {
                let _ = writeln!(
                    s,
                    "{:<6} predicted: delivered {:.4}, conn.out {:.4}, sec.out {:.4} (worst point {:.4}), EH out {:.4}",
                    r.scheme,
                    p.delivered_asr_bps_hz,
                    p.connection_outage,
                    p.secrecy_outage,
                    p.secrecy_outage_worst,
                    p.eh_outage
                );
            }
        }
        let _ = writeln!(
            s,
            "ASR in bits/s/Hz: planned = (1/N) sum R_S of the plan's codes; realised = the \
             securely delivered rate (fixed rates) or [I_M - I_E]_+ (adaptive, the genie); \
             conn.out, sec.out = outage shares of the transmitting slots; EH out = share of \
             slots below Psi_H"
        );
        if self.schemes.iter().any(|r| r.predicted_feedback.is_some()) {
            let _ = writeln!(
                s,
                "feedback: D sets zeta from its realised received power and S sends at the \
                 realised I_M with R_S = [I_M - r_E]_+ (r_E the plan's eavesdropper margin); \
                 sec.out = share of the transmitting slots with I_E > r_E, pooled over runs; \
                 predicted = exact (docs/feedback.md)"
            );
        }
        s
    }
}

impl MonteCarlo {
    /// Every run's outcome as CSV (one row per scheme and run).
    pub fn per_run_csv(&self) -> crate::error::Result<Vec<u8>> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record([
            "scheme",
            "run",
            "eve_x",
            "eve_y",
            "asr_bps_hz",
            "connection_outage_probability",
            "secrecy_outage_probability",
            "eh_outage_probability",
            "average_harvested_mw",
            "harvested_energy_mj",
        ])?;
        for (scheme, outcomes) in &self.runs {
            for o in outcomes {
                w.write_record([
                    scheme.name().to_string(),
                    o.run.to_string(),
                    o.eve_x.to_string(),
                    o.eve_y.to_string(),
                    o.asr_bps_hz.to_string(),
                    o.connection_outage_probability
                        .map(|p| p.to_string())
                        .unwrap_or_default(),
                    o.secrecy_outage_probability
                        .map(|p| p.to_string())
                        .unwrap_or_default(),
                    o.eh_outage_probability.to_string(),
                    o.average_harvested_mw.to_string(),
                    o.harvested_energy_mj.to_string(),
                ])?;
            }
        }
        w.into_inner().map_err(crate::error::Error::from)
    }
}
