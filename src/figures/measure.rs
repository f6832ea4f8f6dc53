//! The numbers behind docs/results.md, written as `measurements.json` beside the figures: per
//! scheme, what each of the paper's Section VI claims needs (planned values are exact, realised
//! ones are Monte Carlo means with their 95% confidence intervals), the sweeps' curves and
//! slopes, and where they came from: the source commit, the mission (its whole table), the
//! method, runs and seed, and a digest of the plans.
//!
//! **Plan digest.** The SHA-256 of the canonical JSON of the plan file of the figures' plans
//! with the wall-clock fields zeroed ([`crate::plan_file::PlanFile::without_wall_clock`]): planning
//! the stored mission again with the current planner gives the same digest exactly when the
//! stored figures are up to date with the planner (tests/figures/fresh.rs).
//!
//! **Harvested power efficiency.** The paper's number is the ratio of totals
//! `sum_n P_H[n] / sum_n (P_S[n] + P_J[n])` (`hpe_of_totals_percent`); the per-slot ratio is
//! [`LinkModel::harvested_power_efficiency`]. Realised: the Monte Carlo's mean harvested power
//! over the plan's (deterministic) mean transmitted power.

use super::set::Context;
use super::sweeps::SweepMeasurements;
use crate::channel::ChannelMode;
use crate::link::{average, LinkModel, RateModel, Scheme};
use crate::mission::Method;
use crate::mission::Mission;
use crate::plan_file::{Block, PlanFile, PlanStatus, SchemePlan};
use crate::sim::montecarlo::SchemeSummary;
use serde::{Deserialize, Serialize};

/// The file's name, format and version.
pub const MEASUREMENTS_FILE: &str = "measurements.json";
pub(crate) const MEASUREMENTS_FORMAT: &str = "uavsim-measurements";
pub(crate) const MEASUREMENTS_FORMAT_VERSION: u32 = 1;
/// The "start of the mission" of the power claim (paper Fig. 8): this share of the slots.
pub(crate) const START_FRACTION: f64 = 0.1;

/// The paper's harvested power efficiency of totals (Section VI, Fig. 10 text), %.
pub(crate) fn paper_hpe_percent(scheme: Scheme) -> f64 {
    match scheme {
        Scheme::Fuj => 6.8,
        Scheme::Gjt => 1.8,
        Scheme::Woj => 7.8,
    }
}

/// One scheme's numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SchemeMeasurements {
    pub scheme: Scheme,
    pub planner_status: PlanStatus,
    pub iterations: usize,
    /// Rows of the planner's history and its starts (`init` rows).
    pub(crate) history_steps: usize,
    pub starts: usize,
    /// Planned (worst-case bound, mean channel) ASR of the method's and the baseline's plan.
    pub planned_asr_bps_hz: f64,
    pub baseline_planned_asr_bps_hz: f64,
    pub(crate) monte_carlo: MonteCarloNumbers,
    pub trajectory: TrajectoryNumbers,
    pub per_slot: SlotNumbers,
    pub energy: EnergyNumbers,
}

/// The Monte Carlo: realised ASR, secrecy outage (share of transmitting slots), EH outage
/// (share of all slots), means with 95% intervals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct MonteCarloNumbers {
    pub realised_asr_mean_bps_hz: f64,
    pub realised_asr_ci95_bps_hz: [f64; 2],
    /// How the simulated source set its rates (the plan's fixed codes or the adaptive genie).
    pub rates: RateModel,
    /// Share of transmitting slots D could not decode (fixed rates: `I_M < R_B`).
    pub connection_outage_probability: Option<f64>,
    pub(crate) connection_outage_ci95: Option<[f64; 2]>,
    /// Share of transmitting slots whose secret leaked (fixed rates: `I_E > R_B - R_S`).
    pub secrecy_outage_probability: Option<f64>,
    pub(crate) secrecy_outage_ci95: Option<[f64; 2]>,
    pub eh_outage_probability: f64,
    pub(crate) eh_outage_ci95: [f64; 2],
    pub slots: usize,
    pub transmitting_slots: usize,
}

/// Fig. 3: the source's closest approach to D, route lengths, the jammer's flight before its
/// first hover, hover slots (no jammer values in WoJ).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryNumbers {
    pub(crate) min_distance_s_d_lu: f64,
    pub(crate) s_route_length_lu: f64,
    pub(crate) s_hover_slots: usize,
    pub(crate) j_route_length_lu: Option<f64>,
    pub(crate) j_distance_before_first_hover_lu: Option<f64>,
    pub(crate) j_first_hover_slot: Option<usize>,
    pub(crate) j_hover_slots: Option<usize>,
}

/// Figs. 4, 7, 8 and 9, from the planned per-slot values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlotNumbers {
    pub(crate) isr_first_slot_bps_hz: f64,
    pub(crate) isr_last_slot_bps_hz: f64,
    pub(crate) isr_min_bps_hz: f64,
    pub(crate) zero_isr_slots_at_start: usize,
    pub(crate) zero_isr_slots_at_end: usize,
    /// Mean over the middle half of the slots of the method's ISR minus the baseline's.
    pub(crate) isr_gain_middle_bps_hz: f64,
    /// Mean ISEE, and its Pearson correlation over the transmitting slots with the S-D and
    /// J-`w_E_hat` distances.
    pub(crate) isee_mean_bps_hz_per_mw: f64,
    pub(crate) isee_corr_distance_s_d: Option<f64>,
    pub(crate) isee_corr_distance_j_e: Option<f64>,
    /// Mean powers over the mission and over its first [`START_FRACTION`]; Pearson
    /// correlation of P_S with the S-D mean channel gain.
    pub(crate) p_s_mean_mw: f64,
    pub(crate) p_s_start_mean_mw: f64,
    pub(crate) p_j_mean_mw: Option<f64>,
    pub(crate) p_j_start_mean_mw: Option<f64>,
    pub(crate) p_s_corr_gain_s_d: Option<f64>,
    pub(crate) zeta_mean: f64,
}

/// Fig. 10: harvested power efficiency of totals (planned; realised with its interval), the
/// mean of the per-slot ratios, the smallest planned `P_H / Psi_H`, harvested powers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnergyNumbers {
    pub(crate) hpe_total_planned_percent: f64,
    pub(crate) hpe_total_realised_percent: f64,
    pub(crate) hpe_total_realised_ci95_percent: [f64; 2],
    pub(crate) hpe_per_slot_mean_percent: f64,
    pub(crate) planned_min_harvested_over_threshold: f64,
    pub(crate) planned_average_harvested_mw: f64,
    pub(crate) realised_average_harvested_mw: f64,
    pub(crate) realised_average_harvested_ci95_mw: [f64; 2],
}

/// The numbers of docs/results.md, written as `measurements.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    pub format: String,
    pub format_version: u32,
    pub(crate) uavsim_version: String,
    /// The source revision that made the figures (`None`: unknown).
    pub commit: Option<String>,
    pub mission: String,
    /// The resolved mission, every key (to plan it again).
    pub mission_table: toml::Table,
    pub method: Method,
    pub slots: usize,
    pub runs: usize,
    pub seed: u64,
    pub channel: ChannelMode,
    /// See the module docs.
    pub plan_digest: String,
    /// The figures written (file stems relative to the output directory).
    pub figures: Vec<String>,
    pub schemes: Vec<SchemeMeasurements>,
    pub sweeps: Vec<SweepMeasurements>,
}

/// The plan file's name of a status (`converged`, `max-iterations`, ...).
pub(crate) fn status_name(s: &PlanStatus) -> String {
    serde_json::to_value(s)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// See the module docs.
pub fn plan_digest(mission: &Mission, plans: &[SchemePlan]) -> String {
    let file = PlanFile::new(mission.clone(), plans.to_vec()).without_wall_clock();
    crate::sweep::grid::sha256_hex(
        serde_json::to_string(&file)
            .expect("a plan file serializes")
            .as_bytes(),
    )
}

/// The current git revision (`git rev-parse HEAD` in the working directory), with
/// `+uncommitted` when the sources (src/, Cargo files, missions/, assets/) have uncommitted
/// changes; `None` outside a git checkout.
pub(crate) fn source_commit() -> Option<String> {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let head = git(&["rev-parse", "HEAD"])?;
    let paths = ["src", "Cargo.toml", "Cargo.lock", "missions", "assets"];
    let mut args = vec!["status", "--porcelain", "--"];
    args.extend(paths);
    let dirty = git(&args).is_some_and(|s| !s.is_empty());
    Some(if dirty {
        format!("{head}+uncommitted")
    } else {
        head
    })
}

/// `sum P_H / sum (P_S + P_J)` of a plan under the mean channel, %.
pub(crate) fn hpe_of_totals_percent(link: &LinkModel, p: &SchemePlan) -> f64 {
    let (mut harvested, mut sent) = (0.0, 0.0);
    for s in p.design.slot_iter() {
        harvested += link.harvested_power(p.scheme, &s);
        sent += link.transmitted_power(p.scheme, &s);
    }
    if sent > 0.0 {
        100.0 * harvested / sent
    } else {
        0.0
    }
}

fn summary_of<'a>(cx: &'a Context, scheme: Scheme) -> &'a SchemeSummary {
    cx.mc
        .summary
        .schemes
        .iter()
        .find(|s| s.scheme == scheme)
        .expect("a summary per plan")
}

/// The realised ratio of totals: the Monte Carlo's mean harvested power over the plan's mean
/// transmitted power, %, with its 95% interval.
pub(crate) fn realised_hpe_of_totals_percent(cx: &Context, p: &SchemePlan) -> (f64, [f64; 2]) {
    let sent = average(
        p.design
            .slot_iter()
            .map(|s| cx.link.transmitted_power(p.scheme, &s)),
    );
    let h = &summary_of(cx, p.scheme).distributions.average_harvested_mw;
    let pct = |v: f64| if sent > 0.0 { 100.0 * v / sent } else { 0.0 };
    (pct(h.mean), [pct(h.ci95[0]), pct(h.ci95[1])])
}

/// Pearson's correlation of `x` and `y`; `None` when either is constant or too short.
pub(crate) fn pearson(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len().min(y.len());
    if n < 3 {
        return None;
    }
    let (mx, my) = (
        average(x[..n].iter().copied()),
        average(y[..n].iter().copied()),
    );
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x[..n].iter().zip(&y[..n]) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

/// Length of a route (sum of its moves).
fn route_length(route: &[crate::geom::Vec2]) -> f64 {
    route.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Hover slots of a route and the slot where the first hover begins.
fn hovers(cx: &Context, route: &[crate::geom::Vec2]) -> (usize, Option<usize>) {
    use super::maps::{HOVER_MIN_SLOTS, HOVER_MOVE_FRACTION};
    let pts: Vec<(f64, f64)> = route.iter().map(|v| (v.x, v.y)).collect();
    let h = crate::chart::hover_stretches(
        &pts,
        HOVER_MOVE_FRACTION * cx.mission.step(),
        HOVER_MIN_SLOTS,
    );
    let slots = h.iter().map(|s| s.last_slot - s.first_slot + 1).sum();
    (slots, h.first().map(|s| s.first_slot))
}

/// The mean of `v` over `range` of its indices (0 when empty).
fn mean_over(v: &[f64], range: std::ops::Range<usize>) -> f64 {
    average(v[range].iter().copied())
}

/// The Fig. 3 numbers of a plan.
fn trajectory_numbers(cx: &Context, p: &SchemePlan) -> TrajectoryNumbers {
    let d = cx.mission.geometry.destination;
    let (q_s, q_j) = (p.design.q_s(), p.design.q_j());
    let j = p.scheme.has_jammer();
    let (j_slots, j_first) = hovers(cx, q_j);
    let upto = j_first.unwrap_or(q_j.len().saturating_sub(1));
    TrajectoryNumbers {
        min_distance_s_d_lu: q_s
            .iter()
            .map(|q| (q - d).norm())
            .fold(f64::INFINITY, f64::min),
        s_route_length_lu: route_length(q_s),
        s_hover_slots: hovers(cx, q_s).0,
        j_route_length_lu: j.then(|| route_length(q_j)),
        j_distance_before_first_hover_lu: j.then(|| route_length(&q_j[..=upto])),
        j_first_hover_slot: j_first.filter(|_| j),
        j_hover_slots: j.then_some(j_slots),
    }
}

/// The Fig. 4, 7, 8 and 9 numbers of a plan.
fn slot_numbers(cx: &Context, p: &SchemePlan) -> SlotNumbers {
    let link = &cx.link;
    let n = p.design.slots();
    let rates = |plan: &SchemePlan| -> Vec<f64> {
        plan.design
            .slot_iter()
            .map(|s| link.secrecy_rate(p.scheme, &s))
            .collect()
    };
    let (isr, base) = (rates(p), rates(cx.baseline_of(p.scheme)));
    let gain: Vec<f64> = isr.iter().zip(&base).map(|(a, b)| a - b).collect();
    let see: Vec<f64> = p
        .design
        .slot_iter()
        .map(|s| link.secrecy_energy_efficiency(p.scheme, &s))
        .collect();
    let tx: Vec<usize> = (0..n).filter(|&k| isr[k] > 0.0).collect();
    let at = |v: &[f64]| tx.iter().map(|&k| v[k]).collect::<Vec<f64>>();
    let dist = |route: &[crate::geom::Vec2], w: crate::geom::Vec2| -> Vec<f64> {
        route.iter().map(|q| (q - w).norm()).collect()
    };
    let d_sd = dist(p.design.q_s(), link.destination);
    let d_je: Vec<f64> = p
        .design
        .q_j()
        .iter()
        .map(|q| (q - link.nearest_eve_estimate(*q)).norm())
        .collect();
    let start = 0..((START_FRACTION * n as f64).ceil() as usize).clamp(1, n);
    let g_sd: Vec<f64> = p
        .design
        .q_s()
        .iter()
        .map(|q| link.gain_to_destination(*q))
        .collect();
    let j = p.scheme.has_jammer();
    SlotNumbers {
        isr_first_slot_bps_hz: isr.first().copied().unwrap_or(0.0),
        isr_last_slot_bps_hz: isr.last().copied().unwrap_or(0.0),
        isr_min_bps_hz: isr.iter().copied().fold(f64::INFINITY, f64::min),
        zero_isr_slots_at_start: isr.iter().take_while(|&&v| v <= 0.0).count(),
        zero_isr_slots_at_end: isr.iter().rev().take_while(|&&v| v <= 0.0).count(),
        isr_gain_middle_bps_hz: mean_over(&gain, n / 4..n - n / 4),
        isee_mean_bps_hz_per_mw: average(see.iter().copied()),
        isee_corr_distance_s_d: pearson(&at(&d_sd), &at(&see)),
        isee_corr_distance_j_e: pearson(&at(&d_je), &at(&see)).filter(|_| j),
        p_s_mean_mw: average(p.design.p_s_mw().iter().copied()),
        p_s_start_mean_mw: mean_over(p.design.p_s_mw(), start.clone()),
        p_j_mean_mw: j.then(|| average(p.design.p_j_mw().iter().copied())),
        p_j_start_mean_mw: j.then(|| mean_over(p.design.p_j_mw(), start)),
        p_s_corr_gain_s_d: pearson(&g_sd, p.design.p_s_mw()),
        zeta_mean: average(p.design.zeta().iter().copied()),
    }
}

/// The Monte Carlo numbers of a plan.
fn monte_carlo_numbers(cx: &Context, p: &SchemePlan) -> MonteCarloNumbers {
    let s = summary_of(cx, p.scheme);
    MonteCarloNumbers {
        realised_asr_mean_bps_hz: s.realised_asr_mean_bps_hz,
        realised_asr_ci95_bps_hz: s.realised_asr_ci95_bps_hz,
        rates: s.rates,
        connection_outage_probability: s.connection_outage_probability,
        connection_outage_ci95: s
            .distributions
            .connection_outage_probability
            .as_ref()
            .map(|o| o.ci95),
        secrecy_outage_probability: s.secrecy_outage_probability,
        secrecy_outage_ci95: s
            .distributions
            .secrecy_outage_probability
            .as_ref()
            .map(|o| o.ci95),
        eh_outage_probability: s.eh_outage_probability,
        eh_outage_ci95: s.distributions.eh_outage_probability.ci95,
        slots: s.slots,
        transmitting_slots: s.transmitting_slots,
    }
}

/// The Fig. 10 numbers of a plan.
fn energy_numbers(cx: &Context, p: &SchemePlan) -> EnergyNumbers {
    let s = summary_of(cx, p.scheme);
    let (realised, ci) = realised_hpe_of_totals_percent(cx, p);
    let per_slot = p
        .design
        .slot_iter()
        .map(|d| cx.link.harvested_power_efficiency(p.scheme, &d));
    EnergyNumbers {
        hpe_total_planned_percent: hpe_of_totals_percent(&cx.link, p),
        hpe_total_realised_percent: realised,
        hpe_total_realised_ci95_percent: ci,
        hpe_per_slot_mean_percent: 100.0 * average(per_slot),
        planned_min_harvested_over_threshold: p
            .harvested_mw
            .iter()
            .map(|h| h / cx.link.eh_threshold_mw)
            .fold(f64::INFINITY, f64::min),
        planned_average_harvested_mw: s.planned_average_harvested_mw,
        realised_average_harvested_mw: s.average_harvested_mw,
        realised_average_harvested_ci95_mw: s.distributions.average_harvested_mw.ci95,
    }
}

fn scheme_measurements(cx: &Context, p: &SchemePlan) -> SchemeMeasurements {
    SchemeMeasurements {
        scheme: p.scheme,
        planner_status: p.status,
        iterations: p.iterations,
        history_steps: p.history.len(),
        starts: p.history.iter().filter(|h| h.block == Block::Init).count(),
        planned_asr_bps_hz: p.asr_bps_hz,
        baseline_planned_asr_bps_hz: cx.baseline_of(p.scheme).asr_bps_hz,
        monte_carlo: monte_carlo_numbers(cx, p),
        trajectory: trajectory_numbers(cx, p),
        per_slot: slot_numbers(cx, p),
        energy: energy_numbers(cx, p),
    }
}

/// The measurements of a figure set.
pub fn measure(
    cx: &Context,
    sweeps: Vec<SweepMeasurements>,
    figures: Vec<String>,
    commit: Option<String>,
) -> Measurements {
    Measurements {
        format: MEASUREMENTS_FORMAT.into(),
        format_version: MEASUREMENTS_FORMAT_VERSION,
        uavsim_version: env!("CARGO_PKG_VERSION").into(),
        commit,
        mission: cx.mission.name.clone(),
        mission_table: cx.mission.to_table(),
        method: cx.method,
        slots: cx.mission.time.slots,
        runs: cx.mc.summary.runs,
        seed: cx.seed,
        channel: cx.mc.summary.channel_mode,
        plan_digest: plan_digest(cx.mission, &cx.plans),
        figures,
        schemes: cx
            .plans
            .iter()
            .map(|p| scheme_measurements(cx, p))
            .collect(),
        sweeps,
    }
}

impl Measurements {
    /// Read a measurements.json, checking its format and version.
    pub fn read(path: &std::path::Path) -> crate::error::Result<Measurements> {
        let value = crate::io::read_versioned_json(
            path,
            "measurements file",
            MEASUREMENTS_FORMAT,
            MEASUREMENTS_FORMAT_VERSION,
        )?;
        serde_json::from_value(value).map_err(|e| {
            crate::error::Error::other(format!("{}: not a measurements file: {e}", path.display()))
        })
    }

    /// The stored mission, validated again.
    pub fn mission(&self) -> crate::error::Result<Mission> {
        Ok(Mission::from_table(
            self.mission_table.clone(),
            &format!("measurements of {:?} (mission_table)", self.mission),
            &[],
        )?)
    }

    /// The measurements as a short text table (what `uavsim figures` prints).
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
            "{:<6} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}",
            "scheme", "planned", "baseline", "realised", "sec.out", "EH out", "HPE tot"
        );
        for m in &self.schemes {
            let _ = writeln!(
                s,
                "{:<6} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>8.2}%",
                m.scheme.name(),
                m.planned_asr_bps_hz,
                m.baseline_planned_asr_bps_hz,
                m.monte_carlo.realised_asr_mean_bps_hz,
                m.monte_carlo.secrecy_outage_probability.unwrap_or(f64::NAN),
                m.monte_carlo.eh_outage_probability,
                m.energy.hpe_total_planned_percent
            );
        }
        for sw in &self.sweeps {
            for c in &sw.curves {
                let fit = |f: &Option<crate::sweep::plots::Fit>| {
                    f.map(|f| f.text()).unwrap_or_else(|| "n/a".into())
                };
                let _ = writeln!(
                    s,
                    "sweep {} {}: ASR slope realised {}, planned {} (per unit)",
                    sw.name,
                    c.scheme,
                    fit(&c.realised_asr_fit),
                    fit(&c.planned_asr_fit)
                );
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::pearson;

    #[test]
    fn pearson_of_lines_and_constants() {
        let x = [1.0, 2.0, 3.0, 4.0];
        assert!((pearson(&x, &[2.0, 4.0, 6.0, 8.0]).unwrap() - 1.0).abs() < 1e-12);
        assert!((pearson(&x, &[8.0, 6.0, 4.0, 2.0]).unwrap() + 1.0).abs() < 1e-12);
        assert_eq!(pearson(&x, &[1.0, 1.0, 1.0, 1.0]), None);
    }
}
