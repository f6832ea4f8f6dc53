//! A floor under the EH outage of every plan of a mission (docs/outage.md, "The EH floor"):
//! what no planner, however good, can go below. It tells a user whose EH target is refused
//! whether the mission's physics or the planner stands in the way.
//!
//! A slot's EH outage `P(Phi((1 - zeta) C) < Psi_H)` can only fall as zeta falls to 0 and as
//! either power rises to its peak (`C = P_S h_SD + P_J h_JD + N0` grows with both). Each link's
//! gain is the mixture `w Rician(s_L) + (1 - w) Exp(s_N)` of [`GainLaw`]: for fixed weights the
//! outage of each pair of components falls as either scale rises, and the scales rise as the
//! UAV nears D, so they are at most their values at the nearest distance the UAV can reach in
//! the slot. The outage is bilinear in the two LoS weights, each of which lies between its
//! values at the nearest and the farthest reachable distances: its least value over that box
//! is at a corner. So, with every UAV's distance to D bounded below by
//! `r_lo = max(||start - w_D|| - n d, ||end - w_D|| - (N - n) d, 0)` and above by
//! `r_hi = min(R_tilde, ||start - w_D|| + n d, ||end - w_D|| + (N - n) d)` (the reachable set of
//! `bound::geometry::Region::reachable`, slot `n` of `N`, step `d`), the floor of slot `n` is
//! the least of the four corners' outages at peak powers, zeta = 0, and the scales at `r_lo`.
//! The average over the slots bounds the plan's EH outage share from below, in fixed-rate and
//! in feedback mode alike.

use super::context::Planning;
use crate::channel::outage::{GainLaw, OutageModel, SlotLaws};
use crate::geom::Vec2;
use crate::link::Scheme;
use crate::mission::Uav;

/// The floor under the EH outage share `(1/N) sum_n P(E_H[n] < Psi_H)` of every feasible plan
/// of `scheme` on the planning's mission (see the module docs), with the outage laws of
/// `model` (the planner's, of the simulator's stochastic channel).
pub fn eh_outage_floor(planning: &Planning, model: &OutageModel, scheme: Scheme) -> f64 {
    let n = planning.mission.time.slots;
    let total: f64 = (0..n)
        .map(|slot| slot_floor(planning, model, scheme, slot))
        .sum();
    total / n as f64
}

/// Slot `slot`'s floor: the least over the LoS-weight box's corners of the EH outage at peak
/// powers, zeta = 0, with each link's scales at its nearest reachable distance.
fn slot_floor(planning: &Planning, model: &OutageModel, scheme: Scheme, slot: usize) -> f64 {
    let mission = planning.mission;
    let source = reach(planning, &mission.source, slot);
    let jammer = reach(planning, &mission.jammer, slot);
    let corners = |(lo, hi): (f64, f64)| {
        let ch = &model.channel;
        let (near, far) = (
            model.link.squared_distance_at(lo),
            model.link.squared_distance_at(hi),
        );
        [ch.los_probability_at(near), ch.los_probability_at(far)].map(|w| (near, w))
    };
    let p_j = if scheme.has_jammer() {
        mission.jammer.peak_power_mw
    } else {
        0.0
    };
    let mut floor = f64::INFINITY;
    for (d2_s, w_s) in corners(source) {
        for (d2_j, w_j) in corners(jammer) {
            let laws = SlotLaws {
                link: model.link,
                source_destination: GainLaw::with_los_weight(&model.channel, d2_s, w_s),
                jammer_destination: GainLaw::with_los_weight(&model.channel, d2_j, w_j),
            };
            let outage = laws.eh_outage(scheme, mission.source.peak_power_mw, p_j, 0.0);
            floor = floor.min(outage);
        }
    }
    floor
}

/// The horizontal distances to D between which `uav` can be in slot `slot` (0-based): a lower
/// bound of the nearest and an upper bound of the farthest (see the module docs).
fn reach(planning: &Planning, uav: &Uav, slot: usize) -> (f64, f64) {
    let mission = planning.mission;
    let g = &mission.geometry;
    let step = mission.step();
    let n = mission.time.slots;
    let from = |site: Vec2| (site - g.destination).norm();
    let (to_start, to_end) = (from(uav.start), from(uav.end));
    let (out, back) = (slot as f64 * step, (n - slot) as f64 * step);
    let lo = (to_start - out).max(to_end - back).max(0.0);
    let hi = g.zone_radius.min(to_start + out).min(to_end + back);
    (lo, hi.max(lo))
}
