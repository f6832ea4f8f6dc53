//! `eh-aware` against the yardstick (tools/yardstick, CasADi/IPOPT multi-start on (P1)): on
//! paper.toml and the four variants of docs/planner.md's table, every scheme's `eh-aware`
//! plan reaches at least the yardstick's stored best true ASR minus 0.2 % (the bar), and
//! passes the audit. The stored results are tools/yardstick/results/*.json (their README says
//! how they were made); each names its own overrides, so the missions come from the files.
//!
//! The same plans are held to the planner's own earlier quality: at least the true ASR that
//! `eh-aware` reached at commit 98b5e66, before the planner-speed work (issue 14), minus
//! [`QUALITY_SLACK_BPS_HZ`] (tests/data/eh-aware-asr-98b5e66.json).

use uavsim::mission::Method;
use uavsim::mission::{Mission, Override};
use uavsim::plan::plan_schemes;
use uavsim::Scheme;

const RESULTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tools/yardstick/results");
const VARIANTS: [&str; 5] = ["paper", "eve_close", "radius05", "alpha3", "n300"];
const BEFORE_SPEED: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/eh-aware-asr-98b5e66.json"
);
/// How far below its value of 98b5e66 a scheme's true ASR may fall (bits/s/Hz).
const QUALITY_SLACK_BPS_HZ: f64 = 1e-4;

#[test]
fn eh_aware_is_within_a_fifth_of_a_percent_of_the_yardstick_or_above() {
    let before: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(BEFORE_SPEED).expect(BEFORE_SPEED)).unwrap();
    let mut rows = Vec::new();
    for name in VARIANTS {
        let path = format!("{RESULTS}/{name}.json");
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let ys: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(ys["mission_file"], "missions/paper.toml", "{path}");
        let overrides: Vec<Override> = ys["overrides"]
            .as_array()
            .unwrap()
            .iter()
            .map(|o| Override::parse(o.as_str().unwrap()).unwrap())
            .collect();
        let m = Mission::load(None, &overrides).unwrap();
        assert_eq!(
            ys["mission"]["time"]["slots"].as_u64().unwrap() as usize,
            m.time.slots,
            "{path}"
        );
        let plans = plan_schemes(&m, Scheme::all(), Method::EhAware).unwrap();
        for plan in plans {
            let y = ys["schemes"]
                .as_array()
                .unwrap()
                .iter()
                .find(|s| s["scheme"] == plan.scheme.name())
                .unwrap_or_else(|| panic!("{path}: no {}", plan.scheme));
            let best = y["best_asr_bps_hz"].as_f64().unwrap();
            assert!(plan.audit.passes(1e-6), "{name} {}", plan.scheme);
            let rel = plan.asr_bps_hz / best - 1.0;
            let earlier = before["asr_bps_hz"][name][plan.scheme.name()]
                .as_f64()
                .unwrap_or_else(|| panic!("{BEFORE_SPEED}: no {name} {}", plan.scheme));
            rows.push(format!(
                "{name:10} {} eh-aware {:.7} yardstick {best:.5} ({:+.3} %), 98b5e66 {earlier:.7} ({:+.2e})",
                plan.scheme,
                plan.asr_bps_hz,
                100.0 * rel,
                plan.asr_bps_hz - earlier
            ));
            assert!(
                plan.asr_bps_hz >= earlier - QUALITY_SLACK_BPS_HZ,
                "{name} {}: eh-aware {} is more than {QUALITY_SLACK_BPS_HZ} below its {earlier} of 98b5e66",
                plan.scheme,
                plan.asr_bps_hz
            );
            assert!(
                rel >= -0.002,
                "{name} {}: eh-aware {} is more than 0.2 % below the yardstick's {best}",
                plan.scheme,
                plan.asr_bps_hz
            );
        }
    }
    eprintln!("{}", rows.join("\n"));
    assert_eq!(rows.len(), 15);
}

/// Two eavesdroppers (missions/two-eves.toml): the yardstick's NLP takes the largest of their
/// rates; every scheme's `eh-aware` plan passes the audit and reaches the stored best at least
/// (minus 0.2 %, the bar of the five missions above).
#[test]
fn eh_aware_beats_the_yardstick_with_two_eavesdroppers() {
    let path = format!("{RESULTS}/two-eves.json");
    let ys: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(ys["mission_file"], "missions/two-eves.toml", "{path}");
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/two-eves.toml");
    let m = Mission::load(Some(&file), &[]).unwrap();
    assert_eq!(
        ys["mission"]["eavesdropper"].as_array().map(Vec::len),
        Some(2)
    );
    for plan in plan_schemes(&m, Scheme::all(), Method::EhAware).unwrap() {
        let best = ys["schemes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["scheme"] == plan.scheme.name())
            .unwrap()["best_asr_bps_hz"]
            .as_f64()
            .unwrap();
        println!(
            "two-eves {} eh-aware {:.5} yardstick {best:.5} ({:+.2} %)",
            plan.scheme,
            plan.asr_bps_hz,
            100.0 * (plan.asr_bps_hz / best - 1.0)
        );
        assert!(plan.audit.passes(1e-6), "{}", plan.scheme);
        assert!(
            plan.asr_bps_hz >= best * (1.0 - 0.002),
            "{}: eh-aware {} below the yardstick's {best}",
            plan.scheme,
            plan.asr_bps_hz
        );
    }
}
