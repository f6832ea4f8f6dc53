//! Exact laws of one slot under channel feedback from D (docs/model.md, "Channel feedback from
//! D"; docs/feedback.md): no Monte Carlo, the simulator's own gain laws ([`GainLaw`]) and the
//! link model's forward formulas ([`crate::link::LinkModel::feedback_split`]).
//!
//! In slot n, with realised gains `X = h_SD`, `Y = h_JD` (independent two-component mixtures),
//! D receives `C = P_S X + P_J Y + N0` (the jammer's term where it transmits), sets
//! `zeta = 1 - Psi_H / (eta C)` where `eta C >= Psi_H`, and S sends at `R_B = C_M(zeta)` with
//! secrecy rate `R_S = [R_B - r_E]_+` (`r_E` the slot's eavesdropper margin). So, per slot:
//!
//! ```text
//! expected rate      E[(C_M - r_E)_+ ; S may send]  = E_Y[ int_{x0(Y)}^inf (C_M(x, Y) - r_E) dF_X(x) ]
//! transmit prob.     P(C_M > r_E ; S may send)      = E_Y[ P(X > x0(Y)) ]
//! EH outage          P(eta C < Psi_H)               = SlotLaws::eh_outage at zeta = 0
//! ```
//!
//! "S may send": EH kept (`P_S X + P_J Y >= Psi_H / eta - N0`, i.e. `X >= x_eh(Y)`), or, with
//! the [`EhOutagePolicy::Decode`] policy, also below it with `zeta = 1`. For fixed `Y` the main
//! rate increases with `X` in each region (EH-tight zeta grows with `C`; a larger zeta raises
//! FUJ's SNR and GJT's SINR alike), so each region sends above one threshold, found by Brent's
//! method on the forward formula: `x0 = inf {x >= x_eh : C_M > r_E}` (and, under `Decode`,
//! `x_a = inf {x < x_eh : C_M(zeta = 1) > r_E}`). The inner integral over `X` starts on that
//! threshold (the integrand jumps there when the EH boundary binds, and has a kink when the
//! rate does), adaptive Gauss–Kronrod over each component's unit variable with the density as
//! weight; the outer one over `Y` likewise, with a panel edge where the jammer alone keeps EH
//! (`x_eh = 0`). WoJ, or a slot with `P_J = 0`, needs only the inner integral. Discrete laws
//! (fading `none`, the average channel) are summed over their point masses with the forward
//! formula.

use super::{atom_pairs, Component, GainLaw, SlotLaws, BRACKET_STEPS};
use crate::channel::quadrature::{brent_root, integrate};
use crate::link::{EhOutagePolicy, Scheme};

/// Absolute tolerance of the feedback integrals (bits/s/Hz for the expected rate, probability
/// for the transmit probability), on the sum of the panels' error estimates.
pub const FEEDBACK_TOLERANCE: f64 = 1e-9;
/// Relative tolerance of a sending threshold on `X` (gain units, relative to the bracket).
const THRESHOLD_RELATIVE_TOLERANCE: f64 = 1e-13;
/// Bracket growth factor when searching a sending threshold.
const THRESHOLD_BRACKET_FACTOR: f64 = 4.0;

/// One slot as flown with feedback: powers, eavesdropper margin and EH-outage policy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeedbackSlot {
    pub scheme: Scheme,
    /// Source power P_S (mW).
    pub p_s: f64,
    /// Jammer power P_J (mW).
    pub p_j: f64,
    /// The eavesdropper margin r_E (bits/s/Hz): S sends `R_S = [C_M - r_E]_+`.
    pub margin_bps_hz: f64,
    pub policy: EhOutagePolicy,
}

/// The exact per-slot quantities of D's fading under feedback (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeedbackLaw {
    /// `E[(C_M - r_E)_+ ; S may send]` (bits/s/Hz): the expected secrecy rate sent.
    pub expected_rate_bps_hz: f64,
    /// `P(C_M > r_E ; S may send)`: the probability that the slot transmits.
    pub transmit_probability: f64,
    /// `P(eta C < Psi_H)`: the EH outage.
    pub eh_outage: f64,
}

/// The rate S sends beyond the margin, `C_M - r_E`, at gains `(x, y)`, when it transmits.
fn sent(laws: &SlotLaws, f: &FeedbackSlot, x: f64, y: f64) -> Option<f64> {
    let split = laws
        .link
        .feedback_split(f.scheme, f.p_s, f.p_j, x, y, f.policy);
    (split.may_send && split.main_bps_hz > f.margin_bps_hz)
        .then_some(split.main_bps_hz - f.margin_bps_hz)
}

impl SlotLaws {
    /// The slot's expected sent rate, transmit probability and EH outage under feedback.
    pub fn feedback(&self, f: &FeedbackSlot) -> FeedbackLaw {
        let eh_outage = self.eh_outage(f.scheme, f.p_s, f.p_j, 0.0);
        let (sd, jd) = (&self.source_destination, &self.jammer_destination);
        let jammed = f.scheme.has_jammer() && f.p_j > 0.0;
        let (rate, probability) = if sd.is_discrete() && (jd.is_discrete() || !jammed) {
            self.feedback_discrete(f, jammed)
        } else if !jammed {
            self.feedback_given(f, 0.0)
        } else {
            let y_alone = self.jammer_alone_gain(f);
            (
                expect(jd, y_alone, |y| self.feedback_given(f, y).0),
                expect(jd, y_alone, |y| self.feedback_given(f, y).1),
            )
        };
        FeedbackLaw {
            expected_rate_bps_hz: rate.max(0.0),
            transmit_probability: probability.clamp(0.0, 1.0),
            eh_outage,
        }
    }

    /// Point masses: the forward formula at every pair of atoms.
    fn feedback_discrete(&self, f: &FeedbackSlot, jammed: bool) -> (f64, f64) {
        let pairs = if jammed {
            atom_pairs(&self.source_destination, &self.jammer_destination)
        } else {
            let sd = self.source_destination.atoms();
            sd.into_iter().map(|(x, w)| (x, 0.0, w)).collect()
        };
        pairs
            .into_iter()
            .filter_map(|(x, y, w)| sent(self, f, x, y).map(|r| (w * r, w)))
            .fold((0.0, 0.0), |(r, p), (dr, dp)| (r + dr, p + dp))
    }

    /// What EH needs from the received power when D harvests all (zeta = 0): the link model's
    /// threshold at `Psi_H`, shared by [`Self::eh_gain`] and [`Self::jammer_alone_gain`].
    fn eh_need_at_zero_split(&self, f: &FeedbackSlot) -> crate::link::ReceivedThreshold {
        self.link
            .harvest_outage_threshold(f.scheme, f.p_s, f.p_j, 0.0, self.link.eh_threshold_mw)
    }

    /// The S-D gain from which EH holds for a J-D gain `y`: `(s - P_J y) / P_S`, `s` the
    /// link model's harvesting need at zeta = 0 (infinite when nothing reaches D).
    fn eh_gain(&self, f: &FeedbackSlot, y: f64) -> f64 {
        let t = self.eh_need_at_zero_split(f);
        if t.source_mw <= 0.0 {
            return if t.jammer_mw * y >= t.needed_mw {
                0.0
            } else {
                f64::INFINITY
            };
        }
        ((t.needed_mw - t.jammer_mw * y) / t.source_mw).max(0.0)
    }

    /// The J-D gain from which the jammer alone keeps EH (a kink of the outer integrand).
    fn jammer_alone_gain(&self, f: &FeedbackSlot) -> f64 {
        let t = self.eh_need_at_zero_split(f);
        if t.jammer_mw > 0.0 {
            t.needed_mw / t.jammer_mw
        } else {
            f64::INFINITY
        }
    }

    /// For a fixed J-D gain `y`: `(E[(C_M - r_E)_+ ; sent | y], P(sent | y))` over the S-D law.
    fn feedback_given(&self, f: &FeedbackSlot, y: f64) -> (f64, f64) {
        if f.p_s <= 0.0 {
            return (0.0, 0.0);
        }
        let x_eh = self.eh_gain(f, y);
        let rate = |x: f64| sent(self, f, x, y).unwrap_or(0.0);
        let sends = |x: f64| sent(self, f, x, y).is_some();
        let start = self.source_destination.typical_gain();
        // EH kept: [x0, inf) with x0 the first x >= x_eh that beats the margin.
        let mut regions = Vec::with_capacity(2);
        if x_eh.is_finite() {
            regions.push((
                first_sending(x_eh, f64::INFINITY, start, &sends),
                f64::INFINITY,
            ));
        }
        // Decode policy below the EH boundary (zeta = 1).
        if f.policy == EhOutagePolicy::Decode && x_eh > 0.0 {
            let top = if x_eh.is_finite() {
                x_eh
            } else {
                f64::INFINITY
            };
            regions.push((first_sending(0.0, top, start, &sends), top));
        }
        let sd = &self.source_destination;
        let mut total = (0.0, 0.0);
        for (lo, hi) in regions {
            if lo < hi {
                total.0 += expect_between(sd, lo, hi, rate);
                total.1 += sd.active().map(|c| c.weight * c.mass(lo, hi)).sum::<f64>();
            }
        }
        total
    }
}

/// `inf {x in [lo, hi) : sends(x)}` for a `sends` that is false then true on the interval;
/// `hi` when it never sends there. The bracket grows or shrinks by
/// [`THRESHOLD_BRACKET_FACTOR`] from `start` (a typical gain), then bisects (Brent's method on
/// the sign of the predicate).
fn first_sending(lo: f64, hi: f64, start: f64, sends: &impl Fn(f64) -> bool) -> f64 {
    if lo >= hi || sends(lo) {
        return lo.min(hi);
    }
    let below_hi = |x: f64| {
        if hi.is_finite() {
            x.min(hi * (1.0 - f64::EPSILON))
        } else {
            x
        }
    };
    let mut x = below_hi(start.max(lo));
    let (mut bottom, mut top) = (lo, None);
    if x > lo && sends(x) {
        top = Some(x);
        for _ in 0..BRACKET_STEPS {
            let down = x / THRESHOLD_BRACKET_FACTOR;
            if down <= lo {
                break;
            }
            if !sends(down) {
                bottom = down;
                break;
            }
            (x, top) = (down, Some(down));
        }
    } else {
        bottom = x;
        for _ in 0..BRACKET_STEPS {
            let up = below_hi(x * THRESHOLD_BRACKET_FACTOR);
            if sends(up) {
                top = Some(up);
                break;
            }
            if up <= x {
                break;
            }
            (x, bottom) = (up, up);
        }
    }
    let Some(top) = top else {
        return hi;
    };
    let g = |x: f64| if sends(x) { 1.0 } else { -1.0 };
    brent_root(
        g,
        bottom,
        top,
        -1.0,
        1.0,
        THRESHOLD_RELATIVE_TOLERANCE * top,
    )
}

/// `E[g(X)]` for `X ~ law` continuous, `g` smooth on `(0, inf)` but for a kink near `kink`
/// (a panel edge), over each component's unit variable.
fn expect(law: &GainLaw, kink: f64, g: impl Fn(f64) -> f64) -> f64 {
    law.active()
        .map(|c| c.weight * component_integral(c, 0.0, f64::INFINITY, Some(kink), &g))
        .sum()
}

/// `E[g(X); lo <= X < hi]` for `X ~ law` continuous, `g` smooth on the interval.
fn expect_between(law: &GainLaw, lo: f64, hi: f64, g: impl Fn(f64) -> f64) -> f64 {
    law.active()
        .map(|c| c.weight * component_integral(c, lo, hi, None, &g))
        .sum()
}

/// `int_{lo <= c u < hi} g(c u) f_U(u) du` for one continuous component of scale `c`.
fn component_integral(
    c: &Component,
    lo: f64,
    hi: f64,
    kink: Option<f64>,
    g: &impl Fn(f64) -> f64,
) -> f64 {
    if c.is_point() {
        let x = c.scale;
        return if lo <= x && x < hi { g(x) } else { 0.0 };
    }
    let u_top = c.unit_upper_limit().min(hi / c.scale);
    let u_lo = (lo / c.scale).max(0.0);
    if u_lo >= u_top {
        return 0.0;
    }
    let mut breaks = vec![u_lo, u_top];
    breaks.extend(c.unit_landmarks());
    breaks.extend(kink.map(|k| k / c.scale));
    breaks.retain(|u| u.is_finite());
    for u in breaks.iter_mut() {
        *u = u.clamp(u_lo, u_top);
    }
    breaks.sort_by(f64::total_cmp);
    breaks.dedup();
    let integrand = |u: f64| g(c.scale * u) * c.unit_pdf(u);
    integrate(integrand, &breaks, FEEDBACK_TOLERANCE).value
}

impl Component {
    /// `P(lo <= scale U < hi)` for a continuous component (unit weight).
    fn mass(&self, lo: f64, hi: f64) -> f64 {
        let above = |x: f64| {
            if x == f64::INFINITY {
                0.0
            } else {
                self.at(x).ccdf
            }
        };
        (above(lo) - above(hi)).max(0.0)
    }
}
