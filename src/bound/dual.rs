//! The dual function of the relaxed (P1) for one scheme (docs/bound.md, "The dual"):
//!
//! ```text
//! g(lambda) = lambda_S P_bar_S + lambda_J P_bar_J + (1/N) sum_n phi_n(lambda)
//! ```
//!
//! with `phi_n` slot n's inner maximum ([`super::inner`]). By weak duality every
//! `lambda >= 0` gives `g(lambda) >= ` the optimum of the relaxation `>=` the optimum of (P1).
//! Slots whose reachable sets are equal share one inner solve; the distinct sets are solved in
//! parallel (rayon), each solve sequential, so the result does not depend on the thread count.

use super::geometry::Region;
use super::inner::{InnerOptions, InnerSolution, Prices, SlotModel, SlotPoint, SlotSets};
use crate::link::{LinkModel, Scheme};
use crate::plan::Planning;
use rayon::prelude::*;

/// Absolute upward margin on the dual value (bits/s/Hz) for the rounding of the sum over
/// slots (N terms below 60 each, relative rounding `N * 1.1e-16`).
pub(crate) const SUM_MARGIN: f64 = 1e-9;

/// One scheme's relaxed problem: the link model, the limits and the distinct slot sets.
#[derive(Debug, Clone)]
pub struct SchemeProblem {
    pub link: LinkModel,
    pub scheme: Scheme,
    pub slots: usize,
    pub(crate) average_s_mw: f64,
    pub(crate) average_j_mw: f64,
    pub(crate) peak_s_mw: f64,
    pub(crate) peak_j_mw: f64,
    pub zone_radius: f64,
    /// The distinct slot sets, each with the (0-based) slots that have it.
    pub groups: Vec<(SlotSets, Vec<usize>)>,
}

/// The dual function at one price pair.
#[derive(Debug, Clone, PartialEq)]
pub struct DualValue {
    pub prices: Prices,
    /// A rigorous upper bound of `g(lambda)`, hence of the optimum of (P1) (bits/s/Hz).
    pub upper_bps_hz: f64,
    /// `lambda . P_bar + mean of the best values found`: what the bound would be if every inner
    /// solve were exact at its best point (not rigorous; the bound's distance to it is the
    /// branch and bound's share of the gap).
    pub(crate) estimate_bps_hz: f64,
    /// The subgradient of `g` at the best points: `(P_bar_S - mean P_S*, P_bar_J - mean P_J*)`.
    pub(crate) subgradient: (f64, f64),
    /// One inner solution per group of [`SchemeProblem::groups`].
    pub inner: Vec<InnerSolution>,
}

impl SchemeProblem {
    /// The relaxation of the planning's mission's (P1) for `scheme`.
    pub fn new(planning: &Planning, scheme: Scheme) -> SchemeProblem {
        let mission = planning.mission;
        let n = mission.time.slots;
        let g = &mission.geometry;
        let step = mission.step();
        let reachable = |uav: &crate::mission::Uav, slot: usize| {
            Region::reachable(
                g.destination,
                g.zone_radius,
                (uav.start, uav.end),
                step,
                (slot, n),
            )
        };
        let mut groups: Vec<(SlotSets, Vec<usize>)> = Vec::new();
        for slot in 0..n {
            let sets = SlotSets {
                source: reachable(&mission.source, slot),
                jammer: scheme
                    .has_jammer()
                    .then(|| reachable(&mission.jammer, slot)),
            };
            match groups.iter_mut().find(|(s, _)| *s == sets) {
                Some((_, members)) => members.push(slot),
                None => groups.push((sets, vec![slot])),
            }
        }
        let has_jammer = scheme.has_jammer();
        SchemeProblem {
            link: planning.link,
            scheme,
            slots: n,
            average_s_mw: mission.source.average_power_mw,
            average_j_mw: if has_jammer {
                mission.jammer.average_power_mw
            } else {
                0.0
            },
            peak_s_mw: mission.source.peak_power_mw,
            peak_j_mw: if has_jammer {
                mission.jammer.peak_power_mw
            } else {
                0.0
            },
            zone_radius: g.zone_radius,
            groups,
        }
    }

    /// The slot model every inner solve uses.
    pub fn slot_model(&self) -> SlotModel<'_> {
        SlotModel {
            link: &self.link,
            scheme: self.scheme,
            peak_s_mw: self.peak_s_mw,
            peak_j_mw: self.peak_j_mw,
            zone_radius: self.zone_radius,
        }
    }

    /// The dual function at `prices`, each group's solve seeded with `starts[group]` (points
    /// from an earlier evaluation; may be empty).
    pub(crate) fn evaluate(
        &self,
        prices: Prices,
        options: &InnerOptions,
        starts: &[Vec<SlotPoint>],
    ) -> DualValue {
        let model = self.slot_model();
        let inner: Vec<InnerSolution> = self
            .groups
            .par_iter()
            .enumerate()
            .map(|(k, (sets, _))| {
                let seed = starts.get(k).map_or(&[][..], |s| &s[..]);
                model.solve(sets, prices, options, seed)
            })
            .collect();
        self.assemble(prices, inner)
    }

    /// Solve again, with `options`, every inner problem of `value` that stopped at its cell cap,
    /// each from its best point, keeping per problem the lower of its two bounds (both valid),
    /// and reassemble `value`. Returns how many problems were solved again.
    pub(crate) fn refine_capped(&self, value: &mut DualValue, options: &InnerOptions) -> usize {
        let model = self.slot_model();
        let capped: Vec<usize> = (0..value.inner.len())
            .filter(|&k| !value.inner[k].converged)
            .collect();
        let again: Vec<InnerSolution> = capped
            .par_iter()
            .map(|&k| {
                let seed: Vec<SlotPoint> = value.inner[k].best.into_iter().collect();
                model.solve(&self.groups[k].0, value.prices, options, &seed)
            })
            .collect();
        let mut inner = std::mem::take(&mut value.inner);
        for (&k, solution) in capped.iter().zip(again) {
            if solution.upper_bps_hz <= inner[k].upper_bps_hz {
                inner[k] = solution;
            }
        }
        *value = self.assemble(value.prices, inner);
        capped.len()
    }

    /// The mean over slots of the capped inner problems' excess of their bound over their best
    /// point found (bits/s/Hz): how much of `value`'s bound is owed to the cell cap at most.
    pub fn capped_cost(&self, value: &DualValue) -> f64 {
        let excess: f64 = self
            .groups
            .iter()
            .zip(&value.inner)
            .filter(|(_, s)| !s.converged)
            .map(|((_, members), s)| {
                let found = s.best.map_or(f64::NEG_INFINITY, |b| b.value(value.prices));
                members.len() as f64 * (s.upper_bps_hz - found).max(0.0)
            })
            .sum();
        excess / self.slots as f64
    }

    /// The dual value at `prices` from one inner solution per group.
    fn assemble(&self, prices: Prices, inner: Vec<InnerSolution>) -> DualValue {
        let n = self.slots as f64;
        let mut upper = 0.0;
        let mut estimate = 0.0;
        let mut p_s = 0.0;
        let mut p_j = 0.0;
        for ((_, members), solution) in self.groups.iter().zip(&inner) {
            let m = members.len() as f64;
            upper += m * solution.upper_bps_hz;
            if let Some(b) = solution.best {
                estimate += m * b.value(prices);
                p_s += m * b.p_s_mw;
                p_j += m * b.p_j_mw;
            }
        }
        let priced = prices.source * self.average_s_mw + prices.jammer * self.average_j_mw;
        DualValue {
            prices,
            upper_bps_hz: priced + upper / n + SUM_MARGIN,
            estimate_bps_hz: priced + estimate / n,
            subgradient: (self.average_s_mw - p_s / n, self.average_j_mw - p_j / n),
            inner,
        }
    }
}
