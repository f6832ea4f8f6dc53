//! Writing a sweep output directory, the same way for a run and for a merge:
//! `results.csv` (deterministic: no wall-clock values), `timings.csv` (plan and fly seconds:
//! not deterministic), `manifest.json`, and — when the output holds every point — the plots
//! as SVG and PNG. Every file goes through [`crate::output::write`] (atomic for files).

use super::evaluate::{results_header, PointRecord, TIMING_COLUMNS};
use super::manifest::Manifest;
use super::plots;
use crate::error::Result;
use crate::output;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub(crate) const RESULTS_FILE: &str = "results.csv";
pub(crate) const TIMINGS_FILE: &str = "timings.csv";
pub(crate) const MANIFEST_FILE: &str = "manifest.json";

/// CSV bytes of a header and rows.
pub(crate) fn csv_bytes<'a>(
    header: &[String],
    rows: impl IntoIterator<Item = &'a Vec<String>>,
) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header)?;
    for r in rows {
        w.write_record(r)?;
    }
    w.into_inner().map_err(crate::error::Error::from)
}

/// Write the output files of `records` (sorted by point; rows within a point are in scheme
/// order) into `dir`; returns the files written.
pub(crate) fn write_output(
    dir: &Path,
    manifest: &Manifest,
    records: &BTreeMap<usize, PointRecord>,
) -> Result<Vec<PathBuf>> {
    let header = results_header(&manifest.sweep);
    let results = csv_bytes(&header, records.values().flat_map(|r| r.rows.iter()))?;
    let timing_header: Vec<String> = TIMING_COLUMNS.iter().map(|c| c.to_string()).collect();
    let timings = csv_bytes(
        &timing_header,
        records.values().flat_map(|r| r.timings.iter()),
    )?;
    let mut written = Vec::new();
    for (name, bytes) in [
        (RESULTS_FILE, results),
        (TIMINGS_FILE, timings),
        (MANIFEST_FILE, manifest.to_json().into_bytes()),
    ] {
        let path = dir.join(name);
        output::write(&path, &bytes)?;
        written.push(path);
    }
    if manifest.shard.is_whole() && records.len() == manifest.points_total {
        written.extend(plots::draw(dir, &manifest.sweep, &header, records)?);
    }
    Ok(written)
}
