//! The value-of-feedback section of docs/results.md, from the results.csv of
//! `missions/sweeps/feedback.toml`: the securely delivered ASR against the secrecy outage
//! target for the three channel-knowledge modes (fixed rates, feedback from D, the genie), per
//! scheme (docs/feedback.md). Every number is a cell of the CSV: nothing is computed here.

use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;

/// The sweep's results.csv below the figure root, and its plot.
pub(crate) const FEEDBACK_DIR: &str = "feedback";
const TARGET_COLUMN: &str = "planner.secrecy_outage_max";
const RATES_COLUMN: &str = "rates";
/// The modes in the table's column order, with what each assumes.
const MODES: [(&str, &str); 3] = [
    (
        "fixed",
        "**fixed**: S knows neither channel; each slot's wiretap code is fixed before the slot (the outage planner's codes, connection target 5 %)",
    ),
    (
        "feedback",
        "**feedback**: D measures its own channels in each slot and feeds them back; D sets its power split, S sends at the measured rate minus the planned eavesdropper margin; E stays unknown (the feedback planner)",
    ),
    (
        "adaptive",
        "**genie**: S also knows the eavesdropper's instantaneous channel and sends `[C_M - C_E]_+` (no outage; a bound no real link reaches)",
    ),
];

/// The section in Markdown; `figures` is the figure root relative to the page.
pub fn feedback_section(csv_text: &str, figures: &str) -> crate::error::Result<String> {
    let mut reader = csv::Reader::from_reader(csv_text.as_bytes());
    let header = reader.headers()?.clone();
    for c in [TARGET_COLUMN, RATES_COLUMN] {
        crate::ensure!(
            header.iter().any(|h| h == c),
            "the feedback sweep's results.csv has no {c} column"
        );
    }
    // (target, scheme) -> mode -> "mean [low, high]" (and the feedback plan's prediction).
    let mut table: BTreeMap<(String, String), HashMap<String, String>> = BTreeMap::new();
    let mut order: Vec<(String, String)> = Vec::new();
    for row in reader.records() {
        let row = row?;
        let c: HashMap<&str, &str> = header.iter().zip(row.iter()).collect();
        let key = (
            c.get(TARGET_COLUMN).copied().unwrap_or("-").to_string(),
            c.get("scheme").copied().unwrap_or("-").to_string(),
        );
        if !order.contains(&key) {
            order.push(key.clone());
        }
        let mode = c.get(RATES_COLUMN).copied().unwrap_or("-").to_string();
        let cell = match c.get("outcome").copied() {
            Some("ok") => format!(
                "{} [{}, {}]",
                number(&c, "realised_asr_mean_bps_hz"),
                number(&c, "realised_asr_ci95_low_bps_hz"),
                number(&c, "realised_asr_ci95_high_bps_hz")
            ),
            _ => "error".into(),
        };
        let entry = table.entry(key).or_default();
        if mode == "feedback" {
            entry.insert(
                "predicted".into(),
                number(&c, "predicted_delivered_asr_bps_hz"),
            );
        }
        entry.insert(mode, cell);
    }
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\n## The value of channel feedback\n
The sweep `missions/sweeps/feedback.toml` plans and flies the paper mission with the EH
outage target at 25 % and the secrecy outage target (worst eavesdropper of the disc) loosened
from 1 % to 50 %, in three modes of channel knowledge (docs/feedback.md):\n"
    );
    for (_, what) in MODES {
        let _ = writeln!(out, "- {what}.");
    }
    let _ = writeln!(
        out,
        "\nThe measured securely delivered ASR (bits/s/Hz, Monte Carlo mean and its 95 % interval; E
uniform in the disc) and the feedback plan's exact prediction. The sweep's own files are in
`{figures}/{FEEDBACK_DIR}/`; `uavsim sweep missions/sweeps/feedback.toml --out
docs/{figures}/{FEEDBACK_DIR}` remakes them.\n
| secrecy target | scheme | fixed | feedback | feedback, predicted | genie |
|---|---|---|---|---|---|"
    );
    for key in order {
        let cells = &table[&key];
        let get = |m: &str| cells.get(m).cloned().unwrap_or_else(|| "-".into());
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} |",
            key.0,
            key.1,
            get("fixed"),
            get("feedback"),
            get("predicted"),
            get("adaptive")
        );
    }
    let _ = writeln!(
        out,
        "\n![Delivered ASR against the secrecy outage target, per mode]({figures}/{FEEDBACK_DIR}/asr-vs-secrecy-outage-target-by-rates.png)"
    );
    Ok(out)
}

/// A cell as a number with 4 decimals, `-` where empty.
fn number(c: &HashMap<&str, &str>, key: &str) -> String {
    match c.get(key).and_then(|v| v.parse::<f64>().ok()) {
        Some(x) => format!("{x:.4}"),
        None => "-".into(),
    }
}
