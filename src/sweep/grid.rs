//! The grid: the sweep's points, their seeds and their resolved missions.
//!
//! Points are the cartesian product of the parameters' values in row-major order: the first
//! parameter is the outermost (slowest-varying), the last the innermost, so point
//! `i = sum_k j_k * prod_{l > k} n_l` takes value `j_k` of parameter `k` (`n_l` values each).
//!
//! Each point's mission is the base mission with, in this order, the sweep's `set` overrides,
//! `planner.method`, `simulation.runs`, the point's parameter values and `simulation.seed` (the
//! point seed) applied through [`Override`] and validated by [`Mission::from_table`], so a
//! point obeys every mission rule; a point whose mission breaks one keeps the error (it
//! becomes an error row, not a failed sweep).
//!
//! The point seed is [`point_seed`]: `splitmix64(seed ^ splitmix64(i)) >> 1` (63 bits, so it
//! is a valid `simulation.seed`), or the sweep seed itself with `streams = "common"`. It
//! depends only on the sweep seed and the point index.

use super::spec::{Streams, Sweep};
use crate::error::InputError;
use crate::mission::{Mission, Override, EMBEDDED_ORIGIN};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use toml::Value;

/// One point of the grid.
#[derive(Debug, Clone)]
pub(crate) struct Point {
    /// 0-based index in the row-major grid order.
    pub(crate) index: usize,
    /// The value of each parameter, in parameter order.
    pub(crate) values: Vec<Value>,
    /// The seed the point flies with.
    pub(crate) seed: u64,
    /// The resolved mission, or why the point's mission breaks the mission rules.
    pub(crate) mission: Result<Mission, InputError>,
}

/// What the manifest records of a point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct PointEntry {
    pub(crate) index: usize,
    pub(crate) values: Vec<Value>,
    pub(crate) seed: u64,
    /// SHA-256 of the canonical JSON of the resolved mission ([`mission_hash`]).
    pub(crate) mission_hash: Option<String>,
    /// Why the point's mission is invalid (then no hash).
    pub(crate) error: Option<String>,
}

impl Point {
    pub(crate) fn entry(&self) -> PointEntry {
        PointEntry {
            index: self.index,
            values: self.values.clone(),
            seed: self.seed,
            mission_hash: self.mission.as_ref().ok().map(mission_hash),
            error: self.mission.as_ref().err().map(|e| e.to_string()),
        }
    }
}

/// The SplitMix64 output function (Steele, Lea & Flood 2014): a bijective 64-bit mix.
pub(crate) fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of point `index` of a sweep with seed `seed`.
pub(crate) fn point_seed(seed: u64, index: usize, streams: Streams) -> u64 {
    match streams {
        Streams::Common => seed,
        Streams::PerPoint => splitmix64(seed ^ splitmix64(index as u64)) >> 1,
    }
}

/// Lower-case hex SHA-256 of `bytes`.
pub(crate) fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// SHA-256 of the canonical JSON of a mission (serde_json of [`Mission`], fields in declaration
/// order, numbers in shortest round-trip form).
pub(crate) fn mission_hash(m: &Mission) -> String {
    sha256_hex(
        serde_json::to_string(m)
            .expect("a mission serializes")
            .as_bytes(),
    )
}

/// The parameter value indices of point `index` (row-major, last parameter fastest).
pub(crate) fn value_indices(counts: &[usize], mut index: usize) -> Vec<usize> {
    let mut out = vec![0; counts.len()];
    for (k, &n) in counts.iter().enumerate().rev() {
        out[k] = index % n;
        index /= n;
    }
    out
}

/// Every point of the sweep, in index order.
pub(crate) fn points(sweep: &Sweep) -> Vec<Point> {
    let spec = &sweep.spec;
    let counts: Vec<usize> = spec.parameters.iter().map(|p| p.values.len()).collect();
    let total = sweep.point_count();
    // Messages of a point must not depend on where the sweep runs (they go into results.csv
    // and the sweep hash): name the `set` entries and the base mission as the sweep file
    // writes them, not by their paths on this machine.
    let mut fixed: Vec<Override> = sweep
        .base
        .set
        .iter()
        .zip(&spec.set)
        .enumerate()
        .map(|(i, (o, text))| Override {
            text: format!("{text} (sweep {} set[{i}])", spec.name),
            ..o.clone()
        })
        .collect();
    let base_name = spec.mission.as_deref().unwrap_or(EMBEDDED_ORIGIN);
    fixed.push(Override {
        key: "planner.method".into(),
        value: Value::String(spec.method.name().into()),
        text: format!("planner.method={}", spec.method.name()),
    });
    fixed.push(Override {
        key: "simulation.runs".into(),
        value: Value::Integer(spec.runs as i64),
        text: format!("simulation.runs={}", spec.runs),
    });
    (0..total)
        .map(|index| {
            let idx = value_indices(&counts, index);
            let values: Vec<Value> = spec
                .parameters
                .iter()
                .zip(&idx)
                .map(|(p, &j)| p.values[j].clone())
                .collect();
            let seed = point_seed(spec.seed, index, spec.streams);
            let mut overrides = fixed.clone();
            for (p, v) in spec.parameters.iter().zip(&values) {
                overrides.push(Override {
                    key: p.key.clone(),
                    value: v.clone(),
                    text: format!("{}={v} (sweep {} point {index})", p.key, spec.name),
                });
            }
            overrides.push(Override {
                key: "simulation.seed".into(),
                value: Value::Integer(seed as i64),
                text: format!("simulation.seed={seed}"),
            });
            let origin = format!("sweep {} point {index} (base {})", spec.name, base_name);
            let mission = Mission::from_table(sweep.base.table.clone(), &origin, &overrides);
            Point {
                index,
                values,
                seed,
                mission,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn row_major_order_last_parameter_fastest() {
        assert_eq!(value_indices(&[2, 3], 0), vec![0, 0]);
        assert_eq!(value_indices(&[2, 3], 1), vec![0, 1]);
        assert_eq!(value_indices(&[2, 3], 3), vec![1, 0]);
        assert_eq!(value_indices(&[2, 3], 5), vec![1, 2]);
    }

    #[test]
    fn points_carry_their_values_and_distinct_seeds() {
        let text = r#"
name = "g"
seed = 9
set = ["time.slots=20"]
[[parameter]]
key = "geometry.eve_radius"
values = [0.1, 0.2]
[[parameter]]
key = "geometry.altitude"
values = [1.5, 2.0, 2.5]
"#;
        let sweep = Sweep::from_toml_str(text, "g.toml", Path::new(".")).unwrap();
        let pts = points(&sweep);
        assert_eq!(pts.len(), 6);
        let m = pts[4].mission.as_ref().unwrap();
        assert_eq!(m.geometry.eve_radius, Some(0.2));
        assert_eq!(m.geometry.altitude, 2.0);
        assert_eq!(m.time.slots, 20);
        assert_eq!(m.simulation.seed, pts[4].seed);
        let mut seeds: Vec<u64> = pts.iter().map(|p| p.seed).collect();
        seeds.sort();
        seeds.dedup();
        assert_eq!(seeds.len(), 6);
        assert_eq!(pts[4].seed, point_seed(9, 4, Streams::PerPoint));
        assert!(pts.iter().all(|p| p.seed <= i64::MAX as u64));
        // Hashes differ between points and are stable.
        assert_ne!(pts[0].entry().mission_hash, pts[1].entry().mission_hash);
        assert_eq!(pts[3].entry(), points(&sweep)[3].entry());
    }

    #[test]
    fn an_infeasible_point_keeps_its_error() {
        let text = r#"
name = "g"
[[parameter]]
key = "geometry.zone_radius"
values = [3.75, 500.0]
"#;
        let sweep = Sweep::from_toml_str(text, "g.toml", Path::new(".")).unwrap();
        let pts = points(&sweep);
        assert!(pts[0].mission.is_ok());
        let e = pts[1].mission.as_ref().unwrap_err();
        assert_eq!(e.key, "geometry.zone_radius");
        assert!(pts[1].entry().error.unwrap().contains("energy harvesting"));
    }
}
