//! Write docs/results.md from the measurements of every method's figure set (the last step of
//! tools/make_results.sh):
//!
//! ```sh
//! cargo run --release --no-default-features --example results_page -- \
//!     FIGURES_DIR PAGE.md COMMIT DATE SECONDS
//! ```
//!
//! FIGURES_DIR holds one directory per method (`eh-aware/`, `paper/`, `baseline/`), each with
//! its `measurements.json`; the page links the figures relative to PAGE.md.

use std::path::{Path, PathBuf};
use uavsim::figures::measure::{Measurements, MEASUREMENTS_FILE};
use uavsim::figures::page::{Provenance, METHODS};
use uavsim::figures::reliability::page_with_reliability;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [dir, page, commit, date, seconds] = args.as_slice() else {
        anyhow::bail!("usage: results_page FIGURES_DIR PAGE.md COMMIT DATE SECONDS");
    };
    let seconds: u64 = seconds
        .parse()
        .map_err(|e| anyhow::anyhow!("SECONDS {seconds:?}: {e}"))?;
    let dir = PathBuf::from(dir);
    let mut sets = Vec::new();
    for method in METHODS {
        let path = dir.join(method.name()).join(MEASUREMENTS_FILE);
        if path.exists() {
            sets.push(Measurements::read(&path)?);
        }
    }
    anyhow::ensure!(
        !sets.is_empty(),
        "no measurements.json under {}",
        dir.display()
    );
    let page = Path::new(page);
    let figures = relative(&dir, page.parent().unwrap_or(Path::new(".")));
    let provenance = Provenance {
        commit: commit.clone(),
        date: date.clone(),
        seconds,
        figures,
    };
    let text = page_with_reliability(&sets, &provenance, &dir)?;
    uavsim::output::write(page, text.as_bytes())?;
    println!("wrote {}", page.display());
    Ok(())
}

/// `dir` relative to `base` when it lies below it (docs/figures from docs/ is `figures`).
fn relative(dir: &Path, base: &Path) -> String {
    dir.strip_prefix(base).unwrap_or(dir).display().to_string()
}
