//! Running a sweep (or one shard of it) on this machine: the shard's unfinished points run in
//! parallel (rayon; `RAYON_NUM_THREADS` sets the thread count), each finished point is
//! journaled at once, a progress bar goes to stderr, and the output is written at the end.
//!
//! A point's result depends only on the sweep and its index (its seed is derived from the
//! sweep seed and the index, `grid::point_seed`), so neither the thread count, the
//! order of completion, an interruption nor the machine changes the bytes of results.csv.

use super::evaluate::{evaluate, PointRecord};
use super::grid;
use super::journal::{Header, Journal, JOURNAL_FILE};
use super::manifest::Manifest;
use super::output::write_output;
use super::shard::Shard;
use super::spec::Sweep;
use crate::error::InputError;
use crate::error::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Mutex;

/// A testing aid: milliseconds to sleep before each point (so that an interruption test can
/// catch a sweep part-way). Documented in docs/sweep-format.md; unset in normal use.
pub(crate) const POINT_DELAY_ENV: &str = "UAVSIM_SWEEP_POINT_DELAY_MS";

#[derive(Debug, Clone)]
pub struct RunOptions {
    pub shard: Shard,
    pub out: PathBuf,
    /// Continue from the journal in `out` instead of refusing to overwrite it.
    pub resume: bool,
    /// Draw a progress bar on stderr (hidden anyway when stderr is not a terminal).
    pub progress: bool,
}

/// What a run did.
#[derive(Debug, Clone)]
pub struct RunReport {
    pub points_total: usize,
    pub points_in_shard: usize,
    /// Points taken from the journal of an earlier run.
    pub resumed: usize,
    /// Points evaluated by this run.
    pub evaluated: usize,
    pub rows: usize,
    pub failed_rows: usize,
    pub sweep_hash: String,
    pub written: Vec<PathBuf>,
}

/// Run `sweep` (one shard of it) into `opts.out`.
pub fn run(sweep: &Sweep, opts: &RunOptions) -> Result<RunReport> {
    let points = grid::points(sweep);
    let manifest = Manifest::new(sweep, &points, opts.shard);
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("creating {}", opts.out.display()))?;
    let journal_path = opts.out.join(JOURNAL_FILE);
    let header = Header::new(&manifest.sweep_hash, opts.shard);
    let (journal, done) = if opts.resume {
        Journal::resume(&journal_path, &header)?
    } else {
        if std::fs::metadata(&journal_path).is_ok_and(|m| m.len() > 0) {
            return Err(InputError::new(
                "--out",
                opts.out.display().to_string(),
                journal_path.display().to_string(),
                "holds the journal of an earlier sweep run: pass --resume to continue it, or choose another --out",
            )
            .into());
        }
        (Journal::create(&journal_path, &header)?, BTreeMap::new())
    };

    let shard_points: Vec<usize> = opts.shard.points(points.len()).collect();
    let pending: Vec<&grid::Point> = shard_points
        .iter()
        .filter(|i| !done.contains_key(i))
        .map(|&i| &points[i])
        .collect();
    let delay_ms: u64 = std::env::var(POINT_DELAY_ENV)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);

    let bar = if opts.progress {
        ProgressBar::new(pending.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix} [{bar:30}] {pos}/{len} points, {elapsed} elapsed, eta {eta}",
        )
        .expect("a valid progress template")
        .progress_chars("=> "),
    );
    bar.set_prefix(format!("sweep {} {}", sweep.spec.name, opts.shard));

    let journal = Mutex::new(journal);
    let finished: Mutex<Vec<PointRecord>> = Mutex::new(Vec::with_capacity(pending.len()));
    pending.par_iter().try_for_each(|point| -> Result<()> {
        if delay_ms > 0 {
            std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        }
        let record = evaluate(&sweep.spec, point);
        journal.lock().expect("journal lock").append(&record)?;
        finished.lock().expect("results lock").push(record);
        bar.inc(1);
        Ok(())
    })?;
    bar.finish_and_clear();

    let evaluated = pending.len();
    let resumed = done.len();
    let mut records = done;
    for r in finished.into_inner().expect("results lock") {
        records.insert(r.point, r);
    }
    let rows = records.values().map(|r| r.rows.len()).sum();
    let failed_rows = records.values().map(PointRecord::failed_rows).sum();
    let written = write_output(&opts.out, &manifest, &records)?;
    Ok(RunReport {
        points_total: points.len(),
        points_in_shard: shard_points.len(),
        resumed,
        evaluated,
        rows,
        failed_rows,
        sweep_hash: manifest.sweep_hash,
        written,
    })
}
