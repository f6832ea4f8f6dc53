//! Degenerate channels and designs: the average channel (one point mass, the link model's
//! mean-channel values exactly), fading `none` (two point masses), zero powers, zeta = 0, and
//! the inverse thresholds of the link model against its forward formulas.

use super::rates::test_slot;
use super::{fly_slot, mission_with, one_slot_flight, rng, stochastic, within_4_se, DRAWS};
use uavsim::channel::outage::{GainLaw, OutageModel, WorstEve};
use uavsim::channel::{Channel, ChannelMode};
use uavsim::link::{Scheme, SlotDesign};

fn average_model() -> OutageModel {
    let m = mission_with(&[]);
    OutageModel {
        link: m.link_model(),
        channel: Channel::new(&m, ChannelMode::Average),
    }
}

#[test]
fn average_channel_gives_the_link_models_mean_values() {
    let om = average_model();
    let s = test_slot();
    let link = om.link;
    let d2 = link.squared_distance_at((s.q_s - link.destination).norm());
    let law = GainLaw::new(&om.channel, d2);
    let mean = link.mean_gain_for_squared_distance(d2);
    assert!(law.is_discrete());
    for p in [1e-9, 0.05, 0.5, 1.0] {
        assert_eq!(law.quantile(p), mean, "quantile({p})");
    }
    assert_eq!(
        (law.below(mean), law.cdf(mean), law.ccdf(mean)),
        (0.0, 1.0, 0.0)
    );
    let laws = om.slot_laws(s.q_s, s.q_j);
    let worst = WorstEve::new(&link, &om.channel, s.q_s, s.q_j);
    for &scheme in Scheme::all() {
        let (p_s, p_j, zeta) = (s.p_s, s.p_j, s.zeta);
        let main = link.main_rate(scheme, &s);
        let r = laws.connection_rate_quantile(scheme, p_s, p_j, zeta, 0.05);
        assert!(
            (r - main).abs() <= 1e-12 * main,
            "{scheme}: {r} vs I_M {main}"
        );
        assert_eq!(
            laws.connection_outage(scheme, p_s, p_j, zeta, main * (1.0 - 1e-9)),
            0.0
        );
        assert_eq!(
            laws.connection_outage(scheme, p_s, p_j, zeta, main * (1.0 + 1e-9)),
            1.0
        );
        // The worst-point bound is the link model's worst-case bound I_E_max.
        let bound = link.worst_case_eve_rate(scheme, &s);
        let r_e = worst.rate_quantile(scheme, p_s, p_j, 0.05);
        assert!(
            (r_e - bound).abs() <= 1e-12 * bound,
            "{scheme}: {r_e} vs I_E_max {bound}"
        );
        assert_eq!(
            worst
                .outage(scheme, p_s, p_j, bound * (1.0 + 1e-9))
                .probability,
            0.0
        );
        assert_eq!(
            worst
                .outage(scheme, p_s, p_j, bound * (1.0 - 1e-9))
                .probability,
            1.0
        );
        // EH: zeta just below the EH-tight PSR never fails, just above always does.
        let tight = link.eh_tight_psr(scheme, &s);
        assert_eq!(laws.eh_outage(scheme, p_s, p_j, tight - 1e-9), 0.0);
        assert_eq!(laws.eh_outage(scheme, p_s, p_j, tight + 1e-9), 1.0);
        let received = link.received_power(scheme, &s) - link.noise_mw;
        let q = laws.received_power_quantile_mw(scheme, p_s, p_j, 0.05);
        assert!(
            (q - received).abs() <= 1e-12 * received,
            "{scheme}: {q} vs {received}"
        );
    }
}

#[test]
fn no_fading_gives_two_point_masses_as_drawn() {
    let m = mission_with(&["channel.small_scale=\"none\""]);
    let om = OutageModel {
        link: m.link_model(),
        channel: stochastic(&m),
    };
    let s = test_slot();
    let laws = om.slot_laws(s.q_s, s.q_j);
    let sd = laws.source_destination;
    assert!(sd.is_discrete());
    let atoms = sd.atoms();
    assert_eq!(atoms.len(), 2);
    let p_nlos = atoms[0].1;
    assert_eq!(sd.quantile(0.5 * p_nlos), atoms[0].0);
    assert_eq!(sd.quantile(p_nlos + 1e-9), atoms[1].0);
    let mut g = rng(4000);
    let w_e = om.link.eves[0].estimate;
    for &scheme in Scheme::all() {
        let flight = one_slot_flight(&m, om.channel, scheme, &s);
        let flown: Vec<_> = (0..DRAWS).map(|_| fly_slot(&flight, w_e, &mut g)).collect();
        for eps in [0.05, 0.5, 0.9] {
            let r = laws.connection_rate_quantile(scheme, s.p_s, s.p_j, s.zeta, eps);
            let exact_below = laws.connection_outage(scheme, s.p_s, s.p_j, s.zeta, r);
            assert!(
                exact_below <= eps,
                "{scheme}: outage at the quantile {exact_below} > {eps}"
            );
            let at_most = flown.iter().filter(|f| f.main_bps_hz <= r).count() as f64 / DRAWS as f64;
            let below = flown.iter().filter(|f| f.main_bps_hz < r).count() as f64 / DRAWS as f64;
            assert!(
                within_4_se(below, exact_below, DRAWS),
                "{scheme}: {below} vs {exact_below}"
            );
            assert!(
                at_most + 4.0 / (DRAWS as f64).sqrt() >= eps,
                "{scheme}: P(C <= q) {at_most} < {eps}"
            );
        }
        let eh = laws.eh_outage(scheme, s.p_s, s.p_j, s.zeta);
        let emp = flown
            .iter()
            .filter(|f| f.harvested_mw < om.link.eh_threshold_mw)
            .count() as f64
            / DRAWS as f64;
        assert!(
            within_4_se(emp, eh, DRAWS),
            "{scheme}: EH {eh} vs flown {emp}"
        );
    }
}

#[test]
fn zero_powers_and_zero_zeta() {
    let m = mission_with(&[]);
    let om = OutageModel {
        link: m.link_model(),
        channel: stochastic(&m),
    };
    let s = test_slot();
    let laws = om.slot_laws(s.q_s, s.q_j);
    let eve = om.eve_laws_at(s.q_s, s.q_j, om.link.eves[0].estimate);
    for &scheme in Scheme::all() {
        // No source power: C_M = C_E = 0.
        assert_eq!(laws.connection_outage(scheme, 0.0, s.p_j, s.zeta, 0.1), 1.0);
        assert_eq!(
            laws.connection_rate_quantile(scheme, 0.0, s.p_j, s.zeta, 0.05),
            0.0
        );
        assert_eq!(eve.outage(scheme, 0.0, s.p_j, 0.0), 0.0);
        assert_eq!(eve.rate_quantile(scheme, 0.0, s.p_j, 0.05), 0.0);
        // zeta = 0: nothing reaches the decoder.
        assert_eq!(laws.connection_outage(scheme, s.p_s, s.p_j, 0.0, 1e-6), 1.0);
        assert_eq!(
            laws.connection_rate_quantile(scheme, s.p_s, s.p_j, 0.0, 0.5),
            0.0
        );
        // zeta = 1: nothing reaches the harvester.
        assert_eq!(laws.eh_outage(scheme, s.p_s, s.p_j, 1.0), 1.0);
        // zeta = 0 EH outage is P(received signal < Psi_H / eta - N0).
        let needed = om.link.eh_power_needed_mw();
        let via_threshold = laws.harvest_below(scheme, s.p_s, s.p_j, 0.0, om.link.eh_threshold_mw);
        assert_eq!(laws.eh_outage(scheme, s.p_s, s.p_j, 0.0), via_threshold);
        let q = laws.received_power_quantile_mw(scheme, s.p_s, s.p_j, via_threshold);
        assert!((q / needed - 1.0).abs() < 1e-9, "{scheme}: {q} vs {needed}");
    }
    // GJT without jamming is FUJ.
    let (a, b) = (
        laws.connection_rate_quantile(Scheme::Gjt, s.p_s, 0.0, s.zeta, 0.05),
        laws.connection_rate_quantile(Scheme::Fuj, s.p_s, 0.0, s.zeta, 0.05),
    );
    assert_eq!(a, b);
    // Only the jammer powers D: EH outage from the J-D law alone.
    let only_j = laws.harvest_below(Scheme::Fuj, 0.0, 1.0, 0.0, om.link.eh_threshold_mw);
    assert_eq!(
        only_j,
        laws.jammer_destination.below(om.link.eh_power_needed_mw())
    );
}

#[test]
fn inverse_thresholds_invert_the_forward_formulas() {
    let link = mission_with(&[]).link_model();
    let s = SlotDesign {
        p_s: 0.7,
        p_j: 1.3,
        zeta: 0.4,
        ..test_slot()
    };
    for &scheme in Scheme::all() {
        for (rate, other) in [(0.5, 0.02), (3.0, 0.3), (9.0, 1e-3)] {
            let t = link.main_outage_threshold(scheme, s.p_s, s.p_j, s.zeta, rate);
            let h = t.base + t.slope * other;
            let back = link.main_rate_from_gains(scheme, s.p_s, s.p_j, s.zeta, h, other);
            assert!(
                (back - rate).abs() < 1e-12 * rate,
                "{scheme} main: {back} vs {rate}"
            );
            let t = link.eve_outage_threshold(scheme, s.p_s, s.p_j, rate);
            let h = t.base + t.slope * other;
            let back = link.eve_rate_from_gains(scheme, s.p_s, s.p_j, h, other);
            assert!(
                (back - rate).abs() < 1e-12 * rate,
                "{scheme} eve: {back} vs {rate}"
            );
            let psi = 0.01 * rate;
            let t = link.harvest_outage_threshold(scheme, s.p_s, s.p_j, s.zeta, psi);
            let h = (t.needed_mw - t.jammer_mw * other) / t.source_mw;
            let back = link.harvested_from_gains(scheme, s.p_s, s.p_j, s.zeta, h, other);
            assert!(
                (back - psi).abs() < 1e-12 * psi,
                "{scheme} harvest: {back} vs {psi}"
            );
        }
    }
}
