//! Channel feedback from D, the plan's side (docs/model.md section 10; docs/feedback.md): the
//! eavesdropper margins a plan flies with, and the exact predictions of a plan flown with
//! feedback (the simulator's side, the per-slot rule, is `sim::feedback`).
//!
//! **Margins** ([`plan_margins`]): a plan's per-slot `eve_margin_bps_hz` when it stores one;
//! else, for a plan made with a secrecy target, in every slot whose code transmits the code's
//! own threshold `R_B - R_S` (at a level at most the target's: targets are ceilings) and in the
//! others the exact worst-point quantile at the target's level (`WorstEve::rate_quantile` at
//! `(1 - margin) eps_s`); else the nominal margin, the mean channel's worst-case bound
//! `I_E_max` (equal to the nominal code's `R_B - R_S` wherever `R_S > 0`). [`quantile_margins`]
//! re-margins any design at a worst-point quantile without re-optimising it.
//!
//! **Predictions** ([`predict_design`]), exact for the simulator's channel, per slot n:
//! `rate_n = E[(C_M - r_E)_+ ; S may send]`, `tx_n = P(S transmits)`, `eh_n = P(eta C < Psi_H)`
//! (D's two fading laws, [`SlotLaws::feedback`]), and the secrecy outage at `r_E` for the worst
//! point of the disc (`p_worst_n`, an upper bound at every point) and for E uniform in the disc
//! (`p_n`, `plan::reliable::uniform_disc_outage`). E's channel does not depend on D's, so
//! for the plan
//!
//! ```text
//! delivered ASR   = (1/N) sum_n rate_n (1 - p_n)
//! EH outage       = (1/N) sum_n eh_n
//! secrecy outage  = sum_n tx_n p_n / sum_n tx_n       (share of transmitting slots; worst: p_worst_n)
//! ```
//!
//! the limits of the simulator's pooled shares (over all runs' transmitting slots).

use crate::channel::outage::feedback::{FeedbackLaw, FeedbackSlot};
use crate::channel::outage::{OutageModel, SlotLaws};
use crate::design::Design;
use crate::link::{EhOutagePolicy, LinkModel, Scheme, SlotDesign};
use crate::plan_file::SchemePlan;
use crate::plan_file::{FeedbackPrediction, FeedbackSlotPrediction};
use rayon::prelude::*;

/// The nominal margins of `design`: the mean channel's worst-case bound `I_E_max` per slot.
pub fn nominal_margins(link: &LinkModel, scheme: Scheme, design: &Design) -> Vec<f64> {
    design
        .slot_iter()
        .map(|s| link.worst_case_eve_rate(scheme, &s))
        .collect()
}

/// Margins at the worst point of the disc: per slot the exact `1 - eps` quantile of `C_E`
/// bound ([`crate::channel::outage::WorstEve::rate_quantile`]), so that the secrecy outage is
/// at most `eps` wherever E is in the disc. The design is not changed.
pub fn quantile_margins(
    model: &OutageModel,
    scheme: Scheme,
    design: &Design,
    eps: f64,
) -> Vec<f64> {
    (0..design.slots())
        .into_par_iter()
        .map(|n| {
            let s = design.slot(n);
            model
                .worst_eve(s.q_s, s.q_j)
                .rate_quantile(scheme, s.p_s, s.p_j, eps)
        })
        .collect()
}

/// The margins a plan flies with under feedback (module docs, "Margins").
pub fn plan_margins(model: &OutageModel, plan: &SchemePlan) -> Vec<f64> {
    if !plan.eve_margin_bps_hz.is_empty() {
        return plan.eve_margin_bps_hz.clone();
    }
    let planned = plan.reliability.as_ref().and_then(|r| {
        let t = &r.targets;
        t.secrecy_outage_max
            .map(|eps| eps * (1.0 - t.outage_margin))
    });
    let Some(eps) = planned else {
        return nominal_margins(&model.link, plan.scheme, &plan.design);
    };
    // Where the code transmits, its threshold is its redundancy `R_B - R_S` (a fixed-rate
    // outage plan's threshold may sit below the target's quantile: targets are ceilings); the
    // quantile is computed only where it does not.
    let codes = plan.codes();
    (0..plan.design.slots())
        .into_par_iter()
        .map(|n| {
            if codes[n].transmits() {
                return codes[n].redundancy_bps_hz();
            }
            let s = plan.design.slot(n);
            model
                .worst_eve(s.q_s, s.q_j)
                .rate_quantile(plan.scheme, s.p_s, s.p_j, eps)
        })
        .collect()
}

/// One slot's predictions (module docs).
pub fn predict_slot(
    model: &OutageModel,
    scheme: Scheme,
    s: &SlotDesign,
    margin: f64,
    policy: EhOutagePolicy,
) -> FeedbackSlotPrediction {
    let law = slot_law(model, scheme, s, margin, policy);
    complete_prediction(model, scheme, s, margin, law)
}

/// The laws of D's fading in one slot at margin `margin` ([`SlotLaws::feedback`]).
pub(crate) fn slot_law(
    model: &OutageModel,
    scheme: Scheme,
    s: &SlotDesign,
    margin: f64,
    policy: EhOutagePolicy,
) -> FeedbackLaw {
    let laws: SlotLaws = model.slot_laws(s.q_s, s.q_j);
    laws.feedback(&FeedbackSlot {
        scheme,
        p_s: s.p_s,
        p_j: s.p_j,
        margin_bps_hz: margin,
        policy,
    })
}

/// One slot's predictions from its law at `margin`: the secrecy outages (worst point and
/// uniform in the disc) and the delivered rate.
pub(crate) fn complete_prediction(
    model: &OutageModel,
    scheme: Scheme,
    s: &SlotDesign,
    margin: f64,
    law: FeedbackLaw,
) -> FeedbackSlotPrediction {
    let FeedbackLaw {
        expected_rate_bps_hz,
        transmit_probability,
        eh_outage,
    } = law;
    let (worst, uniform) = if transmit_probability > 0.0 {
        let worst = model.worst_eve(s.q_s, s.q_j);
        (
            worst.outage(scheme, s.p_s, s.p_j, margin).probability,
            crate::plan::reliable::uniform_disc_outage(model, scheme, s, margin),
        )
    } else {
        (0.0, 0.0)
    };
    FeedbackSlotPrediction {
        eve_margin_bps_hz: margin,
        expected_rate_bps_hz,
        transmit_probability,
        eh_outage,
        secrecy_outage_worst: worst,
        secrecy_outage: uniform,
        delivered_bps_hz: expected_rate_bps_hz * (1.0 - uniform),
    }
}

/// The predictions of `design` flown with the margins `margins` and `policy`.
pub fn predict_design(
    model: &OutageModel,
    scheme: Scheme,
    design: &Design,
    margins: &[f64],
    policy: EhOutagePolicy,
) -> FeedbackPrediction {
    assert_eq!(margins.len(), design.slots(), "one margin per slot");
    let slots: Vec<FeedbackSlotPrediction> = (0..design.slots())
        .into_par_iter()
        .map(|n| predict_slot(model, scheme, &design.slot(n), margins[n], policy))
        .collect();
    summarise(policy, slots)
}

/// The plan's predictions from its slots' (module docs).
pub fn summarise(policy: EhOutagePolicy, slots: Vec<FeedbackSlotPrediction>) -> FeedbackPrediction {
    let n = slots.len().max(1) as f64;
    let tx: f64 = slots.iter().map(|s| s.transmit_probability).sum();
    let share = |p: fn(&FeedbackSlotPrediction) -> f64| {
        if tx > 0.0 {
            slots
                .iter()
                .map(|s| s.transmit_probability * p(s))
                .sum::<f64>()
                / tx
        } else {
            0.0
        }
    };
    FeedbackPrediction {
        policy,
        delivered_asr_bps_hz: slots.iter().map(|s| s.delivered_bps_hz).sum::<f64>() / n,
        eh_outage: slots.iter().map(|s| s.eh_outage).sum::<f64>() / n,
        secrecy_outage: share(|s| s.secrecy_outage),
        secrecy_outage_worst: share(|s| s.secrecy_outage_worst),
        connection_outage: 0.0,
        transmitting_slots: tx,
        slots,
    }
}
