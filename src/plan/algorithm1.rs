//! The paper's Algorithm 1: block coordinate ascent on the smooth objective
//! `(1/N) sum (I_M - I_E_max)` over the blocks P_S (P2), P_J (P4), zeta (P6), q_S (P9/P11)
//! and q_J (P14), one convex (or exactly solved) sub-problem per block per iteration.
//! FUJ and GJT run all five blocks; WoJ runs P_S, zeta and q_S.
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

use super::conic::ConicSettings;
use super::jammer_trajectory::JammerTrajectorySurrogate;
use super::power::{jammer_power_block, source_power_block};
use super::psr::psr_block;
use super::source_trajectory::{SourceTrajectorySurrogate, TrajectorySolve};
use super::{baseline, HistoryEntry, PlanStatus, PlannerRun};
use crate::audit::{audit, Audit};
use crate::design::Design;
use crate::link::{LinkModel, Scheme};
use crate::mission::Mission;
use std::time::Instant;

/// A candidate that breaks a constraint by more than this is rejected (natural units).
pub const AUDIT_TOLERANCE: f64 = 1e-7;

/// A candidate whose smooth objective is lower by at most this (bits/s/Hz) is the same point
/// up to floating-point rounding (a closed-form block recomputing the current iterate) and is
/// accepted; any larger decrease is rejected.
pub const ROUNDING_TOLERANCE: f64 = 1e-12;

/// The blocks of Algorithm 1, in the order they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Block {
    SourcePower,
    JammerPower,
    Psr,
    SourceTrajectory,
    JammerTrajectory,
}

impl Block {
    /// The name used in the history: "p_s", "p_j", "zeta", "q_s", "q_j".
    pub fn name(self) -> &'static str {
        match self {
            Block::SourcePower => "p_s",
            Block::JammerPower => "p_j",
            Block::Psr => "zeta",
            Block::SourceTrajectory => "q_s",
            Block::JammerTrajectory => "q_j",
        }
    }

    /// The blocks a scheme runs (WoJ has no jammer blocks).
    pub fn sequence(scheme: Scheme) -> &'static [Block] {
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
}

/// Settings of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Stop when the smooth objective rises by less than this over an iteration (bits/s/Hz).
    pub tolerance: f64,
    pub max_iterations: usize,
    pub conic: ConicSettings,
}

impl Options {
    pub fn from_mission(mission: &Mission) -> Options {
        Options {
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
pub fn initial_design(mission: &Mission, scheme: Scheme, psr: InitialPsr) -> Design {
    let mut design = baseline(mission, scheme);
    let link = LinkModel::new(mission);
    let zero_psr = Design {
        zeta: vec![0.0; design.slots()],
        ..design.clone()
    };
    let lower: Vec<f64> = (0..design.slots())
        .map(|n| super::power::SourcePowerSlot::new(&link, scheme, &zero_psr, n).lower_mw)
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
        design.p_s_mw = lower.iter().map(|&l| l.max(lo)).collect();
        design.set_eh_tight_psr(&link, scheme);
    }
    if let InitialPsr::ScaledTight(f) = psr {
        for z in &mut design.zeta {
            *z *= f;
        }
    }
    design
}

/// What one block produced.
pub struct BlockResult {
    /// The candidate design, when the block produced one.
    pub candidate: Option<Design>,
    /// "closed-form", "pinned" or the Clarabel status.
    pub status: String,
    /// Whether a solver failed to give a usable solution.
    pub failed: bool,
    pub note: String,
}

/// Every slot of the route is pinned (see [`super::trajectory`]): the block's feasible set is
/// the current route, so it is the block's solution and no solver runs.
fn pinned(design: &Design) -> BlockResult {
    BlockResult {
        candidate: Some(design.clone()),
        status: "pinned".into(),
        failed: false,
        note: "every slot pinned: the feasible set is the current route".into(),
    }
}

fn conic_result(design: &Design, solve: TrajectorySolve, source: bool) -> BlockResult {
    let status = solve.solution.status.to_string();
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
        candidate.q_s = solve.route;
    } else {
        candidate.q_j = solve.route;
    }
    let note = if status == "Solved" {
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
pub fn run_block(
    mission: &Mission,
    scheme: Scheme,
    block: Block,
    design: &Design,
    conic: &ConicSettings,
) -> BlockResult {
    let closed = |candidate: Design| BlockResult {
        candidate: Some(candidate),
        status: "closed-form".into(),
        failed: false,
        note: String::new(),
    };
    match block {
        Block::SourcePower => {
            let (_, alloc) = source_power_block(mission, scheme, design);
            closed(Design {
                p_s_mw: alloc.power_mw,
                ..design.clone()
            })
        }
        Block::JammerPower => {
            let (_, alloc) = jammer_power_block(mission, scheme, design);
            closed(Design {
                p_j_mw: alloc.power_mw,
                ..design.clone()
            })
        }
        Block::Psr => {
            let link = LinkModel::new(mission);
            closed(Design {
                zeta: psr_block(&link, scheme, design),
                ..design.clone()
            })
        }
        Block::SourceTrajectory => {
            let surrogate = SourceTrajectorySurrogate::new(mission, scheme, design);
            if surrogate.route.pinned.iter().all(|&p| p) {
                return pinned(design);
            }
            conic_result(design, surrogate.solve(conic), true)
        }
        Block::JammerTrajectory => {
            let surrogate = JammerTrajectorySurrogate::new(mission, scheme, design);
            if surrogate.route.pinned.iter().all(|&p| p) {
                return pinned(design);
            }
            conic_result(design, surrogate.solve(conic), false)
        }
    }
}

fn describe_violation(a: &Audit) -> String {
    match a.worst() {
        Some(c) => format!(
            "{} ({}) broken by {:.3e}{}",
            c.id,
            c.description,
            c.violation,
            c.worst_slot
                .map(|n| format!(" at slot {}", n + 1))
                .unwrap_or_default()
        ),
        None => "no constraint".into(),
    }
}

/// Run Algorithm 1 from a feasible `initial` design. Fails (before iterating) when the
/// initial design breaks the audit by more than [`AUDIT_TOLERANCE`].
pub fn run(
    mission: &Mission,
    scheme: Scheme,
    initial: Design,
    options: &Options,
) -> anyhow::Result<(Design, PlannerRun)> {
    let started = Instant::now();
    let link = LinkModel::new(mission);
    let initial_audit = audit(mission, scheme, &initial);
    if !initial_audit.passes(AUDIT_TOLERANCE) {
        anyhow::bail!(
            "{scheme}: Algorithm 1 needs a feasible initial point, but the initial design has {}",
            describe_violation(&initial_audit)
        );
    }
    let mut design = initial;
    let mut objective = design.smooth_objective(&link, scheme);
    let mut asr = design.asr(&link, scheme);
    let mut history = vec![HistoryEntry {
        iteration: 0,
        block: "init".into(),
        asr_bps_hz: asr,
        objective_bps_hz: objective,
        solver_status: "closed-form".into(),
        seconds: started.elapsed().as_secs_f64(),
        accepted: true,
        note: String::new(),
    }];
    let mut status = PlanStatus::MaxIterations;
    let mut iterations = 0;
    'outer: for k in 1..=options.max_iterations {
        iterations = k;
        let at_start = objective;
        for &block in Block::sequence(scheme) {
            let t0 = Instant::now();
            let result = run_block(mission, scheme, block, &design, &options.conic);
            let mut entry = HistoryEntry {
                iteration: k,
                block: block.name().into(),
                asr_bps_hz: asr,
                objective_bps_hz: objective,
                solver_status: result.status,
                seconds: 0.0,
                accepted: false,
                note: result.note,
            };
            let join = |a: &str, b: String| {
                if a.is_empty() {
                    b
                } else {
                    format!("{a}; {b}")
                }
            };
            match result.candidate {
                None => {
                    entry.note = join(&entry.note, "previous iterate kept".into());
                }
                Some(candidate) => {
                    let cand_objective = candidate.smooth_objective(&link, scheme);
                    let cand_asr = candidate.asr(&link, scheme);
                    let cand_audit = audit(mission, scheme, &candidate);
                    if !cand_audit.passes(AUDIT_TOLERANCE) {
                        entry.note = join(
                            &entry.note,
                            format!("rejected: {}", describe_violation(&cand_audit)),
                        );
                    } else if cand_objective < objective - ROUNDING_TOLERANCE {
                        entry.note = join(
                            &entry.note,
                            format!(
                                "rejected: lowers the smooth objective by {:.3e} (ASR would be {:.6})",
                                objective - cand_objective,
                                cand_asr
                            ),
                        );
                    } else {
                        design = candidate;
                        objective = cand_objective;
                        asr = cand_asr;
                        entry.accepted = true;
                        entry.asr_bps_hz = asr;
                        entry.objective_bps_hz = objective;
                    }
                }
            }
            entry.seconds = t0.elapsed().as_secs_f64();
            history.push(entry);
            if result.failed {
                status = PlanStatus::SolverFailure;
                break 'outer;
            }
        }
        if objective - at_start < options.tolerance {
            status = PlanStatus::Converged;
            break;
        }
    }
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

/// Algorithm 1 from the paper's initial point (baseline, average powers, EH-tight zeta) with
/// the mission's planner settings.
pub fn plan(mission: &Mission, scheme: Scheme) -> anyhow::Result<(Design, PlannerRun)> {
    run(
        mission,
        scheme,
        initial_design(mission, scheme, InitialPsr::EhTight),
        &Options::from_mission(mission),
    )
}
