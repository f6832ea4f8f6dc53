//! The mode search of the `eh-aware` method: move the boundaries between transmitting and
//! energy-only runs of slots.
//!
//! A slot is *transmitting* when its secrecy rate is > 0 and *energy-only* otherwise (it counts
//! 0 in the ASR and only feeds the harvester). A local method never switches a slot's mode by
//! itself: between the two lies a region where the slot's rate is negative, which the true
//! ASR does not reward. The search tries, at every boundary between a transmitting and an
//! energy-only run, to move the boundary by `k` slots either way (`shift_sizes`):
//!
//! 1. the moved slots copy their powers from the nearest slot of the mode they join; EH is
//!    repaired (the source power raised to its EH bound where needed) and the budgets are
//!    repaired (the excess taken from every slot's power above its EH bound, in proportion);
//! 2. the joint trust-region loop ([`super::joint::polish`]) maximises the smooth rate summed
//!    over the new pattern's transmitting slots, then the true ASR, both moving only the
//!    slots of `trial_window` (the others stay as they are: a trial costs what its window
//!    does, not what N does; the refine pass after the search moves every slot again);
//! 3. the trial replaces the plan when its true ASR is higher (by more than the search's
//!    keep gain: the explore pass's stopping gain, `EXPLORE_STOP_GAIN_BPS_HZ`) and it
//!    passes the audit; the search then starts over from it, until no move helps or
//!    `MAX_ROUNDS` rounds have run.
//!
//! The trials of a round run side by side in groups of the thread pool's size and are judged
//! in order (`try_moves`), so the plan and its history do not depend on the thread count.

use super::joint::{polish, ActiveSet, PolishSettings};
use super::power_step::{jammer_eh_bound, source_eh_bound};
use super::true_asr;
use crate::design::Design;
use crate::link::{Scheme, SlotGains};
use crate::plan::context::Planning;
use crate::plan::executor::{AcceptRule, Iterate, Verdict};
use crate::plan_file::history::{Block, HistoryEntry, PlanStatus, StepStatus};
use rayon::prelude::*;
use std::time::Instant;

/// Rounds of the search (each accepts at most one move).
pub(crate) const MAX_ROUNDS: usize = 12;
/// The least number of slots on each side of a trial's moved slots that its polish moves
/// ([`trial_window`]).
pub(crate) const TRIAL_WINDOW_MARGIN: usize = 16;
/// The relative margin by which a budget repair takes more than the excess.
const BUDGET_REPAIR_MARGIN: f64 = 1.0 + 1e-12;

/// Which slots transmit (secrecy rate > 0).
pub fn transmitting(planning: &Planning, scheme: Scheme, design: &Design) -> Vec<bool> {
    (0..design.slots())
        .map(|n| planning.smooth_secrecy(scheme, n, &design.slot(n)) > 0.0)
        .collect()
}

/// The boundaries of a pattern: every `b` with `mode[b - 1] != mode[b]`.
pub fn boundaries(mode: &[bool]) -> Vec<usize> {
    (1..mode.len())
        .filter(|&b| mode[b - 1] != mode[b])
        .collect()
}

/// The boundary shifts tried: 1, 2, 4, ... slots, up to a tenth of the mission (at least 1).
pub(crate) fn shift_sizes(slots: usize) -> Vec<usize> {
    let cap = (slots / 10).max(1);
    std::iter::successors(Some(1usize), |k| Some(k * 2))
        .take_while(|&k| k <= cap)
        .collect()
}

/// Lower `powers` so that they sum to at most `budget`, taking the excess from each slot's
/// power above its bound in proportion; `false` when even the bounds exceed the budget.
fn fit_budget(powers: &mut [f64], bounds: &[f64], budget: f64) -> bool {
    let total: f64 = powers.iter().sum();
    let excess = total - budget;
    if excess <= 0.0 {
        return true;
    }
    let room: f64 = powers
        .iter()
        .zip(bounds)
        .map(|(p, b)| (p - b).max(0.0))
        .sum();
    if room <= excess {
        return false;
    }
    // A hair more than the excess, so that rounding cannot leave the sum above the budget.
    let f = (excess * BUDGET_REPAIR_MARGIN) / room;
    for (p, b) in powers.iter_mut().zip(bounds) {
        let r = (*p - b).max(0.0);
        *p -= f * r;
    }
    true
}

/// `design` with the slots `moved` switched to the mode `to_transmitting`: powers copied from
/// `from` (the nearest slot of that mode), EH and budgets repaired, zeta EH-tight. `None` when
/// the budgets cannot be met.
pub fn switch_slots(
    planning: &Planning,
    scheme: Scheme,
    design: &Design,
    moved: &[usize],
    from: usize,
) -> Option<Design> {
    let (mission, link) = (planning.mission, planning.link);
    let n = design.slots();
    let mut d = design.clone();
    let gains: Vec<SlotGains> = (0..n)
        .map(|k| planning.slot_gains(k, d.q_s()[k], d.q_j()[k]))
        .collect();
    for &m in moved {
        d.p_s_mw_mut()[m] = design.p_s_mw()[from];
        if scheme.has_jammer() {
            d.p_j_mw_mut()[m] = design.p_j_mw()[from];
        }
        let lb = source_eh_bound(&link, scheme, d.p_j_mw()[m], &gains[m]);
        d.p_s_mw_mut()[m] = d.p_s_mw()[m]
            .max(lb)
            .min(mission.source.peak_power_mw.max(lb));
    }
    if scheme.has_jammer() {
        let bounds: Vec<f64> = (0..n)
            .map(|k| jammer_eh_bound(&link, d.p_s_mw()[k], &gains[k]))
            .collect();
        if !fit_budget(
            d.p_j_mw_mut(),
            &bounds,
            mission.jammer.average_power_mw * n as f64,
        ) {
            return None;
        }
    }
    let bounds: Vec<f64> = (0..n)
        .map(|k| source_eh_bound(&link, scheme, d.p_j_mw()[k], &gains[k]))
        .collect();
    if !fit_budget(
        d.p_s_mw_mut(),
        &bounds,
        mission.source.average_power_mw * n as f64,
    ) {
        return None;
    }
    planning.set_eh_tight_psr(scheme, &mut d);
    Some(d)
}

/// One trial move: the slots moved and the slot they copy from.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeMove {
    pub moved: Vec<usize>,
    pub from: usize,
    pub to_transmitting: bool,
}

/// Every move of every boundary of `mode` by every size of `shift_sizes`.
pub fn moves(mode: &[bool]) -> Vec<ModeMove> {
    let n = mode.len();
    let mut out = Vec::new();
    for b in boundaries(mode) {
        for k in shift_sizes(n) {
            // The run left of b is mode[b-1], right of it mode[b]. Growing the left run moves
            // slots b.. into it; growing the right run moves slots ..b-1 into it.
            let right: Vec<usize> = (b..(b + k).min(n)).collect();
            let left: Vec<usize> = (b.saturating_sub(k)..b).collect();
            out.push(ModeMove {
                moved: right,
                from: b - 1,
                to_transmitting: mode[b - 1],
            });
            out.push(ModeMove {
                moved: left,
                from: b,
                to_transmitting: mode[b],
            });
        }
    }
    out
}

/// What a trial move is, for its history note.
fn describe(round: usize, mv: &ModeMove) -> String {
    format!(
        "round {}: slots {}..={} to {} (powers of slot {})",
        round + 1,
        mv.moved.first().copied().unwrap_or(0),
        mv.moved.last().copied().unwrap_or(0),
        if mv.to_transmitting {
            "transmitting"
        } else {
            "energy-only"
        },
        mv.from
    )
}

/// The slots a trial's polish moves: the moved slots and, on each side, as many more as were
/// moved, at least [`TRIAL_WINDOW_MARGIN`]. A move changes the plan near the boundary it
/// shifts; the slots far from it keep their values in the trial (the refine pass after the
/// search moves every slot again), so a trial costs what its window does, not what N does.
fn trial_window(mv: &ModeMove, slots: usize) -> std::ops::Range<usize> {
    let lo = mv
        .moved
        .iter()
        .copied()
        .min()
        .unwrap_or(mv.from)
        .min(mv.from);
    let hi = mv
        .moved
        .iter()
        .copied()
        .max()
        .unwrap_or(mv.from)
        .max(mv.from)
        + 1;
    let margin = mv.moved.len().max(TRIAL_WINDOW_MARGIN);
    lo.saturating_sub(margin)..(hi + margin).min(slots)
}

/// A trial's polished design and whether its last polish converged, or why it was not made.
type TrialResult = Result<(Design, bool), &'static str>;

/// The trial of `mv` from `best`: the switched design, polished on the new pattern, then on
/// the true ASR; `Err(why)` when the switched design cannot be made (budgets) or breaks the
/// audit. The flag says whether the last polish converged.
fn trial(it: &Iterate, mode: &[bool], mv: &ModeMove, settings: &PolishSettings) -> TrialResult {
    let (planning, scheme) = (it.planning, it.scheme);
    let Some(start) = switch_slots(planning, scheme, &it.design, &mv.moved, mv.from) else {
        return Err("; budgets cannot be met");
    };
    if !planning
        .audit(scheme, &start)
        .passes(settings.audit_tolerance)
    {
        return Err("; switched design breaks the audit");
    }
    let mut pattern = mode.to_vec();
    for &m in &mv.moved {
        pattern[m] = mv.to_transmitting;
    }
    let settings = &PolishSettings {
        window: Some(trial_window(mv, mode.len())),
        ..settings.clone()
    };
    let (d, _) = polish(
        planning,
        scheme,
        start,
        &ActiveSet::Slots(pattern),
        settings,
        None,
    );
    let (d, status) = polish(
        planning,
        scheme,
        d,
        &ActiveSet::Transmitting,
        settings,
        None,
    );
    Ok((d, status == PlanStatus::Converged))
}

/// One round of the search: the trials of every move of `mode`, in order, until one is
/// accepted (then `it` holds it and the result is `true`). The trials run side by side in
/// groups of the pool's size; the results of a group are judged in order and those after an
/// accepted one are dropped unrecorded, so the history and the plan are those of trying the
/// moves one by one, on any number of threads.
fn try_moves(
    it: &mut Iterate,
    round: usize,
    mode: &[bool],
    settings: &PolishSettings,
    (history, iteration): (&mut Vec<HistoryEntry>, usize),
) -> bool {
    let (planning, scheme) = (it.planning, it.scheme);
    let all = moves(mode);
    let group = rayon::current_num_threads().max(1);
    for moves in all.chunks(group) {
        let trials: Vec<(TrialResult, f64)> = {
            let at: &Iterate = it;
            moves
                .par_iter()
                .map(|mv| {
                    let t = Instant::now();
                    let r = trial(at, mode, mv, settings);
                    (r, t.elapsed().as_secs_f64())
                })
                .collect()
        };
        for (mv, (result, seconds)) in moves.iter().zip(trials) {
            let t = Instant::now();
            let mut note = describe(round, mv);
            let (candidate, converged) = match result {
                Ok((d, converged)) => (Some(d), converged),
                Err(why) => {
                    note.push_str(why);
                    let mut e = it.entry(
                        iteration,
                        Block::Mode,
                        StepStatus::JointLoop,
                        t,
                        false,
                        note,
                    );
                    e.seconds += seconds;
                    history.push(e);
                    continue;
                }
            };
            let judged = it.judge(candidate, true_asr(planning, scheme));
            let accepted = judged.verdict.accepted();
            if !accepted {
                note.push_str(&rejection_note(&judged.verdict, judged.value, converged));
            }
            let mut e = it.entry(
                iteration,
                Block::Mode,
                StepStatus::JointLoop,
                t,
                accepted,
                note,
            );
            e.seconds += seconds;
            history.push(e);
            if accepted {
                return true;
            }
        }
    }
    false
}

/// Why a trial was not kept, for its history note.
fn rejection_note(verdict: &Verdict, value: f64, converged: bool) -> String {
    format!(
        "; rejected: ASR would be {value:.6}{}{}",
        if matches!(verdict, Verdict::BreaksAudit(_)) {
            ", audit fails"
        } else {
            ""
        },
        if converged {
            ""
        } else {
            " (polish hit its step cap)"
        }
    )
}

/// How the search runs: the joint loop's settings for every trial, the gain by which a
/// trial must raise the true ASR to be kept, and the most rounds.
#[derive(Debug, Clone)]
pub struct SearchSettings {
    pub polish: PolishSettings,
    /// A trial is kept when it raises the true ASR by more than this (bits/s/Hz). A kept move
    /// starts a new round of every trial, so a move worth less than the pass's stopping gain
    /// is not worth keeping.
    pub(crate) keep_gain_bps_hz: f64,
    pub(crate) rounds: usize,
}

/// The search from `design` (feasible, zeta EH-tight): returns the best design found. It
/// opens the history with an "init" entry (the design it starts from); every trial is
/// recorded as block "mode" (accepted when it became the plan). A trial is kept when it
/// passes the audit (`search.polish.audit_tolerance`) and gains more than
/// `search.keep_gain_bps_hz`.
pub fn mode_search(
    planning: &Planning,
    scheme: Scheme,
    design: Design,
    iteration: usize,
    history: &mut Vec<HistoryEntry>,
    search: &SearchSettings,
) -> Design {
    let t0 = Instant::now();
    let settings = &search.polish;
    let rule = AcceptRule::improves(search.keep_gain_bps_hz);
    let tol = settings.audit_tolerance;
    let mut it = Iterate::new(
        planning,
        scheme,
        design,
        tol,
        rule,
        true_asr(planning, scheme),
    );
    // The search starts from the best end point: like a start, it opens with "init".
    let note = "start: the best end point, for the mode search".to_string();
    history.push(it.entry(
        iteration,
        Block::Init,
        StepStatus::ClosedForm,
        t0,
        true,
        note,
    ));
    for round in 0..search.rounds {
        let mode = transmitting(planning, scheme, &it.design);
        if !try_moves(&mut it, round, &mode, settings, (history, iteration)) {
            break;
        }
    }
    it.design
}
