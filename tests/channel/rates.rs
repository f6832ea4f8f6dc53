//! Rate and harvested-power laws of one slot against slots flown by the simulator's own code
//! (`Channel::draw_link` in the simulator's order, `fly::evaluate_slot`): connection outage and
//! rate quantiles, the eavesdropper at a point and uniform in the disc, EH outage and the
//! received-power quantile; five environments, K = 0 and 10 dB, every scheme.

use super::{environments, fly_slot, one_slot_flight, rng, stochastic, within_4_se, DRAWS};
use uavsim::channel::outage::OutageModel;
use uavsim::geom::Vec2;
use uavsim::link::{Scheme, SlotDesign};
use uavsim::mission::Mission;
use uavsim::sim::flight::draw_eve_position;

/// A slot with S near D and J between D and the disc (the paper mission's geometry).
pub fn test_slot() -> SlotDesign {
    SlotDesign {
        p_s: 1.0,
        p_j: 0.8,
        zeta: 0.5,
        q_s: Vec2::new(0.5, 1.0),
        q_j: Vec2::new(1.5, -1.0),
    }
}

fn model(m: &Mission) -> OutageModel {
    OutageModel {
        link: m.link_model(),
        channel: stochastic(m),
    }
}

fn share<T>(v: &[T], pred: impl Fn(&T) -> bool) -> f64 {
    v.iter().filter(|x| pred(x)).count() as f64 / v.len() as f64
}

#[test]
fn connection_eve_and_eh_laws_match_flown_slots() {
    for k_db in [0.0, 10.0] {
        for (e, (name, m)) in environments(k_db).into_iter().enumerate() {
            let om = model(&m);
            let link = om.link;
            let s = test_slot();
            let w_e = link.eves[0].estimate + Vec2::new(0.1, -0.15);
            let laws = om.slot_laws(s.q_s, s.q_j);
            let eve = om.eve_laws_at(s.q_s, s.q_j, w_e);
            for (k, scheme) in Scheme::all().iter().copied().enumerate() {
                let tag = 2000 + 100 * e as u64 + 10 * k as u64 + k_db as u64;
                let mut g = rng(tag);
                let flight = one_slot_flight(&m, om.channel, scheme, &s);
                let flown: Vec<_> = (0..DRAWS).map(|_| fly_slot(&flight, w_e, &mut g)).collect();
                let ctx = format!("{name} K={k_db} dB {scheme}");
                let (p_s, p_j, zeta) = (s.p_s, s.p_j, s.zeta);
                // Connection: at two quantiles and at the mean-channel rate.
                for (level, r) in [
                    (
                        Some(0.05),
                        laws.connection_rate_quantile(scheme, p_s, p_j, zeta, 0.05),
                    ),
                    (
                        Some(0.5),
                        laws.connection_rate_quantile(scheme, p_s, p_j, zeta, 0.5),
                    ),
                    (None, link.main_rate(scheme, &s)),
                ] {
                    let exact = laws.connection_outage(scheme, p_s, p_j, zeta, r);
                    if let Some(p) = level {
                        assert!(
                            (exact - p).abs() < 1e-8,
                            "{ctx}: outage at quantile {p}: {exact}"
                        );
                    }
                    let emp = share(&flown, |f| f.main_bps_hz < r);
                    assert!(
                        within_4_se(emp, exact, DRAWS),
                        "{ctx}: P(C_M < {r}) = {exact}, flown {emp}"
                    );
                }
                // The eavesdropper at w_e.
                for (level, r) in [
                    (Some(0.05), eve.rate_quantile(scheme, p_s, p_j, 0.05)),
                    (Some(0.5), eve.rate_quantile(scheme, p_s, p_j, 0.5)),
                    (None, link.eve_rate_at(scheme, &s, w_e)),
                ] {
                    let exact = eve.outage(scheme, p_s, p_j, r);
                    if let Some(p) = level {
                        assert!(
                            (exact - p).abs() < 1e-8,
                            "{ctx}: eve outage at quantile {p}: {exact}"
                        );
                    }
                    let emp = share(&flown, |f| f.eve_bps_hz > r);
                    assert!(
                        within_4_se(emp, exact, DRAWS),
                        "{ctx}: P(C_E > {r}) = {exact}, flown {emp}"
                    );
                }
                // EH outage at Psi_H, and the received power's 10 % quantile.
                let exact = laws.eh_outage(scheme, p_s, p_j, zeta);
                let emp = share(&flown, |f| f.harvested_mw < link.eh_threshold_mw);
                assert!(
                    within_4_se(emp, exact, DRAWS),
                    "{ctx}: EH outage {exact}, flown {emp}"
                );
                let q = laws.received_power_quantile_mw(scheme, p_s, p_j, 0.1);
                let eta = link
                    .harvester
                    .linear_efficiency()
                    .expect("linear harvester");
                let harvest_at_q = eta * (1.0 - zeta) * (q + link.noise_mw);
                let below = laws.harvest_below(scheme, p_s, p_j, zeta, harvest_at_q);
                assert!((below - 0.1).abs() < 1e-8, "{ctx}: P(S < q_0.1) = {below}");
                let emp = share(&flown, |f| f.harvested_mw < harvest_at_q);
                assert!(
                    within_4_se(emp, 0.1, DRAWS),
                    "{ctx}: received quantile {q}, flown {emp}"
                );
            }
        }
    }
}

#[test]
fn eavesdropper_uniform_in_the_disc_matches_flown_slots() {
    for k_db in [0.0, 10.0] {
        for (e, (name, m)) in environments(k_db).into_iter().enumerate() {
            let om = model(&m);
            let link = om.link;
            let s = test_slot();
            let worst = om.worst_eve(s.q_s, s.q_j);
            for scheme in [Scheme::Fuj, Scheme::Woj] {
                let ctx = format!("{name} K={k_db} dB {scheme}");
                let mut g = rng(3000 + 10 * e as u64 + k_db as u64);
                let flight = one_slot_flight(&m, om.channel, scheme, &s);
                let flown: Vec<_> = (0..DRAWS)
                    .map(|_| {
                        let w_e = draw_eve_position(&link, &mut g);
                        fly_slot(&flight, w_e, &mut g)
                    })
                    .collect();
                for r in [
                    worst.rate_quantile(scheme, s.p_s, s.p_j, 0.05),
                    link.eve_rate_at(scheme, &s, link.eves[0].estimate),
                ] {
                    let exact = om.eve_outage_uniform(scheme, &s, r);
                    let finer = om.eve_outage_uniform_with(scheme, &s, r, 3, 48);
                    assert!(
                        (exact - finer).abs() < 1e-8,
                        "{ctx}: disc rule {exact} vs finer {finer}"
                    );
                    let emp = share(&flown, |f| f.eve_bps_hz > r);
                    assert!(
                        within_4_se(emp, exact, DRAWS),
                        "{ctx}: uniform P(C_E > {r}) = {exact}, flown {emp}"
                    );
                    let bound = worst.outage(scheme, s.p_s, s.p_j, r).probability;
                    assert!(
                        exact <= bound + 1e-12,
                        "{ctx}: uniform {exact} above the worst-point bound {bound}"
                    );
                }
            }
        }
    }
}
