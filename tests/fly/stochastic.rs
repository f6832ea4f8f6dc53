//! The stochastic fly-through's mean gains: quantities linear in the realised gains average,
//! over runs, to `beta0 (P_LoS + kappa (1 - P_LoS)) d2^(-alpha/2)` per link at the slot's own
//! elevation (fading has unit mean). Checked within 5 standard errors in every slot, so a link
//! wired to the wrong distance, elevation, excess loss or beta0 fails.

use super::{mission_with, reference_los_probability};
use uavsim::channel::{Channel, ChannelMode};
use uavsim::geom::Vec2;
use uavsim::link::RateModel;
use uavsim::link::Scheme;
use uavsim::mission::Method;
use uavsim::mission::Mission;
use uavsim::plan::plan_scheme;
use uavsim::sim::flight::{run_rng, Flight};

/// Expected realised gain of a link from a UAV at `q` to a ground point `w`.
fn expected_gain(m: &Mission, beta0: f64, q: Vec2, w: Vec2) -> f64 {
    let h = m.geometry.altitude;
    let d2 = (q - w).norm_squared() + h * h;
    let p = reference_los_probability(m.channel.los_a, m.channel.los_b, h, d2.sqrt());
    let kappa = 10f64.powf(-m.channel.nlos_excess_db / 10.0);
    beta0 * (p + kappa * (1.0 - p)) * d2.powf(-m.link.path_loss_exponent / 2.0)
}

/// Per-slot mean and standard error of `f(slot record)` over `runs` runs at a fixed `eve`.
fn slot_means(
    flight: &Flight,
    eve: Vec2,
    runs: usize,
    f: impl Fn(&uavsim::sim::flight::FlownSlot) -> f64,
) -> Vec<(f64, f64)> {
    let n = flight.slots();
    let (mut s1, mut s2) = (vec![0.0; n], vec![0.0; n]);
    for r in 0..runs {
        for s in flight.fly(eve, &mut run_rng(77, r)) {
            let v = f(&s);
            s1[s.slot] += v;
            s2[s.slot] += v * v;
        }
    }
    let k = runs as f64;
    (0..n)
        .map(|i| {
            let mean = s1[i] / k;
            let var = (s2[i] / k - mean * mean).max(0.0) * k / (k - 1.0);
            (mean, (var / k).sqrt())
        })
        .collect()
}

#[test]
fn harvested_power_and_link_gains_average_to_their_expected_values() {
    let m = mission_with(&["planner.method=\"baseline\""]);
    let link = m.link_model();
    let ch = Channel::new(&m, ChannelMode::Stochastic);
    let eve = m.geometry.eve_estimate.unwrap() + Vec2::new(0.0, m.geometry.eve_radius.unwrap());
    let runs = 4000;

    // Harvested power (GJT: S and J both feed D).
    let plan = plan_scheme(&m, Scheme::Gjt, Method::Baseline).unwrap();
    let flight = Flight::of_plan(&m, &plan, RateModel::Adaptive, ch);
    let d = &plan.design;
    let means = slot_means(&flight, eve, runs, |s| s.harvested_mw);
    for (n, (mean, se)) in means.iter().enumerate() {
        let g_sd = expected_gain(&m, ch.beta0, d.q_s()[n], link.destination);
        let g_jd = expected_gain(&m, ch.beta0, d.q_j()[n], link.destination);
        let expected = link
            .harvester
            .linear_efficiency()
            .expect("linear harvester")
            * (1.0 - d.zeta()[n])
            * (d.p_s_mw()[n] * g_sd + d.p_j_mw()[n] * g_jd + link.noise_mw);
        assert!(
            (mean - expected).abs() <= 5.0 * se,
            "slot {n}: mean harvested {mean} vs expected {expected} (se {se})"
        );
    }

    // WoJ: I_E = log2(1 + P_S h_SE / N0) and I_M = log2(1 + zeta P_S h_SD / N0) give back the
    // realised S-E (at the true eavesdropper) and S-D gains.
    let plan = plan_scheme(&m, Scheme::Woj, Method::Baseline).unwrap();
    let flight = Flight::of_plan(&m, &plan, RateModel::Adaptive, ch);
    let d = &plan.design;
    let n0 = link.noise_mw;
    let se_gain = slot_means(&flight, eve, runs, |s| {
        (s.eve_bps_hz.exp2() - 1.0) * n0 / d.p_s_mw()[s.slot]
    });
    let sd_gain = slot_means(&flight, eve, runs, |s| {
        (s.main_bps_hz.exp2() - 1.0) * n0 / (d.zeta()[s.slot] * d.p_s_mw()[s.slot])
    });
    for n in 0..d.slots() {
        let expected_se = expected_gain(&m, ch.beta0, d.q_s()[n], eve);
        let (mean, se) = se_gain[n];
        assert!(
            (mean - expected_se).abs() <= 5.0 * se,
            "slot {n}: mean S-E gain {mean} vs expected {expected_se} (se {se})"
        );
        if d.zeta()[n] > 0.0 {
            let expected_sd = expected_gain(&m, ch.beta0, d.q_s()[n], link.destination);
            let (mean, se) = sd_gain[n];
            assert!(
                (mean - expected_sd).abs() <= 5.0 * se,
                "slot {n}: mean S-D gain {mean} vs expected {expected_sd} (se {se})"
            );
        }
    }
}
