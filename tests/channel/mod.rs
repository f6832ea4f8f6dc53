//! The exact outage distributions (`uavsim::channel::outage`, `uavsim::channel::marcum`):
//! Marcum Q against independent high-precision values, the gain, rate and harvested-power laws
//! against Monte Carlo draws of the simulator's own channel code, the worst-point bound, and the
//! degenerate channels.

mod degenerate;
mod gains;
mod marcum;
mod rates;
mod worst;

use rand::rngs::ChaCha8Rng;
use rand::SeedableRng;
use uavsim::channel::{Channel, ChannelMode};
use uavsim::design::Design;
use uavsim::geom::Vec2;
use uavsim::link::{RateModel, Scheme, SlotDesign};
use uavsim::mission::Mission;
use uavsim::sim::flight::Flight;
use uavsim::sim::flight::FlownSlot;

pub use crate::fly::{mission_in, mission_with};

/// Monte Carlo sample size of every comparison (4 standard errors at p = 0.05 is 0.002).
pub const DRAWS: usize = 200_000;

/// The five test environments: the four Al-Hourani presets (kappa = -20 dB) and "urban without
/// excess loss" (kappa = 1: LoS and NLoS differ only in their fading, so neither dominates),
/// each at the Rician factor `k_db`.
pub fn environments(k_db: f64) -> Vec<(&'static str, Mission)> {
    let k = format!("channel.rician_k_db={k_db}");
    let mut out: Vec<(&'static str, Mission)> = ["suburban", "urban", "dense-urban", "high-rise"]
        .into_iter()
        .map(|env| (env, mission_in(env, &[&k])))
        .collect();
    out.push((
        "urban-kappa-1",
        mission_in("urban", &[&k, "channel.nlos_excess_db=0"]),
    ));
    out
}

/// `|p_hat - p| <= 4 sqrt(p (1 - p) / n) + 4 / n` (the last term for p near 0 or 1).
pub fn within_4_se(p_hat: f64, p: f64, n: usize) -> bool {
    let n = n as f64;
    (p_hat - p).abs() <= 4.0 * (p * (1.0 - p) / n).sqrt() + 4.0 / n
}

/// A one-slot flight of design `s`: the simulator's own fly-through (`Flight`), which draws
/// the four links S-D, J-D, S-E, J-E (each a LoS uniform then its fading) and evaluates them with
/// the link model.
pub fn one_slot_flight(m: &Mission, ch: Channel, scheme: Scheme, s: &SlotDesign) -> Flight {
    let design = Design::new(
        vec![s.p_s],
        vec![s.p_j],
        vec![s.zeta],
        vec![s.q_s],
        vec![s.q_j],
    );
    Flight::nominal(m, scheme, &design, RateModel::Adaptive, ch)
}

/// Fly `flight`'s one slot once with the eavesdropper at `eve`.
pub fn fly_slot(flight: &Flight, eve: Vec2, rng: &mut ChaCha8Rng) -> FlownSlot {
    let mut out = None;
    flight.fly_with(eve, rng, |slot| out = Some(slot));
    out.expect("a one-slot flight flies one slot")
}

/// A seeded generator for test `tag`.
pub fn rng(tag: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(0x0u64.wrapping_add(tag))
}

/// The stochastic channel of `m`.
pub fn stochastic(m: &Mission) -> Channel {
    Channel::new(m, ChannelMode::Stochastic)
}
