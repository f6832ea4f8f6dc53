//! The logistic harvester: in its linear limit it plans as the linear one; flown, every slot
//! harvests the letter's logistic of the power into the harvester, written out here; the
//! mission format refuses every inconsistent harvester.

use uavsim::channel::{Channel, ChannelMode};
use uavsim::geom::Vec2;
use uavsim::link::{RateModel, Scheme};
use uavsim::mission::{Method, Mission, PAPER_MISSION_TOML};
use uavsim::plan::plan_scheme;
use uavsim::sim::flight::{run_rng, Flight};

/// The paper's efficiency eta.
const PAPER_EFFICIENCY: f64 = 0.7;

/// The paper mission with its linear harvester replaced by `harvester_lines` (the `[link]`
/// keys of the new harvester), or with those keys added where `keep_efficiency`.
fn paper_with_harvester(harvester_lines: &str, keep_efficiency: bool) -> String {
    let line = "eh_efficiency = 0.7\n";
    assert!(PAPER_MISSION_TOML.contains(line));
    let replacement = if keep_efficiency {
        format!("{line}{harvester_lines}")
    } else {
        harvester_lines.to_string()
    };
    PAPER_MISSION_TOML.replace(line, &replacement)
}

fn logistic_lines(max_mw: f64, steepness_per_mw: f64, midpoint_mw: f64) -> String {
    format!(
        "harvester = \"logistic\"\nlogistic_max_mw = {max_mw:e}\nlogistic_steepness_per_mw = {steepness_per_mw:e}\nlogistic_midpoint_mw = {midpoint_mw:e}\n"
    )
}

fn load(text: &str) -> Mission {
    Mission::from_toml_str(text, "test.toml", &[]).unwrap_or_else(|e| panic!("{e}"))
}

/// The letter's own form, `(M / (1 + exp(-a (P - b))) - M Omega) / (1 - Omega)`.
fn letter_logistic(max_mw: f64, a: f64, b: f64, input_mw: f64) -> f64 {
    let omega = 1.0 / (1.0 + (a * b).exp());
    let sigmoid = 1.0 / (1.0 + (-a * (input_mw - b)).exp());
    (max_mw * sigmoid - max_mw * omega) / (1.0 - omega)
}

/// With `a` small and `M a Omega = eta` held, the logistic is the linear harvester to first
/// order in `a P` (the second-order terms cancel: `Phi(P) = eta P (1 + O(a^2 P (P + b)))`). At
/// `a = 1e-6 /mW` the plans of both planners match the linear harvester's within 1e-6 in ASR
/// on every scheme; at `a = 1e-1 /mW` (relative change of `Phi` about 2e-3) they
/// differ, so the comparison can tell.
#[test]
fn logistic_in_its_linear_limit_plans_as_the_linear_harvester() {
    let linear = Mission::paper();
    let limit = |a: f64| {
        let b: f64 = 14.0;
        let omega = 1.0 / (1.0 + (a * b).exp());
        load(&paper_with_harvester(
            &logistic_lines(PAPER_EFFICIENCY / (a * omega), a, b),
            false,
        ))
    };
    let near = limit(1e-6);
    let far = limit(1e-1);
    let mut far_moved = false;
    for method in [Method::EhAware, Method::Paper] {
        for &scheme in Scheme::all() {
            let want = plan_scheme(&linear, scheme, method).unwrap().asr_bps_hz;
            let got = plan_scheme(&near, scheme, method).unwrap().asr_bps_hz;
            let other = plan_scheme(&far, scheme, method).unwrap().asr_bps_hz;
            println!("{method} {scheme}: linear {want:.9}, a = 1e-6 {got:.9}, a = 1e-1 {other:.9}");
            assert!(
                (got - want).abs() <= 1e-6,
                "{method} {scheme}: {got} vs {want}"
            );
            far_moved |= (other - want).abs() > 1e-6;
        }
    }
    assert!(
        far_moved,
        "a = 1e-1 should move some plan by more than 1e-6"
    );
}

/// The nonlinear-eh mission's plans, flown with fixed rates and with feedback on the
/// stochastic channel, WoJ (D's received power `P_S h_SD + N0` follows from the realised
/// main rate): every slot's recorded harvest is the letter's logistic of `(1 - zeta) C`, and
/// with feedback every slot whose EH holds harvests Psi_H (D splits EH-tight).
#[test]
fn flown_slots_harvest_the_letters_logistic_of_their_input() {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/nonlinear-eh.toml");
    let m = Mission::load(Some(&file), &[]).unwrap();
    let (max_mw, a, b) = (24.0, 0.15, 14.0);
    let link = m.link_model();
    let n0 = link.noise_mw;
    let plan = plan_scheme(&m, Scheme::Woj, Method::EhAware).unwrap();
    let channel = Channel::new(&m, ChannelMode::Stochastic);
    let eve = m.geometry.eve_estimate.unwrap() + Vec2::new(0.1, 0.0);
    let mut checked = 0;
    for rates in [RateModel::Fixed, RateModel::Feedback] {
        let flight = Flight::of_plan(&m, &plan, rates, channel);
        for run in 0..50 {
            for s in flight.fly(eve, &mut run_rng(5, run)) {
                let p_s = plan.design.p_s_mw()[s.slot];
                if s.zeta <= 0.0 || p_s <= 0.0 {
                    continue;
                }
                let h_sd = (s.main_bps_hz * std::f64::consts::LN_2).exp_m1() * n0 / (s.zeta * p_s);
                let input = (1.0 - s.zeta) * (p_s * h_sd + n0);
                let want = letter_logistic(max_mw, a, b, input);
                assert!(
                    (s.harvested_mw - want).abs() <= 1e-9 * want,
                    "{rates} run {run} slot {}: {} vs {want}",
                    s.slot,
                    s.harvested_mw
                );
                if rates == RateModel::Feedback && s.zeta > 0.0 {
                    let psi = link.eh_threshold_mw;
                    assert!(
                        (s.harvested_mw - psi).abs() <= 1e-9 * psi,
                        "{}",
                        s.harvested_mw
                    );
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 1000, "{checked} slots checked");
}

/// Each inconsistent harvester is refused naming the key, its value and the rule.
#[test]
fn inconsistent_harvesters_are_refused() {
    let cases = [
        (
            paper_with_harvester(&logistic_lines(24.0, 0.15, 14.0), true),
            "link.eh_efficiency",
            "does not apply",
        ),
        (
            paper_with_harvester("logistic_max_mw = 24.0\n", true),
            "link.logistic_max_mw",
            "does not apply",
        ),
        (
            paper_with_harvester("harvester = \"logistic\"\nlogistic_max_mw = 24.0\n", false),
            "link.logistic_steepness_per_mw",
            "required",
        ),
        (
            paper_with_harvester(&logistic_lines(0.005, 0.15, 14.0), false),
            "link.eh_threshold_dbm",
            "saturation",
        ),
        (
            paper_with_harvester(&logistic_lines(24.0, 100.0, 14.0), false),
            "link.logistic_steepness_per_mw",
            "<= 700",
        ),
        (
            paper_with_harvester(&logistic_lines(24.0, -0.15, 14.0), false),
            "link.logistic_steepness_per_mw",
            "> 0",
        ),
        (
            paper_with_harvester("harvester = \"rectenna\"\n", false),
            "link.harvester",
            "linear, logistic",
        ),
    ];
    for (text, key, rule) in cases {
        let e = Mission::from_toml_str(&text, "bad.toml", &[]).expect_err(key);
        assert_eq!(e.key, key, "{e}");
        assert!(e.rule.contains(rule), "{key}: {e}");
        assert!(e.to_string().contains("bad.toml"), "{e}");
    }
}
