//! `uavsim merge PART_DIR... --out DIR`: combine the outputs of shards into the output of the
//! whole sweep, byte-identical to an unsharded run.
//!
//! Refused, each with a message naming the part: a part without a readable manifest, parts of
//! different sweeps (different sweep hashes), a part whose results.csv does not hold exactly
//! the points of its shard (an unfinished shard: rerun it with `--resume`), two parts holding
//! the same point, and points that no part holds.

use super::evaluate::{results_header, PointRecord, RESULT_COLUMNS, TIMING_COLUMNS};
use super::manifest::Manifest;
use super::output::{write_output, MANIFEST_FILE, RESULTS_FILE, TIMINGS_FILE};
use super::shard::Shard;
use crate::error::InputError;
use crate::error::{Context, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone)]
pub struct MergeReport {
    pub parts: usize,
    pub points_total: usize,
    pub rows: usize,
    pub sweep_hash: String,
    pub written: Vec<PathBuf>,
}

/// Read a CSV file into its header and rows.
fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>), InputError> {
    let origin = path.display().to_string();
    let mut r = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_path(path)
        .map_err(|e| InputError::new(&origin, "(file)", "(unreadable)", e.to_string()))?;
    let header: Vec<String> = r
        .headers()
        .map_err(|e| InputError::new(&origin, "(header)", "(text)", e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for (i, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| {
            InputError::new(&origin, format!("row {}", i + 1), "(text)", e.to_string())
        })?;
        rows.push(rec.iter().map(str::to_string).collect());
    }
    Ok((header, rows))
}

fn point_of(row: &[String], origin: &str, i: usize) -> Result<usize, InputError> {
    row.first().and_then(|p| p.parse().ok()).ok_or_else(|| {
        InputError::new(
            origin,
            format!("row {}", i + 1),
            row.first().cloned().unwrap_or_default(),
            "the first column must be the point index",
        )
    })
}

/// One part directory, read and checked: its manifest and its points' records.
struct Part {
    manifest: Manifest,
    records: BTreeMap<usize, PointRecord>,
    /// The results file, for messages.
    results_origin: String,
}

/// Read a CSV file of `part` and check its header.
fn read_checked(
    part: &Path,
    file: &str,
    header: &[String],
    what: &str,
) -> Result<Vec<Vec<String>>, InputError> {
    let path = part.join(file);
    let (found, rows) = read_csv(&path)?;
    if found != header {
        return Err(InputError::new(
            path.display().to_string(),
            "(header)",
            found.join(","),
            format!("{what} have the columns {}", header.join(",")),
        ));
    }
    Ok(rows)
}

/// Group a part's result and timing rows by point.
fn group_by_point(
    rows: Vec<Vec<String>>,
    timing_rows: Vec<Vec<String>>,
    results_origin: &str,
    timings_origin: &str,
) -> Result<BTreeMap<usize, PointRecord>, InputError> {
    let mut records: BTreeMap<usize, PointRecord> = BTreeMap::new();
    for (i, row) in rows.into_iter().enumerate() {
        let p = point_of(&row, results_origin, i)?;
        records
            .entry(p)
            .or_insert_with(|| PointRecord {
                point: p,
                rows: Vec::new(),
                timings: Vec::new(),
            })
            .rows
            .push(row);
    }
    for (i, row) in timing_rows.into_iter().enumerate() {
        let p = point_of(&row, timings_origin, i)?;
        if let Some(r) = records.get_mut(&p) {
            r.timings.push(row);
        }
    }
    Ok(records)
}

/// The part must hold exactly its shard's points, each with one row per scheme.
fn check_shard_complete(part: &Part) -> Result<(), InputError> {
    let m = &part.manifest;
    let shard: Shard = m.shard;
    let schemes = m.sweep.schemes.len();
    if let Some(p) = part
        .records
        .keys()
        .find(|&&p| !shard.contains(p) || p >= m.points_total)
    {
        return Err(InputError::new(
            &part.results_origin,
            "point",
            p.to_string(),
            format!(
                "is not a point of this part's shard {shard} (of {} points)",
                m.points_total
            ),
        ));
    }
    let missing: Vec<usize> = shard
        .points(m.points_total)
        .filter(|p| part.records.get(p).is_none_or(|r| r.rows.len() != schemes))
        .collect();
    if !missing.is_empty() {
        return Err(InputError::new(
            &part.results_origin,
            "point",
            list(&missing),
            format!(
                "shard {shard} is unfinished: these points lack their {schemes} rows (rerun the shard with --resume, then merge)"
            ),
        ));
    }
    Ok(())
}

/// Read and check one part directory.
fn read_part(part: &Path) -> Result<Part, InputError> {
    let manifest_path = part.join(MANIFEST_FILE);
    let manifest = Manifest::read(&manifest_path)?;
    let header = results_header(&manifest.sweep);
    let rows = read_checked(part, RESULTS_FILE, &header, "the results of this sweep")?;
    let timing_header: Vec<String> = TIMING_COLUMNS.iter().map(|s| s.to_string()).collect();
    let timing_rows = read_checked(part, TIMINGS_FILE, &timing_header, "timings")?;
    let results_origin = part.join(RESULTS_FILE).display().to_string();
    let timings_origin = part.join(TIMINGS_FILE).display().to_string();
    let records = group_by_point(rows, timing_rows, &results_origin, &timings_origin)?;
    let part = Part {
        manifest,
        records,
        results_origin,
    };
    check_shard_complete(&part)?;
    Ok(part)
}

/// Merge the part directories into `out`.
pub fn merge(parts: &[PathBuf], out: &Path) -> Result<MergeReport> {
    if parts.is_empty() {
        return Err(InputError::new(
            "merge",
            "PART_DIR",
            "(none)",
            "name at least one part directory",
        )
        .into());
    }
    let out_abs = std::path::absolute(out).unwrap_or_else(|_| out.to_path_buf());
    let mut first: Option<(PathBuf, Manifest)> = None;
    let mut records: BTreeMap<usize, PointRecord> = BTreeMap::new();
    let mut owner: BTreeMap<usize, PathBuf> = BTreeMap::new();
    for part in parts {
        if std::path::absolute(part).is_ok_and(|p| p == out_abs) {
            return Err(InputError::new(
                "--out",
                out.display().to_string(),
                part.display().to_string(),
                "the merged output must go to a directory other than the parts",
            )
            .into());
        }
        let read = read_part(part)?;
        if let Some((first_path, first_m)) = &first {
            if read.manifest.sweep_hash != first_m.sweep_hash {
                return Err(InputError::new(
                    part.join(MANIFEST_FILE).display().to_string(),
                    "sweep_hash",
                    &read.manifest.sweep_hash,
                    format!(
                        "differs from {}'s sweep hash {}: the parts come from different sweeps (sweep file, base mission or uavsim version); merge only parts of one sweep",
                        first_path.display(),
                        first_m.sweep_hash
                    ),
                )
                .into());
            }
        }
        for (p, rec) in read.records {
            if let Some(other) = owner.get(&p) {
                return Err(InputError::new(
                    &read.results_origin,
                    "point",
                    p.to_string(),
                    format!(
                        "is also in part {}: the parts overlap (give each shard once)",
                        other.display()
                    ),
                )
                .into());
            }
            owner.insert(p, part.clone());
            records.insert(p, rec);
        }
        if first.is_none() {
            first = Some((part.clone(), read.manifest));
        }
    }
    let (_, manifest) = first.expect("at least one part");
    write_merged(out, parts.len(), manifest, records)
}

/// Check that the parts cover every point, and write the merged output.
fn write_merged(
    out: &Path,
    parts: usize,
    manifest: Manifest,
    records: BTreeMap<usize, PointRecord>,
) -> Result<MergeReport> {
    let missing: Vec<usize> = (0..manifest.points_total)
        .filter(|p| !records.contains_key(p))
        .collect();
    if !missing.is_empty() {
        let n = manifest.points_total;
        return Err(InputError::new(
            "merge",
            "points",
            list(&missing),
            format!(
                "no part holds these points of the {n}-point sweep ({} missing): merge the parts of every shard",
                missing.len()
            ),
        )
        .into());
    }
    let merged = Manifest {
        shard: Shard::WHOLE,
        ..manifest
    };
    let rows = records.values().map(|r| r.rows.len()).sum();
    debug_assert!(records
        .values()
        .all(|r| r.rows.iter().all(|row| row.len() >= RESULT_COLUMNS.len())));
    let written = write_output(out, &merged, &records)
        .with_context(|| format!("writing the merged sweep to {}", out.display()))?;
    Ok(MergeReport {
        parts,
        points_total: merged.points_total,
        rows,
        sweep_hash: merged.sweep_hash,
        written,
    })
}

/// A short list of point indices for a message.
fn list(points: &[usize]) -> String {
    let shown: Vec<String> = points.iter().take(10).map(|p| p.to_string()).collect();
    if points.len() > 10 {
        format!("{}, ... ({} in all)", shown.join(", "), points.len())
    } else {
        shown.join(", ")
    }
}
