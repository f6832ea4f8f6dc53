//! The reliability section of docs/results.md: the price of reliability, from the results.csv
//! of `missions/sweeps/reliability.toml` (plans with outage targets, docs/outage.md).
//!
//! Per secrecy outage target and scheme: the securely delivered ASR the Monte Carlo measured
//! (fixed-rate codes, E uniform in the disc) with its 95% interval, the plan's prediction, the
//! back-off baseline's prediction (the nominal plan with its codes at the same quantiles), and
//! the measured outage shares. Every number is a cell of the CSV: nothing is computed here.

use std::collections::HashMap;
use std::fmt::Write as _;

/// The sweep's results.csv below the figure root, and its plot.
pub const RELIABILITY_DIR: &str = "reliability";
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
pub fn reliability_section(csv_text: &str, figures: &str) -> anyhow::Result<String> {
    let mut reader = csv::Reader::from_reader(csv_text.as_bytes());
    let header = reader.headers()?.clone();
    anyhow::ensure!(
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
uniform in the disc; EH of all slots, no EH target here).\n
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
