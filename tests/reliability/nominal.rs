//! The nominal plan under the two rate models: adaptive rates reproduce the summary of the
//! commit before fixed-rate coding; fixed rates (the default) show the outages of a plan made
//! for the mean channel.

use super::{plan_and_fly, read_json, scratch};
use serde_json::Value;
use std::path::Path;

/// `uavsim plan-and-fly --set planner.method="paper" --runs 300 --record-runs 0` (the paper
/// mission, Algorithm 1) by the binary of 569d17e, before fixed-rate coding: the simulator then
/// let the source adapt its rate to each slot's realised channels. Algorithm 1's plans are
/// byte-identical since (tests/foundation/golden.rs); `eh-aware`'s changed on purpose with the
/// planner-speed work (issue 14), so the comparison of the two simulators uses Algorithm 1.
const REFERENCE: &str = "tests/data/summary-569d17e-paper-method-paper-300-runs.json";
/// The planning method of the reference run.
const REFERENCE_METHOD: &str = "planner.method=\"paper\"";

/// Every field of `want` is in `got` with the same value (recursively); `format_version` may
/// differ, and `got` may have more fields.
fn same_fields(want: &Value, got: &Value, path: &str, differ: &mut Vec<String>) {
    match (want, got) {
        (Value::Object(w), Value::Object(g)) => {
            for (k, v) in w {
                if k == "format_version" {
                    continue;
                }
                match g.get(k) {
                    Some(gv) => same_fields(v, gv, &format!("{path}.{k}"), differ),
                    None => differ.push(format!("{path}.{k} missing")),
                }
            }
        }
        (Value::Array(w), Value::Array(g)) if w.len() == g.len() => {
            for (i, (a, b)) in w.iter().zip(g).enumerate() {
                same_fields(a, b, &format!("{path}[{i}]"), differ);
            }
        }
        _ if want == got => {}
        _ => differ.push(format!("{path}: {want} != {got}")),
    }
}

#[test]
fn adaptive_rates_reproduce_the_summary_before_fixed_rate_coding() {
    let dir = scratch("adaptive");
    let out = plan_and_fly(
        &dir,
        &[REFERENCE_METHOD],
        &["--runs", "300", "--rates", "adaptive"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got = read_json(&dir.join("paper.summary.json"));
    let want = read_json(&Path::new(env!("CARGO_MANIFEST_DIR")).join(REFERENCE));
    let mut differ = Vec::new();
    same_fields(&want, &got, "", &mut differ);
    assert!(differ.is_empty(), "adaptive summary differs: {differ:#?}");
    for s in got["schemes"].as_array().unwrap() {
        assert_eq!(s["rates"], "adaptive");
        // The genie never misses D.
        assert_eq!(
            s["connection_outage_probability"].as_f64(),
            Some(0.0),
            "{s}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_nominal_plan_flown_with_fixed_rates_shows_its_outages() {
    let dir = scratch("nominal-fixed");
    let out = plan_and_fly(&dir, &[], &["--runs", "300"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary = read_json(&dir.join("paper.summary.json"));
    let plan = read_json(&dir.join("paper.plan.json"));
    for (s, p) in summary["schemes"]
        .as_array()
        .unwrap()
        .iter()
        .zip(plan["schemes"].as_array().unwrap())
    {
        let scheme = s["scheme"].as_str().unwrap();
        assert_eq!(s["rates"], "fixed", "{scheme}");
        assert!(
            p["reliability"].is_null(),
            "{scheme}: a nominal plan predicts nothing"
        );
        // Codes of the mean channel: R_B = I_M and R_S = [I_M - I_E,max]_+ of the mean gains,
        // so D misses about every other codeword under fading, and the delivered rate is far
        // below the planned one.
        let conn = s["connection_outage_probability"].as_f64().unwrap();
        assert!(conn > 0.2, "{scheme}: connection outage {conn}");
        let planned = s["planned_asr_bps_hz"].as_f64().unwrap();
        let realised = s["realised_asr_mean_bps_hz"].as_f64().unwrap();
        assert!(
            realised < 0.8 * planned,
            "{scheme}: {realised} vs {planned}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
