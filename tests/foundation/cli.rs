//! The `uavsim check` command, run as a user would.

use std::process::Command;

fn uavsim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_uavsim"))
}

#[test]
fn check_with_no_argument_uses_the_embedded_mission() {
    let dir = std::env::temp_dir().join(format!("uavsim-cli-{}", std::process::id()));
    let json = dir.join("check.json");
    let out = uavsim()
        .args(["check", "--json"])
        .arg(&json)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("mission \"paper\": valid"), "{text}");
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let rows = report["baseline"].as_array().unwrap();
    let asr: Vec<f64> = rows
        .iter()
        .map(|r| r["asr_bps_hz"].as_f64().unwrap())
        .collect();
    for (got, want) in asr.iter().zip([8.446, 0.469, 0.718]) {
        assert!((got - want).abs() < 1e-3, "{got} vs {want}");
    }
    assert!((report["margins"]["eh_zone_radius_bound"].as_f64().unwrap() - 9.4332).abs() < 1e-4);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_exits_with_code_2_and_names_the_key() {
    let out = uavsim()
        .args(["check", "--set", "geometry.altitude=-1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("--set geometry.altitude=-1: geometry.altitude = -1: must be > 0"),
        "{err}"
    );
    let out = uavsim()
        .args(["check", "/nonexistent/mission.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = uavsim().args(["check", "--bogus"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}
