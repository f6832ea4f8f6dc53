//! Channel feedback from D, the plan's side (docs/model.md section 10; docs/feedback.md).
//!
//! - [`predict`]: the margins a plan flies with and the exact predictions of a plan flown with
//!   feedback (the simulator's side, the per-slot rule, is `sim::feedback`).
//! - `margins`: the margin each slot of a feedback plan chooses under its secrecy target.
//! - This module: **the feedback planner** (`plan`), the planner of a mission with
//!   `simulation.rates = "feedback"` (or `"feedback-decode"`) and outage targets.
//!
//! The planner maximises the predicted securely delivered ASR
//! `(1/N) sum_n E[(C_M - r_E)_+ ; S may send] (1 - p_n(r_E))` with C1-C15 kept, the secrecy
//! outage at the worst point of the disc at or under `(1 - margin) eps_s` in every slot (so the
//! share over transmitting slots is too, wherever E is in the disc), and the EH outage share
//! `(1/N) sum_n P(eta C_n < Psi_H)` at or under `(1 - margin) eps_EH`. The connection target
//! does not apply: S sends at the rate D measured. Per scheme, three kinds of candidate, each
//! with its best margins (`margins::best_margin`: targets are ceilings) and their exact
//! predictions:
//! 1. `nominal`: the nominal plan `D0` (`eh-aware` at the mean channel). The same design with
//!    every margin at the worst-point quantile of the planned level is the baseline the plan
//!    reports (`backoff_*` in its `reliability`).
//! 2. `eh-pressed`: `D0` climbed (eh-aware's joint loop from `D0`, the fixed-rate planner's
//!    short climb) with the harvester planned at the mean gain over a factor, in every slot
//!    whose exact EH outage is above the level `VOLUNTARY_EH_SHARE x D0's EH share`: the
//!    fixed-rate planner's `E[R] / q_e(R)`, capped so that the climb starts feasible. Under
//!    feedback an EH outage costs the slot's whole rate, and a slot's EH outage does not depend
//!    on zeta (D sets it): only powers and positions move it.
//! 3. `eh-target`, only where `D0` misses the EH target: rounds of the same climb towards the
//!    target share, each from the last, the share planned for lowered by the last round's miss
//!    (`EH_ROUNDS` at most).
//! 4. `baseline` and `baseline-climbed`, only where `D0` misses the EH target: the baseline
//!    design (both UAVs straight to D, hovering, straight to the landing site, at their average
//!    powers; docs/model.md section 6), where it is feasible, and its climb towards the target
//!    share. Its routes spend the most slots near D, which is what the EH outage needs most
//!    (the EH floor of docs/outage.md, section 10, takes the same nearest points): on the
//!    paper mission GJT's baseline has an EH outage of 0.052 under feedback, where `D0`'s
//!    climbs stop at 0.13.
//!
//! The plan is the candidate that meets the EH target and delivers most (`D0` on a tie). When
//! none meets it, the target is refused (exit 2) with the smallest share the `nominal`,
//! `eh-pressed` and `baseline` candidates reach (they do not depend on the target, so that
//! value, set as the target, is met).

pub(crate) mod margins;
pub mod predict;

pub use predict::{
    nominal_margins, plan_margins, predict_design, predict_slot, quantile_margins, summarise,
};

use super::context::Planning;
use super::eh_aware;
use super::reliable::{
    candidate_status, eh_refusal, harvest_factors, Levels, OutageGains, OUTAGE_CLIMB,
};
use crate::channel::outage::OutageModel;
use crate::channel::ChannelMode;
use crate::design::Design;
use crate::link::{EhOutagePolicy, Scheme};
use crate::mission::Method;
use crate::plan_file::{FeedbackPrediction, PlannerRun, Reliability, SchemePlan};
use margins::MarginChoice;
use rayon::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// The candidates' names (the plan's `reliability.candidate`): `D0`; `D0` pressed below its
/// own EH share; the rounds towards the EH target.
const NOMINAL: &str = "nominal";
const EH_PRESSED: &str = "eh-pressed";
const EH_TARGET: &str = "eh-target";
const BASELINE: &str = "baseline";
const BASELINE_CLIMBED: &str = "baseline-climbed";
/// Rounds of `D1` at most when it misses the EH share (module docs, step 3).
const EH_ROUNDS: usize = 3;
/// The `eh-pressed` candidate is planned at this share of D0's EH outage.
const VOLUNTARY_EH_SHARE: f64 = 0.75;
/// A harvest factor stays below this share of the largest one its start can meet.
const PRESSURE_HEADROOM: f64 = 0.9;

/// A candidate with its name.
type Named = (&'static str, Candidate);

/// A design with its margins and their exact predictions.
struct Candidate {
    design: Design,
    /// At the margins chosen ([`margins::best_margin`]).
    chosen: FeedbackPrediction,
    /// At every margin the worst-point quantile of the planned level (the baseline).
    at_quantile: FeedbackPrediction,
    run: PlannerRun,
    /// The EH levels its harvester was pressed towards (empty for `D0`).
    eh_levels: Vec<f64>,
}

impl Candidate {
    /// `design`'s margins under the secrecy level `cap` (nominal margins without one) and
    /// their predictions.
    fn new(
        model: &OutageModel,
        scheme: Scheme,
        design: Design,
        cap: Option<f64>,
        policy: EhOutagePolicy,
        run: PlannerRun,
    ) -> Candidate {
        let choices: Vec<MarginChoice> = (0..design.slots())
            .into_par_iter()
            .map(|n| {
                let s = design.slot(n);
                match cap {
                    Some(cap) => margins::best_margin(model, scheme, &s, cap, policy),
                    None => {
                        let r = model.link.worst_case_eve_rate(scheme, &s);
                        MarginChoice::single(predict_slot(model, scheme, &s, r, policy))
                    }
                }
            })
            .collect();
        let chosen = summarise(policy, choices.iter().map(|c| c.best).collect());
        let at_quantile = summarise(policy, choices.iter().map(|c| c.at_cap).collect());
        Candidate {
            design,
            chosen,
            at_quantile,
            run,
            eh_levels: Vec::new(),
        }
    }

    fn delivered(&self) -> f64 {
        self.chosen.delivered_asr_bps_hz
    }

    fn meets_eh(&self, share: Option<f64>) -> bool {
        share.is_none_or(|s| self.chosen.eh_outage <= s)
    }
}

/// Plan `scheme` for flight with feedback, on the nominal planning's mission with its outage
/// targets (module docs); the plan's method is `eh-aware`.
pub(crate) fn plan(nominal: &Planning, scheme: Scheme) -> crate::error::Result<SchemePlan> {
    let started = Instant::now();
    let mission = nominal.mission;
    let targets = mission.planner.targets;
    let planned = Levels::of(&targets);
    let policy = mission
        .simulation
        .rates
        .eh_outage_policy()
        .unwrap_or(EhOutagePolicy::HarvestFirst);
    let model = OutageModel::new(mission, &nominal.link, ChannelMode::Stochastic);
    let (d0, nominal_run) = eh_aware::plan(nominal, scheme)?;
    let c0 = Candidate::new(&model, scheme, d0, planned.secrecy, policy, nominal_run);
    let mut candidates = vec![(NOMINAL, c0)];
    let climbed = climb_candidates(nominal, &model, scheme, &candidates[0].1, policy)?;
    candidates.extend(climbed);
    let share = planned.eh;
    let Some((name, best)) = candidates
        .iter()
        .filter(|(_, c)| c.meets_eh(share))
        .fold(None::<&(&str, Candidate)>, |best, c| match best {
            Some(b) if b.1.delivered() >= c.1.delivered() => Some(b),
            _ => Some(c),
        })
        .map(|(n, c)| (*n, c))
    else {
        // The smallest share of the candidates planned whatever the target, so that the value
        // shown, set as the target, is met.
        let reached = candidates
            .iter()
            .filter(|(name, _)| *name != EH_TARGET && *name != BASELINE_CLIMBED)
            .map(|(_, c)| c.chosen.eh_outage)
            .fold(f64::INFINITY, f64::min);
        let why = "with feedback, where a slot's EH outage is P(eta C < Psi_H) whatever zeta D sets; the share of the nominal plan, of the nominal plan pressed below it and of the baseline";
        return Err(eh_refusal(nominal, &model, scheme, reached, why).into());
    };
    let baseline = &candidates[0].1.at_quantile;
    let status = candidate_status(name == NOMINAL, best.run.status);
    let run = PlannerRun {
        status,
        plan_seconds: started.elapsed().as_secs_f64(),
        ..best.run.clone()
    };
    let mut plan = SchemePlan::from_design(
        mission,
        &nominal.link,
        scheme,
        Method::EhAware,
        best.design.clone(),
        run,
    );
    let p = &best.chosen;
    plan.eve_margin_bps_hz = p.slots.iter().map(|s| s.eve_margin_bps_hz).collect();
    plan.reliability = Some(Reliability {
        targets,
        connection_outage: 0.0,
        secrecy_outage_worst: p.secrecy_outage_worst,
        secrecy_outage: p.secrecy_outage,
        eh_outage: p.eh_outage,
        delivered_asr_bps_hz: p.delivered_asr_bps_hz,
        transmitting_slots: p
            .slots
            .iter()
            .filter(|s| s.transmit_probability > 0.0)
            .count(),
        eh_levels: best.eh_levels.clone(),
        candidate: name.to_string(),
        backoff_delivered_asr_bps_hz: baseline.delivered_asr_bps_hz,
        backoff_eh_outage: baseline.eh_outage,
        rates: mission.simulation.rates,
    });
    plan.feedback = Some(p.clone());
    Ok(plan)
}

/// The climbed candidates (module docs, candidates 2 and 3).
fn climb_candidates(
    nominal: &Planning,
    model: &OutageModel,
    scheme: Scheme,
    c0: &Candidate,
    policy: EhOutagePolicy,
) -> crate::error::Result<Vec<Named>> {
    let planned = Levels::of(&nominal.mission.planner.targets);
    let n = c0.design.slots();
    let climb = |base: &Candidate, share: f64| {
        climb_once(nominal, model, scheme, (base, c0), vec![share; n], policy)
    };
    let mut out: Vec<Named> = Vec::new();
    // Whatever the target: D0 with its EH outage pressed to a quarter below its own share
    // (under feedback an EH outage costs the slot's whole rate).
    if let Some(c) = climb(c0, VOLUNTARY_EH_SHARE * c0.chosen.eh_outage)? {
        out.push((EH_PRESSED, c));
    }
    // Where D0 misses the target: rounds towards it, each from the last, the share planned
    // for lowered by the last round's miss.
    let Some(target) = planned.eh.filter(|&s| c0.chosen.eh_outage > s) else {
        return Ok(out);
    };
    let mut share = target;
    let mut base: Option<Candidate> = None;
    for _ in 0..EH_ROUNDS {
        let Some(c) = climb(base.as_ref().unwrap_or(c0), share)? else {
            break;
        };
        let reached = c.chosen.eh_outage;
        if let Some(b) = base.replace(c) {
            out.push((EH_TARGET, b));
        }
        if reached <= target {
            break;
        }
        share *= target / reached;
    }
    out.extend(base.map(|b| (EH_TARGET, b)));
    out.extend(baseline_candidates(
        nominal, model, scheme, c0, policy, target,
    )?);
    Ok(out)
}

/// Where `D0` misses the EH target `target`: the baseline design, where it is feasible, and
/// its climb towards the target share (module docs, candidates 4).
fn baseline_candidates(
    nominal: &Planning,
    model: &OutageModel,
    scheme: Scheme,
    c0: &Candidate,
    policy: EhOutagePolicy,
    target: f64,
) -> crate::error::Result<Vec<Named>> {
    let (design, run) = super::baseline_run(nominal, scheme, Instant::now());
    if !nominal
        .audit(scheme, &design)
        .passes(super::AUDIT_TOLERANCE)
    {
        return Ok(Vec::new());
    }
    let n = design.slots();
    let cap = Levels::of(&nominal.mission.planner.targets).secrecy;
    let start = Candidate::new(model, scheme, design, cap, policy, run);
    let climbed = climb_once(
        nominal,
        model,
        scheme,
        (&start, c0),
        vec![target; n],
        policy,
    )?;
    let mut out = vec![(BASELINE, start)];
    out.extend(climbed.map(|c| (BASELINE_CLIMBED, c)));
    Ok(out)
}

/// One climb of `eh-aware` from `base`, the harvester under pressure towards the EH levels
/// `levels` (the eavesdropper and D's links at the mean); `None` where the climb did not move.
fn climb_once(
    nominal: &Planning,
    model: &OutageModel,
    scheme: Scheme,
    (base, c0): (&Candidate, &Candidate),
    levels: Vec<f64>,
    policy: EhOutagePolicy,
) -> crate::error::Result<Option<Candidate>> {
    let nominal_gains = Levels {
        connection: None,
        secrecy: None,
        eh: None,
    };
    let factors = pressure_factors(nominal, model, scheme, base, &levels);
    let gains = OutageGains::new(nominal, &model.channel, scheme, &nominal_gains, factors);
    let planning = nominal.with_model(Arc::new(gains));
    let start = vec![("base plan".into(), base.design.clone())];
    let (d1, run) = eh_aware::plan_from(&planning, scheme, start, OUTAGE_CLIMB, Instant::now())?;
    if d1 == base.design || d1 == c0.design {
        return Ok(None);
    }
    let cap = Levels::of(&nominal.mission.planner.targets).secrecy;
    let c = Candidate::new(model, scheme, d1, cap, policy, run);
    Ok(Some(Candidate {
        eh_levels: levels,
        ..c
    }))
}

/// The harvest factors of `base`'s slots above their EH level `levels[n]`: the fixed-rate
/// planner's `E[R] / q_{e_n}(R)`, at most [`PRESSURE_HEADROOM`] of the largest factor at which
/// `base` still meets EH at the planning gains (`R / (Psi_H / eta - N0)`, so that the climb
/// starts feasible; the next round presses further); 1 where EH needs nothing.
fn pressure_factors(
    planning: &Planning,
    model: &OutageModel,
    scheme: Scheme,
    base: &Candidate,
    levels: &[f64],
) -> Vec<f64> {
    let link = &planning.link;
    let need = link.eh_power_needed_mw();
    let factors = harvest_factors(model, scheme, &base.design, levels);
    factors
        .into_iter()
        .zip(&base.chosen.slots)
        .zip(levels)
        .enumerate()
        .map(|(n, ((m, s), &e))| {
            if s.eh_outage <= e {
                return 1.0;
            }
            let received = link.received_power(scheme, &base.design.slot(n)) - link.noise_mw;
            let feasible = if need > 0.0 {
                received / need
            } else {
                f64::INFINITY
            };
            m.min(PRESSURE_HEADROOM * feasible).max(1.0)
        })
        .collect()
}
