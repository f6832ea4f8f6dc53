//! The realised (Monte Carlo) columns: filled for every ok row, self-consistent, and on the
//! average channel bounded below by the plan (the robustness guarantee of the worst case).

use super::*;

fn column(rows: &[Vec<String>], name: &str) -> usize {
    rows[0].iter().position(|c| c == name).unwrap()
}

fn f(row: &[String], i: usize) -> f64 {
    row[i]
        .parse()
        .unwrap_or_else(|_| panic!("not a number: {:?}", row[i]))
}

#[test]
fn realised_columns_are_filled_and_consistent() {
    let dir = scratch("realised");
    let sweep = write(
        &dir,
        "s.toml",
        &small_sweep("realised", 11, "[0.1, 0.3, 0.5]"),
    );
    let out = dir.join("out");
    uavsim_ok(&["sweep", s(&sweep), "--out", s(&out)], &[]);
    let rows = csv_rows(&out.join("results.csv"));
    let (mean, lo, hi) = (
        column(&rows, "realised_asr_mean_bps_hz"),
        column(&rows, "realised_asr_ci95_low_bps_hz"),
        column(&rows, "realised_asr_ci95_high_bps_hz"),
    );
    let (sec, eh, harv) = (
        column(&rows, "secrecy_outage_probability"),
        column(&rows, "eh_outage_probability"),
        column(&rows, "average_harvested_mw"),
    );
    for row in &rows[1..] {
        assert!(
            f(row, lo) < f(row, mean) && f(row, mean) < f(row, hi),
            "{row:?}"
        );
        for p in [f(row, sec), f(row, eh)] {
            assert!((0.0..=1.0).contains(&p), "{row:?}");
        }
        assert!(f(row, harv) > 0.0);
    }
    // Points have their own streams: the same scheme at different points differs in its draws.
    assert_ne!(rows[1][mean], rows[4][mean]);
}

#[test]
fn on_the_average_channel_the_realised_asr_is_at_least_the_planned_worst_case() {
    for rates in ["fixed", "adaptive"] {
        let dir = scratch(&format!("average-{rates}"));
        let text = small_sweep("average", 2, "[0.1, 0.3, 0.5]")
            .replace("seed = 2", "seed = 2\nchannel = \"average\"")
            .replace(
                r#"set = ["time.slots=20"]"#,
                &format!(r#"set = ["time.slots=20", "simulation.rates=\"{rates}\""]"#),
            );
        let sweep = write(&dir, "s.toml", &text);
        let out = dir.join("out");
        uavsim_ok(&["sweep", s(&sweep), "--out", s(&out)], &[]);
        let rows = csv_rows(&out.join("results.csv"));
        let (planned, mean, lo, eh, rate_col) = (
            column(&rows, "planned_asr_bps_hz"),
            column(&rows, "realised_asr_mean_bps_hz"),
            column(&rows, "realised_asr_ci95_low_bps_hz"),
            column(&rows, "eh_outage_probability"),
            column(&rows, "rates"),
        );
        assert_eq!(rows.len(), 1 + 9);
        for row in &rows[1..] {
            assert_eq!(row[rate_col], rates, "{row:?}");
            // Every true eavesdropper lies in the disc, so every run's realised ASR is at least
            // the planned worst-case ASR: so is the lower end of the interval (up to rounding).
            assert!(f(row, lo) >= f(row, planned) - 1e-9, "{row:?}");
            if rates == "fixed" {
                // The mean-channel codes are decoded and kept secret in every slot: each run
                // delivers exactly the planned R_S.
                assert!((f(row, mean) - f(row, planned)).abs() <= 1e-9, "{row:?}");
            } else {
                // The genie's I_M - I_E at a true E beats the worst case on average.
                assert!(f(row, mean) > f(row, planned), "{row:?}");
            }
            assert_eq!(f(row, eh), 0.0, "{row:?}");
        }
    }
}
