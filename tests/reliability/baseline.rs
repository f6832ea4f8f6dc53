//! The outage-constrained planner against the back-off baseline (the nominal plan with its
//! codes at the same quantiles), and its determinism.

use super::{plan_and_fly_on, read_json, scratch};
use serde_json::Value;
use std::process::Command;

/// `uavsim plan --scheme all` with `sets`: the plan file.
fn plan(name: &str, sets: &[&str]) -> Value {
    let dir = scratch(name);
    let file = dir.join("plan.json");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_uavsim"));
    cmd.args(["plan", "--scheme", "all"]);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let out = cmd.arg("-o").arg(&file).output().expect("run uavsim");
    assert!(
        out.status.success(),
        "{sets:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = read_json(&file);
    let _ = std::fs::remove_dir_all(&dir);
    v
}

#[test]
fn the_planner_delivers_at_least_the_back_off_baseline() {
    let cases: [&[&str]; 3] = [
        &[
            "planner.connection_outage_max=0.05",
            "planner.secrecy_outage_max=0.05",
        ],
        &[
            "planner.connection_outage_max=0.1",
            "planner.secrecy_outage_max=0.1",
        ],
        &[
            "planner.connection_outage_max=0.05",
            "planner.secrecy_outage_max=0.05",
            "planner.eh_outage_max=0.25",
        ],
    ];
    let mut compared = 0;
    for (i, sets) in cases.iter().enumerate() {
        let v = plan(&format!("baseline-{i}"), sets);
        for p in v["schemes"].as_array().unwrap() {
            let scheme = p["scheme"].as_str().unwrap();
            let r = &p["reliability"];
            let delivered = r["delivered_asr_bps_hz"].as_f64().unwrap();
            let backoff = r["backoff_delivered_asr_bps_hz"].as_f64().unwrap();
            // The baseline keeps the mean-channel zeta: it competes only where that meets the
            // EH target (or there is none).
            let eh_target = r["targets"]["eh_outage_max"].as_f64();
            let baseline_feasible =
                eh_target.is_none_or(|t| r["backoff_eh_outage"].as_f64().unwrap() <= t);
            if baseline_feasible {
                assert!(
                    delivered >= backoff - 1e-9,
                    "{sets:?} {scheme}: delivered {delivered} < back-off {backoff}"
                );
                compared += 1;
            }
            // The plan's codes are what it predicts from: R_S > 0 exactly in its transmitting
            // slots, and 0 <= R_S <= R_B.
            let r_b = p["codeword_rate_bps_hz"].as_array().unwrap();
            let r_s = p["secrecy_rate_bps_hz"].as_array().unwrap();
            let tx = r_s.iter().filter(|x| x.as_f64().unwrap() > 0.0).count();
            assert_eq!(
                tx as u64,
                r["transmitting_slots"].as_u64().unwrap(),
                "{scheme}"
            );
            for (b, s) in r_b.iter().zip(r_s) {
                let (b, s) = (b.as_f64().unwrap(), s.as_f64().unwrap());
                assert!((0.0..=b).contains(&s), "{scheme}: R_S {s} R_B {b}");
            }
        }
    }
    // Both no-EH cases compare all three schemes.
    assert!(compared >= 6, "compared {compared}");
}

/// A plan file with its wall-clock fields set to 0.
fn without_wall_clock(mut v: Value) -> Value {
    for s in v["schemes"].as_array_mut().unwrap() {
        s["plan_seconds"] = 0.0.into();
        for h in s["history"].as_array_mut().unwrap() {
            h["seconds"] = 0.0.into();
        }
    }
    v
}

#[test]
fn plans_with_targets_do_not_depend_on_the_thread_count() {
    let sets = [
        "time.slots=40",
        "planner.connection_outage_max=0.05",
        "planner.secrecy_outage_max=0.05",
        "planner.eh_outage_max=0.3",
    ];
    same_bytes_on_one_and_two_threads("fixed", &sets);
    // The feedback planner's plans (their margins, predictions and the flight with feedback).
    let feedback = [
        "time.slots=40",
        "simulation.rates=\"feedback\"",
        "planner.secrecy_outage_max=0.05",
        "planner.eh_outage_max=0.3",
    ];
    same_bytes_on_one_and_two_threads("feedback", &feedback);
}

/// `plan-and-fly` with `sets` on 1 and 2 threads: the same plan (but wall clocks) and summary.
fn same_bytes_on_one_and_two_threads(name: &str, sets: &[&str]) {
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let dir = scratch(&format!("threads-{name}-{threads}"));
        let out = plan_and_fly_on(&dir, sets, &["--runs", "200"], Some(threads));
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let plan = without_wall_clock(read_json(&dir.join("paper.plan.json")));
        let summary = std::fs::read(dir.join("paper.summary.json")).unwrap();
        outputs.push((plan, summary));
        let _ = std::fs::remove_dir_all(&dir);
    }
    assert!(
        outputs[0].0 == outputs[1].0,
        "{name}: plans differ between 1 and 2 threads"
    );
    assert!(
        outputs[0].1 == outputs[1].1,
        "{name}: summaries differ between 1 and 2 threads"
    );
    if name == "feedback" {
        let r = &outputs[0].0["schemes"][0]["reliability"];
        assert_eq!(r["rates"], "feedback", "{r}");
    }
}
