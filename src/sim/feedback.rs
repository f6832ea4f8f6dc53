//! Flying a plan with channel feedback from D (docs/model.md, "Channel feedback from D";
//! docs/feedback.md): the per-slot rule, the eavesdropper margins a plan flies with, and the
//! exact predictions of a flight.
//!
//! **Per slot** ([`evaluate_slot`]), with the realised gains: D sets
//! `zeta = 1 - Psi_H / (eta C)` from its received power `C = P_S h_SD + P_J h_JD + N0`
//! ([`crate::link::LinkModel::feedback_split`]); where `eta C < Psi_H` the slot is an EH outage
//! and, by default, D harvests all and S sends nothing ([`EhOutagePolicy::HarvestFirst`]; or D
//! decodes with zeta = 1, [`EhOutagePolicy::Decode`]). S sends at `R_B = C_M` (the realised
//! main rate under that zeta), with secrecy rate `R_S = [R_B - r_E]_+`, and transmits only when
//! `R_S > 0`. A transmitting slot is a secrecy outage when the realised `C_E > r_E`, and
//! delivers `R_S` otherwise. D always decodes what S sends: no connection outage.
//!
//! **Margins and predictions** live with the plan ([`crate::plan::feedback`]): a flight of a
//! plan keeps its margins ([`crate::plan::feedback::plan_margins`]), and [`predict`] gives the
//! exact predictions of a flight at the margins it flies with.

use crate::channel::outage::OutageModel;
use crate::link::{EhOutagePolicy, LinkModel, Scheme, SlotDesign};
use crate::plan::feedback::{predict_slot, quantile_margins, summarise};
use crate::plan_file::SchemePlan;
use crate::plan_file::{FeedbackPrediction, FeedbackSlotPrediction};
use crate::sim::flight::{Flight, FlownSlot, RealisedGains};
use rayon::prelude::*;

/// One slot's realised record with feedback, margin `margin` (bits/s/Hz) and EH-outage
/// policy `policy` (module docs).
pub fn evaluate_slot(
    link: &LinkModel,
    scheme: Scheme,
    slot: usize,
    s: &SlotDesign,
    gains: &RealisedGains,
    margin: f64,
    policy: EhOutagePolicy,
) -> FlownSlot {
    let (h_sd, h_jd) = (gains.source_destination, gains.jammer_destination);
    let split = link.feedback_split(scheme, s.p_s, s.p_j, h_sd, h_jd, policy);
    let strongest = gains.strongest_eve(link, scheme, s);
    let eve = strongest.rate_bps_hz;
    let harvested = link.harvested_from_gains(scheme, s.p_s, s.p_j, split.zeta, h_sd, h_jd);
    let sent = if split.may_send {
        (split.main_bps_hz - margin).max(0.0)
    } else {
        0.0
    };
    let transmitting = sent > 0.0;
    let leak = transmitting && eve > margin;
    FlownSlot {
        slot,
        main_bps_hz: split.main_bps_hz,
        eve_bps_hz: eve,
        secrecy_bps_hz: if leak { 0.0 } else { sent },
        harvested_mw: harvested,
        los: strongest.los,
        transmitting,
        connection_outage: false,
        secrecy_outage: leak,
        zeta: split.zeta,
        codeword_rate_bps_hz: split.main_bps_hz,
        secrecy_rate_bps_hz: sent,
        eve_index: strongest.index,
    }
}

/// The predictions `plan` carries (its `feedback` block, written by the planner or by
/// [`attach_predictions`]) when they are those of `flight`: a flight with feedback on the
/// stochastic channel, with the same EH-outage policy and, slot by slot, the same margins.
/// `None` otherwise ([`predict`] computes them).
pub fn stored_prediction(flight: &Flight, plan: &SchemePlan) -> Option<FeedbackPrediction> {
    let policy = flight.rates.eh_outage_policy()?;
    let stored = plan.feedback.as_ref()?;
    let margins = flight.eve_margins();
    let same = flight.channel.mode == crate::channel::ChannelMode::Stochastic
        && plan.scheme == flight.scheme
        && stored.policy == policy
        && stored.slots.len() == margins.len()
        && stored
            .slots
            .iter()
            .zip(&margins)
            .all(|(s, m)| s.eve_margin_bps_hz.to_bits() == m.to_bits());
    same.then(|| stored.clone())
}

/// The predictions of a flight with feedback; `None` for another rate model.
pub fn predict(model: &OutageModel, flight: &Flight) -> Option<FeedbackPrediction> {
    let policy = flight.rates.eh_outage_policy()?;
    let margins = flight.eve_margins();
    let slots: Vec<FeedbackSlotPrediction> = (0..flight.slots())
        .into_par_iter()
        .map(|n| {
            predict_slot(
                model,
                flight.scheme,
                &flight.slot_design(n),
                margins[n],
                policy,
            )
        })
        .collect();
    Some(summarise(policy, slots))
}

/// `fly --eve-margin-quantile EPS`: set every plan's margins to the worst-point quantile of
/// secrecy outage `eps` ([`quantile_margins`]) on the channel of `options`, routes, powers and
/// codes unchanged. Bad input: `eps` outside (0, 1), or rates without feedback.
pub fn remargin_at_quantile(
    mission: &crate::mission::Mission,
    plans: &mut [SchemePlan],
    options: crate::sim::montecarlo::MonteCarloOptions,
    eps: f64,
) -> Result<(), crate::error::InputError> {
    let flag = |rule: &str| {
        crate::error::InputError::new(
            "command line",
            "--eve-margin-quantile",
            eps.to_string(),
            rule,
        )
    };
    if !(eps > 0.0 && eps < 1.0) {
        return Err(flag("must be a probability strictly between 0 and 1"));
    }
    if !options.rates.is_feedback() {
        return Err(flag(&format!(
            "applies only with --rates feedback or feedback-decode (the rates are {})",
            options.rates
        )));
    }
    let model = OutageModel::new(mission, &mission.link_model(), options.mode);
    for p in plans.iter_mut() {
        p.eve_margin_bps_hz = quantile_margins(&model, p.scheme, &p.design, eps);
    }
    Ok(())
}

/// For a mission flown with feedback (`simulation.rates = "feedback"`): store in each plan
/// the exact predictions of its flight (`feedback`), at the margins it flies with
/// ([`crate::plan::feedback::plan_margins`]) on the mission's stochastic channel. Other missions: nothing changes.
pub fn attach_predictions(mission: &crate::mission::Mission, plans: &mut [SchemePlan]) {
    let Some(policy) = mission.simulation.rates.eh_outage_policy() else {
        return;
    };
    let model = OutageModel::new(
        mission,
        &mission.link_model(),
        crate::channel::ChannelMode::Stochastic,
    );
    for p in plans.iter_mut() {
        // The feedback planner's plans carry theirs.
        if p.feedback.as_ref().is_some_and(|f| f.policy == policy) {
            continue;
        }
        let margins = crate::plan::feedback::plan_margins(&model, p);
        p.feedback = Some(crate::plan::feedback::predict_design(
            &model, p.scheme, &p.design, &margins, policy,
        ));
    }
}
