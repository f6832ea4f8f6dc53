//! The link model (docs/model.md section 4): the one place where rates, the worst-case
//! eavesdropper bound, secrecy rates and harvested power are computed. The planner, the
//! simulator, the recorders and the figures all call these functions.
//!
//! With `d2_XY = ||q_X - w_Y||^2 + H^2` and the mean gain `h_XY = beta_bar d2_XY^(-alpha/2)`:
//! - main link: `I_M = log2(1 + zeta P_S h_SD / (zeta P_J h_JD + N0))` for GJT, and
//!   `log2(1 + zeta P_S h_SD / N0)` for FUJ (jamming cancelled) and WoJ (`P_J = 0`);
//! - worst-case bound on the eavesdropper inside the disc (R_E around w_E_hat): nearest to S,
//!   farthest from J, `r_S = max(||q_S - w_E_hat|| - R_E, 0)`, `r_J = ||q_J - w_E_hat|| + R_E`,
//!   `I_E_max = log2(1 + P_S h(r_S) / (P_J h(r_J) + N0))`; with several eavesdroppers
//!   ([`EveDiscs`], non-colluding) the largest of the discs' bounds (docs/model.md section 12);
//! - secrecy rate `I_M - I_E_max` (smooth) and `[I_M - I_E_max]_+` (true); ASR is the mean over
//!   slots of the true one;
//! - harvested power `E_H = Phi((1 - zeta) C)` with `C = P_S h_SD + P_J h_JD + N0`, needed
//!   `>= Psi_H`: `Phi(P) = eta P` for the linear harvester, the logistic of [`Harvester`]
//!   otherwise. The EH constraint is `(1 - zeta) C >= Phi^-1(Psi_H)` either way.
//!
//! Rates are in bits/s/Hz. The `*_from_gains` forms take realised power gains, so the
//! simulator computes its realised rates with the same formulas.

mod harvester;

pub use harvester::{Harvester, Logistic, MAX_LOGISTIC_STEEPNESS_TIMES_MIDPOINT};

use crate::geom::Vec2;
use crate::named::display_by_name;
use clap::ValueEnum;
use serde::{Deserialize, Serialize};

/// The three transmission schemes, named as in the paper ("FUJ", "GJT", "WoJ").
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, ValueEnum,
)]
pub enum Scheme {
    /// Jamming known a priori at D and cancelled there.
    #[serde(rename = "FUJ")]
    #[value(name = "FUJ")]
    Fuj,
    /// Jamming unknown at D: it interferes with the main link.
    #[serde(rename = "GJT")]
    #[value(name = "GJT")]
    Gjt,
    /// No jammer (`P_J = 0`).
    #[serde(rename = "WoJ")]
    #[value(name = "WoJ")]
    Woj,
}

display_by_name!(Scheme, RateModel);

impl Scheme {
    /// FUJ, GJT and WoJ, in this order.
    pub fn all() -> &'static [Scheme] {
        Scheme::value_variants()
    }

    /// Whether the jammer takes part (transmits) in this scheme.
    pub fn has_jammer(self) -> bool {
        !matches!(self, Scheme::Woj)
    }

    /// Whether the jamming interferes at the destination.
    pub(crate) fn jamming_hits_destination(self) -> bool {
        matches!(self, Scheme::Gjt)
    }
}

/// The decision variables of one slot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlotDesign {
    /// Source power P_S (mW).
    pub p_s: f64,
    /// Jammer power P_J (mW); 0 in WoJ.
    pub p_j: f64,
    /// Power-splitting ratio zeta (fraction to the decoder).
    pub zeta: f64,
    pub q_s: Vec2,
    pub q_j: Vec2,
}

/// Everything the link model reports about one slot under the mean channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SlotRates {
    /// Main-link rate I_M (bits/s/Hz).
    pub main_bps_hz: f64,
    /// Worst-case bound on the eavesdropper's rate I_E_max (bits/s/Hz).
    pub(crate) eve_bound_bps_hz: f64,
    /// Smooth secrecy rate I_M - I_E_max (may be negative).
    pub(crate) smooth_secrecy_bps_hz: f64,
    /// Instantaneous secrecy rate [I_M - I_E_max]_+.
    pub secrecy_bps_hz: f64,
    /// Harvested power E_H (mW).
    pub harvested_mw: f64,
}

/// How the source sets its rates in flight (docs/model.md, section 9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "kebab-case")]
#[value(rename_all = "kebab-case")]
pub enum RateModel {
    /// The plan's fixed-rate wiretap code: connection and secrecy outages as a real link has.
    Fixed,
    /// The genie reference: rates adapted to the realised channels, `[C_M - C_E]_+`.
    Adaptive,
    /// Channel feedback from D (docs/model.md, "Channel feedback from D"): D sets its power
    /// split EH-tight for its realised received power and S sends at the realised main rate
    /// with the plan's eavesdropper margin; in an EH outage D harvests all and S sends nothing.
    Feedback,
    /// [`RateModel::Feedback`], but in an EH outage D decodes with zeta = 1 (and harvests
    /// nothing), and S sends whenever that rate beats the margin.
    FeedbackDecode,
}

impl RateModel {
    /// With channel feedback from D, what D does in an EH outage; `None` for the modes
    /// without feedback.
    pub fn eh_outage_policy(self) -> Option<EhOutagePolicy> {
        match self {
            RateModel::Fixed | RateModel::Adaptive => None,
            RateModel::Feedback => Some(EhOutagePolicy::HarvestFirst),
            RateModel::FeedbackDecode => Some(EhOutagePolicy::Decode),
        }
    }

    /// Whether D feeds its channel back (the two feedback modes).
    pub fn is_feedback(self) -> bool {
        self.eh_outage_policy().is_some()
    }
}

/// With channel feedback, what D does in a slot whose realised received power cannot feed
/// the harvester (`eta C < Psi_H`, an EH outage).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EhOutagePolicy {
    /// D harvests all (zeta = 0) and S sends nothing (the default).
    HarvestFirst,
    /// D decodes all (zeta = 1, nothing harvested) and S sends at that rate.
    Decode,
}

/// One slot under channel feedback from D ([`LinkModel::feedback_split`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeedbackSplit {
    /// The power split D sets from its realised received power.
    pub zeta: f64,
    /// The realised main rate `C_M` under that split: the codeword rate S sends at
    /// (bits/s/Hz).
    pub main_bps_hz: f64,
    /// Whether the received power feeds the harvester, `eta C >= Psi_H`.
    pub eh_kept: bool,
    /// Whether S may send: EH kept, or D decodes in an EH outage ([`EhOutagePolicy::Decode`]).
    pub may_send: bool,
}

/// The fixed-rate wiretap code of one slot (docs/model.md, section 9): codeword rate `R_B` and
/// secrecy rate `R_S <= R_B` (bits/s/Hz), chosen by the plan before the slot is flown; the
/// source sends confidential data where `R_S > 0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WiretapCode {
    pub codeword_bps_hz: f64,
    pub secrecy_bps_hz: f64,
}

impl WiretapCode {
    /// Whether the source sends confidential data with this code.
    pub fn transmits(&self) -> bool {
        self.secrecy_bps_hz > 0.0
    }

    /// The eavesdropper rate the code's redundancy absorbs, `R_B - R_S`: a realised
    /// eavesdropper rate above it is a secrecy outage.
    pub fn redundancy_bps_hz(&self) -> f64 {
        self.codeword_bps_hz - self.secrecy_bps_hz
    }
}

/// The gains one slot is planned with: the mean gains of its positions
/// ([`LinkModel::slot_gains`]), or, with outage targets, each link's gain at the quantile its
/// target allows (`plan::context`). The main link and the harvester see the same S-D and J-D
/// links but may be planned at different quantiles, hence their own fields.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlotGains {
    /// Source to D, for the main link.
    pub h_sd: f64,
    /// Jammer to D, for the main link (GJT's interference).
    pub h_jd: f64,
    /// Per disc, the source's and the jammer's gains to its worst-case point (nearest to S,
    /// farthest from J).
    pub(crate) eve: EveGains,
    /// Source to D, for the harvester.
    pub(crate) harvest_sd: f64,
    /// Jammer to D, for the harvester.
    pub(crate) harvest_jd: f64,
}

impl SlotGains {
    /// Every disc's `(h_SE, h_JE)` at its worst-case point.
    pub(crate) fn eve_pairs(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.eve.pairs()
    }

    /// Disc `k`'s `(h_SE, h_JE)`.
    pub(crate) fn eve_pair(&self, k: usize) -> (f64, f64) {
        (self.eve.source[k], self.eve.jammer[k])
    }
}

/// The eavesdroppers' gains of one slot, one `(h_SE, h_JE)` pair per disc, inline.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct EveGains {
    source: [f64; MAX_EAVESDROPPERS],
    jammer: [f64; MAX_EAVESDROPPERS],
    len: usize,
}

impl EveGains {
    /// Append one disc's pair.
    pub(crate) fn push(&mut self, h_se: f64, h_je: f64) {
        self.source[self.len] = h_se;
        self.jammer[self.len] = h_je;
        self.len += 1;
    }

    /// The pairs, in the discs' order.
    pub(crate) fn pairs(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.source[..self.len]
            .iter()
            .copied()
            .zip(self.jammer[..self.len].iter().copied())
    }
}

/// The constants of the link model, taken from a mission.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkModel {
    pub altitude: f64,
    pub path_loss_exponent: f64,
    /// Mean channel gain at unit distance beta_bar.
    pub beta_bar: f64,
    /// Noise power N0 (mW).
    pub noise_mw: f64,
    /// The harvester `Phi` (linear `eta P`, or logistic).
    pub harvester: Harvester,
    /// Harvesting threshold Psi_H (mW).
    pub eh_threshold_mw: f64,
    pub destination: Vec2,
    /// The eavesdroppers' uncertainty discs (one or more; non-colluding).
    pub eves: EveDiscs,
}

/// A disc whose worst-case eavesdropper rate in a slot is within this of the slot's largest
/// contends for it ([`LinkModel::contending_discs`], bits/s/Hz): a planner's step, which
/// moves the rates by less than this, can make it the largest. A disc farther below (one far
/// from every route) leaves the planners' programs as they are without it.
pub const CONTENDING_RATE_WINDOW_BPS_HZ: f64 = 2.0;

/// The most eavesdroppers a mission may have: the link model keeps their discs inline, so it
/// stays a small `Copy` value that every hot loop passes around.
pub const MAX_EAVESDROPPERS: usize = 8;

/// One eavesdropper's uncertainty disc: it is somewhere within `radius` (R_E) of `estimate`
/// (w_E_hat), on the ground.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EveDisc {
    pub estimate: Vec2,
    pub radius: f64,
}

impl EveDisc {
    /// The worst-case horizontal distances inside this disc:
    /// `(r_S, r_J) = (max(||q_S - w_E_hat|| - R_E, 0), ||q_J - w_E_hat|| + R_E)`.
    pub fn worst_case_distances(&self, q_s: Vec2, q_j: Vec2) -> (f64, f64) {
        self.worst_case_distances_from((q_s - self.estimate).norm(), (q_j - self.estimate).norm())
    }

    /// [`EveDisc::worst_case_distances`] from the UAVs' horizontal distances to the disc's
    /// centre: `(max(s - R_E, 0), j + R_E)`, non-decreasing in each.
    pub(crate) fn worst_case_distances_from(
        &self,
        source_to_centre: f64,
        jammer_to_centre: f64,
    ) -> (f64, f64) {
        let r_s = (source_to_centre - self.radius).max(0.0);
        let r_j = jammer_to_centre + self.radius;
        (r_s, r_j)
    }

    /// The farthest horizontal distance from `q` to a point of the disc.
    pub fn farthest_from(&self, q: Vec2) -> f64 {
        (q - self.estimate).norm() + self.radius
    }
}

/// The eavesdroppers' discs, one to [`MAX_EAVESDROPPERS`], in the mission's order; a slice
/// of [`EveDisc`] (`Deref`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EveDiscs {
    discs: [EveDisc; MAX_EAVESDROPPERS],
    len: usize,
}

impl EveDiscs {
    /// The discs `discs`: at least one and at most [`MAX_EAVESDROPPERS`] (the mission reader
    /// refuses other counts).
    pub fn new(discs: &[EveDisc]) -> EveDiscs {
        assert!(
            (1..=MAX_EAVESDROPPERS).contains(&discs.len()),
            "1 to {MAX_EAVESDROPPERS} eavesdroppers, not {}",
            discs.len()
        );
        let mut all = [EveDisc::default(); MAX_EAVESDROPPERS];
        all[..discs.len()].copy_from_slice(discs);
        EveDiscs {
            discs: all,
            len: discs.len(),
        }
    }
}

impl std::ops::Deref for EveDiscs {
    type Target = [EveDisc];
    fn deref(&self) -> &[EveDisc] {
        &self.discs[..self.len]
    }
}

/// Harvested power (mW) by which a design may miss Psi_H through rounding alone.
pub(crate) const EH_ROUNDING_MW: f64 = 1e-15;

/// `log2(1 + x)`, accurate for small x.
pub(crate) fn log2_1p(x: f64) -> f64 {
    x.ln_1p() / std::f64::consts::LN_2
}

/// `2^r - 1`, the inverse of [`log2_1p`], accurate for small r.
pub(crate) fn exp2_m1(r: f64) -> f64 {
    (r * std::f64::consts::LN_2).exp_m1()
}

/// A threshold on one gain that is affine in another, `base + slope * h_other`: the inverse of
/// a rate formula in one of its gains (see [`LinkModel::main_outage_threshold`]). `base` is
/// infinite when the rate can never reach the level (no signal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainThreshold {
    pub base: f64,
    pub slope: f64,
}

/// How far (relative) a gain must clear a [`GainThreshold`] for [`GainThreshold::side`] to
/// decide: many times the threshold's own rounding, so a decision made on it is the one the
/// rate comparison makes.
pub const THRESHOLD_CLEARANCE: f64 = 1e-12;

/// `Some(true)` where `value` is below `level` by more than [`THRESHOLD_CLEARANCE`]
/// (relative), `Some(false)` where above it by more, `None` in between: the rule by which the
/// simulator's fast path decides on a threshold, or leaves the decision to the rate itself.
#[inline]
pub fn below_with_clearance(value: f64, level: f64) -> Option<bool> {
    if value < level * (1.0 - THRESHOLD_CLEARANCE) {
        Some(true)
    } else if value > level * (1.0 + THRESHOLD_CLEARANCE) {
        Some(false)
    } else {
        None
    }
}

impl GainThreshold {
    /// `Some(true)` where `gain` is clearly below `base + slope * other` (the rate falls short
    /// of the level), `Some(false)` where clearly above, `None` within
    /// [`THRESHOLD_CLEARANCE`] of it, where only the rate itself can tell (a deterministic
    /// channel puts gains exactly on a level planned for them).
    #[inline]
    pub fn side(&self, gain: f64, other: f64) -> Option<bool> {
        below_with_clearance(gain, self.level(other))
    }

    /// `base + slope * other`; `base` alone where the slope is 0 (an infinite `base` with a
    /// zero slope stays infinite, never NaN).
    #[inline]
    fn level(&self, other: f64) -> f64 {
        if self.slope == 0.0 {
            self.base
        } else {
            self.base + self.slope * other
        }
    }
}

/// The received-signal condition of an EH outage (see [`LinkModel::harvest_outage_threshold`]):
/// `E_H < Psi` iff `source_mw h_SD + jammer_mw h_JD < needed_mw`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReceivedThreshold {
    /// Weight of h_SD (P_S, mW).
    pub source_mw: f64,
    /// Weight of h_JD (P_J where the jammer transmits, else 0; mW).
    pub jammer_mw: f64,
    /// The received signal power needed (mW); infinite when nothing reaches the harvester.
    pub needed_mw: f64,
}

impl LinkModel {
    /// Squared 3-D distance from a UAV at horizontal position `q` to a ground point at
    /// horizontal distance `r`: `r^2 + H^2`.
    pub fn squared_distance_at(&self, r: f64) -> f64 {
        r * r + self.altitude * self.altitude
    }

    /// Mean power gain `beta_bar d2^(-alpha/2)` for a squared distance `d2`.
    pub fn mean_gain_for_squared_distance(&self, d2: f64) -> f64 {
        self.beta_bar * d2.powf(-0.5 * self.path_loss_exponent)
    }

    /// Mean power gain `h(r) = beta_bar (r^2 + H^2)^(-alpha/2)` to a ground point at horizontal
    /// distance `r`: decreasing in `r`.
    pub(crate) fn mean_gain_at(&self, r: f64) -> f64 {
        self.mean_gain_for_squared_distance(self.squared_distance_at(r))
    }

    /// Mean power gain from a UAV at `q` to the ground point `w`.
    pub fn mean_gain(&self, q: Vec2, w: Vec2) -> f64 {
        self.mean_gain_at((q - w).norm())
    }

    /// The centre of the eavesdropper disc nearest to the ground point `w` (the first of
    /// equally near ones).
    pub fn nearest_eve_estimate(&self, w: Vec2) -> Vec2 {
        self.eves
            .iter()
            .map(|d| d.estimate)
            .fold(None, |best: Option<Vec2>, e| match best {
                Some(b) if (b - w).norm() <= (e - w).norm() => Some(b),
                _ => Some(e),
            })
            .expect("at least one eavesdropper")
    }

    /// Mean gain of the UAV-to-destination link.
    pub fn gain_to_destination(&self, q: Vec2) -> f64 {
        self.mean_gain(q, self.destination)
    }

    /// The jamming power at D's decoder (after the splitter), `zeta P_J h_JD`: only in GJT,
    /// where the jamming is unknown at D; 0 in FUJ (cancelled) and WoJ (no jammer).
    pub(crate) fn destination_jamming_mw(
        &self,
        scheme: Scheme,
        p_j: f64,
        zeta: f64,
        h_jd: f64,
    ) -> f64 {
        if scheme.jamming_hits_destination() {
            zeta * p_j * h_jd
        } else {
            0.0
        }
    }

    /// The jamming power at the eavesdropper, `P_J h_JE`: in every scheme with a jammer.
    pub(crate) fn eve_jamming_mw(&self, scheme: Scheme, p_j: f64, h_je: f64) -> f64 {
        if scheme.has_jammer() {
            p_j * h_je
        } else {
            0.0
        }
    }

    /// Main-link rate from power gains (mean or realised): GJT counts the jamming as
    /// interference, FUJ and WoJ do not.
    pub fn main_rate_from_gains(
        &self,
        scheme: Scheme,
        p_s: f64,
        p_j: f64,
        zeta: f64,
        h_sd: f64,
        h_jd: f64,
    ) -> f64 {
        log2_1p(self.main_sinr_from_gains(scheme, p_s, p_j, zeta, h_sd, h_jd))
    }

    /// The main link's SINR `zeta P_S h_SD / (zeta P_J h_JD + N0)` (GJT; `zeta P_S h_SD / N0`
    /// in FUJ and WoJ) from power gains: [`LinkModel::main_rate_from_gains`] is `log2(1 + it)`.
    #[inline]
    pub fn main_sinr_from_gains(
        &self,
        scheme: Scheme,
        p_s: f64,
        p_j: f64,
        zeta: f64,
        h_sd: f64,
        h_jd: f64,
    ) -> f64 {
        let interference = self.destination_jamming_mw(scheme, p_j, zeta, h_jd);
        zeta * p_s * h_sd / (interference + self.noise_mw)
    }

    /// The inverse of [`LinkModel::main_rate_from_gains`] in `h_sd`: `C_M < rate` iff
    /// `h_sd < base + slope * h_jd` (`slope = 0` unless the jamming hits D). With no signal
    /// (`zeta p_s = 0`) `C_M = 0`: `base` is infinite for `rate > 0`, else 0.
    pub fn main_outage_threshold(
        &self,
        scheme: Scheme,
        p_s: f64,
        p_j: f64,
        zeta: f64,
        rate: f64,
    ) -> GainThreshold {
        let t = exp2_m1(rate.max(0.0));
        let signal = zeta * p_s;
        if signal <= 0.0 {
            let base = if t > 0.0 { f64::INFINITY } else { 0.0 };
            return GainThreshold { base, slope: 0.0 };
        }
        let interference = if scheme.jamming_hits_destination() {
            zeta * p_j
        } else {
            0.0
        };
        GainThreshold {
            base: t * self.noise_mw / signal,
            slope: t * interference / signal,
        }
    }

    /// Eavesdropper rate from power gains (mean or realised); the jamming always hits E
    /// (in WoJ `p_j = 0`).
    pub fn eve_rate_from_gains(
        &self,
        scheme: Scheme,
        p_s: f64,
        p_j: f64,
        h_se: f64,
        h_je: f64,
    ) -> f64 {
        let jam = self.eve_jamming_mw(scheme, p_j, h_je);
        log2_1p(p_s * h_se / (jam + self.noise_mw))
    }

    /// The inverse of [`LinkModel::eve_rate_from_gains`] in `h_se`: `C_E > rate` iff
    /// `h_se > base + slope * h_je`. With `p_s = 0`, `C_E = 0` never exceeds `rate >= 0`:
    /// `base` is infinite.
    pub fn eve_outage_threshold(
        &self,
        scheme: Scheme,
        p_s: f64,
        p_j: f64,
        rate: f64,
    ) -> GainThreshold {
        let t = exp2_m1(rate.max(0.0));
        if p_s <= 0.0 {
            return GainThreshold {
                base: f64::INFINITY,
                slope: 0.0,
            };
        }
        let jam = if scheme.has_jammer() { p_j } else { 0.0 };
        GainThreshold {
            base: t * self.noise_mw / p_s,
            slope: t * jam / p_s,
        }
    }

    /// The inverse of [`LinkModel::harvested_from_gains`]: `E_H < harvested_mw` iff
    /// `P_S h_SD + P_J h_JD < Phi^-1(harvested_mw) / (1 - zeta) - N0` (linear:
    /// `harvested_mw / (eta (1 - zeta)) - N0`; the jammer's term only where it transmits);
    /// `needed_mw` is infinite for `zeta >= 1` and where the harvester cannot reach the level.
    pub fn harvest_outage_threshold(
        &self,
        scheme: Scheme,
        p_s: f64,
        p_j: f64,
        zeta: f64,
        harvested_mw: f64,
    ) -> ReceivedThreshold {
        let needed_mw = match self.harvester {
            Harvester::Linear { efficiency } => {
                let split = efficiency * (1.0 - zeta);
                if split > 0.0 {
                    harvested_mw / split - self.noise_mw
                } else {
                    f64::INFINITY
                }
            }
            Harvester::Logistic(l) => {
                if zeta < 1.0 {
                    l.input_needed_mw(harvested_mw) / (1.0 - zeta) - self.noise_mw
                } else {
                    f64::INFINITY
                }
            }
        };
        ReceivedThreshold {
            source_mw: p_s,
            jammer_mw: if scheme.has_jammer() { p_j } else { 0.0 },
            needed_mw,
        }
    }

    /// Harvested power `Phi((1 - zeta) (P_S h_SD + P_J h_JD + N0))` from power gains (linear:
    /// `eta (1 - zeta) (...)`). The jammer powers D in every scheme where it transmits.
    pub fn harvested_from_gains(
        &self,
        scheme: Scheme,
        p_s: f64,
        p_j: f64,
        zeta: f64,
        h_sd: f64,
        h_jd: f64,
    ) -> f64 {
        let received = self.received_sum(scheme, p_s, p_j, h_sd, h_jd);
        match self.harvester {
            Harvester::Linear { efficiency } => efficiency * (1.0 - zeta) * received,
            Harvester::Logistic(l) => l.output_mw((1.0 - zeta) * received),
        }
    }

    /// The mean gains of both UAVs' links to D, `(h_SD, h_JD)`.
    pub fn gains_to_destination(&self, s: &SlotDesign) -> (f64, f64) {
        (
            self.gain_to_destination(s.q_s),
            self.gain_to_destination(s.q_j),
        )
    }

    /// Main-link rate I_M under the mean channel.
    pub fn main_rate(&self, scheme: Scheme, s: &SlotDesign) -> f64 {
        let (h_sd, h_jd) = self.gains_to_destination(s);
        self.main_rate_from_gains(scheme, s.p_s, s.p_j, s.zeta, h_sd, h_jd)
    }

    /// Worst-case bound I_E_max on the eavesdroppers' rate over their discs, under the mean
    /// channel: the largest over the discs (non-colluding eavesdroppers).
    pub fn worst_case_eve_rate(&self, scheme: Scheme, s: &SlotDesign) -> f64 {
        let g = self.slot_gains(s.q_s, s.q_j);
        self.worst_eve_rate_from_gains(scheme, s.p_s, s.p_j, &g)
    }

    /// The discs that contend for a slot's worst-case eavesdropper rate at powers `p_s`, `p_j`
    /// and gains `g`: those whose rate is positive and within
    /// [`CONTENDING_RATE_WINDOW_BPS_HZ`] of the largest, and at least half of it (the largest
    /// first, then in the mission's order; a disc whose gains repeat an earlier contender's is
    /// that contender). A planner models the largest over these alone; one contender (always,
    /// with one eavesdropper) is the one-eavesdropper model.
    pub fn contending_discs(
        &self,
        scheme: Scheme,
        p_s: f64,
        p_j: f64,
        g: &SlotGains,
    ) -> Vec<usize> {
        let rates: Vec<f64> = g
            .eve_pairs()
            .map(|(h_se, h_je)| self.eve_rate_from_gains(scheme, p_s, p_j, h_se, h_je))
            .collect();
        let (top, max) =
            rates.iter().enumerate().fold(
                (0, f64::NEG_INFINITY),
                |b, (k, &r)| if r > b.1 { (k, r) } else { b },
            );
        let window = CONTENDING_RATE_WINDOW_BPS_HZ.min(0.5 * max);
        let mut contending = vec![top];
        for (k, &rate) in rates.iter().enumerate() {
            let close = rate > 0.0 && rate >= max - window;
            let repeats = contending.iter().any(|&c| g.eve_pair(c) == g.eve_pair(k));
            if close && !repeats {
                contending.push(k);
            }
        }
        contending
    }

    /// The worst-case eavesdropper rate of a slot's planning gains: the largest over the
    /// discs of [`LinkModel::eve_rate_from_gains`] at each disc's worst point. Each disc's
    /// rate is `log2(1 + P_S b_k)`, `b_k = h_SE / (P_J h_JE + N0)`, so the largest is the disc
    /// with the largest `b_k` (the first of equal ones); taken so, the value is also the
    /// smooth continuation of that disc's rate to the negative `P_S` of a finite-difference
    /// stencil.
    pub fn worst_eve_rate_from_gains(
        &self,
        scheme: Scheme,
        p_s: f64,
        p_j: f64,
        g: &SlotGains,
    ) -> f64 {
        let (h_se, h_je) = g.eve_pair(self.strongest_eve(scheme, p_j, g.eve_pairs()));
        self.eve_rate_from_gains(scheme, p_s, p_j, h_se, h_je)
    }

    /// The eavesdropper's SINR per mW of source power, `b = h_SE / (P_J h_JE + N0)` (the
    /// jamming where the scheme has a jammer): its rate is `log2(1 + b P_S)`.
    pub(crate) fn eve_sinr_per_mw(&self, scheme: Scheme, p_j: f64, h_se: f64, h_je: f64) -> f64 {
        h_se / (self.eve_jamming_mw(scheme, p_j, h_je) + self.noise_mw)
    }

    /// The index of the strongest of several eavesdroppers' `(h_SE, h_JE)`: the largest
    /// [`LinkModel::eve_sinr_per_mw`] (the first of equal ones), whose rate is the largest for
    /// every `P_S >= 0`.
    pub(crate) fn strongest_eve(
        &self,
        scheme: Scheme,
        p_j: f64,
        pairs: impl IntoIterator<Item = (f64, f64)>,
    ) -> usize {
        let mut best = (0, f64::NEG_INFINITY);
        for (k, (h_se, h_je)) in pairs.into_iter().enumerate() {
            let b = self.eve_sinr_per_mw(scheme, p_j, h_se, h_je);
            if b > best.1 {
                best = (k, b);
            }
        }
        best.0
    }

    /// The eavesdropper's rate at a given true position, under the mean channel.
    pub fn eve_rate_at(&self, scheme: Scheme, s: &SlotDesign, w_e: Vec2) -> f64 {
        self.eve_rate_from_gains(
            scheme,
            s.p_s,
            s.p_j,
            self.mean_gain(s.q_s, w_e),
            self.mean_gain(s.q_j, w_e),
        )
    }

    /// Harvested power E_H under the mean channel (mW).
    pub fn harvested_power(&self, scheme: Scheme, s: &SlotDesign) -> f64 {
        let (h_sd, h_jd) = self.gains_to_destination(s);
        self.harvested_from_gains(scheme, s.p_s, s.p_j, s.zeta, h_sd, h_jd)
    }

    /// Received power at D before splitting, `P_S h_SD + P_J h_JD + N0` (the paper's C_n of P6).
    pub fn received_power(&self, scheme: Scheme, s: &SlotDesign) -> f64 {
        let (h_sd, h_jd) = self.gains_to_destination(s);
        self.received_power_from_gains(scheme, s.p_s, s.p_j, h_sd, h_jd)
    }

    /// The received power the UAVs must deliver to D for EH with zeta = 0:
    /// `Phi^-1(Psi_H) - N0` (mW; linear: `Psi_H / eta - N0`), i.e. EH holds iff
    /// `P_S h_SD + P_J h_JD >= ` this.
    pub fn eh_power_needed_mw(&self) -> f64 {
        self.eh_input_needed_mw() - self.noise_mw
    }

    /// `Phi^-1(Psi_H)`: the least power into the harvester that meets EH (mW).
    pub fn eh_input_needed_mw(&self) -> f64 {
        self.harvester.input_needed_mw(self.eh_threshold_mw)
    }

    /// This link model with its harvester replaced by the linear one that meets `Psi_H`
    /// exactly where it does ([`Harvester::planning_equivalent`]): every EH constraint and
    /// every EH outage at `Psi_H` is the same under both, and the harvested power is linear
    /// in the powers, as the planners' constraints take it. The model itself where the
    /// harvester is linear.
    pub fn planning_equivalent(&self) -> LinkModel {
        LinkModel {
            harvester: self.harvester.planning_equivalent(self.eh_threshold_mw),
            ..*self
        }
    }

    /// The PSR that makes EH tight, `[1 - Phi^-1(Psi_H) / C]_+` (linear: `[1 - Psi_H / (eta C)]_+`,
    /// the closed form of P6): the largest zeta that still harvests Psi_H, since I_M increases
    /// with zeta.
    pub fn eh_tight_psr(&self, scheme: Scheme, s: &SlotDesign) -> f64 {
        self.eh_tight_psr_for_received(self.received_power(scheme, s))
    }

    /// [`LinkModel::eh_tight_psr`] for a received power `C` (mW) before splitting.
    pub(crate) fn eh_tight_psr_for_received(&self, received_mw: f64) -> f64 {
        match self.harvester {
            Harvester::Linear { efficiency } => {
                (1.0 - self.eh_threshold_mw / (efficiency * received_mw)).max(0.0)
            }
            Harvester::Logistic(_) => (1.0 - self.eh_input_needed_mw() / received_mw).max(0.0),
        }
    }

    /// Whether a received power `C` (mW) meets EH with zeta = 0, `Phi(C) >= Psi_H`.
    pub(crate) fn eh_kept_for_received(&self, received_mw: f64) -> bool {
        match self.harvester {
            Harvester::Linear { efficiency } => efficiency * received_mw >= self.eh_threshold_mw,
            Harvester::Logistic(_) => received_mw >= self.eh_input_needed_mw(),
        }
    }

    /// Channel feedback from D: from the realised gains of a slot, the EH-tight split
    /// `zeta = 1 - Psi_H / (eta C)` where `eta C >= Psi_H` (else 0 or 1 by `policy`) and the
    /// realised main rate under it, which S sends at (docs/model.md, "Channel feedback from D").
    pub fn feedback_split(
        &self,
        scheme: Scheme,
        p_s: f64,
        p_j: f64,
        h_sd: f64,
        h_jd: f64,
        policy: EhOutagePolicy,
    ) -> FeedbackSplit {
        let mut split = self.feedback_zeta(scheme, p_s, p_j, h_sd, h_jd, policy);
        split.main_bps_hz = self.main_rate_from_gains(scheme, p_s, p_j, split.zeta, h_sd, h_jd);
        split
    }

    /// [`LinkModel::feedback_split`] without its main rate (`main_bps_hz` is NaN): the split
    /// D sets and whether S may send.
    #[inline]
    pub fn feedback_zeta(
        &self,
        scheme: Scheme,
        p_s: f64,
        p_j: f64,
        h_sd: f64,
        h_jd: f64,
        policy: EhOutagePolicy,
    ) -> FeedbackSplit {
        let received = self.received_power_from_gains(scheme, p_s, p_j, h_sd, h_jd);
        let eh_kept = self.eh_kept_for_received(received);
        let zeta = match (eh_kept, policy) {
            (true, _) => self.eh_tight_psr_for_received(received),
            (false, EhOutagePolicy::HarvestFirst) => 0.0,
            (false, EhOutagePolicy::Decode) => 1.0,
        };
        FeedbackSplit {
            zeta,
            main_bps_hz: f64::NAN,
            eh_kept,
            may_send: eh_kept || policy == EhOutagePolicy::Decode,
        }
    }

    /// The received power at D before splitting from power gains, `P_S h_SD + P_J h_JD + N0`.
    pub(crate) fn received_power_from_gains(
        &self,
        scheme: Scheme,
        p_s: f64,
        p_j: f64,
        h_sd: f64,
        h_jd: f64,
    ) -> f64 {
        match self.harvester {
            // The linear form divides the harvest by eta, as plans were always computed.
            Harvester::Linear { efficiency } => {
                self.harvested_from_gains(scheme, p_s, p_j, 0.0, h_sd, h_jd) / efficiency
            }
            Harvester::Logistic(_) => self.received_sum(scheme, p_s, p_j, h_sd, h_jd),
        }
    }

    /// `P_S h_SD + P_J h_JD + N0` (the jammer's term where it transmits), as both forms above
    /// add it.
    fn received_sum(&self, scheme: Scheme, p_s: f64, p_j: f64, h_sd: f64, h_jd: f64) -> f64 {
        let jam = if scheme.has_jammer() { p_j * h_jd } else { 0.0 };
        p_s * h_sd + jam + self.noise_mw
    }

    /// The mean gains of a slot's positions: `(h_SD, h_JD)` and, per disc, `(h_SE, h_JE)` at
    /// the worst-case distances `r_S`, `r_J` (the harvester sees `h_SD`, `h_JD`).
    pub fn slot_gains(&self, q_s: Vec2, q_j: Vec2) -> SlotGains {
        let (h_sd, h_jd) = (self.gain_to_destination(q_s), self.gain_to_destination(q_j));
        let mut g = SlotGains {
            h_sd,
            h_jd,
            eve: EveGains::default(),
            harvest_sd: h_sd,
            harvest_jd: h_jd,
        };
        for disc in self.eves.iter() {
            let (r_s, r_j) = disc.worst_case_distances(q_s, q_j);
            g.eve.push(self.mean_gain_at(r_s), self.mean_gain_at(r_j));
        }
        g
    }

    /// The slot's secrecy rate with zeta eliminated (EH held tight, the optimal zeta for the
    /// given powers and positions): `(I_M(zeta*) - I_E_max, zeta*)` with
    /// `zeta* = [1 - Phi^-1(Psi_H) / C]_+`. The smooth value (may be negative); `[.]_+` is the
    /// caller's. Returns `None` when EH cannot be met (`Phi(C) < Psi_H`).
    pub fn eh_tight_secrecy_from_gains(
        &self,
        scheme: Scheme,
        p_s: f64,
        p_j: f64,
        g: &SlotGains,
    ) -> Option<(f64, f64)> {
        let received = self.received_power_from_gains(scheme, p_s, p_j, g.harvest_sd, g.harvest_jd);
        if !self.eh_kept_for_received(received) {
            return None;
        }
        let zeta = self.eh_tight_psr_for_received(received);
        let main = self.main_rate_from_gains(scheme, p_s, p_j, zeta, g.h_sd, g.h_jd);
        let eve = self.worst_eve_rate_from_gains(scheme, p_s, p_j, g);
        Some((main - eve, zeta))
    }

    /// Smooth secrecy rate `I_M - I_E_max` (bits/s/Hz).
    pub fn smooth_secrecy_rate(&self, scheme: Scheme, s: &SlotDesign) -> f64 {
        self.main_rate(scheme, s) - self.worst_case_eve_rate(scheme, s)
    }

    /// Instantaneous secrecy rate `[I_M - I_E_max]_+` (bits/s/Hz).
    pub fn secrecy_rate(&self, scheme: Scheme, s: &SlotDesign) -> f64 {
        self.smooth_secrecy_rate(scheme, s).max(0.0)
    }

    /// All per-slot quantities at once.
    pub(crate) fn slot_rates(&self, scheme: Scheme, s: &SlotDesign) -> SlotRates {
        let main = self.main_rate(scheme, s);
        let eve = self.worst_case_eve_rate(scheme, s);
        SlotRates {
            main_bps_hz: main,
            eve_bound_bps_hz: eve,
            smooth_secrecy_bps_hz: main - eve,
            secrecy_bps_hz: (main - eve).max(0.0),
            harvested_mw: self.harvested_power(scheme, s),
        }
    }

    /// The nominal code of a slot, made for the mean channel: `R_B = I_M` and
    /// `R_S = [I_M - I_E_max]_+` (docs/model.md, section 9).
    pub(crate) fn nominal_code(&self, scheme: Scheme, s: &SlotDesign) -> WiretapCode {
        let r = self.slot_rates(scheme, s);
        WiretapCode {
            codeword_bps_hz: r.main_bps_hz,
            secrecy_bps_hz: r.secrecy_bps_hz,
        }
    }

    /// Power the scheme transmits in a slot, `P_S + P_J` (`P_S` alone in WoJ), mW.
    pub(crate) fn transmitted_power(&self, scheme: Scheme, s: &SlotDesign) -> f64 {
        s.p_s + if scheme.has_jammer() { s.p_j } else { 0.0 }
    }

    /// Instantaneous secrecy energy efficiency `ISR / (P_S + P_J)` (bits/s/Hz per mW); 0 when
    /// nothing is transmitted.
    pub fn secrecy_energy_efficiency(&self, scheme: Scheme, s: &SlotDesign) -> f64 {
        let p = self.transmitted_power(scheme, s);
        if p > 0.0 {
            self.secrecy_rate(scheme, s) / p
        } else {
            0.0
        }
    }

    /// Harvested power efficiency `E_H / (P_S + P_J)` (dimensionless); 0 when nothing is
    /// transmitted.
    pub fn harvested_power_efficiency(&self, scheme: Scheme, s: &SlotDesign) -> f64 {
        let p = self.transmitted_power(scheme, s);
        if p > 0.0 {
            self.harvested_power(scheme, s) / p
        } else {
            0.0
        }
    }

    /// The largest zone radius at which EH is reachable with zeta = 0 and total peak power
    /// `peak_total_mw` at the zone edge (docs/model.md section 2, corrected):
    /// `sqrt((eta P beta_bar / (Psi_H - eta N0))^(2/alpha) - H^2)` (a non-linear harvester:
    /// `Psi_H / eta` becomes `Phi^-1(Psi_H)`). `None` when EH cannot be reached even right
    /// above D (or `Psi_H` is beyond the harvester's saturation); infinity when the noise alone
    /// suffices.
    pub fn eh_zone_radius_bound(&self, peak_total_mw: f64) -> Option<f64> {
        let (per_gain_mw, deficit) = match self.harvester {
            Harvester::Linear { efficiency } => (
                efficiency * peak_total_mw * self.beta_bar,
                self.eh_threshold_mw - efficiency * self.noise_mw,
            ),
            // In the harvester's input: the received power must reach Phi^-1(Psi_H).
            Harvester::Logistic(_) => (peak_total_mw * self.beta_bar, self.eh_power_needed_mw()),
        };
        if deficit <= 0.0 {
            return Some(f64::INFINITY);
        }
        self.eh_reach_radius(per_gain_mw, deficit)
    }

    /// The horizontal radius about D within which a UAV closes a harvesting deficit: with
    /// `per_gain_mw` harvested per unit of `d2^(-alpha/2)`, `d2 = r^2 + H^2`, it is
    /// `sqrt((per_gain / deficit)^(2/alpha) - H^2)`; `None` when even right above D it falls
    /// short.
    pub(crate) fn eh_reach_radius(&self, per_gain_mw: f64, deficit_mw: f64) -> Option<f64> {
        let d2 = (per_gain_mw / deficit_mw).powf(2.0 / self.path_loss_exponent);
        let r2 = d2 - self.altitude * self.altitude;
        (r2 >= 0.0).then(|| r2.sqrt())
    }

    /// The least power of one UAV that closes a harvesting deficit `deficit_mw` when each mW
    /// of its power adds `per_mw`: `deficit / per_mw`; 0 when there is no deficit beyond
    /// rounding (`EH_ROUNDING_MW`: the quotient of two rounding errors would be a
    /// meaningless power of order 1e-17 mW); infinite when its power does not reach D.
    pub fn least_power_for_eh(deficit_mw: f64, per_mw: f64) -> f64 {
        if deficit_mw <= EH_ROUNDING_MW {
            0.0
        } else if per_mw > 0.0 {
            deficit_mw / per_mw
        } else {
            f64::INFINITY
        }
    }
}

/// Average secrecy rate: the mean of per-slot values (bits/s/Hz).
pub fn average(values: impl IntoIterator<Item = f64>) -> f64 {
    let mut n = 0usize;
    let mut sum = 0.0;
    for v in values {
        sum += v;
        n += 1;
    }
    if n == 0 {
        0.0
    } else {
        sum / n as f64
    }
}
