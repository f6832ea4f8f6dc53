//! `uavsim figures` and docs/results.md: every figure is written as PNG, SVG and CSV and shows
//! its data; the CSVs hold the plan's values; the measurements follow the mission's method;
//! the per-slot secrecy outage agrees with the Monte Carlo summary; the stored figures and
//! docs/results.md are not older than the planner that made them.

mod data;
mod files;
mod fresh;
mod outage;
mod page;

use std::path::{Path, PathBuf};
use std::process::Command;

pub const BIN: &str = env!("CARGO_BIN_EXE_uavsim");

/// The short mission of these tests.
pub const SHORT: [&str; 2] = ["--set", "time.slots=20"];

/// A fresh, empty directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("uavsim-figures-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `uavsim figures` on the short mission, 40 runs, 10 runs per sweep point, into `out`.
pub fn run_figures(out: &Path, extra: &[&str]) {
    let o = Command::new(BIN)
        .arg("figures")
        .args(SHORT)
        .args(["--runs", "40", "--sweep-runs", "10", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "figures failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A CSV file's header and rows.
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}
