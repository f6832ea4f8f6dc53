//! The fly-through (docs/model.md, section 7): replay a planned design slot by slot under
//! realised channels at a true eavesdropper position, and the records of a flown run
//! ([`FlownSlot`], [`FlownRun`]) that the Monte Carlo, the recorders and the figures read.
//!
//! In slot n the four links S-D, J-D, S-E, J-E are drawn from the [`Channel`] (LoS state,
//! excess loss, small-scale fading) and the realised rates come from the link model's
//! `*_from_gains` forms, never re-derived here:
//! `I_M = main_rate_from_gains(h_SD, h_JD)`, `I_E = eve_rate_from_gains(h_SE, h_JE)`,
//! `E_H = harvested_from_gains(h_SD, h_JD)`.
//!
//! **Rates** (docs/model.md, section 9). The plan fixes per slot a wiretap code
//! ([`WiretapCode`]: codeword rate `R_B`, secrecy rate `R_S`) before the slot is flown; the
//! source sends confidential data in slot n only when `R_S[n] > 0`, and in the other slots still
//! radiates P_S (it feeds the harvester) while the slot counts 0. With [`RateModel::Fixed`] (the
//! default, what a real link delivers), a transmitting slot is a *connection outage* when the
//! realised `C_M < R_B` (D cannot decode), a *secrecy outage* when the realised
//! `C_E > R_B - R_S` (E learns part of the secret), and delivers `R_S` when neither happens,
//! else 0. [`RateModel::Adaptive`] is the genie upper reference: the source adapts to the
//! realised channels of the slot, delivers `[C_M - C_E]_+`, never misses D, and a transmitting
//! slot with `C_E >= C_M` is a secrecy outage. With [`RateModel::Feedback`] (and
//! [`RateModel::FeedbackDecode`]) D feeds its channel back: D sets zeta EH-tight for its
//! realised received power and S sends at the realised `C_M` with `R_S = [C_M - r_E]_+`, `r_E`
//! the slot's eavesdropper margin ([`crate::sim::feedback`]).
//!
//! **Random stream.** Run `r` of seed `s` draws from its own stretch of xoshiro256++ seeded
//! with `s` ([`run_rng`]): first the true eavesdropper (uniform in the disc of radius R_E around
//! w_E_hat, [`draw_eve_position`]; with several, one per disc in the mission's order,
//! [`draw_eve_positions`]), then per slot the links in the order S-D, J-D, S-E, J-E (then S-E
//! and J-E of each further eavesdropper; each a LoS uniform, then its fading draws). With
//! several eavesdroppers a slot leaks when any of them does, the genie delivers
//! `[C_M - max_k C_E,k]_+`, and the record names the strongest ([`FlownSlot::eve_index`]). In WoJ the jammer is silent: its two links
//! are not drawn (gain 0, reported NLoS). Every scheme's run `r` shares its eavesdropper
//! position (common random numbers across schemes).
//!
//! The per-slot geometry that does not depend on the run (the S-D and J-D distances, path
//! gains and LoS probabilities, and who transmits) is computed once in [`Flight::new`].

use crate::channel::{Channel, LinkDraw, LosTable};
use crate::design::Design;
use crate::geom::{vec2_serde, Vec2};
use crate::link::{
    below_with_clearance, GainThreshold, LinkModel, RateModel, Scheme, SlotDesign, WiretapCode,
    MAX_EAVESDROPPERS,
};
use crate::mission::Mission;
use rand::{Rng, RngExt, SeedableRng};
use rand_distr::UnitDisc;
use rand_xoshiro::{SplitMix64, Xoshiro256PlusPlus};
use serde::{Deserialize, Serialize};

/// LoS (true) or NLoS (false) of each link in one slot. With several eavesdroppers the
/// eavesdropper links are those of the one whose realised rate is largest in the slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct LinkLos {
    pub source_destination: bool,
    pub jammer_destination: bool,
    pub source_eve: bool,
    pub jammer_eve: bool,
}

/// What happened in one slot of one flown run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlownSlot {
    /// 0-based slot index.
    pub slot: usize,
    /// Realised main-link rate I_M (bits/s/Hz).
    pub main_bps_hz: f64,
    /// Realised eavesdropper rate I_E at the true position (bits/s/Hz); with several
    /// eavesdroppers the largest of their rates (the best of them, non-colluding).
    pub eve_bps_hz: f64,
    /// The secrecy rate delivered in this slot under the active rate model: fixed rates `R_S`
    /// when neither outage happens, else 0; adaptive rates `[I_M - I_E]_+`; 0 when the source
    /// does not transmit.
    pub secrecy_bps_hz: f64,
    /// Realised harvested power (mW).
    pub harvested_mw: f64,
    pub los: LinkLos,
    /// Whether the source sent confidential data in this slot (the plan's `R_S > 0`).
    pub transmitting: bool,
    /// A transmitting slot that D could not decode (fixed rates: `I_M < R_B`; never with
    /// adaptive rates).
    pub connection_outage: bool,
    /// A transmitting slot whose secret leaked (fixed rates: `I_E > R_B - R_S`; adaptive
    /// rates: `I_E >= I_M`; feedback: `I_E > r_E`).
    pub secrecy_outage: bool,
    /// The power split D used: the plan's zeta, or with feedback the one D set from its
    /// realised received power.
    #[serde(default)]
    pub zeta: f64,
    /// The codeword rate R_B the source used (bits/s/Hz): the plan's (fixed rates), or the
    /// realised `I_M` (adaptive rates, feedback).
    #[serde(default)]
    pub codeword_rate_bps_hz: f64,
    /// The secrecy rate R_S the source sent at, before any leak (bits/s/Hz): the plan's
    /// (fixed rates), `[I_M - I_E]_+` (adaptive), `[I_M - r_E]_+` (feedback).
    #[serde(default)]
    pub secrecy_rate_bps_hz: f64,
    /// With several eavesdroppers, the index (mission order) of the one with the largest
    /// realised rate, whose links `los` describes; 0 with one.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub eve_index: usize,
}

fn is_zero(k: &usize) -> bool {
    *k == 0
}

impl FlownSlot {
    /// A transmitting slot with round numbers, LoS on the source's links only, and a secrecy
    /// outage: a fixture for the recorders' unit tests.
    #[cfg(test)]
    pub(crate) fn example(slot: usize, main_bps_hz: f64, harvested_mw: f64) -> FlownSlot {
        FlownSlot {
            slot,
            main_bps_hz,
            eve_bps_hz: 0.5 * main_bps_hz,
            secrecy_bps_hz: 0.5 * main_bps_hz,
            harvested_mw,
            los: LinkLos {
                source_destination: true,
                jammer_destination: false,
                source_eve: true,
                jammer_eve: false,
            },
            transmitting: true,
            connection_outage: false,
            secrecy_outage: true,
            zeta: 0.5,
            codeword_rate_bps_hz: main_bps_hz,
            secrecy_rate_bps_hz: 0.5 * main_bps_hz,
            eve_index: 0,
        }
    }
}

/// One Monte Carlo run of one scheme: a true eavesdropper and every slot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlownRun {
    pub scheme: Scheme,
    /// 0-based run index (its random stream depends only on the seed and this index).
    pub run: usize,
    /// The (first) eavesdropper's true position.
    #[serde(with = "vec2_serde")]
    pub eve_position: Vec2,
    /// The other eavesdroppers' true positions, in the mission's order (empty with one).
    #[serde(
        default,
        with = "crate::geom::vec2_list_serde",
        skip_serializing_if = "Vec::is_empty"
    )]
    pub other_eve_positions: Vec<Vec2>,
    pub slots: Vec<FlownSlot>,
}

impl FlownRun {
    /// Every eavesdropper's true position, in the mission's order.
    pub fn eve_positions(&self) -> impl Iterator<Item = Vec2> + '_ {
        std::iter::once(self.eve_position).chain(self.other_eve_positions.iter().copied())
    }

    /// The true position of slot `slot`'s strongest eavesdropper ([`FlownSlot::eve_index`]).
    pub fn eve_of(&self, slot: &FlownSlot) -> Vec2 {
        match slot.eve_index {
            0 => self.eve_position,
            k => self.other_eve_positions[k - 1],
        }
    }
}

/// The generator of the Monte Carlo's runs.
pub type RunRng = Xoshiro256PlusPlus;

/// The random stream of Monte Carlo run `run` of `seed`: xoshiro256++ started from the state
/// `(a0, a1, b0, b1)`, the first two outputs of SplitMix64 seeded with `seed` and with `run`.
/// SplitMix64's first output is a bijection of its seed, so different `(seed, run)` pairs start
/// from different states (of a sequence of period `2^256 - 1`: stretches of the length a
/// mission draws do not meet), and run `run` depends on nothing but `seed` and `run`: results
/// do not depend on the thread count. (Jumping `run * 2^128` draws ahead, the generator's
/// textbook streams, costs far more than the run: docs/simulator.md.)
pub fn run_rng(seed: u64, run: usize) -> RunRng {
    let mut words = [0u64; 4];
    let mut of_seed = SplitMix64::seed_from_u64(seed);
    let mut of_run = SplitMix64::seed_from_u64(run as u64);
    words[0] = of_seed.next_u64();
    words[1] = of_seed.next_u64();
    words[2] = of_run.next_u64();
    words[3] = of_run.next_u64();
    let mut state = [0u8; 32];
    for (chunk, w) in state.chunks_exact_mut(8).zip(words) {
        chunk.copy_from_slice(&w.to_le_bytes());
    }
    RunRng::from_seed(state)
}

/// The true eavesdroppers of one run, one per disc, inline (a slice of positions, `Deref`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvePositions {
    at: [Vec2; MAX_EAVESDROPPERS],
    len: usize,
}

impl std::ops::Deref for EvePositions {
    type Target = [Vec2];
    fn deref(&self) -> &[Vec2] {
        &self.at[..self.len]
    }
}

/// One eavesdropper at a given position.
impl From<Vec2> for EvePositions {
    fn from(eve: Vec2) -> EvePositions {
        EvePositions::new(&[eve])
    }
}

impl EvePositions {
    /// Given positions (at most [`MAX_EAVESDROPPERS`]).
    pub fn new(positions: &[Vec2]) -> EvePositions {
        let mut at = [Vec2::zeros(); MAX_EAVESDROPPERS];
        at[..positions.len()].copy_from_slice(positions);
        EvePositions {
            at,
            len: positions.len(),
        }
    }
}

/// The true eavesdroppers of a run: one position per disc, each uniform in its disc, drawn in
/// the discs' order (one eavesdropper: one draw, the stream of [`draw_eve_position`]).
pub fn draw_eve_positions<R: Rng + ?Sized>(link: &LinkModel, rng: &mut R) -> EvePositions {
    let mut eves = EvePositions::new(&[]);
    for disc in link.eves.iter() {
        let [x, y]: [f64; 2] = rng.sample(UnitDisc);
        eves.at[eves.len] = disc.estimate + Vec2::new(x, y) * disc.radius;
        eves.len += 1;
    }
    eves
}

/// A true eavesdropper position uniform in the (first) disc of radius R_E around w_E_hat.
pub fn draw_eve_position<R: Rng + ?Sized>(link: &LinkModel, rng: &mut R) -> Vec2 {
    draw_eve_positions(link, rng)[0]
}

/// Realised power gains of the four links in one slot, with their LoS states; with several
/// eavesdroppers `source_eve` and `jammer_eve` are the first one's, and `more_eves` the rest.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RealisedGains {
    pub source_destination: f64,
    pub jammer_destination: f64,
    pub source_eve: f64,
    pub jammer_eve: f64,
    pub los: LinkLos,
    pub more_eves: MoreEves,
}

/// The realised gains and LoS states of the second and later eavesdroppers' links in one slot.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MoreEves {
    source: [f64; MAX_EAVESDROPPERS - 1],
    jammer: [f64; MAX_EAVESDROPPERS - 1],
    los: [(bool, bool); MAX_EAVESDROPPERS - 1],
    len: usize,
}

impl MoreEves {
    fn push(&mut self, se: LinkDraw, je: LinkDraw) {
        self.source[self.len] = se.gain;
        self.jammer[self.len] = je.gain;
        self.los[self.len] = (se.los, je.los);
        self.len += 1;
    }
}

impl RealisedGains {
    /// Every eavesdropper's `(h_SE, h_JE)`, in the discs' order.
    pub fn eve_pairs(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        let more = &self.more_eves;
        std::iter::once((self.source_eve, self.jammer_eve)).chain(
            more.source[..more.len]
                .iter()
                .copied()
                .zip(more.jammer[..more.len].iter().copied()),
        )
    }

    /// The strongest eavesdropper of the slot: the largest realised rate over the
    /// eavesdroppers, the LoS states with its links, and its index (the first of equal ones).
    pub fn strongest_eve(&self, link: &LinkModel, scheme: Scheme, s: &SlotDesign) -> StrongestEve {
        let rate = |(h_se, h_je)| link.eve_rate_from_gains(scheme, s.p_s, s.p_j, h_se, h_je);
        let mut best = StrongestEve {
            rate_bps_hz: rate((self.source_eve, self.jammer_eve)),
            los: self.los,
            index: 0,
        };
        let more = &self.more_eves;
        for k in 0..more.len {
            let r = rate((more.source[k], more.jammer[k]));
            if r > best.rate_bps_hz {
                best.rate_bps_hz = r;
                (best.los.source_eve, best.los.jammer_eve) = more.los[k];
                best.index = k + 1;
            }
        }
        best
    }
}

/// The eavesdropper with the largest realised rate in a slot ([`RealisedGains::strongest_eve`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrongestEve {
    pub rate_bps_hz: f64,
    /// The slot's LoS states, the eavesdropper links being this one's.
    pub los: LinkLos,
    /// Its index in the mission's order.
    pub index: usize,
}

/// One slot's realised record from its design, its realised gains and its code, under the
/// rate model `rates`. With feedback the margin is the nominal one, `I_E_max` of the mean
/// channel (a [`Flight`] uses its plan's margins: [`crate::sim::feedback::evaluate_slot`]).
pub fn evaluate_slot(
    link: &LinkModel,
    scheme: Scheme,
    slot: usize,
    s: &SlotDesign,
    gains: &RealisedGains,
    code: &WiretapCode,
    rates: RateModel,
) -> FlownSlot {
    let (h_sd, h_jd) = (gains.source_destination, gains.jammer_destination);
    let main = link.main_rate_from_gains(scheme, s.p_s, s.p_j, s.zeta, h_sd, h_jd);
    let strongest = gains.strongest_eve(link, scheme, s);
    let eve = strongest.rate_bps_hz;
    let harvested = link.harvested_from_gains(scheme, s.p_s, s.p_j, s.zeta, h_sd, h_jd);
    if let Some(policy) = rates.eh_outage_policy() {
        let margin = link.worst_case_eve_rate(scheme, s);
        return crate::sim::feedback::evaluate_slot(link, scheme, slot, s, gains, margin, policy);
    }
    let transmitting = code.transmits();
    let (connection_outage, secrecy_outage, secrecy) = match rates {
        RateModel::Fixed => {
            let connection = main < code.codeword_bps_hz;
            let leak = eve > code.redundancy_bps_hz();
            let delivered = if connection || leak {
                0.0
            } else {
                code.secrecy_bps_hz
            };
            (connection, leak, delivered)
        }
        RateModel::Adaptive | RateModel::Feedback | RateModel::FeedbackDecode => {
            (false, eve >= main, (main - eve).max(0.0))
        }
    };
    let (codeword, sent) = match rates {
        RateModel::Fixed => (code.codeword_bps_hz, code.secrecy_bps_hz),
        _ => (main, (main - eve).max(0.0)),
    };
    FlownSlot {
        slot,
        main_bps_hz: main,
        eve_bps_hz: eve,
        secrecy_bps_hz: if transmitting { secrecy } else { 0.0 },
        harvested_mw: harvested,
        los: strongest.los,
        transmitting,
        connection_outage: transmitting && connection_outage,
        secrecy_outage: transmitting && secrecy_outage,
        zeta: s.zeta,
        codeword_rate_bps_hz: codeword,
        secrecy_rate_bps_hz: if transmitting { sent } else { 0.0 },
        eve_index: strongest.index,
    }
}

/// The run-independent part of one slot.
#[derive(Debug, Clone, Copy)]
struct SlotGeometry {
    design: SlotDesign,
    path_sd: f64,
    path_jd: f64,
    p_los_sd: f64,
    p_los_jd: f64,
    code: WiretapCode,
    /// The eavesdropper margin r_E the source keeps with feedback (bits/s/Hz).
    eve_margin_bps_hz: f64,
    /// The code's outage conditions as thresholds on the gains (fixed rates).
    connection_threshold: GainThreshold,
    /// `C_E` above the code's redundancy (fixed rates) or above the margin (feedback).
    leak_threshold: GainThreshold,
    /// `2^r_E - 1`: with feedback S sends iff the main link's SINR exceeds it.
    margin_sinr: f64,
}

impl SlotGeometry {
    /// The thresholds of [`SlotTally`] for this slot's code and margin under `rates`.
    fn with_thresholds(mut self, link: &LinkModel, scheme: Scheme, rates: RateModel) -> Self {
        let s = &self.design;
        self.connection_threshold =
            link.main_outage_threshold(scheme, s.p_s, s.p_j, s.zeta, self.code.codeword_bps_hz);
        let leak_rate = if rates.is_feedback() {
            self.eve_margin_bps_hz
        } else {
            self.code.redundancy_bps_hz()
        };
        self.leak_threshold = link.eve_outage_threshold(scheme, s.p_s, s.p_j, leak_rate);
        self.margin_sinr = crate::link::exp2_m1(self.eve_margin_bps_hz.max(0.0));
        self
    }
}

/// What one flown slot adds to its run's outcome: [`FlownSlot`] without the rates, as the
/// Monte Carlo's fast path computes it ([`Flight::fly_tallies`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlotTally {
    /// With [`SlotTally::rate_factor`], the delivered secrecy rate (bits/s/Hz) of
    /// [`FlownSlot::secrecy_bps_hz`]: `secrecy_bps_hz + log2(rate_factor)`. A run sums the
    /// first and multiplies the second ([`RateProduct`]), one logarithm per run.
    pub secrecy_bps_hz: f64,
    /// `1 + SINR` of a delivered slot whose rate is a logarithm (feedback), else 1.
    pub rate_factor: f64,
    pub harvested_mw: f64,
    pub transmitting: bool,
    pub connection_outage: bool,
    pub secrecy_outage: bool,
}

/// `sum_n log2(f_n)` of factors `f_n >= 1` as one product, kept below `2^RENORMALISE_LOG2`
/// by moving powers of two into an integer exponent (exact): one logarithm in all.
#[derive(Debug, Clone, Copy)]
pub struct RateProduct {
    mantissa: f64,
    exponent: i32,
}

/// The product's mantissa is halved down by `2^RENORMALISE_LOG2` once it passes it.
const RENORMALISE_LOG2: i32 = 512;

impl Default for RateProduct {
    fn default() -> Self {
        RateProduct {
            mantissa: 1.0,
            exponent: 0,
        }
    }
}

impl RateProduct {
    /// Multiply by `factor` (at most `2^RENORMALISE_LOG2`).
    #[inline]
    pub fn multiply(&mut self, factor: f64) {
        self.mantissa *= factor;
        if self.mantissa > RENORMALISED_SCALE {
            self.mantissa /= RENORMALISED_SCALE;
            self.exponent += RENORMALISE_LOG2;
        }
    }

    /// `log2` of the product.
    pub fn log2(&self) -> f64 {
        self.mantissa.log2() + f64::from(self.exponent)
    }
}

/// `2^RENORMALISE_LOG2`, exactly (its biased exponent field).
const RENORMALISED_SCALE: f64 = f64::from_bits(((1023 + RENORMALISE_LOG2) as u64) << 52);

impl SlotTally {
    /// The tally of a full record.
    pub fn of(slot: &FlownSlot) -> SlotTally {
        SlotTally {
            rate_factor: 1.0,
            secrecy_bps_hz: slot.secrecy_bps_hz,
            harvested_mw: slot.harvested_mw,
            transmitting: slot.transmitting,
            connection_outage: slot.connection_outage,
            secrecy_outage: slot.secrecy_outage,
        }
    }
}

/// A design ready to be flown on a channel: the per-slot geometry precomputed.
#[derive(Debug, Clone)]
pub struct Flight {
    pub scheme: Scheme,
    pub link: LinkModel,
    pub channel: Channel,
    /// Slot length dt (s).
    pub(crate) slot_s: f64,
    /// How the source sets its rates in flight.
    pub rates: RateModel,
    /// The planned ASR `(1/N) sum R_S` of the plan's codes (bits/s/Hz); for a nominal plan
    /// `(1/N) sum [I_M - I_E_max]_+`.
    pub planned_asr_bps_hz: f64,
    /// The planned average harvested power (mW).
    pub(crate) planned_average_harvested_mw: f64,
    slots: Vec<SlotGeometry>,
    /// The LoS decisions of the eavesdropper's links, for every position in the disc.
    eve_los: LosTable,
    /// Per slot `[x_S, y_S, x_J, y_J]`, for the eavesdropper's distances.
    uav_positions: Vec<[f64; 4]>,
}

/// Slots whose eavesdropper geometry [`Flight::draw_run`] computes in one vectorised pass.
const EVE_CHUNK: usize = 32;

impl Flight {
    /// Prepare `design` of `scheme` on `mission`, with the wiretap code `codes` (one per slot)
    /// and the rate model `rates`, for flights on `channel`. The feedback margins are the
    /// nominal ones, `I_E_max` of the mean channel ([`Flight::with_eve_margins`] sets others).
    pub fn new(
        mission: &Mission,
        scheme: Scheme,
        design: &Design,
        codes: &[WiretapCode],
        rates: RateModel,
        channel: Channel,
    ) -> Flight {
        assert_eq!(codes.len(), design.slots(), "one code per slot");
        let link = mission.link_model();
        let slots: Vec<SlotGeometry> = design
            .slot_iter()
            .zip(codes)
            .map(|(s, &code)| {
                let d2_sd = link.squared_distance_at((s.q_s - link.destination).norm());
                let d2_jd = link.squared_distance_at((s.q_j - link.destination).norm());
                SlotGeometry {
                    design: s,
                    path_sd: channel.path_gain(d2_sd),
                    path_jd: channel.path_gain(d2_jd),
                    p_los_sd: channel.los_probability_at(d2_sd),
                    p_los_jd: channel.los_probability_at(d2_jd),
                    code,
                    eve_margin_bps_hz: link.worst_case_eve_rate(scheme, &s),
                    connection_threshold: NO_THRESHOLD,
                    leak_threshold: NO_THRESHOLD,
                    margin_sinr: f64::NAN,
                }
                .with_thresholds(&link, scheme, rates)
            })
            .collect();
        let eve_los = channel.los_table(farthest_eve_squared_distance(&link, design));
        Flight {
            scheme,
            link,
            channel,
            slot_s: mission.slot_s(),
            rates,
            planned_asr_bps_hz: crate::link::average(codes.iter().map(|c| c.secrecy_bps_hz)),
            planned_average_harvested_mw: crate::link::average(
                design.slot_iter().map(|s| link.harvested_power(scheme, &s)),
            ),
            uav_positions: design
                .slot_iter()
                .map(|s| [s.q_s.x, s.q_s.y, s.q_j.x, s.q_j.y])
                .collect(),
            slots,
            eve_los,
        }
    }

    /// A plan file's scheme: its design and its wiretap codes; with feedback, its eavesdropper
    /// margins ([`crate::plan::feedback::plan_margins`]).
    pub fn of_plan(
        mission: &Mission,
        plan: &crate::plan_file::SchemePlan,
        rates: RateModel,
        channel: Channel,
    ) -> Flight {
        let flight = Flight::new(
            mission,
            plan.scheme,
            &plan.design,
            &plan.codes(),
            rates,
            channel,
        );
        if rates.is_feedback() {
            let model = crate::channel::outage::OutageModel {
                link: flight.link,
                channel,
            };
            let margins = crate::plan::feedback::plan_margins(&model, plan);
            flight.with_eve_margins(&margins)
        } else {
            flight
        }
    }

    /// The same flight with the eavesdropper margins `margins` (bits/s/Hz, one per slot), used
    /// with feedback.
    pub fn with_eve_margins(mut self, margins: &[f64]) -> Flight {
        assert_eq!(margins.len(), self.slots.len(), "one margin per slot");
        let (link, scheme, rates) = (self.link, self.scheme, self.rates);
        for (g, &m) in self.slots.iter_mut().zip(margins) {
            g.eve_margin_bps_hz = m;
            *g = g.with_thresholds(&link, scheme, rates);
        }
        self
    }

    /// The eavesdropper margin of every slot (bits/s/Hz).
    pub fn eve_margins(&self) -> Vec<f64> {
        self.slots.iter().map(|g| g.eve_margin_bps_hz).collect()
    }

    /// The design of slot `n`.
    pub fn slot_design(&self, n: usize) -> SlotDesign {
        self.slots[n].design
    }

    /// [`Flight::new`] with the design's nominal code (made for the mean channel,
    /// `LinkModel::nominal_code`).
    pub fn nominal(
        mission: &Mission,
        scheme: Scheme,
        design: &Design,
        rates: RateModel,
        channel: Channel,
    ) -> Flight {
        let link = mission.link_model();
        let codes: Vec<WiretapCode> = design
            .slot_iter()
            .map(|s| link.nominal_code(scheme, &s))
            .collect();
        Flight::new(mission, scheme, design, &codes, rates, channel)
    }

    /// Number of slots N.
    pub fn slots(&self) -> usize {
        self.slots.len()
    }

    /// Number of slots in which the source sends confidential data (with feedback: may send,
    /// [`Flight::transmitting`]).
    pub fn transmitting_slots(&self) -> usize {
        (0..self.slots.len())
            .filter(|&n| self.transmitting(n))
            .count()
    }

    /// Whether the source sends confidential data in slot `n`: the plan's `R_S > 0`; with
    /// feedback, whether it may (it radiates, `P_S > 0`; whether it does depends on the draw).
    pub fn transmitting(&self, n: usize) -> bool {
        let g = &self.slots[n];
        if self.rates.is_feedback() {
            g.design.p_s > 0.0
        } else {
            g.code.transmits()
        }
    }

    /// Draw every slot's realised gains with the eavesdroppers at `eves` from `rng`, in the
    /// stream's order (per slot S-D, J-D, S-E, J-E, then S-E and J-E of each further
    /// eavesdropper), and hand each slot's index, geometry and gains to `visit`. The
    /// eavesdroppers' squared distances and path gains of a chunk of slots are computed first,
    /// in loops over arrays the compiler vectorises (square roots and divisions, the slot's
    /// costliest arithmetic), then the chunk's draws.
    #[inline]
    fn draw_run<R: Rng + ?Sized>(
        &self,
        eves: &EvePositions,
        rng: &mut R,
        mut visit: impl FnMut(usize, &SlotGeometry, &RealisedGains),
    ) {
        let ch = &self.channel;
        let h2 = self.link.altitude * self.link.altitude;
        let mut d2 = [[0.0; EVE_CHUNK]; 2];
        let mut path = [[0.0; EVE_CHUNK]; 2];
        let eve = eves[0];
        for (chunk, (slots, uavs)) in self
            .slots
            .chunks(EVE_CHUNK)
            .zip(self.uav_positions.chunks(EVE_CHUNK))
            .enumerate()
        {
            let len = slots.len();
            for (link, d2) in d2.iter_mut().enumerate() {
                for (d2, q) in d2[..len].iter_mut().zip(uavs) {
                    let (dx, dy) = (q[2 * link] - eve.x, q[2 * link + 1] - eve.y);
                    *d2 = dx * dx + dy * dy + h2;
                }
            }
            for (d2, path) in d2.iter().zip(path.iter_mut()) {
                ch.path_gains(&d2[..len], &mut path[..len]);
            }
            let jammer = self.scheme.has_jammer();
            for (i, (g, q)) in slots.iter().zip(uavs).enumerate() {
                let sd = ch.draw_link(g.p_los_sd, g.path_sd, rng);
                let (jd, se, je) = if jammer {
                    let jd = ch.draw_link(g.p_los_jd, g.path_jd, rng);
                    let se = ch.draw_link_at(&self.eve_los, d2[0][i], path[0][i], rng);
                    let je = ch.draw_link_at(&self.eve_los, d2[1][i], path[1][i], rng);
                    (jd, se, je)
                } else {
                    let se = ch.draw_link_at(&self.eve_los, d2[0][i], path[0][i], rng);
                    (SILENT_LINK, se, SILENT_LINK)
                };
                let mut gains = gains_of(sd, jd, se, je);
                // Further eavesdroppers (several discs): their distances slot by slot.
                for e in &eves[1..] {
                    let link_to = |uav: usize, rng: &mut R| {
                        let (dx, dy) = (q[2 * uav] - e.x, q[2 * uav + 1] - e.y);
                        let d2 = dx * dx + dy * dy + h2;
                        ch.draw_link_at(&self.eve_los, d2, ch.path_gain(d2), rng)
                    };
                    let se = link_to(0, rng);
                    let je = if jammer { link_to(1, rng) } else { SILENT_LINK };
                    gains.more_eves.push(se, je);
                }
                visit(chunk * EVE_CHUNK + i, g, &gains);
            }
        }
    }

    /// Fly every slot with the eavesdroppers at `eves`, drawing from `rng`, and hand each
    /// slot's record to `visit` (no allocation).
    pub fn fly_with<R: Rng + ?Sized>(
        &self,
        eves: impl Into<EvePositions>,
        rng: &mut R,
        mut visit: impl FnMut(FlownSlot),
    ) {
        self.draw_run(&eves.into(), rng, |n, g, gains| {
            let (link, scheme, s) = (&self.link, self.scheme, &g.design);
            visit(match self.rates.eh_outage_policy() {
                Some(policy) => crate::sim::feedback::evaluate_slot(
                    link,
                    scheme,
                    n,
                    s,
                    gains,
                    g.eve_margin_bps_hz,
                    policy,
                ),
                None => evaluate_slot(link, scheme, n, s, gains, &g.code, self.rates),
            });
        });
    }

    /// [`Flight::fly_with`] reduced to what a run's outcome needs: the same draws and the same
    /// outcomes, without the rates where a threshold on the gains decides
    /// ([`LinkModel::main_outage_threshold`], [`LinkModel::eve_outage_threshold`]). Fixed
    /// rates need no logarithm; feedback one (the rate S sends at); adaptive rates two.
    /// `visit` gets each slot's index and tally.
    pub fn fly_tallies<R: Rng + ?Sized>(
        &self,
        eves: &EvePositions,
        rng: &mut R,
        mut visit: impl FnMut(usize, SlotTally),
    ) {
        let (link, scheme) = (&self.link, self.scheme);
        self.draw_run(eves, rng, |n, g, gains| {
            let (h_sd, h_jd) = (gains.source_destination, gains.jammer_destination);
            let s = &g.design;
            visit(
                n,
                match self.rates {
                    RateModel::Fixed => {
                        let transmitting = g.code.transmits();
                        let connection = transmitting
                            && g.connection_threshold.side(h_sd, h_jd).unwrap_or_else(|| {
                                link.main_rate_from_gains(scheme, s.p_s, s.p_j, s.zeta, h_sd, h_jd)
                                    < g.code.codeword_bps_hz
                            });
                        let leak = transmitting && self.leaks(g, gains, g.code.redundancy_bps_hz());
                        SlotTally {
                            secrecy_bps_hz: if transmitting && !connection && !leak {
                                g.code.secrecy_bps_hz
                            } else {
                                0.0
                            },
                            rate_factor: 1.0,
                            harvested_mw: link
                                .harvested_from_gains(scheme, s.p_s, s.p_j, s.zeta, h_sd, h_jd),
                            transmitting,
                            connection_outage: connection,
                            secrecy_outage: leak,
                        }
                    }
                    RateModel::Adaptive => SlotTally::of(&evaluate_slot(
                        link, scheme, n, s, gains, &g.code, self.rates,
                    )),
                    RateModel::Feedback | RateModel::FeedbackDecode => {
                        // `R_S = C_M - r_E > 0` iff the SINR clears `2^r_E - 1`; a delivered
                        // slot's rate is `log2(1 + SINR) - r_E`, the logarithm taken once per
                        // run (`SlotTally::rate_factor`).
                        let policy = self.rates.eh_outage_policy().expect("a feedback mode");
                        let split = link.feedback_zeta(scheme, s.p_s, s.p_j, h_sd, h_jd, policy);
                        let sinr =
                            link.main_sinr_from_gains(scheme, s.p_s, s.p_j, split.zeta, h_sd, h_jd);
                        let clears_margin = match below_with_clearance(sinr, g.margin_sinr) {
                            Some(below) => !below,
                            None => crate::link::log2_1p(sinr) > g.eve_margin_bps_hz,
                        };
                        let transmitting = split.may_send && clears_margin;
                        let leak = transmitting && self.leaks(g, gains, g.eve_margin_bps_hz);
                        let delivered = transmitting && !leak;
                        SlotTally {
                            secrecy_bps_hz: if delivered { -g.eve_margin_bps_hz } else { 0.0 },
                            rate_factor: if delivered { 1.0 + sinr } else { 1.0 },
                            harvested_mw: link
                                .harvested_from_gains(scheme, s.p_s, s.p_j, split.zeta, h_sd, h_jd),
                            transmitting,
                            connection_outage: false,
                            secrecy_outage: leak,
                        }
                    }
                },
            );
        });
    }

    /// Whether any eavesdropper's realised rate exceeds `rate` (the slot's leak threshold).
    #[inline]
    fn leaks(&self, g: &SlotGeometry, gains: &RealisedGains, rate: f64) -> bool {
        if gains.more_eves.len == 0 {
            return self.eve_leaks(g, gains.source_eve, gains.jammer_eve, rate);
        }
        gains
            .eve_pairs()
            .any(|(h_se, h_je)| self.eve_leaks(g, h_se, h_je, rate))
    }

    /// Whether one eavesdropper's realised rate exceeds `rate`, from the threshold on its
    /// gains, or from the rate where the gains sit on the threshold.
    #[inline]
    fn eve_leaks(&self, g: &SlotGeometry, h_se: f64, h_je: f64, rate: f64) -> bool {
        match g.leak_threshold.side(h_se, h_je) {
            Some(below) => !below,
            None => {
                let s = &g.design;
                self.link
                    .eve_rate_from_gains(self.scheme, s.p_s, s.p_j, h_se, h_je)
                    > rate
            }
        }
    }

    /// Every slot's record with the eavesdroppers at `eves`.
    pub fn fly<R: Rng + ?Sized>(
        &self,
        eves: impl Into<EvePositions>,
        rng: &mut R,
    ) -> Vec<FlownSlot> {
        let mut out = Vec::with_capacity(self.slots());
        self.fly_with(eves, rng, |s| out.push(s));
        out
    }

    /// Monte Carlo run `run` of `seed`, slot by slot: the same draws as the Monte Carlo.
    pub fn flown_run(&self, seed: u64, run: usize) -> FlownRun {
        let mut rng = run_rng(seed, run);
        let eves = draw_eve_positions(&self.link, &mut rng);
        FlownRun {
            scheme: self.scheme,
            run,
            eve_position: eves[0],
            other_eve_positions: eves[1..].to_vec(),
            slots: self.fly(eves, &mut rng),
        }
    }
}

/// A link of a silent jammer (WoJ): not drawn, no gain, reported NLoS.
const SILENT_LINK: LinkDraw = LinkDraw {
    gain: 0.0,
    los: false,
};

/// A threshold that never decides (replaced in [`SlotGeometry::with_thresholds`]).
const NO_THRESHOLD: GainThreshold = GainThreshold {
    base: f64::NAN,
    slope: f64::NAN,
};

/// The largest squared 3-D distance from either UAV of `design` to a point of any disc.
fn farthest_eve_squared_distance(link: &LinkModel, design: &Design) -> f64 {
    let farthest = design
        .slot_iter()
        .flat_map(|s| {
            link.eves
                .iter()
                .map(move |d| d.farthest_from(s.q_s).max(d.farthest_from(s.q_j)))
        })
        .fold(0.0, f64::max);
    link.squared_distance_at(farthest)
}

fn gains_of(sd: LinkDraw, jd: LinkDraw, se: LinkDraw, je: LinkDraw) -> RealisedGains {
    RealisedGains {
        source_destination: sd.gain,
        jammer_destination: jd.gain,
        source_eve: se.gain,
        jammer_eve: je.gain,
        los: LinkLos {
            source_destination: sd.los,
            jammer_destination: jd.los,
            source_eve: se.los,
            jammer_eve: je.los,
        },
        more_eves: MoreEves::default(),
    }
}
