//! What a user reads when something is off: misspelt keys, unreadable files, a disc wider than
//! the zone, a broken constraint, a plan that never transmits, `plan` without `-o`; each run
//! as a user would, through the binary, with its exit code.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn uavsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_uavsim"))
        .args(args)
        .output()
        .unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The error text of a run that must be refused as bad input (exit 2).
fn refused(args: &[&str]) -> String {
    let out = uavsim(args);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    stderr(&out)
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("uavsim-messages-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The shipped paper mission with `from` replaced by `to` (once), written to `dir`.
fn paper_edited(dir: &Path, from: &str, to: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("missions/paper.toml")).unwrap();
    assert!(text.contains(from), "missions/paper.toml has no {from:?}");
    let path = dir.join("edited.toml");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path
}

#[test]
fn a_misspelt_required_key_names_the_key_it_resembles() {
    let dir = scratch("misspelt");
    let path = paper_edited(&dir, "eve_radius", "eve_raduis");
    let err = refused(&["check", path.to_str().unwrap()]);
    assert!(err.contains("geometry.eve_radius = (missing)"), "{err}");
    assert!(
        err.contains("geometry.eve_raduis"),
        "the misspelt key is named: {err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_unknown_key_suggests_the_nearest_known_key() {
    let err = refused(&["check", "--set", "geometry.zone_raduis=3.0"]);
    assert!(err.contains("unknown key"), "{err}");
    assert!(err.contains("did you mean geometry.zone_radius?"), "{err}");
    // Nothing is suggested for a key like no other.
    let err = refused(&["check", "--set", "geometry.qqqqqqqq=3.0"]);
    assert!(!err.contains("did you mean"), "{err}");
}

#[test]
fn a_missing_mission_file_is_named_with_the_file_beside_it() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let missing = root.join("missions/papr.toml");
    let err = refused(&["check", missing.to_str().unwrap()]);
    assert!(
        !err.contains("(unreadable)") && !err.contains("(file)"),
        "{err}"
    );
    assert!(err.contains("cannot read this mission file"), "{err}");
    assert!(err.contains("did you mean"), "{err}");
    assert!(err.contains("missions/paper.toml?"), "{err}");
}

#[test]
fn a_disc_wider_than_the_zone_is_refused() {
    let err = refused(&["check", "--set", "geometry.eve_radius=5"]);
    assert!(err.contains("geometry.eve_radius = 5"), "{err}");
    assert!(err.contains("smaller than the flying zone"), "{err}");
    // Just below the zone radius (3.75 on the paper mission) is a valid mission.
    let out = uavsim(&["check", "--set", "geometry.eve_radius=3.7"]);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn check_states_the_budgets_as_sums_of_powers_and_as_energies() {
    let out = uavsim(&["check"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8(out.stdout).unwrap();
    // The paper mission: P_bar_S = P_bar_J = 0.5 mW over 100 slots of T = 2 s.
    assert!(
        text.contains("may sum to 50.000 mW for the source and 50.000 mW"),
        "{text}"
    );
    assert!(
        text.contains("energies 1.0000 and 1.0000 mJ over T = 2 s"),
        "{text}"
    );
    assert!(!text.contains("Some(") && !text.contains("None"), "{text}");
}

#[test]
fn a_broken_constraint_is_named_with_its_slot_in_words() {
    let dir = scratch("broken");
    let plan = dir.join("plan.json");
    let out = uavsim(&[
        "plan",
        "--method",
        "baseline",
        "--scheme",
        "fuj",
        "-o",
        plan.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    // Move the source's 50th position onto the jammer's.
    let mut file: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&plan).unwrap()).unwrap();
    let scheme = &mut file["schemes"][0];
    scheme["q_s"][49] = scheme["q_j"][49].clone();
    std::fs::write(&plan, serde_json::to_vec(&file).unwrap()).unwrap();
    let err = refused(&["fly", plan.to_str().unwrap(), "--runs", "2"]);
    // The move onto the jammer breaks the speed limit (C6) into or out of slot 50 first.
    assert!(err.contains("C6 violated by"), "{err}");
    assert!(
        err.contains("at slot 49") || err.contains("at slot 50"),
        "{err}"
    );
    assert!(!err.contains("Some(") && !err.contains("None"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plan_without_an_output_file_says_that_it_wrote_none() {
    let out = uavsim(&["plan", "--method", "baseline", "--scheme", "gjt"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("no plan file written (give -o PLAN.json"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_plan_that_never_transmits_is_reported_in_words() {
    // Tight outage targets: WoJ's codes cannot carry a secret in any slot.
    let out = uavsim(&[
        "plan",
        "--scheme",
        "woj",
        "--set",
        "planner.connection_outage_max=0.05",
        "--set",
        "planner.secrecy_outage_max=0.05",
        "--set",
        "planner.eh_outage_max=0.25",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("WoJ: the plan never transmits"), "{err}");
    assert!(err.contains("loosen planner.secrecy_outage_max"), "{err}");
}

#[test]
fn an_outage_plan_states_how_its_design_was_made() {
    // The outage planner's climb runs a fixed two iterations per pass: its status says so, and
    // never claims the mission's `max_iterations` cap (50) was reached.
    let dir = scratch("status");
    let plan = dir.join("plan.json");
    let out = uavsim(&[
        "plan",
        "--scheme",
        "fuj",
        "--set",
        "planner.connection_outage_max=0.05",
        "--set",
        "planner.secrecy_outage_max=0.05",
        "--set",
        "planner.eh_outage_max=0.25",
        "-o",
        plan.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let file: serde_json::Value = serde_json::from_slice(&std::fs::read(&plan).unwrap()).unwrap();
    let scheme = &file["schemes"][0];
    let status = scheme["status"].as_str().unwrap();
    let candidate = scheme["reliability"]["candidate"].as_str().unwrap();
    let max_iterations = file["mission"]["planner"]["max_iterations"]
        .as_u64()
        .unwrap();
    let iterations = scheme["iterations"].as_u64().unwrap();
    assert!(
        iterations < max_iterations,
        "{iterations} of {max_iterations}"
    );
    match candidate {
        "outage-planned" => assert_eq!(status, "fixed-iterations"),
        "nominal" => assert_eq!(status, "converged"),
        other => panic!("candidate {other}"),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
