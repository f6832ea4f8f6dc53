//! The plan file format (docs/plan-format.md): what a planner returns for one scheme
//! ([`SchemePlan`]: the design, its true ASR and smooth objective, the per-slot codes, the
//! iteration history and the audit), the file `uavsim plan` writes ([`PlanFile`]: the resolved
//! mission and one plan per scheme, read back with every check `fly` and `record` rely on), the
//! typed history (`history`) and the outage predictions of a plan with targets
//! ([`Reliability`]).
//!
//! The planners (`plan`) write these types; the simulator, recorders, sweeps and figures read
//! them. Nothing here plans.

mod file;
pub(crate) mod history;

pub use file::PlanFile;
pub use history::{Block, ConicStatus, HistoryEntry, PlanStatus, StepStatus};

use crate::audit::{audit, Audit};
use crate::design::Design;
use crate::link::{EhOutagePolicy, LinkModel, RateModel, Scheme, WiretapCode};
use crate::mission::{Method, Mission, OutageTargets};
use serde::{Deserialize, Serialize};

/// The plan file's format name and version; readers refuse other values.
pub(crate) const PLAN_FORMAT: &str = "uavsim-plan";
pub(crate) const PLAN_FORMAT_VERSION: u32 = 1;
/// `uavsim fly` refuses a plan whose re-audited design breaks C1-C15 by more than this.
pub const FLY_AUDIT_TOLERANCE: f64 = 1e-6;

/// How a planner's run went, besides the design it returns.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerRun {
    pub status: PlanStatus,
    pub history: Vec<HistoryEntry>,
    pub iterations: usize,
    pub plan_seconds: f64,
}

/// A planner's result for one scheme.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SchemePlan {
    pub scheme: Scheme,
    pub method: Method,
    pub status: PlanStatus,
    /// True ASR `(1/N) sum [I_M - I_E_max]_+` of the design (bits/s/Hz).
    pub asr_bps_hz: f64,
    /// The paper's smooth objective `(1/N) sum (I_M - I_E_max)`.
    pub smooth_objective_bps_hz: f64,
    pub iterations: usize,
    pub history: Vec<HistoryEntry>,
    pub audit: Audit,
    /// Wall-clock planning time (s).
    pub plan_seconds: f64,
    #[serde(flatten)]
    pub design: Design,
    /// Planned instantaneous secrecy rate `[I_M - I_E_max]_+` per slot (mean channel).
    pub isr_bps_hz: Vec<f64>,
    /// The fixed-rate wiretap code per slot: codeword rate `R_B` (bits/s/Hz). A nominal plan
    /// has `R_B = I_M` of the mean channel (docs/model.md, section 9).
    #[serde(default)]
    pub codeword_rate_bps_hz: Vec<f64>,
    /// The code's secrecy rate `R_S` per slot (bits/s/Hz); the source transmits where it is
    /// > 0. A nominal plan has `R_S = [I_M - I_E_max]_+`.
    #[serde(default)]
    pub secrecy_rate_bps_hz: Vec<f64>,
    /// Planned harvested power per slot (mW).
    pub harvested_mw: Vec<f64>,
    /// With outage targets: the targets and the exact predicted outages and delivered ASR of
    /// the plan's codes (docs/outage.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reliability: Option<Reliability>,
    /// The eavesdropper margin `r_E` per slot (bits/s/Hz) that the source keeps when flown with
    /// channel feedback (`--rates feedback`); absent: derived from the plan
    /// (`plan::feedback::plan_margins`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub eve_margin_bps_hz: Vec<f64>,
    /// Planned for `simulation.rates = "feedback"`: the exact predictions of the plan flown
    /// with feedback (docs/feedback.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feedback: Option<FeedbackPrediction>,
}

impl SchemePlan {
    /// The plan's wiretap code, one per slot.
    pub fn codes(&self) -> Vec<WiretapCode> {
        self.codeword_rate_bps_hz
            .iter()
            .zip(&self.secrecy_rate_bps_hz)
            .map(|(&b, &s)| WiretapCode {
                codeword_bps_hz: b,
                secrecy_bps_hz: s,
            })
            .collect()
    }

    /// Assemble a plan from a final design: computes ASR, smooth objective, per-slot series and
    /// the audit with the link model.
    pub fn from_design(
        mission: &Mission,
        link: &LinkModel,
        scheme: Scheme,
        method: Method,
        design: Design,
        run: PlannerRun,
    ) -> SchemePlan {
        let rates = design.slot_rates(link, scheme);
        SchemePlan {
            scheme,
            method,
            status: run.status,
            asr_bps_hz: design.asr(link, scheme),
            smooth_objective_bps_hz: design.smooth_objective(link, scheme),
            iterations: run.iterations,
            history: run.history,
            audit: audit(mission, scheme, &design),
            plan_seconds: run.plan_seconds,
            isr_bps_hz: rates.iter().map(|r| r.secrecy_bps_hz).collect(),
            codeword_rate_bps_hz: rates.iter().map(|r| r.main_bps_hz).collect(),
            secrecy_rate_bps_hz: rates.iter().map(|r| r.secrecy_bps_hz).collect(),
            reliability: None,
            eve_margin_bps_hz: Vec::new(),
            feedback: None,
            harvested_mw: rates.iter().map(|r| r.harvested_mw).collect(),
            design,
        }
    }
}

/// What a plan with outage targets predicts (the plan file's `reliability`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reliability {
    /// The targets (absent ones absent) and the margin.
    pub targets: OutageTargets,
    /// Predicted share of transmitting slots that D cannot decode.
    pub connection_outage: f64,
    /// Predicted share of transmitting slots whose secret leaks to the worst eavesdropper of
    /// the disc (the value `secrecy_outage_max` binds).
    pub secrecy_outage_worst: f64,
    /// The same for an eavesdropper uniform in the disc, as the simulator draws it.
    pub secrecy_outage: f64,
    /// Predicted share of all slots that harvest less than Psi_H.
    pub eh_outage: f64,
    /// Predicted securely delivered ASR `(1/N) sum R_S (1 - p_conn)(1 - p_secrecy)`
    /// (bits/s/Hz), the eavesdropper uniform in the disc.
    pub delivered_asr_bps_hz: f64,
    /// Slots in which the source transmits (`R_S > 0`).
    pub transmitting_slots: usize,
    /// Each slot's EH outage level `e_n` the plan was made for.
    pub(crate) eh_levels: Vec<f64>,
    /// Which candidate delivers more and is the plan: `outage-planned` (D1) or `nominal` (D0
    /// with exact codes and zeta at the EH levels).
    pub candidate: String,
    /// The back-off baseline: the nominal plan (routes, powers, zeta unchanged) with its codes
    /// at the same quantiles; its predicted delivered ASR (bits/s/Hz) and EH outage (it keeps
    /// the mean-channel zeta, so it does not try to meet the EH target).
    pub backoff_delivered_asr_bps_hz: f64,
    pub backoff_eh_outage: f64,
    /// The rates the predictions are for: `fixed` (the plan's codes; absent in the file) or a
    /// feedback mode (the feedback planner's, docs/feedback.md).
    #[serde(default = "fixed_rates", skip_serializing_if = "is_fixed_rates")]
    pub rates: RateModel,
}

fn fixed_rates() -> RateModel {
    RateModel::Fixed
}

fn is_fixed_rates(r: &RateModel) -> bool {
    *r == RateModel::Fixed
}

/// The exact predictions of one slot flown with feedback.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FeedbackSlotPrediction {
    /// The eavesdropper margin r_E (bits/s/Hz).
    pub eve_margin_bps_hz: f64,
    /// `E[(C_M - r_E)_+ ; S may send]` (bits/s/Hz).
    pub expected_rate_bps_hz: f64,
    /// Probability that the source transmits (`R_S > 0`).
    pub transmit_probability: f64,
    /// `P(eta C < Psi_H)`.
    pub eh_outage: f64,
    /// `P(C_E > r_E)` bounded over the disc (its worst point).
    pub secrecy_outage_worst: f64,
    /// `P(C_E > r_E)` for E uniform in the disc.
    pub secrecy_outage: f64,
    /// The securely delivered rate `expected_rate (1 - secrecy_outage)` (bits/s/Hz).
    pub delivered_bps_hz: f64,
}

/// The exact predictions of a flight with feedback (the plan file's `feedback`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FeedbackPrediction {
    /// What D does in an EH outage.
    pub policy: EhOutagePolicy,
    /// Securely delivered ASR `(1/N) sum rate_n (1 - p_n)` (bits/s/Hz), E uniform in the disc.
    pub delivered_asr_bps_hz: f64,
    /// Share of all slots with `eta C < Psi_H`.
    pub eh_outage: f64,
    /// Share of transmitting slots whose secret leaks, E uniform in the disc.
    pub secrecy_outage: f64,
    /// The same at the worst point of the disc (an upper bound).
    pub secrecy_outage_worst: f64,
    /// Always 0: the source sends at the rate D measured.
    pub connection_outage: f64,
    /// Expected number of transmitting slots, `sum_n tx_n`.
    pub transmitting_slots: f64,
    pub slots: Vec<FeedbackSlotPrediction>,
}
