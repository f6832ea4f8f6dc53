//! The `eh-aware` planner: block ascent on the **true** ASR `(1/N) sum [I_M - I_E_max]_+` with
//! the PSR eliminated, so that the energy-harvesting constraint stops pinning the blocks
//! (docs/planner.md, "eh-aware"; docs/derivation.md, "zeta eliminated").
//!
//! - zeta is never a block: for any powers and positions the optimal zeta is the EH-tight
//!   `zeta* = [1 - Psi_H / (eta C)]_+` (`I_M` increases with zeta), so every design it holds has
//!   `zeta = zeta*` and EH becomes `eta C >= Psi_H`.
//! - **Power step** (`p_eh`): per slot, `(P_S, P_J) -> [I_M(zeta*) - I_E_max]_+` on a grid of the
//!   box `[0, P_hat_S] x [0, P_hat_J]` cut by EH (for each `P_J` the source powers run from the
//!   EH bound `lb(P_J)` to the peak, so the energy-only corner — secrecy 0, least power that
//!   feeds D — is always a candidate). The budgets are dualised: per slot the candidate that
//!   maximises `value - lambda P_S - mu P_J`, `lambda` by bisection on the source budget for
//!   each `mu`, `mu` by bisection on the jammer budget; the feasible side of each bracket is
//!   kept. A fine one-dimensional pass per power (the other fixed) then refines. The problem
//!   is not concave, so the step is a heuristic: it is accepted only when it raises the ASR.
//! - **Trajectory steps** (`q_s`, `q_j`): Algorithm 1's conic surrogates (Clarabel) with the
//!   energy-only slots dropped from the objective (a lower bound of the true ASR, see
//!   [`solve_true_surrogate`]), expanded at the current design with zeta lowered to `f zeta*` (`f` in [`EH_SLACK_FACTORS`]) so that the
//!   EH discs leave room to move, then zeta re-tightened on the new route; the best of the
//!   factors is kept if it raises the true ASR and passes the audit.
//! - **Starts**: the baseline (EH-tight), Algorithm 1's result (when it moved), and the baseline
//!   with the source hovering [`HOVER_OFFSETS`] beyond D away from `w_E_hat`; the best end point is
//!   returned. Every accepted step passes the audit (<= [`AUDIT_TOLERANCE`]) and raises the
//!   true ASR, so within a start the history's ASR never decreases.

use super::algorithm1::{self, Block, AUDIT_TOLERANCE};
use super::baseline::baseline_route;
use super::conic::ConicSettings;
use super::jammer_trajectory::JammerTrajectorySurrogate;
use super::joint::{ActiveSet, PolishSettings};
use super::source_trajectory::SourceTrajectorySurrogate;
use super::{HistoryEntry, PlanStatus, PlannerRun};
use crate::audit::audit;
use crate::design::Design;
use crate::link::{LinkModel, Scheme, SlotGains};
use crate::mission::Mission;
use std::time::Instant;

/// The zeta factors tried in the trajectory steps (expansion at `f zeta*`).
pub const EH_SLACK_FACTORS: [f64; 3] = [0.95, 0.8, 0.5];
/// Offsets of the extra hover starts beyond D, away from `w_E_hat` (length units).
pub const HOVER_OFFSETS: [f64; 2] = [0.3, 0.6];
/// Grid points per power axis in the joint (P_S, P_J) step.
pub const JOINT_GRID: usize = 33;
/// Grid points in the one-dimensional refinement passes.
pub const FINE_GRID: usize = 801;
/// A step is accepted when it raises the ASR by more than this (bits/s/Hz).
pub const MIN_GAIN_BPS_HZ: f64 = 1e-9;
/// The run stops when an iteration raises the ASR by less than this (bits/s/Hz).
pub const STOP_GAIN_BPS_HZ: f64 = 1e-6;
/// Outer iterations per start.
pub const MAX_ITERATIONS: usize = 30;
/// Joint trust-region steps after the block ascent of each start.
pub const JOINT_STEPS: usize = 200;
/// Bisection steps on each multiplier.
const BISECTION_STEPS: usize = 60;

/// One candidate power pair of a slot and its value `[I_M(zeta*) - I_E_max]_+` (bits/s/Hz).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerCandidate {
    pub p_s_mw: f64,
    pub p_j_mw: f64,
    pub value_bps_hz: f64,
}

/// The slot value with zeta eliminated, `[I_M(zeta*) - I_E_max]_+`, or `None` when EH fails.
pub fn slot_value(
    link: &LinkModel,
    scheme: Scheme,
    p_s: f64,
    p_j: f64,
    g: &SlotGains,
) -> Option<f64> {
    link.eh_tight_secrecy_from_gains(scheme, p_s, p_j, g)
        .map(|(v, _)| v.max(0.0))
}

/// The least source power that meets EH with the jammer at `p_j` (zeta = 0).
fn source_eh_bound(link: &LinkModel, scheme: Scheme, p_j: f64, g: &SlotGains) -> f64 {
    let jam = if scheme.has_jammer() {
        p_j * g.h_jd
    } else {
        0.0
    };
    let need = link.eh_threshold_mw / link.eh_efficiency - link.noise_mw - jam;
    // A relative margin so that the EH-tight zeta is >= 0 after rounding.
    (need / g.h_sd).max(0.0) * (1.0 + 1e-12)
}

/// The least jammer power that meets EH with the source at `p_s` (zeta = 0).
fn jammer_eh_bound(link: &LinkModel, p_s: f64, g: &SlotGains) -> f64 {
    let need = link.eh_threshold_mw / link.eh_efficiency - link.noise_mw - p_s * g.h_sd;
    (need / g.h_jd).max(0.0) * (1.0 + 1e-12)
}

fn push_valued(
    out: &mut Vec<PowerCandidate>,
    link: &LinkModel,
    scheme: Scheme,
    p_s: f64,
    p_j: f64,
    g: &SlotGains,
) {
    if let Some(v) = slot_value(link, scheme, p_s, p_j, g) {
        out.push(PowerCandidate {
            p_s_mw: p_s,
            p_j_mw: p_j,
            value_bps_hz: v,
        });
    }
}

/// Keep only the candidates a linear price can select: within each run of equal `P_J`
/// (candidates are generated row by row, `P_S` ascending), the upper concave hull of
/// `(P_S, value)` up to its highest value. For any `lambda, mu >= 0` the maximum of
/// `value - lambda P_S - mu P_J` over a row is attained at such a vertex, so the dual choice
/// is unchanged (up to ties) and the allocation is many times cheaper.
pub fn prune_to_hull(cands: Vec<PowerCandidate>) -> Vec<PowerCandidate> {
    let mut out = Vec::with_capacity(cands.len());
    let mut i = 0;
    while i < cands.len() {
        let mut j = i;
        while j < cands.len() && cands[j].p_j_mw == cands[i].p_j_mw {
            j += 1;
        }
        let mut row: Vec<PowerCandidate> = cands[i..j].to_vec();
        row.sort_by(|a, b| a.p_s_mw.total_cmp(&b.p_s_mw));
        let mut hull: Vec<PowerCandidate> = Vec::with_capacity(row.len());
        for c in row {
            if let Some(last) = hull.last() {
                if c.p_s_mw == last.p_s_mw {
                    if c.value_bps_hz > last.value_bps_hz {
                        hull.pop();
                    } else {
                        continue;
                    }
                }
            }
            while hull.len() >= 2 {
                let (a, b) = (hull[hull.len() - 2], hull[hull.len() - 1]);
                // Drop b when it lies on or below the chord from a to c.
                let cross = (b.p_s_mw - a.p_s_mw) * (c.value_bps_hz - a.value_bps_hz)
                    - (b.value_bps_hz - a.value_bps_hz) * (c.p_s_mw - a.p_s_mw);
                if cross >= 0.0 {
                    hull.pop();
                } else {
                    break;
                }
            }
            hull.push(c);
        }
        let top = hull
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.value_bps_hz.total_cmp(&b.1.value_bps_hz))
            .map(|(k, _)| k)
            .unwrap_or(0);
        out.extend_from_slice(&hull[..=top.min(hull.len().saturating_sub(1))]);
        i = j;
    }
    out
}

/// Per slot, the index of the candidate that maximises `value - lambda P_S - mu P_J`.
fn best_responses(cands: &[Vec<PowerCandidate>], lambda: f64, mu: f64) -> Vec<usize> {
    cands
        .iter()
        .map(|c| {
            let mut best = 0;
            let mut best_v = f64::NEG_INFINITY;
            for (i, k) in c.iter().enumerate() {
                let v = k.value_bps_hz - lambda * k.p_s_mw - mu * k.p_j_mw;
                if v > best_v {
                    best_v = v;
                    best = i;
                }
            }
            best
        })
        .collect()
}

fn spend(cands: &[Vec<PowerCandidate>], pick: &[usize]) -> (f64, f64) {
    pick.iter().enumerate().fold((0.0, 0.0), |(s, j), (n, &i)| {
        (s + cands[n][i].p_s_mw, j + cands[n][i].p_j_mw)
    })
}

/// The source multiplier for a given `mu`: the smallest `lambda` (to bisection accuracy) whose
/// best responses spend at most `budget_s`; `None` when no `lambda` does.
fn source_multiplier(cands: &[Vec<PowerCandidate>], mu: f64, budget_s: f64) -> Option<f64> {
    let fits = |l: f64| spend(cands, &best_responses(cands, l, mu)).0 <= budget_s;
    if fits(0.0) {
        return Some(0.0);
    }
    let mut hi = 1.0;
    let mut tries = 0;
    while !fits(hi) {
        hi *= 4.0;
        tries += 1;
        if tries > 40 {
            return None;
        }
    }
    let mut lo = 0.0;
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        if fits(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// Choose one candidate per slot: dual decomposition of the two budgets with nested bisection
/// (`lambda` inner, `mu` outer). Returns the choice, which meets both budgets, or `None`.
pub fn dual_allocate(
    cands: &[Vec<PowerCandidate>],
    budget_s_mw: f64,
    budget_j_mw: f64,
) -> Option<Vec<usize>> {
    let jammer_varies = cands
        .iter()
        .any(|c| c.iter().any(|k| (k.p_j_mw - c[0].p_j_mw).abs() > 0.0));
    let at = |mu: f64| -> Option<Vec<usize>> {
        let l = source_multiplier(cands, mu, budget_s_mw)?;
        Some(best_responses(cands, l, mu))
    };
    let fits_j = |pick: &[usize]| spend(cands, pick).1 <= budget_j_mw;
    if !jammer_varies {
        return at(0.0).filter(|p| fits_j(p));
    }
    if let Some(p) = at(0.0) {
        if fits_j(&p) {
            return Some(p);
        }
    }
    let mut hi = 1.0;
    let mut tries = 0;
    let mut best = loop {
        if let Some(p) = at(hi) {
            if fits_j(&p) {
                break p;
            }
        }
        hi *= 4.0;
        tries += 1;
        if tries > 40 {
            return None;
        }
    };
    let mut lo = 0.0;
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        match at(mid) {
            Some(p) if fits_j(&p) => {
                hi = mid;
                best = p;
            }
            _ => lo = mid,
        }
    }
    Some(best)
}

fn apply(
    design: &Design,
    cands: &[Vec<PowerCandidate>],
    pick: &[usize],
    link: &LinkModel,
    scheme: Scheme,
) -> Design {
    let mut d = design.clone();
    for (n, &i) in pick.iter().enumerate() {
        d.p_s_mw[n] = cands[n][i].p_s_mw;
        d.p_j_mw[n] = cands[n][i].p_j_mw;
    }
    d.set_eh_tight_psr(link, scheme);
    d
}

/// The power step: the joint grid with dual budgets, then one-dimensional refinements; returns
/// the best feasible candidate design found (zeta EH-tight), or `None`.
pub fn power_step(mission: &Mission, scheme: Scheme, design: &Design) -> Option<Design> {
    let link = LinkModel::new(mission);
    let n = design.slots();
    let gains: Vec<SlotGains> = (0..n)
        .map(|k| link.slot_gains(design.q_s[k], design.q_j[k]))
        .collect();
    let peak_s = mission.source.peak_power_mw;
    let peak_j = if scheme.has_jammer() {
        mission.jammer.peak_power_mw
    } else {
        0.0
    };
    let budget_s = mission.source.average_power_mw * n as f64;
    let budget_j = if scheme.has_jammer() {
        mission.jammer.average_power_mw * n as f64
    } else {
        0.0
    };
    let feasible = |d: &Design| {
        d.p_s_mw.iter().sum::<f64>() <= budget_s
            && d.p_j_mw.iter().sum::<f64>() <= budget_j.max(0.0)
            && audit(mission, scheme, d).passes(AUDIT_TOLERANCE)
    };
    let mut best: Option<(f64, Design)> = None;
    let consider = |d: Design, best: &mut Option<(f64, Design)>| {
        if feasible(&d) {
            let a = d.asr(&link, scheme);
            if best.as_ref().is_none_or(|(b, _)| a > *b) {
                *best = Some((a, d));
            }
        }
    };
    // Joint grid.
    let jgrid = if scheme.has_jammer() { JOINT_GRID } else { 1 };
    let joint: Vec<Vec<PowerCandidate>> = (0..n)
        .map(|k| {
            let g = &gains[k];
            let mut c = Vec::with_capacity(jgrid * JOINT_GRID + 1);
            for a in 0..jgrid {
                let p_j = if jgrid > 1 {
                    peak_j * a as f64 / (jgrid - 1) as f64
                } else {
                    0.0
                };
                let lb = source_eh_bound(&link, scheme, p_j, g);
                if lb > peak_s {
                    continue;
                }
                for b in 0..JOINT_GRID {
                    let p_s = lb + (peak_s - lb) * b as f64 / (JOINT_GRID - 1) as f64;
                    push_valued(&mut c, &link, scheme, p_s, p_j, g);
                }
            }
            push_valued(&mut c, &link, scheme, design.p_s_mw[k], design.p_j_mw[k], g);
            prune_to_hull(c)
        })
        .collect();
    let mut current = design.clone();
    if let Some(pick) = dual_allocate(&joint, budget_s, budget_j) {
        let d = apply(design, &joint, &pick, &link, scheme);
        consider(d.clone(), &mut best);
        current = d;
    }
    // One-dimensional refinements from the better of the current design and the joint result.
    if let Some((_, d)) = &best {
        if d.asr(&link, scheme) < design.asr(&link, scheme) {
            current = design.clone();
        }
    }
    for _round in 0..2 {
        // Source powers, jammer fixed.
        let src: Vec<Vec<PowerCandidate>> = (0..n)
            .map(|k| {
                let g = &gains[k];
                let p_j = current.p_j_mw[k];
                let lb = source_eh_bound(&link, scheme, p_j, g);
                let mut c = Vec::with_capacity(FINE_GRID + 1);
                if lb <= peak_s {
                    for b in 0..FINE_GRID {
                        let p_s = lb + (peak_s - lb) * b as f64 / (FINE_GRID - 1) as f64;
                        push_valued(&mut c, &link, scheme, p_s, p_j, g);
                    }
                }
                push_valued(&mut c, &link, scheme, current.p_s_mw[k], p_j, g);
                prune_to_hull(c)
            })
            .collect();
        if let Some(pick) = dual_allocate(&src, budget_s, budget_j) {
            let d = apply(&current, &src, &pick, &link, scheme);
            if feasible(&d) && d.asr(&link, scheme) > current.asr(&link, scheme) {
                current = d.clone();
            }
            consider(d, &mut best);
        }
        if !scheme.has_jammer() {
            break;
        }
        let jam: Vec<Vec<PowerCandidate>> = (0..n)
            .map(|k| {
                let g = &gains[k];
                let p_s = current.p_s_mw[k];
                let lb = jammer_eh_bound(&link, p_s, g);
                let mut c = Vec::with_capacity(FINE_GRID + 1);
                if lb <= peak_j {
                    for b in 0..FINE_GRID {
                        let p_j = lb + (peak_j - lb) * b as f64 / (FINE_GRID - 1) as f64;
                        push_valued(&mut c, &link, scheme, p_s, p_j, g);
                    }
                }
                push_valued(&mut c, &link, scheme, p_s, current.p_j_mw[k], g);
                // Here P_S is fixed and P_J varies: swap the roles for the hull, then back.
                for k in &mut c {
                    std::mem::swap(&mut k.p_s_mw, &mut k.p_j_mw);
                }
                let mut c = prune_to_hull(c);
                for k in &mut c {
                    std::mem::swap(&mut k.p_s_mw, &mut k.p_j_mw);
                }
                c
            })
            .collect();
        if let Some(pick) = dual_allocate(&jam, budget_s, budget_j) {
            let d = apply(&current, &jam, &pick, &link, scheme);
            if feasible(&d) && d.asr(&link, scheme) > current.asr(&link, scheme) {
                current = d.clone();
            }
            consider(d, &mut best);
        }
    }
    best.map(|(_, d)| d)
}

/// Algorithm 1's trajectory surrogate (source or jammer) of `design`, with every slot whose
/// secrecy rate is <= 0 at `design` (an energy-only slot) dropped from the objective — its
/// term replaced by the constant 0 — while its constraints (EH disc, speed, zone, separation)
/// stay. Since `[x]_+ >= x` and `[x]_+ >= 0`, the sum over the kept slots of Algorithm 1's
/// per-slot lower bounds is a global lower bound of `N ASR` (true, `[.]_+`) tight at `design`
/// (docs/derivation.md, "the true-ASR trajectory surrogate"). Returns the route (or `None`) and
/// the Clarabel status ("pinned" when no slot is free).
pub fn solve_true_surrogate(
    mission: &Mission,
    scheme: Scheme,
    block: Block,
    design: &Design,
    conic: &ConicSettings,
) -> (Option<Vec<crate::mission::Vec2>>, String) {
    let link = LinkModel::new(mission);
    let energy_only: Vec<bool> = design
        .slot_iter()
        .map(|s| link.smooth_secrecy_rate(scheme, &s) <= 0.0)
        .collect();
    let solve = match block {
        Block::SourceTrajectory => {
            let mut sur = SourceTrajectorySurrogate::new(mission, scheme, design);
            if sur.route.pinned.iter().all(|&p| p) {
                return (Some(design.q_s.clone()), "pinned".into());
            }
            true_asr_source_surrogate(&mut sur, &energy_only);
            sur.solve(conic)
        }
        _ => {
            let mut sur = JammerTrajectorySurrogate::new(mission, scheme, design);
            if sur.route.pinned.iter().all(|&p| p) {
                return (Some(design.q_j.clone()), "pinned".into());
            }
            true_asr_jammer_surrogate(&mut sur, &energy_only);
            sur.solve(conic)
        }
    };
    let status = solve.solution.status.to_string();
    if !solve.solution.is_usable() || solve.route.len() != design.slots() {
        return (None, status);
    }
    (Some(solve.route), status)
}

/// Drop the energy-only slots from a source surrogate's objective (constant 0).
pub fn true_asr_source_surrogate(sur: &mut SourceTrajectorySurrogate, energy_only: &[bool]) {
    for (s, &off) in sur.slots.iter_mut().zip(energy_only) {
        if off {
            s.main_per_gain = 0.0;
            s.main_at_expansion = 0.0;
            s.main_slope = 0.0;
            s.eve_per_gain = 0.0;
            s.constant_nats = 0.0;
        }
    }
}

/// Drop the energy-only slots from a jammer surrogate's objective (constant 0).
pub fn true_asr_jammer_surrogate(sur: &mut JammerTrajectorySurrogate, energy_only: &[bool]) {
    for (s, &off) in sur.slots.iter_mut().zip(energy_only) {
        if off {
            s.main = None;
            s.eve = None;
            s.constant_nats = 0.0;
        }
    }
}

/// A trajectory step: Algorithm 1's block expanded with zeta lowered by each factor of
/// [`EH_SLACK_FACTORS`], zeta re-tightened on the new route; the best feasible result and the
/// solver status it came with.
fn trajectory_step(
    mission: &Mission,
    scheme: Scheme,
    block: Block,
    design: &Design,
    conic: &ConicSettings,
) -> (Option<Design>, String) {
    let link = LinkModel::new(mission);
    let mut best: Option<(f64, Design, String)> = None;
    let mut statuses = Vec::new();
    for f in EH_SLACK_FACTORS {
        let mut slack = design.clone();
        for z in &mut slack.zeta {
            *z *= f;
        }
        let (route, status) = solve_true_surrogate(mission, scheme, block, &slack, conic);
        statuses.push(status.clone());
        let Some(route) = route else {
            continue;
        };
        let mut cand = design.clone();
        if block == Block::SourceTrajectory {
            cand.q_s = route;
        } else {
            cand.q_j = route;
        }
        cand.zeta = design.zeta.clone();
        cand.set_eh_tight_psr(&link, scheme);
        if !audit(mission, scheme, &cand).passes(AUDIT_TOLERANCE) {
            continue;
        }
        let a = cand.asr(&link, scheme);
        if best.as_ref().is_none_or(|(b, _, _)| a > *b) {
            best = Some((a, cand, status));
        }
    }
    match best {
        Some((_, d, s)) => (Some(d), s),
        None => (None, statuses.join(",")),
    }
}

/// The joint polish's settings in this method.
pub fn polish_settings() -> PolishSettings {
    PolishSettings {
        max_steps: JOINT_STEPS,
        min_gain: MIN_GAIN_BPS_HZ,
        stop_gain: STOP_GAIN_BPS_HZ * 1e-3,
        audit_tolerance: AUDIT_TOLERANCE,
    }
}

/// Run the ascent from one feasible start, appending to `history`; returns the end design, the
/// iterations used and whether the stopping rule (rather than the cap) ended it.
pub fn ascend(
    mission: &Mission,
    scheme: Scheme,
    start: Design,
    start_name: &str,
    history: &mut Vec<HistoryEntry>,
    max_iterations: usize,
) -> (Design, usize, bool) {
    let link = LinkModel::new(mission);
    let conic = ConicSettings::default();
    let t0 = Instant::now();
    let mut design = start;
    design.set_eh_tight_psr(&link, scheme);
    let mut asr = design.asr(&link, scheme);
    history.push(HistoryEntry {
        iteration: 0,
        block: "init".into(),
        asr_bps_hz: asr,
        objective_bps_hz: design.smooth_objective(&link, scheme),
        solver_status: "closed-form".into(),
        seconds: t0.elapsed().as_secs_f64(),
        accepted: true,
        note: format!("start: {start_name}"),
    });
    let blocks: &[&str] = if scheme.has_jammer() {
        &["p_eh", "q_s", "q_j"]
    } else {
        &["p_eh", "q_s"]
    };
    let mut iterations = 0;
    let mut converged = false;
    for k in 1..=max_iterations {
        iterations = k;
        let at_start = asr;
        for &b in blocks {
            let t = Instant::now();
            let (cand, status) = match b {
                "p_eh" => (
                    power_step(mission, scheme, &design),
                    "grid+dual".to_string(),
                ),
                "q_s" => trajectory_step(mission, scheme, Block::SourceTrajectory, &design, &conic),
                _ => trajectory_step(mission, scheme, Block::JammerTrajectory, &design, &conic),
            };
            let mut entry = HistoryEntry {
                iteration: k,
                block: b.into(),
                asr_bps_hz: asr,
                objective_bps_hz: design.smooth_objective(&link, scheme),
                solver_status: status,
                seconds: 0.0,
                accepted: false,
                note: format!("start: {start_name}"),
            };
            match cand {
                None => {
                    entry
                        .note
                        .push_str("; no feasible candidate, previous iterate kept");
                }
                Some(c) => {
                    let a = c.asr(&link, scheme);
                    let ok = audit(mission, scheme, &c).passes(AUDIT_TOLERANCE);
                    if ok && a > asr + MIN_GAIN_BPS_HZ {
                        design = c;
                        asr = a;
                        entry.accepted = true;
                        entry.asr_bps_hz = asr;
                        entry.objective_bps_hz = design.smooth_objective(&link, scheme);
                    } else {
                        entry
                            .note
                            .push_str(&format!("; rejected: ASR would be {a:.6}"));
                    }
                }
            }
            entry.seconds = t.elapsed().as_secs_f64();
            history.push(entry);
        }
        // The joint trust-region loop: all powers and both routes at once (its steps are
        // accepted only when they raise the ASR and pass the audit).
        let note = format!("start: {start_name}");
        let (polished, _) = super::joint::polish(
            mission,
            scheme,
            design.clone(),
            &ActiveSet::Transmitting,
            &polish_settings(),
            Some((history, k, &note)),
        );
        let a = polished.asr(&link, scheme);
        if a > asr {
            design = polished;
            asr = a;
        }
        if asr - at_start < STOP_GAIN_BPS_HZ {
            converged = true;
            break;
        }
    }
    (design, iterations, converged)
}

/// The `eh-aware` method: the ascent from the baseline and from Algorithm 1's result; the best
/// end point.
pub fn plan(mission: &Mission, scheme: Scheme) -> anyhow::Result<(Design, PlannerRun)> {
    let started = Instant::now();
    let link = LinkModel::new(mission);
    let mut starts: Vec<(String, Design)> = vec![(
        "baseline".into(),
        algorithm1::initial_design(mission, scheme, algorithm1::InitialPsr::EhTight),
    )];
    if let Ok((d, _)) = algorithm1::plan(mission, scheme) {
        // Algorithm 1 often returns its start (the EH freeze): no need to climb twice.
        if d.asr(&link, scheme) > starts[0].1.asr(&link, scheme) + MIN_GAIN_BPS_HZ {
            starts.push(("paper".into(), d));
        }
    }
    // The source hovering a little beyond D, on the side away from the eavesdropper estimate.
    let g = &mission.geometry;
    let away = g.destination - g.eve_estimate;
    if away.norm() > 0.0 {
        let e = away / away.norm();
        for offset in HOVER_OFFSETS {
            let mut d = starts[0].1.clone();
            d.q_s = baseline_route(
                mission.source.start,
                g.destination + e * offset,
                mission.source.end,
                mission.time.slots,
                mission.step(),
            );
            d.set_eh_tight_psr(&link, scheme);
            starts.push((format!("hover S at D + {offset} (away from E)"), d));
        }
    }
    let mut history = Vec::new();
    let mut best: Option<(f64, Design)> = None;
    let mut iterations = 0;
    let mut all_converged = true;
    for (name, start) in starts {
        if !audit(mission, scheme, &start).passes(AUDIT_TOLERANCE) {
            continue;
        }
        let cap = mission.planner.max_iterations.min(MAX_ITERATIONS);
        let (d, it, conv) = ascend(mission, scheme, start, &name, &mut history, cap);
        iterations += it;
        all_converged &= conv;
        let a = d.asr(&link, scheme);
        if best.as_ref().is_none_or(|(b, _)| a > *b) {
            best = Some((a, d));
        }
    }
    let Some((_, design)) = best else {
        anyhow::bail!("{scheme}: eh-aware found no feasible start");
    };
    let design = super::mode_search::mode_search(
        mission,
        scheme,
        design,
        iterations + 1,
        &mut history,
        MIN_GAIN_BPS_HZ,
        AUDIT_TOLERANCE,
    );
    Ok((
        design,
        PlannerRun {
            status: if all_converged {
                PlanStatus::Converged
            } else {
                PlanStatus::MaxIterations
            },
            history,
            iterations,
            plan_seconds: started.elapsed().as_secs_f64(),
        },
    ))
}
