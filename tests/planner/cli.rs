//! `uavsim plan`: the plan file and the summary table.

use std::process::Command;
use uavsim::plan_file::PlanFile;

fn uavsim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_uavsim"))
}

#[test]
fn plan_writes_a_readable_plan_file_and_a_table() {
    let dir = std::env::temp_dir().join(format!("uavsim-plan-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plan.json");
    let out = uavsim()
        .args([
            "plan",
            "--set",
            "time.slots=20",
            "--scheme",
            "all",
            "--method",
            "paper",
            "-o",
        ])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    for word in ["scheme", "ASR", "FUJ", "GJT", "WoJ", "paper", "converged"] {
        assert!(stdout.contains(word), "{word} missing from\n{stdout}");
    }
    let file = PlanFile::read(&path).unwrap();
    assert_eq!(file.schemes.len(), 3);
    assert_eq!(file.mission.time.slots, 20);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let s = &json["schemes"][1];
    assert_eq!(s["scheme"], "GJT");
    for key in [
        "method",
        "status",
        "asr_bps_hz",
        "smooth_objective_bps_hz",
        "iterations",
        "history",
        "audit",
        "plan_seconds",
        "p_s_mw",
        "p_j_mw",
        "zeta",
        "q_s",
        "q_j",
        "isr_bps_hz",
        "harvested_mw",
    ] {
        assert!(!s[key].is_null(), "plan file lacks {key}");
    }
    assert_eq!(s["q_s"][0], serde_json::json!([-3.0, 2.0]));
    assert!(s["audit"]["max_violation"].as_f64().unwrap() <= 1e-7);
    let h = &s["history"][1];
    for key in [
        "iteration",
        "block",
        "asr_bps_hz",
        "objective_bps_hz",
        "solver_status",
        "seconds",
        "accepted",
    ] {
        assert!(!h[key].is_null(), "history entry lacks {key}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plan_defaults_to_the_missions_method_and_rejects_bad_flags() {
    let out = uavsim()
        .args([
            "plan",
            "--set",
            "time.slots=20",
            "--set",
            "planner.method=\"baseline\"",
            "--scheme",
            "woj",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("baseline") && stdout.contains("not-optimised"),
        "{stdout}"
    );
    assert!(!stdout.contains("FUJ"));
    for bad in [
        vec!["plan", "--scheme", "xyz"],
        vec!["plan", "--method", "magic"],
        vec!["plan", "--set", "time.slots=0"],
    ] {
        let out = uavsim().args(&bad).output().unwrap();
        assert_eq!(
            out.status.code(),
            Some(2),
            "{bad:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
