//! The power blocks of Algorithm 1: the source power P_S (the paper's P2) and the jammer power
//! P_J (P3, solved through its surrogate P4), each in closed form plus a bisection on the
//! budget multiplier. Natural logs throughout (nats per slot); the planner converts once.
//!
//! **P_S (P2)**, exact (no surrogate): slot n contributes `ln(1 + A_n P) - ln(1 + B_n P)` with
//! `A_n` the main link's SINR per mW of source power and `B_n` the worst-case eavesdropper's
//! (both fixed by the other blocks). Subject to `sum P <= N P_bar_S`, `lb_n <= P <= P_hat_S`
//! where `lb_n = [(Psi_H - D_n) / C_n]_+` keeps EH (`C_n P + D_n >= Psi_H`). Where `A_n > B_n`
//! the slot term is concave increasing; the Lagrangian's maximiser is
//! `clip(P~_n(lambda), lb_n, P_hat)` with `P~` the root of `(A-B) / ((1+AP)(1+BP)) = lambda`
//! (the paper's srcpowtilde, computed in a cancellation-free form). Where `A_n <= B_n` the term
//! decreases, so `lb_n`. Bisection on `lambda` meets the budget. Because each slot's Lagrangian
//! is maximised exactly and complementary slackness holds, the result is the global optimum of
//! P2 although P2 is not concave.
//!
//! **P_J (P3 -> P4)**: slot n contributes `ln(1 + a_n / (b_n P + 1)) - ln(1 + c_n / (d_n P + 1))`
//! (main link with jamming as interference, GJT; `b_n = 0` for FUJ; minus the eavesdropper
//! bound). The first term is convex in P: it is replaced by its tangent at the current `P^k`
//! (a global under-estimator, equal at `P^k`), slope `A^_n = -a b / ((1 + a + b P^k)(1 + b P^k))`
//! (`A^_n = 0` for FUJ). The rest is concave, and the closed form (the paper's Pjstar) solves
//! `c d / ((dP+1)(dP+1+c)) = nu - A^_n`, clipped to `[lb_n, P_hat_J]` with the EH bound
//! `lb_n = [(Psi_H - E_n) / F_n]_+`; bisection on `nu` meets the budget.

use crate::design::Design;
use crate::link::{LinkModel, Scheme};
use crate::plan::context::Planning;
use crate::solve::multiplier::{least_fitting, Bisection};

/// Bisection steps on a multiplier (halving the bracket; far more than f64 needs).
const BISECTION_STEPS: usize = 200;
/// Doublings of the multiplier's upper end before giving up on a bracket.
const BRACKET_GROWTHS: usize = 200;

/// The per-slot data of the source power block (P2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SourcePowerSlot {
    /// Main-link SINR per mW of source power, `A_n` (so `I_M = ln(1 + A_n P_S)` nats).
    pub main_per_mw: f64,
    /// Worst-case eavesdropper SINR per mW of source power, `B_n`.
    pub eve_per_mw: f64,
    /// Harvested power per mW of source power, `C_n` (mW/mW).
    pub harvest_per_mw: f64,
    /// Harvested power without the source, `D_n` (mW).
    pub harvest_rest_mw: f64,
    /// The EH lower bound `lb_n = [(Psi_H - D_n) / C_n]_+` (mW).
    pub lower_mw: f64,
}

impl SourcePowerSlot {
    /// The coefficients of slot `n` of `design`.
    pub fn new(link: &LinkModel, scheme: Scheme, design: &Design, n: usize) -> SourcePowerSlot {
        let s = design.slot(n);
        let g = link.slot_gains(s.q_s, s.q_j);
        let (h_sd, h_jd) = (g.h_sd, g.h_jd);
        let n0 = link.noise_mw;
        let jam_d = link.destination_jamming_mw(scheme, s.p_j, s.zeta, h_jd);
        let main_per_mw = s.zeta * h_sd / (jam_d + n0);
        // Every eavesdropper's rate is `ln(1 + B_k P)`, increasing in `B_k`: the largest of
        // them is the disc with the largest `B_k`, for every power (exact, several discs).
        let (h_se, h_je) = g.eve_pair(link.strongest_eve(scheme, s.p_j, g.eve_pairs()));
        let eve_per_mw = link.eve_sinr_per_mw(scheme, s.p_j, h_se, h_je);
        let harvest_rest_mw = link.harvested_from_gains(scheme, 0.0, s.p_j, s.zeta, h_sd, h_jd);
        let harvest_per_mw =
            link.harvested_from_gains(scheme, 1.0, s.p_j, s.zeta, h_sd, h_jd) - harvest_rest_mw;
        let lower_mw = eh_lower_bound(link.eh_threshold_mw, harvest_rest_mw, harvest_per_mw);
        SourcePowerSlot {
            main_per_mw,
            eve_per_mw,
            harvest_per_mw,
            harvest_rest_mw,
            lower_mw,
        }
    }

    /// The slot's term of P2, `ln(1 + A P) - ln(1 + B P)` (nats).
    pub fn objective(&self, p_mw: f64) -> f64 {
        (self.main_per_mw * p_mw).ln_1p() - (self.eve_per_mw * p_mw).ln_1p()
    }

    /// Its derivative `(A - B) / ((1 + A P)(1 + B P))`.
    pub(crate) fn marginal(&self, p_mw: f64) -> f64 {
        let (a, b) = (self.main_per_mw, self.eve_per_mw);
        (a - b) / ((1.0 + a * p_mw) * (1.0 + b * p_mw))
    }

    /// The maximiser over `[lb, peak]` of the slot's Lagrangian `objective(P) - lambda P`.
    pub(crate) fn best_response(&self, lambda: f64, peak_mw: f64) -> f64 {
        let (a, b) = (self.main_per_mw, self.eve_per_mw);
        if a <= b {
            return self.lower_mw;
        }
        let p = if lambda <= 0.0 {
            f64::INFINITY
        } else {
            // Root of A B P^2 + (A + B) P + 1 - (A - B)/lambda = 0, written without
            // cancellation: P = 2 ((A-B)/lambda - 1) / (sqrt((A-B)^2 + 4AB(A-B)/lambda) + A + B).
            let g = (a - b) / lambda;
            let disc = (a - b) * (a - b) + 4.0 * a * b * g;
            2.0 * (g - 1.0) / (disc.sqrt() + a + b)
        };
        p.clamp(self.lower_mw, peak_mw.max(self.lower_mw))
    }
}

/// The per-slot data of the jammer power block (P3 and its surrogate P4).
#[derive(Debug, Clone, PartialEq)]
pub struct JammerPowerSlot {
    /// Main-link SNR without jamming, `a_n` (`I_M = ln(1 + a / (b P_J + 1))`).
    pub(crate) main_snr: f64,
    /// Jamming-to-noise ratio at D per mW of jammer power (times zeta), `b_n`; 0 in FUJ.
    pub(crate) main_jam_per_mw: f64,
    /// Worst-case eavesdropper SNR without jamming, `c_n` (`I_E = ln(1 + c / (d P_J + 1))`).
    pub(crate) eve_snr: f64,
    /// Jamming-to-noise ratio at the worst-case eavesdropper per mW, `d_n`.
    pub(crate) eve_jam_per_mw: f64,
    /// Harvested power without the jammer, `E_n` (mW).
    pub harvest_rest_mw: f64,
    /// Harvested power per mW of jammer power, `F_n`.
    pub harvest_per_mw: f64,
    /// The EH lower bound `[(Psi_H - E_n) / F_n]_+` (mW).
    pub lower_mw: f64,
    /// The expansion point `P_J^k` (mW).
    pub(crate) expansion_mw: f64,
    /// Slope of the tangent of the convex first term at `P^k`, `A^_n <= 0`.
    pub(crate) tangent_slope: f64,
    /// With several eavesdroppers, `(c, d)` of the other discs that contend for the slot's
    /// largest eavesdropper rate ([`LinkModel::contending_discs`]); the eavesdropper term is
    /// the largest over all of them (`eve_snr`, `eve_jam_per_mw` are the largest's).
    pub(crate) more_eves: Vec<(f64, f64)>,
}

impl JammerPowerSlot {
    pub fn new(link: &LinkModel, scheme: Scheme, design: &Design, n: usize) -> JammerPowerSlot {
        let s = design.slot(n);
        let g = link.slot_gains(s.q_s, s.q_j);
        let contending = link.contending_discs(scheme, s.p_s, s.p_j, &g);
        let (h_se, h_je) = g.eve_pair(contending[0]);
        let (h_sd, h_jd) = (g.h_sd, g.h_jd);
        let n0 = link.noise_mw;
        let main_snr = s.zeta * s.p_s * h_sd / n0;
        let main_jam_per_mw = if scheme.jamming_hits_destination() {
            s.zeta * h_jd / n0
        } else {
            0.0
        };
        let eve_snr = s.p_s * h_se / n0;
        let eve_jam_per_mw = h_je / n0;
        let harvest_rest_mw = link.harvested_from_gains(scheme, s.p_s, 0.0, s.zeta, h_sd, h_jd);
        let harvest_per_mw =
            link.harvested_from_gains(scheme, s.p_s, 1.0, s.zeta, h_sd, h_jd) - harvest_rest_mw;
        let lower_mw = eh_lower_bound(link.eh_threshold_mw, harvest_rest_mw, harvest_per_mw);
        let (a, b, p) = (main_snr, main_jam_per_mw, s.p_j);
        let tangent_slope = -a * b / ((1.0 + a + b * p) * (1.0 + b * p));
        JammerPowerSlot {
            main_snr,
            main_jam_per_mw,
            eve_snr,
            eve_jam_per_mw,
            harvest_rest_mw,
            harvest_per_mw,
            lower_mw,
            expansion_mw: p,
            tangent_slope,
            more_eves: contending[1..]
                .iter()
                .map(|&k| {
                    let (h_se, h_je) = g.eve_pair(k);
                    (s.p_s * h_se / n0, h_je / n0)
                })
                .collect(),
        }
    }

    /// Every contending disc's `(c, d)`, the largest's first.
    fn eve_coefficients(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        std::iter::once((self.eve_snr, self.eve_jam_per_mw)).chain(self.more_eves.iter().copied())
    }

    fn main_term(&self, p_mw: f64) -> f64 {
        (self.main_snr / (self.main_jam_per_mw * p_mw + 1.0)).ln_1p()
    }

    /// The largest of the contending discs' `ln(1 + c / (dP + 1))`.
    fn eve_term(&self, p_mw: f64) -> f64 {
        if self.more_eves.is_empty() {
            return (self.eve_snr / (self.eve_jam_per_mw * p_mw + 1.0)).ln_1p();
        }
        self.eve_coefficients()
            .map(|(c, d)| (c / (d * p_mw + 1.0)).ln_1p())
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The slot's term of P3 (the true block objective), nats.
    pub fn objective(&self, p_mw: f64) -> f64 {
        self.main_term(p_mw) - self.eve_term(p_mw)
    }

    /// The slot's term of the surrogate P4: the first term replaced by its tangent at `P^k`.
    pub fn surrogate(&self, p_mw: f64) -> f64 {
        self.main_term(self.expansion_mw) + self.tangent_slope * (p_mw - self.expansion_mw)
            - self.eve_term(p_mw)
    }

    /// Derivative of `-ln(1 + c / (dP + 1))`: `c d / ((dP + 1)(dP + 1 + c))`; with several
    /// contending discs, the largest of theirs (a bound on the term's slopes).
    fn eve_marginal(&self, p_mw: f64) -> f64 {
        self.eve_coefficients()
            .map(|(c, d)| {
                let x = d * p_mw + 1.0;
                c * d / (x * (x + c))
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The derivative of `-max_k ln(1 + c_k / (d_k P + 1))` from the disc that has the largest
    /// term at `P` (the first of equal ones).
    fn eve_term_slope(&self, p_mw: f64) -> f64 {
        let mut best = (f64::NEG_INFINITY, 0.0);
        for (c, d) in self.eve_coefficients() {
            let x = d * p_mw + 1.0;
            let term = (c / x).ln_1p();
            if term > best.0 {
                best = (term, c * d / (x * (x + c)));
            }
        }
        best.1
    }

    /// [`JammerPowerSlot::best_response`] with several contending discs: the surrogate minus
    /// `nu P` is concave (the negated largest of convex terms), so its maximiser over
    /// `[lb, peak]` is where its slope changes sign, by bisection.
    fn best_response_among_discs(&self, nu: f64, peak_mw: f64) -> f64 {
        let slope = |p: f64| self.tangent_slope - nu + self.eve_term_slope(p);
        let (mut lo, mut hi) = (self.lower_mw, peak_mw.max(self.lower_mw));
        if slope(lo) <= 0.0 {
            return lo;
        }
        if slope(hi) >= 0.0 {
            return hi;
        }
        for _ in 0..BISECTION_STEPS {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if slope(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// The maximiser over `[lb, peak]` of `surrogate(P) - nu P` (the paper's Pjstar).
    pub(crate) fn best_response(&self, nu: f64, peak_mw: f64) -> f64 {
        if !self.more_eves.is_empty() {
            return self.best_response_among_discs(nu, peak_mw);
        }
        let (c, d) = (self.eve_snr, self.eve_jam_per_mw);
        let mu = nu - self.tangent_slope;
        let hi = peak_mw.max(self.lower_mw);
        if c <= 0.0 || d <= 0.0 {
            // Jamming does not change the eavesdropper bound: the surrogate is linear with
            // slope -mu <= 0, so the least power (ties: the least power too).
            return self.lower_mw;
        }
        if mu <= 0.0 {
            return hi;
        }
        // x = dP + 1 solves x^2 + c x - c d / mu = 0; cancellation-free positive root.
        let k = c * d / mu;
        let x = 2.0 * k / (c + (c * c + 4.0 * k).sqrt());
        ((x - 1.0) / d).clamp(self.lower_mw, hi)
    }
}

/// `[(Psi_H - rest) / per_mw]_+`: the least power that keeps EH, given the rest of the
/// harvested power ([`LinkModel::least_power_for_eh`]).
fn eh_lower_bound(threshold_mw: f64, rest_mw: f64, per_mw: f64) -> f64 {
    LinkModel::least_power_for_eh(threshold_mw - rest_mw, per_mw)
}

/// The result of a budget bisection.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerAllocation {
    /// Power per slot (mW).
    pub power_mw: Vec<f64>,
    /// The budget multiplier (lambda for P_S, nu for P_J); 0 when the budget is slack.
    pub multiplier: f64,
}

/// Find the least multiplier `m >= 0` with `sum_n response(n, m) <= budget`, where each
/// `response(n, .)` is non-increasing; `m_hi` must be a multiplier at which every response is
/// at its lower end. Returns the responses at that multiplier.
fn bisect_budget(
    slots: usize,
    budget_mw: f64,
    m_hi: f64,
    response: impl Fn(usize, f64) -> f64,
) -> PowerAllocation {
    let total = |m: f64| (0..slots).map(|n| response(n, m)).sum::<f64>();
    let bisection = Bisection {
        start: m_hi.max(f64::MIN_POSITIVE),
        growth: 2.0,
        max_growths: BRACKET_GROWTHS,
        steps: BISECTION_STEPS,
    };
    // No bracket fits only when a response never reaches its lower end: take the lower ends.
    let multiplier = least_fitting(bisection, |m| total(m) <= budget_mw).unwrap_or(f64::INFINITY);
    PowerAllocation {
        power_mw: (0..slots).map(|n| response(n, multiplier)).collect(),
        multiplier,
    }
}

/// Solve P2 for the given per-slot data: the budget `N P_bar_S` and the peak `P_hat_S`.
pub fn allocate_source_power(
    slots: &[SourcePowerSlot],
    budget_mw: f64,
    peak_mw: f64,
) -> PowerAllocation {
    // At lambda = max marginal at lb every best response is at its lower bound.
    let m_hi = slots
        .iter()
        .filter(|s| s.main_per_mw > s.eve_per_mw)
        .map(|s| s.marginal(s.lower_mw))
        .fold(0.0, f64::max);
    bisect_budget(slots.len(), budget_mw, m_hi, |n, lambda| {
        slots[n].best_response(lambda, peak_mw)
    })
}

/// Solve P4 for the given per-slot data.
pub(crate) fn allocate_jammer_power(
    slots: &[JammerPowerSlot],
    budget_mw: f64,
    peak_mw: f64,
) -> PowerAllocation {
    let m_hi = slots
        .iter()
        .map(|s| s.eve_marginal(s.lower_mw) + s.tangent_slope)
        .fold(0.0, f64::max);
    bisect_budget(slots.len(), budget_mw, m_hi, |n, nu| {
        slots[n].best_response(nu, peak_mw)
    })
}

/// The source power block: the per-slot data of `design` and the optimum of P2.
pub fn source_power_block(
    planning: &Planning,
    scheme: Scheme,
    design: &Design,
) -> (Vec<SourcePowerSlot>, PowerAllocation) {
    let (mission, link) = (planning.mission, planning.link);
    let slots: Vec<SourcePowerSlot> = (0..design.slots())
        .map(|n| SourcePowerSlot::new(&link, scheme, design, n))
        .collect();
    let budget = mission.source.average_power_mw * design.slots() as f64;
    let alloc = allocate_source_power(&slots, budget, mission.source.peak_power_mw);
    (slots, alloc)
}

/// The jammer power block: the per-slot data of `design` (expansion point: its P_J) and the
/// optimum of the surrogate P4. Not defined for WoJ.
pub fn jammer_power_block(
    planning: &Planning,
    scheme: Scheme,
    design: &Design,
) -> (Vec<JammerPowerSlot>, PowerAllocation) {
    debug_assert!(scheme.has_jammer());
    let (mission, link) = (planning.mission, planning.link);
    let slots: Vec<JammerPowerSlot> = (0..design.slots())
        .map(|n| JammerPowerSlot::new(&link, scheme, design, n))
        .collect();
    let budget = mission.jammer.average_power_mw * design.slots() as f64;
    let alloc = allocate_jammer_power(&slots, budget, mission.jammer.peak_power_mw);
    (slots, alloc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::baseline;
    use std::f64::consts::LN_2;

    #[test]
    fn source_coefficients_reproduce_the_link_model() {
        let m = crate::mission::Mission::paper();
        let planning = Planning::nominal(&m);
        let link = planning.link;
        for &scheme in Scheme::all() {
            let d = baseline(&planning, scheme);
            for n in [0, 17, 50, 99] {
                let c = SourcePowerSlot::new(&link, scheme, &d, n);
                let s = d.slot(n);
                let want = link.smooth_secrecy_rate(scheme, &s) * LN_2;
                assert!((c.objective(s.p_s) - want).abs() < 1e-12);
                let eh = c.harvest_per_mw * s.p_s + c.harvest_rest_mw;
                assert!((eh - link.harvested_power(scheme, &s)).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn jammer_coefficients_reproduce_the_link_model() {
        let m = crate::mission::Mission::paper();
        let planning = Planning::nominal(&m);
        let link = planning.link;
        for scheme in [Scheme::Fuj, Scheme::Gjt] {
            let d = baseline(&planning, scheme);
            for n in [0, 17, 50, 99] {
                let c = JammerPowerSlot::new(&link, scheme, &d, n);
                let s = d.slot(n);
                for p in [0.0, 0.3, s.p_j, 1.7] {
                    let sp = crate::link::SlotDesign { p_j: p, ..s };
                    let want = link.smooth_secrecy_rate(scheme, &sp) * LN_2;
                    assert!((c.objective(p) - want).abs() < 1e-12);
                    assert!(c.surrogate(p) <= c.objective(p) + 1e-12);
                }
                assert!((c.surrogate(s.p_j) - c.objective(s.p_j)).abs() < 1e-14);
            }
        }
    }
}
