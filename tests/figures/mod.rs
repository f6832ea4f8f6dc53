//! `uavsim figures` through the binary: every expected file is written, decodes (PNG, SVG) and
//! shows data in the scheme colours; the measurements follow the mission's method; the
//! per-slot secrecy outage agrees with the Monte Carlo summary.

mod files;
mod outage;

use std::path::PathBuf;

pub const BIN: &str = env!("CARGO_BIN_EXE_uavsim");

/// A fresh, empty directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("uavsim-figures-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
