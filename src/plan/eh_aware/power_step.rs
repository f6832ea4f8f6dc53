//! The power step of the `eh-aware` method (`p_eh`): per slot, `(P_S, P_J) ->
//! [I_M(zeta*) - I_E_max]_+` on a grid of the box `[0, P_hat_S] x [0, P_hat_J]` cut by EH (for
//! each `P_J` the source powers run from the EH bound `lb(P_J)` to the peak, so the
//! energy-only corner, secrecy 0 with the least power that feeds D, is always a candidate).
//!
//! The budgets are dualised: per slot the candidate that maximises `value - lambda P_S - mu
//! P_J`, `lambda` by bisection on the source budget for each `mu` (over each slot's upper hull
//! of `(P_S, value - mu P_J)`), `mu` by bisection on the jammer budget; the feasible side of
//! each bracket is kept ([`crate::solve::multiplier`]). A fine one-dimensional pass per power
//! (the other fixed) then refines. This step chooses each slot's mode (transmitting or
//! energy-only) and moves budget between slots far; the problem is not concave, so it is a
//! heuristic, accepted only when it raises the ASR.

use crate::design::Design;
use crate::link::{LinkModel, Scheme, SlotGains};
use crate::plan::context::Planning;
use crate::plan::AUDIT_TOLERANCE;
use crate::solve::multiplier::{least_fitting, Bisection};

/// Grid points per power axis in the joint (P_S, P_J) step.
pub(crate) const JOINT_GRID: usize = 25;
/// Grid points in the one-dimensional refinement passes.
pub(crate) const FINE_GRID: usize = 201;
/// Rounds of the one-dimensional refinement (source, then jammer).
const REFINE_ROUNDS: usize = 2;
/// Bisection steps on the source multiplier lambda.
const SOURCE_BISECTION_STEPS: usize = 36;
/// Bisection steps on the jammer multiplier mu.
const JAMMER_BISECTION_STEPS: usize = 24;
/// Growths (by 4x, from 1) of a multiplier's bracket before giving up.
const BRACKET_GROWTHS: usize = 40;
/// A relative margin on the least power that meets EH, so that the EH-tight zeta is >= 0
/// after rounding.
const EH_BOUND_MARGIN: f64 = 1.0 + 1e-12;

/// One candidate power pair of a slot and its value `[I_M(zeta*) - I_E_max]_+` (bits/s/Hz).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerCandidate {
    pub p_s_mw: f64,
    pub p_j_mw: f64,
    pub value_bps_hz: f64,
}

/// The slot value with zeta eliminated, `[I_M(zeta*) - I_E_max]_+`, or `None` when EH fails.
pub fn eh_tight_slot_value(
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
        p_j * g.harvest_jd
    } else {
        0.0
    };
    LinkModel::least_power_for_eh(link.eh_power_needed_mw() - jam, g.harvest_sd) * EH_BOUND_MARGIN
}

/// The least jammer power that meets EH with the source at `p_s` (zeta = 0).
pub(crate) fn jammer_eh_bound(link: &LinkModel, p_s: f64, g: &SlotGains) -> f64 {
    LinkModel::least_power_for_eh(link.eh_power_needed_mw() - p_s * g.harvest_sd, g.harvest_jd)
        * EH_BOUND_MARGIN
}

fn push_valued(
    out: &mut Vec<PowerCandidate>,
    link: &LinkModel,
    scheme: Scheme,
    p_s: f64,
    p_j: f64,
    g: &SlotGains,
) {
    if let Some(v) = eh_tight_slot_value(link, scheme, p_s, p_j, g) {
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
    let mut hull = Vec::with_capacity(order.len());
    upper_hull_into(points, order, &mut hull);
    hull
}

/// [`upper_hull_in_order`] into `hull` (cleared first; no allocation once it is large enough).
fn upper_hull_into(points: &[(f64, f64)], order: &[usize], hull: &mut Vec<usize>) {
    hull.clear();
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
}

/// Keep only the candidates a linear price can select: within each run of equal `P_J`
/// (candidates are generated row by row), the [`upper_hull`] of `(P_S, value)`. For any
/// `lambda, mu >= 0` the maximum of `value - lambda P_S - mu P_J` over a row is attained at
/// such a vertex, so the dual choice is unchanged (up to ties) and the allocation is many
/// times cheaper.
pub(crate) fn prune_to_hull(cands: Vec<PowerCandidate>) -> Vec<PowerCandidate> {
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

/// The multiplier bisections of the power step: bracket from 1, growing 4x.
fn bisection(steps: usize) -> Bisection {
    Bisection {
        start: 1.0,
        growth: 4.0,
        max_growths: BRACKET_GROWTHS,
        steps,
    }
}

/// For one jammer price `mu`, per slot the upper hull of `(P_S, value - mu P_J)` (a best
/// response to `(lambda, mu)` lies on it), all slots in flat arrays; the buffers are reused
/// from price to price.
#[derive(Debug, Default)]
struct PricedHulls {
    /// Per slot, its candidates in ascending `P_S` (an order that does not depend on `mu`).
    orders: Vec<Vec<usize>>,
    /// Slot `n`'s vertices are `start[n]..start[n + 1]`, in ascending `P_S`.
    start: Vec<usize>,
    p_s_mw: Vec<f64>,
    value: Vec<f64>,
    /// Each vertex's index in its slot's candidate list.
    index: Vec<usize>,
    points: Vec<(f64, f64)>,
    hull: Vec<usize>,
}

impl PricedHulls {
    /// The hulls of `cands`, sorted once; [`PricedHulls::build`] prices them.
    fn of(cands: &[Vec<PowerCandidate>]) -> PricedHulls {
        let orders = cands
            .iter()
            .map(|c| {
                let mut o: Vec<usize> = (0..c.len()).collect();
                o.sort_by(|&a, &b| c[a].p_s_mw.total_cmp(&c[b].p_s_mw));
                o
            })
            .collect();
        PricedHulls {
            orders,
            ..PricedHulls::default()
        }
    }

    /// The hulls at the jammer price `mu` (`cands` those of [`PricedHulls::of`]).
    fn build(&mut self, cands: &[Vec<PowerCandidate>], mu: f64) {
        self.start.clear();
        self.p_s_mw.clear();
        self.value.clear();
        self.index.clear();
        for (c, order) in cands.iter().zip(&self.orders) {
            self.start.push(self.index.len());
            self.points.clear();
            self.points
                .extend(c.iter().map(|k| (k.p_s_mw, k.value_bps_hz - mu * k.p_j_mw)));
            upper_hull_into(&self.points, order, &mut self.hull);
            for &i in &self.hull {
                self.p_s_mw.push(self.points[i].0);
                self.value.push(self.points[i].1);
                self.index.push(i);
            }
        }
        self.start.push(self.index.len());
    }

    /// Slot `n`'s best response to the source price `lambda`: the vertex (its index in the
    /// flat arrays, within `start[n]..start[n + 1]`) that maximises `value - lambda P_S`, the
    /// first of equal ones. Along a concave hull that value rises and then falls, so a binary
    /// search finds the first vertex not below its successor.
    fn best_response(&self, n: usize, lambda: f64) -> usize {
        let (lo, hi) = (self.start[n], self.start[n + 1]);
        let at = |i: usize| self.value[i] - lambda * self.p_s_mw[i];
        let (mut a, mut b) = (lo, hi.saturating_sub(1).max(lo));
        while a < b {
            let mid = a + (b - a) / 2;
            if at(mid + 1) > at(mid) {
                a = mid + 1;
            } else {
                b = mid;
            }
        }
        a
    }

    fn slots(&self) -> usize {
        self.start.len() - 1
    }

    fn source_spend(&self, lambda: f64) -> f64 {
        (0..self.slots())
            .map(|n| self.p_s_mw[self.best_response(n, lambda)])
            .sum()
    }

    /// The source multiplier: the least `lambda` (to bisection accuracy) whose best
    /// responses spend at most `budget_s`, and the responses (indices into the candidate
    /// lists); `None` when no `lambda` does.
    fn responses(&self, budget_s: f64) -> Option<Vec<usize>> {
        let lambda = least_fitting(bisection(SOURCE_BISECTION_STEPS), |l| {
            self.source_spend(l) <= budget_s
        })?;
        Some(
            (0..self.slots())
                .map(|n| self.index[self.best_response(n, lambda)])
                .collect(),
        )
    }
}

fn spend(cands: &[Vec<PowerCandidate>], pick: &[usize]) -> (f64, f64) {
    pick.iter().enumerate().fold((0.0, 0.0), |(s, j), (n, &i)| {
        (s + cands[n][i].p_s_mw, j + cands[n][i].p_j_mw)
    })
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
    let mut hulls = PricedHulls::of(cands);
    let mut at = |mu: f64| {
        hulls.build(cands, mu);
        hulls.responses(budget_s_mw)
    };
    let fits_j = |pick: &[usize]| spend(cands, pick).1 <= budget_j_mw;
    if !jammer_varies {
        return at(0.0).filter(|p| fits_j(p));
    }
    let mu = least_fitting(bisection(JAMMER_BISECTION_STEPS), |mu| {
        at(mu).is_some_and(|p| fits_j(&p))
    })?;
    at(mu)
}

fn apply(
    design: &Design,
    cands: &[Vec<PowerCandidate>],
    pick: &[usize],
    planning: &Planning,
    scheme: Scheme,
) -> Design {
    let mut d = design.clone();
    for (n, &i) in pick.iter().enumerate() {
        d.p_s_mw_mut()[n] = cands[n][i].p_s_mw;
        d.p_j_mw_mut()[n] = cands[n][i].p_j_mw;
    }
    planning.set_eh_tight_psr(scheme, &mut d);
    d
}

/// Everything the power step needs about the mission and the current routes.
struct PowerBox<'a> {
    planning: &'a Planning<'a>,
    link: LinkModel,
    scheme: Scheme,
    gains: Vec<SlotGains>,
    peak_s: f64,
    peak_j: f64,
    budget_s: f64,
    budget_j: f64,
}

impl<'a> PowerBox<'a> {
    fn new(planning: &'a Planning<'a>, scheme: Scheme, design: &Design) -> PowerBox<'a> {
        let (mission, link) = (planning.mission, planning.link);
        let n = design.slots();
        let jam = scheme.has_jammer();
        PowerBox {
            gains: (0..n)
                .map(|k| planning.slot_gains(k, design.q_s()[k], design.q_j()[k]))
                .collect(),
            planning,
            link,
            scheme,
            peak_s: mission.source.peak_power_mw,
            peak_j: if jam {
                mission.jammer.peak_power_mw
            } else {
                0.0
            },
            budget_s: mission.source.average_power_mw * n as f64,
            budget_j: if jam {
                mission.jammer.average_power_mw * n as f64
            } else {
                0.0
            },
        }
    }

    fn feasible(&self, d: &Design) -> bool {
        d.p_s_mw().iter().sum::<f64>() <= self.budget_s
            && d.p_j_mw().iter().sum::<f64>() <= self.budget_j.max(0.0)
            && self.planning.audit(self.scheme, d).passes(AUDIT_TOLERANCE)
    }

    /// Slot `k`'s candidates: for each jammer power of `p_j_values`, the source powers from its
    /// EH bound to the peak on `points` grid points; plus the current pair; pruned to the hull.
    fn joint_row(
        &self,
        k: usize,
        p_j_values: &[f64],
        points: usize,
        current: (f64, f64),
    ) -> Vec<PowerCandidate> {
        let g = &self.gains[k];
        let mut c = Vec::with_capacity(p_j_values.len() * points + 1);
        for &p_j in p_j_values {
            let lb = source_eh_bound(&self.link, self.scheme, p_j, g);
            if lb > self.peak_s {
                continue;
            }
            for b in 0..points {
                let p_s = lb + (self.peak_s - lb) * b as f64 / (points - 1) as f64;
                push_valued(&mut c, &self.link, self.scheme, p_s, p_j, g);
            }
        }
        push_valued(&mut c, &self.link, self.scheme, current.0, current.1, g);
        prune_to_hull(c)
    }

    /// Slot `k`'s jammer candidates with the source fixed at `p_s`: from the jammer's EH bound
    /// to its peak, plus the current pair; pruned to the hull of `(P_J, value)`.
    fn jammer_row(&self, k: usize, p_s: f64, current_p_j: f64) -> Vec<PowerCandidate> {
        let g = &self.gains[k];
        let lb = jammer_eh_bound(&self.link, p_s, g);
        let mut c = Vec::with_capacity(FINE_GRID + 1);
        if lb <= self.peak_j {
            for b in 0..FINE_GRID {
                let p_j = lb + (self.peak_j - lb) * b as f64 / (FINE_GRID - 1) as f64;
                push_valued(&mut c, &self.link, self.scheme, p_s, p_j, g);
            }
        }
        push_valued(&mut c, &self.link, self.scheme, p_s, current_p_j, g);
        // Here P_S is fixed and P_J varies: swap the roles for the hull, then back.
        for k in &mut c {
            std::mem::swap(&mut k.p_s_mw, &mut k.p_j_mw);
        }
        let mut c = prune_to_hull(c);
        for k in &mut c {
            std::mem::swap(&mut k.p_s_mw, &mut k.p_j_mw);
        }
        c
    }

    /// Allocate over per-slot candidate lists and apply the choice to `design`.
    fn allocate(&self, design: &Design, cands: &[Vec<PowerCandidate>]) -> Option<Design> {
        let pick = dual_allocate(cands, self.budget_s, self.budget_j)?;
        Some(apply(design, cands, &pick, self.planning, self.scheme))
    }
}

/// The best feasible design seen so far and its ASR.
struct Best(Option<(f64, Design)>);

impl Best {
    fn consider(&mut self, pb: &PowerBox, d: Design) {
        if pb.feasible(&d) {
            let a = pb.planning.asr(pb.scheme, &d);
            if self.0.as_ref().is_none_or(|(b, _)| a > *b) {
                self.0 = Some((a, d));
            }
        }
    }
}

/// One refinement pass: `cands` (built from `current`) allocated; the result replaces
/// `current` when it is feasible and raises the ASR; it is considered for `best` either way.
fn refine(pb: &PowerBox, current: &mut Design, cands: &[Vec<PowerCandidate>], best: &mut Best) {
    if let Some(d) = pb.allocate(current, cands) {
        if pb.feasible(&d) && pb.planning.asr(pb.scheme, &d) > pb.planning.asr(pb.scheme, current) {
            *current = d.clone();
        }
        best.consider(pb, d);
    }
}

/// The power step: the joint grid with dual budgets, then one-dimensional refinements; returns
/// the best feasible candidate design found (zeta EH-tight), or `None`.
pub fn power_step(planning: &Planning, scheme: Scheme, design: &Design) -> Option<Design> {
    let pb = PowerBox::new(planning, scheme, design);
    let n = design.slots();
    let mut best = Best(None);
    // Joint grid.
    let jgrid = if scheme.has_jammer() { JOINT_GRID } else { 1 };
    let p_j_values: Vec<f64> = (0..jgrid)
        .map(|a| {
            if jgrid > 1 {
                pb.peak_j * a as f64 / (jgrid - 1) as f64
            } else {
                0.0
            }
        })
        .collect();
    let joint: Vec<Vec<PowerCandidate>> = (0..n)
        .map(|k| {
            pb.joint_row(
                k,
                &p_j_values,
                JOINT_GRID,
                (design.p_s_mw()[k], design.p_j_mw()[k]),
            )
        })
        .collect();
    let mut current = design.clone();
    if let Some(d) = pb.allocate(design, &joint) {
        best.consider(&pb, d.clone());
        current = d;
    }
    // One-dimensional refinements from the better of the current design and the joint result.
    if let Some((_, d)) = &best.0 {
        if pb.planning.asr(scheme, d) < pb.planning.asr(scheme, design) {
            current = design.clone();
        }
    }
    for _round in 0..REFINE_ROUNDS {
        // Source powers, jammer fixed.
        let src: Vec<Vec<PowerCandidate>> = (0..n)
            .map(|k| {
                let p_j = current.p_j_mw()[k];
                pb.joint_row(k, &[p_j], FINE_GRID, (current.p_s_mw()[k], p_j))
            })
            .collect();
        refine(&pb, &mut current, &src, &mut best);
        if !scheme.has_jammer() {
            break;
        }
        let jam: Vec<Vec<PowerCandidate>> = (0..n)
            .map(|k| pb.jammer_row(k, current.p_s_mw()[k], current.p_j_mw()[k]))
            .collect();
        refine(&pb, &mut current, &jam, &mut best);
    }
    best.0.map(|(_, d)| d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The binary search along each slot's hull picks, for any prices, a candidate whose
        /// `value - lambda P_S - mu P_J` is the maximum over all the slot's candidates (the
        /// first of equal ones along the hull), as a scan of every candidate finds it.
        #[test]
        fn best_response_is_the_maximiser_over_all_candidates(
            slots in prop::collection::vec(
                prop::collection::vec((0.0..10.0_f64, 0.0..3.0_f64, -1.0..5.0_f64), 1..30),
                1..6,
            ),
            mu in 0.0..2.0_f64,
            lambda in 0.0..3.0_f64,
        ) {
            let cands: Vec<Vec<PowerCandidate>> = slots
                .iter()
                .map(|c| {
                    c.iter()
                        .map(|&(p_s_mw, p_j_mw, value_bps_hz)| PowerCandidate {
                            p_s_mw,
                            p_j_mw,
                            value_bps_hz,
                        })
                        .collect()
                })
                .collect();
            let mut hulls = PricedHulls::of(&cands);
            hulls.build(&cands, mu);
            let pay = |k: &PowerCandidate| k.value_bps_hz - lambda * k.p_s_mw - mu * k.p_j_mw;
            for (n, c) in cands.iter().enumerate() {
                let best = c.iter().map(pay).fold(f64::NEG_INFINITY, f64::max);
                let at = hulls.best_response(n, lambda);
                prop_assert!(at >= hulls.start[n] && at < hulls.start[n + 1]);
                let picked = pay(&c[hulls.index[at]]);
                prop_assert!(picked >= best - 1e-9, "picked {picked}, best {best}");
                // No earlier vertex along the hull pays more.
                for i in hulls.start[n]..at {
                    prop_assert!(hulls.value[i] - lambda * hulls.p_s_mw[i] < hulls.value[at] - lambda * hulls.p_s_mw[at] + 1e-12);
                }
            }
        }
    }
}
