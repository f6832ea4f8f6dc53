//! The `eh-aware` planner: ascent on the **true** ASR `(1/N) sum [I_M - I_E_max]_+` with the
//! PSR eliminated, so that the energy-harvesting constraint stops pinning the variables
//! (docs/planner.md, "eh-aware"; docs/derivation.md, "zeta eliminated" and "the joint
//! trust-region step").
//!
//! - zeta is never a variable: for any powers and positions the optimal zeta is the EH-tight
//!   `zeta* = [1 - Psi_H / (eta C)]_+` (`I_M` increases with zeta), so every design it holds has
//!   `zeta = zeta*` and EH becomes `eta C >= Psi_H`.
//! - **Power step** (`p_eh`): per slot, `(P_S, P_J) -> [I_M(zeta*) - I_E_max]_+` on a grid of the
//!   box `[0, P_hat_S] x [0, P_hat_J]` cut by EH (for each `P_J` the source powers run from the
//!   EH bound `lb(P_J)` to the peak, so the energy-only corner — secrecy 0, least power that
//!   feeds D — is always a candidate). The budgets are dualised: per slot the candidate that
//!   maximises `value - lambda P_S - mu P_J`, `lambda` by bisection on the source budget for
//!   each `mu` (over each slot's upper hull of `(P_S, value - mu P_J)`), `mu` by bisection on
//!   the jammer budget; the feasible side of each bracket is kept. A fine one-dimensional pass
//!   per power (the other fixed) then refines. This step chooses each slot's mode
//!   (transmitting or energy-only) and moves budget between slots far; the problem is not
//!   concave, so it is a heuristic, accepted only when it raises the ASR.
//! - **Joint step** (`joint`, [`super::joint`]): every power and both routes at once, one
//!   Clarabel program per trust-region step with conservative constraints.
//! - **Starts**: the baseline (EH-tight), Algorithm 1's result (when it moved), and the baseline
//!   with the source hovering [`HOVER_OFFSETS`] beyond D away from `w_E_hat`; the best end
//!   point then goes through the **mode search** ([`super::mode_search`]), which moves the
//!   boundaries between transmitting and energy-only runs. Every accepted step passes the
//!   audit (<= [`AUDIT_TOLERANCE`]) and raises the true ASR, so within a start the history's
//!   ASR never decreases.

use super::algorithm1::{self, AUDIT_TOLERANCE};
use super::baseline::baseline_route;
use super::joint::{polish, ActiveSet, PolishSettings};
use super::{HistoryEntry, PlanStatus, PlannerRun};
use crate::audit::audit;
use crate::design::Design;
use crate::link::{LinkModel, Scheme, SlotGains};
use crate::mission::Mission;
use std::time::Instant;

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
pub(crate) fn source_eh_bound(link: &LinkModel, scheme: Scheme, p_j: f64, g: &SlotGains) -> f64 {
    let jam = if scheme.has_jammer() {
        p_j * g.h_jd
    } else {
        0.0
    };
    let need = link.eh_power_needed_mw() - jam;
    // A relative margin so that the EH-tight zeta is >= 0 after rounding.
    (need / g.h_sd).max(0.0) * (1.0 + 1e-12)
}

/// The least jammer power that meets EH with the source at `p_s` (zeta = 0).
pub(crate) fn jammer_eh_bound(link: &LinkModel, p_s: f64, g: &SlotGains) -> f64 {
    let need = link.eh_power_needed_mw() - p_s * g.h_sd;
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

/// The indices of the upper concave hull of the points `(x, y)`, from the least `x` up to the
/// highest `y`, in ascending `x` (of equal `x`, the highest `y`). For any price `lambda >= 0`
/// the maximum of `y - lambda x` over the points is attained at one of them.
pub fn upper_hull(points: &[(f64, f64)]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0));
    upper_hull_in_order(points, &order)
}

/// [`upper_hull`] of the points visited in `order`, which must be ascending in `x`.
fn upper_hull_in_order(points: &[(f64, f64)], order: &[usize]) -> Vec<usize> {
    let mut hull: Vec<usize> = Vec::with_capacity(order.len());
    for &c in order {
        let (cx, cy) = points[c];
        if let Some(&last) = hull.last() {
            if points[last].0 == cx {
                if cy > points[last].1 {
                    hull.pop();
                } else {
                    continue;
                }
            }
        }
        while hull.len() >= 2 {
            let (a, b) = (points[hull[hull.len() - 2]], points[hull[hull.len() - 1]]);
            // Drop b when it lies on or below the chord from a to c.
            let cross = (b.0 - a.0) * (cy - a.1) - (b.1 - a.1) * (cx - a.0);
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
        .max_by(|a, b| points[*a.1].1.total_cmp(&points[*b.1].1))
        .map(|(k, _)| k)
        .unwrap_or(0);
    hull.truncate((top + 1).min(hull.len()));
    hull
}

/// Keep only the candidates a linear price can select: within each run of equal `P_J`
/// (candidates are generated row by row), the [`upper_hull`] of `(P_S, value)`. For any
/// `lambda, mu >= 0` the maximum of `value - lambda P_S - mu P_J` over a row is attained at
/// such a vertex, so the dual choice is unchanged (up to ties) and the allocation is many
/// times cheaper.
pub fn prune_to_hull(cands: Vec<PowerCandidate>) -> Vec<PowerCandidate> {
    let mut out = Vec::with_capacity(cands.len());
    let mut i = 0;
    while i < cands.len() {
        let mut j = i;
        while j < cands.len() && cands[j].p_j_mw == cands[i].p_j_mw {
            j += 1;
        }
        let row = &cands[i..j];
        let pts: Vec<(f64, f64)> = row.iter().map(|c| (c.p_s_mw, c.value_bps_hz)).collect();
        out.extend(upper_hull(&pts).into_iter().map(|k| row[k]));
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
    // For a given mu, the best response to (lambda, mu) of a slot lies on the upper hull of
    // (P_S, value - mu P_J) over all its candidates: reduce each slot to that hull, find lambda
    // on the reduced lists, and map the picks back.
    // The order by P_S does not depend on mu: sort once.
    let orders: Vec<Vec<usize>> = cands
        .iter()
        .map(|c| {
            let mut o: Vec<usize> = (0..c.len()).collect();
            o.sort_by(|&a, &b| c[a].p_s_mw.total_cmp(&c[b].p_s_mw));
            o
        })
        .collect();
    let at = |mu: f64| -> Option<Vec<usize>> {
        let mut reduced = Vec::with_capacity(cands.len());
        let mut index = Vec::with_capacity(cands.len());
        for (c, order) in cands.iter().zip(&orders) {
            let pts: Vec<(f64, f64)> = c
                .iter()
                .map(|k| (k.p_s_mw, k.value_bps_hz - mu * k.p_j_mw))
                .collect();
            let hull = upper_hull_in_order(&pts, order);
            reduced.push(
                hull.iter()
                    .map(|&i| PowerCandidate {
                        p_s_mw: c[i].p_s_mw,
                        p_j_mw: 0.0,
                        value_bps_hz: pts[i].1,
                    })
                    .collect::<Vec<_>>(),
            );
            index.push(hull);
        }
        let l = source_multiplier(&reduced, 0.0, budget_s_mw)?;
        let pick = best_responses(&reduced, l, 0.0);
        Some(pick.iter().enumerate().map(|(n, &i)| index[n][i]).collect())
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

/// The joint polish's settings in this method.
pub fn polish_settings() -> PolishSettings {
    PolishSettings {
        max_steps: JOINT_STEPS,
        min_gain: MIN_GAIN_BPS_HZ,
        stop_gain: STOP_GAIN_BPS_HZ * 0.1,
        audit_tolerance: AUDIT_TOLERANCE,
        conic: super::conic::ConicSettings::default(),
    }
}

/// Run the ascent from one feasible start, appending to `history`: per iteration the power
/// step (`p_eh`: per-slot modes and both budgets at fixed routes), then the joint trust-region
/// loop (`joint`: all powers and both routes at once). Returns the end design, the iterations
/// used and how it ended: `Converged` (the stopping rule), `MaxIterations` (the cap) or
/// `SolverFailure` (a joint loop ended on Clarabel failures; the design is the last good
/// iterate).
pub fn ascend(
    mission: &Mission,
    scheme: Scheme,
    start: Design,
    start_name: &str,
    history: &mut Vec<HistoryEntry>,
    max_iterations: usize,
) -> (Design, usize, PlanStatus) {
    let link = LinkModel::new(mission);
    let t0 = Instant::now();
    let note = format!("start: {start_name}");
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
        note: note.clone(),
    });
    let mut iterations = 0;
    let mut converged = false;
    let mut solver_failed = false;
    for k in 1..=max_iterations {
        iterations = k;
        let at_start = asr;
        let t = Instant::now();
        let mut entry = HistoryEntry {
            iteration: k,
            block: "p_eh".into(),
            asr_bps_hz: asr,
            objective_bps_hz: design.smooth_objective(&link, scheme),
            solver_status: "grid+dual".into(),
            seconds: 0.0,
            accepted: false,
            note: note.clone(),
        };
        match power_step(mission, scheme, &design) {
            None => entry
                .note
                .push_str("; no feasible candidate, previous iterate kept"),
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
        // The joint loop accepts a step only when it raises the ASR and passes the audit.
        // It only ever returns a design whose ASR is at least the one it was given.
        let (polished, status) = polish(
            mission,
            scheme,
            design,
            &ActiveSet::Transmitting,
            &polish_settings(),
            Some((history, k, &note)),
        );
        solver_failed |= status == PlanStatus::SolverFailure;
        design = polished;
        asr = design.asr(&link, scheme);
        if asr - at_start < STOP_GAIN_BPS_HZ {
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
    (design, iterations, status)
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
    // The plan's status: solver-failure if any start's joint loop ended on Clarabel failures
    // (its history says where), else max-iterations if any start hit the cap.
    let mut status = PlanStatus::Converged;
    for (name, start) in starts {
        if !audit(mission, scheme, &start).passes(AUDIT_TOLERANCE) {
            continue;
        }
        let cap = mission.planner.max_iterations.min(MAX_ITERATIONS);
        let (d, it, ended) = ascend(mission, scheme, start, &name, &mut history, cap);
        iterations += it;
        status = match (status, ended) {
            (PlanStatus::SolverFailure, _) | (_, PlanStatus::SolverFailure) => {
                PlanStatus::SolverFailure
            }
            (PlanStatus::MaxIterations, _) | (_, PlanStatus::MaxIterations) => {
                PlanStatus::MaxIterations
            }
            _ => PlanStatus::Converged,
        };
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
        &polish_settings(),
    );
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
