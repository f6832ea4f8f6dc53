//! Fly-through values computed by hand (numbers from the formulas of docs/model.md section 4,
//! evaluated separately with N0 = 1e-4 mW, eta = 0.7, Psi_H = 0.01 mW, alpha = 2.5, H = 1.5).

use super::mission_with;
use rand::rngs::ChaCha8Rng;
use rand::SeedableRng;
use uavsim::channel::{Channel, ChannelMode};
use uavsim::geom::Vec2;
use uavsim::link::RateModel;
use uavsim::link::{Scheme, SlotDesign, WiretapCode};
use uavsim::mission::Method;
use uavsim::plan::plan_scheme;
use uavsim::sim::flight::LinkLos;
use uavsim::sim::flight::{evaluate_slot, Flight, RealisedGains};

/// A transmitting code (adaptive rates look only at whether the source transmits).
const ON: WiretapCode = WiretapCode {
    codeword_bps_hz: 1.0,
    secrecy_bps_hz: 1.0,
};
/// A silent code: the source only feeds the harvester.
const OFF: WiretapCode = WiretapCode {
    codeword_bps_hz: 0.0,
    secrecy_bps_hz: 0.0,
};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + b.abs())
}

#[test]
fn one_slot_from_realised_gains() {
    let m = mission_with(&[]);
    let link = m.link_model();
    let s = SlotDesign {
        p_s: 1.0,
        p_j: 0.5,
        zeta: 0.6,
        q_s: Vec2::new(0.0, 0.0),
        q_j: Vec2::new(1.0, 0.0),
    };
    let los = LinkLos {
        source_destination: true,
        jammer_destination: false,
        source_eve: true,
        jammer_eve: false,
    };
    let gains = RealisedGains {
        source_destination: 0.02,
        jammer_destination: 0.01,
        source_eve: 0.03,
        jammer_eve: 0.005,
        los,
        ..Default::default()
    };
    // GJT: I_M = log2(1 + 0.6*0.02 / (0.6*0.5*0.01 + 1e-4)), I_E = log2(1 + 0.03 / (0.5*0.005
    // + 1e-4)) > I_M: a secrecy outage, the slot counts 0.
    let f = evaluate_slot(&link, Scheme::Gjt, 4, &s, &gains, &ON, RateModel::Adaptive);
    assert_eq!(f.slot, 4);
    assert!(
        close(f.main_bps_hz, 2.2842084289382036),
        "{}",
        f.main_bps_hz
    );
    assert!(close(f.eve_bps_hz, 3.6482884360899854), "{}", f.eve_bps_hz);
    assert_eq!(f.secrecy_bps_hz, 0.0);
    // E_H = 0.7 * 0.4 * (0.02 + 0.5*0.01 + 1e-4).
    assert!(close(f.harvested_mw, 0.007028), "{}", f.harvested_mw);
    assert_eq!(f.los, los);
    // FUJ: the jamming is cancelled at D: I_M = log2(1 + 0.6*0.02/1e-4) = log2(121).
    let f = evaluate_slot(&link, Scheme::Fuj, 0, &s, &gains, &ON, RateModel::Adaptive);
    assert!(close(f.main_bps_hz, 6.918863237274595));
    assert!(
        close(f.secrecy_bps_hz, 3.270574801184609),
        "{}",
        f.secrecy_bps_hz
    );
    assert!(close(f.harvested_mw, 0.007028));
    // Not transmitting: the same rates, secrecy 0.
    let f = evaluate_slot(&link, Scheme::Fuj, 0, &s, &gains, &OFF, RateModel::Adaptive);
    assert_eq!(f.secrecy_bps_hz, 0.0);
    assert!(!f.transmitting);
    // WoJ: the jammer is silent (its power is ignored): I_E = log2(1 + 0.03/1e-4),
    // E_H = 0.28 * (0.02 + 1e-4).
    let f = evaluate_slot(&link, Scheme::Woj, 0, &s, &gains, &ON, RateModel::Adaptive);
    assert!(close(f.eve_bps_hz, 8.233619676759702));
    assert!(close(f.harvested_mw, 0.005628));
}

#[test]
fn fixed_rates_deliver_r_s_or_nothing() {
    // The slot of `one_slot_from_realised_gains`, FUJ: I_M = log2(121) = 6.9189,
    // I_E = log2(1 + 0.03 / (0.5 * 0.005 + 1e-4)) = 3.6483.
    let m = mission_with(&[]);
    let link = m.link_model();
    let s = SlotDesign {
        p_s: 1.0,
        p_j: 0.5,
        zeta: 0.6,
        q_s: Vec2::new(0.0, 0.0),
        q_j: Vec2::new(1.0, 0.0),
    };
    let gains = RealisedGains {
        source_destination: 0.02,
        jammer_destination: 0.01,
        source_eve: 0.03,
        jammer_eve: 0.005,
        los: LinkLos {
            source_destination: true,
            jammer_destination: true,
            source_eve: true,
            jammer_eve: true,
        },
        ..Default::default()
    };
    let fly = |r_b: f64, r_s: f64| {
        let code = WiretapCode {
            codeword_bps_hz: r_b,
            secrecy_bps_hz: r_s,
        };
        evaluate_slot(&link, Scheme::Fuj, 0, &s, &gains, &code, RateModel::Fixed)
    };
    // R_B = 6 <= I_M, redundancy 4 >= I_E: R_S = 2 delivered.
    let f = fly(6.0, 2.0);
    assert!(!f.connection_outage && !f.secrecy_outage);
    assert_eq!(f.secrecy_bps_hz, 2.0);
    // R_B = 7 > I_M: D cannot decode.
    let f = fly(7.0, 2.0);
    assert!(f.connection_outage && !f.secrecy_outage);
    assert_eq!(f.secrecy_bps_hz, 0.0);
    // Redundancy 3 < I_E: the secret leaks.
    let f = fly(6.0, 3.0);
    assert!(!f.connection_outage && f.secrecy_outage);
    assert_eq!(f.secrecy_bps_hz, 0.0);
    // R_S = 0: the source does not transmit, no outage is counted.
    let f = fly(7.0, 0.0);
    assert!(!f.transmitting && !f.connection_outage && !f.secrecy_outage);
    // Adaptive rates never miss D, and leak only when I_E >= I_M.
    let code = WiretapCode {
        codeword_bps_hz: 7.0,
        secrecy_bps_hz: 3.0,
    };
    let f = evaluate_slot(
        &link,
        Scheme::Fuj,
        0,
        &s,
        &gains,
        &code,
        RateModel::Adaptive,
    );
    assert!(!f.connection_outage && !f.secrecy_outage);
    assert!(close(f.secrecy_bps_hz, 3.270574801184609));
}

#[test]
fn realised_gain_is_beta0_excess_path_fading() {
    let m = mission_with(&[]);
    let ch = Channel::new(&m, ChannelMode::Stochastic);
    let d2: f64 = 15.25;
    let path = ch.path_gain(d2);
    assert!(close(path, 15.25f64.powf(-1.25)));
    assert!(close(ch.gain(true, path, 0.8), ch.beta0 * path * 0.8));
    // kappa = -20 dB on the paper mission.
    assert!(close(
        ch.gain(false, path, 0.8),
        ch.beta0 * 0.01 * path * 0.8
    ));
}

#[test]
fn first_baseline_slot_under_the_average_channel() {
    // FUJ baseline, slot 1: S at (-3, 2), J at (-3, -2), P_S = P_J = 0.5, d2_SD = d2_JD =
    // 9 + 4 + 2.25 = 15.25, g = 15.25^-1.25 = 0.033182774475066436, zeta = 1 - 0.01 /
    // (0.7 (0.5 g + 0.5 g + 1e-4)) = 0.5707775415052513. E at w_E_hat = (1.875, 0):
    // d2_SE = d2_JE = 4.875^2 + 4 + 2.25 = 30.015625.
    let m = mission_with(&["planner.method=\"baseline\""]);
    let plan = plan_scheme(&m, Scheme::Fuj, Method::Baseline).unwrap();
    assert!(close(plan.design.zeta()[0], 0.5707775415052513));
    let flight = Flight::of_plan(
        &m,
        &plan,
        RateModel::Adaptive,
        Channel::new(&m, ChannelMode::Average),
    );
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let slots = flight.fly(m.geometry.eve_estimate.unwrap(), &mut rng);
    let f = slots[0];
    // I_M = log2(1 + zeta 0.5 g / 1e-4), I_E = log2(1 + 0.5 g_E / (0.5 g_E + 1e-4)).
    assert!(close(f.main_bps_hz, 6.580445695635281), "{}", f.main_bps_hz);
    assert!(close(f.eve_bps_hz, 0.9899698437812193), "{}", f.eve_bps_hz);
    assert!(f.transmitting);
    assert!(
        close(f.secrecy_bps_hz, 5.590475851854062),
        "{}",
        f.secrecy_bps_hz
    );
    // EH tight: exactly Psi_H.
    assert!(close(f.harvested_mw, 0.01), "{}", f.harvested_mw);
}

#[test]
fn stochastic_channel_without_loss_or_fading_is_the_average_channel() {
    // kappa = 0 dB and no fading: LoS draws change nothing, beta0 = beta_bar.
    let m = mission_with(&[
        "planner.method=\"baseline\"",
        "channel.nlos_excess_db=0.0",
        "channel.small_scale=\"none\"",
    ]);
    for &scheme in Scheme::all() {
        let plan = plan_scheme(&m, scheme, Method::Baseline).unwrap();
        let sto = Flight::of_plan(
            &m,
            &plan,
            RateModel::Adaptive,
            Channel::new(&m, ChannelMode::Stochastic),
        );
        let avg = Flight::of_plan(
            &m,
            &plan,
            RateModel::Adaptive,
            Channel::new(&m, ChannelMode::Average),
        );
        let a = sto.flown_run(11, 3);
        let b = avg.flown_run(11, 3);
        assert_eq!(a.eve_position, b.eve_position);
        let mut nlos = 0;
        for (x, y) in a.slots.iter().zip(&b.slots) {
            assert!(close(x.main_bps_hz, y.main_bps_hz));
            assert!(close(x.eve_bps_hz, y.eve_bps_hz));
            assert!(close(x.harvested_mw, y.harvested_mw));
            nlos += (!x.los.source_destination) as usize + (!x.los.source_eve) as usize;
        }
        // The stochastic run did draw NLoS links.
        assert!(nlos > 0);
    }
}
