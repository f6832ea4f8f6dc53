//! The reliability section of docs/results.md: the price of reliability, from the results.csv
//! of `missions/sweeps/reliability.toml` (plans with outage targets, docs/outage.md).
//!
//! Per secrecy outage target and scheme: the securely delivered ASR the Monte Carlo measured
//! (fixed-rate codes, E uniform in the disc) with its 95% interval, the plan's prediction, the
//! back-off baseline's prediction (the nominal plan with its codes at the same quantiles), and
//! the measured outage shares. Every number is a cell of the CSV: nothing is computed here.

use super::measure::Measurements;
use super::page::{results_page, Provenance};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

/// The sweep's results.csv below the figure root, and its plot.
pub(crate) const RELIABILITY_DIR: &str = "reliability";
const TARGET_COLUMN: &str = "planner.secrecy_outage_max";

/// One row of the table: the CSV cells by column name.
fn cells<'a>(
    header: &'a csv::StringRecord,
    row: &'a csv::StringRecord,
) -> HashMap<&'a str, &'a str> {
    header.iter().zip(row.iter()).collect()
}

/// A cell as a number with `d` decimals, `-` where empty (no transmitting slot).
fn number(c: &HashMap<&str, &str>, key: &str, d: usize) -> String {
    match c.get(key).and_then(|v| v.parse::<f64>().ok()) {
        Some(x) => format!("{x:.d$}"),
        None => "-".into(),
    }
}

/// The section in Markdown; `figures` is the figure root relative to the page.
pub fn reliability_section(csv_text: &str, figures: &str) -> crate::error::Result<String> {
    let mut reader = csv::Reader::from_reader(csv_text.as_bytes());
    let header = reader.headers()?.clone();
    crate::ensure!(
        header.iter().any(|h| h == TARGET_COLUMN),
        "the reliability sweep's results.csv has no {TARGET_COLUMN} column"
    );
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\n## Plans the flight keeps: the price of reliability\n
Plans made with outage targets (docs/outage.md) carry fixed-rate wiretap codes; the
simulator flies them at those rates, so the realised ASR is the securely delivered rate. The
sweep `missions/sweeps/reliability.toml` loosens the secrecy outage target (worst eavesdropper
of the disc) with the connection outage target at 5%. *Measured*: the Monte Carlo's delivered
ASR and its 95% interval; *predicted*: the plan's own exact prediction; *back-off*: the nominal
plan with its codes backed off to the same quantiles (routes, powers and zeta unchanged). The
outage columns are the measured shares (connection and secrecy of the transmitting slots, E
uniform in the disc; EH of all slots, no EH target here). The sweep's own files (results.csv,
manifest.json, the plot and its CSV) are in `{figures}/{RELIABILITY_DIR}/`;
`uavsim sweep missions/sweeps/reliability.toml --out docs/{figures}/{RELIABILITY_DIR}` remakes them
(tools/make_results.sh runs it after the figure sets).\n
| secrecy target | scheme | measured delivered ASR | predicted | back-off | conn. out | sec. out | EH out |
|---|---|---|---|---|---|---|---|"
    );
    for row in reader.records() {
        let row = row?;
        let c = cells(&header, &row);
        let _ = writeln!(
            out,
            "| {} | {} | {} [{}, {}] | {} | {} | {} | {} | {} |",
            c.get(TARGET_COLUMN).copied().unwrap_or("-"),
            c.get("scheme").copied().unwrap_or("-"),
            number(&c, "realised_asr_mean_bps_hz", 4),
            number(&c, "realised_asr_ci95_low_bps_hz", 4),
            number(&c, "realised_asr_ci95_high_bps_hz", 4),
            number(&c, "predicted_delivered_asr_bps_hz", 4),
            number(&c, "backoff_delivered_asr_bps_hz", 4),
            number(&c, "connection_outage_probability", 4),
            number(&c, "secrecy_outage_probability", 4),
            number(&c, "eh_outage_probability", 4),
        );
    }
    let _ = writeln!(
        out,
        "\n![Delivered ASR against the secrecy outage target]({figures}/{RELIABILITY_DIR}/asr-vs-secrecy-outage-target.png)"
    );
    Ok(out)
}

/// docs/results.md: [`results_page`] of `sets`, then this section when `figures_dir` holds the
/// reliability sweep's results.csv, and the value-of-feedback section
/// ([`super::feedback::feedback_section`]) when it holds the feedback sweep's
/// (tools/make_results.sh runs both).
pub fn page_with_reliability(
    sets: &[Measurements],
    provenance: &Provenance,
    figures_dir: &Path,
) -> crate::error::Result<String> {
    let mut text = results_page(sets, provenance);
    let csv = figures_dir.join(RELIABILITY_DIR).join("results.csv");
    if csv.exists() {
        let csv_text =
            std::fs::read_to_string(&csv).map_err(|e| crate::error::Error::io(&csv, e))?;
        text.push_str(&reliability_section(&csv_text, &provenance.figures)?);
    }
    let csv = figures_dir
        .join(super::feedback::FEEDBACK_DIR)
        .join("results.csv");
    if csv.exists() {
        let csv_text =
            std::fs::read_to_string(&csv).map_err(|e| crate::error::Error::io(&csv, e))?;
        text.push_str(&super::feedback::feedback_section(
            &csv_text,
            &provenance.figures,
        )?);
    }
    Ok(text)
}
