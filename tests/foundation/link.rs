//! Link-model values against an independent calculation.
//!
//! The expected numbers were computed separately in Python (plain `math`, written from docs/model.md
//! section 4, not from this crate) for the paper mission's constants: H = 1.5, alpha = 2.5,
//! N0 = 1e-4 mW, beta_bar = 1, eta = 0.7, Psi_H = 0.01 mW, w_D = (0, 0), w_E_hat = (1.875, 0),
//! R_E = 0.3. Working for case 1 (q_S = (0.5, 0.5), q_J = (1.5, -0.5), P_S = 1.2, P_J = 0.8,
//! zeta = 0.6):
//!   h_SD = (0.5^2 + 0.5^2 + 2.25)^(-1.25) = 2.75^(-1.25) = 0.282380129274
//!   h_JD = (1.5^2 + 0.5^2 + 2.25)^(-1.25) = 4.75^(-1.25) = 0.142604420447
//!   r_S = ||(0.5, 0.5) - (1.875, 0)|| - 0.3 = sqrt(1.890625 + 0.25) - 0.3 = 1.16308748884
//!   r_J = ||(1.5, -0.5) - (1.875, 0)|| + 0.3 = 0.625 + 0.3 = 0.925
//!   GJT I_M = log2(1 + 0.6*1.2*h_SD / (0.6*0.8*h_JD + 1e-4)) = 1.98765300644
//!   FUJ I_M = log2(1 + 0.6*1.2*h_SD / 1e-4) = 10.9902010842
//!   I_E_max = log2(1 + 1.2 (r_S^2+2.25)^(-1.25) / (0.8 (r_J^2+2.25)^(-1.25) + 1e-4)) = 1.16687825444
//!   E_H = 0.7*0.4*(1.2 h_SD + 0.8 h_JD + 1e-4) = 0.126851113616
//!   tight zeta = 1 - 0.01 / (0.7 (1.2 h_SD + 0.8 h_JD + 1e-4)) = 0.968466969773

use uavsim::geom::Vec2;
use uavsim::link::{LinkModel, Scheme, SlotDesign};
use uavsim::mission::Mission;
use uavsim::plan::Planning;

fn link() -> LinkModel {
    Mission::paper().link_model()
}

fn close(a: f64, b: f64) {
    assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{a} != {b}");
}

fn case1(p_j: f64) -> SlotDesign {
    SlotDesign {
        p_s: 1.2,
        p_j,
        zeta: 0.6,
        q_s: Vec2::new(0.5, 0.5),
        q_j: Vec2::new(1.5, -0.5),
    }
}

#[test]
fn gains_and_worst_case_distances_match_hand_calculation() {
    let l = link();
    let s = case1(0.8);
    close(l.gain_to_destination(s.q_s), 0.282380129274);
    close(l.gain_to_destination(s.q_j), 0.142604420447);
    let (r_s, r_j) = l.eves[0].worst_case_distances(s.q_s, s.q_j);
    close(r_s, 1.16308748884);
    close(r_j, 0.925);
}

#[test]
fn rates_match_hand_calculation_per_scheme() {
    let l = link();
    let s = case1(0.8);
    close(l.main_rate(Scheme::Gjt, &s), 1.98765300644);
    close(l.main_rate(Scheme::Fuj, &s), 10.9902010842);
    close(l.worst_case_eve_rate(Scheme::Gjt, &s), 1.16687825444);
    close(l.worst_case_eve_rate(Scheme::Fuj, &s), 1.16687825444);
    close(
        l.smooth_secrecy_rate(Scheme::Gjt, &s),
        1.98765300644 - 1.16687825444,
    );
    close(
        l.secrecy_rate(Scheme::Fuj, &s),
        10.9902010842 - 1.16687825444,
    );
    // WoJ: P_J = 0, so the eavesdropper sees no jamming: I_E = log2(1 + 1.2 g(r_S)/1e-4).
    let w = case1(0.0);
    close(l.main_rate(Scheme::Woj, &w), 10.9902010842);
    close(l.worst_case_eve_rate(Scheme::Woj, &w), 11.2399589613);
    // Negative secrecy is clipped to 0 in the true rate, kept in the smooth one.
    assert_eq!(l.secrecy_rate(Scheme::Woj, &w), 0.0);
    close(
        l.smooth_secrecy_rate(Scheme::Woj, &w),
        10.9902010842 - 11.2399589613,
    );
}

#[test]
fn harvested_power_and_tight_psr_match_hand_calculation() {
    let l = link();
    let s = case1(0.8);
    close(l.harvested_power(Scheme::Gjt, &s), 0.126851113616);
    close(l.harvested_power(Scheme::Fuj, &s), 0.126851113616);
    close(l.harvested_power(Scheme::Woj, &case1(0.0)), 0.0949077234362);
    close(l.eh_tight_psr(Scheme::Gjt, &s), 0.968466969773);
    close(l.eh_tight_psr(Scheme::Woj, &case1(0.0)), 0.957853798878);
    // At the tight PSR the harvester gets exactly Psi_H.
    let tight = SlotDesign {
        zeta: l.eh_tight_psr(Scheme::Gjt, &s),
        ..s
    };
    close(l.harvested_power(Scheme::Gjt, &tight), l.eh_threshold_mw);
    // Efficiencies divide by the transmitted power.
    close(
        l.harvested_power_efficiency(Scheme::Gjt, &s),
        0.126851113616 / 2.0,
    );
    close(
        l.secrecy_energy_efficiency(Scheme::Fuj, &s),
        (10.9902010842 - 1.16687825444) / 2.0,
    );
}

#[test]
fn source_inside_the_disc_is_clipped_to_zero_distance() {
    // Case 2: q_S = (1.9, 0.1) lies inside the disc (0.027 from w_E_hat): r_S = 0, not
    // (0.027 - 0.3)^2 as the paper's formula would give. Independent values:
    // I_M (GJT) = 0.269119243557, I_E_max = 1.55184772348, E_H = 0.101137897086.
    let l = link();
    let s = SlotDesign {
        p_s: 0.3,
        p_j: 1.9,
        zeta: 0.25,
        q_s: Vec2::new(1.9, 0.1),
        q_j: Vec2::new(-1.0, 2.0),
    };
    let (r_s, r_j) = l.eves[0].worst_case_distances(s.q_s, s.q_j);
    assert_eq!(r_s, 0.0);
    close(r_j, 3.80223143153);
    close(l.main_rate(Scheme::Gjt, &s), 0.269119243557);
    close(l.worst_case_eve_rate(Scheme::Gjt, &s), 1.55184772348);
    close(l.harvested_power(Scheme::Gjt, &s), 0.101137897086);
    close(l.eh_tight_psr(Scheme::Gjt, &s), 0.925843821);
}

#[test]
fn zone_edge_eh_bound_matches_model_md() {
    // docs/model.md section 2: 9.43 with both UAVs at peak (4 mW), 7.08 for WoJ (2 mW);
    // sqrt((0.7 P / (0.01 - 0.7e-4))^(0.8) - 2.25) computed independently: 9.43324789817, 7.08176650615.
    let l = link();
    close(l.eh_zone_radius_bound(4.0).unwrap(), 9.433247898169343);
    close(l.eh_zone_radius_bound(2.0).unwrap(), 7.0817665061451835);
    // Unreachable even right above D: 0.7 P H^-2.5 < Psi_H - eta N0 for tiny P.
    assert_eq!(l.eh_zone_radius_bound(1e-6), None);
}

#[test]
fn baseline_asr_matches_model_md_cross_check() {
    // docs/model.md section 6: an independent implementation gives FUJ 8.446, GJT 0.469, WoJ 0.718.
    // We get 8.4462, 0.4686, 0.71749: WoJ's 0.718 looks like 0.7175 rounded twice, hence 1e-3.
    let m = Mission::paper();
    let l = m.link_model();
    for (scheme, expected) in [
        (Scheme::Fuj, 8.446),
        (Scheme::Gjt, 0.469),
        (Scheme::Woj, 0.718),
    ] {
        let asr = uavsim::plan::baseline(&Planning::nominal(&m), scheme).asr(&l, scheme);
        assert!(
            (asr - expected).abs() < 1e-3,
            "{scheme}: {asr} vs {expected}"
        );
    }
}
