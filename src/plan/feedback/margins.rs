//! The eavesdropper margins a feedback plan chooses (docs/feedback.md, "Planning for
//! feedback"): per slot, the margin `r_E` that maximises what the slot delivers with its
//! secrecy outage at the worst point of the disc at or under the planned level.
//!
//! The target caps the worst-point outage, `p_worst(r) <= eps`, i.e. `r >= r_q(eps)`, the
//! worst-point quantile ([`crate::channel::outage::WorstEve::rate_quantile`]). A larger margin
//! sends less and leaks less, so the target is a ceiling, not the level planned at: the margin
//! is `r_q(p)` at the level `p in (0, eps]` that maximises
//! `E[(C_M - r_q(p))_+ ; S may send] (1 - p)`, the rate the slot delivers with E at the worst
//! point of the disc ([`crate::plan::ceiling`]); where its derivative in `p` is still positive
//! at the cap (from the cap's expected rate and transmit probability and the worst-point
//! density of `C_E`), the cap is the level without further search. The exact predictions (E uniform in the disc
//! too) are then made at that margin and at the cap's, and the slot keeps the one that
//! delivers more with E uniform in the disc.

use super::predict::{complete_prediction, slot_law};
use crate::channel::outage::feedback::FeedbackLaw;
use crate::channel::outage::OutageModel;
use crate::link::{EhOutagePolicy, Scheme, SlotDesign};
use crate::plan::ceiling::{best_level, LevelChoice};
use crate::plan_file::FeedbackSlotPrediction;

/// The step of the finite difference of the worst-point outage in the margin (relative to
/// `max(r, 1)` bits/s/Hz).
const SLOPE_STEP_BPS_HZ: f64 = 1e-4;

/// A slot's predictions at the margin chosen and at the worst-point quantile of the cap.
pub(crate) type MarginChoice = LevelChoice<FeedbackSlotPrediction>;

/// Slot `s`'s best margin with its worst-point secrecy outage at most `cap` (module docs),
/// and its predictions at that margin and at the cap's quantile.
pub(crate) fn best_margin(
    model: &OutageModel,
    scheme: Scheme,
    s: &SlotDesign,
    cap: f64,
    policy: EhOutagePolicy,
) -> MarginChoice {
    let worst = model.worst_eve(s.q_s, s.q_j);
    // The value's derivative in p at the cap: with `R(r)` the expected rate (`R' = -tx`) and
    // `f` the worst-point density of `C_E` at `r` (`dr/dp = -1/f`), `tx (1 - p) / f - R`.
    let rising = |&(p, r, law): &(f64, f64, FeedbackLaw)| {
        let step = SLOPE_STEP_BPS_HZ * r.max(1.0);
        let below = worst.outage(scheme, s.p_s, s.p_j, r + step).probability;
        let density = (p - below) / step;
        law.transmit_probability * (1.0 - p) > density * law.expected_rate_bps_hz
    };
    let choice = best_level(
        cap,
        |p| {
            let r = worst.rate_quantile(scheme, s.p_s, s.p_j, p);
            (p, r, slot_law(model, scheme, s, r, policy))
        },
        |(p, _, law)| law.expected_rate_bps_hz * (1.0 - p),
        rising,
    );
    let complete = |(_, r, law)| complete_prediction(model, scheme, s, r, law);
    let at_cap = complete(choice.at_cap);
    // The search's value is E at the worst point; of its level and the cap's, the one that
    // delivers more with E uniform in the disc (so never less than the cap's quantile).
    let best = if choice.best.0 == choice.at_cap.0 {
        at_cap
    } else {
        let best = complete(choice.best);
        if best.delivered_bps_hz > at_cap.delivered_bps_hz {
            best
        } else {
            at_cap
        }
    };
    LevelChoice { best, at_cap }
}
