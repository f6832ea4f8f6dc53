//! The paper's Algorithm 1: block coordinate ascent on the smooth objective
//! `(1/N) sum (I_M - I_E_max)` over the blocks P_S (P2), P_J (P4), zeta (P6), q_S (P9/P11)
//! and q_J (P14), one convex (or exactly solved) sub-problem per block per iteration.
//! FUJ and GJT run all five blocks; WoJ runs P_S, zeta and q_S. With several eavesdroppers
//! every block takes the largest eavesdropper rate over the discs that contend for a slot
//! (docs/model.md section 12): exactly in P2, through the concave largest-of-convex term in P4,
//! and through one epigraph variable per slot in the trajectory programs.
//!
//! After every block the true objective is evaluated on the candidate design, with both the
//! smooth objective (what Algorithm 1 maximises) and the true ASR (with `[.]_+`) recorded. A
//! candidate is **rejected** (the previous iterate kept, `accepted = false` with a note) when
//! it lowers the smooth objective by more than rounding ([`ROUNDING_TOLERANCE`]), or breaks
//! the audit by more than [`AUDIT_TOLERANCE`]. A Clarabel status other than `Solved` is recorded in the history; a
//! status that gives no usable solution (anything but `Solved` / `AlmostSolved`) ends the run
//! with [`PlanStatus::SolverFailure`] and the last good iterate.
//!
//! Stopping rule (the paper's): the smooth objective rose by less than
//! `mission.planner.tolerance` over an iteration, or `max_iterations` iterations ran.
//!
//! [`run`] takes any feasible initial design, so the dependence on the initial zeta can be
//! measured ([`InitialPsr`]); [`plan`] starts from the baseline with the EH-tight zeta.

pub mod jammer_trajectory;
pub mod power;
pub mod source_trajectory;

use super::context::Planning;
use super::executor::{AcceptRule, Iterate, Verdict};
use super::{baseline, AUDIT_TOLERANCE};
use crate::audit::Audit;
use crate::design::Design;
use crate::error::SolverFailure;
use crate::link::{LinkModel, Scheme};
use crate::plan_file::history::{Block, ConicStatus, PlanStatus, StepStatus};
use crate::plan_file::PlannerRun;
use crate::solve::conic::ConicSettings;
use jammer_trajectory::JammerTrajectorySurrogate;
use power::{jammer_power_block, source_power_block};
use source_trajectory::{SourceTrajectorySurrogate, TrajectorySolve};
use std::time::Instant;

/// A candidate whose smooth objective is lower by at most this (bits/s/Hz) is the same point
/// up to floating-point rounding (a closed-form block recomputing the current iterate) and is
/// accepted; any larger decrease is rejected.
pub const ROUNDING_TOLERANCE: f64 = 1e-12;

/// The blocks of Algorithm 1 a scheme runs, in order (WoJ has no jammer blocks).
pub fn block_sequence(scheme: Scheme) -> &'static [Block] {
    if scheme.has_jammer() {
        &[
            Block::SourcePower,
            Block::JammerPower,
            Block::Psr,
            Block::SourceTrajectory,
            Block::JammerTrajectory,
        ]
    } else {
        &[Block::SourcePower, Block::Psr, Block::SourceTrajectory]
    }
}

/// Settings of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Algorithm1Options {
    /// Stop when the smooth objective rises by less than this over an iteration (bits/s/Hz).
    pub tolerance: f64,
    pub max_iterations: usize,
    pub conic: ConicSettings,
}

impl Algorithm1Options {
    pub fn from_mission(planning: &Planning) -> Algorithm1Options {
        let mission = planning.mission;
        Algorithm1Options {
            tolerance: mission.planner.tolerance,
            max_iterations: mission.planner.max_iterations,
            conic: ConicSettings::default(),
        }
    }
}

/// The initial zeta of a run started from the baseline route and average powers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InitialPsr {
    /// The EH-tight closed form (P6): the paper's initial point.
    EhTight,
    /// `factor` times the EH-tight value, `0 <= factor <= 1` (0: all power to the harvester).
    ScaledTight(f64),
}

/// The baseline route and average powers with the given initial zeta.
///
/// Algorithm 1 needs a feasible start. Where the average source power cannot meet EH even with
/// zeta = 0 (e.g. WoJ far from D with alpha = 3), the source power is levelled instead:
/// `P_S[n] = max(lb_n, c)` with `lb_n` the least power that meets EH at zeta = 0 and `c` the
/// level that spends the budget. When the baseline meets EH everywhere, `c = P_bar_S` and the
/// powers are the averages unchanged.
pub fn initial_design(planning: &Planning, scheme: Scheme, psr: InitialPsr) -> Design {
    let mission = planning.mission;
    let mut design = baseline(planning, scheme);
    let link = planning.link;
    let mut zero_psr = design.clone();
    zero_psr.zeta_mut().fill(0.0);
    let lower: Vec<f64> = (0..design.slots())
        .map(|n| power::SourcePowerSlot::new(&link, scheme, &zero_psr, n).lower_mw)
        .collect();
    let average = mission.source.average_power_mw;
    let budget = average * design.slots() as f64;
    if lower.iter().any(|&l| l > average)
        && lower.iter().all(|&l| l <= mission.source.peak_power_mw)
        && lower.iter().sum::<f64>() <= budget
    {
        let spend = |c: f64| lower.iter().map(|&l| l.max(c)).sum::<f64>();
        let (mut lo, mut hi) = (0.0, average);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if spend(mid) > budget {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        for (p, &l) in design.p_s_mw_mut().iter_mut().zip(&lower) {
            *p = l.max(lo);
        }
        design.set_eh_tight_psr(&link, scheme);
    }
    if let InitialPsr::ScaledTight(f) = psr {
        for z in design.zeta_mut() {
            *z *= f;
        }
    }
    design
}

/// What one block produced.
pub(crate) struct BlockResult {
    /// The candidate design, when the block produced one.
    pub candidate: Option<Design>,
    /// Closed form, pinned or the Clarabel status.
    pub status: StepStatus,
    /// Whether a solver failed to give a usable solution.
    pub failed: bool,
    pub note: String,
}

/// Every slot of the route is pinned (see [`super::route`]): the block's feasible set is
/// the current route, so it is the block's solution and no solver runs.
fn pinned(design: &Design) -> BlockResult {
    BlockResult {
        candidate: Some(design.clone()),
        status: StepStatus::Pinned,
        failed: false,
        note: "every slot pinned: the feasible set is the current route".into(),
    }
}

fn conic_result(design: &Design, solve: TrajectorySolve, source: bool) -> BlockResult {
    let status = StepStatus::from(solve.solution.status);
    if !solve.solution.is_usable() || solve.route.len() != design.slots() {
        return BlockResult {
            candidate: None,
            status,
            failed: true,
            note: format!("no usable solution ({})", solve.problem_summary),
        };
    }
    let mut candidate = design.clone();
    if source {
        candidate.q_s_mut().copy_from_slice(&solve.route);
    } else {
        candidate.q_j_mut().copy_from_slice(&solve.route);
    }
    let note = if status == StepStatus::Conic(ConicStatus::Solved) {
        String::new()
    } else {
        format!(
            "reduced accuracy after {} Clarabel iterations",
            solve.solution.iterations
        )
    };
    BlockResult {
        candidate: Some(candidate),
        status,
        failed: false,
        note,
    }
}

/// Run one block of Algorithm 1 on `design` (which it leaves unchanged).
pub(crate) fn run_block(
    planning: &Planning,
    scheme: Scheme,
    block: Block,
    design: &Design,
    conic: &ConicSettings,
) -> BlockResult {
    let closed = |candidate: Design| BlockResult {
        candidate: Some(candidate),
        status: StepStatus::ClosedForm,
        failed: false,
        note: String::new(),
    };
    match block {
        Block::SourcePower => {
            let (_, alloc) = source_power_block(planning, scheme, design);
            let mut candidate = design.clone();
            candidate.p_s_mw_mut().copy_from_slice(&alloc.power_mw);
            closed(candidate)
        }
        Block::JammerPower => {
            let (_, alloc) = jammer_power_block(planning, scheme, design);
            let mut candidate = design.clone();
            candidate.p_j_mw_mut().copy_from_slice(&alloc.power_mw);
            closed(candidate)
        }
        Block::Psr => {
            // P6 in closed form: the EH-tight zeta of every slot (exact, no surrogate).
            let mut candidate = design.clone();
            candidate.set_eh_tight_psr(&planning.link, scheme);
            closed(candidate)
        }
        Block::SourceTrajectory => {
            let surrogate = SourceTrajectorySurrogate::new(planning, scheme, design);
            if surrogate.route.pinned.iter().all(|&p| p) {
                return pinned(design);
            }
            conic_result(design, surrogate.solve(conic), true)
        }
        Block::JammerTrajectory => {
            let surrogate = JammerTrajectorySurrogate::new(planning, scheme, design);
            if surrogate.route.pinned.iter().all(|&p| p) {
                return pinned(design);
            }
            conic_result(design, surrogate.solve(conic), false)
        }
        other => unreachable!("{other:?} is not a block of Algorithm 1"),
    }
}

fn describe_violation(a: &Audit) -> String {
    match a.worst() {
        Some(c) => c.describe(),
        None => "no constraint".into(),
    }
}

/// The note of a judged block: the block's own remark, then why its result was not kept.
fn block_note(remark: String, verdict: &Verdict, value: f64, previous: f64, asr: f64) -> String {
    let why = match verdict {
        Verdict::Accepted => return remark,
        Verdict::NoCandidate => "previous iterate kept".to_string(),
        Verdict::BreaksAudit(a) => format!("rejected: {}", describe_violation(a)),
        Verdict::NotBetter => format!(
            "rejected: lowers the smooth objective by {:.3e} (ASR would be {asr:.6})",
            previous - value
        ),
    };
    if remark.is_empty() {
        why
    } else {
        format!("{remark}; {why}")
    }
}

/// Run Algorithm 1 from a feasible `initial` design. Fails (before iterating) when the
/// initial design breaks the audit by more than [`AUDIT_TOLERANCE`].
pub fn run(
    planning: &Planning,
    scheme: Scheme,
    initial: Design,
    options: &Algorithm1Options,
) -> crate::error::Result<(Design, PlannerRun)> {
    let started = Instant::now();
    let initial_audit = planning.audit(scheme, &initial);
    if !initial_audit.passes(AUDIT_TOLERANCE) {
        return Err(SolverFailure {
            scheme: scheme.to_string(),
            block: "Algorithm 1's start".into(),
            status: format!(
                "Algorithm 1 needs a feasible initial point, but the initial design has {}",
                describe_violation(&initial_audit)
            ),
        }
        .into());
    }
    let smooth = |link: &LinkModel, d: &Design| d.smooth_objective(link, scheme);
    let rule = AcceptRule::NotWorse {
        rounding: ROUNDING_TOLERANCE,
    };
    let mut it = Iterate::new(planning, scheme, initial, AUDIT_TOLERANCE, rule, smooth);
    let init = it.entry(
        0,
        Block::Init,
        StepStatus::ClosedForm,
        started,
        true,
        String::new(),
    );
    let mut history = vec![init];
    let mut status = PlanStatus::MaxIterations;
    let mut iterations = 0;
    'outer: for k in 1..=options.max_iterations {
        iterations = k;
        let at_start = it.value;
        for &block in block_sequence(scheme) {
            let t0 = Instant::now();
            let result = run_block(planning, scheme, block, &it.design, &options.conic);
            let asr_of = result
                .candidate
                .as_ref()
                .map(|c| c.asr(&it.link, scheme))
                .unwrap_or(f64::NAN);
            let judged = it.judge(result.candidate, smooth);
            let note = block_note(
                result.note,
                &judged.verdict,
                judged.value,
                judged.previous,
                asr_of,
            );
            let accepted = judged.verdict.accepted();
            history.push(it.entry(k, block, result.status, t0, accepted, note));
            if result.failed {
                status = PlanStatus::SolverFailure;
                break 'outer;
            }
        }
        if it.value - at_start < options.tolerance {
            status = PlanStatus::Converged;
            break;
        }
    }
    Ok((
        it.design,
        PlannerRun {
            status,
            history,
            iterations,
            plan_seconds: started.elapsed().as_secs_f64(),
        },
    ))
}

/// Algorithm 1 from the paper's initial point (baseline, average powers, EH-tight zeta) with
/// the mission's planner settings.
pub fn plan(planning: &Planning, scheme: Scheme) -> crate::error::Result<(Design, PlannerRun)> {
    run(
        planning,
        scheme,
        initial_design(planning, scheme, InitialPsr::EhTight),
        &Algorithm1Options::from_mission(planning),
    )
}
