//! Outage-constrained planning (docs/outage.md, "Planning with outage targets"): plans whose
//! fixed-rate wiretap codes keep the predicted connection, secrecy and EH outages at or below
//! the mission's targets, with the predictions exact for the simulator's own channel.
//!
//! The method, per scheme:
//! 1. **The nominal plan** `D0` (`eh-aware` at the mean channel).
//! 2. **EH levels.** The EH target binds the share of all slots, and the first slots (launch
//!    sites, low elevation) cannot reach a small outage whatever the powers. Each slot gets a
//!    level `e_n = max(e*, floor_n + EH_FLOOR_SLACK)`, `floor_n` the exact EH outage of `D0`'s
//!    slot with all power to the harvester (`zeta = 0`), and `e*` by bisection so that the mean
//!    level is the planned share `(1 - margin) eps_EH`. A mission whose floors alone exceed it
//!    is refused (bad input) with the smallest target this planner reaches.
//! 3. **Planning gains** ([`OutageGains`], a [`GainModel`]): the main link and the worst
//!    eavesdropper at the quantiles their targets allow (union bound over the two links of a
//!    ratio: the S-D gain at `0.8 eps_c` and, in GJT, the J-D gain at its upper `0.2 eps_c`;
//!    the S-E gain at its upper `0.8 eps_s` and the J-E gain at its lower `0.2 eps_s`; all
//!    quantiles tabulated against the distance), and the harvester at the mean gains divided by
//!    a per-slot factor `m_n = E[R_n] / q_{e_n}(R_n)` of `D0` (received power `R`), so that
//!    the planning EH constraint at `D0` is exactly the EH outage level `e_n`.
//! 4. **The plan** `D1`: `eh-aware` at those gains, from `D0`; and where `D0`'s exact codes
//!    (step 5) stop below a planned connection or secrecy level, a second `D1` with those
//!    gains at the levels the codes reach (`Levels::reached_by`): a loose target is not
//!    planned only as if its codes sat at it.
//! 5. **Exact codes** ([`exact_codes`]): for `D1` and `D0`, per slot the largest `zeta` with
//!    EH outage `<= e_n` (never above the mean-channel EH-tight value); `R_B` the exact
//!    quantile of `C_M` at the connection level `p_c <= (1 - margin) eps_c` that maximises
//!    `(R_B - t) (1 - p_c)` against the threshold `t` at its cap; then the secrecy threshold
//!    the exact worst-point quantile of `C_E` at the level `p_s <= (1 - margin) eps_s` that
//!    maximises `(R_B - t) (1 - p_s)`, what the code delivers with E at the worst point, or the
//!    cap's where that delivers more with E uniform in the disc (the targets are ceilings:
//!    [`super::ceiling`]); `R_S = [R_B - threshold]_+`; and the predicted outages and
//!    securely delivered ASR. The plan is the candidate that delivers most.
//!
//! An absent target leaves its part nominal: without `connection_outage_max` the code's
//! `R_B = I_M` of the mean channel, without `secrecy_outage_max` the threshold is `I_E_max`,
//! without `eh_outage_max` zeta is EH-tight for the mean channel.

use super::ceiling::best_level;
use super::context::{GainModel, Planning};
use super::eh_aware::{self, Climb};
use crate::channel::outage::{any_eve_outage, GainLaw, OutageModel};
use crate::channel::{Channel, ChannelMode};
use crate::design::Design;
use crate::error::{Infeasible, InputError};
use crate::geom::Vec2;
use crate::link::{EveGains, LinkModel, Scheme, SlotGains, WiretapCode};
use crate::mission::{Method, OutageTargets};
use crate::plan_file::{PlanStatus, PlannerRun, Reliability, SchemePlan};
use rayon::prelude::*;

use std::sync::Arc;

/// A slot's EH level is at least its floor plus this (probability): the floor is reached only
/// at zeta = 0, so the slack leaves the decoder some power.
pub(crate) const EH_FLOOR_SLACK: f64 = 0.02;
/// The share of a ratio's outage budget given to its numerator (S-D, S-E); the rest goes to
/// the denominator's jamming (J-D in GJT, J-E).
pub(crate) const NUMERATOR_SHARE: f64 = 0.8;
/// Points of each gain-quantile table (uniform in `ln d2`).
const TABLE_POINTS: usize = 65;
/// The tables reach this factor beyond the farthest distance a planned link can have.
const TABLE_RANGE_MARGIN: f64 = 1.1;
/// The predictions' rule over a uniform eavesdropper in the disc: Gauss-Legendre in the
/// area coordinate `u = (r / R_E)^2` (uniform on [0, 1]) times equally spaced angles.
const DISC_GAUSS_U: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];
const DISC_ANGLES: usize = 8;
/// How far the plan at the planning gains climbs from the nominal plan: two iterations of the
/// joint loop in each pass (explore, then refine: docs/planner.md), no mode search. On the paper mission (5% / 5% / 25%, FUJ) a third iteration
/// changed the delivered ASR by 1e-4 bits/s/Hz and the mode search not at all, for 3 times the
/// time (docs/outage.md).
pub(super) const OUTAGE_CLIMB: Climb = Climb {
    max_iterations: 2,
    mode_rounds: 0,
};
/// A level the codes reach counts as below the planned one from this relative gap on (at
/// tight targets the codes sit at the planned level, up to rounding).
const REACHED_BELOW: f64 = 1e-6;
/// Bisection steps on the common EH level `e*`.
const LEVEL_BISECTION_STEPS: usize = 60;

/// The planned outage levels of the targets: `(1 - margin)` times each target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Levels {
    pub(super) connection: Option<f64>,
    pub(super) secrecy: Option<f64>,
    pub(super) eh: Option<f64>,
}

impl Levels {
    /// The connection and secrecy levels of these (planned) levels that `codes` reach: each
    /// the codes' share over their transmitting slots where that is below the planned level by
    /// more than [`REACHED_BELOW`] (relative), else the planned level; EH unchanged.
    pub(super) fn reached_by(&self, codes: &Reliability) -> Levels {
        let reached = |planned: Option<f64>, share: f64| {
            planned.map(|p| {
                if share > 0.0 && share < p * (1.0 - REACHED_BELOW) {
                    share
                } else {
                    p
                }
            })
        };
        Levels {
            connection: reached(self.connection, codes.connection_outage),
            secrecy: reached(self.secrecy, codes.secrecy_outage_worst),
            eh: self.eh,
        }
    }

    pub(super) fn of(t: &OutageTargets) -> Levels {
        let planned = |x: Option<f64>| x.map(|x| x * (1.0 - t.outage_margin));
        Levels {
            connection: planned(t.connection_outage_max),
            secrecy: planned(t.secrecy_outage_max),
            eh: planned(t.eh_outage_max),
        }
    }
}

/// A gain quantile tabulated against the squared distance: `ln q` linear in `ln d2`.
#[derive(Debug, Clone)]
struct QuantileTable {
    log_d2_min: f64,
    step: f64,
    log_q: Vec<f64>,
}

impl QuantileTable {
    /// The quantile of the gain law at `p` (lower) or at `1 - p` (upper) for `d2` in
    /// `[d2_min, d2_max]`.
    fn new(channel: &Channel, (d2_min, d2_max): (f64, f64), p: f64, upper: bool) -> Self {
        let (lo, hi) = (d2_min.ln(), d2_max.ln());
        let step = (hi - lo) / (TABLE_POINTS - 1) as f64;
        let log_q = (0..TABLE_POINTS)
            .into_par_iter()
            .map(|i| {
                let law = GainLaw::new(channel, (lo + step * i as f64).exp());
                let q = if upper {
                    law.upper_quantile(p)
                } else {
                    law.quantile(p)
                };
                q.max(f64::MIN_POSITIVE).ln()
            })
            .collect();
        QuantileTable {
            log_d2_min: lo,
            step,
            log_q,
        }
    }

    fn at(&self, d2: f64) -> f64 {
        let x = ((d2.ln() - self.log_d2_min) / self.step).clamp(0.0, (TABLE_POINTS - 1) as f64);
        let i = (x.floor() as usize).min(TABLE_POINTS - 2);
        let f = x - i as f64;
        (self.log_q[i] * (1.0 - f) + self.log_q[i + 1] * f).exp()
    }
}

/// The planning gains of outage-constrained planning (see the module docs).
pub(crate) struct OutageGains {
    /// S-D for the main link; J-D upper (GJT); S-E upper; J-E lower: `None` where nominal.
    main_sd: Option<QuantileTable>,
    main_jd: Option<QuantileTable>,
    eve_se: Option<QuantileTable>,
    eve_je: Option<QuantileTable>,
    /// Per slot, the harvester's mean gains are divided by this factor (>= 1).
    harvest_factor: Vec<f64>,
}

impl GainModel for OutageGains {
    fn slot_gains(&self, link: &LinkModel, n: usize, q_s: Vec2, q_j: Vec2) -> SlotGains {
        let mean = link.slot_gains(q_s, q_j);
        let d2 = |q: Vec2| link.squared_distance_at((q - link.destination).norm());
        let pick =
            |t: &Option<QuantileTable>, d2: f64, mean: f64| t.as_ref().map_or(mean, |t| t.at(d2));
        let m = self.harvest_factor[n];
        let mut eve = EveGains::default();
        for (disc, (h_se, h_je)) in link.eves.iter().zip(mean.eve_pairs()) {
            let (r_s, r_j) = disc.worst_case_distances(q_s, q_j);
            eve.push(
                pick(&self.eve_se, link.squared_distance_at(r_s), h_se),
                pick(&self.eve_je, link.squared_distance_at(r_j), h_je),
            );
        }
        SlotGains {
            h_sd: pick(&self.main_sd, d2(q_s), mean.h_sd),
            h_jd: pick(&self.main_jd, d2(q_j), mean.h_jd),
            eve,
            harvest_sd: mean.harvest_sd / m,
            harvest_jd: mean.harvest_jd / m,
        }
    }

    fn harvest_gain(&self, link: &LinkModel, n: usize, d2: f64) -> f64 {
        link.mean_gain_for_squared_distance(d2) / self.harvest_factor[n]
    }
}

impl OutageGains {
    /// The tables of `scheme` at the planned levels, and the harvest factors.
    pub(super) fn new(
        planning: &Planning,
        channel: &Channel,
        scheme: Scheme,
        levels: &Levels,
        harvest_factor: Vec<f64>,
    ) -> OutageGains {
        let range = distance_range(&planning.link, planning.mission.geometry.zone_radius);
        let table = |p: Option<f64>, share: f64, upper: bool| {
            p.map(|p| QuantileTable::new(channel, range, p * share, upper))
        };
        let jammed = scheme.has_jammer();
        // Every eavesdropper's planning gains are at the whole secrecy level (the exact codes
        // then hold the level for all of them together): a disc far from every route leaves
        // the planning gains, and so the plan, as they are without it.
        let (num, den) = if jammed {
            (NUMERATOR_SHARE, 1.0 - NUMERATOR_SHARE)
        } else {
            (1.0, 0.0)
        };
        let main_num = if scheme.jamming_hits_destination() {
            num
        } else {
            1.0
        };
        OutageGains {
            main_sd: table(levels.connection, main_num, false),
            main_jd: if scheme.jamming_hits_destination() {
                table(levels.connection, den, true)
            } else {
                None
            },
            eve_se: table(levels.secrecy, num, true),
            eve_je: if jammed {
                table(levels.secrecy, den, false)
            } else {
                None
            },
            harvest_factor,
        }
    }
}

/// The squared distances a planned link can have: from straight overhead (`H^2`) to a UAV on
/// the zone's edge and a ground point on the far side of the disc, with a margin.
fn distance_range(link: &LinkModel, zone_radius: f64) -> (f64, f64) {
    let far = zone_radius
        + link
            .eves
            .iter()
            .map(|d| d.farthest_from(link.destination))
            .fold(0.0, f64::max);
    (
        link.squared_distance_at(0.0),
        link.squared_distance_at(TABLE_RANGE_MARGIN * far),
    )
}

/// The exact codes, zeta and predictions of `design` (module docs, step 5).
pub(crate) struct ExactPlan {
    pub(crate) design: Design,
    pub(crate) codes: Vec<WiretapCode>,
    pub(crate) reliability: Reliability,
}

/// How a slot's zeta is set when its code is made exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
enum ZetaRule {
    /// The largest zeta with EH outage at most the level (never above the mean-channel
    /// EH-tight value).
    AtLevel(f64),
    /// EH-tight for the mean channel.
    MeanTight,
    /// The design's own zeta (the back-off baseline).
    Keep,
}

/// One slot's exact zeta, code and outages `[p_conn, p_worst, p_uniform, p_eh]`.
fn exact_slot(
    model: &OutageModel,
    levels: &Levels,
    scheme: Scheme,
    s: &crate::link::SlotDesign,
    rule: ZetaRule,
) -> (f64, WiretapCode, [f64; 4]) {
    let link = &model.link;
    let laws = model.slot_laws(s.q_s, s.q_j);
    let mean_tight = link.eh_tight_psr(scheme, s);
    let zeta = match rule {
        ZetaRule::AtLevel(e) => {
            let q = laws.received_power_quantile_mw(scheme, s.p_s, s.p_j, e);
            link.eh_tight_psr_for_received(q + link.noise_mw)
                .min(mean_tight)
        }
        ZetaRule::MeanTight => mean_tight,
        ZetaRule::Keep => s.zeta,
    };
    let slot = crate::link::SlotDesign { zeta, ..*s };
    let worst = model.worst_eve(s.q_s, s.q_j);
    let threshold_at = |p: f64| worst.rate_quantile(scheme, s.p_s, s.p_j, p);
    // The targets are ceilings (`super::ceiling`): R_B at the connection level that delivers
    // most against the threshold at its cap, then the threshold at the secrecy level that
    // delivers most against that R_B, E at the worst point.
    let t_cap = match levels.secrecy {
        Some(eps) => threshold_at(eps),
        None => link.worst_case_eve_rate(scheme, &slot),
    };
    let r_b = match levels.connection {
        Some(eps) => {
            let code_at = |p: f64| {
                let r = laws.connection_rate_quantile(scheme, s.p_s, s.p_j, zeta, p);
                (r, (r - t_cap).max(0.0) * (1.0 - p))
            };
            best_level(eps, code_at, |c| c.1, |_| false).best.0
        }
        None => link.main_rate(scheme, &slot),
    };
    let threshold = match levels.secrecy {
        Some(eps) if r_b > t_cap => {
            let threshold_value = |p: f64| {
                let t = threshold_at(p);
                (t, (r_b - t).max(0.0) * (1.0 - p))
            };
            let t = best_level(eps, threshold_value, |c| c.1, |_| false).best.0;
            // The search's value has E at the worst point; of its threshold and the cap's,
            // the one that delivers more with E uniform in the disc.
            let uniform = |t: f64| (r_b - t) * (1.0 - uniform_disc_outage(model, scheme, &slot, t));
            if t != t_cap && uniform(t) > uniform(t_cap) {
                t
            } else {
                t_cap
            }
        }
        _ => t_cap,
    };
    let code = WiretapCode {
        codeword_bps_hz: r_b,
        secrecy_bps_hz: (r_b - threshold).max(0.0),
    };
    let outages = if code.transmits() {
        [
            laws.connection_outage(scheme, s.p_s, s.p_j, zeta, r_b),
            worst.outage(scheme, s.p_s, s.p_j, threshold).probability,
            uniform_disc_outage(model, scheme, &slot, threshold),
            laws.eh_outage(scheme, s.p_s, s.p_j, zeta),
        ]
    } else {
        [0.0, 0.0, 0.0, laws.eh_outage(scheme, s.p_s, s.p_j, zeta)]
    };
    (zeta, code, outages)
}

/// The secrecy outage `P(C_E > threshold)` of slot `s` for eavesdroppers uniform in their
/// discs (any of them, [`any_eve_outage`]), by the rule of [`DISC_GAUSS_U`] (32 points; docs/outage.md compares it with the finer
/// rule of `OutageModel::eve_outage_uniform`).
pub(crate) fn uniform_disc_outage(
    model: &OutageModel,
    scheme: Scheme,
    s: &crate::link::SlotDesign,
    threshold: f64,
) -> f64 {
    any_eve_outage(model.link.eves.iter().map(|disc| {
        let mut total = 0.0;
        for (u, w) in DISC_GAUSS_U {
            let r = disc.radius * u.sqrt();
            for k in 0..DISC_ANGLES {
                let phi = std::f64::consts::TAU * k as f64 / DISC_ANGLES as f64;
                let w_e = disc.estimate + Vec2::new(phi.cos(), phi.sin()) * r;
                let p = model
                    .eve_laws_at(s.q_s, s.q_j, w_e)
                    .outage(scheme, s.p_s, s.p_j, threshold);
                total += w * p;
            }
        }
        (total / DISC_ANGLES as f64).clamp(0.0, 1.0)
    }))
}

/// Exact codes and predictions of `design` for `scheme` at the EH levels `eh_levels`.
pub(crate) fn exact_codes(
    model: &OutageModel,
    targets: &OutageTargets,
    scheme: Scheme,
    design: &Design,
    eh_levels: &[f64],
) -> ExactPlan {
    let levels = Levels::of(targets);
    let rules: Vec<ZetaRule> = (0..design.slots())
        .map(|n| match levels.eh {
            Some(_) => ZetaRule::AtLevel(eh_levels[n]),
            None => ZetaRule::MeanTight,
        })
        .collect();
    exact_codes_with(model, targets, scheme, design, &rules, eh_levels)
}

/// The back-off baseline of the outage-constrained planner: `design` (routes, powers and
/// zeta unchanged, e.g. a nominal plan) with its codes set to the exact quantiles of the same
/// targets, and its predictions.
pub(crate) fn backoff_codes(
    model: &OutageModel,
    targets: &OutageTargets,
    scheme: Scheme,
    design: &Design,
) -> ExactPlan {
    let rules = vec![ZetaRule::Keep; design.slots()];
    exact_codes_with(model, targets, scheme, design, &rules, &[])
}

fn exact_codes_with(
    model: &OutageModel,
    targets: &OutageTargets,
    scheme: Scheme,
    design: &Design,
    rules: &[ZetaRule],
    eh_levels: &[f64],
) -> ExactPlan {
    let levels = Levels::of(targets);
    let slots: Vec<_> = (0..design.slots())
        .into_par_iter()
        .map(|n| exact_slot(model, &levels, scheme, &design.slot(n), rules[n]))
        .collect();
    let mut d = design.clone();
    for (n, (zeta, _, _)) in slots.iter().enumerate() {
        d.zeta_mut()[n] = *zeta;
    }
    let codes: Vec<WiretapCode> = slots.iter().map(|s| s.1).collect();
    let tx: Vec<&(f64, WiretapCode, [f64; 4])> = slots.iter().filter(|s| s.1.transmits()).collect();
    let share = |k: usize| {
        if tx.is_empty() {
            0.0
        } else {
            tx.iter().map(|s| s.2[k]).sum::<f64>() / tx.len() as f64
        }
    };
    let n = design.slots() as f64;
    let delivered = slots
        .iter()
        .map(|(_, c, o)| c.secrecy_bps_hz * (1.0 - o[0]) * (1.0 - o[2]))
        .sum::<f64>()
        / n;
    let eh_outage = slots.iter().map(|s| s.2[3]).sum::<f64>() / n;
    // Until `plan` sets them, the baseline fields are the design's own.
    let reliability = Reliability {
        targets: *targets,
        connection_outage: share(0),
        secrecy_outage_worst: share(1),
        secrecy_outage: share(2),
        eh_outage,
        delivered_asr_bps_hz: delivered,
        transmitting_slots: tx.len(),
        eh_levels: eh_levels.to_vec(),
        candidate: String::new(),
        backoff_delivered_asr_bps_hz: delivered,
        backoff_eh_outage: eh_outage,
        rates: crate::link::RateModel::Fixed,
    };
    ExactPlan {
        design: d,
        codes,
        reliability,
    }
}

/// Per slot of `design`, the exact EH outage with zeta = 0.
pub(super) fn eh_floors(model: &OutageModel, scheme: Scheme, design: &Design) -> Vec<f64> {
    (0..design.slots())
        .into_par_iter()
        .map(|n| {
            let s = design.slot(n);
            model
                .slot_laws(s.q_s, s.q_j)
                .eh_outage(scheme, s.p_s, s.p_j, 0.0)
        })
        .collect()
}

/// The EH levels `max(e*, floor + slack)` whose mean is `share`, or `Err(smallest share)`.
pub(super) fn levels_for_share(floors: &[f64], share: f64) -> Result<Vec<f64>, f64> {
    let lowest: Vec<f64> = floors
        .iter()
        .map(|f| (f + EH_FLOOR_SLACK).min(1.0))
        .collect();
    let mean = |e: f64| lowest.iter().map(|l| l.max(e)).sum::<f64>() / lowest.len() as f64;
    let smallest = mean(0.0);
    if smallest > share {
        return Err(smallest);
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..LEVEL_BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        if mean(mid) > share {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(lowest.iter().map(|l| l.max(lo)).collect())
}

/// The per-slot harvest factors `m_n = E[R] / q_{e_n}(R)` of `design` (at least 1).
pub(super) fn harvest_factors(
    model: &OutageModel,
    scheme: Scheme,
    design: &Design,
    levels: &[f64],
) -> Vec<f64> {
    let link = model.link;
    (0..design.slots())
        .into_par_iter()
        .map(|n| {
            let s = design.slot(n);
            let mean = link.received_power(scheme, &s) - link.noise_mw;
            let q = model
                .slot_laws(s.q_s, s.q_j)
                .received_power_quantile_mw(scheme, s.p_s, s.p_j, levels[n]);
            if q > 0.0 {
                (mean / q).max(1.0)
            } else {
                f64::INFINITY
            }
        })
        .collect()
}

/// Refuse a plan that cannot reach the EH target: the key, the target and the smallest target
/// this planner reaches on the mission.
fn unreachable_eh(
    planning: &Planning,
    model: &OutageModel,
    scheme: Scheme,
    smallest_share: f64,
) -> Infeasible {
    eh_refusal(
        planning,
        model,
        scheme,
        smallest_share,
        &format!("each slot's floor with all power to the harvester, plus {EH_FLOOR_SLACK}, on the nominal plan's routes and powers"),
    )
}

/// The refusal of an EH target (the outage planners'): the key, the target and the smallest
/// target the planner reaches, `smallest_share` (a planned share) over `1 - margin` rounded up
/// to the 4 decimals shown (so that the value shown is itself reached), and `why`.
pub(super) fn eh_refusal(
    planning: &Planning,
    model: &OutageModel,
    scheme: Scheme,
    smallest_share: f64,
    why: &str,
) -> Infeasible {
    let t = &planning.mission.planner.targets;
    let smallest = ((smallest_share / (1.0 - t.outage_margin) * 1e4).ceil() / 1e4).min(1.0);
    let floor = super::eh_floor::eh_outage_floor(planning, model, scheme);
    let physics = match t.eh_outage_max {
        Some(target) if floor > target => format!(
            "no plan can: even at peak power in every slot, each UAV at its reachable point nearest D, the EH outage is at least {floor:.4}"
        ),
        _ => format!(
            "the floor under every plan, at peak power in every slot with each UAV at its reachable point nearest D, is {floor:.4}: a better plan may exist"
        ),
    };
    let at = InputError::new(
        planning.mission.origin(),
        "planner.eh_outage_max",
        t.eh_outage_max.map(|x| x.to_string()).unwrap_or_default(),
        format!(
            "{scheme} cannot reach this EH outage on this mission: the smallest target this planner reaches is {smallest} ({why}, and the {} margin); {physics}",
            t.outage_margin
        ),
    );
    Infeasible {
        at,
        reachable: Some(smallest),
    }
}

/// The status of an outage planner's plan, which says how its design was made: the nominal
/// plan's own, or a fixed climb's (unless a solver failed in it). `status` is the run's.
pub(super) fn candidate_status(nominal: bool, status: PlanStatus) -> PlanStatus {
    match (nominal, status) {
        (true, s) => s,
        (false, PlanStatus::SolverFailure) => PlanStatus::SolverFailure,
        (false, _) => PlanStatus::FixedIterations,
    }
}

/// D1, the climb from `d0` at `planning`'s gains, with its exact codes at its own EH levels
/// (its floors differ from D0's); `None` when its floors cannot reach the EH target (D0's
/// can: checked before) or it did not move.
fn outage_planned(
    planning: &Planning,
    model: &OutageModel,
    scheme: Scheme,
    d0: &Design,
    started: std::time::Instant,
) -> crate::error::Result<Option<(ExactPlan, PlannerRun)>> {
    let targets = planning.mission.planner.targets;
    let start = vec![("nominal plan".into(), d0.clone())];
    let (d1, run) = eh_aware::plan_from(planning, scheme, start, OUTAGE_CLIMB, started)?;
    if d1 == *d0 {
        return Ok(None);
    }
    let levels = match Levels::of(&targets).eh {
        Some(share) => match levels_for_share(&eh_floors(model, scheme, &d1), share) {
            Ok(l) => l,
            Err(_) => return Ok(None),
        },
        None => vec![1.0; d1.slots()],
    };
    Ok(Some((
        exact_codes(model, &targets, scheme, &d1, &levels),
        run,
    )))
}

/// Plan `scheme` on the nominal planning's mission with its outage targets (module docs); the
/// plan's method is `eh-aware`.
pub(crate) fn plan(nominal: &Planning, scheme: Scheme) -> crate::error::Result<SchemePlan> {
    let started = std::time::Instant::now();
    let mission = nominal.mission;
    let targets = mission.planner.targets;
    let levels = Levels::of(&targets);
    let model = OutageModel::new(mission, &nominal.link, ChannelMode::Stochastic);
    let (d0, nominal_run) = eh_aware::plan(nominal, scheme)?;
    let n = d0.slots();
    let eh_levels = match levels.eh {
        Some(share) => levels_for_share(&eh_floors(&model, scheme, &d0), share)
            .map_err(|smallest| unreachable_eh(nominal, &model, scheme, smallest))?,
        None => vec![1.0; n],
    };
    let factors = match levels.eh {
        Some(_) => harvest_factors(&model, scheme, &d0, &eh_levels),
        None => vec![1.0; n],
    };
    // D1 at the planned levels, beside D0's exact codes and the back-off baseline (the rest
    // of the pool; each is deterministic, so the triple is too).
    let climb = |at: &Levels| {
        let gains = OutageGains::new(nominal, &model.channel, scheme, at, factors.clone());
        outage_planned(
            &nominal.with_model(Arc::new(gains)),
            &model,
            scheme,
            &d0,
            started,
        )
    };
    let (planned_d1, (nominal_codes, backoff)) = rayon::join(
        || climb(&levels),
        || {
            (
                exact_codes(&model, &targets, scheme, &d0, &eh_levels),
                backoff_codes(&model, &targets, scheme, &d0).reliability,
            )
        },
    );
    // Targets are ceilings: where D0's codes stop below a planned level, D1 is also planned at
    // the level they reach (a loose target is not planned as if its codes sat at it).
    let reached = levels.reached_by(&nominal_codes.reliability);
    let reached_d1 = if reached == levels {
        None
    } else {
        climb(&reached)?
    };
    // The one that delivers more (D0 on a tie, then the planned levels' D1).
    let mut candidate = ("nominal", nominal_codes, nominal_run.clone());
    for (p, run) in [planned_d1?, reached_d1].into_iter().flatten() {
        if p.reliability.delivered_asr_bps_hz > candidate.1.reliability.delivered_asr_bps_hz {
            candidate = ("outage-planned", p, run);
        }
    }
    let (candidate, mut best, run) = candidate;
    best.reliability.candidate = candidate.to_string();
    best.reliability.backoff_delivered_asr_bps_hz = backoff.delivered_asr_bps_hz;
    best.reliability.backoff_eh_outage = backoff.eh_outage;
    let status = candidate_status(candidate == "nominal", run.status);
    let run = PlannerRun {
        status,
        plan_seconds: started.elapsed().as_secs_f64(),
        ..run
    };
    let mut plan = SchemePlan::from_design(
        mission,
        &nominal.link,
        scheme,
        Method::EhAware,
        best.design,
        run,
    );
    plan.codeword_rate_bps_hz = best.codes.iter().map(|c| c.codeword_bps_hz).collect();
    plan.secrecy_rate_bps_hz = best.codes.iter().map(|c| c.secrecy_bps_hz).collect();
    plan.reliability = Some(best.reliability);
    Ok(plan)
}
