//! The nominal plan under the two rate models: adaptive rates reproduce the summary of the
//! commit before fixed-rate coding (its Monte Carlo estimates within their errors, since the
//! generator changed); fixed rates (the default) show the outages of a plan made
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

/// The summary's fields that do not depend on the runs' draws: the channel (its `beta0`
/// calibration draws on its own stream), and per scheme the plan's numbers.
const EXACT_SCHEME_FIELDS: [&str; 6] = [
    "scheme",
    "method",
    "planned_asr_bps_hz",
    "planned_average_harvested_mw",
    "slots",
    "transmitting_slots",
];

/// The per-run quantities compared as Monte Carlo estimates: (mean field, its distribution).
const ESTIMATES: [(&str, &str); 4] = [
    ("realised_asr_mean_bps_hz", "asr_bps_hz"),
    ("secrecy_outage_probability", "secrecy_outage_probability"),
    ("eh_outage_probability", "eh_outage_probability"),
    ("average_harvested_mw", "average_harvested_mw"),
];

/// Two estimates of one mean from independent samples of `runs` runs each agree within this
/// many standard errors of their difference (12 comparisons: a false alarm about once in
/// a thousand seeds).
const AGREEMENT_STANDARD_ERRORS: f64 = 4.0;

/// Adaptive rates are the simulator of 569d17e: the same channel and plans, and, drawn on
/// another generator since issue 30 (xoshiro256++ for ChaCha8), the same laws. Every field that
/// does not depend on the draws is equal; every Monte Carlo estimate agrees with 569d17e's
/// within [`AGREEMENT_STANDARD_ERRORS`] standard errors of the difference of two independent
/// means (before issue 30 the whole summary was equal field by field).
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
    for field in ["mission", "channel_mode", "runs", "seed", "channel"] {
        assert_eq!(got[field], want[field], "{field}");
    }
    let runs = want["runs"].as_f64().unwrap();
    let (gs, ws) = (
        got["schemes"].as_array().unwrap(),
        want["schemes"].as_array().unwrap(),
    );
    assert_eq!(gs.len(), ws.len());
    for (g, w) in gs.iter().zip(ws) {
        for field in EXACT_SCHEME_FIELDS {
            assert_eq!(g[field], w[field], "{} {field}", w["scheme"]);
        }
        for (mean, distribution) in ESTIMATES {
            let value = |s: &Value| s[mean].as_f64().unwrap();
            let sd = |s: &Value| s["distributions"][distribution]["std"].as_f64().unwrap();
            let se = ((sd(g).powi(2) + sd(w).powi(2)) / runs).sqrt();
            let gap = (value(g) - value(w)).abs();
            assert!(
                gap <= AGREEMENT_STANDARD_ERRORS * se,
                "{} {mean}: {} against 569d17e's {} ({:.1} standard errors)",
                w["scheme"],
                value(g),
                value(w),
                gap / se
            );
        }
        assert_eq!(g["rates"], "adaptive");
        // The genie never misses D.
        assert_eq!(
            g["connection_outage_probability"].as_f64(),
            Some(0.0),
            "{g}"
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
