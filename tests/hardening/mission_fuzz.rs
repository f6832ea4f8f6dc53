//! Property tests of the mission parser and validator over mutations of paper.toml: wrong
//! types, NaN and infinities, negative and huge values, missing lines and sections, unknown and
//! duplicate keys, arbitrary bytes. The loader must never panic; every rejection is an
//! `InputError` with an origin, a key, a value and a rule.

use proptest::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};
use uavsim::mission::{Mission, Override, PAPER_MISSION_TOML};
use uavsim::InputError;

/// Replacement values: every TOML type, plus the numbers most likely to break arithmetic.
fn junk_value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("-1".to_string()),
        Just("0".to_string()),
        Just("0.0".to_string()),
        Just("1e308".to_string()),
        Just("-1e308".to_string()),
        Just("1000000000".to_string()),
        Just("9223372036854775807".to_string()),
        Just("\"text\"".to_string()),
        Just("\"\"".to_string()),
        Just("true".to_string()),
        Just("[]".to_string()),
        Just("[1.0]".to_string()),
        Just("[1.0, 2.0, 3.0]".to_string()),
        Just("[nan, 0.0]".to_string()),
        Just("{ a = 1 }".to_string()),
        Just("1979-05-27".to_string()),
        any::<f64>().prop_map(|x| format!("{x:?}")),
        any::<i64>().prop_map(|x| x.to_string()),
        (-1e3f64..1e3).prop_map(|x| format!("{x:?}")),
    ]
}

fn check_outcome(result: std::thread::Result<Result<Mission, InputError>>, input: &str) {
    match result {
        Err(_) => panic!("the mission loader panicked on:\n{input}"),
        Ok(Ok(m)) => {
            // Whatever is accepted must satisfy the documented ranges.
            assert!(m.time.slots >= 2 && m.time.slots <= uavsim::mission::MAX_SLOTS);
            assert!(m.geometry.altitude > 0.0 && m.geometry.altitude.is_finite());
            assert!(m.source.peak_power_mw >= m.source.average_power_mw);
            if let Some(eta) = m.link.eh_efficiency {
                assert!(eta > 0.0 && eta <= 1.0);
            }
            // And what is accepted can be worked on: the check report (baseline and audit of
            // every scheme) does not panic.
            let report = catch_unwind(AssertUnwindSafe(|| uavsim::report::check_report(&m)));
            assert!(
                report.is_ok(),
                "check panicked on an accepted mission:\n{input}"
            );
        }
        Ok(Err(e)) => {
            assert!(
                !e.origin.is_empty()
                    && !e.key.is_empty()
                    && !e.value.is_empty()
                    && !e.rule.is_empty(),
                "{e:?}"
            );
        }
    }
}

fn load_text(text: &str) -> std::thread::Result<Result<Mission, InputError>> {
    catch_unwind(AssertUnwindSafe(|| {
        Mission::from_toml_str(text, "fuzz.toml", &[])
    }))
}

/// The lines of paper.toml that hold a `key = value`.
fn value_lines() -> Vec<usize> {
    PAPER_MISSION_TOML
        .lines()
        .enumerate()
        .filter(|(_, l)| l.contains('=') && !l.trim_start().starts_with('#'))
        .map(|(i, _)| i)
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn replacing_a_value_never_panics(line_pick in any::<prop::sample::Index>(), value in junk_value()) {
        let lines = value_lines();
        let target = lines[line_pick.index(lines.len())];
        let text: String = PAPER_MISSION_TOML
            .lines()
            .enumerate()
            .map(|(i, l)| if i == target {
                let key = l.split('=').next().unwrap();
                format!("{key}= {value}\n")
            } else {
                format!("{l}\n")
            })
            .collect();
        check_outcome(load_text(&text), &text);
    }

    #[test]
    fn deleting_duplicating_and_adding_lines_never_panics(
        ops in prop::collection::vec((0usize..3, any::<prop::sample::Index>(), "[a-z_]{1,12}"), 1..6)
    ) {
        let mut lines: Vec<String> = PAPER_MISSION_TOML.lines().map(str::to_string).collect();
        for (op, at, word) in ops {
            if lines.is_empty() { break; }
            let i = at.index(lines.len());
            match op {
                0 => { lines.remove(i); }
                1 => { let l = lines[i].clone(); lines.insert(i, l); }
                _ => { lines.insert(i, format!("{word} = 1.0")); }
            }
        }
        let text = lines.join("\n");
        check_outcome(load_text(&text), &text);
    }

    #[test]
    fn arbitrary_text_and_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let dir = std::env::temp_dir().join(format!("uavsim-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("m.toml");
        std::fs::write(&path, &bytes).unwrap();
        let r = catch_unwind(AssertUnwindSafe(|| Mission::load(Some(&path), &[])));
        check_outcome(r, &String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn arbitrary_overrides_never_panic(key in "[a-z_.]{0,24}", value in junk_value()) {
        let text = format!("{key}={value}");
        let r = catch_unwind(AssertUnwindSafe(|| {
            let o = Override::parse(&text)?;
            Mission::load(None, &[o])
        }));
        check_outcome(r, &text);
    }
}

#[test]
fn huge_slot_and_run_counts_are_refused_before_anything_is_allocated() {
    // If validation came after allocation, 10^9 slots of a design would take tens of GB; the
    // loader must answer at once with the rule.
    let started = std::time::Instant::now();
    for set in ["time.slots=1000000000", "simulation.runs=1000000000"] {
        let e = Mission::load(None, &[Override::parse(set).unwrap()]).unwrap_err();
        assert!(e.rule.contains("whole number from"), "{e}");
    }
    assert!(started.elapsed().as_secs_f64() < 1.0);
}
