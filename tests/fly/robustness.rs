//! The robustness guarantee (docs/model.md section 7): under the average channel, in every slot, the
//! realised secrecy rate at any true eavesdropper in the disc is at least the planned
//! worst-case-bound rate.

use super::mission_with;
use rand::rngs::ChaCha8Rng;
use rand::{Rng, RngExt, SeedableRng};
use uavsim::channel::{Channel, ChannelMode};
use uavsim::design::Design;
use uavsim::geom::Vec2;
use uavsim::link::RateModel;
use uavsim::link::{LinkModel, Scheme};
use uavsim::mission::Method;
use uavsim::mission::Mission;
use uavsim::plan::plan_scheme;
use uavsim::sim::flight::Flight;

/// Eavesdropper positions in the disc: the centre, 72 boundary points, per slot the boundary
/// points nearest to S and farthest from J (the two halves of the worst-case bound), and
/// random interior points.
fn eve_positions(link: &LinkModel, design: &Design, rng: &mut impl Rng) -> Vec<Vec2> {
    let c = link.eves[0].estimate;
    let r = link.eves[0].radius;
    let mut out = vec![c];
    for k in 0..72 {
        let phi = k as f64 * std::f64::consts::TAU / 72.0;
        out.push(c + Vec2::new(phi.cos(), phi.sin()) * r);
    }
    for n in (0..design.slots()).step_by(7) {
        let to_s = design.q_s()[n] - c;
        if to_s.norm() > 0.0 {
            out.push(c + to_s / to_s.norm() * r);
        }
        let to_j = design.q_j()[n] - c;
        if to_j.norm() > 0.0 {
            out.push(c - to_j / to_j.norm() * r);
        }
    }
    for _ in 0..40 {
        let rho = r * rng.random::<f64>().sqrt();
        let phi = rng.random::<f64>() * std::f64::consts::TAU;
        out.push(c + Vec2::new(phi.cos(), phi.sin()) * rho);
    }
    out
}

/// A design perturbed at random: powers scaled by 0.3..1.7, zeta anywhere in [0, 0.95],
/// positions moved by up to 0.4 in each coordinate.
fn perturbed(design: &Design, scheme: Scheme, rng: &mut impl Rng) -> Design {
    let mut d = design.clone();
    for n in 0..d.slots() {
        d.p_s_mw_mut()[n] *= 0.3 + 1.4 * rng.random::<f64>();
        d.p_j_mw_mut()[n] = if scheme.has_jammer() {
            d.p_j_mw()[n] * (0.3 + 1.4 * rng.random::<f64>())
        } else {
            0.0
        };
        d.zeta_mut()[n] = 0.95 * rng.random::<f64>();
        d.q_s_mut()[n] += jitter(rng);
        d.q_j_mut()[n] += jitter(rng);
    }
    d
}

fn jitter(rng: &mut impl Rng) -> Vec2 {
    Vec2::new(
        0.8 * rng.random::<f64>() - 0.4,
        0.8 * rng.random::<f64>() - 0.4,
    )
}

/// Check the guarantee for one design at every position; returns (slot checks, slots where
/// the realised rate is strictly above the planned one).
fn check_design(m: &Mission, scheme: Scheme, design: &Design, eves: &[Vec2]) -> (usize, usize) {
    let link = m.link_model();
    let flight = Flight::nominal(
        m,
        scheme,
        design,
        RateModel::Adaptive,
        Channel::new(m, ChannelMode::Average),
    );
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut untouched = ChaCha8Rng::seed_from_u64(0);
    let (mut checks, mut strict) = (0, 0);
    for &eve in eves {
        let flown = flight.fly(eve, &mut rng);
        assert_eq!(flown.len(), design.slots());
        for (n, f) in flown.iter().enumerate() {
            let s = design.slot(n);
            let planned = link.secrecy_rate(scheme, &s);
            // The average channel is the link model's mean channel, at the true position.
            assert_eq!(f.main_bps_hz, link.main_rate(scheme, &s), "I_M slot {n}");
            let eve_mean = link.eve_rate_at(scheme, &s, eve);
            assert!(
                (f.eve_bps_hz - eve_mean).abs() <= 1e-12 * (1.0 + eve_mean),
                "I_E slot {n}: {} vs {eve_mean}",
                f.eve_bps_hz
            );
            assert_eq!(f.harvested_mw, link.harvested_power(scheme, &s));
            assert_eq!(f.transmitting, planned > 0.0);
            assert!(
                f.secrecy_bps_hz >= planned - 1e-12,
                "{} on {:?}, slot {n}, E at {eve:?}: realised {} < planned {planned}",
                scheme,
                m.name,
                f.secrecy_bps_hz
            );
            // The worst-case bound really bounds the true eavesdropper.
            assert!(f.eve_bps_hz <= link.worst_case_eve_rate(scheme, &s) + 1e-12);
            checks += 1;
            if f.secrecy_bps_hz > planned + 1e-9 {
                strict += 1;
            }
        }
    }
    // The average channel draws nothing.
    assert_eq!(rng.next_u64(), untouched.next_u64());
    (checks, strict)
}

#[test]
fn average_channel_never_falls_below_the_planned_worst_case_rate() {
    let missions = [
        mission_with(&["planner.method=\"baseline\""]),
        mission_with(&["planner.method=\"baseline\"", "geometry.eve_radius=0.6"]),
        mission_with(&[
            "planner.method=\"baseline\"",
            "geometry.eve_estimate=[1.0, 0.8]",
            "geometry.eve_radius=0.45",
        ]),
        mission_with(&[
            "planner.method=\"baseline\"",
            "time.slots=60",
            "geometry.eve_estimate=[-1.5, -1.0]",
        ]),
        mission_with(&["planner.method=\"baseline\"", "link.path_loss_exponent=2.2"]),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(20240611);
    let (mut checks, mut strict, mut transmitting) = (0, 0, 0);
    for m in &missions {
        let link = m.link_model();
        for &scheme in Scheme::all() {
            let plan = plan_scheme(m, scheme, Method::Baseline).unwrap();
            let eves = eve_positions(&link, &plan.design, &mut rng);
            // The plan file's per-slot ISR is the planned rate the simulator uses.
            let flight = Flight::of_plan(
                m,
                &plan,
                RateModel::Adaptive,
                Channel::new(m, ChannelMode::Average),
            );
            for (n, isr) in plan.isr_bps_hz.iter().enumerate() {
                assert_eq!(flight.transmitting(n), *isr > 0.0);
            }
            transmitting += flight.transmitting_slots();
            let (c, s) = check_design(m, scheme, &plan.design, &eves);
            checks += c;
            strict += s;
            for _ in 0..3 {
                let d = perturbed(&plan.design, scheme, &mut rng);
                let eves = eve_positions(&link, &d, &mut rng);
                let (c, s) = check_design(m, scheme, &d, &eves);
                checks += c;
                strict += s;
            }
        }
    }
    // The test exercised transmitting slots, and an eavesdropper off the worst case does see
    // a higher secrecy rate (the check is not vacuous).
    assert!(transmitting > 500, "only {transmitting} transmitting slots");
    assert!(checks > 500_000, "only {checks} slot checks");
    assert!(
        strict > checks / 4,
        "realised > planned in only {strict} of {checks}"
    );
}

#[test]
fn average_channel_monte_carlo_has_no_outages_and_keeps_the_plan_in_every_run() {
    use uavsim::link::RateModel;
    use uavsim::sim::montecarlo::simulate;
    use uavsim::sim::montecarlo::MonteCarloOptions;
    let m = mission_with(&["planner.method=\"baseline\""]);
    let plans: Vec<_> = Scheme::all()
        .iter()
        .map(|&s| plan_scheme(&m, s, Method::Baseline).unwrap())
        .collect();
    for rates in [RateModel::Fixed, RateModel::Adaptive, RateModel::Feedback] {
        let options = MonteCarloOptions {
            runs: 500,
            seed: 4,
            mode: ChannelMode::Average,
            rates,
        };
        let mc = simulate(&m, &plans, options, false);
        for (plan, (s, (scheme, runs))) in plans.iter().zip(mc.summary.schemes.iter().zip(&mc.runs))
        {
            assert_eq!(*scheme, plan.scheme);
            // The baseline plans are feasible and EH-tight: the mean channel harvests Psi_H.
            assert!(plan.audit.passes(1e-9), "{scheme} baseline infeasible");
            assert_eq!(s.eh_outage_probability, 0.0, "{scheme}");
            // The mean channel: D decodes the mean-channel code, and no eavesdropper of the
            // disc beats the worst-case bound the code was made with.
            assert_eq!(
                s.secrecy_outage_probability,
                Some(0.0),
                "{scheme} {rates:?}"
            );
            assert_eq!(
                s.connection_outage_probability,
                Some(0.0),
                "{scheme} {rates:?}"
            );
            for o in runs {
                match rates {
                    // Fixed codes deliver exactly R_S in every slot: the plan's ASR; with
                    // feedback D's received power is the planned one, so its EH-tight zeta
                    // and rate are the plan's too.
                    RateModel::Fixed | RateModel::Feedback | RateModel::FeedbackDecode => assert!(
                        (o.asr_bps_hz - plan.asr_bps_hz).abs() <= 1e-12,
                        "{scheme} run {}: {} vs {}",
                        o.run,
                        o.asr_bps_hz,
                        plan.asr_bps_hz
                    ),
                    // The genie's rate I_M - I_E at a true E is at least the worst case's.
                    RateModel::Adaptive => assert!(
                        o.asr_bps_hz >= plan.asr_bps_hz - 1e-12,
                        "{scheme} run {}",
                        o.run
                    ),
                }
            }
            if rates == RateModel::Adaptive {
                assert!(s.realised_asr_mean_bps_hz > plan.asr_bps_hz);
            }
            assert!(s.realised_asr_ci95_bps_hz[0] <= s.realised_asr_mean_bps_hz);
            assert!(s.realised_asr_ci95_bps_hz[1] >= s.realised_asr_mean_bps_hz);
        }
    }
}
