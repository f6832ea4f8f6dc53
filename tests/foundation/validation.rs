//! Every validation rule of docs/mission-format.md: a bad mission and the expected message
//! (origin, key, value, rule).

use uavsim::mission::{Mission, Override, PAPER_MISSION_TOML};
use uavsim::InputError;

/// The paper mission text with `line` (a whole `key = value` line of section `[section]`)
/// replaced by `replacement` (or removed when empty).
fn edited(section: &str, key: &str, replacement: &str) -> String {
    let mut out = String::new();
    let mut current = String::new();
    let mut done = false;
    for line in PAPER_MISSION_TOML.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            current = t.trim_matches(|c| c == '[' || c == ']').to_string();
        }
        if current == section
            && t.split('=').next().map(str::trim) == Some(key)
            && !t.starts_with('[')
        {
            out.push_str(replacement);
            out.push('\n');
            done = true;
            continue;
        }
        out.push_str(line);
        out.push('\n');
    }
    assert!(done, "no {section}.{key} in paper.toml");
    out
}

fn err_of(text: &str) -> InputError {
    Mission::from_toml_str(text, "bad.toml", &[]).expect_err("mission should be rejected")
}

fn err_set(sets: &[&str]) -> InputError {
    let overrides: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
    Mission::load(None, &overrides).expect_err("mission should be rejected")
}

fn expect(e: &InputError, origin: &str, key: &str, value: &str, rule: &str) {
    assert_eq!(e.origin, origin, "{e}");
    assert_eq!(e.key, key, "{e}");
    assert!(
        e.value.contains(value),
        "value {:?} lacks {value:?}: {e}",
        e.value
    );
    assert!(
        e.rule.contains(rule),
        "rule {:?} lacks {rule:?}: {e}",
        e.rule
    );
    let shown = e.to_string();
    assert!(
        shown.contains(origin) && shown.contains(key) && shown.contains(rule),
        "{shown}"
    );
}

#[test]
fn the_paper_mission_is_valid_and_round_trips() {
    let m = Mission::paper();
    assert_eq!(m.time.slots, 100);
    let again = Mission::from_table(m.to_table(), "round-trip", &[]).unwrap();
    assert_eq!(m, again);
}

#[test]
fn syntax_errors_name_the_file() {
    let e = err_of("name = \"x\"\n[time\nslots = 3");
    expect(&e, "bad.toml", "(TOML syntax)", "", "TOML parse error");
    // Duplicate keys are a TOML error too.
    let e = err_of(&format!("{PAPER_MISSION_TOML}\n[time]\nslots = 3\n"));
    assert_eq!(e.key, "(TOML syntax)");
}

#[test]
fn unknown_keys_and_sections_are_rejected() {
    let e = err_of(&edited(
        "geometry",
        "altitude",
        "altitude = 1.5\naltitud = 2.0",
    ));
    expect(&e, "bad.toml", "geometry.altitud", "2.0", "unknown key");
    let e = err_of(&format!("{PAPER_MISSION_TOML}\n[weather]\nwind = 3\n"));
    expect(&e, "bad.toml", "weather", "wind", "unknown key");
}

#[test]
fn missing_keys_and_sections_are_rejected() {
    let e = err_of(&edited("link", "path_loss_exponent", ""));
    expect(
        &e,
        "bad.toml",
        "link.path_loss_exponent",
        "(missing)",
        "required",
    );
    let text: String = PAPER_MISSION_TOML.replace("[jammer]", "[jammer_x]");
    let e = err_of(&text);
    expect(&e, "bad.toml", "jammer", "(missing)", "section is required");
    // Optional sections take their documented defaults.
    let start = PAPER_MISSION_TOML.find("[simulation]").unwrap();
    let m = Mission::from_toml_str(&PAPER_MISSION_TOML[..start], "short.toml", &[]).unwrap();
    assert_eq!((m.simulation.runs, m.simulation.seed), (1000, 1));
}

#[test]
fn wrong_types_are_rejected() {
    let e = err_of(&edited("geometry", "altitude", "altitude = \"high\""));
    expect(
        &e,
        "bad.toml",
        "geometry.altitude",
        "high",
        "must be a number",
    );
    let e = err_of(&edited("time", "slots", "slots = 100.5"));
    expect(&e, "bad.toml", "time.slots", "100.5", "whole number");
    let e = err_of(&edited("source", "start", "start = [1.0]"));
    expect(&e, "bad.toml", "source.start", "[1.0]", "point [x, y]");
    let e = err_of(&edited("source", "start", "start = [1.0, \"a\"]"));
    expect(&e, "bad.toml", "source.start", "", "point [x, y]");
}

#[test]
fn non_finite_values_are_rejected() {
    let e = err_of(&edited("geometry", "eve_radius", "eve_radius = nan"));
    expect(&e, "bad.toml", "geometry.eve_radius", "nan", "finite");
    let e = err_of(&edited("link", "noise_dbm", "noise_dbm = -inf"));
    expect(&e, "bad.toml", "link.noise_dbm", "inf", "finite");
    let e = err_of(&edited(
        "geometry",
        "destination",
        "destination = [0.0, inf]",
    ));
    expect(
        &e,
        "bad.toml",
        "geometry.destination",
        "inf",
        "point [x, y]",
    );
}

#[test]
fn out_of_range_values_are_rejected() {
    let cases: &[(&str, &str, &str)] = &[
        ("geometry.altitude=0.0", "geometry.altitude", "must be > 0"),
        (
            "geometry.eve_radius=-0.1",
            "geometry.eve_radius",
            "must be >= 0",
        ),
        ("time.duration_s=-2.0", "time.duration_s", "must be > 0"),
        ("time.slots=1", "time.slots", "from 2 to 10000"),
        ("time.slots=1000000000", "time.slots", "from 2 to 10000"),
        (
            "simulation.runs=1000000000",
            "simulation.runs",
            "from 1 to 10000000",
        ),
        (
            "simulation.seed=-1",
            "simulation.seed",
            "whole number from 0",
        ),
        ("link.eh_efficiency=1.5", "link.eh_efficiency", "(0, 1]"),
        (
            "link.path_loss_exponent=1.5",
            "link.path_loss_exponent",
            "[2, 6]",
        ),
        (
            "source.peak_power_mw=0.4",
            "source.peak_power_mw",
            "peak power must be >= the average",
        ),
        (
            "channel.environment=\"rural\"",
            "channel.environment",
            "must be one of",
        ),
        (
            "channel.los_a=3.0",
            "channel.los_a",
            "urban preset has los_a = 9.61",
        ),
        (
            "channel.small_scale=\"nakagami\"",
            "channel.small_scale",
            "none, rician",
        ),
        (
            "planner.method=\"magic\"",
            "planner.method",
            "must be one of",
        ),
        ("planner.tolerance=0.0", "planner.tolerance", "(0, 1000]"),
        ("name=\"../etc\"", "name", "file-name-safe"),
    ];
    for (set, key, rule) in cases {
        let e = err_set(&[set]);
        expect(&e, &format!("--set {set}"), key, "", rule);
    }
    // A custom environment needs its own a and b.
    let e = err_set(&["channel.environment=\"custom\""]);
    expect(
        &e,
        "<embedded paper mission>",
        "channel.los_a",
        "(missing)",
        "required",
    );
}

#[test]
fn infeasible_missions_are_rejected_with_the_margin() {
    // Zone edge beyond the corrected EH bound 9.4332 (both UAVs at peak).
    let e = err_set(&["geometry.zone_radius=10.0"]);
    expect(
        &e,
        "<embedded paper mission>",
        "geometry.zone_radius",
        "10",
        "needs zone_radius <= 9.4332",
    );
    // Launch site outside the zone.
    let e = err_set(&["source.start=[-3.5, 2.0]"]);
    expect(
        &e,
        "<embedded paper mission>",
        "source.start",
        "-3.5",
        "outside the flying zone",
    );
    let e = err_set(&["jammer.end=[3.5, -2.0]"]);
    expect(
        &e,
        "<embedded paper mission>",
        "jammer.end",
        "3.5",
        "outside the flying zone",
    );
    // Landing unreachable: 6.0 to fly, 100 moves of 0.05 = 5.0.
    let e = err_set(&["geometry.max_speed=2.5"]);
    expect(
        &e,
        "<embedded paper mission>",
        "source.end",
        "3",
        "covers at most 5.0000",
    );
    // Launch sites closer than the safety distance.
    let e = err_set(&["jammer.start=[-3.0, 1.9]"]);
    expect(
        &e,
        "<embedded paper mission>",
        "jammer.start",
        "1.9",
        "closer than geometry.safety_distance",
    );
    // Landing sites so close that the last positions cannot keep the safety distance.
    let e = err_set(&["jammer.end=[3.0, 2.0]", "geometry.safety_distance=0.5"]);
    expect(
        &e,
        "<embedded paper mission>",
        "jammer.end",
        "",
        "closer than geometry.safety_distance",
    );
    // EH unreachable even above D: tiny peak powers.
    let e = err_set(&[
        "source.average_power_mw=0.001",
        "source.peak_power_mw=0.001",
        "jammer.average_power_mw=0.001",
        "jammer.peak_power_mw=0.001",
    ]);
    expect(
        &e,
        "<embedded paper mission>",
        "link.eh_threshold_dbm",
        "-20",
        "unreachable even right above",
    );
}

#[test]
fn overrides_are_validated_like_the_file() {
    let e = Override::parse("geometry.altitude").unwrap_err();
    assert!(e.rule.contains("section.key=VALUE"), "{e}");
    let e = Override::parse("geometry.eve_estimate=[0.8,").unwrap_err();
    expect(
        &e,
        "--set geometry.eve_estimate=[0.8,",
        "geometry.eve_estimate",
        "[0.8,",
        "TOML syntax",
    );
    let e = err_set(&["geometry.altitudee=2.0"]);
    expect(
        &e,
        "--set geometry.altitudee=2.0",
        "geometry.altitudee",
        "2.0",
        "unknown key",
    );
    let e = err_set(&["a.b.c=1"]);
    assert!(e.rule.contains("one dot"), "{e}");
    // A bare word is taken as a string, and a valid override works.
    let o = Override::parse("channel.environment=suburban").unwrap();
    let m = Mission::load(None, &[o]).unwrap();
    assert_eq!(m.channel.los_a, 4.88);
    let m = super::paper_with(&["geometry.eve_estimate=[0.8,0.0]"]);
    assert_eq!(m.geometry.eve_estimate.unwrap().x, 0.8);
}

#[test]
fn files_that_are_not_utf8_or_missing_are_rejected() {
    let dir = std::env::temp_dir().join(format!("uavsim-val-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bin.toml");
    std::fs::write(&path, b"name = \"a\xff\"\n").unwrap();
    let e = Mission::load(Some(&path), &[]).unwrap_err();
    assert!(
        e.rule.contains("UTF-8") && e.origin.ends_with("bin.toml"),
        "{e}"
    );
    let e = Mission::load(Some(&dir.join("nope.toml")), &[]).unwrap_err();
    assert!(e.rule.contains("cannot read"), "{e}");
    let empty = dir.join("empty.toml");
    std::fs::write(&empty, b"").unwrap();
    let e = Mission::load(Some(&empty), &[]).unwrap_err();
    expect(
        &e,
        &empty.display().to_string(),
        "time",
        "(missing)",
        "required",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
