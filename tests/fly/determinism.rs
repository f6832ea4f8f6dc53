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

#[test]
fn monte_carlo_outcome_is_the_reduction_of_the_flown_run() {
    let m = mission_with(&["planner.method=\"baseline\""]);
    for &scheme in Scheme::all() {
        let plan = plan_scheme(&m, scheme, Method::Baseline).unwrap();
        let flight = Flight::of_plan(
            &m,
            &plan,
            RateModel::Adaptive,
            Channel::new(&m, ChannelMode::Stochastic),
        );
        for run in [0, 1, 17] {
            let o = run_outcome(&flight, 5, run);
            let f = flight.flown_run(5, run);
            assert_eq!((o.eve_x, o.eve_y), (f.eve_position.x, f.eve_position.y));
            let n = f.slots.len() as f64;
            let asr = f.slots.iter().map(|s| s.secrecy_bps_hz).sum::<f64>() / n;
            assert!((o.asr_bps_hz - asr).abs() < 1e-12);
            let tx = f.slots.iter().filter(|s| s.transmitting).count();
            let out = f
                .slots
                .iter()
                .filter(|s| s.transmitting && s.eve_bps_hz >= s.main_bps_hz)
                .count();
            assert_eq!(
                o.secrecy_outage_probability,
                (tx > 0).then(|| out as f64 / tx as f64)
            );
            let psi = flight.link.eh_threshold_mw * (1.0 - EH_OUTAGE_RELATIVE_TOLERANCE);
            let eh = f.slots.iter().filter(|s| s.harvested_mw < psi).count();
            assert_eq!(o.eh_outage_probability, eh as f64 / n);
            // Different runs draw different eavesdroppers.
            assert_ne!(f.eve_position, flight.flown_run(5, run + 1).eve_position);
        }
    }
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
