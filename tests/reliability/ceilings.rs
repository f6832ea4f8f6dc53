//! Targets are ceilings (docs/outage.md section 9, docs/feedback.md "Planning for feedback"):
//! on the paper mission, for fixed rates and for feedback, loosening one outage target (1 %,
//! 5 %, 20 %, 50 %, 90 %, the others held at secrecy 5 %, EH 25 % and, for fixed rates,
//! connection 5 %) never lowers the delivered ASR the Monte Carlo measures, within its 95 %
//! interval. A target the planner cannot reach (exit 2 for a user) has no plan and is left out
//! of its ladder, and said so.

use uavsim::channel::{Channel, ChannelMode};
use uavsim::link::{RateModel, Scheme};
use uavsim::mission::{Method, Mission, Override};
use uavsim::plan::plan_scheme;
use uavsim::sim::flight::Flight;
use uavsim::sim::montecarlo::{simulate_flights, MonteCarloOptions};

/// The ladder of target values.
const LADDER: [f64; 5] = [0.01, 0.05, 0.2, 0.5, 0.9];
/// Monte Carlo runs per point.
const RUNS: usize = 2000;

/// The targets held while one moves.
fn held(rates: RateModel) -> Vec<(&'static str, f64)> {
    let mut t = vec![
        ("planner.secrecy_outage_max", 0.05),
        ("planner.eh_outage_max", 0.25),
    ];
    if rates == RateModel::Fixed {
        t.push(("planner.connection_outage_max", 0.05));
    }
    t
}

/// The measured delivered ASR and its standard error of `scheme` at `targets`, or `None`
/// where the planner refuses a target.
fn delivered(rates: RateModel, scheme: Scheme, targets: &[(&str, f64)]) -> Option<(f64, f64)> {
    let mut sets: Vec<String> = targets.iter().map(|(k, v)| format!("{k}={v}")).collect();
    sets.push(format!("simulation.rates=\"{}\"", rates.name()));
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    let m = Mission::load(None, &overrides).unwrap();
    let plan = match plan_scheme(&m, scheme, Method::EhAware) {
        Ok(p) => p,
        Err(e) if e.exit_code() == 2 => return None,
        Err(e) => panic!("{scheme} {sets:?}: {e}"),
    };
    let channel = Channel::new(&m, ChannelMode::Stochastic);
    let flights = vec![(
        Some(plan.method),
        Flight::of_plan(&m, &plan, rates, channel),
    )];
    let options = MonteCarloOptions {
        runs: RUNS,
        seed: 5,
        mode: ChannelMode::Stochastic,
        rates,
    };
    let s = &simulate_flights(&m, &flights, options, false)
        .summary
        .schemes[0];
    let ci = s.distributions.asr_bps_hz.ci95;
    Some((s.realised_asr_mean_bps_hz, (ci[1] - ci[0]) / (2.0 * 1.96)))
}

/// Each target of `rates` loosened along the ladder, per scheme: the delivered ASR never
/// falls by more than the 95 % interval of the difference of two independent means.
fn check_ceilings(rates: RateModel) {
    let mut report = Vec::new();
    for (key, _) in held(rates) {
        for &scheme in Scheme::all() {
            let mut last: Option<(f64, f64, f64)> = None;
            let mut line = format!("{} {scheme} {key}:", rates.name());
            for value in LADDER {
                let targets: Vec<(&str, f64)> = held(rates)
                    .into_iter()
                    .map(|(k, v)| (k, if k == key { value } else { v }))
                    .collect();
                let Some((mean, se)) = delivered(rates, scheme, &targets) else {
                    line.push_str(&format!(" {value}: refused;"));
                    continue;
                };
                line.push_str(&format!(" {value}: {mean:.4};"));
                if let Some((v0, m0, se0)) = last {
                    let slack = 1.96 * (se0 * se0 + se * se).sqrt();
                    assert!(
                        mean >= m0 - slack,
                        "{line} fell from {m0:.4} at {v0} to {mean:.4} at {value} (slack {slack:.4})"
                    );
                }
                last = Some((value, mean, se));
            }
            assert!(last.is_some(), "{line} every value refused");
            report.push(line);
        }
    }
    println!("{}", report.join("\n"));
}

#[test]
fn fixed_rate_targets_are_ceilings() {
    check_ceilings(RateModel::Fixed);
}

#[test]
fn feedback_targets_are_ceilings() {
    check_ceilings(RateModel::Feedback);
}
