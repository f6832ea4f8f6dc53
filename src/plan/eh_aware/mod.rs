//! The `eh-aware` planner: ascent on the **true** ASR `(1/N) sum [I_M - I_E_max]_+` with the
//! PSR eliminated, so that the energy-harvesting constraint stops pinning the variables
//! (docs/planner.md, "eh-aware"; docs/eh-aware.md, "zeta eliminated" and "the joint
//! trust-region step").
//!
//! - zeta is never a variable: for any powers and positions the optimal zeta is the EH-tight
//!   `zeta* = [1 - Psi_H / (eta C)]_+` (`I_M` increases with zeta), so every design it holds has
//!   `zeta = zeta*` and EH becomes `eta C >= Psi_H`.
//! - **Power step** (`p_eh`, [`power_step`](mod@power_step)): per-slot grids of `(P_S, P_J)` with the budgets
//!   dualised; it chooses each slot's mode (transmitting or energy-only) and moves budget
//!   between slots far.
//! - **Joint step** (`joint`, [`joint`]): every power and both routes at once, one convex
//!   program per trust-region step with conservative constraints, solved by the banded
//!   interior-point method (`solve::banded`; Clarabel where it fails).
//! - **Starts**: the baseline (EH-tight), Algorithm 1's result (when it gains more than
//!   `EXPLORE_STOP_GAIN_BPS_HZ` on it), and the baseline
//!   with the source hovering `HOVER_OFFSETS` beyond D away from `w_E_hat`, climbed side by
//!   side; the best end point then goes through the **mode search** ([`mode_search`]), which
//!   moves the boundaries between transmitting and energy-only runs. Both run in the
//!   `Pass::Explore` pass; the search's result is climbed once more in the `Pass::Refine`
//!   pass, to the method's full precision. Every accepted step passes the audit (<=
//!   [`AUDIT_TOLERANCE`]) and raises the true ASR, so within a start the history's ASR never
//!   decreases.

pub mod joint;
pub mod mode_search;
pub mod power_step;

use super::baseline::baseline_route;
use super::context::Planning;
use super::executor::{AcceptRule, Iterate, Verdict};
use super::{paper, AUDIT_TOLERANCE};
use crate::design::Design;
use crate::error::SolverFailure;
use crate::link::{LinkModel, Scheme};
use crate::plan_file::history::{Block, HistoryEntry, PlanStatus, StepStatus};
use crate::plan_file::PlannerRun;
use joint::{polish, ActiveSet, PolishSettings};
use mode_search::SearchSettings;
use power_step::power_step;
use rayon::prelude::*;
use std::time::Instant;

/// The name of the refine pass's start in the history.
const REFINE_START: &str = "refine: the best point of the explore pass";
/// Offsets of the extra hover starts beyond D, away from `w_E_hat` (length units).
pub(crate) const HOVER_OFFSETS: [f64; 2] = [0.3, 0.6];
/// A step is accepted when it raises the ASR by more than this (bits/s/Hz).
pub const MIN_GAIN_BPS_HZ: f64 = 1e-9;
/// The refine pass stops when an iteration raises the ASR by less than this (bits/s/Hz).
pub(crate) const STOP_GAIN_BPS_HZ: f64 = 1e-6;
/// The explore pass (every start, the mode search's trials) stops when an iteration raises
/// the ASR by less than this (bits/s/Hz).
pub(crate) const EXPLORE_STOP_GAIN_BPS_HZ: f64 = 1e-5;
/// Outer iterations per start.
pub(crate) const MAX_ITERATIONS: usize = 30;
/// Joint trust-region steps after the block ascent of each start.
pub(crate) const JOINT_STEPS: usize = 200;
/// The joint loop stops when the model predicts less than this share of its pass's
/// iteration stop gain.
const JOINT_STOP_SHARE: f64 = 0.1;

/// How precisely one climb converges. The method climbs every start and runs the mode
/// search in the [`Pass::Explore`] pass, which stops where the remaining gains are small
/// (below [`EXPLORE_STOP_GAIN_BPS_HZ`] per iteration), then climbs the winner once more in
/// the [`Pass::Refine`] pass to the full precision ([`STOP_GAIN_BPS_HZ`]): the long tails of
/// the trust-region loops are paid once, not once per start and trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Pass {
    Explore,
    Refine,
}

impl Pass {
    /// An iteration that raises the ASR by less than this ends the climb (bits/s/Hz).
    pub(crate) fn stop_gain_bps_hz(self) -> f64 {
        match self {
            Pass::Explore => EXPLORE_STOP_GAIN_BPS_HZ,
            Pass::Refine => STOP_GAIN_BPS_HZ,
        }
    }

    /// The joint loop's settings in this pass.
    pub fn polish_settings(self) -> PolishSettings {
        PolishSettings {
            max_steps: JOINT_STEPS,
            min_gain: MIN_GAIN_BPS_HZ,
            stop_gain: self.stop_gain_bps_hz() * JOINT_STOP_SHARE,
            audit_tolerance: AUDIT_TOLERANCE,
            solvers: joint::JointSolvers::default(),
            window: None,
        }
    }
}

/// The joint polish's settings of the refine pass (the method's full precision).
pub fn polish_settings() -> PolishSettings {
    Pass::Refine.polish_settings()
}

/// The true ASR at the planning gains, the objective of every accepting step of this method.
pub(crate) fn true_asr<'p>(
    planning: &'p Planning<'p>,
    scheme: Scheme,
) -> impl Fn(&LinkModel, &Design) -> f64 + 'p {
    move |_, d| planning.asr(scheme, d)
}

/// The note of a power step that was not kept.
fn power_step_note(start_note: &str, verdict: &Verdict, value: f64) -> String {
    match verdict {
        Verdict::Accepted => start_note.to_string(),
        Verdict::NoCandidate => {
            format!("{start_note}; no feasible candidate, previous iterate kept")
        }
        Verdict::BreaksAudit(_) | Verdict::NotBetter => {
            format!("{start_note}; rejected: ASR would be {value:.6}")
        }
    }
}

/// Run the ascent from one feasible start, appending to `history`: per iteration the power
/// step (`p_eh`: per-slot modes and both budgets at fixed routes), then the joint trust-region
/// loop (`joint`: all powers and both routes at once). Returns the end design, the iterations
/// used and how it ended: `Converged` (the stopping rule), `MaxIterations` (the cap) or
/// `SolverFailure` (a joint loop ended on solver failures; the design is the last good
/// iterate). `pass` says how precisely it converges.
pub(crate) fn ascend(
    planning: &Planning,
    scheme: Scheme,
    (start, start_name): (Design, &str),
    history: &mut Vec<HistoryEntry>,
    max_iterations: usize,
    pass: Pass,
) -> (Design, usize, PlanStatus) {
    let t0 = Instant::now();
    let note = format!("start: {start_name}");
    let mut design = start;
    planning.set_eh_tight_psr(scheme, &mut design);
    let rule = AcceptRule::improves(MIN_GAIN_BPS_HZ);
    let mut it = Iterate::new(
        planning,
        scheme,
        design,
        AUDIT_TOLERANCE,
        rule,
        true_asr(planning, scheme),
    );
    history.push(it.entry(
        0,
        Block::Init,
        StepStatus::ClosedForm,
        t0,
        true,
        note.clone(),
    ));
    let mut iterations = 0;
    let mut converged = false;
    let mut solver_failed = false;
    for k in 1..=max_iterations {
        iterations = k;
        let at_start = it.value;
        let t = Instant::now();
        let judged = it.judge(
            power_step(planning, scheme, &it.design),
            true_asr(planning, scheme),
        );
        let entry_note = power_step_note(&note, &judged.verdict, judged.value);
        let accepted = judged.verdict.accepted();
        history.push(it.entry(
            k,
            Block::PowerStep,
            StepStatus::GridDual,
            t,
            accepted,
            entry_note,
        ));
        // The joint loop accepts a step only when it raises the ASR and passes the audit.
        // It only ever returns a design whose ASR is at least the one it was given.
        let (polished, status) = polish(
            planning,
            scheme,
            it.design.clone(),
            &ActiveSet::Transmitting,
            &pass.polish_settings(),
            Some((history, k, &note)),
        );
        solver_failed |= status == PlanStatus::SolverFailure;
        it.value = planning.asr(scheme, &polished);
        it.design = polished;
        if it.value - at_start < pass.stop_gain_bps_hz() {
            converged = true;
            break;
        }
    }
    let status = if solver_failed {
        PlanStatus::SolverFailure
    } else if converged {
        PlanStatus::Converged
    } else {
        PlanStatus::MaxIterations
    };
    (it.design, iterations, status)
}

/// The `eh-aware` method at the gains of `planning`: the ascent from the baseline and from
/// Algorithm 1's result; the best end point.
pub fn plan(planning: &Planning, scheme: Scheme) -> crate::error::Result<(Design, PlannerRun)> {
    plan_with_starts(planning, scheme, Vec::new())
}

/// [`plan`] with `extra` starts (name, design) tried after the usual ones.
pub(crate) fn plan_with_starts(
    planning: &Planning,
    scheme: Scheme,
    extra: Vec<(String, Design)>,
) -> crate::error::Result<(Design, PlannerRun)> {
    let started = Instant::now();
    let mission = planning.mission;
    let mut starts: Vec<(String, Design)> = vec![(
        "baseline".into(),
        paper::initial_design(planning, scheme, paper::InitialPsr::EhTight),
    )];
    if let Ok((d, _)) = paper::plan(&planning.as_nominal(), scheme) {
        // Algorithm 1 often returns its start (the EH freeze) or a point barely above it: its
        // climb would repeat the baseline's, so it is a start only when it gains more than an
        // explore iteration must.
        let gain = planning.asr(scheme, &d) - planning.asr(scheme, &starts[0].1);
        if gain > EXPLORE_STOP_GAIN_BPS_HZ {
            starts.push(("paper".into(), d));
        }
    }
    let first = starts[0].1.clone();
    starts.extend(hover_starts(planning, scheme, &first, ""));
    // With several eavesdroppers, the baseline and its hovers with the jammer flying to each
    // further disc that contends for some slot's worst case on the baseline (the baseline's
    // own flies to the first); a start that breaks the audit is left out.
    if scheme.has_jammer() {
        let eves = &planning.link.eves;
        let contends = |k: usize| {
            (0..first.slots()).any(|n| {
                planning
                    .contending_discs(scheme, n, &first.slot(n))
                    .contains(&k)
            })
        };
        for (k, disc) in eves.iter().enumerate().skip(1) {
            if eves[..k].iter().any(|e| e.estimate == disc.estimate) || !contends(k) {
                continue;
            }
            let mut d = first.clone();
            d.q_j_mut().copy_from_slice(&baseline_route(
                mission.jammer.start,
                disc.estimate,
                mission.jammer.end,
                mission.time.slots,
                mission.step(),
            ));
            planning.set_eh_tight_psr(scheme, &mut d);
            let tag = format!(", J to eavesdropper {}", k + 1);
            let hovers = hover_starts(planning, scheme, &d, &tag);
            starts.push((format!("baseline{tag}"), d));
            starts.extend(hovers);
        }
    }
    starts.extend(extra);
    plan_from(planning, scheme, starts, Climb::full(planning), started)
}

/// The starts with the source of `base` hovering a little beyond D, on the side away from the
/// eavesdropper estimate nearest to D (`tag` ends their names).
fn hover_starts(
    planning: &Planning,
    scheme: Scheme,
    base: &Design,
    tag: &str,
) -> Vec<(String, Design)> {
    let mission = planning.mission;
    let g = &mission.geometry;
    let away = g.destination - planning.link.nearest_eve_estimate(g.destination);
    if away.norm() <= 0.0 {
        return Vec::new();
    }
    let e = away / away.norm();
    HOVER_OFFSETS
        .iter()
        .map(|&offset| {
            let mut d = base.clone();
            d.q_s_mut().copy_from_slice(&baseline_route(
                mission.source.start,
                g.destination + e * offset,
                mission.source.end,
                mission.time.slots,
                mission.step(),
            ));
            planning.set_eh_tight_psr(scheme, &mut d);
            (format!("hover S at D + {offset} (away from E){tag}"), d)
        })
        .collect()
}

/// How far [`plan_from`] climbs: the joint loop's iteration cap per start and the rounds of
/// the mode search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Climb {
    pub max_iterations: usize,
    pub(crate) mode_rounds: usize,
}

impl Climb {
    /// The method's own: the mission's iteration cap (at most [`MAX_ITERATIONS`]) and
    /// [`mode_search::MAX_ROUNDS`].
    pub fn full(planning: &Planning) -> Climb {
        Climb {
            max_iterations: planning.mission.planner.max_iterations.min(MAX_ITERATIONS),
            mode_rounds: mode_search::MAX_ROUNDS,
        }
    }
}

/// One start's climb in the explore pass.
struct StartClimb {
    design: Design,
    iterations: usize,
    ended: PlanStatus,
    history: Vec<HistoryEntry>,
}

/// The explore pass from one start (zeta made EH-tight first); `None` when the start breaks
/// the audit.
fn climb_start(
    planning: &Planning,
    scheme: Scheme,
    (mut start, name): (Design, &str),
    max_iterations: usize,
) -> Option<StartClimb> {
    planning.set_eh_tight_psr(scheme, &mut start);
    if !planning.audit(scheme, &start).passes(AUDIT_TOLERANCE) {
        return None;
    }
    let mut history = Vec::new();
    let (design, iterations, ended) = ascend(
        planning,
        scheme,
        (start, name),
        &mut history,
        max_iterations,
        Pass::Explore,
    );
    Some(StartClimb {
        design,
        iterations,
        ended,
        history,
    })
}

/// The ascent from each of `starts` (name, design) and the mode search from the best end
/// point in the explore pass, then the refine pass from the search's result, as far as
/// `climb` says; `started` is when planning began (the run's seconds count from it).
pub(crate) fn plan_from(
    planning: &Planning,
    scheme: Scheme,
    starts: Vec<(String, Design)>,
    climb: Climb,
    started: Instant,
) -> crate::error::Result<(Design, PlannerRun)> {
    // The starts climb side by side (each is deterministic); their histories and results
    // are then taken in the order of `starts`, so the plan does not depend on the threads.
    let climbs: Vec<Option<StartClimb>> = starts
        .into_par_iter()
        .map(|(name, start)| climb_start(planning, scheme, (start, &name), climb.max_iterations))
        .collect();
    let mut history = Vec::new();
    let mut best: Option<(f64, Design)> = None;
    let mut iterations = 0;
    // The plan's status: solver-failure if any climb's joint loop ended on solver failures
    // (its history says where), else max-iterations if any climb hit the cap.
    let mut status = PlanStatus::Converged;
    let cap = climb.max_iterations;
    for c in climbs.into_iter().flatten() {
        history.extend(c.history);
        iterations += c.iterations;
        status = status.combine(c.ended);
        let a = planning.asr(scheme, &c.design);
        if best.as_ref().is_none_or(|(b, _)| a > *b) {
            best = Some((a, c.design));
        }
    }
    let Some((_, design)) = best else {
        return Err(SolverFailure {
            scheme: scheme.to_string(),
            block: "eh-aware's starts".into(),
            status: "no start is feasible".into(),
        }
        .into());
    };
    let search = SearchSettings {
        polish: Pass::Explore.polish_settings(),
        keep_gain_bps_hz: Pass::Explore.stop_gain_bps_hz(),
        rounds: climb.mode_rounds,
    };
    let design = mode_search::mode_search(
        planning,
        scheme,
        design,
        iterations + 1,
        &mut history,
        &search,
    );
    let (design, it, ended) = ascend(
        planning,
        scheme,
        (design, REFINE_START),
        &mut history,
        cap,
        Pass::Refine,
    );
    iterations += it;
    status = status.combine(ended);
    Ok((
        design,
        PlannerRun {
            status,
            history,
            iterations,
            plan_seconds: started.elapsed().as_secs_f64(),
        },
    ))
}
