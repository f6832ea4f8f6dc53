//! manifest.json: what a sweep output (whole, part or merge) is the result of — the validated
//! sweep, every point with its values, seed and the SHA-256 of its resolved mission, the shard
//! and the sweep hash.
//!
//! The sweep hash is the SHA-256 of the canonical JSON (serde_json, fields in declaration
//! order) of everything in the manifest but the shard and the hash itself: the format, the
//! uavsim version, the sweep and the points. Two outputs with the same hash come from the same
//! sweep on the same missions, whatever the paths or the machine; `merge` refuses parts whose
//! hashes differ, and a resumed run refuses a journal of another hash.

use super::grid::{sha256_hex, Point, PointEntry};
use super::shard::Shard;
use super::spec::{Sweep, SweepSpec};
use crate::error::InputError;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub(crate) const MANIFEST_FORMAT: &str = "uavsim-sweep-manifest";
pub(crate) const MANIFEST_FORMAT_VERSION: u32 = 1;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Manifest {
    pub(crate) format: String,
    pub(crate) format_version: u32,
    pub(crate) uavsim_version: String,
    pub(crate) sweep_hash: String,
    /// Which points this output holds: `0/1` for a whole sweep and for a merge.
    pub(crate) shard: Shard,
    pub(crate) sweep: SweepSpec,
    pub(crate) points_total: usize,
    pub(crate) points: Vec<PointEntry>,
}

/// The hashed part of a manifest.
#[derive(Serialize)]
struct HashInput<'a> {
    format: &'a str,
    format_version: u32,
    uavsim_version: &'a str,
    sweep: &'a SweepSpec,
    points_total: usize,
    points: &'a [PointEntry],
}

impl Manifest {
    pub(crate) fn new(sweep: &Sweep, points: &[Point], shard: Shard) -> Manifest {
        let mut m = Manifest {
            format: MANIFEST_FORMAT.into(),
            format_version: MANIFEST_FORMAT_VERSION,
            uavsim_version: env!("CARGO_PKG_VERSION").into(),
            sweep_hash: String::new(),
            shard,
            sweep: sweep.spec.clone(),
            points_total: points.len(),
            points: points.iter().map(Point::entry).collect(),
        };
        m.sweep_hash = m.computed_hash();
        m
    }

    /// The hash of this manifest's content (equal to `sweep_hash` unless it was edited).
    pub(crate) fn computed_hash(&self) -> String {
        let input = HashInput {
            format: &self.format,
            format_version: self.format_version,
            uavsim_version: &self.uavsim_version,
            sweep: &self.sweep,
            points_total: self.points_total,
            points: &self.points,
        };
        sha256_hex(
            serde_json::to_string(&input)
                .expect("a manifest serializes")
                .as_bytes(),
        )
    }

    pub(crate) fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a manifest serializes") + "\n"
    }

    /// Read and check a manifest: format, version, and that its hash matches its content.
    pub(crate) fn read(path: &Path) -> Result<Manifest, InputError> {
        let origin = path.display().to_string();
        let value = crate::io::read_versioned_json(
            path,
            "sweep manifest",
            MANIFEST_FORMAT,
            MANIFEST_FORMAT_VERSION,
        )?;
        let m: Manifest = serde_json::from_value(value).map_err(|e| {
            InputError::new(
                &origin,
                "(manifest)",
                "(object)",
                format!("not a sweep manifest: {e}"),
            )
        })?;
        let computed = m.computed_hash();
        if computed != m.sweep_hash {
            return Err(InputError::new(
                &origin,
                "sweep_hash",
                &m.sweep_hash,
                format!("does not match the manifest's content (hash {computed}): the manifest was edited or damaged"),
            ));
        }
        if m.points.len() != m.points_total
            || m.points.iter().enumerate().any(|(i, p)| p.index != i)
            || m.shard.count == 0
            || m.shard.index >= m.shard.count
        {
            return Err(InputError::new(
                &origin,
                "points",
                format!("({} entries)", m.points.len()),
                "a manifest lists every point 0..points_total once, in order, and a shard K/N with K < N",
            ));
        }
        Ok(m)
    }
}
