//! `eh-aware` against the yardstick (tools/yardstick, CasADi/IPOPT multi-start on (P1)): on
//! paper.toml and the four variants of docs/planner.md's table, every scheme's `eh-aware`
//! plan reaches at least the yardstick's stored best true ASR minus 0.2 % (the bar), and
//! passes the audit. The stored results are tools/yardstick/results/*.json (their README says
//! how they were made); each names its own overrides, so the missions come from the files.

use uavsim::mission::Method;
use uavsim::mission::{Mission, Override};
use uavsim::plan::plan_schemes;
use uavsim::Scheme;

const RESULTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tools/yardstick/results");
const VARIANTS: [&str; 5] = ["paper", "eve_close", "radius05", "alpha3", "n300"];

#[test]
fn eh_aware_is_within_a_fifth_of_a_percent_of_the_yardstick_or_above() {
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
            rows.push(format!(
                "{name:10} {} eh-aware {:.5} yardstick {best:.5} ({:+.3} %)",
                plan.scheme,
                plan.asr_bps_hz,
                100.0 * rel
            ));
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
