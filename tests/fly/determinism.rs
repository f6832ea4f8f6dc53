//! Same seed, same bytes, whatever the thread count; and the Monte Carlo reduces the same
//! draws as the slot-by-slot fly-through.

use super::mission_with;
use std::path::{Path, PathBuf};
use std::process::Command;
use uavsim::channel::{Channel, ChannelMode};
use uavsim::link::RateModel;
use uavsim::link::Scheme;
use uavsim::mission::Method;
use uavsim::plan::plan_scheme;
use uavsim::sim::flight::Flight;
use uavsim::sim::montecarlo::MonteCarloOptions;
use uavsim::sim::montecarlo::{run_outcome, simulate, EH_OUTAGE_RELATIVE_TOLERANCE};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("uavsim-fly-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn uavsim(args: &[&str], threads: &str) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_uavsim"))
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .expect("run uavsim");
    assert!(
        out.status.success(),
        "uavsim {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn plan_and_fly(dir: &Path, threads: &str, seed: &str) -> Vec<u8> {
    uavsim(
        &[
            "plan-and-fly",
            "--set",
            "planner.method=\"baseline\"",
            "--runs",
            "400",
            "--seed",
            seed,
            "--out",
            dir.to_str().unwrap(),
        ],
        threads,
    );
    std::fs::read(dir.join("paper.summary.json")).unwrap()
}

#[test]
fn summary_bytes_do_not_depend_on_the_thread_count() {
    let dir = scratch("threads");
    let one = plan_and_fly(&dir.join("one"), "1", "42");
    let two = plan_and_fly(&dir.join("two"), "2", "42");
    assert!(one == two, "summaries differ between 1 and 2 threads");
    let other = plan_and_fly(&dir.join("other"), "2", "43");
    assert!(one != other, "a different seed gave the same summary");
    let summary: serde_json::Value = serde_json::from_slice(&one).unwrap();
    assert_eq!(summary["runs"], 400);
    assert_eq!(summary["seed"], 42);
    assert_eq!(summary["channel_mode"], "stochastic");
    assert_eq!(summary["schemes"].as_array().unwrap().len(), 3);
    for s in summary["schemes"].as_array().unwrap() {
        for key in [
            "scheme",
            "planned_asr_bps_hz",
            "realised_asr_mean_bps_hz",
            "realised_asr_ci95_bps_hz",
            "secrecy_outage_probability",
            "eh_outage_probability",
            "average_harvested_mw",
        ] {
            assert!(!s[key].is_null(), "{key} missing");
        }
    }
    // `fly` on the written plan reproduces the summary byte for byte, and its CSV has a row
    // per scheme and run.
    let plan = dir.join("one").join("paper.plan.json");
    let json = dir.join("fly.summary.json");
    let csv = dir.join("fly.csv");
    let out = uavsim(
        &[
            "fly",
            plan.to_str().unwrap(),
            "--runs",
            "400",
            "--seed",
            "42",
            "--json",
            json.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
        ],
        "2",
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("FUJ"));
    assert!(
        std::fs::read(&json).unwrap() == one,
        "fly and plan-and-fly disagree"
    );
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert_eq!(rows, 1 + 3 * 400);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_runs_are_rejected_with_exit_code_2() {
    let out = Command::new(env!("CARGO_BIN_EXE_uavsim"))
        .args([
            "plan-and-fly",
            "--set",
            "planner.method=\"baseline\"",
            "--runs",
            "0",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--runs"));
}

#[test]
fn in_process_results_are_identical_on_one_and_three_threads() {
    let m = mission_with(&["planner.method=\"baseline\""]);
    let plans: Vec<_> = Scheme::all()
        .iter()
        .map(|&s| plan_scheme(&m, s, Method::Baseline).unwrap())
        .collect();
    let options = MonteCarloOptions {
        runs: 300,
        seed: 9,
        mode: ChannelMode::Stochastic,
        rates: uavsim::link::RateModel::Fixed,
    };
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| simulate(&m, &plans, options, false))
    };
    let a = run(1);
    let b = run(3);
    assert_eq!(a, b);
    assert_eq!(a.summary.to_json(), b.summary.to_json());
}

/// The fold of a flown run's records into the outcome, written out here.
fn outcome_of_flown_run(flight: &Flight, f: &uavsim::sim::flight::FlownRun) -> [f64; 7] {
    let n = f.slots.len() as f64;
    let psi = flight.link.eh_threshold_mw * (1.0 - EH_OUTAGE_RELATIVE_TOLERANCE);
    let count = |p: &dyn Fn(&uavsim::sim::flight::FlownSlot) -> bool| {
        f.slots.iter().filter(|s| p(s)).count() as f64
    };
    let tx = count(&|s| s.transmitting);
    let share = |c: f64| if tx > 0.0 { c / tx } else { f64::NAN };
    [
        f.slots.iter().map(|s| s.secrecy_bps_hz).sum::<f64>() / n,
        tx,
        share(count(&|s| s.transmitting && s.connection_outage)),
        share(count(&|s| s.transmitting && s.secrecy_outage)),
        count(&|s| s.harvested_mw < psi) / n,
        f.slots.iter().map(|s| s.harvested_mw).sum::<f64>() / n,
        f.eve_position.x,
    ]
}

/// The Monte Carlo's fast path (`Flight::fly_tallies`, thresholds on the gains in place of
/// rates) gives every run the outcome of the slot-by-slot records (`Flight::fly_with`, the
/// rates and their comparisons), in every rate model and scheme, on codes that do and do not
/// miss.
#[test]
fn monte_carlo_outcome_is_the_reduction_of_the_flown_run() {
    let m = mission_with(&["planner.method=\"baseline\""]);
    let channel = Channel::new(&m, ChannelMode::Stochastic);
    let rates = [
        RateModel::Fixed,
        RateModel::Adaptive,
        RateModel::Feedback,
        RateModel::FeedbackDecode,
    ];
    let mut outages = [0.0; 3];
    for &scheme in Scheme::all() {
        let plan = plan_scheme(&m, scheme, Method::Baseline).unwrap();
        for rate in rates {
            let flight = Flight::of_plan(&m, &plan, rate, channel);
            for run in 0..150 {
                let o = run_outcome(&flight, 5, run);
                let f = flight.flown_run(5, run);
                let want = outcome_of_flown_run(&flight, &f);
                let got = [
                    o.asr_bps_hz,
                    o.transmitting_slots() as f64,
                    o.connection_outage_probability.unwrap_or(f64::NAN),
                    o.secrecy_outage_probability.unwrap_or(f64::NAN),
                    o.eh_outage_probability,
                    o.average_harvested_mw,
                    o.eve_x,
                ];
                for (k, (g, w)) in got.iter().zip(want).enumerate() {
                    let close = (g - w).abs() <= 1e-12 * w.abs().max(1.0);
                    assert!(
                        close || (g.is_nan() && w.is_nan()),
                        "{scheme} {rate} run {run} field {k}: fast {g}, records {w}"
                    );
                }
                // The records' own flags are their rates' comparisons.
                for s in &f.slots {
                    if rate == RateModel::Fixed && s.transmitting {
                        assert_eq!(s.connection_outage, s.main_bps_hz < s.codeword_rate_bps_hz);
                    }
                }
                outages[0] += want[2].max(0.0);
                outages[1] += want[3].max(0.0);
                outages[2] += want[4];
                // Different runs draw different eavesdroppers.
                assert_ne!(f.eve_position, flight.flown_run(5, run + 1).eve_position);
            }
        }
    }
    // The comparison saw every kind of outage.
    assert!(outages.iter().all(|&o| o > 1.0), "{outages:?}");
}

#[test]
fn plan_and_fly_works_with_the_default_method() {
    let dir = scratch("default");
    uavsim(
        &[
            "plan-and-fly",
            "--runs",
            "50",
            "--out",
            dir.to_str().unwrap(),
        ],
        "2",
    );
    let plan = uavsim::plan_file::PlanFile::read(&dir.join("paper.plan.json")).unwrap();
    assert_eq!(plan.schemes.len(), 3);
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("paper.summary.json")).unwrap()).unwrap();
    let m = uavsim::mission::Mission::paper();
    for (p, s) in plan
        .schemes
        .iter()
        .zip(summary["schemes"].as_array().unwrap())
    {
        assert_eq!(p.method, m.planner.method);
        assert_eq!(s["method"], m.planner.method.name());
        assert_eq!(s["planned_asr_bps_hz"].as_f64().unwrap(), p.asr_bps_hz);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
