//! The feedback planner (docs/feedback.md, "Planning for feedback"): plans for a mission flown
//! with channel feedback from D (`simulation.rates = "feedback"`) and outage targets. On the
//! paper mission and four variants, the Monte Carlo of the plans (4000 runs) meets the targets
//! and confirms the plan's predictions; the plans deliver more than the fixed-rate outage
//! plans at the same targets and than the nominal plans flown with feedback at the same
//! quantile margins.

use super::{nonlinear_eh_mission, two_eves_mission, MISSIONS};
use std::path::Path;
use uavsim::channel::{Channel, ChannelMode};
use uavsim::link::{RateModel, Scheme};
use uavsim::mission::{Method, Mission, Override};
use uavsim::plan::plan_scheme;
use uavsim::plan_file::SchemePlan;
use uavsim::sim::flight::Flight;
use uavsim::sim::montecarlo::{simulate_flights, MonteCarloOptions, SchemeSummary};

/// Monte Carlo runs (the 4000).
const RUNS: usize = 4000;
/// Slack of a measured outage over its target, and of a prediction from its measurement
/// (probability).
const POINT: f64 = 0.01;

fn mission(sets: &[&str]) -> Mission {
    mission_of(None, sets)
}

/// The mission of `file` (`None`: the paper's) with the overrides `sets`.
fn mission_of(file: Option<&Path>, sets: &[&str]) -> Mission {
    let overrides: Vec<Override> = sets
        .iter()
        .map(|s| Override::parse(s).expect("valid override"))
        .collect();
    Mission::load(file, &overrides).unwrap_or_else(|e| panic!("mission {sets:?}: {e}"))
}

fn plans(m: &Mission) -> Vec<SchemePlan> {
    Scheme::all()
        .iter()
        .map(|&s| plan_scheme(m, s, Method::EhAware).unwrap_or_else(|e| panic!("{s}: {e}")))
        .collect()
}

/// The plan of `scheme` on the mission of `sets`; where its EH target is refused as
/// unreachable (exit 2), the plan at the smallest target the refusal names (which is then
/// met), and that target.
fn plan_or_smallest(
    file: Option<&Path>,
    sets: &[String],
    scheme: Scheme,
) -> (SchemePlan, Mission, Option<f64>) {
    let all: Vec<&str> = sets.iter().map(String::as_str).collect();
    let m = mission_of(file, &all);
    match plan_scheme(&m, scheme, Method::EhAware) {
        Ok(p) => (p, m, None),
        Err(e) => {
            let reachable = match &e {
                uavsim::error::Error::Infeasible(i) => i.reachable,
                _ => None,
            };
            let smallest = reachable.unwrap_or_else(|| panic!("{scheme}: {e}"));
            assert_eq!(e.exit_code(), 2, "{scheme}: {e}");
            let mut again: Vec<String> = sets
                .iter()
                .filter(|s| !s.starts_with("planner.eh_outage_max"))
                .cloned()
                .collect();
            again.push(format!("planner.eh_outage_max={smallest}"));
            let all: Vec<&str> = again.iter().map(String::as_str).collect();
            let m = mission_of(file, &all);
            let p = plan_scheme(&m, scheme, Method::EhAware)
                .unwrap_or_else(|e| panic!("{scheme} at the smallest target {smallest}: {e}"));
            (p, m, Some(smallest))
        }
    }
}

/// The plans flown with `rates`, 4000 runs.
fn fly(m: &Mission, plans: &[SchemePlan], rates: RateModel) -> Vec<SchemeSummary> {
    let channel = Channel::new(m, ChannelMode::Stochastic);
    let flights: Vec<_> = plans
        .iter()
        .map(|p| (Some(p.method), Flight::of_plan(m, p, rates, channel)))
        .collect();
    let options = MonteCarloOptions {
        runs: RUNS,
        seed: 31,
        mode: ChannelMode::Stochastic,
        rates,
    };
    simulate_flights(m, &flights, options, false)
        .summary
        .schemes
}

fn standard_error(ci95: [f64; 2]) -> f64 {
    (ci95[1] - ci95[0]) / (2.0 * 1.96)
}

/// One mission with feedback and the targets `targets`: every measured outage at or under its
/// target (1 point of slack) and every prediction within 1 point of its measurement. Returns
/// a report line per scheme and the plans.
fn check_targets(name: &str, sets: &[&str], targets: &[&str]) -> (Vec<String>, Vec<SchemePlan>) {
    check_targets_of(name, None, sets, targets)
}

/// [`check_targets`] on the mission file `file` (`None`: the paper mission).
fn check_targets_of(
    name: &str,
    file: Option<&Path>,
    sets: &[&str],
    targets: &[&str],
) -> (Vec<String>, Vec<SchemePlan>) {
    let mut all: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    all.push("simulation.rates=\"feedback\"".into());
    all.extend(targets.iter().map(|s| s.to_string()));
    let mut lines = Vec::new();
    let mut plans = Vec::new();
    for &scheme in Scheme::all() {
        let (p, m, smallest) = plan_or_smallest(file, &all, scheme);
        if let Some(v) = smallest {
            lines.push(format!(
                "{name} {scheme}: the EH target is refused as unreachable; the smallest this planner reaches, {v}, is checked"
            ));
        }
        let s = fly(&m, std::slice::from_ref(&p), RateModel::Feedback).remove(0);
        lines.push(check_plan(name, &m, &p, &s));
        plans.push(p);
    }
    (lines, plans)
}

/// One plan's measured outages against its targets and its predictions (see
/// [`check_targets`]); its report line.
fn check_plan(name: &str, m: &Mission, p: &SchemePlan, s: &SchemeSummary) -> String {
    let t = m.planner.targets;
    {
        let r = p.reliability.as_ref().expect("a plan with targets");
        assert!(r.rates.is_feedback(), "{name} {}: {:?}", p.scheme, r.rates);
        let f = p
            .feedback
            .as_ref()
            .expect("the plan's feedback predictions");
        assert_eq!(f.delivered_asr_bps_hz, r.delivered_asr_bps_hz);
        let sec = s.secrecy_outage_probability.unwrap_or(0.0);
        let line = format!(
            "{name} {}: delivered {:.4} (predicted {:.4}; nominal at the quantile margins {:.4}), EH {:.4} ({:.4}), secrecy {:.4} ({:.4}, worst point {:.4}), {}",
            p.scheme,
            s.realised_asr_mean_bps_hz,
            r.delivered_asr_bps_hz,
            r.backoff_delivered_asr_bps_hz,
            s.eh_outage_probability,
            r.eh_outage,
            sec,
            r.secrecy_outage,
            r.secrecy_outage_worst,
            r.candidate
        );
        if let Some(eps) = t.secrecy_outage_max {
            assert!(sec <= eps + POINT, "{line}");
            assert!(r.secrecy_outage_worst <= eps + 1e-12, "{line}");
        }
        if let Some(eps) = t.eh_outage_max {
            assert!(s.eh_outage_probability <= eps + POINT, "{line}");
        }
        assert!((sec - r.secrecy_outage).abs() <= POINT, "{line}");
        assert!(
            (s.eh_outage_probability - r.eh_outage).abs() <= POINT,
            "{line}"
        );
        let d = &s.distributions;
        let asr_se = standard_error(d.asr_bps_hz.ci95);
        let asr_tol = (0.01 * r.delivered_asr_bps_hz).max(3.0 * asr_se);
        assert!(
            (s.realised_asr_mean_bps_hz - r.delivered_asr_bps_hz).abs() <= asr_tol,
            "{line}"
        );
        assert_eq!(s.connection_outage_probability.unwrap_or(0.0), 0.0);
        line
    }
}

/// The targets (secrecy 5 %, EH 25 %) on the paper mission and four variants, and
/// the paper mission with EH 10 %: targets met, predictions right, and on every mission the
/// plan delivers at least the nominal plan at the same quantile margins (the margin printed).
#[test]
fn feedback_plans_meet_their_targets_and_their_predictions_hold() {
    let targets = [
        "planner.secrecy_outage_max=0.05",
        "planner.eh_outage_max=0.25",
    ];
    let mut report = Vec::new();
    for (name, sets) in MISSIONS {
        let (lines, plans) = check_targets(name, sets, &targets);
        for p in &plans {
            let r = p.reliability.as_ref().unwrap();
            assert!(
                r.delivered_asr_bps_hz >= r.backoff_delivered_asr_bps_hz - 1e-12,
                "{name} {}: {} < {}",
                p.scheme,
                r.delivered_asr_bps_hz,
                r.backoff_delivered_asr_bps_hz
            );
        }
        report.extend(lines);
    }
    let eh10 = [
        "planner.secrecy_outage_max=0.05",
        "planner.eh_outage_max=0.10",
    ];
    report.extend(check_targets("paper-eh10", &[], &eh10).0);
    println!("{}", report.join("\n"));
}

/// The logistic harvester (missions/nonlinear-eh.toml) flown with feedback at the issue's
/// targets (secrecy 5 %, EH 25 %): the same checks as on the five missions.
#[test]
fn feedback_plans_meet_their_targets_with_a_logistic_harvester() {
    let targets = [
        "planner.secrecy_outage_max=0.05",
        "planner.eh_outage_max=0.25",
    ];
    let file = nonlinear_eh_mission();
    let (lines, plans) = check_targets_of("nonlinear-eh", Some(&file), &[], &targets);
    assert_eq!(plans.len(), 3);
    println!("{}", lines.join("\n"));
}

/// Two eavesdroppers (missions/two-eves.toml) flown with feedback at the targets
/// (secrecy 5 %, EH 25 %): the same checks as on the five missions.
#[test]
fn feedback_plans_meet_their_targets_with_two_eavesdroppers() {
    let targets = [
        "planner.secrecy_outage_max=0.05",
        "planner.eh_outage_max=0.25",
    ];
    let file = two_eves_mission();
    let (lines, plans) = check_targets_of("two-eves", Some(&file), &[], &targets);
    assert_eq!(plans.len(), 3);
    println!("{}", lines.join("\n"));
}

/// On the paper mission, per scheme, the feedback planner delivers more than (a) the
/// fixed-rate outage plans at the same targets (connection 5 %) and (b) the nominal plans
/// flown with feedback at the same worst-point quantile margins, not re-optimised.
#[test]
fn feedback_plans_beat_both_baselines_on_the_paper_mission() {
    let targets = [
        "planner.secrecy_outage_max=0.05",
        "planner.eh_outage_max=0.25",
    ];
    let mut with_feedback: Vec<&str> = targets.to_vec();
    with_feedback.push("simulation.rates=\"feedback\"");
    let feedback = plans(&mission(&with_feedback));
    let mut fixed_sets: Vec<&str> = targets.to_vec();
    fixed_sets.push("planner.connection_outage_max=0.05");
    let fixed = plans(&mission(&fixed_sets));
    for (f, x) in feedback.iter().zip(&fixed) {
        let r = f.reliability.as_ref().unwrap();
        let fixed_delivered = x.reliability.as_ref().unwrap().delivered_asr_bps_hz;
        println!(
            "{}: feedback planner {:.4} bits/s/Hz; (a) fixed-rate outage plan {:.4} (+{:.4}); (b) nominal at the quantile margins {:.4} (+{:.4}); the {} candidate",
            f.scheme,
            r.delivered_asr_bps_hz,
            fixed_delivered,
            r.delivered_asr_bps_hz - fixed_delivered,
            r.backoff_delivered_asr_bps_hz,
            r.delivered_asr_bps_hz - r.backoff_delivered_asr_bps_hz,
            r.candidate
        );
        assert!(r.delivered_asr_bps_hz > fixed_delivered, "{}", f.scheme);
        // Never less than (b) (the nominal candidate is (b) at worst); more where a climbed
        // candidate wins: GJT, whose EH outage (13 %) costs it most (docs/feedback.md). FUJ
        // and WoJ keep the nominal design (their climbed candidates deliver less).
        assert!(
            r.delivered_asr_bps_hz >= r.backoff_delivered_asr_bps_hz - 1e-12,
            "{}",
            f.scheme
        );
        if f.scheme == Scheme::Gjt {
            assert!(r.delivered_asr_bps_hz > r.backoff_delivered_asr_bps_hz);
        }
    }
}
